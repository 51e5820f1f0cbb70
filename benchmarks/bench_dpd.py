#!/usr/bin/env python
"""Benchmark of classical DPD on the sdpd engine side by side with LAMMPS ``pair_style dpd``
(target: <= 1/3 of LAMMPS's time per particle-step).

    python benchmarks/bench_dpd.py                 # L = 32 (N = 98,304), 1 and 2 threads/ranks
    python benchmarks/bench_dpd.py --L 20 --threads 1 --steps 100 --repeats 3
    python benchmarks/bench_dpd.py --no-lammps --skins auto,0,0.2,0.5

Case (the deck benchmarks/lammps/dpd3d.in): Groot-Warren DPD, rho = 3, r_c = 1, a = 25,
gamma = 4.5, k_B T = 1, dt = 0.04, velocity Verlet (lambda = 1/2), random start.  Both codes relax
the random start (LAMMPS ``neq`` steps, sdpd the same number), then time ``repeats`` blocks of
``steps`` steps (wall clock).  LAMMPS runs on R MPI ranks (pair dpd, newton on) at each skin of
--lammps-skins, and its fastest is compared; sdpd on T numba threads at each skin of --skins
("auto": the model's own choice, DPD.default_skin), each configuration in a fresh process
(NUMBA_NUM_THREADS).  The machine's speed drifts by tens of per cent over minutes (a shared
virtual machine), so the two codes alternate in ``--rounds`` rounds, each timing every
configuration of both.  Columns: us per particle-step (each configuration's best round, the
median of its repeats), the ratio of the fastest sdpd to the fastest LAMMPS at equal cores from
those bests, and the median over rounds of the same ratio within each round (paired: both codes
timed minutes apart).
Results: benchmarks/results/bench-dpd-<date>.json and the table on stdout.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, HERE)

import lammps_peer  # noqa: E402

DECKS = [os.path.join(REPO, "benchmarks", "lammps", "dpd3d.in")]


def sdpd_worker(L, steps, repeats, neq, skin, seed=1, cell_walk=None):
    """Runs in a fresh process: returns us per particle-step of each repeat."""
    import sdpd
    from sdpd.experiments.common import random_fluid_state
    from sdpd.models import DPD
    st = random_fluid_state((L, L, L), 3.0, 1.0, seed=seed)
    sim = sdpd.Simulation(st, DPD(a=25.0, gamma=4.5, kT=1.0, rc=1.0), sdpd.VelocityVerlet(0.04), seed=seed + 1,
                          skin=skin, cell_walk=cell_walk)
    sim.run(neq)
    per = []
    builds0 = getattr(sim.engine.nlist, "n_builds", None)
    for _ in range(repeats):
        t0 = time.perf_counter()
        sim.run(steps)
        per.append((time.perf_counter() - t0) / (steps * st.N) * 1e6)
    builds = getattr(sim.engine.nlist, "n_builds", None)
    import numba
    return {"N": st.N, "threads": numba.get_num_threads(), "skin": sim.engine.skin,
            "cell_walk": sim.engine.cell_walk,
            "us_per_particle_step": statistics.median(per), "repeats_us": per,
            "builds_per_step": (builds - builds0) / (steps * repeats) if builds is not None else None,
            "T": sim.thermo()["kT"]}


def run_sdpd(L, steps, repeats, neq, skin, threads, timeout, cell_walk=None):
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads))
    code = (f"import sys, json; sys.path.insert(0, {HERE!r}); import bench_dpd; "
            f"print('RESULT ' + json.dumps(bench_dpd.sdpd_worker({L}, {steps}, {repeats}, {neq}, {skin}, "
            f"cell_walk={cell_walk})))")
    proc = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=timeout)
    if proc.returncode != 0:
        raise RuntimeError(proc.stderr[-2000:])
    line = [x for x in proc.stdout.splitlines() if x.startswith("RESULT ")][-1]
    return json.loads(line[len("RESULT "):])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--L", type=float, default=32.0, help="box edge (N = 3 L^3); default 32 (98,304)")
    ap.add_argument("--steps", type=int, default=100, help="steps per timed repeat")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--rounds", type=int, default=3, help="alternations of the two codes (default 3)")
    ap.add_argument("--neq", type=int, default=100, help="relaxation steps before timing (both codes)")
    ap.add_argument("--threads", default="1,2", help="sdpd threads / LAMMPS ranks, comma separated")
    ap.add_argument("--skins", default="auto", help="sdpd Verlet skins to time, comma separated "
                    "('auto': the model's default)")
    ap.add_argument("--with-list", action="store_true", help="also time each sdpd skin of 0 with the "
                    "stored neighbour list instead of the cell walk (what the cell walk gains)")
    ap.add_argument("--lammps-skins", default="0.3,0.5", help="LAMMPS skins to time, comma separated")
    ap.add_argument("--lammps-venv", default=None)
    ap.add_argument("--no-lammps", action="store_true")
    ap.add_argument("--timeout", type=float, default=1800.0)
    ap.add_argument("--out", default=None)
    ap.add_argument("--against", default=None, metavar="REV",
                    help="instead of LAMMPS, time the code of git commit REV against the working tree, "
                         "alternating --rounds times (benchmarks/_commits.py)")
    a = ap.parse_args(argv)
    if a.against:
        import _commits
        _commits.compare(a.against, "dpd", [dict(L=a.L, steps=a.steps, repeats=a.repeats, neq=a.neq)],
                         [int(t) for t in a.threads.split(",")], a.rounds, a.timeout, a.out)
        return 0
    threads = [int(t) for t in a.threads.split(",")]
    skins = [None if s.strip() == "auto" else float(s) for s in a.skins.split(",")]
    lammps_skins = [float(s) for s in a.lammps_skins.split(",")]
    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    out_path = a.out or os.path.join(HERE, "results", f"bench-dpd-{stamp}.json")
    res = {"case": dict(rho=3, rc=1, a=25, gamma=4.5, kT=1, dt=0.04, L=a.L), "sdpd": [], "lammps": [],
           "loadavg_start": list(os.getloadavg()), "date": stamp}
    inst = deck = None
    if not a.no_lammps:
        inst, note = lammps_peer.find_lammps(a.lammps_venv)
        deck = next((d for d in DECKS if os.path.exists(d)), None)
        if inst is None or deck is None:
            res["lammps_note"] = note if inst is None else "deck benchmarks/lammps/dpd3d.in not found"
            print("LAMMPS:", res["lammps_note"])
            inst = None
    for rnd in range(a.rounds):
        for t in threads:
            configs = [(s, None) for s in skins] + ([(s, False) for s in skins if s in (None, 0.0)]
                                                    if a.with_list else [])
            for s, cw in configs:
                r = run_sdpd(a.L, a.steps, a.repeats, a.neq, s, t, a.timeout, cell_walk=cw)
                r["round"] = rnd
                res["sdpd"].append(r)
                print(f"round {rnd}  sdpd   threads={t} skin={s} cell_walk={r['cell_walk']}: "
                      f"{r['us_per_particle_step']:.3f} us/particle-step (N={r['N']}, T={r['T']:.4f})",
                      flush=True)
            for ls in (lammps_skins if inst is not None else []):
                r = lammps_peer.run_deck(inst, deck, t, {"L": int(a.L), "neq": a.neq, "nrun": a.steps,
                                                         "skin": ls, "nthermo": a.steps},
                                         a.repeats, timeout=a.timeout)
                r["skin"], r["round"] = ls, rnd
                res["lammps"].append(r)
                print(f"round {rnd}  LAMMPS ranks={t} skin={ls}: {r['us_per_particle_step']:.3f} "
                      f"us/particle-step (N={r['N']})", flush=True)

    def fastest(rows):
        return min(rows, key=lambda r: r["us_per_particle_step"]) if rows else None

    print("\n cores | sdpd us/p-step (best) | LAMMPS us/p-step (best) | sdpd/LAMMPS (bests) | "
          "(median of rounds) | target")
    res["summary"] = []
    for t in threads:
        best = fastest([r for r in res["sdpd"] if r["threads"] == t])
        lm = fastest([r for r in res["lammps"] if r["ranks"] == t])
        paired = []
        for rnd in range(a.rounds):
            sr = fastest([r for r in res["sdpd"] if r["threads"] == t and r["round"] == rnd])
            lr = fastest([r for r in res["lammps"] if r["ranks"] == t and r["round"] == rnd])
            if sr and lr:
                paired.append(sr["us_per_particle_step"] / lr["us_per_particle_step"])
        ratio = best["us_per_particle_step"] / lm["us_per_particle_step"] if best and lm else float("nan")
        med = statistics.median(paired) if paired else float("nan")
        res["summary"].append(dict(cores=t, sdpd_best=best["us_per_particle_step"], sdpd_skin=best["skin"],
                                   lammps_best=lm["us_per_particle_step"] if lm else None,
                                   lammps_skin=lm["skin"] if lm else None, ratio_of_bests=ratio,
                                   ratios_by_round=paired, ratio_median_of_rounds=med))
        print(f" {t:5d} | {best['us_per_particle_step']:8.3f} (skin {best['skin']}) | "
              f"{lm['us_per_particle_step'] if lm else float('nan'):8.3f} (skin {lm['skin'] if lm else '-'}) | "
              f"{ratio:6.3f} | {med:6.3f} ({', '.join(f'{q:.3f}' for q in paired)}) | <= 0.33")
    for t in threads if a.with_list else []:
        for cw in (True, False):
            b_ = fastest([r for r in res["sdpd"] if r["threads"] == t and r["cell_walk"] is cw and r["skin"] == 0])
            if b_:
                print(f" {t} cores, skin 0, {'cell walk  ' if cw else 'stored list'}: "
                      f"{b_['us_per_particle_step']:.3f} us/particle-step (best round)")
    res["loadavg_end"] = list(os.getloadavg())
    os.makedirs(os.path.dirname(out_path), exist_ok=True)
    with open(out_path, "w") as fh:
        json.dump(res, fh, indent=1)
    print(f"wrote {out_path}")


if __name__ == "__main__":
    main()
