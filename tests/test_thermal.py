"""Non-isothermal SDPD (docs/thermal.md): fundamental
relations, exact conservation laws, the H-theorem, heat conduction and reproducibility.

Small systems run on one numba thread (``one_thread`` fixture): for a few hundred particles the
parallel regions cost more than they save, and the results do not depend on the thread count
(asserted separately)."""
import math

import numba
import numpy as np
import pytest

import sdpd
from sdpd.models.thermal import ThermalDomainError
from sdpd.engine.neighbors import brute_force_pairs


@pytest.fixture
def one_thread():
    old = numba.get_num_threads()
    numba.set_num_threads(1)
    yield
    numba.set_num_threads(old)


# ----------------------------------------------------------------------------- relations
def check_relation(rel, U, V, m, h=1e-6):
    """T = (dU/dS)_V and P = -(dU/dV)_S by central differences of energy(S, V); S(U(S)) = S."""
    S = rel.entropy(U, V, m)
    assert np.allclose(rel.energy(S, V, m), U, rtol=1e-12, atol=1e-12 * np.abs(U).max())
    dS = h * np.maximum(np.abs(S), 1.0)
    T_fd = (rel.energy(S + dS, V, m) - rel.energy(S - dS, V, m)) / (2 * dS)
    dV = h * V
    P_fd = -(rel.energy(S, V + dV, m) - rel.energy(S, V - dV, m)) / (2 * dV)
    T = rel.temperature(U, V, m)
    assert np.allclose(T_fd, T, rtol=1e-6)
    assert np.allclose(P_fd, rel.pressure(U, V, m), rtol=1e-5, atol=1e-7 * np.abs(P_fd).max())
    # C = T / (dT/dS)_V
    T_p = rel.temperature(rel.energy(S + dS, V, m), V, m)
    T_m = rel.temperature(rel.energy(S - dS, V, m), V, m)
    assert np.allclose(T * 2 * dS / (T_p - T_m), rel.heat_capacity(U, V, m), rtol=1e-5)


def test_fundamental_relations_are_consistent():
    rng = np.random.default_rng(1)
    V = rng.uniform(0.8, 1.2, 50)
    m = rng.uniform(0.5, 2.0, 50)
    ig = sdpd.IdealGasParticle(molecular_mass=0.1, cv=1.5, kB=1.0)
    check_relation(ig, ig.energy_at_temperature(rng.uniform(0.5, 2.0, 50), V, m), V, m)
    # ideal gas: P V = N_m k_B T
    U = ig.energy_at_temperature(1.3, V, m)
    assert np.allclose(ig.pressure(U, V, m) * V, (m / 0.1) * 1.3)
    tt = sdpd.TaitThermalParticle(sdpd.TaitEOS(rho0=1.0, c0=10.0), cv=3.0, T_ref=0.7)
    U = tt.energy_at_temperature(rng.uniform(0.5, 2.0, 50), V, m)
    check_relation(tt, U, V, m)
    assert np.allclose(tt.pressure(U, V, m), sdpd.TaitEOS(rho0=1.0, c0=10.0).pressure(m / V))
    with pytest.raises(ValueError, match="experimental"):
        sdpd.VanDerWaalsParticle(a=0.1, b=0.01, molecular_mass=0.1)
    vdw = sdpd.VanDerWaalsParticle(a=0.1, b=0.01, molecular_mass=0.1, experimental=True)
    check_relation(vdw, vdw.energy_at_temperature(rng.uniform(0.5, 2.0, 50), V, m), V, m)


def _liquid(dim, n, kT, cv, eta=0.5, kappa=1.0, form="energy", seed=1, fluct=True, dt=0.01, **kw):
    kind = "square" if dim == 2 else "sc"
    st = sdpd.fluid_state(kind, n, spacing=1.0, rho0=1.0, kT=kT, seed=seed)
    rel = sdpd.TaitThermalParticle(sdpd.TaitEOS(rho0=1.0, c0=2.0), cv=cv, T_ref=kT)
    model = sdpd.ThermalSDPD(sdpd.LucyKernel(3.0, dim), rel, eta=eta, kappa=kappa, form=form,
                             fluctuations=fluct, initial_temperature=kT, **kw)
    return sdpd.Simulation(st, model, sdpd.ThermalSplitting(dt), seed=seed + 1)


