"""Exact conservation laws (docs/thermal.md): linear momentum with noise, and the Hamiltonian
H = KE + sum_i Psi(V_i) of the friction- and noise-free dynamics (docs/model.md) to O(dt^2)."""
import numpy as np
import pytest

import sdpd


def _perturbed(dim, n, seed, jitter, vscale, unequal):
    x, box = sdpd.lattice("square" if dim == 2 else "sc", n, 1.0)
    rng = np.random.default_rng(seed)
    x = x + rng.uniform(-jitter, jitter, x.shape)
    m = rng.uniform(0.7, 1.3, len(x)) if unequal else np.ones(len(x))
    v = rng.normal(0.0, vscale, (len(x), dim)) / np.sqrt(m)[:, None]
    v -= (m[:, None] * v).sum(0) / m.sum()
    return sdpd.State(box, x, v=v, mass=m)


class _Recorder:
    """Logger (period 1): total momentum and H = KE + sum_i Psi(V_i) after every step."""

    period = 1

    def __init__(self):
        self.p, self.H, self.abs_p = [], [], []

    def act(self, sim):
        st = sim.state
        self.p.append(st.momentum())
        self.abs_p.append(np.sum(st.mass * np.linalg.norm(st.v, axis=1)))
        self.H.append(st.kinetic_energy() + sim.model.free_energy(st, sim.density))


@pytest.mark.parametrize("dim,n,noise,dist", [(3, 6, "vector", "uniform"), (2, 12, "matrix", "gaussian"),
                                              (3, 6, "matrix", "gaussian"), (2, 12, "vector", "uniform")])
def test_momentum_conserved_with_noise(dim, n, noise, dist):
    """sum_i m_i v_i is constant to round-off over 1000 noisy steps (unequal masses, neighbour-list
    rebuilds), docs/thermal.md

    Normalisation: |P(t) - P(0)| / sum_i m_i |v_i|.  Each step adds round-off of order
    eps |m v_i| per particle with random sign, so after n steps the change is ~ eps sqrt(N n) p_typ
    and the ratio ~ eps sqrt(n/N) ~ 1e-16; 1e-12 leaves four decades for unlucky accumulation,
    while a pair force that is not exactly antisymmetric (e.g. a noise sign error) gives a ratio of
    order 1/sqrt(N) ~ 0.05 in one step."""
    st = _perturbed(dim, n, seed=11, jitter=0.2, vscale=0.05, unequal=True)
    model = sdpd.IsothermalSDPD(sdpd.LucyKernel(rc=2.5, dim=dim), sdpd.TaitEOS(rho0=1.0, c0=10.0),
                                eta=1.0, kT=0.1, noise=noise, distribution=dist)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(dt=0.01), seed=5, skin=0.2)
    rec = _Recorder()
    sim.loggers.append(rec)
    sim.run(1000)
    assert sim.engine.nlist.n_builds > 3  # the particles really moved
    p = np.array(rec.p)
    scale = np.mean(rec.abs_p)
    assert np.abs(p - p[0]).max() / scale < 1e-12
    # the noise really acted: the particles heated from kT_kin = 0.0025 towards kT = 0.1
    assert sim.thermo()["kT"] > 0.05


def _energy_error(dim, n, dt, t_end, unequal):
    st = _perturbed(dim, n, seed=3, jitter=0.15, vscale=0.5, unequal=unequal)
    model = sdpd.IsothermalSDPD(sdpd.LucyKernel(rc=3.0, dim=dim),
                                sdpd.TaitEOS(rho0=1.0, c0=10.0, background_pressure=0.3), eta=0.0, kT=0.0)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(dt=dt), seed=1)
    rec = _Recorder()
    sim.loggers.append(rec)
    sim.run(int(round(t_end / dt)))
    H = np.array(rec.H)
    dH = H - H[0]
    return np.abs(dH).max(), dH.std(), sim.state.kinetic_energy(), sim.engine.nlist.n_builds


@pytest.mark.parametrize("dim,n,t_end,unequal", [(2, 12, 1.0, False), (3, 7, 0.4, True)])
def test_hamiltonian_conserved_to_second_order(dim, n, t_end, unequal):
    """eta = 0, kT = 0: velocity Verlet conserves H = KE + sum_i Psi(V_i) (docs/model.md) up to a
    bounded O(dt^2) error, so halving dt divides max|H(t) - H(0)| (and its standard deviation) over
    the same time window by 4.

    Tolerance 3.5 - 4.5: for a symplectic second-order scheme the energy error is dt^2 H_2 (1 +
    O((omega dt)^2)); the fastest mode here is a sound wave at the lattice scale, omega ~ pi c0/Delta
    ~ 31, so (omega dt)^2 ~ 0.1 at dt = 0.01 and the ratio may deviate from 4 by a few per cent
    (measured: 4.00 in 2D, 3.97 in 3D).  A first-order error would give 2, a third-order one 8."""
    big = _energy_error(dim, n, 0.01, t_end, unequal)
    small = _energy_error(dim, n, 0.005, t_end, unequal)
    assert big[3] > 1 and small[3] > 1  # particles moved enough to rebuild the list
    # forces are not trivial: the energy error is far above round-off (|H| ~ 1e3, eps |H| ~ 1e-13)
    assert small[0] > 1e-6
    # and small: the run is resolved (relative to the kinetic energy)
    assert big[0] < 1e-3 * big[2]
    ratio_max = big[0] / small[0]
    ratio_std = big[1] / small[1]
    assert 3.5 < ratio_max < 4.5, ratio_max
    assert 3.5 < ratio_std < 4.5, ratio_std
