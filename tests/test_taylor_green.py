"""Deterministic limit (k_B T = 0): decay of a 2D Taylor-Green vortex (docs/model.md).

u = U sin(kx) cos(ky), v = -U cos(kx) sin(ky) on a periodic square of side L decays as
U(t) = U exp(-2 nu k^2 t).  We run two resolutions at fixed physical parameters and fixed
rc/Delta = 3, fit the decay rate s of the mode amplitude and compare with s0 = 2 nu k^2.

Where the error comes from (and why the bounds below are what they are)
-----------------------------------------------------------------------
At t = 0 the particles sit on a square lattice and the velocity field is a sum of plane waves
with |k_vec|^2 = 2 k^2.  The SDPD friction (2D: a = 2 eta, b = 0, docs/model.md) then decays
the mode at exactly the discrete rate

    s_lat = (a/m) < sum_j F_ij/(d_i d_j) (1 - cos(k_vec . r_ij)) >_i

(:func:`sdpd.analysis.measurements.linear_friction_rate`).  s_lat/s0 - 1 has two parts:
  * kernel mollification, -O((|k| rc)^2): it vanishes as Delta -> 0 at fixed rc/Delta;
  * the density-summation offset: on a lattice d_i Delta^2 = 1.0029 (Lucy, rc = 3 Delta), so the
    1/(d_i d_j) factor lowers the friction by 0.58% at every resolution (a floor at fixed
    rc/Delta; it disappears only if rc/Delta grows too).
For n = 32 and 64 cells per side s_lat/s0 = 0.9798 and 0.9912; the measured rates agree with
s_lat to <= 0.25%.  The remaining differences are the lattice deformation during the run, the
velocity-Verlet error O(s dt) ~ 1e-3, and the spurious shear rigidity of an SPH lattice under
its positive lattice pressure P_lat = (d Delta^2 - 1) rho0 c0^2 ~ 0.003 rho0 c0^2: the lattice
is a weak solid (modulus G ~ 1e-2 P_lat, measured from the static force of a sinusoidal shear
displacement), which makes the vortex visco-elastic.  G grows as c0^2 and does not shrink with
Delta, so c0 must keep G << rho0 nu^2 k^2: measured at n = 32, s/s0 = 0.853 (c0 = 10), 0.977
(c0 = 2), 0.981 (c0 = 1), 0.9818 (c0 = 0.5), 0.9820 (c0 = 0.25).  Hence c0 = 0.5 here: Mach
number U/c0 = 2e-3 and Reynolds number U L/nu = 0.02, so compressibility and advection are
negligible (the mode is divergence-free and excites no sound at this amplitude).
"""
import math

import pytest

import sdpd
from sdpd.analysis.measurements import (Recorder, fit_decay_rate, linear_friction_rate, taylor_green_amplitude,
                           taylor_green_velocity, wavenumber)

L = 1.0
RHO0 = 1.0
ETA = 0.05          # nu = eta / rho0 = 0.05
C0 = 0.5
U = 1e-3


def run_taylor_green(n):
    """Run the vortex on an n x n square lattice until A = A0/e; return (s/s0, s_lat/s0)."""
    delta = L / n
    st = sdpd.fluid_state("square", n, spacing=delta, rho0=RHO0, kT=0.0)
    st.v[:] = taylor_green_velocity(st.x, st.box, U)
    kernel = sdpd.LucyKernel(rc=3.0 * delta, dim=2)
    model = sdpd.IsothermalSDPD(kernel, sdpd.TaitEOS(rho0=RHO0, c0=C0), eta=ETA, kT=0.0)
    nu = ETA / RHO0
    # half the viscous limit 0.125 Delta^2/nu (docs/model.md); the acoustic one is 5x larger
    dt = 0.5 * 0.125 * delta ** 2 / nu
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(dt=dt), seed=1)
    k = wavenumber(st.box)
    s0 = 2.0 * nu * k * k
    s_lat = linear_friction_rate(st, kernel.F, kernel.rc, (k, k), (1.0, -1.0), model.a, model.b,
                                 particle_factor=1.0 / sim.density)
    nsteps = int(math.ceil(1.0 / (s0 * dt)))
    rec = Recorder(max(1, nsteps // 40), t=lambda s: s.time, A=lambda s: taylor_green_amplitude(s.state))
    sim.loggers.append(rec)
    sim.run(nsteps)
    t, A = rec.array("t"), rec.array("A")
    s, _, _ = fit_decay_rate(t, A / A[0])
    return s / s0, s_lat / s0


@pytest.fixture(scope="module")
def tg_results():
    return {n: run_taylor_green(n) for n in (32, 64)}


def test_taylor_green_decay_converges(tg_results):
    err = {n: abs(r - 1.0) for n, (r, _) in tg_results.items()}
    print({n: (round(r, 5), round(p, 5)) for n, (r, p) in tg_results.items()})
    # the error shrinks with resolution (measured 1.8% -> 0.85%)
    assert err[64] < err[32]
    # bound at the fine resolution: the discrete-operator error 1 - s_lat/s0 (0.88%, computed by
    # the lattice sum above, mollification + density-summation offset) plus 0.3% for the effects
    # the lattice sum does not contain (deformation, time step, residual lattice rigidity),
    # which measure <= 0.25% here
    bound = (1.0 - tg_results[64][1]) + 0.003
    assert err[64] < bound, f"Taylor-Green rate error {err[64]:.4f} exceeds {bound:.4f}"


@pytest.mark.parametrize("n", [32, 64])
def test_taylor_green_matches_discrete_operator(tg_results, n):
    # the measured rate equals the rate of the discrete SDPD friction on the initial lattice to
    # 0.5%: tests the viscous force (coefficient a = 2 eta in 2D, the 1/(d_i d_j) weights and F)
    # independently of the continuum limit; 0.5% = the 0.3% allowance above with margin for the
    # coarser grid, where the lattice deformation relative to rc is larger
    r, r_lat = tg_results[n]
    assert abs(r / r_lat - 1.0) < 0.005, (r, r_lat)
