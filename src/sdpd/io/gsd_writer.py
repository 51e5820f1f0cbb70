"""GSD trajectories in the HOOMD schema (``gsd.hoomd``), readable by HOOMD-blue, OVITO, freud, ...

Conventions of the written frames:

* Box: HOOMD's ``configuration/box`` = [Lx, Ly, Lz, 0, 0, 0]; for a 2D state Lz = 0 and
  ``configuration/dimensions`` = 2 (the HOOMD convention for 2D boxes).
* Positions are shifted to HOOMD's centred box, x_hoomd = x - L/2 in [-L/2, L/2), from the
  engine's [0, L).  Images are unchanged, so the unwrapped position is x_hoomd + image L in the
  shifted frame.  In 2D z = 0.
* Particles are written **sorted by global id** (the engine re-sorts them spatially), so row k
  of every frame is the same particle; the ids are stored as the per-particle log quantity
  ``log/particles/id`` (int64).
* ``log/particles/density``: the SPH mass density rho_i = m_i d_i (d_i = sum_j W_ij, self term
  included) at the frame's step.
* ``log/particles/<name>``: every per-particle field of the state (``state.extra``, declared as
  :class:`sdpd.fields.Field`: the internal energy ``U`` or entropy ``S`` of thermal models, a
  vector as (N, 3), a symmetric tensor as (N, 6), an index as int64), sorted by id, unless the
  writer's ``fields`` leaves it out.
* ``bonds/*`` and ``angles/*``: the state's topology (:mod:`sdpd.topology`), members as
  indices of the frame's id-sorted rows, with their types (OVITO draws the bonds).
* ``log/particles/body`` and ``log/bodies/<quantity>``: with rigid bodies
  (:class:`sdpd.boundaries.bodies.RigidSpheres`), each row's body index (-1 for fluid) and one
  row per body of position (centred box, wrapped, with ``bodies/image``), orientation (unit
  quaternion (s, x, y, z)), moment_inertia (principal moments), mass, velocity,
  angular_velocity, angular_momentum, force and torque.  HOOMD keeps a rigid body as a central
  particle with ``particles/body`` pointing at it; sdpd bodies have no central particle, so their
  data are logged arrays, not HOOMD's rigid-body chunks.
* ``log/sdpd/<quantity>``: the scalar thermo quantities of :meth:`sdpd.Simulation.thermo`
  (time, kT, P_total, ...), one float64 each, so ``gsd.hoomd.read_log`` gives time series.
* ``log/units/length``, ``log/units/mass``, ``log/units/time``: in every frame of a run whose case
  has a ``[units]`` table, the SI size of one internal unit as a string ("1e-06 m",
  "9.965e-16 kg", "1e-06 s"; energy M0 L0^2/T0^2).  Without them the numbers are in the case's
  reduced units.
"""
from __future__ import annotations

import os

import numpy as np

from .base import FileOperation, check_period, particle_field, resolve_fields

__all__ = ["GSDWriter", "make_frame", "write_gsd_frame"]

_UNIT_SYMBOLS = (("length", "m"), ("mass", "kg"), ("time", "s"))


def _open(filename, mode, precision):
    import gsd.hoomd
    if precision == "single":
        return gsd.hoomd.open(filename, mode)
    try:
        return gsd.hoomd.open(filename, mode, precision=precision)
    except TypeError as exc:  # gsd < 4 has no precision argument
        raise RuntimeError(f"GSD precision={precision!r} needs gsd >= 4 ({exc})") from None


def make_frame(sim, thermo: bool = True, precision: str = "single", fields=None, units=None):
    """A ``gsd.hoomd.Frame`` of the simulation's current state (sorted by global id).

    ``fields``: None (all) or the names of the extra per-particle fields (``density`` and the
    ``state.extra`` names) to log under ``log/particles/``; positions, velocities, masses,
    types, images and ids are always written.  ``units``: None (reduced units) or the base
    scales {"length": m, "mass": kg, "time": s}, written as ``log/units/<name>`` strings.
    Each of ``sim.drift_hooks`` adds its :meth:`sdpd.boundaries.base.DriftHook.frame_log`
    arrays."""
    import gsd.hoomd
    st = sim.state
    order = st.sorted_by_id()
    D = st.dim
    L = st.box.L
    frame = gsd.hoomd.Frame()
    frame.configuration.step = int(sim.step)
    frame.configuration.dimensions = D
    frame.configuration.box = [L[0], L[1], L[2] if D == 3 else 0.0, 0.0, 0.0, 0.0]
    shift = np.zeros(3)
    shift[:D] = 0.5 * L[:D]
    pos = st.x[order] - shift
    image = st.image[order].astype(np.int32)
    if precision == "single":
        # x - L/2 just below L/2 can round up to L/2 in float32: wrap those to -L/2, image + 1
        half = (0.5 * L[:D]).astype(np.float32)
        edge = pos[:, :D].astype(np.float32) >= half
        if edge.any():
            pos[:, :D] = np.where(edge, pos[:, :D] - L[:D], pos[:, :D])
            image[:, :D] += edge
        pos = pos.astype(np.float32)
    frame.particles.N = st.N
    frame.particles.position = pos
    frame.particles.velocity = st.v[order]
    frame.particles.mass = st.mass[order]
    frame.particles.typeid = st.type[order].astype(np.uint32)
    frame.particles.types = list(st.type_names)
    frame.particles.image = image
    frame.log["particles/id"] = st.id[order]
    topo = st.topology
    if topo.groups():  # members as indices of this frame (sorted by id): the ids' ranks
        rank = np.empty(st.N, np.int64)
        rank[order] = np.arange(st.N)
        for group in topo.groups():
            data = frame.bonds if group == "bonds" else frame.angles
            members = rank[st.rows_of(topo.ids(group))]
            data.N = members.shape[0]
            data.group = members.astype(np.uint32)
            data.typeid = topo.types(group).astype(np.uint32)
            data.types = list(topo.type_names(group))
    d = sim.density
    if d is not None and (fields is None or "density" in fields):
        frame.log["particles/density"] = (st.mass * d)[order]
    for name in st.extra:
        if fields is None or name in fields:
            frame.log[f"particles/{name}"] = np.ascontiguousarray(particle_field(sim, name, order))
    for hook in sim.drift_hooks:  # the boundaries' own arrays (rigid bodies: particles/body, bodies/*)
        for key, value in hook.frame_log(sim, order).items():
            frame.log[key] = np.ascontiguousarray(value)
    for name, symbol in _UNIT_SYMBOLS:
        if units:
            frame.log[f"units/{name}"] = f"{float(units[name]):.12g} {symbol}"
    if thermo:
        for key, value in sim.thermo().items():
            if key != "step":
                frame.log[f"sdpd/{key}"] = np.array([value], dtype=np.float64)
    return frame


