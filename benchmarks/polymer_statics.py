"""Static scaling of a chain with excluded volume: R_g ~ N^nu of Kremer-Grest chains
(docs/polymers.md, "Statics").

    python benchmarks/polymer_statics.py --beads 64 --out kg64.npz     # one chain length
    python benchmarks/polymer_statics.py --analyse kg*.npz              # the table and the JSON

The Kremer-Grest bead-spring chain (J. Chem. Phys. 92, 5057, 1990): the WCA repulsion
(``sdpd.models.WCARepulsion``, epsilon = sigma = 1) between all beads, bonded ones included, and
FENE bonds k = 30 eps/sigma^2, R0 = 1.5 sigma; beads of mass 1 in a Langevin bath (gamma = 0.5
/tau, kT = 1 eps), dt = 0.01 tau, in an implicit good solvent.  2048 / N chains of N beads share a
periodic box of 30 sigma but do not see one another (``intermolecular=False``): each run samples
2048 / N independent single chains at infinite dilution.  The chains start as self-avoiding
random walks (``random_walk_chains``, bond 0.97, no two beads closer than 0.9); the first
``--equilibrate`` time units (default 1000 tau, several times the Rouse time of N = 64) are dropped.

Every ``--stride`` steps each chain's R_g^2, R_e^2 and mean squared bond are recorded.  Each chain's
time average is one independent sample, so the error of a mean is the standard deviation over the
chains divided by sqrt(chains); the two halves of the run are reported apart as an equilibration
check.  The exponent nu of R_g = A N^nu by weighted least squares (sdpd.analysis.polymers.
scaling_exponent) over all lengths, against the self-avoiding walk's nu = 0.5876 (Clisby, PRL 104,
055702, 2010).  Writes benchmarks/results/polymer-statics-<date>.json.  One numba thread per run.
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
from sdpd.builders import random_walk_chains
from sdpd.forces import BondForce, FENEBond, LangevinForce
from sdpd.models import DPDParameters, WCARepulsion

BEADS_TOTAL = 2048
BOX = 30.0
KT, GAMMA, DT = 1.0, 0.5, 0.01
NU_SAW = 0.5876


def kremer_grest_simulation(n_beads, seed):
    """2048 / n_beads Kremer-Grest chains that do not see one another, in a Langevin bath."""
    box = sdpd.Box((BOX,) * 3)
    x, chains = random_walk_chains(box, BEADS_TOTAL // n_beads, n_beads, 0.97, min_distance=0.9, seed=seed)
    st = sdpd.State(box, x, v=np.random.default_rng(seed).normal(size=x.shape) * math.sqrt(KT))
    chains.apply(st)
    p = DPDParameters(st.type_names, keys=WCARepulsion.param_keys, nonnegative=WCARepulsion.param_keys)
    for a in st.type_names:
        for b in st.type_names:
            p[(a, b)] = dict(epsilon=1.0, sigma=1.0)
    sim = sdpd.Simulation(st, WCARepulsion(p, intermolecular=False), sdpd.VelocityVerlet(DT), seed=seed,
                          forces=[BondForce(FENEBond(k=30.0, r_max=1.5)), LangevinForce(gamma=GAMMA, kT=KT)])
    return sim, chains


def record(args):
    sdpd.set_num_threads(1)
    sim, chains = kremer_grest_simulation(args.beads, args.seed)
    t0 = time.time()
    sim.run(int(round(args.equilibrate / DT)))
    rg2, re2, b2 = [], [], []
    L = sim.state.box.L
    for _ in range(int(round(args.time / (DT * args.stride)))):
        sim.run(args.stride)
        st = sim.state
        R = P.chain_positions(st.x[st.rows_of(chains.ids)], L)
        rg2.append(P.radius_of_gyration_sq(R))
        re2.append((P.end_to_end(R) ** 2).sum(-1))
        b2.append(np.mean(P.bond_lengths(R) ** 2, axis=-1))
    np.savez(args.out, n_beads=args.beads, rg2=np.array(rg2), re2=np.array(re2), b2=np.array(b2),
             sample_dt=DT * args.stride, seed=args.seed, wall=time.time() - t0, T_kin=sim.thermo()["kT"])
    print(f"N = {args.beads}: {args.time} tau in {time.time() - t0:.0f} s -> {args.out}")


def _mean_err(series):
    """Mean over time and chains of a (T, chains) series, and its error from the chains' spread."""
    per_chain = series.mean(axis=0)
    return float(per_chain.mean()), float(per_chain.std(ddof=1) / math.sqrt(per_chain.size))


