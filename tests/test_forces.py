"""Isothermal SDPD forces (docs/model.md): hand calculation, random-force covariance,
antisymmetry, and the engine against the independent O(N^2) reference (tests/reference_forces.py).
"""
import math
import os
import sys

import numpy as np
import pytest

import sdpd
from sdpd.physics.kernels import KERNELS
from sdpd.physics.noise import normal3, pair_key

sys.path.insert(0, os.path.dirname(__file__))
from reference_forces import kernel_WF, reference_forces  # noqa: E402

E3 = np.array([2.0, 3.0, 6.0]) / 7.0  # a unit vector with rational components


def _sim(st, model, dt=0.01, seed=7, skin=None):
    return sdpd.Simulation(st, model, sdpd.VelocityVerlet(dt=dt), seed=seed, skin=skin, dt_policy="ignore")


def _by_id(st, a):
    """Rows of ``a`` (aligned with st) in global-id order."""
    return a[np.argsort(st.id)]


def _pair_state(dim, sep, L=3.0, m=0.4, v0=None, v1=None, ids=(0, 1), origin=None):
    box = sdpd.Box([L] * dim)
    x0 = np.full(3, 1.0) if origin is None else np.asarray(origin, float)
    x0[dim:] = 0.0
    x1 = x0 - np.asarray(sep, float)
    v = np.zeros((2, 3))
    if v0 is not None:
        v[0, :dim] = v0[:dim]
        v[1, :dim] = v1[:dim]
    return sdpd.State(box, np.array([x0, x1])[:, :dim], v=v[:, :dim], mass=m, ids=ids)


# ----------------------------------------------------------------------------- hand calculations
def test_two_particles_3d_by_hand():
    """Lucy rc = 1, r = 0.5 along e = (2,3,6)/7, m = 0.4, Tait rho0 = c0 = 1, gamma = 7, eta = 0.8, kT = 0.

    Spec Sec. 3 (Lucy 3D): W(0) = N3 = 105/(16 pi) = 2.0889086280811, W(0.5) = N3 (1 + 1.5) 0.5^3
      => d = W(0) + W(r) = 1.3125 N3 = 2.7416925743565 for both particles (docs/model.md, self term).
    Spec Sec. 4.1: rho = m d = 1.0966770297426, P = (1/7)(rho^7 - 1) = 0.12969725236357.
    Spec Sec. 3: F(0.5) = 315/(4 pi) (1 - 0.5)^2 = 6.2667258842434.
    Spec Sec. 5.1: f^C_0 = (P/d^2 + P/d^2) F r_01 = 2 * 0.017254137873596 * F * 0.5 e
                         = (0.030893414977934, 0.046340122466900, 0.092680244933801).
    a = b = 5 eta/3 (3D, zeta = 0); g = F/d^2 = 0.83368730217712; v_01 = (0.15, -0.3, 0.3),
    e.v_01 = 0.17142857142857: f^D_0 = -g [a v_01 + b e (e.v_01)]
                         = (-0.22118234547556, 0.25180759331064, -0.49680957599126).
    """
    st = _pair_state(3, 0.5 * E3, v0=np.array([0.1, -0.2, 0.3]), v1=np.array([-0.05, 0.1, 0.0]))
    model = sdpd.IsothermalSDPD(sdpd.LucyKernel(rc=1.0, dim=3), sdpd.TaitEOS(rho0=1.0, c0=1.0, gamma=7.0),
                                eta=0.8, kT=0.0)
    sim = _sim(st, model)
    N3 = 105 / (16 * math.pi)
    d = N3 + N3 * (1 + 3 * 0.5) * (1 - 0.5) ** 3
    assert d == pytest.approx(2.7416925743565, rel=1e-12)
    assert np.allclose(sim.density, d, rtol=1e-14, atol=0)
    rho = 0.4 * d
    P = (1.0 / 7.0) * (rho ** 7 - 1.0)
    F = 315 / (4 * math.pi) * (1 - 0.5) ** 2
    fC = 2 * P / d ** 2 * F * 0.5 * E3
    assert fC == pytest.approx([0.030893414977934, 0.046340122466900, 0.092680244933801], rel=1e-12)
    eta = 0.8
    a = b = 5 * eta / 3
    g = F / d ** 2
    v01 = np.array([0.15, -0.3, 0.3])
    fD = -g * (a * v01 + b * E3 * (E3 @ v01))
    assert fD == pytest.approx([-0.22118234547556, 0.25180759331064, -0.49680957599126], rel=1e-12)
    f = _by_id(sim.state, sim.f)
    assert np.allclose(f[0], fC + fD, rtol=1e-13, atol=1e-15)
    assert np.array_equal(f[1], -f[0])
    # virial split by category (docs/model.md pressure tensor): r_01 f_01^T
    r01 = 0.5 * E3
    assert np.allclose(sim.engine.virial[0], np.outer(r01, fC), rtol=1e-13, atol=1e-16)
    assert np.allclose(sim.engine.virial[1], np.outer(r01, fD), rtol=1e-13, atol=1e-16)
    assert np.all(sim.engine.virial[2] == 0.0)


