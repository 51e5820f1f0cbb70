"""Physical units in case files: the ``[units]`` table, quantities with units in numeric keys, and
the unit report of a run (docs/walls-and-flows.md, "Physical units in case files").

A case with a ``[units]`` table names the SI size of one internal unit of length L0, mass M0 and
time T0 (energy E0 = M0 L0^2/T0^2)::

    [units]
    length = "1 um"
    mass = "9.965e-16 kg"
    time = "1 us"
    temperature = "300 K"   # optional: the physical temperature, for the report
    thickness = "1 um"      # optional, 2D only: the slab thickness that turns 3D quantities into 2D ones

Every numeric key whose schema unit is a dimension (``Key.unit``: "length", "mass/length^D",
"mass/(length^(D-2) time)", "energy", "pressure" = energy/length^D, ...; D the case's dimension)
may then be a string with units, e.g. ``eta = "0.85 mPa*s"``, ``dt = "10 ns"``, ``box =
["20 um", "20 um"]``.  :func:`resolve_quantities` checks its dimension (with pint) and replaces
it by the number in internal units, once, before the per-key range checks of validation.  A plain
number is already in internal units.  Internal temperatures are energies (k_B = 1): a
temperature T given anywhere counts as the energy k_B T (k_B = 1.380649e-23 J/K), so ``kT =
"300 K"`` is k_B 300 K / E0; a key whose unit involves a temperature then needs
``thermal.kB`` / ``model.kB`` = 1 (the default).  In 2D with ``thickness`` = h, a quantity whose
dimension has one power of length too few (a 3D density kg/m^3, a viscosity Pa s, a pressure Pa)
is multiplied by h: the 2D case is a slab of thickness h.
"""
from __future__ import annotations

import copy
import math
import re

from .schema import ARRAY_TABLES, DPD_MODELS, DPD_SYSTEM, EOS_PARAMS, PAIR_KEYS, SCHEMA, CaseError

__all__ = ["UNIT_KEYS", "resolve_quantities", "case_unit_system", "dimension_of", "si_comment",
           "units_entry", "units_report", "base_scales"]

#: the keys of [units] (length, mass, time are required together; the others are optional)
UNIT_KEYS = ("length", "mass", "time", "temperature", "thickness")
_BASE = ("length", "mass", "time")
_LATTICE_D = {"sc": 3, "fcc": 3, "square": 2, "hexagonal": 2}
_TOKEN = re.compile(r"\s*([A-Za-z_]+|\d+|[()/^*+-])")


def _dims(**e):
    return {k: v for k, v in e.items() if v}


def _named(name, D):
    """Exponents {length, mass, time} of a named dimension (temperature counted as energy)."""
    return {"length": {"length": 1}, "mass": {"mass": 1}, "time": {"time": 1},
            "energy": {"mass": 1, "length": 2, "time": -2},
            "temperature": {"mass": 1, "length": 2, "time": -2},
            "pressure": _dims(mass=1, length=2 - D, time=-2)}.get(name)


def _mul(a, b, power=1):
    out = dict(a)
    for k, v in b.items():
        out[k] = out.get(k, 0) + power * v
    return {k: v for k, v in out.items() if v}


def dimension_of(unit: str, D: int):
    """Exponents {length, mass, time} of a schema unit string such as "mass/(length^(D-2) time)"
    in D dimensions (a temperature counts as an energy, k_B = 1); None when the unit is not a
    dimension (""; "Delta", "rho0": multiples of case values; "... or kB")."""
    if not unit or " or " in unit:
        return None
    tokens = _TOKEN.findall(unit)
    if "".join(tokens) != unit.replace(" ", ""):
        return None
    pos = 0

    def peek():
        return tokens[pos] if pos < len(tokens) else None

    def take():
        nonlocal pos
        pos += 1
        return tokens[pos - 1]

    def exponent():
        t = take()
        if t == "D":
            return D
        if t.isdigit():
            return int(t)
        if t == "(":
            value = D if take() == "D" else None
            sign = take()
            n = take()
            if value is None or sign not in "+-" or not n.isdigit() or take() != ")":
                raise ValueError(unit)
            return value + int(n) if sign == "+" else value - int(n)
        raise ValueError(unit)

    def factor():
        t = take()
        if t == "(":
            d = product()
            if take() != ")":
                raise ValueError(unit)
        elif t == "1":
            d = {}
        else:
            d = _named(t, D)
            if d is None:
                raise ValueError(unit)
        if peek() == "^":
            take()
            p = exponent()
            d = {k: v * p for k, v in d.items() if v * p}
        return d

    def product():
        d = factor()
        while peek() not in (None, ")"):
            if peek() == "/":
                take()
                d = _mul(d, factor(), -1)
            else:
                if peek() == "*":
                    take()
                d = _mul(d, factor())
        return d

    try:
        d = product()
        return d if pos == len(tokens) else None
    except (ValueError, IndexError):
        return None


