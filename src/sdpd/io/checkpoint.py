"""Checkpoints: one self-describing HDF5 file from which a run continues bit-identically.

    save_checkpoint(sim, "checkpoint.h5")            # atomic: tmp file, fsync, rename
    sim = load_checkpoint("checkpoint.h5")           # Simulation at the saved step
    sim.run(n)                                       # == the uninterrupted run, bit for bit

What makes the continuation bit-identical (checked by ``tests/test_checkpoint.py``):

* The pair noise is keyed by (seed, step, global ids) (docs/model.md): the seed and the
  step are stored exactly; there is no other generator state.
* Every per-particle array is stored **in the engine's current order** (not sorted by id): the
  particles are re-sorted by cell at every neighbour rebuild, and the order fixes the summation
  order of the pair sums.
* The forces of the last evaluation (``sim.f``), which the DPD velocity Verlet reuses in the
  next step's drift (docs/model.md), are stored, not recomputed: they were evaluated at the
  force-evaluation velocity v~, with that step's noise.  So is every other (N, ...) array the
  Simulation, its integrator or its engine holds (v~, split forces, thermal variables, ...), found
  generically, so that later integrators are covered without a change here.
* The neighbour list is rebuilt on load from the float64 positions of its last build, without
  re-sorting, which gives the identical CSR list (the same pairs in the same order) and the same
  rebuild reference, so the next rebuild happens at the same step as in the uninterrupted run.
* Lees-Edwards shear (docs/walls-and-flows.md): the shear rate, whether the sheared code path is on, the
  time origin of the offset delta(t) = gamma-dot L_y t (the Lees-Edwards clock, equal to the
  simulation time) and the crossing count are stored; the sheared list is rebuilt from its build
  positions with the offset and the y images of its build, so its pairs and its next rebuild
  are those of the uninterrupted run.

File layout (format ``sdpd-checkpoint``, version 1)::

    /            attrs: format, format_version, sdpd_version, step, time, seed, dt_policy, skin,
                        last_act, n_builds, model (JSON), integrator (JSON), operations (JSON),
                        meta (JSON), created (UTC, ISO 8601), lees_edwards (JSON: shear_rate,
                        active, time, crossings; absent without Lees-Edwards)
    /state       box, x, v, image, mass, id, type, type_names; /state/extra/<name>
    /simulation  <attribute>          every (N, ...) array attribute of the Simulation
    /simulation_dicts/<attribute>/<key>   dicts of (N, ...) arrays (e.g. integrator arrays)
    /integrator  <attribute>          (N, ...) arrays held by the integrator
    /engine      x_build (positions of the last list build), virial, virial_step, <arrays>;
                 under shear also le_img_y_build (y images at the build), attr le_shift_build

Nothing is pickled and no code is run from the file: the model and integrator are rebuilt from
their ``to_dict()`` descriptions through the fixed tables below (``register_model`` adds an
entry); writers and loggers through :data:`sdpd.io.operations.OPERATIONS`.
"""
from __future__ import annotations

import datetime
import json
import os
import time

import numpy as np

__all__ = ["save_checkpoint", "load_checkpoint", "read_checkpoint_info", "CheckpointError",
           "model_from_dict", "integrator_from_dict", "register_model", "register_integrator",
           "FORMAT", "FORMAT_VERSION"]

FORMAT = "sdpd-checkpoint"
FORMAT_VERSION = 1

# test hook: a process stalls inside its n-th checkpoint write (after the tmp file is written,
# before the rename), so a test can SIGKILL it there.  Never set in normal use.
_STALL_ENV = "SDPD_TEST_CHECKPOINT_STALL"
_writes = 0


class CheckpointError(ValueError):
    """A file that is not a readable sdpd checkpoint, or one that cannot be rebuilt."""


