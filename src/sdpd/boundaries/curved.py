"""Curved walls of frozen particles: cylinders and spheres (docs/walls-and-flows.md; Morris, Fox & Zhu 1997).

The same mechanism as the planar :class:`sdpd.boundaries.walls.Channel`: a wall is a set of frozen particles
of its own type, cut from the fluid's lattice (wall spacing = fluid spacing), which enters the
density sums and feels pair forces but is not kicked (``Simulation.set_frozen_types``).  A wall
here is a round surface with a fluid side:

* :class:`CylinderWall` (``fluid="inside"``): a cylindrical channel (a pipe in 3D, a circular
  domain in 2D): fluid in rho < R, wall particles in the annulus R <= rho < R + thickness;
* :class:`CylinderWall` (``fluid="outside"``): a cylindrical obstacle (a disc in 2D, a rod
  along ``axis`` in 3D): fluid in rho > R, a solid (or a shell ``thickness`` thick) inside;
* :class:`SphereWall` (3D, ``fluid="outside"`` by default): a spherical obstacle (a drag
  measurement, docs/model.md) or, with ``fluid="inside"``, a spherical cavity.

rho is the distance to the axis (cylinder) or to the centre (sphere), with the minimum image.
Each wall offers the signed distance s(x) (> 0 on the fluid side, -depth inside the wall) and the
unit normal n(x) into the fluid (+-(x - c)_perp/rho), and moves rigidly: translation velocity U
(the centre moves, c(t) = c0 + U t, and the wall particles drift with it) and angular velocity
Omega about the centre (a cylinder: Omega = omega e_axis).  A rotating wall's particles stay in
place in the frame translating with U (the surface is axisymmetric, so the wall is the same at
all times) and carry the rigid-body velocity u_w(x) = U + Omega x (x - c).

:class:`CurvedWalls` groups the walls of a case (e.g. the two coaxial cylinders of
Taylor-Couette flow) and is what :class:`sdpd.models.WallSDPD` and the simulation see:

* no-slip (Morris, generalised to curved, moving surfaces; ``WallSDPD``): for fluid A and wall
  particle B of a wall with angular velocity Omega, the viscous relative velocity is

      v_AB = beta (v_A - v_B - Omega x r_AB) + Omega x r_AB,   beta = min(beta_max, 1 + d_B/d_A),

  d_A = s(x_A) (the fluid particle's distance to the nearest wall surface), d_B = -s(x_B) (the
  wall particle's distance to its own surface).  This is the linear extrapolation of the
  fluid's velocity relative to the rigid wall motion, w = v - u_w, across the surface,
  w_B = -(d_B/d_A) w_A, and u_w(A) - u_w(B) = Omega x r_AB.  For a planar wall at rest or
  sliding (Omega = 0) it is the planar formula beta (v_A - v_wall).  Noise: scaled by sqrt(beta)
  (fluctuation-dissipation for the friction beta Gamma_AB, as for planar walls).
* no penetration: after each drift a fluid particle with s <= 0 is moved back along the normal
  to the mirror point x + 2|s| n (on a cylinder or sphere: rho -> 2R - rho on the same radial
  line), its velocity reflected specularly in the wall frame, v -> v - 2 ((v - u_w).n) n, and
  counted (:attr:`CurvedWalls.reflections`).
"""
from __future__ import annotations

import math

import numpy as np

from ..state import State
from .walls import WallForceLogger
from .base import DriftHook

__all__ = ["CylinderWall", "SphereWall", "CurvedWalls", "WallTorqueLogger", "combined_signed_distance", "taylor_couette_state",
           "pipe_state", "taylor_couette_velocity"]

FLUID_SIDES = ("inside", "outside")


def _vector3(v, name, owner):
    a = np.zeros(3)
    v = np.atleast_1d(np.asarray(v, dtype=float)).ravel()
    if v.size not in (2, 3) or not np.all(np.isfinite(v)):
        raise ValueError(f"{owner}: {name} must be 2 or 3 finite numbers, got {v.tolist()}")
    a[: v.size] = v
    return a


