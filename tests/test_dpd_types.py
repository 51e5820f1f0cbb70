"""DPD and many-body DPD with many particle types: the per-type-pair table of the force pass
(``PairModel.uses_pair_table``; layout in sdpd.models.dpd).

Up to three types keep the parameter tuple of earlier versions (their runs bit for bit,
tests/test_reference_hashes.py); beyond, the pass reads row t_i * n + t_j of the model's
(n^2, 3) table of (a_ij, gamma_ij, sigma_ij).  Checked here for 32 types: the forces against an
O(N^2) numpy reference, momentum, the random-force prefactor of single type pairs, the table's
layout, and the refusal of incomplete tables.
"""
import math

import numpy as np
import pytest

import sdpd
from sdpd.engine.neighbors import brute_force_pairs
from sdpd.experiments.common import random_fluid_state
from sdpd.models import DPD, DPDParameters, ManyBodyDPD
from sdpd.models.dpd import MAX_TYPES, TUPLE_TYPES
from sdpd.models.mdpd import mdpd_density_norm

NT = 32
NAMES = tuple(f"T{k}" for k in range(NT))


def random_tables(n, rng, a_range=(5.0, 50.0), g_range=(1.0, 6.0)):
    a = np.zeros((n, n))
    g = np.zeros((n, n))
    for i in range(n):
        for j in range(i, n):
            a[i, j] = a[j, i] = rng.uniform(*a_range)
            g[i, j] = g[j, i] = rng.uniform(*g_range)
    return a, g


def params_of(names, a, g, key="a"):
    p = DPDParameters(names, keys=(key, "gamma"))
    for i in range(len(names)):
        for j in range(i, len(names)):
            p[(names[i], names[j])] = {key: a[i, j], "gamma": g[i, j]}
    return p


def typed_state(L, rho, n_types, seed, kT=1.0):
    st = random_fluid_state(L, rho, kT, seed=seed)
    st.type = np.random.default_rng(seed + 100).integers(0, n_types, st.N).astype(np.int32)
    st.type_names = NAMES[:n_types] if n_types <= NT else tuple(f"T{k}" for k in range(n_types))
    return st


def pair_arrays(state, rc):
    i, j = brute_force_pairs(state.box, state.x, rc)
    d = state.box.minimum_image(state.x[i] - state.x[j])
    r = np.sqrt((d * d).sum(1))
    return i, j, r, d / r[:, None]


def dpd_reference(state, A, G, rc):
    """O(N^2) deterministic DPD forces (k_B T = 0): sum_j (a_ij w - gamma_ij w^2 e.v) e."""
    i, j, r, e = pair_arrays(state, rc)
    w = 1.0 - r / rc
    ti, tj = state.type[i], state.type[j]
    ev = (e * (state.v[i] - state.v[j])).sum(1)
    fp = (A[ti, tj] * w - G[ti, tj] * w * w * ev)[:, None] * e
    f = np.zeros((state.N, 3))
    np.add.at(f, i, fp)
    np.add.at(f, j, -fp)
    return f


def test_32_type_forces_match_brute_force():
    """k_B T = 0 (conservative + dissipative): every particle's force equals the pair sum with
    a_ij, gamma_ij of its partners' types, for a random 32-type mixture (all 528 pairs set)."""
    rng = np.random.default_rng(7)
    A, G = random_tables(NT, rng)
    st = typed_state((7.0, 7.5, 8.0), 3.0, NT, seed=3)
    model = DPD(params_of(NAMES, A, G), kT=0.0, rc=1.1)
    assert model.uses_pair_table and model.pair_table(0.01).shape == (NT * NT, 3)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(0.01), seed=1)
    ref = dpd_reference(sim.state, A, G, 1.1)
    scale = np.abs(ref).max()
    assert np.abs(sim.f - ref).max() < 1e-12 * scale
    # nearly every type pair interacts somewhere in the box, so a wrong row would show
    i, j, _, _ = pair_arrays(sim.state, 1.1)
    seen = {(min(a, b), max(a, b)) for a, b in zip(sim.state.type[i], sim.state.type[j])}
    assert len(seen) > 0.95 * NT * (NT + 1) / 2


