"""Rigid bodies of frozen particles that move with the fluid: spheres (discs in 2D) whose motion
is integrated from the forces the fluid exerts on them (docs/colloids.md).

A body is a set of particles of its own type, cut from the fluid's lattice like a
:class:`~sdpd.boundaries.curved.SphereWall` obstacle, that the particle integrator does not
kick (``Simulation.set_frozen_types``).  It carries the rigid-body state::

    R_b   centre of mass (unwrapped) [length],     V_b   its velocity [length/time],
    q_b   orientation (unit quaternion w, x, y, z), L_b   angular momentum about R_b [mass length^2/time],
    M_b = sum_k m_k,   I_b = sum_k m_k (b_k.b_k 1 - b_k b_k^T)  (principal moments, body frame),

and its particles sit at x_k = R_b + Q(q_b) b_k with velocity v_k = V_b + omega_b x (x_k - R_b),
omega_b = Q I_b^-1 Q^T L_b (b_k: body-frame positions, fixed).  The fluid sees the body through
the wall models (:class:`sdpd.models.WallSDPD`, :class:`~sdpd.models.WallCentralSDPD`,
:class:`~sdpd.models.WallSpinSDPD`): Morris no-slip at the sphere's surface ``|x - R_b| = a_b``
(the object is their ``walls``: signed distance, the bodies' angular velocities), intra-body
and body-body pairs exert nothing.  Each step, around velocity Verlet (lambda = 1/2)::

    before the drift   V += dt F/(2M),  L += dt T/2                       (half kick)
    after the drift    R += dt V;  q, L: the free rotation over dt          (drift)
                       x_k, v_k set from (R, q, V, omega); fluid inside a body reflected
    after the forces   V += dt F/(2M),  L += dt T/2;  v_k set               (half kick)

with F_b = sum_k f_k and T_b = sum_k (x_k - R_b) x f_k (+ the spin torques of spin SDPD) of the
latest pair pass and forces.  The free rotation is the symmetric splitting of Dullweber,
Leimkuhler & McLachlan (J. Chem. Phys. 107, 5840, 1997) about the principal axes (x/2, y/2, z,
y/2, x/2), which keeps L in the space frame exactly; a body with an isotropic inertia tensor (a
sphere cut from a cubic lattice about a site) and every 2D disc turn by ``|omega| dt`` about the
constant omega, which is exact.  Total momentum is then conserved to
round-off, and with central pair forces (or spins) so is the total angular momentum.  Thermal
fluctuations reach the bodies through the fluid's pair noise only.
"""
from __future__ import annotations

import math

import numpy as np

from ..row_log import RowLogger
from ..state import State
from .base import DriftHook
from .rigid_motion import BodyImages, cross3, free_rotation, quaternion_matrix, quaternion_of_matrix

__all__ = ["RigidSpheres", "RigidBodyLogger", "quaternion_matrix"]


