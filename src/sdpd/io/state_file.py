"""Final-state files: an exact, pickle-free snapshot of a simulation.

``write_state("final_state.npz", sim)`` stores, sorted by global id and in float64 (no
precision lost): box lengths, positions x in [0, L), velocities, images, masses, global ids,
type indices and type names, every declared per-particle field (``extra/<name>``: internal
energy, entropy, ...; their declarations in the metadata), plus the step, the time and (when
given a Simulation) the noise
seed, the time step and the model/integrator description as JSON text.  ``read_state`` gives
back a :class:`sdpd.State` and that metadata, so a run can be continued with
``Simulation(state, ..., seed=meta["seed"], step=meta["step"])``.  The pair noise is keyed by
(seed, step, ids) (docs/model.md), so the continuation draws the same random numbers as an
uninterrupted run; it is not bit-identical to one, because the restart evaluates the first
dissipative force with v(t) instead of the integrator's predicted velocity (docs/model.md).

The archive holds only numeric and fixed-width string arrays; it is read with
``allow_pickle=False``.  A ``.gsd`` name writes a one-frame HOOMD GSD file instead
(:func:`sdpd.io.write_gsd_frame`, double precision).
"""
from __future__ import annotations

import json
import os
import tempfile

import numpy as np

from ..errors import StateError
from ..state import Box, State, validate_state

__all__ = ["write_state", "read_state"]

FORMAT = "sdpd-state-1"
_EXTRA = "extra/"  # the archive name of a per-particle field


def write_state(filename, sim_or_state, **meta):
    """Write a Simulation's (or a bare State's) particles to ``.npz`` (or ``.gsd``)."""
    filename = os.fspath(filename)
    if filename.endswith(".gsd"):
        from .gsd_writer import write_gsd_frame
        if isinstance(sim_or_state, State):
            raise TypeError("write_state: a .gsd file needs a Simulation (densities, step)")
        write_gsd_frame(filename, sim_or_state)
        return
    if isinstance(sim_or_state, State):
        st, info = sim_or_state, {}
    else:
        sim = sim_or_state
        st = sim.state
        info = {"step": int(sim.step), "time": float(sim.time), "seed": int(sim.seed),
                "dt": float(sim.integrator.dt)}
        for name, obj in (("model", sim.model), ("integrator", sim.integrator)):
            try:
                info[name] = obj.to_dict()
            except (AttributeError, NotImplementedError):
                pass
    info.update(meta)
    info["field_specs"] = [fs.to_dict() for fs in st.field_specs.values()]
    order = st.sorted_by_id()
    arrays = dict(
        format=np.array(FORMAT),
        box=np.array(st.box.lengths, dtype=np.float64),
        x=st.x[order], v=st.v[order], image=st.image[order], mass=st.mass[order],
        id=st.id[order], type=st.type[order],
        type_names=np.array(st.type_names, dtype=str),
        meta=np.array(json.dumps(info, sort_keys=True)),
    )
    for name, a in st.extra.items():  # per-particle fields (internal energy, entropy, ...)
        arrays[_EXTRA + name] = np.asarray(a)[order]
    # atomic: a full disk leaves the previous file (or none), never half of one
    folder = os.path.dirname(os.path.abspath(filename))
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{os.path.basename(filename)}.tmp-", suffix=".npz")
    try:
        with os.fdopen(fd, "wb") as f:
            np.savez(f, **arrays)
        mask = os.umask(0)
        os.umask(mask)
        os.chmod(tmp, 0o666 & ~mask)
        os.replace(tmp, filename)
    except BaseException:
        if os.path.exists(tmp):
            os.remove(tmp)
        raise


def _read_gsd(filename, frame=-1):
    """The State of one frame of a HOOMD GSD file (the last by default; any HOOMD-schema file,
    sdpd's own trajectories and final_state.gsd included): the box, positions (moved from
    HOOMD's centred box to [0, L)), velocities, images, masses, types and type names, the ids
    of ``log/particles/id`` (else 0..N-1) and every other per-particle ``log/particles/<name>``
    as a field, validated like every state.  Returns ``(State, {"step": ...})``."""
    import gsd.hoomd
    try:
        traj = gsd.hoomd.open(filename, "r")
    except (OSError, RuntimeError, ValueError) as exc:
        raise StateError(f"{filename}: cannot read as a GSD file ({exc})") from None
    with traj:
        if len(traj) == 0:
            raise StateError(f"{filename}: the GSD file holds no frame")
        fr = traj[frame]
        D = int(fr.configuration.dimensions)
        box = Box([float(v) for v in fr.configuration.box[:D]])
        n = int(fr.particles.N)
        x = np.zeros((n, 3))
        x[:, :D] = np.asarray(fr.particles.position, dtype=np.float64)[:, :D] + np.asarray(box.L)[:D] / 2.0
        log = {k.split("/", 1)[1]: np.asarray(v) for k, v in fr.log.items()
               if k.startswith("particles/") and np.asarray(v).shape[:1] == (n,)}
        ids = log.pop("id", None)
        log.pop("density", None)  # recomputed by the first force evaluation
        names = tuple(fr.particles.types) or ("A",)
        try:
            st = State(box, x, v=np.asarray(fr.particles.velocity, dtype=np.float64),
                       mass=np.asarray(fr.particles.mass, dtype=np.float64), ids=ids,
                       types=np.asarray(fr.particles.typeid), type_names=names)
        except ValueError as exc:  # (StateError is one)
            raise StateError(f"{filename}: {exc}") from None
        st.image[:, :D] += np.asarray(fr.particles.image, dtype=np.int32)[:, :D]
        from ..fields import Field
        for name, values in log.items():
            if not name.isidentifier():
                continue
            kind = "index" if values.dtype.kind in "iu" else {1: "scalar", 3: "vector", 6: "sym_tensor",
                                                               4: "quaternion"}.get(
                values.shape[1] if values.ndim == 2 else 1)
            if kind is not None:
                st.declare_field(Field(name, kind), values)
        validate_state(st, filename)
        return st, {"step": int(fr.configuration.step)}


def read_state(filename):
    """Read a file written by :func:`write_state` (or, for a ``.gsd`` name, the last frame of a
    HOOMD GSD file); returns ``(State, meta dict)``.  The arrays
    are validated (:func:`sdpd.state.validate_state`): a non-finite value, a duplicate id, a
    mass <= 0, a type index without a name, a position outside [0, L) or a shape mismatch is a
    one-line :class:`sdpd.errors.StateError` naming the file and the particle."""
    filename = os.fspath(filename)
    if filename.endswith(".gsd"):
        return _read_gsd(filename)
    with np.load(filename, allow_pickle=False) as z:
        if "format" not in z.files or str(z["format"]) != FORMAT:
            raise ValueError(f"read_state: {filename} is not an {FORMAT} file")
        missing = [k for k in ("box", "x", "v", "image", "mass", "id", "type", "type_names", "meta")
                   if k not in z.files]
        if missing:
            raise StateError(f"{filename}: no {', '.join(missing)} in the state file")
        box = Box(z["box"].tolist())
        # stored wrapped into [0, L), with their image counts: kept exactly, not wrapped again
        extra = {k[len(_EXTRA):]: z[k] for k in z.files if k.startswith(_EXTRA)}
        st = State.from_arrays(box, z["x"], z["v"], z["image"], z["mass"], z["id"], z["type"],
                               tuple(str(t) for t in z["type_names"]), extra=extra, source=filename)
        meta = json.loads(str(z["meta"]))
    from ..fields import Field
    for spec in meta.pop("field_specs", []):
        st.declare_field(Field(**spec))
    return st, meta
