"""Shared behaviour of the file-backed operations (writers and loggers)."""
from __future__ import annotations

import os

import numpy as np


def check_period(period, cls):
    """A period must be an integer >= 1 (steps)."""
    if isinstance(period, bool) or not isinstance(period, int) or period < 1:
        raise ValueError(f"{cls}: period must be an integer >= 1 (steps), got {period!r}")
    return period


class OwnsFile:
    """Holds an open file ``self._file`` (None once closed, or before it is opened); ``close``
    closes it once, and the object is a context manager that closes it on exit."""

    _file = None

    def close(self):
        if self._file is not None:
            self._file.close()
            self._file = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


class FileOperation(OwnsFile):
    """An operation that acts every ``period`` steps on an open file ``self._file``.

    Subclasses open the file lazily in ``act`` and set ``filename`` and ``period``; this base
    closes it (also as a context manager)."""

    filename: str
    period: int

    def describe(self) -> dict:
        """JSON description (class, file, period, options) from which a checkpoint reopens it."""
        out = {"class": type(self).__name__, "filename": self.filename, "period": self.period}
        out.update(self.options())
        return out

    def options(self) -> dict:
        return {}

    @classmethod
    def truncate_after(cls, filename, step):
        """Remove the entries written after ``step`` (a restart from a checkpoint at ``step``)."""

    def __repr__(self):
        return f"{type(self).__name__}({self.filename!r}, period={self.period})"


# ----------------------------------------------------------------------------- per-particle fields
#: fields every writer can ask for; ``state.extra`` arrays (e.g. temperature, internal energy)
#: are available under their own names as well.
BASE_FIELDS = ("position", "velocity", "image", "mass", "id", "type", "density")


def available_fields(sim):
    """Names of the per-particle fields of ``sim`` a writer can write."""
    return list(BASE_FIELDS) + [k for k in sim.state.extra if k not in BASE_FIELDS]


def particle_field(sim, name, order):
    """Per-particle field ``name`` of ``sim`` in the row order ``order`` (e.g. sorted by id).

    position: x in [0, L) [length]; velocity [length/time]; image (int32); mass; id (int64);
    type (int32 index into ``state.type_names``); density: SPH mass density rho_i = m_i d_i
    (d_i = sum_j W_ij, self term included; docs/model.md) of the last force evaluation; any other
    name: ``state.extra[name]``.
    """
    st = sim.state
    if name == "position":
        return st.x[order]
    if name == "velocity":
        return st.v[order]
    if name == "image":
        return st.image[order]
    if name == "mass":
        return st.mass[order]
    if name == "id":
        return st.id[order]
    if name == "type":
        return st.type[order]
    if name == "density":
        d = sim.density
        if d is None or d.shape[0] != st.N:
            return np.full(st.N, np.nan)
        return (st.mass * d)[order]
    if name in st.extra:
        return st.extra[name][order]
    raise KeyError(f"unknown per-particle field {name!r}; available: {available_fields(sim)}")


def resolve_fields(fields, cls):
    """``fields``: None (every available field) or a sequence of names (checked at first use)."""
    if fields is None:
        return None
    if isinstance(fields, str):
        fields = [fields]
    fields = [str(f) for f in fields]
    if not fields:
        raise ValueError(f"{cls}: fields must name at least one field (or be None for all)")
    return fields


def atomic_write_text(path, text):
    """Write ``text`` to ``path`` through a temporary file and a rename."""
    tmp = f"{path}.tmp-{os.getpid()}"
    with open(tmp, "w") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)
