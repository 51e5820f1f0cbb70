"""Driven flows between frozen-particle walls and without walls (docs/walls-and-flows.md).

Poiseuille (deterministic, kT = 0): 2D channel of width H = 30 Delta with rc = 3 Delta
(rc/H = 0.1), Lucy kernel, Tait c0 = 1 against v_max = 0.01 (Ma = 0.01), Morris walls.
Errors are relative L2 norms over the fluid particles, ||u - u_exact|| / ||u_exact||.
"""
import numpy as np
import pytest

import sdpd
from sdpd.analysis.reference_flows import couette_profile, poiseuille_profile, poiseuille_transient, reverse_poiseuille_profile
from sdpd.forces.body import BodyForce, ReversePoiseuilleForce
from sdpd.models.wall_sdpd import WallSDPD
from sdpd.boundaries.walls import FLUID, WallForceLogger, channel_state

H, NU, VMAX = 1.0, 1.0, 0.01


def _poiseuille(resolution=30, kT=0.0, c0=1.0, seed=1, n_tangential=None):
    dx = H / resolution
    rc = 3.0 * dx
    nt = n_tangential or int(np.ceil(2.0 * 1.05 * rc / dx)) + 2
    st, ch = channel_state("square", nt, resolution, dx, 1.0, rc, kT=kT, seed=seed)
    model = WallSDPD(sdpd.LucyKernel(rc, 2), sdpd.TaitEOS(1.0, c0, 7.0), NU, kT, ch)
    dt = 0.8 * min(0.25 * dx / c0, 0.125 * dx * dx / NU)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(dt), seed=seed)
    ch.attach(sim)
    g = 8.0 * NU * VMAX / H ** 2
    sim.add_force(BodyForce(g, types=[FLUID]))
    return sim, ch, g


def _l2(sim, ch, exact):
    s = sim.state
    f = s.type == FLUID
    u = exact(s.x[f, 1] - ch.lo)
    return float(np.sqrt(np.mean((s.v[f, 0] - u) ** 2) / np.mean(u ** 2)))


def test_poiseuille_startup_follows_series_solution():
    """From rest, u(y, t) against the series of docs/walls-and-flows.md at t = tau/4, tau/2, tau
    (tau = H^2/(pi^2 nu)): within 5% (relative L2)."""
    sim, ch, g = _poiseuille()
    tau = H * H / (np.pi ** 2 * NU)
    for frac in (0.25, 0.5, 1.0):
        sim.run(int(round(frac * tau / sim.integrator.dt)) - sim.step)
        e = _l2(sim, ch, lambda yp: poiseuille_transient(yp, sim.time, g, NU, H))
        print(f"Poiseuille start-up t/tau = {frac}: L2 error {e:.4f}")
        assert e < 0.05, (frac, e)
    assert ch.reflections == 0


def _steady_error(resolution):
    sim, ch, g = _poiseuille(resolution)
    s = sim.state
    f = s.type == FLUID
    s.v[f, 0] = poiseuille_profile(s.x[f, 1] - ch.lo, g, NU, H)
    # two slowest-mode times: a discrete steady state 5% off would show >= 4% here
    tau = H * H / (np.pi ** 2 * NU)
    sim.run(int(round(2.0 * tau / sim.integrator.dt)))
    return _l2(sim, ch, lambda yp: poiseuille_profile(yp, g, NU, H))


def test_poiseuille_steady_profile_within_2_percent():
    e = _steady_error(30)
    print(f"Poiseuille steady L2 error (H/Delta = 30): {e:.4f}")
    assert e < 0.02, e


@pytest.mark.slow
def test_poiseuille_error_falls_when_spacing_halved():
    e1, e2 = _steady_error(30), _steady_error(60)
    print("Poiseuille L2 errors, H/Delta = 30, 60:", e1, e2, "order", np.log2(e1 / e2))
    assert e1 < 0.02 and e2 < e1


