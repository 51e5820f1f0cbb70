"""H5MD trajectories (HDF5 for molecular data; de Buyl, Colberg & Hoefling, Comput. Phys. Commun.
185, 1546 (2014); specification version 1.1), written with h5py.

Layout of the written file (particle group ``all``; D = dimension)::

    /h5md                      attrs version = [1, 1]; groups author (name), creator (name, version)
    /particles/all/box         attrs dimension = D, boundary = ["periodic"] * D; edges (D,) [length]
    /particles/all/position    step (T,) int64, time (T,) float64, value (T, N, D)  in [0, L)
    /particles/all/image       step, time, value (T, N, D) int32   (unwrapped = position + image L)
    /particles/all/velocity    step, time, value (T, N, D)
    /particles/all/id          step, time, value (T, N) int64      (rows sorted by id: stable)
    /particles/all/species     step, time, value (T, N) int32      (type index; names in
                               /parameters/sdpd attrs type_names)
    /particles/all/mass, density, <extra>   step, time, value (T, N)   (float64)
    /observables/<quantity>    step, time, value (T,)   every scalar of sim.thermo()
    /parameters/sdpd           attrs model, integrator (JSON), seed, type_names
    /connectivity/bonds, angles   with a topology (sdpd.topology): Integer (M, 2) / (M, 3), the
                               members' global ids (the values of /particles/all/id), attrs
                               particles_group (a reference to /particles/all), type_names;
                               <group>_type (M,) int32 the tuple types (H5MD 1.1, proposals 101
                               and 103: tuples of particles in the root connectivity group)

With the internal units' SI base scales (``units``, from a case's ``[units]`` table) the file
uses the H5MD 1.1 units module: ``/h5md/modules/units`` (attrs version = [1, 0], system = "SI")
and a ``unit`` attribute (a fixed-length ASCII string: a numeric factor, then SI symbols with
their powers, e.g. "1e-06 m s-1") on the box edges, on every ``time`` dataset and on the ``value``
of position, velocity, mass, density and the observables with a dimension (time, kT and the
energies, momenta, pressures, densities).  Without them there is no units module and no
``unit`` attribute: the numbers are in the case's reduced units.

Every time-dependent element has its own ``step``/``time`` datasets, extendible along T, so a
restart appends (``mode="a"``) after dropping the entries past the checkpoint's step
(:meth:`H5MDWriter.truncate_after`).  The file is flushed after every frame.

A full disk: the HDF5 library cannot close a file after one of its writes failed (the
process then crashes in the library when the file object is released).  So before each frame
the writer checks that the folder's free space and the process's file-size limit leave room
for twice the frame, and otherwise raises ``OSError`` (ENOSPC or EFBIG) without touching the
file, which then closes cleanly and holds every earlier frame.  If a write fails all the same
(another process filled the disk in between), the file's objects are kept alive and the
process ends with ``os._exit(1)`` at interpreter exit, after the normal output is flushed,
instead of crashing (the library still prints its complaints about the released objects); the
frames written before stay readable up to the last flush.
"""
from __future__ import annotations

import atexit
import errno
import json
import os
import resource
import sys

import numpy as np

from .base import FileOperation, available_fields, check_period, particle_field, resolve_fields
from .gsd_writer import _check_units

__all__ = ["H5MDWriter"]

_ENERGY = {"mass": 1, "length": 2, "time": -2}


def _particle_dims(name, D):
    """Dimension {length, mass, time} of a per-particle element, or None (an index, a field of
    ``state.extra`` whose dimension the writer does not know)."""
    return {"position": {"length": 1}, "velocity": {"length": 1, "time": -1}, "mass": {"mass": 1},
            "density": {"mass": 1, "length": -D}}.get(name)


def _observable_dims(key, D):
    """Dimension of a thermo quantity (sdpd.Simulation.thermo) by its name, or None."""
    if key == "time":
        return {"time": 1}
    if key.startswith(("kT", "kinetic_energy")) or key in ("energy", "internal_energy", "total_energy"):
        return dict(_ENERGY)
    if key[:2] in ("px", "py", "pz"):
        return {"mass": 1, "length": 1, "time": -1}
    if key.startswith("P"):
        return {"mass": 1, "length": 2 - D, "time": -2}
    if key.startswith("rho_"):
        return {"mass": 1, "length": -D}
    return None

