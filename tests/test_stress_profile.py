"""Slab-resolved stress (kinetic + pair, Irving-Kirkwood segment convention) of ProfileLogger
and the engine's slab-virial pass (sdpd.engine.slab_virial; docs/walls-and-flows.md).

1. Hand check of the segment shares: one pair, its virial r f^T shared among slabs in proportion
   to the length of the segment r_j -> r_i in each, also across the periodic boundary, and the
   forces and box virial of the slab-virial pass equal those of the plain passes bit for bit.
2. Sum rule: with slabs tiling the box, sum_k V_slab s_k (pair parts, per category) is minus the
   box virial of the same force evaluation, i.e. Simulation.thermo()'s Pyx and Pxy less their
   kinetic parts, to round-off (Lees-Edwards shear with noise: every force category and the
   sheared images enter).
3. Couette channel (deterministic, moving upper wall): the total shear stress s_yx is flat across
   the channel, the slabs next to the walls included (their fluid-wall pairs count for the part
   of the segment inside the fluid range), equal in every slab to the x force per area on the
   walls within 4 block standard errors, and equal to eta U/H within 3%.
"""
import numpy as np
import pytest

import sdpd
from sdpd.analysis.reference_flows import couette_profile
from sdpd.boundaries.lees_edwards import LeesEdwards, shear_velocities
from sdpd.models.wall_sdpd import WallSDPD
from sdpd.io.profiles import ProfileLogger
from sdpd.boundaries.walls import FLUID, WallForceLogger, channel_state


def _pair_sim(y0, y1, dx=0.5, L=6.0):
    st = sdpd.State(sdpd.Box([L, L]), np.array([[1.0 + dx, y0], [1.0, y1]]),
                    v=np.array([[0.1, -0.2], [-0.05, 0.3]]), mass=1.0)
    model = sdpd.IsothermalSDPD(sdpd.LucyKernel(1.6, 2), sdpd.TaitEOS(1.0, 1.0, 7.0), eta=0.7, kT=0.2)
    return sdpd.Simulation(st, model, sdpd.VelocityVerlet(1e-3), seed=3, dt_policy="ignore")


@pytest.mark.parametrize("y0,y1,shares", [
    (2.5, 1.0, {1: 1.0 / 1.5, 2: 0.5 / 1.5}),          # segment [1, 2.5] over slabs [1, 2), [2, 3)
    (0.2, 5.6, {0: 0.2 / 0.6, 5: 0.4 / 0.6}),          # across the periodic boundary: [-0.4, 0.2]
    (3.3, 3.3, {3: 1.0}),                              # no extent along y: the slab holding it
])
def test_segment_shares_by_hand(y0, y1, shares):
    sim = _pair_sim(y0, y1)
    e, st = sim.engine, sim.state
    f_plain = np.empty_like(sim.f)
    e.forces(st, st.v, 5, 1e-3, 3, f_plain, True)
    vir = e.virial.copy()
    assert np.abs(vir).max() > 0
    e.request_slab_virial(1, 0.0, 6.0, 6)
    f_slab = np.empty_like(sim.f)
    e.forces(st, st.v, 5, 1e-3, 3, f_slab, True)
    assert np.array_equal(f_slab, f_plain) and np.array_equal(e.virial, vir)
    want = np.zeros((6, 3, 3, 3))
    for k, q in shares.items():
        want[k] = q * vir
    assert np.allclose(e.slab_virial, want, rtol=1e-13, atol=1e-15)
    # a range that is not the whole box keeps only the part inside it
    e.request_slab_virial(1, 1.5, 2.5, 2)
    e.forces(st, st.v, 5, 1e-3, 3, f_slab, True)
    if y0 == 2.5:  # [1.5, 2) and [2, 2.5): 0.5/1.5 each
        assert np.allclose(e.slab_virial, [vir / 3, vir / 3], rtol=1e-13, atol=1e-15)
    e.request_slab_virial(None, 0, 0, 0)
    assert e.slab_virial_request is None
    with pytest.raises(ValueError):
        e.request_slab_virial(3, 0.0, 1.0, 2)
    with pytest.raises(ValueError):
        ProfileLogger(axis=1, bins=3, period=1, lo=-1.0, hi=2.0).act(sim)


class _BoxRecorder:
    """At each sample: thermo()'s Pyx, Pxy and the box's full-velocity kinetic sums."""

    def __init__(self, period):
        self.period, self.rows = period, []

    def act(self, sim):
        t, st = sim.thermo(), sim.state
        mv = (st.mass[:, None, None] * st.v[:, :, None] * st.v[:, None, :]).sum(0)
        self.rows.append((t["Pyx"], t["Pxy"], mv[1, 0], mv[0, 1], sim.engine.virial.copy()))


