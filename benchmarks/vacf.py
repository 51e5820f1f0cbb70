"""Velocity autocorrelation of a tagged fluid particle and its long-time tail (docs/colloids.md,
"Velocity autocorrelation"), against the transverse-mode sum of the periodic box.

    python benchmarks/vacf.py                   # 3D, L = 20 (N = 8,000), t = 400 recorded
    python benchmarks/vacf.py --quick           # 3D, L = 12, t = 100
    python benchmarks/vacf.py --L 24 --time 800

The thermal fluid of colloid_brownian.py (Delta = 1, rho0 = 1, m = 1, Lucy rc = 2.5, Tait c0 = 10,
gamma 7, eta = 1, the central-force form, kT = 0.1, dt = 0.02), from the simple cubic lattice,
equilibrated for t = 50.  Then

1. the VACF C(t) = <v(t) . v(0)>/3 of all particles (sdpd.analysis.correlations.VACFRecorder,
   every 5 steps, lags to t = 10, errors from blocks of 50 time units) and their mean-squared
   displacement (sdpd.analysis.transport.MSDRecorder) for D_s;
2. the kinematic viscosity of the same fluid from the decay of an imposed transverse wave of
   the box's longest wavelength (sdpd.analysis.transport.measure_shear_viscosity with the
   subtraction of an unperturbed twin), since the disordered fluid's viscosity is not the
   input eta;
3. C(t) against sdpd.analysis.correlations.vacf_tail_periodic(t, kT, rho0, nu + D_s, L): no fit.

Writes benchmarks/results/vacf-<date>.json and prints a table.  One numba thread.
"""
from __future__ import annotations

import argparse
import datetime
import json
import os
import time

import numba
import numpy as np

import sdpd
from sdpd.analysis.correlations import VACFRecorder, vacf_tail, vacf_tail_periodic
from sdpd.analysis.transport import MSDRecorder, measure_shear_viscosity, self_diffusion_from_msd

HERE = os.path.dirname(os.path.abspath(__file__))
KT, DT, ETA, RC = 0.1, 0.02, 1.0, 2.5


def run(L, t_run, seed=1, t_equilibrate=50.0, stride=5, max_lag=100, say=print):
    st = sdpd.fluid_state("sc", L, spacing=1.0, rho0=1.0, kT=KT, seed=seed)
    model = sdpd.CentralSDPD(sdpd.LucyKernel(rc=RC, dim=3), sdpd.TaitEOS(1.0, 10.0, 7.0), ETA, KT)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(dt=DT), seed=seed)
    sim.run(int(round(t_equilibrate / DT)))
    vacf = VACFRecorder(stride, max_lag, block=int(round(50.0 / (stride * DT))))
    msd = MSDRecorder(stride * 10)
    sim.loggers += [vacf, msd]
    t0 = time.perf_counter()
    steps = int(round(t_run / DT))
    for k in range(10):
        sim.run(steps // 10)
        say(f"    t = {(k + 1) * t_run / 10:.0f} of {t_run:.0f} ({time.perf_counter() - t0:.0f} s)")
    sim.loggers.remove(vacf)
    sim.loggers.remove(msd)
    t, C, err = vacf.result()
    tm, m = msd.arrays()
    Ds = self_diffusion_from_msd(tm, m, 3, t_min=5.0)
    Ds = float(Ds[0] if isinstance(Ds, tuple) else Ds)
    # one and a half decay times of the longest transverse wave: the twins stay correlated
    visc = measure_shear_viscosity(sim, U=0.05, t_end=1.5 * L * L / (4 * np.pi ** 2 * ETA), kT=KT, subtract=True)
    return dict(t=t.tolist(), C=C.tolist(), err=err.tolist(), D_s=Ds, nu=float(visc["nu"]),
                nu_err=float(visc["nu_fit_err"]), N=int(sim.state.N), L=L)


def report(r):
    L = r["L"]
    t, C, err = (np.array(r[k]) for k in ("t", "C", "err"))
    s = r["nu"] + r["D_s"]
    print(f"3D L = {L} (N = {r['N']}), kT = {KT}: C(0) m/kT = {C[0] / KT:.4f}, D_s = {r['D_s']:.4f}, "
          f"nu (transverse wave) = {r['nu']:.4f} +- {r['nu_err']:.4f} (input {ETA})")
    print("      t     C(t)/C(0)      +-    box mode sum    C / sum   infinite-fluid tail")
    for ti in (0.5, 1, 1.5, 2, 3, 4, 5, 6, 8, 10):
        i = int(round(ti / (t[1] - t[0])))
        if i >= len(t):
            continue
        p = vacf_tail_periodic(t[i], KT, 1.0, s, [L] * 3)[0]
        print(f"  {t[i]:5.1f}   {C[i] / C[0]: .4e}  {err[i] / C[0]:.1e}   {p / C[0]: .4e}   "
              f"{C[i] / p:6.3f}   {vacf_tail(t[i], KT, 1.0, s, 3) / C[0]: .4e}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--L", type=int, default=None)
    ap.add_argument("--time", type=float, default=None)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--report", metavar="JSON")
    ap.add_argument("--out", default=None)
    args = ap.parse_args()
    if args.report:
        with open(args.report) as f:
            report(json.load(f)["result"])
        return
    numba.set_num_threads(1)
    L = args.L or (12 if args.quick else 20)
    t_run = args.time or (100.0 if args.quick else 400.0)
    res = run(L, t_run, seed=args.seed)
    res.update(time=t_run, kT=KT, dt=DT, eta=ETA, rc=RC, seed=args.seed)
    report(res)
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    path = args.out or os.path.join(HERE, "results", f"vacf-{stamp}.json")
    with open(path, "w") as f:
        json.dump({"date": stamp, "machine": os.uname().nodename, "command": "python benchmarks/vacf.py",
                   "result": res}, f)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
