"""Set-up helpers and the time-step helper (docs/model.md)."""
import math
import warnings

import numpy as np
import pytest

import sdpd
from sdpd.analysis.observables import kinetic_temperature
from sdpd.integrators.timestep import TimeStepWarning, check_timestep, timestep_limits

SITES = {"square": 1, "hexagonal": 2, "sc": 1, "fcc": 4}
DIM = {"square": 2, "hexagonal": 2, "sc": 3, "fcc": 3}
# nearest-neighbour distance / Delta at number density 1/Delta^D
NN = {"square": 1.0, "hexagonal": math.sqrt(2 / math.sqrt(3)), "sc": 1.0, "fcc": 4 ** (1 / 3) / math.sqrt(2)}


def _min_image_dists(box, x):
    i, j = np.triu_indices(len(x), 1)
    d = box.minimum_image(x[i] - x[j])
    return np.sqrt((d * d).sum(1))


@pytest.mark.parametrize("kind", sorted(SITES))
@pytest.mark.parametrize("n,spacing", [(4, 1.0), ((3, 5, 4), 0.7)])
def test_lattice_count_density_and_spacing(kind, n, spacing):
    D = DIM[kind]
    cells = (n,) * D if np.isscalar(n) else n[:D]
    x, box = sdpd.lattice(kind, cells, spacing)
    N = SITES[kind] * int(np.prod(cells))
    assert x.shape == (N, D) and box.dim == D
    assert N / box.volume == pytest.approx(spacing ** -D, rel=1e-12)  # number density 1/Delta^D
    xw = np.zeros((N, 3))
    xw[:, :D] = x
    assert np.all(xw[:, :D] >= 0) and np.all(xw[:, :D] < box.L[:D])  # inside the box
    dist = _min_image_dists(box, xw)
    # all sites distinct; the closest pair is the lattice's nearest-neighbour distance (periodic too)
    assert dist.min() == pytest.approx(NN[kind] * spacing, rel=1e-12)
    st = sdpd.State(box, x)
    assert st.spacing == pytest.approx(spacing, rel=1e-12)


@pytest.mark.parametrize("kind", sorted(SITES))
def test_fluid_state_mass_and_temperature(kind):
    D = DIM[kind]
    st = sdpd.fluid_state(kind, 4, spacing=0.5, rho0=2.0, kT=0.3, seed=9)
    assert np.allclose(st.mass, 2.0 * 0.5 ** D)  # m = rho0 Delta^D
    assert st.mass.sum() / st.box.volume == pytest.approx(2.0, rel=1e-12)
    assert kinetic_temperature(st) == pytest.approx(0.3, rel=1e-12)
    assert np.abs(st.momentum()).max() < 1e-14 * np.sum(st.mass * np.abs(st.v).sum(1))
    assert np.all(st.v[:, D:] == 0) and np.all(st.x[:, D:] == 0)
    assert np.array_equal(np.sort(st.id), np.arange(st.N))


@pytest.mark.parametrize("dim", [2, 3])
def test_maxwell_boltzmann_zero_momentum_exact_temperature(dim):
    rng = np.random.default_rng(0)
    m = rng.uniform(0.5, 2.0, 3000)
    v = sdpd.maxwell_boltzmann(m, 0.7, dim, seed=4)
    p = (m[:, None] * v).sum(0)
    assert np.abs(p).max() < 1e-13 * np.sum(m * np.linalg.norm(v, axis=1))
    # exact T_kin = sum m v^2 / (D (N - 1)) (docs/model.md estimator, total momentum removed)
    assert np.sum(m[:, None] * v ** 2) / (dim * (len(m) - 1)) == pytest.approx(0.7, rel=1e-12)
    assert np.all(v[:, dim:] == 0)
    # equipartition per particle: <m v_a^2> = kT, within the standard error sqrt(2/n) kT
    mv2 = (m[:, None] * v[:, :dim] ** 2).ravel()
    assert abs(mv2.mean() - 0.7) < 5 * math.sqrt(2 / mv2.size) * 0.7
    # velocities are Gaussian with variance kT/m: the scaled components have kurtosis 3
    z = (v[:, :dim] * np.sqrt(m / 0.7)[:, None]).ravel()
    assert abs(np.mean(z ** 4) - 3.0) < 5 * math.sqrt(96 / z.size)
    # same seed, same velocities; kT = 0 gives zeros
    assert np.array_equal(v, sdpd.maxwell_boltzmann(m, 0.7, dim, seed=4))
    assert not np.array_equal(v, sdpd.maxwell_boltzmann(m, 0.7, dim, seed=5))
    assert np.all(sdpd.maxwell_boltzmann(m, 0.0, dim, seed=4) == 0)


@pytest.mark.parametrize("bad", [
    dict(kind="bcc", n=3), dict(kind="sc", n=0), dict(kind="square", n=(3, 3, 3)),
    dict(kind="fcc", n=2, spacing=0.0), dict(kind="hexagonal", n=2, spacing=-1.0),
])
def test_lattice_bad_input_raises(bad):
    with pytest.raises(ValueError):
        sdpd.lattice(**bad)


# ----------------------------------------------------------------------------- time step (docs/model.md)
def _model(eta=1.0, c0=10.0, dim=3):
    return sdpd.IsothermalSDPD(sdpd.LucyKernel(rc=3.0, dim=dim), sdpd.TaitEOS(rho0=1.0, c0=c0), eta=eta, kT=0.01)


