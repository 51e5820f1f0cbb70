"""Classical DPD (Groot & Warren 1997) on the shared engine (docs/dpd.md).

Reference numbers from LAMMPS 22 Jul 2025 (``pair_style dpd``, fix nve = velocity Verlet with
lambda = 1/2, Gaussian noise), measured with benchmarks/lammps/dpd_temperature.in and the runs below:
rho = 3, a = 25, gamma = 4.5, k_B T = 1, r_c = 1:
  dt = 0.01: T = 1.0035 +- 0.0007, P = 23.690 +- 0.005 (N = 24,000);
             T = 1.00487 +- 0.00031 (N = 3000, L = 10, 16 seeds; docs/dpd.md deck);
  dt = 0.04: T = 1.0281 +- 0.0004, P = 23.841 (N = 24,000); T = 1.02822 +- 0.00046 (L = 10, 4 seeds).
"""
import math

import numpy as np
import pytest

import sdpd
from sdpd.analysis.measurements import Recorder, block_average
from sdpd.experiments.common import random_fluid_state
from sdpd.models import DPD, DPDParameters, marsh_self_diffusion, marsh_viscosity
from sdpd.analysis.transport import measure_self_diffusion, measure_shear_viscosity
from _helpers import pair_geometry


def gw_sim(L, dt, seed=1, a=25.0, gamma=4.5, lam=0.5, distribution="uniform", rho=3.0):
    st = random_fluid_state((L, L, L), rho, 1.0, seed=seed)
    model = DPD(a=a, gamma=gamma, kT=1.0, rc=1.0, distribution=distribution)
    return sdpd.Simulation(st, model, sdpd.VelocityVerlet(dt, lam), seed=seed + 10)


def reference_forces(state, tab_a, tab_g, rc, kT=0.0):
    """Brute-force deterministic DPD forces (conservative + dissipative) for checking the engine."""
    v, t = state.v, state.type
    n = state.N
    f = np.zeros((n, 3))
    for i in range(n):
        m, r, e = pair_geometry(state, i, rc)
        w = 1.0 - r / rc
        ev = (e * (v[i] - v[m])).sum(1)
        a = tab_a[t[i], t[m]]
        g = tab_g[t[i], t[m]]
        f[i] = ((a * w - g * w * w * ev)[:, None] * e).sum(0)
    return f


def test_parameters_mapping_is_validated_and_symmetric():
    p = DPDParameters(("A", "B"))
    p[("A", "A")] = dict(a=25.0, gamma=4.5)
    p[("B", "A")] = dict(a=40.0, gamma=3.0)
    assert p[("A", "B")] == {"a": 40.0, "gamma": 3.0}
    with pytest.raises(ValueError, match="missing"):
        DPD(p, kT=1.0)  # (B, B) unset
    with pytest.raises(ValueError, match="gamma must be >= 0"):
        p[("B", "B")] = dict(a=1.0, gamma=-1.0)
    with pytest.raises(ValueError, match="exactly the keys"):
        p[("B", "B")] = dict(a=1.0)
    with pytest.raises(KeyError, match="unknown type"):
        p[("A", "C")] = dict(a=1.0, gamma=1.0)
    with pytest.raises(ValueError, match="1 to 1024 particle types"):
        DPDParameters([f"T{k}" for k in range(1025)])
    with pytest.raises(ValueError, match="kT"):
        DPD(a=25.0, gamma=4.5, kT=-1.0)


def test_forces_match_brute_force_with_three_types():
    """Engine forces (k_B T = 0: conservative + dissipative) equal the formula of docs/dpd.md
    pair by pair for a random three-type mixture, and the total momentum change is zero."""
    names = ("A", "B", "C")
    p = DPDParameters(names)
    rng = np.random.default_rng(3)
    tab_a = np.zeros((3, 3))
    tab_g = np.zeros((3, 3))
    for i in range(3):
        for j in range(i, 3):
            a, g = rng.uniform(5, 50), rng.uniform(1, 6)
            p[(names[i], names[j])] = dict(a=a, gamma=g)
            tab_a[i, j] = tab_a[j, i] = a
            tab_g[i, j] = tab_g[j, i] = g
    st = random_fluid_state((4.0, 4.5, 5.0), 3.0, 1.0, seed=4)
    st.type = rng.integers(0, 3, st.N).astype(np.int32)
    st.type_names = names
    model = DPD(p, kT=0.0, rc=1.1)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(0.01), seed=1)
    ref = reference_forces(sim.state, tab_a, tab_g, 1.1)
    assert np.allclose(sim.f, ref, rtol=1e-10, atol=1e-10)
    assert np.abs(sim.f.sum(0)).max() < 1e-10


