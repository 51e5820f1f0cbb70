"""Fundamental relations of a fluid particle (docs/thermal.md).

A non-isothermal SDPD particle is a small thermodynamic system of fixed mass m holding a
number of molecules N_m = m / m_mol.  Its thermodynamics follows from one function, the
internal energy U(S, V) (equivalently the entropy S(U, V)):

    T = (dU/dS)_V,     P = -(dU/dV)_S,     C = (dU/dT)_V = T / (dT/dS)_V

Every relation here works on arrays (one entry per particle) of internal energy U [energy],
volume V = 1/d [length^D] and mass m [mass], and gives

    temperature(U, V, m)      T [energy / k_B; temperatures are in energy units when k_B = 1]
    pressure(U, V, m)         P [pressure]
    heat_capacity(U, V, m)    C [energy / temperature]
    entropy(U, V, m)          S [energy / temperature]
    energy(S, V, m)           U(S, V), the inverse of entropy() at fixed V
    domain_violation(U, V, m) boolean mask of states outside the relation's domain

Provided: :class:`IdealGasParticle` (heat capacity per molecule selectable),
:class:`TaitThermalParticle` (a Tait or any isothermal liquid plus a thermal part, no thermal
pressure), :class:`VanDerWaalsParticle` (only with ``experimental=True``: ill-posed inside the
spinodal without gradient terms, docs/thermal.md).  Add your own by subclassing
:class:`FundamentalRelation` and implementing the five functions consistently (the test suite's
``check_relation`` helper verifies T = dU/dS and P = -dU/dV by finite differences).

The spec notes (Sec. 4.2) that the ExaStamp documentation prints the ideal-gas relation with
-(1/2) K k_B ln(rho); that coefficient halves the pressure, and the coefficient used here is the
one that gives P V = N_m k_B T (-N_m k_B ln rho).
"""
from __future__ import annotations

import math

import numpy as np

from .eos import EquationOfState

__all__ = ["FundamentalRelation", "IdealGasParticle", "TaitThermalParticle", "VanDerWaalsParticle",
           "RELATIONS"]


def _pos(cls, name, value):
    v = float(value)
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"{cls}: {name} must be positive and finite, got {value!r}")
    return v


class FundamentalRelation:
    """Interface: U(S, V) of a particle of mass m and its derivatives (docs/thermal.md)."""

    kB = 1.0

    def temperature(self, U, V, m):
        raise NotImplementedError

    def pressure(self, U, V, m):
        raise NotImplementedError

    def heat_capacity(self, U, V, m):
        raise NotImplementedError

    def entropy(self, U, V, m):
        raise NotImplementedError

    def energy(self, S, V, m):
        raise NotImplementedError

    def domain_violation(self, U, V, m):
        """True where (U, V) is outside the relation's domain (e.g. T <= 0)."""
        return ~(self.temperature(U, V, m) > 0)

    def energy_at_temperature(self, T, V, m):
        """U at temperature T and volume V (for initial conditions)."""
        raise NotImplementedError

    def sound_speed(self, rho, T) -> float:
        """Adiabatic sound speed estimate [length/time] for the time-step limits."""
        raise NotImplementedError

    def to_dict(self) -> dict:
        raise NotImplementedError