def combined_signed_distance(state, surfaces, reflect_depth) -> np.ndarray:
    """The signed distance the wall models read, from the surfaces' own ones: ``surfaces``
    yields (wall type, s_k(x) for every particle); a fluid particle (type 0) gets the smallest
    s_k, at least 1e-6 ``reflect_depth`` (1e-300 without one), a wall particle its own wall's
    s_k, at most -1e-300 [length]."""
    s = np.full(state.N, np.inf)
    fluid = state.type == 0
    for wall_type, sk in surfaces:
        mine = state.type == wall_type
        s = np.where(fluid, np.minimum(s, sk), np.where(mine, np.minimum(sk, -1e-300), s))
    floor = 1e-6 * (reflect_depth or 0.0) or 1e-300
    s[fluid] = np.maximum(s[fluid], floor)
    return s


class _RoundWall:
    """Common part of :class:`CylinderWall` and :class:`SphereWall` (see the module docstring)."""

    kind = "round"

    def __init__(self, center, radius, fluid, thickness, velocity, omega, name):
        owner = type(self).__name__
        self.center0 = _vector3(center, "center", owner)
        radius = float(radius)
        if not (math.isfinite(radius) and radius > 0):
            raise ValueError(f"{owner}: radius must be positive and finite, got {radius!r}")
        if fluid not in FLUID_SIDES:
            raise ValueError(f"{owner}: fluid must be one of {FLUID_SIDES}, got {fluid!r}")
        if thickness is not None:
            thickness = float(thickness)
            if not (math.isfinite(thickness) and thickness > 0):
                raise ValueError(f"{owner}: thickness must be positive, got {thickness!r}")
        self.radius, self.fluid, self.thickness = radius, fluid, thickness
        self.velocity = _vector3(velocity, "velocity", owner)
        self.omega = omega
        self.name = str(name)
        self.time = 0.0  # the time of center(); set by CurvedWalls
        self.wall_type = None
        self.reflections = 0

    @property
    def center(self) -> np.ndarray:
        """c(t) = c0 + U t [length] (not wrapped; distances use the minimum image)."""
        return self.center0 + self.velocity * self.time

    def _radial(self, x, box):
        """(x - c) with the minimum image, projected off the axis for a cylinder; its length."""
        r = box.minimum_image(x - self.center)
        r = self._project(r)
        return r, np.sqrt(np.einsum("ij,ij->i", r, r))

    def signed_distance(self, x, box) -> np.ndarray:
        """s(x): R - rho for fluid inside, rho - R for fluid outside [length] (> 0 in the fluid)."""
        _, rho = self._radial(x, box)
        return self.radius - rho if self.fluid == "inside" else rho - self.radius

    def normal(self, x, box) -> np.ndarray:
        """Unit normal into the fluid at the surface point nearest x: -+(x - c)_perp/rho."""
        r, rho = self._radial(x, box)
        n = r / np.maximum(rho, 1e-300)[:, None]
        return -n if self.fluid == "inside" else n

    def surface_velocity(self, x, box) -> np.ndarray:
        """u_w(x) = U + Omega x (x - c) [length/time]: the rigid wall motion at x."""
        r = box.minimum_image(x - self.center)
        return self.velocity + np.cross(self.omega_vector, r)

    def to_dict(self):
        d = {"type": self.kind, "center": self.center0.tolist(), "radius": self.radius,
             "fluid": self.fluid, "thickness": self.thickness, "velocity": self.velocity.tolist(),
             "name": self.name}
        return d