def test_32_type_mdpd_forces_and_density_match_brute_force():
    """Many-body DPD, 32 types: rhobar_i and F = A_ij w_C e + B (rhobar_i + rhobar_j) w_d e
    - gamma_ij w_C^2 (e.v) e against the O(N^2) reference."""
    rng = np.random.default_rng(8)
    A, G = random_tables(NT, rng, a_range=(-50.0, -20.0))
    st = typed_state((6.0, 6.0, 6.5), 6.0, NT, seed=4)
    B, r_d, rc = 25.0, 0.75, 1.0
    model = ManyBodyDPD(params_of(NAMES, A, G, key="A"), B=B, r_d=r_d, kT=0.0, rc=rc)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(0.005), seed=1)
    s = sim.state
    i, j, r, e = pair_arrays(s, rc)
    wrho = np.where(r < r_d, mdpd_density_norm(r_d, 3) * (1 - r / r_d) ** 2, 0.0)
    rho = np.bincount(i, wrho, s.N) + np.bincount(j, wrho, s.N)
    assert np.abs(sim.density - rho).max() < 1e-12 * rho.max()
    wc, wd = 1 - r / rc, np.clip(1 - r / r_d, 0, None)
    ti, tj = s.type[i], s.type[j]
    ev = (e * (s.v[i] - s.v[j])).sum(1)
    fp = (A[ti, tj] * wc + B * (rho[i] + rho[j]) * wd - G[ti, tj] * wc * wc * ev)[:, None] * e
    ref = np.zeros((s.N, 3))
    np.add.at(ref, i, fp)
    np.add.at(ref, j, -fp)
    assert np.abs(sim.f - ref).max() < 1e-11 * np.abs(ref).max()


def test_32_type_momentum_is_conserved():
    """With noise (k_B T = 1, lambda = 0.65) the pair forces are antisymmetric: the force sum
    is round-off at every step and the total momentum stays at round-off over 100 steps."""
    rng = np.random.default_rng(9)
    A, G = random_tables(NT, rng, a_range=(15.0, 40.0), g_range=(2.0, 6.0))
    st = typed_state((6.0, 6.0, 6.0), 3.0, NT, seed=5)
    sim = sdpd.Simulation(st, DPD(params_of(NAMES, A, G), kT=1.0, rc=1.0),
                          sdpd.VelocityVerlet(0.02, lam=0.65), seed=2)
    scale = math.sqrt(st.N * 1.0)  # sqrt(N m k_B T)
    p0 = (sim.state.mass[:, None] * sim.state.v).sum(0)
    for _ in range(10):
        sim.run(10)
        assert np.abs(sim.f.sum(0)).max() < 1e-12 * np.abs(sim.f).max() * math.sqrt(st.N)
        p = (sim.state.mass[:, None] * sim.state.v).sum(0)
        assert np.abs(p - p0).max() < 1e-12 * scale


