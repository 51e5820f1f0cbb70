"""Isothermal equations of state P(rho) (docs/model.md).

An EOS gives the pressure P(rho) [pressure], the squared sound speed dP/drho [velocity^2],
and the free energy per particle Psi(V) with Psi'(V) = -P(m/V) (docs/model.md), which makes
H = KE + sum_i Psi(V_i) a conserved quantity of the friction-free dynamics (docs/model.md).

Pressures are evaluated once per particle per step, between the density and the force pass,
by compiled vectorised code; the pair loop reads P_i / d_i^2 from the particle's fields.
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np
from . import FASTMATH

__all__ = ["EquationOfState", "TaitEOS", "LinearEOS", "IdealGasEOS", "CustomEOS"]


def _positive(name, cls, value):
    value = float(value)
    if not (math.isfinite(value) and value > 0):
        raise ValueError(f"{cls}: {name} must be positive and finite, got {value!r}")
    return value


def _finite(name, cls, value):
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{cls}: {name} must be finite, got {value!r}")
    return value


class EquationOfState:
    """Base class.  Subclasses implement :meth:`pressure`; ``rho0`` is the reference density."""

    rho0: float = 1.0
    #: (lo, hi) mass densities [mass/length^D] outside which the law does not hold, or None (the
    #: run guards then use their own range relative to rho0)
    valid_range = None

    def pressure(self, rho):
        raise NotImplementedError

    def sound_speed2(self, rho):
        """c^2 = dP/drho, by central difference unless a subclass knows it exactly."""
        rho = np.asarray(rho, dtype=np.float64)
        h = 1e-6 * np.maximum(np.abs(rho), 1e-12)
        return (self.pressure(rho + h) - self.pressure(rho - h)) / (2 * h)

    def sound_speed(self, rho=None) -> float:
        """Sound speed at ``rho`` (default rho0) [velocity]."""
        return float(np.sqrt(self.sound_speed2(self.rho0 if rho is None else rho)))

    def free_energy(self, V, m):
        """Psi(V) per particle of mass m; numerical integral -int P(m/V) dV from V0 = m/rho0."""
        from scipy.integrate import quad
        V = np.asarray(V, dtype=np.float64)
        mm = np.broadcast_to(np.asarray(m, dtype=np.float64), V.shape)
        out = np.array([-quad(lambda u, mi=mi: float(self.pressure(mi / u)), mi / self.rho0, v)[0]
                        for v, mi in zip(V.ravel(), mm.ravel())])
        return out.reshape(V.shape)

    def to_dict(self) -> dict:
        raise NotImplementedError


@nb.njit(cache=True, parallel=True, fastmath=FASTMATH)
def _tait_pressure(rho, rho0, gamma, B, pb, out):
    inv = 1.0 / rho0
    for i in nb.prange(rho.shape[0]):
        out[i] = B * ((rho[i] * inv) ** gamma - 1.0) + pb
    return out


class TaitEOS(EquationOfState):
    """Tait (Cole) equation, P = B[(rho/rho0)^gamma - 1] + P_b with B = rho0 c0^2/gamma.

    Parameters
    ----------
    rho0 : float   reference mass density [mass/length^D]
    c0 : float     sound speed at rho0 [length/time]; dP/drho(rho0) = c0^2
    gamma : float  exponent (default 7, LAMMPS sdpd/taitwater)
    background_pressure : float  P_b [pressure], default 0
    """

    def __init__(self, rho0=1.0, c0=10.0, gamma=7.0, background_pressure=0.0):
        cls = type(self).__name__
        self.rho0 = _positive("rho0", cls, rho0)
        self.c0 = _positive("c0", cls, c0)
        self.gamma = _positive("gamma", cls, gamma)
        if self.gamma == 1.0:
            raise ValueError(f"{cls}: gamma = 1 is the linear law; use LinearEOS")
        self.background_pressure = _finite("background_pressure", cls, background_pressure)
        self.B = self.rho0 * self.c0 ** 2 / self.gamma

    def pressure(self, rho, out=None):
        rho = np.asarray(rho, dtype=np.float64)
        if rho.ndim == 0:
            return float(self.B * ((rho / self.rho0) ** self.gamma - 1.0) + self.background_pressure)
        rho = np.ascontiguousarray(rho)
        if out is None:
            out = np.empty_like(rho)
        return _tait_pressure(rho, self.rho0, self.gamma, self.B, self.background_pressure, out)

    def sound_speed2(self, rho):
        rho = np.asarray(rho, dtype=np.float64)
        return self.c0 ** 2 * (rho / self.rho0) ** (self.gamma - 1.0)

    def free_energy(self, V, m):
        """Psi(V) = B[(m/rho0)^gamma V^(1-gamma)/(gamma-1) + V] - P_b V (docs/model.md)."""
        V = np.asarray(V, dtype=np.float64)
        g = self.gamma
        return self.B * ((m / self.rho0) ** g * V ** (1.0 - g) / (g - 1.0) + V) - self.background_pressure * V

    def to_dict(self):
        return {"type": "tait", "rho0": self.rho0, "c0": self.c0, "gamma": self.gamma,
                "background_pressure": self.background_pressure}

    def __repr__(self):
        return f"TaitEOS(rho0={self.rho0}, c0={self.c0}, gamma={self.gamma}, P_b={self.background_pressure})"


class LinearEOS(EquationOfState):
    """Linear law P = c^2 (rho - rho0) + P_b (docs/model.md; Mirheo's ``Linear``).

    Parameters: ``rho0`` [mass/length^D], ``c`` sound speed [length/time], ``background_pressure``.
    """

    def __init__(self, rho0=1.0, c=10.0, background_pressure=0.0):
        cls = type(self).__name__
        self.rho0 = _positive("rho0", cls, rho0)
        self.c = _positive("c", cls, c)
        self.background_pressure = _finite("background_pressure", cls, background_pressure)

    def pressure(self, rho, out=None):
        rho = np.asarray(rho, dtype=np.float64)
        p = self.c ** 2 * (rho - self.rho0) + self.background_pressure
        if out is not None and rho.ndim:
            out[:] = p
            return out
        return p

    def sound_speed2(self, rho):
        return np.full_like(np.asarray(rho, dtype=np.float64), self.c ** 2)

    def free_energy(self, V, m):
        """Psi(V) = -c^2 m ln V + (c^2 rho0 - P_b) V (docs/model.md)."""
        V = np.asarray(V, dtype=np.float64)
        return -self.c ** 2 * m * np.log(V) + (self.c ** 2 * self.rho0 - self.background_pressure) * V

    def to_dict(self):
        return {"type": "linear", "rho0": self.rho0, "c": self.c,
                "background_pressure": self.background_pressure}

    def __repr__(self):
        return f"LinearEOS(rho0={self.rho0}, c={self.c}, P_b={self.background_pressure})"


class IdealGasEOS(EquationOfState):
    """Ideal-gas isotherm P = (rho/m_mol) k_B T0 = n k_B T0 (docs/model.md).

    Parameters: ``kT0`` = k_B T0 [energy], ``molecular_mass`` m_mol [mass], ``rho0`` reference
    density used for set-up and time-step estimates [mass/length^D].  c^2 = k_B T0 / m_mol.
    """

    def __init__(self, kT0=1.0, molecular_mass=1.0, rho0=1.0):
        cls = type(self).__name__
        self.kT0 = _positive("kT0", cls, kT0)
        self.molecular_mass = _positive("molecular_mass", cls, molecular_mass)
        self.rho0 = _positive("rho0", cls, rho0)

    def pressure(self, rho, out=None):
        p = np.asarray(rho, dtype=np.float64) * (self.kT0 / self.molecular_mass)
        if out is not None and p.ndim:
            out[:] = p
            return out
        return p

    def sound_speed2(self, rho):
        return np.full_like(np.asarray(rho, dtype=np.float64), self.kT0 / self.molecular_mass)

    def free_energy(self, V, m):
        """Psi(V) = -(m/m_mol) k_B T0 ln V."""
        return -(m / self.molecular_mass) * self.kT0 * np.log(np.asarray(V, dtype=np.float64))

    def to_dict(self):
        return {"type": "ideal_gas", "kT0": self.kT0, "molecular_mass": self.molecular_mass,
                "rho0": self.rho0}

    def __repr__(self):
        return f"IdealGasEOS(kT0={self.kT0}, molecular_mass={self.molecular_mass}, rho0={self.rho0})"


class CustomEOS(EquationOfState):
    """A user-supplied P(rho), compiled with numba and applied by a compiled vectorised loop.

    Parameters
    ----------
    pressure_function : callable
        Scalar function rho -> P written in numba-compatible Python (math, numpy scalars).
        It is compiled with ``numba.vectorize``; it cannot be cached across processes (a
        compile of well under a second per process).
    rho0 : float
        Reference density for set-up and time-step estimates.
    """

    def __init__(self, pressure_function, rho0=1.0):
        if not callable(pressure_function):
            raise TypeError("CustomEOS: pressure_function must be callable rho -> P")
        self.rho0 = _positive("rho0", type(self).__name__, rho0)
        self._py = pressure_function
        try:
            self._vec = nb.vectorize(["float64(float64)"])(pressure_function)
        except Exception as exc:  # numba typing errors are long; keep the first line
            raise TypeError(f"CustomEOS: numba could not compile the pressure function: "
                            f"{str(exc).splitlines()[0]}") from exc
        p0 = float(self._vec(np.array([self.rho0]))[0])
        if not math.isfinite(p0):
            raise ValueError(f"CustomEOS: P(rho0) = {p0} is not finite")

    def __repr__(self):
        return f"CustomEOS({getattr(self._py, '__name__', 'pressure_function')}, rho0={self.rho0})"

    def pressure(self, rho, out=None):
        rho = np.asarray(rho, dtype=np.float64)
        if rho.ndim == 0:
            return float(self._vec(rho.reshape(1))[0])
        if out is not None:
            return self._vec(rho, out=out)
        return self._vec(rho)

    def to_dict(self):
        return {"type": "custom", "rho0": self.rho0, "function": getattr(self._py, "__name__", "?")}