def test_two_particles_2d_by_hand_with_bulk_viscosity():
    """2D, Lucy rc = 1, r = 0.5 along (3,4)/5, linear EOS c = 2, rho0 = 1, eta = 0.8, zeta = 0.3.

    Spec Sec. 5.1 in D = 2: a = (D+2) eta/D - zeta = 2 eta - zeta = 1.3, b = (D+2)(zeta + 0) = 1.2
    (the LAMMPS 3D form would give a = b = 4/3 here).  d = (5/pi) 1.3125 = 2.0889086280811,
    rho = 0.4 d = 0.83556345123245, P = 4 (rho - 1) = -0.65774619507021 (tension: attractive),
    F = 60/pi (0.5)^2 = 4.7746482927569 (docs/model.md).
    """
    e = np.array([0.6, 0.8, 0.0])
    st = _pair_state(2, 0.5 * e, v0=np.array([0.2, 0.1, 0]), v1=np.array([0.0, -0.1, 0]))
    model = sdpd.IsothermalSDPD(sdpd.LucyKernel(rc=1.0, dim=2), sdpd.LinearEOS(rho0=1.0, c=2.0),
                                eta=0.8, zeta=0.3, kT=0.0)
    assert (model.a, model.b) == pytest.approx((1.3, 1.2), rel=1e-14)
    sim = _sim(st, model)
    d = 5 / math.pi * 1.3125
    assert np.allclose(sim.density, d, rtol=1e-14)
    P = 4.0 * (0.4 * d - 1.0)
    assert P == pytest.approx(-0.65774619507021, rel=1e-12)
    F = 60 / math.pi * 0.25
    fC = 2 * P / d ** 2 * F * 0.5 * e
    g = F / d ** 2
    v01 = np.array([0.2, 0.2, 0.0])
    fD = -g * (1.3 * v01 + 1.2 * e * (e @ v01))
    f = _by_id(sim.state, sim.f)
    assert np.allclose(f[0], fC + fD, rtol=1e-13, atol=1e-15)
    assert f[0, 0] * e[0] + f[0, 1] * e[1] < 0  # tension pulls particle 0 towards 1 (with fD)
    assert np.all(sim.f[:, 2] == 0.0)


@pytest.mark.parametrize("dist", ["uniform", "gaussian"])
@pytest.mark.parametrize("dim", [2, 3])
def test_two_particle_random_force_deterministic_value(dim, dist):
    """Construction (C), docs/model.md: f^R on the lower id is
    sqrt(2 kT g/dt) [sqrt(a+b) (e.xi) e + sqrt(a) (xi - (e.xi) e)] with xi = normal3(pair_key(seed, step,
    lo, hi, 0)); the other particle gets exactly minus that."""
    e = E3.copy() if dim == 3 else np.array([0.6, 0.8, 0.0])
    ids = (11, 4)  # the particle at the origin has the *higher* id: its xi is -xi
    st = _pair_state(dim, 0.6 * e, ids=ids)
    kT, dt, seed, eta, zeta = 0.3, 0.02, 12345, 1.1, 0.4
    k = sdpd.WendlandC2Kernel(rc=1.0, dim=dim)
    eos = sdpd.TaitEOS(rho0=1.0, c0=1.0)
    noisy = sdpd.IsothermalSDPD(k, eos, eta=eta, zeta=zeta, kT=kT, distribution=dist)
    quiet = sdpd.IsothermalSDPD(k, eos, eta=eta, zeta=zeta, kT=0.0)
    s1, s0 = _sim(st.copy(), noisy, dt=dt, seed=seed), _sim(st.copy(), quiet, dt=dt, seed=seed)
    fR = _by_id(s1.state, s1.f) - _by_id(s0.state, s0.f)  # rows: id 4, id 11
    W, F = kernel_WF("wendland_c2", dim, 1.0, np.array([0.0, 0.6]))
    d = W.sum()
    g = F[1] / d ** 2
    a, b = noisy.a, noisy.b
    xi = np.array(normal3(pair_key(seed, 0, 4, 11, 0), 0 if dist == "uniform" else 1))
    xi[dim:] = 0.0
    # e points from particle id 4 (at x0 - 0.6 e) to id 11 (at x0): e_{4,11} = -e; xi for id 4 is +xi
    e4 = -e
    exi = e4 @ xi
    expect = math.sqrt(2 * kT * g / dt) * (math.sqrt(a + b) * exi * e4 + math.sqrt(a) * (xi - exi * e4))
    scale = np.abs(expect).max()
    assert np.allclose(fR[0], expect, rtol=0, atol=1e-12 * scale)
    assert np.allclose(fR[1], -expect, rtol=0, atol=1e-12 * scale)