class CylinderWall(_RoundWall):
    """A cylinder of radius R along ``axis`` (2D: the circle about ``center``, axis = z).

    Parameters
    ----------
    center : 2 or 3 floats
        A point of the axis [length] (the axis coordinate is irrelevant).
    radius : float
        R [length].
    axis : int
        Axis direction (0, 1, 2); must be 2 in 2D.
    fluid : {"inside", "outside"}
        "inside": a cylindrical channel (wall in R <= rho < R + thickness); "outside": an
        obstacle (wall in rho <= R, solid unless ``thickness`` is given).
    thickness : float, optional
        Wall thickness [length], >= rc (checked by :meth:`CurvedWalls.carve`).  Default: 2 rc
        for a channel (so that every wall particle within rc of the fluid has a complete
        neighbourhood, hence the bulk density and pressure), solid for an obstacle.
    velocity : 2 or 3 floats
        Translation velocity U of the wall [length/time] (along the axis for a channel).
    angular_velocity : float
        omega, the rotation rate about the axis [1/time] (right-handed about +axis).
    name : str
        The wall's type name.
    """

    kind = "cylinder"

    def __init__(self, center, radius, axis=2, fluid="inside", thickness=None, velocity=(0.0, 0.0, 0.0),
                 angular_velocity=0.0, name=None):
        axis = int(axis)
        if axis not in (0, 1, 2):
            raise ValueError(f"CylinderWall: axis must be 0, 1 or 2, got {axis}")
        w = float(angular_velocity)
        if not math.isfinite(w):
            raise ValueError(f"CylinderWall: angular_velocity must be finite, got {angular_velocity!r}")
        super().__init__(center, radius, fluid, thickness, velocity, w,
                         name or ("cylinder_" + ("channel" if fluid == "inside" else "obstacle")))
        self.axis = axis
        if fluid == "inside" and np.any(np.delete(self.velocity, axis) != 0.0):
            raise ValueError("CylinderWall: a cylindrical channel can only translate along its axis")

    @property
    def omega_vector(self):
        o = np.zeros(3)
        o[self.axis] = self.omega
        return o

    def _project(self, r):
        r[:, self.axis] = 0.0
        return r

    def to_dict(self):
        d = super().to_dict()
        d.update({"axis": self.axis, "angular_velocity": self.omega})
        return d

    def __repr__(self):
        return (f"CylinderWall(center={self.center0[:3].tolist()}, radius={self.radius:g}, axis={self.axis}, "
                f"fluid={self.fluid!r}, omega={self.omega:g})")


class SphereWall(_RoundWall):
    """A sphere of radius R (3D only).  ``fluid="outside"`` (default): a spherical obstacle,
    solid unless ``thickness`` is given; ``"inside"``: a spherical cavity (wall shell of
    ``thickness``, default 2 rc).  ``angular_velocity``: the 3-vector Omega [1/time]; other
    parameters as :class:`CylinderWall`."""

    kind = "sphere"

    def __init__(self, center, radius, fluid="outside", thickness=None, velocity=(0.0, 0.0, 0.0),
                 angular_velocity=(0.0, 0.0, 0.0), name=None):
        om = _vector3(angular_velocity, "angular_velocity", "SphereWall")
        super().__init__(center, radius, fluid, thickness, velocity, om,
                         name or ("sphere_" + ("obstacle" if fluid == "outside" else "cavity")))
        if fluid == "inside" and np.any(self.velocity != 0.0):
            raise ValueError("SphereWall: a spherical cavity cannot translate")

    @property
    def omega_vector(self):
        return self.omega

    def _project(self, r):
        return r

    def to_dict(self):
        d = super().to_dict()
        d["angular_velocity"] = self.omega.tolist()
        return d

    def __repr__(self):
        return (f"SphereWall(center={self.center0.tolist()}, radius={self.radius:g}, fluid={self.fluid!r}, "
                f"omega={self.omega.tolist()})")


