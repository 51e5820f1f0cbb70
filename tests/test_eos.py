"""Equations of state (docs/model.md): Tait slope, free energy Psi with -dPsi/dV = P(m/V), CustomEOS."""
import math

import numpy as np
import pytest

import sdpd
from sdpd.physics.eos import CustomEOS, IdealGasEOS, LinearEOS, TaitEOS


def _central(f, x, h):
    return (f(x + h) - f(x - h)) / (2 * h)


@pytest.mark.parametrize("rho0,c0,gamma,pb", [(1.0, 10.0, 7.0, 0.0), (2.5, 3.0, 4.0, 0.7)])
def test_tait_slope_and_values(rho0, c0, gamma, pb):
    """P = B[(rho/rho0)^gamma - 1] + P_b, B = rho0 c0^2/gamma, so dP/drho(rho0) = c0^2 (docs/model.md)."""
    e = TaitEOS(rho0=rho0, c0=c0, gamma=gamma, background_pressure=pb)
    assert e.B == pytest.approx(rho0 * c0 ** 2 / gamma, rel=1e-15)
    assert e.pressure(rho0) == pytest.approx(pb, abs=1e-13 * e.B)
    h = 1e-5 * rho0
    slope = (e.pressure(rho0 + h) - e.pressure(rho0 - h)) / (2 * h)
    # central difference error h^2 P'''/6 = h^2 c0^2 (gamma-1)(gamma-2)/(6 rho0^2) ~ 1e-10 c0^2
    assert slope == pytest.approx(c0 ** 2, rel=1e-8)
    assert e.sound_speed() == pytest.approx(c0, rel=1e-14)
    rho = np.array([0.8, 1.0, 1.3]) * rho0
    expect = rho0 * c0 ** 2 / gamma * ((rho / rho0) ** gamma - 1) + pb
    assert np.allclose(e.pressure(rho), expect, rtol=1e-13, atol=1e-13 * e.B)
    # scalar and array paths agree; the out= path writes in place
    out = np.empty(3)
    r = e.pressure(rho, out=out)
    assert r is out and np.allclose(out, expect, rtol=1e-13, atol=1e-13 * e.B)
    assert e.pressure(float(rho[2])) == pytest.approx(expect[2], rel=1e-13)


EOSES = [
    TaitEOS(rho0=1.0, c0=10.0, gamma=7.0),
    TaitEOS(rho0=1.3, c0=4.0, gamma=5.0, background_pressure=2.0),
    LinearEOS(rho0=1.0, c=10.0),
    LinearEOS(rho0=0.7, c=3.0, background_pressure=1.5),
    IdealGasEOS(kT0=0.5, molecular_mass=0.1, rho0=1.0),
]


@pytest.mark.parametrize("eos", EOSES, ids=repr)
@pytest.mark.parametrize("m", [1.0, 0.37])
def test_free_energy_derivative_is_minus_pressure(eos, m):
    """-dPsi/dV = P(m/V) (docs/model.md), by central differences at several volumes."""
    V0 = m / eos.rho0
    for V in V0 * np.array([0.8, 0.95, 1.0, 1.1, 1.4]):
        h = 1e-5 * V
        dPsi = _central(lambda u: float(eos.free_energy(u, m)), V, h)
        P = float(eos.pressure(m / V))
        scale = abs(P) + eos.sound_speed() ** 2 * eos.rho0 * 1e-3
        # O(h^2) truncation ~ 1e-10 relative; round-off ~ 1e-16 |Psi| / h
        assert -dPsi == pytest.approx(P, abs=1e-6 * scale), (V, -dPsi, P)


@pytest.mark.parametrize("eos", EOSES, ids=repr)
def test_free_energy_vectorised(eos):
    V = np.array([0.9, 1.0, 1.2])
    psi = eos.free_energy(V, 1.0)
    assert np.shape(psi) == (3,)
    assert np.allclose(psi, [float(eos.free_energy(v, 1.0)) for v in V], rtol=1e-14)


