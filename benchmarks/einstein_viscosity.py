"""Einstein's viscosity of a dilute suspension under Lees-Edwards shear (docs/colloids.md,
"Suspensions in shear").

    python benchmarks/einstein_viscosity.py            # 2D disc and 3D sphere, three boxes each, 4 strain units
    python benchmarks/einstein_viscosity.py --quick    # 2D, L = 32 only, 2 strain units
    python benchmarks/einstein_viscosity.py --dims 3D --sizes 14 --units 5    # one set-up
    python benchmarks/einstein_viscosity.py --start lattice    # from the perfect lattice (see below)

One free rigid body (sdpd.boundaries.bodies.RigidSpheres) cut next to the box centre (lattice
sites at (k + 1/4) Delta; the 2D disc about the site L/2 + 1/4, the 3D sphere about the point
L/2 + 1/2, a quarter spacing off a site along each axis), in a periodic box under simple shear u_x = gamma-dot (y - L_y/2)
(sdpd.boundaries.lees_edwards), and the same box without the body, from the same particles, the
same start on the shear profile (the body at the fluid's velocity at its centre, omega_z =
-gamma-dot/2) and the same parameters (lattice units: Delta = 1, rho0 = 1, Tait c0 = 10,
gamma 7, kT = 0 in the shear runs, the central-force viscous form, which conserves angular
momentum and turns a free body at the right rate; the 2D disc at L = 32 runs once more with the
Espanol-Revenga form, for its rotation):

    2D: disc a = 4 (49 sites) in L = 24, 32, 48, Lucy rc = 3, eta = 1.25, gamma-dot = 0.02, dt = 0.02
    3D: sphere a = 3 (114 sites) in L = 12, 14, 18, Lucy rc = 2.5, eta = 1, gamma-dot = 0.02, dt = 0.02

(particle Reynolds numbers gamma-dot a^2/nu = 0.26 and 0.18; one numba thread).  The effective
viscosity is eta_eff(t) = -Pi_yx/gamma-dot (sdpd.boundaries.lees_edwards.shear_stress: kinetic
part about the profile, pair virial with the sheared images, and the body's constraint-force
virial, its stresslet), averaged over whole strain units; the first unit is the start-up and is
dropped.  eta_r = <eta_susp>/<eta_fluid>, its error the standard error of the per-unit ratios.

The start matters.  On the perfect lattice (``--start lattice``) the pure fluid's rows slide
affinely (eta_eff = 0.96 eta, the friction's lattice sum), while the body stirs and disorders the
lattice around it, and a disordered SDPD liquid carries some of the shear stress in its pressure
forces (eta_eff ~ 1.06-1.10 eta, docs/walls-and-flows.md): the suspension's stress then grows
strain unit after strain unit and eta_r mixes the body's stresslet with the disordering.  The
default start (``aged``) disorders the lattice at rest first, with thermal noise (kT = 0.01,
t = 100, the central form), keeps the positions and drops the velocities; fluid and suspension
then start from the same liquid, and both stresses are steady after the first strain unit.

The intrinsic viscosity (eta_r - 1)/phi is compared with Einstein's 5/2 (3D; Einstein 1906,
1911) and 2 (2D discs; Brady, Int. J. Multiphase Flow 10, 113, 1984), phi = V_body/V_box with the
nominal radius a, with the body's share of the sites and with the hydrodynamic radius R_h of
the drag study (3D: R_h/a = 1.006 for this 114-site cut held fixed at L = 16, colloid_drag.py
--runs 3:16:0.25; the 2D disc has none and uses a); a straight line
through the three boxes, (eta_r - 1)/phi = [eta]_0 + k phi, gives the dilute limit [eta]_0.  One
body in a periodic box is a periodic array, whose effective viscosity beyond O(phi) depends on
the lattice and on the direction of shear (Zuzovsky, Adler & Brenner, Phys. Fluids 26, 1714,
1983; Nunan & Keller, J. Fluid Mech. 142, 269, 1984), under Lees-Edwards a lattice that itself
shears; the fit through three boxes is what removes it.
Writes benchmarks/results/einstein-viscosity-<date>.json and prints a table.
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
from sdpd.boundaries.bodies import RigidSpheres
from sdpd.boundaries.lees_edwards import shear_stress

HERE = os.path.dirname(os.path.abspath(__file__))

SETUPS = {
    "2D": dict(lattice="square", sizes=(24, 32, 48), rc=3.0, eta=1.25, gdot=0.02, dt=0.02, a=4.0, site=0.25),
    "3D": dict(lattice="sc", sizes=(12, 14, 18), rc=2.5, eta=1.0, gdot=0.02, dt=0.02, a=3.0, site=0.5),
}
AGE_KT, AGE_TIME = 0.01, 100.0


def _models(setup, viscous, kT, bodies=None):
    """(kernel, eos, model) of the fluid (``bodies`` None) or of the suspension."""
    D = 2 if setup["lattice"] == "square" else 3
    kernel = sdpd.LucyKernel(rc=setup["rc"], dim=D)
    eos = sdpd.TaitEOS(rho0=1.0, c0=10.0, gamma=7.0)
    if bodies is None:
        cls = sdpd.CentralSDPD if viscous == "central" else sdpd.IsothermalSDPD
        return cls(kernel, eos, setup["eta"], kT)
    cls = sdpd.WallCentralSDPD if viscous == "central" else sdpd.WallSDPD
    return cls(kernel, eos, setup["eta"], kT, bodies)


def initial_state(setup, start):
    """The fluid the runs start from: the lattice (``"lattice"``) or the lattice aged at rest by
    thermal noise (``"aged"``: central form, kT = AGE_KT for t = AGE_TIME), positions kept and
    velocities dropped."""
    st = sdpd.fluid_state(setup["lattice"], setup["n"], spacing=1.0, rho0=1.0, kT=0.0)
    if start == "lattice":
        return st
    st = sdpd.fluid_state(setup["lattice"], setup["n"], spacing=1.0, rho0=1.0, kT=AGE_KT, seed=1)
    sim = sdpd.Simulation(st, _models(setup, "central", AGE_KT), sdpd.VelocityVerlet(dt=setup["dt"]), seed=1)
    sim.run(int(round(AGE_TIME / setup["dt"])))
    aged = sim.state.copy()
    aged.v[:] = 0.0
    return aged


def shear_run(setup, state, strain_units, body=True, viscous="central", samples_per_unit=50, say=print):
    """eta_eff over ``strain_units`` strain units from ``state`` (kT = 0): (per-unit means, the
    run's record).  The fluid starts on the shear profile, a body with the fluid's velocity at its
    centre and omega_z = -gamma-dot/2."""
    gdot, L = setup["gdot"], float(setup["n"])
    D = 2 if setup["lattice"] == "square" else 3
    st = state.copy()
    st.v[:] = 0.0
    st.v[:, 0] = gdot * (st.x[:, 1] - 0.5 * L)
    bodies = None
    if body:
        c = [L / 2 + setup["site"]] * D  # 2D: a lattice site; 3D: a quarter spacing off one
        bodies = RigidSpheres(st.box, [c], setup["a"], velocities=[[gdot * (c[1] - 0.5 * L)] + [0.0] * (D - 1)],
                              angular_velocities=[[0.0, 0.0, -0.5 * gdot]])
        st = bodies.carve(st)
        st.v[st.type == 0, 0] = gdot * (st.x[st.type == 0, 1] - 0.5 * L)
    sim = sdpd.Simulation(st, _models(setup, viscous, 0.0, bodies), sdpd.VelocityVerlet(dt=setup["dt"]),
                          seed=1, lees_edwards=sdpd.LeesEdwards(gdot))
    if body:
        bodies.attach(sim)
        y0 = float(bodies.R[0, 1])
    unit_steps = int(round(1.0 / (gdot * setup["dt"])))
    every = unit_steps // samples_per_unit
    t0 = time.perf_counter()
    eta, wz = [], []
    for _ in range(strain_units * samples_per_unit):
        sim.run(every)
        eta.append(shear_stress(sim, gdot) / gdot)
        if body:
            wz.append(float(bodies.angular_velocity()[0, 2]))
    wall = time.perf_counter() - t0
    eta = np.array(eta).reshape(strain_units, samples_per_unit)
    rec = {"body": body, "viscous": viscous, "N": int(sim.state.N), "steps": strain_units * unit_steps,
           "eta_per_unit": eta.mean(1).tolist(), "wall_s": wall}
    if body:
        w = np.array(wz).reshape(strain_units, samples_per_unit)
        rec.update(N_body=int(np.sum(sim.state.type != 0)), omega_z_per_unit=w.mean(1).tolist(),
                   y_drift=float(bodies.R[0, 1] - y0))
    say(f"  {'suspension' if body else 'fluid':10s} {viscous:15s} N = {rec['N']}: eta_eff per strain unit "
        + " ".join(f"{e:.4f}" for e in rec["eta_per_unit"]) + f" ({wall:.0f} s)")
    return rec


def analyse(name, setup, susp, fluid, rh_over_a):
    D = 2 if name == "2D" else 3
    L, a = setup["n"], setup["a"]
    vol = L ** D
    coef = 2.0 if D == 2 else 2.5
    ratios = np.array(susp["eta_per_unit"][1:]) / np.array(fluid["eta_per_unit"][1:])
    eta_r = float(np.mean(susp["eta_per_unit"][1:]) / np.mean(fluid["eta_per_unit"][1:]))
    err = float(ratios.std(ddof=1) / math.sqrt(len(ratios))) if len(ratios) > 1 else float("nan")

    def phi(r):
        return (math.pi * r * r if D == 2 else 4 * math.pi * r ** 3 / 3) / vol

    out = {"dimension": D, "L": L, "a": a, "gdot": setup["gdot"], "eta": setup["eta"],
           "phi_a": phi(a), "phi_sites": susp["N_body"] / vol, "phi_Rh": phi(rh_over_a * a),
           "Rh_over_a": rh_over_a, "eta_r": eta_r, "eta_r_err": err, "einstein": coef,
           "omega_over_half_gdot": float(np.mean(susp["omega_z_per_unit"][1:]) / (-0.5 * setup["gdot"]))}
    for key in ("phi_a", "phi_sites", "phi_Rh"):
        out["intrinsic_" + key[4:]] = (eta_r - 1.0) / out[key]
    out["eta_r_einstein_Rh"] = 1.0 + coef * out["phi_Rh"]
    return out


def report(results):
    """The table of every run and the dilute-limit fits."""
    print(f"\n{'':3s} {'L':>3s} {'phi(a)':>7s} {'phi(R_h)':>8s} {'eta_r':>8s} {'+-':>6s} {'1+c phi(R_h)':>12s} "
          f"{'[eta](a)':>8s} {'[eta](R_h)':>10s} {'c':>4s} {'omega/(-g/2)':>12s} {'y drift':>8s}")
    for name, res in results.items():
        for r in res["runs"]:
            print(f"{name:3s} {r['L']:3d} {r['phi_a']:7.4f} {r['phi_Rh']:8.4f} {r['eta_r']:8.4f} "
                  f"{r['eta_r_err']:6.4f} {r['eta_r_einstein_Rh']:12.4f} {r['intrinsic_a']:8.3f} "
                  f"{r['intrinsic_Rh']:10.3f} {r['einstein']:4.1f} {r['omega_over_half_gdot']:12.4f} "
                  f"{r['runs']['suspension']['y_drift']:8.1e}")
            if "omega_over_half_gdot_espanol_revenga" in r:
                print(f"    the same disc with the Espanol-Revenga form: omega/(-gamma-dot/2) = "
                      f"{r['omega_over_half_gdot_espanol_revenga']:.3f}")
        if "intrinsic_dilute_limit" in res:
            print(f"{name}: [eta](R_h) = {res['intrinsic_dilute_limit']:.3f} + {res['slope']:.2f} phi "
                  f"(straight line through the {len(res['runs'])} boxes; Einstein: "
                  f"{res['runs'][0]['einstein']:g})")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--quick", action="store_true", help="2D only, strain 1 to 2")
    ap.add_argument("--dims", nargs="+", choices=("2D", "3D"), default=None, help="default: both")
    ap.add_argument("--sizes", nargs="+", type=int, default=None, help="box edges L (default: the setup's three)")
    ap.add_argument("--start", choices=("aged", "lattice"), default="aged",
                    help="the fluid's start: the lattice aged by noise at rest (default) or the lattice")
    ap.add_argument("--units", type=int, default=None, help="strain units per run (default 4, --quick 2)")
    ap.add_argument("--report", default=None, metavar="JSON", help="print the table of a results file")
    ap.add_argument("--out", default=None, help="JSON path (default benchmarks/results/einstein-viscosity-<date>.json)")
    args = ap.parse_args()
    if args.report:
        with open(args.report) as f:
            report(json.load(f)["results"])
        return
    units = args.units or (2 if args.quick else 4)
    numba.set_num_threads(1)  # a few thousand particles: one thread is faster than two
    names = args.dims or (["2D"] if args.quick else ["2D", "3D"])
    # R_h/a of the drag study (benchmarks/colloid_drag.py --runs 3:16:0.25, docs/colloids.md): 1.006
    # for the 3D cut; the 2D disc has no drag study and uses 1 (phi_Rh = phi_a)
    rh = {"2D": 1.0, "3D": 1.006}
    results = {}
    for name in names:
        base = SETUPS[name]
        sizes = args.sizes or (base["sizes"][1:2] if args.quick else base["sizes"])
        results[name] = {"runs": []}
        for L in sizes:
            s = dict(base, n=int(L))
            print(f"{name}: a = {s['a']:g} in L = {L}, shear rate {s['gdot']:g}, {units} strain units")
            state = initial_state(s, args.start)
            susp = shear_run(s, state, units)
            fluid = shear_run(s, state, units, body=False)
            res = analyse(name, s, susp, fluid, rh[name])
            res["runs"] = {"suspension": susp, "fluid": fluid}
            if name == "2D" and L == 32:
                er = shear_run(s, state, units, viscous="espanol_revenga")
                res["runs"]["suspension_espanol_revenga"] = er
                res["omega_over_half_gdot_espanol_revenga"] = float(
                    np.mean(er["omega_z_per_unit"][1:]) / (-0.5 * s["gdot"]))
            results[name]["runs"].append(res)
        runs = results[name]["runs"]
        if len(runs) > 1:  # [eta](phi) = [eta]_0 + k phi: the dilute limit
            phi = np.array([r["phi_Rh"] for r in runs])
            k, c0 = np.polyfit(phi, [r["intrinsic_Rh"] for r in runs], 1)
            results[name].update(intrinsic_dilute_limit=float(c0), slope=float(k))
    report(results)
    stamp = datetime.datetime.now(datetime.timezone.utc).strftime("%Y%m%d-%H%M%S")
    path = args.out or os.path.join(HERE, "results", f"einstein-viscosity-{stamp}.json")
    with open(path, "w") as f:
        json.dump({"date": stamp, "command": "python benchmarks/einstein_viscosity.py " + " ".join(_argv()), "machine": os.uname().nodename, "cpu": _cpu(), "quick": args.quick, "start": args.start,
                   "strain_units": units, "results": results}, f, indent=1)
    print(f"wrote {path}")


def _argv():
    import sys
    return sys.argv[1:]


def _cpu():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return "unknown"


if __name__ == "__main__":
    main()
