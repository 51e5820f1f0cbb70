"""Rigid spheres and discs moving with the fluid (sdpd.boundaries.bodies, docs/colloids.md): the
free rotation, the rigidity of a body, and the exact conservation of momentum and angular
momentum of fluid plus bodies."""
import math

import numpy as np
import pytest

import sdpd
from _helpers import rotating_cluster
from sdpd.boundaries.bodies import RigidSpheres, quaternion_matrix
from sdpd.boundaries.rigid_motion import free_rotation

RC, KT = 2.5, 0.01


def _cluster_with_body(dim, radius, body_radius, omega, kind, seed=2):
    """A free fluid droplet (disc or ball, lattice spacing 1) in rigid rotation about z with
    thermal velocities, a rigid body of radius ``body_radius`` at its centre rotating with it,
    in a box wide enough that no pair reaches across a boundary."""
    x, v, side = rotating_cluster(dim, radius, omega, KT, RC, seed)
    c = np.full(dim, 0.5 * side)
    box = sdpd.Box([side] * dim)
    st0 = sdpd.State(box, x, v=v, mass=1.0)
    bodies = RigidSpheres(box, [c], body_radius, angular_velocities=[[0.0, 0.0, omega]])
    st = bodies.carve(st0)
    kernel, eos = sdpd.LucyKernel(rc=RC, dim=dim), sdpd.TaitEOS(rho0=1.0, c0=10.0)
    if kind == "central":
        model, integ = sdpd.WallCentralSDPD(kernel, eos, 1.0, KT, bodies), sdpd.VelocityVerlet(dt=0.005)
    elif kind == "spin":
        model, integ = sdpd.WallSpinSDPD(kernel, eos, 1.0, KT, 1.0, bodies), sdpd.SpinVerlet(dt=0.005)
    else:
        model, integ = sdpd.WallSDPD(kernel, eos, 1.0, KT, bodies), sdpd.VelocityVerlet(dt=0.005)
    sim = sdpd.Simulation(st, model, integ, seed=seed)
    bodies.attach(sim)
    return sim, bodies, side


def _totals(sim, bodies):
    """(momentum, angular momentum about the box centre) of the fluid plus the bodies."""
    st = sim.state
    fl = st.type == 0
    c = 0.5 * st.box.L[: st.dim]
    p = (st.mass[fl, None] * st.v[fl]).sum(0) + bodies.momentum()
    r = st.unwrapped()[fl]
    r[:, : st.dim] -= c
    L = (st.mass[fl, None] * np.cross(r, st.v[fl])).sum(0) + bodies.angular_momentum(c)
    spin = sim.model.spin_angular_momenta(st)
    if spin is not None:
        L[2] += float(np.sum(spin[fl])) if st.dim == 2 else 0.0
        if st.dim == 3:
            L += spin[fl].sum(0)
    return p, L


@pytest.mark.parametrize("kind,dim", [("central", 2), ("spin", 2), ("central", 3)])
def test_fluid_and_body_conserve_momentum_and_angular_momentum(kind, dim):
    """A free droplet with a rigid body at its centre, all in rigid rotation, noise on (kT =
    0.01): the total momentum and angular momentum of fluid plus body (plus the fluid's spins)
    are conserved to 1e-12 relative per step over 100 steps; the body's own angular momentum
    changes (the fluid's thermal forces reach it)."""
    radius, a = (8.5, 3.0) if dim == 2 else (4.9, 2.0)
    sim, bodies, side = _cluster_with_body(dim, radius, a, 0.05, kind)
    p0, L0 = _totals(sim, bodies)
    Lb0 = bodies.L.copy()
    scale_p = float(np.sum(sim.state.mass * np.linalg.norm(sim.state.v, axis=1)))
    worst_L = worst_p = 0.0
    for _ in range(100):
        sim.run(1)
        p, L = _totals(sim, bodies)
        worst_p = max(worst_p, float(np.abs(p - p0).max()))
        worst_L = max(worst_L, float(np.abs(L - L0).max()))
    assert bodies.reflections == 0
    assert worst_p < 1e-12 * scale_p
    assert worst_L < 1e-11 * abs(L0[2])
    assert abs(bodies.L[0, 2] - Lb0[0, 2]) > 1e-6 * abs(Lb0[0, 2])


def test_espanol_revenga_fluid_with_body_loses_angular_momentum():
    """The same droplet with the Español-Revenga friction: its non-central pairs damp the
    rotation, and the total angular momentum changes by more than 1e-4 in 100 steps."""
    sim, bodies, _ = _cluster_with_body(2, 8.5, 3.0, 0.05, "er")
    _, L0 = _totals(sim, bodies)
    sim.run(100)
    _, L = _totals(sim, bodies)
    assert abs(L[2] / L0[2] - 1) > 1e-4


