"""Checks of the MPI decomposition, run under ``mpiexec -n R python tests/mpi_driver.py CHECK``
by ``tests/test_mpi.py``; rank 0 prints one JSON line per case (``RESULT {...}``).

Checks:
  trajectory   every model: forces of the first evaluation and the state after STEPS noisy
               steps against the serial run (rank 0 runs it), bit for bit
  restart      a run checkpointed by R ranks at step 100, continued on R ranks to 200; the
               checkpoint restarted on 1 rank and on R ranks, both to 200: all the same state
               (DIR [CASE]; default the thermal SDPD case)
  crossing     particles pushed through every face and edge of the domains keep id, mass,
               type and fields (4 ranks, grid 2 x 2 x 1)
  fault        rank 1 raises at step 30: every rank stops, the message names rank 1, the
               checkpoint of step 20 stays loadable
  guard        a particle kicked too fast: every rank raises the serial GuardError at the
               serial step; rank 0 writes the whole system's last frame (DIR)
"""
from __future__ import annotations

import json
import os
import sys
import time

import numpy as np

import sdpd
from sdpd.boundaries.lees_edwards import shear_velocities
from sdpd.forces.base import Force
from sdpd.parallel import ParallelSimulation, world

from reference_runs import dpd_three_types_system  # tests/, the folder of this script


# ------------------------------------------------------------------ the cases: (state, model, integrator, seed, skin, forces)
def iso3d_lucy_list():
    st = sdpd.fluid_state("sc", (10, 8, 8), spacing=1.0, rho0=1.0, kT=1.0, seed=3)
    model = sdpd.IsothermalSDPD(sdpd.LucyKernel(rc=3.0, dim=3), sdpd.TaitEOS(rho0=1.0, c0=10.0), eta=1.0, kT=1.0)
    return st, model, sdpd.VelocityVerlet(dt=0.01), 17, 0.1, [sdpd.BodyForce((0.05, 0.0, 0.02))]


def iso2d_quintic_matrix_lambda():
    st = sdpd.fluid_state("square", (20, 14), spacing=1.0, rho0=1.0, kT=0.5, seed=4)
    model = sdpd.IsothermalSDPD(sdpd.QuinticSplineKernel(rc=3.0, dim=2), sdpd.TaitEOS(rho0=1.0, c0=10.0),
                                eta=1.0, zeta=0.5, kT=0.5, noise="matrix", distribution="gaussian")
    return st, model, sdpd.VelocityVerlet(dt=0.01, lam=0.65), 5, 0.1, []


def iso3d_wendland_cell_walk():
    st = sdpd.fluid_state("fcc", (4, 4, 4), spacing=1.0, rho0=1.0, kT=0.1, seed=6)
    model = sdpd.IsothermalSDPD(sdpd.WendlandC4Kernel(rc=2.5, dim=3), sdpd.TaitEOS(rho0=1.0, c0=10.0),
                                eta=1.0, kT=0.1)
    return st, model, sdpd.VelocityVerlet(dt=0.01), 7, 0.0, []


def thermal2d_entropy():
    st = sdpd.fluid_state("square", (16, 12), spacing=1.0, rho0=1.0, kT=0.01, seed=8)
    rel = sdpd.IdealGasParticle(molecular_mass=0.01, cv=1.5, kB=1.0)
    model = sdpd.ThermalSDPD(sdpd.WendlandC4Kernel(rc=3.0, dim=2), rel, eta=1.0, kappa=5.0, form="entropy",
                             initial_temperature=1.0)
    return st, model, sdpd.ThermalSplitting(dt=0.002), 9, 0.1, []


def thermal3d_energy_review_noise():
    eos = sdpd.TaitEOS(rho0=1.0, c0=10.0)
    st = sdpd.fluid_state("sc", (8, 8, 8), spacing=1.0, rho0=1.0, kT=0.01, seed=10)
    rel = sdpd.TaitThermalParticle(eos, cv=100.0, T_ref=0.01, kB=1.0)
    model = sdpd.ThermalSDPD(sdpd.LucyKernel(rc=3.0, dim=3), rel, eta=0.5, kappa=50.0, form="energy",
                             noise="review", initial_temperature=0.01)
    return st, model, sdpd.ThermalSplitting(dt=0.01), 11, 0.1, []


