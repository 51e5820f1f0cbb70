"""Frozen-particle walls (docs/walls-and-flows.md): construction, frozen particles, reflection, forcing."""
import numpy as np
import pytest

import sdpd
from sdpd.forces.body import BodyForce
from sdpd.models.wall_sdpd import WallSDPD
from sdpd.boundaries.walls import FLUID, WALL_HI, WALL_LO, Channel, WallForceLogger, channel_state


def _sim(kT=0.0, U=0.0, nfl=10):
    st, ch = channel_state("square", 8, nfl, 1.0, 1.0, 3.0, kT=kT, seed=2,
                           velocities=((0, 0, 0), (U, 0, 0)))
    model = WallSDPD(sdpd.LucyKernel(3.0, 2), sdpd.TaitEOS(1.0, 10.0, 7.0), 1.0, kT, ch)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(0.01), seed=1)
    ch.attach(sim)
    return sim, ch


def test_channel_geometry_and_densities():
    sim, ch = _sim()
    st = sim.state
    assert ch.lo == pytest.approx(3.0) and ch.hi == pytest.approx(13.0) and ch.height == 10.0
    for t in (WALL_LO, WALL_HI):
        y = st.x[st.type == t, 1]
        assert np.ptp(y) + 1.0 >= 3.0  # thickness >= rc
    # walls fill the density sums: the fluid next to a wall has the bulk density
    d = sim.density
    assert np.allclose(d, d[st.type == FLUID].mean(), rtol=1e-12)
    s = ch.signed_distance(st)
    assert np.all(s[st.type == FLUID] > 0) and np.all(s[st.type != FLUID] < 0)


def test_wall_particles_stay_frozen_and_moving_wall_slides():
    sim, ch = _sim(kT=0.01, U=0.1)
    st = sim.state
    o = np.argsort(st.id)
    x0 = st.x[o].copy()
    w0 = st.type[o] != FLUID
    sim.add_force(BodyForce(1e-3, types=[FLUID]))
    sim.run(100)
    o = np.argsort(sim.state.id)
    x1 = sim.state.x[o]
    lo = sim.state.type[o] == WALL_LO
    hi = sim.state.type[o] == WALL_HI
    assert np.array_equal(x1[lo], x0[lo])
    dx = (x1[hi, 0] - x0[hi, 0]) % sim.state.box.L[0]
    assert np.allclose(dx, 0.1 * sim.time, atol=1e-9)
    assert np.array_equal(x1[hi, 1], x0[hi, 1])
    assert np.array_equal(w0, sim.state.type[o] != FLUID)


def test_fluid_particle_is_reflected_and_counted():
    sim, ch = _sim()
    st = sim.state
    k = int(np.argmin(np.where(st.type == FLUID, st.x[:, 1], np.inf)))
    pid = st.id[k]
    st.v[k, 1] = -60.0  # leaves the fluid within one step
    st.v[k, 0] = 0.3
    sim.run(1)
    k = int(np.nonzero(sim.state.id == pid)[0][0])
    assert ch.reflections == 1
    assert ch.fluid_outside(sim.state) == 0
    assert sim.state.v[k, 1] > 0  # normal velocity reversed, tangential kept (up to one kick)
    assert abs(sim.state.v[k, 0] - 0.3) < 0.05


def test_wall_force_logger_balances_body_force():
    """Steady Poiseuille: the fluid drags the walls with the whole body force, F_lo + F_hi = M_fluid g."""
    sim, ch = _sim(nfl=6)
    g = 1e-4
    sim.add_force(BodyForce(g, types=[FLUID]))
    st = sim.state
    f = st.type == FLUID
    yp = st.x[f, 1] - ch.lo
    st.v[f, 0] = g / 2.0 * yp * (ch.height - yp)
    log = WallForceLogger(ch, period=10)
    sim.loggers.append(log)
    sim.run(1500)
    F_lo, F_hi = log.mean(start_step=500)
    total = st.mass[st.type == FLUID].sum() * g
    assert (F_lo[0] + F_hi[0]) == pytest.approx(total, rel=0.02)
    assert F_lo[0] == pytest.approx(F_hi[0], rel=0.02)


def test_validation():
    box = sdpd.Box([10.0, 10.0])
    with pytest.raises(ValueError):
        Channel(box, 5.0, 4.0)
    with pytest.raises(ValueError):
        Channel(box, 2.0, 8.0, velocities=((0, 1, 0), (0, 0, 0)))
    with pytest.raises(ValueError):
        channel_state("square", 8, 10, 1.0, 1.0, 3.0, wall_layers=2)
    st, ch = channel_state("square", 8, 10, 1.0, 1.0, 3.0)
    with pytest.raises(TypeError):
        WallSDPD(sdpd.LucyKernel(3.0, 2), sdpd.TaitEOS(1.0, 10.0), 1.0, 0.0, walls=None)
    with pytest.raises(ValueError):
        WallSDPD(sdpd.LucyKernel(3.0, 2), sdpd.TaitEOS(1.0, 10.0), 1.0, 0.0, ch, beta_max=0.5)
    with pytest.raises(ValueError):
        BodyForce([1.0, 2.0, 3.0, 4.0])
