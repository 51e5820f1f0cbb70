"""Shear thinning of a dilute polymer solution: the chains' viscosity and first normal-stress
coefficient against the Weissenberg number, under Lees-Edwards shear (docs/polymers.md, "Shear").

    python benchmarks/polymer_shear.py --shear-rate 0 --out eq.npz        # equilibrium: tau_p, Green-Kubo
    python benchmarks/polymer_shear.py --shear-rate 0.01 --out s1.npz     # one shear rate
    python benchmarks/polymer_shear.py --analyse eq.npz s*.npz            # the table and the JSON

The solution: 24 FENE chains of 16 beads (k = 3 kT/Delta^2, R0 = 3 Delta, as
benchmarks/polymer_dynamics.py) grown over a 16^3 simple-cubic SDPD solvent (Wendland C4, rc =
2.5, Tait c0 = 10, eta = 1, kT = 1, Delta = 1, dt = 0.01): 384 of 4,096 particles are beads,
c/c* ~ 0.25 with c* = N / (4 pi R_g^3 / 3).  Under shear the solvent starts with the linear
profile and the Lees-Edwards boundary (flow x, gradient y) keeps it.  The first
``--equilibrate`` time units are dropped (several tau_1: the start-up transient); then every
``--stride`` steps the thermo's bond-virial columns give the polymer stress

    sigma_p,xy = -Pxy_bond,   N1 = sigma_p,xx - sigma_p,yy = Pyy_bond - Pxx_bond

(docs/polymers.md, "Stress"), with the total Pxy and the chains' Rouse modes (p = 1 ... 4) and R_g^2.

Analysis.  eta_p = sigma_p,xy / gamma-dot and Psi_1 = N1 / gamma-dot^2, errors from block
averages (``--blocks``, each block many tau_1 long).  At equilibrium: tau_p from the integral of
each mode's autocorrelation, Wi = gamma-dot tau_1, and two zero-shear estimates:

* the mode sum: eta_p0 = n kT sum_p tau_p / 2, Psi_1,0 = n kT sum_p tau_p^2 / 2 (the Rouse/Zimm
  result for linear springs, G(t) = n kT sum_p exp(-2 t / tau_p); Doi & Edwards 1986, Eq. 4.158),
  the measured tau_p for p <= 4 and tau_p = tau_4 (4/p)^x beyond, x from the measured modes;
* the Zimm formula: the same sums with tau_p = tau_1^Z p^(-3/2), tau_1^Z = eta R_e^3 / (sqrt(3 pi) kT)
  (Doi & Edwards Eq. 4.163, pre-averaged hydrodynamics, Gaussian chain), no box-size correction.

(A Green-Kubo estimate from the equilibrium run's stress correlations is not attempted: over
1000 time units the running integral of the polymer-total stress cross-correlation wanders by
more than the value itself.)

n is the chain number density.  Writes benchmarks/results/polymer-shear-<date>.json.  One numba
thread per run.
"""
from __future__ import annotations

import argparse
import datetime
import json
import math
import os
import time

import numpy as np

import sdpd
from sdpd.analysis import polymers as P
from sdpd.boundaries.lees_edwards import LeesEdwards, shear_velocities
from sdpd.builders import solvent_chains
from sdpd.forces import BondForce, FENEBond

N_CHAINS, N_BEADS, BOX = 24, 16, 16
KT, ETA, DT = 1.0, 1.0, 0.01
K_SPRING, R0 = 3.0, 3.0
P_MODES = 4


def solution(shear_rate, seed):
    st = sdpd.fluid_state("sc", (BOX,) * 3, spacing=1.0, rho0=1.0, kT=KT, seed=seed)
    chains = solvent_chains(st, N_CHAINS, N_BEADS, seed=seed)
    chains.apply(st)
    model = sdpd.IsothermalSDPD(sdpd.WendlandC4Kernel(rc=2.5, dim=3), sdpd.TaitEOS(rho0=1.0, c0=10.0),
                                eta=ETA, kT=KT)
    le = None
    if shear_rate:
        shear_velocities(st, shear_rate)
        le = LeesEdwards(shear_rate)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(DT), seed=seed, lees_edwards=le,
                          forces=[BondForce(FENEBond(k=K_SPRING, r_max=R0))])
    return sim, chains


def record(args):
    sdpd.set_num_threads(1)
    sim, chains = solution(args.shear_rate, args.seed)
    t0 = time.time()
    sim.run(int(round(args.equilibrate / DT)))
    cols = ("Pxy_bond", "Pxx_bond", "Pyy_bond", "Pxy", "kT")
    series = {c: [] for c in cols}
    modes, rg2, re2 = [], [], []
    for _ in range(int(round(args.time / (DT * args.stride)))):
        sim.run(args.stride)
        th = sim.thermo()
        for c in cols:
            series[c].append(th[c])
        st = sim.state
        R = P.chain_positions(st.x[st.rows_of(chains.ids)], sim.box_vector(), st.dim)
        modes.append(P.rouse_modes(R, P_MODES)[:, 1:])
        rg2.append(P.radius_of_gyration_sq(R))
        re2.append((P.end_to_end(R) ** 2).sum(-1))
    np.savez(args.out, shear_rate=args.shear_rate, modes=np.array(modes), rg2=np.array(rg2), re2=np.array(re2),
             sample_dt=DT * args.stride, seed=args.seed, wall=time.time() - t0, volume=st.box.volume,
             n_chains=N_CHAINS, n_beads=N_BEADS, **{c: np.array(v) for c, v in series.items()})
    print(f"shear rate {args.shear_rate}: {args.time} time units in {time.time() - t0:.0f} s -> {args.out}")