def analyse(files):
    rows = []
    for f in files:
        d = np.load(f)
        rg2 = d["rg2"]
        half = rg2.shape[0] // 2
        m, e = _mean_err(rg2)
        m1, e1 = _mean_err(rg2[:half])
        m2, e2 = _mean_err(rg2[half:])
        re2, re2_err = _mean_err(d["re2"])
        rows.append({"file": os.path.basename(f), "N": int(d["n_beads"]), "chains": int(rg2.shape[1]),
                     "time": float(rg2.shape[0] * d["sample_dt"]), "Rg2": m, "Rg2_err": e,
                     "Rg2_first_half": m1, "Rg2_second_half": m2, "halves_differ_sigma": abs(m1 - m2) / math.hypot(e1, e2),
                     "Re2": re2, "Re2_err": re2_err, "Re2_over_Rg2": re2 / m,
                     "b2": float(d["b2"].mean()), "T_kin": float(d["T_kin"]), "wall_s": float(d["wall"])})
    rows.sort(key=lambda r: r["N"])
    print(f"{'N':>4} {'chains':>6} {'time':>6} {'R_g^2':>16} {'halves (sigma)':>14} {'R_e^2/R_g^2':>11} {'<b^2>':>6} {'T_kin':>6}")
    for r in rows:
        print(f"{r['N']:4d} {r['chains']:6d} {r['time']:6.0f} {r['Rg2']:8.4f}+-{r['Rg2_err']:.4f} "
              f"{r['halves_differ_sigma']:14.1f} {r['Re2_over_Rg2']:11.3f} {r['b2']:6.3f} {r['T_kin']:6.3f}")
    summary = {}
    if len(rows) >= 2:
        N = [r["N"] for r in rows]
        rg = [math.sqrt(r["Rg2"]) for r in rows]
        rg_err = [0.5 * r["Rg2_err"] / math.sqrt(r["Rg2"]) for r in rows]
        nu, nu_err = P.scaling_exponent(N, rg, rg_err)
        summary = {"nu": nu, "nu_err": nu_err, "nu_saw": NU_SAW, "N": N}
        print(f"R_g ~ N^nu over N = {N}: nu = {nu:.4f} +- {nu_err:.4f} (self-avoiding walk {NU_SAW})")
        for a, b in zip(rows[:-1], rows[1:]):
            local = 0.5 * math.log(b["Rg2"] / a["Rg2"]) / math.log(b["N"] / a["N"])
            print(f"  local exponent N = {a['N']}-{b['N']}: {local:.4f}")
            summary.setdefault("local", []).append({"N": [a["N"], b["N"]], "nu": local})
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results", f"polymer-statics-{stamp}.json")
    with open(path, "w") as fh:
        json.dump({"date": stamp, "machine": os.uname().nodename, "runs": rows, "summary": summary}, fh, indent=1)
    print(f"-> {path}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--beads", type=int, help="beads per chain (divides 2048)")
    g.add_argument("--analyse", nargs="+", metavar="NPZ", help="analyse recorded runs")
    ap.add_argument("--time", type=float, default=4000.0, help="recorded time [tau] (after --equilibrate)")
    ap.add_argument("--equilibrate", type=float, default=1000.0)
    ap.add_argument("--stride", type=int, default=100, help="steps between samples")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", default="kg-run.npz")
    args = ap.parse_args(argv)
    if args.analyse:
        analyse(args.analyse)
    else:
        if args.beads < 4 or BEADS_TOTAL % args.beads:
            raise SystemExit("--beads must be at least 4 and divide 2048")
        record(args)


if __name__ == "__main__":
    main()
