"""Cylinder and sphere walls of frozen particles (sdpd.boundaries.curved; docs/walls-and-flows.md): lattice cut,
rigid motion, reflection, no crossing under noise, Taylor-Couette and pipe Poiseuille flow.

Flow tests are in lattice units: Delta = 1, rho0 = 1, Lucy rc = 3 Delta, Tait c0 = 10, eta = 5
(nu = 5), dt = 0.02 (as the built-in flow cases: 0.8 of the viscous limit), wall speeds <= 0.5
(Ma <= 0.05, Re ~ 1).  They are deterministic (kT = 0), so their tolerances are discretisation
errors, set from the resolution checks (marked slow) which show them falling with Delta."""
import numpy as np
import pytest

import sdpd
from sdpd.forces.body import BodyForce
from sdpd.models.wall_sdpd import WallSDPD
from sdpd.boundaries.curved import (CurvedWalls, CylinderWall, SphereWall, pipe_state, taylor_couette_state,
                                taylor_couette_velocity)
from sdpd.boundaries.walls import WallForceLogger

ETA, C0, RC = 5.0, 10.0, 3.0


def _sim(st, walls, kT=0.0, dt=0.02, rc=RC, eta=ETA, seed=1):
    model = WallSDPD(sdpd.LucyKernel(rc, st.dim), sdpd.TaitEOS(1.0, C0, 7.0), eta, kT, walls)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(dt), seed=seed)
    walls.attach(sim)
    return sim


def _polar(walls, state, mask):
    """(rho, u_r, u_theta) of the particles in ``mask`` about the first wall's axis (z)."""
    r = walls.box.minimum_image(state.x[mask] - walls.walls[0].center)
    rho = np.hypot(r[:, 0], r[:, 1])
    v = state.v[mask]
    return rho, (r[:, 0] * v[:, 0] + r[:, 1] * v[:, 1]) / rho, (r[:, 0] * v[:, 1] - r[:, 1] * v[:, 0]) / rho


# ----------------------------------------------------------------------------- geometry
def test_lattice_cut_walls_fill_the_density_sums_and_have_signed_distances():
    """Wall spacing = fluid spacing (one lattice cut by the surfaces): every fluid and every wall
    particle within rc of the fluid has the bulk density; s > 0 in the fluid, < 0 in the walls."""
    st, walls = taylor_couette_state(8.0, 20.0, 1.0, 1.0, RC, omega1=0.05)
    assert st.type_names == ("fluid", "inner", "outer")
    sim = _sim(st, walls)
    s = sim.state
    d = sim.density
    sd = walls.signed_distance(s)
    near = (s.type == 0) | (sd > -RC)
    assert np.allclose(d[near], d[s.type == 0].mean(), rtol=1e-12)
    assert np.all(sd[s.type == 0] > 0) and np.all(sd[s.type != 0] < 0)
    rho, _, _ = _polar(walls, s, s.type == 2)
    assert rho.min() >= 20.0 and rho.max() < 20.0 + 2 * RC  # outer annulus R2 .. R2 + 2 rc
    rho, _, _ = _polar(walls, s, s.type == 1)
    assert rho.max() <= 8.0 and np.sum(s.type == 1) == pytest.approx(np.pi * 64, rel=0.05)
    # a sphere in 3D: solid, its volume in particles
    box_st = sdpd.fluid_state("sc", 16, 1.0, 1.0)
    sph = CurvedWalls(box_st.box, [SphereWall(box_st.box.L / 2, 4.0)])
    st3 = sph.carve(box_st, RC)
    assert np.sum(st3.type == 1) == pytest.approx(4 / 3 * np.pi * 4 ** 3, rel=0.05)
    assert st3.N == box_st.N and st3.type_names == ("fluid", "sphere_obstacle")


def test_validation():
    box = sdpd.Box([30.0, 30.0])
    st = sdpd.fluid_state("square", 30, 1.0, 1.0)
    with pytest.raises(ValueError, match="radius"):
        CylinderWall([15, 15], -1.0)
    with pytest.raises(ValueError, match="fluid"):
        CylinderWall([15, 15], 5.0, fluid="above")
    with pytest.raises(ValueError, match="3D"):
        CurvedWalls(box, [SphereWall([15, 15, 0], 4.0)])
    with pytest.raises(ValueError, match="axis"):
        CurvedWalls(box, [CylinderWall([15, 15], 4.0, axis=0)])
    with pytest.raises(ValueError, match="thinner than rc"):
        CurvedWalls(box, [CylinderWall([15, 15], 10.0, thickness=2.0)]).carve(st, RC)
    with pytest.raises(ValueError, match="needs box edges"):
        CurvedWalls(box, [CylinderWall([15, 15], 13.0)]).carve(st, RC)
    with pytest.raises(ValueError, match="translate along its axis"):
        CylinderWall([15, 15, 0], 5.0, velocity=(1.0, 0.0, 0.0))
    with pytest.raises(TypeError):
        CurvedWalls(box, ["not a wall"])