def _fmt_dims(d):
    if not d:
        return "dimensionless"
    return " ".join(f"[{k}]" + (f"^{v}" if v != 1 else "") for k in ("mass", "length", "time")
                    for v in [d.get(k, 0)] if v)


def _case_dimension(data):
    s = data.get("system", {}) if isinstance(data.get("system"), dict) else {}
    if s.get("dimension") in (2, 3):
        return s["dimension"]
    if isinstance(s.get("lattice"), str) and s["lattice"] in _LATTICE_D:  # a raw value: any type
        return _LATTICE_D[s["lattice"]]
    if isinstance(s.get("box"), list) and len(s["box"]) in (2, 3):
        return len(s["box"])
    return 3


def _table_keys(table):
    """Every key of ``table`` over all model types and EOS laws (same-named keys share a unit)."""
    keys = dict(SCHEMA.get(table, {}))
    if table == "system":
        keys.update(DPD_SYSTEM)
    elif table == "model":
        for m in DPD_MODELS.values():
            keys.update(m)
    elif table == "eos":
        for p in EOS_PARAMS.values():
            keys.update(p)
    return keys


def _array_keys(table, name):
    if table == "model" and name == "pair":
        return {k: v for p in PAIR_KEYS.values() for k, v in p.items()}
    return ARRAY_TABLES.get(table, {}).get(name)