class CurvedWalls(DriftHook):
    """The round walls of a case, as one wall geometry for :class:`sdpd.models.WallSDPD`.

    Parameters
    ----------
    box : Box
    walls : sequence of CylinderWall / SphereWall
        Their particles get types 1, 2, ... in this order (type 0 is the fluid).
    reflect_depth : float, optional
        A fluid particle is reflected when it is deeper than this below a surface (s <= -depth)
        [length].  Default: half the lattice spacing of the state given to :meth:`carve` (0 if
        none).  A wall cut from a lattice is rough on the scale of the spacing Delta: its surface
        R is its mean position, but fluid sites in its dimples lie anywhere in 0 < s < Delta,
        some at s ~ 0.01 Delta, where a particle jiggling in its cage dips below s = 0 without
        entering the wall; half a spacing is where a planar wall's first layer sits.

    Notes
    -----
    Use :meth:`carve` on a lattice fluid covering the box to make the wall particles, then
    :meth:`attach` to the Simulation.  Attributes: ``wall_types``, ``wall_names``,
    ``reflections`` (fluid particles put back across a surface so far).
    """

    curved = True  # WallSDPD: the curved-wall pair function (rotation term, aux columns 3-5)

    def __init__(self, box, walls, reflect_depth=None):
        walls = list(walls)
        if reflect_depth is not None:
            reflect_depth = float(reflect_depth)
            if not (math.isfinite(reflect_depth) and reflect_depth >= 0):
                raise ValueError(f"CurvedWalls: reflect_depth must be >= 0, got {reflect_depth!r}")
        self.reflect_depth = reflect_depth
        if not walls:
            raise ValueError("CurvedWalls: give at least one wall")
        for k, w in enumerate(walls):
            if not isinstance(w, _RoundWall):
                raise TypeError(f"CurvedWalls: walls[{k}] must be a CylinderWall or SphereWall, "
                                f"got {type(w).__name__}")
            if box.dim == 2:
                if isinstance(w, SphereWall):
                    raise ValueError("CurvedWalls: a SphereWall needs a 3D box (in 2D use CylinderWall)")
                if w.axis != 2:
                    raise ValueError(f"CurvedWalls: in 2D a cylinder's axis is z (2), got {w.axis}")
                if w.velocity[2] != 0.0:
                    raise ValueError("CurvedWalls: a 2D wall velocity has no z component")
            w.wall_type = k + 1
            w.time = 0.0
        self.box, self.walls = box, walls
        self.wall_types = tuple(w.wall_type for w in walls)
        self.wall_names = tuple(w.name for w in walls)
        self._v_drift = None

    @property
    def reflections(self) -> int:
        return sum(w.reflections for w in self.walls)

    def event_counts(self) -> dict:
        """``reflections/<k>``: the fluid particles put back across wall k's surface so far."""
        return {f"reflections/{k}": int(w.reflections) for k, w in enumerate(self.walls)}

    def set_event_counts(self, counts: dict) -> None:
        for k, w in enumerate(self.walls):
            w.reflections = int(counts[f"reflections/{k}"])

    def is_wall(self, state) -> np.ndarray:
        return state.type > 0

    def set_time(self, t: float):
        for w in self.walls:
            w.time = float(t)

    # ------------------------------------------------------------------ fields for the model
    def signed_distance(self, state) -> np.ndarray:
        """s_i: fluid: distance to the nearest wall surface, at least 1e-6 Delta_r (so > 0
        also for a fluid particle in a dimple of the wall, up to reflect_depth = Delta_r below the
        surface; Morris's beta is then beta_max); wall particle: -(its depth below its own wall's
        surface), always < 0 (a particle on the surface gets -1e-300)."""
        return combined_signed_distance(state, ((w.wall_type, w.signed_distance(state.x, self.box))
                                                for w in self.walls), self.reflect_depth)

    def angular_velocities(self, state) -> np.ndarray:
        """(N, 3): Omega of each wall particle's wall, 0 for the fluid [1/time]."""
        out = np.zeros((state.N, 3))
        for w in self.walls:
            if np.any(w.omega_vector != 0.0):
                out[state.type == w.wall_type] = w.omega_vector
        return out

    # ------------------------------------------------------------------ set-up
    def carve(self, state: State, rc: float, fluid_name: str = "fluid") -> State:
        """A new State from a lattice fluid covering the box: lattice sites in a wall (s <= 0,
        deeper than the wall's thickness dropped) become its frozen particles (type k + 1), the
        others stay fluid (type 0); the fluid's mean velocity is removed; wall particles get the
        rigid wall velocity u_w.  Default thickness: 2 rc for a channel / cavity, solid for an
        obstacle; a thickness below rc is refused."""
        if state.box.lengths != self.box.lengths:
            raise ValueError("CurvedWalls.carve: the state's box is not the walls' box")
        rc = float(rc)
        if not rc > 0:
            raise ValueError(f"CurvedWalls.carve: rc must be positive, got {rc!r}")
        if self.reflect_depth is None:
            self.reflect_depth = 0.5 * state.spacing
        x = state.x
        types = np.zeros(state.N, np.int32)
        keep = np.ones(state.N, bool)
        for w in self.walls:
            t = w.thickness
            if t is None and w.fluid == "inside":
                t = 2.0 * rc
            if t is not None and t < rc * (1 - 1e-12):
                raise ValueError(f"CurvedWalls.carve: {w.name} is {t:g} thick, thinner than rc = {rc:g}")
            self._check_fits(w, rc)
            s = w.signed_distance(x, self.box)
            inside = s <= 0.0
            if t is not None:
                keep &= ~(inside & (s <= -t))
            claim = inside & (types == 0) & keep
            types[claim] = w.wall_type
        nf = int(np.sum(keep & (types == 0)))
        if nf < 2:
            raise ValueError("CurvedWalls.carve: no fluid left between the walls")
        v = state.v[keep].copy()
        ty = types[keep]
        fl = ty == 0
        m = state.mass[keep]
        v[fl] -= (m[fl, None] * v[fl]).sum(0) / m[fl].sum()
        v[~fl] = 0.0
        names = (fluid_name,) + self.wall_names
        out = State(self.box, x[keep][:, : self.box.dim], v=v[:, : self.box.dim], mass=m, types=ty,
                    type_names=names)
        self._set_wall_velocities(out)
        return out

    def _check_fits(self, w, rc):
        """The periodic images of a wall must not meet the fluid: a channel's fluid is >= rc
        from its images' fluid (L >= 2 (R + rc) across the axis), an obstacle is smaller than
        the box (L > 2 R)."""
        axes = [a for a in range(self.box.dim) if not (isinstance(w, CylinderWall) and a == w.axis)]
        L = min(self.box.L[a] for a in axes)
        need = 2.0 * (w.radius + rc) if w.fluid == "inside" else 2.0 * w.radius
        if L < need * (1 - 1e-12) or (w.fluid == "outside" and L <= need):
            raise ValueError(f"CurvedWalls.carve: {w.name} (R = {w.radius:g}) needs box edges "
                             f"{'>=' if w.fluid == 'inside' else '>'} {need:g} across it, got {L:g}")

    def _set_wall_velocities(self, state, v=None):
        v = state.v if v is None else v
        for w in self.walls:
            mine = state.type == w.wall_type
            if mine.any():
                v[mine] = w.surface_velocity(state.x[mine], self.box)

    # ------------------------------------------------------------------ simulation hooks
    def attach(self, sim):
        """Freeze the wall types, set the wall velocities, reflect fluid at every drift."""
        self.set_time(sim.time)
        self._set_wall_velocities(sim.state)
        sim.set_frozen_types(set(sim.frozen_types) | set(self.wall_types))
        if self not in sim.drift_hooks:
            sim.drift_hooks.append(self)
        return self

    def before_drift(self, sim):
        """Rotating walls: drift their particles with the translation U only (pinned in the
        frame moving with the centre); their velocity is set back in :meth:`after_drift`."""
        st = sim.state
        self._v_drift = None
        for w in self.walls:
            if np.any(w.omega_vector != 0.0):
                mine = st.type == w.wall_type
                st.v[mine] = w.velocity
                self._v_drift = True

    def after_drift(self, sim):
        """Advance the centres, restore the rotating walls' velocities, reflect crossed fluid."""
        self.set_time(sim.time)
        st = sim.state
        if self._v_drift:
            for w in self.walls:
                if np.any(w.omega_vector != 0.0):
                    mine = st.type == w.wall_type
                    u = w.surface_velocity(st.x[mine], self.box)
                    st.v[mine] = u
                    if sim.predicted_velocities is not None:
                        sim.predicted_velocities[mine] = u
            self._v_drift = None
        for _ in range(4):  # a reflected particle may land in another wall (narrow gaps)
            if not self._reflect(st, sim.predicted_velocities):
                break

    def _reflect(self, st, vt) -> bool:
        fluid = st.type == 0
        any_hit = False
        h = self.reflect_depth or 0.0
        for w in self.walls:
            s = w.signed_distance(st.x, self.box)
            hit = np.nonzero(fluid & (s <= -h))[0]
            if hit.size == 0:
                continue
            any_hit = True
            w.reflections += int(self.counted_mask(hit).sum())
            x = st.x[hit]
            n = w.normal(x, self.box)
            depth = -h - s[hit]  # below the reflection surface s = -h
            xs = x + depth[:, None] * n  # the nearest point of the reflection surface
            u = w.surface_velocity(xs, self.box)
            xn = x + 2.0 * depth[:, None] * n
            xn, img = self.box.wrap(xn)
            st.x[hit] = xn
            st.image[hit] += img
            for arr in (st.v,) if vt is None else (st.v, vt):
                vn = np.einsum("ij,ij->i", arr[hit] - u, n)
                arr[hit] -= 2.0 * vn[:, None] * n
        return any_hit

    def fluid_outside(self, state) -> int:
        """Number of fluid particles on or beyond a reflection surface (s <= -reflect_depth; 0
        after every drift)."""
        fluid = state.type == 0
        bad = np.zeros(state.N, bool)
        h = self.reflect_depth or 0.0
        for w in self.walls:
            bad |= w.signed_distance(state.x, self.box) <= -h
        return int(np.sum(fluid & bad))

    def min_distance(self, state) -> float:
        """The smallest signed distance of a fluid particle to a wall surface [length] (negative:
        in a dimple of a rough wall, down to -reflect_depth)."""
        fluid = state.type == 0
        return float(min(w.signed_distance(state.x[fluid], self.box).min() for w in self.walls))

    def torques(self, state, f, spin_torques=None) -> np.ndarray:
        """(k, 3): the torque sum_{i in wall} [(x_i - c) x f_i + N_i] of the forces ``f`` on each
        wall's particles about its centre [force length] (a 2D torque is the z component);
        ``spin_torques``: the (N, 3) torques N_i on the particles' spins of a model with spins
        (:meth:`sdpd.models.PairModel.particle_torques`), None for none."""
        out = np.zeros((len(self.walls), 3))
        for k, w in enumerate(self.walls):
            mine = state.type == w.wall_type
            r = self.box.minimum_image(state.x[mine] - w.center)
            out[k] = np.cross(r, f[mine]).sum(axis=0)
            if spin_torques is not None:
                out[k] += spin_torques[mine].sum(axis=0)
        return out

    def to_dict(self):
        return {"type": "curved_walls", "walls": [w.to_dict() for w in self.walls],
                "reflect_depth": self.reflect_depth}

    def __repr__(self):
        return f"CurvedWalls({self.walls!r})"


