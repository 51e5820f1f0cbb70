"""Stokes drag on a sphere held fixed in a periodic cube, with Hasimoto's finite-size correction
(docs/colloids.md, "Drag and the hydrodynamic radius").

    python benchmarks/colloid_drag.py                 # R = 4: L = 16, 20, 24; R = 3, 5, 6 at the phi of R 4 / L 16
    python benchmarks/colloid_drag.py --quick         # R = 4, L = 16 and 20

A rigid sphere (sdpd.boundaries.bodies.RigidSpheres, ``fixed=True``) of radius R cut about a
lattice site of the simple cubic fluid (Delta = 1, rho0 = 1, Lucy rc = 2.5 Delta, Tait c0 = 10,
eta = 2, deterministic) in a periodic cube of edge L; a body force g = 0.002 (16/L)^3 on the
fluid drives the flow (U ~ 0.01-0.02, Re = U R/nu < 0.05).  In the steady state the drag equals the total body force, F = g M_fluid (used in the fits; the
measured mean load is recorded beside it), and the superficial velocity U is the fluid momentum
over the mass of the whole cell,
U = sum_fluid m v_x / (rho0 L^3).  Hasimoto (1959) with the higher terms of Sangani & Acrivos
(1982) for a simple cubic array:

    F = 6 pi eta R_h U K(phi),   1/K = 1 - 1.7601 phi^(1/3) + phi - 1.5593 phi^2 + 3.9799 phi^(8/3)
                                        - 3.0734 phi^(10/3),   phi = (4 pi/3) R_h^3 / L^3.

The fluid starts at the velocity Hasimoto's law gives for R_h = R, so that the start-up transient
(time M_fluid/(6 pi eta R K), :func:`relaxation_time`: 9 at L = 16, 47 at L = 24) starts small; each
run lasts 5 of those times and at least t = 200 (the drag of the deterministic flow past the
lattice-cut sphere fluctuates by a few per cent with the period Delta/U ~ 50 of the surface
roughness), and F, U are the means over its second half, U's error the standard error of 5
block means.  Boxes
with less than about 3 rc of fluid between a sphere and its images (R = 4 at L = 12: a gap of
4 Delta = 1.6 rc) under-resolve the flow between the images and are left out.  R_h is fitted at one box size (the
middle one) and the drag of the others is predicted from it.
Writes benchmarks/results/colloid-drag-<date>.json and prints a table.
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
from sdpd.analysis.colloids import hasimoto_drag, hasimoto_inverse_factor as inverse_hasimoto, hydrodynamic_radius
from sdpd.boundaries.bodies import RigidSpheres

HERE = os.path.dirname(os.path.abspath(__file__))
ETA, RHO0, C0, RC, G = 2.0, 1.0, 10.0, 2.5, 0.002


def relaxation_time(R, L, eta=ETA):
    """M_fluid/(6 pi eta R K(phi)) [time]: the start-up time of the superficial flow through the
    array (M dU/dt = g M - 6 pi eta R K U), far longer than L^2/(4 pi^2 nu) here."""
    phi = 4 * math.pi * R ** 3 / (3 * L ** 3)
    return RHO0 * L ** 3 * (1 - phi) * inverse_hasimoto(phi) / (6 * math.pi * eta * R)


def drag_run(R, L, t_end=None, dt=0.02, say=print, offset=0.0, viscous="espanol_revenga", eta=ETA,
             kT=0.0, age=0.0, seed=1):
    """One steady drag run; ``t_end`` default 5 relaxation times, at least 200.  The sphere is
    cut about the lattice site nearest the box centre, moved by ``offset`` along each axis
    (0.25: halfway between a site and the next along the diagonal's direction, the cut of
    colloid_brownian.py and einstein_viscosity.py, 114 sites at a = 3 against 123).  ``viscous``
    "central" uses the central-force form (WallCentralSDPD) with viscosity ``eta``; ``kT`` > 0
    runs with thermal noise, and ``age`` > 0 first disorders the lattice at rest (kT = 0.01 for
    t = ``age``, velocities then dropped), the liquid of the Brownian runs."""
    if t_end is None:
        t_end = max(200.0, 5.0 * relaxation_time(R, L, eta))
    box = sdpd.Box([float(L)] * 3)
    x, _ = sdpd.lattice("sc", int(L), 1.0)
    c = x[np.argmin(np.linalg.norm(x - 0.5 * L, axis=1))] + offset
    kernel, eos = sdpd.LucyKernel(rc=RC, dim=3), sdpd.TaitEOS(rho0=RHO0, c0=C0)
    bodies = RigidSpheres(box, [c], R, fixed=True)
    st = bodies.carve(sdpd.State(box, x, v=np.zeros_like(x)))
    wall_model = sdpd.WallCentralSDPD if viscous == "central" else sdpd.WallSDPD
    if age > 0:  # disorder the fluid around the (fixed) body at rest first, then drop its velocities
        aging = sdpd.Simulation(st, wall_model(kernel, eos, eta, 0.01, bodies), sdpd.VelocityVerlet(dt=dt), seed=1)
        bodies.attach(aging)
        aging.run(int(round(age / dt)))
        st = aging.state.copy()
        st.v[:] = 0.0
    model = wall_model(kernel, eos, eta, kT, bodies)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(dt=dt), seed=seed)
    bodies.attach(sim)
    g = G * (16.0 / L) ** 3
    sim.add_force(sdpd.BodyForce(g, types=[0]))
    fl = sim.state.type == 0
    m_fluid = float(sim.state.mass[fl].sum())
    # start near the steady state: the superficial velocity of Hasimoto's law with R_h = R,
    # i.e. the fluid's own mean velocity U/(1 - phi)
    phi = 4 * math.pi * R ** 3 / (3 * L ** 3)
    u0 = g * m_fluid * inverse_hasimoto(phi) / (6 * math.pi * eta * R) / (1 - phi)
    sim.state.v[fl, 0] += u0
    steps = int(round(t_end / dt))
    t0 = time.perf_counter()
    rows = []
    for _ in range(40):
        sim.run(steps // 40)
        F, _ = bodies.loads(sim)
        U = float((sim.state.mass[fl] * sim.state.v[fl, 0]).sum()) / (RHO0 * L ** 3)
        rows.append((sim.time, F[0, 0], U))
    wall = time.perf_counter() - t0
    rows = np.array(rows)
    last = rows[len(rows) // 2:]  # the second half of the run
    F, U = float(last[:, 1].mean()), float(last[:, 2].mean())
    blocks = np.array([b.mean() for b in np.array_split(last[:, 2], 5)])
    U_err = float(blocks.std(ddof=1) / math.sqrt(len(blocks)))
    out = {"R": R, "L": L, "offset": offset, "viscous": viscous, "eta": eta, "kT": kT, "age": age, "seed": seed,
           "N": int(sim.state.N), "N_body": int(np.sum(~fl)), "dt": dt, "steps": steps,
           "g": g, "F": F, "F_expected": g * m_fluid, "U": U, "U_err": U_err, "U_drift": float(np.ptp(last[:, 2]) / U),
           "wall_s": wall, "series": rows.tolist()}
    say(f"R = {R:g}, L = {L:g}: N = {out['N']}, F = {F:.5g} (g M = {g * m_fluid:.5g}), U = {U:.5g}, "
        f"+- {U_err:.2g} (5 blocks), range over the second half {out['U_drift']:.1e} ({wall:.0f} s)")
    return out


def fit_rh(run):
    """R_h such that F = 6 pi eta R_h U K(phi_h), F the steady drag g M_fluid (the mean load on
    the sphere, ``run["F"]``, is within 2% of it: the residual of the start-up and the
    roughness fluctuations)."""
    return hydrodynamic_radius(run["F_expected"], run["U"], run.get("eta", ETA), run["L"], run["R"])


def predicted_force(rh, run):
    return hasimoto_drag(rh, run["L"], ETA, run["U"])


def report(runs):
    """Fit R_h at R = 4 and the middle box, predict the other R = 4 boxes, fit each run's own
    R_h; prints the table and returns R_h."""
    base = [r for r in runs if r["R"] == 4.0]
    ref = base[len(base) // 2]
    rh = fit_rh(ref)
    print(f"\nR_h fitted at R = 4, L = {ref['L']}: R_h/R = {rh / 4.0:.4f}")
    print(f"{'R':>4s} {'L':>4s} {'phi(R_h)':>9s} {'F/(6 pi eta R_h U)':>19s} {'K(phi)':>8s} {'F/F_pred':>9s} "
          f"{'R_h/R own':>10s} {'U err':>7s}")
    for r in runs:
        rh_own = fit_rh(r)
        r["R_h_own"] = rh_own
        scale = rh if r["R"] == 4.0 else rh_own
        phi = 4 * math.pi * scale ** 3 / (3 * r["L"] ** 3)
        r["F_over_stokes"] = r["F_expected"] / (6 * math.pi * ETA * scale * r["U"])
        r["K"] = 1 / inverse_hasimoto(phi)
        r["F_over_predicted"] = r["F_expected"] / predicted_force(rh, r) if r["R"] == 4.0 else None
        fp = f"{r['F_over_predicted']:9.4f}" if r["F_over_predicted"] is not None else f"{'':9s}"
        print(f"{r['R']:4g} {r['L']:4g} {phi:9.4f} {r['F_over_stokes']:19.4f} {r['K']:8.4f} {fp} "
              f"{rh_own / r['R']:10.4f} {r.get('U_err', float('nan')) / r['U']:7.4f}")
    return rh


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--report", metavar="JSON", help="only print the table of a result file")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--out")
    ap.add_argument("--runs", nargs="+", metavar="R:L[:OFFSET]",
                    help="only these runs (e.g. 3:16 3:16:0.25), each with its own R_h")
    ap.add_argument("--viscous", choices=("espanol_revenga", "central"), default="espanol_revenga")
    ap.add_argument("--eta", type=float, default=ETA)
    ap.add_argument("--kT", type=float, default=0.0)
    ap.add_argument("--age", type=float, default=0.0, help="disorder the lattice first (t at kT = 0.01)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--time", type=float, default=None, help="length of each run (default 5 relaxation times, >= 200)")
    args = ap.parse_args(argv)
    if args.report:
        with open(args.report) as f:
            report(json.load(f)["runs"])
        return
    if args.threads:
        sdpd.set_num_threads(args.threads)
    if args.quick:
        sizes, extra = [(4.0, 16), (4.0, 20)], []
    else:
        sizes, extra = [(4.0, 16), (4.0, 20), (4.0, 24)], [(3.0, 12), (5.0, 20), (6.0, 24)]
    if args.runs:
        runs = []
        for spec in args.runs:
            f = [float(v) for v in spec.split(":")]
            runs.append(drag_run(f[0], int(f[1]), offset=f[2] if len(f) > 2 else 0.0, viscous=args.viscous,
                                 eta=args.eta, kT=args.kT, age=args.age, seed=args.seed, t_end=args.time))
        rh = None
        for r in runs:
            r["R_h_own"] = fit_rh(r)
            print(f"R = {r['R']:g}, L = {r['L']}, offset {r['offset']:g} ({r['N_body']} sites), {r['viscous']}, "
                  f"eta = {r['eta']:g}, kT = {r['kT']:g}, aged {r['age']:g}: "
                  f"R_h/R = {r['R_h_own'] / r['R']:.4f}, U +- {r['U_err'] / r['U']:.4f}")
    else:
        runs = [drag_run(R, L) for R, L in sizes + extra]
        rh = report(runs)
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y%m%d-%H%M%S")
    path = args.out or os.path.join(HERE, "results", f"colloid-drag-{stamp}.json")
    with open(path, "w") as f:
        json.dump({"date_utc": stamp, "sdpd": sdpd.__version__, "threads": sdpd.get_num_threads(),
                   "eta": ETA, "rho0": RHO0, "c0": C0, "rc": RC, "R_h_fit": rh, "runs": runs}, f, indent=1)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
