"""Rigid bodies in a Lees-Edwards box and the stress they carry (sdpd.boundaries.bodies,
sdpd.boundaries.rigid_motion, docs/colloids.md "Suspensions in shear")."""
import numpy as np
import pytest

import sdpd
from sdpd.boundaries.bodies import RigidSpheres
from sdpd.boundaries.lees_edwards import peculiar_velocities

RC = 2.5


def _sheared_disc(gdot, center, drift, kT=0.01, n=20, seed=3):
    """A 2D central-force fluid (square lattice, spacing 1, kT, dt = 0.02) on the profile
    u_x = gdot (y - L_y/2) with a free disc (a = 3, centred on the lattice site ``center``), fluid
    and disc moving along y at ``drift`` (the fluid's mean y velocity set to it exactly), so that
    the disc is carried across the y boundary without drag."""
    st0 = sdpd.fluid_state("square", n, spacing=1.0, rho0=1.0, kT=kT, seed=seed)
    Ly = st0.box.L[1]
    st0.v[:, 0] += gdot * (st0.x[:, 1] - 0.5 * Ly)
    st0.v[:, 1] += drift - st0.v[:, 1].mean()
    u_c = gdot * (center[1] - 0.5 * Ly)
    bodies = RigidSpheres(st0.box, [center], 3.0, velocities=[[u_c, drift]],
                          angular_velocities=[[0.0, 0.0, -0.5 * gdot]])
    st = bodies.carve(st0)
    fl = st.type == 0
    st.v[fl, 1] += drift - float(st.v[fl, 1].mean())
    kernel, eos = sdpd.LucyKernel(rc=RC, dim=2), sdpd.TaitEOS(rho0=1.0, c0=10.0)
    model = sdpd.WallCentralSDPD(kernel, eos, 1.0, kT, bodies)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(dt=0.02), seed=seed,
                          lees_edwards=sdpd.LeesEdwards(gdot))
    bodies.attach(sim)
    return sim, bodies


def _momentum_about_profile(sim, bodies, gdot):
    """sum_fluid m (v - u(y)) + M (V - u(R_y)), u_x = gdot (y - L_y/2)."""
    st = sim.state
    fl = st.type == 0
    p = (st.mass[fl, None] * peculiar_velocities(st, gdot)[fl]).sum(0)
    V = bodies.V[0].copy()
    V[0] -= gdot * (bodies.R[0, 1] - 0.5 * st.box.L[1])
    return p + bodies.M[0] * V


def _body_radii(sim, bodies):
    """|x_k - R| of the body's particles (sheared minimum image), in the order of their ids."""
    st = sim.state
    idx = np.flatnonzero(st.type != 0)
    idx = idx[np.argsort(st.id[idx])]
    return np.linalg.norm(bodies.images.minimum_image(st.x[idx] - bodies.R[0])[0], axis=1)


def test_body_crosses_the_sheared_boundary_rigidly_conserving_momentum_about_the_profile():
    """A disc on the site y = 19.25 of a sheared 20 x 20 box (gdot = 0.05, kT = 0.01), fluid and
    disc carried up at 0.5: within 100 steps (t = 2) its centre crosses the upper boundary; at
    every step its particles keep their distances to the centre (the sheared minimum image, to
    1e-10), and the momentum about the profile P = sum m (v - u(y)) of fluid plus disc follows
    P_x(t) = P_x(0) - gdot p_y t, P_y(t) = P_y(0) (u(y) moves with the y momentum p_y; every wrap,
    of a fluid particle or of the centre, shifts v_x and u(y) alike) to 1e-12 of the momentum
    scale sum m |v|."""
    gdot = 0.05
    sim, bodies = _sheared_disc(gdot, [10.25, 19.25], 0.5)
    r0 = _body_radii(sim, bodies)
    p0 = _momentum_about_profile(sim, bodies, gdot)
    p_y = p0[1]
    scale = float(np.sum(sim.state.mass * np.linalg.norm(sim.state.v, axis=1)))
    crossed = False
    for _ in range(100):
        sim.run(1)
        assert np.abs(_body_radii(sim, bodies) - r0).max() < 1e-10
        p = _momentum_about_profile(sim, bodies, gdot)
        expected = p0 - np.array([gdot * p_y * sim.time, 0.0, 0.0])
        assert np.abs(p - expected).max() < 1e-12 * scale, (p - expected, scale)
        crossed = crossed or bodies.R[0, 1] < 1.0
    assert crossed, bodies.R[0]


def test_body_velocity_jumps_by_the_shear_when_it_crosses():
    """The centre's wrap across y = L_y (s = 1): y -= L_y, V_x -= gdot L_y; its velocity about
    the profile does not jump (to one step's change, 1e-3)."""
    gdot = 0.05
    sim, bodies = _sheared_disc(gdot, [10.25, 19.25], 0.5, kT=0.0)
    Ly = sim.state.box.L[1]
    prev = None
    for _ in range(100):
        before = (bodies.R[0].copy(), bodies.V[0].copy())
        sim.run(1)
        if bodies.R[0, 1] < before[0][1] - 0.5 * Ly:  # crossed this step
            prev = before
            break
    assert prev is not None
    jump = bodies.V[0, 0] - prev[1][0]
    assert abs(jump + gdot * Ly) < 1e-3, jump
    rel_before = prev[1][0] - gdot * (prev[0][1] - 0.5 * Ly)
    rel_after = bodies.V[0, 0] - gdot * (bodies.R[0, 1] - 0.5 * Ly)
    assert abs(rel_after - rel_before) < 1e-3, (rel_before, rel_after)


