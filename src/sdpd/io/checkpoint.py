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

Integrity: the reader checks the seal on the bytes it read before HDF5 parses any of them (so
a damaged file never reaches the HDF5 library, which can crash on one), then the checksums
inside the file, then the particle data (:func:`sdpd.state.validate_state`).  Every problem is
a one-line :class:`CheckpointError` starting with the file name ("checkpoint.h5: damaged
(checksum of state/mass does not match); use an earlier checkpoint"); invalid particles a
:class:`CheckpointStateError` (also a :class:`sdpd.errors.StateError`).  Version 1 files (no
checksums) are refused.  A failed write raises :class:`CheckpointWriteError` (an OSError) after
removing its temporary file; the previous checkpoint is untouched.

Nothing is pickled and no code is run from the file: the model and integrator are rebuilt from
their ``to_dict()`` descriptions through the fixed tables below (``register_model`` adds an
entry); writers and loggers through :data:`sdpd.io.operations.OPERATIONS`.
"""
from __future__ import annotations

import datetime
import hashlib
import io
import json
import os
import time

import numpy as np

from ..errors import StateError

__all__ = ["save_checkpoint", "load_checkpoint", "read_checkpoint_info", "read_checkpoint_extras",
           "CheckpointError", "CheckpointStateError", "CheckpointWriteError",
           "model_from_dict", "integrator_from_dict", "register_model", "register_integrator",
           "FORMAT", "FORMAT_VERSION"]

FORMAT = "sdpd-checkpoint"
FORMAT_VERSION = 2

_HDF5_SIGNATURE = b"\x89HDF\r\n\x1a\n"

# test hook: a process stalls inside its n-th checkpoint write (after the tmp file is written,
# before the rename), so a test can SIGKILL it there.  Never set in normal use.
_STALL_ENV = "SDPD_TEST_CHECKPOINT_STALL"
_writes = 0


class CheckpointError(ValueError):
    """A file that is not a readable sdpd checkpoint (damaged, another format or version), or
    one that cannot be rebuilt.  The message is one line and starts with the file name."""


class CheckpointStateError(CheckpointError, StateError):
    """A checkpoint whose particle data are invalid (:func:`sdpd.state.validate_state`): both a
    :class:`CheckpointError` and a :class:`sdpd.errors.StateError`."""


class CheckpointWriteError(OSError):
    """A checkpoint could not be written (no space left, file too large, no permission, a
    read-only file system): the temporary file is removed and the previous checkpoint, if any,
    is untouched.  ``str()`` is one line naming the file and the cause ("cannot write
    checkpoint out/checkpoint.h5: No space left on device"); ``errno`` and ``strerror`` are
    those of the failed operation, ``filename`` the checkpoint's path."""

    def __init__(self, message, errno=None, strerror=None, filename=None):
        super().__init__(message)
        self.message = message
        self.errno, self.strerror, self.filename = errno, strerror, filename

    def __str__(self):
        return self.message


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
    except CheckpointError:
        raise
    except (TypeError, ValueError) as exc:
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
    except CheckpointError:
        raise
    except (TypeError, ValueError) as exc:
        raise CheckpointError(f"integrator {name!r}: {exc}") from None


# ----------------------------------------------------------------------------- checksums
def _value_bytes(v) -> bytes:
    """A canonical byte string of an attribute value as h5py reads it back."""
    if isinstance(v, str):
        return b"str\0" + v.encode("utf-8", "surrogatepass")
    if isinstance(v, bytes):
        return b"bytes\0" + v
    a = np.asarray(v)
    if a.dtype.kind == "O":
        return b"obj\0" + repr(a.tolist()).encode()
    return f"{a.dtype.str}\0{a.shape}\0".encode() + np.ascontiguousarray(a).tobytes()


def _dataset_digest(name: str, a: np.ndarray) -> str:
    a = np.ascontiguousarray(a)
    h = hashlib.sha256(f"{name}\0{a.dtype.str}\0{a.shape}\0".encode())
    h.update(a.tobytes())
    return h.hexdigest()


def _attributes_digest(attrs: dict) -> str:
    """sha256 over every attribute of every object ({path: {name: value}}), sorted, without
    the root's ``checksums``."""
    h = hashlib.sha256()
    for path in sorted(attrs):
        for name in sorted(attrs[path]):
            if path == "" and name == "checksums":
                continue
            h.update(f"{path}\0{name}\0".encode())
            b = _value_bytes(attrs[path][name])
            h.update(len(b).to_bytes(8, "little") + b)
    return h.hexdigest()


def _layout_digest(groups, datasets) -> str:
    """sha256 over the set of group and dataset names: a removed or added object changes it."""
    names = sorted([f"g\0{g}" for g in groups] + [f"d\0{d}" for d in datasets])
    return hashlib.sha256("\n".join(names).encode()).hexdigest()


def _checksums(groups, datasets: dict, attrs: dict) -> dict:
    return {"algorithm": "sha256",
            "datasets": {name: _dataset_digest(name, a) for name, a in sorted(datasets.items())},
            "attributes": _attributes_digest(attrs),
            "layout": _layout_digest(groups, datasets)}


def _walk(f):
    """(group paths, {dataset path: array}, {object path: {attr: value}}) of an open h5py file;
    the root is the path ""."""
    import h5py
    def names(obj):  # (an attribute name HDF5 cannot decode comes back as bytes)
        return {(k if isinstance(k, str) else repr(k)): v for k, v in obj.attrs.items()}

    groups, datasets, attrs = [""], {}, {"": names(f)}

    def visit(name, obj):
        attrs[name] = names(obj)
        if isinstance(obj, h5py.Dataset):
            datasets[name] = np.asarray(obj[()])
        else:
            groups.append(name)

    f.visititems(visit)
    return groups, datasets, attrs


def _regions(image) -> list:
    """[(dataset, offset, size)] of the raw data of every allocated dataset of the sound HDF5
    image ``image`` (bytes), sorted by name: the map of the seal."""
    import h5py
    out = []
    with h5py.File(io.BytesIO(image), "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                off, size = obj.id.get_offset(), obj.id.get_storage_size()
                if off is not None and size:
                    out.append((name, int(off), int(size)))
        f.visititems(visit)
    return sorted(out)


def _seal_text(block: int, regions, body) -> bytes:
    """The text of the user block: the format line, the block size, one line per dataset
    ("data <offset> <size> <sha256 of its raw bytes> <name as JSON>") and last the sha256 of all the
    lines before it and of ``body`` (every byte after the block)."""
    body = memoryview(body)
    lines = [f"{FORMAT} {FORMAT_VERSION}", f"block {block}"]
    for name, off, size in regions:
        raw = body[off - block:off - block + size]
        lines.append(f"data {off} {size} {hashlib.sha256(raw).hexdigest()} {json.dumps(name)}")
    text = ("\n".join(lines) + "\n").encode()
    h = hashlib.sha256(text)
    h.update(body)
    return text + f"sha256 {h.hexdigest()}\n".encode()


def _with_block(text: bytes, block: int, body) -> bytes:
    return text + b"\0" * (block - len(text)) + bytes(body)


def _seal(image: bytes) -> bytes:
    """The file bytes of ``image`` with its seal recomputed over the bytes after the block,
    keeping the block size and the dataset map of its present seal.  Tests use it to re-seal
    files they damaged on purpose (only the checksums inside the file can then catch it)."""
    block, regions = _parse_seal(image)[:2]
    body = memoryview(image)[block:]
    return _with_block(_seal_text(block, regions, body), block, body)


def _parse_seal(data):
    """(block size, [(name, offset, size)], the text of the block, its final digest,
    [(name, offset, size, digest)]) of the seal at the start of ``data``; ValueError (or
    IndexError, UnicodeDecodeError) if it cannot be parsed."""
    head = bytes(data[:64]).split(b"\n")
    if len(head) < 2 or not head[1].startswith(b"block "):
        raise ValueError("no block line")
    block = int(head[1][6:])
    if block < 512 or block & (block - 1) or block > len(data):
        raise ValueError(f"bad block size {block}")
    text = bytes(data[:block]).split(b"\0", 1)[0]
    lines = text.decode("ascii").split("\n")
    if lines[-1] != "" or not lines[-2].startswith("sha256 "):
        raise ValueError("no sha256 line")
    regions = []
    for line in lines[2:-2]:
        kind, off, size, digest, name = line.split(" ", 4)
        if kind != "data":
            raise ValueError(f"bad line {line!r}")
        regions.append((json.loads(name), int(off), int(size), digest))
    return block, [r[:3] for r in regions], text, lines[-2][7:], regions


def _check_seal(path, data):
    """Verify the seal of the file bytes ``data`` before HDF5 reads any of them; returns
    nothing, or raises a one-line CheckpointError naming what is damaged."""
    first = bytes(data[:64]).split(b"\n", 1)[0]
    version = first[len(FORMAT) + 1:].decode("ascii", "replace")
    try:
        block, _, text, digest, regions = _parse_seal(data)
    except (ValueError, IndexError, UnicodeDecodeError):
        raise _damaged(path, "its checksum header is not readable") from None
    body = memoryview(data)[block:]
    h = hashlib.sha256(text[: len(text) - len(digest) - len("sha256 \n")])
    h.update(body)
    if h.hexdigest() == digest and data[len(text):block] == b"\0" * (block - len(text)):
        if version != str(FORMAT_VERSION):
            raise CheckpointError(f"{path}: checkpoint format version {version}, this sdpd reads "
                                  f"version {FORMAT_VERSION}")
        return
    if version != str(FORMAT_VERSION):
        raise CheckpointError(f"{path}: checkpoint format version {version!r}, this sdpd reads "
                              f"version {FORMAT_VERSION} (or the file is damaged)")
    for name, off, size, sha in regions:  # which array, if the damage is in one
        raw = bytes(data[off:off + size])
        if len(raw) == size and hashlib.sha256(raw).hexdigest() != sha:
            raise _damaged(path, f"checksum of {name} does not match")
    raise _damaged(path, "the checksum of the file does not match its contents: the HDF5 "
                         "structure or the header")


def _reseal(path) -> None:
    """Recompute every checksum of the checkpoint ``path`` after a deliberate edit with h5py
    (tests that doctor a file so that only the state validation can catch it)."""
    import h5py
    with h5py.File(path, "r+") as f:
        if "checksums" in f.attrs:
            del f.attrs["checksums"]
        f.attrs["checksums"] = json.dumps(_checksums(*_walk(f)), sort_keys=True)
    with open(path, "rb") as fh:
        data = fh.read()
    block = _parse_seal(data)[0]
    body = memoryview(data)[block:]
    with open(path, "wb") as fh:
        fh.write(_with_block(_seal_text(block, _regions(data), body), block, body))


class _Contents:
    """A verified checkpoint read into memory: ``groups`` (paths), ``data`` ({path: array}),
    ``attrs`` ({path: {name: value}}; the root is "")."""

    def __init__(self, path, groups, data, attrs):
        self.path, self.groups, self.data, self.attrs = path, set(groups), data, attrs

    def children(self, group):
        """The names of the datasets directly under ``group``."""
        pre = group + "/"
        return [k[len(pre):] for k in self.data if k.startswith(pre) and "/" not in k[len(pre):]]

    def subgroups(self, group):
        pre = group + "/"
        return sorted(g[len(pre):] for g in self.groups if g.startswith(pre) and "/" not in g[len(pre):])


def _damaged(path, what):
    return CheckpointError(f"{path}: damaged ({what}); use an earlier checkpoint")


def _h5_read(path, data: bytes):
    """Open the bytes ``data`` with h5py and read every group, dataset and attribute; any
    failure of HDF5 (a damaged header, B-tree, heap) is a CheckpointError."""
    import h5py
    try:
        with h5py.File(io.BytesIO(data), "r") as f:
            return _walk(f)
    except (OSError, KeyError, ValueError, RuntimeError, TypeError, IndexError,
            UnicodeDecodeError, OverflowError, MemoryError) as exc:
        msg = " ".join(str(exc).split()) or type(exc).__name__
        raise _damaged(path, f"unreadable HDF5 structure: {msg[:200]}") from None


def _read(path) -> _Contents:
    """Read and verify the checkpoint ``path`` (see the module docstring): the seal of the whole
    file first, before HDF5 parses a byte of it, then the checksums of every dataset, of the
    attributes and of the layout.  Any problem is a one-line CheckpointError."""
    path = os.fspath(path)
    try:
        with open(path, "rb") as fh:
            data = fh.read()
    except OSError as exc:
        raise CheckpointError(f"{path}: cannot read the checkpoint ({exc.strerror or exc})") from None
    if data.startswith(FORMAT.encode() + b" "):
        _check_seal(path, data)
    elif data[:8] == _HDF5_SIGNATURE:  # an HDF5 file without the seal: another file, or version 1
        _, _, attrs = _h5_read(path, data)
        root = attrs[""]
        if root.get("format") != FORMAT:
            raise CheckpointError(f"{path}: not an sdpd checkpoint (no format = {FORMAT!r})")
        version = root.get("format_version", "?")
        if str(version) != str(FORMAT_VERSION):
            raise CheckpointError(f"{path}: checkpoint format version {version}, written without "
                                  f"checksums; this sdpd reads version {FORMAT_VERSION} only: "
                                  f"start the run again from its case")
        raise _damaged(path, "its checksum header is missing")
    elif _HDF5_SIGNATURE in data[512:1 << 16]:
        raise _damaged(path, "its checksum header is not readable")
    else:
        raise CheckpointError(f"{path}: cannot open as an sdpd checkpoint (not an HDF5 file)")
    groups, datasets, attrs = _h5_read(path, data)
    root = attrs[""]
    if root.get("format") != FORMAT or str(root.get("format_version")) != str(FORMAT_VERSION):
        raise _damaged(path, "its format attributes do not match its header")
    try:
        sums = json.loads(root["checksums"])
        stored, sum_attrs, sum_layout = sums["datasets"], sums["attributes"], sums["layout"]
    except (KeyError, TypeError, ValueError):
        raise _damaged(path, "no readable checksums attribute") from None
    if _layout_digest(groups, datasets) != sum_layout:
        missing = sorted(set(stored) - set(datasets))
        added = sorted(set(datasets) - set(stored))
        detail = (f"dataset {missing[0]} is missing" if missing else
                  f"dataset {added[0]} is not in the checksums" if added else
                  "its groups do not match the checksum of the layout")
        raise _damaged(path, detail)
    for name in sorted(datasets):
        if stored.get(name) != _dataset_digest(name, datasets[name]):
            raise _damaged(path, f"checksum of {name} does not match")
    if _attributes_digest(attrs) != sum_attrs:
        raise _damaged(path, "checksum of the metadata attributes does not match")
    return _Contents(path, groups, datasets, attrs)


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
        led = info["lees_edwards"]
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
