"""The compiled kernels of the bonded forces (sdpd.forces.bond_potentials): gradients, conservation,
virial, independence of the row order, the FENE overstretch error, parameter checks."""
import math

import numpy as np
import pytest

from sdpd.forces.bond_potentials import (BondOverstretched, FENEBond, HarmonicAngle, HarmonicBond, angle_forces,
                                bond_forces, potential_from_dict)

L3 = np.array([6.0, 5.0, 5.5])
# Lees-Edwards: (L_x, L_y, L_z, delta, gamma-dot L_y) with a nonzero offset
L5 = np.array([6.0, 5.0, 5.5, 1.7, 0.3])


def _chain_walk(rng, n_chains, n_beads, lengths, dim=3, start=None):
    """Unwrapped random-walk chains: (N, 3) positions, bead spacing drawn from ``lengths``
    (lo, hi); the bond rows (consecutive beads) and the angle rows (i, j, k)."""
    X, bonds, angles = [], [], []
    for c in range(n_chains):
        p = rng.uniform(0.0, 6.0, 3) if start is None else np.array(start, float)
        if dim == 2:
            p[2] = 0.0
        base = c * n_beads
        for b in range(n_beads):
            if b:
                u = rng.normal(size=3)
                if dim == 2:
                    u[2] = 0.0
                p = p + rng.uniform(*lengths) * u / np.linalg.norm(u)
                bonds.append((base + b - 1, base + b))
                if b >= 2:
                    angles.append((base + b - 2, base + b - 1, base + b))
            X.append(p.copy())
    return np.array(X), np.array(bonds, np.int64), np.array(angles, np.int64).reshape(-1, 3)


def _wrap(X, L):
    """Wrap unwrapped positions into [0, L); with a 5-vector the image above the box is shifted
    by +delta in x (a particle crossing the top: y -= L_y, x -= delta)."""
    X = X.copy()
    if len(L) >= 5:
        ny = np.floor(X[:, 1] / L[1])
        X[:, 1] -= ny * L[1]
        X[:, 0] -= ny * L[3]
    X[:, :3] -= np.floor(X[:, :3] / L[:3]) * L[:3]
    return X


def _crosses(X, L, rows):
    """Whether some bond (arm) of ``rows`` crosses the box, by unwrapped vs wrapped positions."""
    x = _wrap(X, L)
    return bool(np.any(np.abs((X[rows[:, 0]] - X[rows[:, 1]]) - (x[rows[:, 0]] - x[rows[:, 1]])) > 1e-9))


def _call(kind, pot, x, L, rows, types, ids=None):
    f = np.zeros((x.shape[0], 3))
    fn = bond_forces if kind == "bond" else angle_forces
    e, W = fn(pot, x, L, rows, types, f, ids)
    return e, W, f


POTENTIALS = {
    "harmonic": ("bond", HarmonicBond([50.0, 20.0, 80.0], [1.0, 0.8, 0.0]), (0.5, 1.4)),
    "fene": ("bond", FENEBond([30.0, 15.0], [1.5, 1.8]), (0.7, 1.35)),
    # Kremer-Grest: the WCA core acts on the bonds shorter than 2^(1/6) sigma = 1.12
    "fene_wca": ("bond", FENEBond(30.0, 1.5, epsilon=1.0, sigma=1.0), (0.85, 1.35)),
    "fene_wca_types": ("bond", FENEBond([30.0, 20.0], [1.5, 1.6], epsilon=[1.0, 0.5], sigma=[1.0, 0.9]),
                       (0.8, 1.35)),
    "angle": ("angle", HarmonicAngle([5.0, 3.0, 8.0], [2.0, math.pi, 1.2]), (0.7, 1.3)),
}


def _system(name, rng, L, dim=3, n_chains=4, n_beads=8):
    kind, pot, lengths = POTENTIALS[name]
    X, bonds, angles = _chain_walk(rng, n_chains, n_beads, lengths, dim)
    rows = bonds if kind == "bond" else angles
    types = rng.integers(0, pot.n_types, rows.shape[0]).astype(np.int32)
    return kind, pot, X, rows, types


def _numerical_gradient(kind, pot, x, L, rows, types, h=1e-6):
    g = np.zeros_like(x)
    dims = 3 if np.any(x[:, 2] != 0.0) else 2
    for p in range(x.shape[0]):
        for a in range(dims):
            xp = x.copy()
            xp[p, a] += h
            xm = x.copy()
            xm[p, a] -= h
            g[p, a] = (_call(kind, pot, xp, L, rows, types)[0] - _call(kind, pot, xm, L, rows, types)[0]) / (2 * h)
    return g


