"""Energy-conserving DPD, DPDE (Español, Europhys. Lett. 40, 631 (1997); Bonet Avalos & Mackie,
Europhys. Lett. 40, 141 (1997); docs/thermal.md notes that energy-variable SDPD is structurally DPDE).

Each particle carries an internal energy u_i = C T_i (constant heat capacity C per particle).
Pair forces on i from j, with w(r) = max(1 - r/r_c, 0), e_ij = r_ij/r_ij, v_ij = v_i - v_j::

    F^C_ij =  a w e_ij                                           (a pair potential: reversible)
    F^D_ij = -gamma (1 + d'_ij) w^2 (e_ij . v_ij) e_ij,   d'_ij = k_B (T_i^2 + T_j^2) / (C (T_i + T_j)^2)
    F^R_ij =  sigma_ij w xi_ij e_ij / sqrt(dt),   sigma_ij^2 = 2 gamma k_B Theta_ij,
              Theta_ij = 2 T_i T_j / (T_i + T_j)   (1/Theta_ij = (1/T_i + 1/T_j)/2)

The factor 1 + d'_ij (``kB_corrections=True``, default) is the k_B div M drift of the noise
amplitude's dependence on u_i, u_j (sigma_ij^2 grows with Theta_ij): with it the Fokker-Planck
equation has the stationary density exp(S/k_B) in the flat measure prod du_i, S = sum_i C ln u_i,
for any C, whose identities are 1/<1/T_i> = T_kin and <T_i> = (1 + k_B/C) T_kin (docs/dpd.md;
it is the "energy" convention of non-isothermal SDPD, docs/thermal.md).  Without it the
equilibrium is exact only as k_B/C -> 0.

Internal energy: the mechanical heat -(1/2) sum_j (F^D_ij + F^R_ij) . v_ij dt plus the Ito term
(the kinetic energy the pair forces give is taken from u_i, u_j; booked exactly by
:class:`sdpd.integrators.schemes.ThermalSplitting` as for non-isothermal SDPD), and heat conduction

    du_i += sum_j [ kappa w^2 (1/T_i - 1/T_j) dt + alpha w dW_ij ],   alpha^2 = 2 k_B kappa,
    dW_ji = -dW_ij

(the mesoscopic conductivity of Español 1997 and Avalos-Mackie; with the T-independent alpha the
conduction part alone samples exp(S/k_B) in the flat du measure).

Energy: E = sum_i (m v_i^2/2 + u_i) + sum_pairs a r_c w^2/2.  The dissipative, random and
conduction parts conserve it to round-off at every step; the conservative part is integrated by
velocity Verlet (E to O(dt^2), no drift).  With a = 0 the total energy is conserved to round-off.

The model shares DPD's weight (:class:`sdpd.models.dpd.PairWeight`) and pair noise, and
ThermalSDPD's energy channels, so it runs in the one pair loop with ThermalSplitting.
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..physics.noise import NOISE_DISTRIBUTIONS, normal3, subkey
from ..fields import Field
from .base import ThermalModel
from .dpd import PairWeight, thermal_skin
from ..physics import FASTMATH

__all__ = ["EnergyConservingDPD", "dpde_pair"]

_A, _GAMMA, _KB, _KAPPA, _DT, _INVDT, _DIST, _NOISE_ON, _KB_OVER_C = range(9)
_T, _INV_M = range(2)


@nb.njit(cache=True, inline="always", fastmath=FASTMATH)
def dpde_pair(p, aux, i, j, dx, dy, dz, r, vx, vy, vz, fk, key, sgn):
    """DPDE pair force on i from j and the energy channels of ThermalSDPD (fk = w(r))."""
    w = fk
    ir = 1.0 / r
    ex = dx * ir
    ey = dy * ir
    ez = dz * ir
    ev = ex * vx + ey * vy + ez * vz
    c = p[_A] * w
    d_ = -p[_GAMMA] * w * w * ev
    Ti = aux[i, _T]
    Tj = aux[j, _T]
    if p[_KB_OVER_C] > 0.0:  # the k_B/C drift of the flat du measure: gamma (1 + d'_ij)
        tt = Ti + Tj
        d_ *= 1.0 + p[_KB_OVER_C] * (Ti * Ti + Tj * Tj) / (tt * tt)
    r_ = 0.0
    q = p[_KAPPA] * w * w * (1.0 / Ti - 1.0 / Tj)
    if p[_NOISE_ON] > 0.0:
        dist = int(p[_DIST])
        xi, _x1, _x2 = normal3(key, dist)
        theta = 2.0 * Ti * Tj / (Ti + Tj)
        r_ = math.sqrt(2.0 * p[_GAMMA] * p[_KB] * theta * p[_INVDT]) * w * xi
        if p[_KAPPA] > 0.0:
            zq, _u, _v = normal3(subkey(key, 2), dist)
            q += sgn * math.sqrt(2.0 * p[_KB] * p[_KAPPA] * p[_INVDT]) * w * zq
    s = d_ + r_
    wv = s * ev
    mt = 0.25 * (aux[i, _INV_M] - aux[j, _INV_M]) * s * s * p[_DT]
    return (c * ex, c * ey, c * ez, d_ * ex, d_ * ey, d_ * ez, r_ * ex, r_ * ey, r_ * ez,
            -0.5 * wv + mt + q, -0.5 * wv - mt - q, 0.0, 0.0)


class EnergyConservingDPD(ThermalModel):
    """DPDE with one particle type (see the module docstring for the equations).

    Parameters
    ----------
    a : float
        Conservative amplitude [energy/length].
    gamma : float
        Friction [mass/time], >= 0.
    kappa : float
        Mesoscopic thermal conductivity [energy temperature/time], >= 0.
    heat_capacity : float
        C of a particle [energy/temperature], > 0 (u = C T).
    kB : float
        Boltzmann constant [energy/temperature], default 1.
    rc : float
        Cut-off [length].
    dim : int
        2 or 3.
    initial_temperature : float, optional
        Sets u_i = C T at the first force evaluation if the state has no ``"U"`` field
        (``state.extra["T0"]`` takes precedence).
    fluctuations : bool
        False: no random force and no random heat flux (deterministic limit).
    kB_corrections : bool
        The friction gamma (1 + d'_ij) of the module docstring, which makes exp(S/k_B) in the flat
        du measure stationary for any C (default True); False: gamma alone, exact only as
        k_B/C -> 0.
    """

    pair_function = dpde_pair
    uses_density = False
    scalar_channels = 2
    split_forces = True
    field = "U"
    books_compression_work = False
    form = "energy"

    def __init__(self, a: float, gamma: float, kappa: float, heat_capacity: float, kB: float = 1.0,
                 rc: float = 1.0, dim: int = 3, initial_temperature=None, fluctuations: bool = True,
                 distribution: str = "uniform", kB_corrections: bool = True):
        name = type(self).__name__
        for n_, v in (("a", a), ("gamma", gamma), ("kappa", kappa)):
            if not math.isfinite(float(v)) or (n_ != "a" and float(v) < 0):
                raise ValueError(f"{name}: {n_} must be finite{'' if n_ == 'a' else ' and >= 0'}, got {v!r}")
        for n_, v in (("heat_capacity", heat_capacity), ("kB", kB), ("rc", rc)):
            if not (math.isfinite(float(v)) and float(v) > 0):
                raise ValueError(f"{name}: {n_} must be positive, got {v!r}")
        if distribution not in NOISE_DISTRIBUTIONS:
            raise ValueError(f"{name}: distribution must be one of {sorted(NOISE_DISTRIBUTIONS)}")
        self.a, self.gamma, self.kappa = float(a), float(gamma), float(kappa)
        self.C, self.kB_value = float(heat_capacity), float(kB)
        self.kernel = PairWeight(float(rc), dim)
        self.initial_temperature = initial_temperature
        self.fluctuations, self.distribution = bool(fluctuations), distribution
        self.kB_corrections = bool(kB_corrections)

    @property
    def kB(self) -> float:
        return self.kB_value if self.fluctuations else 0.0

    def fields(self) -> tuple:
        return (Field("U", "scalar", "energy", "internal energy of the particle"),)

    def default_skin(self, dt=None, v_rms=None) -> float:
        """Verlet skin suggested to the engine, as DPD's (:func:`sdpd.models.dpd.thermal_skin`)."""
        return thermal_skin(self.rc, dt, v_rms)

    def parameters(self, dt: float) -> np.ndarray:
        p = np.zeros(9)
        p[_A], p[_GAMMA], p[_KB], p[_KAPPA] = self.a, self.gamma, self.kB, self.kappa
        p[_DT], p[_INVDT] = dt, 1.0 / dt
        p[_DIST] = NOISE_DISTRIBUTIONS[self.distribution]
        p[_NOISE_ON] = 1.0 if self.kB > 0 else 0.0
        p[_KB_OVER_C] = self.kB / self.C if self.kB_corrections else 0.0
        return p

    def _ensure_field(self, state):
        if "U" in state.extra:
            return
        T = state.extra.get("T0", self.initial_temperature)
        if T is None:
            raise ValueError(f"{type(self).__name__}: the state has no 'U' field; give "
                             "initial_temperature=... or state.extra['T0']")
        state.extra["U"] = np.broadcast_to(self.C * np.asarray(T, dtype=float), (state.N,)).copy()

    def internal_energy(self, state, d=None):
        self._ensure_field(state)
        return state.extra["U"]

    def temperatures(self, state, d=None):
        return self.internal_energy(state) / self.C

    def check_domain(self, state, d, U=None):
        from .thermal import ThermalDomainError
        U = self.internal_energy(state) if U is None else U
        bad = ~(U > 0) | ~np.isfinite(U)
        if np.any(bad):
            raise ThermalDomainError(f"{int(bad.sum())} particle(s) reached u <= 0, ids "
                                     f"{state.id[bad][:10].tolist()}: the time step is too large")

    def particle_fields(self, state, d, out=None):
        n = state.N
        if out is None or out.shape != (n, 2):
            out = np.empty((n, 2))
        U = self.internal_energy(state)
        if not np.all(U > 0):
            self.check_domain(state, d, U)
        out[:, _T] = U / self.C
        out[:, _INV_M] = 1.0 / state.mass
        return out

    def potential_energy(self, state) -> float:
        """sum over pairs of a r_c w^2 / 2 (the potential of F^C = a w e) [energy].  An O(N^2)
        search (brute_force_pairs): a diagnostic for tests and small systems."""
        from ..engine.neighbors import brute_force_pairs
        i, j = brute_force_pairs(state.box, state.x, self.rc)
        r = state.box.minimum_image(state.x[i] - state.x[j])
        w = 1.0 - np.sqrt((r * r).sum(1)) / self.rc
        return float(0.5 * self.a * self.rc * np.sum(w * w))

    def total_energy(self, state, d=None, potential: bool = True) -> float:
        e = state.kinetic_energy() + float(np.sum(self.internal_energy(state)))
        return e + (self.potential_energy(state) if potential and self.a != 0 else 0.0)

    def pressures(self, state, d):
        return np.full(state.N, np.nan)

    def thermo(self, state, d) -> dict:
        T = self.temperatures(state)
        return {"internal_energy": float(np.sum(self.internal_energy(state))), "T_mean": float(T.mean()),
                "T_harmonic": float(1.0 / np.mean(1.0 / T))}

    def timestep_limits(self, state, forces=None, d=None, vmax=None, amax=None) -> dict:
        """As DPD's (sdpd.models.dpd.DPD.timestep_limits): conservative springs and pair friction,
        plus the conduction rate kappa n_c <w^2>/(C T^2) (linearised du/dt), each <= 0.5/dt
        (<w^2> over the cut-off sphere: 0.1 in 3D, 1/6 in 2D)."""
        D = state.dim
        n = state.number_density
        nc = n * (4.0 / 3.0 * math.pi if D == 3 else math.pi) * self.rc ** D
        w2 = 0.1 if D == 3 else 1.0 / 6.0
        m = float(state.mass.min())
        k_eff = abs(self.a) / self.rc * nc / D
        out = {"acoustic": 0.6 / math.sqrt(k_eff / m) if k_eff > 0 else math.inf,
               "viscous": 0.5 * D * m / (self.gamma * nc * w2) if self.gamma > 0 else math.inf,
               "force": math.inf, "thermal": math.inf}
        if self.kappa > 0 and "U" in state.extra:
            T = float(np.mean(self.temperatures(state)))
            out["thermal"] = 0.5 * self.C * T * T / (self.kappa * nc * w2)
        out["limit"] = min(out.values())
        return out

    def to_dict(self) -> dict:
        return {"type": "dpde", "a": self.a, "gamma": self.gamma, "kappa": self.kappa,
                "heat_capacity": self.C, "kB": self.kB_value, "rc": self.rc, "dim": self.kernel.dim,
                "fluctuations": self.fluctuations, "distribution": self.distribution,
                "kB_corrections": self.kB_corrections}

    def __repr__(self):
        return (f"EnergyConservingDPD(a={self.a}, gamma={self.gamma}, kappa={self.kappa}, "
                f"heat_capacity={self.C}, kB={self.kB_value}, rc={self.rc})")