def test_timestep_limits_formulas():
    """acoustic 0.25 Delta/(c + |v|max), viscous 0.125 Delta^2/nu, force 0.25 sqrt(Delta/|a|max),
    with Delta the particle spacing, not rc (docs/model.md)."""
    st = sdpd.fluid_state("sc", 7, spacing=0.8, rho0=1.5, kT=0.0)
    st.v[5] = [0.3, -0.4, 1.2]  # |v|max = 1.3
    model = sdpd.IsothermalSDPD(sdpd.LucyKernel(rc=2.4, dim=3), sdpd.TaitEOS(rho0=1.5, c0=10.0), eta=30.0,
                                kT=0.0)
    f = np.zeros((st.N, 3))
    f[2] = [0.0, 300.0, 400.0]  # |a| = 500 / m
    lim = timestep_limits(model, st, f)
    m = 1.5 * 0.8 ** 3
    assert lim["acoustic"] == pytest.approx(0.25 * 0.8 / (10.0 + 1.3), rel=1e-12)
    assert lim["viscous"] == pytest.approx(0.125 * 0.8 ** 2 / (30.0 / 1.5), rel=1e-12)
    assert lim["force"] == pytest.approx(0.25 * math.sqrt(0.8 / (500.0 / m)), rel=1e-12)
    assert lim["limit"] == min(lim["acoustic"], lim["viscous"], lim["force"])
    # no forces: no force limit; eta = 0: no viscous limit
    assert timestep_limits(model, st)["force"] == math.inf
    assert timestep_limits(_model(eta=0.0), st)["viscous"] == math.inf


def test_viscous_limit_with_bulk_viscosity_and_the_pair_friction_limit():
    """The ER pair friction's largest eigenvalue is c F/d^2, c = a + b = (D+2)(D-1) eta/D + (D+1) zeta:
    the viscous limit falls by c/c(zeta = 0), 3 in 3D at zeta = 5 eta/3 and 4 in 2D at zeta = 2 eta
    (a = 0).  The pair-friction limit is mu n^2/(c F_max), mu = m/2, F_max = F(0) = 1260/(16 pi h^5)
    for Lucy in 3D; with a small support (Wendland C4, rc = 2 Delta, 2D) it is the tightest."""
    st = sdpd.fluid_state("sc", 7, spacing=1.0, rho0=1.0, kT=0.0)
    kern, eos = sdpd.LucyKernel(rc=3.0, dim=3), sdpd.TaitEOS(rho0=1.0, c0=10.0)
    base = sdpd.IsothermalSDPD(kern, eos, eta=1.0, kT=0.0).timestep_limits(st)
    bulk = sdpd.IsothermalSDPD(kern, eos, eta=1.0, zeta=5.0 / 3.0, kT=0.0).timestep_limits(st)
    assert base["viscous"] == pytest.approx(0.125, rel=1e-12)
    assert bulk["viscous"] == pytest.approx(0.125 / 3.0, rel=1e-12)
    assert base["friction"] == pytest.approx(0.5 / ((10.0 / 3.0) * 1260.0 / (16.0 * math.pi * 3.0 ** 5)), rel=1e-9)
    st2 = sdpd.fluid_state("square", 10, spacing=1.0, rho0=1.0, kT=0.0)
    k2 = sdpd.LucyKernel(rc=3.0, dim=2)
    v0 = sdpd.IsothermalSDPD(k2, eos, eta=1.0, kT=0.0).timestep_limits(st2)["viscous"]
    v2 = sdpd.IsothermalSDPD(k2, eos, eta=1.0, zeta=2.0, kT=0.0).timestep_limits(st2)["viscous"]
    assert v2 == pytest.approx(v0 / 4.0, rel=1e-12)
    small = sdpd.IsothermalSDPD(sdpd.WendlandC4Kernel(rc=2.0, dim=2), eos, eta=5.0, kT=0.0).timestep_limits(st2)
    assert small["limit"] == small["friction"] < small["viscous"]
    with pytest.raises(sdpd.TimeStepError, match="friction limit"):
        sdpd.Simulation(st2.copy(), sdpd.IsothermalSDPD(sdpd.WendlandC4Kernel(rc=2.0, dim=2), eos, eta=5.0, kT=0.0),
                        sdpd.VelocityVerlet(dt=0.5 * (small["friction"] + small["viscous"])))


def test_check_timestep_policies():
    lim = {"acoustic": 0.02, "viscous": 0.1, "force": math.inf, "limit": 0.02}
    check_timestep(0.02, lim, "refuse")  # at the limit: fine
    with pytest.raises(sdpd.TimeStepError, match="acoustic"):
        check_timestep(0.03, lim, "refuse")
    with pytest.warns(TimeStepWarning, match="acoustic"):
        check_timestep(0.03, lim, "warn")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_timestep(0.03, lim, "ignore")
        check_timestep(0.01, lim, "warn")
    with pytest.raises(ValueError):
        check_timestep(0.01, lim, "sometimes")


def test_simulation_refuses_or_warns_on_a_large_dt():
    """The LAMMPS example deck's case: c0 = 10, Delta = 1, dt = 0.05 is above 0.25 Delta/c0 = 0.025."""
    st = sdpd.fluid_state("sc", 7, spacing=1.0, rho0=1.0, kT=0.01, seed=1)
    with pytest.raises(sdpd.TimeStepError):
        sdpd.Simulation(st.copy(), _model(), sdpd.VelocityVerlet(dt=0.05), seed=1)
    with pytest.warns(TimeStepWarning):
        sdpd.Simulation(st.copy(), _model(), sdpd.VelocityVerlet(dt=0.05), seed=1, dt_policy="warn")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sdpd.Simulation(st.copy(), _model(), sdpd.VelocityVerlet(dt=0.01), seed=1)