# ----------------------------------------------------------------------------- gradients
@pytest.mark.parametrize("name", list(POTENTIALS))
@pytest.mark.parametrize("box", ["periodic", "lees_edwards", "2d"])
def test_forces_are_minus_the_energy_gradient(name, box):
    rng = np.random.default_rng(11)
    L = {"periodic": L3, "lees_edwards": L5, "2d": L3}[box]
    kind, pot, X, rows, types = _system(name, rng, L, dim=2 if box == "2d" else 3)
    assert _crosses(X, L, rows)  # some bonds cross the periodic (sheared) boundary
    x = _wrap(X, L)
    e, W, f = _call(kind, pot, x, L, rows, types)
    assert np.isfinite(e) and e > 0.0
    g = _numerical_gradient(kind, pot, x, L, rows, types)
    err = np.abs(f + g).max() / np.abs(f).max()
    assert err < 1e-6, err
    if box == "2d":
        assert np.all(f[:, 2] == 0.0)


@pytest.mark.parametrize("name", list(POTENTIALS))
@pytest.mark.parametrize("L", [L3, L5], ids=["periodic", "lees_edwards"])
def test_periodic_images_match_the_unwrapped_chain(name, L):
    """The minimum image (sheared or not) gives the forces of the unwrapped chains in a box too
    large to wrap, and the energy of the formulas."""
    rng = np.random.default_rng(5)
    kind, pot, X, rows, types = _system(name, rng, L)
    assert _crosses(X, L, rows)
    e, W, f = _call(kind, pot, _wrap(X, L), L, rows, types)
    big = np.array([1e3, 1e3, 1e3])
    e0, W0, f0 = _call(kind, pot, X + 500.0, big, rows, types)
    np.testing.assert_allclose(f, f0, rtol=0, atol=1e-10 * np.abs(f0).max())
    np.testing.assert_allclose(W, W0, rtol=0, atol=1e-10 * np.abs(W0).max())
    assert e == pytest.approx(e0, rel=1e-12)
    # the energy of the formulas, from the unwrapped geometry
    if kind == "bond":
        r = np.linalg.norm(X[rows[:, 0]] - X[rows[:, 1]], axis=1)
        if isinstance(pot, HarmonicBond):
            u = 0.5 * pot.k[types] * (r - pot.r0[types]) ** 2
        else:
            R0, eps, s = pot.r_max[types], pot.epsilon[types], pot.sigma[types]
            u = -0.5 * pot.k[types] * R0 ** 2 * np.log(1 - (r / R0) ** 2)
            wca = np.where(r < 2 ** (1 / 6) * s, 4 * eps * ((s / r) ** 12 - (s / r) ** 6) + eps, 0.0)
            u = u + wca
    else:
        a = X[rows[:, 0]] - X[rows[:, 1]]
        b = X[rows[:, 2]] - X[rows[:, 1]]
        th = np.arccos(np.clip((a * b).sum(1) / np.linalg.norm(a, axis=1) / np.linalg.norm(b, axis=1), -1, 1))
        u = 0.5 * pot.k[types] * (th - pot.theta0[types]) ** 2
    assert e == pytest.approx(u.sum(), rel=1e-10)


# ----------------------------------------------------------------------------- conservation
@pytest.mark.parametrize("name", list(POTENTIALS))
@pytest.mark.parametrize("L", [L3, L5], ids=["periodic", "lees_edwards"])
def test_momentum_and_angular_momentum_conserved(name, L):
    rng = np.random.default_rng(7)
    kind, pot, X, rows, types = _system(name, rng, L)
    assert _crosses(X, L, rows)
    e, W, f = _call(kind, pot, _wrap(X, L), L, rows, types)
    scale = np.abs(f).sum()
    assert np.abs(f.sum(0)).max() < 1e-12 * scale
    # torque about the origin of the unwrapped (minimum-image consistent) configuration
    torque = np.cross(X, f).sum(0)
    assert np.abs(torque).max() < 1e-12 * (np.linalg.norm(X, axis=1)[:, None] * np.abs(f)).sum()


