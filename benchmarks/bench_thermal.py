"""Cost of non-isothermal SDPD against isothermal SDPD and DPD on the same particles.

Every model runs on the same 3D system (simple cubic start, Delta = 1, rho0 = 1, N = n^3, Lucy
rc = 3 Delta, ~53 pairs per particle within rc, noise on), in a fresh process per model and
thread count, timed after warm-up over ``--steps`` steps, median of ``--repeats``.  Reported:
microseconds per particle-step, nanoseconds per pair-step (pairs within rc), and the ratios
that matter:

* energy form / isothermal SDPD per particle-step (target <= 1.5);
* review Table 1 (Sec. 9): SDPD's per-pair force cost within 2x of the simplest form, DPD (here
  Groot-Warren DPD with the same rc on the same pairs, so the ratio is per pair; DPD has no
  density pass).

    python benchmarks/bench_thermal.py [--n 30] [--threads 1 2] [--steps 100] [--repeats 3]

Writes benchmarks/results/thermal-<date>.json and prints a table.
"""
from __future__ import annotations

import argparse
import datetime
import json
import os
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
MODELS = ("isothermal", "thermal_energy", "thermal_entropy", "dpd")


def build(sdpd, model, n, seed=1):
    kT = 0.01
    st = sdpd.fluid_state("sc", n, spacing=1.0, rho0=1.0, kT=kT, seed=seed)
    kernel = sdpd.LucyKernel(rc=3.0, dim=3)
    if model == "isothermal":
        m = sdpd.IsothermalSDPD(kernel, sdpd.TaitEOS(rho0=1.0, c0=10.0), eta=1.0, kT=kT)
        integ = sdpd.VelocityVerlet(dt=0.01)
    elif model.startswith("thermal"):
        rel = sdpd.TaitThermalParticle(sdpd.TaitEOS(rho0=1.0, c0=10.0), cv=100.0, T_ref=kT)
        m = sdpd.ThermalSDPD(kernel, rel, eta=1.0, kappa=1.0, form=model.split("_")[1],
                             initial_temperature=kT)
        integ = sdpd.ThermalSplitting(dt=0.01)
    elif model == "dpd":
        from sdpd.models import DPD
        m = DPD(kT=kT, rc=3.0, dim=3, a=0.5, gamma=4.5)
        integ = sdpd.VelocityVerlet(dt=0.01)
    else:
        raise ValueError(model)
    # the same Verlet skin (the engine default for rc = 3, 0.05 rc) for every model
    return sdpd.Simulation(st, m, integ, seed=seed, skin=0.15, dt_policy="ignore")


def pairs_within(sim, rc):
    """Distinct pairs closer than rc, from the Verlet half list (CSR with one scratch slot per
    particle: the partners of i are neighbors[start[i]:start[i+1]-1])."""
    import numpy as np
    st, nl = sim.state, sim.engine.nlist
    counts = np.diff(nl.start) - 1
    keep = np.ones(nl.start[-1], bool)
    keep[nl.start[1:] - 1] = False
    i = np.repeat(np.arange(st.N), counts)
    j = nl.neighbors[: nl.start[-1]][keep]
    d = st.x[i] - st.x[j]
    d -= st.box.L * np.rint(d / st.box.L)
    return int(np.count_nonzero((d * d).sum(1) < rc * rc))


def worker(p):
    import numba
    import sdpd
    tiny = build(sdpd, p["model"], 12)  # compile / load the passes first
    tiny.run(3)
    sim = build(sdpd, p["model"], p["n"])
    sim.run(p["warmup"])
    per = []
    for _ in range(p["repeats"]):
        t0 = time.perf_counter()
        sim.run(p["steps"])
        per.append((time.perf_counter() - t0) / (p["steps"] * sim.state.N) * 1e6)
    pairs = pairs_within(sim, 3.0) / sim.state.N
    return {"model": p["model"], "threads": numba.get_num_threads(), "N": sim.state.N,
            "us_per_particle_step": statistics.median(per), "all": per, "pairs_per_particle": pairs,
            "ns_per_pair_step": statistics.median(per) * 1e3 / pairs}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=30)
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--warmup", type=int, default=20)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--worker", help=argparse.SUPPRESS)
    a = ap.parse_args()
    if a.worker:
        print(json.dumps(worker(json.loads(a.worker))))
        return
    rows = []
    for threads in a.threads:
        for model in MODELS:
            p = dict(model=model, n=a.n, steps=a.steps, warmup=a.warmup, repeats=a.repeats)
            env = dict(os.environ, NUMBA_NUM_THREADS=str(threads))
            out = subprocess.run([sys.executable, __file__, "--worker", json.dumps(p)], env=env,
                                 capture_output=True, text=True, check=True)
            rows.append(json.loads(out.stdout.strip().splitlines()[-1]))
            r = rows[-1]
            print(f"  {model:16s} threads={threads}: {r['us_per_particle_step']:.3f} us/particle-step, "
                  f"{r['ns_per_pair_step']:.2f} ns/pair-step", flush=True)
    print()
    print(f"N = {rows[0]['N']}, {rows[0]['pairs_per_particle']:.1f} pairs per particle within rc = 3 Delta")
    print(f"{'model':16s} {'threads':>7s} {'us/particle-step':>17s} {'ns/pair-step':>13s} "
          f"{'/ isothermal':>12s} {'/ DPD':>7s}")
    summary = {}
    for threads in a.threads:
        by = {r["model"]: r for r in rows if r["threads"] == threads}
        iso, dpd = by["isothermal"]["us_per_particle_step"], by["dpd"]["us_per_particle_step"]
        for model in MODELS:
            u = by[model]["us_per_particle_step"]
            print(f"{model:16s} {threads:7d} {u:17.3f} {by[model]['ns_per_pair_step']:13.2f} "
                  f"{u / iso:12.2f} {u / dpd:7.2f}")
        summary[threads] = {"energy_over_isothermal": by["thermal_energy"]["us_per_particle_step"] / iso,
                            "entropy_over_isothermal": by["thermal_entropy"]["us_per_particle_step"] / iso,
                            "isothermal_over_dpd_per_pair": iso / dpd,
                            "energy_over_dpd_per_pair": by["thermal_energy"]["us_per_particle_step"] / dpd}
    print()
    for threads, s in summary.items():
        print(f"threads={threads}: energy form / isothermal = {s['energy_over_isothermal']:.2f} (target <= 1.5); "
              f"isothermal SDPD / DPD per pair = {s['isothermal_over_dpd_per_pair']:.2f}, energy-form SDPD / DPD "
              f"per pair = {s['energy_over_dpd_per_pair']:.2f} (review Table 1: < 2)")
    os.makedirs(os.path.join(HERE, "results"), exist_ok=True)
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    path = os.path.join(HERE, "results", f"thermal-{stamp}.json")
    with open(path, "w") as fh:
        json.dump({"args": vars(a), "rows": rows, "summary": summary,
                   "load_average": os.getloadavg()}, fh, indent=1)
    print("wrote", path)


if __name__ == "__main__":
    main()