class RigidSpheres(DriftHook):
    """Free rigid spheres (3D) or discs (2D) suspended in the fluid (module docstring).

    Parameters
    ----------
    box : Box
    centers : (K, D) array
        Initial centres [length].
    radii : float or (K,) array
        Radii a_b [length]: lattice sites with ``|x - c| <= a`` become the body's particles.
    velocities, angular_velocities : (K, 3) arrays, optional
        Initial V_b [length/time] and omega_b [1/time] (default 0; 2D: omega along z).
    names : sequence of str, optional
        Type names of the bodies' particles (default "body1", "body2", ...).
    reflect_depth : float, optional
        A fluid particle deeper than this inside a body is reflected [length] (default half
        the lattice spacing, as :class:`sdpd.boundaries.curved.CurvedWalls`).
    fixed : bool or (K,) bools, optional
        Bodies held in place (their V and L stay at their initial values; F and T are still
        measured): a drag measurement.  Default False.
    forces : (K, D) array, optional
        Constant external force on each body [force] (e.g. its weight minus buoyancy), added
        to its load; default 0.
    contact_stiffness, contact_range : float, optional
        Body-body contact repulsion: bodies a, b whose surfaces are closer than
        ``contact_range`` (gap ``h = |R_a - R_b| - a_a - a_b`` < range) push apart along the line of
        centres with the force k (range - h) [force]; k = ``contact_stiffness`` [force/length]
        (default 0: no contact force), range default one lattice spacing [length].  A central
        pair force: momentum and angular momentum are kept.

    Notes
    -----
    Use :meth:`carve` on a lattice fluid covering the box, then :meth:`attach` to the
    Simulation (after building it with a wall model whose ``walls`` is this object).
    """

    curved = True  # the wall models: the curved-wall pair function (rotation term, Omega columns)

    def __init__(self, box, centers, radii, velocities=None, angular_velocities=None, names=None,
                 reflect_depth=None, fixed=False, forces=None, contact_stiffness=0.0, contact_range=None):
        D = box.dim
        c = np.atleast_2d(np.asarray(centers, dtype=float))
        if c.ndim != 2 or c.shape[1] != D or c.shape[0] < 1:
            raise ValueError(f"RigidSpheres: centers must be (K, {D}), got shape {np.shape(centers)}")
        K = c.shape[0]
        a = np.broadcast_to(np.asarray(radii, dtype=float), (K,)).copy()
        if not np.all(np.isfinite(a) & (a > 0)):
            raise ValueError(f"RigidSpheres: radii must be positive and finite, got {radii!r}")
        self.box, self.dim, self.K = box, D, K
        self.R = np.zeros((K, 3))
        self.R[:, :D] = c
        self.radii = a
        self.V = self._vectors(velocities, "velocities")
        self._omega0 = self._vectors(angular_velocities, "angular_velocities")
        if D == 2 and (np.any(self.V[:, 2] != 0) or np.any(self._omega0[:, :2] != 0)):
            raise ValueError("RigidSpheres: in 2D a velocity has no z component and omega only one")
        self.names = tuple(names) if names is not None else tuple(f"body{k + 1}" for k in range(K))
        if len(self.names) != K:
            raise ValueError(f"RigidSpheres: {len(self.names)} names for {K} bodies")
        self.wall_types = tuple(range(1, K + 1))
        self.wall_names = self.names
        self.reflect_depth = None if reflect_depth is None else float(reflect_depth)
        self.reflections = 0
        self.min_gap_seen = math.inf  # the smallest min_gap() after any drift so far
        self.q = np.tile([1.0, 0.0, 0.0, 0.0], (K, 1))
        self.L = np.zeros((K, 3))
        self.M = np.zeros(K)
        self.inertia = np.zeros((K, 3))  # principal moments, body frame
        self._members = None  # per body: indices of its particles (after carve/attach)
        self._b = None  # body-frame positions of the particles of each body
        self.F = np.zeros((K, 3))
        self.T = np.zeros((K, 3))
        self.fixed = np.broadcast_to(np.asarray(fixed, dtype=bool), (K,)).copy()
        self.external_forces = self._vectors(forces, "forces")
        if D == 2 and np.any(self.external_forces[:, 2] != 0):
            raise ValueError("RigidSpheres: in 2D a force has no z component")
        self.contact_stiffness = float(contact_stiffness)
        if not (math.isfinite(self.contact_stiffness) and self.contact_stiffness >= 0):
            raise ValueError(f"RigidSpheres: contact_stiffness must be >= 0, got {contact_stiffness!r}")
        self.contact_range = None if contact_range is None else float(contact_range)
        self._images = BodyImages(box)  # periodic; attach() adds a simulation's Lees-Edwards shear
        self._reach = None  # rc + skin of the attached simulation (signed_distance)
        if self.contact_range is not None and not (math.isfinite(self.contact_range) and self.contact_range > 0):
            raise ValueError(f"RigidSpheres: contact_range must be > 0, got {contact_range!r}")

    def _vectors(self, v, name):
        out = np.zeros((self.K, 3))
        if v is not None:
            v = np.atleast_2d(np.asarray(v, dtype=float))
            if v.shape[0] not in (1, self.K) or v.shape[1] not in (self.dim, 3) or not np.isfinite(v).all():
                raise ValueError(f"RigidSpheres: {name} must be ({self.K}, {self.dim}) or (K, 3), got {v.shape}")
            out[:, : v.shape[1]] = v
        return out

    # ------------------------------------------------------------------ geometry for the models
    def signed_distance(self, state) -> np.ndarray:
        """s_i: fluid: distance to the nearest body surface ``|x - R_b| - a_b`` (at least 1e-6
        reflect_depth); body particle: ``-(a_b - |x - R_b|)`` of its own body, < 0 [length].

        Once attached, only the particles within a_b + rc + skin of body b are measured (rc the
        model's cutoff): a fluid particle farther from every body has no body particle within
        rc, so no pair reads its s, which is then rc + skin.  The others get the same value as
        from all bodies: a body beyond the reach is farther than rc, and a partner's body nearer.
        Before attach every particle is measured (an infinite reach)."""
        reach = math.inf if self._reach is None else self._reach
        s = np.full(state.N, reach)  # beyond every body's reach
        fluid = state.type == 0
        for k, idx in enumerate(self._images.near(state.x, self.R, self.radii + reach)):
            r, _ = self._images.minimum_image(state.x[idx] - self.R[k])
            sk = np.sqrt(np.einsum("ij,ij->i", r, r)) - self.radii[k]
            f = fluid[idx]
            s[idx[f]] = np.minimum(s[idx[f]], sk[f])
            mine = state.type[idx] == k + 1
            s[idx[mine]] = np.minimum(sk[mine], -1e-300)
        floor = 1e-6 * (self.reflect_depth or 0.0) or 1e-300
        s[fluid] = np.maximum(s[fluid], floor)
        return s

    def angular_velocities(self, state) -> np.ndarray:
        """(N, 3): omega_b of each body particle's body, 0 for the fluid [1/time]."""
        out = np.zeros((state.N, 3))
        om = self.angular_velocity()
        for k in range(self.K):
            out[state.type == k + 1] = om[k]
        return out

    def is_wall(self, state) -> np.ndarray:
        return state.type > 0

    def angular_velocity(self) -> np.ndarray:
        """(K, 3): omega_b = Q I^-1 Q^T L_b [1/time]."""
        Q = quaternion_matrix(self.q)
        Lb = np.einsum("kji,kj->ki", Q, self.L)
        return np.einsum("kij,kj->ki", Q, Lb / self.inertia)

    # ------------------------------------------------------------------ set-up
    def carve(self, state: State, fluid_name: str = "fluid") -> State:
        """A new State from a lattice fluid covering the box: sites with ``|x - c_b| <= a_b`` become
        body b's particles (type b + 1), the rest stays fluid with its mean velocity removed."""
        if state.box.lengths != self.box.lengths:
            raise ValueError("RigidSpheres.carve: the state's box is not the bodies' box")
        if self.reflect_depth is None:
            self.reflect_depth = 0.5 * state.spacing
        if self.contact_range is None:
            self.contact_range = float(state.spacing)
        types = np.zeros(state.N, np.int32)
        for k in range(self.K):
            if 2 * self.radii[k] >= min(self.box.L[: self.dim]):
                raise ValueError(f"RigidSpheres.carve: body {self.names[k]} (a = {self.radii[k]:g}) does not "
                                 f"fit in the box")
            r = self.box.minimum_image(state.x - self.R[k])
            inside = np.einsum("ij,ij->i", r, r) <= self.radii[k] ** 2
            if np.any(inside & (types > 0)):
                raise ValueError(f"RigidSpheres.carve: body {self.names[k]} overlaps another body")
            types[inside] = k + 1
        for k in range(self.K):
            if np.sum(types == k + 1) < 2:
                raise ValueError(f"RigidSpheres.carve: body {self.names[k]} holds fewer than 2 lattice sites; "
                                 f"make it larger than the spacing")
        v = state.v.copy()
        fl = types == 0
        if fl.any():
            v[fl] -= (state.mass[fl, None] * v[fl]).sum(0) / state.mass[fl].sum()
        out = State(self.box, state.x[:, : self.dim], v=v[:, : self.dim], mass=state.mass, types=types,
                    type_names=(fluid_name,) + self.names)
        self._set_up_bodies(out)
        self._place(out)
        return out

    def _set_up_bodies(self, state):
        """Mass, centre of mass, principal frame and body-frame positions from the particles."""
        self._members, self._b, self._ids = [], [], []
        for k in range(self.K):
            idx = np.nonzero(state.type == k + 1)[0]
            m = state.mass[idx]
            r = self.box.minimum_image(state.x[idx] - self.R[k])
            com = (m[:, None] * r).sum(0) / m.sum()
            self.R[k] += com
            r = r - com
            I = np.einsum("k,kij->ij", m, np.einsum("ki,ki->k", r, r)[:, None, None] * np.eye(3)
                          - r[:, :, None] * r[:, None, :])
            if self.dim == 2:  # only rotation about z: keep the lattice frame in the plane
                w, E = np.array([I[0, 0], I[1, 1], I[2, 2]]), np.eye(3)
            else:
                w, E = np.linalg.eigh(I)
                if np.linalg.det(E) < 0:
                    E[:, 0] = -E[:, 0]
            self.M[k], self.inertia[k] = m.sum(), w
            self.q[k] = quaternion_of_matrix(E)
            self._members.append(idx)
            self._ids.append(state.id[idx].copy())
            self._b.append(r @ E)  # body frame: x = R + E b
            # angular momentum from the initial angular velocity: L = E diag(I) E^T omega
            self.L[k] = E @ (w * (E.T @ self._omega0[k]))

    def attach(self, sim):
        """Freeze the bodies' particle types, put the particles at the rigid-body positions and
        velocities, register the drift hook."""
        st = sim.state
        if self._members is None:
            raise ValueError("RigidSpheres.attach: carve the state first (RigidSpheres.carve)")
        if any(len(idx) != int(np.sum(st.type == k + 1)) for k, idx in enumerate(self._members)):
            raise ValueError("RigidSpheres.attach: the simulation's state is not the carved one")
        if sim.integrator.needs_predicted_velocities:
            raise ValueError("RigidSpheres: the bodies are integrated with velocity Verlet; use lam = 0.5")
        self._images = BodyImages(self.box, sim.engine.lees_edwards)
        if self._images.le is not None and self.dim == 3 and self.box.L[1] <= 2.0 * self.radii.max():
            raise ValueError("RigidSpheres: a body must fit in the box across the sheared boundary")
        self._reindex(st)  # the particle order may have changed (cell sort)
        self._reach = float(sim.model.rc) + float(sim.engine.skin)
        sim.set_frozen_types(set(sim.frozen_types) | set(self.wall_types))
        self._place(st)
        if self not in sim.drift_hooks:
            sim.drift_hooks.append(self)
        return self

    def _reindex(self, st):
        """Each body's particle indices after a re-sort of the particles (found by global id)."""
        order = np.argsort(st.id)
        sorted_ids = st.id[order]
        members = []
        for ids in self._ids:
            pos = np.searchsorted(sorted_ids, ids)
            if np.any(pos >= len(sorted_ids)) or not np.array_equal(sorted_ids[np.minimum(pos, len(sorted_ids) - 1)], ids):
                raise ValueError("RigidSpheres: a body's particles are missing from the state")
            members.append(order[pos])
        self._members = members

    def _stale(self, st):
        return any(not np.array_equal(st.id[idx], ids) for idx, ids in zip(self._members, self._ids))

    def _place(self, st, positions=True):
        """x_k = R + Q b_k (wrapped, images counted; unless ``positions`` is False: after a kick
        only the velocities change), v_k = V + omega x (x_k - R)."""
        if self._stale(st):
            self._reindex(st)
        Q = quaternion_matrix(self.q)
        om = self.angular_velocity()
        sheared = self._images.le is not None
        for k, (idx, b) in enumerate(zip(self._members, self._b)):
            r = b @ Q[k].T
            if positions or sheared:
                wrapped, img, crossed = self._images.wrap(self.R[k] + r)
            if positions:
                st.x[idx] = wrapped
                st.image[idx] = img
            st.v[idx] = self.V[k] + cross3(om[k], r)
            if sheared:  # a particle across the sheared boundary moves with its image
                st.v[idx] += self._images.velocity_shift(crossed)

    # ------------------------------------------------------------------ forces and torques
    def loads(self, sim):
        """(F, T): (K, 3) force and torque about R_b on each body from the latest forces (pair
        forces, forces beside the model, and the spin torques of spin SDPD)."""
        st = sim.state
        if self._stale(st):
            self._reindex(st)
        spin = None if sim.sc is None else sim.model.particle_torques(st, sim.sc)
        F, T = np.zeros((self.K, 3)), np.zeros((self.K, 3))
        for k, idx in enumerate(self._members):
            r, _ = self._images.minimum_image(st.x[idx] - self.R[k])
            fk = sim.f[idx] if sim.f2 is None else sim.f[idx] + sim.f2[idx]
            F[k] = fk.sum(0)
            T[k] = cross3(r, fk).sum(0)
            if spin is not None:
                T[k] += spin[idx].sum(0)
        F += self.external_forces
        if self.contact_stiffness > 0 and self.K > 1:
            F += self.contact_forces()
        if self.dim == 2:
            F[:, 2] = 0.0
            T[:, :2] = 0.0
        return F, T

    def contact_forces(self) -> np.ndarray:
        """(K, 3): the contact repulsion k (range - h) e_ab on each body from the others whose
        gap h is below the range (constructor) [force]."""
        out = np.zeros((self.K, 3))
        rng = self.contact_range or 0.0
        for a in range(self.K):
            d, _ = self._images.minimum_image(self.R[a] - self.R[a + 1:])
            dist = np.sqrt(np.einsum("ij,ij->i", d, d))
            gap = dist - self.radii[a] - self.radii[a + 1:]
            near = np.nonzero(gap < rng)[0]
            for j in near:
                f = self.contact_stiffness * (rng - gap[j]) * d[j] / max(dist[j], 1e-300)
                out[a] += f
                out[a + 1 + j] -= f
        return out

    @property
    def images(self) -> BodyImages:
        """The periodic (and, in a sheared box, Lees-Edwards) images the body geometry uses:
        ``images.minimum_image(d)`` -> (d, s) [length, -]."""
        return self._images

    def _follow_shear(self, sim):
        """Use the Lees-Edwards boundary of ``sim`` (a restored run has a new one)."""
        if self._images.le is not sim.engine.lees_edwards:
            self._images = BodyImages(self.box, sim.engine.lees_edwards)

    def virial(self, sim) -> np.ndarray:
        """(3, 3) W_c = -sum_b sum_(k in b) r_k (x) f_k [energy]: the virial of the constraint
        forces that hold each body rigid (r_k = x_k - R_b, f_k the latest force on particle k),
        less their inertial part sum m_k r_k (x) a_k, which vanishes on average.  Added to the
        pair virial (:meth:`sdpd.Simulation.thermo`), it makes a fluid-body pair count as if it
        acted between the fluid particle and the body's centre, so the pressure tensor holds
        each body's stresslet."""
        st = sim.state
        if self._stale(st):
            self._reindex(st)
        self._follow_shear(sim)
        W = np.zeros((3, 3))
        for k, idx in enumerate(self._members):
            r, _ = self._images.minimum_image(st.x[idx] - self.R[k])
            fk = sim.f[idx] if sim.f2 is None else sim.f[idx] + sim.f2[idx]
            W -= np.einsum("ka,kb->ab", r, fk)
        return W

    def _kick(self, sim):
        h = 0.5 * sim.integrator.dt
        self._follow_shear(sim)
        self.F, self.T = self.loads(sim)
        free = ~self.fixed[:, None]
        self.V += np.where(free, h * self.F / self.M[:, None], 0.0)
        self.L += np.where(free, h * self.T, 0.0)

    # ------------------------------------------------------------------ the drift hook
    def before_drift(self, sim):
        self._kick(sim)
        self._place(sim.state, positions=False)

    def after_drift(self, sim):
        self._follow_shear(sim)
        dt = sim.integrator.dt
        self.R += dt * self.V
        if self._images.le is not None:
            self._cross_sheared_boundary()
        self.q = free_rotation(self.q, self.L, self.inertia, self.dim, dt)
        self._place(sim.state)
        self._reflect(sim.state)
        if self.K > 1:
            self.min_gap_seen = min(self.min_gap_seen, self.min_gap())

    def _cross_sheared_boundary(self):
        """A centre that left [0, L_y) crosses the Lees-Edwards boundary as a particle does:
        y -= s L_y, x -= s delta, V_x -= s gamma-dot L_y, s = floor(y / L_y)."""
        Ly = self.box.L[1]
        s = np.floor(self.R[:, 1] / Ly)
        if not s.any():
            return
        self.R[:, 1] -= s * Ly
        self.R[:, 1] = np.where(self.R[:, 1] >= Ly, self.R[:, 1] - Ly, self.R[:, 1])
        self.R[:, 0] -= s * self._images.le.offset(self.box)
        self.V += self._images.velocity_shift(s)

    def min_gap(self) -> float:
        """The smallest surface gap ``|R_a - R_b| - a_a - a_b`` between two bodies [length]
        (negative: they overlap; inf for one body)."""
        best = math.inf
        for a in range(self.K - 1):
            d, _ = self._images.minimum_image(self.R[a] - self.R[a + 1:])
            gap = np.sqrt(np.einsum("ij,ij->i", d, d)) - self.radii[a] - self.radii[a + 1:]
            best = min(best, float(gap.min()))
        return best

    def after_forces(self, sim):
        self._kick(sim)
        self._place(sim.state, positions=False)

    def _reflect(self, st):
        """Fluid deeper than reflect_depth inside a body: mirrored about the reflection surface,
        its velocity reflected in the body's frame; the momentum change goes to the body."""
        h = self.reflect_depth or 0.0
        fluid = st.type == 0
        om = self.angular_velocity()
        for k in range(self.K):  # candidates: within a_b (after the earlier bodies' reflections)
            cand = self._images.near(st.x, self.R[k:k + 1], self.radii[k:k + 1])[0]
            r, shift = self._images.minimum_image(st.x[cand] - self.R[k])
            rho = np.sqrt(np.einsum("ij,ij->i", r, r))
            inside = np.nonzero(fluid[cand] & (rho - self.radii[k] <= -h))[0]
            if inside.size == 0:
                continue
            hit = cand[inside]
            r, shift, rho = r[inside], shift[inside], rho[inside]
            v_seen = st.v[hit] + self._images.velocity_shift(shift)  # the image near R_b
            self.reflections += int(hit.size)
            n = r / np.maximum(rho, 1e-300)[:, None]
            depth = (self.radii[k] - h) - rho  # below the reflection surface
            rs = r + depth[:, None] * n  # its nearest point, relative to R_b
            u = self.V[k] + cross3(om[k], rs)
            xn, img, crossed = self._images.wrap(st.x[hit] + 2.0 * depth[:, None] * n)
            st.x[hit] = xn
            st.image[hit] += img.astype(st.image.dtype)
            vn = np.einsum("ij,ij->i", v_seen - u, n)
            dv = -2.0 * vn[:, None] * n
            st.v[hit] += dv
            if self._images.le is not None:
                st.v[hit] += self._images.velocity_shift(crossed)
            J = st.mass[hit, None] * dv  # impulse on the fluid; minus it on the body
            if not self.fixed[k]:
                self.V[k] -= J.sum(0) / self.M[k]
                self.L[k] -= cross3(rs, J).sum(0)
        if self.dim == 2:
            self.V[:, 2] = 0.0
            self.L[:, :2] = 0.0

    # ------------------------------------------------------------------ checkpoints
    def frame_log(self, sim, order) -> dict:
        """The bodies in a GSD frame (HOOMD's names where it has them): ``particles/body``, each
        row's body index (-1: fluid), and K rows of ``bodies/position`` (the centre, wrapped into
        the centred box as the particles are) with ``bodies/image``, ``orientation`` (unit
        quaternion (s, x, y, z), body frame to lab), ``moment_inertia`` (principal moments),
        ``mass``, ``velocity``, ``angular_velocity``, ``angular_momentum`` (lab frame) and the
        ``force`` and ``torque`` (about the centre) of the latest step."""
        st = sim.state
        if self._stale(st):
            self._reindex(st)
        body = np.full(st.N, -1, np.int32)
        for k, idx in enumerate(self._members):
            body[idx] = k
        D, L = self.dim, np.asarray(self.box.L, float)[: self.dim]
        image = np.zeros((self.K, 3), np.int32)
        image[:, :D] = np.floor(self.R[:, :D] / L)
        position = self.R.copy()
        position[:, :D] -= image[:, :D] * L + 0.5 * L
        return {"particles/body": body[order], "bodies/position": position, "bodies/image": image,
                "bodies/orientation": self.q.copy(), "bodies/moment_inertia": self.inertia.copy(),
                "bodies/mass": self.M.copy(), "bodies/velocity": self.V.copy(),
                "bodies/angular_velocity": self.angular_velocity(), "bodies/angular_momentum": self.L.copy(),
                "bodies/force": self.F.copy(), "bodies/torque": self.T.copy()}

    def saved_arrays(self) -> dict:
        """The bodies' state as arrays, for ``save_checkpoint(sim, path, extras={"bodies": ...})``:
        R, V, q, L, masses, principal moments, the fixed flags, the particles' global ids and
        body-frame positions (concatenated, with the count per body) and the reflections."""
        return {"R": self.R.copy(), "V": self.V.copy(), "q": self.q.copy(), "L": self.L.copy(),
                "M": self.M.copy(), "inertia": self.inertia.copy(), "fixed": self.fixed.astype(np.int64),
                "counts": np.array([len(i) for i in self._ids], dtype=np.int64),
                "ids": np.concatenate(self._ids).astype(np.int64), "b": np.concatenate(self._b),
                "reflections": np.array([self.reflections], dtype=np.int64),
                "min_gap_seen": np.array([self.min_gap_seen])}

    def restore_arrays(self, arrays: dict, sim=None) -> None:
        """Continue from :meth:`saved_arrays` (a run restarted with ``load_checkpoint(...,
        drift_hooks=[bodies])`` and :func:`sdpd.io.read_checkpoint_extras`); the particles are
        found again by global id in ``sim.state`` (or at the first use)."""
        counts = np.asarray(arrays["counts"], dtype=np.int64)
        if len(counts) != self.K:
            raise ValueError(f"RigidSpheres.restore_arrays: {len(counts)} saved bodies for {self.K}")
        for name in ("R", "V", "q", "L", "M", "inertia"):
            setattr(self, name, np.array(arrays[name], dtype=np.float64))
        self.fixed = np.asarray(arrays["fixed"]).astype(bool)
        cuts = np.cumsum(counts)[:-1]
        self._ids = [a.astype(np.int64) for a in np.split(np.asarray(arrays["ids"]), cuts)]
        self._b = [np.array(a, dtype=np.float64) for a in np.split(np.asarray(arrays["b"]), cuts)]
        self.reflections = int(np.asarray(arrays["reflections"])[0])
        self.min_gap_seen = float(np.asarray(arrays["min_gap_seen"])[0])
        self._members = [np.zeros(0, np.int64)] * self.K
        if sim is not None:
            self._reindex(sim.state)

    # ------------------------------------------------------------------ observables
    def momentum(self) -> np.ndarray:
        """sum_b M_b V_b [mass length/time] (3,)."""
        return (self.M[:, None] * self.V).sum(0)

    def angular_momentum(self, origin) -> np.ndarray:
        """sum_b [M_b (R_b - origin) x V_b + L_b] [mass length^2/time] (3,), R_b unwrapped."""
        o = np.zeros(3)
        o[: len(origin)] = origin
        return (self.M[:, None] * np.cross(self.R - o, self.V)).sum(0) + self.L.sum(0)

    def kinetic_energy(self) -> float:
        """sum_b [M_b V_b^2/2 + L_b . omega_b/2] [energy]."""
        return float(0.5 * np.sum(self.M * np.einsum("ki,ki->k", self.V, self.V))
                     + 0.5 * np.sum(self.L * self.angular_velocity()))

    def to_dict(self):
        return {"type": "rigid_spheres", "radii": self.radii.tolist(), "names": list(self.names),
                "reflect_depth": self.reflect_depth, "fixed": self.fixed.tolist(),
                "contact_stiffness": self.contact_stiffness, "contact_range": self.contact_range}

    def __repr__(self):
        return f"RigidSpheres(K={self.K}, radii={self.radii.tolist()})"


