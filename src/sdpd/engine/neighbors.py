"""Neighbour search: cell lists and a Verlet half list coloured by x-slabs (docs/model.md).

Design (measured; benchmarks/README.md):

* A cell grid with cells no smaller than the list radius ``r_list = rc + skin`` gives the
  candidates; a *half* list (each unordered pair once) is kept and reused until some particle
  has moved more than ``skin/2`` since the build, so no pair within ``rc`` is ever missed.
* Particles are sorted by cell at every build (the caller permutes the state with the returned
  permutation), which keeps memory access local.
* Determinism with threads: the box is cut into ``n_slab`` x-slabs no thinner than ``r_list``.
  A pair is stored with the particle whose slab is the same as, or just before, its partner's.
  Slab ``s`` therefore only writes to particles of slabs ``s`` and ``s+1``, so all even slabs can
  run concurrently, then all odd slabs: no atomic sums, and a fixed summation order whatever the
  number of threads (the passes hand a phase's slabs to the threads as they come free,
  :mod:`sdpd.engine.slab_queue`).  ``n_slab`` is made even (or 1) so that the colouring closes
  periodically.
* Storage is CSR: ``start`` (N+1, int64) and ``neighbors`` (int32).  The first build counts, then
  fills.  Later builds are one pass over the candidates of each chunk of particles into
  per-particle scratch regions sized from the previous build's longest list, copied to the list;
  a chunk whose regions overflow is counted and filled exactly, so the list never drops a pair.
  Particle i's partners are ``neighbors[start[i] : start[i+1] - 1]`` (one scratch slot per
  particle).  Memory is O(N * neighbours).
* Only half the stencil's candidates are examined: cells are index-ordered, so a contiguous run
  of candidates is cut to the partners that the ownership rule gives to i.
* Rebuild trigger: the list is complete while the two largest displacements since the build sum
  to less than the skin (no pair distance can have shrunk by more).
* Without a list (``store_pairs=False``, the engine's cell-walk passes at skin 0): a build only
  sorts and grids the particles; the passes call the same walk (:func:`sdpd.engine.cell_walk.walk_candidates`)
  per particle, so they see the list's pairs in the list's order.  The walk reads, besides the
  positions, their copy by axis kept in the grid (its vector distance test, :mod:`sdpd.engine.cell_walk`).

Ghost particles (a later MPI decomposition) enter as extra rows with their own global ids; the
pair noise is keyed by global ids, so pairs that straddle a domain draw identical numbers on
both sides.
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

from .cell_walk import (LANES, positions_by_axis, walk_candidates, walk_candidates_fast,  # noqa: F401
                        walk_candidates_general)
from ..physics import FASTMATH

__all__ = ["NeighborList", "brute_force_pairs"]

_pjit = dict(cache=True, parallel=True, fastmath=FASTMATH)

# Cells are r_list / divisions wide; the stencil then reaches `divisions` cells each way.  Two
# divisions (125 cells of (r/2)^3 = 15.6 r^3 of candidates per particle instead of 27 r^3) pay
# when a cell of (r/2)^d holds a few particles (SDPD's resolved kernels); with fewer (DPD, short
# lists) the per-cell overhead dominates and one division is faster (measured: DPD rho = 3,
# r_list = 1: 0.19 vs 0.46 us per particle per build on one thread).
CELL_DIVISIONS = 2
MIN_PER_FINE_CELL = 2.5
_F32_EPS = float(np.finfo(np.float32).eps)


@nb.njit(cache=True, parallel=True)
def _cell_coords(x, L, nc):
    n = x.shape[0]
    c = np.empty((n, 3), np.int32)
    for i in nb.prange(n):
        for a in range(3):
            k = int(x[i, a] / L[a] * nc[a])
            if k >= nc[a]:
                k = nc[a] - 1
            if k < 0:
                k = 0
            c[i, a] = k
    return c


@nb.njit(cache=True, parallel=True)
def _cell_keys(cells, nc):
    """Cell-major key (x, then y, then z) of each particle's cell."""
    n = cells.shape[0]
    keys = np.empty(n, np.int64)
    for i in nb.prange(n):
        keys[i] = (cells[i, 0] * nc[1] + cells[i, 1]) * nc[2] + cells[i, 2]
    return keys


