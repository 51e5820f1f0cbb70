"""Brownian motion of a free colloid in the thermal SDPD fluid (docs/colloids.md, "Brownian
motion"): equipartition of the body's translation and rotation, and its translational and
rotational diffusion against Stokes-Einstein with the periodic-box correction.

    python benchmarks/colloid_brownian.py                    # 3D sphere a = 3 in L = 16, two seeds, t = 2,000 each
    python benchmarks/colloid_brownian.py --quick            # 2D disc, equipartition only
    python benchmarks/colloid_brownian.py --seeds 3 --time 8000 --trajectories s3.npz   # one long seed
    python benchmarks/colloid_brownian.py --combine s1.npz s3.npz --out FILE.json    # analyse runs together
    python benchmarks/colloid_brownian.py --report FILE      # the table of a saved analysis

One free rigid body (sdpd.boundaries.bodies.RigidSpheres, the central-force viscous form, which
turns a body at the right rate) at the centre of a periodic box of the thermal fluid, at rest on
average (the total momentum is zero), lattice units: Delta = 1, rho0 = 1, m = 1, Tait c0 = 10,
gamma 7, dt = 0.02, kT = 0.1 (thermal velocity 0.32, Mach 0.03):

    3D: sphere a = 3 (114 sites, M = 114) in L = 16, Lucy rc = 2.5, eta = 1
    2D: disc a = 3 (29 sites) in L = 16, Lucy rc = 3, eta = 1.25

The first ``--equilibrate`` time units are dropped (the lattice disorders and the body takes
the fluid's temperature).  Then every ``--stride`` steps the body's centre (unwrapped),
velocity, orientation and angular velocity are recorded.

Equipartition.  With the total momentum P = 0 conserved, the body's velocity is that of one
mass M among M_tot, so M <V_x^2> = kT (1 - M/M_tot) per component; the rotation has no such
constraint, I <omega^2> = kT per rotational degree of freedom.  The fluid's kinetic
temperature (thermo ``T_kin``) is reported beside them: the time step's own error is shared.

Translational diffusion (3D).  D from the slope of the mean-squared displacement between lags
t1 and t2 (after the velocity has decorrelated and before the statistics thin out),
D = [MSD(t2) - MSD(t1)] / (6 (t2 - t1)), against

    D_L = kT/(6 pi eta R_h) - 2.837297 kT/(6 pi eta L)      (Duenweg & Kremer 1993; Yeh & Hummer 2004)

with R_h the hydrodynamic radius of the same cut held fixed in the same box and the same thermal
fluid (colloid_drag.py --viscous central --eta 1 --kT 0.1 --runs 3:16:0.25: R_h = 0.975 a;
1.006 a in the ordered fluid at kT = 0; ``--rh``) and eta the
fluid's viscosity: ``--eta-eff`` eta (default 1: the transverse-wave measurement of vacf.py in
the same thermal fluid gives nu = 1.01).  Rotational diffusion from the
body-axis correlation <u(t) . u(0)> = exp(-2 D_r t), against D_r = kT/(8 pi eta R_h^3).  Both
also from Green-Kubo integrals of the velocity (to t = 40) and angular-velocity (to t = 10)
autocorrelations; the body's VACF against Hinch's (sdpd.analysis.correlations.sphere_vacf).
Errors: the scatter of the estimates from independent blocks of ``--block-time`` (300) of the
trajectories, divided by the square root of their number.  The JSON keeps the per-block
estimates, so ``--combine`` pools new runs with saved results.

Writes benchmarks/results/colloid-brownian-<date>.json and prints a table.  One numba thread per
run; the seeds run one after another.
"""
from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import time

import numba
import numpy as np

import sdpd
from sdpd.analysis.colloids import (axis_correlation, body_axes,
                                    mean_squared_displacement, rotational_diffusion,
                                    stokes_einstein_periodic)
from sdpd.analysis.correlations import autocorrelation_of_series, sphere_vacf, vacf_tail, vacf_tail_periodic
from sdpd.boundaries.bodies import RigidSpheres

HERE = os.path.dirname(os.path.abspath(__file__))

SETUPS = {
    "3D": dict(lattice="sc", L=16, a=3.0, rc=2.5, eta=1.0, site=0.5),
    "2D": dict(lattice="square", L=16, a=3.0, rc=3.0, eta=1.25, site=0.25),
}
KT, DT, C0 = 0.1, 0.02, 10.0
GK_T, GK_T_ROT, VACF_T = 40.0, 10.0, 20.0  # Green-Kubo limits and the VACF's last lag [time]


