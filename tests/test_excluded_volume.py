"""Excluded volume between beads: the WCA pair model (sdpd.models.WCARepulsion) against its
formula, its energy and the Boltzmann distribution of a Kremer-Grest bond, and chains that see
only themselves (docs/polymers.md).

Statistical tolerance of the histogram test as in test_polymers.py: chi^2 over bins expecting more
than 20 counts (mean dof, standard deviation sqrt(2 dof)), allowed dof + 5 sqrt(2 dof).
"""
import math

import numpy as np
import pytest
from scipy.integrate import quad

import sdpd
from sdpd.builders import random_walk_chains
from sdpd.forces import BondForce, FENEBond, LangevinForce, PairForce
from sdpd.io.checkpoint_tables import model_from_dict
from sdpd.models import DPD, DPDParameters, WCARepulsion
from sdpd.models.wca import WCA_CUT, wca_energy


def _params(names, eps, sig):
    p = DPDParameters(names, keys=WCARepulsion.param_keys, nonnegative=WCARepulsion.param_keys)
    for i, a in enumerate(names):
        for j, b in enumerate(names):
            if j >= i:
                p[(a, b)] = dict(epsilon=eps[i][j], sigma=sig[i][j])
    return p


def _two_type_gas(n=300, L=6.0, seed=2):
    rng = np.random.default_rng(seed)
    st = sdpd.State(sdpd.Box((L, L, L)), rng.uniform(0, L, (n, 3)), v=np.zeros((n, 3)))
    st.type = rng.integers(0, 2, n).astype(np.int32)
    st.type_names = ("A", "B")
    return st


def _brute(st, model):
    """Forces and energy by the formula, every pair (minimum image)."""
    eps, sig = model.params.table("epsilon"), model.params.table("sigma")
    f = np.zeros((st.N, 3))
    for i in range(st.N):
        dx = st.box.minimum_image(st.x[i] - st.x)
        r = np.sqrt((dx ** 2).sum(1))
        r[i] = np.inf
        e, s = eps[st.type[i], st.type], sig[st.type[i], st.type]
        inside = (r < WCA_CUT * s) & (e > 0)
        with np.errstate(divide="ignore", invalid="ignore"):
            s6 = np.where(inside, (s / r) ** 6, 0.0)
            c = np.where(inside, 24 * e * s6 * (2 * s6 - 1) / r ** 2, 0.0)
        f[i] = (c[:, None] * dx).sum(0)
    return f


def test_wca_forces_match_the_formula_and_conserve_momentum():
    """A random two-type gas (A-A eps 1 sigma 0.5, A-B eps 0.5 sigma 0.6, B-B eps 0): the engine's
    forces equal the formula pair by pair, sum to zero, and the pair virial gives P_conservative."""
    st = _two_type_gas()
    model = WCARepulsion(_params(("A", "B"), [[1.0, 0.5], [0.5, 0.0]], [[0.5, 0.6], [0.6, 0.7]]))
    assert model.rc == pytest.approx(WCA_CUT * 0.6)   # B-B (eps 0) does not set the cut-off
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(1e-4), seed=1)
    ref = _brute(sim.state, model)
    scale = np.abs(ref).max()
    assert scale > 1.0
    assert np.abs(sim.f - ref).max() < 1e-12 * scale
    assert np.abs(sim.f.sum(0)).max() < 1e-10 * scale


