"""Central-force and spin SDPD next to frozen-particle walls (docs/walls-and-flows.md, "Walls with
the angular-momentum-conserving variants").

Both use Morris's construction of :class:`~sdpd.models.wall_sdpd.WallSDPD` (Morris, Fox & Zhu
1997): for a fluid particle A and a wall particle B at distances d_A, d_B from the surface,

    beta = min(beta_max, 1 + d_B/d_A),

the pair friction acts on beta times the relative velocity and the random force is scaled by
sqrt(beta) (``wall_noise="fdt"``) or dropped (``"none"``), so that the pair's friction matrix
is beta times the bulk one and its noise obeys the fluctuation-dissipation theorem with the
wall a reservoir moving rigidly.  Wall-wall pairs exert nothing; the conservative force is the
bulk one.

**Central** (:class:`WallCentralSDPD`, :func:`central_wall_pair`)::

    F^D_AB = -beta b~_AB (e_AB . v_AB) e_AB,     F^R_AB = sqrt(beta) sqrt(2 k_B T b~_AB / dt) xi_AB e_AB

A wall's rigid rotation adds Omega x r_AB to v_AB, which is perpendicular to e_AB: the central
friction does not see it, and one pair function serves planar and curved, moving walls
(e_AB . v_AB = e_AB . (v_A - u_w(x_A)), u_w the wall's rigid velocity field).  Every pair force
stays along e_AB, so the torque the fluid exerts on a wall is returned exactly by the fluid's
change of angular momentum.

**Spin** (:class:`WallSpinSDPD`, :func:`spin_wall_pair_2d`, :func:`spin_wall_pair_3d`): a wall
particle's spin is its wall's angular velocity Omega (0 for planar walls; written into the
``omega`` field of the wall particles at every pass).  The friction acts on

    beta u_AB,     u_AB = v_AB + (1/2) r_AB x (omega_A + Omega),

which vanishes for fluid moving rigidly with the wall (v_A = u_w(x_A), omega_A = Omega); the
torque -(1/2) r_AB x f_AB goes to the fluid particle's spin and to the wall particle's, and
:class:`sdpd.boundaries.curved.WallTorqueLogger` adds the latter to the wall's torque.  The
factor beta multiplies the whole midpoint velocity, spins included, so the friction matrix of
(v_A, omega_A) keeps the bulk's symmetric structure and sqrt(beta) noise satisfies the FDT.  (A
ghost-spin extrapolation, the wall particle taking the fluid's spin, would give
beta (v_A - u_w) + r_AB x (omega_A - Omega), whose friction is not symmetric in (v_A, omega_A);
for the typical beta ~ 2 of a particle next to the surface the two coincide.)
"""
from __future__ import annotations

import numba as nb
import numpy as np

from ..physics import FASTMATH
from .central import CentralSDPD, central_pair
from .spin import SpinSDPD, midpoint_velocity, spin_pair_forces
from .wall_sdpd import WALL_NOISE, WallModel, check_wall_options, morris_factors

__all__ = ["WallCentralSDPD", "WallSpinSDPD", "central_wall_pair", "spin_wall_pair_2d",
           "spin_wall_pair_3d"]

# parameter slots after each model's own, and the aux column of the signed distance
_C_BETA, _C_NOISE, _C_S = 3, 4, 2
_S_BETA, _S_NOISE, _S_S = 7, 8, 5


@nb.njit(cache=True, inline="always", fastmath=FASTMATH)
def central_wall_pair(p, aux, i, j, dx, dy, dz, r, vx, vy, vz, fk, key, sgn):
    """Central-force pair with Morris walls on i from j (contract: sdpd.models.base); aux
    columns 0-1 as CentralSDPD, 2 = the signed distance to the walls."""
    w, beta, sn, _k = morris_factors(p, aux, i, j, _C_S, _C_BETA, _C_NOISE)
    cx, cy, cz, ex, ey, ez, gx, gy, gz = central_pair(
        p, aux, i, j, dx, dy, dz, r, beta * vx, beta * vy, beta * vz, fk, key, sgn)
    wn = w * sn
    return w * cx, w * cy, w * cz, w * ex, w * ey, w * ez, wn * gx, wn * gy, wn * gz