def test_domain_violation_is_reported_not_clamped():
    st = sdpd.fluid_state("square", 8, spacing=1.0, rho0=1.0)
    rel = sdpd.IdealGasParticle(molecular_mass=0.1)
    model = sdpd.ThermalSDPD(sdpd.LucyKernel(3.0, 2), rel, eta=0.1, kappa=0.1)
    with pytest.raises(ValueError, match="initial_temperature"):
        sdpd.Simulation(st, model, sdpd.ThermalSplitting(0.01))
    st.extra["U"] = np.full(st.N, 1.0)
    st.extra["U"][st.id == 7] = -1.0
    with pytest.raises(ThermalDomainError, match=r"ids \[7\]"):
        sdpd.Simulation(st, model, sdpd.ThermalSplitting(0.01))
    # a step whose heat exchange overshoots (dt far beyond the thermal limit) is rejected before
    # the second kick changes the velocities and energies
    st2 = sdpd.fluid_state("square", 8, spacing=1.0, rho0=1.0)
    hot = sdpd.ThermalSDPD(sdpd.LucyKernel(3.0, 2), rel, eta=0.0, kappa=500.0, fluctuations=False,
                           initial_temperature=1.0)
    sim = sdpd.Simulation(st2, hot, sdpd.ThermalSplitting(0.05), dt_policy="ignore")
    st2.extra["U"][:32] *= 0.01

    class Last:
        period = 1

        def act(self, sim):
            o = np.argsort(sim.state.id)
            self.v, self.U = sim.state.v[o].copy(), sim.state.extra["U"][o].copy()

    last = Last()
    sim.loggers.append(last)
    with pytest.raises(ThermalDomainError, match="left the domain"):
        sim.run(5)
    # the failing half kick changed neither velocities nor energies (a kick raises before the
    # drift that follows it, or after the drift that precedes it: positions may have moved)
    o = np.argsort(st2.id)
    assert np.array_equal(st2.v[o], last.v) and np.array_equal(st2.extra["U"][o], last.U)
    T = rel.temperature(st2.extra["U"], 1.0 / sim.engine.d, st2.mass)
    assert np.all(T > 0)


def test_er_friction_factor_needs_more_than_half_a_kB_of_heat_capacity():
    """ER k_B corrections: 1 - d_ij <= 1 - k_B (1/C_i + 1/C_j)/4 at T_i = T_j, so a particle with
    C_i <= k_B/2 (here C = 0.4 k_B: one molecule of cv = 0.4) is refused before it can turn a pair
    friction anti-dissipative; C = 0.6 k_B runs, and so does C = 0.4 k_B with the energy measure
    (factor 1 + d'_ij > 0) or without the corrections."""
    def sim(cv, **kw):
        st = sdpd.fluid_state("square", 8, spacing=1.0, rho0=1.0, kT=0.1, seed=1)
        rel = sdpd.IdealGasParticle(molecular_mass=1.0, cv=cv)  # one molecule per particle: C = cv k_B
        model = sdpd.ThermalSDPD(sdpd.LucyKernel(3.0, 2), rel, eta=0.1, kappa=0.1, initial_temperature=0.1, **kw)
        return sdpd.Simulation(st, model, sdpd.ThermalSplitting(0.001), dt_policy="ignore")
    with pytest.raises(ThermalDomainError, match=r"C_i <= k_B/2.*kB_measure='energy'"):
        sim(0.4)
    sim(0.6).run(2)
    sim(0.4, kB_measure="energy").run(2)
    sim(0.4, kB_corrections=False).run(2)


def test_thermal_timestep_limit():
    sim = _liquid(2, 8, kT=1.0, cv=2.0, kappa=3.0)
    lim = sim.timestep_limits()
    # chi = kappa / (d C) with C = cv m = 2, d ~ 1: 0.125 Delta^2 / chi ~ 0.083
    assert 0.07 < lim["thermal"] < 0.1 and lim["limit"] <= lim["thermal"]
    with pytest.raises(sdpd.TimeStepError, match="thermal"):
        _liquid(2, 8, kT=1.0, cv=2.0, kappa=3.0, dt=0.09)