# ----------------------------------------------------------------------------- covariance
def _dimer_lattice(dim, sep, n, rc):
    """n^D isolated pairs (separation vector sep) on a lattice of pitch 2 rc + |sep|: no pair
    interacts with another (all inter-dimer distances > rc)."""
    pitch = 2 * rc + np.linalg.norm(sep)
    g = np.stack(np.meshgrid(*[np.arange(n)] * dim, indexing="ij"), -1).reshape(-1, dim) * pitch + 0.3
    x = np.zeros((2 * len(g), dim))
    x[0::2] = g
    x[1::2] = g - sep[:dim]
    return sdpd.State(sdpd.Box([n * pitch] * dim), x, mass=1.0)


@pytest.mark.parametrize("noise,dim,dist", [
    ("vector", 3, "gaussian"),
    pytest.param("vector", 2, "uniform", marks=pytest.mark.slow),  # 2D: ("matrix", 2, "gaussian") stays
    ("matrix", 3, "gaussian"), ("matrix", 3, "uniform"),
    ("matrix", 2, "gaussian"),
    pytest.param("vector", 3, "uniform", marks=pytest.mark.slow),  # (matrix, 3, uniform) stays
])
def test_random_force_covariance(noise, dim, dist):
    """FDT, docs/model.md: <f^R f^R^T> = (2 kT/dt) g (a I + b e e^T), mean 0, for both constructions,
    with a != b (zeta > 0) so that construction (A) is tested beyond the LAMMPS a = b shortcut.

    Samples: 6^D or 12^2 isolated dimers x 150 steps (n = 32400 / 21600 draws).  Each covariance
    element c_ab = <x_a x_b> is checked to 5 standard errors, SE_ab = std(x_a x_b)/sqrt(n) estimated
    from the same samples (about 0.8% of the diagonal for a Gaussian)."""
    rc, r = 1.0, 0.55
    e = E3.copy() if dim == 3 else np.array([0.28, 0.96, 0.0])
    st = _dimer_lattice(dim, r * e, 6 if dim == 3 else 12, rc)
    kT, dt, eta, zeta = 0.5, 0.01, 1.0, 0.6
    k = sdpd.CubicSplineKernel(rc=rc, dim=dim)
    eos = sdpd.TaitEOS(rho0=1.0, c0=1.0)
    model = sdpd.IsothermalSDPD(k, eos, eta=eta, zeta=zeta, kT=kT, noise=noise, distribution=dist)
    quiet = sdpd.IsothermalSDPD(k, eos, eta=eta, zeta=zeta, kT=0.0)
    sim = _sim(st, model, dt=dt, seed=2024)
    st = sim.state
    s0 = _sim(st.copy(), quiet, dt=dt)
    f0 = _by_id(s0.state, s0.f)  # deterministic part (v = 0: conservative only), in id order
    f = np.zeros_like(sim.f)
    samples = []
    for step in range(1, 151):
        sim.engine.forces(st, st.v, step, dt, sim.seed, f)
        fr = _by_id(st, f) - f0
        # ids 2k (lattice site, the lower id) and 2k+1 form dimer k
        samples.append(fr[0::2, :dim])
        # antisymmetry per pair: the partner receives minus the random force (to round-off of f - f0)
        assert np.allclose(fr[1::2, :dim], -samples[-1], rtol=0, atol=1e-12 * np.abs(fr).max())
    X = np.concatenate(samples)
    n = X.shape[0]
    W, F = kernel_WF("cubic", dim, rc, np.array([0.0, r]))
    g = F[1] / W.sum() ** 2
    a, b = model.a, model.b
    assert abs(a - b) > 0.9  # a != b
    ed = e[:dim]
    C = 2 * kT / dt * g * (a * np.eye(dim) + b * np.outer(ed, ed))
    mean_se = np.sqrt(np.diag(C) / n)
    assert np.all(np.abs(X.mean(0)) < 5 * mean_se), X.mean(0) / mean_se
    prod = X[:, :, None] * X[:, None, :]
    Chat = prod.mean(0)
    se = prod.std(0) / math.sqrt(n)
    assert np.all(np.abs(Chat - C) < 5 * se), (Chat - C) / se
    # the parallel/perpendicular split of docs/model.md (C): s_par^2 = 2kT(a+b)g, s_perp^2 = 2kT a g
    # (relative SE of a variance is sqrt((kurtosis - 1)/n) <= sqrt(2/n): the components are linear
    # combinations of independent unit-variance numbers of kurtosis <= 3)
    par = X @ ed
    assert np.var(par) == pytest.approx(2 * kT / dt * g * (a + b), rel=5 * math.sqrt(2 / n))
    perp = X - par[:, None] * ed[None]
    assert np.mean((perp ** 2).sum(1)) == pytest.approx(2 * kT / dt * g * a * (dim - 1), rel=5 * math.sqrt(2 / n))