def central3d():
    st = sdpd.fluid_state("sc", (10, 8, 8), spacing=1.0, rho0=1.0, kT=0.1, seed=12)
    model = sdpd.CentralSDPD(sdpd.LucyKernel(rc=2.5, dim=3), sdpd.TaitEOS(rho0=1.0, c0=10.0), eta=1.0, kT=0.1)
    return st, model, sdpd.VelocityVerlet(dt=0.01), 13, 0.1, []


def spin3d():
    st = sdpd.fluid_state("sc", (10, 8, 8), spacing=1.0, rho0=1.0, kT=0.1, seed=14)
    model = sdpd.SpinSDPD(sdpd.LucyKernel(rc=2.5, dim=3), sdpd.TaitEOS(rho0=1.0, c0=10.0), eta=1.0, kT=0.1,
                          spacing=1.0)
    return st, model, sdpd.SpinVerlet(dt=0.01), 15, 0.1, []


def bonds3d():
    """Chains along x (rows of 10 particles: bonds and angles cross the domain faces), harmonic
    bonds of two types and harmonic angles, in a noisy SDPD solvent."""
    st = sdpd.fluid_state("sc", (10, 8, 8), spacing=1.0, rho0=1.0, kT=0.1, seed=16)
    o = np.lexsort((st.x[:, 0], st.x[:, 2], st.x[:, 1])).reshape(-1, 10)  # each row: one x line
    ids = st.id[o]
    bonds = np.stack([ids[:, :-1], ids[:, 1:]], axis=-1).reshape(-1, 2)
    angles = np.stack([ids[:, :-2], ids[:, 1:-1], ids[:, 2:]], axis=-1).reshape(-1, 3)
    st.topology.set("bonds", bonds, types=np.arange(bonds.shape[0]) % 2, type_names=("soft", "stiff"))
    st.topology.set("angles", angles)
    model = sdpd.IsothermalSDPD(sdpd.LucyKernel(rc=2.5, dim=3), sdpd.TaitEOS(rho0=1.0, c0=10.0), eta=1.0, kT=0.1)
    forces = [sdpd.BondForce(sdpd.HarmonicBond(k=[20.0, 50.0], r0=1.0)),
              sdpd.AngleForce(sdpd.HarmonicAngle(k=2.0, theta0=np.pi))]
    return st, model, sdpd.VelocityVerlet(dt=0.01), 17, 0.1, forces


def _random_fluid(lengths, density, seed):
    from sdpd.experiments.common import random_fluid_state
    return random_fluid_state(lengths, density, 1.0, seed=seed)


def dpd3d_three_types(skin=None):
    st, model = dpd_three_types_system()
    return st, model, sdpd.VelocityVerlet(0.02, 0.5), 13, skin, []


def dpd3d_cell_walk():
    return dpd3d_three_types(skin=0.0)


def mdpd3d():
    from sdpd.models import ManyBodyDPD
    st = _random_fluid((4.0, 4.0, 4.5), 6.0, 14)
    model = ManyBodyDPD(A=-40.0, B=25.0, r_d=0.75, gamma=4.5, kT=1.0, rc=1.0)
    return st, model, sdpd.VelocityVerlet(0.005), 15, None, []


def dpde3d():
    from sdpd.models import EnergyConservingDPD
    st = sdpd.fluid_state("sc", 6, spacing=3 ** (-1 / 3), rho0=3.0, kT=1.0, seed=16)
    model = EnergyConservingDPD(a=25.0, gamma=4.5, kappa=1.0, heat_capacity=100.0, rc=1.0, initial_temperature=1.0)
    return st, model, sdpd.ThermalSplitting(0.01), 17, None, []


def shear2d_lees_edwards():
    """Steady Lees-Edwards shear (2D, noisy): particles cross the sheared boundary, whose image
    offset moves along x, uncut; the domains are cut along y."""
    st = sdpd.fluid_state("square", (24, 24), spacing=1.0, rho0=1.0, kT=0.1, seed=18)
    shear_velocities(st, 0.2)
    model = sdpd.IsothermalSDPD(sdpd.LucyKernel(rc=3.0, dim=2), sdpd.TaitEOS(rho0=1.0, c0=10.0), eta=1.0, kT=0.1)
    return st, model, sdpd.VelocityVerlet(dt=0.01), 19, 0.2, [], {"lees_edwards": sdpd.LeesEdwards(0.2)}