class WallTorqueLogger(WallForceLogger):
    """The torque the fluid exerts on each wall about its centre, T_w = sum_{i in wall} [(x_i - c)
    x f_i + N_i] (:meth:`CurvedWalls.torques`; N_i the torque on a wall particle's spin, spin
    models only; the pair forces as :class:`sdpd.boundaries.walls.WallForceLogger`), every
    ``period`` steps [force length; a 2D torque is T_z].  ``rows``: (step, time, T_<wall 1>
    (3), ...); :meth:`mean` averages after a start step; ``filename`` (optional) gets the rows as
    CSV (columns Tx_<name>, Ty_<name>, Tz_<name>, ...)."""

    PREFIX = "T"

    def __init__(self, walls, period: int = 10, filename=None):
        if not isinstance(walls, CurvedWalls):
            raise TypeError(f"WallTorqueLogger: walls must be CurvedWalls, got {type(walls).__name__}")
        super().__init__(walls, period=period, filename=filename)
        self.walls = walls

    def _values(self, sim, f):
        spin = None if sim.sc is None else sim.model.particle_torques(sim.state, sim.sc)
        return self.walls.torques(sim.state, f, spin).ravel().tolist()


# ----------------------------------------------------------------------------- ready-made cases
def taylor_couette_velocity(r, R1, R2, omega1, omega2=0.0):
    """u_theta(r) = A r + B/r between coaxial cylinders R1 < R2 rotating at omega1, omega2:
    A = (omega2 R2^2 - omega1 R1^2)/(R2^2 - R1^2), B = (omega1 - omega2) R1^2 R2^2/(R2^2 - R1^2)
    (steady incompressible Stokes/Navier-Stokes, no end effects) [length/time]."""
    r = np.asarray(r, float)
    den = R2 * R2 - R1 * R1
    A = (omega2 * R2 * R2 - omega1 * R1 * R1) / den
    B = (omega1 - omega2) * R1 * R1 * R2 * R2 / den
    return A * r + B / r


