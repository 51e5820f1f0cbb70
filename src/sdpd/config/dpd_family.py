"""Case files of the DPD family: ``[model] type = "dpd" | "mdpd" | "dpde"`` (docs/case-files.md,
docs/dpd.md).

The per-key checks come from :data:`sdpd.config.schema.DPD_SYSTEM`, :data:`~sdpd.config.schema.DPD_MODELS`
and :data:`~sdpd.config.schema.PAIR_KEYS`; here are the checks between keys
(:func:`check_dpd_family`), the initial state (:func:`dpd_state`: a random or simple-cubic fluid at
number density ``system.density`` in ``system.box``, or in the slab ``system.slab``, types by
``system.fractions``), the model with its per-type-pair table (:func:`dpd_model`) and the
Simulation (:func:`build_dpd_family_simulation`: velocity Verlet with ``integrator.lam`` for DPD and
many-body DPD, ThermalSplitting for DPDE; dt checked against the model's own limits).

Per-type-pair parameters, as a HOOMD-blue or LAMMPS user writes them::

    [system]
    types = ["W", "O"]
    fractions = [0.8, 0.2]

    [model]
    type = "dpd"
    a = 25.0              # every pair not listed below (LAMMPS: pair_coeff * *)
    gamma = 4.5

    [[model.pair]]        # LAMMPS: pair_coeff 1 2; HOOMD: params[("W", "O")]
    types = ["W", "O"]
    a = 40.0
"""
from __future__ import annotations

import math

import numpy as np

from .schema import PAIR_KEYS, CaseError

__all__ = ["check_dpd_family", "fluid_layout", "type_counts", "dpd_state", "dpd_model",
           "build_dpd_family_simulation", "pair_values"]

_MAX_PARTICLES = 2 ** 31 - 1  # the neighbour list stores int32 particle indices
_PARAM_NAME = {"dpd": "a", "mdpd": "A"}


def fluid_layout(system):
    """(N, origin, extent, cells) of the fluid of a resolved [system] table: the filled region
    (the box, or the slab along the last axis) and, for the lattice start, the cells per axis
    (None for the random start)."""
    L = [float(x) for x in system["box"]]
    D = len(L)
    origin, extent = [0.0] * D, list(L)
    if system["slab"] is not None:
        lo, hi = system["slab"]
        origin[-1], extent[-1] = float(lo), float(hi) - float(lo)
    n = system["density"]
    if system["start"] == "lattice":
        cells = [max(1, int(round(e * n ** (1.0 / D)))) for e in extent]
        return math.prod(cells), origin, extent, cells
    return int(round(n * math.prod(extent))), origin, extent, None


def type_counts(fractions, n_types, N):
    """Particles per type: the fractions (normalised; default equal) times N, rounded by largest
    remainder (ties to the earlier type) so that they sum to N."""
    f = np.full(n_types, 1.0) if fractions is None else np.asarray(fractions, float)
    raw = f / f.sum() * N
    counts = np.floor(raw).astype(np.int64)
    rest = N - int(counts.sum())
    order = sorted(range(n_types), key=lambda k: (-(raw[k] - counts[k]), k))
    for k in order[:rest]:
        counts[k] += 1
    return counts


def pair_values(case):
    """{(i, j): {key: value}} (i <= j type indices) of a DPD or many-body DPD case: each
    [[model.pair]] entry's values, the [model] defaults for the rest; a missing value is None."""
    m, names = case["model"], case["system"]["types"]
    keys = [k for k in PAIR_KEYS[m["type"]] if k != "types"]
    index = {t: k for k, t in enumerate(names)}
    out = {(i, j): {k: m[k] for k in keys} for i in range(len(names)) for j in range(i, len(names))}
    for e in m.get("pair", []):
        i, j = sorted(index[t] for t in e["types"])
        for k in keys:
            if e[k] is not None:
                out[(i, j)][k] = e[k]
    return out


