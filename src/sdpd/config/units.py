"""Physical units at the input boundary (review Secs. 4, 11; docs/model.md).

The engine works in internal units; a case may be written in SI with a unit-aware library
(pint) and is mapped here, once, before anything is built:

    us = UnitSystem(length="1 um", mass="1e-15 kg", time="1 us")   # the internal base scales
    us.to_internal("1e-3 Pa*s")      # -> eta in internal units (a float)
    us.to_si(2.0, "m/s")             # -> 2 internal velocity units as a pint Quantity in m/s

Only length, mass, time and temperature are mapped.  A temperature T is turned into the
energy k_B T (internal energy units M0 L0^2/T0^2).  pint is imported lazily, so the rest of the
package never needs it.

:func:`si_case` maps a dict of SI quantities of an isothermal case (spacing, rho0, eta, c0,
temperature, dt, ...) to internal values with the natural choice L0 = Delta, M0 = rho0
Delta^D, T0 = Delta/c0 (or Delta^2/nu without c0), and :func:`flow_report` gives the review
Sec. 11 numbers of a flow of size R and speed V:

    Mach  Ma = V/c,            Reynolds Re = R V/nu,
    Schmidt Sc = nu/D_s,       Peclet  Pe = R V/D_s          (D_s a diffusivity, if given)
    sonic t_s = R/c, viscous t_nu = R^2/nu, convective t_V = R/V, diffusive t_D = R^2/D_s

(the review prints Re as "R^2 V/nu" and Pe as "t_V/t_D"; the ratios of its own time scales,
t_nu/t_V and t_D/t_V, are the ones used here), the particle's thermal velocity per component
sqrt(k_B T/m), m = rho0 V_particle (review Sec. 4, Eq. (8): <v^2> = D k_B T/m), and the
time-step limits of docs/model.md  It warns (UnitsWarning) when Ma > 0.1 or dt exceeds a
limit.
"""
from __future__ import annotations

import json
import math
import warnings

__all__ = ["UnitSystem", "UnitsWarning", "si_case", "flow_report", "thermal_velocity", "K_B"]

K_B = 1.380649e-23  # J/K (exact, SI 2019)


class UnitsWarning(UserWarning):
    pass


def _ureg():
    import pint
    global _REG
    try:
        return _REG
    except NameError:
        _REG = pint.UnitRegistry()
        return _REG


def _quantity(q, name="quantity"):
    """A pint Quantity from a Quantity, a string such as '1e-3 Pa*s', or a (value, unit) pair."""
    ureg = _ureg()
    if isinstance(q, ureg.Quantity):
        return q
    if isinstance(q, str):
        try:
            return ureg.Quantity(q)
        except Exception as exc:  # pint raises several types
            raise ValueError(f"{name}: cannot read {q!r} as a quantity with units ({exc})") from None
    if isinstance(q, (tuple, list)) and len(q) == 2:
        return ureg.Quantity(float(q[0]), str(q[1]))
    raise TypeError(f"{name}: expected a pint Quantity, a string like '1e-3 Pa*s' or (value, unit), "
                    f"got {type(q).__name__}")


class UnitSystem:
    """Internal units defined by three SI scales: length L0, mass M0, time T0.

    Parameters
    ----------
    length, mass, time : quantity
        One internal unit of each, e.g. ``"1 um"``, ``"1e-15 kg"``, ``"1 ns"`` (pint
        Quantities or strings).  Energy is M0 L0^2/T0^2; a temperature maps to k_B T.
    """

    def __init__(self, length, mass, time):
        self.L0 = _quantity(length, "length").to("m").magnitude
        self.M0 = _quantity(mass, "mass").to("kg").magnitude
        self.T0 = _quantity(time, "time").to("s").magnitude
        for n, v in (("length", self.L0), ("mass", self.M0), ("time", self.T0)):
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"UnitSystem: {n} scale must be positive, got {v!r}")

    @property
    def energy(self) -> float:
        """One internal energy unit [J]."""
        return self.M0 * self.L0 ** 2 / self.T0 ** 2

    def _scale(self, dims) -> float:
        bad = set(dims) - {"[length]", "[mass]", "[time]", "[temperature]"}
        if bad:
            raise ValueError(f"UnitSystem: cannot map dimensions {sorted(bad)} (only length, mass, "
                             f"time, temperature)")
        a, b, c = dims.get("[length]", 0), dims.get("[mass]", 0), dims.get("[time]", 0)
        return self.L0 ** a * self.M0 ** b * self.T0 ** c

    def to_internal(self, q, name="quantity") -> float:
        """Magnitude of ``q`` in internal units; a temperature becomes k_B T / energy unit."""
        q = _quantity(q, name).to_base_units()
        dims = dict(q.dimensionality)
        if dims == {"[temperature]": 1}:
            T = q.to("K").magnitude if not q.units == _ureg().kelvin else q.magnitude
            return K_B * T / self.energy
        if "[temperature]" in dims:
            raise ValueError(f"{name}: only a bare temperature can be mapped (to k_B T)")
        return float(q.magnitude / self._scale(dims))

    def to_si(self, value: float, unit: str):
        """``value`` internal units of the dimension of ``unit``, as a pint Quantity in ``unit``
        (a temperature unit reads ``value`` as k_B T)."""
        ureg = _ureg()
        u = ureg.Quantity(1.0, unit)
        dims = dict(u.to_base_units().dimensionality)
        if dims == {"[temperature]": 1}:
            return ureg.Quantity(value * self.energy / K_B, "K").to(unit)
        base = u.to_base_units()
        si = value * self._scale(dims)
        return ureg.Quantity(si, base.units).to(unit)

    def to_dict(self) -> dict:
        return {"length_m": self.L0, "mass_kg": self.M0, "time_s": self.T0, "energy_J": self.energy,
                "k_B_J_per_K": K_B}

    def write(self, path):
        """Write the mapping (JSON) next to a run's output."""
        with open(path, "w") as fh:
            json.dump(self.to_dict(), fh, indent=2)
        return path

    def __repr__(self):
        return f"UnitSystem(length={self.L0:g} m, mass={self.M0:g} kg, time={self.T0:g} s)"