def _thermal_channel(steps, sample_every=5, n_tangential=16):
    """2D channel H = 12 Delta, rc = 3 Delta, kT = 0.01 (thermal speed 0.1 = c0/100), a weak
    flow (v_max = 0.01 thermal speeds) and the FDT wall noise."""
    kT, nfl = 0.01, 12
    st, ch = channel_state("square", n_tangential, nfl, 1.0, 1.0, 3.0, kT=kT, seed=3)
    model = WallSDPD(sdpd.LucyKernel(3.0, 2), sdpd.TaitEOS(1.0, 10.0, 7.0), 1.0, kT, ch)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(0.01), seed=5)
    ch.attach(sim)
    g = 8.0 * 1.0 * 1e-3 / nfl ** 2
    sim.add_force(BodyForce(g, types=[FLUID]))
    sim.run(500)
    edges = np.arange(0.0, nfl + 1e-9, 3.0)  # slabs of width rc: the first and last touch a wall
    nb = edges.size - 1
    samples, outside = [], 0
    for _ in range(steps // sample_every):
        sim.run(sample_every)
        s = sim.state
        f = s.type == FLUID
        yp = s.x[f, 1] - ch.lo
        b = np.clip(np.searchsorted(edges, yp) - 1, 0, nb - 1)
        u = g / 2.0 * yp * (nfl - yp)
        e = s.mass[f] * (s.v[f, 1] ** 2 + (s.v[f, 0] - u) ** 2) / 2.0
        samples.append(np.bincount(b, weights=e, minlength=nb) / np.bincount(b, minlength=nb))
        outside += ch.fluid_outside(s)
    a = np.array(samples) / kT
    nblk = 10
    bl = a.shape[0] // nblk
    blocks = a[: bl * nblk].reshape(nblk, bl, nb).mean(axis=1)
    return blocks.mean(0), blocks.std(0, ddof=1) / np.sqrt(nblk), outside, ch


def test_poiseuille_thermal_noise_short():
    """Short run: no fluid particle outside the walls at any sample; T/T0 per rc-wide slab
    within 4 standard errors (block averages; ~1.5% here) of 1."""
    T, err, outside, ch = _thermal_channel(2000)
    assert outside == 0
    assert np.all(err < 0.03), err
    assert np.all(np.abs(T - 1.0) < 4.0 * err), (T, err)


@pytest.mark.slow
def test_poiseuille_thermal_noise_flat_temperature_10k_steps():
    """1e4 steps: T/T0 flat within 2% in every rc-wide slab (incl. the two next to the walls),
    and no fluid particle ever found beyond a wall surface.  The block standard error per slab
    is 0.6-0.9% here (96 particles per slab, correlated samples); the guard err < 1% makes sure
    the 2% bound is at least 2 standard errors wide."""
    T, err, outside, ch = _thermal_channel(10000, n_tangential=32)
    print("T/T0 per slab", T, "+-", err, "reflections", ch.reflections)
    assert outside == 0
    assert np.all(err < 0.01), err
    assert np.all(np.abs(T - 1.0) < 0.02), (T, err)


def test_couette_linear_profile_and_wall_stress():
    """Upper wall moving at U, deterministic: linear profile (L2 < 1%) and the x force on the
    moving wall per area = -eta U/H within 3%."""
    nfl, U, eta = 12, 0.05, 1.0
    st, ch = channel_state("square", 8, nfl, 1.0, 1.0, 3.0, velocities=((0, 0, 0), (U, 0, 0)))
    model = WallSDPD(sdpd.LucyKernel(3.0, 2), sdpd.TaitEOS(1.0, 10.0, 7.0), eta, 0.0, ch)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(0.02), seed=1)
    ch.attach(sim)
    s = sim.state
    f = s.type == FLUID
    s.v[f, 0] = couette_profile(s.x[f, 1] - ch.lo, U, nfl)
    logger = WallForceLogger(ch, period=5)
    sim.loggers.append(logger)
    tau = nfl ** 2 / (np.pi ** 2 * eta)
    n = int(round(2 * tau / 0.02))
    sim.run(n)
    e = _l2(sim, ch, lambda yp: couette_profile(yp, U, nfl))
    assert e < 0.01, e
    F_lo, F_hi = logger.mean(start_step=n // 2)
    stress_hi = -F_hi[0] / ch.area
    stress_lo = F_lo[0] / ch.area
    rate = U / ch.height
    print(f"Couette: L2 {e:.4f}, eta_hi/eta {stress_hi / rate / eta:.4f}, eta_lo/eta {stress_lo / rate / eta:.4f}")
    assert abs(stress_hi / rate / eta - 1) < 0.03, stress_hi / rate
    assert abs(stress_lo / rate / eta - 1) < 0.03, stress_lo / rate
    # the moving wall moved rigidly
    assert np.allclose(sim.state.v[sim.state.type == 2, 0], U)


def test_reverse_poiseuille_viscosity_within_5_percent():
    """Periodic 2D box, +-g by halves (docs/walls-and-flows.md), no walls: fit nu of each half from the
    profile away from the kinks (one rc each side); eta = rho0 nu within 5%."""
    Lx, Ly, eta, vpk = 10, 40, 1.0, 0.02
    st = sdpd.fluid_state("square", [Lx, Ly], 1.0, 1.0)
    g = 32.0 * eta * vpk / Ly ** 2
    st.v[:, 0] = reverse_poiseuille_profile(st.x[:, 1], g, eta, Ly)
    model = sdpd.IsothermalSDPD(sdpd.LucyKernel(3.0, 2), sdpd.TaitEOS(1.0, 10.0, 7.0), eta, 0.0)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(0.02), seed=1)
    sim.add_force(ReversePoiseuilleForce(g))
    tau = (Ly / 2) ** 2 / (np.pi ** 2 * eta)
    sim.run(int(round(tau / 0.02)))
    s = sim.state
    y = s.x[:, 1]
    h = Ly / 2
    yp = np.where(y < h, y, y - h)
    sign = np.where(y < h, 1.0, -1.0)
    keep = (yp > 3.0) & (yp < h - 3.0)
    shape = sign[keep] * g / 2.0 * yp[keep] * (h - yp[keep])  # = nu * u
    inv_nu = np.dot(shape, s.v[keep, 0]) / np.dot(shape, shape)
    print(f"reverse Poiseuille: eta_fit/eta = {1.0 / inv_nu / eta:.4f}")
    assert abs(1.0 / inv_nu / eta - 1) < 0.05, 1.0 / inv_nu
