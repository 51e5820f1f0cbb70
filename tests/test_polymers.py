"""Polymer chains: the worm-like spring, the Langevin bath, the chain builders and observables,
bond-length and bond-angle distributions against their Boltzmann forms, and the Rouse modes of a
free-draining chain against the exact theory of the discrete chain (docs/polymers.md).

Statistical tolerances.  Histograms: samples taken one time unit apart (many times the bond's
relaxation time 1/gamma and gamma m/k_eff, so independent), chi^2 over the bins expecting more
than 20 counts, which has mean dof and standard deviation sqrt(2 dof); the test allows dof + 5
sqrt(2 dof) (a false alarm about once in 10^5).  Equipartition: the standard error of the mean of
m v_a^2 / kT from N particles and the run's length in velocity relaxation times.  Rouse modes: the
chains are independent, so the spread of the estimates among groups of chains gives the standard
error of their mean; the tests allow 4 of those.
"""
import math

import numpy as np
import pytest
from scipy.integrate import quad

import sdpd
from sdpd.analysis import polymers as P
from sdpd.builders import Chains, random_walk_chains, solvent_chains
from sdpd.forces import (AngleForce, BondForce, FENEBond, HarmonicAngle, HarmonicBond, LangevinForce,
                         WormLikeBond)
from sdpd.forces.bond_potentials import BondOverstretched, bond_forces
from sdpd.models import DPD, DPDParameters


def _no_pair_model(state, rc=3.0):
    """A pair model with no force (a = gamma = 0): the chains feel only their bonds and the bath."""
    p = DPDParameters(state.type_names)
    for a in state.type_names:
        for b in state.type_names:
            p[(a, b)] = dict(a=0.0, gamma=0.0)
    return DPD(p, kT=0.0, rc=rc)


def _bath_sim(state, forces, dt, seed=1, gamma=2.0, kT=1.0):
    sdpd.set_num_threads(1)
    return sdpd.Simulation(state, _no_pair_model(state), sdpd.VelocityVerlet(dt), seed=seed,
                           forces=list(forces) + [LangevinForce(gamma=gamma, kT=kT)])


def _chi2(samples, weight, lo, hi, bins=40):
    """(chi^2, degrees of freedom) of a histogram of ``samples`` against the density ``weight``."""
    edges = np.linspace(lo, hi, bins + 1)
    Z = quad(weight, lo, hi, limit=200)[0]
    expected = np.array([quad(weight, a, b)[0] for a, b in zip(edges[:-1], edges[1:])]) / Z * samples.size
    observed = np.histogram(samples, edges)[0]
    k = expected > 20
    return float(((observed[k] - expected[k]) ** 2 / expected[k]).sum()), int(k.sum() - 1)


# ----------------------------------------------------------------------------- the worm-like spring
def test_wormlike_force_is_the_energy_gradient_with_the_marko_siggia_limits():
    """f = -dU/dr (central differences, 1e-7 relative), F -> (3/2)(kT/p) r/L_c as r -> 0 (the
    Gaussian spring of Kuhn length 2p), and the Marko-Siggia tension at x = r/L_c = 0.9."""
    kT, p, lc = 0.7, 0.4, 2.5
    pot = WormLikeBond(kT=kT, persistence_length=p, r_max=lc)
    L = np.array([20.0, 20.0, 20.0])
    rows, types = np.array([[0, 1]]), np.zeros(1, np.int32)

    def evaluate(r):
        x = np.zeros((2, 3))
        x[1] = r * np.array([0.6, 0.0, 0.8])
        f = np.zeros((2, 3))
        e, _ = bond_forces(pot, x, L, rows, types, f)
        return e, f

    for r in (0.01, 0.5, 1.5, 2.2, 2.45):
        h = 1e-6 * r
        dU = (evaluate(r + h)[0] - evaluate(r - h)[0]) / (2 * h)
        e, f = evaluate(r)
        tension = float(f[0] @ np.array([0.6, 0.0, 0.8]))   # on particle 0, towards particle 1
        assert tension == pytest.approx(dU, rel=1e-7)
        assert np.allclose(f[0], -f[1], rtol=0, atol=0)
    assert evaluate(1e-4)[1][0] @ np.array([0.6, 0, 0.8]) == pytest.approx(1.5 * kT / p * 1e-4 / lc, rel=1e-3)
    x = 0.9
    assert evaluate(x * lc)[1][0] @ np.array([0.6, 0, 0.8]) == pytest.approx(
        kT / p * (0.25 / (1 - x) ** 2 - 0.25 + x), rel=1e-12)
    assert evaluate(0.0)[0] == 0.0


