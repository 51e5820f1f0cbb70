#!/usr/bin/env python
"""DPD kinetic temperature against the time step, sdpd and LAMMPS ``pair_style dpd`` in one run
(targets: T_kin at dt = 0.01 within 0.5% of k_BT; at dt = 0.04 no worse than LAMMPS's +2.8%).

    python benchmarks/compare_dpd_temperature.py --dts 0.01,0.04 --seeds 1-4
    python benchmarks/compare_dpd_temperature.py --dts 0.01 --seeds 1-8 --lams 0.5,0.65 --no-lammps

Protocol (both codes, tests/test_dpd.py::mean_temperature): Groot-Warren DPD, rho = 3, a = 25,
gamma = 4.5, k_BT = 1, r_c = 1, box L = 10 (N = 3000) with a random start, 5 time units of
equilibration, then k_B T_kin = sum m |v - v_cm|^2 / (3 (N - 1)) every 10 steps for 150 time
units.  Each run's mean and error come from 20 blocks of 7.5 time units (>> the ~0.5 time-unit
correlation time of T_kin); the table gives the mean of T_kin/k_BT - 1 over seeds and its
standard error sqrt(sum err_i^2)/n.  LAMMPS: fix nve (velocity Verlet, lambda = 1/2), Gaussian
pair noise, the deck benchmarks/lammps/dpd_temperature.in, one rank.  sdpd: VelocityVerlet(dt,
lam) at each --lams, uniform pair noise (as Groot & Warren; ``--distribution gaussian`` as
LAMMPS).  Results: benchmarks/results/dpd-temperature-<date>.json and the table on stdout.
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import math
import os
import sys
import tempfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import lammps_peer  # noqa: E402

DECK = os.path.join(HERE, "lammps", "dpd_temperature.in")
T_EQ, T_RUN, BLOCKS = 5.0, 150.0, 20


def _block(series):
    from sdpd.analysis.measurements import block_average
    m, e, _ = block_average(series, BLOCKS)
    return m - 1.0, e


def sdpd_run(dt, lam, seed, distribution, L=10):
    import sdpd
    from sdpd.experiments.common import random_fluid_state
    from sdpd.models import DPD
    st = random_fluid_state((L, L, L), 3.0, 1.0, seed=seed)
    model = DPD(a=25.0, gamma=4.5, kT=1.0, rc=1.0, distribution=distribution)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(dt, lam), seed=seed + 10)
    sim.run(int(round(T_EQ / dt)))
    T = []
    for _ in range(int(round(T_RUN / dt)) // 10):
        sim.run(10)
        T.append(sdpd.analysis.observables.kinetic_temperature(sim.state))
    return _block(T)


def lammps_run(inst, dt, seed, L=10):
    work = tempfile.mkdtemp(prefix="sdpd-dpd-T-")
    # the deck has no timed repeat: one `run ${nrun}` loop, whose fix writes T.dat
    lammps_peer.run_deck(inst, DECK, 1, {"L": L, "seed": seed, "dt": dt, "teq": T_EQ, "trun": T_RUN},
                         repeats=1, timeout=3600, keep_dir=work)
    data = np.loadtxt(os.path.join(work, "T.dat"), comments="#")
    return _block(data[:, 1])


def combine(runs):
    means = [m for m, _ in runs]
    err = math.sqrt(sum(e * e for _, e in runs)) / len(runs)
    return float(np.mean(means)), err, means


def _seeds(text):
    if "-" in text:
        a, b = text.split("-")
        return list(range(int(a), int(b) + 1))
    return [int(s) for s in text.split(",")]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--dts", default="0.01,0.04")
    ap.add_argument("--lams", default="0.5,0.65", help="sdpd lambdas, comma separated")
    ap.add_argument("--seeds", default="1-4", help="e.g. 1-4 or 1,5,9")
    ap.add_argument("--distribution", default="uniform", choices=("uniform", "gaussian"))
    ap.add_argument("--lammps-venv", default=None)
    ap.add_argument("--no-lammps", action="store_true")
    ap.add_argument("--no-sdpd", action="store_true", help="LAMMPS only")
    ap.add_argument("--out", default=os.path.join(HERE, "results"))
    a = ap.parse_args(argv)
    dts = [float(x) for x in a.dts.split(",")]
    lams = [float(x) for x in a.lams.split(",")]
    seeds = _seeds(a.seeds)
    inst = None
    if not a.no_lammps:
        inst, note = lammps_peer.find_lammps(a.lammps_venv)
        print("LAMMPS:", note)
    rows = []
    for dt in dts:
        for lam in ([] if a.no_sdpd else lams):
            m, e, runs = combine([sdpd_run(dt, lam, s, a.distribution) for s in seeds])
            rows.append(dict(code="sdpd", dt=dt, lam=lam, noise=a.distribution, bias=m, err=e, runs=runs))
            print(f"sdpd   dt={dt:<5} lambda={lam:<4}: T/kT - 1 = {m:+.5f} +- {e:.5f}", flush=True)
        if inst is not None:
            m, e, runs = combine([lammps_run(inst, dt, s) for s in seeds])
            rows.append(dict(code="lammps", dt=dt, lam=0.5, noise="gaussian", bias=m, err=e, runs=runs))
            print(f"LAMMPS dt={dt:<5} lambda=0.5 : T/kT - 1 = {m:+.5f} +- {e:.5f}", flush=True)
    print(f"\nT_kin/k_BT - 1, {len(seeds)} seeds each (L = 10, N = 3000, {T_RUN:g} time units per run)")
    print(f"{'code':8}{'dt':>7}{'lambda':>8}{'noise':>10}{'T/kT - 1':>12}{'+-':>10}")
    for r in rows:
        print(f"{r['code']:8}{r['dt']:>7g}{r['lam']:>8g}{r['noise']:>10}{r['bias']:>+12.5f}{r['err']:>10.5f}")
    os.makedirs(a.out, exist_ok=True)
    path = os.path.join(a.out, f"dpd-temperature-{_dt.date.today().isoformat()}.json")
    with open(path, "w") as fh:
        json.dump({"seeds": seeds, "t_eq": T_EQ, "t_run": T_RUN, "blocks": BLOCKS, "rows": rows}, fh, indent=1)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