def _lattice_state(lattice, n, spacing, rho0, kT, seed):
    from ..builders.lattice import fluid_state
    return fluid_state(lattice, n, spacing, rho0, kT=kT, seed=seed)


def taylor_couette_state(R1, R2, spacing, rho0, rc, omega1, omega2=0.0, kT=0.0, seed=0,
                         lattice="square", nz=None, outer_thickness=None):
    """Fluid between an inner cylinder (radius R1, solid, rotating at omega1) and an outer
    cylinder (radius R2, wall annulus R2..R2 + outer_thickness (default 2 rc), rotating at
    omega2) on a square (2D) or sc (3D, ``nz`` cells along the axis z) lattice of ``spacing``.
    The box edge is the smallest multiple of the spacing >= 2 (R2 + thickness) + 2 spacing, the
    axis at its centre.  Returns (State, CurvedWalls); types 0 fluid, 1 inner, 2 outer."""
    if not 0 < R1 < R2:
        raise ValueError(f"taylor_couette_state: need 0 < R1 < R2, got R1 = {R1!r}, R2 = {R2!r}")
    t = 2.0 * rc if outer_thickness is None else float(outer_thickness)
    n = int(math.ceil((2.0 * (R2 + t)) / spacing)) + 2
    if lattice == "square":
        cells = (n, n)
    elif lattice == "sc":
        if nz is None:
            raise ValueError("taylor_couette_state: give nz (cells along the axis) in 3D")
        cells = (n, n, int(nz))
    else:
        raise ValueError(f"taylor_couette_state: lattice must be 'square' or 'sc', got {lattice!r}")
    st = _lattice_state(lattice, cells, spacing, rho0, kT, seed)
    c = 0.5 * st.box.L
    walls = CurvedWalls(st.box, [
        CylinderWall(c, R1, fluid="outside", angular_velocity=omega1, name="inner"),
        CylinderWall(c, R2, fluid="inside", thickness=t, angular_velocity=omega2, name="outer")])
    return walls.carve(st, rc), walls


def pipe_state(R, length_cells, spacing, rho0, rc, kT=0.0, seed=0, thickness=None, velocity=0.0):
    """3D pipe of radius R along z on a simple-cubic lattice: fluid inside, wall annulus
    R..R + thickness (default 2 rc) translating along z at ``velocity``; periodic along z with
    ``length_cells`` cells.  Returns (State, CurvedWalls); types 0 fluid, 1 wall."""
    t = 2.0 * rc if thickness is None else float(thickness)
    n = int(math.ceil((2.0 * (R + t)) / spacing)) + 2
    st = _lattice_state("sc", (n, n, int(length_cells)), spacing, rho0, kT, seed)
    c = 0.5 * st.box.L
    walls = CurvedWalls(st.box, [CylinderWall(c, R, axis=2, fluid="inside", thickness=t,
                                              velocity=(0.0, 0.0, velocity), name="pipe")])
    return walls.carve(st, rc), walls