# ----------------------------------------------------------------------------- conservation
@pytest.mark.parametrize("noise", ["vector", "review"])
def test_energy_form_conserves_energy_to_roundoff(one_thread, noise):
    """Spec Sec. 13.13: E = sum (m v^2/2 + U_i) constant to round-off per step, and without drift
    over 1e4 noisy steps (relative 1e-12 per step asked; round-off of a sum of N ~ 1e2-1e3 terms
    of relative size 1e-16 is ~1e-15 per step and accumulates as a random walk)."""
    sim = _liquid(2, 12, kT=0.05, cv=10.0, kappa=1.0, noise=noise)
    st, model = sim.state, sim.model
    E = [model.total_energy(st, sim.engine.d)]
    for _ in range(100):
        sim.run(1)
        E.append(model.total_energy(st, sim.engine.d))
    E = np.array(E)
    assert np.abs(np.diff(E)).max() / abs(E[0]) < 1e-12
    sim.run(9900)
    drift = abs(model.total_energy(st, sim.engine.d) - E[0]) / abs(E[0])
    assert drift < 1e-11, drift
    # the run did something: temperatures fluctuate and the lattice melted
    T = model.temperatures(st, sim.engine.d)
    assert T.std() > 1e-3 * T.mean()
    p = st.momentum()
    assert np.abs(p).max() < 1e-12 * float(np.sum(st.mass * np.abs(st.v).sum(1)))


def test_entropy_form_energy_error_is_second_order(one_thread):
    """Entropy form: the reversible part is velocity Verlet with U(S_i, V_i) as potential, so E
    is conserved to O(dt^2) (bounded, no drift); halving dt divides the error by ~4."""
    errs = []
    for dt in (0.02, 0.01):
        sim = _liquid(2, 12, kT=0.05, cv=10.0, kappa=1.0, form="entropy", fluct=False, dt=dt)
        st, model = sim.state, sim.model
        st.v[:, 0] += 0.05 * np.sin(2 * np.pi * st.x[:, 1] / st.box.L[1])
        E0 = model.total_energy(st, sim.engine.d)
        dev = []
        for _ in range(20):
            sim.run(int(round(0.2 / dt)))
            dev.append(abs(model.total_energy(st, sim.engine.d) - E0) / abs(E0))
        errs.append(max(dev))
    ratio = errs[0] / errs[1]
    assert 3.0 < ratio < 5.5, (errs, ratio)
    assert errs[1] < 1e-6


def test_momentum_and_thread_independence():
    """Momentum conserved to 1e-12 (relative to sum m|v|) and the trajectory bit-identical on
    1 and 2 threads (pair noise keyed by ids; docs/architecture.md), both forms, 3D with rebuilds."""
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("numba has a single thread here")
    res = {}
    old = numba.get_num_threads()
    try:
        for form in ("energy", "entropy"):
            for threads in (1, 2):
                numba.set_num_threads(threads)
                st = sdpd.fluid_state("sc", (14, 7, 7), spacing=1.0, rho0=1.0, kT=0.5, seed=3)
                rel = sdpd.IdealGasParticle(molecular_mass=0.1, cv=1.5)
                model = sdpd.ThermalSDPD(sdpd.LucyKernel(3.0, 3), rel, eta=0.5, kappa=0.5, form=form,
                                         initial_temperature=0.5)
                sim = sdpd.Simulation(st, model, sdpd.ThermalSplitting(0.005), seed=9, skin=0.1,
                                      dt_policy="warn")
                sim.run(40)
                o = np.argsort(st.id)
                res[form, threads] = (st.x[o].copy(), st.v[o].copy(), st.extra[model.field][o].copy(),
                                      sim.engine.nlist.n_builds, st.momentum(),
                                      float(np.sum(st.mass * np.abs(st.v).sum(1))))
    finally:
        numba.set_num_threads(old)
    for form in ("energy", "entropy"):
        a, b = res[form, 1], res[form, 2]
        assert a[3] > 2
        for k in range(3):
            assert np.array_equal(a[k], b[k]), (form, k)
        assert np.abs(a[4]).max() < 1e-12 * a[5]


# ----------------------------------------------------------------------------- H-theorem
def entropy_production(sim):
    """Spec Sec. 13.14, evaluated independently of the engine (O(N^2) numpy pairs):
    dS/dt = sum_i phi_i/T_i + kappa sum_ij F_ij T_ij^2/(d_i d_j T_i T_j),
    phi_i = (1/2) sum_j v_ij . Gamma_ij v_ij."""
    st, model = sim.state, sim.model
    d = sim.engine.d
    T = model.temperatures(st, d)
    i, j = brute_force_pairs(st.box, st.x, model.kernel.rc)
    r = st.box.minimum_image(st.x[i] - st.x[j])
    rn = np.sqrt((r * r).sum(1))
    e = r / rn[:, None]
    v = st.v[i] - st.v[j]
    g = model.kernel.F(rn) / (d[i] * d[j])
    ev = (e * v).sum(1)
    vGv = g * (model.a * (v * v).sum(1) + model.b * ev * ev)
    phi = 0.5 * vGv  # per particle of the pair (each of i, j gets it)
    rate = np.sum(phi / T[i] + phi / T[j])
    rate += 2.0 * model.kappa * np.sum(g * (T[i] - T[j]) ** 2 / (T[i] * T[j]))
    return rate


