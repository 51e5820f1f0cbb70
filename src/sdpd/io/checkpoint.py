"""Checkpoints: one self-describing HDF5 file from which a run continues bit-identically.

    save_checkpoint(sim, "checkpoint.h5")            # built in memory; tmp file, fsync, rename
    sim = load_checkpoint("checkpoint.h5")           # verified, validated; at the saved step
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

File layout (format ``sdpd-checkpoint``, version 2)::

    user block   the seal (text, zero-padded to a power of 2 >= 4096 bytes, which HDF5 skips):
                 "sdpd-checkpoint 2", "block <size>", per dataset "data <offset> <size>
                 <sha256 of its raw bytes> <name as JSON>", last "sha256 <hex>" over the lines
                 before it and every byte after the block
    /            attrs: format, format_version, sdpd_version, step, time, seed, dt_policy, skin,
                        last_act, n_builds, model (JSON), integrator (JSON), operations (JSON),
                        meta (JSON), created (UTC, ISO 8601), lees_edwards (JSON: shear_rate,
                        active, time, crossings; absent without Lees-Edwards), checksums (JSON:
                        sha256 of every dataset (name, dtype, shape, bytes), of all attributes
                        but this one, of the set of group and dataset names)
    /state       box, x, v, image, mass, id, type, type_names; /state/extra/<name>
    /simulation  <attribute>          every (N, ...) array attribute of the Simulation
    /simulation_dicts/<attribute>/<key>   dicts of (N, ...) arrays (e.g. integrator arrays)
    /integrator  <attribute>          (N, ...) arrays held by the integrator
    /engine      x_build (positions of the last list build), virial, virial_step, <arrays>;
                 under shear also le_img_y_build (y images at the build), attr le_shift_build
    /extras/<name>/<key>   the ``extras`` of save_checkpoint (loggers' state; read_checkpoint_extras)

Integrity (:mod:`sdpd.io.checkpoint_format`): the reader checks the seal on the bytes it read
before HDF5 parses any of them (so a damaged file never reaches the HDF5 library, which can
crash on one), then the checksums inside the file, then the particle data (:func:`sdpd.state.validate_state`).  Every problem is
a one-line :class:`CheckpointError` starting with the file name ("checkpoint.h5: damaged
(checksum of state/mass does not match); use an earlier checkpoint"); invalid particles a
:class:`CheckpointStateError` (also a :class:`sdpd.errors.StateError`).  Version 1 files (no
checksums) are refused.  A failed write raises :class:`CheckpointWriteError` (an OSError) after
removing its temporary file; the previous checkpoint is untouched.

Nothing is pickled and no code is run from the file: the model and integrator are rebuilt from
their ``to_dict()`` descriptions through the fixed tables of :mod:`sdpd.io.checkpoint_tables`
(``register_model`` adds an entry); writers and loggers through :data:`sdpd.io.operations.OPERATIONS`.
"""
from __future__ import annotations

import datetime
import io
import json
import os
import time

import numpy as np

from ..errors import StateError
from .checkpoint_format import (FORMAT, FORMAT_VERSION, CheckpointError, CheckpointStateError,  # noqa: F401
                                CheckpointWriteError, _checksums, _Contents, _read, _regions,
                                _reseal, _seal, _seal_text, _walk, _with_block)
from .checkpoint_tables import (integrator_from_dict, model_from_dict, register_integrator,
                                register_model)

__all__ = ["save_checkpoint", "load_checkpoint", "read_checkpoint_info", "read_checkpoint_extras",
           "CheckpointError", "CheckpointStateError", "CheckpointWriteError",
           "model_from_dict", "integrator_from_dict", "register_model", "register_integrator",
           "FORMAT", "FORMAT_VERSION"]