_VECTORS = ("position", "velocity", "image")
_FRAME_OVERHEAD = 4096  # bytes of HDF5 chunk and B-tree records per element and frame (generous)
_MARGIN = 1 << 20
_failed_files: list = []  # h5py objects of files whose write failed: never released (module docstring)


def _end_without_hdf5_teardown():
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(1)


def _after_failed_write():
    """Once: end the process without the library's teardown at exit (module docstring)."""
    if not _failed_files:
        atexit.register(_end_without_hdf5_teardown)


def room_for(filename, nbytes):
    """None if the folder of ``filename`` has room for ``nbytes`` more (twice that, plus 1 MiB of
    free space on its file system; twice that within the process's file-size limit); otherwise
    an ``OSError`` (ENOSPC or EFBIG) naming the file, to raise before writing."""
    need = 2 * nbytes + _MARGIN
    folder = os.path.dirname(os.path.abspath(filename))
    try:
        sv = os.statvfs(folder)
        free = sv.f_bavail * sv.f_frsize
    except OSError:
        free = None
    if free is not None and free < need:
        return OSError(errno.ENOSPC, f"No space left on device ({free} bytes free, a frame needs "
                                     f"about {nbytes})", filename)
    limit = resource.getrlimit(resource.RLIMIT_FSIZE)[0]
    size = os.path.getsize(filename) if os.path.exists(filename) else 0
    if limit != resource.RLIM_INFINITY and size + 2 * nbytes + _FRAME_OVERHEAD > limit:
        return OSError(errno.EFBIG, f"File too large (the file-size limit is {limit} bytes)", filename)
    return None