@pytest.mark.parametrize("name", list(POTENTIALS))
def test_virial_is_sum_of_position_times_force(name):
    """No periodic crossing: W = sum_i x_i f_i; symmetric for bonds (central forces) and angles
    (no torque)."""
    rng = np.random.default_rng(3)
    kind, pot, lengths = POTENTIALS[name]
    big = np.array([40.0, 40.0, 40.0])
    X, bonds, angles = _chain_walk(rng, 3, 8, lengths, start=(20.0, 20.0, 20.0))
    rows = bonds if kind == "bond" else angles
    types = rng.integers(0, pot.n_types, rows.shape[0]).astype(np.int32)
    assert not _crosses(X, big, rows)
    e, W, f = _call(kind, pot, X, big, rows, types)
    ref = np.einsum("ia,ib->ab", X, f)
    scale = np.einsum("ia,ib->ab", np.abs(X), np.abs(f)).max()
    np.testing.assert_allclose(W, ref, rtol=0, atol=1e-12 * scale)
    np.testing.assert_allclose(W, W.T, rtol=0, atol=1e-12 * np.abs(W).max())
    if kind == "bond":
        assert np.array_equal(W, W.T)  # built symmetric


def test_bond_virial_formula():
    """W = sum_b r_ab r_ab c_b, f_ab = c_b r_ab: the one-bond values by hand."""
    pot = HarmonicBond(10.0, 1.0)
    x = np.array([[5.9, 0.1, 0.2], [0.3, 0.1, 0.2]])  # across x: r_ab = (-0.4, 0, 0)
    e, W, f = _call("bond", pot, x, L3, np.array([[0, 1]]), np.array([0], np.int32))
    r = 0.4
    assert e == pytest.approx(0.5 * 10.0 * (r - 1.0) ** 2)
    np.testing.assert_allclose(f[0], [-10.0 * (r - 1.0) * (-1.0), 0, 0])
    np.testing.assert_allclose(f[1], -f[0])
    np.testing.assert_allclose(W, np.diag([-0.4 * f[0, 0], 0, 0]))


# ----------------------------------------------------------------------------- row order
@pytest.mark.parametrize("name", list(POTENTIALS))
@pytest.mark.parametrize("L", [L3, L5], ids=["periodic", "lees_edwards"])
def test_results_do_not_depend_on_row_order(name, L):
    rng = np.random.default_rng(13)
    kind, pot, X, rows, types = _system(name, rng, L)
    x = _wrap(X, L)
    n = x.shape[0]
    ids = np.arange(n) + 1000
    f0 = rng.normal(size=(n, 3))  # forces already there (the pair pass)
    fa = f0.copy()
    fn = bond_forces if kind == "bond" else angle_forces
    ea, Wa = fn(pot, x, L, rows, types, fa, ids)
    perm = rng.permutation(n)     # new row q holds old row perm[q]
    inv = np.empty(n, np.int64)
    inv[perm] = np.arange(n)
    fb = f0[perm].copy()
    eb, Wb = fn(pot, x[perm], L, inv[rows], types, fb, ids[perm])
    assert np.array_equal(fb[inv], fa)  # bit for bit, by id
    assert eb == ea
    assert np.array_equal(Wa, Wb)


# ----------------------------------------------------------------------------- FENE overstretch
@pytest.mark.parametrize("L", [L3, L5], ids=["periodic", "lees_edwards"])
def test_overstretched_fene_raises_and_adds_nothing(L):
    rng = np.random.default_rng(2)
    pot = FENEBond(30.0, 1.5, epsilon=1.0, sigma=1.0)
    X, bonds, _ = _chain_walk(rng, 3, 6, (0.9, 1.3))
    i = np.where((bonds[:, 0] == 8) & (bonds[:, 1] == 9))[0][0]
    d = X[9] - X[8]
    X[9:] += (1.7 / np.linalg.norm(d) - 1.0) * d  # the bond of rows 8, 9: r = 1.7 > R0 = 1.5
    x = _wrap(X, L)
    n = x.shape[0]
    ids = rng.permutation(n) + 500
    f = rng.normal(size=(n, 3))
    f_before = f.copy()
    types = np.zeros(len(bonds), np.int32)
    with pytest.raises(BondOverstretched) as err:
        bond_forces(pot, x, L, bonds, types, f, ids)
    msg = str(err.value)
    assert f"id {ids[8]}" in msg and f"id {ids[9]}" in msg and f"bond {i}" in msg and "R0 = 1.5" in msg
    assert err.value.ids == (ids[8], ids[9]) and err.value.bond == i and err.value.r > 1.5
    assert np.array_equal(f, f_before)
    with pytest.raises(BondOverstretched, match="row 8 and row 9"):
        bond_forces(pot, x, L, bonds, types, f)
    assert np.array_equal(f, f_before)


