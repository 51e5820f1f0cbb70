"""Time integration: DPD velocity Verlet (SDPD-spec Sec. 11.2, Groot & Warren 1997).

One step, with forces f(t) from the previous step:

    r(t+dt) = r + dt v + dt^2/(2m) f(t)
    v~      = v + lambda dt/m f(t)                 (lambda = 0.5: plain velocity Verlet)
    f(t+dt) = f(r(t+dt), v~)                       (fresh pair noise, keyed by step + 1)
    v(t+dt) = v + dt/(2m) (f(t) + f(t+dt))

The random force enters as xi sqrt(2 k_B T Gamma / dt), so its prefactor is recomputed from the
current dt every step (the model's ``parameters(dt)``).
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

__all__ = ["VelocityVerlet"]


@nb.njit(cache=True, parallel=True)
def _drift_kick(x, v, f, inv_m, image, L, dt, lam, vt, want_vt):
    """x += dt v + dt^2/2m f;  v += dt/2m f;  vt = v + (lam - 1/2) dt/m f (if want_vt);  wrap x."""
    n = x.shape[0]
    c = lam - 0.5
    for i in nb.prange(n):
        h = dt * inv_m[i]
        for a in range(3):
            fa = f[i, a]
            xa = x[i, a] + dt * v[i, a] + 0.5 * dt * h * fa
            va = v[i, a] + 0.5 * h * fa
            s = math.floor(xa / L[a])
            if s != 0.0:
                xa -= s * L[a]
                if xa >= L[a]:
                    xa -= L[a]
                    s += 1.0
                if xa < 0.0:
                    xa += L[a]
                    s -= 1.0
                image[i, a] += int(s)
            x[i, a] = xa
            v[i, a] = va
            if want_vt:
                vt[i, a] = va + c * h * fa


@nb.njit(cache=True, parallel=True)
def _kick(v, f, inv_m, dt):
    n = v.shape[0]
    for i in nb.prange(n):
        h = 0.5 * dt * inv_m[i]
        for a in range(3):
            v[i, a] += h * f[i, a]


class VelocityVerlet:
    """DPD velocity Verlet (spec Sec. 11.2).

    Parameters
    ----------
    dt : float
        Time step [time], > 0.
    lam : float
        Groot-Warren lambda in [0, 1] for the force-evaluation velocity (0.5 = velocity Verlet;
        GW used 0.65).
    """

    def __init__(self, dt: float, lam: float = 0.5):
        dt = float(dt)
        if not (math.isfinite(dt) and dt > 0):
            raise ValueError(f"VelocityVerlet: dt must be positive and finite, got {dt!r}")
        lam = float(lam)
        if not (0.0 <= lam <= 1.0):
            raise ValueError(f"VelocityVerlet: lam must lie in [0, 1], got {lam!r}")
        self.dt, self.lam = dt, lam
        self.needs_vt = lam != 0.5

    def first_half(self, state, f, inv_m, vt):
        """Drift and half kick; fills ``vt`` with v~ when lambda != 1/2 (else v~ = v)."""
        want = vt is not None
        _drift_kick(state.x, state.v, f, inv_m, state.image, state.box.L, self.dt, self.lam,
                    vt if want else f, want)

    def second_half(self, state, f, inv_m):
        _kick(state.v, f, inv_m, self.dt)

    def to_dict(self):
        return {"type": "velocity_verlet", "dt": self.dt, "lam": self.lam}

    def __repr__(self):
        return f"VelocityVerlet(dt={self.dt}, lam={self.lam})"
