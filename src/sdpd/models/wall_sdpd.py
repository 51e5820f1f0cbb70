"""Isothermal SDPD with frozen-particle walls: Morris no-slip (docs/walls-and-flows.md).

The pair function wraps :func:`~sdpd.models.isothermal.isothermal_pair` (one pair force, no
copy): for a fluid particle A and a wall particle B it passes the relative velocity
beta (v_A - v_B), v_B being the wall's set velocity, with

    beta = min(beta_max, 1 + d_B/d_A)     (Morris, Fox & Zhu 1997; d = distance to the surface)

and scales the random force by sqrt(beta) (``wall_noise="fdt"``: fluctuation-dissipation for
the pair's friction beta Gamma_AB, the wall a reservoir at v_wall) or drops it
(``wall_noise="none"``).  The conservative force is unchanged (the wall particles' pressure
comes from their own density).  Wall-wall pairs give zero.  See :mod:`sdpd.boundaries.walls`.

aux columns: 0 = 1/d_i, 1 = P_i/d_i^2 (as IsothermalSDPD), 2 = s_i (distance to the nearer
wall surface, > 0 fluid, -depth for wall particles; :meth:`sdpd.boundaries.walls.Channel.signed_distance`).

Curved and rotating walls (:class:`sdpd.boundaries.curved.CurvedWalls`, ``walls.curved``) use
:func:`curved_wall_pair`: the same with the rigid-rotation term of the wall's motion,

    v_AB = beta (v_A - v_B - Omega x r_AB) + Omega x r_AB,

(the extrapolation w_B = -(d_B/d_A) w_A of the fluid velocity relative to the wall's rigid motion
u_w = U + Omega x (x - c); d_A, d_B the distances of A and B to the surface, as for planar walls),
and aux columns 3-5 = Omega of a wall particle's wall (0 for fluid particles).
"""
from __future__ import annotations

import copy
import math

import numba as nb
import numpy as np

from .isothermal import IsothermalSDPD, isothermal_pair
from ..physics import FASTMATH

__all__ = ["WallSDPD", "wall_pair", "curved_wall_pair", "morris_factors", "check_wall_options", "wall_parameters",
           "WALL_NOISE"]

_BETA_MAX, _WALL_NOISE = 11, 12
WALL_NOISE = {"fdt": 1.0, "none": 0.0}


@nb.njit(cache=True, inline="always", fastmath=FASTMATH)
def morris_factors(p, aux, i, j, col, i_beta_max, i_noise):
    """(w, beta, sn, k) of the pair (i, j) from the signed distances ``aux[:, col]`` (> 0 fluid,
    < 0 wall): w = 0 for a wall-wall pair (no force) else 1; beta = min(beta_max, 1 + d_B/d_A)
    for a fluid-wall pair (1 for fluid-fluid); sn = sqrt(beta) * (wall noise switch) the factor
    of its random force; k the wall particle of a fluid-wall pair (i otherwise).  ``p[i_beta_max]``,
    ``p[i_noise]``: the model's beta_max and wall-noise switch.  Shared by every wall model."""
    si = aux[i, col]
    sj = aux[j, col]
    beta = 1.0
    w = 1.0
    sn = 1.0
    k = i
    if si < 0.0 and sj < 0.0:
        w = 0.0
    elif si < 0.0:
        beta = min(p[i_beta_max], 1.0 - si / max(sj, 1e-300))
        sn = math.sqrt(beta) * p[i_noise]
    elif sj < 0.0:
        beta = min(p[i_beta_max], 1.0 - sj / max(si, 1e-300))
        sn = math.sqrt(beta) * p[i_noise]
        k = j
    return w, beta, sn, k


@nb.njit(cache=True, inline="always", fastmath=FASTMATH)
def wall_pair(p, aux, i, j, dx, dy, dz, r, vx, vy, vz, fk, key, sgn):
    """Pair force with Morris walls on i from j (contract: sdpd.engine.templates)."""
    w, beta, sn, _k = morris_factors(p, aux, i, j, 2, _BETA_MAX, _WALL_NOISE)
    cx, cy, cz, ex, ey, ez, gx, gy, gz = isothermal_pair(
        p, aux, i, j, dx, dy, dz, r, beta * vx, beta * vy, beta * vz, fk, key, sgn)
    wn = w * sn
    return w * cx, w * cy, w * cz, w * ex, w * ey, w * ez, wn * gx, wn * gy, wn * gz


