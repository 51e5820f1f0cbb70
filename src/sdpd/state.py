"""Particle state: a periodic box and structure-of-arrays particle data (docs/model.md).

Every particle carries, from day one, a global id (``int64``), a type index (``int32``) and
a mass (``float64``), next to position, velocity and periodic image counts.  Arrays are
float64 and C-contiguous; vectors are stored as (N, 3) even in 2D (z = 0 there), so one
compiled loop serves both dimensions.

Particles may be reordered (spatial sorting at neighbour-list rebuilds): the global id, not
the array index, is the identity of a particle.  Ghost particles for domain decomposition
are planned as extra rows after ``n_local`` with their own global ids.
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

from .topology import Topology

__all__ = ["Box", "State", "gather", "all_finite"]


@nb.njit(cache=True, parallel=True)
def _gather1(a, perm, out):
    for k in nb.prange(perm.shape[0]):
        out[k] = a[perm[k]]


@nb.njit(cache=True, parallel=True)
def _gather2(a, perm, out):
    m = a.shape[1]
    for k in nb.prange(perm.shape[0]):
        p = perm[k]
        for c in range(m):
            out[k, c] = a[p, c]


@nb.njit(cache=True, parallel=True)
def _count_nonfinite(a, b):
    bad = 0
    for i in nb.prange(a.shape[0]):
        for c in range(a.shape[1]):
            bad += 0 if math.isfinite(a[i, c]) else 1
    for i in nb.prange(b.shape[0]):
        for c in range(b.shape[1]):
            bad += 0 if math.isfinite(b[i, c]) else 1
    return bad


def all_finite(a, b) -> bool:
    """True if every entry of the (N, k) float64 arrays ``a`` and ``b`` is finite (one parallel
    pass, no temporaries: checked after every step)."""
    return _count_nonfinite(a, b) == 0


def gather(a, perm):
    """``a[perm]`` for an (N,) or (N, k) array: a new C-contiguous array, filled in parallel
    (numpy's fancy indexing is serial; the state is permuted at every neighbour rebuild)."""
    a = np.asarray(a)
    if a.ndim == 1 or a.ndim == 2:
        src = np.ascontiguousarray(a)
        out = np.empty(src.shape, src.dtype)
        (_gather1 if a.ndim == 1 else _gather2)(src, perm, out)
        return out
    return a[perm]


class Box:
    """Orthorhombic periodic box [0, Lx) x [0, Ly) x [0, Lz).

    Parameters
    ----------
    lengths : sequence of 2 or 3 floats
        Edge lengths [length].  Two values give a 2D box.
    """

    def __init__(self, lengths):
        lengths = [float(x) for x in lengths]
        if len(lengths) not in (2, 3):
            raise ValueError(f"Box: give 2 or 3 edge lengths, got {len(lengths)}")
        if not all(math.isfinite(x) and x > 0 for x in lengths):
            raise ValueError(f"Box: edge lengths must be positive and finite, got {lengths}")
        self.dim = len(lengths)
        L = np.ones(3)
        L[: self.dim] = lengths
        self.L = L
        self.periodic = (True,) * self.dim

    @property
    def lengths(self):
        return tuple(self.L[: self.dim])

    @property
    def volume(self) -> float:
        return float(np.prod(self.L[: self.dim]))

    def wrap(self, x):
        """Wrap positions into [0, L); returns (wrapped, image shifts)."""
        img = np.floor(x / self.L).astype(np.int32)
        img[:, self.dim:] = 0
        return x - img * self.L, img

    def minimum_image(self, dx):
        dx = np.array(dx, dtype=np.float64, copy=True)
        dx[..., : self.dim] -= self.L[: self.dim] * np.round(dx[..., : self.dim] / self.L[: self.dim])
        return dx

    def to_dict(self):
        return {"lengths": list(self.lengths)}

    def __repr__(self):
        return f"Box({list(self.lengths)})"


class State:
    """Particles in a box.

    Attributes (all length N, reordered together by :meth:`permute`):

    ``x`` (N,3) positions [length], wrapped into the box; ``v`` (N,3) velocities
    [length/time]; ``image`` (N,3) int32 periodic image counts (unwrapped = x + image*L);
    ``mass`` (N,) [mass]; ``id`` (N,) int64 global ids; ``type`` (N,) int32 type indices.
    Per-particle fields beyond these (internal energy, entropy, spins, tensors, molecule ids)
    are declared with :meth:`declare_field` (:class:`sdpd.fields.Field`) and held in ``extra``
    (name -> array), permuted with the rest; ``field_specs`` (name -> Field) says what each is.
    ``topology`` (:class:`sdpd.topology.Topology`) holds bonds and angles by global id.
    """

    def __init__(self, box: Box, x, v=None, mass=1.0, ids=None, types=None, type_names=("A",)):
        self.box = box
        x = np.array(x, dtype=np.float64)
        if x.ndim != 2 or x.shape[1] not in (box.dim, 3):
            raise ValueError(f"State: positions must have shape (N, {box.dim}), got {x.shape}")
        n = x.shape[0]
        if n < 2:
            raise ValueError("State: need at least 2 particles")
        X = np.zeros((n, 3))
        X[:, : box.dim] = x[:, : box.dim]
        if not np.all(np.isfinite(X)):
            raise ValueError("State: positions contain non-finite values")
        self.x, self.image = box.wrap(X)
        V = np.zeros((n, 3))
        if v is not None:
            v = np.asarray(v, dtype=np.float64)
            if v.shape[0] != n:
                raise ValueError(f"State: {v.shape[0]} velocities for {n} particles")
            V[:, : box.dim] = v[:, : box.dim]
        self.v = V
        self.mass = np.broadcast_to(np.asarray(mass, dtype=np.float64), (n,)).copy()
        if np.any(~(self.mass > 0)):
            raise ValueError("State: masses must be positive")
        self.id = np.arange(n, dtype=np.int64) if ids is None else np.asarray(ids, dtype=np.int64).copy()
        if self.id.shape != (n,) or np.unique(self.id).size != n or self.id.min() < 0:
            raise ValueError("State: ids must be N distinct non-negative integers")
        self.type = np.zeros(n, np.int32) if types is None else np.asarray(types, dtype=np.int32).copy()
        self.type_names = tuple(type_names)
        self.extra: dict[str, np.ndarray] = {}
        self.field_specs: dict = {}
        self.topology = Topology()
        self._rows = None  # global id -> row, rebuilt lazily after a permutation

    # ------------------------------------------------------------------ fields and ids
    def declare_field(self, field, values=None) -> None:
        """Declare the per-particle field ``field`` (:class:`sdpd.fields.Field`); with ``values``
        also set it (checked for shape, dtype and finiteness).  Declaring the same field again
        is allowed; the same name with another kind or unit is a ValueError."""
        old = self.field_specs.get(field.name)
        if old is not None and (old.kind, old.unit) != (field.kind, field.unit):
            raise ValueError(f"State: field {field.name!r} is already declared as {old.kind} [{old.unit}], "
                             f"not {field.kind} [{field.unit}]")
        self.field_specs[field.name] = field
        if values is not None:
            self.extra[field.name] = field.check(values, self.N)
        elif field.name in self.extra:
            self.extra[field.name] = field.check(self.extra[field.name], self.N)

    def rows_of(self, ids) -> np.ndarray:
        """Current row indices of the particles with global ids ``ids`` (any shape; int64)."""
        if self._rows is None:
            order = np.argsort(self.id, kind="stable")
            self._rows = (self.id[order], order.astype(np.int64))
        sorted_ids, order = self._rows
        ids = np.asarray(ids, dtype=np.int64)
        pos = np.searchsorted(sorted_ids, ids)
        pos = np.clip(pos, 0, sorted_ids.size - 1)
        if ids.size and not np.array_equal(sorted_ids[pos], ids):
            bad = ids[sorted_ids[pos] != ids]
            raise KeyError(f"State.rows_of: no particle with id {int(bad.flat[0])}")
        return order[pos]

    # ------------------------------------------------------------------ basic properties
    @property
    def N(self) -> int:
        return self.x.shape[0]

    @property
    def dim(self) -> int:
        return self.box.dim

    @property
    def spacing(self) -> float:
        """Mean particle spacing Delta = (V_box/N)^(1/D) [length]."""
        return (self.box.volume / self.N) ** (1.0 / self.dim)

    def unwrapped(self):
        return self.x + self.image * self.box.L

    def momentum(self):
        """Total linear momentum sum_i m_i v_i (3-vector)."""
        return (self.mass[:, None] * self.v).sum(axis=0)

    def kinetic_energy(self) -> float:
        return 0.5 * float(np.sum(self.mass[:, None] * self.v * self.v))

    # ------------------------------------------------------------------ ordering
    def per_particle_arrays(self):
        d = {"x": self.x, "v": self.v, "image": self.image, "mass": self.mass, "id": self.id,
             "type": self.type}
        d.update(self.extra)
        return d

    def permute(self, perm):
        """Reorder every per-particle array by ``perm`` (new[k] = old[perm[k]])."""
        self.x = gather(self.x, perm)
        self.v = gather(self.v, perm)
        self.image = gather(self.image, perm)
        self.mass = gather(self.mass, perm)
        self.id = gather(self.id, perm)
        self.type = gather(self.type, perm)
        for k in self.extra:
            self.extra[k] = gather(self.extra[k], perm)
        self._rows = None

    def sorted_by_id(self):
        """Index array that puts particles in global-id order."""
        return np.argsort(self.id, kind="stable")

    def copy(self) -> "State":
        s = State.__new__(State)
        s.box = self.box
        s.x, s.v, s.image = self.x.copy(), self.v.copy(), self.image.copy()
        s.mass, s.id, s.type = self.mass.copy(), self.id.copy(), self.type.copy()
        s.type_names = self.type_names
        s.extra = {k: a.copy() for k, a in self.extra.items()}
        s.field_specs = dict(self.field_specs)
        s.topology = self.topology.copy()
        s._rows = None
        return s

    def __repr__(self):
        return f"State(N={self.N}, dim={self.dim}, box={self.box})"
