"""Central-force isothermal SDPD (docs/model.md, "Central-force SDPD"; review Eq. (14)).

The Español-Revenga friction of :class:`~sdpd.models.isothermal.IsothermalSDPD` has a part
a v_ij along the relative velocity, which is not along e_ij: the pair forces are not central
and the total angular momentum is not conserved.  This variant keeps the conservative force
and puts friction and noise along e_ij only, so that every pair force is parallel to r_ij and
sum_i r_i x F_i = 0 pair by pair (Hu & Adams, Phys. Fluids 18, 101702, 2006; Bian, Litvinov,
Qian, Ellero & Adams, Phys. Fluids 24, 012002, 2012; review Eq. (14)).

With number densities d_i = sum_j W_ij (self term included), F_ij = -W'(r_ij)/r_ij >= 0,
e_ij = r_ij/r_ij, v_ij = v_i - v_j and D the dimension::

    m_i dv_i/dt = sum_j (P_i/d_i^2 + P_j/d_j^2) F_ij r_ij                  (conservative)
                - sum_j b~_ij (e_ij . v_ij) e_ij                            (dissipative)
                + sum_j sqrt(2 k_B T b~_ij / dt) xi_ij e_ij                  (random)

    b~_ij = (D+2) eta (1/d_i^2 + 1/d_j^2) F_ij       [mass/time]

xi_ij = xi_ji is one unit-variance number per pair and step (the pair-keyed generator of
:mod:`sdpd.physics.noise`); since e_ji = -e_ij the random force is antisymmetric without a sign.
Fluctuation-dissipation: <F^R_ij F^R_ij^T> dt = 2 k_B T b~_ij e_ij e_ij^T, the friction matrix
of the pair being b~_ij e_ij e_ij^T.

The coefficient b~_ij is the review's Eq. (14), b_ij = -(D+2) eta (1/d_i^2 + 1/d_j^2) W'_ij/r_ij,
with the ER coefficient a_ij set to zero; the review attributes this angular-momentum-conserving
form to Bian et al. 2012 and Hu & Adams 2006 (a particular SPH discretisation of the viscous term).
Checked here against the review's equation and against the open Mirheo implementation, which
uses the same friction and noise with D + 2 = 5 fixed (the 3D case); the coefficients of the two
original papers themselves were not available to compare.

In the continuum limit (1/d_i^2 + 1/d_j^2 ~ 2/d^2, the map of docs/model.md with a = 0,
b = 2(D+2) eta) the friction gives the shear viscosity eta and a **bulk viscosity fixed by
eta**, zeta = (D+2) eta / D (5 eta/3 in 3D, 2 eta in 2D): there is no free zeta, so the model
takes none.

Time step: the pair's largest friction eigenvalue is 2 (D+2) eta F/d^2 here against the ER
model's (a+b) F/d^2 = (D+2)(D-1) eta F/(D d^2) (zeta = 0), a ratio 2D/(D-1) (3 in 3D, 4 in 2D);
the viscous limit is the ER one divided by that ratio (:meth:`CentralSDPD.timestep_limits`).

Only the isothermal form is provided (no thermal variant with T_i T_j/(T_i + T_j) amplitudes).
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..physics import FASTMATH
from ..physics.eos import EquationOfState
from ..physics.kernels import Kernel
from ..physics.noise import NOISE_DISTRIBUTIONS, normal3
from .base import PairModel

__all__ = ["CentralSDPD", "central_pair", "central_friction_factor"]

# parameter vector layout
_BT, _KT2DT, _DIST = range(3)


def central_friction_factor(dim: int) -> float:
    """2D/(D-1): the pair's largest friction eigenvalue of the central model over the ER
    model's (zeta = 0); it divides the viscous time-step limit."""
    return 2.0 * dim / (dim - 1)


@nb.njit(cache=True, inline="always", fastmath=FASTMATH)
def central_pair(p, aux, i, j, dx, dy, dz, r, vx, vy, vz, fk, key, sgn):
    """Pair force of central-force SDPD on i from j (contract: sdpd.models.base); aux[:, 0] =
    1/d^2, aux[:, 1] = P/d^2.  Every part is along e_ij."""
    c = (aux[i, 1] + aux[j, 1]) * fk
    bt = p[_BT] * (aux[i, 0] + aux[j, 0]) * fk  # b~_ij = (D+2) eta (1/d_i^2 + 1/d_j^2) F_ij
    ir = 1.0 / r
    ex = dx * ir
    ey = dy * ir
    ez = dz * ir
    ev = ex * vx + ey * vy + ez * vz
    fd = -bt * ev
    fr = 0.0
    if p[_KT2DT] > 0.0:
        xi, _u1, _u2 = normal3(key, int(p[_DIST]))  # symmetric: e_ij carries the sign
        fr = math.sqrt(p[_KT2DT] * bt) * xi  # sqrt(2 kT b~ / dt) xi
    return (c * dx, c * dy, c * dz, fd * ex, fd * ey, fd * ez, fr * ex, fr * ey, fr * ez)