@nb.njit(cache=True)
def _cell_starts(keys, ncell):
    """First particle index of each cell (ncell + 1 entries) for sorted keys; -1 if unsorted."""
    n = keys.shape[0]
    start = np.empty(ncell + 1, np.int64)
    c = 0
    for i in range(n):
        k = keys[i]
        if k < c - 1:
            start[0] = -1
            return start
        while c <= k:
            start[c] = i
            c += 1
    while c <= ncell:
        start[c] = n
        c += 1
    return start


@nb.njit(cache=True)
def _counting_sort_starts(keys, nkeys):
    """(perm, start): the stable order of ``keys`` and the first position of each key in it
    (nkeys + 1 entries, the last = n)."""
    n = keys.shape[0]
    counts = np.zeros(nkeys + 1, np.int64)
    for i in range(n):
        counts[keys[i] + 1] += 1
    for k in range(nkeys):
        counts[k + 1] += counts[k]
    perm = np.empty(n, np.int64)
    pos = counts[:-1].copy()
    for i in range(n):
        k = keys[i]
        perm[pos[k]] = i
        pos[k] += 1
    return perm, counts


@nb.njit(cache=True)
def _counting_sort(keys, nkeys):
    return _counting_sort_starts(keys, nkeys)[0]


@nb.njit(cache=True, parallel=True)
def _order_runs_by_id(perm, start, ids):
    """Sort each run ``perm[start[c] : start[c+1]]`` (one cell's particles) by global id, in
    place (insertion sort: a cell holds a few particles).  With it the order of a build is a
    function of the positions and the ids only, not of the order before it."""
    for c in nb.prange(start.shape[0] - 1):
        lo, hi = start[c], start[c + 1]
        for k in range(lo + 1, hi):
            p = perm[k]
            key = ids[p]
            m = k - 1
            while m >= lo and ids[perm[m]] > key:
                perm[m + 1] = perm[m]
                m -= 1
            perm[m + 1] = p


@nb.njit(cache=True, parallel=True)
def _gather_rows(a, perm):
    out = np.empty_like(a)
    for k in nb.prange(perm.shape[0]):
        p = perm[k]
        for c in range(a.shape[1]):
            out[k, c] = a[p, c]
    return out


@nb.njit(**_pjit)
def _half_list_pass(x, grid, i0, i1, slot, out, count):
    """Write the half neighbour list of particles ``i0 <= i < i1`` of cell-sorted ``x`` in one
    pass over the candidates (:func:`walk_candidates`).

    Particle i writes its partners to ``out[slot[k] : slot[k+1]]`` and its partner count to
    ``count[k]``, k = i - i0; the write position is clamped to the region's last slot, so the
    region must hold ``count[k] + 1`` entries for the list to be complete (the caller checks
    ``count[k] < slot[k+1] - slot[k]`` and retries with larger regions otherwise).  With
    one-slot regions (``slot = arange(i1 - i0 + 1)``) this is a pure counting pass.
    """
    fast = grid[8]
    xs = grid[10]
    xs0 = xs[0]
    xs1 = xs[1]
    xs2 = xs[2]
    for k in nb.prange(i1 - i0):
        i = i0 + k
        base = slot[k]
        last = slot[k + 1] - 1 - base
        if fast:
            count[k] = walk_candidates_fast(x, xs0, xs1, xs2, i, grid, out, base, last)
        else:
            count[k] = walk_candidates_general(x, xs0, xs1, xs2, i, grid, out, base, last)


