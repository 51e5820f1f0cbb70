"""Ghost particles and migration between the domains of an MPI decomposition (docs/mpi.md).

A rank's state holds its own particles and, as extra rows, ghosts: copies of the particles of
other domains within the halo h = rc + skin of its domain.  Between list builds the rows stay
the same; at each step the owners send their ghosts' positions, velocities and every floating
point field (and the predicted velocities v~ of lambda != 1/2), and, between the density pass
and the force pass, their densities.  With every ghost's density its owner's, every pair force a
rank computes is the serial one; the forces on ghosts are not sent back (each rank computes the
pairs of its own particles, a pair that straddles two domains on both).

A list build is global: every rank rebuilds when the two largest displacements of all particles
since the last build sum to more than the skin (the serial rule on the same numbers; under a
Lees-Edwards boundary the sheared list's rule: a crossing of the sheared boundary anywhere, or
twice the largest displacement plus the change of the image offset).  Then the
particles that left a domain migrate to their new owners with every per-particle array, the
ghosts are chosen afresh, and the engine sorts the rows by (cell, global id) on the grid of the
whole box: each rank's rows are in the serial order, and its own particles' pair sums are added
in the serial order, bit for bit.
"""
from __future__ import annotations

import time

import numpy as np

from ..boundaries.base import DriftHook
from ..errors import SimulationError
from ..topology import Topology

__all__ = ["GhostExchange", "STATE_ARRAYS"]

STATE_ARRAYS = ("x", "v", "image", "mass", "id", "type")
_TAG_MIGRATE, _TAG_GHOSTS, _TAG_FORWARD, _TAG_DENSITY = 11, 12, 13, 14


def _take(arrays, rows):
    return {k: a[rows] for k, a in arrays.items()}


def _concat(parts, like):
    return {k: np.concatenate([p[k] for p in parts]) if parts else like[k][:0] for k in like}