@nb.njit(cache=True, inline="always", fastmath=FASTMATH)
def curved_wall_pair(p, aux, i, j, dx, dy, dz, r, vx, vy, vz, fk, key, sgn):
    """Pair force with Morris walls moving rigidly (rotation term) on i from j (contract:
    sdpd.engine.templates); fluid-fluid pairs: the plain isothermal force."""
    # k: the wall particle of a fluid-wall pair (a fluid particle's Omega columns are 0)
    w, beta, sn, k = morris_factors(p, aux, i, j, 2, _BETA_MAX, _WALL_NOISE)
    ox = aux[k, 3]
    oy = aux[k, 4]
    oz = aux[k, 5]
    rx = oy * dz - oz * dy  # Omega x r_ij: u_w(x_i) - u_w(x_j) of the wall's rigid motion
    ry = oz * dx - ox * dz
    rz = ox * dy - oy * dx
    cx, cy, cz, ex, ey, ez, gx, gy, gz = isothermal_pair(
        p, aux, i, j, dx, dy, dz, r, beta * (vx - rx) + rx, beta * (vy - ry) + ry,
        beta * (vz - rz) + rz, fk, key, sgn)
    wn = w * sn
    return w * cx, w * cy, w * cz, w * ex, w * ey, w * ez, wn * gx, wn * gy, wn * gz


def wall_parameters(p, beta_max, wall_noise):
    """The 13-float parameter vector of a wall model: the isothermal model's 11 entries ``p`` and
    the Morris cap beta_max and wall-noise switch in slots 11, 12."""
    out = np.zeros(13)
    out[:11] = p
    out[_BETA_MAX] = beta_max
    out[_WALL_NOISE] = WALL_NOISE[wall_noise]
    return out


class WallModel:
    """Mixin of the models next to frozen-particle walls: they read the wall geometry
    :attr:`walls` (its signed distances, and a curved wall's angular velocities) each step."""

    walls = None

    def with_walls(self, walls):
        """A shallow copy of the model reading ``walls`` (a copy of its geometry that another
        simulation advances: a domain of :mod:`sdpd.parallel`)."""
        out = copy.copy(self)
        out.walls = walls
        return out


def check_wall_options(owner: str, walls, beta_max, wall_noise):
    """Validated (walls, beta_max, wall_noise) of a wall model ``owner`` (its class name)."""
    if not hasattr(walls, "signed_distance"):
        raise TypeError(f"{owner}: walls must be a wall geometry such as sdpd.boundaries.walls.Channel, "
                        f"got {type(walls).__name__}")
    beta_max = float(beta_max)
    if not (math.isfinite(beta_max) and beta_max >= 1.0):
        raise ValueError(f"{owner}: beta_max must be finite and >= 1, got {beta_max!r}")
    if wall_noise not in WALL_NOISE:
        raise ValueError(f"{owner}: wall_noise must be one of {sorted(WALL_NOISE)}, got {wall_noise!r}")
    return walls, beta_max, wall_noise


class WallSDPD(WallModel, IsothermalSDPD):
    """Isothermal SDPD (docs/model.md) next to frozen-particle walls (docs/walls-and-flows.md, Morris).

    Parameters
    ----------
    kernel, eos, eta, kT, zeta, noise, distribution
        As :class:`IsothermalSDPD`.
    walls : sdpd.boundaries.walls.Channel or sdpd.boundaries.curved.CurvedWalls
        Wall geometry and wall types (``signed_distance(state)``, ``wall_types``; curved walls
        also ``angular_velocities(state)``, and select :func:`curved_wall_pair`).
    beta_max : float
        Cap of the Morris factor beta = 1 + d_B/d_A (default 8), >= 1.
    wall_noise : {"fdt", "none"}
        Random force on fluid-wall pairs: scaled by sqrt(beta) (default) or off.
    """

    pair_function = wall_pair

    def __init__(self, kernel, eos, eta, kT, walls, zeta=0.0, noise="vector", distribution="uniform",
                 beta_max=8.0, wall_noise="fdt"):
        super().__init__(kernel, eos, eta, kT, zeta=zeta, noise=noise, distribution=distribution)
        self.walls, self.beta_max, self.wall_noise = check_wall_options("WallSDPD", walls, beta_max, wall_noise)
        self.curved = bool(getattr(walls, "curved", False))
        if self.curved:
            self.pair_function = curved_wall_pair

    def parameters(self, dt: float) -> np.ndarray:
        return wall_parameters(super().parameters(dt), self.beta_max, self.wall_noise)

    def particle_fields(self, state, d, out=None):
        n = d.shape[0]
        k = 6 if self.curved else 3
        if out is None or out.shape != (n, k):
            out = np.empty((n, k))
        base = super().particle_fields(state, d, None)
        out[:, :2] = base
        out[:, 2] = self.walls.signed_distance(state)
        if self.curved:
            out[:, 3:6] = self.walls.angular_velocities(state)
        return out

    def to_dict(self) -> dict:
        d = super().to_dict()
        d.update({"type": "wall_sdpd", "walls": self.walls.to_dict(), "beta_max": self.beta_max,
                  "wall_noise": self.wall_noise})
        return d

    def __repr__(self):
        return (f"WallSDPD(eta={self.eta}, kT={self.kT}, walls={self.walls!r}, beta_max={self.beta_max}, "
                f"wall_noise={self.wall_noise!r})")