def test_fene_at_exactly_r_max_raises():
    pot = FENEBond(30.0, 1.5)
    x = np.array([[1.0, 1.0, 1.0], [2.5, 1.0, 1.0]])
    f = np.zeros((2, 3))
    with pytest.raises(BondOverstretched):
        bond_forces(pot, x, L3, np.array([[0, 1]]), np.array([0], np.int32), f)
    assert not f.any()


# ----------------------------------------------------------------------------- angles at 0 and pi
@pytest.mark.parametrize("theta0", [math.pi, 2.0, 0.0, 1.0])
@pytest.mark.parametrize("theta", [math.pi, 0.0])
def test_collinear_angles_give_finite_zero_force(theta, theta0):
    """sin theta = 0: zero force (the limit for theta0 at that end; the documented choice
    otherwise), energy (k/2)(theta - theta0)^2, no NaN."""
    pot = HarmonicAngle(4.0, theta0)
    j = np.array([3.0, 2.0, 2.5])
    e1 = np.array([0.6, 0.8, 0.0])
    x = np.array([j + 1.1 * e1, j, j + (-0.9 if theta == math.pi else 0.7) * e1])
    e, W, f = _call("angle", pot, x, L3, np.array([[0, 1, 2]]), np.array([0], np.int32))
    assert np.all(np.isfinite(f)) and np.all(np.isfinite(W))
    assert not f.any() and not W.any()
    assert e == pytest.approx(0.5 * 4.0 * (theta - theta0) ** 2, abs=1e-12)


@pytest.mark.parametrize("side", [1, -1])
@pytest.mark.parametrize("eps", [1e-4, 1e-7, 1e-9])
def test_nearly_straight_angle_force_is_the_smooth_limit(eps, side):
    """theta0 = pi, theta = pi - eps: |f_i| = k eps / r_1 along the perpendicular (accurate via
    atan2, where acos would lose half the digits), and the gradient check holds."""
    k = 4.0
    pot = HarmonicAngle(k, math.pi)
    j = np.array([3.0, 2.0, 2.5])
    r1, r2 = 1.1, 0.9
    x = np.array([j + [r1, 0, 0], j, j + r2 * np.array([-math.cos(eps), side * math.sin(eps), 0.0])])
    e, W, f = _call("angle", pot, x, L3, np.array([[0, 1, 2]]), np.array([0], np.int32))
    assert e == pytest.approx(0.5 * k * eps ** 2, rel=1e-6)
    # i is pushed away from the side of k (opening the angle to pi), perpendicular to r_1
    np.testing.assert_allclose(f[0], [0.0, -side * k * eps / r1, 0.0], rtol=1e-6, atol=1e-14 * k * eps)
    np.testing.assert_allclose(f.sum(0), 0.0, atol=1e-15)
    if eps >= 1e-4:
        g = _numerical_gradient("angle", pot, x, L3, np.array([[0, 1, 2]]), np.array([0], np.int32), h=1e-7)
        assert np.abs(f + g).max() < 1e-5 * np.abs(f).max()


def test_zero_length_arm_and_zero_bond():
    """Degenerate geometry gives finite (zero) forces: an angle arm of zero length, a harmonic
    bond of zero length with r0 > 0; with r0 = 0 the force -k r_ab is exact at any r."""
    x = np.array([[1.0, 1.0, 1.0], [1.0, 1.0, 1.0], [2.0, 1.0, 1.0]])
    e, W, f = _call("angle", HarmonicAngle(3.0, 2.0), x, L3, np.array([[0, 1, 2]]), np.array([0], np.int32))
    assert not f.any() and np.isfinite(e)
    e, W, f = _call("bond", HarmonicBond(3.0, 0.5), x, L3, np.array([[0, 1]]), np.array([0], np.int32))
    assert not f.any() and e == pytest.approx(0.5 * 3.0 * 0.25)
    e, W, f = _call("bond", HarmonicBond(3.0, 0.0), x, L3, np.array([[0, 2]]), np.array([0], np.int32))
    np.testing.assert_allclose(f[0], [3.0, 0, 0])


def test_empty_lists():
    x = np.zeros((3, 3))
    f = np.zeros((3, 3))
    e, W = bond_forces(HarmonicBond(1.0, 1.0), x, L3, np.zeros((0, 2), np.int64), np.zeros(0, np.int32), f)
    assert e == 0.0 and W.shape == (3, 3) and not W.any()
    e, W = angle_forces(HarmonicAngle(1.0, 1.0), x, L5, np.zeros((0, 3), np.int64), np.zeros(0, np.int32), f)
    assert e == 0.0 and not f.any()