def test_rotating_wall_stays_in_place_and_translating_obstacle_moves():
    """A rotating wall's particles keep their positions (pinned; axisymmetric surface) and carry
    Omega x (x - c); a translating obstacle's particles drift with U and its centre follows."""
    st = sdpd.fluid_state("square", 30, 1.0, 1.0, kT=0.001, seed=2)
    c = st.box.L / 2
    walls = CurvedWalls(st.box, [CylinderWall(c, 4.0, fluid="outside", velocity=(0.05, 0.02),
                                              angular_velocity=0.1, name="rod")])
    sim = _sim(walls.carve(st, RC), walls, kT=0.001)
    s = sim.state
    o = np.argsort(s.id)
    rod = s.type[o] == 1
    x0 = s.x[o][rod].copy()
    sim.run(50)
    s = sim.state
    o = np.argsort(s.id)
    x1 = s.x[o][rod]
    assert np.allclose(walls.box.minimum_image(x1 - x0)[:, :2], np.array([0.05, 0.02]) * sim.time,
                       atol=1e-12)
    assert np.allclose(walls.walls[0].center[:2], c[:2] + np.array([0.05, 0.02]) * sim.time)
    r = walls.box.minimum_image(x1 - walls.walls[0].center)
    expect = np.array([0.05, 0.02])[None, :] + 0.1 * np.stack([-r[:, 1], r[:, 0]], 1)
    assert np.allclose(s.v[o][rod][:, :2], expect, atol=1e-13)
    assert walls.reflections == 0


def test_fluid_particle_is_reflected_at_a_curved_wall_and_counted():
    """Shot outwards into the outer cylinder: mirrored on its radial line about the reflection
    surface, radial velocity reversed, tangential velocity kept (wall at rest)."""
    st, walls = taylor_couette_state(8.0, 20.0, 1.0, 1.0, RC, omega1=0.0)
    sim = _sim(st, walls)
    s = sim.state
    f = np.nonzero(s.type == 0)[0]
    rho, _, _ = _polar(walls, s, f)
    k = f[np.argmax(rho)]
    pid = s.id[k]
    r = walls.box.minimum_image(s.x[k] - walls.walls[0].center)
    e = r / np.linalg.norm(r)
    s.v[k] = 60.0 * e + 0.3 * np.array([-e[1], e[0], 0.0])
    sim.run(1)
    k = int(np.nonzero(sim.state.id == pid)[0][0])
    assert walls.reflections == 1 and walls.fluid_outside(sim.state) == 0
    rho, ur, ut = _polar(walls, sim.state, np.array([k]))
    print(f"after the reflection: rho = {rho[0]:.3f}, u_r = {ur[0]:.2f}, u_theta = {ut[0]:.3f}")
    assert rho[0] < 20.0 + walls.reflect_depth and ur[0] < 0.0  # came back, moving inwards
    assert abs(ut[0] - 0.3) < 0.1  # tangential velocity kept up to one kick


