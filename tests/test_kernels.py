"""Kernels (docs/model.md): normalisation, derivative, positivity of F = -W'/r, support, bad input."""
import math

import numpy as np
import pytest
from scipy.integrate import quad

import sdpd
from sdpd.physics.kernels import KERNELS

ALL = sorted(KERNELS)  # lucy, cubic, quintic, wendland_c2/c4/c6
DIMS = (2, 3)


def _breaks(k):
    """Radii where the piecewise splines change polynomial (s = r/h = 1, 2), plus rc."""
    return [b * k.h for b in (1.0, 2.0) if b * k.h < k.rc]


@pytest.mark.parametrize("dim", DIMS)
@pytest.mark.parametrize("name", ALL)
@pytest.mark.parametrize("rc", [1.0, 2.7])
def test_normalised(name, dim, rc):
    """int W(|r|) d^D r = 1 (docs/model.md): 2 pi int r W dr in 2D, 4 pi int r^2 W dr in 3D."""
    k = KERNELS[name](rc=rc, dim=dim)
    surf = 2 * math.pi if dim == 2 else 4 * math.pi
    val, err = quad(lambda r: surf * r ** (dim - 1) * float(k.W(r)), 0.0, rc,
                    points=_breaks(k) or None, epsabs=1e-13, epsrel=1e-13, limit=200)
    # the spec's constants were checked to < 1e-10 by quadrature (docs/model.md, Sec. 16 item 1)
    assert abs(val - 1.0) < 1e-10, (name, dim, val)


@pytest.mark.parametrize("dim", DIMS)
@pytest.mark.parametrize("name", ALL)
def test_derivative_matches_finite_differences(name, dim):
    """W'(r) = -r F(r) against a central difference of W; error O(h^2 W''') with h = 1e-5 rc."""
    rc = 1.7
    k = KERNELS[name](rc=rc, dim=dim)
    r = np.linspace(0.013, 0.987, 60) * rc
    r = r[np.min(np.abs(r[:, None] - np.array(_breaks(k) + [rc])[None]), axis=1) > 1e-3]
    h = 1e-5 * rc
    fd = (k.W(r + h) - k.W(r - h)) / (2 * h)
    dW = k.dW(r)
    scale = np.abs(dW).max()
    # truncation ~ h^2 |W'''| / 6 ~ 1e-10 scale, round-off ~ 1e-16 W0 / h ~ 1e-11 scale
    assert np.abs(fd - dW).max() < 1e-7 * scale
    assert np.allclose(dW, -r * k.F(r), rtol=1e-14, atol=0)


@pytest.mark.parametrize("dim", DIMS)
@pytest.mark.parametrize("name", ALL)
def test_F_positive_finite_and_compact(name, dim):
    """F(r) >= 0 on [0, rc) (docs/model.md: required), F(0) finite, W = F = 0 for r >= rc."""
    rc = 2.0
    k = KERNELS[name](rc=rc, dim=dim)
    r = np.linspace(0.0, rc, 20001)[:-1]
    F = k.F(r)
    W = k.W(r)
    assert np.all(np.isfinite(F)) and np.all(F >= 0.0)
    assert np.all(W >= 0.0)
    # W is non-increasing (W' = -r F <= 0)
    assert np.all(np.diff(W) <= 1e-15 * W[0])
    # F(0) is the finite limit of F(r) as r -> 0 (docs/model.md)
    F0 = float(k.F(0.0))
    assert math.isfinite(F0) and F0 > 0
    assert abs(float(k.F(1e-7 * rc)) - F0) < 1e-5 * F0
    # W(0) is the self term of the density
    assert k.W0 == pytest.approx(float(k.W(0.0)), rel=1e-15) and k.W0 > 0
    # compact support: zero at and beyond rc, continuous at rc
    out = np.array([rc, rc * (1 + 1e-12), 1.3 * rc, 10 * rc])
    assert np.all(k.W(out) == 0.0) and np.all(k.F(out) == 0.0)
    assert float(k.W(rc * (1 - 1e-6))) < 1e-12 * k.W0


