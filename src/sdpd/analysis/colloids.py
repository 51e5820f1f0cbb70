"""Hydrodynamics of a sphere in a periodic box: Hasimoto's drag law and the hydrodynamic radius
(docs/colloids.md, "Drag and the hydrodynamic radius").

A sphere of hydrodynamic radius R_h in a simple cubic array of period L (a periodic box), with
the fluid's superficial velocity U (its mean over the whole cell) relative to it, feels

    F = 6 pi eta R_h U K(phi),    phi = (4 pi / 3) R_h^3 / L^3,
    1/K = 1 - 1.7601 phi^(1/3) + phi - 1.5593 phi^2 + 3.9799 phi^(8/3) - 3.0734 phi^(10/3)

(Hasimoto, J. Fluid Mech. 5, 317, 1959; the higher coefficients from Sangani & Acrivos,
Int. J. Multiphase Flow 8, 343, 1982).  To first order K = 1 + 2.837 R_h/L.

Brownian motion of a free sphere in the same box (docs/colloids.md, "Brownian motion"):

    D_L = kT/(6 pi eta R_h) - 2.837297 kT/(6 pi eta L)
    D_r = kT/(8 pi eta R_h^3),     <u(t) . u(0)> = exp(-2 D_r t) for a body axis u (3D)

(the box term: Duenweg & Kremer, J. Chem. Phys. 99, 6983, 1993; Yeh & Hummer, J. Phys. Chem. B
108, 15873, 2004), and equipartition with the total momentum held at zero,
M <V_x^2> = kT (1 - M/M_tot).
"""
from __future__ import annotations

import math

import numpy as np

from ..boundaries.rigid_motion import quaternion_matrix

__all__ = ["hasimoto_inverse_factor", "hasimoto_drag", "hydrodynamic_radius",
           "stokes_einstein_periodic", "rotational_diffusion", "body_axes",
           "mean_squared_displacement", "axis_correlation", "block_standard_error"]

YEH_HUMMER = 2.837297  # the cubic lattice sum of the periodic Oseen tensor (xi = 2.837297)


def hasimoto_inverse_factor(phi: float) -> float:
    """1/K(phi) of a simple cubic array of spheres at volume fraction ``phi`` (module docstring)."""
    return (1 - 1.7601 * phi ** (1 / 3) + phi - 1.5593 * phi ** 2 + 3.9799 * phi ** (8 / 3)
            - 3.0734 * phi ** (10 / 3))


def hasimoto_drag(radius: float, box: float, eta: float, velocity: float) -> float:
    """F = 6 pi eta R U K(phi) [force] of a sphere of radius R [length] in a periodic cube of
    edge L [length], eta [viscosity], U the superficial velocity [length/time]."""
    phi = 4 * math.pi * radius ** 3 / (3 * box ** 3)
    return 6 * math.pi * eta * radius * velocity / hasimoto_inverse_factor(phi)


def hydrodynamic_radius(force: float, velocity: float, eta: float, box: float, guess: float) -> float:
    """The R_h for which :func:`hasimoto_drag` equals ``force`` [length], searched in
    [0.3, 1.5] x ``guess`` (the geometric radius)."""
    from scipy.optimize import brentq
    return brentq(lambda rh: hasimoto_drag(rh, box, eta, velocity) - force, 0.3 * guess, 1.5 * guess)


def stokes_einstein_periodic(kT: float, eta: float, radius: float, box: float) -> float:
    """D_L = kT/(6 pi eta R_h) - 2.837297 kT/(6 pi eta L) [length^2/time]: the translational
    diffusion coefficient of a sphere of hydrodynamic radius R_h in a periodic cube of edge L
    with the total momentum at zero (module docstring)."""
    return kT / (6 * math.pi * eta * radius) - YEH_HUMMER * kT / (6 * math.pi * eta * box)


def rotational_diffusion(kT: float, eta: float, radius: float) -> float:
    """D_r = kT/(8 pi eta R_h^3) [1/time] of a sphere in an unbounded fluid."""
    return kT / (8 * math.pi * eta * radius ** 3)


def body_axes(q) -> np.ndarray:
    """The three body axes in the space frame, (n, 3, 3) (row k: axis k), of unit quaternions
    ``q`` (n, 4) ordered (w, x, y, z): the columns of the rotation matrix R(q) of
    :func:`sdpd.boundaries.rigid_motion.quaternion_matrix`."""
    return np.transpose(quaternion_matrix(np.atleast_2d(np.asarray(q, dtype=float))), (0, 2, 1))


def _over_origins(X, lags, name, pair_mean) -> np.ndarray:
    """For each lag k (in samples): pair_mean(X[k:], X[:-k]), a mean over all origins."""
    out = []
    for k in lags:
        k = int(k)
        if not 0 < k < len(X):
            raise ValueError(f"{name}: lag {k} outside 1..{len(X) - 1}")
        out.append(float(pair_mean(X[k:], X[:-k])))
    return np.array(out)


def mean_squared_displacement(X, lags) -> np.ndarray:
    """``<|X(t + k) - X(t)|^2>`` averaged over all origins t, for each lag k (in samples) [length^2];
    ``X`` (n, D), unwrapped."""
    return _over_origins(np.asarray(X, dtype=float), lags, "mean_squared_displacement",
                         lambda a, b: np.mean(np.sum((a - b) ** 2, axis=1)))


def axis_correlation(axes, lags) -> np.ndarray:
    """<u(t + k) . u(t)> averaged over all origins and the three body axes, for each lag k (in
    samples); ``axes`` (n, 3, 3) from :func:`body_axes`."""
    return _over_origins(np.asarray(axes, dtype=float), lags, "axis_correlation",
                         lambda a, b: np.mean(np.einsum("nij,nij->n", a, b)) / 3.0)


def block_standard_error(x, blocks: int):
    """(mean, standard error) of the samples ``x`` (along axis 0) from the scatter of the means
    of ``blocks`` consecutive blocks: the error of a correlated series when each block is longer
    than its correlation time."""
    x = np.asarray(x, dtype=float)
    if blocks < 2 or len(x) < blocks:
        raise ValueError(f"block_standard_error: need 2 <= blocks <= {len(x)}, got {blocks}")
    means = np.array([b.mean(0) for b in np.array_split(x, blocks)])
    return means.mean(0), means.std(0, ddof=1) / math.sqrt(blocks)