def test_state_types_must_match_model():
    st = random_fluid_state((4.0, 4.0, 4.0), 3.0, 1.0, seed=4)
    st.type_names = ("A", "B")
    with pytest.raises(ValueError, match="types"):
        sdpd.Simulation(st, DPD(a=25.0, gamma=4.5), sdpd.VelocityVerlet(0.01))


def test_random_force_obeys_fdt_prefactor():
    """With k_B T > 0 and zero velocities the pair force minus the conservative part is the random
    force sigma w xi e / sqrt(dt); its pair variance sum over pairs of |F^R|^2 equals
    2 gamma k_B T/dt sum w^2 <xi^2> (exact for each configuration up to the sampling error
    sqrt(2/N_pairs) ~ 1e-2 for uniform xi: <xi^4> = 9/5)."""
    st = random_fluid_state((6.0, 6.0, 6.0), 3.0, 0.0, seed=5)
    dt, kT, g = 0.02, 1.5, 4.5
    sim = sdpd.Simulation(st, DPD(a=0.0, gamma=g, kT=kT, rc=1.0), sdpd.VelocityVerlet(dt), seed=2)
    x = sim.state.x
    i, j = np.triu_indices(st.N, 1)
    d = st.box.minimum_image(x[i] - x[j])
    r = np.sqrt((d * d).sum(1))
    w = np.clip(1.0 - r, 0.0, None)
    # total random virial sum_ij r_ij . F^R_ij = sum_ij sigma w xi r / sqrt(dt): mean 0, and the
    # force on each particle has <|F_i|^2> = sum_j 2 g kT w^2 / dt
    expected = 2.0 * g * kT / dt * np.bincount(np.r_[i, j], weights=np.r_[w, w] ** 2, minlength=st.N)
    f2 = (sim.f ** 2).sum(1)
    ratio = f2.sum() / expected.sum()
    n_pairs = int((w > 0).sum())
    assert abs(ratio - 1.0) < 4 * math.sqrt(0.8 * 2 / n_pairs) + 4 * math.sqrt(2.0 / st.N), ratio


def test_equation_of_state_groot_warren():
    """rho = 3, a = 25, k_B T = 1, dt = 0.01: P = 23.7 within 1% (LAMMPS: 23.690 +- 0.005;
    Groot-Warren's fit P = rho kT + 0.101 a rho^2 = 25.7 is known not to match at rho = 3).

    The pressure of sim.thermo() is the kinetic part plus the virial of conservative,
    dissipative and random forces; in equilibrium the dissipative and random parts average to
    ~0 (d/dt <G(r)> = 0 and the noise is independent of the positions), checked to 0.1.
    N = 1536 (L = 8); the error of the mean from 10 blocks is ~0.04 (measured), so 1% = 0.24
    is ~6 standard errors; finite-size effects on P at L = 8 are below 0.1% (LAMMPS L = 20 and our
    L = 10 give the same P within 0.02).  The temperature check here is statistical only
    (4 sigma); the 0.5% claim is test_temperature_time_step (slow).
    """
    sim = gw_sim(8.0, 0.01, seed=2)
    sim.run(300)
    rec = Recorder(10, th=lambda s: s.thermo())
    sim.loggers.append(rec)
    sim.run(1200)
    th = rec.data["th"]
    P, Perr, _ = block_average([d["P_total"] for d in th], 10)
    T, Terr, _ = block_average([d["kT"] for d in th], 10)
    Pd = np.mean([d["P_dissipative"] for d in th])
    Pr = np.mean([d["P_random"] for d in th])
    print(f"P = {P:.3f} +- {Perr:.3f} (C {np.mean([d['P_conservative'] for d in th]):.3f}, D {Pd:.3f}, "
          f"R {Pr:.3f}), T = {T:.4f} +- {Terr:.4f}")
    assert abs(P / 23.7 - 1.0) < 0.01
    assert abs(Pd) < 0.1 and abs(Pr) < 0.1
    assert abs(T - 1.0) < 0.005 + 4 * Terr
    assert math.isnan(th[0]["rho_std"]) and th[0]["rho_mean"] == pytest.approx(sim.state.N / 512.0)


# T_kin/k_BT - 1 of LAMMPS (pair_style dpd, fix nve: velocity Verlet, lambda = 1/2) in the box and
# protocol of mean_temperature (L = 10, N = 3000, random start, 5 time units of equilibration,
# T_kin every 10 steps for 150 time units), mean +- standard error over seeds; deck and commands
# in docs/dpd.md ("Kinetic temperature against the time step").
LAMMPS_T_BIAS = {0.01: (0.00487, 0.00031), 0.04: (0.02822, 0.00046)}


