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

from .errors import StateError
from .topology import Topology

__all__ = ["Box", "State", "gather", "all_finite", "validate_state"]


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
        """Wrap positions into [0, L); returns (wrapped, image shifts).  Exact at the edges, as
        the integrators' wrap: a value that x - floor(x/L) L rounds to L (or to just below 0) is
        moved by one more box length, so the result is always in [0, L)."""
        x = np.asarray(x, dtype=np.float64)
        s = np.floor(x / self.L)
        s[:, self.dim:] = 0.0
        y = x - s * self.L
        hi = y >= self.L
        if hi.any():
            y = np.where(hi, y - self.L, y)
            s = s + hi
        lo = y < 0.0
        if lo.any():
            y = np.where(lo, y + self.L, y)
            s = s - lo
        return y, s.astype(np.int32)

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

    #: The particle count the mean spacing refers to: None, this state's N; a domain's state
    #: under MPI (:mod:`sdpd.parallel`) holds part of the system in the whole box: the system's N.
    spacing_count = None

    def __init__(self, box: Box, x, v=None, mass=1.0, ids=None, types=None, type_names=("A",)):
        self.box = box
        x = np.array(x, dtype=np.float64)
        if x.ndim != 2 or x.shape[1] not in (box.dim, 3):
            raise StateError(f"State: positions must have shape (N, {box.dim}), got {x.shape}")
        n = x.shape[0]
        if n < 2:
            raise StateError("State: need at least 2 particles")
        X = np.zeros((n, 3))
        X[:, : box.dim] = x[:, : box.dim]
        V = np.zeros((n, 3))
        if v is not None:
            v = np.asarray(v, dtype=np.float64)
            if v.ndim != 2 or v.shape[0] != n or v.shape[1] not in (box.dim, 3):
                raise StateError(f"State: velocities must have shape ({n}, {box.dim}), got {v.shape}")
            V[:, : box.dim] = v[:, : box.dim]
        mass = np.asarray(mass, dtype=np.float64)
        if mass.shape not in ((), (n,)):
            raise StateError(f"State: masses must be one value or shape ({n},), got {mass.shape}")
        self.x, self.v, self.image = X, V, np.zeros((n, 3), np.int32)
        self.mass = np.broadcast_to(mass, (n,)).copy()
        self.id = np.arange(n, dtype=np.int64) if ids is None else np.array(ids, dtype=np.int64)
        self.type = np.zeros(n, np.int32) if types is None else np.array(types, dtype=np.int32)
        self.type_names = tuple(type_names)
        self.extra: dict[str, np.ndarray] = {}
        self.field_specs: dict = {}
        self.topology = Topology()
        self._rows = None  # global id -> row, rebuilt lazily after a permutation
        validate_state(self, wrapped=False)  # StateError (a ValueError) naming the particle
        self.x, self.image = box.wrap(X)

    @classmethod
    def from_arrays(cls, box: Box, x, v, image, mass, ids, types, type_names=("A",), extra=None,
                    source: str = "") -> "State":
        """A State holding exactly these arrays, as a checkpoint or a state file stores them:
        positions already wrapped into [0, L) (not wrapped again), (N, 3) vectors, the image
        counts as given.  Checked with :func:`validate_state` (StateError naming ``source``)
        before anything is converted to the State's dtypes."""
        s = cls.__new__(cls)
        s.box = box
        s.x, s.v, s.image = np.asarray(x), np.asarray(v), np.asarray(image)
        s.mass, s.id, s.type = np.asarray(mass), np.asarray(ids), np.asarray(types)
        s.type_names = tuple(type_names)
        s.extra = {k: np.asarray(a) for k, a in (extra or {}).items()}
        s.field_specs = {}
        s.topology = Topology()
        s._rows = None
        validate_state(s, source)
        s.x = np.ascontiguousarray(s.x, dtype=np.float64).copy()
        s.v = np.ascontiguousarray(s.v, dtype=np.float64).copy()
        s.image = np.ascontiguousarray(s.image, dtype=np.int32).copy()
        s.mass = np.ascontiguousarray(s.mass, dtype=np.float64).copy()
        s.id = np.ascontiguousarray(s.id, dtype=np.int64).copy()
        s.type = np.ascontiguousarray(s.type, dtype=np.int32).copy()
        s.extra = {k: np.ascontiguousarray(a).copy() for k, a in s.extra.items()}
        return s

    # ------------------------------------------------------------------ from files (docs/io.md)
    @classmethod
    def from_particle_data(cls, data: dict, source: str = "", mass=None, velocity=None) -> "State":
        """The State of a particle record of :mod:`sdpd.builders.from_file` (positions in [0, L)).

        ``mass`` (one value or (N,)) and ``velocity`` ((N, D)) fill in what the file lacks: a file
        without masses needs ``mass`` (StateError otherwise), one without velocities starts at
        rest unless ``velocity`` is given.  Per-particle fields of the file become declared
        fields (their sdpd declarations when the file has them).  Validated by
        :func:`validate_state` (a one-line StateError starting with ``source``)."""
        from .fields import Field
        box = Box(data["box"])
        n = data["position"].shape[0]
        where = source or "State"
        m = data["mass"] if data["mass"] is not None else mass
        if m is None:
            raise StateError(f"{where}: the file gives no particle masses; pass mass=...")
        m = np.asarray(m, dtype=np.float64)
        if m.shape not in ((), (n,)):
            raise StateError(f"{where}: mass must be one value or shape ({n},), got {m.shape}")
        v = data["velocity"]
        if v is None:
            v = np.zeros((n, 3))
            if velocity is not None:
                given = np.asarray(velocity, dtype=np.float64)
                if given.ndim != 2 or given.shape[0] != n or given.shape[1] not in (box.dim, 3):
                    raise StateError(f"{where}: velocity must have shape ({n}, {box.dim}), got {given.shape}")
                v[:, :box.dim] = given[:, :box.dim]
        st = cls.from_arrays(box, data["position"], v, data["image"], np.broadcast_to(m, (n,)), data["id"],
                             data["typeid"], data["types"], extra=data["fields"], source=where)
        specs = {d["name"]: d for d in data["meta"].get("field_specs", [])}
        kinds = {1: "scalar", 3: "vector", 6: "sym_tensor", 4: "quaternion"}
        for name, values in list(st.extra.items()):
            if name in specs:
                st.declare_field(Field(**specs[name]))
                continue
            kind = "index" if values.dtype.kind in "iu" else kinds.get(values.shape[1] if values.ndim == 2 else 1)
            if kind is None or values.ndim > 2:
                del st.extra[name]  # not a per-particle field sdpd can carry
                continue
            st.declare_field(Field(name, kind), values)
        return st

    @classmethod
    def from_gsd(cls, path, frame: int = -1) -> "State":
        """The State of frame ``frame`` (default the last; negative counts from the end) of a
        HOOMD-schema GSD file: box, positions (HOOMD's centred box moved to [0, L)), velocities,
        masses, types, images, the ids of ``log/particles/id`` (else 0 .. N-1) and the other
        ``log/particles/<name>`` as fields (docs/io.md, "Starting from a file")."""
        from .builders.from_file import read_gsd
        return cls.from_particle_data(read_gsd(path, frame), str(path))

    @classmethod
    def from_lammps_data(cls, path, atom_style=None, dimension=None, mass=None) -> "State":
        """The State of a LAMMPS data file in ``atom_style`` "atomic" or "sph" (default: the
        ``# style`` hint after ``Atoms``); ``dimension`` 2 or 3 (default 2 when every z is 0);
        ``mass`` for a file without a Masses section.  Atom types 1 .. n become type indices
        0 .. n-1 named "1" .. "n"; atom ids are kept; no Velocities section: at rest."""
        from .builders.from_file import read_lammps_data
        return cls.from_particle_data(read_lammps_data(path, atom_style, dimension), str(path), mass=mass)

    @classmethod
    def from_npz(cls, path, mass=None) -> "State":
        """The State of sdpd's ``final_state.npz`` (exactly as stored) or of a plain ``.npz`` with
        ``position`` (N, D) and ``box`` (D,) in sdpd's [0, L) convention and optionally
        ``velocity``, ``mass`` (else ``mass``), ``typeid``, ``types``, ``id``, ``image``."""
        from .builders.from_file import read_npz
        return cls.from_particle_data(read_npz(path), str(path), mass=mass)

    @classmethod
    def from_file(cls, path, frame: int = -1, atom_style=None, dimension=None, mass=None) -> "State":
        """:meth:`from_gsd`, :meth:`from_lammps_data` or :meth:`from_npz` by the file name
        (``.gsd``; ``.data``, ``.lmp``, ``.lammps``, ``data.<name>``; ``.npz``).  Checkpoints
        (``.h5``) are read by :func:`sdpd.io.read_state`."""
        from .builders.from_file import read_particle_file
        return cls.from_particle_data(read_particle_file(path, frame, atom_style, dimension), str(path), mass=mass)

    # ------------------------------------------------------------------ fields and ids
    def declare_field(self, field, values=None) -> None:
        """Declare the per-particle field ``field`` (:class:`sdpd.fields.Field`); with ``values``
        also set it (checked for shape, dtype and finiteness).  Declaring the same field again
        is allowed; the same name with another kind or unit is a ValueError.  An empty unit is
        "not known" (a field read from a file that does not record its unit, e.g. a GSD
        ``log/particles/U``): a declaration with a unit refines it, one without keeps the known one."""
        old = self.field_specs.get(field.name)
        if old is not None and (old.kind != field.kind or (old.unit and field.unit and old.unit != field.unit)):
            raise ValueError(f"State: field {field.name!r} is already declared as {old.kind} [{old.unit}], "
                             f"not {field.kind} [{field.unit}]")
        if old is not None and old.unit and not field.unit:
            field = old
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
        """Mean particle spacing Delta = (V_box/N)^(1/D) [length] (N: :attr:`spacing_count` when
        set)."""
        return (self.box.volume / (self.spacing_count or self.N)) ** (1.0 / self.dim)

    @property
    def number_density(self) -> float:
        """n = N/V_box [1/length^D] (N: :attr:`spacing_count` when set)."""
        return (self.spacing_count or self.N) / self.box.volume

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


