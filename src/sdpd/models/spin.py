"""Spin SDPD: isothermal SDPD with a particle spin that conserves angular momentum (docs/model.md,
"Spin SDPD").

Each particle carries, besides x_i and v_i, a spin (angular velocity) omega_i [1/time] and a
moment of inertia I_i = c m_i Delta^2 [mass length^2] (c = ``inertia``, Delta = ``spacing``).
The viscous pair force acts on the relative velocity at the pair midpoint,

    u_ij = v_ij + (1/2) r_ij x (omega_i + omega_j)                       [length/time]
    f_ij = -(F_ij/(d_i d_j)) [a u_ij + b e_ij (e_ij . u_ij)] + dp~_ij/dt  (e_ij . u_ij = e_ij . v_ij)
    m_i dv_i/dt  = sum_j [(P_i/d_i^2 + P_j/d_j^2) F_ij r_ij + f_ij]
    I_i domega_i/dt = N_i = -(1/2) sum_j r_ij x f_ij                       [torque]

with the random force of IsothermalSDPD's construction (C), <dp~ dp~^T> = 2 k_B T (F_ij/(d_i d_j))
(a I + b e e^T) dt.  The torque on j from the pair is the same as on i:
-(1/2) r_ji x f_ji = -(1/2) r_ij x f_ij.

The coefficients (:func:`spin_viscous_coefficients`) are not IsothermalSDPD's:

    a = 4 [(D+2) eta/D - zeta],     b = (D+2) (2 zeta - 4 eta/D)          (a + b = 2 D zeta)

Once the spins have relaxed to half the local vorticity, u_ij = E r_ij carries only the strain
rate E of the flow, not its rotation, and the pair friction's stress is
(1/2) [a E + b/(D+2) (tr E I + 2 E)] (docs/model.md, "Spin SDPD"); these a, b make it the
Newtonian stress 2 eta E + (zeta - 2 eta/D) tr E I.  IsothermalSDPD's a, b on u_ij would give
a shear viscosity of eta/2 in 2D (7 eta/12 in 3D), as the torques of Taylor-Couette flow
showed.  With zeta = 0 the friction acts across e_ij only (a + b = 0).

Properties (shown by tests/test_spin_sdpd.py): the total angular momentum
sum_i (r_i x m_i v_i + I_i omega_i) is conserved pair by pair (each pair's orbital change
r_ij x f_ij dt is returned by its two torques); the pair power f_ij . u_ij with the same
friction matrix for the translational and the rotational velocities, so the noise satisfies the
fluctuation-dissipation theorem for both together and <I_i omega_a^2> = k_B T per rotational
component; a rigid rotation v_i = Omega x r_i, omega_i = Omega has u_ij = 0 and is not damped.

This construction follows the structure of Espanol's fluid particle model (PRE 57, 2930, 1998)
and of Mueller, Fedosov & Gompper, J. Comput. Phys. 281, 301 (2015) ("SDPD+a": a spin variable,
torques from the pair friction, DPD-like noise); its coefficients (a, b above, derived here from
the continuum limit, and the inertia I_i = c m_i Delta^2) are this package's, not taken from
that paper, whose equations were not available to check them.

Two dimensions: omega is the z component (a scalar, stored in the z column of the ``omega``
field), r x (omega z) = omega (y, -x), so u_ij = v_ij + (omega_i + omega_j)/2 (y_ij, -x_ij) and
N_i,z = -(1/2) (x_ij f_y - y_ij f_x).  The pair function returns the torque as scalar channels:
one (z) in 2D, three (x, y, z) in 3D.  Integrated by :class:`sdpd.integrators.SpinVerlet`.
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..fields import Field
from ..physics import FASTMATH
from ..physics.eos import EquationOfState
from ..physics.kernels import Kernel
from ..physics.noise import NOISE_DISTRIBUTIONS
from .base import PairModel
from .isothermal import projected_vector_noise, viscous_coefficients

__all__ = ["SpinSDPD", "spin_viscous_coefficients", "spin_friction_factor", "spin_pair_2d", "spin_pair_3d", "midpoint_velocity", "spin_pair_forces", "OMEGA"]

#: the spin field: angular velocity [1/time]; in 2D only its z column is used
OMEGA = Field("omega", "vector", "1/time", "particle spin (angular velocity); 2D: the z column")

# parameter vector layout
_A, _B, _KT2DT, _DIST, _SQAB, _SQA, _HAS_Z = range(7)
# aux columns: 1/d_i, P_i/d_i^2, omega_i (x, y, z)
_INV_D, _PI, _WX, _WY, _WZ = range(5)


def spin_viscous_coefficients(eta: float, zeta: float, dim: int):
    """(a, b) of the spin model (module docstring): a = 4 [(D+2) eta/D - zeta],
    b = (D+2) (2 zeta - 4 eta/D), so that a relaxed-spin flow has shear viscosity eta and bulk
    viscosity zeta [both as eta]."""
    D = dim
    a = 4.0 * ((D + 2) * eta / D - zeta)
    b = (D + 2) * (2.0 * zeta - 4.0 * eta / D)
    return a, b


def spin_friction_factor(eta: float, zeta: float, dim: int) -> float:
    """The pair's largest friction eigenvalue max(a, a + b) of the spin model over that of
    IsothermalSDPD with the same eta, zeta (4 in 2D and 2 in 3D at zeta = 0); it divides the
    viscous time-step limit."""
    a, b = spin_viscous_coefficients(eta, zeta, dim)
    ae, be = viscous_coefficients(eta, zeta, dim)
    er = max(ae, ae + be)
    return max(a, a + b) / er if er > 0 else 1.0


@nb.njit(cache=True, inline="always", fastmath=FASTMATH)
def midpoint_velocity(aux, i, j, dx, dy, dz, vx, vy, vz):
    """u_ij = v_ij + (1/2) r_ij x (omega_i + omega_j) [length/time], the spins in aux columns 2-4."""
    wx = aux[i, _WX] + aux[j, _WX]
    wy = aux[i, _WY] + aux[j, _WY]
    wz = aux[i, _WZ] + aux[j, _WZ]
    return (vx + 0.5 * (dy * wz - dz * wy), vy + 0.5 * (dz * wx - dx * wz),
            vz + 0.5 * (dx * wy - dy * wx))


@nb.njit(cache=True, inline="always", fastmath=FASTMATH)
def spin_pair_forces(p, aux, i, j, dx, dy, dz, r, ux, uy, uz, fk, key, sgn, w, sn):
    """Forces on i from j (conservative, dissipative, random) at the midpoint velocity u and the
    torque -(1/2) r_ij x (f_D + f_R) on i (= on j).  ``w`` scales every part (0: no pair),
    ``sn`` the random force (1 in the bulk; sqrt(beta) or 0 at a wall)."""
    c = w * (aux[i, _PI] + aux[j, _PI]) * fk
    g = fk * aux[i, _INV_D] * aux[j, _INV_D]  # F_ij / (d_i d_j)
    ir = 1.0 / r
    ex = dx * ir
    ey = dy * ir
    ez = dz * ir
    a = p[_A]
    beu = p[_B] * (ex * ux + ey * uy + ez * uz)
    fdx = -w * g * (a * ux + beu * ex)
    fdy = -w * g * (a * uy + beu * ey)
    fdz = -w * g * (a * uz + beu * ez)
    frx = 0.0
    fry = 0.0
    frz = 0.0
    if p[_KT2DT] > 0.0:
        s = w * sn * math.sqrt(p[_KT2DT] * g)  # sqrt(2 kT g / dt)
        frx, fry, frz = projected_vector_noise(key, int(p[_DIST]), sgn, p[_HAS_Z], ex, ey, ez,
                                               s * p[_SQAB], s * p[_SQA])
    tx = fdx + frx
    ty = fdy + fry
    tz = fdz + frz
    nx = -0.5 * (dy * tz - dz * ty)
    ny = -0.5 * (dz * tx - dx * tz)
    nz = -0.5 * (dx * ty - dy * tx)
    return c * dx, c * dy, c * dz, fdx, fdy, fdz, frx, fry, frz, nx, ny, nz


@nb.njit(cache=True, inline="always", fastmath=FASTMATH)
def _spin_pair(p, aux, i, j, dx, dy, dz, r, vx, vy, vz, fk, key, sgn):
    """Forces on i from j (conservative, dissipative, random) and the torque on i (= on j)."""
    ux, uy, uz = midpoint_velocity(aux, i, j, dx, dy, dz, vx, vy, vz)
    return spin_pair_forces(p, aux, i, j, dx, dy, dz, r, ux, uy, uz, fk, key, sgn, 1.0, 1.0)


@nb.njit(cache=True, inline="always", fastmath=FASTMATH)
def spin_pair_2d(p, aux, i, j, dx, dy, dz, r, vx, vy, vz, fk, key, sgn):
    """Pair function of 2D spin SDPD (contract: sdpd.models.base): forces on i from j and one
    scalar channel, the z torque N_z = -(1/2)(x_ij f_y - y_ij f_x) on i and on j."""
    cx, cy, cz, fdx, fdy, fdz, frx, fry, frz, nx, ny, nz = _spin_pair(
        p, aux, i, j, dx, dy, dz, r, vx, vy, vz, fk, key, sgn)
    return cx, cy, cz, fdx, fdy, fdz, frx, fry, frz, nz, nz


@nb.njit(cache=True, inline="always", fastmath=FASTMATH)
def spin_pair_3d(p, aux, i, j, dx, dy, dz, r, vx, vy, vz, fk, key, sgn):
    """Pair function of 3D spin SDPD (contract: sdpd.models.base): forces on i from j and three
    scalar channels, the torque N = -(1/2) r_ij x f_ij (x, y, z) on i and on j."""
    cx, cy, cz, fdx, fdy, fdz, frx, fry, frz, nx, ny, nz = _spin_pair(
        p, aux, i, j, dx, dy, dz, r, vx, vy, vz, fk, key, sgn)
    return cx, cy, cz, fdx, fdy, fdz, frx, fry, frz, nx, nx, ny, ny, nz, nz


class SpinSDPD(PairModel):
    """Isothermal SDPD with particle spin (module docstring; docs/model.md "Spin SDPD").

    Parameters
    ----------
    kernel : Kernel
        Smoothing kernel with support ``rc`` [length], dimension 2 or 3.
    eos : EquationOfState
        P(rho) [pressure].
    eta : float
        Shear viscosity [mass/(length^(D-2) time)], >= 0.
    kT : float
        Thermal energy k_B T [energy], >= 0 (0: no random force).
    spacing : float
        The length Delta [length] of the moment of inertia (the initial particle spacing).
    zeta : float
        Bulk viscosity [as eta], default 0, at most (D+2) eta/D.
    inertia : float
        c > 0 in I_i = c m_i Delta^2 (default 0.5).
    distribution : {"uniform", "gaussian"}
        Unit-variance random numbers.
    """

    def __init__(self, kernel: Kernel, eos: EquationOfState, eta: float, kT: float, spacing: float,
                 zeta: float = 0.0, inertia: float = 0.5, distribution: str = "uniform"):
        if not isinstance(kernel, Kernel):
            raise TypeError(f"SpinSDPD: kernel must be a Kernel, got {type(kernel).__name__}")
        if not isinstance(eos, EquationOfState):
            raise TypeError(f"SpinSDPD: eos must be an EquationOfState, got {type(eos).__name__}")
        for name, val in (("eta", eta), ("kT", kT), ("zeta", zeta)):
            if not (math.isfinite(float(val)) and float(val) >= 0):
                raise ValueError(f"SpinSDPD: {name} must be finite and >= 0, got {val!r}")
        for name, val in (("spacing", spacing), ("inertia", inertia)):
            if not (math.isfinite(float(val)) and float(val) > 0):
                raise ValueError(f"SpinSDPD: {name} must be finite and > 0, got {val!r}")
        if distribution not in NOISE_DISTRIBUTIONS:
            raise ValueError(f"SpinSDPD: distribution must be one of {sorted(NOISE_DISTRIBUTIONS)}, "
                             f"got {distribution!r}")
        self.kernel, self.eos = kernel, eos
        self.eta, self.kT, self.zeta = float(eta), float(kT), float(zeta)
        self.spacing, self.inertia, self.distribution = float(spacing), float(inertia), distribution
        D = kernel.dim
        if self.zeta > (D + 2) * self.eta / D:
            raise ValueError(f"SpinSDPD: zeta = {zeta} exceeds (D+2) eta/D = {(D + 2) * self.eta / D:g}; the "
                             f"friction across e_ij, a = 4 [(D+2) eta/D - zeta], would be negative")
        self.a, self.b = spin_viscous_coefficients(self.eta, self.zeta, D)
        if self.a + self.b < 0:  # round-off at zeta = 0: a + b = 2 D zeta
            self.b = -self.a
        self.pair_function = spin_pair_3d if D == 3 else spin_pair_2d
        #: the torque components returned per pair: z in 2D, x, y, z in 3D
        self.scalar_channels = 3 if D == 3 else 1

    @property
    def rho0(self) -> float:
        return self.eos.rho0

    @property
    def spin_components(self) -> tuple:
        """The columns of ``omega`` that evolve: (2,) in 2D, (0, 1, 2) in 3D."""
        return (0, 1, 2) if self.dim == 3 else (2,)

    def fields(self):
        return (OMEGA,)

    def moments_of_inertia(self, state) -> np.ndarray:
        """I_i = c m_i Delta^2 [mass length^2] (N,)."""
        return self.inertia * self.spacing ** 2 * state.mass

    def spins(self, state) -> np.ndarray:
        """The (N, 3) ``omega`` field of ``state`` (zeros, declared, if it has none yet)."""
        if "omega" not in state.extra:
            state.declare_field(OMEGA, np.zeros((state.N, 3)))
        return state.extra["omega"]

    def parameters(self, dt: float) -> np.ndarray:
        p = np.zeros(7)
        p[_A], p[_B] = self.a, self.b
        p[_KT2DT] = 2.0 * self.kT / dt
        p[_DIST] = NOISE_DISTRIBUTIONS[self.distribution]
        p[_SQAB] = math.sqrt(max(self.a + self.b, 0.0))
        p[_SQA] = math.sqrt(self.a)
        p[_HAS_Z] = 1.0 if self.dim == 3 else 0.0
        return p

    def particle_fields(self, state, d, out=None):
        """aux[:, 0] = 1/d_i, aux[:, 1] = P_i/d_i^2, aux[:, 2:5] = omega_i (2D: x, y columns 0)."""
        n = d.shape[0]
        if out is None or out.shape != (n, 5):
            out = np.empty((n, 5))
        inv_d = 1.0 / d
        out[:, _INV_D] = inv_d
        out[:, _PI] = self.eos.pressure(state.mass * d) * inv_d * inv_d
        w = self.spins(state)
        if self.dim == 3:
            out[:, _WX:] = w
        else:
            out[:, _WX:_WZ] = 0.0
            out[:, _WZ] = w[:, 2]
        return out

    def pressures(self, state, d):
        return self.eos.pressure(state.mass * d)

    def spin_relaxation_rate(self) -> float:
        """lambda = a/(c rho0 Delta^2) (2D; 3D: 2/3 of it) [1/time]: the continuum rate at which a
        spin relaxes to half the vorticity (docs/model.md, "Spin SDPD", property (iv))."""
        lam = self.a / (self.inertia * self.eos.rho0 * self.spacing ** 2)
        return lam if self.dim == 2 else 2.0 * lam / 3.0

    def pair_friction_coefficient(self, dim: int) -> float:
        """c = max(a, a + b) of the spin model's coefficients (:func:`spin_friction_factor` x the
        ER model's at the same eta, zeta: 4 in 2D, 2 in 3D at zeta = 0)."""
        a, b = spin_viscous_coefficients(self.eta, self.zeta, dim)
        return max(a, a + b)

    def timestep_limits(self, state, forces=None, d=None, vmax=None, amax=None) -> dict:
        """The limits of :meth:`PairModel.timestep_limits` (with this model's friction
        coefficient), the viscous one at most 0.5/lambda (:meth:`spin_relaxation_rate`)."""
        out = super().timestep_limits(state, forces, d=d, vmax=vmax, amax=amax)
        lam = self.spin_relaxation_rate()
        if lam > 0:
            out["viscous"] = min(out["viscous"], 0.5 / lam)
        out["limit"] = min(v for k, v in out.items() if k != "limit")
        return out

    def free_energy(self, state, d):
        """sum_i Psi(V_i), V_i = 1/d_i (docs/model.md)."""
        return float(np.sum(self.eos.free_energy(1.0 / d, state.mass)))

    def spin_angular_momenta(self, state) -> np.ndarray:
        """I_i omega_i [mass length^2/time]: (N, 3) in 3D, the (N,) z components in 2D."""
        s = self.moments_of_inertia(state)[:, None] * self.spins(state)
        return s if self.dim == 3 else s[:, 2].copy()

    def particle_torques(self, state, sc) -> np.ndarray:
        """(N, 3) torques N_i [force length] from the scalar channels of the last pass (2D: z only)."""
        out = np.zeros((state.N, 3))
        for k, a in enumerate(self.spin_components):
            out[:, a] = sc[:, k]
        return out

    def spin_kinetic_energy(self, state) -> float:
        """(1/2) sum_i I_i ``|omega_i|^2`` [energy] over the evolving components."""
        w = self.spins(state)[:, list(self.spin_components)]
        return 0.5 * float(np.sum(self.moments_of_inertia(state)[:, None] * w * w))

    def to_dict(self) -> dict:
        return {"type": "spin_sdpd", "kernel": self.kernel.to_dict(), "eos": self.eos.to_dict(),
                "eta": self.eta, "zeta": self.zeta, "kT": self.kT, "spacing": self.spacing,
                "inertia": self.inertia, "distribution": self.distribution}

    def __repr__(self):
        return (f"SpinSDPD({self.kernel!r}, {self.eos!r}, eta={self.eta}, zeta={self.zeta}, kT={self.kT}, "
                f"spacing={self.spacing}, inertia={self.inertia}, distribution={self.distribution!r})")