class _Converter:
    """Turns the strings with units of one raw case into internal numbers."""

    def __init__(self, units, D, errors):
        self.D, self.errors, self.us = D, errors, None
        self.thickness = None
        self.temperature_keys = []
        if units is None:
            return
        from .units import UnitSystem
        missing = [k for k in _BASE if k not in units]
        if missing:
            errors.append(CaseError(f"units: give length, mass and time together (the internal base "
                                    f"units); missing {', '.join(missing)}"))
            return
        want = {"length": "m", "mass": "kg", "time": "s", "thickness": "m", "temperature": "K"}
        q = {}
        for k, v in units.items():
            if k not in want or not isinstance(v, str):
                continue  # reported by validation
            try:
                q[k] = self.ureg.Quantity(v)
            except Exception as exc:  # pint raises several types
                errors.append(CaseError(f"units.{k}: cannot read {v!r} as a quantity ({exc})"))
                continue
            expected = self.ureg.Quantity(1, want[k]).dimensionality
            if q[k].dimensionality != expected:
                errors.append(CaseError(f"units.{k}: {v!r} is {q[k].dimensionality}, expected {expected}"))
                del q[k]
            elif not q[k].to_base_units().magnitude > 0:
                errors.append(CaseError(f"units.{k}: {v!r} must be positive"))
                del q[k]
        if "thickness" in units and D != 2:
            errors.append(CaseError("units.thickness: the slab thickness is for 2D cases only"))
        if all(k in q for k in _BASE):
            self.us = UnitSystem(q["length"], q["mass"], q["time"])
            if "thickness" in q:
                self.thickness = q["thickness"].to("m").magnitude

    @property
    def ureg(self):
        from .units import _ureg
        return _ureg()

    def convert(self, path, key, value):
        """The internal number of ``value`` (a string with units) for ``key``; None on error
        (``value`` itself, for validation to refuse, when it is no quantity and there is no
        [units])."""
        want = dimension_of(key.unit, self.D)
        if want is None or self.us is None:
            try:
                dimensioned = not self.ureg.Quantity(value).dimensionless
            except Exception:  # not a quantity at all: validation says what the key takes
                dimensioned = False
            if not dimensioned:
                return value
        if want is None:
            self.errors.append(CaseError(f"{path}: {value!r}: this key takes a plain number "
                                         f"(unit: {key.unit or 'dimensionless'}), not a quantity with units"))
            return None
        if self.us is None:
            self.errors.append(CaseError(f"{path}: {value!r} has units, but the case has no [units] table "
                                         f"(length, mass, time); add one or give the number in internal "
                                         f"units [{key.unit}]"))
            return None
        try:
            q = self.ureg.Quantity(value)
        except Exception as exc:  # pint raises several types
            self.errors.append(CaseError(f"{path}: cannot read {value!r} as a quantity with units ({exc})"))
            return None
        dims = dict(q.dimensionality)
        t = dims.pop("[temperature]", 0)
        if set(dims) - {"[length]", "[mass]", "[time]"}:
            self.errors.append(CaseError(f"{path}: {value!r} is {q.dimensionality}, expected {key.unit} "
                                         f"= {_fmt_dims(want)} in {self.D}D"))
            return None
        if t:
            from .units import K_B
            self.temperature_keys.append(path)
            if dims == {} and t == 1:
                si = K_B * q.to("K").magnitude  # absolute temperature (also from degC)
            else:
                si = q.to_base_units().magnitude * K_B ** t
        else:
            si = q.to_base_units().magnitude
        given = {k[1:-1]: v for k, v in dims.items()}
        given = _mul(given, {"mass": t, "length": 2 * t, "time": -2 * t})
        if given != want and self.thickness is not None and _mul(given, {"length": 1}) == want:
            si *= self.thickness
            given = want
        if given != want:
            hint = (" (a 3D quantity in a 2D case: give [units] thickness)"
                    if self.D == 2 and _mul(given, {"length": 1}) == want else "")
            self.errors.append(CaseError(f"{path}: {value!r} is {_fmt_dims(given)}, expected {key.unit} = "
                                         f"{_fmt_dims(want)} in {self.D}D{hint}"))
            return None
        us = self.us
        return float(si / (us.L0 ** want.get("length", 0) * us.M0 ** want.get("mass", 0)
                           * us.T0 ** want.get("time", 0)))

    def table(self, path, given, keys, arrays=None):
        out = {}
        for name, value in given.items():
            if arrays and name in arrays and isinstance(value, (list, dict)):
                entries = [value] if isinstance(value, dict) else value
                out[name] = [self.table(f"{path}.{name}[{k}]", e, arrays[name]) if isinstance(e, dict) else e
                             for k, e in enumerate(entries)]
                continue
            key = keys.get(name)
            if key is None or key.kind not in ("float", "floats"):
                out[name] = value
            elif key.kind == "float" and isinstance(value, str):
                v = self.convert(f"{path}.{name}", key, value)
                if v is not None:
                    out[name] = v
            elif key.kind == "floats" and isinstance(value, list) and any(isinstance(v, str) for v in value):
                items = [self.convert(f"{path}.{name}[{k}]", key, v) if isinstance(v, str) else v
                         for k, v in enumerate(value)]
                if None not in items:
                    out[name] = items
            else:
                out[name] = value
        return out


def resolve_quantities(data: dict, errors: list) -> dict:
    """The raw case ``data`` with every string with units of a numeric key replaced by its value
    in the internal units of ``data["units"]`` (a copy; ``data`` is not changed).  Each problem
    (a wrong dimension, units without [units], an unreadable quantity) is appended to ``errors``
    as a CaseError naming the key, and that key is left out (its default stands in)."""
    if not isinstance(data, dict):
        return data
    units = data.get("units")
    units = units if isinstance(units, dict) and units else None  # an empty [units]: reduced units
    conv = _Converter(units, _case_dimension(data), errors)
    out = copy.deepcopy(data)
    for table, given in data.items():
        if not isinstance(given, dict) or table == "units":
            continue
        keys = _table_keys(table)
        arrays = {n: _array_keys(table, n) for n in ARRAY_TABLES.get(table, {})}
        out[table] = conv.table(table, given, keys, arrays)
    for path in conv.temperature_keys[:1]:
        for table in ("thermal", "model"):
            kb = out.get(table, {}).get("kB", 1.0) if isinstance(out.get(table), dict) else 1.0
            if isinstance(kb, (int, float)) and kb != 1.0:
                errors.append(CaseError(f"{path}: a quantity with a temperature needs {table}.kB = 1 "
                                        f"(internal temperatures are energies), got {kb!r}"))
    return out


def case_unit_system(case):
    """The :class:`sdpd.config.units.UnitSystem` of a resolved case's [units], or None."""
    u = case.get("units") or {}
    if not all(u.get(k) for k in _BASE):
        return None
    from .units import UnitSystem
    return UnitSystem(u["length"], u["mass"], u["time"])