# ----------------------------------------------------------------------------- parameters
@pytest.mark.parametrize("make", [
    lambda: HarmonicBond(-1.0, 1.0),
    lambda: HarmonicBond(1.0, -0.1),
    lambda: HarmonicBond([1.0, 2.0], [1.0, 1.0, 1.0]),
    lambda: HarmonicBond(float("nan"), 1.0),
    lambda: HarmonicBond(1.0, float("inf")),
    lambda: HarmonicBond([], []),
    lambda: HarmonicBond([[1.0]], 1.0),
    lambda: HarmonicBond("stiff", 1.0),
    lambda: FENEBond(-30.0, 1.5),
    lambda: FENEBond(30.0, 0.0),
    lambda: FENEBond(30.0, -1.5),
    lambda: FENEBond(30.0, [1.5, float("nan")]),
    lambda: FENEBond([30.0, 20.0], [1.5, 1.5, 1.5]),
    lambda: FENEBond(30.0, 1.5, epsilon=-1.0),
    lambda: FENEBond(30.0, 1.5, epsilon=1.0, sigma=0.0),
    lambda: FENEBond(30.0, 1.5, epsilon=[1.0, 1.0], sigma=[1.0, 1.0, 1.0]),
    lambda: HarmonicAngle(-1.0, 2.0),
    lambda: HarmonicAngle(1.0, 4.0),
    lambda: HarmonicAngle(1.0, -0.1),
    lambda: HarmonicAngle([1.0, 2.0], [2.0, 2.0, 2.0]),
    lambda: HarmonicAngle(float("nan"), 2.0),
])
def test_bad_parameters_raise(make):
    with pytest.raises(ValueError):
        make()


def test_parameters_broadcast_and_round_trip():
    p = FENEBond([30.0, 20.0], 1.5, epsilon=1.0)
    assert p.n_types == 2 and p.r_max.tolist() == [1.5, 1.5] and p.sigma.tolist() == [1.0, 1.0]
    assert HarmonicBond(1.0, 2.0).n_types == 1
    for pot in (HarmonicBond([1.0, 2.0], [0.5, 0.0]), p, HarmonicAngle([3.0], [math.pi])):
        d = pot.to_dict()
        q = potential_from_dict(d)
        assert type(q) is type(pot) and q.to_dict() == d
    assert HarmonicBond([1.0, 2.0], [0.5, 0.0]).to_dict() == {"type": "harmonic", "k": [1.0, 2.0], "r0": [0.5, 0.0]}
    assert p.to_dict()["type"] == "fene" and HarmonicAngle(1.0, 2.0).to_dict()["type"] == "harmonic_angle"
    with pytest.raises(ValueError):
        potential_from_dict({"type": "morse"})


def test_bad_call_arguments_raise():
    pot = HarmonicBond([1.0, 2.0], 1.0)
    x = np.zeros((4, 3))
    x[:, 0] = [0.5, 1.5, 2.5, 3.5]
    rows = np.array([[0, 1], [1, 2]])
    t = np.array([0, 1], np.int32)
    f = np.zeros((4, 3))
    bond_forces(pot, x, L3, rows, t, f)
    with pytest.raises(ValueError):
        bond_forces(pot, x, L3, np.array([[0, 4]]), t[:1], f)           # row out of range
    with pytest.raises(ValueError):
        bond_forces(pot, x, L3, rows, np.array([0, 2], np.int32), f)    # type out of range
    with pytest.raises(ValueError):
        bond_forces(pot, x, L3, rows, t[:1], f)                         # one type per bond
    with pytest.raises(ValueError):
        bond_forces(pot, x, L3, np.array([[1, 1]]), t[:1], f)           # a bond to itself
    with pytest.raises(ValueError):
        bond_forces(pot, x, L3, rows, t, np.zeros((4, 3), np.float32))  # f not float64
    with pytest.raises(ValueError):
        bond_forces(pot, x, L3[:2], rows, t, f)                          # L of 2
    with pytest.raises(ValueError):
        bond_forces(pot, x, L3, rows.astype(float), t, f)               # rows not integers
    with pytest.raises(TypeError):
        bond_forces(HarmonicAngle(1.0, 2.0), x, L3, rows, t, f)          # an angle potential
    with pytest.raises(TypeError):
        angle_forces(pot, x, L3, np.array([[0, 1, 2]]), t[:1], f)
    with pytest.raises(ValueError):
        angle_forces(HarmonicAngle(1.0, 2.0), x, L3, np.array([[0, 1, 0]]), t[:1], f)
