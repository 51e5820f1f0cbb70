"""Lees-Edwards sheared periodic boundaries (Lees & Edwards 1972; docs/walls-and-flows.md).

The box is periodic in every direction, but the images across the y boundary move: the image
above the box is shifted in x by

    delta(t) = gamma-dot L_y t   (mod L_x, kept in [-L_x/2, L_x/2))

and its particles' x velocities by gamma-dot L_y.  The steady flow is simple shear
u_x = gamma-dot (y - y0) with no walls.  Everything that uses a pair separation or a relative
velocity goes through the shifted images: the density sum and the force pass (both generated
from the one template, :func:`sdpd.engine.templates.specialise_lees_edwards`), hence the
pressure, the friction, the pair noise (keyed by ids, so unchanged) and the virial stress.

Pieces:

* :class:`LeesEdwards` -- the shear rate and the offset; given to
  :class:`~sdpd.simulation.Simulation` (``lees_edwards=``), it is a drift hook that wraps a
  particle crossing y: crossing the top, y -= L_y, x -= delta, v_x -= gamma-dot L_y (and the
  reverse at the bottom).  At shear rate 0 it is inert and the periodic code runs unchanged
  (so the trajectory is the periodic one bit for bit).
* :class:`LeesEdwardsNeighborList` -- the half list with the x stencil of the rows across the
  y boundary shifted by delta.  It is exact (every pair within rc + skin, by the same minimum
  image as the passes) and is rebuilt when a particle crossed the y boundary, or when
  ``2 max|dx_i| + |delta - delta_build|`` exceeds the skin.  Its slab colouring is along y (pairs
  across the sheared boundary join arbitrary x positions, but only the first and the last y
  slab), so the pair passes run thread-parallel with a summation order, hence results, that do
  not depend on the number of threads.
* :func:`shear_velocities`, :func:`peculiar_velocities`, :func:`shear_stress` -- set-up and
  measurement helpers: sigma_xy = -P_xy, with the kinetic part taken from the velocities
  relative to the imposed profile.
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..engine.neighbors import NeighborList, _F32_EPS
from .base import DriftHook

__all__ = ["LeesEdwards", "LeesEdwardsNeighborList", "shear_velocities", "peculiar_velocities",
           "shear_stress"]


class LeesEdwards(DriftHook):
    """Sheared y boundary with shear rate gamma-dot [1/time] (flow along x, gradient along y).

    Parameters
    ----------
    shear_rate : float
        gamma-dot = du_x/dy of the imposed shear [1/time]; finite.
    active : bool, optional
        Use the Lees-Edwards passes and list; default: ``shear_rate != 0``.  Forcing it on at
        shear rate 0 runs the sheared code with delta = 0 (for tests).
    """

    def __init__(self, shear_rate: float, active=None):
        g = float(shear_rate)
        if not math.isfinite(g):
            raise ValueError(f"LeesEdwards: shear_rate must be finite, got {shear_rate!r}")
        self.shear_rate = g
        self.active = (g != 0.0) if active is None else bool(active)
        self.time = 0.0
        self.crossings = 0  # particles wrapped across the sheared boundary so far
        self._img_y = None

    def set_time(self, t: float):
        self.time = float(t)

    def offset(self, box) -> float:
        """delta(t) = gamma-dot L_y t reduced to [-L_x/2, L_x/2) [length]."""
        Lx, Ly = box.L[0], box.L[1]
        d = math.fmod(self.shear_rate * Ly * self.time, Lx)
        if d >= 0.5 * Lx:
            d -= Lx
        elif d < -0.5 * Lx:
            d += Lx
        return d

    def velocity_jump(self, box) -> float:
        """gamma-dot L_y: the x velocity of the image above relative to the box [length/time]."""
        return self.shear_rate * box.L[1]

    def pass_vector(self, box) -> np.ndarray:
        """(L_x, L_y, L_z, delta, gamma-dot L_y) for the generated passes."""
        return np.array([box.L[0], box.L[1], box.L[2], self.offset(box), self.velocity_jump(box)])

    def neighbor_list(self, rc, skin):
        """The neighbour list of the pair engine under this boundary [length]."""
        return LeesEdwardsNeighborList(rc, skin, self)

    # drift hook (Simulation.drift_hooks) ---------------------------------------------
    def before_drift(self, sim):
        self._img_y = sim.state.image[:, 1].copy()

    def after_drift(self, sim):
        """Shift the particles that crossed y during the drift (time already advanced)."""
        self.set_time(sim.time)
        st = sim.state
        if self._img_y is None or self._img_y.shape[0] != st.N:
            return
        k = st.image[:, 1] - self._img_y
        moved = np.nonzero(k)[0]
        if moved.size == 0:
            return
        self.crossings += int(np.abs(k[moved][self.counted_mask(moved)]).sum())
        box = st.box
        kk = k[moved].astype(np.float64)
        x = st.x[moved, 0] - kk * self.offset(box)
        sx = np.floor(x / box.L[0])
        x -= sx * box.L[0]
        # exact at the edges: x - floor(x/L) L can round to L or to just below 0
        hi = x >= box.L[0]
        x = np.where(hi, x - box.L[0], x)
        lo = x < 0.0
        x = np.where(lo, x + box.L[0], x)
        sx += hi.astype(np.float64) - lo.astype(np.float64)
        st.x[moved, 0] = x
        st.image[moved, 0] += sx.astype(np.int32)
        dv = kk * self.velocity_jump(box)
        st.v[moved, 0] -= dv
        if sim.predicted_velocities is not None:
            sim.predicted_velocities[moved, 0] -= dv

    def event_counts(self) -> dict:
        return {"crossings": int(self.crossings)}

    def set_event_counts(self, counts: dict) -> None:
        self.crossings = int(counts["crossings"])

    def to_dict(self):
        return {"type": "lees_edwards", "shear_rate": self.shear_rate}

    def __repr__(self):
        return f"LeesEdwards(shear_rate={self.shear_rate})"


# ----------------------------------------------------------------------------- neighbour list
@nb.njit(cache=True, parallel=True)
def _le_list_pass(x, L, shift, nc, cell_start, cell_of, wrap_rule, r2max, start, out, fill):
    """Count (fill=False) or write (fill=True) the Lees-Edwards half list; x is sorted y-major
    (cell index (c_y n_x + c_x) n_z + c_z), so the y slabs are contiguous index ranges.

    Ownership (slab colouring along y, as the periodic list does along x): a pair belongs to the
    lower index, except across the sheared y boundary when ``wrap_rule`` (n_slab >= 3), where it
    belongs to the higher one (slab n_slab - 1 precedes slab 0).  Cells are >= r_list wide, so
    the y stencil is +-1 row; for a row seen through the image above (below) the x range is
    computed from the position shifted by -delta (+delta).  With fewer than 3 rows every row is
    reached both directly and through the boundary, so its whole x range is scanned.  Each
    particle writes only its own slots: the result does not depend on the thread count."""
    n = x.shape[0]
    L0, L1, L2 = L[0], L[1], L[2]
    h0, h1, h2 = 0.5 * L0, 0.5 * L1, 0.5 * L2
    nc0, nc1, nc2 = nc[0], nc[1], nc[2]
    w0 = L0 / nc0
    r = math.sqrt(r2max)
    ny = 3 if nc1 >= 3 else nc1
    nz = 3 if nc2 >= 3 else nc2
    for i in nb.prange(n):
        cy = cell_of[i, 1]
        cz = cell_of[i, 2]
        xi0 = x[i, 0]
        xi1 = x[i, 1]
        xi2 = x[i, 2]
        cnt = 0
        pos = start[i] if fill else 0
        for b in range(ny):
            raw = cy + b - 1 if nc1 >= 3 else b
            ccy = raw % nc1
            if nc1 >= 3 and raw >= nc1:
                xs = xi0 - shift  # partners below, seen through the image above
            elif nc1 >= 3 and raw < 0:
                xs = xi0 + shift
            else:
                xs = xi0
            lo = int(math.floor((xs - r) / w0))
            hi = int(math.floor((xs + r) / w0))
            if hi - lo + 1 >= nc0 or nc1 < 3:
                lo = 0
                hi = nc0 - 1
            for a in range(lo, hi + 1):
                ccx = a % nc0
                for c in range(nz):
                    ccz = (cz + c - 1) % nc2 if nc2 >= 3 else c
                    cell = (ccy * nc0 + ccx) * nc2 + ccz
                    for j in range(cell_start[cell], cell_start[cell + 1]):
                        if j == i:
                            continue
                        d1 = xi1 - x[j, 1]
                        sy = (1.0 if d1 > h1 else 0.0) - (1.0 if d1 < -h1 else 0.0)
                        d1 -= sy * L1
                        d0 = xi0 - x[j, 0] - sy * shift
                        d0 -= (L0 if d0 > h0 else 0.0) - (L0 if d0 < -h0 else 0.0)
                        d2 = xi2 - x[j, 2]
                        d2 -= (L2 if d2 > h2 else 0.0) - (L2 if d2 < -h2 else 0.0)
                        own = (j > i) != (sy != 0.0 and wrap_rule)
                        if own and d0 * d0 + d1 * d1 + d2 * d2 < r2max:
                            if fill:
                                out[pos] = j
                                pos += 1
                            else:
                                cnt += 1
        if not fill:
            out[i] = cnt


@nb.njit(cache=True, parallel=True)
def _max_disp2(x, x0, L):
    """max_i |x_i - x0_i|^2 (minimum image), by chunks (a maximum: independent of the order)."""
    n = x.shape[0]
    nchunk = 64
    best = np.zeros(nchunk)
    for c in nb.prange(nchunk):
        m = 0.0
        for i in range(c * n // nchunk, (c + 1) * n // nchunk):
            s = 0.0
            for a in range(3):
                d = x[i, a] - x0[i, a]
                d -= L[a] * np.rint(d / L[a])
                s += d * d
            m = max(m, s)
        best[c] = m
    return best.max()


def _slab_count(n_rows: int) -> int:
    """Number of y slabs for ``n_rows`` cell rows >= r_list: even (or 1), a multiple of 4 from 8
    on (each colour phase then splits evenly over 1, 2 or 4 threads); it depends on the box only,
    never on the thread count, since it fixes the summation order."""
    ns = max(1, int(n_rows))
    if ns >= 8:
        ns -= ns % 4
    elif ns % 2 and ns > 1:
        ns -= 1
    return ns


class LeesEdwardsNeighborList(NeighborList):
    """Verlet half list across a sheared y boundary (see the module docstring).

    Slab colouring along y: the box is cut into ``n_slab`` y slabs no thinner than rc + skin (an
    even number, or 1).  Particles are sorted y-major, a pair is stored with the particle whose
    slab is the same as, or just before, its partner's (across the sheared boundary slab
    n_slab - 1 precedes slab 0), so slab s writes only to slabs s and s + 1: the generated passes
    run all even slabs concurrently, then all odd ones, with a summation order fixed whatever the
    number of threads.  Pairs across the sheared boundary only join the first and the last slab,
    whatever their x offset, which is why the slabs are cut along y.

    Needs at least 3 cells of width rc + skin along x and y (L_x, L_y >= 3 (rc + skin)).
    """

    def __init__(self, rc: float, skin: float, lees_edwards: LeesEdwards):
        super().__init__(rc, skin)
        self.le = lees_edwards
        self._shift_build = 0.0
        self._img_y_build = None

    def _grid(self, box, x):
        nc = np.ones(3, np.int64)
        for a in range(box.dim):
            nc[a] = max(1, int(box.L[a] // self.r_list))
        ns = _slab_count(nc[1])
        nc[1] = ns * max(1, int(nc[1]) // ns)
        cells = np.empty((x.shape[0], 3), np.int32)
        for a in range(3):
            cells[:, a] = np.clip((x[:, a] / box.L[a] * nc[a]).astype(np.int64), 0, nc[a] - 1)
        keys = (cells[:, 1].astype(np.int64) * nc[0] + cells[:, 0]) * nc[2] + cells[:, 2]
        return nc, ns, cells, keys

    def sort_permutation(self, box, x, ids=None):
        """Cell order, y-major (y slabs contiguous), on this list's grid (cells >= rc + skin);
        with ``ids`` (global ids) the particles of a cell in id order."""
        for a in range(2):
            if box.L[a] < 3.0 * self.r_list:
                raise ValueError(f"LeesEdwardsNeighborList: box edge {box.L[a]:g} along "
                                 f"{'xy'[a]} is shorter than 3 (rc + skin) = {3 * self.r_list:g}; "
                                 f"enlarge the box or reduce rc/skin")
        _, _, _, keys = self._grid(box, x)
        if ids is not None:
            return np.lexsort((ids, keys))
        return np.argsort(keys, kind="stable")

    def build(self, box, x, image=None, shift=None):
        """Build the list for positions sorted by :meth:`sort_permutation`.

        ``image``: the periodic images (their y column is the rebuild reference); ``shift``: the
        offset delta to build with (default the current one; a checkpoint restores the list
        with the offset of its build)."""
        self.start = self.neighbors = None
        nc, ns, cells, keys = self._grid(box, x)
        if not np.all(keys[1:] >= keys[:-1]):
            raise RuntimeError("LeesEdwardsNeighborList.build: positions are not cell-sorted")
        ncell = int(np.prod(nc))
        cell_start = np.searchsorted(keys, np.arange(ncell + 1)).astype(np.int64)
        shift = self.le.offset(box) if shift is None else float(shift)
        n = x.shape[0]
        r2 = self.r_list ** 2
        wrap_rule = ns >= 3
        start = np.zeros(n + 1, np.int64)
        _le_list_pass(x, box.L, shift, nc, cell_start, cells, wrap_rule, r2, start, start[1:], False)
        start[1:] += 1
        np.cumsum(start, out=start)
        nbr = np.zeros(int(start[-1]), np.int32)
        _le_list_pass(x, box.L, shift, nc, cell_start, cells, wrap_rule, r2, start, nbr, True)
        self.start, self.neighbors = start, nbr
        rows_per_slab = int(nc[1]) // ns
        self.n_slab = ns
        self.slab_start = np.searchsorted(cells[:, 1], np.arange(ns + 1) * rows_per_slab).astype(np.int64)
        phases = [[0]] if ns == 1 else [list(range(0, ns, 2)), list(range(1, ns, 2))]
        self.phase_slabs = np.array([s for p in phases for s in p], np.int64)
        self.phase_ptr = np.cumsum([0] + [len(p) for p in phases]).astype(np.int64)
        self.x_build = x.astype(np.float32)
        self.x_build64 = x.copy()
        self._shift_build = shift
        self._img_y_build = None if image is None else image[:, 1].copy()
        self._threshold = max(self.skin - 8.0 * _F32_EPS * float(box.L.max()), 0.0)
        self.n_builds += 1

    def needs_rebuild(self, box, x, image=None) -> bool:
        """True when a particle crossed the sheared y boundary since the build, or when
        ``2 max|dx_i| + |delta - delta_build|`` (the largest displacement, twice, plus the change
        of the image offset) exceeds the skin: a pair not listed may then be within rc."""
        if self.x_build is None or self.x_build.shape != x.shape:
            return True
        if image is not None and self._img_y_build is not None:
            if not np.array_equal(image[:, 1], self._img_y_build):
                return True  # a particle crossed the sheared boundary: its x jumped by delta
        disp = math.sqrt(_max_disp2(x, self.x_build.astype(np.float64), box.L))
        return 2.0 * disp + self._offset_change(box) > self._threshold

    def _offset_change(self, box) -> float:
        """|delta - delta_build|, periodically in x [length]."""
        ds = abs(self.le.offset(box) - self._shift_build)
        return min(ds, box.L[0] - ds)

    def rebuild_measure(self, box, x, image, rows) -> tuple:
        """One domain's part of the rebuild decision (:mod:`sdpd.parallel`): the two largest
        squared displacement of its own ``rows`` (by the same arithmetic as
        :meth:`needs_rebuild`), 0.0, and 1.0 if one of them crossed the sheared boundary since the
        build (else 0.0); inf without a build to compare with."""
        if self.x_build is None or self.x_build.shape != x.shape:
            return math.inf, 0.0, 1.0
        m1 = _max_disp2(x[rows], self.x_build[rows].astype(np.float64), box.L) if rows.shape[0] else 0.0
        crossed = 0.0
        if image is not None and self._img_y_build is not None and self._img_y_build.shape[0] == image.shape[0]:
            crossed = float(not np.array_equal(image[rows, 1], self._img_y_build[rows]))
        return float(m1), 0.0, crossed

    def rebuild_due_over(self, measures, box) -> bool:
        """:meth:`needs_rebuild` over the whole system from every domain's
        :meth:`rebuild_measure`."""
        if any(m[2] for m in measures):
            return True
        m1 = max((float(m[0]) for m in measures), default=0.0)
        return 2.0 * math.sqrt(m1) + self._offset_change(box) > self._threshold


# ----------------------------------------------------------------------------- helpers
def shear_velocities(state, shear_rate: float, y0=None):
    """Add the simple-shear profile u_x = gamma-dot (y - y0) (default y0 = L_y/2) to state.v."""
    y0 = 0.5 * state.box.L[1] if y0 is None else float(y0)
    state.v[:, 0] += shear_rate * (state.x[:, 1] - y0)
    return state


def peculiar_velocities(state, shear_rate: float, y0=None):
    """v - u(y), u_x = gamma-dot (y - y0), for the kinetic stress and temperature."""
    y0 = 0.5 * state.box.L[1] if y0 is None else float(y0)
    v = state.v.copy()
    v[:, 0] -= shear_rate * (state.x[:, 1] - y0)
    return v


def shear_stress(sim, shear_rate: float, y0=None) -> float:
    """sigma_yx = -Pi_yx [pressure]: the flux of x momentum across a y plane,

        Pi_yx = [sum_i m_i (v_x - u_x)_i v_y,i + sum_pairs y_ij f_ij,x] / V,

    from the pair virial of the step's force evaluation (sheared images), the virial of the
    drift hooks' own forces (rigid bodies' constraint forces: their stresslets) and the
    velocities relative to the imposed profile.  The ER-SDPD friction is not central (a v_ij, spec
    Sec. 9.1), so sum x_ij f_ij,y differs from it; the momentum flux is the y-x component."""
    st = sim.state
    if sim.engine.virial_step != sim.step:
        sim.thermo()  # evaluates the virial at the current velocities
    vir = float(sim.engine.virial[:, 1, 0].sum())
    for hook in sim.drift_hooks:  # rigid bodies: the virial of their constraint forces
        w = hook.virial(sim)
        if w is not None:
            vir += float(w[1, 0])
    vp = peculiar_velocities(st, shear_rate, y0)
    kin = float(np.sum(st.mass * vp[:, 0] * vp[:, 1]))
    pxy = (kin + vir) / st.box.volume
    return -pxy
