"""Rouse against Zimm: the relaxation of a chain's Rouse modes without and with hydrodynamics
(docs/polymers.md, "Dynamics").

    python benchmarks/polymer_dynamics.py --solvent 32 --time 1500 --out s32.npz    # chains in the SDPD solvent
    python benchmarks/polymer_dynamics.py --bath 32 --time 4000 --out b32.npz       # the same chains, Langevin bath
    python benchmarks/polymer_dynamics.py --analyse s32.npz b32.npz [s16.npz ...]   # the table and the JSON

Both runs use the same FENE springs (k = 3 kT/Delta^2, R0 = 3 Delta), kT = 1, beads of mass 1:

* ``--solvent N``: 128 / N chains of N beads grown over a 20^3 (``--box``) simple-cubic SDPD solvent (the
  beads are SDPD particles: Wendland C4, rc = 2.5, Tait c0 = 10, eta = 1, dt = 0.01).  The
  solvent carries the hydrodynamic interaction and the SDPD pressure the excluded volume.
* ``--bath N``: 128 / N chains of N beads in an empty box with a Langevin bath (``--gamma`` 5,
  dt = 0.01): no hydrodynamics and no excluded volume, the free-draining Rouse chain.  The
  friction keeps every mode with N/p >= 4 overdamped (zeta^2 > 4 m k_eff lambda_p, k_eff =
  3 kT/<b^2> = 3.6): the integral-time estimate assumes a monotonic decay.

Every ``--stride`` steps the Rouse modes X_p (p = 1 ... N/4), the chains' centres of mass
(unwrapped) and R_g^2, R_e^2 are recorded; the first ``--equilibrate`` time units are dropped.

The analysis gives, per run, tau_p from the integral of each mode's autocorrelation
(sdpd.analysis.polymers.integral_time; independent of the bead mass), and the exponent x of
tau_p = A (N/p)^x by least squares over the modes with N/p >= 4, the error by the jackknife over
the chains (each chain's modes are independent of the others' in the bath; in the solvent the
hydrodynamic coupling of dilute chains is weak).  Theory: Rouse x = 1 + 2 nu, Zimm x = 3 nu, with
nu = 0.5 (ideal chain: the bath) or the Flory exponent of the measured R_g (the solvent).  The
Zimm prefactor: tau_1 kT / (eta R_e^3) against 1/sqrt(3 pi) = 0.326 for the Gaussian chain with
pre-averaged hydrodynamic interaction (Doi & Edwards 1986, Sec. 4.2, with R_e^2 = N b^2),
without a periodic-box correction (R_e/L is reported).  Writes
benchmarks/results/polymer-dynamics-<date>.json.  One numba thread per run.
"""
from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import sys
import time

import numpy as np

import sdpd
from sdpd.analysis import polymers as P
from sdpd.builders import random_walk_chains, solvent_chains
from sdpd.forces import BondForce, FENEBond, LangevinForce
from sdpd.models import DPD, DPDParameters

BEADS_TOTAL = 128
KT, K_SPRING, R0 = 1.0, 3.0, 3.0
ETA = 1.0


def solvent_simulation(n_beads, seed, box=20):
    st = sdpd.fluid_state("sc", (box,) * 3, spacing=1.0, rho0=1.0, kT=KT, seed=seed)
    chains = solvent_chains(st, BEADS_TOTAL // n_beads, n_beads, seed=seed)
    chains.apply(st)
    model = sdpd.IsothermalSDPD(sdpd.WendlandC4Kernel(rc=2.5, dim=3), sdpd.TaitEOS(rho0=1.0, c0=10.0),
                                eta=ETA, kT=KT)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(0.01), seed=seed,
                          forces=[BondForce(FENEBond(k=K_SPRING, r_max=R0))])
    return sim, chains