# keys of an SI case and the internal name of each
_SI_KEYS = ("spacing", "rho0", "eta", "zeta", "c0", "temperature", "kT", "dt", "length", "velocity",
            "acceleration", "diffusivity", "rc", "box")


def si_case(si: dict, dim: int = 3):
    """Map an SI case to internal units.  Returns (internal dict, UnitSystem).

    ``si`` holds quantities (pint or strings): ``spacing`` (Delta) and ``rho0`` are required;
    ``c0`` or ``eta`` fixes the time unit (T0 = Delta/c0 if c0 is given, else Delta^2 rho0/eta);
    any of ``eta``, ``zeta``, ``temperature`` (-> ``kT``), ``dt``, ``length``, ``velocity``,
    ``acceleration``, ``diffusivity``, ``rc`` are mapped too.  Internal units: Delta = 1,
    rho0 = 1 (so m = 1), and c0 = 1 or nu = 1.
    """
    if dim not in (2, 3):
        raise ValueError(f"si_case: dim must be 2 or 3, got {dim!r}")
    unknown = set(si) - set(_SI_KEYS)
    if unknown:
        raise ValueError(f"si_case: unknown keys {sorted(unknown)}; allowed: {', '.join(_SI_KEYS)}")
    for k in ("spacing", "rho0"):
        if k not in si:
            raise ValueError(f"si_case: {k!r} is required")
    dx = _quantity(si["spacing"], "spacing").to("m").magnitude
    rho = _quantity(si["rho0"], "rho0").to_base_units().magnitude  # kg/m^D
    M0 = rho * dx ** dim
    if "c0" in si:
        T0 = dx / _quantity(si["c0"], "c0").to("m/s").magnitude
    elif "eta" in si:
        eta = _quantity(si["eta"], "eta").to_base_units().magnitude
        T0 = dx * dx * rho / eta
    else:
        raise ValueError("si_case: give c0 or eta (they fix the time unit)")
    us = UnitSystem((dx, "m"), (M0, "kg"), (T0, "s"))
    out = {}
    for k, q in si.items():
        if k == "temperature":
            out["kT"] = us.to_internal(q, k)
        else:
            out[k] = us.to_internal(q, k)
    return out, us


def thermal_velocity(kT: float, mass: float) -> float:
    """sqrt(k_B T/m): the rms velocity per component of a particle (review Sec. 4, Eq. (8))."""
    if not (kT >= 0 and mass > 0):
        raise ValueError("thermal_velocity: need kT >= 0 and mass > 0")
    return math.sqrt(kT / mass)


def flow_report(rho0, eta, c, length, velocity, temperature=None, kT=None, particle_volume=None,
                spacing=None, dim: int = 3, diffusivity=None, acceleration=None, dt=None,
                warn: bool = True) -> dict:
    """Review Sec. 11 numbers, thermal velocity and time-step limits of a flow.

    All arguments in one consistent unit system (SI floats, or internal units); ``temperature``
    (K, SI only) or ``kT`` (energy); ``particle_volume`` V_i = Delta^D (default from
    ``spacing``).  Returns a dict of floats (NaN where undefined); warns on Ma > 0.1 and on
    dt above a limit.
    """
    rho0, eta, c, R, V = (float(v) for v in (rho0, eta, c, length, velocity))
    nu = eta / rho0
    rep = {"nu": nu, "Ma": V / c, "Re": R * V / nu if nu > 0 else math.inf,
           "t_sonic": R / c, "t_viscous": R * R / nu if nu > 0 else math.inf,
           "t_convective": R / V if V > 0 else math.inf}
    if diffusivity is not None:
        Ds = float(diffusivity)
        rep.update({"Sc": nu / Ds, "Pe": R * V / Ds, "t_diffusive": R * R / Ds})
    else:
        rep.update({"Sc": math.nan, "Pe": math.nan, "t_diffusive": math.nan})
    if kT is None and temperature is not None:
        kT = K_B * float(temperature)
    if particle_volume is None and spacing is not None:
        particle_volume = float(spacing) ** dim
    if kT is not None and particle_volume is not None:
        m = rho0 * float(particle_volume)
        rep["particle_mass"] = m
        rep["thermal_velocity"] = thermal_velocity(float(kT), m)  # per component
        rep["thermal_speed_rms"] = math.sqrt(dim) * rep["thermal_velocity"]
    if spacing is not None:
        dx = float(spacing)
        lim = {"dt_acoustic": 0.25 * dx / (c + V), "dt_viscous": 0.125 * dx * dx / nu if nu > 0 else math.inf}
        if acceleration:
            lim["dt_force"] = 0.25 * math.sqrt(dx / abs(float(acceleration)))
        lim["dt_limit"] = min(lim.values())
        rep.update(lim)
    if warn and rep["Ma"] > 0.1:
        warnings.warn(f"Mach number {rep['Ma']:.3g} > 0.1: compressibility errors of order Ma^2; "
                      f"raise the sound speed c", UnitsWarning, stacklevel=2)
    if dt is not None and "dt_limit" in rep:
        rep["dt"] = float(dt)
        if warn and float(dt) > rep["dt_limit"]:
            warnings.warn(f"dt = {float(dt):.4g} exceeds the docs/model.md limit {rep['dt_limit']:.4g}",
                          UnitsWarning, stacklevel=2)
    return rep