# ----------------------------------------------------------------------------- validation
def _fmt(a) -> str:
    a = np.asarray(a)
    if a.ndim == 0:
        return f"{a.item():g}" if a.dtype.kind == "f" else str(a.item())
    return "(" + ", ".join(_fmt(e) for e in a) + ")"


def validate_state(state, source: str = "", *, wrapped: bool = True) -> None:
    """Raise :class:`sdpd.errors.StateError` if ``state`` is not one a simulation may start from.

    Checked, in this order, with vectorised numpy (O(N), ``np.unique`` for the ids): the shapes
    and dtype kinds of x, v, image (N, 3), mass, id, type (N,) and of every ``extra`` field
    (N rows); the ids (>= 0, distinct); finite positions, velocities, masses and float extra
    fields; masses > 0; type indices in [0, len(type_names)); with ``wrapped`` (positions as
    checkpoints and state files store them) every x in [0, L) along the box's axes and z = 0
    in 2D.  The one-line message starts with ``source`` (a file name; "State" if empty) and
    names the first bad particle by its global id, e.g.
    ``checkpoint.h5: particle id 17 has mass -1 (masses must be > 0)``.
    """
    where = f"{source}: " if source else "State: "

    def fail(msg):
        raise StateError(where + msg)

    x = np.asarray(state.x)
    if x.ndim != 2 or x.shape[1] != 3:
        fail(f"positions x have shape {x.shape}, expected (N, 3)")
    n = x.shape[0]
    kinds = {"x": "f", "v": "f", "image": "iu", "mass": "f", "id": "iu", "type": "iu"}
    shapes = {"x": (n, 3), "v": (n, 3), "image": (n, 3), "mass": (n,), "id": (n,), "type": (n,)}
    arrays = {}
    for name, shape in shapes.items():
        a = np.asarray(getattr(state, name))
        if a.shape != shape:
            fail(f"{name} has shape {a.shape}, expected {shape} for {n} particles")
        if a.dtype.kind not in kinds[name]:
            fail(f"{name} has dtype {a.dtype}, expected {'floats' if kinds[name] == 'f' else 'integers'}")
        arrays[name] = a
    for name, a in state.extra.items():
        a = np.asarray(a)
        if a.ndim < 1 or a.shape[0] != n:
            fail(f"field {name!r} has shape {a.shape}, expected {n} rows")
        if a.dtype.kind not in "fiub":
            fail(f"field {name!r} has dtype {a.dtype}, expected numbers")
    ids = arrays["id"]
    if n and ids.min() < 0:
        fail(f"particle id {int(ids[np.argmax(ids < 0)])} is negative (ids must be >= 0)")
    uniq, counts = np.unique(ids, return_counts=True)
    if uniq.size != n:
        k = int(np.argmax(counts > 1))
        fail(f"particle id {int(uniq[k])} appears {int(counts[k])} times (ids must be distinct)")

    def first(bad):
        return int(np.argmax(bad))

    for name, what in (("x", "position"), ("v", "velocity")):
        a = arrays[name]
        bad = ~np.isfinite(a).all(axis=1)
        if bad.any():
            k = first(bad)
            fail(f"particle id {int(ids[k])} has a non-finite {what} {name} = {_fmt(a[k])}")
    m = arrays["mass"]
    if not np.isfinite(m).all():
        k = first(~np.isfinite(m))
        fail(f"particle id {int(ids[k])} has a non-finite mass {_fmt(m[k])}")
    if not (m > 0).all():
        k = first(~(m > 0))
        fail(f"particle id {int(ids[k])} has mass {_fmt(m[k])} (masses must be > 0)")
    for name, a in state.extra.items():
        a = np.asarray(a)
        if a.dtype.kind == "f":
            bad = ~np.isfinite(a.reshape(n, -1)).all(axis=1)
            if bad.any():
                k = first(bad)
                fail(f"particle id {int(ids[k])} has a non-finite {name} = {_fmt(a[k])}")
    t = arrays["type"]
    nt = len(state.type_names)
    bad = (t < 0) | (t >= nt)
    if bad.any():
        k = first(bad)
        fail(f"particle id {int(ids[k])} has type index {int(t[k])}, outside the {nt} type "
             f"names {tuple(state.type_names)}")
    if wrapped:
        box = state.box
        dim = box.dim
        L = box.L
        bad = ((x[:, :dim] < 0.0) | (x[:, :dim] >= L[:dim])).any(axis=1)
        if bad.any():
            k = first(bad)
            a = int(np.argmax((x[k, :dim] < 0.0) | (x[k, :dim] >= L[:dim])))
            fail(f"particle id {int(ids[k])} has position {'xyz'[a]} = {_fmt(x[k, a])} outside the "
                 f"box [0, {L[a]:g})")
        if dim == 2 and (x[:, 2] != 0.0).any():
            k = first(x[:, 2] != 0.0)
            fail(f"particle id {int(ids[k])} has z = {_fmt(x[k, 2])} in a 2D box (must be 0)")
