"""Linear polymer chains: bead positions, their bonds and angles, and molecule ids.

Two ways to make beads, as the two kinds of polymer models need:

* :func:`solvent_chains` -- beads *are* SDPD particles of a fluid state (Litvinov, Ellero, Hu &
  Adams, Phys. Rev. E 77, 066703 (2008): SDPD particles with extra spring interactions along
  the chain).  Each chain is a self-avoiding walk over nearest neighbours of the state's lattice;
  those particles are given the bead type and bonded.  The solvent's density stays uniform and
  the beads keep the SDPD interactions with everything around them: hydrodynamic coupling,
  and excluded volume through the SDPD pressure.
* :func:`random_walk_chains` -- bead positions in an empty box, for chains without a solvent
  (a Langevin bath, :class:`sdpd.forces.LangevinForce`: the free-draining Rouse chain): ideal
  random walks of fixed bond length, or self-avoiding ones (no two beads closer than
  ``min_distance``).

Both return a :class:`Chains`: the global ids of the beads in chain order, shape (n_chains,
n_beads), from which the bonds (n - 1 per chain) and angles (n - 2) follow, and
:meth:`Chains.apply` writes them into a state: the topology's ``bonds`` (and ``angles``), the
bead type and a per-particle ``molecule`` index field (the chain number, -1 for solvent), which
checkpoints, GSD and H5MD carry.  Growing a walk step by step does not sample self-avoiding
walks with their equilibrium weights (Rosenbluth & Rosenbluth, J. Chem. Phys. 23, 356 (1955)):
these are starting configurations, to be equilibrated for several of the chain's longest
relaxation times before anything is measured.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from ..fields import Field
from ..state import Box, State

__all__ = ["Chains", "MOLECULE_FIELD", "random_walk_chains", "solvent_chains"]

#: the per-particle field that names each bead's chain (-1: not in a chain)
MOLECULE_FIELD = Field("molecule", "index", "", "the chain (molecule) a particle belongs to, -1 for none")


@dataclasses.dataclass
class Chains:
    """Linear chains by global id: ``ids`` (n_chains, n_beads), bead n of chain c is ``ids[c, n]``."""

    ids: np.ndarray

    def __post_init__(self):
        ids = np.asarray(self.ids)
        if ids.ndim != 2 or ids.shape[1] < 2 or ids.dtype.kind not in "iu":
            raise ValueError(f"Chains: ids must be integers of shape (n_chains, n_beads >= 2), got "
                             f"{ids.shape} {ids.dtype}")
        if np.unique(ids).size != ids.size:
            raise ValueError("Chains: a particle id appears twice")
        self.ids = np.ascontiguousarray(ids, dtype=np.int64)

    @classmethod
    def from_state(cls, state: State) -> "Chains":
        """The linear chains of ``state``: its ``molecule`` field groups the beads, its bonds
        between beads of one molecule order them (from the end with the lower id).  ValueError
        if a molecule is not one unbranched chain, or if the chains differ in length."""
        if MOLECULE_FIELD.name not in state.extra:
            raise ValueError("Chains.from_state: the state has no 'molecule' field")
        mol = np.empty(int(state.id.max()) + 1, np.int64)
        mol[state.id] = state.extra[MOLECULE_FIELD.name]
        bonds = state.topology.ids("bonds")
        mb = mol[bonds]
        inner = bonds[(mb[:, 0] == mb[:, 1]) & (mb[:, 0] >= 0)]
        molecules = np.unique(mol[state.id][mol[state.id] >= 0])
        chains = []
        for m in molecules:
            b = inner[mol[inner[:, 0]] == m]
            members = np.unique(b) if b.size else np.zeros(0, np.int64)
            n_members = int(np.count_nonzero(mol[state.id] == m))
            if members.size != n_members or b.shape[0] != n_members - 1:
                raise ValueError(f"Chains.from_state: molecule {int(m)} is not one linear chain "
                                 f"({n_members} particles, {b.shape[0]} bonds among them)")
            nbr = {int(i): [] for i in members}
            for i, j in b:
                nbr[int(i)].append(int(j))
                nbr[int(j)].append(int(i))
            ends = sorted(i for i, v in nbr.items() if len(v) == 1)
            if len(ends) != 2 or any(len(v) > 2 for v in nbr.values()):
                raise ValueError(f"Chains.from_state: molecule {int(m)} is branched or a ring")
            walk, prev = [ends[0]], -1
            while len(walk) < n_members:
                nxt = [j for j in nbr[walk[-1]] if j != prev]
                prev = walk[-1]
                walk.append(nxt[0])
            chains.append(walk)
        if not chains:
            raise ValueError("Chains.from_state: the state has no chains")
        if len({len(c) for c in chains}) != 1:
            raise ValueError("Chains.from_state: the chains differ in length")
        return cls(np.array(chains, dtype=np.int64))

    @property
    def n_chains(self) -> int:
        return int(self.ids.shape[0])

    @property
    def n_beads(self) -> int:
        return int(self.ids.shape[1])

    def bonds(self) -> np.ndarray:
        """(n_chains (n_beads - 1), 2) global ids of consecutive beads."""
        return np.stack([self.ids[:, :-1].ravel(), self.ids[:, 1:].ravel()], axis=1)

    def angles(self) -> np.ndarray:
        """(n_chains (n_beads - 2), 3) global ids (i, j, k) of consecutive triples, j the vertex."""
        return np.stack([self.ids[:, :-2].ravel(), self.ids[:, 1:-1].ravel(), self.ids[:, 2:].ravel()], axis=1)

    def apply(self, state: State, bead_type: str = "bead", angles: bool = False) -> None:
        """Bond the chains in ``state``: topology ``bonds`` (and ``angles``), the beads' type
        ``bead_type`` (added to the type names if new) and the ``molecule`` field."""
        rows = state.rows_of(self.ids)   # KeyError names a missing id
        names = tuple(state.type_names)
        if bead_type not in names:
            names = names + (bead_type,)
        state.type_names = names
        state.type[rows.ravel()] = names.index(bead_type)
        mol = np.full(state.N, -1, np.int64)
        if MOLECULE_FIELD.name in state.extra:
            mol = state.extra[MOLECULE_FIELD.name].copy()
        if np.any(mol[rows.ravel()] >= 0):
            raise ValueError("Chains.apply: some of these particles are already in a chain")
        first = int(mol.max()) + 1 if mol.size else 0
        mol[rows] = first + np.arange(self.n_chains)[:, None]
        state.declare_field(MOLECULE_FIELD, mol)
        topo = state.topology
        old = topo.ids("bonds")
        topo.set("bonds", np.concatenate([old, self.bonds()]) if old.size else self.bonds())
        if angles:
            old = topo.ids("angles")
            topo.set("angles", np.concatenate([old, self.angles()]) if old.size else self.angles())


def _unit_steps(rng, n, dim):
    """n random unit vectors (3D: uniform on the sphere; 2D: on the circle, z = 0)."""
    if dim == 2:
        a = rng.uniform(0.0, 2.0 * np.pi, n)
        return np.stack([np.cos(a), np.sin(a), np.zeros(n)], axis=1)
    u = rng.normal(size=(n, 3))
    return u / np.linalg.norm(u, axis=1, keepdims=True)


def random_walk_chains(box: Box, n_chains: int, n_beads: int, bond_length: float, *, min_distance=None,
                       seed: int = 0, max_tries: int = 1000):
    """Chains as random walks of fixed ``bond_length`` [length] in ``box``; returns
    (positions (n_chains n_beads, 3) wrapped, in chain order, :class:`Chains` with ids 0, 1, ...).

    ``min_distance`` [length]: if given, no bead is placed closer than this to any bead already
    placed (minimum image; the walk is then self-avoiding), each step retried up to
    ``max_tries`` times before the chain is regrown; ValueError if the box is too crowded.
    Chain starts are uniform in the box.  2D boxes give walks in the plane.
    """
    n_chains, n_beads = int(n_chains), int(n_beads)
    if n_chains < 1 or n_beads < 2:
        raise ValueError(f"random_walk_chains: need n_chains >= 1 and n_beads >= 2, got {n_chains}, {n_beads}")
    b = float(bond_length)
    L = np.asarray(box.L, dtype=float)
    if not (b > 0.0 and b < 0.5 * L[: box.dim].min()):
        raise ValueError(f"random_walk_chains: bond_length must be in (0, L/2), got {bond_length!r}")
    dmin = None if min_distance is None else float(min_distance)
    if dmin is not None and not (0.0 < dmin < b * 1.999):
        raise ValueError(f"random_walk_chains: min_distance must be in (0, 2 bond_length), got {min_distance!r}")
    rng = np.random.default_rng(seed)
    dim = box.dim
    placed = np.zeros((0, 3))

    def clear(p, own):
        """p at least dmin from every bead placed (minimum image), of earlier chains and of this one."""
        if dmin is None:
            return True
        d = np.concatenate([placed, own]) - p
        if d.shape[0] == 0:
            return True
        d[:, :dim] -= L[:dim] * np.round(d[:, :dim] / L[:dim])
        return bool(np.einsum("ij,ij->i", d, d).min() >= dmin * dmin)

    for c in range(n_chains):
        for _regrow in range(max_tries):
            chain = np.zeros((n_beads, 3))
            chain[0, :dim] = rng.uniform(0.0, 1.0, dim) * L[:dim]
            ok = clear(chain[0], chain[:0])
            n = 1
            while ok and n < n_beads:
                for _ in range(max_tries):
                    p = chain[n - 1] + b * _unit_steps(rng, 1, dim)[0]
                    if clear(p, chain[: n - 1]):   # the bead it is bonded to is at b
                        chain[n] = p
                        n += 1
                        break
                else:
                    ok = False
            if ok:
                break
        else:
            raise ValueError(f"random_walk_chains: could not place chain {c} in {max_tries} tries: the box is "
                             f"too crowded for min_distance = {dmin}")
        placed = np.concatenate([placed, chain])
    x, _ = box.wrap(placed)
    return x, Chains(np.arange(n_chains * n_beads, dtype=np.int64).reshape(n_chains, n_beads))


def solvent_chains(state: State, n_chains: int, n_beads: int, *, seed: int = 0, max_tries: int = 1000) -> Chains:
    """Self-avoiding walks over nearest-neighbour particles of the (lattice) ``state``, none
    sharing a particle; returns their :class:`Chains` (apply it to bond them).

    Neighbours are the particles within 1.05 times the smallest interparticle distance (the
    lattice spacing: 6 in the simple-cubic lattice, 4 in the square one), minimum image.  A
    walk that runs into a dead end is regrown from a new random start (up to ``max_tries``).
    """
    from scipy.spatial import cKDTree

    n_chains, n_beads = int(n_chains), int(n_beads)
    if n_chains < 1 or n_beads < 2:
        raise ValueError(f"solvent_chains: need n_chains >= 1 and n_beads >= 2, got {n_chains}, {n_beads}")
    if n_chains * n_beads > state.N:
        raise ValueError(f"solvent_chains: {n_chains} x {n_beads} beads but the state has {state.N} particles")
    dim = state.dim
    L = np.asarray(state.box.L, dtype=float)[:dim]
    x = np.mod(state.x[:, :dim], L)
    tree = cKDTree(x, boxsize=L)
    d, _ = tree.query(x, k=2)
    spacing = float(np.min(d[:, 1]))
    pairs = tree.query_pairs(1.05 * spacing, output_type="ndarray")
    neighbours = [[] for _ in range(state.N)]
    for i, j in pairs:
        neighbours[i].append(j)
        neighbours[j].append(i)
    rng = np.random.default_rng(seed)
    used = np.zeros(state.N, bool)
    chains = []
    for c in range(n_chains):
        for _ in range(max_tries):
            free = np.flatnonzero(~used)
            walk = [int(rng.choice(free))]
            taken = {walk[0]}
            while len(walk) < n_beads:
                options = [j for j in neighbours[walk[-1]] if not used[j] and j not in taken]
                if not options:
                    break
                walk.append(int(options[rng.integers(len(options))]))
                taken.add(walk[-1])
            if len(walk) == n_beads:
                break
        else:
            raise ValueError(f"solvent_chains: could not grow chain {c} of {n_beads} beads in {max_tries} tries")
        used[walk] = True
        chains.append(state.id[walk])
    return Chains(np.array(chains, dtype=np.int64))
