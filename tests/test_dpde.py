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


def test_dpde_equilibrium_large_heat_capacity(one_thread):
    """C = 100 k_B: the kinetic temperature equals the particles' mean temperature within 1%
    (the O(k_B/C) terms of small particles are not included in this DPDE, as in Espanol 1997).
    Error of the T_kin mean: N = 1000, per-sample relative spread sqrt(2/(3N)) = 2.6%, 2000 samples
    5 steps apart with tau_int ~ 10 samples -> ~0.2%; measured ratio 1.003."""
    sim = _sim(a=25.0)
    st, m = sim.state, sim.model
    sim.run(500)
    tk, tm = [], []
    for _ in range(2000):
        sim.run(5)
        tk.append(kinetic_temperature(st))
        tm.append(m.temperatures(st).mean())
    assert abs(np.mean(tk) / np.mean(tm) - 1) < 0.01