def check_dpd_family(case, data, errors):
    """The checks between keys of a DPD-family case (after the per-key checks), one CaseError each."""
    s, m, i = case["system"], case["model"], case["integrator"]
    mtype = m["type"]
    L = s["box"]
    if L is None:
        errors.append(CaseError(f"system.box: required for model.type = \"{mtype}\": the box edge lengths, "
                                f"e.g. box = [10.0, 10.0, 10.0] (2 numbers in 2D)"))
        return
    D = len(L)
    if D not in (2, 3):
        errors.append(CaseError(f"system.box: give 2 or 3 edge lengths (the dimension), got {len(L)}"))
        return
    if min(L) <= 0:
        errors.append(CaseError(f"system.box: edge lengths must be > 0, got {L!r}"))
        return
    names = s["types"]
    if len(set(names)) != len(names):
        dup = sorted({t for t in names if names.count(t) > 1})
        errors.append(CaseError(f"system.types: type names must be distinct; repeated: {', '.join(dup)}"))
    from ..models.dpd import MAX_TYPES
    if len(names) > MAX_TYPES:
        errors.append(CaseError(f"system.types: at most {MAX_TYPES} types, got {len(names)}"))
    if mtype == "dpde" and len(names) != 1:
        errors.append(CaseError(f"system.types: model.type = \"dpde\" has one particle type, got "
                                f"{len(names)}"))
    fr = s["fractions"]
    if fr is not None:
        if len(fr) != len(names):
            errors.append(CaseError(f"system.fractions: give one fraction per type of system.types "
                                    f"({len(names)}), got {len(fr)}"))
        elif min(fr) < 0 or sum(fr) <= 0:
            errors.append(CaseError(f"system.fractions: expected numbers >= 0 with a positive sum, got {fr!r}"))
    if s["slab"] is not None:
        sl = s["slab"]
        if len(sl) != 2 or not 0 <= sl[0] < sl[1] <= L[-1]:
            errors.append(CaseError(f"system.slab: expected [lo, hi] with 0 <= lo < hi <= {L[-1]:g} (the box "
                                    f"along {'xyz'[D - 1]}), got {sl!r}"))
            return
    rc = m["rc"]
    skin = case["neighbors"]["skin"]
    skin = 0.2 * rc if skin is None else skin  # the largest default of DPD's thermal_skin
    for a, edge in enumerate(L):
        if edge < 2.0 * (rc + skin):
            errors.append(CaseError(f"system.box: the edge along {'xyz'[a]} is {edge:g}, shorter than 2 (rc + "
                                    f"skin) = {2 * (rc + skin):g} (the minimum image needs it); use a longer "
                                    f"box or a smaller model.rc"))
            break
    N = fluid_layout(s)[0]
    if N < 2:
        errors.append(CaseError(f"system.density: {N} particle(s) in the filled volume; at least 2 are needed"))
    if N > _MAX_PARTICLES:
        errors.append(CaseError(f"system.density: {N} particles exceed the {_MAX_PARTICLES} this version can "
                                f"index (int32 neighbour indices)"))
    if mtype == "mdpd" and not m["r_d"] < rc:
        errors.append(CaseError(f"model.r_d: {m['r_d']:g} must be smaller than model.rc = {rc:g}"))
    if mtype == "dpde":
        for k in ("a", "gamma"):
            if m[k] is None:
                errors.append(CaseError(f"model.{k}: required for model.type = \"dpde\""))
        given = data.get("integrator", {})
        if isinstance(given, dict) and "lam" in given:
            errors.append(CaseError("integrator.lam: model.type = \"dpde\" is integrated by ThermalSplitting, "
                                    "which has no lambda; remove integrator.lam"))
        i.pop("lam", None)
        return
    _check_pairs(case, errors)


def _check_pairs(case, errors):
    m, names = case["model"], case["system"]["types"]
    known = set(names)
    seen = {}
    ok = True
    for k, e in enumerate(m["pair"]):
        path = f"model.pair[{k}]"
        t = e["types"]
        if t is None:
            errors.append(CaseError(f"{path}.types: required: the two type names of the pair, e.g. "
                                    f"types = [\"{names[0]}\", \"{names[-1]}\"]"))
            ok = False
            continue
        if len(t) != 2:
            errors.append(CaseError(f"{path}.types: expected two type names, got {len(t)}: {t!r}"))
            ok = False
            continue
        bad = [x for x in t if x not in known]
        if bad:
            errors.append(CaseError(f"{path}.types: unknown type {bad[0]!r}; system.types = {names!r}"))
            ok = False
            continue
        key = tuple(sorted(t, key=names.index))
        if key in seen:
            errors.append(CaseError(f"{path}.types: the pair {key!r} is already set by model.pair[{seen[key]}]"))
            ok = False
            continue
        seen[key] = k
        if all(e[n] is None for n in PAIR_KEYS[m["type"]] if n != "types"):
            errors.append(CaseError(f"{path}: the entry sets no parameter; give "
                                    + " and/or ".join(n for n in PAIR_KEYS[m["type"]] if n != "types")))
            ok = False
    if not ok:
        return
    missing = {}
    for (i, j), vals in pair_values(case).items():
        for k, v in vals.items():
            if v is None:
                missing.setdefault(k, []).append((names[i], names[j]))
    for k, pairs in missing.items():
        shown = ", ".join(f"({a!r}, {b!r})" for a, b in pairs[:5]) + (", ..." if len(pairs) > 5 else "")
        errors.append(CaseError(f"model.{k}: no value for {len(pairs)} type pair(s): {shown}; give model.{k} "
                                f"(the value of every pair not listed) or [[model.pair]] entries with "
                                f"types = [\"{pairs[0][0]}\", \"{pairs[0][1]}\"] and {k} = ..."))


