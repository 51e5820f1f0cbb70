"""Analytic reference flows (docs/walls-and-flows.md): channel of width H between no-slip
walls at y' = 0 and y' = H (y' = y - lo), kinematic viscosity nu = eta/rho0, body force g per
unit mass along x.
"""
from __future__ import annotations

import numpy as np

__all__ = ["poiseuille_profile", "poiseuille_transient", "couette_profile",
           "reverse_poiseuille_profile"]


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
