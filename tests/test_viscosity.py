"""Shear viscosity from the decay of a transverse current (docs/model.md), 2D and 3D.

We impose v_y = U sin(k x), k = 2 pi/L_x, on thermal velocities and follow
j_k(t) = sum_i m_i v_{iy} exp(i k x_i).  Its normalised projection C(t) decays as
exp(-nu k^2 t) with nu = eta/rho0; the fit is a weighted log-linear least squares over
1 <= t <= t_end (:func:`sdpd.analysis.measurements.fit_decay_rate`).  In 2D the model uses a = 2 eta, b = 0,
in 3D a = b = 5 eta/3 (docs/model.md).

Parameter choices
-----------------
* k rc = 0.59 (L_x = 32 Delta, rc = 3 Delta): the smallest k of the box.  The discrete friction
  on the initial lattice decays the wave at s_lat (:func:`sdpd.analysis.measurements.linear_friction_rate`);
  s_lat/(nu k^2) = 0.987 in 2D: kernel mollification (docs/architecture.md item 4 reports ~1%) and the
  density-summation offset d_i Delta^D = 1.002-1.003.
* c0 = 2 (not 10): an SPH lattice under its positive lattice pressure P_lat ~ 0.003 rho0 c0^2
  has a spurious shear modulus G (measured from the static force of a sinusoidal shear
  displacement: G ~ +1e-2 P_lat on the square lattice, ~ -6e-2 P_lat on sc), which turns the
  shear wave visco-elastic when G is not << rho0 nu^2 k^2.  With c0 = 10 and nu = 1 the
  decay is visibly non-exponential (nu_fit 0.90-1.04 depending on amplitude and window); with
  c0 = 2 and nu = 2, |G|/(rho0 nu^2 k^2) <= 3e-3.  Mach number U/c0 = 0.05; the transverse
  wave is divergence-free and its advective term v.grad v vanishes identically, so neither the
  Mach nor the Reynolds number (U L/nu = 1.6) biases the decay.
* Noise on, k_B T = 1e-5 (thermal speed 0.003 = U/30).  The thermal part of C is an
  Ornstein-Uhlenbeck process with variance sigma_C^2 = (N m k_B T/2)/|j0|^2 and correlation
  exp(-nu k^2 |t|); :func:`sdpd.analysis.measurements.decay_fit_error` turns it into the error of nu:
  0.25% here (sigma_C = 0.1%, nearly fully correlated over the window).
* dt = 0.02: below the acoustic (0.12) and viscous (0.0625) limits of docs/model.md

Assertions
----------
1. |nu_fit/nu - 1| < 5% with noise on (the issue's tolerance; the expected offset is the
   -1.3% discretisation error above and the statistical error is ~0.25%).
2. The noisy and deterministic (k_B T = 0) decays agree within 4 sigma_nu: the noise neither
   changes the viscosity (the kinetic contribution ~ k_B T/(m gamma) ~ 1e-6 is negligible) nor
   biases the fit.
3. The deterministic decay matches the discrete-operator rate s_lat to 0.5%: the layers slide
   by up to U/(nu k^2) = 1.3 Delta during the run, which changes the neighbour sums; the
   average of s_lat over the initial and final configurations is used and the remaining 0.5%
   covers the lattice rigidity (<= 0.3%) and the O(s dt) integrator error (1e-3).  (Measured:
   0.1% in 2D, 0.01% in 3D.)  This checks a, b(eta, D) and the 1/(d_i d_j) weights directly.
"""
import math

import numpy as np
import pytest

import sdpd
from sdpd.analysis.measurements import (Recorder, decay_fit_error, fit_decay_rate, linear_friction_rate,
                           shear_wave_velocity, transverse_current, viscosity_from_current,
                           wavenumber)

RHO0, ETA, C0 = 1.0, 2.0, 2.0
NU = ETA / RHO0
KT, U = 1e-5, 0.1
DT, T_END, T_MIN, C_MIN = 0.02, 21.0, 1.0, 0.1
CELLS = {2: ("square", (32, 64)), 3: ("sc", (32, 8, 8))}


