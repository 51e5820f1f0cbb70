"""Smoothing kernels W(r; r_c) and their positive kernel functions F(r) = -W'(r)/r.

docs/model.md  Every kernel is parameterised by its support radius ``rc`` (W = 0 for
r >= rc) and normalised in D = 2 or 3 dimensions, ``\\int W(|r|) d^D r = 1``.  Internally a
kernel is a shape written in a scaled variable u = r / h, with h = rc for Lucy and the
Wendland family, h = rc/2 for the cubic (M4) spline and h = rc/3 for the quintic (M6) spline:

    W(r) = w_norm * shape_w(u),       w_norm = N_D / h^D
    F(r) = -W'(r)/r = f_norm * shape_f(u),  f_norm = N_D / h^(D+2),  shape_f(u) = -shape_w'(u)/u

``shape_f`` is written as a polynomial with the 1/u cancelled, so F(0) is finite without a
guard.  The shape functions are compiled numba functions at module level; the pair engine
imports them by name (see :mod:`sdpd.engine.codegen`), which is why each kernel class names
its shape functions rather than holding closures.

Normalisation constants (spec table, checked there by quadrature to 1e-10):

=============== ========= ================ =============== ==================
kernel          h         N_2D             N_3D            shape_w(u)
=============== ========= ================ =============== ==================
Lucy            rc        5/pi             105/(16 pi)     (1+3u)(1-u)^3
cubic M4        rc/2      10/(7 pi)        1/pi            M4 spline, u < 2
quintic M6      rc/3      7/(478 pi)       1/(120 pi)      M6 spline, u < 3
Wendland C2     rc        7/pi             21/(2 pi)       (1-u)^4 (1+4u)
Wendland C4     rc        9/pi             495/(32 pi)     (1-u)^6 (1+6u+35u^2/3)
Wendland C6     rc        78/(7 pi)        1365/(64 pi)    (1-u)^8 (1+8u+25u^2+32u^3)
=============== ========= ================ =============== ==================
"""
from __future__ import annotations

import functools
import math

import numba as nb
import numpy as np

__all__ = [
    "Kernel", "LucyKernel", "CubicSplineKernel", "QuinticSplineKernel",
    "WendlandC2Kernel", "WendlandC4Kernel", "WendlandC6Kernel", "KERNELS",
]

_jit = dict(cache=True, fastmath=False, inline="always")


# ----------------------------------------------------------------------------- shapes
@nb.njit(**_jit)
def lucy_w(u):
    t = max(1.0 - u, 0.0)
    return (1.0 + 3.0 * u) * t * t * t


@nb.njit(**_jit)
def lucy_f(u):
    t = max(1.0 - u, 0.0)
    return 12.0 * t * t


@nb.njit(**_jit)
def cubic_w(u):
    if u < 1.0:
        return 1.0 - 1.5 * u * u + 0.75 * u * u * u
    if u < 2.0:
        t = 2.0 - u
        return 0.25 * t * t * t
    return 0.0


@nb.njit(**_jit)
def cubic_f(u):
    if u < 1.0:
        return 3.0 - 2.25 * u
    if u < 2.0:
        t = 2.0 - u
        return 0.75 * t * t / u
    return 0.0


@nb.njit(**_jit)
def quintic_w(u):
    if u >= 3.0:
        return 0.0
    t3 = 3.0 - u
    w = t3 ** 5
    if u < 2.0:
        t2 = 2.0 - u
        w -= 6.0 * t2 ** 5
        if u < 1.0:
            t1 = 1.0 - u
            w += 15.0 * t1 ** 5
    return w


@nb.njit(**_jit)
def quintic_f(u):
    if u < 1.0:
        # [5(3-u)^4 - 30(2-u)^4 + 75(1-u)^4]/u expanded: the constant term cancels exactly
        return 120.0 - 120.0 * u * u + 50.0 * u * u * u
    if u < 2.0:
        t3 = 3.0 - u
        t2 = 2.0 - u
        return (5.0 * t3 ** 4 - 30.0 * t2 ** 4) / u
    if u < 3.0:
        t3 = 3.0 - u
        return 5.0 * t3 ** 4 / u
    return 0.0