def oscillatory3d_lees_edwards():
    """Oscillatory Lees-Edwards shear in 3D with the frame force of the oscillating boundary,
    isothermal SDPD; the domains are cut along z."""
    from sdpd.boundaries.oscillatory_shear import HomogeneousShearForce, OscillatoryLeesEdwards
    st = sdpd.fluid_state("sc", (9, 9, 12), spacing=1.0, rho0=1.0, kT=0.05, seed=20)
    le = OscillatoryLeesEdwards(strain_amplitude=0.5, angular_frequency=2.0)
    model = sdpd.IsothermalSDPD(sdpd.LucyKernel(rc=2.5, dim=3), sdpd.TaitEOS(rho0=1.0, c0=10.0), eta=1.0, kT=0.05)
    return st, model, sdpd.VelocityVerlet(dt=0.01), 21, 0.2, [HomogeneousShearForce()], {"lees_edwards": le}


def moving_disc2d_curved_walls():
    """A disc obstacle translating through a noisy 2D fluid (curved wall with a moving centre:
    the geometry the model reads changes with time; fluid particles are reflected at it)."""
    from sdpd.boundaries.curved import CurvedWalls, CylinderWall
    lattice = sdpd.fluid_state("square", (28, 20), spacing=1.0, rho0=1.0, kT=0.1, seed=22)
    # reflect_depth 0: a particle is put back as soon as it is below the surface (reflections
    # happen within the run, and are counted on the rank of the particle)
    walls = CurvedWalls(lattice.box, [CylinderWall((9.0, 10.0), 3.0, fluid="outside", velocity=(0.5, 0.2))],
                        reflect_depth=0.0)
    st = walls.carve(lattice, 3.0)
    model = sdpd.WallSDPD(sdpd.LucyKernel(rc=3.0, dim=2), sdpd.TaitEOS(rho0=1.0, c0=10.0), eta=1.0, kT=0.1,
                          walls=walls)
    return st, model, sdpd.VelocityVerlet(dt=0.01), 23, 0.2, [], {"walls": walls}


CASES = {f.__name__: f for f in (iso3d_lucy_list, iso2d_quintic_matrix_lambda, iso3d_wendland_cell_walk,
                                 thermal2d_entropy, thermal3d_energy_review_noise, dpd3d_three_types,
                                 dpd3d_cell_walk, mdpd3d, dpde3d, central3d, spin3d, bonds3d,
                                 shear2d_lees_edwards, oscillatory3d_lees_edwards, moving_disc2d_curved_walls)}


def _parts(case):
    """(state, model, integrator, seed, skin, forces, keywords) of a case (keywords: the
    boundary of the sheared cases)."""
    parts = CASES[case]()
    return parts if len(parts) == 7 else (*parts, {})


def serial(case):
    st, model, integ, seed, skin, forces, kw = _parts(case)
    walls = kw.pop("walls", None)
    sim = sdpd.Simulation(st, model, integ, seed=seed, skin=skin, forces=forces, **kw)
    if walls is not None:
        walls.attach(sim)
    return sim


def parallel(case, comm, grid=None):
    st, model, integ, seed, skin, forces, kw = _parts(case)
    return ParallelSimulation(st, model, integ, seed=seed, skin=skin, forces=forces, comm=comm, grid=grid, **kw)


def by_id(sim):
    """The serial simulation's arrays in global-id order, keyed as ParallelSimulation.gather()."""
    st = sim.state
    o = st.sorted_by_id()
    out = {k: getattr(st, k)[o] for k in ("x", "v", "image", "mass", "id", "type")}
    out.update({f"extra/{k}": a[o] for k, a in st.extra.items()})
    out["f"] = sim.f[o]
    if sim.f2 is not None:
        out["f2"] = sim.f2[o]
    if sim.sc is not None:
        out["sc"] = sim.sc[o]
    return out


def on_root_first(comm, build):
    """``build()`` on rank 0 (its serial Simulation compiles the passes into the cache) while the
    other ranks wait without spinning, so that the ranks then load the compiled passes instead of
    all compiling them at once on a machine with fewer cores than ranks.  Returns rank 0's
    result (None elsewhere)."""
    out = build() if comm.Get_rank() == 0 else None
    req = comm.Ibarrier()
    while not req.Test():
        time.sleep(0.02)
    return out


def compare(a, b):
    """{key: max relative difference} over the keys of b; 0.0 everywhere = bit for bit
    (exact equality is also reported)."""
    out = {}
    for k, ref in b.items():
        got = a[k]
        if got.shape != ref.shape:
            out[k] = f"shape {got.shape} vs {ref.shape}"
            continue
        scale = max(float(np.abs(ref).max()), 1e-300)
        out[k] = float(np.abs(got.astype(float) - ref.astype(float)).max() / scale)
        out[k + ":equal"] = bool(np.array_equal(got, ref))
    return out