# ----------------------------------------------------------------------------- fixed tables
def _model_classes():
    from ..models import IsothermalSDPD
    table = {"isothermal_sdpd": IsothermalSDPD}
    try:
        from ..models.thermal import ThermalSDPD
        table["thermal_sdpd"] = ThermalSDPD
    except ImportError:  # pragma: no cover
        pass
    try:
        from ..models.dpd import DPD
        from ..models.mdpd import ManyBodyDPD
        from ..models.dpde import EnergyConservingDPD
        table["dpd"] = _pair_parameter_model(DPD)
        table["mdpd"] = _pair_parameter_model(ManyBodyDPD)
        table["dpde"] = EnergyConservingDPD
    except ImportError:  # pragma: no cover
        pass
    table.update(_EXTRA_MODELS)
    return table


def _integrator_classes():
    from .. import integrators
    table = {"velocity_verlet": integrators.VelocityVerlet, "thermal_splitting": integrators.ThermalSplitting}
    table.update(_EXTRA_INTEGRATORS)
    return table


_EXTRA_MODELS: dict = {}
_EXTRA_INTEGRATORS: dict = {}


def _pair_parameter_model(cls):
    """Factory for the DPD-like models, whose ``params`` are stored as {"A-B": {key: value}}."""
    def build(params, type_names=("A",), **rest):
        from ..models.dpd import DPDParameters
        p = DPDParameters(type_names, keys=cls.param_keys)
        for pair, values in params.items():
            a, b = pair.split("-", 1)
            p[(a, b)] = values
        return cls(params=p, **rest)
    build.needs_type_names = True
    return build


def register_model(type_name: str, factory) -> None:
    """Make ``model_from_dict`` rebuild ``{"type": type_name, ...}`` as ``factory(**fields)``
    (with ``kernel`` and ``eos`` already turned into objects)."""
    _EXTRA_MODELS[str(type_name)] = factory


def register_integrator(type_name: str, factory) -> None:
    """Make ``integrator_from_dict`` rebuild ``{"type": type_name, ...}`` as ``factory(**fields)``."""
    _EXTRA_INTEGRATORS[str(type_name)] = factory


def _kernel_from_dict(d):
    from ..physics.kernels import KERNELS
    name = d.get("type")
    if name not in KERNELS:
        raise CheckpointError(f"kernel type {name!r} is not one of {sorted(KERNELS)}")
    return KERNELS[name](rc=float(d["rc"]), dim=int(d["dim"]))


def _eos_from_dict(d):
    from ..physics.eos import IdealGasEOS, LinearEOS, TaitEOS
    table = {"tait": TaitEOS, "linear": LinearEOS, "ideal_gas": IdealGasEOS}
    d = dict(d)
    name = d.pop("type", None)
    if name not in table:
        raise CheckpointError(f"equation of state {name!r} cannot be rebuilt from a file (known: "
                              f"{sorted(table)}; a CustomEOS holds code: pass model=... to "
                              f"load_checkpoint)")
    return table[name](**d)


def _relation_from_dict(d):
    from ..physics.thermodynamics import RELATIONS
    d = dict(d)
    name = d.pop("type", None)
    if name not in RELATIONS:
        raise CheckpointError(f"fundamental relation {name!r} is not one of {sorted(RELATIONS)}")
    if isinstance(d.get("eos"), dict):
        d["eos"] = _eos_from_dict(d["eos"])
    try:
        return RELATIONS[name](**d)
    except TypeError as exc:
        raise CheckpointError(f"fundamental relation {name!r}: {exc}") from None


def model_from_dict(d: dict, type_names=("A",)):
    """The model a ``model.to_dict()`` describes (fixed table; no code from the file).
    ``type_names``: the state's particle types (the DPD models key their parameters by them)."""
    d = dict(d)
    table = _model_classes()
    name = d.pop("type", None)
    if name not in table:
        raise CheckpointError(f"model type {name!r} is not one of {sorted(table)}; pass model=...")
    if getattr(table[name], "needs_type_names", False):
        d["type_names"] = tuple(type_names)
    if isinstance(d.get("kernel"), dict):
        d["kernel"] = _kernel_from_dict(d["kernel"])
    if isinstance(d.get("eos"), dict):
        d["eos"] = _eos_from_dict(d["eos"])
    if isinstance(d.get("relation"), dict):
        d["relation"] = _relation_from_dict(d["relation"])
    try:
        return table[name](**d)
    except TypeError as exc:
        raise CheckpointError(f"model {name!r}: {exc}") from None