def _block(x, blocks):
    """Mean of a series and its standard error from ``blocks`` contiguous block means."""
    x = np.asarray(x, dtype=float)
    b = x[: x.size // blocks * blocks].reshape(blocks, -1).mean(axis=1)
    return float(x.mean()), float(b.std(ddof=1) / math.sqrt(blocks))


def _taus(modes, dt):
    out = []
    for p in range(modes.shape[2]):
        lags = min(modes.shape[0] // 3, int(6 * 80.0 / (p + 1) ** 2 / dt) + 10)
        out.append(P.integral_time(P.mode_autocorrelation(modes[:, :, p], lags), dt, cutoff=0.15))
    return np.array(out)


def _mode_sums(tau, n_beads):
    """(sum tau_p, sum tau_p^2) over p = 1 ... N - 1, measured tau_p then the power-law tail."""
    p = np.arange(1, tau.size + 1)
    x = -np.polyfit(np.log(p), np.log(tau), 1)[0]
    tail = tau[-1] * (tau.size / np.arange(tau.size + 1, n_beads, dtype=float)) ** x
    full = np.concatenate([tau, tail])
    return float(full.sum()), float((full ** 2).sum()), float(x)


def analyse(files, blocks):
    runs = [dict(np.load(f)) | {"file": os.path.basename(f)} for f in files]
    eq = [r for r in runs if float(r["shear_rate"]) == 0.0]
    if len(eq) != 1:
        raise SystemExit("--analyse needs exactly one equilibrium run (--shear-rate 0)")
    eq = eq[0]
    dt, V = float(eq["sample_dt"]), float(eq["volume"])
    n = float(eq["n_chains"]) / V
    tau = _taus(eq["modes"], dt)
    s1, s2, x = _mode_sums(tau, int(eq["n_beads"]))
    rg2 = float(eq["rg2"].mean())
    re = math.sqrt(float(eq["re2"].mean()))
    modes0 = eq["modes"]
    tau1_z = ETA * re ** 3 / (math.sqrt(3 * math.pi) * KT)
    p = np.arange(1, int(eq["n_beads"]))
    zimm_eta = n * KT * 0.5 * float((tau1_z * p ** -1.5).sum())
    zimm_psi = n * KT * 0.5 * float(((tau1_z * p ** -1.5) ** 2).sum())
    zero = {"tau_p": tau.tolist(), "mode_exponent": x, "Rg2": rg2, "Re": re,
            "eta_p0_modes": n * KT * 0.5 * s1, "psi1_0_modes": n * KT * 0.5 * s2,
            "eta_p0_zimm": zimm_eta, "psi1_0_zimm": zimm_psi, "tau1_zimm": tau1_z,
            "chain_density": n,
            "T_kin": float(eq["kT"].mean()), "time": float(modes0.shape[0] * dt)}
    print(f"equilibrium: tau_p = {np.round(tau, 2).tolist()} (x = {x:.2f}); R_g^2 = {rg2:.3f}")
    print(f"  eta_p0: modes {zero['eta_p0_modes']:.4f}, Zimm formula {zimm_eta:.4f}; "
          f"Psi_1,0: modes {zero['psi1_0_modes']:.3f}, Zimm {zimm_psi:.3f}")
    rows = []
    for r in sorted(runs, key=lambda r: float(r["shear_rate"])):
        gd = float(r["shear_rate"])
        if gd == 0.0:
            continue
        sxy, sxy_e = _block(-r["Pxy_bond"], blocks)
        n1, n1_e = _block(r["Pyy_bond"] - r["Pxx_bond"], blocks)
        rows.append({"file": r["file"], "shear_rate": gd, "Wi": gd * tau[0], "time": float(r["Pxy"].size * r["sample_dt"]),
                     "sigma_p": sxy, "sigma_p_err": sxy_e, "eta_p": sxy / gd, "eta_p_err": sxy_e / gd,
                     "N1": n1, "N1_err": n1_e, "psi1": n1 / gd ** 2, "psi1_err": n1_e / gd ** 2,
                     "eta_p_over_eta_p0": sxy / gd / zero["eta_p0_modes"],
                     "Rg2": float(r["rg2"].mean()), "T_kin": float(r["kT"].mean()), "wall_s": float(r["wall"])})
    print(f"{'shear':>7} {'Wi':>6} {'eta_p':>16} {'eta_p/eta_p0':>12} {'Psi_1':>16} {'R_g^2':>6} {'T_kin':>6}")
    for r in rows:
        print(f"{r['shear_rate']:7.4f} {r['Wi']:6.2f} {r['eta_p']:8.4f}+-{r['eta_p_err']:.4f} {r['eta_p_over_eta_p0']:12.3f} "
              f"{r['psi1']:8.3f}+-{r['psi1_err']:.3f} {r['Rg2']:6.2f} {r['T_kin']:6.3f}")
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results", f"polymer-shear-{stamp}.json")
    with open(path, "w") as fh:
        json.dump({"date": stamp, "machine": os.uname().nodename, "zero_shear": zero, "runs": rows,
                   "eq_file": eq["file"]}, fh, indent=1)
    print(f"-> {path}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--shear-rate", type=float, help="gamma-dot of one run (0: equilibrium)")
    g.add_argument("--analyse", nargs="+", metavar="NPZ", help="analyse recorded runs")
    ap.add_argument("--time", type=float, default=1000.0, help="recorded time (after --equilibrate)")
    ap.add_argument("--equilibrate", type=float, default=250.0)
    ap.add_argument("--stride", type=int, default=20, help="steps between samples")
    ap.add_argument("--blocks", type=int, default=10)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", default="polymer-shear.npz")
    args = ap.parse_args(argv)
    if args.analyse:
        analyse(args.analyse, args.blocks)
    else:
        record(args)


if __name__ == "__main__":
    main()