def report(comm, **kw):
    if comm.Get_rank() == 0:
        print("RESULT " + json.dumps(kw), flush=True)


# ------------------------------------------------------------------ checks
def check_trajectory(comm, steps, cases=None):
    for case in cases or CASES:
        s = on_root_first(comm, lambda: serial(case))
        t0 = time.perf_counter()
        ps = parallel(case, comm)
        first = ps.gather()
        t1 = time.perf_counter()
        ps.run(steps)
        last = ps.gather()
        th = ps.thermo()
        t2 = time.perf_counter()
        if comm.Get_rank() == 0:
            d0 = compare(first, by_id(s))
            t3 = time.perf_counter()
            s.run(steps)
            d1 = compare(last, by_id(s))
            th_s = s.thermo()
            thermo_diff = sorted(k for k in th_s if k not in th or not (th[k] == th_s[k] or th[k] != th[k]))
            # the boundaries' event counts (sheared crossings, wall reflections), summed over the
            # ranks on the view, against the serial ones
            counts = [[b.event_counts() for b in sim.drift_hooks if b.event_counts()] for sim in (ps.view, s)]
            report(comm, case=case, grid=ps.grid, first=d0, last=d1, builds=int(s.engine.nlist.n_builds),
                   thermo_unequal=thermo_diff, event_counts=counts,
                   seconds={"setup": t1 - t0, "parallel": t2 - t1, "serial": time.perf_counter() - t3})
        comm.Barrier()


def check_restart(comm, folder, case="thermal3d_energy_review_noise"):
    path = os.path.join(folder, f"restart-{case}.h5")
    s = on_root_first(comm, lambda: serial(case))
    ps = parallel(case, comm)
    ps.run(100)
    ps.save_checkpoint(path)
    ps.run(100)
    end = ps.gather()
    # the checkpoint on R ranks again
    sim1 = sdpd.load_checkpoint(path)
    pr = ParallelSimulation.from_checkpoint(path, comm=comm)
    pr.run(100)
    end_r = pr.gather()
    pr.update_view()  # (the view's crossing count: the sum over the ranks at this step)
    if comm.Get_rank() == 0:
        sim1.run(100)
        s.run(200)
        crossings = None
        if s.lees_edwards is not None:
            crossings = [int(c) for c in (s.lees_edwards.crossings, sim1.lees_edwards.crossings,
                                          pr.view.lees_edwards.crossings)]
        report(comm, case=case, restart_1=compare(end, by_id(sim1)), restart_r=compare(end_r, end),
               serial=compare(end, by_id(s)), sheared_crossings=crossings)
    comm.Barrier()