# ----------------------------------------------------------------------------- build
def dpd_state(case):
    """The initial State of a DPD-family case (system table: docs/case-files.md).

    Random start: positions uniform in the filled region from ``numpy.random.default_rng(seed)``
    (for the whole box the state of ``sdpd.experiments.common.random_fluid_state``); lattice
    start: cell centres of the cells per axis of :func:`fluid_layout`.  Maxwell-Boltzmann
    velocities at model.kT (seed + 1; zero total momentum, exactly k_B T_kin = kT); types by
    :func:`type_counts`, shuffled over the particles with ``default_rng(seed + 2)``."""
    from ..builders.lattice import maxwell_boltzmann
    from ..state import Box, State
    s, m = case["system"], case["model"]
    seed = case["seed"]
    N, origin, extent, cells = fluid_layout(s)
    D = len(extent)
    box = Box([float(x) for x in s["box"]])
    if cells is None:
        rng = np.random.default_rng(seed)
        x = rng.uniform(0.0, 1.0, (N, D)) * np.asarray(extent) + np.asarray(origin)
    else:
        grid = np.stack(np.meshgrid(*[np.arange(c) for c in cells], indexing="ij"), -1).reshape(-1, D)
        x = (grid + 0.5) * (np.asarray(extent) / np.asarray(cells)) + np.asarray(origin)
    mass = np.full(N, float(s["mass"]))
    v = maxwell_boltzmann(mass, m["kT"], D, seed + 1)
    names = tuple(s["types"])
    types = np.zeros(N, np.int32)
    if len(names) > 1:
        counts = type_counts(s["fractions"], len(names), N)
        types = np.random.default_rng(seed + 2).permutation(np.repeat(np.arange(len(names)), counts))
        types = types.astype(np.int32)
    return State(box, x, v=v, mass=mass, types=types, type_names=names)


def dpd_model(case):
    """DPD, ManyBodyDPD or EnergyConservingDPD of the case's [model] table."""
    from ..models import DPD, DPDParameters, EnergyConservingDPD, ManyBodyDPD
    m, s = case["model"], case["system"]
    D = len(s["box"])
    if m["type"] == "dpde":
        return EnergyConservingDPD(a=m["a"], gamma=m["gamma"], kappa=m["kappa"], heat_capacity=m["heat_capacity"],
                                   kB=m["kB"], rc=m["rc"], dim=D, initial_temperature=m["kT"] / m["kB"],
                                   fluctuations=m["fluctuations"], distribution=m["distribution"],
                                   kB_corrections=m["kB_corrections"])
    key = _PARAM_NAME[m["type"]]
    names = tuple(s["types"])
    p = DPDParameters(names, keys=(key, "gamma"))
    for (i, j), vals in pair_values(case).items():
        p[(names[i], names[j])] = {key: vals[key], "gamma": vals["gamma"]}
    if m["type"] == "dpd":
        return DPD(p, kT=m["kT"], rc=m["rc"], dim=D, distribution=m["distribution"])
    return ManyBodyDPD(p, B=m["B"], r_d=m["r_d"], kT=m["kT"], rc=m["rc"], dim=D, distribution=m["distribution"])


def build_dpd_family_simulation(case):
    """The Simulation of a DPD-family case (called by :func:`sdpd.config.build_simulation`, which
    turns a ValueError or a refused time step into a CaseError)."""
    from ..integrators.schemes import ThermalSplitting, VelocityVerlet
    from ..simulation import Simulation
    i = case["integrator"]
    if case["system"].get("from") is not None:
        state, case = _dpd_file_state(case)
    else:
        state = dpd_state(case)
    model = dpd_model(case)
    integ = ThermalSplitting(dt=i["dt"]) if case["model"]["type"] == "dpde" else VelocityVerlet(dt=i["dt"], lam=i["lam"])
    return Simulation(state, model, integ, seed=case["seed"], skin=case["neighbors"]["skin"],
                      dt_policy=i["dt_policy"])


def _dpd_file_state(case):
    """(State, case) of a DPD-family case with ``system.from``: the file's particles (masses
    system.mass where the file has none), and a copy of the case whose [system] holds the file's
    box and number density, and its type names unless ``system.types`` renames them (one name per
    type of the file, in the order of the type indices); the checks between keys are then made
    against the file (CaseError)."""
    import copy

    from .initial_state import file_state
    s = case["system"]
    state = file_state(case, lambda spacing, dim: s["mass"])
    n_types = len(state.type_names)
    if s["types"] is not None:
        if len(s["types"]) != n_types:
            raise CaseError(f"system.types: {len(s['types'])} name(s) for the {n_types} particle type(s) of "
                            f"{s['from']} ({', '.join(state.type_names)}); give one name per type, in the order "
                            f"of the type indices")
        state.type_names = tuple(s["types"])
    case = copy.deepcopy(case)
    cs = case["system"]
    cs.update(box=list(state.box.lengths), density=state.N / state.box.volume, start="random", slab=None,
              fractions=None, types=list(state.type_names))
    errors = []
    check_dpd_family(case, {}, errors)  # (integrator.lam of dpde: checked by the validation)
    if errors:
        raise CaseError("\n".join(str(e) for e in errors))
    return state, case