# ----------------------------------------------------------------------------- antisymmetry
@pytest.mark.parametrize("noise", ["vector", "matrix"])
@pytest.mark.parametrize("dim", [2, 3])
def test_pair_antisymmetry_in_many_orientations(noise, dim):
    """Two particles at random orientations (all parts, noise on): f_1 = -f_0 exactly, and the
    conservative + dissipative force is rotation covariant: f(R x, R v) = R f(x, v)."""
    rng = np.random.default_rng(3)
    k = sdpd.LucyKernel(rc=1.0, dim=dim)
    eos = sdpd.TaitEOS(rho0=1.0, c0=1.0)
    noisy = sdpd.IsothermalSDPD(k, eos, eta=0.9, zeta=0.2, kT=0.4, noise=noise)
    quiet = sdpd.IsothermalSDPD(k, eos, eta=0.9, zeta=0.2, kT=0.0)
    sep0 = np.array([0.45, 0.0, 0.0])
    dv0 = np.array([0.3, -0.2, 0.1 if dim == 3 else 0.0])
    ref = None
    for _ in range(8):
        if dim == 3:
            R, _r = np.linalg.qr(rng.normal(size=(3, 3)))
        else:
            t = rng.uniform(0, 2 * math.pi)
            R = np.array([[math.cos(t), -math.sin(t), 0], [math.sin(t), math.cos(t), 0], [0, 0, 1]])
        st = _pair_state(dim, R @ sep0, v0=R @ dv0, v1=np.zeros(3))
        for model in (noisy, quiet):
            sim = _sim(st.copy(), model)
            f = _by_id(sim.state, sim.f)
            assert np.array_equal(f[1], -f[0])
        f_rot = R.T @ f[0]  # quiet force mapped back to the reference orientation
        if ref is None:
            ref = f_rot
        assert np.allclose(f_rot, ref, rtol=0, atol=1e-13 * np.abs(ref).max())


@pytest.mark.parametrize("noise", ["vector", "matrix"])
def test_pair_force_independent_of_owner(noise):
    """The same pair shifted across the periodic boundary changes which particle the half list
    makes "i" (cell order flips); forces per id must agree, noise included (docs/model.md)."""
    k = sdpd.LucyKernel(rc=1.0, dim=3)
    model = sdpd.IsothermalSDPD(k, sdpd.TaitEOS(rho0=1.0, c0=1.0), eta=0.9, kT=0.4, noise=noise)
    sep = 0.45 * E3
    out, first = [], set()
    for origin in ([1.0, 1.0, 1.0], [1.25, 1.3, 1.5], [0.1, 0.1, 0.1], [2.9, 2.8, 2.9]):
        st = _pair_state(3, sep, origin=origin, v0=np.array([0.1, 0.2, 0.3]), v1=np.zeros(3), ids=(5, 9))
        sim = _sim(st, model)
        first.add(int(sim.state.id[0]))  # after the spatial sort, index 0 owns the pair (n_slab = 2)
        out.append(_by_id(sim.state, sim.f))
    assert first == {5, 9}  # both ownerships occurred
    for f in out[1:]:
        assert np.allclose(f, out[0], rtol=0, atol=1e-12 * np.abs(out[0]).max())