@pytest.mark.parametrize("form", ["entropy", "energy"])
def test_h_theorem(one_thread, form):
    """Deterministic limit (k_B -> 0), temperature gradient plus shear: S_tot increases at every
    step, and (S(t+dt) - S(t))/dt matches the spec's production rate evaluated at the force
    evaluation's state to O(dt): the mismatch at dt is about twice the one at dt/2."""
    mism = {}
    for dt in (0.01, 0.005):
        sim = _liquid(2, 16, kT=1.0, cv=5.0, eta=0.5, kappa=0.5, form=form, fluct=False, dt=dt)
        st, model = sim.state, sim.model
        L = st.box.L
        T0 = 1.0 + 0.3 * np.sin(2 * np.pi * st.x[:, 0] / L[0])
        model.set_temperature(st, T0, sim.engine.d)
        st.v[:, 0] = 0.05 * np.sin(2 * np.pi * st.x[:, 1] / L[1])
        sim.run(1)
        worst, rates, S = 0.0, [], [model.total_entropy(st, sim.engine.d)]
        for _ in range(int(round(0.5 / dt))):
            # the rate at the state where the dissipative increments are evaluated: the force
            # evaluation of the step (positions after the drift, velocities before the last kick)
            sim.integrator.first_half(sim)
            sim.step += 1
            sim._compute_forces(False, want_virial=False)
            pred = entropy_production(sim)
            sim.integrator.second_half(sim)
            S.append(model.total_entropy(st, sim.engine.d))
            meas = (S[-1] - S[-2]) / dt
            rates.append(pred)
            worst = max(worst, abs(meas / pred - 1.0))
        assert np.all(np.diff(S) > 0), form
        mism[dt] = worst
    print(f"{form}: max |measured/predicted - 1| = {mism}")
    assert mism[0.005] < 0.02, mism
    assert 1.5 < mism[0.01] / mism[0.005] < 2.6, mism


# ----------------------------------------------------------------------------- heat conduction
def test_heat_conduction_decay_3d():
    """A sinusoidal temperature perturbation on a resting 3D lattice decays at chi k^2 (
    within 5%), chi = kappa/(rho c_v) (docs/thermal.md).  Tait-thermal particles have no
    thermal pressure, so the lattice stays at rest and the decay is pure conduction:
    C dT_i/dt = -2 kappa sum_j F_ij/(d_i d_j) (T_i - T_j).  The discrete operator on the lattice
    gives s_lat = (2 kappa/C) sum_j g_ij (1 - cos k x_ij) exactly; the explicit step decays by
    (1 - s dt) per step, so the fitted rate is -ln(1 - s dt)/dt = s (1 + s dt/2 + ...).
    Measured: rate/(chi k^2) = 0.986 (kernel mollification at k rc = 0.94, and d Delta^3 = 1.002),
    rate/s_lat = 1.0024 = 1 + s dt/2."""
    kappa, cv, dt = 1.0, 1.0, 0.05
    st = sdpd.fluid_state("sc", (20, 8, 8), spacing=1.0, rho0=1.0)
    rel = sdpd.TaitThermalParticle(sdpd.TaitEOS(rho0=1.0, c0=1.0), cv=cv, T_ref=1.0)
    model = sdpd.ThermalSDPD(sdpd.LucyKernel(3.0, 3), rel, eta=0.1, kappa=kappa, fluctuations=False,
                             initial_temperature=1.0)
    sim = sdpd.Simulation(st, model, sdpd.ThermalSplitting(dt), seed=1)
    k = 2 * np.pi / st.box.L[0]
    d = sim.engine.d
    model.set_temperature(st, 1.0 + 0.1 * np.sin(k * st.x[:, 0]), d)

    def amplitude():
        T = model.temperatures(st, sim.engine.d)
        return 2 * np.mean((T - 1.0) * np.sin(k * st.x[:, 0]))

    i, j = brute_force_pairs(st.box, st.x, model.kernel.rc)
    r = st.box.minimum_image(st.x[i] - st.x[j])
    g = model.kernel.F(np.sqrt((r * r).sum(1))) / (d[i] * d[j])
    s_lat = 2 * kappa / (cv * st.mass[0]) * 2 * np.sum(g * (1 - np.cos(k * r[:, 0]))) / st.N
    t, A = [0.0], [amplitude()]
    for _ in range(20):
        sim.run(10)
        t.append(sim.time)
        A.append(amplitude())
    rate = -np.polyfit(t, np.log(A), 1)[0]
    chi = kappa / (1.0 * cv)
    assert abs(rate / (chi * k * k) - 1) < 0.05
    assert abs(rate / (s_lat * (1 + 0.5 * s_lat * dt)) - 1) < 1e-3
    assert np.abs(st.v).max() < 1e-10  # pure conduction: nothing moved


