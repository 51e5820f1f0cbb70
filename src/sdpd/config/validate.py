"""Validation of a parsed case: per-key type and range checks against the schema, then the
cross-checks between keys (lattice and dimension, kernel support against spacing and box, walls and
flows, thermal relation); every problem becomes one :class:`CaseError` line naming the key path.
"""
from __future__ import annotations

import copy
import difflib
import math
import os
import re

from .case_units import resolve_quantities
from .flows import has_flow, wall_layers
from .schema import (_LATTICE_DIM, ARRAY_TABLES, DPD_MODELS, DPD_SYSTEM, EOS_PARAMS, MODEL_TYPES, PAIR_KEYS,
                     SCHEMA, SDPD_ONLY_TABLES, TOP, CaseError, Key)

__all__ = ["validate_case", "lattice_box", "file_checks", "MAX_PARTICLES"]


_NAME = re.compile(r"[A-Za-z0-9_]+")


def _type_name(value):
    return {bool: "a boolean", int: "an integer", float: "a number", str: "a string",
            list: "an array", dict: "a table"}.get(type(value), type(value).__name__)


def _check_value(path, key: Key, value):
    """Return the converted value or raise CaseError naming ``path``."""
    want = key.describe_type()
    bad = CaseError(f"{path}: expected {want}, got {_type_name(value)} {value!r}")
    kind = key.kind
    if kind == "bool":
        if not isinstance(value, bool):
            raise bad
        return value
    if kind == "str":
        if not isinstance(value, str):
            raise bad
        if key.choices and value not in key.choices:
            close = difflib.get_close_matches(value, key.choices, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise CaseError(f"{path}: {value!r} is not allowed{hint}; expected {want}")
        return value
    if kind == "strs":
        if not isinstance(value, list) or not value or not all(isinstance(v, str) for v in value):
            raise bad
        for v in value:
            if not _NAME.fullmatch(v):
                raise CaseError(f"{path}: {v!r} is not a valid name; expected {want}")
        return list(value)
    if kind == "floats":
        if not isinstance(value, list) or not value or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            raise bad
        if not all(math.isfinite(v) for v in value):
            raise CaseError(f"{path}: expected finite numbers, got {value!r}")
        return [float(v) for v in value]
    if kind == "ints":
        items = value if isinstance(value, list) else [value]
        if not items or not all(isinstance(v, int) and not isinstance(v, bool) for v in items):
            raise bad
        for v in items:
            _range(path, key, v, want)
        return value if isinstance(value, list) else int(value)
    if kind == "int":
        if not isinstance(value, int) or isinstance(value, bool):
            raise bad
        if key.choices and value not in key.choices:
            raise CaseError(f"{path}: {value!r} is not allowed; expected {want}")
        _range(path, key, value, want)
        return value
    # float
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise bad
    value = float(value)
    if not math.isfinite(value):
        raise CaseError(f"{path}: expected a finite number, got {value!r}")
    _range(path, key, value, want)
    return value


def _range(path, key, v, want):
    lo, hi = key.minimum, key.maximum
    if lo is not None and (v <= lo if key.exclusive else v < lo):
        raise CaseError(f"{path}: {v!r} is out of range; expected {want}")
    if hi is not None and v > hi:
        raise CaseError(f"{path}: {v!r} is out of range; expected {want}")


def _unknown(path, name, allowed):
    full = f"{path}.{name}" if path else name
    close = difflib.get_close_matches(name, list(allowed), n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    where = (f"[{path}]" if "[" not in path else path) if path else "the top level"
    return CaseError(f"{full}: unknown key{hint}; allowed in {where}: {', '.join(allowed)}")


def _table(path, given, keys, errors, arrays=None, elsewhere=None):
    """Validate one table; returns the resolved table (defaults filled, None kept for 'auto').
    ``arrays``: the table's arrays of tables ({name: keys of an entry}, e.g. [[walls.cylinder]]),
    resolved as lists of entries (empty when not given).  ``elsewhere``: {name: sentence} of the
    keys this table takes for another model type (the sentence says which)."""
    out = {}
    arrays = arrays or {}
    elsewhere = elsewhere or {}
    for name, value in given.items():
        if name in arrays:
            out[name] = _array_table(f"{path}.{name}", value, arrays[name], errors)
            continue
        if name not in keys:
            allowed = list(keys) + [f"[[{path}.{a}]]" for a in arrays]
            if name in elsewhere:
                errors.append(CaseError(f"{path}.{name}: {elsewhere[name]}; [{path}] here takes: "
                                        f"{', '.join(allowed)}"))
            else:
                errors.append(_unknown(path, name, allowed))
            continue
        try:
            out[name] = _check_value(f"{path}.{name}", keys[name], value)
        except CaseError as exc:
            errors.append(exc)
    for name, key in keys.items():
        out.setdefault(name, copy.copy(key.default))
    for name in arrays:
        out.setdefault(name, [])
    return out


def _array_table(path, value, keys, errors):
    """The entries of an array of tables ``[[path]]`` (a single table counts as one entry), each
    validated as a table; entry k's keys are reported as ``path[k].key``."""
    if isinstance(value, dict):
        value = [value]
    if not isinstance(value, list) or not all(isinstance(v, dict) for v in value):
        errors.append(CaseError(f"{path}: expected an array of tables [[{path}]], got "
                                f"{_type_name(value)} {value!r}"))
        return []
    return [_table(f"{path}[{k}]", entry, keys, errors) for k, entry in enumerate(value)]


def validate_case(data: dict, source: str = "case", read_files: bool = True) -> dict:
    """Validate a parsed case (a dict as tomllib gives it); return the resolved case.

    Raises :class:`CaseError` whose message has one line per problem, each naming the key path.
    ``read_files`` False: a ``system.from`` file is not opened (a restart takes its particles
    from the checkpoint).
    """
    if not isinstance(data, dict):
        raise CaseError(f"{source}: a case must be a table of keys")
    errors: list[CaseError] = []
    data = resolve_quantities(data, errors)  # quantities with units -> internal numbers ([units])
    case: dict = {}
    for name, value in data.items():
        if name in TOP:
            try:
                case[name] = _check_value(name, TOP[name], value)
            except CaseError as exc:
                errors.append(exc)
        elif name in SCHEMA:
            if not isinstance(value, dict):
                errors.append(CaseError(f"{name}: expected a table [{name}], "
                                        f"got {_type_name(value)} {value!r}"))
        else:
            errors.append(_unknown("", name, list(TOP) + [f"[{t}]" for t in SCHEMA]))
    for name, key in TOP.items():
        case.setdefault(name, key.default)
    mtype = _model_type(data)
    for table, keys in SCHEMA.items():
        given = data.get(table, {})
        given = given if isinstance(given, dict) else {}
        arrays, elsewhere = ARRAY_TABLES.get(table), None
        if mtype in DPD_MODELS:  # the DPD family: its own [system] and [model], no SDPD tables
            if table in SDPD_ONLY_TABLES:
                if given:
                    errors.append(CaseError(_sdpd_table_message(table, mtype)))
                continue
            if table == "system":
                keys, elsewhere = DPD_SYSTEM, _elsewhere_system("dpd")
            elif table == "model":
                keys, elsewhere = DPD_MODELS[mtype], _elsewhere_model(mtype)
                arrays = {"pair": PAIR_KEYS[mtype]} if mtype in PAIR_KEYS else None
        elif mtype is None:  # model.type itself is reported; accept every model's keys meanwhile
            if table == "system":
                keys = {**keys, **DPD_SYSTEM}
            elif table == "model":
                keys = {**keys, **{n: k for m in DPD_MODELS.values() for n, k in m.items()}}
        elif table == "system":
            elsewhere = _elsewhere_system("sdpd")
        elif table == "model":
            arrays, elsewhere = None, _elsewhere_model("sdpd")
        if table == "eos":
            etype = given.get("type", "tait")
            if isinstance(etype, str) and etype in EOS_PARAMS:
                params = EOS_PARAMS[etype]
            else:  # the type itself is reported; accept any law's parameters meanwhile
                params = {n: kk for p in EOS_PARAMS.values() for n, kk in p.items()}
            keys = {**keys, **params}
        case[table] = _table(table, given, keys, errors, arrays, elsewhere)
        if table == "kernel" and "rc" in given:
            if "rc_over_spacing" in given:
                errors.append(CaseError("kernel.rc: give kernel.rc or kernel.rc_over_spacing, not both"))
            case["kernel"]["rc_over_spacing"] = None
    # the checks between keys run even when some keys are wrong (every independent problem is
    # reported at once); a cross-check message that names a key already reported is left out
    failed = {str(e).split(":", 1)[0] for e in errors}
    cross: list[CaseError] = []
    try:
        if mtype is not None:
            _checks_between_keys(case, data, cross, mtype, read_files)
    except (TypeError, KeyError, ValueError, IndexError, ZeroDivisionError, OverflowError):
        if not errors:
            raise
        # a check that needs a key reported above cannot run: its problem is already listed
    errors += [e for e in cross if not any(_depends_on(str(e), key) for key in failed)]
    if errors:
        raise CaseError("\n".join(f"{source}: {e}" for e in errors))
    return case


def _checks_between_keys(case, data, cross, mtype, read_files=True):
    family = "dpd" if mtype in DPD_MODELS else "sdpd"
    from_file = _from_checks(case, data, cross, family, read_files)
    if family == "dpd":
        if not from_file:  # with system.from, checked against the file when it is read (build)
            from .dpd_family import check_dpd_family
            check_dpd_family(case, data, cross)
        elif mtype == "dpde":
            given = data.get("integrator", {})
            if isinstance(given, dict) and "lam" in given:
                cross.append(CaseError("integrator.lam: model.type = \"dpde\" is integrated by "
                                       "ThermalSplitting, which has no lambda; remove integrator.lam"))
            case["integrator"].pop("lam", None)
        _common_checks(case, cross)
    else:
        _cross_checks(case, cross)


def _depends_on(text, key):
    """True if the cross-check message ``text`` may follow from the problem of the key path ``key``:
    its own key path is ``key`` (up to case or a close spelling, e.g. a misspelt key), a table or
    entry above it, or a key below it, or the message names ``key`` (kernel.rc, not
    kernel.rc_over_spacing)."""
    path = text.split(":", 1)[0]
    p, k = path.lower(), key.lower()
    if p == k or k.startswith((p + ".", p + "[")) or p.startswith((k + ".", k + "[")):
        return True
    if p.rsplit(".", 1)[0] == k.rsplit(".", 1)[0] and "." in p and difflib.SequenceMatcher(
            None, p.rsplit(".", 1)[1], k.rsplit(".", 1)[1]).ratio() >= 0.8:
        return True
    return re.search(r"(?<![\w.])" + re.escape(key) + r"(?![\w\[])", text) is not None


_LATTICE_KEYS = {"sdpd": ("lattice", "n", "spacing"), "dpd": ("box", "density", "start", "slab", "fractions")}


def _from_checks(case, data, errors, family, read_files=True):
    """[system] from / frame / atom_style against the rest of the case; True when the case starts
    from a file (whose own checks run when build_simulation reads it).  ``read_files`` False (a
    restart, whose particles are in the checkpoint): the file itself is not looked at."""
    from ..builders.from_file import file_format
    from ..errors import StateError
    s = case["system"]
    given = data.get("system", {})
    given = given if isinstance(given, dict) else {}
    path = s["from"]
    if path is None:
        for key, unset in (("frame", -1), ("atom_style", None)):
            if s[key] != unset:
                errors.append(CaseError(f"system.{key}: used only with system.from (the file to start from)"))
        return False
    path = s["from"] = os.path.abspath(os.path.expanduser(path))  # the resolved case.toml runs anywhere
    if family == "dpd" and "types" not in given:
        s["types"] = None  # the file's type names
    both = [k for k in _LATTICE_KEYS[family] if k in given]
    if both:
        errors.append(CaseError(f"system.from: the particles, the box and their number come from the file; "
                                f"remove {', '.join('system.' + k for k in both)} (not used with system.from)"))
    for k in _LATTICE_KEYS[family]:  # not used: left out of the resolved case
        s[k] = None
    if family == "sdpd":
        w = case.get("walls", {})
        if has_flow(case) or w.get("cylinder") or w.get("sphere"):
            errors.append(CaseError("system.from: a case with [walls] or a [flow] builds its own particles "
                                    "(fluid and wall layers); remove system.from, or use sdpd run --restart "
                                    "DIR/checkpoint.h5 to continue a wall or flow run"))
    fmt = None
    if not read_files:
        return True
    if not os.path.isfile(path):
        errors.append(CaseError(f"system.from: {path}: no such file"))
    else:
        try:
            fmt = file_format(path)
        except StateError as exc:
            errors.append(CaseError(f"system.from: {exc}"))
    if fmt is not None and s["frame"] != -1 and fmt != "gsd":
        errors.append(CaseError(f"system.frame: a frame index is for a GSD file; {path} is a {fmt} file"))
    if fmt is not None and s["atom_style"] is not None and fmt != "lammps":
        errors.append(CaseError(f"system.atom_style: an atom style is for a LAMMPS data file; {path} is a "
                                f"{fmt} file"))
    return True


def file_checks(case, dimension, spacing, lengths):
    """The checks of an SDPD case that starts from a file, once the file gives the dimension, the
    mean spacing Delta = (V/N)^(1/D) and the box edge lengths; a list of CaseError."""
    errors = []
    s, m = case["system"], case["model"]
    if s["dimension"] is not None and s["dimension"] != dimension:
        errors.append(CaseError(f"system.dimension: {s['dimension']} but {s['from']} holds a {dimension}D state"))
        return errors
    _support_checks(case, errors, dimension, spacing, lengths)
    D = dimension
    if m["zeta"] > (D + 2) * m["eta"] / D:
        errors.append(CaseError(f"model.zeta: {m['zeta']:g} exceeds (D+2) eta / D = {(D + 2) * m['eta'] / D:g}; "
                                f"the friction coefficient a = (D+2) eta/D - zeta would be negative "
                                f"(docs/model.md)"))
    return errors


def _model_type(data):
    """model.type of the raw case: "sdpd" when not given, None when not one of MODEL_TYPES."""
    m = data.get("model", {})
    t = m.get("type", "sdpd") if isinstance(m, dict) else "sdpd"
    return t if isinstance(t, str) and t in MODEL_TYPES else None


def _elsewhere_model(mtype):
    """{key: sentence} of the [model] keys of the other model types."""
    owners = {}
    tables = {"sdpd": SCHEMA["model"], **DPD_MODELS}
    for t, keys in tables.items():
        for name in list(keys) + (["pair"] if t in PAIR_KEYS else []):
            if t != mtype and name not in tables[mtype]:
                owners.setdefault(name, []).append(t)
    return {name: ("a key of model.type = " + " / ".join(f'"{t}"' for t in ts) + f', not of "{mtype}"')
            for name, ts in owners.items()}


def _elsewhere_system(family):
    if family == "sdpd":
        return {n: 'a key of the DPD-family models (model.type = "dpd" / "mdpd" / "dpde"), whose '
                   'fluid is a box at a number density' for n in DPD_SYSTEM if n not in SCHEMA["system"]}
    return {n: 'a key of SDPD (model.type = "sdpd"), whose fluid starts on a lattice; the DPD family '
               'gives system.box and system.density' for n in SCHEMA["system"] if n not in DPD_SYSTEM}


_SDPD_TABLE_REASON = {
    "eos": "the DPD family has no equation of state (its pressure comes from the pair forces)",
    "kernel": "the DPD weight is w = 1 - r/rc, its range model.rc",
    "thermal": "non-isothermal SDPD; DPDE's thermal keys are in [model] (kappa, heat_capacity, kB)",
    "walls": "walls are implemented for isothermal SDPD only",
    "flow": "body forces and Lees-Edwards shear are read for SDPD cases only",
    "profile": "the velocity profile belongs to the [walls] / [flow] cases",
}


def _sdpd_table_message(table, mtype):
    return (f"{table}: the [{table}] table is for model.type = \"sdpd\", not for \"{mtype}\": "
            f"{_SDPD_TABLE_REASON[table]}; remove it")


def _common_checks(case, errors):
    """The checks of [guards] and [output], for every model."""
    if 0 < case["guards"]["max_energy_growth"] <= 1:
        errors.append(CaseError(f"guards.max_energy_growth: expected a factor > 1 (or 0 = off), got "
                                f"{case['guards']['max_energy_growth']!r}"))
    dr = case["guards"]["density_range"]
    if len(dr) != 2 or not 0 <= dr[0] < dr[1]:
        errors.append(CaseError(f"guards.density_range: expected [lo, hi] with 0 <= lo < hi, got {dr!r}"))
    if not str(case["output"]["dir"]).strip():
        errors.append(CaseError("output.dir: the output folder must not be empty"))


def _cross_checks(case, errors):
    s = case["system"]
    if s["from"] is not None:  # the lattice checks are made against the file (file_checks)
        _thermal_checks(case, errors)
        _viscoelastic_checks(case, errors)
        _common_checks(case, errors)
        return
    if s["lattice"] is None:
        s["lattice"] = "square" if s["dimension"] == 2 else "sc"
    lat_dim = _LATTICE_DIM[s["lattice"]]
    if s["dimension"] is None:
        s["dimension"] = lat_dim
    elif s["dimension"] != lat_dim:
        errors.append(CaseError(f"system.lattice: {s['lattice']!r} is {lat_dim}D but system.dimension = "
                                f"{s['dimension']}; {s['dimension']}D lattices: "
                                + ", ".join(n for n, d in _LATTICE_DIM.items() if d == s["dimension"])))
    if isinstance(s["n"], list) and len(s["n"]) != lat_dim:
        errors.append(CaseError(f"system.n: give one cell count or {lat_dim} (one per axis), "
                                f"got {len(s['n'])}"))
    m = case["model"]
    D = s["dimension"]
    _thermal_checks(case, errors)
    _physical_checks(case, errors, lat_dim)
    _flow_checks(case, errors)
    _chain_checks(case, errors)
    _viscoelastic_checks(case, errors)
    _common_checks(case, errors)
    if m["zeta"] > (D + 2) * m["eta"] / D:
        errors.append(CaseError(f"model.zeta: {m['zeta']:g} exceeds (D+2) eta / D = "
                                f"{(D + 2) * m['eta'] / D:g}; the friction coefficient a = (D+2) eta/D "
                                f"- zeta would be negative (docs/model.md)"))




def _viscoelastic_checks(case, errors):
    from .viscous import check_viscoelastic
    check_viscoelastic(case, errors)


def _chain_checks(case, errors):
    """[chains] against the rest of the case (docs/polymers.md)."""
    from .chains import check_chains, has_chains
    if not has_chains(case):
        return
    s = case["system"]
    box, n = None, None
    if s["lattice"] in _LATTICE_DIM and isinstance(s["n"], (int, list)) and (
            not isinstance(s["n"], list) or len(s["n"]) == _LATTICE_DIM[s["lattice"]]):
        n, box = lattice_box(s["lattice"], s["n"], s["spacing"])[:2]
    check_chains(case, errors, box, n)


def _thermal_checks(case, errors):
    m, th = case["model"], case.get("thermal", {})
    if th.get("enabled") and th.get("relation") == "tait_thermal" and case["eos"]["type"] == "ideal_gas":
        errors.append(CaseError("thermal.relation: tait_thermal needs a liquid [eos] (tait or linear), "
                                "got eos.type = \"ideal_gas\"; use thermal.relation = \"ideal_gas\""))
    if th.get("enabled") and th.get("T0") is None and m["kT"] <= 0:
        errors.append(CaseError("thermal.T0: give the initial temperature (model.kT = 0 cannot set it)"))


def _flow_checks(case, errors):
    """[walls], [flow], [profile] against the rest of the case (docs/walls-and-flows.md)."""
    s, k, w, fl = case["system"], case["kernel"], case.get("walls"), case.get("flow")
    if w is None or fl is None:
        return
    thermal = case.get("thermal", {}).get("enabled", False)
    walls = w["type"] != "none"
    rc = k["rc"] if k["rc"] is not None else k["rc_over_spacing"] * s["spacing"]
    curved = w["type"] in ("curved", "bodies")
    if walls or any(w.get(shape) for shape in ("cylinder", "sphere", "body")):
        from .bodies import check_bodies
        from .curved import check_curved_walls
        if isinstance(s["n"], (int, list)) and (not isinstance(s["n"], list)
                                                or len(s["n"]) == _LATTICE_DIM[s["lattice"]]):
            box = lattice_box(s["lattice"], s["n"], s["spacing"])[1]
            check_curved_walls(case, errors, rc, box)
            check_bodies(case, errors, rc, box)
    if walls:
        if not curved and s["lattice"] not in ("square", "sc"):
            errors.append(CaseError(f"walls.type: a channel is built on a square (2D) or sc (3D) lattice, "
                                    f"got system.lattice = {s['lattice']!r}"))
        if thermal:
            errors.append(CaseError("walls.type: walls are implemented for isothermal SDPD only; "
                                    "set thermal.enabled = false"))
        if not curved and wall_layers(case) * s["spacing"] < rc * (1 - 1e-12):
            errors.append(CaseError(f"walls.layers: {w['layers']} layers of {s['spacing']:g} are thinner "
                                    f"than rc = {rc:g}; the fluid next to a wall would miss neighbours"))
        if fl["shear_rate"] != 0.0 and w["type"] != "bodies":
            errors.append(CaseError("flow.shear_rate: Lees-Edwards shear needs a periodic box without "
                                    "walls (free rigid bodies are allowed); with walls, move one "
                                    "(walls.velocity_hi, or a curved wall's velocity / angular_velocity) "
                                    "for Couette flow"))
        if fl["forcing"] == "reverse_poiseuille":
            errors.append(CaseError("flow.forcing: reverse_poiseuille is the periodic flow without walls "
                                    "(docs/walls-and-flows.md); use \"uniform\" in a channel"))
    else:
        for key in ("velocity_lo", "velocity_hi"):
            if w[key] != 0.0:
                errors.append(CaseError(f"walls.{key}: a wall velocity needs walls.type = \"channel\""))
    if thermal and (fl["body_force"] != 0.0 or fl["shear_rate"] != 0.0):
        errors.append(CaseError("flow: body forces and Lees-Edwards shear are implemented for "
                                "isothermal SDPD only; set thermal.enabled = false"))
    if fl["shear_rate"] != 0.0 and fl["body_force"] != 0.0:
        errors.append(CaseError("flow.body_force: combine a body force with walls or alone, not with "
                                "flow.shear_rate"))
    if fl["shear_rate"] != 0.0 and isinstance(s["n"], (int, list)):
        N, L = lattice_box(s["lattice"], s["n"], s["spacing"])
        skin = case["neighbors"]["skin"]
        need = 3.0 * (rc + (0.05 * rc if skin is None else skin))
        if min(L[0], L[1]) < need:
            errors.append(CaseError(f"flow.shear_rate: the Lees-Edwards neighbour list needs L_x, L_y >= "
                                    f"3 (rc + skin) = {need:g}, got {L[0]:g} x {L[1]:g}; use more cells "
                                    f"(system.n)"))


_SITES = {"sc": 1, "square": 1, "hexagonal": 2, "fcc": 4}
MAX_PARTICLES = 2 ** 31 - 1  # the neighbour list stores int32 particle indices


def lattice_box(kind, n, spacing):
    """(number of particles, box edge lengths) of ``sdpd.builders.lattice.lattice(kind, n, spacing)``,
    computed without building the lattice."""
    D = _LATTICE_DIM[kind]
    cells = [int(n)] * D if not isinstance(n, list) else [int(k) for k in n]
    if kind in ("sc", "square"):
        a, shape = spacing, [1.0] * D
    elif kind == "hexagonal":
        a, shape = spacing * math.sqrt(2.0 / math.sqrt(3.0)), [1.0, math.sqrt(3.0)]
    else:
        a, shape = spacing * 4.0 ** (1.0 / 3.0), [1.0] * 3
    N = _SITES[kind] * math.prod(cells)
    return N, [c * a * f for c, f in zip(cells, shape)]


def _kernel_support(case, errors, D, spacing, where):
    """(rc, the key that set it) of the case's kernel at the spacing Delta; a CaseError when the
    kernel is not normalised in D (``where`` says where D comes from)."""
    from ..physics.kernels import KERNELS
    k = case["kernel"]
    dims = sorted(getattr(KERNELS[k["name"]], "norm", {2: 0, 3: 0}))
    if D not in dims:
        errors.append(CaseError(f"kernel.name: the {k['name']!r} kernel is normalised in "
                                f"{', '.join(map(str, dims))}D only, but {where}"))
    rc = k["rc"] if k["rc"] is not None else k["rc_over_spacing"] * spacing
    return rc, ("kernel.rc" if k["rc"] is not None else "kernel.rc_over_spacing")


def _support_checks(case, errors, D, spacing, lengths):
    """The kernel against the file's state: normalised in D, rc > Delta, every box edge >= 2 (rc + skin)."""
    s = case["system"]
    rc, key = _kernel_support(case, errors, D, spacing, f"{s['from']} holds a {D}D state")
    if rc <= spacing:
        errors.append(CaseError(f"{key}: the support radius rc = {rc:g} is not larger than the mean "
                                f"spacing Delta = (V/N)^(1/D) = {spacing:g} of {s['from']}; use rc > Delta "
                                f"(typically 2-4 spacings)"))
        return
    skin = case["neighbors"]["skin"]
    skin = 0.05 * rc if skin is None else skin
    for a, edge in enumerate(lengths):
        if edge < 2.0 * (rc + skin):
            errors.append(CaseError(f"system.from: the box edge along {'xyz'[a]} of {s['from']} is {edge:g}, "
                                    f"shorter than 2 (rc + skin) = {2 * (rc + skin):g} (the minimum image "
                                    f"needs it); use a smaller {key}"))
            break


def _physical_checks(case, errors, lat_dim):
    """Physically inconsistent combinations, one CaseError each (run after the per-key checks)."""
    s = case["system"]
    D, spacing = s["dimension"], s["spacing"]
    rc, key = _kernel_support(case, errors, D, spacing, f"system.dimension = {D}")
    if rc <= spacing:
        errors.append(CaseError(f"{key}: the support radius rc = {rc:g} is not larger than the "
                                f"particle spacing system.spacing = {spacing:g}; a particle would "
                                f"have (almost) no neighbours. Use rc > spacing (typically 2-4 "
                                f"spacings, e.g. kernel.rc_over_spacing = 3)"))
    if isinstance(s["n"], list) and len(s["n"]) != lat_dim:
        return  # reported by the caller
    N, L = lattice_box(s["lattice"], s["n"], spacing)
    if N < 2:
        errors.append(CaseError(f"system.n: the lattice has {N} particle; at least 2 are needed"))
    if N > MAX_PARTICLES:
        errors.append(CaseError(f"system.n: {N} particles exceed the {MAX_PARTICLES} this version "
                                f"can index (int32 neighbour indices)"))
    skin = case["neighbors"]["skin"]
    skin = 0.05 * rc if skin is None else skin
    cells = s["n"] if isinstance(s["n"], list) else [s["n"]] * lat_dim
    for a, (edge, c) in enumerate(zip(L, cells)):
        if edge < 2.0 * (rc + skin) and rc > spacing:
            need = math.ceil(2.0 * (rc + skin) / (edge / c))
            errors.append(CaseError(f"system.n: the box edge along {'xyz'[a]} is {edge:g}, shorter "
                                    f"than 2 (rc + skin) = {2 * (rc + skin):g} (the minimum image "
                                    f"needs it); use at least {need} cells along {'xyz'[a]}, or a "
                                    f"smaller kernel.rc"))
            break