def test_body_stays_rigid_and_rotates_at_its_angular_velocity():
    """A 3D body alone (no fluid pairs act on it): it keeps its shape to round-off, its angular
    momentum exactly, and its particles turn at omega: after time t every body-frame vector is
    rotated by |omega| t about omega (a sphere cut about a lattice site has an isotropic inertia
    tensor, whose free rotation is exact)."""
    box = sdpd.Box([16.0] * 3)
    x, _ = sdpd.lattice("sc", 16, 1.0)
    c = x[np.argmin(np.linalg.norm(x - 8.0, axis=1))]  # a lattice site
    x = x[np.linalg.norm(box.minimum_image(x - c), axis=1) <= 3.0]
    om = np.array([0.02, -0.03, 0.05])
    bodies = RigidSpheres(box, [c], 3.0, velocities=[[0.1, 0.0, -0.05]], angular_velocities=[om])
    st = bodies.carve(sdpd.State(box, x, v=np.zeros_like(x)))
    assert np.ptp(bodies.inertia) < 1e-12 * bodies.inertia.max()
    kernel, eos = sdpd.LucyKernel(rc=RC, dim=3), sdpd.TaitEOS(rho0=1.0, c0=10.0)
    sim = sdpd.Simulation(st, sdpd.WallSDPD(kernel, eos, 1.0, 0.0, bodies), sdpd.VelocityVerlet(dt=0.01))
    bodies.attach(sim)
    x0 = sim.state.unwrapped()[np.argsort(sim.state.id)]
    L0, R0 = bodies.L.copy(), bodies.R.copy()
    assert np.allclose(bodies.angular_velocity()[0], om, rtol=1e-12, atol=1e-15)
    sim.run(200)
    t = sim.time
    x1 = sim.state.unwrapped()[np.argsort(sim.state.id)]
    assert np.array_equal(bodies.L, L0)
    assert np.allclose(bodies.R, R0 + t * np.array([0.1, 0.0, -0.05]), atol=1e-12)
    d0 = np.linalg.norm(x0[:, None] - x0[None], axis=2)
    d1 = np.linalg.norm(x1[:, None] - x1[None], axis=2)
    assert np.abs(d1 - d0).max() < 1e-12
    # Rodrigues: the rotation by |omega| t about omega
    w = np.linalg.norm(om)
    k = om / w
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    Rot = np.eye(3) + math.sin(w * t) * K + (1 - math.cos(w * t)) * K @ K
    c0, c1 = R0[0], bodies.R[0]
    assert np.abs((x1 - c1) - (x0 - c0) @ Rot.T).max() < 1e-10


def test_free_asymmetric_rotation_is_second_order():
    """The DLM splitting of an asymmetric top (principal moments 1, 2, 3) keeps L exactly and
    the kinetic energy to O(dt^2); its orientation after t = 5 converges at second order against
    a dt/64 reference (error ratio 4 +- 0.5 between dt and dt/2)."""
    box = sdpd.Box([20.0] * 3)

    def final_q(dt, steps):
        b = RigidSpheres(box, [[10.0, 10.0, 10.0]], 2.0)
        b.inertia = np.array([[1.0, 2.0, 3.0]])
        b.M = np.array([1.0])
        b.L = np.array([[0.3, 1.0, 0.2]])
        L0 = b.L.copy()
        E0 = 0.5 * float(np.sum(b.L * b.angular_velocity()))
        for _ in range(steps):
            b.q = free_rotation(b.q, b.L, b.inertia, 3, dt)
        assert np.array_equal(b.L, L0)
        E = 0.5 * float(np.sum(b.L * b.angular_velocity()))
        return quaternion_matrix(b.q)[0], abs(E / E0 - 1)

    ref, _ = final_q(0.1 / 64, 50 * 64)
    (q1, e1), (q2, e2) = final_q(0.1, 50), final_q(0.05, 100)
    err1, err2 = np.abs(q1 - ref).max(), np.abs(q2 - ref).max()
    assert 3.5 < err1 / err2 < 4.5
    assert e1 < 1e-2 and e2 < e1


def test_fixed_body_feels_the_drag_and_the_logger_writes_it(tmp_path):
    """A body held fixed in a 2D periodic fluid driven by a body force: it does not move, the
    force the fluid exerts on it points along the flow, and RigidBodyLogger writes one row per
    sample with the columns it declares."""
    from sdpd.boundaries.bodies import RigidBodyLogger
    lat = sdpd.fluid_state("square", 16, spacing=1.0, rho0=1.0)
    c = lat.x[np.argmin(np.linalg.norm(lat.x[:, :2] - 8.0, axis=1))][:2]
    bodies = RigidSpheres(lat.box, [c], 3.0, fixed=True)
    st = bodies.carve(lat)
    kernel, eos = sdpd.LucyKernel(rc=RC, dim=2), sdpd.TaitEOS(rho0=1.0, c0=10.0)
    sim = sdpd.Simulation(st, sdpd.WallSDPD(kernel, eos, 1.0, 0.0, bodies), sdpd.VelocityVerlet(dt=0.01))
    bodies.attach(sim)
    sim.add_force(sdpd.BodyForce(0.01, types=[0]))
    log = RigidBodyLogger(bodies, period=20, filename=str(tmp_path / "bodies.csv"))
    sim.loggers.append(log)
    R0 = bodies.R.copy()
    sim.run(200)
    log.close()
    assert np.array_equal(bodies.R, R0) and not bodies.V.any() and not bodies.L.any()
    rows = log.array()
    assert rows.shape == (11, len(RigidBodyLogger.COLUMNS))
    Fx = rows[:, RigidBodyLogger.COLUMNS.index("Fx")]
    assert Fx[-1] > 0 and abs(rows[-1, RigidBodyLogger.COLUMNS.index("Fy")]) < 1e-6 * Fx[-1]
    text = (tmp_path / "bodies.csv").read_text().splitlines()
    assert text[0].split(",") == list(RigidBodyLogger.COLUMNS) and len(text) == 12