def integrator_from_dict(d: dict):
    """The integrator an ``integrator.to_dict()`` describes (fixed table)."""
    d = dict(d)
    table = _integrator_classes()
    name = d.pop("type", None)
    if name not in table:
        raise CheckpointError(f"integrator type {name!r} is not one of {sorted(table)}; "
                              f"pass integrator=...")
    try:
        return table[name](**d)
    except TypeError as exc:
        raise CheckpointError(f"integrator {name!r}: {exc}") from None


# ----------------------------------------------------------------------------- helpers
def _particle_arrays(obj, n, skip=()):
    """{name: array} of the (n, ...) float/int ndarray attributes of ``obj``."""
    out = {}
    for name, val in vars(obj).items():
        if name in skip:
            continue
        if isinstance(val, np.ndarray) and val.ndim >= 1 and val.shape[0] == n \
                and val.dtype.kind in "fiub":
            out[name] = val
    return out


def _particle_dicts(obj, n):
    """{name: {key: array}} for dict attributes whose values are all (n, ...) arrays."""
    out = {}
    for name, val in vars(obj).items():
        if isinstance(val, dict) and val and all(
                isinstance(a, np.ndarray) and a.ndim >= 1 and a.shape[0] == n for a in val.values()):
            out[name] = val
    return out


def _describe(obj):
    try:
        return obj.to_dict()
    except (AttributeError, NotImplementedError):
        return None


def _fsync_dir(directory):
    try:
        fd = os.open(directory, os.O_RDONLY)
    except OSError:
        return
    try:
        os.fsync(fd)
    except OSError:
        pass
    finally:
        os.close(fd)


