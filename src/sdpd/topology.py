"""Bond topology by global id: which particles are bonded, independent of their row order.

A :class:`Topology` holds named groups of bonded tuples: ``"bonds"`` (pairs), ``"angles"``
(triples i, j, k with j the vertex), each with a type per tuple and the type names.  Members are
global particle ids, so re-sorting the particles (the engine does it at every neighbour-list
rebuild) needs nothing; a force maps ids to rows with :meth:`sdpd.State.rows_of` when it is
evaluated.  Checkpoints save the groups and GSD files write them as ``bonds/*`` and
``angles/*`` (which OVITO draws).
"""
from __future__ import annotations

import numpy as np

__all__ = ["Topology", "GROUP_ARITY"]

#: group name -> members per tuple
GROUP_ARITY = {"bonds": 2, "angles": 3}


class Topology:
    """Groups of bonded tuples by global id (empty by default)."""

    def __init__(self):
        self._groups: dict[str, tuple[np.ndarray, np.ndarray, tuple]] = {}

    def set(self, group: str, ids, types=None, type_names=None) -> None:
        """Set group ``group`` ("bonds" or "angles"): ``ids`` (M, arity) global ids, ``types``
        (M,) indices into ``type_names`` (default all 0, one type named after the group)."""
        if group not in GROUP_ARITY:
            raise ValueError(f"Topology: group must be one of {sorted(GROUP_ARITY)}, got {group!r}")
        k = GROUP_ARITY[group]
        a = np.asarray(ids)
        if a.size == 0:
            a = np.zeros((0, k), np.int64)
        if a.ndim != 2 or a.shape[1] != k or a.dtype.kind not in "iu":
            raise ValueError(f"Topology: {group} need integer ids of shape (M, {k}), got {a.shape} {a.dtype}")
        a = np.ascontiguousarray(a, dtype=np.int64)
        if a.size and a.min() < 0:
            raise ValueError(f"Topology: {group}: ids must be >= 0")
        for c in range(k):
            for c2 in range(c + 1, k):
                same = np.nonzero(a[:, c] == a[:, c2])[0]
                if same.size:
                    raise ValueError(f"Topology: {group} {int(same[0])} joins particle id "
                                     f"{int(a[same[0], c])} to itself")
        t = np.zeros(a.shape[0], np.int32) if types is None else np.asarray(types)
        if t.shape != (a.shape[0],) or (t.size and t.dtype.kind not in "iu"):
            raise ValueError(f"Topology: {group}: types must be {a.shape[0]} integers")
        t = np.ascontiguousarray(t, dtype=np.int32)
        names = (group[:-1],) if type_names is None else tuple(str(n) for n in type_names)
        if t.size and (t.min() < 0 or t.max() >= len(names)):
            raise ValueError(f"Topology: {group}: types must index type_names {names}")
        self._groups[group] = (a, t, names)

    def ids(self, group: str) -> np.ndarray:
        return self._groups[group][0] if group in self._groups else np.zeros((0, GROUP_ARITY[group]), np.int64)

    def types(self, group: str) -> np.ndarray:
        return self._groups[group][1] if group in self._groups else np.zeros(0, np.int32)

    def type_names(self, group: str) -> tuple:
        return self._groups[group][2] if group in self._groups else (group[:-1],)

    def groups(self) -> list[str]:
        """Names of the non-empty groups."""
        return [g for g in self._groups if self._groups[g][0].shape[0]]

    def check_ids(self, ids: np.ndarray) -> None:
        """ValueError if a member of any group is not one of the particle ids ``ids``."""
        known = np.sort(ids)
        for g in self.groups():
            m = self._groups[g][0].ravel()
            pos = np.clip(np.searchsorted(known, m), 0, known.size - 1)
            bad = m[known[pos] != m]
            if bad.size:
                raise ValueError(f"Topology: {g} name particle id {int(bad[0])}, which the state does not have")

    def copy(self) -> "Topology":
        t = Topology()
        t._groups = {g: (a.copy(), b.copy(), n) for g, (a, b, n) in self._groups.items()}
        return t

    def __repr__(self):
        return f"Topology({', '.join(f'{g}: {self.ids(g).shape[0]}' for g in self.groups()) or 'empty'})"