class GhostExchange(DriftHook):
    """The ghost rows of one rank's state, and their exchange with the other ranks.

    Parameters
    ----------
    comm : mpi4py.MPI.Comm
    domains : sdpd.parallel.grid.DomainGrid
    halo : float
        Ghosts are the particles within this distance of the domain [length] (rc + skin).
    """

    def __init__(self, comm, domains, halo):
        self.comm = comm
        self.rank = comm.Get_rank()
        self.domains = domains
        self.halo = float(halo)
        self.peers = domains.halo_peers(self.rank, self.halo)
        self.owned_ids = np.empty(0, np.int64)
        self.send_ids = {r: np.empty(0, np.int64) for r in self.peers}
        self.recv_ids = {r: np.empty(0, np.int64) for r in self.peers}
        self._rows_of_build = None  # the list build the row maps below belong to
        self.owned_rows = self.send_rows = self.recv_rows = None
        self.builds = 0
        self.topology = None  # the whole system's bonds and angles (None: no bonded topology)
        # wall seconds of this rank in each part of the exchange (waiting for peers included)
        self.seconds = {"rule": 0.0, "forward": 0.0, "density": 0.0, "rebuild": 0.0}
        self.engine = None
        self._state = None

    # ------------------------------------------------------------------ set-up
    def attach(self, engine, n_global, state):
        """Before the local simulation's first force evaluation: the cell grid of the whole box
        (the divisions the serial run would choose for ``n_global`` particles) and the density
        exchange between the passes.  ``state``: the local state (its rows change, the object
        stays)."""
        self.engine = engine
        self._state = state
        box = state.box
        nl = engine.nlist
        nl.cell_divisions = nl.divisions(box, n_global)
        engine.density_exchange = self.exchange_density

    def initial_rows(self, arrays, positions=None):
        """The local rows (own particles, then ghosts grouped by owner) from the arrays of the
        whole system, which every rank holds at the start.  ``positions``: where the domains
        are decided (default ``arrays["x"]``; a restart: the positions of the last list build,
        where the saved run decided them)."""
        x = arrays["x"] if positions is None else positions
        owner = self.domains.owner(x)
        mine = owner == self.rank
        parts = [_take(arrays, mine)]
        self.owned_ids = arrays["id"][mine].copy()
        for r in self.peers:
            sel = (owner == r) & self.domains.in_halo(x, self.rank, self.halo)
            self.recv_ids[r] = arrays["id"][sel].copy()
            self.send_ids[r] = arrays["id"][mine & self.domains.in_halo(x, r, self.halo)].copy()
            parts.append(_take(arrays, sel))
        self._rows_of_build = None
        return _concat(parts, arrays)

    def local_topology(self, ids, step=None):
        """The entries of the whole system's topology (every group) whose particles are all among
        the local rows ``ids``, in the global order (so each owned particle receives its bonded
        forces in the serial order).  An entry with an owned particle and a particle beyond the
        halo raises SimulationError: such a bond or angle is longer than rc + skin."""
        topo = Topology()
        if self.topology is None:
            return topo
        present = np.sort(ids)
        for group in self.topology.groups():
            members = self.topology.ids(group)
            if members.shape[0] == 0:
                continue
            inside = np.isin(members, present)
            full = inside.all(axis=1)
            broken = ~full & np.isin(members, self.owned_ids).any(axis=1)
            if broken.any():
                entry = members[np.argmax(broken)].tolist()
                at = "" if step is None else f" at step {step}"
                raise SimulationError(f"{group} {entry}{at}: a particle of rank {self.rank} is bonded to one "
                                      f"beyond its halo rc + skin = {self.halo:g}; bonds and angles must be "
                                      f"shorter than the halo under MPI")
            topo.set(group, members[full], types=self.topology.types(group)[full],
                     type_names=self.topology.type_names(group))
        return topo

    # ------------------------------------------------------------------ row maps
    def _rows(self, state):
        """Row indices of the own particles, and of the particles each peer exchanges, in the
        current order (recomputed after each list build, which re-sorts the rows)."""
        nb = self.engine.nlist.n_builds
        if self._rows_of_build != nb or self.owned_rows is None or self.owned_rows.shape[0] != self.owned_ids.shape[0]:
            self.owned_rows = state.rows_of(self.owned_ids)
            self.send_rows = {r: state.rows_of(self.send_ids[r]) for r in self.peers}
            self.recv_rows = {r: state.rows_of(self.recv_ids[r]) for r in self.peers}
            self._rows_of_build = nb
        return self.owned_rows

    # ------------------------------------------------------------------ the step
    def after_drift(self, sim):
        """The global rebuild rule; then migration and fresh ghosts, or the ghosts' new positions,
        velocities and fields from their owners."""
        st, nl = sim.state, sim.engine.nlist
        t0 = time.perf_counter()
        rows = self._rows(st)
        due = nl.rebuild_due_over(self.comm.allgather(nl.rebuild_measure(st.box, st.x, st.image, rows)), st.box)
        t1 = time.perf_counter()
        self.seconds["rule"] += t1 - t0
        if due:
            self.rebuild(sim)
            self.seconds["rebuild"] += time.perf_counter() - t1
        else:
            self.forward(sim)
            self.seconds["forward"] += time.perf_counter() - t1

    def _per_particle(self, sim):
        st = sim.state
        arrays = {k: getattr(st, k) for k in STATE_ARRAYS}
        arrays.update({f"extra/{k}": a for k, a in st.extra.items()})
        if sim.predicted_velocities is not None:
            arrays["vt"] = sim.predicted_velocities
        return arrays

    def _swap(self, sends, tag):
        """Send ``sends[r]`` (a picklable object) to each peer r; the objects the peers sent,
        in peer order."""
        comm = self.comm
        reqs = [comm.isend(sends[r], dest=r, tag=tag) for r in self.peers]
        got = [comm.recv(source=r, tag=tag) for r in self.peers]
        for q in reqs:
            q.wait()
        return got

    def rebuild(self, sim):
        """Migrate the particles that left the domain, choose the ghosts afresh and hand the new
        rows to the simulation (its list is rebuilt at this step's force evaluation)."""
        st = sim.state
        dom = self.domains
        arrays = _take(self._per_particle(sim), self._rows(st))
        owner = dom.owner(arrays["x"])
        stray = np.setdiff1d(np.unique(owner), [self.rank] + self.peers)
        if stray.size:
            bad = arrays["id"][np.isin(owner, stray)][:5]
            raise RuntimeError(f"step {sim.step}: particles {bad.tolist()} moved from the domain of rank "
                               f"{self.rank} past the halo of its neighbours (a particle faster than "
                               f"(rc + skin) per list build)")
        got = self._swap({r: _take(arrays, owner == r) for r in self.peers}, _TAG_MIGRATE)
        own = _concat([_take(arrays, owner == self.rank)] + got, arrays)
        self.owned_ids = own["id"].copy()
        sends = {}
        for r in self.peers:
            sel = dom.in_halo(own["x"], r, self.halo)
            sends[r] = _take(own, sel)
            self.send_ids[r] = own["id"][sel].copy()
        got = self._swap(sends, _TAG_GHOSTS)
        for r, g in zip(self.peers, got):
            self.recv_ids[r] = g["id"].copy()
        local = _concat([own] + got, own)
        vt = local.pop("vt", None)
        topo = self.local_topology(local["id"], sim.step) if self.topology is not None else None
        sim.replace_particles({k: local[k] for k in STATE_ARRAYS},
                              {k[6:]: a for k, a in local.items() if k.startswith("extra/")}, vt, topo)
        self.owned_rows = None
        self.builds += 1

    def _float_columns(self, sim):
        """The per-particle float arrays the ghosts take from their owners at every step, as
        (array, columns) pairs."""
        st = sim.state
        cols = [st.x, st.v]
        if sim.engine.lees_edwards is not None:
            # the periodic images too: their y column is the sheared list's rebuild reference
            # (exact in float64), and a ghost's own drift may wrap it otherwise than its owner's
            cols.append(st.image)
        cols += [a for _, a in sorted(st.extra.items()) if a.dtype.kind == "f"]
        if sim.predicted_velocities is not None:
            cols.append(sim.predicted_velocities)
        return [(a, 1 if a.ndim == 1 else int(np.prod(a.shape[1:]))) for a in cols]

    def forward(self, sim):
        """The ghosts' positions, velocities, float fields (and v~; under shear the periodic
        images) from their owners."""
        self._rows(sim.state)
        cols = self._float_columns(sim)
        width = sum(c for _, c in cols)
        comm = self.comm
        bufs, reqs = {}, []
        for r in self.peers:
            n = self.recv_rows[r].shape[0]
            bufs[r] = np.empty((n, width))
            if n:
                reqs.append(comm.Irecv(bufs[r], source=r, tag=_TAG_FORWARD))
        sends = []
        for r in self.peers:
            rows = self.send_rows[r]
            if not rows.shape[0]:
                continue
            out = np.empty((rows.shape[0], width))
            c0 = 0
            for a, c in cols:
                out[:, c0:c0 + c] = a[rows].reshape(rows.shape[0], c)
                c0 += c
            sends.append(out)
            reqs.append(comm.Isend(out, dest=r, tag=_TAG_FORWARD))
        _waitall(reqs)
        for r in self.peers:
            rows = self.recv_rows[r]
            if not rows.shape[0]:
                continue
            c0 = 0
            for a, c in cols:
                a[rows] = bufs[r][:, c0:c0 + c].reshape((rows.shape[0],) + a.shape[1:])
                c0 += c

    def exchange_density(self, d):
        """Between the passes: each ghost's density d_i [1/length^D] from its owner."""
        t0 = time.perf_counter()
        comm = self.comm
        st = self._state
        self._rows(st)
        bufs, reqs, sends = {}, [], []
        for r in self.peers:
            n = self.recv_rows[r].shape[0]
            bufs[r] = np.empty(n)
            if n:
                reqs.append(comm.Irecv(bufs[r], source=r, tag=_TAG_DENSITY))
        for r in self.peers:
            rows = self.send_rows[r]
            if rows.shape[0]:
                out = np.ascontiguousarray(d[rows])
                sends.append(out)
                reqs.append(comm.Isend(out, dest=r, tag=_TAG_DENSITY))
        _waitall(reqs)
        for r in self.peers:
            if self.recv_rows[r].shape[0]:
                d[self.recv_rows[r]] = bufs[r]
        self.seconds["density"] += time.perf_counter() - t0


def _waitall(reqs):
    if reqs:
        from mpi4py import MPI
        MPI.Request.Waitall(reqs)