def _user_pressure(rho):
    return 3.0 * (rho - 1.0) + 0.25 * (rho - 1.0) ** 3 + 0.1


def test_custom_eos_equals_python_function():
    """CustomEOS compiles the user's P(rho); its values are the Python function's (docs/model.md)."""
    e = CustomEOS(_user_pressure, rho0=1.0)
    rho = np.linspace(0.5, 1.7, 37)
    expect = np.array([_user_pressure(float(x)) for x in rho])
    assert np.allclose(e.pressure(rho), expect, rtol=1e-14, atol=1e-15)
    assert e.pressure(1.2) == pytest.approx(_user_pressure(1.2), rel=1e-14)
    out = np.empty_like(rho)
    e.pressure(rho, out=out)
    assert np.allclose(out, expect, rtol=1e-14, atol=1e-15)
    # the numerical sound speed and free energy of the base class follow P
    assert e.sound_speed() == pytest.approx(math.sqrt(3.0), rel=1e-6)
    m = 1.0
    V = 0.9
    # the base class's numerical Psi returns a length-1 array for a scalar V
    dPsi = _central(lambda u: float(np.ravel(e.free_energy(u, m))[0]), V, 1e-4)
    assert -dPsi == pytest.approx(_user_pressure(m / V), rel=1e-6)


def test_custom_eos_in_a_simulation_matches_its_pressure():
    """The engine uses the compiled user law: sim.thermo's mean EOS pressure equals P(m d_i)."""
    st = sdpd.fluid_state("square", 8, spacing=1.0, rho0=1.0, kT=0.0)
    e = CustomEOS(_user_pressure, rho0=1.0)
    model = sdpd.IsothermalSDPD(sdpd.LucyKernel(rc=2.5, dim=2), e, eta=0.0, kT=0.0)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(dt=0.01), seed=1)
    rho = st.mass * sim.density
    assert sim.thermo()["P_eos_mean"] == pytest.approx(np.mean([_user_pressure(x) for x in rho]), rel=1e-13)


@pytest.mark.filterwarnings("ignore:divide by zero")
@pytest.mark.parametrize("make", [
    lambda: TaitEOS(rho0=0.0),
    lambda: TaitEOS(rho0=-1.0),
    lambda: TaitEOS(c0=0.0),
    lambda: TaitEOS(c0=float("nan")),
    lambda: TaitEOS(gamma=0.0),
    lambda: TaitEOS(gamma=1.0),
    lambda: TaitEOS(background_pressure=float("inf")),
    lambda: LinearEOS(rho0=0.0),
    lambda: LinearEOS(c=-2.0),
    lambda: LinearEOS(background_pressure=float("nan")),
    lambda: IdealGasEOS(kT0=0.0),
    lambda: IdealGasEOS(molecular_mass=-1.0),
    lambda: IdealGasEOS(rho0=float("inf")),
    lambda: CustomEOS(_user_pressure, rho0=0.0),
    lambda: CustomEOS(lambda rho: math.log(rho - 1.0), rho0=1.0),  # P(rho0) = log 0: not finite
])
def test_bad_parameters_raise(make):
    with pytest.raises(ValueError):
        make()


def test_custom_eos_bad_function_raises():
    with pytest.raises(TypeError):
        CustomEOS(3.0)
    with pytest.raises(TypeError):
        CustomEOS(lambda rho: {"not": rho})  # numba cannot compile it to float64(float64)


def _eos_id(eos):
    """A test id that is the same in every process (no object addresses: pytest-xdist)."""
    text = repr(eos)
    return type(eos).__name__ if " at 0x" in text else text


@pytest.mark.parametrize("eos", EOSES + [CustomEOS(_user_pressure)], ids=_eos_id)
def test_scalar_in_scalar_out(eos):
    """P(scalar) is a scalar, P(array) has the array's shape."""
    assert np.ndim(eos.pressure(1.1)) == 0
    assert np.ndim(eos.pressure(np.float64(1.1))) == 0
    assert np.shape(eos.pressure(np.ones((4,)))) == (4,)