@nb.njit(cache=True, inline="always", fastmath=FASTMATH)
def _spin_wall_pair(p, aux, i, j, dx, dy, dz, r, vx, vy, vz, fk, key, sgn):
    w, beta, sn, _k = morris_factors(p, aux, i, j, _S_S, _S_BETA, _S_NOISE)
    ux, uy, uz = midpoint_velocity(aux, i, j, dx, dy, dz, vx, vy, vz)
    return spin_pair_forces(p, aux, i, j, dx, dy, dz, r, beta * ux, beta * uy, beta * uz, fk, key,
                            sgn, w, sn)


@nb.njit(cache=True, inline="always", fastmath=FASTMATH)
def spin_wall_pair_2d(p, aux, i, j, dx, dy, dz, r, vx, vy, vz, fk, key, sgn):
    """2D spin pair with Morris walls (contract: sdpd.models.base): forces on i from j and the z
    torque on i and on j; aux columns 0-4 as SpinSDPD, 5 = the signed distance."""
    cx, cy, cz, fdx, fdy, fdz, frx, fry, frz, nx, ny, nz = _spin_wall_pair(
        p, aux, i, j, dx, dy, dz, r, vx, vy, vz, fk, key, sgn)
    return cx, cy, cz, fdx, fdy, fdz, frx, fry, frz, nz, nz


@nb.njit(cache=True, inline="always", fastmath=FASTMATH)
def spin_wall_pair_3d(p, aux, i, j, dx, dy, dz, r, vx, vy, vz, fk, key, sgn):
    """3D spin pair with Morris walls (contract: sdpd.models.base): forces on i from j and the
    torque (x, y, z) on i and on j; aux columns 0-4 as SpinSDPD, 5 = the signed distance."""
    cx, cy, cz, fdx, fdy, fdz, frx, fry, frz, nx, ny, nz = _spin_wall_pair(
        p, aux, i, j, dx, dy, dz, r, vx, vy, vz, fk, key, sgn)
    return cx, cy, cz, fdx, fdy, fdz, frx, fry, frz, nx, nx, ny, ny, nz, nz


class WallCentralSDPD(WallModel, CentralSDPD):
    """Central-force SDPD (:class:`CentralSDPD`) next to frozen-particle walls (module docstring).

    Parameters
    ----------
    kernel, eos, eta, kT, distribution
        As :class:`CentralSDPD` (eta [mass/(length^(D-2) time)], kT [energy]).
    walls : sdpd.boundaries.walls.Channel or sdpd.boundaries.curved.CurvedWalls
        Wall geometry with ``signed_distance(state)`` [length] and ``wall_types``.
    beta_max : float
        Cap of the Morris factor beta = 1 + d_B/d_A (default 8), >= 1.
    wall_noise : {"fdt", "none"}
        Random force on fluid-wall pairs: scaled by sqrt(beta) (default) or off.
    """

    pair_function = central_wall_pair

    def __init__(self, kernel, eos, eta, kT, walls, distribution="uniform", beta_max=8.0, wall_noise="fdt"):
        super().__init__(kernel, eos, eta, kT, distribution=distribution)
        self.walls, self.beta_max, self.wall_noise = check_wall_options(
            "WallCentralSDPD", walls, beta_max, wall_noise)

    def parameters(self, dt: float) -> np.ndarray:
        p = np.zeros(5)
        p[:3] = super().parameters(dt)
        p[_C_BETA] = self.beta_max
        p[_C_NOISE] = WALL_NOISE[self.wall_noise]
        return p

    def particle_fields(self, state, d, out=None):
        """aux[:, 0:2] as :meth:`CentralSDPD.particle_fields`, aux[:, 2] = the signed distance
        to the walls [length] (> 0 fluid, < 0 wall)."""
        n = d.shape[0]
        if out is None or out.shape != (n, 3):
            out = np.empty((n, 3))
        out[:, :2] = super().particle_fields(state, d, None)
        out[:, _C_S] = self.walls.signed_distance(state)
        return out

    def to_dict(self) -> dict:
        d = super().to_dict()
        d.update({"type": "wall_central_sdpd", "walls": self.walls.to_dict(), "beta_max": self.beta_max,
                  "wall_noise": self.wall_noise})
        return d

    def __repr__(self):
        return (f"WallCentralSDPD(eta={self.eta}, kT={self.kT}, walls={self.walls!r}, "
                f"beta_max={self.beta_max}, wall_noise={self.wall_noise!r})")