# ----------------------------------------------------------------------------- large particles
def test_large_particle_limit_equipartition(one_thread):
    """C = 1e4 k_B: the thermal model is the isothermal one (docs/thermal.md: the k_B terms are
    O(k_B/C)); T_kin equals the particles' temperature.  Error of the T_kin mean: block average
    over 20 blocks (~0.3% for 400 particles over 150 time units, tau_int ~ 0.3); tolerance 4 sigma
    plus the O(dt) velocity-Verlet bias (< 0.2% at dt = 0.01, tests/test_equipartition.py)."""
    from sdpd.analysis.measurements import block_average
    from sdpd.analysis.observables import kinetic_temperature
    kT = 0.01
    for noise in ("vector", "review"):
        st = sdpd.fluid_state("square", 20, spacing=1.0, rho0=1.0, kT=kT, seed=2)
        rel = sdpd.TaitThermalParticle(sdpd.TaitEOS(rho0=1.0, c0=10.0), cv=1e4, T_ref=kT)
        model = sdpd.ThermalSDPD(sdpd.LucyKernel(3.0, 2), rel, eta=1.0, kappa=1.0, noise=noise,
                                 initial_temperature=kT)
        sim = sdpd.Simulation(st, model, sdpd.ThermalSplitting(0.01), seed=3)
        sim.run(500)
        tk, tm = [], []
        for _ in range(15000 // 5):
            sim.run(5)
            tk.append(kinetic_temperature(st))
            tm.append(model.temperatures(st, sim.engine.d).mean())
        mean, err, _ = block_average(np.asarray(tk), 20)
        Tp = float(np.mean(tm))
        print(f"{noise}: T_kin/T = {mean / Tp:.4f} +- {err / Tp:.4f}, <T_i>/T0 = {Tp / kT:.5f}")
        assert err / Tp < 0.005
        assert abs(mean / Tp - 1) < 4 * err / Tp + 0.002
        assert abs(Tp / kT - 1) < 2e-3  # the heat released by the melting lattice is negligible


def test_large_particle_limit_viscosity(one_thread):
    """The shear-wave viscosity measurement of tests/test_viscosity.py (2D) with the
    thermal model at C = 1e4 k_B gives the input viscosity within 5% and the discrete operator's
    rate within 0.5% + 4 sigma (sigma from sdpd.analysis.measurements.decay_fit_error)."""
    from sdpd.analysis.measurements import (Recorder, decay_fit_error, linear_friction_rate, shear_wave_velocity,
                               transverse_current, viscosity_from_current, wavenumber)
    eta, kT, U, dt = 2.0, 1e-5, 0.1, 0.02
    st = sdpd.fluid_state("square", (32, 64), spacing=1.0, rho0=1.0, kT=kT, seed=5)
    st.v += shear_wave_velocity(st.x, st.box, U)
    kernel = sdpd.LucyKernel(rc=3.0, dim=2)
    rel = sdpd.TaitThermalParticle(sdpd.TaitEOS(rho0=1.0, c0=2.0), cv=1e4, T_ref=kT)
    model = sdpd.ThermalSDPD(kernel, rel, eta=eta, kappa=0.1, initial_temperature=kT)
    sim = sdpd.Simulation(st, model, sdpd.ThermalSplitting(dt), seed=6)
    k = wavenumber(st.box)
    s0 = linear_friction_rate(st, kernel.F, kernel.rc, (k, 0, 0), (0, 1, 0), model.a, model.b,
                              particle_factor=1.0 / sim.density)
    rec = Recorder(10, t=lambda s: s.time, j=lambda s: transverse_current(s.state))
    sim.loggers.append(rec)
    sim.run(int(round(21.0 / dt)))
    s1 = linear_friction_rate(st, kernel.F, kernel.rc, (k, 0, 0), (0, 1, 0), model.a, model.b,
                              particle_factor=1.0 / sim.density)
    t, j = rec.array("t"), rec.array("j")
    nu, _, C = viscosity_from_current(t, j, k, t_min=1.0, c_min=0.1)
    sigma_C = math.sqrt(st.mass.sum() * kT / 2.0) / abs(j[0])
    err = decay_fit_error(t, C, sigma_C, eta * k * k, t_min=1.0, c_min=0.1) / k ** 2
    nu_lat = 0.5 * (s0 + s1) / k ** 2
    print(f"thermal C = 1e4 kB: nu/nu0 = {nu / eta:.4f} +- {err / eta:.4f}, discrete {nu_lat / eta:.4f}")
    assert abs(nu / eta - 1) < 0.05
    assert abs(nu / nu_lat - 1) < 0.005 + 4 * err / nu_lat


def test_heat_flux_and_temperature_profile(one_thread):
    """T = T0 + A sin(k x) on a resting 2D lattice: the conduction flux projected on 2 cos(k x)
    is -kappa A k (Fourier's law) up to the kernel mollification at k rc (the same ~1.5% as the
    decay test); the profile recovers the imposed sine; a uniform T gives no flux."""
    from sdpd.analysis.thermal import heat_flux, temperature_profile
    kappa, A = 0.7, 0.1
    st = sdpd.fluid_state("square", (40, 10), spacing=1.0, rho0=1.0)
    rel = sdpd.TaitThermalParticle(sdpd.TaitEOS(rho0=1.0, c0=1.0), cv=1.0)
    model = sdpd.ThermalSDPD(sdpd.LucyKernel(3.0, 2), rel, eta=0.1, kappa=kappa, fluctuations=False,
                             initial_temperature=1.0)
    sim = sdpd.Simulation(st, model, sdpd.ThermalSplitting(0.01))
    assert np.abs(heat_flux(sim)["total"]).max() < 1e-14
    k = 2 * np.pi / st.box.L[0]
    model.set_temperature(st, 1.0 + A * np.sin(k * st.x[:, 0]), sim.engine.d)
    J = heat_flux(sim, weight=lambda x: 2 * np.cos(k * x[:, 0]))["conduction"]
    assert abs(J[0] / (-kappa * A * k) - 1) < 0.03, J
    assert abs(J[1]) < 1e-12
    xc, T, n = temperature_profile(sim, axis=0, bins=40)
    assert np.all(n == 10)
    x0 = np.sort(np.unique(np.round(st.x[:, 0], 9)))  # one lattice column per bin
    assert np.allclose(T, 1.0 + A * np.sin(k * x0), atol=1e-12)


def test_thermal_noise_covariance_of_a_pair_at_two_temperatures():
    """Pair-level fluctuation-dissipation at T_i != T_j (docs/thermal.md, "Noise"): isolated dimers,
    the lower id at T_i = 1, the other at T_j = 2 (h_ij = T_iT_j/(T_i+T_j) = 2/3), at rest, energy
    form.  The random force has <f f^T> = K_ij/dt, K_ij = 4 k_B h_ij g (a I + b e e^T) (a != b:
    zeta > 0), the random heat flux <q^2> = C_ij^2/dt, C_ij^2 = 4 k_B kappa T_i T_j g, the two are
    uncorrelated, both have mean 0, and both are antisymmetric within the pair (momentum and
    energy conserved pair by pair).  The review's construction (A e W + B e x T, docs/thermal.md),
    whose covariance is the same K_ij.  g = F(r)/d^2 with d = W(0) + W(r).  Samples: 5^3 dimers x
    150 steps (n = 18,750); each moment is checked to 5 standard errors estimated from the same
    samples (about 1% of a diagonal element, against the 11% by which 2 k_B (T_i+T_j)/2 would
    miss 4 k_B h_ij)."""
    from test_forces import E3, _dimer_lattice
    from reference_forces import kernel_WF
    dim, rc, r, dt, kappa = 3, 1.0, 0.55, 0.01, 0.7
    st = _dimer_lattice(dim, r * E3, 5, rc)
    rel = sdpd.IdealGasParticle(molecular_mass=0.001, cv=1.5)  # C = 1500 k_B per particle
    kern = sdpd.LucyKernel(rc=rc, dim=dim)
    kw = dict(eta=1.0, zeta=0.6, kappa=kappa, form="energy", noise="review", initial_temperature=1.0)
    noisy, quiet = sdpd.ThermalSDPD(kern, rel, **kw), sdpd.ThermalSDPD(kern, rel, fluctuations=False, **kw)
    T = np.where(st.id % 2 == 0, 1.0, 2.0)
    C = rel.heat_capacity(np.ones(st.N), np.ones(st.N), st.mass)
    st.extra["U"] = C * T
    sims = [sdpd.Simulation(st.copy(), m, sdpd.ThermalSplitting(dt), seed=11, dt_policy="ignore") for m in (noisy, quiet)]
    for s in sims:
        s.state.v[:] = 0.0

    def evaluate(s, step):
        f, f2, sc = np.zeros((s.state.N, 3)), np.zeros((s.state.N, 3)), np.zeros_like(s.sc)
        s.engine.forces(s.state, s.state.v, step, dt, s.seed, f, False, f2, sc)
        o = np.argsort(s.state.id)
        return f2[o], sc[o, 0]
    _, q0 = evaluate(sims[1], 1)  # the conduction (deterministic; no friction at rest)
    fs, qs = [], []
    for step in range(1, 151):
        fr, q = evaluate(sims[0], step)
        q = q - q0
        assert np.allclose(fr[1::2], -fr[0::2], rtol=0, atol=1e-12 * np.abs(fr).max())
        assert np.allclose(q[1::2], -q[0::2], rtol=0, atol=1e-12 * np.abs(q).max())
        fs.append(fr[0::2])
        qs.append(q[0::2])
    X = np.concatenate([np.concatenate(fs), np.concatenate(qs)[:, None]], axis=1)  # (n, 4): f_x, f_y, f_z, q
    n = X.shape[0]
    W, F = kernel_WF("lucy", dim, rc, np.array([0.0, r]))
    g = F[1] / W.sum() ** 2
    h = 1.0 * 2.0 / 3.0
    a, b = noisy.a, noisy.b
    assert abs(a - b) > 0.9
    expect = np.zeros((4, 4))
    expect[:3, :3] = 4 * h / dt * g * (a * np.eye(3) + b * np.outer(E3, E3))
    expect[3, 3] = 4 * kappa * 1.0 * 2.0 * g / dt
    assert np.all(np.abs(X.mean(0)) < 5 * np.sqrt(np.diag(expect) / n)), X.mean(0)
    prod = X[:, :, None] * X[:, None, :]
    se = prod.std(0) / math.sqrt(n)
    assert np.all(np.abs(prod.mean(0) - expect) < 5 * se), (prod.mean(0) - expect) / se


def test_viscous_heating_under_lees_edwards_shear():
    """Thermal SDPD (energy form, deterministic) under Lees-Edwards shear at gamma-dot = 0.05,
    started on the simple-shear profile: the internal energy grows at eta gamma-dot^2 V (the work
    the sheared boundary does, turned into heat), within 3% over 500 steps (measured 0.996; a 2D
    square start at this strain keeps its rows, whose viscosity is the input eta,
    docs/walls-and-flows.md)."""
    from sdpd.boundaries.lees_edwards import shear_velocities
    gd, eta = 0.05, 5.0
    st = sdpd.fluid_state("square", (20, 20), spacing=1.0, rho0=1.0, kT=0.0, seed=1)
    shear_velocities(st, gd)
    rel = sdpd.TaitThermalParticle(sdpd.TaitEOS(rho0=1.0, c0=10.0), cv=100.0, T_ref=1.0, kB=1.0)
    model = sdpd.ThermalSDPD(sdpd.LucyKernel(3.0, 2), rel, eta=eta, kappa=1.0, form="energy", fluctuations=False,
                             initial_temperature=1.0)
    sim = sdpd.Simulation(st, model, sdpd.ThermalSplitting(0.02), seed=1, lees_edwards=sdpd.LeesEdwards(gd))
    U0 = float(sim.state.extra["U"].sum())
    sim.run(500)
    rate = (float(sim.state.extra["U"].sum()) - U0) / sim.time
    assert rate / (eta * gd ** 2 * st.box.volume) == pytest.approx(1.0, abs=0.03)