@pytest.mark.parametrize("t1, t2", [(0, 0), (3, 17), (31, 30)])
def test_random_force_prefactor_of_single_type_pairs(t1, t2):
    """a = 0, v = 0: the force is the random force F_ij = sigma_ij w xi_ij e_ij.  Only the pair
    (t1, t2) of a 32-type mixture has gamma > 0 (its own value per case; half the particles are
    of types t1, t2, the rest of all 32), so T = sum_i |F_i|^2 has the mean 2 sum_p s_p over the
    pairs p of types (t1, t2), s_p = sigma^2 w_p^2 = (2 gamma k_B T/dt) w_p^2 (each pair's xi
    enters both particles; cross terms have zero mean).  Its variance per step is exact for this
    configuration: 4 sum_p s_p^2 var(xi^2) (uniform xi: 4/5) + 4 sum_i sum_{j<k} s_ij s_ik
    (e_ij.e_ik)^2.  Averaged over 200 steps of independent noise, T must lie within 5 of its
    standard errors; a wrong row (another pair's gamma, or a zero) is off by 100% or more."""
    dt, kT, steps = 0.02, 1.5, 200
    gamma = 1.0 + 0.25 * (t1 + t2)
    st = random_fluid_state((8.0, 8.0, 8.0), 3.0, 0.0, seed=11)
    rng = np.random.default_rng(12)
    t = rng.integers(0, NT, st.N)
    special = rng.random(st.N) < 0.5
    t[special] = np.where(rng.random(int(special.sum())) < 0.5, t1, t2)
    st.type, st.type_names = t.astype(np.int32), NAMES
    G = np.zeros((NT, NT))
    G[t1, t2] = G[t2, t1] = gamma
    model = DPD(params_of(NAMES, np.zeros((NT, NT)), G), kT=kT, rc=1.0)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(dt), seed=3)
    s = sim.state
    i, j, r, e = pair_arrays(s, 1.0)
    sel = G[s.type[i], s.type[j]] > 0
    i, j, e = i[sel], j[sel], e[sel]
    sp = (2.0 * gamma * kT / dt) * (1.0 - r[sel]) ** 2
    mean = 2.0 * sp.sum()
    M = np.zeros((s.N, 3, 3))  # M_i = sum_j s_ij e_ij e_ij^T
    np.add.at(M, i, sp[:, None, None] * e[:, :, None] * e[:, None, :])
    np.add.at(M, j, sp[:, None, None] * e[:, :, None] * e[:, None, :])
    s2 = np.bincount(i, sp * sp, s.N) + np.bincount(j, sp * sp, s.N)
    cross = 0.5 * ((M * M).sum((1, 2)) - s2).sum()  # sum_i sum_{j<k} s_ij s_ik (e_ij.e_ik)^2
    sd = math.sqrt(4.0 * 0.8 * (sp * sp).sum() + 4.0 * cross)
    f, total = np.zeros((s.N, 3)), 0.0
    for step in range(steps):
        sim.engine.forces(s, s.v, step, dt, sim.seed, f)
        total += (f ** 2).sum()
    err = sd / math.sqrt(steps)
    assert sel.sum() > 500 and err < 0.01 * mean
    assert abs(total / steps - mean) < 5.0 * err, (total / steps / mean, err / mean)


def test_pair_table_layout():
    """Row t_i * n + t_j holds (a_ij, gamma_ij, sqrt(2 gamma_ij k_B T/dt)), symmetric; rebuilt
    when dt or a parameter changes."""
    rng = np.random.default_rng(1)
    A, G = random_tables(NT, rng)
    p = params_of(NAMES, A, G)
    model = DPD(p, kT=1.3, rc=1.0)
    tab = model.pair_table(0.04)
    assert tab.flags.c_contiguous and tab.dtype == np.float64
    for ti, tj in [(0, 0), (2, 9), (9, 2), (31, 0), (17, 31)]:
        row = tab[ti * NT + tj]
        assert row[0] == A[ti, tj] and row[1] == G[ti, tj]
        assert row[2] == pytest.approx(math.sqrt(2 * G[ti, tj] * 1.3 / 0.04), rel=1e-15)
    assert model.pair_table(0.04) is tab  # cached
    assert model.pair_table(0.02)[5, 2] == pytest.approx(math.sqrt(2 * G[0, 5] * 1.3 / 0.02), rel=1e-15)
    p[("T0", "T5")] = dict(a=1.0, gamma=2.0)
    assert model.pair_table(0.02)[5, 0] == 1.0 and model.pair_table(0.02)[5 * NT, 1] == 2.0
    assert model.parameters(0.02)[0] == NT
    model.kT = 2.0
    assert model.pair_table(0.02)[0, 2] == pytest.approx(math.sqrt(2 * G[0, 0] * 2.0 / 0.02), rel=1e-15)


