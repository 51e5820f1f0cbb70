"""Analytic reference flows (docs/walls-and-flows.md): channel of width H between no-slip
walls at y' = 0 and y' = H (y' = y - lo), kinematic viscosity nu = eta/rho0, body force g per
unit mass along x.
"""
from __future__ import annotations

import numpy as np

__all__ = ["poiseuille_profile", "poiseuille_transient", "couette_profile",
           "reverse_poiseuille_profile", "oldroyd_b_poiseuille_transient"]


def poiseuille_profile(yp, g: float, nu: float, H: float):
    """Steady Poiseuille u_x = (g/(2 nu)) y' (H - y'); peak g H^2/(8 nu) [length/time]."""
    yp = np.asarray(yp, float)
    return g / (2.0 * nu) * yp * (H - yp)


def poiseuille_transient(yp, t: float, g: float, nu: float, H: float, n_terms: int = 200):
    """Start-up from rest (docs/walls-and-flows.md):

        u_x(y', t) = (g/(2nu)) y'(H-y') - sum_{n>=0} 4 g H^2/(nu pi^3 (2n+1)^3)
                     sin((2n+1) pi y'/H) exp(-(2n+1)^2 pi^2 nu t / H^2)
    """
    yp = np.asarray(yp, float)
    u = poiseuille_profile(yp, g, nu, H)
    for n in range(n_terms):
        k = 2 * n + 1
        u = u - 4.0 * g * H * H / (nu * np.pi ** 3 * k ** 3) * np.sin(k * np.pi * yp / H) * np.exp(
            -(k * np.pi) ** 2 * nu * t / (H * H))
    return u


def couette_profile(yp, U: float, H: float):
    """Steady Couette u_x = U y'/H (lower wall at rest, upper wall at U)."""
    return U * np.asarray(yp, float) / H


def reverse_poiseuille_profile(y, g: float, nu: float, Ly: float):
    """Steady reverse Poiseuille (docs/walls-and-flows.md): +g for y < L_y/2, -g above;
    u_x = +-(g/(2 nu)) y'(L_y/2 - y'), y' from each half's lower edge; peak g L_y^2/(32 nu)."""
    y = np.mod(np.asarray(y, float), Ly)
    h = 0.5 * Ly
    lower = y < h
    yp = np.where(lower, y, y - h)
    return np.where(lower, 1.0, -1.0) * g / (2.0 * nu) * yp * (h - yp)


def oldroyd_b_poiseuille_transient(yp, t, g: float, rho: float, eta_s: float, eta_p: float, lam: float, H: float,
                                   n_terms: int = 400):
    """Start-up from rest of plane Poiseuille flow of an Oldroyd-B fluid (Waters & King, Rheol.
    Acta 9, 345, 1970), by its eigenfunction series: u = sum_n a_n(t) sin(k_n y'),
    tau_xy = sum_n b_n(t) cos(k_n y'), k_n = n pi/H (n odd: the body force g's modes
    g_n = 4 g/(n pi)), each mode the linear system

        rho a_n' = rho g_n - eta_s k_n^2 a_n - k_n b_n,     lambda b_n' + b_n = eta_p k_n a_n,

    solved exactly from a_n = b_n = 0 (a matrix exponential per mode).  ``yp``: positions
    y' = y - lo in [0, H] (an array), ``t``: times (an array); returns u_x, shape (len(t), len(yp))
    [length/time].  The steady state is the Newtonian profile of eta = eta_s + eta_p."""
    from scipy.linalg import expm
    yp = np.atleast_1d(np.asarray(yp, float))
    t = np.atleast_1d(np.asarray(t, float))
    u = np.zeros((t.size, yp.size))
    for m in range(n_terms):
        n = 2 * m + 1
        k = n * np.pi / H
        M = np.array([[-eta_s / rho * k * k, -k / rho], [eta_p * k / lam, -1.0 / lam]])
        x_inf = -np.linalg.solve(M, np.array([4.0 * g / (n * np.pi), 0.0]))   # the steady mode
        a = np.array([x_inf[0] - (expm(M * tt) @ x_inf)[0] for tt in t])
        u += a[:, None] * np.sin(k * yp)[None, :]
    return u
