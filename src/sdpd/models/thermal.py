"""Non-isothermal SDPD: entropy and internal-energy forms (docs/thermal.md).

Per particle: position, velocity, and either the internal energy U_i (``form="energy"``,
review Eq. (2)) or the entropy S_i (``form="entropy"``, review Eq. (1)); the thermodynamics
of a particle comes from a fundamental relation U(S, V) (:mod:`sdpd.physics.thermodynamics`), giving
T_i, P_i and the heat capacity C_i at V_i = 1/d_i.

Momentum equation (docs/thermal.md), F_ij = -W'(r_ij)/r_ij, g_ij = F_ij/(d_i d_j),
Gamma_ij = g_ij [a I + b e e^T] with a, b from (eta, zeta, D) as in docs/model.md:

    m_i dv_i = sum_j (P_i/d_i^2 + P_j/d_j^2) F_ij r_ij dt - sum_j Gamma'_ij v_ij dt + sum_j dp~_ij

Internal energy (docs/thermal.md)::

    dU_i = -(P_i/d_i^2) sum_j F_ij r_ij.v_ij dt                 reversible compression work
           + (1/2) sum_j v_ij.Gamma'_ij v_ij dt                  viscous heating
           - 2 kappa sum_j g_ij (T_i - T_j) dt                  heat conduction
           - (1/4) sum_j (1/m_i + 1/m_j) tr K_ij dt              Ito term
           - (1/2) sum_j v_ij.dp~_ij + sum_j C_ij dV_ij          random work, random heat flux

Noise (docs/thermal.md): <dp~ dp~^T> = K_ij dt with K_ij = 4 k_B (T_i T_j/(T_i + T_j)) Gamma_ij,
heat noise C_ij^2 = 4 k_B kappa T_i T_j g_ij, dV_ij = -dV_ji.  Constructions:
``noise="vector"`` (docs/model.md (C), one D-vector per pair, default) or ``noise="review"``
(review Eqs. (3)-(5), docs/thermal.md: A e_ij W_ij + B e_ij x T_ij, four numbers in 3D with the heat
noise, A^2 = 4 k_B h_ij (a+b) g_ij, B^2 = 4 k_B h_ij a g_ij, h_ij = T_iT_j/(T_i+T_j)).

k_B corrections (docs/thermal.md), ``kB_corrections=True`` by default, with the measure
convention ``kB_measure``:

* ``"ER"`` (default; Espanol-Revenga / Faure et al. 2016): Gamma' = (1 - d_ij) Gamma,
  d_ij = k_B T_iT_j (1/C_i + 1/C_j)/(T_i + T_j)^2; invariant measure exp(S/k_B) prod dS_i;
  identities <T_i> = T_kin and, for constant C, T_kin <1/T_i> = C/(C - k_B).
* ``"energy"`` (flat dU measure): Gamma' = (1 + d'_ij) Gamma, d'_ij = k_B (T_j^2/C_i +
  T_i^2/C_j)/(T_i + T_j)^2, and the extra conduction drift
  +2 kappa k_B sum_j g_ij (T_j/C_i - T_i/C_j); identity 1/<1/T_i> = T_kin.

``fluctuations=False`` is the deterministic limit k_B -> 0: no noise and no k_B terms (SPH
with heat conduction); the H-theorem then reads (docs/thermal.md)
dS/dt = sum_i phi_i/T_i + kappa sum_ij g_ij T_ij^2/(T_i T_j) >= 0.

Time integration: :class:`sdpd.integrators.schemes.ThermalSplitting` (docs/thermal.md).  The
pair function returns, besides the forces, each particle's internal-energy rate from the pair
(one scalar channel); see the integrator for how exact energy conservation is obtained.
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..errors import SimulationError
from ..physics.kernels import Kernel
from ..physics.noise import NOISE_DISTRIBUTIONS, normal3, subkey
from ..physics.thermodynamics import FundamentalRelation
from ..fields import Field
from .base import ThermalModel
from .isothermal import projected_vector_noise, viscous_coefficients
from ..physics import FASTMATH

__all__ = ["ThermalSDPD", "thermal_pair", "ThermalDomainError", "FORMS", "KB_MEASURES"]

FORMS = ("energy", "entropy")
KB_MEASURES = {"none": 0, "ER": 1, "energy": 2}
NOISE_FORMS = {"vector": 0, "review": 1}

# parameter vector layout
(_A, _B, _KB, _KAPPA, _DT, _INVDT, _NOISE_ON, _CONSTR, _DIST, _MEASURE, _HAS_Z, _SQAB,
 _SQA) = range(13)
# aux columns
_INV_D, _PI, _T, _KBC, _INV_M = range(5)


class ThermalDomainError(SimulationError):
    """A particle left the domain of its fundamental relation (e.g. T <= 0)."""


@nb.njit(cache=True, inline="always", fastmath=FASTMATH)
def thermal_pair(p, aux, i, j, dx, dy, dz, r, vx, vy, vz, fk, key, sgn):
    """Forces on i from j and two scalar channels (docs/thermal.md).

    Returns (conservative, dissipative, random force, s0_i, s0_j, s1_i, s1_j): s0 = the pair's
    dissipative internal-energy rate of i and j (reinjected work of the dissipative and random
    forces, heat conduction and random heat flux), without the O(dt) kinetic-energy remainder that
    the integrator books per particle; s1 = F_ij r_ij . v_ij for both (summed: the volume rate
    d_i^2 dV_i/dt, from which the integrator books the compression work)."""
    c = (aux[i, _PI] + aux[j, _PI]) * fk
    cx = c * dx
    cy = c * dy
    cz = c * dz
    g = fk * aux[i, _INV_D] * aux[j, _INV_D]
    Ti = aux[i, _T]
    Tj = aux[j, _T]
    kci = aux[i, _KBC]
    kcj = aux[j, _KBC]
    ts = Ti + Tj
    meas = p[_MEASURE]
    fac = 1.0
    if meas == 1.0:
        fac = 1.0 - Ti * Tj * (kci + kcj) / (ts * ts)
    elif meas == 2.0:
        fac = 1.0 + (Tj * Tj * kci + Ti * Ti * kcj) / (ts * ts)
    ir = 1.0 / r
    ex = dx * ir
    ey = dy * ir
    ez = dz * ir
    ev = ex * vx + ey * vy + ez * vz
    a = p[_A]
    bev = p[_B] * ev
    fg = fac * g
    fdx = -fg * (a * vx + bev * ex)
    fdy = -fg * (a * vy + bev * ey)
    fdz = -fg * (a * vz + bev * ez)
    frx = 0.0
    fry = 0.0
    frz = 0.0
    q = -2.0 * p[_KAPPA] * g * (Ti - Tj)
    if meas == 2.0:
        q += 2.0 * p[_KAPPA] * g * (Tj * kci - Ti * kcj)
    if p[_NOISE_ON] > 0.0:
        dist = int(p[_DIST])
        s = math.sqrt(4.0 * p[_KB] * (Ti * Tj / ts) * g * p[_INVDT])  # sqrt(4 k_B h g / dt)
        spar = s * p[_SQAB]
        sperp = s * p[_SQA]
        if p[_CONSTR] == 0.0:
            frx, fry, frz = projected_vector_noise(key, dist, sgn, p[_HAS_Z], ex, ey, ez, spar, sperp)
        else:
            # review Eq. (3): A e W + B e x T (3D) or B T (-e_y, e_x) (2D); odd in e, no sign needed
            w, t0, t1 = normal3(key, dist)
            if p[_HAS_Z] > 0.0:
                t2, _u, _v = normal3(subkey(key, 1), dist)
                frx = spar * w * ex + sperp * (ey * t2 - ez * t1)
                fry = spar * w * ey + sperp * (ez * t0 - ex * t2)
                frz = spar * w * ez + sperp * (ex * t1 - ey * t0)
            else:
                frx = spar * w * ex - sperp * t0 * ey
                fry = spar * w * ey + sperp * t0 * ex
        if p[_KAPPA] > 0.0:
            zq, _u, _v = normal3(subkey(key, 2), dist)
            q += sgn * math.sqrt(4.0 * p[_KB] * p[_KAPPA] * Ti * Tj * g * p[_INVDT]) * zq
    # energy: the pair's momentum increment is w dt (dissipative + random); each particle gets
    # -(1/2) w.v_ij dt, plus an antisymmetric mass term that makes the Ito part (1/m_i + 1/m_j)/4
    wx = fdx + frx
    wy = fdy + fry
    wz = fdz + frz
    wv = wx * vx + wy * vy + wz * vz
    mt = 0.25 * (aux[i, _INV_M] - aux[j, _INV_M]) * (wx * wx + wy * wy + wz * wz) * p[_DT]
    rv = fk * (dx * vx + dy * vy + dz * vz)
    return cx, cy, cz, fdx, fdy, fdz, frx, fry, frz, -0.5 * wv + mt + q, -0.5 * wv - mt - q, rv, rv


class ThermalSDPD(ThermalModel):
    """Non-isothermal SDPD (docs/thermal.md).

    Parameters
    ----------
    kernel : Kernel
        Smoothing kernel (support rc [length], dimension 2 or 3).
    relation : FundamentalRelation
        U(S, V) of a particle (:mod:`sdpd.physics.thermodynamics`); its ``kB`` is Boltzmann's constant.
    eta, zeta : float
        Shear and bulk viscosity [mass/(length^(D-2) time)], >= 0 with zeta <= (D+2) eta/D.
    kappa : float
        Thermal conductivity [energy/(length^(D-2) time temperature)], >= 0.
    form : {"energy", "entropy"}
        Evolved thermal variable: U_i (``state.extra["U"]``) or S_i (``state.extra["S"]``).
    kB_corrections : bool
        Include the O(k_B/C) terms (docs/thermal.md), default True.
    kB_measure : {"ER", "energy"}
        Equilibrium-measure convention of docs/thermal.md (default "ER").
    noise : {"vector", "review"}
        Random-force construction: docs/model.md (C) or review Eqs. (3)-(5) (docs/thermal.md).
    distribution : {"uniform", "gaussian"}
        Unit-variance random numbers (docs/architecture.md).
    fluctuations : bool
        False: deterministic limit k_B -> 0 (no noise, no k_B terms).
    initial_temperature : float, optional
        If the state has no thermal variable yet, it is set at the first force evaluation so
        that every particle has this temperature at its kernel-summed volume (per-particle
        values: ``state.extra["T0"]``, which takes precedence).
    """

    pair_function = thermal_pair
    scalar_channels = 2
    split_forces = True

    def __init__(self, kernel: Kernel, relation: FundamentalRelation, eta: float, kappa: float,
                 zeta: float = 0.0, form: str = "energy", kB_corrections: bool = True,
                 kB_measure: str = "ER", noise: str = "vector", distribution: str = "uniform",
                 fluctuations: bool = True, initial_temperature=None):
        if not isinstance(kernel, Kernel):
            raise TypeError(f"ThermalSDPD: kernel must be a Kernel, got {type(kernel).__name__}")
        if not isinstance(relation, FundamentalRelation):
            raise TypeError("ThermalSDPD: relation must be a sdpd.physics.thermodynamics.FundamentalRelation, "
                            f"got {type(relation).__name__}")
        for name, val in (("eta", eta), ("kappa", kappa), ("zeta", zeta)):
            if not (math.isfinite(float(val)) and float(val) >= 0):
                raise ValueError(f"ThermalSDPD: {name} must be finite and >= 0, got {val!r}")
        if form not in FORMS:
            raise ValueError(f"ThermalSDPD: form must be one of {FORMS}, got {form!r}")
        if kB_measure not in ("ER", "energy"):
            raise ValueError(f"ThermalSDPD: kB_measure must be 'ER' or 'energy', got {kB_measure!r}")
        if noise not in NOISE_FORMS:
            raise ValueError(f"ThermalSDPD: noise must be one of {sorted(NOISE_FORMS)}, got {noise!r}")
        if distribution not in NOISE_DISTRIBUTIONS:
            raise ValueError(f"ThermalSDPD: distribution must be one of {sorted(NOISE_DISTRIBUTIONS)}, "
                             f"got {distribution!r}")
        if initial_temperature is not None and not np.all(np.asarray(initial_temperature, float) > 0):
            raise ValueError("ThermalSDPD: initial_temperature must be positive")
        self.kernel, self.relation = kernel, relation
        self.eta, self.zeta, self.kappa = float(eta), float(zeta), float(kappa)
        self.form, self.kB_corrections, self.kB_measure = form, bool(kB_corrections), kB_measure
        self.noise, self.distribution, self.fluctuations = noise, distribution, bool(fluctuations)
        self.initial_temperature = initial_temperature
        self.a, self.b = viscous_coefficients(self.eta, self.zeta, kernel.dim)
        if self.a < 0 or kernel.dim * self.b - (kernel.dim - 2) * self.a < -1e-14 * max(1.0, self.a):
            raise ValueError(f"ThermalSDPD: eta={eta}, zeta={zeta} give a = {self.a:g}; need zeta <= (D+2) eta/D")
        self.field = "U" if form == "energy" else "S"
        # energy form: the half kicks take the conservative force's work from U (compression);
        # entropy form: it is reversible at fixed S (sdpd.integrators.schemes.ThermalSplitting)
        self.books_compression_work = form == "energy"

    @property
    def kB(self) -> float:
        return self.relation.kB if self.fluctuations else 0.0

    @property
    def measure_code(self) -> int:
        if not (self.kB_corrections and self.fluctuations):
            return KB_MEASURES["none"]
        return KB_MEASURES[self.kB_measure]

    def parameters(self, dt: float) -> np.ndarray:
        p = np.zeros(13)
        p[_A], p[_B] = self.a, self.b
        p[_KB] = self.kB
        p[_KAPPA] = self.kappa
        p[_DT], p[_INVDT] = dt, 1.0 / dt
        p[_NOISE_ON] = 1.0 if self.kB > 0 else 0.0
        p[_CONSTR] = NOISE_FORMS[self.noise]
        p[_DIST] = NOISE_DISTRIBUTIONS[self.distribution]
        p[_MEASURE] = self.measure_code
        p[_HAS_Z] = 1.0 if self.kernel.dim == 3 else 0.0
        p[_SQAB] = math.sqrt(self.a + self.b)
        p[_SQA] = math.sqrt(self.a)
        return p

    # ------------------------------------------------------------------ per-particle thermodynamics
    def internal_energy(self, state, d):
        """U_i [energy] at V_i = 1/d_i (from S_i in the entropy form)."""
        self._ensure_field(state, d)
        if self.form == "energy":
            return state.extra["U"]
        return self.relation.energy(state.extra["S"], 1.0 / d, state.mass)

    def entropy(self, state, d):
        """S_i [energy/temperature] at V_i = 1/d_i."""
        self._ensure_field(state, d)
        if self.form == "entropy":
            return state.extra["S"]
        return self.relation.entropy(state.extra["U"], 1.0 / d, state.mass)

    def temperatures(self, state, d):
        """Per-particle T_i = (dU/dS)_V [temperature] (the 'entropic' temperature)."""
        return self.relation.temperature(self.internal_energy(state, d), 1.0 / d, state.mass)

    def pressures(self, state, d):
        return self.relation.pressure(self.internal_energy(state, d), 1.0 / d, state.mass)

    def heat_capacities(self, state, d):
        return self.relation.heat_capacity(self.internal_energy(state, d), 1.0 / d, state.mass)

    def set_temperature(self, state, T, d):
        """Set the thermal variable so that T_i = T (scalar or per particle) at V_i = 1/d_i."""
        V = 1.0 / d
        U = np.broadcast_to(self.relation.energy_at_temperature(np.broadcast_to(T, d.shape), V, state.mass),
                            d.shape).astype(float)
        if self.form == "energy":
            state.extra["U"] = U.copy()
        else:
            state.extra["S"] = np.asarray(self.relation.entropy(U, V, state.mass), dtype=float).copy()

    def _ensure_field(self, state, d):
        if self.field in state.extra:
            return
        if "T0" in state.extra:  # per-particle initial temperatures, permuted with the state
            self.set_temperature(state, state.extra["T0"], d)
            return
        if self.initial_temperature is None:
            raise ValueError(f"ThermalSDPD: the state has no '{self.field}' field; give the model "
                             "initial_temperature=..., set state.extra['T0'] (per particle), or call "
                             "model.set_temperature(state, T, d)")
        self.set_temperature(state, self.initial_temperature, d)

    def check_domain(self, state, d, U=None):
        """Raise ThermalDomainError naming the particles whose (U, V) is outside the relation's domain."""
        U = self.internal_energy(state, d) if U is None else U
        bad = self.relation.domain_violation(U, 1.0 / d, state.mass) | ~np.isfinite(U)
        if np.any(bad):
            ids = state.id[bad][:10].tolist()
            raise ThermalDomainError(
                f"{int(bad.sum())} particle(s) left the domain of {type(self.relation).__name__} "
                f"(T <= 0 or a non-finite energy), ids {ids}: the time step is too large for the "
                "heat or viscous exchange, or the particles are too small (k_B/C large)")

    def particle_fields(self, state, d, out=None):
        """aux = [1/d_i, P_i/d_i^2, T_i, k_B/C_i, 1/m_i] from the fundamental relation at V_i = 1/d_i."""
        n = d.shape[0]
        if out is None or out.shape != (n, 5):
            out = np.empty((n, 5))
        U = self.internal_energy(state, d)
        V = 1.0 / d
        m = state.mass
        T = self.relation.temperature(U, V, m)
        if not np.all(T > 0):
            self.check_domain(state, d, U)
        out[:, _INV_D] = V
        out[:, _PI] = self.relation.pressure(U, V, m) * V * V
        out[:, _T] = T
        out[:, _KBC] = self.kB / self.relation.heat_capacity(U, V, m)
        out[:, _INV_M] = 1.0 / m
        if self.measure_code == KB_MEASURES["ER"]:
            self._check_friction_factor(state, out[:, _KBC])
        return out

    @staticmethod
    def _check_friction_factor(state, kb_over_c):
        """The ER friction factor 1 - d_ij, d_ij = k_B T_iT_j (1/C_i + 1/C_j)/(T_i + T_j)^2 <=
        k_B (1/C_i + 1/C_j)/4, stays positive for every pair when every C_i > k_B/2; a particle
        with C_i <= k_B/2 (less than one quadratic degree of freedom) could make the friction of
        its pairs vanish or turn anti-dissipative: ThermalDomainError."""
        if kb_over_c.shape[0] and float(kb_over_c.max()) >= 2.0:
            bad = kb_over_c >= 2.0
            raise ThermalDomainError(
                f"{int(bad.sum())} particle(s) with heat capacity C_i <= k_B/2, ids {state.id[bad][:10].tolist()}: "
                f"the friction factor 1 - d_ij of the k_B corrections (kB_measure='ER') can reach 0 or turn "
                f"negative; use particles with C_i >> k_B (larger particles), kB_measure='energy' (friction "
                f"factor 1 + d'_ij > 0) or kB_corrections=False (docs/thermal.md)")

    # ------------------------------------------------------------------ totals
    def total_energy(self, state, d) -> float:
        """E = sum_i (m_i v_i^2/2 + U_i) [energy] (conserved, review Eq. (11))."""
        return state.kinetic_energy() + float(np.sum(self.internal_energy(state, d)))

    def total_entropy(self, state, d) -> float:
        return float(np.sum(self.entropy(state, d)))

    def thermo(self, state, d) -> dict:
        """Thermal diagnostics; estimators: T_mean = <T_i> (entropic temperature of each particle,
        T_i = dU/dS), T_harmonic = 1/<1/T_i>, energy, entropy."""
        T = self.temperatures(state, d)
        return {"energy": self.total_energy(state, d), "entropy": self.total_entropy(state, d),
                "internal_energy": float(np.sum(self.internal_energy(state, d))),
                "T_mean": float(T.mean()), "T_harmonic": float(1.0 / np.mean(1.0 / T)),
                "T_min": float(T.min()), "T_max": float(T.max())}

    def sound_speed(self, state, d) -> float:
        T = float(np.mean(self.temperatures(state, d)))
        return self.relation.sound_speed(float(np.mean(state.mass * d)), T)

    def thermal_diffusivity(self, state, d):
        """max_i kappa / (d_i C_i) [length^2/time], or None without conduction."""
        if self.kappa > 0:
            return float(np.max(self.kappa / (d * self.heat_capacities(state, d))))
        return None

    def set_internal_energy(self, state, d, U) -> None:
        """Store U (energy form) or the entropy S(U, V_i = 1/d_i) (entropy form)."""
        if self.field == "U":
            state.extra["U"] = U
        else:
            state.extra["S"] = np.asarray(self.relation.entropy(U, 1.0 / d, state.mass), dtype=float)

    def fields(self) -> tuple:
        if self.field == "U":
            return (Field("U", "scalar", "energy", "internal energy of the particle"),)
        return (Field("S", "scalar", "energy/temperature", "entropy of the particle"),)

    def to_dict(self) -> dict:
        return {"type": "thermal_sdpd", "kernel": self.kernel.to_dict(), "relation": self.relation.to_dict(),
                "eta": self.eta, "zeta": self.zeta, "kappa": self.kappa, "form": self.form,
                "kB_corrections": self.kB_corrections, "kB_measure": self.kB_measure, "noise": self.noise,
                "distribution": self.distribution, "fluctuations": self.fluctuations,
                "initial_temperature": (None if self.initial_temperature is None
                                        else np.asarray(self.initial_temperature).tolist())}

    def __repr__(self):
        return (f"ThermalSDPD({self.kernel!r}, {self.relation!r}, eta={self.eta}, zeta={self.zeta}, "
                f"kappa={self.kappa}, form={self.form!r}, kB_corrections={self.kB_corrections}, "
                f"kB_measure={self.kB_measure!r}, noise={self.noise!r}, fluctuations={self.fluctuations})")