class CentralSDPD(PairModel):
    """Central-force isothermal SDPD (module docstring; docs/model.md).

    Parameters
    ----------
    kernel : Kernel
        Smoothing kernel with support ``rc`` [length] and dimension (2 or 3).
    eos : EquationOfState
        P(rho) [pressure] with reference density ``eos.rho0`` [mass/length^D].
    eta : float
        Shear viscosity [mass/(length^(D-2) time)], >= 0.  The bulk viscosity follows from it,
        ``zeta = (D+2) eta / D`` (attribute :attr:`zeta`); it cannot be chosen.
    kT : float
        Thermal energy k_B T [energy], >= 0; 0 switches the random force off.
    distribution : {"uniform", "gaussian"}
        Random numbers: unit-variance uniform (default) or Gaussian.
    """

    pair_function = central_pair

    def __init__(self, kernel: Kernel, eos: EquationOfState, eta: float, kT: float,
                 distribution: str = "uniform"):
        if not isinstance(kernel, Kernel):
            raise TypeError(f"CentralSDPD: kernel must be a Kernel, got {type(kernel).__name__}")
        if not isinstance(eos, EquationOfState):
            raise TypeError(f"CentralSDPD: eos must be an EquationOfState, got {type(eos).__name__}")
        for name, val in (("eta", eta), ("kT", kT)):
            if not (math.isfinite(float(val)) and float(val) >= 0):
                raise ValueError(f"CentralSDPD: {name} must be finite and >= 0, got {val!r}")
        if distribution not in NOISE_DISTRIBUTIONS:
            raise ValueError(f"CentralSDPD: distribution must be one of {sorted(NOISE_DISTRIBUTIONS)}, "
                             f"got {distribution!r}")
        self.kernel, self.eos = kernel, eos
        self.eta, self.kT, self.distribution = float(eta), float(kT), distribution
        D = kernel.dim
        #: the coefficient (D+2) eta of b~_ij [mass/(length^(D-2) time)]
        self.b = (D + 2) * self.eta
        #: the implied bulk viscosity (D+2) eta / D [same units as eta]
        self.zeta = (D + 2) * self.eta / D

    @property
    def rho0(self) -> float:
        return self.eos.rho0

    def parameters(self, dt: float) -> np.ndarray:
        p = np.zeros(3)
        p[_BT] = self.b
        p[_KT2DT] = 2.0 * self.kT / dt
        p[_DIST] = NOISE_DISTRIBUTIONS[self.distribution]
        return p

    def particle_fields(self, state, d, out=None):
        """aux[:, 0] = 1/d_i^2, aux[:, 1] = P_i / d_i^2 with P_i = P(m_i d_i)."""
        n = d.shape[0]
        if out is None or out.shape != (n, 2):
            out = np.empty((n, 2))
        P = self.eos.pressure(state.mass * d)
        inv_d2 = 1.0 / (d * d)
        out[:, 0] = inv_d2
        out[:, 1] = P * inv_d2
        return out

    def pressures(self, state, d):
        return self.eos.pressure(state.mass * d)

    def free_energy(self, state, d):
        """sum_i Psi(V_i), V_i = 1/d_i (docs/model.md)."""
        return float(np.sum(self.eos.free_energy(1.0 / d, state.mass)))

    def pair_friction_coefficient(self, dim: int) -> float:
        """c = 2 (D+2) eta: b~_ij = c F_ij/d^2 at d_i = d_j, :func:`central_friction_factor` x the
        ER model's (zeta = 0); the viscous limit of :meth:`PairModel.timestep_limits` is then
        0.125 Delta^2 (D-1) / (2D nu)."""
        return 2.0 * (dim + 2) * self.eta

    def to_dict(self) -> dict:
        return {"type": "central_sdpd", "kernel": self.kernel.to_dict(), "eos": self.eos.to_dict(),
                "eta": self.eta, "kT": self.kT, "distribution": self.distribution}

    def __repr__(self):
        return (f"CentralSDPD({self.kernel!r}, {self.eos!r}, eta={self.eta}, kT={self.kT}, "
                f"distribution={self.distribution!r})")
