"""Polymer observables: chain conformations, Rouse modes, relaxation times and their theory.

Conformations.  ``R`` (n_chains, n_beads, 3) holds each chain's bead positions made continuous
across the periodic box (:func:`chain_positions`), bead n = 0 ... N - 1::

    radius of gyration   R_g^2 = (1/N) sum_n |R_n - R_cm|^2,   R_cm = (1/N) sum_n R_n
    end-to-end vector    R_e = R_{N-1} - R_0

Rouse modes (Doi & Edwards, *The Theory of Polymer Dynamics*, OUP 1986, Sec. 4.1; Verdier,
J. Chem. Phys. 45, 2118 (1966) for the discrete chain), p = 0 ... N - 1::

    X_p = (1/N) sum_n R_n cos(p pi (n + 1/2) / N)           (X_0 = R_cm)

They diagonalise the springs of a chain of N beads with harmonic bonds U = (k/2)|R_{n+1} - R_n|^2
and free ends: with lambda_p = 4 sin^2(p pi / (2N)) and bead friction zeta (no hydrodynamic
interaction) each mode is an independent Ornstein-Uhlenbeck process::

    <X_p,a^2> = k_BT / (2 N k lambda_p)   per component,     <X_p(t) . X_p(0)> / <X_p^2> = exp(-t / tau_p),
    tau_p = zeta / (k lambda_p)  ->  zeta N^2 / (k pi^2 p^2)   (p << N)

(:func:`rouse_mode_amplitude`, :func:`rouse_relaxation_time`).  With the beads' mass m the
mode is a damped oscillator, m X'' = -zeta X' - k lambda_p X + noise, and its autocorrelation is
no longer one exponential, but its integral is still the same time: integral of C_p(t) dt over
t > 0 = zeta / (k lambda_p) for any m (the sum of the two decay times' product rule:
(r+ + r-)/(r+ r-) = (zeta/m)/(k lambda_p/m)), so :func:`integral_time` measures tau_p without an
inertial correction.  For a chain with excluded volume
the amplitudes and times scale as (N/p)^(1+2 nu) (Rouse) and, with hydrodynamic interaction in
a solvent, tau_p ~ eta (R_e/p^nu)^3 / k_BT, i.e. (N/p)^(3 nu) (Zimm; Doi & Edwards Sec. 4.2).
:func:`relaxation_time` reads tau from a measured autocorrelation.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["chain_positions", "radius_of_gyration_sq", "end_to_end", "rouse_modes", "mode_autocorrelation",
           "relaxation_time", "integral_time", "rouse_mode_amplitude", "rouse_relaxation_time", "bond_lengths", "bond_angles",
           "scaling_exponent"]


def chain_positions(x, L, dim=3):
    """Continuous chains from positions ``x`` (n_chains, n_beads, 3) [length] in any periodic images:
    bead 0 stays, each next bead is its predecessor plus the minimum-image bond vector.  ``L``:
    the box edges, or the Lees-Edwards 5-vector (L_x, L_y, L_z, delta, ...) of
    ``Simulation.box_vector()``, whose y images shift x by delta; ``dim`` periodic axes.  Bonds
    must be shorter than half the box."""
    x = np.asarray(x, dtype=float)
    if x.ndim != 3 or x.shape[2] != 3:
        raise ValueError(f"chain_positions: x must have shape (n_chains, n_beads, 3), got {x.shape}")
    L = np.asarray(L, dtype=float).ravel()
    b = np.diff(x, axis=1)
    if L.size >= 5:
        sy = np.round(b[..., 1] / L[1])
        b[..., 1] -= sy * L[1]
        b[..., 0] -= sy * L[3]
        axes = [0, 2] if dim == 3 else [0]
    else:
        axes = list(range(dim))
    for a in axes:
        b[..., a] -= L[a] * np.round(b[..., a] / L[a])
    out = np.empty_like(x)
    out[:, 0] = x[:, 0]
    out[:, 1:] = x[:, :1] + np.cumsum(b, axis=1)
    return out


def radius_of_gyration_sq(R):
    """R_g^2 of each chain (n_chains,) [length^2] (R: (..., n_beads, 3) continuous chains)."""
    R = np.asarray(R, dtype=float)
    d = R - R.mean(axis=-2, keepdims=True)
    return np.einsum("...ni,...ni->...", d, d) / R.shape[-2]


def end_to_end(R):
    """End-to-end vectors R_{N-1} - R_0 (..., 3) [length]."""
    R = np.asarray(R, dtype=float)
    return R[..., -1, :] - R[..., 0, :]


def bond_lengths(R):
    """The length of every bond, ``|R_{n+1} - R_n|`` (..., n_beads - 1) [length]."""
    return np.linalg.norm(np.diff(np.asarray(R, dtype=float), axis=-2), axis=-1)


def bond_angles(R):
    """The angle at each inner bead between its two bonds, theta in [0, pi] (..., n_beads - 2)
    [rad]: theta = pi for a straight chain (the convention of :class:`sdpd.forces.HarmonicAngle`)."""
    R = np.asarray(R, dtype=float)
    r1 = R[..., :-2, :] - R[..., 1:-1, :]
    r2 = R[..., 2:, :] - R[..., 1:-1, :]
    return np.arctan2(np.linalg.norm(np.cross(r1, r2), axis=-1), np.einsum("...i,...i->...", r1, r2))


def rouse_modes(R, p_max=None):
    """X_p = (1/N) sum_n R_n cos(p pi (n + 1/2)/N) for p = 0 ... p_max (default N - 1):
    shape (..., p_max + 1, 3) [length]."""
    R = np.asarray(R, dtype=float)
    N = R.shape[-2]
    p_max = N - 1 if p_max is None else int(p_max)
    if not 0 <= p_max < N:
        raise ValueError(f"rouse_modes: p_max must be in [0, {N - 1}], got {p_max}")
    n = np.arange(N) + 0.5
    C = np.cos(np.pi * np.outer(np.arange(p_max + 1), n) / N) / N   # (P, N)
    return np.einsum("pn,...ni->...pi", C, R)


def mode_autocorrelation(X, max_lag):
    """Normalised autocorrelation <X(t0 + t) . X(t0)> / <X . X> of a series X (T, ..., 3) sampled
    at equal intervals, averaged over time origins t0 and over the middle axes (chains): shape
    (max_lag + 1,), lag 0 ... max_lag samples.  The mean of X over time is not removed: Rouse
    modes p >= 1 have mean zero."""
    X = np.asarray(X, dtype=float)
    T = X.shape[0]
    if not 0 < max_lag < T:
        raise ValueError(f"mode_autocorrelation: max_lag must be in (0, {T}), got {max_lag}")
    Y = X.reshape(T, -1)
    c = np.array([np.mean(np.einsum("tk,tk->t", Y[lag:], Y[: T - lag])) for lag in range(max_lag + 1)])
    return c / c[0]


def relaxation_time(C, dt, window=(0.8, 0.2)):
    """tau from an autocorrelation C (C[0] = 1) sampled every ``dt`` [time]: the least-squares line
    through log C(t) over the first stretch where window[0] >= C >= window[1], tau = -1/slope
    (the intercept absorbs a short-time inertial part).  ValueError if fewer than 3 points."""
    C = np.asarray(C, dtype=float)
    hi, lo = window
    below = np.flatnonzero(C < lo)
    end = int(below[0]) if below.size else C.size
    k = np.arange(end)
    k = k[C[:end] <= hi]
    if k.size < 3:
        raise ValueError(f"relaxation_time: fewer than 3 samples with {lo} <= C <= {hi}; sample more finely")
    slope = np.polyfit(k * dt, np.log(C[k]), 1)[0]
    return -1.0 / slope


def integral_time(C, dt, cutoff=0.05, window=(0.8, 0.2)):
    """The integral of an autocorrelation C (C[0] = 1) sampled every ``dt`` [time]: the trapezoid
    rule up to the first sample below ``cutoff``, plus the exponential tail C(t_c) tau beyond it,
    tau from :func:`relaxation_time` over ``window``.  ValueError if C never falls below cutoff."""
    C = np.asarray(C, dtype=float)
    below = np.flatnonzero(C < cutoff)
    if below.size == 0:
        raise ValueError(f"integral_time: C does not fall below {cutoff} within {C.size} samples; "
                         f"give more lags")
    end = int(below[0])
    head = dt * (0.5 * C[0] + C[1:end].sum() + 0.5 * C[end])
    return float(head + C[end] * relaxation_time(C, dt, window))


def rouse_mode_amplitude(N, k, kT, p):
    """<X_p,a^2> per component of the free-draining harmonic chain [length^2] (module docstring)."""
    lam = 4.0 * np.sin(np.pi * np.asarray(p, dtype=float) / (2.0 * N)) ** 2
    return kT / (2.0 * N * k * lam)


def rouse_relaxation_time(N, k, zeta, p):
    """tau_p = zeta / (4 k sin^2(p pi / (2N))) of the free-draining harmonic chain [time]."""
    return zeta / (4.0 * k * np.sin(np.pi * np.asarray(p, dtype=float) / (2.0 * N)) ** 2)


def scaling_exponent(N, y, y_err=None):
    """The exponent a of y = A N^a by weighted least squares in log-log: (a, its standard error).
    With ``y_err`` the weights are 1/(y_err/y)^2 and the error is the fit's; without, the
    residuals set it (needs more than two points)."""
    lx, ly = np.log(np.asarray(N, dtype=float)), np.log(np.asarray(y, dtype=float))
    if y_err is None:
        w = np.ones_like(lx)
    else:
        w = (np.asarray(y, dtype=float) / np.asarray(y_err, dtype=float)) ** 2
    X = np.stack([np.ones_like(lx), lx], axis=1)
    A = X.T @ (w[:, None] * X)
    coef = np.linalg.solve(A, X.T @ (w * ly))
    if y_err is None:
        if lx.size <= 2:
            raise ValueError("scaling_exponent: need more than two points without y_err")
        s2 = float(np.sum((ly - X @ coef) ** 2) / (lx.size - 2))
        cov = s2 * np.linalg.inv(A)
    else:
        cov = np.linalg.inv(A)
    return float(coef[1]), math.sqrt(float(cov[1, 1]))