@nb.njit(cache=True, parallel=True)
def _compact(pad, cap, count, start, out):
    """CSR copy of the padded list: particle i's ``count[i]`` partners go to ``out[start[i]:]``."""
    for i in nb.prange(count.shape[0]):
        b = i * cap
        o = start[i]
        for k in range(count[i]):
            out[o + k] = pad[b + k]


@nb.njit(cache=True, parallel=True)
def _two_largest_displacements2(x, x0, L, invL):
    """The two largest |x_i - x0_i|^2 (minimum image), by chunks: no per-particle temporary."""
    n = x.shape[0]
    nchunk = 64
    best = np.zeros(2 * nchunk)
    for c in nb.prange(nchunk):
        m1 = 0.0
        m2 = 0.0
        for i in range(c * n // nchunk, (c + 1) * n // nchunk):
            s = 0.0
            for a in range(3):
                d = x[i, a] - x0[i, a]
                d -= L[a] * np.rint(d * invL[a])
                s += d * d
            if s > m1:
                m2 = m1
                m1 = s
            elif s > m2:
                m2 = s
        best[2 * c] = m1
        best[2 * c + 1] = m2
    best.sort()
    return best[-1], best[-2]


def _offsets(nc, reach):
    """Distinct neighbour-cell offsets -reach..reach along an axis of nc cells (deduplicated
    when the stencil would wrap onto itself)."""
    if nc >= 2 * reach + 1:
        return list(range(-reach, reach + 1))
    return list(range(nc))


class NeighborList:
    """Verlet half list with slab colouring.

    Parameters
    ----------
    rc : float
        Interaction cut-off [length].
    skin : float
        Extra list radius [length]; the list is rebuilt when a particle has moved more than
        ``skin/2`` since the last build.  Larger skins rebuild less often but hold more pairs.
    store_pairs : bool
        True (default): :meth:`build` writes the CSR half list (``start``, ``neighbors``).
        False: it only sorts the particles into cells and keeps the cell grid (:attr:`grid`),
        for passes that walk the cells themselves (``sdpd.engine``'s cell-walk passes, used
        with skin 0, where a list would be written and read once); ``start`` and
        ``neighbors`` are then built from the build positions when first read.
    """

    def __init__(self, rc: float, skin: float, store_pairs: bool = True):
        if not rc > 0:
            raise ValueError(f"NeighborList: rc must be positive, got {rc!r}")
        if not skin >= 0:
            raise ValueError(f"NeighborList: skin must be >= 0, got {skin!r}")
        self.rc = float(rc)
        self.skin = float(skin)
        self.r_list = self.rc + self.skin
        self.n_builds = 0
        self.x_build = None
        self._x_build64 = None
        self.max_count = None  # longest list of the last build (sizes the next one)
        self._last_length = 0  # length of the last build's list (sizes the next one)
        self.cell_divisions = None  # None: chosen from the density (see divisions())
        self.z_divisions = None  # 3D z-cells of r_list / z_divisions; None: 2 x cell divisions
        self.store_pairs = bool(store_pairs)
        self.grid = None  # the last build's cell grid (walk_candidates), kept if not store_pairs
        self._start = self._neighbors = None

    # ------------------------------------------------------------------ build
    def sort_permutation(self, box, x, ids=None):
        """Cell-major ordering of the particles (x-major, so slabs are contiguous); with ``ids``
        (the global ids) the particles of a cell in id order, else in their present order."""
        self._setup_grid(box, x.shape[0])
        keys = _cell_keys(_cell_coords(x, box.L, self.nc), self.nc)
        perm, start = _counting_sort_starts(keys, int(np.prod(self.nc)))
        if ids is not None:
            _order_runs_by_id(perm, start, ids)
        return perm

    def divisions(self, box, n):
        """Cell divisions of r_list for n particles in ``box``: 2 when a cell of (r_list/2)^d
        holds at least MIN_PER_FINE_CELL particles on average, else 1 (``cell_divisions`` fixes it)."""
        if self.cell_divisions is not None:
            return self.cell_divisions
        per_fine = n / float(np.prod(box.L[: box.dim])) * (self.r_list / CELL_DIVISIONS) ** box.dim
        return CELL_DIVISIONS if per_fine >= MIN_PER_FINE_CELL else 1

    def _setup_grid(self, box, n):
        dim = box.dim
        div = self.divisions(box, n)
        nc = np.ones(3, np.int64)
        for a in range(dim):
            if box.L[a] < 2.0 * self.r_list:
                raise ValueError(
                    f"NeighborList: box edge {box.L[a]:g} along axis {'xyz'[a]} is shorter than "
                    f"2 (rc + skin) = {2 * self.r_list:g}; enlarge the box or reduce rc/skin")
            nc[a] = max(1, int(box.L[a] // (self.r_list / div)))
        # z is walked as contiguous runs of cells, so thinner z-cells cost nothing per column and
        # trim the candidates: (2 dz + 1) / dz r_list of run instead of 3 r_list
        div_z = (self.z_divisions or 2 * div) if dim == 3 else 1
        if dim == 3:
            nc[2] = max(1, int(box.L[2] // (self.r_list / div_z)))
        # x-slabs no thinner than r_list, an even count (or 1), each of the same number of cells
        # so that the two colour phases are balanced between threads
        # A multiple of 4 when possible, so that each phase splits evenly over 1, 2 or 4 threads.
        # (The slab count must not depend on the thread count: it fixes the summation order.)
        ns = max(1, int(box.L[0] // self.r_list))
        if ns >= 8:
            ns -= ns % 4
        elif ns % 2 and ns > 1:
            ns -= 1
        if ns > 1:
            nc[0] = ns * max(1, int((box.L[0] / ns) // (self.r_list / div)))
        self.nc = nc
        self.n_slab = ns
        self._cells_per_slab = int(nc[0]) // ns
        # x and y stencils as offset lists; z is walked as contiguous runs of cells (reach_z)
        offs = np.zeros((2, 2 * div + 1), np.int64)
        noffs = np.zeros(2, np.int64)
        for a in range(2):
            o = _offsets(int(nc[a]), div)
            noffs[a] = len(o)
            offs[a, : len(o)] = o
        self._offs, self._noffs = offs, noffs
        self._reach_z = div_z if dim == 3 else 0
        if self.n_slab == 1:
            phases = [[0]]
        else:
            phases = [list(range(0, self.n_slab, 2)), list(range(1, self.n_slab, 2))]
        self.phase_slabs = np.array([s for p in phases for s in p], np.int64)
        self.phase_ptr = np.cumsum([0] + [len(p) for p in phases]).astype(np.int64)

    def build(self, box, x):
        """Build the list for cell-sorted positions ``x`` (apply :meth:`sort_permutation` first)."""
        self._release()
        self._setup_grid(box, x.shape[0])
        nc = self.nc
        cells = _cell_coords(x, box.L, nc)
        cell_start = _cell_starts(_cell_keys(cells, nc), int(np.prod(nc)))
        if cell_start.shape[0] > 1 and cell_start[0] < 0:
            raise RuntimeError("NeighborList.build: positions are not cell-sorted")
        self._finish_build(box, x, cells, cell_start, positions_by_axis(x))

    def sort_and_build(self, box, x, ids=None):
        """Sort and build in one: returns ``perm``, the cell-major order of ``x``, and builds for
        ``x[perm]``, which the caller must then make the positions (``State.permute(perm)``).

        The same result as ``perm = sort_permutation(box, x, ids)``, permuting, then ``build``,
        with the cells computed once (the counting sort's offsets are the cell starts).  With
        ``ids`` the order is canonical, (cell, global id): any subset of the particles that is
        sorted so keeps their relative order, which a domain of an MPI decomposition needs to
        sum each particle's pairs in the serial order."""
        self._release()
        self._setup_grid(box, x.shape[0])
        nc = self.nc
        cells = _cell_coords(x, box.L, nc)
        perm, cell_start = _counting_sort_starts(_cell_keys(cells, nc), int(np.prod(nc)))
        if ids is not None:
            _order_runs_by_id(perm, cell_start, ids)
        cells = _gather_rows(cells, perm)  # (the unsorted cells are released here)
        self._finish_build(box, None, cells, cell_start, positions_by_axis(x, perm))
        return perm

    def _release(self):
        self.start = self.neighbors = None  # release the old list before allocating the new one
        self.grid = None
        self._x_build64 = None

    def _finish_build(self, box, x, cells, cell_start, xs):
        """The grid, slabs and build positions from the sorted cells; then the list if stored.
        ``x``: the sorted positions, or None (then taken from ``xs``)."""
        nc = self.nc
        slab_bounds = np.arange(self.n_slab + 1) * self._cells_per_slab
        self.slab_start = np.searchsorted(cells[:, 0], slab_bounds).astype(np.int64)
        # a relative margin of 1e-12 keeps pairs at r ~ r_list whose distance the force pass,
        # computing the minimum image in another order, may round to below rc (skin = 0)
        r2 = self.r_list ** 2 * (1.0 + 1e-12)
        # the common case compiles without per-pair minimum images (walk_candidates)
        fast = bool(nc[0] >= 5 and nc[1] >= 5 and nc[2] >= 2 * self._reach_z + 1)
        self.grid = (box.L.astype(np.float64), nc.astype(np.int64), cell_start, cells, self._offs,
                     self._noffs, self.n_slab >= 3, int(self._reach_z), fast, r2, xs)
        self._threshold = max(self.skin - 8.0 * _F32_EPS * float(box.L.max()), 0.0)
        self.n_builds += 1
        # the exact build positions (24 B/particle): a checkpoint stores them so that a restart
        # rebuilds the identical list, and so the identical summation order (sdpd.io.checkpoint).
        # Kept with a stored list; without one they are read from the grid's copy by axis.
        if self.store_pairs:
            self._x_build64 = x.copy() if x is not None else self.x_build64
        if self._threshold > 0.0:
            # float32 copy (12 B/particle) for the rebuild test: its rounding, at most
            # _F32_EPS * L per axis, is taken off the rebuild threshold, so a rebuild is never
            # late.  (None with no threshold: then every call rebuilds.)
            self.x_build = (x if x is not None else self.x_build64).astype(np.float32)
        else:
            self.x_build = None
        if self.store_pairs:
            self._write_pairs()

    @property
    def x_build64(self):
        """The positions of the last build, (N, 3) float64 (from the grid's copy by axis when no
        list is stored)."""
        if self._x_build64 is None and self.grid is not None:
            xs = self.grid[10]
            return np.ascontiguousarray(xs[:, : xs.shape[1] - LANES].T)
        return self._x_build64

    @x_build64.setter
    def x_build64(self, value):
        self._x_build64 = value

    def _write_pairs(self):
        """The CSR half list of the last build's positions and grid."""
        x = self.x_build64
        self._start, self._neighbors = self._chunked_pass(x, self.grid)
        if self.store_pairs:
            self.grid = None  # (the cell coordinates: 12 B/particle not kept)

    @property
    def start(self):
        """CSR row starts (N + 1, int64) of the half list (built on first read if not store_pairs)."""
        if self._start is None and self.grid is not None:
            self._write_pairs()
        return self._start

    @start.setter
    def start(self, value):
        self._start = value

    @property
    def neighbors(self):
        """Partner indices (int32) of the half list: particle i's are
        ``neighbors[start[i] : start[i+1] - 1]``."""
        if self._neighbors is None and self.grid is not None:
            self._write_pairs()
        return self._neighbors

    @neighbors.setter
    def neighbors(self, value):
        self._neighbors = value

    @property
    def has_pairs(self) -> bool:
        """True while the CSR half list exists (always after a build with ``store_pairs``)."""
        return self._start is not None

    def drop_pairs(self):
        """Release a list that was built on first read (``store_pairs`` False); the grid stays,
        and ``start``/``neighbors`` build it again when next read.  No effect on a stored list."""
        if not self.store_pairs:
            self._start = self._neighbors = None

    def walk_capacity(self):
        """Slots that bound any particle's half-stencil candidates: the particles of three
        consecutive slabs (a particle's stencil spans its slab and the two beside it)."""
        c = np.diff(self.slab_start)
        if c.shape[0] <= 3:
            return int(self.slab_start[-1]) + 1
        return int((c + np.roll(c, 1) + np.roll(c, -1)).max()) + 1

    def _chunked_pass(self, x, grid):
        """(start, nbr): the CSR half list, particle i's partners nbr[start[i] : start[i+1] - 1]
        (the last slot of each row is scratch, set to i).

        The first build counts, then fills (two passes, exact sizes).  Later builds take the
        particles in chunks of consecutive indices (PAD_CHUNKS of them, at least PAD_MIN_CHUNK
        particles each); each chunk is one pass into per-particle regions of ``cap`` slots (from
        the last build's longest list), then copied to the list, which is allocated from the
        last build's length and grows as needed: the scratch regions cost N cap / PAD_CHUNKS
        slots, not N cap.  A chunk whose region overflows (count >= cap) is
        counted and filled exactly instead: never a lost pair."""
        n = x.shape[0]
        args = (x, grid)
        count = np.empty(n, np.int64)
        start = np.zeros(n + 1, np.int64)
        first = self.max_count is None  # one chunk, counted then filled: no size to guess
        cap = 0 if first else self._capacity_guess()
        chunk = max(1, n) if first else max(self.PAD_MIN_CHUNK, -(-n // self.PAD_CHUNKS))
        pad = np.empty(min(n, chunk) * cap, np.int32)
        nbr = np.empty(0 if first else int(1.05 * self._last_length) + 64, np.int32)
        for i0 in range(0, n, chunk):
            i1 = min(n, i0 + chunk)
            m = i1 - i0
            c = count[i0:i1]
            exact = first
            if not first:
                _half_list_pass(*args, i0, i1, np.arange(m + 1, dtype=np.int64) * cap, pad, c)
                exact = int(c.max()) >= cap
            if exact:  # count (one-slot regions), then fill exactly below
                _half_list_pass(*args, i0, i1, np.arange(m + 1, dtype=np.int64), np.empty(m, np.int32), c)
            np.cumsum(c + 1, out=start[i0 + 1:i1 + 1])
            start[i0 + 1:i1 + 1] += start[i0]
            end = int(start[i1])
            if end > nbr.shape[0]:
                grown = np.empty(max(end, int(1.5 * nbr.shape[0])), np.int32)
                grown[: start[i0]] = nbr[: start[i0]]
                nbr = grown
            if exact:
                _half_list_pass(*args, i0, i1, start[i0:i1 + 1], nbr, c)
            else:
                _compact(pad, cap, c, start[i0:i1], nbr)
        del pad
        total = int(start[-1])
        # each row's scratch slot holds the row's own index: every entry is a valid particle
        # index (the slot is never read as a partner; it would otherwise hold stale memory)
        nbr[start[1:] - 1] = np.arange(n, dtype=np.int32)
        self.max_count = int(count.max()) if n else 0
        self._last_length = total
        if nbr.shape[0] > total + total // 8 + 64:
            nbr = nbr[:total].copy()  # do not hold more than ~12% unused
        return start, nbr[:total]  # a view of exactly the list (len(nbr) == start[-1])

    #: the build's scratch regions are split over this many chunks of particles (their memory is
    #: N cap / PAD_CHUNKS slots), each of at least PAD_MIN_CHUNK particles
    PAD_CHUNKS = 16
    PAD_MIN_CHUNK = 1024

    def _capacity_guess(self):
        """Slots per particle for the one-pass build: 1.25 x the last build's longest list + 8
        (an overflow only costs a recount of that chunk)."""
        return int(1.25 * self.max_count) + 8

    def two_largest_displacements(self, box, x, rows=None):
        """(m1, m2): the two largest squared displacements of ``x`` since the build, rows as
        at the build, over ``rows`` only if given (a domain's own particles); (inf, inf) when
        there is no build to compare with (then rebuild)."""
        if self.x_build is None or self.x_build.shape != x.shape or self._threshold == 0.0:
            return math.inf, math.inf
        x0 = self.x_build
        if rows is not None:
            x, x0 = x[rows], x0[rows]
        if x.shape[0] == 0:
            return 0.0, 0.0
        m1, m2 = _two_largest_displacements2(x, x0, box.L, 1.0 / box.L)
        return float(m1), float(m2)

    def rebuild_due(self, m1, m2) -> bool:
        """The rebuild rule on the two largest squared displacements (see :meth:`needs_rebuild`)."""
        return math.sqrt(m1) + math.sqrt(m2) > self._threshold

    def rebuild_measure(self, box, x, image, rows) -> tuple:
        """What one domain contributes to a rebuild decision taken over several domains
        (:mod:`sdpd.parallel`): the two largest squared displacements of its own ``rows`` since
        the build.  ``image`` is not used here (the sheared list's crossings are)."""
        return self.two_largest_displacements(box, x, rows)

    def rebuild_due_over(self, measures, box) -> bool:
        """:meth:`needs_rebuild` over the whole system from every domain's
        :meth:`rebuild_measure`: the two largest displacements of all of them."""
        top = sorted((float(m) for pair in measures for m in pair[:2]), reverse=True)[:2]
        top += [0.0] * (2 - len(top))
        return self.rebuild_due(*top)

    def needs_rebuild(self, box, x) -> bool:
        """True when a pair may have come within rc that is not listed.

        A pair's distance has changed by at most |dx_i| + |dx_j| since the build, which is at
        most the sum of the two largest displacements; the list is complete while that sum is
        below the skin (a weaker, still exact, trigger than "someone moved skin/2").
        """
        if self.x_build is None or self.x_build.shape != x.shape or self._threshold == 0.0:
            return True  # (no skin: every step)
        m1, m2 = _two_largest_displacements2(x, self.x_build, box.L, 1.0 / box.L)
        return np.sqrt(m1) + np.sqrt(m2) > self._threshold

    @property
    def n_pairs(self) -> int:
        return int(self.neighbors.shape[0] - (self.start.shape[0] - 1))

    def counts(self):
        """Number of listed partners of each particle."""
        return np.diff(self.start) - 1

    def pairs(self):
        """(i, j) index arrays of all listed pairs (within r_list), for tests and analysis."""
        c = self.counts()
        i = np.repeat(np.arange(c.shape[0]), c)
        keep = np.ones(self.neighbors.shape[0], bool)
        keep[self.start[1:] - 1] = False
        return i, self.neighbors[keep].astype(np.int64)

    def nbytes(self) -> int:
        """Bytes held: the list (if written), the build positions and the kept cell grid."""
        held = [self._start, self._neighbors, self.x_build, self._x_build64]
        held += [] if self.grid is None else [self.grid[2], self.grid[3], self.grid[10]]
        return int(sum(a.nbytes for a in held if a is not None))


def brute_force_pairs(box, x, rc):
    """All pairs i < j with minimum-image distance < rc, by O(N^2) search (tests only)."""
    n = x.shape[0]
    ii, jj = np.triu_indices(n, 1)
    d = box.minimum_image(x[ii] - x[jj])
    m = (d * d).sum(1) < rc * rc
    return ii[m], jj[m]