class H5MDWriter(FileOperation):
    """Append a frame to an H5MD file every ``period`` steps.

    Parameters
    ----------
    filename : str or path
    period : int
        Interval in steps.
    mode : {"w", "x", "a"}
        Overwrite (default), create only, or append to an existing file.
    fields : sequence of str, optional
        Per-particle fields (``position``, ``velocity``, ``image``, ``id``, ``type`` -> species,
        ``mass``, ``density`` and ``state.extra`` names); default: all.  ``position`` and ``id``
        are always written.
    thermo : bool
        Also write the scalar thermo quantities under ``/observables`` (default True).
    """

    def __init__(self, filename, period: int = 100, mode: str = "w", fields=None, thermo: bool = True,
                 units=None):
        if mode not in ("w", "x", "a"):
            raise ValueError(f"H5MDWriter: mode must be 'w', 'x' or 'a', got {mode!r}")
        self.filename = os.fspath(filename)
        self.period = check_period(period, "H5MDWriter")
        self.mode, self.thermo = mode, bool(thermo)
        self.fields = resolve_fields(fields, "H5MDWriter")
        self.units = _check_units(units, "H5MDWriter")
        self.frames = 0
        self._file = None

    def options(self):
        out = {"fields": self.fields, "thermo": self.thermo}
        if self.units is not None:
            out["units"] = self.units
        return out

    # ------------------------------------------------------------------ file structure
    def _create(self, f, sim):
        from .._version import __version__
        st = sim.state
        h = f.require_group("h5md")
        h.attrs["version"] = np.array([1, 1], dtype=np.int32)
        h.require_group("author").attrs["name"] = os.environ.get("USER", "sdpd user")
        c = h.require_group("creator")
        c.attrs["name"] = "sdpd"
        c.attrs["version"] = __version__
        box = f.require_group("particles/all/box")
        box.attrs["dimension"] = np.int32(st.dim)
        box.attrs["boundary"] = np.array([b"periodic"] * st.dim)
        if "edges" not in box:
            box["edges"] = np.asarray(st.box.L[: st.dim], dtype=np.float64)
        if self.units is not None:
            mod = h.require_group("modules/units")
            mod.attrs["version"] = np.array([1, 0], dtype=np.int32)
            mod.attrs["system"] = np.bytes_("SI")
            box["edges"].attrs["unit"] = self._unit({"length": 1})
        p = f.require_group("parameters/sdpd")
        for name, obj in (("model", sim.model), ("integrator", sim.integrator)):
            try:
                p.attrs[name] = json.dumps(obj.to_dict(), sort_keys=True)
            except (AttributeError, NotImplementedError, TypeError):
                pass
        p.attrs["seed"] = np.uint64(sim.seed)
        p.attrs["type_names"] = np.array([t.encode() for t in st.type_names])
        topo = st.topology
        for group in topo.groups():  # the topology is fixed during a run: written once
            if f"connectivity/{group}" in f:
                continue
            c = f.require_group("connectivity")
            d = c.create_dataset(group, data=topo.ids(group))
            d.attrs["particles_group"] = f["particles/all"].ref
            d.attrs["type_names"] = np.array([t.encode() for t in topo.type_names(group)])
            c.create_dataset(f"{group}_type", data=topo.types(group))

    def _unit(self, dims):
        """The H5MD unit string of one internal unit of ``dims`` ({length, mass, time} powers)."""
        scale = 1.0
        parts = []
        for name, symbol in (("mass", "kg"), ("length", "m"), ("time", "s")):
            p = dims.get(name, 0)
            if p:
                scale *= self.units[name] ** p
                parts.append(symbol if p == 1 else f"{symbol}{p}")
        return np.bytes_(" ".join([f"{scale:.12g}"] + parts))

    def _element(self, group, name, shape, dtype, dims=None):
        if name in group:
            return group[name]
        g = group.create_group(name)
        g.create_dataset("step", shape=(0,), maxshape=(None,), dtype=np.int64, chunks=(256,))
        g.create_dataset("time", shape=(0,), maxshape=(None,), dtype=np.float64, chunks=(256,))
        chunk = (1,) + shape if shape else (256,)
        g.create_dataset("value", shape=(0,) + shape, maxshape=(None,) + shape, dtype=dtype,
                         chunks=chunk)
        if self.units is not None:
            g["time"].attrs["unit"] = self._unit({"time": 1})
            if dims is not None:
                g["value"].attrs["unit"] = self._unit(dims)
        return g

    @staticmethod
    def _append(g, step, time, value):
        k = g["step"].shape[0]
        for name in ("step", "time", "value"):
            g[name].resize(k + 1, axis=0)
        g["step"][k] = step
        g["time"][k] = time
        g["value"][k] = value

    def act(self, sim):
        import h5py
        st = sim.state
        D = st.dim
        order = st.sorted_by_id()
        names = available_fields(sim) if self.fields is None else list(self.fields)
        for must in ("id", "position"):
            if must not in names:
                names.insert(0, must)
        values = {}
        for name in names:
            value = particle_field(sim, name, order)
            values["species" if name == "type" else name] = value[:, :D] if name in _VECTORS else value
        thermo = {k: float(v) for k, v in sim.thermo().items() if k != "step"} if self.thermo else {}
        nbytes = sum(v.nbytes for v in values.values()) + (len(values) + len(thermo)) * _FRAME_OVERHEAD
        full = room_for(self.filename, nbytes)
        if full is not None:
            raise full
        step, t = int(sim.step), float(sim.time)
        try:
            if self._file is None:
                self._file = h5py.File(self.filename, self.mode)
                self._create(self._file, sim)
            f = self._file
            parts = f["particles/all"]
            for h5name, value in values.items():
                dims = _particle_dims(h5name, D)
                self._append(self._element(parts, h5name, value.shape, value.dtype, dims), step, t, value)
            if thermo:
                obs = f.require_group("observables")
                for key, value in thermo.items():
                    self._append(self._element(obs, key, (), np.float64, _observable_dims(key, D)),
                                 step, t, value)
            f.flush()
        except (RuntimeError, OSError) as exc:  # a failed HDF5 write: see the module docstring
            if self._file is not None:
                _after_failed_write()
                _failed_files.append(self._file)
                self._file = None
            raise OSError(getattr(exc, "errno", None) or errno.EIO, str(exc).split("\n")[0],
                          self.filename) from None
        self.frames += 1

    @classmethod
    def truncate_after(cls, filename, step):
        """Drop the entries of every element after ``step``."""
        import h5py
        filename = os.fspath(filename)
        if not os.path.exists(filename):
            return
        with h5py.File(filename, "a") as f:
            def visit(name, obj):
                if isinstance(obj, h5py.Group) and "step" in obj and "value" in obj:
                    steps = obj["step"][()]
                    keep = int(np.searchsorted(steps, step, side="right"))
                    if keep < steps.shape[0]:
                        for ds in ("step", "time", "value"):
                            obj[ds].resize(keep, axis=0)
            f.visititems(visit)
