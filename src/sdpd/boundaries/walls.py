"""Solid walls of frozen particles (docs/walls-and-flows.md; Morris, Fox & Zhu 1997).

A wall is a set of ordinary particles of a wall type: they sit in the state, enter every fluid
particle's density sum (so d_i does not drop next to the wall) and receive pair forces, but the
integrator does not kick them (``Simulation.set_frozen_types``: 1/m = 0), so they keep their set
velocity and drift with it (a moving wall slides along its own plane).

Geometry: :class:`Channel`, two planar walls normal to ``axis`` in a box that stays periodic
along every axis.  The fluid fills lo < y < hi; the walls fill the rest of the period, each of
thickness >= rc (the two walls meet across the periodic boundary, so every wall particle has
a full neighbourhood and its density is the bulk one).  The wall surfaces are the planes
y = lo and y = hi, half a lattice spacing outside the outermost wall layer.

No-slip (default Morris et al. 1997, docs/walls-and-flows.md), done by :class:`~sdpd.models.WallSDPD`:
for a fluid particle A and a wall particle B the viscous relative velocity is

    v_AB = beta (v_A - v_wall),   beta = min(beta_max, 1 + d_B/d_A),   beta_max = 1.5

with d_A, d_B the distances of A and B to the wall surface (v_B = v_wall is the wall
particle's own velocity).  Noise on fluid-wall pairs (documented choice): the same random
force with its amplitude scaled by sqrt(beta), so that each fluid-wall pair satisfies the
fluctuation-dissipation theorem for its friction beta Gamma_AB with the wall as a reservoir
at velocity v_wall (the momentum given to the wall is discarded).  The fluid next to a wall is
then at the set temperature.  ``wall_noise="none"`` drops it (friction only; it cools the first
rc of fluid).  Wall-wall pairs exert nothing.  The alternative of Adami, Hu & Adams 2012
(extrapolated wall velocity 2 v_wall - <v_f>_W and wall pressure from the fluid) is described
in docs/walls-and-flows.md and not implemented.

No penetration: a fluid particle that ends a drift beyond a wall surface is reflected
specularly (y -> 2 y_s - y, v_y -> -v_y; the tangential velocity is kept) and counted
(:attr:`Channel.reflections`).

Cylinders and spheres (channels, obstacles, rotating and translating) on the same mechanism:
:mod:`sdpd.boundaries.curved`.
"""
from __future__ import annotations

import math
import os

import numpy as np

from ..state import Box, State
from .base import DriftHook

__all__ = ["Channel", "channel_state", "WallForceLogger", "FLUID", "WALL_LO", "WALL_HI"]

FLUID, WALL_LO, WALL_HI = 0, 1, 2