@nb.njit(**_jit)
def wendland2_w(u):
    t = max(1.0 - u, 0.0)
    t2 = t * t
    return t2 * t2 * (1.0 + 4.0 * u)


@nb.njit(**_jit)
def wendland2_f(u):
    t = max(1.0 - u, 0.0)
    return 20.0 * t * t * t


@nb.njit(**_jit)
def wendland4_w(u):
    t = max(1.0 - u, 0.0)
    t2 = t * t
    return t2 * t2 * t2 * (1.0 + 6.0 * u + 35.0 / 3.0 * u * u)


@nb.njit(**_jit)
def wendland4_f(u):
    t = max(1.0 - u, 0.0)
    t2 = t * t
    return 56.0 / 3.0 * (1.0 + 5.0 * u) * t2 * t2 * t


@nb.njit(**_jit)
def wendland6_w(u):
    t = max(1.0 - u, 0.0)
    t2 = t * t
    t4 = t2 * t2
    return t4 * t4 * (1.0 + 8.0 * u + 25.0 * u * u + 32.0 * u * u * u)


@nb.njit(**_jit)
def wendland6_f(u):
    t = max(1.0 - u, 0.0)
    t2 = t * t
    t4 = t2 * t2
    return 22.0 * (1.0 + 7.0 * u + 16.0 * u * u) * t4 * t2 * t


# ----------------------------------------------------------------------------- classes
class Kernel:
    """Base class of a radial SPH kernel with compact support ``rc`` in ``dim`` dimensions.

    Parameters
    ----------
    rc : float
        Support radius [length]; W(r) = 0 for r >= rc.
    dim : int
        Spatial dimension, 2 or 3.

    Subclasses set ``name``, ``h_over_rc``, ``norm`` = {2: N_2D, 3: N_3D}, the names of
    the numba shape functions in this module (``shape_w_name``, ``shape_f_name``) and
    ``positive_definite_dims``: the dimensions in which the kernel's Fourier transform is
    non-negative.  A kernel-summed-density SPH liquid is stable against pairing only there
    (Dehnen & Aly 2012, MNRAS 425, 1068): the Wendland functions are positive definite in the
    dimension they are built for and below (Wendland 1995); Lucy's kernel is Wendland's C2
    function for one dimension, and the B-splines' radial forms have negative lobes in 2D and
    3D (checked by quadrature in tests/test_kernels.py).
    """

    name: str = "kernel"
    positive_definite_dims: tuple = ()
    h_over_rc: float = 1.0
    norm: dict = {}
    shape_w_name: str = ""
    shape_f_name: str = ""

    def __init__(self, rc: float, dim: int = 3):
        rc = float(rc)
        if not (math.isfinite(rc) and rc > 0.0):
            raise ValueError(f"{type(self).__name__}: rc must be a positive finite length, got {rc!r}")
        if dim not in self.norm:
            raise ValueError(f"{type(self).__name__}: dim must be one of {sorted(self.norm)}, got {dim!r}")
        self.rc = rc
        self.dim = int(dim)
        self.h = rc * self.h_over_rc
        self.inv_h = 1.0 / self.h
        self.w_norm = self.norm[dim] / self.h ** dim
        self.f_norm = self.norm[dim] / self.h ** (dim + 2)

    # compiled scalar shapes (numba dispatchers)
    @property
    def shape_w(self):
        return globals()[self.shape_w_name]

    @property
    def shape_f(self):
        return globals()[self.shape_f_name]

    def W(self, r):
        """Kernel value W(r) [1/length^D], vectorised over numpy arrays."""
        r = np.asarray(r, dtype=np.float64)
        sw = self.shape_w
        out = np.array([sw(x) for x in (r.ravel() * self.inv_h)]).reshape(r.shape)
        return self.w_norm * np.where(r < self.rc, out, 0.0)

    def F(self, r):
        """Positive kernel function F(r) = -W'(r)/r >= 0 [1/length^(D+2)], vectorised."""
        r = np.asarray(r, dtype=np.float64)
        sf = self.shape_f
        out = np.array([sf(x) for x in (r.ravel() * self.inv_h)]).reshape(r.shape)
        return self.f_norm * np.where(r < self.rc, out, 0.0)

    def dW(self, r):
        """Derivative W'(r) = -r F(r) [1/length^(D+1)]."""
        r = np.asarray(r, dtype=np.float64)
        return -r * self.F(r)

    @functools.cached_property
    def F_max(self) -> float:
        """The largest F(r) = -W'(r)/r over 0 <= r < rc [1/length^(D+2)] (at r = 0 for every
        kernel here; taken over 65 radii to hold for any shape)."""
        return float(self.F(np.linspace(0.0, self.rc, 65)).max())

    @property
    def W0(self) -> float:
        """Self contribution W(0) to the number density."""
        return float(self.w_norm * self.shape_w(0.0))

    def to_dict(self) -> dict:
        return {"type": self.name, "rc": self.rc, "dim": self.dim}

    def __repr__(self):
        return f"{type(self).__name__}(rc={self.rc}, dim={self.dim})"