@pytest.mark.parametrize("noise", ["vector", "matrix"])
def test_total_force_vanishes(noise):
    """sum_i f_i = 0 to round-off with all three parts (pairwise antisymmetric forces, docs/thermal.md)."""
    st = _jittered(3, 7, seed=5)
    model = sdpd.IsothermalSDPD(sdpd.LucyKernel(rc=2.5, dim=3), sdpd.TaitEOS(rho0=1.0, c0=5.0),
                                eta=1.0, kT=0.5, noise=noise)
    sim = _sim(st, model)
    tot = np.abs(sim.f.sum(0)).max()
    # round-off of ~N*nbrs additions of O(|f|) terms: << 1e-13 sum|f_i|
    assert tot < 1e-13 * np.abs(sim.f).sum()


# ----------------------------------------------------------------------------- engine vs reference
def _jittered(dim, n, seed, jitter=0.3, unequal=True):
    """Lattice with uniform jitter +-0.3 Delta, random velocities, unequal masses, shuffled sparse ids."""
    x, box = sdpd.lattice("square" if dim == 2 else "sc", n, 1.0)
    rng = np.random.default_rng(seed)
    x = x + rng.uniform(-jitter, jitter, x.shape)
    m = rng.uniform(0.6, 1.4, len(x)) if unequal else 1.0
    v = rng.normal(0.0, 0.5, (len(x), dim))
    ids = rng.permutation(len(x)) * 3 + 5
    return sdpd.State(box, x, v=v, mass=m, ids=ids)


CASES = [  # (dim, kernel, noise, distribution): all six kernels, both dims/constructions/distributions
    (3, "lucy", "vector", "uniform"),
    (3, "lucy", "matrix", "gaussian"),
    (2, "lucy", "matrix", "uniform"),
    (2, "lucy", "vector", "gaussian"),
    (3, "cubic", "vector", "gaussian"),
    (2, "cubic", "matrix", "uniform"),
    (3, "quintic", "matrix", "uniform"),
    (2, "quintic", "vector", "gaussian"),
    (3, "wendland_c2", "matrix", "gaussian"),
    (2, "wendland_c4", "vector", "uniform"),
    (3, "wendland_c6", "vector", "gaussian"),
]


def _rel(a, b):
    return np.abs(a - b).max() / np.abs(b).max()


@pytest.mark.parametrize("dim,kname,noise,dist", CASES)
def test_engine_equals_brute_force_reference(dim, kname, noise, dist):
    """Cell-list engine forces = O(N^2) reference to 1e-12 of max |f|, random positions,
    unequal masses, noise on; densities and the per-category virial too; then again after a few
    steps (neighbour-list rebuilds, re-sorted state) at another step number and velocities."""
    st = _jittered(dim, 7 if dim == 3 else 14, seed=10 * dim + sorted(KERNELS).index(kname))
    k = KERNELS[kname](rc=2.9, dim=dim)
    model = sdpd.IsothermalSDPD(k, sdpd.TaitEOS(rho0=1.0, c0=5.0, background_pressure=0.5),
                                eta=2.0, zeta=0.3, kT=0.4, noise=noise, distribution=dist)
    dt, seed = 0.004, 99
    sim = _sim(st, model, dt=dt, seed=seed, skin=0.2)
    st = sim.state
    ref = reference_forces(st, model, 0, dt, seed)
    for part in ("fC", "fD", "fR"):  # every part contributes at the level tested
        assert np.abs(ref[part]).max() > 0.02 * np.abs(ref["f"]).max(), part
    assert _rel(sim.density, ref["d"]) < 1e-13
    assert _rel(sim.f, ref["f"]) < 1e-12
    for c in range(3):
        assert _rel(sim.engine.virial[c], ref["virial"][c]) < 1e-12, c
    # the deterministic parts alone, to the same relative precision
    quiet = sdpd.IsothermalSDPD(k, model.eos, eta=2.0, zeta=0.3, kT=0.0)
    sq = _sim(st.copy(), quiet, dt=dt, seed=seed, skin=0.2)
    rq = reference_forces(sq.state, quiet, 0, dt, seed)
    assert _rel(sq.f, rq["f"]) < 1e-12
    # later: moved particles, rebuilt lists, other step key, arbitrary velocities
    sim.run(25)
    assert sim.engine.nlist.n_builds >= 2
    rng = np.random.default_rng(1)
    v = rng.normal(0.0, 0.5, st.v.shape)
    v[:, dim:] = 0.0
    f = np.zeros_like(sim.f)
    sim.engine.forces(st, v, 12345, dt, seed, f)
    ref = reference_forces(st, model, 12345, dt, seed, v=v)
    assert _rel(f, ref["f"]) < 1e-12