class Channel(DriftHook):
    """Two planar walls normal to ``axis``: fluid in lo < x_axis < hi, walls elsewhere.

    Parameters
    ----------
    box : Box
    lo, hi : float
        Wall surfaces [length], 0 < lo < hi < L_axis.
    axis : int
        Wall normal (1 = y, default).
    wall_types : (int, int)
        Type indices of the lower and upper wall's particles.
    velocities : sequence of two 3-vectors
        Set velocities of the lower and upper wall [length/time]; tangential (their normal
        component must be 0).
    """

    def __init__(self, box: Box, lo: float, hi: float, axis: int = 1, wall_types=(WALL_LO, WALL_HI),
                 velocities=((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))):
        axis = int(axis)
        if not 0 <= axis < box.dim:
            raise ValueError(f"Channel: axis must be in [0, {box.dim}), got {axis}")
        L = box.L[axis]
        lo, hi = float(lo), float(hi)
        if not (0.0 < lo < hi < L):
            raise ValueError(f"Channel: need 0 < lo < hi < L = {L:g}, got lo = {lo:g}, hi = {hi:g}")
        vel = np.zeros((2, 3))
        for k, u in enumerate(velocities):
            u = np.asarray(u, float).ravel()
            vel[k, : u.size] = u
        if np.any(vel[:, axis] != 0.0):
            raise ValueError("Channel: wall velocities must be tangential (zero along the normal axis)")
        if box.dim == 2 and np.any(vel[:, 2] != 0.0):
            raise ValueError("Channel: a 2D wall velocity has no z component")
        self.box, self.lo, self.hi, self.axis = box, lo, hi, axis
        self.wall_types = (int(wall_types[0]), int(wall_types[1]))
        self.wall_names = ("lo", "hi")
        self.velocities = vel
        self.reflections = 0

    @property
    def height(self) -> float:
        """H = hi - lo: the fluid's width between the wall surfaces [length]."""
        return self.hi - self.lo

    @property
    def area(self) -> float:
        """Wall area (length in 2D) [length^(D-1)]."""
        return self.box.volume / self.box.L[self.axis]

    def is_wall(self, state) -> np.ndarray:
        return np.isin(state.type, self.wall_types)

    def signed_distance(self, state) -> np.ndarray:
        """s_i: distance to the nearer wall surface, > 0 for fluid, -(depth) for wall particles."""
        y = state.x[:, self.axis]
        L = self.box.L[self.axis]
        fluid = np.minimum(y - self.lo, self.hi - y)
        depth = np.minimum(np.mod(self.lo - y, L), np.mod(y - self.hi, L))
        s = np.where(self.is_wall(state), -depth, fluid)
        return s

    # ------------------------------------------------------------------ simulation hooks
    def attach(self, sim):
        """Freeze the wall types, set the walls' velocities, and reflect fluid at every drift."""
        st = sim.state
        for k, t in enumerate(self.wall_types):
            st.v[st.type == t] = self.velocities[k]
        sim.set_frozen_types(set(sim.frozen_types) | set(self.wall_types))
        if self not in sim.drift_hooks:
            sim.drift_hooks.append(self)
        return self

    def after_drift(self, sim):
        """Specular reflection of fluid particles that crossed a wall surface."""
        st = sim.state
        a = self.axis
        y = st.x[:, a]
        fluid = ~self.is_wall(st)
        below = fluid & (y <= self.lo)
        above = fluid & (y >= self.hi)
        hit = np.nonzero(below | above)[0]
        if hit.size == 0:
            return
        self.reflections += int(self.counted_mask(hit).sum())
        for mask, ys in ((below, self.lo), (above, self.hi)):
            if mask.any():
                st.x[mask, a] = 2.0 * ys - st.x[mask, a]
                st.v[mask, a] = -st.v[mask, a]
                if sim.predicted_velocities is not None:
                    sim.predicted_velocities[mask, a] = -sim.predicted_velocities[mask, a]

    def fluid_outside(self, state) -> int:
        """Number of fluid particles not strictly between the wall surfaces (0 always)."""
        y = state.x[:, self.axis]
        fluid = ~self.is_wall(state)
        return int(np.sum(fluid & ((y <= self.lo) | (y >= self.hi))))

    def event_counts(self) -> dict:
        """``reflections``: the fluid particles put back across a wall surface so far."""
        return {"reflections": int(self.reflections)}

    def set_event_counts(self, counts: dict) -> None:
        self.reflections = int(counts["reflections"])

    def to_dict(self):
        return {"type": "channel", "lo": self.lo, "hi": self.hi, "axis": self.axis,
                "wall_types": list(self.wall_types), "velocities": self.velocities.tolist()}

    def __repr__(self):
        return f"Channel(lo={self.lo:g}, hi={self.hi:g}, axis={self.axis})"


def channel_state(lattice: str, n_tangential, n_fluid: int, spacing: float, rho0: float, rc: float,
                  kT: float = 0.0, seed: int = 0, wall_layers=None, axis: int = 1,
                  velocities=((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))):
    """A channel on a square (2D) or simple-cubic (3D) lattice, with its :class:`Channel`.

    ``n_tangential``: cells along the periodic in-plane axes (one number per axis, or one for
    all); ``n_fluid``: fluid layers, so H = n_fluid Delta; ``wall_layers``: layers per wall,
    default ceil(rc/Delta) (thickness >= rc).  The walls are at lo = wall_layers Delta and
    hi = lo + H; the box edge along ``axis`` is H + 2 wall_layers Delta.  Types: 0 fluid,
    1 lower wall, 2 upper wall; masses rho0 Delta^D; fluid velocities Maxwell-Boltzmann at kT.
    Returns (State, Channel).
    """
    from ..builders.lattice import maxwell_boltzmann
    if lattice not in ("square", "sc"):
        raise ValueError(f"channel_state: lattice must be 'square' (2D) or 'sc' (3D), got {lattice!r}")
    D = 2 if lattice == "square" else 3
    if not spacing > 0 or not rc > 0:
        raise ValueError("channel_state: spacing and rc must be positive")
    n_fluid = int(n_fluid)
    if n_fluid < 1:
        raise ValueError(f"channel_state: n_fluid must be >= 1, got {n_fluid}")
    nw = int(math.ceil(rc / spacing - 1e-9)) if wall_layers is None else int(wall_layers)
    if nw * spacing < rc - 1e-12 * rc:
        raise ValueError(f"channel_state: {nw} wall layers of {spacing:g} are thinner than rc = {rc:g}")
    tang = [a for a in range(D) if a != axis]
    nt = [int(n_tangential)] * (D - 1) if np.isscalar(n_tangential) else [int(k) for k in n_tangential]
    if len(nt) != D - 1:
        raise ValueError(f"channel_state: give {D - 1} tangential cell counts, got {len(nt)}")
    counts = [0] * D
    for a, k in zip(tang, nt):
        counts[a] = k
    ny = n_fluid + 2 * nw
    counts[axis] = ny
    grids = np.meshgrid(*[np.arange(k) for k in counts], indexing="ij")
    idx = np.stack(grids, -1).reshape(-1, D)
    x = (idx + 0.5) * spacing
    layer = idx[:, axis]
    types = np.where(layer < nw, WALL_LO, np.where(layer >= nw + n_fluid, WALL_HI, FLUID)).astype(np.int32)
    box = Box([k * spacing for k in counts])
    mass = np.full(x.shape[0], rho0 * spacing ** D)
    v = np.zeros((x.shape[0], 3))
    fl = types == FLUID
    v[fl] = maxwell_boltzmann(mass[fl], kT, D, seed)
    st = State(box, x, v=v, mass=mass, types=types, type_names=("fluid", "wall_lo", "wall_hi"))
    lo = nw * spacing
    ch = Channel(box, lo, lo + n_fluid * spacing, axis=axis, velocities=velocities)
    return st, ch