def mean_temperature(dt, lam, seeds, t_eq=5.0, t_run=150.0):
    """Mean T_kin/k_BT - 1 over independent runs (N = 3000, L = 10) and its standard error: each
    run's error from 20 blocks of 7.5 time units (much longer than the ~0.5 time-unit
    correlation time of T_kin), combined as sqrt(sum err_i^2)/n.  The block errors are honest:
    their mean, 0.00125 at dt = 0.01, equals the scatter of the run means between 54 runs of
    three codes/noises (0.00111) (docs/dpd.md)."""
    means, errs = [], []
    for seed in seeds:
        sim = gw_sim(10.0, dt, seed=seed, lam=lam)
        sim.run(int(round(t_eq / dt)))
        T = []
        for _ in range(int(round(t_run / dt)) // 10):
            sim.run(10)
            T.append(sdpd.analysis.observables.kinetic_temperature(sim.state))
        m, e, _ = block_average(T, 20)
        means.append(m - 1.0)
        errs.append(e)
    return float(np.mean(means)), float(np.sqrt(np.sum(np.square(errs)))) / len(seeds), means


@pytest.mark.slow
@pytest.mark.parametrize("dt, seeds", [(0.01, (1, 2, 3, 4)), (0.04, (1, 2, 3, 4, 5, 6, 7, 8))])
def test_temperature_bias_matches_lammps(dt, seeds):
    """Velocity Verlet (lambda = 1/2) heats DPD by O(dt): T_kin/k_BT - 1 = a dt + b dt^2 with
    a = 0.40 +- 0.02, b = 7.5 +- 0.5 (fit to LAMMPS and sdpd at dt = 0.005-0.04, docs/dpd.md), i.e.
    +0.47% at dt = 0.01 and +2.8% at dt = 0.04 -- in LAMMPS as here, since it is the scheme's bias,
    not an implementation's.  The test asserts that our bias equals LAMMPS's in the same box and
    protocol, two-sided within 3 combined standard errors (dt = 0.01, 4 runs: sqrt(0.0006^2 +
    0.0003^2) = 0.0007 -> 0.002; dt = 0.04, 8 runs: sqrt(0.00046^2 + 0.00046^2) -> 0.002), so a
    defect in the thermostat (prefactor, velocity at which F^D is taken, noise correlations)
    larger than ~0.2% of k_BT fails it.  At dt = 0.04 it is thereby "no worse than LAMMPS's
    +2.8%" within that error; the drift is printed.

    The issue's "within 0.5% at dt = 0.01" cannot be asserted at lambda = 1/2: the bias there is
    +0.488 +- 0.023% (24 seeds; LAMMPS +0.487 +- 0.031%, 16 seeds), at the bound itself.  It holds
    with Groot & Warren's lambda = 0.65: test_temperature_within_half_percent_groot_warren_lambda.
    """
    bias, err, runs = mean_temperature(dt, 0.5, seeds)
    ref, ref_err = LAMMPS_T_BIAS[dt]
    tol = 3.0 * math.hypot(err, ref_err)
    print(f"dt = {dt}, lambda = 0.5: T_kin/kT - 1 = {bias:+.5f} +- {err:.5f} (runs {np.round(runs, 5)}); "
          f"LAMMPS {ref:+.5f} +- {ref_err:.5f}; tolerance {tol:.5f}")
    assert abs(bias - ref) < tol


@pytest.mark.slow
@pytest.mark.parametrize("dt, seeds", [(0.01, (1, 2)), (0.04, (1, 2, 3, 4))])
def test_temperature_within_half_percent_groot_warren_lambda(dt, seeds):
    """T_kin at dt = 0.01 within 0.5% of k_BT, with the DPD velocity Verlet of Groot &
    Warren, J. Chem. Phys. 107, 4423 (1997), at their lambda = 0.65 (the force-evaluation
    velocity v + lambda dt f/m), which cancels the O(dt) heating of lambda = 1/2 at this state
    point: measured +0.04 +- 0.04% at dt = 0.01 (8 seeds) and +0.10 +- 0.04% at dt = 0.04 (4).
    The cancellation is specific to the state point and gamma (GW tuned lambda for rho = 3,
    sigma = 3); LAMMPS's fix nve has no lambda.  One run's error is 0.0012-0.0013 (block
    errors), so the bound 0.005 is > 5 standard errors of the mean from the expected value."""
    bias, err, runs = mean_temperature(dt, 0.65, seeds)
    print(f"dt = {dt}, lambda = 0.65: T_kin/kT - 1 = {bias:+.5f} +- {err:.5f} (runs {np.round(runs, 5)})")
    assert abs(bias) < 0.005


@pytest.mark.slow
def test_self_diffusion_matches_lammps():
    """D_self at rho = 3, a = 25, gamma = 4.5, k_B T = 1, dt = 0.01, box L = 10 (N = 3000), within
    5% of LAMMPS's pair_style dpd in the same box and protocol.

    LAMMPS (22 Jul 2025, 1 rank), deck benchmarks/lammps/dpd_msd.in:
        lmp -in dpd_msd.in -var L 10 -var seed S -var nrun 4000      (S = 4321, 1234, 777, 2468)
    random start, 300 steps of equilibration, then ``compute msd all msd com yes`` every 10 steps
    for 40 time units; D = slope/6 of a line fit over 2 <= t <= 40:
        D = 0.2986, 0.2933, 0.2992, 0.2931 -> 0.2960 +- 0.0016 (mean +- standard error).
    Ours: the same protocol (time origin after 300 steps, fit over [2, 40]) with two seeds; the
    scatter between seeds (~1%) sets the statistical error, ~0.7% for the mean.
    """
    D_lammps = 0.2960
    vals = []
    for seed in (5, 6):
        sim = gw_sim(10.0, 0.01, seed=seed)
        sim.run(300)
        D, _, _ = measure_self_diffusion(sim, 40.0, period=10, t_min=2.0)
        vals.append(D)
    D = float(np.mean(vals))
    print(f"D_self = {D:.4f} (runs {vals}), LAMMPS {D_lammps}, Marsh estimate {marsh_self_diffusion(4.5, 3, 1, 1):.3f}")
    assert abs(D / D_lammps - 1.0) < 0.05


@pytest.mark.slow
def test_ideal_gas_viscosity_matches_marsh():
    """a = 0: the shear viscosity of the DPD ideal gas against Marsh's kinetic theory (review
    Eq. (7); Marsh, Backx & Ernst, PRE 56, 1676 (1997)) within 10%.

    Marsh's theory is the weak-scattering (mean-field, Vlasov) limit (Masters & Warren, EPL 48, 1
    (1999)): it holds when each particle has many neighbours that each exchange little momentum.
    At the Groot-Warren point rho = 3, gamma = 4.5 it does not: measured here nu = 0.50 +- 0.06
    (one wave, L = 10) and D_self = 0.74 (L = 8) against Marsh's 0.319 and 0.53.  At rho = 30, gamma = 0.45 (the same
    mean friction gamma rho, so Eq. (7) gives the same nu = 0.319 and D = 0.531) the mean-field
    limit is approached: D_self = 0.521 +- 0.010 measured.  The test runs there.
    L = 8 (k = 0.785, k l = 0.42 with the mean free path l = D/v_th = 0.53): the finite k makes the
    kinetic stress visco-elastic (Maxwell model with relaxation rate 2 zeta/m = 3.77: decay rate
    [3.77 - sqrt(3.77^2 - 4 k^2 k_BT/m)]/2, i.e. nu_K 5% high); one transverse wave at U = 0.5
    (superposed waves couple, see sdpd.analysis.transport); statistical error 0.019 = 6% (decay_fit_error).
    Measured (this seed): nu = 0.342 +- 0.019, +7% against Marsh's 0.319.
    """
    st = random_fluid_state((8.0, 8.0, 8.0), 30.0, 1.0, seed=3)
    sim = sdpd.Simulation(st, DPD(a=0.0, gamma=0.45, kT=1.0, rc=1.0), sdpd.VelocityVerlet(0.01), seed=10)
    sim.run(100)
    r = measure_shear_viscosity(sim, 0.5, 10.0, kT=1.0, period=10)
    nu_marsh = marsh_viscosity(0.45, 30.0, 1.0, 1.0)[0]
    print(f"nu = {r['nu']:.4f} +- {r['err']:.4f}, Marsh {nu_marsh:.4f}")
    assert abs(r["nu"] / nu_marsh - 1.0) < 0.10


def test_marsh_estimates_match_spec_numbers():
    """Spec Sec. 13.12: rho = 3, gamma = 4.5, kT = 1, r_c = 1: nu = 0.265 + 0.054 = 0.319, D = 0.53."""
    nu, nk, nd = marsh_viscosity(4.5, 3.0, 1.0, 1.0)
    assert (round(nk, 3), round(nd, 3), round(nu, 3)) == (0.265, 0.054, 0.319)
    assert round(marsh_self_diffusion(4.5, 3.0, 1.0, 1.0), 2) == 0.53