class WallSpinSDPD(WallModel, SpinSDPD):
    """Spin SDPD (:class:`SpinSDPD`) next to frozen-particle walls (module docstring); integrate
    with :class:`sdpd.integrators.SpinVerlet`.

    Parameters
    ----------
    kernel, eos, eta, kT, spacing, zeta, inertia, distribution
        As :class:`SpinSDPD` (spacing Delta [length] of I_i = c m_i Delta^2).
    walls : sdpd.boundaries.walls.Channel or sdpd.boundaries.curved.CurvedWalls
        Wall geometry with ``signed_distance(state)`` [length] and ``wall_types``; curved walls
        also give ``angular_velocities(state)`` [1/time], the wall particles' spins.
    beta_max : float
        Cap of the Morris factor (default 8), >= 1.
    wall_noise : {"fdt", "none"}
        Random force on fluid-wall pairs: scaled by sqrt(beta) (default) or off.
    """

    def __init__(self, kernel, eos, eta, kT, spacing, walls, zeta=0.0, inertia=0.5, distribution="uniform",
                 beta_max=8.0, wall_noise="fdt"):
        super().__init__(kernel, eos, eta, kT, spacing, zeta=zeta, inertia=inertia, distribution=distribution)
        self.walls, self.beta_max, self.wall_noise = check_wall_options(
            "WallSpinSDPD", walls, beta_max, wall_noise)
        self.pair_function = spin_wall_pair_3d if kernel.dim == 3 else spin_wall_pair_2d

    def parameters(self, dt: float) -> np.ndarray:
        p = np.zeros(9)
        p[:7] = super().parameters(dt)
        p[_S_BETA] = self.beta_max
        p[_S_NOISE] = WALL_NOISE[self.wall_noise]
        return p

    def wall_spins(self, state) -> np.ndarray:
        """(N, 3): each wall particle's spin, its wall's angular velocity [1/time] (0 for the
        fluid and for walls without rotation)."""
        if getattr(self.walls, "curved", False):
            return self.walls.angular_velocities(state)
        return np.zeros((state.N, 3))

    def particle_fields(self, state, d, out=None):
        """The wall particles' spins set to their walls' Omega, then aux[:, 0:5] as
        :meth:`SpinSDPD.particle_fields` and aux[:, 5] = the signed distance [length]."""
        n = d.shape[0]
        if out is None or out.shape != (n, 6):
            out = np.empty((n, 6))
        wall = np.isin(state.type, np.asarray(self.walls.wall_types))
        if wall.any():
            self.spins(state)[wall] = self.wall_spins(state)[wall]
        out[:, :5] = super().particle_fields(state, d, None)
        out[:, _S_S] = self.walls.signed_distance(state)
        return out

    def to_dict(self) -> dict:
        d = super().to_dict()
        d.update({"type": "wall_spin_sdpd", "walls": self.walls.to_dict(), "beta_max": self.beta_max,
                  "wall_noise": self.wall_noise})
        return d

    def __repr__(self):
        return (f"WallSpinSDPD(eta={self.eta}, zeta={self.zeta}, kT={self.kT}, spacing={self.spacing}, "
                f"inertia={self.inertia}, walls={self.walls!r}, beta_max={self.beta_max}, "
                f"wall_noise={self.wall_noise!r})")
