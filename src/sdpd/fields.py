"""Per-particle fields beyond x and v: declared once, carried by every part of the house.

A model, a force or an integrator that evolves or reads a per-particle quantity declares it as
a :class:`Field` (``fields()``); :meth:`sdpd.State.declare_field` checks and stores it.  The
state then keeps it in row order through every re-sort (``State.permute``), checkpoints save
and restore it bit for bit, the guards check its floats for non-finite values, and the GSD,
H5MD and VTK writers write it under its name, sorted by global id, without knowing the model.

Kinds and their array shapes (N particles):

    scalar       (N,)     float64   e.g. internal energy U [energy], entropy S [energy/temperature]
    vector       (N, 3)   float64   e.g. angular velocity [1/time] (z = 0 components in 2D)
    sym_tensor   (N, 6)   float64   xx, yy, zz, xy, xz, yz: e.g. a conformation tensor
    quaternion   (N, 4)   float64   w, x, y, z: an orientation
    index        (N,)     int64     e.g. a molecule or body id (-1: none)
"""
from __future__ import annotations

import dataclasses

import numpy as np

__all__ = ["Field", "FIELD_KINDS"]

#: kind -> (trailing shape, dtype)
FIELD_KINDS = {
    "scalar": ((), np.float64),
    "vector": ((3,), np.float64),
    "sym_tensor": ((6,), np.float64),
    "quaternion": ((4,), np.float64),
    "index": ((), np.int64),
}
_RESERVED = ("x", "v", "image", "mass", "id", "type", "position", "velocity", "density")


@dataclasses.dataclass(frozen=True)
class Field:
    """A per-particle field: ``name`` (an identifier), ``kind`` (a key of :data:`FIELD_KINDS`),
    ``unit`` (as the docs write it, e.g. "energy") and a one-line ``description``."""

    name: str
    kind: str = "scalar"
    unit: str = ""
    description: str = ""

    def __post_init__(self):
        if not (isinstance(self.name, str) and self.name.isidentifier()):
            raise ValueError(f"Field: name must be an identifier, got {self.name!r}")
        if self.name in _RESERVED:
            raise ValueError(f"Field: {self.name!r} is a built-in per-particle array, not a field")
        if self.kind not in FIELD_KINDS:
            raise ValueError(f"Field {self.name!r}: kind must be one of {sorted(FIELD_KINDS)}, got {self.kind!r}")

    @property
    def dtype(self):
        return FIELD_KINDS[self.kind][1]

    def shape(self, n: int) -> tuple:
        return (n,) + FIELD_KINDS[self.kind][0]

    def check(self, values, n: int) -> np.ndarray:
        """``values`` as a contiguous array of this field's shape and dtype (a scalar broadcasts);
        ValueError for a wrong shape or, for float kinds, non-finite entries."""
        a = np.asarray(values)
        shape = self.shape(n)
        if a.shape != shape:
            if a.ndim == 0 or a.shape == shape[1:]:
                a = np.broadcast_to(a, shape)
            else:
                raise ValueError(f"field {self.name!r} ({self.kind}): expected shape {shape}, got {a.shape}")
        if self.kind == "index":
            if a.dtype.kind not in "iu":
                raise ValueError(f"field {self.name!r}: an index field needs integers, got {a.dtype}")
        elif not np.all(np.isfinite(a)):
            raise ValueError(f"field {self.name!r}: values must be finite")
        return np.ascontiguousarray(a, dtype=self.dtype).copy()

    def to_dict(self) -> dict:
        return dataclasses.asdict(self)