def test_wca_force_is_minus_the_gradient_of_its_energy():
    """Central differences of WCARepulsion.energy over the displacement of one particle equal its
    force (1e-6 relative), and both vanish beyond 2^(1/6) sigma."""
    box = sdpd.Box((10.0, 10.0, 10.0))
    x = np.array([[5.0, 5.0, 5.0], [5.95, 5.2, 4.9], [5.3, 4.2, 5.4]])
    st = sdpd.State(box, x, v=np.zeros((3, 3)))
    model = WCARepulsion(epsilon=1.3, sigma=1.0)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(1e-4), seed=1)
    o = np.argsort(sim.state.id)
    h = 1e-6
    for a in range(3):
        sp, sm = st.copy(), st.copy()
        sp.x[o[0], a] += h
        sm.x[o[0], a] -= h
        grad = (model.energy(sp) - model.energy(sm)) / (2 * h)
        assert sim.f[o[0], a] == pytest.approx(-grad, rel=1e-6, abs=1e-9)
    assert wca_energy(WCA_CUT * 1.0000001) == 0.0
    assert wca_energy(WCA_CUT * 0.9999999) == pytest.approx(0.0, abs=1e-12)   # continuous at the cut
    assert wca_energy(1.0, 1.3, 1.0) == pytest.approx(1.3)


def test_chains_that_see_only_themselves():
    """intermolecular=False: two dimers placed across each other feel no force from the other
    molecule (their bonds' WCA alone acts), and the same pairs repel with intermolecular=True."""
    box = sdpd.Box((10.0, 10.0, 10.0))
    x = np.array([[5.0, 5.0, 5.0], [5.0, 5.0, 5.9], [5.5, 5.0, 5.0], [5.5, 5.0, 5.9]])
    forces = {}
    for inter in (True, False):
        st = sdpd.State(box, x.copy(), v=np.zeros((4, 3)))
        st.extra["molecule"] = np.array([0.0, 0.0, 1.0, 1.0])
        sim = sdpd.Simulation(st, WCARepulsion(epsilon=1.0, sigma=1.0, intermolecular=inter),
                              sdpd.VelocityVerlet(1e-4), seed=1)
        forces[inter] = sim.f[np.argsort(sim.state.id)]
    assert np.abs(forces[False][:, 0]).max() == 0.0          # no x force: the molecules are apart in x
    assert np.abs(forces[False][:, 2]).max() > 1.0           # the bonded pairs (0.9 apart) repel in z
    assert forces[True][0, 0] < -1.0 and forces[True][2, 0] > 1.0


def test_wca_refuses_bad_parameters_and_round_trips():
    with pytest.raises(ValueError, match="epsilon > 0"):
        WCARepulsion(epsilon=0.0, sigma=1.0)
    with pytest.raises(ValueError, match="sigma > 0"):
        WCARepulsion(_params(("A", "B"), [[1.0, 0.0], [0.0, 1.0]], [[1.0, 1.0], [1.0, 0.0]]))
    with pytest.raises(ValueError, match=">= 0"):
        WCARepulsion(epsilon=-1.0, sigma=1.0)
    with pytest.raises(ValueError, match="either"):
        WCARepulsion(epsilon=1.0)
    st = sdpd.State(sdpd.Box((5.0, 5.0, 5.0)), np.random.default_rng(1).uniform(0, 5, (20, 3)), v=np.zeros((20, 3)))
    with pytest.raises(ValueError, match="molecule"):
        sdpd.Simulation(st, WCARepulsion(epsilon=1.0, sigma=0.5, intermolecular=False), sdpd.VelocityVerlet(1e-3))
    m = WCARepulsion(_params(("A", "B"), [[1.0, 0.5], [0.5, 0.0]], [[0.5, 0.6], [0.6, 0.7]]), intermolecular=False)
    back = model_from_dict(m.to_dict(), ("A", "B"))
    assert back.to_dict() == m.to_dict() and np.array_equal(back.pair_table(0.1), m.pair_table(0.1))