def bath_simulation(n_beads, seed, gamma=5.0):
    box = sdpd.Box((60.0, 60.0, 60.0))
    x, chains = random_walk_chains(box, BEADS_TOTAL // n_beads, n_beads, 1.0, seed=seed)
    st = sdpd.State(box, x, v=np.random.default_rng(seed).normal(size=x.shape) * math.sqrt(KT))
    chains.apply(st)
    p = DPDParameters(st.type_names)
    for a in st.type_names:
        for b in st.type_names:
            p[(a, b)] = dict(a=0.0, gamma=0.0)
    sim = sdpd.Simulation(st, DPD(p, kT=0.0, rc=3.0), sdpd.VelocityVerlet(0.01), seed=seed,
                          forces=[BondForce(FENEBond(k=K_SPRING, r_max=R0)), LangevinForce(gamma=gamma, kT=KT)])
    return sim, chains


def record(args):
    sdpd.set_num_threads(1)
    kind, n = ("solvent", args.solvent) if args.solvent else ("bath", args.bath)
    sim, chains = (solvent_simulation(n, args.seed, args.box) if kind == "solvent"
                   else bath_simulation(n, args.seed, args.gamma))
    dt = sim.integrator.dt
    t0 = time.time()
    sim.run(int(round(args.equilibrate / dt)))
    p_max = max(1, n // 4)
    modes, com, rg2, re2, b2 = [], [], [], [], []
    L = sim.state.box.L
    for _ in range(int(round(args.time / (dt * args.stride)))):
        sim.run(args.stride)
        st = sim.state
        rows = st.rows_of(chains.ids)
        R = P.chain_positions(st.x[rows], L)
        # the centre of mass followed through the periodic images: bead 0 unwrapped, the rest by bonds
        R += (st.image[rows[:, :1]] * L)
        X = P.rouse_modes(R, p_max)
        modes.append(X[:, 1:])
        com.append(X[:, 0])
        rg2.append(P.radius_of_gyration_sq(R))
        re2.append((P.end_to_end(R) ** 2).sum(-1))
        b2.append(float(np.mean(P.bond_lengths(R) ** 2)))
    np.savez(args.out, kind=kind, n_beads=n, modes=np.array(modes), com=np.array(com), rg2=np.array(rg2),
             re2=np.array(re2), b2=np.array(b2), sample_dt=dt * args.stride, seed=args.seed, wall=time.time() - t0,
             T_kin=sim.thermo()["kT"], box=float(sim.state.box.L[0]),
             gamma=args.gamma if kind == "bath" else float("nan"))
    print(f"{kind} N = {n}: {args.time} time units in {time.time() - t0:.0f} s -> {args.out}")


def _tau(modes, dt):
    """tau_p (p = 1 ...) of mode series (T, chains, P, 3) from the chain-averaged autocorrelation."""
    out = []
    for p in range(modes.shape[2]):
        guess = 50.0 / (p + 1) ** 2
        lags = min(modes.shape[0] - 1, int(8 * guess / dt) + 10)
        C = P.mode_autocorrelation(modes[:, :, p], lags)
        out.append(P.integral_time(C, dt, cutoff=0.15))
    return np.array(out)


def _exponent(n, tau):
    p = np.arange(1, tau.size + 1)
    use = n / p >= 4
    return np.polyfit(np.log(n / p[use]), np.log(tau[use]), 1)[0]


def analyse(files):
    rows = []
    for f in files:
        d = np.load(f)
        n, dt = int(d["n_beads"]), float(d["sample_dt"])
        modes = d["modes"]
        tau = _tau(modes, dt)
        x = _exponent(n, tau)
        nc = modes.shape[1]
        jack = [_exponent(n, _tau(np.delete(modes, c, axis=1), dt)) for c in range(nc)] if nc > 1 else [x]
        x_err = math.sqrt((nc - 1) / nc * np.sum((np.array(jack) - np.mean(jack)) ** 2)) if nc > 1 else float("nan")
        rg2, re2 = float(d["rg2"].mean()), float(d["re2"].mean())
        com = d["com"]
        lag = com.shape[0] // 10
        msd = float(np.mean(np.sum((com[lag:] - com[:-lag]) ** 2, axis=-1)))
        D = msd / (6 * lag * dt)
        row = {"file": os.path.basename(f), "kind": str(d["kind"]), "N": n, "chains": nc, "time": modes.shape[0] * dt,
               "tau_p": tau.tolist(), "exponent": float(x), "exponent_err": float(x_err),
               "Rg2": rg2, "Re2": re2, "D_cm": D, "T_kin": float(d["T_kin"])}
        if row["kind"] == "solvent":
            re = math.sqrt(re2)
            row["zimm_prefactor"] = float(tau[0] * KT / (ETA * re ** 3))
            box = float(d["box"])
            row["box"] = box
            row["Re_over_L"] = re / box
            row["D_cm_box_corrected"] = D + 2.837297 * KT / (6 * math.pi * ETA * box)
        else:   # the discrete Rouse chain with the spring 3 kT/<b^2> of the same mean squared bond
            k_eff = 3 * KT / float(d["b2"].mean())
            theory = P.rouse_relaxation_time(n, k_eff, float(d["gamma"]), np.arange(1, tau.size + 1))
            row.update({"gamma": float(d["gamma"]), "k_eff": k_eff, "tau_over_rouse": (tau / theory).tolist()})
        rows.append(row)
    print(f"{'run':>8} {'N':>4} {'chains':>6} {'time':>7} {'R_g^2':>7} {'R_e^2':>7} {'tau_1':>8} {'x':>12} {'D_cm':>9}")
    for r in rows:
        print(f"{r['kind']:>8} {r['N']:4d} {r['chains']:6d} {r['time']:7.0f} {r['Rg2']:7.3f} {r['Re2']:7.2f} "
              f"{r['tau_p'][0]:8.2f} {r['exponent']:6.3f}+-{r['exponent_err']:.3f} {r['D_cm']:9.5f}")
    by = {}
    for r in rows:
        by.setdefault(r["kind"], []).append(r)
    summary = {}
    for kind, rs in by.items():
        pts = [(r["N"] / p, t) for r in rs for p, t in enumerate(r["tau_p"], start=1) if r["N"] / p >= 4]
        if len(pts) >= 3:   # every run's modes together: tau_p against N/p (the scaling collapse)
            x, x_err = P.scaling_exponent([q[0] for q in pts], [q[1] for q in pts])
            summary.setdefault(kind, {}).update({"collapse_exponent": x, "collapse_exponent_err": x_err,
                                                 "collapse_points": len(pts)})
            print(f"{kind}: tau_p ~ (N/p)^x over {len(pts)} modes with N/p >= 4: x = {x:.3f} +- {x_err:.3f}")
        if len(rs) >= 2:
            Ns = np.array([r["N"] for r in rs], float)
            nu = np.polyfit(np.log(Ns), 0.5 * np.log([r["Rg2"] for r in rs]), 1)[0]
            summary.setdefault(kind, {}).update({"nu_from_Rg": float(nu), "rouse_exponent": 1 + 2 * nu,
                                                 "zimm_exponent": 3 * nu})
            if kind == "solvent":
                Dc = [r["D_cm_box_corrected"] for r in rs]
                summary[kind]["D_cm_exponent"] = float(np.polyfit(np.log(Ns), np.log(Dc), 1)[0])
            print(f"{kind}: nu from R_g = {nu:.3f}: Rouse 1 + 2 nu = {1 + 2 * nu:.3f}, Zimm 3 nu = {3 * nu:.3f}"
                  + (f"; D_cm ~ N^{summary[kind]['D_cm_exponent']:.3f} (box-corrected; -nu = {-nu:.3f})"
                     if kind == "solvent" else ""))
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results", f"polymer-dynamics-{stamp}.json")
    with open(path, "w") as fh:
        json.dump({"date": stamp, "machine": os.uname().nodename, "runs": rows, "summary": summary}, fh, indent=1)
    print(f"-> {path}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--solvent", type=int, help="chains of this many beads in the SDPD solvent")
    g.add_argument("--bath", type=int, help="chains of this many beads in the Langevin bath")
    g.add_argument("--analyse", nargs="+", metavar="NPZ", help="analyse recorded runs")
    ap.add_argument("--time", type=float, default=1500.0, help="recorded time (after --equilibrate)")
    ap.add_argument("--equilibrate", type=float, default=100.0)
    ap.add_argument("--stride", type=int, default=20, help="steps between samples")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--box", type=int, default=20, help="solvent: lattice cells per edge (Delta = 1)")
    ap.add_argument("--gamma", type=float, default=5.0, help="bath: friction rate (5: every mode with N/p >= 4 "
                    "overdamped)")
    ap.add_argument("--out", default="polymer-run.npz")
    args = ap.parse_args(argv)
    if args.analyse:
        analyse(args.analyse)
    else:
        if (args.solvent or args.bath) < 8 or BEADS_TOTAL % (args.solvent or args.bath):
            sys.exit("N must be at least 8 and divide 128")
        record(args)


if __name__ == "__main__":
    main()