# ----------------------------------------------------------------------------- writing
def save_checkpoint(sim, path, meta: dict | None = None) -> str:
    """Write ``sim`` to the HDF5 checkpoint ``path`` atomically; returns the path.

    The file is written as ``.<name>.tmp-<pid>`` in the same folder, flushed and fsynced, then
    renamed over ``path`` (``os.replace``), so ``path`` is at every moment either the previous
    complete checkpoint or the new one.  ``meta``: JSON-serialisable extra information (the CLI
    stores the resolved case there).
    """
    import h5py
    from .._version import __version__
    global _writes
    path = os.fspath(path)
    directory = os.path.dirname(os.path.abspath(path))
    tmp = os.path.join(directory, f".{os.path.basename(path)}.tmp-{os.getpid()}")
    st = sim.state
    n = st.N
    nl = sim.engine.nlist
    from ..boundaries.lees_edwards import LeesEdwards, LeesEdwardsNeighborList
    from ..engine.neighbors import NeighborList
    le = sim.lees_edwards
    sheared = le is not None and sim.engine.lees_edwards is not None
    if type(nl) is not (LeesEdwardsNeighborList if sheared else NeighborList):
        raise CheckpointError(f"save_checkpoint: a {type(nl).__name__} cannot be restored bit for bit")
    model_d = _describe(sim.model)
    if model_d is None:
        raise CheckpointError(f"save_checkpoint: {type(sim.model).__name__} has no to_dict()")
    forces = [force.to_dict() for force in sim.forces]
    hooks = [{"class": type(h).__name__, **(_describe(h) or {})} for h in sim.drift_hooks
             if not isinstance(h, LeesEdwards)]  # the Lees-Edwards hook is restored from its own entry
    ops = []
    for kind in ("writers", "loggers"):
        for op in getattr(sim, kind):
            desc = getattr(op, "describe", None)  # writers that can be reopened on a restart
            if desc is not None:
                ops.append({"list": kind, **desc()})
    try:
        with h5py.File(tmp, "w") as f:
            a = f.attrs
            a["format"] = FORMAT
            a["format_version"] = FORMAT_VERSION
            a["sdpd_version"] = __version__
            a["created"] = datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")
            a["step"] = np.int64(sim.step)
            a["time"] = np.float64(sim.time)
            a["seed"] = np.uint64(sim.seed)
            a["dt_policy"] = str(sim.dt_policy)
            a["skin"] = np.float64(sim.engine.skin)
            last = sim._last_act
            a["last_act"] = np.int64(-1 if last is None else last)
            a["n_builds"] = np.int64(nl.n_builds)
            a["model"] = json.dumps(model_d, sort_keys=True)
            a["integrator"] = json.dumps(_describe(sim.integrator), sort_keys=True)
            a["operations"] = json.dumps(ops, sort_keys=True)
            a["frozen_types"] = json.dumps(list(sim.frozen_types))
            a["forces"] = json.dumps(forces, sort_keys=True)
            a["drift_hooks"] = json.dumps(hooks, sort_keys=True)
            a["meta"] = json.dumps(meta or {}, sort_keys=True)
            if le is not None:
                a["lees_edwards"] = json.dumps({"shear_rate": le.shear_rate, "active": bool(le.active),
                                                "time": le.time, "crossings": int(le.crossings)})
            g = f.create_group("state")
            g["box"] = np.asarray(st.box.lengths, dtype=np.float64)
            for name in ("x", "v", "image", "mass", "id", "type"):
                g[name] = getattr(st, name)
            g["type_names"] = np.array([t.encode() for t in st.type_names], dtype="S")
            ge = g.create_group("extra")
            for name, arr in st.extra.items():
                ge[name] = arr
            g.attrs["field_specs"] = json.dumps([fs.to_dict() for fs in st.field_specs.values()], sort_keys=True)
            gt = g.create_group("topology")
            for group in st.topology.groups():
                sub = gt.create_group(group)
                sub["ids"] = st.topology.ids(group)
                sub["types"] = st.topology.types(group)
                sub.attrs["type_names"] = json.dumps(list(st.topology.type_names(group)))
            gs = f.create_group("simulation")
            for name, arr in _particle_arrays(sim, n, skip=("_inv_m", "_v_forces")).items():
                gs[name] = arr
            gd = f.create_group("simulation_dicts")
            for name, dct in _particle_dicts(sim, n).items():
                sub = gd.create_group(name)
                for key, arr in dct.items():
                    sub[key] = arr
            gi = f.create_group("integrator")
            for name, arr in _particle_arrays(sim.integrator, n).items():
                gi[name] = arr
            gn = f.create_group("engine")
            x_build = nl.x_build64  # (without a stored list, a copy made on each read)
            if x_build is not None and x_build.shape[0] == n:
                gn["x_build"] = x_build
                if sheared:
                    gn.attrs["le_shift_build"] = np.float64(nl._shift_build)
                    gn["le_img_y_build"] = nl._img_y_build
            if sim.engine.virial is not None:
                gn["virial"] = sim.engine.virial
                gn.attrs["virial_step"] = np.int64(sim.engine.virial_step)
            for name, arr in _particle_arrays(sim.engine, n, skip=("d", "aux")).items():
                gn[name] = arr
            f.flush()
        _writes += 1
        stall = os.environ.get(_STALL_ENV)
        if stall and int(stall) == _writes:
            time.sleep(3600)
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.replace(tmp, path)
        _fsync_dir(directory)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise
    return path


# ----------------------------------------------------------------------------- reading
def _open(path):
    import h5py
    path = os.fspath(path)
    try:
        f = h5py.File(path, "r")
    except (OSError, FileNotFoundError) as exc:
        raise CheckpointError(f"{path}: cannot open as an HDF5 checkpoint ({exc})") from None
    if f.attrs.get("format") != FORMAT:
        f.close()
        raise CheckpointError(f"{path}: not an sdpd checkpoint (no format = {FORMAT!r})")
    version = int(f.attrs.get("format_version", -1))
    if version != FORMAT_VERSION:
        f.close()
        raise CheckpointError(f"{path}: checkpoint format version {version}, this sdpd reads "
                              f"{FORMAT_VERSION}")
    return f