def test_tuple_path_up_to_three_types_and_table_beyond():
    """Up to TUPLE_TYPES types the pairs travel in the parameter tuple (the former path, bit for
    bit); ``table=True`` takes the table path there too, with the same forces to rounding."""
    assert TUPLE_TYPES == 3
    rng = np.random.default_rng(2)
    A, G = random_tables(3, rng)
    st = typed_state((5.0, 5.0, 5.0), 3.0, 3, seed=6)
    st.type_names = ("T0", "T1", "T2")
    forces = []
    for table in (None, True):
        model = DPD(params_of(("T0", "T1", "T2"), A, G), kT=1.0, rc=1.0, table=table)
        assert model.uses_pair_table is bool(table)
        sim = sdpd.Simulation(st.copy(), model, sdpd.VelocityVerlet(0.02), seed=4)
        forces.append(sim.f.copy())
    assert np.abs(forces[0] - forces[1]).max() < 1e-12 * np.abs(forces[0]).max()
    A4, G4 = random_tables(4, rng)
    assert DPD(params_of(NAMES[:4], A4, G4), kT=1.0).uses_pair_table
    with pytest.raises(ValueError, match="need the pair table"):
        DPD(params_of(NAMES[:4], A4, G4), kT=1.0, table=False)
    assert not DPD(a=25.0, gamma=4.5).uses_pair_table


def test_incomplete_or_bad_tables_are_refused():
    p = DPDParameters(NAMES)
    for i in range(NT):
        for j in range(i, NT):
            if (i, j) not in ((4, 20), (31, 31)):
                p[(NAMES[i], NAMES[j])] = dict(a=25.0, gamma=4.5)
    with pytest.raises(ValueError, match=r"missing 2 of 528: \('T4', 'T20'\), \('T31', 'T31'\)"):
        DPD(p, kT=1.0)
    with pytest.raises(ValueError, match="missing"):
        p.table("a")
    with pytest.raises(KeyError, match="unknown type 'T32'"):
        p[("T0", "T32")] = dict(a=25.0, gamma=4.5)
    with pytest.raises(ValueError, match="gamma must be >= 0"):
        p[("T4", "T20")] = dict(a=25.0, gamma=-0.1)
    with pytest.raises(ValueError, match="needs exactly the keys"):
        p[("T4", "T20")] = dict(a=25.0)
    with pytest.raises(ValueError, match="must be finite"):
        p[("T4", "T20")] = dict(a=math.inf, gamma=1.0)
    q = DPDParameters(NAMES, keys=("A", "gamma"))
    with pytest.raises(ValueError, match="keys"):
        DPD(q)  # many-body keys for classical DPD
    with pytest.raises(ValueError, match=f"1 to {MAX_TYPES} particle types"):
        DPDParameters([f"T{k}" for k in range(MAX_TYPES + 1)])
    with pytest.raises(ValueError, match="distinct"):
        DPDParameters(("A", "B", "A"))


def test_state_types_must_match_a_32_type_model():
    rng = np.random.default_rng(3)
    A, G = random_tables(NT, rng)
    model = DPD(params_of(NAMES, A, G), kT=1.0)
    st = typed_state((5.0, 5.0, 5.0), 3.0, NT, seed=7)
    st.type_names = NAMES[:31]
    with pytest.raises(ValueError, match="types"):
        sdpd.Simulation(st, model, sdpd.VelocityVerlet(0.01))


def test_32_type_checkpoint_continues_bit_for_bit(tmp_path):
    """The model's to_dict (its 528 pairs) rebuilds it from a checkpoint: the continued run is the
    uninterrupted one bit for bit."""
    from sdpd.io import load_checkpoint, save_checkpoint
    rng = np.random.default_rng(4)
    A, G = random_tables(NT, rng, a_range=(15.0, 40.0))
    st = typed_state((5.0, 5.0, 5.0), 3.0, NT, seed=8)
    sim = sdpd.Simulation(st, DPD(params_of(NAMES, A, G), kT=1.0, rc=1.0), sdpd.VelocityVerlet(0.02, 0.65),
                          seed=6)
    sim.run(10)
    save_checkpoint(sim, tmp_path / "ck.h5")
    back = load_checkpoint(tmp_path / "ck.h5")
    assert back.model.uses_pair_table and back.model.params[("T3", "T9")] == {"a": A[3, 9], "gamma": G[3, 9]}
    sim.run(10)
    back.run(10)
    assert np.array_equal(sim.state.x, back.state.x) and np.array_equal(sim.state.v, back.state.v)
