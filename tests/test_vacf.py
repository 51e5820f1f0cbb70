"""Velocity autocorrelation (sdpd.analysis.correlations; docs/colloids.md, "Velocity
autocorrelation"): the recorder and the tail formulas on cases with known answers, and the
hydrodynamic tail of a tagged fluid particle in a small box."""
import math
from types import SimpleNamespace

import numpy as np
import pytest

import sdpd
from sdpd.analysis.correlations import (VACFRecorder, autocorrelation_of_series, sphere_vacf,
                                        vacf_tail, vacf_tail_periodic)


def _fake_sim(v, ids, time):
    st = SimpleNamespace(v=v, id=ids, type=np.zeros(len(ids), np.int64), dim=v.shape[1])
    return SimpleNamespace(state=st, time=time)


def test_recorder_matches_particles_by_id_and_averages_components():
    """Velocities v_i(t) = (-1)^t u_i, shuffled each sample: C(k) = (-1)^k <|u|^2>/D."""
    rng = np.random.default_rng(3)
    u = rng.normal(size=(50, 3))
    rec = VACFRecorder(1, 4, block=5)
    for n in range(20):
        perm = rng.permutation(50)
        rec.act(_fake_sim(((-1) ** n * u)[perm], np.arange(50)[perm], 0.1 * n))
    t, C, err = rec.result()
    want = np.mean(np.sum(u * u, 1)) / 3
    np.testing.assert_allclose(t, 0.1 * np.arange(5))
    np.testing.assert_allclose(C, want * (-1.0) ** np.arange(5), rtol=1e-12)
    np.testing.assert_allclose(err[1:], 0, atol=1e-12)


def test_recorder_checks_its_arguments():
    for bad in (0, 1.5, True):
        with pytest.raises(ValueError, match="period"):
            VACFRecorder(bad, 4)
    with pytest.raises(ValueError, match="fewer than two"):
        VACFRecorder(1, 4).result()
    with pytest.raises(ValueError, match="max_lag"):
        autocorrelation_of_series(np.zeros((5, 3)), 5)


def test_autocorrelation_of_an_alternating_series():
    x = np.array([[1.0, 2.0]] * 10) * ((-1.0) ** np.arange(10))[:, None]
    np.testing.assert_allclose(autocorrelation_of_series(x, 3), [2.5, -2.5, 2.5, -2.5])


def test_box_mode_sum_tends_to_the_infinite_fluid_tail():
    """At L = 60 the box sum equals the integral but for the missing k = 0 mode
    (2/3) kT/(rho V), to 1e-3 at t = 1; at L = 12 and t = 10 the box has cut the tail."""
    t = np.array([1.0, 10.0])
    big = vacf_tail_periodic(t, 0.1, 1.0, 1.0, [60.0] * 3)
    inf = vacf_tail(t, 0.1, 1.0, 1.0, 3)
    np.testing.assert_allclose(big + (2 / 3) * 0.1 / 60.0 ** 3, inf, rtol=1e-3)
    assert vacf_tail_periodic(10.0, 0.1, 1.0, 1.0, [12.0] * 3)[0] < 0.5 * inf[1]
    assert vacf_tail(2.0, 0.1, 1.0, 1.0, 3) == pytest.approx(0.1 / 12 * (2 * math.pi) ** -1.5)
    assert vacf_tail(2.0, 0.1, 1.0, 1.0, 2) == pytest.approx(0.1 / (16 * math.pi))
    with pytest.raises(ValueError, match="t must be"):
        vacf_tail_periodic(0.0, 0.1, 1.0, 1.0, [12.0] * 3)


def test_sphere_vacf_limits():
    """Hinch's VACF starts at kT/(M + M_f/2), integrates to Stokes-Einstein and ends on the
    tail kT/(12 rho) (pi nu t)^(-3/2)."""
    from scipy.integrate import quad

    kT, M, R, eta, rho = 0.1, 123.0, 3.0, 1.0, 1.0
    m_star = M + 0.5 * 4 * math.pi / 3 * rho * R ** 3
    assert sphere_vacf(1e-10, kT, M, R, eta, rho)[0] == pytest.approx(kT / m_star, rel=1e-4)
    D = quad(lambda t: sphere_vacf(t, kT, M, R, eta, rho)[0], 0, np.inf, limit=500)[0]
    assert D == pytest.approx(kT / (6 * math.pi * eta * R), rel=1e-6)
    t = np.array([1e3, 1e5])
    ratio = sphere_vacf(t, kT, M, R, eta, rho) / vacf_tail(t, kT, rho, eta / rho, 3)
    assert abs(ratio[1] - 1) < 1e-2 and abs(ratio[1] - 1) < abs(ratio[0] - 1)


def test_fluid_particle_vacf_has_the_hydrodynamic_tail():
    """A tagged fluid particle in a small thermal box (the fluid of benchmarks/vacf.py: Lucy
    rc = 2.5, eta = 1, Tait c0 = 10, kT = 0.1, central form; L = 10, t = 100 recorded).  C(0) is
    kT/m, and over 1.5 <= t <= 4 C(t) follows the box's transverse-mode sum (no fit; nu the input
    eta, which the transverse-wave measurement reproduces to 0.1% at L = 20).  The benchmark
    (L = 20) gives C / sum = 0.79 here, the liquid's backscattering still lowering C, and 1
    beyond t = 5.  This short run gave 0.66, 0.68 and 0.91 with seeds 4, 5 and 6 (scatter 0.14);
    the band 0.3-1.5 is more than three of those from 0.79.  A fluid without momentum
    conservation (a Langevin bath), or a recorder that mismatched particles, would give C ~ 0."""
    threads = sdpd.get_num_threads()
    sdpd.set_num_threads(1)
    try:
        kT, L = 0.1, 10
        st = sdpd.fluid_state("sc", L, spacing=1.0, rho0=1.0, kT=kT, seed=4)
        model = sdpd.CentralSDPD(sdpd.LucyKernel(rc=2.5, dim=3), sdpd.TaitEOS(1.0, 10.0, 7.0), 1.0, kT)
        sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(dt=0.02), seed=4)
        sim.run(1000)
        rec = VACFRecorder(5, 200, block=100)
        sim.loggers.append(rec)
        sim.run(5000)
    finally:
        sdpd.set_num_threads(threads)
    t, C, err = rec.result()
    assert abs(C[0] / kT - 1) < 0.02, C[0] / kT
    win = (t >= 1.5) & (t <= 4.0)
    ratio = C[win].sum() / vacf_tail_periodic(t[win], kT, 1.0, 1.0, [L] * 3).sum()
    assert 0.3 < ratio < 1.5, ratio