def test_slab_sums_equal_box_virial_and_thermo():
    """Lees-Edwards shear with noise; 7 slabs (not commensurate with the lattice) tile L_y."""
    gdot, kT = 0.05, 0.01
    st = sdpd.fluid_state("square", [20, 21], 1.0, 1.0, kT=kT, seed=2)
    shear_velocities(st, gdot)
    model = sdpd.IsothermalSDPD(sdpd.LucyKernel(3.0, 2), sdpd.TaitEOS(1.0, 10.0, 7.0), eta=5.0, kT=kT)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(0.02), seed=4, lees_edwards=LeesEdwards(gdot))
    prof = ProfileLogger(axis=1, bins=7, period=5)
    rec = _BoxRecorder(5)
    sim.loggers += [prof, rec]  # the profile acts first: thermo() must still see the step's virial
    sim.run(40)  # samples at steps 0 (a re-evaluation) and 5, ..., 40 (the steps' own evaluations)
    n = prof.n_samples
    assert n == 9 and len(rec.rows) == 9
    r = prof.result(n_blocks=n)
    V, Vs = st.box.volume, st.box.volume / 7
    pyx, pxy, kyx, kxy, vir = (np.array([row[k] for row in rec.rows]) for k in range(5))
    for ab, a, b, box_total, box_kin in (("yx", 1, 0, pyx, kyx), ("xy", 0, 1, pxy, kxy)):
        pair = -Vs * (r[f"s{ab}"] - r[f"s{ab}_kin"]).sum()
        want = (V * box_total - box_kin).mean()  # thermo: (kinetic + pair virial) / V
        assert pair == pytest.approx(want, rel=1e-11, abs=1e-12 * np.abs(vir).max())
        for c, cat in enumerate(("cons", "diss", "rand")):
            got = -Vs * r[f"s{ab}_{cat}"].sum()
            assert got == pytest.approx(vir[:, c, a, b].mean(), rel=1e-11, abs=1e-12 * np.abs(vir).max())
    assert np.abs(r["syx_rand"]).max() > 0  # the noise entered


def test_couette_stress_profile_flat_and_equal_to_wall_stress():
    """Deterministic Couette (the setting of test_poiseuille's Couette test): H = 12 Delta,
    U = 0.05, eta = 1, Lucy rc = 3 Delta, 2 tau.  The block errors of s_yx come from the
    periodic sliding of the lattice rows (0.5-0.7% of eta U/H here); the wall stress is the
    same momentum flux measured on the walls, so the two agree within 4 errors in every slab
    (measured: within 0.6%)."""
    nfl, U, eta = 12, 0.05, 1.0
    st, ch = channel_state("square", 8, nfl, 1.0, 1.0, 3.0, velocities=((0, 0, 0), (U, 0, 0)))
    model = WallSDPD(sdpd.LucyKernel(3.0, 2), sdpd.TaitEOS(1.0, 10.0, 7.0), eta, 0.0, ch)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(0.02), seed=1)
    ch.attach(sim)
    s = sim.state
    f = s.type == FLUID
    s.v[f, 0] = couette_profile(s.x[f, 1] - ch.lo, U, nfl)
    walls = WallForceLogger(ch, period=5)
    prof = ProfileLogger(axis=1, bins=nfl, period=5, types=[FLUID], lo=ch.lo, hi=ch.hi)
    sim.loggers += [walls, prof]
    n = int(round(2 * nfl ** 2 / (np.pi ** 2 * eta) / 0.02))
    sim.run(n)
    r = prof.result(start_step=n // 2, n_blocks=10)
    F_lo, F_hi = walls.mean(start_step=n // 2)
    tau_wall = 0.5 * (F_lo[0] - F_hi[0]) / ch.area
    s_yx, err = r["syx"], r["syx_err"]
    print("s_yx / (eta U/H)", np.round(s_yx / (eta * U / nfl), 4), "wall", tau_wall / (eta * U / nfl))
    assert np.all(err > 0) and np.all(err < 0.02 * eta * U / nfl), err
    assert np.all(np.abs(s_yx - tau_wall) < 4 * err), (s_yx, tau_wall, err)
    assert abs(s_yx.mean() / (eta * U / nfl) - 1) < 0.03
    # the pair friction carries it: no mean flow across y, the lattice slides (no conservative share)
    assert np.all(np.abs(r["syx_kin"]) < 1e-3 * eta * U / nfl)
    assert np.all(np.abs(r["syx_cons"]) < 4 * r["syx_cons_err"] + 0.02 * eta * U / nfl)