class IdealGasParticle(FundamentalRelation):
    """Ideal gas of N_m = m/m_mol molecules with heat capacity c_v k_B per molecule (docs/thermal.md):

        C = c_v N_m k_B,   U = C T,   P V = N_m k_B T,
        S(U, V) = C ln(U / C) + N_m k_B ln V     (additive constant 0)

    Parameters
    ----------
    molecular_mass : float
        m_mol [mass]; a particle of mass m holds N_m = m / m_mol molecules.
    cv : float
        Heat capacity per molecule in units of k_B (1.5 monatomic in 3D, 1 in 2D; default 1.5).
    kB : float
        Boltzmann constant [energy/temperature], default 1 (temperatures in energy units).
    """

    def __init__(self, molecular_mass: float, cv: float = 1.5, kB: float = 1.0):
        self.molecular_mass = _pos("IdealGasParticle", "molecular_mass", molecular_mass)
        self.cv = _pos("IdealGasParticle", "cv", cv)
        self.kB = _pos("IdealGasParticle", "kB", kB)

    def _n(self, m):
        return np.asarray(m, dtype=float) / self.molecular_mass

    def heat_capacity(self, U, V, m):
        return self.cv * self.kB * self._n(m) * np.ones_like(np.asarray(U, dtype=float))

    def temperature(self, U, V, m):
        return np.asarray(U, dtype=float) / (self.cv * self.kB * self._n(m))

    def pressure(self, U, V, m):
        return np.asarray(U, dtype=float) / (self.cv * np.asarray(V, dtype=float))

    def entropy(self, U, V, m):
        C = self.cv * self.kB * self._n(m)
        return C * np.log(np.asarray(U, dtype=float) / C) + self._n(m) * self.kB * np.log(V)

    def energy(self, S, V, m):
        C = self.cv * self.kB * self._n(m)
        return C * np.exp((np.asarray(S, dtype=float) - self._n(m) * self.kB * np.log(V)) / C)

    def energy_at_temperature(self, T, V, m):
        return self.cv * self.kB * self._n(m) * np.asarray(T, dtype=float)

    def sound_speed(self, rho, T) -> float:
        gamma = (self.cv + 1.0) / self.cv
        return math.sqrt(gamma * self.kB * T / self.molecular_mass)

    def to_dict(self):
        return {"type": "ideal_gas", "molecular_mass": self.molecular_mass, "cv": self.cv, "kB": self.kB}

    def __repr__(self):
        return f"IdealGasParticle(molecular_mass={self.molecular_mass}, cv={self.cv}, kB={self.kB})"


class TaitThermalParticle(FundamentalRelation):
    """An isothermal liquid EOS plus a thermal part (docs/thermal.md):

        U(S, V) = Psi(V) + C T_ref exp(S / C),   C = c_v m

    where Psi(V) is the EOS's free energy per particle (Psi' = -P, docs/model.md).  Hence
    T = T_ref exp(S / C) = (U - Psi(V)) / C, P = P_eos(m / V) (no thermal pressure) and a
    constant heat capacity C.  The simplest consistent heat equation for a Tait liquid.

    Parameters
    ----------
    eos : EquationOfState
        P(rho) of the liquid (e.g. TaitEOS), with ``free_energy(V, m)``.
    cv : float
        Heat capacity per unit mass [energy/(temperature mass)]; C = cv m.
    T_ref : float
        Temperature at S = 0 [temperature], default 1.
    kB : float
        Boltzmann constant [energy/temperature], default 1.
    """

    def __init__(self, eos: EquationOfState, cv: float, T_ref: float = 1.0, kB: float = 1.0):
        if not isinstance(eos, EquationOfState):
            raise TypeError(f"TaitThermalParticle: eos must be an EquationOfState, got {type(eos).__name__}")
        self.eos = eos
        self.cv = _pos("TaitThermalParticle", "cv", cv)
        self.T_ref = _pos("TaitThermalParticle", "T_ref", T_ref)
        self.kB = _pos("TaitThermalParticle", "kB", kB)

    def heat_capacity(self, U, V, m):
        return self.cv * np.asarray(m, dtype=float) * np.ones_like(np.asarray(U, dtype=float))

    def temperature(self, U, V, m):
        return (np.asarray(U, dtype=float) - self.eos.free_energy(V, m)) / (self.cv * np.asarray(m, float))

    def pressure(self, U, V, m):
        return self.eos.pressure(np.asarray(m, dtype=float) / np.asarray(V, dtype=float))

    def entropy(self, U, V, m):
        C = self.cv * np.asarray(m, dtype=float)
        return C * np.log(self.temperature(U, V, m) / self.T_ref)

    def energy(self, S, V, m):
        C = self.cv * np.asarray(m, dtype=float)
        return self.eos.free_energy(V, m) + C * self.T_ref * np.exp(np.asarray(S, dtype=float) / C)

    def energy_at_temperature(self, T, V, m):
        return self.eos.free_energy(V, m) + self.cv * np.asarray(m, float) * np.asarray(T, dtype=float)

    def sound_speed(self, rho, T) -> float:
        return self.eos.sound_speed()

    def to_dict(self):
        return {"type": "tait_thermal", "eos": self.eos.to_dict(), "cv": self.cv, "T_ref": self.T_ref,
                "kB": self.kB}

    def __repr__(self):
        return f"TaitThermalParticle({self.eos!r}, cv={self.cv}, T_ref={self.T_ref}, kB={self.kB})"