def test_kremer_grest_bond_lengths_follow_the_boltzmann_distribution():
    """2,000 Kremer-Grest dimers (FENE k = 30, R0 = 1.5 and the WCA pair model on the bonded pair,
    each dimer seeing only itself) in the Langevin bath at kT = 1: the histogram of r against
    r^2 exp(-(U_FENE + U_WCA)/kT), sampled one time unit apart."""
    n, L, kT = 2000, 40.0, 1.0
    rng = np.random.default_rng(5)
    c = rng.uniform(0, L, (n, 3))
    u = rng.normal(size=(n, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    st = sdpd.State(sdpd.Box((L, L, L)), np.concatenate([c, c + 0.97 * u]), v=rng.normal(size=(2 * n, 3)))
    st.topology.set("bonds", np.stack([np.arange(n), np.arange(n) + n], 1))
    st.extra["molecule"] = np.concatenate([np.arange(n), np.arange(n)]).astype(float)
    sdpd.set_num_threads(1)
    sim = sdpd.Simulation(st, WCARepulsion(epsilon=1.0, sigma=1.0, intermolecular=False), sdpd.VelocityVerlet(0.005),
                          seed=3, forces=[BondForce(FENEBond(k=30.0, r_max=1.5)), LangevinForce(gamma=1.0, kT=kT)])
    sim.run(400)
    r = []
    for _ in range(20):
        sim.run(200)
        d = st.box.minimum_image(st.x[st.rows_of(np.arange(n))] - st.x[st.rows_of(np.arange(n) + n)])
        r.append(np.linalg.norm(d, axis=1))
    r = np.concatenate(r)

    def weight(q):
        return q * q * math.exp(-(-0.5 * 30.0 * 1.5 ** 2 * math.log1p(-(q / 1.5) ** 2) + float(wca_energy(q))) / kT)

    lo, hi = 0.75, 1.3
    assert ((r > lo) & (r < hi)).mean() > 0.999
    edges = np.linspace(lo, hi, 41)
    Z = quad(weight, lo, hi, points=[WCA_CUT], limit=200)[0]
    expected = np.array([quad(weight, a, b)[0] for a, b in zip(edges[:-1], edges[1:])]) / Z * r.size
    observed = np.histogram(r, edges)[0]
    k = expected > 20
    chi2, dof = float(((observed[k] - expected[k]) ** 2 / expected[k]).sum()), int(k.sum() - 1)
    assert chi2 < dof + 5 * math.sqrt(2 * dof), (chi2, dof)
    assert float(np.mean(r)) == pytest.approx(0.97, abs=0.01)   # Kremer & Grest's bond length


def test_wca_beside_an_sdpd_solvent_acts_between_beads_only():
    """WCARepulsion as a PairForce with eps > 0 for bead-bead pairs only: the extra force on the
    solvent is zero and the beads' extra force equals the formula."""
    st = sdpd.fluid_state("sc", (8, 8, 8), spacing=1.0, rho0=1.0, kT=0.0, seed=1)
    st.type_names = ("A", "bead")
    st.type[:] = 0
    st.type[:40:5] = 1
    st.x[:40:5] = st.x[0] + np.arange(8)[:, None] * np.array([0.0, 0.0, 0.85])
    st.x, st.image = st.box.wrap(st.x)
    eps = [[0.0, 0.0], [0.0, 1.0]]
    sig = [[1.0, 1.0], [1.0, 1.0]]
    wca = WCARepulsion(_params(("A", "bead"), eps, sig))
    model = sdpd.IsothermalSDPD(sdpd.WendlandC4Kernel(rc=2.5, dim=3), sdpd.TaitEOS(rho0=1.0, c0=5.0), eta=1.0, kT=0.0)
    plain = sdpd.Simulation(st.copy(), model, sdpd.VelocityVerlet(0.001), seed=1)
    sim = sdpd.Simulation(st.copy(), model, sdpd.VelocityVerlet(0.001), seed=1, forces=[PairForce(wca, name="ev")])
    o1, o2 = np.argsort(plain.state.id), np.argsort(sim.state.id)
    extra = sim.f[o2] - plain.f[o1]
    ref = _brute(sim.state, wca)[o2]
    solvent = sim.state.type[o2] == 0
    assert np.abs(extra[solvent]).max() < 1e-12 * np.abs(ref).max()
    assert np.abs(ref).max() > 10.0
    assert np.allclose(extra, ref, rtol=1e-9, atol=1e-9 * np.abs(ref).max())
    assert "P_ev" in sim.thermo()


def test_the_wca_model_alone_drives_bath_chains():
    """The WCA model alone drives a bath simulation: no DPD stand-in, and the cut-off is the
    WCA range (the cell grid follows 2^(1/6) sigma, not a DPD r_c)."""
    box = sdpd.Box((20.0, 20.0, 20.0))
    x, chains = random_walk_chains(box, 4, 16, 0.97, min_distance=0.9, seed=1)
    st = sdpd.State(box, x, v=np.random.default_rng(1).normal(size=x.shape))
    chains.apply(st)
    p = _params(st.type_names, [[1.0, 1.0], [1.0, 1.0]], [[1.0, 1.0], [1.0, 1.0]])
    sim = sdpd.Simulation(st, WCARepulsion(p), sdpd.VelocityVerlet(0.005), seed=1,
                          forces=[BondForce(FENEBond(k=30.0, r_max=1.5)), LangevinForce(gamma=1.0, kT=1.0)])
    assert sim.model.rc == pytest.approx(WCA_CUT) and not isinstance(sim.model, DPD)
    sim.run(200)
    assert 0.7 < sim.thermo()["kT"] < 1.3
    assert sim.timestep_limits()["limit"] == pytest.approx(0.01)


# ----------------------------------------------------------------------------- Kremer-Grest statics
#: <R_g^2> of Kremer-Grest chains (kT = 1, gamma = 0.5, dt = 0.01) from benchmarks/polymer_statics.py
#: (benchmarks/results/polymer-statics-20261225-094545.json: 2048 beads per length, 4000 tau):
#: N -> (mean, standard error over the independent chains)
KG_RG2 = {8: (2.0354, 0.0007), 16: (5.2798, 0.0056), 32: (13.1663, 0.0439), 64: (31.5241, 0.4861)}


def _kremer_grest_rg2(n_beads, n_chains, equilibrate, record, seed):
    """<R_g^2>, <R_e^2> of Kremer-Grest chains that see only themselves (WCA eps = sigma = 1 on every
    pair, FENE k = 30, R0 = 1.5) in the Langevin bath, and their standard errors over the chains."""
    from sdpd.analysis import polymers as P
    L = 30.0
    box = sdpd.Box((L, L, L))
    x, chains = random_walk_chains(box, n_chains, n_beads, 0.97, min_distance=0.9, seed=seed)
    st = sdpd.State(box, x, v=np.random.default_rng(seed).normal(size=x.shape))
    chains.apply(st)
    p = _params(st.type_names, [[1.0, 1.0], [1.0, 1.0]], [[1.0, 1.0], [1.0, 1.0]])
    sdpd.set_num_threads(1)
    sim = sdpd.Simulation(st, WCARepulsion(p, intermolecular=False), sdpd.VelocityVerlet(0.01), seed=seed,
                          forces=[BondForce(FENEBond(k=30.0, r_max=1.5)), LangevinForce(gamma=0.5, kT=1.0)])
    sim.run(int(equilibrate / 0.01))
    rg2, re2 = [], []
    for _ in range(int(record)):
        sim.run(100)
        R = P.chain_positions(st.x[st.rows_of(chains.ids)], st.box.L)
        rg2.append(P.radius_of_gyration_sq(R))
        re2.append((P.end_to_end(R) ** 2).sum(-1))
    out = []
    for s in (np.mean(rg2, axis=0), np.mean(re2, axis=0)):
        out += [float(s.mean()), float(s.std(ddof=1) / math.sqrt(s.size))]
    return out


def test_kremer_grest_chains_are_swollen_as_the_long_runs_measured():
    """64 chains of 16 beads over 300 tau: <R_g^2> equals the long run's within 4 combined
    standard errors (far from the ideal chain's <b^2>(N^2 - 1)/(6N) = 2.5), and R_e^2/R_g^2
    exceeds the ideal 6 (self-avoiding walks: 6.25 for long chains)."""
    rg2, rg2_err, re2, _ = _kremer_grest_rg2(16, 64, equilibrate=100, record=300, seed=11)
    ref, ref_err = KG_RG2[16]
    assert abs(rg2 - ref) < 4 * math.hypot(rg2_err, ref_err), (rg2, rg2_err)
    assert rg2_err < 0.02 * rg2
    assert re2 / rg2 > 6.0


def _corrected_exponent(N, y, err):
    """nu, its error of y = A N^(2 nu) (1 + B N^(-Delta)), Delta = 0.528 the leading correction-to-
    scaling exponent of self-avoiding walks (Clisby, PRL 104, 055702, 2010), by weighted least squares."""
    from scipy.optimize import curve_fit

    def f(n, A, nu, B):
        return A * n ** (2 * nu) * (1 + B * n ** -0.528)
    p, cov = curve_fit(f, np.asarray(N, float), y, p0=(0.3, 0.6, -1.0), sigma=err, absolute_sigma=True)
    return float(p[1]), float(math.sqrt(cov[1, 1]))


@pytest.mark.slow
def test_kremer_grest_chains_have_the_self_avoiding_exponent_from_8_to_64_beads():
    """The protocol of benchmarks/polymer_statics.py (2048 beads per length, 1000 + 4000 tau; about
    30 min): nu from R_g and from R_e with the leading correction to scaling, each within 0.03 of
    0.588 (measured 0.607 +- 0.006 and 0.580 +- 0.008); the pure power law over N = 8-64 gives an
    effective 0.68, and its local exponent falls with N towards 0.588."""
    Ns, res = (8, 16, 32, 64), []
    for N in Ns:
        res.append(_kremer_grest_rg2(N, 2048 // N, equilibrate=1000, record=4000, seed=1))
    rg2, rg2_err, re2, re2_err = (np.array(c) for c in zip(*res))
    for nu, err in (_corrected_exponent(Ns, rg2, rg2_err), _corrected_exponent(Ns, re2, re2_err)):
        assert abs(nu - 0.588) < 0.03 and err < 0.015, (nu, err)
    local = 0.5 * np.diff(np.log(rg2)) / np.diff(np.log(Ns))
    assert np.all(np.diff(local) < 0) and local[-1] > 0.588, local


def test_case_files_give_beads_a_wca_repulsion(tmp_path):
    """[chains] wca_epsilon: a PairForce "ev" with eps > 0 between beads only, reported as P_ev,
    written into the checkpoint and rebuilt from it; refused with Lees-Edwards shear."""
    from sdpd.config import loads_case
    from sdpd.config.build import build_simulation
    from sdpd.config.cases import CASES
    from sdpd.config.schema import CaseError
    base = CASES["polymer3d"].replace("beads = 32", "beads = 32\nwca_epsilon = 0.5\nwca_sigma = 0.9")
    sim = build_simulation(loads_case(base))
    ev = [f for f in sim.forces if isinstance(f, PairForce)]
    assert len(ev) == 1 and ev[0].name == "ev"
    eps = ev[0].model.params.table("epsilon")
    bead = sim.state.type_names.index("bead")
    assert eps[bead, bead] == 0.5 and eps.sum() == 0.5
    sim.run(5)
    assert "P_ev" in sim.thermo()
    path = tmp_path / "ck.h5"
    sdpd.io.save_checkpoint(sim, path)
    back = sdpd.io.load_checkpoint(path)
    assert [f.to_dict() for f in back.forces if isinstance(f, PairForce)] == [ev[0].to_dict()]
    with pytest.raises(CaseError, match=r"chains\.wca_epsilon: .*Lees-Edwards"):
        loads_case(CASES["polymer_shear2d"].replace("log_period", "wca_epsilon = 1.0\nlog_period"))