def read_checkpoint_info(path) -> dict:
    """The scalar metadata of a checkpoint (step, time, seed, model, integrator, operations, meta,
    sdpd_version, ...) without building a Simulation."""
    with _open(path) as f:
        a = f.attrs
        info = {k: a[k] for k in a}
    if "forces" not in info:  # written before the force list had its name
        info["forces"] = info.get("external_forces", "[]")
    for k in ("model", "integrator", "operations", "meta", "frozen_types", "forces", "drift_hooks"):
        info[k] = json.loads(info.get(k, "[]"))
    info["lees_edwards"] = json.loads(info["lees_edwards"]) if "lees_edwards" in info else None
    for k in ("step", "last_act", "n_builds", "format_version"):
        info[k] = int(info[k])
    info["seed"] = int(info["seed"])
    info["time"] = float(info["time"])
    info["skin"] = float(info["skin"])
    return info


def force_from_dict(d, type_names=("A",)):
    """The :class:`sdpd.forces.base.Force` a ``to_dict()`` describes."""
    from .. import forces  # noqa: F401  (registers the built-in forces)
    from ..forces.base import force_from_dict as _from_dict
    try:
        return _from_dict(d, model_from_dict=model_from_dict, type_names=type_names)
    except ValueError as exc:
        raise CheckpointError(f"{exc}; pass forces=[...] to load_checkpoint") from None