def units_entry(case):
    """{name: quantity string} of the case's [units] (the base scales and energy), or None."""
    us = case_unit_system(case)
    if us is None:
        return None
    entry = {k: v for k, v in case["units"].items() if v}
    entry["energy"] = f"{us.energy:.6g} J"
    return entry


_SI_NAMES = {(("length", 1),): "m", (("mass", 1),): "kg", (("time", 1),): "s",
             (("length", 2), ("mass", 1), ("time", -2)): "J", (("length", 1), ("time", -1)): "m/s",
             (("length", 1), ("time", -2)): "m/s^2", (("time", -1),): "1/s"}


def _si_unit(d):
    named = _SI_NAMES.get(tuple(sorted(d.items())))
    if named:
        return named
    return " ".join(f"{s}^{d[k]}" if d[k] != 1 else s for k, s in (("mass", "kg"), ("length", "m"),
                                                                     ("time", "s")) if d.get(k))


def si_comment(case, unit, value):
    """"= <value in SI>" for a key of schema ``unit`` of a case with [units] ("" otherwise); an
    energy also as a temperature k_B T."""
    us = case_unit_system(case)
    D = (case.get("system") or {}).get("dimension") or _case_dimension(case)
    d = dimension_of(unit, D) if us is not None else None
    if not d or not isinstance(value, (int, float, list)) or isinstance(value, bool):
        return ""
    scale = us.L0 ** d.get("length", 0) * us.M0 ** d.get("mass", 0) * us.T0 ** d.get("time", 0)
    vals = value if isinstance(value, list) else [value]
    if not all(isinstance(v, (int, float)) for v in vals):
        return ""
    text = ", ".join(f"{v * scale:.6g}" for v in vals)
    text = f"= [{text}] {_si_unit(d)}" if isinstance(value, list) else f"= {text} {_si_unit(d)}"
    if d == {"mass": 1, "length": 2, "time": -2} and not isinstance(value, list):
        from .units import K_B
        text += f" = k_B x {value * scale / K_B:.6g} K"
    return text


def base_scales(case):
    """{"length": L0 [m], "mass": M0 [kg], "time": T0 [s]} of the case's [units], or None: the
    ``units`` argument of the trajectory writers."""
    us = case_unit_system(case)
    return None if us is None else {"length": us.L0, "mass": us.M0, "time": us.T0}


def _flow_scale(case, sim):
    """(R, V, sentence): the length and velocity scale of the case's flow."""
    from .flows import exact_velocity, wall_layers
    import numpy as np
    s = case["system"]
    L = [float(x) for x in sim.state.box.lengths]
    w, fl = case.get("walls") or {}, case.get("flow") or {}
    if w.get("type") == "channel":
        n = s["n"] if isinstance(s["n"], list) else [s["n"]] * s["dimension"]
        H = n[1] * s["spacing"]
        lo = wall_layers(case) * s["spacing"]
        u = exact_velocity(case, np.linspace(lo, lo + H, 401), L[1])
        return H, float(np.max(np.abs(u))), "channel width H and the analytic maximum velocity"
    if w.get("type") == "none" and (fl.get("body_force") or fl.get("shear_rate")):
        u = exact_velocity(case, np.linspace(0.0, L[1], 801), L[1])
        if u is not None:
            return L[1], float(np.max(np.abs(u))), "box edge L_y and the analytic maximum velocity"
    if w.get("type") == "bodies" and w.get("body"):
        eta = (case.get("model") or {}).get("eta") or 0.0
        gdot = abs(fl.get("shear_rate") or 0.0)
        speeds = []
        for e in w["body"]:
            a = e["radius"]
            om = e.get("angular_velocity") or [0.0]
            U = math.sqrt(sum(x * x for x in (e.get("velocity") or [0.0])))
            F = math.sqrt(sum(x * x for x in (e.get("force") or [0.0])))
            stokes = F / (6.0 * math.pi * eta * a) if eta > 0 else 0.0
            speeds.append(max(U + math.sqrt(sum(x * x for x in om)) * a, stokes, gdot * a))
        return min(e["radius"] for e in w["body"]), max(speeds), \
            "smallest body radius a and the largest body speed (|U| + |omega| a, |F|/(6 pi eta a), " \
            "or shear rate x a)"
    round_walls = list(w.get("cylinder") or []) + list(w.get("sphere") or [])
    if w.get("type") == "curved" and round_walls:
        speeds = []
        for e in round_walls:
            om = e.get("angular_velocity") or 0.0
            om = math.sqrt(sum(x * x for x in om)) if isinstance(om, list) else abs(om)
            U = math.sqrt(sum(x * x for x in (e.get("velocity") or [0.0])))
            speeds.append(U + om * e["radius"])
        return min(e["radius"] for e in round_walls), max(speeds), \
            "smallest wall radius and the largest wall speed |U| + |omega| R"
    m = float(sim.state.mass[0])
    kT = float((case.get("model") or {}).get("kT") or 0.0)
    return min(L[:sim.state.dim]), math.sqrt(kT / m) if m > 0 else 0.0, \
        "smallest box edge and the thermal velocity sqrt(kT/m)"