def test_bad_input_is_refused():
    box = sdpd.Box([10.0, 10.0])
    with pytest.raises(ValueError, match="centers"):
        RigidSpheres(box, [[1.0, 2.0, 3.0]], 2.0)
    with pytest.raises(ValueError, match="radii"):
        RigidSpheres(box, [[5.0, 5.0]], -1.0)
    with pytest.raises(ValueError, match="z component"):
        RigidSpheres(box, [[5.0, 5.0]], 2.0, angular_velocities=[[1.0, 0.0, 0.0]])
    lat = sdpd.fluid_state("square", 10, spacing=1.0, rho0=1.0)
    with pytest.raises(ValueError, match="overlaps"):
        RigidSpheres(lat.box, [[5.0, 5.0], [6.0, 5.0]], 2.0).carve(lat)
    with pytest.raises(ValueError, match="does not fit"):
        RigidSpheres(lat.box, [[5.0, 5.0]], 5.0).carve(lat)


def test_checkpoint_restart_with_bodies_is_bit_identical(tmp_path):
    """A noisy droplet with a body, 30 steps, against 12 steps + checkpoint (the bodies' arrays
    in its extras) + load + 18 steps: the same particles and the same body state, bit for bit."""
    from sdpd.io import load_checkpoint, read_checkpoint_extras, save_checkpoint
    ref, bref, _ = _cluster_with_body(2, 8.5, 3.0, 0.05, "central")
    ref.run(30)
    sim, bodies, side = _cluster_with_body(2, 8.5, 3.0, 0.05, "central")
    sim.run(12)
    path = tmp_path / "c.h5"
    save_checkpoint(sim, path, extras={"bodies": bodies.saved_arrays()})
    box = sdpd.Box([side] * 2)
    b2 = RigidSpheres(box, [[0.5 * side] * 2], 3.0)
    kernel, eos = sdpd.LucyKernel(rc=RC, dim=2), sdpd.TaitEOS(rho0=1.0, c0=10.0)
    model = sdpd.WallCentralSDPD(kernel, eos, 1.0, KT, b2)
    sim2 = load_checkpoint(path, model=model, drift_hooks=[b2])
    b2.restore_arrays(read_checkpoint_extras(path)["bodies"], sim2)
    sim2.run(18)
    a, b = np.argsort(ref.state.id), np.argsort(sim2.state.id)
    assert np.array_equal(ref.state.x[a], sim2.state.x[b]) and np.array_equal(ref.state.v[a], sim2.state.v[b])
    for name in ("R", "V", "q", "L"):
        assert np.array_equal(getattr(bref, name), getattr(b2, name)), name


def test_contact_repulsion_keeps_bodies_apart_and_momentum():
    """Two discs (a = 2) flying at each other at 0.1 each in an empty box, contact stiffness 10
    over one spacing: they bounce without touching (the smallest gap stays above 0.5, the spring's
    turning point for their kinetic energy), the total momentum stays 0 to round-off and the
    velocities come out reversed to 1% (a conservative spring under velocity Verlet)."""
    x, box = sdpd.lattice("square", 24, 1.0)
    c1 = x[np.argmin(np.linalg.norm(x - [7.0, 12.0], axis=1))]
    c2 = x[np.argmin(np.linalg.norm(x - [17.0, 12.0], axis=1))]
    keep = (np.linalg.norm(x - c1, axis=1) <= 2.0) | (np.linalg.norm(x - c2, axis=1) <= 2.0)
    st0 = sdpd.State(box, x[keep], v=np.zeros((int(keep.sum()), 2)))
    bodies = RigidSpheres(box, [c1, c2], 2.0, velocities=[[0.1, 0.0], [-0.1, 0.0]], contact_stiffness=10.0)
    st = bodies.carve(st0)
    kernel, eos = sdpd.LucyKernel(rc=RC, dim=2), sdpd.TaitEOS(rho0=1.0, c0=10.0)
    sim = sdpd.Simulation(st, sdpd.WallSDPD(kernel, eos, 1.0, 0.0, bodies), sdpd.VelocityVerlet(dt=0.01))
    bodies.attach(sim)
    gaps = []
    for _ in range(100):
        sim.run(10)
        d = np.linalg.norm(bodies.R[0] - bodies.R[1])
        gaps.append(d - 4.0)
        assert np.abs(bodies.momentum()).max() < 1e-14
    assert min(gaps) > 0.5
    assert np.allclose(bodies.V[:, 0], [-0.1, 0.1], rtol=0.01)