class RigidBodyLogger(RowLogger):
    """Every ``period`` steps, one row per body: step, time, body, R (unwrapped), V, q (w, x, y,
    z), omega, F, T (the loads of the latest forces) [length, length/time, -, 1/time, force,
    force length].  ``rows`` holds them; ``filename`` (optional) gets them as CSV
    (:class:`sdpd.row_log.RowLogger`)."""

    COLUMNS = ("step", "time", "body", "x", "y", "z", "vx", "vy", "vz", "qw", "qx", "qy", "qz",
               "wx", "wy", "wz", "Fx", "Fy", "Fz", "Tx", "Ty", "Tz")
    INT_COLUMNS = (0, 2)

    def __init__(self, bodies, period: int = 10, filename=None):
        if not isinstance(bodies, RigidSpheres):
            raise TypeError(f"RigidBodyLogger: bodies must be RigidSpheres, got {type(bodies).__name__}")
        if isinstance(period, bool) or not isinstance(period, int) or period < 1:
            raise ValueError(f"RigidBodyLogger: period must be an integer >= 1, got {period!r}")
        self.bodies, self.period = bodies, period
        self._init_rows(filename)

    def act(self, sim):
        b = self.bodies
        F, T = b.loads(sim)
        om = b.angular_velocity()
        self._log([[sim.step, sim.time, k, *b.R[k], *b.V[k], *b.q[k], *om[k], *F[k], *T[k]] for k in range(b.K)])