def run_shear_wave(dim, kT, seed=5):
    kind, n = CELLS[dim]
    st = sdpd.fluid_state(kind, n, spacing=1.0, rho0=RHO0, kT=kT, seed=seed)
    st.v += shear_wave_velocity(st.x, st.box, U)
    kernel = sdpd.LucyKernel(rc=3.0, dim=dim)
    model = sdpd.IsothermalSDPD(kernel, sdpd.TaitEOS(rho0=RHO0, c0=C0), eta=ETA, kT=kT)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(dt=DT), seed=seed + 1)
    k = wavenumber(st.box)

    def s_lattice():
        return linear_friction_rate(st, kernel.F, kernel.rc, (k, 0, 0), (0, 1, 0), model.a, model.b,
                                    particle_factor=1.0 / sim.density)

    s0 = s_lattice()
    rec = Recorder(10, t=lambda s: s.time, j=lambda s: transverse_current(s.state))
    sim.loggers.append(rec)
    sim.run(int(round(T_END / DT)))
    s1 = s_lattice()
    t, j = rec.array("t"), rec.array("j")
    nu, _, C = viscosity_from_current(t, j, k, t_min=T_MIN, c_min=C_MIN)
    M = st.mass.sum()
    sigma_C = math.sqrt(M * kT / 2.0) / abs(j[0]) if kT > 0 else 0.0
    err = decay_fit_error(t, C, sigma_C, NU * k * k, t_min=T_MIN, c_min=C_MIN) / k ** 2
    return {"nu": nu, "err": err, "nu_lat": 0.5 * (s0 + s1) / k ** 2, "N": st.N}


@pytest.fixture(scope="module", params=[2, 3], ids=["2d", "3d"])
def shear(request):
    dim = request.param
    return dim, run_shear_wave(dim, KT), run_shear_wave(dim, 0.0)


def test_transverse_current_gives_input_viscosity(shear):
    dim, noisy, det = shear
    print(f"D={dim}: nu/nu0 noisy {noisy['nu'] / NU:.4f} +- {noisy['err'] / NU:.4f}, "
          f"deterministic {det['nu'] / NU:.4f}, discrete operator {det['nu_lat'] / NU:.4f}")
    assert abs(noisy["nu"] / NU - 1.0) < 0.05


def test_noise_does_not_change_viscosity(shear):
    dim, noisy, det = shear
    assert noisy["err"] > 0
    assert abs(noisy["nu"] - det["nu"]) < 4 * noisy["err"], (noisy, det)


def test_deterministic_decay_matches_discrete_operator(shear):
    dim, _, det = shear
    assert abs(det["nu"] / det["nu_lat"] - 1.0) < 0.005, det


def test_current_of_imposed_wave_and_fit_error_model():
    """The measurement tools themselves: (i) on a lattice the imposed wave has
    j_k = i U M/2 exactly; (ii) for C(t) = exp(-s t) + OU noise, the scatter of the fitted rate
    over many realisations matches :func:`decay_fit_error` (which sets the tolerance of
    test_noise_does_not_change_viscosity)."""
    st = sdpd.fluid_state("square", (32, 8), spacing=1.0, rho0=RHO0)
    st.v += shear_wave_velocity(st.x, st.box, U)
    j = transverse_current(st)
    M = st.mass.sum()
    assert abs(j - 0.5j * U * M) < 1e-12 * U * M
    # synthetic decays: rate s = 0.08, noise sigma = 0.01 correlated at the same rate
    rng = np.random.default_rng(11)
    s, sigma, n_real = 0.08, 0.01, 4000
    t = np.arange(0.0, 21.0, 0.2)
    a = np.exp(-s * np.diff(t))[0]
    noise = np.empty((n_real, t.size))
    noise[:, 0] = sigma * rng.standard_normal(n_real)
    for q in range(1, t.size):
        noise[:, q] = a * noise[:, q - 1] + sigma * math.sqrt(1 - a * a) * rng.standard_normal(n_real)
    C = np.exp(-s * t) + noise
    rates = np.array([fit_decay_rate(t, c, t_min=T_MIN, c_min=C_MIN)[0] for c in C])
    predicted = decay_fit_error(t, np.exp(-s * t), sigma, s, t_min=T_MIN, c_min=C_MIN)
    # the bias of the log fit is second order in the noise: |mean - s| << sigma_s
    assert abs(rates.mean() - s) < 0.2 * predicted
    # the linearised error matches the scatter; the scatter's own relative error is
    # 1/sqrt(2 n_real) ~ 1%, the linearisation adds O(sigma/C) ~ 5%
    print(f"fit scatter {rates.std():.5f}, predicted {predicted:.5f}, bias {rates.mean() - s:.2e}")
    assert abs(rates.std() / predicted - 1.0) < 0.1