def load_checkpoint(path, model=None, integrator=None, reopen_operations: bool = False,
                    forces=None, drift_hooks=None):
    """Rebuild the Simulation saved in ``path`` (see the module docstring).

    ``model`` / ``integrator``: use these objects instead of rebuilding them from the file (needed
    for a ``CustomEOS``).  ``reopen_operations``: re-attach the saved writers and loggers in
    append mode, after removing any entries they wrote past the checkpoint's step.
    ``forces``: the forces of ``Simulation.forces`` to use instead of those rebuilt from the file;
    ``drift_hooks``: required when the saved run had drift hooks (walls), which hold geometry
    objects the file only names.  The frozen types are restored.
    """
    from ..simulation import Simulation
    from ..state import Box, State
    info = read_checkpoint_info(path)
    with _open(path) as f:
        g = f["state"]
        box = Box(g["box"][()].tolist())
        arrays = {k: g[k][()] for k in ("x", "v", "image", "mass", "id", "type")}
        type_names = tuple(t.decode() for t in g["type_names"][()])
        extra = {k: g["extra"][k][()] for k in g["extra"]}
        specs = json.loads(g.attrs["field_specs"]) if "field_specs" in g.attrs else []
        topology = {grp: (g["topology"][grp]["ids"][()], g["topology"][grp]["types"][()],
                          json.loads(g["topology"][grp].attrs["type_names"]))
                    for grp in (g["topology"] if "topology" in g else ())}
        sim_arrays = {k: f["simulation"][k][()] for k in f["simulation"]}
        sim_dicts = {k: {kk: f["simulation_dicts"][k][kk][()] for kk in f["simulation_dicts"][k]}
                     for k in f["simulation_dicts"]}
        integ_arrays = {k: f["integrator"][k][()] for k in f["integrator"]}
        gn = f["engine"]
        x_build = gn["x_build"][()] if "x_build" in gn else None
        virial = gn["virial"][()] if "virial" in gn else None
        virial_step = int(gn.attrs["virial_step"]) if "virial_step" in gn.attrs else None
        le_img_y_build = gn["le_img_y_build"][()] if "le_img_y_build" in gn else None
        le_shift_build = float(gn.attrs["le_shift_build"]) if "le_shift_build" in gn.attrs else None
        engine_arrays = {k: gn[k][()] for k in gn if k not in ("x_build", "virial", "le_img_y_build")}
    if info["drift_hooks"] and drift_hooks is None:
        raise CheckpointError(f"{os.fspath(path)}: the saved run had drift hooks "
                              f"{[h['class'] for h in info['drift_hooks']]}; pass drift_hooks=[...]")
    if forces is None:
        forces = [force_from_dict(d, type_names) for d in info["forces"]]
    if model is None:
        model = model_from_dict(info["model"], type_names)
    if integrator is None:
        integrator = integrator_from_dict(info["integrator"])
    state = State(box, arrays["x"], v=arrays["v"], mass=arrays["mass"], ids=arrays["id"],
                  types=arrays["type"], type_names=type_names)
    state.extra.update({k: v.copy() for k, v in extra.items()})
    from ..fields import Field
    for spec in specs:
        state.declare_field(Field(**spec))
    for grp, (ids, types, names) in topology.items():
        state.topology.set(grp, ids, types, names)
    step = info["step"]
    le = None
    if info["lees_edwards"] is not None:
        from ..boundaries.lees_edwards import LeesEdwards
        d = info["lees_edwards"]
        le = LeesEdwards(d["shear_rate"], active=d["active"])
    # the constructor evaluates forces once (and sorts the particles); all of it is replaced below
    sim = Simulation(state, model, integrator, seed=info["seed"], skin=info["skin"],
                     dt_policy="ignore", step=step, lees_edwards=le)
    if le is not None:
        le.set_time(info["lees_edwards"]["time"])
        le.crossings = int(info["lees_edwards"]["crossings"])
    st = sim.state
    for name, arr in arrays.items():
        setattr(st, name, np.ascontiguousarray(arr))
    st.extra = {k: np.ascontiguousarray(v) for k, v in extra.items()}
    for name, arr in sim_arrays.items():
        setattr(sim, name, np.ascontiguousarray(arr))
    for name, dct in sim_dicts.items():
        setattr(sim, name, {k: np.ascontiguousarray(v) for k, v in dct.items()})
    for name, arr in integ_arrays.items():
        setattr(sim.integrator, name, np.ascontiguousarray(arr))
    eng = sim.engine
    for name, arr in engine_arrays.items():
        setattr(eng, name, np.ascontiguousarray(arr))
    nl = eng.nlist
    if x_build is not None:
        # the identical list: same positions, same (cell-sorted) order, no re-sort
        if le_shift_build is not None:  # sheared: the offset and the y images of the build
            nl.build(st.box, np.ascontiguousarray(x_build), shift=le_shift_build)
            nl._img_y_build = np.ascontiguousarray(le_img_y_build)
        else:
            nl.build(st.box, np.ascontiguousarray(x_build))
        nl.n_builds = info["n_builds"]
    else:
        nl.x_build = None  # rebuilt (and re-sorted) at the next step
    st._rows = None
    sim._v_forces = st.v
    sim.set_frozen_types(info["frozen_types"])
    # the saved forces already hold the forces of the list: attach them without adding them again
    for force in forces:
        force.attach(sim)
    sim.forces = list(forces)
    if drift_hooks:  # after the Lees-Edwards hook the constructor registered, as in the saved run
        from ..boundaries.lees_edwards import LeesEdwards
        sim.drift_hooks = [h for h in sim.drift_hooks if h is le] + [
            h for h in drift_hooks if not isinstance(h, LeesEdwards)]
    if x_build is not None:  # the list (or cell grid) was restored: the densities of that build
        eng.density(st)
    eng.virial, eng.virial_step = virial, virial_step
    sim.step = step
    sim.time = info["time"]
    sim.dt_policy = info["dt_policy"]
    sim._last_act = None if info["last_act"] < 0 else info["last_act"]
    if reopen_operations:
        from .operations import reopen
        for desc in info["operations"]:
            op = reopen(desc, step)
            getattr(sim, desc.get("list", "writers")).append(op)
    return sim