def brownian_run(dim, L, seed, t_equilibrate, t_run, stride, say=print):
    """One free body in the thermal fluid.  Returns a dict of arrays sampled every ``stride``
    steps after ``t_equilibrate``: t, R (n, 3) unwrapped, V (n, 3), q (n, 4), omega (n, 3), and
    the scalars M, I (3 principal moments), M_tot, T_kin (mean fluid kinetic temperature)."""
    s = dict(SETUPS[dim], L=L)
    D = 2 if dim == "2D" else 3
    st = sdpd.fluid_state(s["lattice"], L, spacing=1.0, rho0=1.0, kT=KT, seed=seed)
    c = [0.5 * L + s["site"]] * D  # sites at k + 1/4: 2D a site, 3D a quarter spacing off one
    bodies = RigidSpheres(st.box, [c], s["a"])
    st = bodies.carve(st)
    st.v[st.type != 0] = 0.0
    fl = st.type == 0
    st.v[fl] -= st.v[fl].mean(0)  # total momentum zero (the body starts at rest)
    model = sdpd.WallCentralSDPD(sdpd.LucyKernel(rc=s["rc"], dim=D), sdpd.TaitEOS(1.0, C0, 7.0),
                                 s["eta"], KT, bodies)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(dt=DT), seed=seed)
    bodies.attach(sim)
    sim.run(int(round(t_equilibrate / DT)))
    n = int(round(t_run / DT)) // stride
    rec = {k: np.zeros((n, w)) for k, w in (("R", 3), ("V", 3), ("q", 4), ("omega", 3))}
    tkin = np.zeros(n)
    t0 = time.perf_counter()
    for i in range(n):
        sim.run(stride)
        rec["R"][i], rec["V"][i], rec["q"][i] = bodies.R[0], bodies.V[0], bodies.q[0]
        rec["omega"][i] = bodies.angular_velocity()[0]
        v = sim.state.v[sim.state.type == 0]
        tkin[i] = float(np.mean(v[:, :D] ** 2))  # m = 1
        if (i + 1) % max(1, n // 10) == 0:
            say(f"    seed {seed}: t = {(i + 1) * stride * DT:.0f} of {t_run:.0f} ({time.perf_counter() - t0:.0f} s)")
    rec["t"] = np.arange(1, n + 1) * stride * DT
    rec.update(M=float(bodies.M[0]), I=bodies.inertia[0].tolist(), M_tot=float(np.sum(sim.state.mass)),
               T_kin=float(tkin.mean()), N=int(sim.state.N))
    return rec


def block_estimates(dim, run, stride, t1, t2, block_time):
    """Per block of ``block_time`` of one run: the equipartition ratios and (3D) the estimates of
    D and D_r and the body's VACF.  Blocks of equal length are equivalent samples, so the blocks
    of any number of runs (or of saved results) can be pooled."""
    D = 2 if dim == "2D" else 3
    M, M_tot, I = run["M"], run["M_tot"], np.array(run["I"])
    rot = [2] if D == 2 else [0, 1, 2]
    dts = stride * DT
    n = len(run["V"]) // int(round(block_time / dts))
    if n < 1:
        raise ValueError(f"colloid_brownian: a run of {len(run['V']) * dts:g} is shorter than one block ({block_time:g})")
    out = {k: [] for k in ("trans", "rot", "D", "D_r", "D_gk", "D_r_gk", "vacf")}
    k1, k2 = int(round(t1 / dts)), int(round(t2 / dts))
    n_gk, n_gkr, n_vacf = int(round(GK_T / dts)), int(round(GK_T_ROT / dts)), int(round(VACF_T / dts))
    m = int(round(block_time / dts))
    for j in range(n):
        sl = slice(j * m, (j + 1) * m)
        V, W = run["V"][sl, :D], run["omega"][sl]
        out["trans"].append(float(np.mean(M * V ** 2) / (KT * (1 - M / M_tot))))
        out["rot"].append(float(np.mean(I[rot] * W[:, rot] ** 2) / KT))
        if D != 3:
            continue
        m1, m2 = mean_squared_displacement(run["R"][sl], [k1, k2])
        out["D"].append(float((m2 - m1) / (6 * (t2 - t1))))
        c1, c2 = axis_correlation(body_axes(run["q"][sl]), [k1, k2])
        out["D_r"].append(math.log(c1 / c2) / (2 * (t2 - t1)))
        c = autocorrelation_of_series(V, max(n_gk, n_vacf))
        out["D_gk"].append(_trapezoid(c[: n_gk + 1], dts))
        out["vacf"].append(c[: n_vacf + 1].tolist())
        out["D_r_gk"].append(_trapezoid(autocorrelation_of_series(W, n_gkr), dts))
    return out


def summarise(dim, meta, blocks, rh_over_a, eta_eff):
    """Means and standard errors over the pooled blocks, against the predictions."""
    s = SETUPS[dim]
    M = meta["M"]

    def mean_err(x):
        x = np.asarray(x, dtype=float)
        return [float(x.mean(0)), float(x.std(0, ddof=1) / math.sqrt(len(x)))]

    out = dict(meta, dim=dim, L=s["L"], a=s["a"], blocks=len(blocks["trans"]),
               translation_kT=mean_err(blocks["trans"]), rotation_kT=mean_err(blocks["rot"]))
    if dim != "3D":
        return out
    L, a = s["L"], s["a"]
    eta = s["eta"] * eta_eff
    Rh = rh_over_a * a
    D_L = stokes_einstein_periodic(KT, eta, Rh, L)
    Dr = rotational_diffusion(KT, eta, Rh)
    vacf = np.array(blocks["vacf"])
    tv = np.arange(vacf.shape[1]) * meta["stride"] * DT
    hinch = sphere_vacf(tv[1:], KT, M, Rh, eta, 1.0)
    box = hinch - (vacf_tail(tv[1:], KT, 1.0, eta, 3) - vacf_tail_periodic(tv[1:], KT, 1.0, eta, [L] * 3))
    out.update(R_h=Rh, eta=eta, D=mean_err(blocks["D"]), D_inf=KT / (6 * math.pi * eta * Rh), D_L=D_L,
               D_green_kubo=mean_err(blocks["D_gk"]), green_kubo_t=GK_T,
               D_r=mean_err(blocks["D_r"]), D_r_green_kubo=mean_err(blocks["D_r_gk"]), green_kubo_t_rot=GK_T_ROT,
               D_r_theory=Dr, vacf_t=tv.tolist(), vacf_M_over_kT=(vacf.mean(0) * M / KT).tolist(),
               vacf_err=(vacf.std(0, ddof=1) / math.sqrt(len(vacf)) * M / KT).tolist(),
               hinch_M_over_kT=[float("nan")] + (hinch * M / KT).tolist(),
               hinch_box_M_over_kT=[float("nan")] + (box * M / KT).tolist())
    return out


def _trapezoid(c, h):
    return float(h * (c.sum() - 0.5 * (c[0] + c[-1])))


def report(res):
    print(f"{res['dim']}: a = {res['a']} in L = {res['L']}, seeds {res['seeds']}, t = {res['time']:g} in {res['blocks']} blocks")
    print(f"  fluid T_kin/T                 {res['T_kin_fluid']:.4f}")
    print(f"  M <V^2>/(kT (1 - M/M_tot))    {res['translation_kT'][0]:.4f} +- {res['translation_kT'][1]:.4f}")
    print(f"  I <omega^2>/kT                {res['rotation_kT'][0]:.4f} +- {res['rotation_kT'][1]:.4f}")
    if "D" in res:
        DL, Dr = res["D_L"], res["D_r_theory"]
        print(f"  D_L = {DL:.3e}, D_r = kT/(8 pi eta R_h^3) = {Dr:.3e}  (R_h = {res['R_h']:.3f}, eta = {res['eta']:.3f})")
        for name, (v, e), ref in (
                (f"D   MSD, lags {res['lags'][0]:g}-{res['lags'][1]:g}", res["D"], DL),
                (f"D   Green-Kubo to t = {res['green_kubo_t']:g}", res["D_green_kubo"], DL),
                (f"D_r axes, lags {res['lags'][0]:g}-{res['lags'][1]:g}", res["D_r"], Dr),
                (f"D_r Green-Kubo to t = {res['green_kubo_t_rot']:g}", res["D_r_green_kubo"], Dr)):
            print(f"  {name:30s} {v:.3e} +- {e:.1e}   ratio {v / ref:.3f} +- {e / ref:.3f}")
        print("  body VACF C(t) M/kT:      t   measured          Hinch   Hinch, box tail")
        tv = np.array(res["vacf_t"])
        for ti in (0.0, 0.2, 0.4, 0.6, 1, 1.5, 2, 3, 4, 6, 8, 10):
            i = int(round(ti / (tv[1] - tv[0])))
            print(f"                         {tv[i]:5.1f}   {res['vacf_M_over_kT'][i]:.4f} +- {res['vacf_err'][i]:.4f}"
                  f"   {res['hinch_M_over_kT'][i]:.4f}   {res['hinch_box_M_over_kT'][i]:.4f}")


def _runs_from_npz(path):
    z = np.load(path)
    dim, stride = str(z["dim"]), int(z["stride"])
    runs = [{k: (z[f"{k}_{i}"] if z[f"{k}_{i}"].ndim else z[f"{k}_{i}"].item())
             for k in ("t", "R", "V", "q", "omega", "M", "I", "M_tot", "T_kin", "N")}
            for i in range(len(z["seeds"]))]
    return dim, int(z["L"]), stride, [int(x) for x in z["seeds"]], runs


def _pool(parts):
    """Concatenate the per-block lists of several analyses."""
    out = {k: [] for k in parts[0]}
    for p in parts:
        for k, v in p.items():
            out[k] += v
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="2D, equipartition, t = 400")
    ap.add_argument("--dim", choices=("2D", "3D"), default=None)
    ap.add_argument("--L", type=int, default=None)
    ap.add_argument("--seeds", type=int, nargs="+", default=None)
    ap.add_argument("--time", type=float, default=None, help="time recorded per seed")
    ap.add_argument("--equilibrate", type=float, default=50.0)
    ap.add_argument("--stride", type=int, default=10)
    ap.add_argument("--lags", type=float, nargs=2, default=(20.0, 60.0), help="t1 t2 of the slopes")
    ap.add_argument("--block-time", type=float, default=None,
                    help="length of the independent blocks of the errors (default 300; 80 with --quick)")
    ap.add_argument("--rh", type=float, default=0.975,
                    help="R_h/a from colloid_drag.py: the same cut in the same thermal fluid "
                         "(--viscous central --eta 1 --kT 0.1 --runs 3:16:0.25); 1.006 in the ordered fluid")
    ap.add_argument("--eta-eff", type=float, default=1.0, help="eta_eff/eta of the fluid")
    ap.add_argument("--report", metavar="JSON")
    ap.add_argument("--combine", metavar="FILE", nargs="+",
                    help="pool saved trajectories (.npz) and saved results (.json, their blocks)")
    ap.add_argument("--out", default=None)
    ap.add_argument("--trajectories", metavar="NPZ", help="also save the sampled trajectories")
    args = ap.parse_args()
    if args.report:
        with open(args.report) as f:
            report(json.load(f)["result"])
        return
    block_time = args.block_time or (80.0 if args.quick else 300.0)
    parts, metas = [], []
    if args.combine:
        for path in args.combine:
            if path.endswith(".json"):
                with open(path) as f:
                    saved = json.load(f)
                dim, meta = saved["result"]["dim"], saved["meta"]
                SETUPS[dim]["L"] = saved["result"]["L"]
                parts.append(saved["blocks"])
                metas.append(meta)
            else:
                dim, L, stride, seeds, runs = _runs_from_npz(path)
                SETUPS[dim]["L"] = L
                for seed, r in zip(seeds, runs):
                    parts.append(block_estimates(dim, r, stride, *args.lags, block_time))
                    metas.append(dict(M=r["M"], M_tot=r["M_tot"], N=r["N"], T_kin_fluid=r["T_kin"] / KT,
                                      stride=stride, seeds=[seed], time=len(r["V"]) * stride * DT))
    else:
        numba.set_num_threads(1)
        dim = args.dim or ("2D" if args.quick else "3D")
        L = args.L or SETUPS[dim]["L"]
        SETUPS[dim]["L"] = L
        seeds = args.seeds or ([1] if args.quick else [1, 2])
        t_run = args.time or (400.0 if args.quick else 2000.0)
        runs = []
        for seed in seeds:
            t0 = time.perf_counter()
            r = brownian_run(dim, L, seed, args.equilibrate, t_run, args.stride)
            print(f"  seed {seed}: {time.perf_counter() - t0:.0f} s")
            runs.append(r)
            parts.append(block_estimates(dim, r, args.stride, *args.lags, block_time))
            metas.append(dict(M=r["M"], M_tot=r["M_tot"], N=r["N"], T_kin_fluid=r["T_kin"] / KT,
                              stride=args.stride, seeds=[seed], time=t_run))
    meta = dict(M=metas[0]["M"], M_tot=metas[0]["M_tot"], N=metas[0]["N"], stride=metas[0]["stride"],
                T_kin_fluid=float(np.average([m["T_kin_fluid"] for m in metas], weights=[m["time"] for m in metas])),
                seeds=sorted(sum((m["seeds"] for m in metas), [])), time=float(sum(m["time"] for m in metas)),
                kT=KT, dt=DT, lags=list(args.lags), block_time=block_time)
    blocks = _pool(parts)
    res = summarise(dim, meta, blocks, args.rh, args.eta_eff)
    report(res)
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    path = args.out or os.path.join(HERE, "results", f"colloid-brownian-{stamp}.json")
    with open(path, "w") as f:
        json.dump({"date": stamp, "machine": os.uname().nodename, "combined": args.combine, "meta": meta,
                   "result": res, "blocks": blocks}, f)
    print(f"wrote {path}")
    if args.trajectories and not args.combine:
        np.savez_compressed(args.trajectories, dim=dim, L=L, stride=args.stride, seeds=seeds,
                            **{f"{k}_{i}": r[k] for i, r in enumerate(runs) for k in r})
        print(f"wrote {args.trajectories}")


if __name__ == "__main__":
    main()
