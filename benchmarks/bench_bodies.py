"""Cost of rigid bodies: time per step of a suspension against the same fluid without bodies.

The same lattice (Delta = 1, rho0 = 1, Lucy rc = 3 Delta, Tait c0 = 10, eta = 1, kT = 0.01,
dt = 0.005, skin 0.15, velocity Verlet) runs as

* ``fluid``: all particles fluid, ``sdpd.IsothermalSDPD``;
* ``K bodies``: K free spheres (2D: discs) of radius a cut from the same lattice
  (``sdpd.boundaries.bodies.RigidSpheres``) on a regular grid of centres, the fluid-solid pairs
  through ``sdpd.WallSDPD`` (the same particles, so the same N and the same pair count).

Each configuration is its own Simulation, compiled and warmed up first, then timed in
alternating rounds (fluid, 1 body, K bodies, ..., fluid, ...) so that a shared machine's drift
in speed hits all alike.  Reported per configuration: the median over the rounds of wall time /
(steps x N) in microseconds per particle-step, the ratio to the fluid (median of the per-round
ratios), and the share of the step spent in the bodies' own update (the drift hooks: loads,
Newton-Euler, placing the body particles; timed by wrapping the hooks).

    python benchmarks/bench_bodies.py --quick    # 3D n = 24 (N = 13,824), 2D n = 120; 10 steps x 5 rounds
    python benchmarks/bench_bodies.py            # 3D n = 30 (N = 27,000), 2D n = 160; 20 steps x 7 rounds

Options: ``--dims``, ``--rounds``, ``--steps``, ``--threads``, ``--out FILE.json``.  Writes
benchmarks/results/bodies-<date>.json (machine facts of bench_engine.machine_info, the
arguments, every round) and prints a table.
"""
from __future__ import annotations

import os
import sys

import numpy as np

from statistics import median

from _rounds import CallTimer, alternating_rounds, per_round_ratios, round_arguments, save_json, steps_and_rounds

HERE = os.path.dirname(os.path.abspath(__file__))
RC, KT, DT = 3.0, 0.01, 0.005
SETUPS = {  # dim: (lattice, n quick, n full, body radius, grid of centres per axis)
    "3D": ("sc", 24, 30, 3.0, (1, 2, 3)),
    "2D": ("square", 120, 160, 4.0, (1, 3, 6)),
}


def grid_centres(L, per_axis, dim, site):
    """per_axis^dim centres on a regular grid in a box of side L, each moved to the lattice site
    below it (sites at k + ``site``) so that every body is cut alike."""
    g = np.floor((np.arange(per_axis) + 0.5) * L / per_axis) + site
    mesh = np.meshgrid(*([g] * dim), indexing="ij")
    return np.stack([m.ravel() for m in mesh], axis=1)


def build(sdpd, dim, n, radius, per_axis, seed=3):
    """A simulation of the fluid alone (``per_axis = 0``) or with per_axis^dim bodies."""
    from sdpd.boundaries.bodies import RigidSpheres
    lattice, d = SETUPS[dim][0], 2 if dim == "2D" else 3
    st = sdpd.fluid_state(lattice, n, spacing=1.0, rho0=1.0, kT=KT, seed=seed)
    kernel, eos = sdpd.LucyKernel(rc=RC, dim=d), sdpd.TaitEOS(rho0=1.0, c0=10.0)
    integ = sdpd.VelocityVerlet(dt=DT)
    if per_axis == 0:
        return sdpd.Simulation(st, sdpd.IsothermalSDPD(kernel, eos, 1.0, KT), integ, seed=seed, skin=0.15), None
    site = 0.25 if d == 2 else 0.5  # square sites at (k + 1/4) Delta, simple cubic at (k + 1/2) Delta
    bodies = RigidSpheres(st.box, grid_centres(float(n), per_axis, d, site), radius)
    st = bodies.carve(st)
    sim = sdpd.Simulation(st, sdpd.WallSDPD(kernel, eos, 1.0, KT, bodies), integ, seed=seed, skin=0.15)
    bodies.attach(sim)
    return sim, CallTimer(bodies, "before_drift", "after_drift", "after_forces")


def main():
    ap = round_arguments(__doc__, "smaller boxes, 10 steps x 5 rounds")
    ap.add_argument("--dims", nargs="+", choices=sorted(SETUPS), default=["3D", "2D"])
    a = ap.parse_args()
    steps, rounds = steps_and_rounds(a)
    import numba
    sys.path.insert(0, HERE)
    from bench_engine import machine_info
    import sdpd
    if a.threads:
        numba.set_num_threads(a.threads)
    info = machine_info()
    out = {"machine": info, "args": vars(a), "threads": numba.get_num_threads(), "steps": steps,
           "rounds": rounds, "cases": {}}
    print(f"{numba.get_num_threads()} threads, {steps} steps x {rounds} rounds "
          f"({info.get('cpu_model')}, load {os.getloadavg()[0]:.2f})")
    for dim in a.dims:
        lattice, nq, nf, radius, grids = SETUPS[dim]
        n = nq if a.quick else nf
        build(sdpd, dim, 12 if dim == "3D" else 30, 2.0, 1)[0].run(3)  # compile / load first
        build(sdpd, dim, 12 if dim == "3D" else 30, 2.0, 0)[0].run(3)
        configs = {"fluid": build(sdpd, dim, n, radius, 0)}
        for g in grids:
            sim, timer = build(sdpd, dim, n, radius, g)
            configs[f"{g ** (2 if dim == '2D' else 3)} bodies"] = (sim, timer)
        for sim, _ in configs.values():
            sim.run(a.warmup)
        N = {name: sim.state.N for name, (sim, _) in configs.items()}
        per, hook = alternating_rounds({name: (sim, (lambda t=timer: t.seconds) if timer else None)
                                        for name, (sim, timer) in configs.items()}, steps, rounds)
        ratio = per_round_ratios(per, "fluid")
        phi = {name: float(np.mean(sim.state.type != 0)) for name, (sim, _) in configs.items()}
        print(f"\n{dim}: {lattice} n = {n}, N = {N['fluid']}, body radius {radius:g}")
        print(f"{'configuration':14s} {'phi':>6s} {'us/particle-step':>17s} {'/ fluid':>8s} {'in bodies':>10s}   rounds")
        rows = {}
        for name in configs:
            med, r, hk = median(per[name]), median(ratio[name]), median(hook[name])
            print(f"{name:14s} {phi[name]:6.3f} {med:17.3f} {r:8.3f} {hk:9.1%}   "
                  + " ".join(f"{u:.3f}" for u in per[name]))
            rows[name] = {"N": N[name], "phi": phi[name], "us_per_particle_step": per[name],
                          "median_us_per_particle_step": med, "over_fluid": ratio[name],
                          "over_fluid_median": r, "share_in_bodies": hook[name]}
        out["cases"][dim] = {"lattice": lattice, "n": n, "radius": radius, "configurations": rows}
    info["loadavg_end"] = list(os.getloadavg())
    save_json(out, "bodies", a.out)

if __name__ == "__main__":
    main()