@pytest.mark.parametrize("dim", [2, 3])
def test_body_at_rest_carries_the_fluid_pressure(dim):
    """A body cut from a fluid at rest on a perfect lattice (kT = 0, Tait with background pressure
    p_b = 5): every particle's net force is zero, so the missing body-body pairs' virial equals
    the constraint virial -sum r_k (x) f_k, and the pressure tensor with the body equals the
    pure fluid's to round-off (1e-12 relative).  Without the constraint virial it would be low by
    about phi p_b (checked: more than phi p_b / 2)."""
    n = 20 if dim == 2 else 12
    lat = sdpd.fluid_state("square" if dim == 2 else "sc", n, spacing=1.0, rho0=1.0, kT=0.0)
    x = lat.x[:, :dim]
    c = x[np.argmin(np.linalg.norm(x - 0.5 * n, axis=1))]
    kernel = sdpd.LucyKernel(rc=RC, dim=dim)
    eos = sdpd.TaitEOS(rho0=1.0, c0=10.0, background_pressure=5.0)

    fluid = sdpd.Simulation(lat.copy(), sdpd.IsothermalSDPD(kernel, eos, 1.0, 0.0), sdpd.VelocityVerlet(dt=0.01))
    bodies = RigidSpheres(lat.box, [c], 3.0)
    st = bodies.carve(lat.copy())
    sim = sdpd.Simulation(st, sdpd.WallCentralSDPD(kernel, eos, 1.0, 0.0, bodies), sdpd.VelocityVerlet(dt=0.01))
    bodies.attach(sim)
    P_fluid = fluid.thermo()["P_total"]
    P_body = sim.thermo()["P_total"]
    phi = float(np.sum(st.type != 0)) / st.N
    assert abs(P_fluid - 5.0) < 0.05 * 5.0
    assert abs(P_body / P_fluid - 1) < 1e-12, (P_body, P_fluid)
    W = bodies.virial(sim)
    without = P_body - np.trace(W[:dim, :dim]) / (dim * st.box.volume)
    assert P_fluid - without > 0.5 * phi * P_fluid, (without, P_fluid, phi)


def test_gsd_frames_carry_the_bodies(tmp_path):
    """A GSD frame of a suspension logs each row's body index and the bodies' state: the body
    particles of the frame are the ones with ``log/particles/body`` = 0, their mass-weighted
    centre (minimum image about the logged centre) is the logged position, the quaternion is a
    unit one and the logged velocity and angular velocity are the body's at that step."""
    import gsd.hoomd
    gdot = 0.05
    sim, bodies = _sheared_disc(gdot, [8.25, 19.25], 0.5, n=20)
    path = tmp_path / "t.gsd"
    sim.writers.append(sdpd.GSDWriter(path, period=50))
    sim.run(100)
    sim.writers[-1].close()
    with gsd.hoomd.open(path) as traj:
        fr = traj[-1]
    assert fr.configuration.step == 100
    body = fr.log["particles/body"]
    assert body.shape == (sim.state.N,)
    assert int(np.sum(body == 0)) == int(np.sum(sim.state.type != 0)) and set(np.unique(body)) == {-1, 0}
    assert np.all(fr.particles.typeid[body == 0] == 1)
    L = np.array([20.0, 20.0])
    R = fr.log["bodies/position"][0, :2] + 0.5 * L + fr.log["bodies/image"][0, :2] * L
    np.testing.assert_allclose(R, bodies.R[0, :2], atol=1e-12)
    x = fr.particles.position[body == 0, :2].astype(float)
    d = bodies.images.minimum_image(np.c_[x - (R - 0.5 * L), np.zeros(len(x))])[0][:, :2]
    assert np.abs(d.mean(0)).max() < 1e-5  # the centre of the equal-mass particles (float32 positions)
    assert abs(np.linalg.norm(fr.log["bodies/orientation"][0]) - 1) < 1e-12
    np.testing.assert_allclose(fr.log["bodies/velocity"][0], bodies.V[0], rtol=0, atol=0)
    np.testing.assert_allclose(fr.log["bodies/angular_velocity"][0], bodies.angular_velocity()[0], atol=0)
    assert fr.log["bodies/moment_inertia"].shape == (1, 3) and fr.log["bodies/force"].shape == (1, 3)


@pytest.mark.parametrize("shear", [0.0, 0.3])
def test_near_lists_match_the_minimum_image_and_cross3_matches_numpy(shear):
    """BodyImages.near (compiled, used by the bodies' geometry) selects exactly the particles
    that the NumPy minimum image puts within the reach, periodic and across a sheared boundary
    whose offset is not a lattice shift; cross3 gives np.cross's bits."""
    from sdpd.boundaries.rigid_motion import BodyImages, cross3

    rng = np.random.default_rng(5)
    box = sdpd.Box([12.0, 10.0, 8.0])
    x = rng.uniform(0, 1, (3000, 3)) * box.L
    le = None
    if shear:
        le = sdpd.LeesEdwards(shear)
        le.time = 1.37
    images = BodyImages(box, le)
    centres = np.array([[0.3, 9.8, 4.0], [11.9, 0.1, 7.9], [6.0, 5.0, 4.0], [25.0, -13.0, 2.0]])
    reach = np.array([3.0, 2.5, 4.0, 3.5])
    for k, idx in enumerate(images.near(x, centres, reach)):
        d, _ = images.minimum_image(x - centres[k])
        want = np.nonzero(np.sqrt(np.einsum("ij,ij->i", d, d)) <= reach[k])[0]
        np.testing.assert_array_equal(idx, want)
    a, b = rng.normal(size=3), rng.normal(size=(50, 3))
    assert np.array_equal(cross3(a, b), np.cross(a, b))
    assert np.array_equal(cross3(b, b[::-1]), np.cross(b, b[::-1]))
