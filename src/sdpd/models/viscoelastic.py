"""Viscoelastic SDPD: an Oldroyd-B fluid with thermal fluctuations of the conformation tensor
(Vazquez-Quesada, Ellero & Espanol, Phys. Rev. E 79, 056707, 2009; review Eqs. (20)-(24);
docs/viscoelastic.md).

Each particle carries, besides x_i and v_i, the conformation tensor c_i (symmetric, positive
definite, D x D) of the N_p elastic dumbbells it contains.  With the isothermal SDPD pair terms
of :class:`sdpd.models.IsothermalSDPD` for the pressure and the solvent viscosity eta_s::

    kappa_i^ab = (1/d_i) sum_j v_ij^a r_ij^b F_ij                    (SPH estimate of dv^a/dx^b)
    tau_i      = G_i (c_i - I),     G_i = (eta_p / lambda) rho_i / rho0     (polymer stress)
    m_i dv_i   = sum_j [(P_i/d_i^2 + P_j/d_j^2) r_ij - (tau_i/d_i^2 + tau_j/d_j^2) . r_ij] F_ij dt
                 + solvent friction and noise (IsothermalSDPD with eta = eta_s)
    dc_i       = [kappa_i c_i + c_i kappa_i^T + (1/lambda)(c_eq - c_i)] dt + dc~_i
    dc~_i      = (lambda N_p)^(-1/2) [L_i dW_i + dW_i^T L_i^T],   L_i L_i^T = c_i   (Ito)
    c_eq       = (1 + (D + 1)/N_p) I

dW_i is a D x D matrix of independent Wiener increments per particle.  The relaxation toward
c_eq rather than I is the Ito drift (D + 1)/(lambda N_p) I of the noise: with it the stationary
law of c_i at rest is the Wishart distribution proportional to (det c)^(N_p/2) exp(-N_p tr c / 2)
= exp(S_p / k_B), the exponential of the dumbbells' entropy S_p = (N_p k_B / 2)[tr(I - c) + ln det c]
(review Eq. (22)), with <c> = c_eq and Var(c_xy) = (N_p + D + 1)/N_p^2.  The model's fluctuation-
dissipation pairing sets G_i = N_p d_i k_B T, so

* ``n_dumbbells=N_p`` (k_B T > 0): the fluctuating fluid, eta_p = N_p (rho0/m) k_B T lambda;
* ``eta_p=...``: the deterministic Oldroyd-B fluid (N_p -> infinity at fixed N_p k_B T), no
  noise on c and c_eq = I; the solvent keeps the noise of k_B T (0: deterministic SPH).

The velocity gradient is weighted by 1/d_i, not by the 1/d_j of the review's Eq. (20) as printed
(the usual SPH gradient, sum_j V_j ...): with 1/d_i the elastic free-energy change that kappa
drives, sum_i tr(kappa_i tau_i)/d_i, is exactly minus the power of the polymer forces
(tau_i/d_i^2 + tau_j/d_j^2) of the momentum equation, pair by pair, as the pressure's
P_i/d_i^2 is paired with dV_i/dt = (1/d_i^2) sum_j F_ij r_ij . v_ij (tr kappa_i = d_i dV_i/dt);
with 1/d_j the two differ where d_i != d_j.  Both are the same gradient in the continuum.

For N_p -> infinity the first form becomes the second (the review's large-scale limit).  Positive
definiteness: the deformation step is c <- (I + dt kappa) c (I + dt kappa)^T and the relaxation
is exact, both of which keep c positive definite; only the noise can break it, and a step that
does stops the run (:class:`ConformationError`, naming the particle).  Integrated by
:class:`sdpd.integrators.ViscoelasticVerlet`.

The pair function returns the velocity gradient as D^2 scalar channels (ab in row-major order).
The aux array holds 1/d_i, P_i/d_i^2 (IsothermalSDPD's layout) and tau_i/d_i^2 (xx, yy, zz, xy,
xz, yz).
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..errors import SimulationError
from ..fields import Field
from ..physics import FASTMATH
from ..physics.eos import EquationOfState
from ..physics.kernels import Kernel
from .isothermal import IsothermalSDPD, isothermal_pair

__all__ = ["OldroydBSDPD", "ConformationError", "CONFORMATION", "CONFORMATION_INCREMENT", "oldroyd_pair_2d", "oldroyd_pair_3d",
           "to_matrices", "from_matrices"]

#: the conformation tensor field (xx, yy, zz, xy, xz, yz); dimensionless, I at rest
CONFORMATION = Field("conformation", "sym_tensor", "", "conformation tensor c of the particle's dumbbells "
                     "(xx, yy, zz, xy, xz, yz); about I at rest")
#: the last step's increment of c, c(t) - c(t - dt), which extrapolates c to the next force pass
CONFORMATION_INCREMENT = Field("conformation_increment", "sym_tensor", "", "the last step's change of the "
                               "conformation tensor (xx, yy, zz, xy, xz, yz), for the force's extrapolation")
_TXX, _TYY, _TZZ, _TXY, _TXZ, _TYZ = range(2, 8)   # aux columns of tau_i / d_i^2


class ConformationError(SimulationError):
    """A conformation tensor lost positive definiteness (the noise step was too large)."""


@nb.njit(cache=True, inline="always", fastmath=FASTMATH)
def _polymer_force(aux, i, j, dx, dy, dz, fk):
    """-(tau_i/d_i^2 + tau_j/d_j^2) . r_ij F_ij: the polymer part of the conservative force on i."""
    txx = aux[i, _TXX] + aux[j, _TXX]
    tyy = aux[i, _TYY] + aux[j, _TYY]
    tzz = aux[i, _TZZ] + aux[j, _TZZ]
    txy = aux[i, _TXY] + aux[j, _TXY]
    txz = aux[i, _TXZ] + aux[j, _TXZ]
    tyz = aux[i, _TYZ] + aux[j, _TYZ]
    return (-fk * (txx * dx + txy * dy + txz * dz), -fk * (txy * dx + tyy * dy + tyz * dz),
            -fk * (txz * dx + tyz * dy + tzz * dz))


@nb.njit(cache=True, inline="always", fastmath=FASTMATH)
def oldroyd_pair_2d(p, aux, i, j, dx, dy, dz, r, vx, vy, vz, fk, key, sgn):
    """Pair force on i from j and the four velocity-gradient channels (xx, xy, yx, yy) of i and j."""
    cx, cy, cz, fdx, fdy, fdz, frx, fry, frz = isothermal_pair(p, aux, i, j, dx, dy, dz, r, vx, vy, vz, fk, key, sgn)
    px, py, pz = _polymer_force(aux, i, j, dx, dy, dz, fk)
    wi = fk * aux[i, 0]   # F_ij / d_i: i's gradient sum (module docstring)
    wj = fk * aux[j, 0]
    return (cx + px, cy + py, cz + pz, fdx, fdy, fdz, frx, fry, frz,
            wi * vx * dx, wj * vx * dx, wi * vx * dy, wj * vx * dy,
            wi * vy * dx, wj * vy * dx, wi * vy * dy, wj * vy * dy)


@nb.njit(cache=True, inline="always", fastmath=FASTMATH)
def oldroyd_pair_3d(p, aux, i, j, dx, dy, dz, r, vx, vy, vz, fk, key, sgn):
    """Pair force on i from j and the nine velocity-gradient channels (ab row-major) of i and j."""
    cx, cy, cz, fdx, fdy, fdz, frx, fry, frz = isothermal_pair(p, aux, i, j, dx, dy, dz, r, vx, vy, vz, fk, key, sgn)
    px, py, pz = _polymer_force(aux, i, j, dx, dy, dz, fk)
    wi = fk * aux[i, 0]
    wj = fk * aux[j, 0]
    return (cx + px, cy + py, cz + pz, fdx, fdy, fdz, frx, fry, frz,
            wi * vx * dx, wj * vx * dx, wi * vx * dy, wj * vx * dy, wi * vx * dz, wj * vx * dz,
            wi * vy * dx, wj * vy * dx, wi * vy * dy, wj * vy * dy, wi * vy * dz, wj * vy * dz,
            wi * vz * dx, wj * vz * dx, wi * vz * dy, wj * vz * dy, wi * vz * dz, wj * vz * dz)


_SYM_INDEX = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))


def to_matrices(c6) -> np.ndarray:
    """(N, 3, 3) symmetric matrices from (N, 6) components xx, yy, zz, xy, xz, yz."""
    c6 = np.asarray(c6, dtype=float)
    out = np.empty(c6.shape[:-1] + (3, 3))
    for k, (a, b) in enumerate(_SYM_INDEX):
        out[..., a, b] = out[..., b, a] = c6[..., k]
    return out


def from_matrices(c) -> np.ndarray:
    """(N, 6) components xx, yy, zz, xy, xz, yz of (N, 3, 3) matrices (symmetrised)."""
    c = np.asarray(c, dtype=float)
    return np.stack([0.5 * (c[..., a, b] + c[..., b, a]) for a, b in _SYM_INDEX], axis=-1)


class OldroydBSDPD(IsothermalSDPD):
    """Isothermal SDPD with an Oldroyd-B polymer stress and conformation noise (module docstring).

    Parameters
    ----------
    kernel, eos, kT, zeta, noise, distribution
        As :class:`IsothermalSDPD`; ``kT`` [energy] is the temperature of the solvent noise and,
        with ``n_dumbbells``, of the conformation noise.
    eta_s : float
        Solvent shear viscosity [mass/(length^(D-2) time)], >= 0.
    relaxation_time : float
        lambda [time], > 0.
    eta_p : float, optional
        Polymer viscosity [as eta_s], > 0: the deterministic Oldroyd-B fluid (no ``n_dumbbells``).
    n_dumbbells : float, optional
        N_p, dumbbells per particle, > 0: the fluctuating fluid, eta_p = N_p (rho0/m) k_B T lambda
        with m the particle mass (needs kT > 0).  Give exactly one of ``eta_p`` and ``n_dumbbells``.
    mass : float
        The particle mass m [mass] that turns N_p into eta_p (default 1; rho0/m is the number density).
    """

    def __init__(self, kernel: Kernel, eos: EquationOfState, eta_s: float, kT: float, relaxation_time: float,
                 eta_p=None, n_dumbbells=None, mass=1.0, zeta: float = 0.0, noise: str = "vector",
                 distribution: str = "uniform"):
        super().__init__(kernel, eos, eta=eta_s, kT=kT, zeta=zeta, noise=noise, distribution=distribution)
        name = type(self).__name__
        lam = float(relaxation_time)
        if not (math.isfinite(lam) and lam > 0):
            raise ValueError(f"{name}: relaxation_time must be finite and > 0, got {relaxation_time!r}")
        if (eta_p is None) == (n_dumbbells is None):
            raise ValueError(f"{name}: give exactly one of eta_p (deterministic Oldroyd-B) and n_dumbbells "
                             f"(conformation noise at kT)")
        m = float(mass)
        if not (math.isfinite(m) and m > 0):
            raise ValueError(f"{name}: mass must be finite and > 0, got {mass!r}")
        if n_dumbbells is not None:
            n_p = float(n_dumbbells)
            if not (math.isfinite(n_p) and n_p > 0):
                raise ValueError(f"{name}: n_dumbbells must be finite and > 0, got {n_dumbbells!r}")
            if self.kT <= 0:
                raise ValueError(f"{name}: n_dumbbells sets G = N_p d k_B T; it needs kT > 0 (use eta_p for "
                                 f"the deterministic fluid)")
            self.n_dumbbells = n_p
            self.eta_p = n_p * (eos.rho0 / m) * self.kT * lam
        else:
            e = float(eta_p)
            if not (math.isfinite(e) and e > 0):
                raise ValueError(f"{name}: eta_p must be finite and > 0, got {eta_p!r}")
            self.n_dumbbells = None
            self.eta_p = e
        self.eta_s, self.relaxation_time, self.mass = self.eta, lam, m
        D = kernel.dim
        self.pair_function = oldroyd_pair_3d if D == 3 else oldroyd_pair_2d
        self.scalar_channels = D * D

    @property
    def modulus(self) -> float:
        """G = eta_p / lambda at rho = rho0 [pressure]."""
        return self.eta_p / self.relaxation_time

    @property
    def equilibrium_conformation(self) -> float:
        """c_eq / I: 1 + (D + 1)/N_p, or 1 for the deterministic fluid."""
        return 1.0 if self.n_dumbbells is None else 1.0 + (self.dim + 1) / self.n_dumbbells

    def fields(self):
        return (CONFORMATION, CONFORMATION_INCREMENT)

    def conformation_increments(self, state) -> np.ndarray:
        """The (N, 6) ``conformation_increment`` field (declared as zeros if it has none yet)."""
        if CONFORMATION_INCREMENT.name not in state.extra:
            state.declare_field(CONFORMATION_INCREMENT, np.zeros((state.N, 6)))
        return state.extra[CONFORMATION_INCREMENT.name]

    def conformations(self, state) -> np.ndarray:
        """The (N, 6) ``conformation`` field of ``state`` (declared as c_eq if it has none yet)."""
        if CONFORMATION.name not in state.extra:
            c = np.zeros((state.N, 6))
            c[:, :3] = self.equilibrium_conformation
            if self.dim == 2:
                c[:, 2] = 1.0
            state.declare_field(CONFORMATION, c)
        return state.extra[CONFORMATION.name]

    def polymer_stress(self, state, d, extrapolate=False) -> np.ndarray:
        """tau_i = G_i (c_i - I) [pressure], (N, 6), G_i = (eta_p/lambda) rho_i/rho0; 2D: the z
        components are zero.  ``extrapolate``: at c + dc, the force pass's estimate of the next c
        (:mod:`sdpd.integrators.viscoelastic`)."""
        c = self.conformations(state)
        if extrapolate:
            c = c + self.conformation_increments(state)
        G = self.modulus * state.mass * d / self.eos.rho0
        tau = c * G[:, None]
        tau[:, :3] -= G[:, None]
        if self.dim == 2:
            tau[:, 2] = tau[:, 4] = tau[:, 5] = 0.0
        return tau

    def particle_stresses(self, state, d):
        """tau_i (N, 6), for the slab profiles (:meth:`PairModel.particle_stresses`)."""
        return self.polymer_stress(state, d)

    def particle_fields(self, state, d, out=None):
        """aux: 1/d_i, P_i/d_i^2, tau_i/d_i^2 (xx, yy, zz, xy, xz, yz) at the extrapolated c + dc."""
        n = d.shape[0]
        if out is None or out.shape != (n, 8):
            out = np.empty((n, 8))
        out[:, :2] = super().particle_fields(state, d)
        out[:, 2:] = self.polymer_stress(state, d, extrapolate=True) / (d * d)[:, None]
        return out

    def velocity_gradients(self, sc) -> np.ndarray:
        """(N, 3, 3) kappa_i^ab = dv^a/dx^b from the scalar channels of a pass (2D: the xy block)."""
        D = self.dim
        k = np.zeros((sc.shape[0], 3, 3))
        k[:, :D, :D] = sc[:, : D * D].reshape(-1, D, D)
        return k

    def thermo(self, state, d) -> dict:
        """Volume-weighted mean polymer stress (1/V) sum_i tau_i / d_i: ``tau_xx`` ... ``tau_xy``,
        the first normal-stress difference ``N1_p`` = tau_xx - tau_yy, and the mean c_xx, c_xy."""
        tau = self.polymer_stress(state, d)
        w = (1.0 / d) / state.box.volume
        mean = (tau * w[:, None]).sum(0)
        c = self.conformations(state).mean(0)
        out = {"tau_xx": mean[0], "tau_yy": mean[1], "tau_xy": mean[3], "N1_p": mean[0] - mean[1],
               "c_xx": c[0], "c_yy": c[1], "c_xy": c[3]}
        if self.dim == 3:
            out.update({"tau_zz": mean[2], "N2_p": mean[1] - mean[2]})
        return {k: float(v) for k, v in out.items()}

    def to_dict(self) -> dict:
        d = super().to_dict()
        d.pop("eta")
        d.update({"type": "oldroyd_b_sdpd", "eta_s": self.eta_s, "relaxation_time": self.relaxation_time,
                  "mass": self.mass})
        if self.n_dumbbells is None:
            d["eta_p"] = self.eta_p
        else:
            d["n_dumbbells"] = self.n_dumbbells
        return d

    def __repr__(self):
        p = f"eta_p={self.eta_p}" if self.n_dumbbells is None else f"n_dumbbells={self.n_dumbbells}"
        return (f"OldroydBSDPD({self.kernel!r}, {self.eos!r}, eta_s={self.eta_s}, kT={self.kT}, "
                f"relaxation_time={self.relaxation_time}, {p})")