# test hook: a process stalls inside its n-th checkpoint write (after the tmp file is written,
# before the rename), so a test can SIGKILL it there.  Never set in normal use.
_STALL_ENV = "SDPD_TEST_CHECKPOINT_STALL"
_writes = 0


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
def _check_extras(extras):
    if extras is None:
        return {}
    if not isinstance(extras, dict):
        raise TypeError(f"save_checkpoint: extras must be {{name: {{key: array}}}}, got {type(extras).__name__}")
    out = {}
    for name, dct in extras.items():
        if not isinstance(dct, dict):
            raise TypeError(f"save_checkpoint: extras[{name!r}] must be a dict of arrays, got "
                            f"{type(dct).__name__}")
        out[_check_name(name, "extras")] = sub = {}
        for key, arr in dct.items():
            a = np.asarray(arr)
            if a.dtype.kind not in "biuf":
                raise TypeError(f"save_checkpoint: extras[{name!r}][{key!r}] has dtype {a.dtype}; "
                                f"numbers only (bool, int, float)")
            sub[_check_name(key, f"extras[{name!r}]")] = a
    return out


def _check_name(name, where):
    if not isinstance(name, str) or not name or "/" in name or name in (".", ".."):
        raise ValueError(f"save_checkpoint: {where} names must be non-empty strings without '/', "
                         f"got {name!r}")
    return name


def _image(sim, meta, extras) -> bytes:
    """The sealed bytes of the checkpoint of ``sim``, built in memory (no file is touched)."""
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
    block = 4096  # the user block (a power of 2), room for the seal's map of ~30 datasets
    while True:
        image = _build(sim, meta, extras, block, model_d, forces, hooks, ops, nl, le, sheared)
        regions = _regions(image)
        text = _seal_text(block, regions, memoryview(image)[block:])
        if len(text) <= block:
            return _with_block(text, block, memoryview(image)[block:])
        block = 1 << (len(text) + 1).bit_length()


def _build(sim, meta, extras, block, model_d, forces, hooks, ops, nl, le, sheared) -> bytes:
    """The HDF5 image of the checkpoint, with a user block of ``block`` zero bytes."""
    import h5py
    from .._version import __version__
    st = sim.state
    n = st.N
    bio = io.BytesIO()
    with h5py.File(bio, "w", userblock_size=block) as f:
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
                                            "time": le.time, "crossings": int(le.crossings),
                                            "boundary": le.to_dict()})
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
        gx = f.create_group("extras")
        for name, dct in extras.items():
            sub = gx.create_group(name)
            for key, arr in dct.items():
                sub[key] = arr
        # the checksums of what HDF5 gives back, read with the same code as on load
        a["checksums"] = json.dumps(_checksums(*_walk(f)), sort_keys=True)
    return bio.getvalue()


