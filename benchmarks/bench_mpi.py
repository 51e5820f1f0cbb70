#!/usr/bin/env python
"""MPI domain decomposition against threads and against LAMMPS, in one run.

    python benchmarks/bench_mpi.py                 # N = 10^6 (3D SDPD case of bench_engine.py)
    python benchmarks/bench_mpi.py --n 30          # N = 27,000, a minute
    python benchmarks/bench_mpi.py --no-lammps --lammps-venv /work/lammps-venv

Rows: sdpd on 1 rank x 2 threads (the serial Simulation), sdpd on 2 ranks x 1 thread
(``sdpd.parallel.ParallelSimulation``, mpiexec next to this Python), LAMMPS on 2 ranks (its SDPD
pair style has no OpenMP variant), each in a fresh process, µs per particle-step as the median of
the timed blocks.  The parallel row also gives the ghost fraction (ghost rows / N) and the share
of each rank's time spent in the exchange; "output step +s" is what one step writing a thermo row
and a GSD frame costs beyond a plain step (serial: the virial in the pass and the writes; parallel:
the gather to rank 0, its serial virial pass on the view, the writes), and below the table by
part: the gather, rank 0's filling of the view (sort and list build), its virial pass, its writes
(thermo row and GSD frame), beside the time for every rank to write its own particles' frame to
its own GSD file at once (the parallel-writing alternative).  Results go to
benchmarks/results/mpi-<date>-<time>.json.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import lammps_peer  # noqa: E402
from bench_engine import machine_info  # noqa: E402

WORKER = os.path.join(HERE, "_mpi_worker.py")
DECK = os.path.join(HERE, "lammps", "sdpd3d.in")


def mpiexec():
    here = os.path.join(os.path.dirname(sys.executable), "mpiexec")
    exe = here if os.path.exists(here) else shutil.which("mpiexec")
    if exe is None:
        raise SystemExit("bench_mpi: no mpiexec (pip install '.[mpi]')")
    version = subprocess.run([exe, "--version"], capture_output=True, text=True).stdout
    return [exe] + (["--oversubscribe"] if "Open MPI" in version else [])


def run(cmd, threads, timeout):
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads), OMP_NUM_THREADS="1")
    p = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=timeout)
    if p.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed:\n{p.stdout[-2000:]}\n{p.stderr[-2000:]}")
    return json.loads([line for line in p.stdout.splitlines() if line.startswith("{")][-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--n", type=int, default=100, help="lattice cells per axis (N = n^3; default 100)")
    ap.add_argument("--warmup", type=int, default=2)
    ap.add_argument("--steps", type=int, default=5)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--lammps-venv", default=None)
    ap.add_argument("--no-lammps", action="store_true")
    ap.add_argument("--out", default=None)
    ap.add_argument("--timeout", type=float, default=1800.0)
    args = ap.parse_args(argv)
    p = json.dumps(dict(n=args.n, warmup=args.warmup, steps=args.steps, repeats=args.repeats))
    rows = []
    rows.append(dict(code="sdpd", layout="1 rank x 2 threads",
                     **run([sys.executable, WORKER, "serial", p], 2, args.timeout)))
    rows.append(dict(code="sdpd", layout="2 ranks x 1 thread",
                     **run([*mpiexec(), "-n", "2", sys.executable, WORKER, "parallel", p], 1, args.timeout)))
    if not args.no_lammps:
        inst, note = lammps_peer.find_lammps(args.lammps_venv)
        if inst is None:
            print(f"{note}: the LAMMPS row is left out")
        else:
            r = lammps_peer.run_deck(inst, DECK, 2, dict(n=args.n, nwarm=args.warmup, nrun=args.steps),
                                     args.repeats, timeout=args.timeout)
            rows.append(dict(code="LAMMPS", layout="2 ranks", N=args.n ** 3,
                             us_per_particle_step=r["us_per_particle_step"], raw=r))
    threaded = rows[0]["us_per_particle_step"]
    print(f"\n3D SDPD, N = {args.n ** 3:,}, {machine_info()['cpu_model']}")
    print(f"{'code':8s} {'layout':20s} {'us/particle-step':>17s} {'vs threads':>11s} {'ghosts/N':>9s} "
          f"{'exchange':>9s} {'output step +s':>15s}")
    for r in rows:
        g = r.get("ghost_fraction")
        ex = max((sum(x["exchange_fraction"].values()) for x in r.get("per_rank", [])), default=None)
        o = r.get("output_step_extra_s")
        print(f"{r['code']:8s} {r['layout']:20s} {r['us_per_particle_step']:17.3f} "
              f"{r['us_per_particle_step'] / threaded:11.3f} {'' if g is None else f'{g:9.3f}':>9s} "
              f"{'' if ex is None else f'{ex:9.3f}':>9s} "
              f"{'' if o is None else f'{o:15.3f}':>15s}")
    par = rows[1]
    if "output_parts_s" in par:
        parts = par["output_parts_s"]
        print(f"\noutput step on {par['ranks']} ranks, by part (s): " + ", ".join(f"{k} {v:.3f}" for k, v in parts.items())
              + f"; every rank writing its own particles to its own GSD file instead: {par['per_rank_write_s']:.3f}")
    out = args.out or os.path.join(HERE, "results", f"mpi-{_dt.datetime.now():%Y%m%d-%H%M%S}.json")
    with open(out, "w") as fh:
        json.dump(dict(machine=machine_info(), n=args.n, rows=rows), fh, indent=1)
    print(f"\nwritten {out}")


if __name__ == "__main__":
    main()
