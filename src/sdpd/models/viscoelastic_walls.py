"""The Oldroyd-B fluid next to frozen-particle walls: OldroydBSDPD with Morris no-slip
(docs/viscoelastic.md, "Walls"; docs/walls-and-flows.md).

For a fluid particle A and a wall particle B (planar walls, :class:`sdpd.boundaries.walls.Channel`):

* the solvent friction and noise are WallSDPD's: relative velocity beta (v_A - v_B),
  beta = min(beta_max, 1 + d_B/d_A) (Morris, Fox & Zhu 1997), noise scaled by sqrt(beta) or off;
* the velocity gradient of A sums the same Morris relative velocity, so kappa_A sees the no-slip
  wall: kappa_A = (1/d_A) sum_j beta_Aj v_Aj r_Aj F_Aj;
* the polymer stress of B in the pair is A's own, tau_B := tau_A (a mirror of the fluid's stress
  across the wall, as the wall particles' density mirrors the fluid's), so that a uniform stress
  exerts no force on the fluid next to the wall, as in the bulk:
  f_AB = -(tau_A/d_A^2 + tau_A/d_B^2) . r_AB F_AB;
* the pressure term is unchanged (the wall particles' own density); wall-wall pairs give zero.

The wall particles keep c = I: frozen particles are not updated by
:class:`sdpd.integrators.ViscoelasticVerlet`.  aux columns: 0-7 as OldroydBSDPD, 8 = the signed
distance to the nearer wall surface (> 0 fluid, < 0 wall).
"""
from __future__ import annotations

import numba as nb
import numpy as np

from ..physics import FASTMATH
from .isothermal import isothermal_pair
from .viscoelastic import OldroydBSDPD
from .wall_sdpd import WallModel, check_wall_options, morris_factors, wall_parameters

__all__ = ["WallOldroydBSDPD", "wall_oldroyd_pair_2d", "wall_oldroyd_pair_3d"]

_BETA_MAX, _WALL_NOISE = 11, 12
_DIST = 8


@nb.njit(cache=True, inline="always", fastmath=FASTMATH)
def _wall_polymer_force(aux, i, j, dx, dy, dz, fk):
    """-(tau_i/d_i^2 + tau_j/d_j^2) . r_ij F_ij with a wall particle's tau replaced by its fluid
    partner's (module docstring)."""
    si = aux[i, _DIST]
    sj = aux[j, _DIST]
    ti = 1.0
    tj = 1.0
    a = i
    b = j
    if sj < 0.0 and si >= 0.0:      # j wall: tau_j/d_j^2 := (tau_i/d_i^2) (d_i/d_j)^2
        b = i
        tj = (aux[j, 0] / aux[i, 0]) ** 2
    elif si < 0.0 and sj >= 0.0:
        a = j
        ti = (aux[i, 0] / aux[j, 0]) ** 2
    txx = ti * aux[a, 2] + tj * aux[b, 2]
    tyy = ti * aux[a, 3] + tj * aux[b, 3]
    tzz = ti * aux[a, 4] + tj * aux[b, 4]
    txy = ti * aux[a, 5] + tj * aux[b, 5]
    txz = ti * aux[a, 6] + tj * aux[b, 6]
    tyz = ti * aux[a, 7] + tj * aux[b, 7]
    return (-fk * (txx * dx + txy * dy + txz * dz), -fk * (txy * dx + tyy * dy + tyz * dz),
            -fk * (txz * dx + tyz * dy + tzz * dz))


@nb.njit(cache=True, inline="always", fastmath=FASTMATH)
def _wall_parts(p, aux, i, j, dx, dy, dz, r, vx, vy, vz, fk, key, sgn):
    w, beta, sn, _k = morris_factors(p, aux, i, j, _DIST, _BETA_MAX, _WALL_NOISE)
    bx = beta * vx
    by = beta * vy
    bz = beta * vz
    cx, cy, cz, fdx, fdy, fdz, frx, fry, frz = isothermal_pair(p, aux, i, j, dx, dy, dz, r, bx, by, bz, fk, key, sgn)
    px, py, pz = _wall_polymer_force(aux, i, j, dx, dy, dz, fk)
    wn = w * sn
    return (w * (cx + px), w * (cy + py), w * (cz + pz), w * fdx, w * fdy, w * fdz, wn * frx, wn * fry, wn * frz,
            w * fk * aux[i, 0], w * fk * aux[j, 0], bx, by, bz)