def check_crossing(comm, steps=120, every=6):
    """A 3D fluid on a 2 x 2 x 1 grid whose particles carry a vector field tagging them, set in
    the cellular flow v = U (cos(2 pi y / L), cos(2 pi x / L), 0): it carries particles across
    every face of each domain in both directions and diagonally through the four edges (the
    corners of the grid's x-y projection).  Every particle keeps its id, mass, type and field,
    and the run equals the serial one.  Owner changes between gathers are counted by kind."""
    def make():
        st = sdpd.fluid_state("sc", (12, 12, 5), spacing=1.0, rho0=1.0, kT=0.05, seed=21)
        st.mass[:] = 1.0 + 0.001 * (np.arange(st.N) % 7)
        st.type[:] = np.arange(st.N) % 2
        st.type_names = ("A", "B")
        k = 2 * np.pi / 12.0
        st.v[:, 0] += 1.5 * np.cos(k * st.x[:, 1])
        st.v[:, 1] += 1.5 * np.cos(k * st.x[:, 0])
        tag = np.stack([st.id * 1.0, st.mass * 3.0, st.type + 0.5], axis=1)
        st.declare_field(sdpd.fields.Field("tag", "vector", "", "test tag"), tag)
        model = sdpd.IsothermalSDPD(sdpd.LucyKernel(rc=2.0, dim=3), sdpd.TaitEOS(rho0=1.0, c0=10.0), eta=0.05,
                                    kT=0.05)
        return st, model, sdpd.VelocityVerlet(dt=0.01)
    s = on_root_first(comm, lambda: sdpd.Simulation(*make(), seed=3, skin=0.2))
    st, model, integ = make()
    tag0 = st.extra["tag"].copy()
    ps = ParallelSimulation(st, model, integ, seed=3, skin=0.2, comm=comm, grid=(2, 2, 1))
    coords = []
    for _ in range(steps // every):
        ps.run(every)
        g = ps.gather()
        if comm.Get_rank() == 0:
            coords.append(np.minimum(np.floor(g["x"][:, :2] / ps.domains.width[:2]), 1).astype(int))
    g = ps.gather()
    if comm.Get_rank() == 0:
        s.run(steps)
        kinds = {"x face": 0, "y face": 0, "edge": 0}
        for a, b in zip(coords[:-1], coords[1:]):
            moved = a != b
            kinds["x face"] += int((moved[:, 0] & ~moved[:, 1]).sum())
            kinds["y face"] += int((moved[:, 1] & ~moved[:, 0]).sum())
            kinds["edge"] += int((moved[:, 0] & moved[:, 1]).sum())
        report(comm, ids_ok=bool(np.array_equal(g["id"], np.arange(st.N))),
               mass_ok=bool(np.array_equal(g["mass"], 1.0 + 0.001 * (np.arange(st.N) % 7))),
               type_ok=bool(np.array_equal(g["type"], np.arange(st.N) % 2)),
               tag_ok=bool(np.array_equal(g["extra/tag"], tag0)), crossings=kinds,
               serial=compare(g, by_id(s)), migrations=ps.exchange.builds)


class _FailOnRank(Force):
    """Raises in one rank at one step (a test device for the fault behaviour)."""

    def __init__(self, rank, step, name="fail"):
        self.rank, self.step, self.name = rank, step, name
        self.energy = self.virial = None

    def add_to(self, sim, f, want_virial):
        from mpi4py import MPI
        if MPI.COMM_WORLD.Get_rank() == self.rank and sim.step == self.step:
            raise RuntimeError(f"injected failure at step {sim.step}")

    def to_dict(self):
        return {"type": "fail"}


def check_fault(comm, folder):
    path = os.path.join(folder, "fault.h5")
    on_root_first(comm, lambda: serial("iso3d_lucy_list"))
    ps = parallel("iso3d_lucy_list", comm)
    ps.run(20)
    ps.save_checkpoint(path)
    ps.local.forces.append(_FailOnRank(1, 30))
    ps.run(100)
    report(comm, reached=ps.step)  # not reached: the run aborts


def check_guard(comm, folder):
    """A particle kicked to |v| dt = 1.5 spacings after the start: the speed guard trips at
    step 1 on every rank with the serial message, and rank 0 writes the whole system's frame."""
    from sdpd.guards import GuardError, Guards

    def kick(sim, state):
        if np.isin(17, state.id):  # (a row of this domain: owned or a ghost)
            state.v[state.rows_of([17]), 0] = 150.0

    def attempt(sim, state, frame):
        sim.guards = Guards(last_frame=frame)
        kick(sim, state)
        try:
            sim.run(50)
        except GuardError as exc:
            return str(exc)
        return None
    s = on_root_first(comm, lambda: serial("iso3d_lucy_list"))
    msg_s = attempt(s, s.state, os.path.join(folder, "serial.gsd")) if comm.Get_rank() == 0 else None
    ps = parallel("iso3d_lucy_list", comm)
    msg_p = attempt(ps, ps.local.state, os.path.join(folder, "parallel.gsd"))
    raised = comm.gather(msg_p is not None, root=0)
    if comm.Get_rank() == 0:
        import gsd.hoomd
        with gsd.hoomd.open(os.path.join(folder, "serial.gsd")) as a, gsd.hoomd.open(os.path.join(folder, "parallel.gsd")) as b:
            fa, fb = a[-1], b[-1]
            same = bool(np.array_equal(fa.particles.position, fb.particles.position)
                        and np.array_equal(fa.particles.velocity, fb.particles.velocity))
        report(comm, serial=msg_s, parallel=msg_p, every_rank_raised=all(raised), frame_equal=same, step=ps.step)


def main(argv):
    comm = world()
    check = argv[0]
    if check == "trajectory":
        check_trajectory(comm, int(argv[1]) if len(argv) > 1 else 200, argv[2].split(",") if len(argv) > 2 else None)
    elif check == "restart":
        check_restart(comm, argv[1], *argv[2:3])
    elif check == "crossing":
        check_crossing(comm)
    elif check == "guard":
        check_guard(comm, argv[1])
    elif check == "fault":
        check_fault(comm, argv[1])
    else:
        raise SystemExit(f"unknown check {check!r}")


if __name__ == "__main__":
    main(sys.argv[1:])
