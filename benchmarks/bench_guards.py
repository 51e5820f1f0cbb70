#!/usr/bin/env python
"""Cost of the run guards (sdpd.guards.Guards, as `sdpd run` attaches them) on the DPD benchmark
case at skin 0, where the pair passes walk the cell grid and no neighbour list is stored.

    python benchmarks/bench_guards.py                  # L = 32 (N = 98,304), 2 threads
    python benchmarks/bench_guards.py --L 20 --threads 1 --rounds 5

Case: Groot-Warren DPD as in bench_dpd.py (rho = 3, r_c = 1, a = 25, gamma = 4.5, k_B T = 1,
dt = 0.04, random start relaxed for ``--neq`` steps), skin 0 (cell walk).  Two simulations of the
same state in one process, one without guards (Simulation.run's own finite check only) and one
with the default Guards (every step: one compiled pass over the particles for non-finite values,
largest speed and acceleration, density range, dt limits; every 100 steps: the pair-distance
check, which builds the list for the check and drops it).  They alternate in ``--rounds``
rounds of ``--steps`` steps each, each of the two first in every other round (the machine's
speed drifts over minutes); the table gives the
us per particle-step of each from its best round and the guarded/unguarded ratio of the best
rounds and the median of the per-round ratios.  Because two step times minutes apart differ by
several per cent on a shared machine, the guards are also timed alone on the final state: the
per-step check, the pair check (divided by its period) and, subtracted, the finite check that
an unguarded run makes instead; that net cost over the unguarded step time is the steadier
figure.  Target: guarded at most 3% slower.
Results: benchmarks/results/bench-guards-<date>.json and the table on stdout.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import math
import os
import platform
import statistics
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def build(L, state=None, step=0, seed=1):
    """The DPD simulation at skin 0, from a random start or from ``state`` at ``step``."""
    import sdpd
    from sdpd.experiments.common import random_fluid_state
    from sdpd.models import DPD
    st = random_fluid_state((L, L, L), 3.0, 1.0, seed=seed) if state is None else state.copy()
    return sdpd.Simulation(st, DPD(a=25.0, gamma=4.5, kT=1.0, rc=1.0), sdpd.VelocityVerlet(0.04),
                           seed=seed + 1, skin=0.0, step=step)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--L", type=float, default=32.0, help="box edge (N = 3 L^3)")
    ap.add_argument("--threads", type=int, default=None, help="numba threads (default: all)")
    ap.add_argument("--steps", type=int, default=200, help="steps per timed block (>= 2 pair checks)")
    ap.add_argument("--rounds", type=int, default=7)
    ap.add_argument("--neq", type=int, default=200, help="relaxation steps before timing")
    ap.add_argument("--out", help="JSON path (default benchmarks/results/bench-guards-<date>.json)")
    a = ap.parse_args(argv)
    import numba
    import numpy as np
    from sdpd.guards import Guards
    if a.threads:
        numba.set_num_threads(a.threads)
    base = build(a.L)
    base.run(a.neq)
    plain = build(a.L, base.state, base.step)  # the same relaxed state in both
    guarded = build(a.L, base.state, base.step)
    guarded.guards = Guards()
    if not guarded.engine.cell_walk:
        raise RuntimeError("bench_guards: the DPD run at skin 0 should use the cell walk")
    N = base.state.N
    for sim in (plain, guarded):  # compile and warm both
        sim.run(a.steps // 2)
    times = {"unguarded": [], "guarded": []}
    order = (("unguarded", plain), ("guarded", guarded))
    for k in range(a.rounds):
        for name, sim in (order if k % 2 == 0 else order[::-1]):  # each first in every other round
            t0 = time.perf_counter()
            sim.run(a.steps)
            times[name].append(1e6 * (time.perf_counter() - t0) / (a.steps * N))
    if not np.array_equal(plain.state.x, guarded.state.x):
        raise RuntimeError("bench_guards: the guarded run's trajectory differs from the unguarded one")
    # the guards' own cost, timed alone on the final state (steadier than the difference of two
    # noisy step times): per-step check (no pair check at this step), pair check, and the
    # finite check of an unguarded run that the per-step check replaces
    from sdpd.state import all_finite
    g = guarded.guards
    g.begin(guarded)
    step = guarded.step
    guarded.step = step + 1 if (step + 1) % g.pair_period else step + 2  # not a pair-check step

    def alone(fn, n):
        fn()
        best_ = math.inf
        for _ in range(5):
            t0 = time.perf_counter()
            for _ in range(n):
                fn()
            best_ = min(best_, (time.perf_counter() - t0) / n)
        return 1e6 * best_ / N

    cost = {"check": alone(lambda: g.check(guarded), 50),
            "check_pairs": alone(lambda: g.check_pairs(guarded), 3),
            "all_finite": alone(lambda: all_finite(guarded.f, guarded.state.v), 50)}
    guarded.step = step
    cost["per_step"] = cost["check"] + cost["check_pairs"] / g.pair_period - cost["all_finite"]
    best = {k: min(v) for k, v in times.items()}
    per_round = [g / u for g, u in zip(times["guarded"], times["unguarded"])]
    res = {"date": _dt.datetime.now().isoformat(timespec="seconds"), "machine": platform.processor()
           or platform.machine(), "cpu": _cpu_name(), "threads": numba.get_num_threads(), "N": N,
           "L": a.L, "steps": a.steps, "rounds": a.rounds, "us_per_particle_step": times,
           "best": best, "ratio_best": best["guarded"] / best["unguarded"],
           "ratio_per_round": per_round, "ratio_median": statistics.median(per_round),
           "bit_identical": True, "guard_cost_us_per_particle": cost, "pair_period": g.pair_period,
           "guard_cost_fraction": cost["per_step"] / best["unguarded"]}
    print(f"DPD, N = {N}, skin 0 (cell walk), {res['threads']} thread(s), {a.rounds} rounds of "
          f"{a.steps} steps ({res['cpu']})")
    print(f"{'run':<12}{'us/particle-step (best)':>26}{'median':>10}")
    for k, v in times.items():
        print(f"{k:<12}{min(v):>26.4f}{statistics.median(v):>10.4f}")
    print(f"guarded / unguarded: {res['ratio_best']:.4f} (best rounds), {res['ratio_median']:.4f} "
          f"(median of per-round ratios; target <= 1.03); trajectories bit-identical")
    print(f"guards timed alone, us per particle: per-step check {cost['check']:.4f}, pair check "
          f"{cost['check_pairs']:.4f} (every {g.pair_period} steps), the unguarded finite check "
          f"{cost['all_finite']:.4f}; net {cost['per_step']:.4f} per particle-step = "
          f"{100 * res['guard_cost_fraction']:.2f}% of the unguarded step")
    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    path = a.out or os.path.join(HERE, "results", f"bench-guards-{stamp}.json")
    with open(path, "w") as fh:
        json.dump(res, fh, indent=1)
    print(f"-> {path}")
    return res


def _cpu_name():
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor()


if __name__ == "__main__":
    main()