# ----------------------------------------------------------------------------- flows
def _couette_profile(F, kT=0.0, t_start=6.0, t_end=10.0, nsamp=40, nbins=12):
    """2D Taylor-Couette between R1 = 8 (solid, rotating at U/R1, U = 0.5) and R2 = 20 (fixed),
    in units where the coarse spacing is 1 and the spacing is 1/F (rc = 3/F, dt = 0.02/F^2).
    Averages u_theta over [t_start, t_end] in units of the slowest decay time
    tau = (gap/pi)^2/nu.  Returns (relative L2 error of the binned profile, u/u_exact per bin,
    torque on the outer cylinder / the Navier-Stokes value, the same for the inner one, walls)."""
    R1, R2, U = 8.0, 20.0, 0.5
    dx, om = 1.0 / F, U / R1
    st, walls = taylor_couette_state(R1, R2, dx, 1.0, RC * dx, om, kT=kT, seed=1)
    dt = 0.02 * dx * dx
    sim = _sim(st, walls, kT=kT, dt=dt, rc=RC * dx)
    tau = ((R2 - R1) / np.pi) ** 2 / ETA
    sim.run(int(round(t_start * tau / dt)))
    edges = np.linspace(R1, R2, nbins + 1)
    fine = np.linspace(R1, R2, 24001)
    exact = np.array([taylor_couette_velocity(fine[(fine >= a) & (fine < b)], R1, R2, om).mean()
                      for a, b in zip(edges[:-1], edges[1:])])
    acc, cnt, torque = np.zeros(nbins), np.zeros(nbins), []
    every = max(1, int(round((t_end - t_start) * tau / dt / nsamp)))
    for _ in range(nsamp):
        sim.run(every)
        s = sim.state
        rho, _, ut = _polar(walls, s, s.type == 0)
        k = np.clip(np.searchsorted(edges, rho) - 1, 0, nbins - 1)
        acc += np.bincount(k, ut, nbins)
        cnt += np.bincount(k, None, nbins)
        torque.append(walls.torques(s, sim.f)[:, 2])
    u = acc / cnt
    err = float(np.sqrt(np.mean((u - exact) ** 2) / np.mean(exact ** 2)))
    B = om * R1 ** 2 * R2 ** 2 / (R2 ** 2 - R1 ** 2)
    T = np.mean(torque, axis=0) / (4 * np.pi * ETA * B)  # |torque| = 4 pi eta B per unit length
    return err, u / exact, float(T[1]), float(-T[0]), walls


def test_taylor_couette_profile_2d():
    """u_theta(r) = A r + B/r within 4% (L2) at R1 = 8 Delta, gap 12 Delta = 4 rc (measured
    2.5%; 0.9% at half the spacing, test_taylor_couette_resolution), the torque on the fixed outer
    cylinder 4 pi eta B within 6% (measured 3%), no reflection.  Without the rigid-rotation
    term Omega x r_AB of the no-slip velocity the error is 11% (profile 10% low)."""
    err, ratio, t_out, t_in, walls = _couette_profile(1)
    print(f"Taylor-Couette F=1: L2 = {err:.4f}, u/u_exact = {np.round(ratio, 3)}, torque outer "
          f"{t_out:.4f}, inner {t_in:.4f}")
    assert err < 0.04
    assert abs(t_out - 1.0) < 0.06
    assert walls.reflections == 0


@pytest.mark.slow
def test_taylor_couette_resolution():
    """Halving Delta (R1 = 16, R2 = 40 spacings, rc = 3 Delta): the L2 error falls from 2.5%
    to 0.9% (observed order ~1.4); the torque on the outer cylinder is 4 pi eta B within 3%; on
    the inner one ER-SDPD's non-symmetric stress eta grad v (docs/model.md; 2D, b = 0) predicts
    2 pi eta (A R1^2 - B), i.e. (R1^2 + R2^2)/(2 R2^2) = 0.58 of the Navier-Stokes value."""
    e1 = _couette_profile(1)[0]
    e2, ratio, t_out, t_in, walls = _couette_profile(2)
    print(f"Taylor-Couette L2: {e1:.4f} -> {e2:.4f}; torque outer {t_out:.4f}, inner {t_in:.4f}")
    assert e2 < 0.015 and e1 / e2 > 1.8
    assert abs(t_out - 1.0) < 0.03
    assert t_in == pytest.approx((8.0 ** 2 + 20.0 ** 2) / (2 * 20.0 ** 2), rel=0.04)
    assert walls.reflections == 0


def test_no_fluid_crosses_curved_walls_with_noise():
    """kT = 0.01 (thermal speed 0.1), both cylinders, the inner one rotating, 4000 steps: no
    fluid particle goes deeper than reflect_depth = Delta/2 below a surface (none reflected).
    The deepest excursion into a dimple of the lattice-cut wall is printed (measured ~ -0.2)."""
    st, walls = taylor_couette_state(8.0, 20.0, 1.0, 1.0, RC, omega1=0.5 / 8.0, kT=0.01, seed=4)
    sim = _sim(st, walls, kT=0.01, seed=4)
    deepest = np.inf
    for _ in range(40):
        sim.run(100)
        deepest = min(deepest, walls.min_distance(sim.state))
    print(f"deepest fluid particle: s = {deepest:.3f}; reflections {walls.reflections}")
    assert walls.reflections == 0 and walls.fluid_outside(sim.state) == 0
    assert deepest > -walls.reflect_depth