@nb.njit(cache=True, inline="always", fastmath=FASTMATH)
def wall_oldroyd_pair_2d(p, aux, i, j, dx, dy, dz, r, vx, vy, vz, fk, key, sgn):
    """Pair force on i from j with Morris walls and the four velocity-gradient channels."""
    cx, cy, cz, fdx, fdy, fdz, frx, fry, frz, wi, wj, bx, by, bz = _wall_parts(
        p, aux, i, j, dx, dy, dz, r, vx, vy, vz, fk, key, sgn)
    return (cx, cy, cz, fdx, fdy, fdz, frx, fry, frz,
            wi * bx * dx, wj * bx * dx, wi * bx * dy, wj * bx * dy,
            wi * by * dx, wj * by * dx, wi * by * dy, wj * by * dy)


@nb.njit(cache=True, inline="always", fastmath=FASTMATH)
def wall_oldroyd_pair_3d(p, aux, i, j, dx, dy, dz, r, vx, vy, vz, fk, key, sgn):
    """Pair force on i from j with Morris walls and the nine velocity-gradient channels."""
    cx, cy, cz, fdx, fdy, fdz, frx, fry, frz, wi, wj, bx, by, bz = _wall_parts(
        p, aux, i, j, dx, dy, dz, r, vx, vy, vz, fk, key, sgn)
    return (cx, cy, cz, fdx, fdy, fdz, frx, fry, frz,
            wi * bx * dx, wj * bx * dx, wi * bx * dy, wj * bx * dy, wi * bx * dz, wj * bx * dz,
            wi * by * dx, wj * by * dx, wi * by * dy, wj * by * dy, wi * by * dz, wj * by * dz,
            wi * bz * dx, wj * bz * dx, wi * bz * dy, wj * bz * dy, wi * bz * dz, wj * bz * dz)


class WallOldroydBSDPD(WallModel, OldroydBSDPD):
    """OldroydBSDPD next to planar frozen-particle walls (module docstring).

    Parameters
    ----------
    kernel, eos, eta_s, kT, relaxation_time, eta_p, n_dumbbells, mass, zeta, noise, distribution
        As :class:`OldroydBSDPD`.
    walls : sdpd.boundaries.walls.Channel
        The planar walls (curved walls are not supported).
    beta_max, wall_noise
        As :class:`sdpd.models.wall_sdpd.WallSDPD`.
    """

    def __init__(self, kernel, eos, eta_s, kT, relaxation_time, walls, eta_p=None, n_dumbbells=None, mass=1.0,
                 zeta=0.0, noise="vector", distribution="uniform", beta_max=8.0, wall_noise="fdt"):
        super().__init__(kernel, eos, eta_s, kT, relaxation_time, eta_p=eta_p, n_dumbbells=n_dumbbells, mass=mass,
                         zeta=zeta, noise=noise, distribution=distribution)
        self.walls, self.beta_max, self.wall_noise = check_wall_options("WallOldroydBSDPD", walls, beta_max,
                                                                        wall_noise)
        if getattr(walls, "curved", False):
            raise ValueError("WallOldroydBSDPD: planar walls (Channel) only; curved walls are not supported")
        self.pair_function = wall_oldroyd_pair_3d if kernel.dim == 3 else wall_oldroyd_pair_2d

    def parameters(self, dt: float) -> np.ndarray:
        return wall_parameters(super().parameters(dt), self.beta_max, self.wall_noise)

    def particle_fields(self, state, d, out=None):
        """aux: OldroydBSDPD's eight columns and the signed wall distance."""
        n = d.shape[0]
        if out is None or out.shape != (n, 9):
            out = np.empty((n, 9))
        out[:, :8] = super().particle_fields(state, d)
        out[:, _DIST] = self.walls.signed_distance(state)
        return out

    def to_dict(self) -> dict:
        d = super().to_dict()
        d.update({"type": "wall_oldroyd_b_sdpd", "walls": self.walls.to_dict(), "beta_max": self.beta_max,
                  "wall_noise": self.wall_noise})
        return d

    def __repr__(self):
        return (f"WallOldroydBSDPD(eta_s={self.eta_s}, eta_p={self.eta_p}, relaxation_time={self.relaxation_time}, "
                f"walls={self.walls!r})")