class VanDerWaalsParticle(FundamentalRelation):
    """van der Waals particle of N_m = m/m_mol molecules (docs/thermal.md), experimental:

        S = N_m k_B [ln(V - N_m b) + c_v ln T],   U = c_v N_m k_B T - a N_m^2 / V,
        P = N_m k_B T / (V - N_m b) - a N_m^2 / V^2

    Without gradient (surface-tension) terms the model is ill-posed inside the spinodal
    (dP/drho < 0): particles there collapse at the resolution scale.  It is therefore only
    constructed with ``experimental=True``.

    Parameters: ``a`` [energy length^D], ``b`` [length^D] per molecule, ``molecular_mass``,
    ``cv`` (per molecule, units of k_B), ``kB``.
    """

    def __init__(self, a: float, b: float, molecular_mass: float, cv: float = 1.5, kB: float = 1.0,
                 experimental: bool = False):
        if not experimental:
            raise ValueError("VanDerWaalsParticle is ill-posed inside the spinodal without gradient terms "
                             "(docs/thermal.md); pass experimental=True to use it anyway")
        if not (math.isfinite(float(a)) and float(a) >= 0):
            raise ValueError(f"VanDerWaalsParticle: a must be >= 0, got {a!r}")
        self.a = float(a)
        self.b = _pos("VanDerWaalsParticle", "b", b)
        self.molecular_mass = _pos("VanDerWaalsParticle", "molecular_mass", molecular_mass)
        self.cv = _pos("VanDerWaalsParticle", "cv", cv)
        self.kB = _pos("VanDerWaalsParticle", "kB", kB)

    def _n(self, m):
        return np.asarray(m, dtype=float) / self.molecular_mass

    def heat_capacity(self, U, V, m):
        return self.cv * self.kB * self._n(m) * np.ones_like(np.asarray(U, dtype=float))

    def temperature(self, U, V, m):
        n = self._n(m)
        return (np.asarray(U, dtype=float) + self.a * n * n / V) / (self.cv * n * self.kB)

    def pressure(self, U, V, m):
        n = self._n(m)
        T = self.temperature(U, V, m)
        return n * self.kB * T / (V - n * self.b) - self.a * n * n / (V * V)

    def entropy(self, U, V, m):
        n = self._n(m)
        return n * self.kB * (np.log(V - n * self.b) + self.cv * np.log(self.temperature(U, V, m)))

    def energy(self, S, V, m):
        n = self._n(m)
        T = np.exp((np.asarray(S, dtype=float) / (n * self.kB) - np.log(V - n * self.b)) / self.cv)
        return self.cv * n * self.kB * T - self.a * n * n / V

    def domain_violation(self, U, V, m):
        return ~((self.temperature(U, V, m) > 0) & (np.asarray(V) > self._n(m) * self.b))

    def energy_at_temperature(self, T, V, m):
        n = self._n(m)
        return self.cv * n * self.kB * np.asarray(T, dtype=float) - self.a * n * n / V

    def sound_speed(self, rho, T) -> float:
        gamma = (self.cv + 1.0) / self.cv
        return math.sqrt(gamma * self.kB * T / self.molecular_mass)

    def to_dict(self):
        return {"type": "van_der_waals", "a": self.a, "b": self.b, "molecular_mass": self.molecular_mass,
                "cv": self.cv, "kB": self.kB, "experimental": True}

    def __repr__(self):
        return (f"VanDerWaalsParticle(a={self.a}, b={self.b}, molecular_mass={self.molecular_mass}, "
                f"cv={self.cv}, kB={self.kB}, experimental=True)")


RELATIONS = {"ideal_gas": IdealGasParticle, "tait_thermal": TaitThermalParticle,
             "van_der_waals": VanDerWaalsParticle}