@pytest.mark.parametrize("dim", DIMS)
@pytest.mark.parametrize("name", ALL)
def test_compiled_shapes_agree_with_vectorised_methods(name, dim):
    """The numba shapes the engine inlines give W and F (W = w_norm shape_w(r/h) etc.)."""
    k = KERNELS[name](rc=1.3, dim=dim)
    for r in (0.0, 0.1, 0.4, 0.77, 1.2):
        u = r * k.inv_h
        assert k.w_norm * k.shape_w(u) == pytest.approx(float(k.W(r)), rel=1e-14, abs=1e-300)
        assert k.f_norm * k.shape_f(u) == pytest.approx(float(k.F(r)), rel=1e-14, abs=1e-300)


def test_closed_forms_of_spec():
    """Spot values from the closed forms in docs/model.md (LAMMPS constants 315/(4 pi), 60/pi)."""
    rc, r = 2.0, 0.8
    q = r / rc
    k3 = sdpd.LucyKernel(rc=rc, dim=3)
    assert float(k3.F(r)) == pytest.approx(315 / (4 * math.pi * rc ** 5) * (1 - q) ** 2, rel=1e-14)
    assert float(k3.W(r)) == pytest.approx(105 / (16 * math.pi * rc ** 3) * (1 + 3 * q) * (1 - q) ** 3,
                                           rel=1e-14)
    k2 = sdpd.LucyKernel(rc=rc, dim=2)
    assert float(k2.F(r)) == pytest.approx(60 / (math.pi * rc ** 4) * (1 - q) ** 2, rel=1e-14)
    w2 = sdpd.WendlandC2Kernel(rc=rc, dim=3)
    assert float(w2.dW(r)) == pytest.approx(-20 * q * (1 - q) ** 3 * 21 / (2 * math.pi * rc ** 4), rel=1e-14)
    w4 = sdpd.WendlandC4Kernel(rc=rc, dim=2)
    assert float(w4.dW(r)) == pytest.approx(-(9 / math.pi) / rc ** 3 * 56 / 3 * q * (1 + 5 * q) * (1 - q) ** 5,
                                            rel=1e-14)
    w6 = sdpd.WendlandC6Kernel(rc=rc, dim=3)
    assert float(w6.dW(r)) == pytest.approx(
        -(1365 / (64 * math.pi)) / rc ** 4 * 22 * q * (1 + 7 * q + 16 * q * q) * (1 - q) ** 7, rel=1e-14)
    # splines: support 2h (cubic) and 3h (quintic)
    assert sdpd.CubicSplineKernel(rc=rc, dim=3).h == pytest.approx(rc / 2)
    assert sdpd.QuinticSplineKernel(rc=rc, dim=3).h == pytest.approx(rc / 3)
    c3 = sdpd.CubicSplineKernel(rc=rc, dim=3)
    s = r / c3.h
    assert float(c3.W(r)) == pytest.approx((1 - 1.5 * s * s + 0.75 * s ** 3) / (math.pi * c3.h ** 3), rel=1e-14)


@pytest.mark.parametrize("cls", [KERNELS[n] for n in ALL])
@pytest.mark.parametrize("rc", [0.0, -1.0, float("nan"), float("inf")])
def test_bad_rc_raises(cls, rc):
    with pytest.raises(ValueError):
        cls(rc=rc, dim=3)


@pytest.mark.parametrize("cls", [KERNELS[n] for n in ALL])
@pytest.mark.parametrize("dim", [0, 1, 4])
def test_bad_dim_raises(cls, dim):
    with pytest.raises(ValueError):
        cls(rc=1.0, dim=dim)


@pytest.mark.parametrize("name", ALL)
def test_positive_definite_dims_agree_with_the_fourier_transform(name):
    """Kernel.positive_definite_dims against min_k W^(k)/W^(0) by quadrature: the Wendland
    functions are non-negative to the quadrature's accuracy (|min| < 1e-6 of W^(0)), Lucy's kernel
    and the B-splines have negative lobes in 2D and 3D (at least 1e-5 of W^(0))."""
    from sdpd.experiments.pairing import fourier_minimum
    for dim in (2, 3):
        m = fourier_minimum(name, dim)
        if dim in KERNELS[name].positive_definite_dims:
            assert m > -1e-6, (name, dim, m)
        else:
            assert m < -1e-5, (name, dim, m)