def save_checkpoint(sim, path, meta: dict | None = None, extras: dict | None = None) -> str:
    """Write ``sim`` to the HDF5 checkpoint ``path`` atomically; returns the path.

    The file is built in memory, written with plain file I/O as ``.<name>.tmp-<pid>`` in the
    same folder, flushed and fsynced, then renamed over ``path`` (``os.replace``) and the folder
    fsynced, so ``path`` is at every moment either the previous complete checkpoint or the new
    one.  A failed write (no space left, file too large, no permission, read-only file system)
    removes the temporary file and raises :class:`CheckpointWriteError`, the previous
    checkpoint untouched.  ``meta``: JSON-serialisable extra information (the CLI stores the
    resolved case there).  ``extras``: ``{name: {key: array}}`` of numbers, stored under
    ``/extras/<name>/<key>`` and checksummed with the rest (the loggers' accumulators, for
    exact restarts); read back with :func:`read_checkpoint_extras`.
    """
    global _writes
    path = os.fspath(path)
    extras = _check_extras(extras)
    data = _image(sim, meta, extras)
    directory = os.path.dirname(os.path.abspath(path))
    tmp = os.path.join(directory, f".{os.path.basename(path)}.tmp-{os.getpid()}")
    try:
        with open(tmp, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        _writes += 1
        stall = os.environ.get(_STALL_ENV)
        if stall and int(stall) == _writes:
            time.sleep(3600)
        os.replace(tmp, path)
    except BaseException as exc:
        try:
            os.remove(tmp)
        except OSError:
            pass
        if isinstance(exc, OSError):
            raise CheckpointWriteError(f"cannot write checkpoint {path}: {exc.strerror or exc}",
                                       exc.errno, exc.strerror, path) from exc
        raise
    _fsync_dir(directory)
    return path


# ----------------------------------------------------------------------------- reading
def _info(contents: _Contents) -> dict:
    info = {k: v for k, v in contents.attrs[""].items() if k != "checksums"}
    if "forces" not in info:  # written before the force list had its name
        info["forces"] = info.get("external_forces", "[]")
    try:
        for k in ("model", "integrator", "operations", "meta", "frozen_types", "forces", "drift_hooks"):
            info[k] = json.loads(info.get(k, "[]"))
        info["lees_edwards"] = json.loads(info["lees_edwards"]) if "lees_edwards" in info else None
        for k in ("step", "last_act", "n_builds", "format_version"):
            info[k] = int(info[k])
        info["seed"] = int(info["seed"])
        info["time"] = float(info["time"])
        info["skin"] = float(info["skin"])
    except (KeyError, TypeError, ValueError) as exc:
        raise CheckpointError(f"{contents.path}: the metadata cannot be read ({exc})") from None
    return info


def read_checkpoint_info(path) -> dict:
    """The scalar metadata of a checkpoint (step, time, seed, model, integrator, operations, meta,
    sdpd_version, ...) without building a Simulation; the whole file is verified first
    (CheckpointError if it is damaged)."""
    return _info(_read(path))


def read_checkpoint_extras(path) -> dict:
    """The ``extras`` given to :func:`save_checkpoint`: ``{name: {key: array}}`` (empty if
    none), from the verified file."""
    c = _read(path)
    return {name: {key: c.data[f"extras/{name}/{key}"] for key in sorted(c.children(f"extras/{name}"))}
            for name in c.subgroups("extras")}


def force_from_dict(d, type_names=("A",)):
    """The :class:`sdpd.forces.base.Force` a ``to_dict()`` describes."""
    from .. import forces  # noqa: F401  (registers the built-in forces)
    from ..forces.base import force_from_dict as _from_dict
    try:
        return _from_dict(d, model_from_dict=model_from_dict, type_names=type_names)
    except ValueError as exc:
        raise CheckpointError(f"{exc}; pass forces=[...] to load_checkpoint") from None


def _restore_state(c: _Contents):
    """The State stored in ``c`` (validated: CheckpointStateError) and its field specs and
    topology."""
    from ..state import Box, State
    path = c.path
    d = c.data
    try:
        box = Box(np.asarray(d["state/box"]).tolist())
        type_names = tuple(t.decode() for t in d["state/type_names"])
        extra = {k: d[f"state/extra/{k}"] for k in c.children("state/extra")}
        specs = json.loads(c.attrs["state"].get("field_specs", "[]"))
        topology = {grp: (d[f"state/topology/{grp}/ids"], d[f"state/topology/{grp}/types"],
                          json.loads(c.attrs[f"state/topology/{grp}"]["type_names"]))
                    for grp in c.subgroups("state/topology")}
        arrays = {k: d[f"state/{k}"] for k in ("x", "v", "image", "mass", "id", "type")}
    except (KeyError, TypeError, ValueError, AttributeError, UnicodeDecodeError) as exc:
        raise CheckpointError(f"{path}: the state cannot be read ({type(exc).__name__}: {exc})") from None
    try:
        state = State.from_arrays(box, arrays["x"], arrays["v"], arrays["image"], arrays["mass"],
                                  arrays["id"], arrays["type"], type_names, extra=extra, source=path)
    except StateError as exc:
        raise CheckpointStateError(str(exc)) from None
    return state, specs, topology


def load_checkpoint(path, model=None, integrator=None, reopen_operations: bool = False,
                    forces=None, drift_hooks=None):
    """Rebuild the Simulation saved in ``path`` (see the module docstring).

    The file is verified (CheckpointError if damaged) and its particle data validated
    (:class:`CheckpointStateError`) before anything is built.
    ``model`` / ``integrator``: use these objects instead of rebuilding them from the file (needed
    for a ``CustomEOS``).  ``reopen_operations``: re-attach the saved writers and loggers in
    append mode, after removing any entries they wrote past the checkpoint's step.
    ``forces``: the forces of ``Simulation.forces`` to use instead of those rebuilt from the file;
    ``drift_hooks``: required when the saved run had drift hooks (walls), which hold geometry
    objects the file only names.  The frozen types are restored.
    """
    from ..simulation import Simulation
    path = os.fspath(path)
    c = _read(path)
    info = _info(c)
    state, specs, topology = _restore_state(c)
    n = state.N
    d = c.data
    sim_arrays = {k: d[f"simulation/{k}"] for k in c.children("simulation")}
    sim_dicts = {k: {kk: d[f"simulation_dicts/{k}/{kk}"] for kk in c.children(f"simulation_dicts/{k}")}
                 for k in c.subgroups("simulation_dicts")}
    integ_arrays = {k: d[f"integrator/{k}"] for k in c.children("integrator")}
    eng_attrs = c.attrs.get("engine", {})
    x_build = d.get("engine/x_build")
    virial = d.get("engine/virial")
    virial_step = int(eng_attrs["virial_step"]) if "virial_step" in eng_attrs else None
    le_img_y_build = d.get("engine/le_img_y_build")
    le_shift_build = float(eng_attrs["le_shift_build"]) if "le_shift_build" in eng_attrs else None
    engine_arrays = {k: d[f"engine/{k}"] for k in c.children("engine")
                     if k not in ("x_build", "virial", "le_img_y_build")}
    per_particle = dict(sim_arrays, **{f"integrator/{k}": a for k, a in integ_arrays.items()},
                        **{f"engine/{k}": a for k, a in engine_arrays.items()})
    for k, dct in sim_dicts.items():
        per_particle.update({f"{k}/{kk}": a for kk, a in dct.items()})
    if x_build is not None:
        per_particle["engine/x_build"] = x_build
    for name, a in per_particle.items():
        if a.ndim < 1 or a.shape[0] != n:
            raise CheckpointError(f"{path}: the array {name} has shape {a.shape}, not {n} rows")
    if info["drift_hooks"] and drift_hooks is None:
        raise CheckpointError(f"{path}: the saved run had drift hooks "
                              f"{[h['class'] for h in info['drift_hooks']]}; pass drift_hooks=[...]")
    type_names = state.type_names
    if forces is None:
        forces = [force_from_dict(fd, type_names) for fd in info["forces"]]
    if model is None:
        model = model_from_dict(info["model"], type_names)
    if integrator is None:
        integrator = integrator_from_dict(info["integrator"])
    arrays = {k: getattr(state, k).copy() for k in ("x", "v", "image", "mass", "id", "type")}
    extra = {k: v.copy() for k, v in state.extra.items()}
    from ..fields import Field
    try:
        for spec in specs:
            state.declare_field(Field(**spec))
        for grp, (ids, types, names) in topology.items():
            state.topology.set(grp, ids, types, names)
    except (TypeError, ValueError, KeyError) as exc:
        raise CheckpointError(f"{path}: the fields or the topology cannot be restored ({exc})") from None
    step = info["step"]
    le = None
    if info["lees_edwards"] is not None:
        from ..boundaries.lees_edwards import LeesEdwards
        from ..boundaries.oscillatory_shear import OscillatoryLeesEdwards
        led = info["lees_edwards"]
        spec = led.get("boundary", {})
        if spec.get("type") == "oscillatory_lees_edwards":
            le = OscillatoryLeesEdwards(spec["strain_amplitude"], spec["angular_frequency"])
        else:
            le = LeesEdwards(led["shear_rate"], active=led["active"])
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
        if sim.model.uses_density:  # (DPD has no density pass: its d stays None)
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