def _sound_speed(case):
    e = case.get("eos") or {}
    if e.get("type") == "tait":
        return e["c0"]
    if e.get("type") == "linear":
        return e["c"]
    if e.get("type") == "ideal_gas":
        return math.sqrt(e["kT0"] / e["molecular_mass"])
    return None


def units_report(case, sim):
    """The lines of a run's unit report: the unit system, the flow scale, Re, Ma (and Pe, Pr of a
    thermal case: the thermal diffusivity chi = kappa/(rho0 cv)), and dt with its limits in
    internal and (with [units]) SI units."""
    us = case_unit_system(case)
    lines = []
    if us is None:
        lines.append("units: reduced (length, mass, time, energy in the case's own units; no [units] table)")
    else:
        u = case["units"]
        extra = f", thickness {u['thickness']}" if u.get("thickness") else ""
        lines.append(f"units: length L0 = {u['length']}, mass M0 = {u['mass']}, time T0 = {u['time']}"
                     f"{extra}; energy E0 = M0 L0^2/T0^2 = {us.energy:.6g} J = k_B x {us.energy / _kb():.6g} K "
                     f"(temperatures as k_B T in E0)")
    c = _sound_speed(case) if case.get("model", {}).get("type", "sdpd") == "sdpd" else None
    if c is not None:
        R, V, what = _flow_scale(case, sim)
        nu = case["model"]["eta"] / case["system"]["rho0"]
        diff = None
        th = case.get("thermal") or {}
        if th.get("enabled") and th.get("relation") == "tait_thermal":
            diff = th["kappa"] / (case["system"]["rho0"] * th["cv"])
        from .units import flow_report
        rep = flow_report(case["system"]["rho0"], case["model"]["eta"], c, R, V, diffusivity=diff, warn=False)
        si = (lambda v, unit: f" ({us.to_si(v, unit).magnitude:.4g} {unit})") if us is not None else (lambda v, unit: "")
        lines.append(f"flow scale: {what}: R = {R:.4g}{si(R, 'um')}, V = {V:.4g}{si(V, 'm/s')}; "
                     f"sound speed c = {c:.4g}{si(c, 'm/s')}, nu = {nu:.4g}{si(nu, 'm^2/s')}")
        nums = f"Re = R V/nu = {rep['Re']:.4g}, Ma = V/c = {rep['Ma']:.4g}"
        if diff is not None:
            nums += f", Pe = R V/chi = {rep['Pe']:.4g}, Pr = nu/chi = {rep['Sc']:.4g}"
        lines.append("dimensionless numbers: " + nums + ("; Ma > 0.1: raise the sound speed"
                                                         if rep["Ma"] > 0.1 else ""))
        if us is not None and u.get("temperature"):
            m = float(sim.state.mass[0]) * us.M0
            T = us.to_internal(u["temperature"]) * us.energy / _kb()
            vt = math.sqrt(_kb() * T / m)
            lines.append(f"at T = {u['temperature']}: particle mass m = {m:.4g} kg, thermal velocity "
                         f"sqrt(k_B T/m) = {vt:.4g} m/s = {vt / (V * us.L0 / us.T0) if V > 0 else math.inf:.3g} V")
    elif c is None:
        lines.append("dimensionless numbers: not computed (a DPD-family model has no sound-speed or "
                     "viscosity parameter)")
    if us is not None:
        lim = sim.timestep_limits()
        dt = sim.integrator.dt
        lines.append(f"dt = {dt:g} = {dt * us.T0:.4g} s; limits (docs/model.md): "
                     + ", ".join(f"{k} {v:.4g} ({v * us.T0:.4g} s)" for k, v in lim.items()))
    return lines


def _kb():
    from .units import K_B
    return K_B
