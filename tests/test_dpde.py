"""Energy-conserving DPD (sdpd.models.dpde): energy, momentum and equilibrium.

DPDE shares ThermalSDPD's energy channels and ThermalSplitting, so its dissipative, random and
conduction parts conserve E = KE + sum u_i (+ the pair potential) to round-off; the conservative
pair potential is integrated by velocity Verlet (O(dt^2))."""
import numba
import numpy as np
import pytest

import sdpd
from sdpd.models.dpde import EnergyConservingDPD
from sdpd.analysis.observables import kinetic_temperature


@pytest.fixture
def one_thread():
    old = numba.get_num_threads()
    numba.set_num_threads(1)
    yield
    numba.set_num_threads(old)


def _sim(a, C=100.0, dt=0.01, n=10, seed=1):
    # Groot-Warren density rho = 3 (m = 1, spacing 3^(-1/3)), rc = 1, gamma = 4.5
    st = sdpd.fluid_state("sc", n, spacing=3 ** (-1 / 3), rho0=3.0, kT=1.0, seed=seed)
    model = EnergyConservingDPD(a=a, gamma=4.5, kappa=1.0, heat_capacity=C, rc=1.0,
                                initial_temperature=1.0)
    return sdpd.Simulation(st, model, sdpd.ThermalSplitting(dt), seed=seed + 1)


def test_dpde_energy_roundoff_without_conservative_force(one_thread):
    sim = _sim(a=0.0)
    st, m = sim.state, sim.model
    E = [m.total_energy(st)]
    for _ in range(200):
        sim.run(1)
        E.append(m.total_energy(st))
    E = np.array(E)
    assert np.abs(np.diff(E)).max() / E[0] < 1e-12
    sim.run(800)
    assert abs(m.total_energy(st) - E[0]) / E[0] < 1e-12
    p = st.momentum()
    assert np.abs(p).max() < 1e-12 * float(np.sum(st.mass * np.abs(st.v).sum(1)))


def test_dpde_energy_second_order_with_conservative_force(one_thread):
    """With a = 25 the pair potential is integrated by velocity Verlet: the energy error is
    bounded and falls ~4x when dt is halved (the dissipative parts stay exact)."""
    err = []
    for dt in (0.01, 0.005):
        sim = _sim(a=25.0, dt=dt)
        st, m = sim.state, sim.model
        E0 = m.total_energy(st)
        dev = []
        for _ in range(10):
            sim.run(int(round(0.1 / dt)))
            dev.append(abs(m.total_energy(st) - E0) / E0)
        err.append(max(dev))
    assert 2.8 < err[0] / err[1] < 6.0, err
    assert err[0] < 1e-3


def _equilibrium(C, kB_corrections, samples=1000, every=5):
    """(T_kin <1/T_i>, <T_i>/T_kin) of DPDE at heat capacity C (N = 1000, a = 25, kappa = 1)."""
    st = sdpd.fluid_state("sc", 10, spacing=3 ** (-1 / 3), rho0=3.0, kT=1.0, seed=1)
    model = EnergyConservingDPD(a=25.0, gamma=4.5, kappa=1.0, heat_capacity=C, rc=1.0, initial_temperature=1.0,
                                kB_corrections=kB_corrections)
    sim = sdpd.Simulation(st, model, sdpd.ThermalSplitting(0.01), seed=2)
    sim.run(500)
    tk, inv, tm = [], [], []
    for _ in range(samples):
        sim.run(every)
        T = model.temperatures(st)
        tk.append(kinetic_temperature(st))
        inv.append(np.mean(1.0 / T))
        tm.append(T.mean())
    return np.mean(tk) * np.mean(inv), np.mean(tm) / np.mean(tk)


def test_dpde_equilibrium_large_heat_capacity(one_thread):
    """C = 100 k_B: the identities of the flat du measure, T_kin <1/T_i> = 1 and
    <T_i> = (1 + k_B/C) T_kin.  Error of the T_kin mean: N = 1000, per-sample relative spread
    sqrt(2/(3N)) = 2.6%, 2000 samples 5 steps apart with tau_int ~ 10 samples -> ~0.2%; the
    particle temperatures average over N = 1000 with spread 1/sqrt(C/k_B) = 10% each, far less;
    1% is 5 standard errors."""
    a, b = _equilibrium(100.0, True, samples=2000)
    assert abs(a - 1) < 0.01, a
    assert abs(b - 1.01) < 0.01, b


def test_dpde_kB_factor_makes_small_particles_equilibrate(one_thread):
    """C = 5 k_B, where the k_B/C terms are 20%: with the friction factor 1 + d'_ij the
    identities of exp(S/k_B) du hold (T_kin <1/T_i> = 1, <T_i>/T_kin = 1 + k_B/C = 1.2; measured
    1.004 and 1.195); without it they fail by ~10% (measured 1.112 and 1.091).  Standard error:
    T_kin as above with 1000 samples (~0.26%), the particle averages (spread 1/sqrt(5) = 45% per
    particle over N = 1000, ~0.15% after the same correlation time): 1.5% is ~5 standard errors,
    and the uncorrected run is more than 20 of them away."""
    a, b = _equilibrium(5.0, True)
    assert abs(a - 1) < 0.015, a
    assert abs(b - 1.2) < 0.015 * 1.2, b
    a0, b0 = _equilibrium(5.0, False)
    assert a0 - 1 > 0.06 and 1.2 - b0 > 0.06, (a0, b0)