class WallForceLogger:
    """The force the fluid exerts on each wall: F_w = sum_{i in wall} f_i (pair forces; wall-wall
    pairs exert nothing), every ``period`` steps.

    ``channel``: a :class:`Channel` (walls "lo", "hi") or any wall geometry with ``wall_types``
    and ``wall_names`` (e.g. :class:`sdpd.boundaries.curved.CurvedWalls`: the drag on an obstacle).
    ``rows`` holds (step, time, F_<wall 1> (3), F_<wall 2> (3), ...); :meth:`mean` averages after
    a start step; ``filename`` (optional) gets the same rows as CSV (columns Fx_<name>, ...).
    The wall shear stress of a channel is F_x / :attr:`Channel.area`.
    """

    def __init__(self, channel, period: int = 10, filename=None):
        if isinstance(period, bool) or not isinstance(period, int) or period < 1:
            raise ValueError(f"{type(self).__name__}: period must be an integer >= 1, got {period!r}")
        if not hasattr(channel, "wall_types"):
            raise TypeError(f"WallForceLogger: channel must be a wall geometry with wall_types, "
                            f"got {type(channel).__name__}")
        self.channel, self.period, self.filename = channel, period, filename
        self.names = tuple(getattr(channel, "wall_names", ("lo", "hi")))
        self.rows: list = []
        self._file = None

    #: CSV column prefix of the logged 3-vectors (Fx_<wall>, ...)
    PREFIX = "F"

    def _values(self, sim, f):
        """The logged 3-vector of each wall, concatenated: here the summed pair force."""
        st = sim.state
        row = []
        for t in self.channel.wall_types:
            row += f[st.type == t].sum(axis=0).tolist()
        return row

    def act(self, sim):
        f = sim.f if sim.f2 is None else sim.f + sim.f2
        row = [sim.step, sim.time] + self._values(sim, f)
        self.rows.append(row)
        if self.filename is not None:
            self._write_row(row)
            self._file.flush()

    def array(self) -> np.ndarray:
        return np.array(self.rows, dtype=float).reshape(-1, 2 + 3 * len(self.names))

    def _write_row(self, row):
        if self._file is None:
            self._file = open(self.filename, "w")
            cols = [f"{self.PREFIX}{c}_{name}" for name in self.names for c in "xyz"]
            self._file.write("step,time," + ",".join(cols) + "\n")
        self._file.write(",".join(repr(float(v)) if k else str(int(v)) for k, v in enumerate(row)) + "\n")

    def saved_arrays(self) -> dict:
        """The rows logged so far, (n_rows, 2 + 3 n_walls) (a checkpoint stores them)."""
        return {"rows": self.array()}

    def restore_arrays(self, arrays: dict, sim=None) -> None:
        """Continue from :meth:`saved_arrays` (``sim`` unused): the rows are taken back and, with a ``filename``,
        the file is rewritten with them, as the uninterrupted run wrote it (a float's repr is
        exact), so later rows follow on."""
        rows = np.asarray(arrays["rows"], dtype=np.float64)
        if rows.ndim != 2 or rows.shape[1] != 2 + 3 * len(self.names):
            raise ValueError(f"{type(self).__name__}: saved rows of shape {rows.shape} do not fit "
                             f"{len(self.names)} walls")
        self.close()
        self.rows = [[int(r[0])] + [float(v) for v in r[1:]] for r in rows]
        if self.filename is not None:
            if self.rows:
                for row in self.rows:
                    self._write_row(row)
                self._file.flush()
            elif os.path.exists(self.filename):
                os.remove(self.filename)

    def mean(self, start_step: int = 0):
        """(F_<wall 1>, F_<wall 2>, ...) (for a Channel: F_lo, F_hi): mean forces [force] over the
        rows with step >= start_step."""
        a = self.array()
        a = a[a[:, 0] >= start_step]
        if a.shape[0] == 0:
            raise ValueError(f"{type(self).__name__}.mean: no rows after start_step")
        return tuple(a[:, 2 + 3 * k: 5 + 3 * k].mean(axis=0) for k in range(len(self.names)))

    def close(self):
        if self._file is not None:
            self._file.close()
            self._file = None
