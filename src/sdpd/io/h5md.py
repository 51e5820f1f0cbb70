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

Every time-dependent element has its own ``step``/``time`` datasets, extendible along T, so a
restart appends (``mode="a"``) after dropping the entries past the checkpoint's step
(:meth:`H5MDWriter.truncate_after`).  The file is flushed after every frame.
"""
from __future__ import annotations

import json
import os

import numpy as np

from .base import FileOperation, available_fields, check_period, particle_field, resolve_fields

__all__ = ["H5MDWriter"]

_VECTORS = ("position", "velocity", "image")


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

    def __init__(self, filename, period: int = 100, mode: str = "w", fields=None, thermo: bool = True):
        if mode not in ("w", "x", "a"):
            raise ValueError(f"H5MDWriter: mode must be 'w', 'x' or 'a', got {mode!r}")
        self.filename = os.fspath(filename)
        self.period = check_period(period, "H5MDWriter")
        self.mode, self.thermo = mode, bool(thermo)
        self.fields = resolve_fields(fields, "H5MDWriter")
        self.frames = 0
        self._file = None

    def options(self):
        return {"fields": self.fields, "thermo": self.thermo}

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
        p = f.require_group("parameters/sdpd")
        for name, obj in (("model", sim.model), ("integrator", sim.integrator)):
            try:
                p.attrs[name] = json.dumps(obj.to_dict(), sort_keys=True)
            except (AttributeError, NotImplementedError, TypeError):
                pass
        p.attrs["seed"] = np.uint64(sim.seed)
        p.attrs["type_names"] = np.array([t.encode() for t in st.type_names])

    @staticmethod
    def _element(group, name, shape, dtype):
        if name in group:
            return group[name]
        g = group.create_group(name)
        g.create_dataset("step", shape=(0,), maxshape=(None,), dtype=np.int64, chunks=(256,))
        g.create_dataset("time", shape=(0,), maxshape=(None,), dtype=np.float64, chunks=(256,))
        chunk = (1,) + shape if shape else (256,)
        g.create_dataset("value", shape=(0,) + shape, maxshape=(None,) + shape, dtype=dtype,
                         chunks=chunk)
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
        if self._file is None:
            self._file = h5py.File(self.filename, self.mode)
            self._create(self._file, sim)
        f, st = self._file, sim.state
        D, N = st.dim, st.N
        order = st.sorted_by_id()
        names = available_fields(sim) if self.fields is None else list(self.fields)
        for must in ("id", "position"):
            if must not in names:
                names.insert(0, must)
        parts = f["particles/all"]
        step, t = int(sim.step), float(sim.time)
        for name in names:
            value = particle_field(sim, name, order)
            h5name = "species" if name == "type" else name
            if name in _VECTORS:
                value = value[:, :D]
            g = self._element(parts, h5name, value.shape, value.dtype)
            self._append(g, step, t, value)
        if self.thermo:
            obs = f.require_group("observables")
            for key, value in sim.thermo().items():
                if key == "step":
                    continue
                g = self._element(obs, key, (), np.float64)
                self._append(g, step, t, float(value))
        f.flush()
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