def test_an_overstretched_bond_stops_the_run_naming_the_bond_and_the_step():
    """Two particles flying apart on a weak FENE bond: the run stops at the step the bond passes
    R0, with BondOverstretched naming the bond, both ids and that step."""
    box = sdpd.Box((20.0, 20.0, 20.0))
    st = sdpd.State(box, [[5.0, 5.0, 5.0], [6.0, 5.0, 5.0], [10.0, 10.0, 10.0]],
                    v=[[-2.0, 0, 0], [2.0, 0, 0], [0, 0, 0]], ids=[7, 11, 3])
    st.topology.set("bonds", [[7, 11]])
    sim = sdpd.Simulation(st, _no_pair_model(st), sdpd.VelocityVerlet(0.01), seed=1,
                          forces=[BondForce(FENEBond(k=1e-3, r_max=1.5))])
    with pytest.raises(BondOverstretched, match=r"FENE bond 0 between particles id 7 and id 11 is overstretched "
                                                r"at step (\d+)") as err:
        sim.run(100)
    assert err.value.step == sim.step and 10 <= err.value.step <= 14   # r = 1 + 4 t passes 1.5 at t = 0.125


# ----------------------------------------------------------------------------- the Langevin bath
def test_langevin_bath_gives_equipartition_and_gaussian_velocities():
    """Free particles in the bath (gamma dt = 0.02): m <v_a^2> = kT and <v^4>/<v^2>^2 = 3 per
    component.  4,000 particles, 40 samples 1/gamma apart: the standard error of m<v^2>/kT is
    sqrt(2 / (3 N n)) = 0.0020 (5 of them allowed), of the kurtosis sqrt(96 / (3 N n)) = 0.014."""
    rng = np.random.default_rng(4)
    box = sdpd.Box((40.0, 40.0, 40.0))
    n = 4000
    st = sdpd.State(box, rng.uniform(0, 40, (n, 3)), mass=rng.choice([0.5, 2.0], n))
    kT = 0.5
    sim = _bath_sim(st, [], dt=0.01, gamma=2.0, kT=kT)
    sim.run(300)
    v2, v4 = [], []
    for _ in range(40):
        sim.run(50)
        u = st.v * np.sqrt(st.mass / kT)[:, None]
        v2.append(np.mean(u ** 2))
        v4.append(np.mean(u ** 4))
    se = math.sqrt(2.0 / (3 * n * 40))
    assert abs(np.mean(v2) - 1.0) < 5 * se, np.mean(v2)
    assert abs(np.mean(v4) / np.mean(v2) ** 2 - 3.0) < 5 * math.sqrt(96.0 / (3 * n * 40))


def test_langevin_force_depends_on_ids_not_on_rows():
    """The compiled bath gives the same particles in another row order the same force, bit for bit."""
    from sdpd.forces.langevin import LANGEVIN_STREAM, _langevin
    rng = np.random.default_rng(5)
    n = 300
    v, m = rng.normal(size=(n, 3)), rng.uniform(0.5, 2.0, n)
    t, ids = rng.integers(0, 2, n).astype(np.int32), rng.permutation(10 * n)[:n].astype(np.int64)
    gamma = np.array([1.0, 3.0])
    f1 = np.zeros((n, 3))
    _langevin(f1, v, m, t, ids, gamma, 0.7, 0.01, 3, 9, 123, LANGEVIN_STREAM, 1)
    perm = rng.permutation(n)
    f2 = np.zeros((n, 3))
    _langevin(f2, v[perm], m[perm], t[perm], ids[perm], gamma, 0.7, 0.01, 3, 9, 123, LANGEVIN_STREAM, 1)
    assert np.array_equal(f2, f1[perm])
    f3 = np.zeros((n, 3))
    _langevin(f3, v, m, t, ids, gamma, 0.7, 0.01, 3, 9, 124, LANGEVIN_STREAM, 1)
    assert not np.any(f3 == f1)          # another step: other numbers