class GSDWriter(FileOperation):
    """Append a HOOMD-schema frame to a GSD file every ``period`` steps.

    Parameters
    ----------
    filename : str or path
    period : int
        Interval in steps (acts when ``sim.step % period == 0``).
    mode : {"w", "x", "a"}
        Overwrite (default), create only, or append to an existing trajectory.
    precision : {"single", "double"}
        Float precision of positions, velocities and masses (HOOMD's default is single).
    thermo : bool
        Also log the scalar thermo quantities as ``log/sdpd/<name>`` (default True).
    fields : sequence of str, optional
        Extra per-particle fields to log (``density`` and names in ``state.extra``); default all.
    units : dict, optional
        The internal units' SI base scales {"length": m, "mass": kg, "time": s} (a case's
        ``[units]``), recorded in every frame as ``log/units/<name>``; default: reduced units.
    """

    def __init__(self, filename, period: int = 100, mode: str = "w", precision: str = "single",
                 thermo: bool = True, fields=None, units=None):
        if mode not in ("w", "x", "a"):
            raise ValueError(f"GSDWriter: mode must be 'w', 'x' or 'a', got {mode!r}")
        if precision not in ("single", "double"):
            raise ValueError(f"GSDWriter: precision must be 'single' or 'double', got {precision!r}")
        self.filename = os.fspath(filename)
        self.period = check_period(period, "GSDWriter")
        self.mode, self.precision, self.thermo = mode, precision, bool(thermo)
        self.fields = resolve_fields(fields, "GSDWriter")
        self.units = _check_units(units, "GSDWriter")
        self.frames = 0
        self._file = None

    def options(self):
        out = {"precision": self.precision, "thermo": self.thermo, "fields": self.fields}
        if self.units is not None:
            out["units"] = self.units
        return out

    @classmethod
    def truncate_after(cls, filename, step):
        """Drop the frames after ``step`` (rewrites the file only if there are some)."""
        import gsd.hoomd
        filename = os.fspath(filename)
        if not os.path.exists(filename) or os.path.getsize(filename) == 0:
            return
        with gsd.hoomd.open(filename, "r") as traj:
            steps = [int(fr.configuration.step) for fr in traj]
            if all(s <= step for s in steps):
                return
            tmp = f"{filename}.tmp-{os.getpid()}"
            double = traj[0].particles.position.dtype == np.float64
            try:
                with _open(tmp, "w", "double" if double else "single") as out:
                    for k, s in enumerate(steps):
                        if s <= step:
                            out.append(traj[k])
            except BaseException:  # a full disk: no temporary file left behind
                if os.path.exists(tmp):
                    os.remove(tmp)
                raise
        os.replace(tmp, filename)

    def act(self, sim):
        if self._file is None:
            self._file = _open(self.filename, self.mode, self.precision)
        self._file.append(make_frame(sim, self.thermo, self.precision, self.fields, self.units))
        self._file.flush()
        self.frames += 1


def _check_units(units, who):
    """The base scales {length, mass, time} as positive floats, or None."""
    if units is None:
        return None
    try:
        out = {name: float(units[name]) for name, _ in _UNIT_SYMBOLS}
    except (KeyError, TypeError, ValueError):
        raise ValueError(f"{who}: units must be a dict of the SI base scales length [m], mass [kg], "
                         f"time [s], got {units!r}") from None
    if not all(v > 0 and np.isfinite(v) for v in out.values()):
        raise ValueError(f"{who}: the unit scales must be positive, got {units!r}")
    return out


def write_gsd_frame(filename, sim, precision: str = "double"):
    """Write the current state as a one-frame GSD file (double precision by default).

    No ``log/sdpd/*`` scalars: the pressures need the pair virial of the current step, which the
    engine accumulates only at steps where a writer or logger acts.
    """
    with _open(os.fspath(filename), "w", precision) as f:
        f.append(make_frame(sim, thermo=False, precision=precision))