class LucyKernel(Kernel):
    """Lucy kernel, W = N_D/rc^D (1+3q)(1-q)^3, q = r/rc (docs/model.md; LAMMPS DPD-SMOOTH).

    F(r) = 12 N_D (1-q)^2 / rc^(D+2); in 3D F = 315/(4 pi rc^5)(1-q)^2.
    """
    name = "lucy"
    h_over_rc = 1.0
    norm = {2: 5.0 / math.pi, 3: 105.0 / (16.0 * math.pi)}
    shape_w_name, shape_f_name = "lucy_w", "lucy_f"


class CubicSplineKernel(Kernel):
    """Cubic (M4) spline with h = rc/2 (docs/model.md): 1 - 1.5s^2 + 0.75s^3 (s<1), 0.25(2-s)^3 (s<2)."""
    name = "cubic"
    h_over_rc = 0.5
    norm = {2: 10.0 / (7.0 * math.pi), 3: 1.0 / math.pi}
    shape_w_name, shape_f_name = "cubic_w", "cubic_f"


class QuinticSplineKernel(Kernel):
    """Quintic (M6) spline with h = rc/3 (docs/model.md): (3-s)^5 - 6(2-s)^5 + 15(1-s)^5 piecewise."""
    name = "quintic"
    h_over_rc = 1.0 / 3.0
    norm = {2: 7.0 / (478.0 * math.pi), 3: 1.0 / (120.0 * math.pi)}
    shape_w_name, shape_f_name = "quintic_w", "quintic_f"


class WendlandC2Kernel(Kernel):
    """Wendland C2, (1-q)^4 (1+4q), h = rc (docs/model.md; Mirheo's kernel). F = 20 N_D (1-q)^3/rc^(D+2)."""
    name = "wendland_c2"
    norm = {2: 7.0 / math.pi, 3: 21.0 / (2.0 * math.pi)}
    positive_definite_dims = (1, 2, 3)
    shape_w_name, shape_f_name = "wendland2_w", "wendland2_f"


class WendlandC4Kernel(Kernel):
    """Wendland C4, (1-q)^6 (1+6q+35q^2/3) (docs/model.md). F = (56/3) N_D (1+5q)(1-q)^5/rc^(D+2)."""
    name = "wendland_c4"
    norm = {2: 9.0 / math.pi, 3: 495.0 / (32.0 * math.pi)}
    positive_definite_dims = (1, 2, 3)
    shape_w_name, shape_f_name = "wendland4_w", "wendland4_f"


class WendlandC6Kernel(Kernel):
    """Wendland C6, (1-q)^8 (1+8q+25q^2+32q^3) (docs/model.md). F = 22 N_D (1+7q+16q^2)(1-q)^7/rc^(D+2)."""
    name = "wendland_c6"
    norm = {2: 78.0 / (7.0 * math.pi), 3: 1365.0 / (64.0 * math.pi)}
    positive_definite_dims = (1, 2, 3)
    shape_w_name, shape_f_name = "wendland6_w", "wendland6_f"


KERNELS = {k.name: k for k in (LucyKernel, CubicSplineKernel, QuinticSplineKernel,
                                WendlandC2Kernel, WendlandC4Kernel, WendlandC6Kernel)}
