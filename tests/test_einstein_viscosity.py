"""Einstein's viscosity of a dilute suspension under Lees-Edwards shear (docs/colloids.md,
"Suspensions in shear"; the set-up of benchmarks/einstein_viscosity.py): a free disc a = 4 in a
periodic square box, the central form (Lucy rc = 3, Tait c0 = 10, eta = 1.25, dt = 0.02,
gamma-dot = 0.02, kT = 0), from a lattice aged at rest by thermal noise, against the same box
without the disc from the same particles."""
import math

import numpy as np
import pytest

import sdpd
from sdpd.boundaries.bodies import RigidSpheres
from sdpd.boundaries.lees_edwards import shear_stress

ETA, GDOT, DT, A = 1.25, 0.02, 0.02, 4.0


def _aged_fluid(n):
    """The square lattice aged at rest by noise (kT = 0.01, t = 100), velocities dropped."""
    st = sdpd.fluid_state("square", n, spacing=1.0, rho0=1.0, kT=0.01, seed=1)
    model = sdpd.CentralSDPD(sdpd.LucyKernel(rc=3.0, dim=2), sdpd.TaitEOS(1.0, 10.0), ETA, 0.01)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(dt=DT), seed=1)
    sim.run(int(round(100.0 / DT)))
    return sim.state.copy()


def _eta_per_strain_unit(state, body, units, samples=25):
    """-Pi_yx/gamma-dot averaged over each strain unit of a sheared run from ``state``."""
    st = state.copy()
    L = st.box.L[0]
    st.v[:] = 0.0
    kernel, eos = sdpd.LucyKernel(rc=3.0, dim=2), sdpd.TaitEOS(1.0, 10.0)
    bodies = None
    if body:
        c = [0.5 * L + 0.25, 0.5 * L + 0.25]
        bodies = RigidSpheres(st.box, [c], A, velocities=[[GDOT * (c[1] - 0.5 * L), 0.0]],
                              angular_velocities=[[0.0, 0.0, -0.5 * GDOT]])
        st = bodies.carve(st)
        model = sdpd.WallCentralSDPD(kernel, eos, ETA, 0.0, bodies)
    else:
        model = sdpd.CentralSDPD(kernel, eos, ETA, 0.0)
    fl = st.type == 0
    st.v[fl, 0] = GDOT * (st.x[fl, 1] - 0.5 * L)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(dt=DT), seed=1, lees_edwards=sdpd.LeesEdwards(GDOT))
    if body:
        bodies.attach(sim)
    every = int(round(1.0 / (GDOT * DT))) // samples
    eta = []
    for _ in range(units * samples):
        sim.run(every)
        eta.append(shear_stress(sim, GDOT) / GDOT)
    return np.array(eta).reshape(units, samples).mean(1), bodies


def _intrinsic_viscosity(n, units):
    """((eta_r - 1)/phi with phi = pi a^2 / L^2, its standard error, omega_z / (-gamma-dot/2)):
    the first strain unit (start-up) dropped, eta_r the ratio of the means, the error from the
    scatter of the per-unit ratios."""
    state = _aged_fluid(n)
    susp, bodies = _eta_per_strain_unit(state, True, units)
    fluid, _ = _eta_per_strain_unit(state, False, units)
    phi = math.pi * A * A / n ** 2
    ratios = susp[1:] / fluid[1:]
    eta_r = susp[1:].mean() / fluid[1:].mean()
    err = ratios.std(ddof=1) / math.sqrt(len(ratios)) / phi
    return (eta_r - 1) / phi, err, float(bodies.angular_velocity()[0, 2]) / (-0.5 * GDOT)


def test_disc_raises_the_viscosity_by_einstein_2d_coefficient():
    """L = 24 (phi = 0.087), strain 1 to 3: (eta_r - 1)/phi against the 2D Einstein coefficient 2
    (Brady 1984).  Measured 1.98 (strain 1 to 5: the per-unit ratios scatter by 0.031, a
    standard error of 0.18 in [eta] over two units); the bound 0.75 is about three of those
    errors plus the O(phi^2) term of a periodic array at this phi (the three-box fit of the
    benchmark)."""
    intrinsic, err, spin = _intrinsic_viscosity(24, 3)
    assert abs(intrinsic - 2.0) < 0.75, (intrinsic, err)
    assert abs(spin - 1) < 0.1, spin


@pytest.mark.slow
@pytest.mark.parametrize("n", [24, 32, 48])
def test_disc_einstein_coefficient_three_boxes(n):
    """Strain 1 to 5 in each of the benchmark's three boxes (phi = 0.087, 0.049, 0.022):
    (eta_r - 1)/phi within 3 standard errors (per-unit scatter) plus 0.2 of 2."""
    intrinsic, err, _ = _intrinsic_viscosity(n, 5)
    assert abs(intrinsic - 2.0) < 3 * err + 0.2, (intrinsic, err)