def test_langevin_refuses_bad_parameters():
    with pytest.raises(ValueError, match="gamma"):
        LangevinForce(gamma=-1.0, kT=1.0)
    with pytest.raises(ValueError, match="kT"):
        LangevinForce(gamma=1.0, kT=float("nan"))
    with pytest.raises(ValueError, match="noise"):
        LangevinForce(gamma=1.0, kT=1.0, noise="cauchy")


# ----------------------------------------------------------------------------- distributions
def _dimers(n, L, r_start, seed):
    rng = np.random.default_rng(seed)
    c = rng.uniform(0, L, (n, 3))
    u = rng.normal(size=(n, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    st = sdpd.State(sdpd.Box((L, L, L)), np.concatenate([c, c + r_start * u]), v=rng.normal(size=(2 * n, 3)))
    st.topology.set("bonds", np.stack([np.arange(n), np.arange(n) + n], 1))
    return st


@pytest.mark.parametrize("kind", ["fene", "wormlike"])
def test_bond_lengths_follow_the_boltzmann_distribution(kind):
    """2,000 dimers in the bath at kT = 1: the histogram of r against r^2 exp(-U(r)/kT) on (0, R0)."""
    kT = 1.0
    if kind == "fene":
        k, r_max = 5.0, 1.5
        pot = FENEBond(k=k, r_max=r_max)

        def U(r):
            return -0.5 * k * r_max ** 2 * np.log1p(-(r / r_max) ** 2)
    else:
        p, r_max = 0.5, 2.0
        pot = WormLikeBond(kT=kT, persistence_length=p, r_max=r_max)

        def U(r):
            x = r / r_max
            return (kT * r_max / p) * (0.25 / (1 - x) - 0.25 - 0.25 * x + 0.5 * x * x)
    n, L = 2000, 60.0
    st = _dimers(n, L, 0.8, seed=2)
    sim = _bath_sim(st, [BondForce(pot)], dt=0.01, kT=kT)
    sim.run(500)
    r = []
    for _ in range(20):
        sim.run(100)
        d = st.x[st.rows_of(np.arange(n))] - st.x[st.rows_of(np.arange(n) + n)]
        d -= L * np.round(d / L)
        r.append(np.linalg.norm(d, axis=1))
    chi2, dof = _chi2(np.concatenate(r), lambda q: q * q * np.exp(-U(q) / kT), 0.0, r_max)
    assert chi2 < dof + 5 * math.sqrt(2 * dof), (chi2, dof)


def test_bond_angles_follow_the_boltzmann_distribution():
    """2,000 trimers (harmonic bonds k = 50, r0 = 1; harmonic angle k = 3, theta0 = 2) at kT = 1:
    the histogram of theta against sin(theta) exp(-U(theta)/kT) (the bonds do not enter: the
    energy separates and the volume element is r_1^2 r_2^2 dr_1 dr_2 sin(theta) dtheta)."""
    n, L, kT = 2000, 60.0, 1.0
    rng = np.random.default_rng(3)
    c = rng.uniform(0, L, (n, 3))
    x = np.concatenate([c, c + [1.0, 0, 0], c + [1.0, 1.0, 0]])
    st = sdpd.State(sdpd.Box((L, L, L)), x, v=rng.normal(size=(3 * n, 3)))
    i = np.arange(n)
    st.topology.set("bonds", np.concatenate([np.stack([i, i + n], 1), np.stack([i + n, i + 2 * n], 1)]))
    st.topology.set("angles", np.stack([i, i + n, i + 2 * n], 1))
    ka, th0 = 3.0, 2.0
    sim = _bath_sim(st, [BondForce(HarmonicBond(k=50.0, r0=1.0)), AngleForce(HarmonicAngle(k=ka, theta0=th0))],
                    dt=0.005, kT=kT)
    sim.run(1000)
    th = []
    for _ in range(20):
        sim.run(200)
        R = P.chain_positions(st.x[st.rows_of(np.stack([i, i + n, i + 2 * n], 1))], st.box.L)
        th.append(P.bond_angles(R)[:, 0])
    chi2, dof = _chi2(np.concatenate(th), lambda t: np.sin(t) * np.exp(-0.5 * ka * (t - th0) ** 2 / kT),
                      0.0, math.pi)
    assert chi2 < dof + 5 * math.sqrt(2 * dof), (chi2, dof)


# ----------------------------------------------------------------------------- Rouse
def test_rouse_modes_of_the_free_draining_chain_match_the_discrete_theory():
    """32 harmonic chains of N = 8 beads (k = 1, r0 = 0, m = 1) in the bath (zeta = gamma m = 4,
    kT = 1): for p = 1, 2, 3 the mode amplitude <X_p^2> against kT / (2 N k lambda_p) and the
    integral of the mode's autocorrelation against zeta / (k lambda_p), lambda_p = 4 sin^2(p pi /
    2N) (tau_1 = 26, tau_3 = 3.2), over a run of 40 tau_1; 4 standard errors, the errors by the
    jackknife over 8 groups of 4 chains (the time is a nonlinear estimate).  The integral is the Rouse time whatever the mass (the mode is a damped
    oscillator: its autocorrelation is not one exponential, by 8% at p = 3; sdpd.analysis.polymers)."""
    N, nc, k, gamma, dt = 8, 32, 1.0, 4.0, 0.02
    box = sdpd.Box((60.0, 60.0, 60.0))
    x, chains = random_walk_chains(box, nc, N, 1.0, seed=1)
    st = sdpd.State(box, x, v=np.random.default_rng(2).normal(size=x.shape))
    chains.apply(st)
    sim = _bath_sim(st, [BondForce(HarmonicBond(k=k, r0=0.0))], dt=dt, gamma=gamma, seed=3)
    sim.run(int(100 / dt))
    stride = 10
    R = []
    for _ in range(int(1050 / (dt * stride))):
        sim.run(stride)
        R.append(P.chain_positions(st.x[st.rows_of(chains.ids)], st.box.L))
    X = P.rouse_modes(np.array(R), 3)                 # (T, chains, p, 3)
    G = 8
    group = np.arange(nc) % G
    for p in (1, 2, 3):
        tau_th = float(P.rouse_relaxation_time(N, k, gamma, p))
        amp_th = float(P.rouse_mode_amplitude(N, k, 1.0, p))
        lags = int(6 * tau_th / (dt * stride))

        def estimates(chains_used):
            Xp = X[:, chains_used, p]
            C = P.mode_autocorrelation(Xp, lags)
            return np.array([np.mean(Xp ** 2), P.integral_time(C, dt * stride, cutoff=0.15)])

        full = estimates(np.arange(nc))
        jack = np.array([estimates(np.flatnonzero(group != g)) for g in range(G)])
        se = np.sqrt((G - 1) / G * ((jack - jack.mean(0)) ** 2).sum(0))
        for est, err, th, name in zip(full, se, (amp_th, tau_th), ("amplitude", "tau")):
            assert abs(est - th) < 4 * err, (p, name, est, th, err)
            assert err < 0.1 * th, (p, name, err)   # the test resolves 10%: it could fail


# ----------------------------------------------------------------------------- builders and observables
def test_solvent_chains_are_self_avoiding_lattice_walks_and_round_trip():
    st = sdpd.fluid_state("sc", (10, 10, 10), spacing=1.0, rho0=1.0, kT=0.1, seed=1)
    chains = solvent_chains(st, 5, 20, seed=3)
    assert chains.ids.shape == (5, 20) and np.unique(chains.ids).size == 100
    chains.apply(st, angles=True)
    R = P.chain_positions(st.x[st.rows_of(chains.ids)], st.box.L)
    assert np.allclose(P.bond_lengths(R), 1.0)
    assert st.topology.ids("bonds").shape == (95, 2) and st.topology.ids("angles").shape == (90, 3)
    assert st.type_names == ("A", "bead") and np.count_nonzero(st.type == 1) == 100
    mol = st.extra["molecule"]
    assert np.count_nonzero(mol >= 0) == 100 and set(np.unique(mol)) == {-1, 0, 1, 2, 3, 4}
    st.permute(np.random.default_rng(0).permutation(st.N))
    back = Chains.from_state(st)
    for a, b in zip(back.ids, chains.ids):
        assert np.array_equal(a, b) or np.array_equal(a, b[::-1])
    with pytest.raises(ValueError, match="already in a chain"):
        chains.apply(st)
    with pytest.raises(ValueError, match="beads but the state has"):
        solvent_chains(st, 100, 20)


def test_random_walk_chains_keep_their_bond_length_and_distance():
    box = sdpd.Box((12.0, 12.0, 12.0))
    x, chains = random_walk_chains(box, 6, 30, 1.0, min_distance=0.9, seed=4)
    R = P.chain_positions(x[chains.ids], box.L)
    assert np.allclose(P.bond_lengths(R), 1.0)
    d = x[:, None, :] - x[None, :, :]
    d -= 12.0 * np.round(d / 12.0)
    r = np.sqrt((d ** 2).sum(-1)) + np.eye(x.shape[0]) * 10
    assert r.min() >= 0.9 - 1e-12
    with pytest.raises(ValueError, match="bond_length"):
        random_walk_chains(box, 1, 5, 7.0)
    x2, _ = random_walk_chains(sdpd.Box((10.0, 10.0)), 2, 10, 1.0, seed=1)
    assert np.all(x2[:, 2] == 0.0)


def test_chain_positions_undo_the_periodic_and_the_lees_edwards_images():
    """A straight chain along y through the sheared boundary (delta = 3): wrapped, its beads jump
    by L_y in y and by delta in x; chain_positions restores the unit bonds."""
    L = np.array([10.0, 10.0, 10.0])
    delta = 3.0
    y = 8.0 + np.arange(6)                       # crosses y = 10 after three beads
    R = np.stack([np.full(6, 2.0), y, np.full(6, 5.0)], axis=1)
    wrapped = R.copy()
    over = wrapped[:, 1] >= L[1]
    wrapped[over, 1] -= L[1]
    wrapped[over, 0] -= delta                     # the upper image is shifted by +delta
    got = P.chain_positions(wrapped[None], np.array([10.0, 10.0, 10.0, delta, 0.0]))
    assert np.allclose(np.diff(got[0], axis=0), [0.0, 1.0, 0.0])
    plain = P.chain_positions(wrapped[None], L)
    assert not np.allclose(np.diff(plain[0], axis=0), [0.0, 1.0, 0.0])


def test_observables_of_known_shapes():
    R = np.array([[[0.0, 0, 0], [1, 0, 0], [2, 0, 0], [3, 0, 0]]])
    assert P.radius_of_gyration_sq(R)[0] == pytest.approx(1.25)
    assert np.allclose(P.end_to_end(R), [[3.0, 0, 0]])
    assert np.allclose(P.bond_angles(R), math.pi)
    X = P.rouse_modes(R)
    assert np.allclose(X[0, 0], [1.5, 0, 0])
    # the modes are the cosine transform: back-transform R_n = X_0 + 2 sum_p X_p cos(p pi (n + 1/2)/N)
    n = np.arange(4) + 0.5
    back = X[0, 0] + 2 * sum(X[0, p][None, :] * np.cos(p * np.pi * n / 4)[:, None] for p in range(1, 4))
    assert np.allclose(back, R[0])
    a, err = P.scaling_exponent([8, 16, 32, 64], [8 ** 1.2, 16 ** 1.2, 32 ** 1.2, 64 ** 1.2],
                                [1.0, 1.0, 1.0, 1.0])
    assert a == pytest.approx(1.2)


def test_bath_chains_with_wormlike_springs_restart_bit_for_bit(tmp_path):
    """A checkpoint of chains with worm-like bonds, angles and the Langevin bath restarts into the
    same trajectory as the uninterrupted run, the molecule field included."""
    box = sdpd.Box((15.0, 15.0, 15.0))
    x, chains = random_walk_chains(box, 8, 10, 0.8, min_distance=0.7, seed=6)
    st = sdpd.State(box, x, v=np.random.default_rng(6).normal(size=x.shape))
    chains.apply(st, angles=True)
    forces = [BondForce(WormLikeBond(kT=1.0, persistence_length=0.5, r_max=2.0)),
              AngleForce(HarmonicAngle(k=1.0, theta0=math.pi))]
    sim = _bath_sim(st, forces, dt=0.005, gamma=[2.0, 1.0])   # per type: A (unused) and bead
    sim.run(50)
    path = tmp_path / "ck.h5"
    sdpd.io.save_checkpoint(sim, path)
    back = sdpd.io.load_checkpoint(path)
    assert [type(f) for f in back.forces] == [BondForce, AngleForce, LangevinForce]
    sim.run(60)
    back.run(60)
    assert np.array_equal(sim.state.x, back.state.x) and np.array_equal(sim.state.v, back.state.v)
    assert np.array_equal(back.state.extra["molecule"][np.argsort(back.state.id)],
                          sim.state.extra["molecule"][np.argsort(sim.state.id)])


def _ideal_chain_rg2(N, tau_multiples, seed):
    """<R_g^2> of FENE chains (k = 3, R0 = 3, kT = 1; no pair force, no angles: ideal) in the bath
    (zeta = 0.5), 1024 / N chains, sampled every tau_1 / 2 for ``tau_multiples`` tau_1 after 3 tau_1
    (tau_1 = zeta / (k_eff lambda_1), k_eff = 3.5 the spring's mean stiffness): the mean and its
    standard error from the spread over the (independent) chains."""
    nc = max(8, 1024 // N)
    L = 3.0 * N ** 0.6 * nc ** (1 / 3) + 10
    box = sdpd.Box((L, L, L))
    x, chains = random_walk_chains(box, nc, N, 0.97, seed=seed)
    st = sdpd.State(box, x, v=np.random.default_rng(seed).normal(size=x.shape))
    chains.apply(st)
    sim = _bath_sim(st, [BondForce(FENEBond(k=3.0, r_max=3.0))], dt=0.02, gamma=0.5, seed=seed)
    tau1 = 0.5 / (3.5 * 4 * math.sin(math.pi / (2 * N)) ** 2)
    every = max(1, int(0.5 * tau1 / 0.02))
    sim.run(6 * every)
    rg2 = []
    for _ in range(int(2 * tau_multiples)):
        sim.run(every)
        rg2.append(P.radius_of_gyration_sq(P.chain_positions(st.x[st.rows_of(chains.ids)], st.box.L)))
    per_chain = np.mean(rg2, axis=0)
    return per_chain.mean(), per_chain.std(ddof=1) / math.sqrt(nc)


def _check_ideal_scaling(Ns, tau_multiples):
    """Each <R_g^2> against the exact <b^2>(N^2 - 1)/(6N) of a chain of independent FENE bonds
    (<b^2> from the Boltzmann integral) within 4 standard errors, and nu from R_g ~ N^nu within
    0.03 of 1/2 with an error below 0.015 (so that the test resolves it)."""
    w = lambda r: r * r * (1 - (r / 3.0) ** 2) ** 13.5       # r^2 exp(-U_FENE/kT), k R0^2 / 2 = 13.5
    b2 = quad(lambda r: r * r * w(r), 0, 3)[0] / quad(w, 0, 3)[0]
    means, errs = [], []
    for N in Ns:
        m, e = _ideal_chain_rg2(N, tau_multiples, seed=N)
        exact = b2 * (N * N - 1) / (6 * N)
        assert abs(m - exact) < 4 * e, (N, m, exact, e)
        means.append(m)
        errs.append(e)
    nu, nu_err = P.scaling_exponent(Ns, np.sqrt(means), 0.5 * np.array(errs) / np.sqrt(means))
    assert abs(nu - 0.5) < 0.03 and nu_err < 0.015, (nu, nu_err)


def test_ideal_chains_have_random_walk_statistics():
    """N = 8, 16, 32 over 20 tau_1 each (measured nu = 0.504 +- 0.010)."""
    _check_ideal_scaling([8, 16, 32], 20)


@pytest.mark.slow
def test_ideal_chains_have_random_walk_statistics_from_8_to_64_beads():
    _check_ideal_scaling([8, 16, 32, 64], 40)


def test_chain_case_files_refuse_what_chains_do_not_run_with():
    """[chains] cross-checks: the thermal model, walls, r_max at or below the lattice spacing,
    r_max beyond half the box, and more beads than half the particles."""
    from sdpd.config import loads_case
    from sdpd.config.cases import CASES
    from sdpd.config.schema import CaseError
    base = CASES["polymer3d"]
    for extra, message in (
            ("\n[thermal]\nenabled = true\n", r"chains\.number: chains are implemented with isothermal SDPD"),
            ("\n[walls]\ntype = \"channel\"\n", r"chains\.number: chains run in a periodic box"),
            ("", r"chains\.r_max: the bonds start at the lattice spacing")):
        text = base.replace("r_max = 3.0", "r_max = 0.9") if not extra else base + extra
        with pytest.raises(CaseError, match=message):
            loads_case(text)
    with pytest.raises(CaseError, match=r"chains\.r_max: 9 must be shorter than half the box"):
        loads_case(base.replace("r_max = 3.0", "r_max = 9.0"))
    with pytest.raises(CaseError, match=r"chains\.number: .*more than half"):
        loads_case(base.replace("number = 1\n", "number = 100\n"))
    case = loads_case(base)
    assert case["chains"]["bond"] == "fene" and case["chains"]["number"] == 1


def test_thermo_reports_the_bond_virial_components():
    """Pxy_bond, Pxx_bond, Pyy_bond of thermo() are the bond virial's components over the volume
    (the chains' stress is minus them), and P_bond its trace over D V."""
    st = sdpd.fluid_state("sc", (8, 8, 8), spacing=1.0, rho0=1.0, kT=0.1, seed=2)
    chains = solvent_chains(st, 3, 10, seed=2)
    chains.apply(st)
    st.x, st.image = st.box.wrap(st.x + np.random.default_rng(2).uniform(-0.2, 0.2, st.x.shape))
    pot = FENEBond(k=0.3, r_max=3.0)
    sim = _bath_sim(st, [BondForce(pot)], dt=0.01)
    th = sim.thermo()
    f = np.zeros((st.N, 3))
    _, W = bond_forces(pot, st.x, st.box.L, st.rows_of(st.topology.ids("bonds")), st.topology.types("bonds"), f)
    V = st.box.volume
    assert th["Pxy_bond"] == pytest.approx(W[0, 1] / V, rel=1e-12)
    assert th["Pxx_bond"] == pytest.approx(W[0, 0] / V, rel=1e-12)
    assert th["Pyy_bond"] == pytest.approx(W[1, 1] / V, rel=1e-12)
    assert th["P_bond"] == pytest.approx(np.trace(W) / (3 * V), rel=1e-12)
    assert W[0, 1] != 0.0