def _pipe_profile(R, t_start=3.0, t_end=5.0, nsamp=20, nbins=8):
    """3D Poiseuille in a pipe of radius R (spacings), 7 cells long, driven by g along z with
    u_max = g R^2/(4 nu) = 0.5, started from the analytic profile; averages u_z over
    [t_start, t_end] decay times tau = R^2/(j_01^2 nu) of the slowest mode (by t_start the
    start's deviation from the discrete steady state has decayed to e^-3 of itself, ~0.1% of
    u).  Returns (relative L2 error weighted by the particles per bin, u/u_exact per bin, walls)."""
    st, walls = pipe_state(R, 7, 1.0, 1.0, RC)
    g = 0.5 * 4 * ETA / R ** 2
    f = st.type == 0
    r = walls.box.minimum_image(st.x[f] - walls.walls[0].center)
    st.v[f, 2] += g * (R * R - r[:, 0] ** 2 - r[:, 1] ** 2) / (4 * ETA)
    sim = _sim(st, walls)
    sim.add_force(BodyForce([0.0, 0.0, g], types=[0]))
    tau = R ** 2 / (2.404826 ** 2 * ETA)
    sim.run(int(round(t_start * tau / 0.02)))
    edges = np.linspace(0.0, R, nbins + 1)
    fine = np.linspace(0.0, R, 24001)
    exact = []
    for a, b in zip(edges[:-1], edges[1:]):
        r = fine[(fine >= a) & (fine < b)]
        exact.append(np.sum(g * (R * R - r * r) / (4 * ETA) * r) / np.sum(r))  # area-weighted
    exact = np.array(exact)
    acc, cnt = np.zeros(nbins), np.zeros(nbins)
    every = max(1, int(round((t_end - t_start) * tau / 0.02 / nsamp)))
    for _ in range(nsamp):
        sim.run(every)
        s = sim.state
        f = s.type == 0
        rho, _, _ = _polar(walls, s, f)
        k = np.clip(np.searchsorted(edges, rho) - 1, 0, nbins - 1)
        acc += np.bincount(k, s.v[f, 2], nbins)
        cnt += np.bincount(k, None, nbins)
    u = acc / cnt
    err = float(np.sqrt(np.sum(cnt * (u - exact) ** 2) / np.sum(cnt * exact ** 2)))
    return err, u / exact, walls


def test_pipe_poiseuille_3d():
    """u_z(r) = g (R^2 - r^2)/(4 nu) within 3% (L2) at R = 9 Delta = 3 rc (measured 1.4%; 4.0% at
    R = 6 Delta, test_pipe_poiseuille_resolution), no reflection."""
    err, ratio, walls = _pipe_profile(9.0)
    print(f"pipe R=9: L2 = {err:.4f}, u/u_exact = {np.round(ratio, 3)}")
    assert err < 0.03
    assert walls.reflections == 0


@pytest.mark.slow
def test_pipe_poiseuille_resolution():
    """R/Delta = 6 -> 9 -> 12 at rc = 3 Delta: the error falls at each refinement."""
    errs = [_pipe_profile(R)[0] for R in (6.0, 9.0, 12.0)]
    print("pipe L2 errors at R = 6, 9, 12:", np.round(errs, 4))
    assert errs[0] > errs[1] > errs[2] and errs[2] < 0.015


def test_wall_force_logger_on_an_obstacle_balances_the_body_force():
    """A fixed rod (2D cylinder obstacle) in a periodic box with a body force on the fluid: in the
    steady state the rod holds the fluid back with the whole body force (the drag), and the
    logger names its columns after the walls."""
    st = sdpd.fluid_state("square", 24, 1.0, 1.0)
    walls = CurvedWalls(st.box, [CylinderWall(st.box.L / 2, 4.0, fluid="outside", name="rod")])
    sim = _sim(walls.carve(st, RC), walls)
    g = 2e-3
    sim.add_force(BodyForce([g, 0.0, 0.0], types=[0]))
    log = WallForceLogger(walls, period=10)
    sim.loggers.append(log)
    sim.run(2500)
    (F,) = log.mean(start_step=1500)
    total = sim.state.mass[sim.state.type == 0].sum() * g
    assert log.names == ("rod",) and log.array().shape[1] == 5
    assert F[0] == pytest.approx(total, rel=0.02) and abs(F[1]) < 0.02 * total
