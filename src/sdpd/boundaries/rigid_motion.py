"""Rigid-body kinematics of :mod:`sdpd.boundaries.bodies`: unit quaternions, the torque-free
rotation over a step, and the minimum image of a vector between a body and a particle in a
periodic box or across a Lees-Edwards boundary (docs/colloids.md).

Quaternions are (w, x, y, z) with w the scalar part; ``quaternion_matrix(q)`` is the rotation
R(q) with x_space = R(q) x_body.  The free rotation (:func:`free_rotation`) turns a body with
angular momentum L (space frame, constant without torque) and principal moments I:

* isotropic I (every 2D disc, a sphere cut about a lattice site): omega = I^-1 L is constant
  and q(t + dt) = q(t) dq, dq the rotation by ``|omega| dt`` about omega (exact);
* otherwise the symmetric splitting of Dullweber, Leimkuhler & McLachlan (J. Chem. Phys. 107,
  5840, 1997): exact rotations about the principal axes x, y, z by the angles
  (dt/2, dt/2, dt, dt/2, dt/2) x L_a/I_a of the body-frame L, which keeps L exactly and the
  energy to O(dt^2).
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

__all__ = ["quaternion_matrix", "quaternion_of_matrix", "quaternion_product", "free_rotation",
           "BodyImages", "cross3"]


def cross3(a, b) -> np.ndarray:
    """a x b of 3-vectors along the last axis, broadcast ((3,) with (n, 3), ...): the products
    and differences of ``np.cross`` in the same order, so the same bits, without its overhead
    on small arrays."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    out = np.empty(np.broadcast_shapes(a.shape, b.shape))
    out[..., 0] = a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1]
    out[..., 1] = a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2]
    out[..., 2] = a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]
    return out


def quaternion_matrix(q: np.ndarray) -> np.ndarray:
    """(K, 3, 3) rotation matrices of (K, 4) unit quaternions (w, x, y, z)."""
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1)], 1)


def quaternion_of_matrix(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (w, x, y, z) of a proper rotation matrix (Shepperd's method)."""
    t = np.trace(R)
    if t > 0:
        s = 2.0 * math.sqrt(1.0 + t)
        q = [0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s]
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
        q = [0.0] * 4
        q[0] = (R[k, j] - R[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (R[j, i] + R[i, j]) / s
        q[1 + k] = (R[k, i] + R[i, k]) / s
    q = np.array(q)
    return q / np.linalg.norm(q)


def quaternion_product(a, b):
    """a b for (K, 4) quaternions."""
    aw, ax, ay, az = a.T
    bw, bx, by, bz = b.T
    return np.stack([aw * bw - ax * bx - ay * by - az * bz, aw * bx + ax * bw + ay * bz - az * by,
                     aw * by - ax * bz + ay * bw + az * bx, aw * bz + ax * by - ay * bx + az * bw], -1)


def free_rotation(q, L, inertia, dim, dt):
    """(K, 4) orientations after a torque-free rotation over dt of bodies with orientations q,
    space-frame angular momenta L (K, 3) and principal moments ``inertia`` (K, 3) (module
    docstring); L is unchanged."""
    Q = quaternion_matrix(q)
    Lb = np.einsum("kji,kj->ki", Q, L)  # body frame
    iso = np.ptp(inertia, axis=1) <= 1e-12 * inertia.max(axis=1)
    if dim == 2:
        iso[:] = True  # rotation about z alone: exact
    q = q.copy()
    if iso.any():  # omega is constant: one rotation by |omega| dt about it, exact
        wb = Lb[iso] / inertia[iso]
        ang = np.linalg.norm(wb, axis=1) * dt
        axis = wb / np.maximum(np.linalg.norm(wb, axis=1), 1e-300)[:, None]
        dq = np.concatenate([np.cos(0.5 * ang)[:, None], np.sin(0.5 * ang)[:, None] * axis], axis=1)
        q[iso] = quaternion_product(q[iso], dq)
    if (~iso).any():
        q[~iso] = _dlm(q[~iso], Lb[~iso], inertia[~iso], dt)
    return q / np.linalg.norm(q, axis=1)[:, None]


def _dlm(q, Lb, inertia, dt):
    """The DLM sequence x/2, y/2, z, y/2, x/2 of rotations about the principal axes."""
    for a, frac in ((0, 0.5), (1, 0.5), (2, 1.0), (1, 0.5), (0, 0.5)):
        phi = frac * dt * Lb[:, a] / inertia[:, a]
        c, s = np.cos(phi), np.sin(phi)
        i, j = [(1, 2), (2, 0), (0, 1)][a]
        Li, Lj = Lb[:, i].copy(), Lb[:, j].copy()
        Lb[:, i] = c * Li + s * Lj  # the body-frame L seen from the frame rotated by phi
        Lb[:, j] = -s * Li + c * Lj
        dq = np.zeros((len(q), 4))
        dq[:, 0] = np.cos(0.5 * phi)
        dq[:, 1 + a] = np.sin(0.5 * phi)
        q = quaternion_product(q, dq)
    return q


class BodyImages:
    """Minimum images and wrapping for the bodies, in a periodic box or with a Lees-Edwards
    boundary (:class:`sdpd.boundaries.lees_edwards.LeesEdwards`, flow x, gradient y).

    Across the sheared boundary the image above the box is shifted by delta(t) in x and moves
    with gamma-dot L_y in x.  A vector d from a body centre R (in the box) to a particle x is
    then::

        s = round(d_y / L_y),  d_y -= s L_y,  d_x -= s delta,  then d_x, d_z periodic,

    and that image of the particle moves with v - s gamma-dot L_y x-hat.  Without shear (``le``
    None or inactive) it is the periodic minimum image and s = 0.
    """

    def __init__(self, box, le=None):
        self.box = box
        self.le = le if (le is not None and le.active) else None

    def minimum_image(self, d):
        """(d, s): the minimum-image vectors (n, 3) [length] and the image shifts s along y."""
        if self.le is None:
            return self.box.minimum_image(d), np.zeros(len(d))
        L = self.box.L
        d = np.array(d, dtype=np.float64, copy=True)
        s = np.round(d[:, 1] / L[1])
        d[:, 1] -= s * L[1]
        d[:, 0] -= s * self.le.offset(self.box)
        for a in (0, 2) if self.box.dim == 3 else (0,):
            d[:, a] -= L[a] * np.round(d[:, a] / L[a])
        return d, s

    def near(self, x, centres, reach):
        """Per body k, the indices of the rows of ``x`` (n, 3) whose minimum-image distance
        (:meth:`minimum_image`) to ``centres[k]`` is at most ``reach[k]`` (a list of int64
        arrays, ascending).  Compiled; it decides membership only (the caller recomputes the
        vectors of its members exactly), with a margin of 1e-9 reach so that no member is
        missed [length]."""
        L = self.box.L
        offset = 0.0 if self.le is None else self.le.offset(self.box)
        reach = np.asarray(reach, dtype=np.float64) * (1.0 + 1e-9)
        counts, flat = _near_centres(np.ascontiguousarray(x, dtype=np.float64),
                                     np.ascontiguousarray(centres, dtype=np.float64), reach,
                                     float(L[0]), float(L[1]), float(L[2]), self.box.dim,
                                     self.le is not None, offset)
        return np.split(flat, np.cumsum(counts)[:-1])

    def velocity_shift(self, s):
        """(n, 3): the velocity of the images s (:meth:`minimum_image`) relative to the box,
        -s gamma-dot L_y x-hat [length/time] (zeros without shear)."""
        out = np.zeros((len(s), 3))
        if self.le is not None:
            out[:, 0] = -s * self.le.velocity_jump(self.box)
        return out

    def wrap(self, p):
        """(x, image, s): positions p (n, 3) mapped into the box, their periodic image counts
        and, with shear, the y crossings s = floor(p_y/L_y) (x shifted by -s delta, image y = s;
        a particle there moves with v - s gamma-dot L_y in the box)."""
        if self.le is None:
            x, img = self.box.wrap(p)
            return x, img, np.zeros(len(p))
        L = self.box.L
        p = np.array(p, dtype=np.float64, copy=True)
        s = np.floor(p[:, 1] / L[1])
        p[:, 1] -= s * L[1]
        hi, lo = p[:, 1] >= L[1], p[:, 1] < 0.0  # exact at the edges, as Box.wrap
        p[:, 1] = np.where(hi, p[:, 1] - L[1], np.where(lo, p[:, 1] + L[1], p[:, 1]))
        s += hi.astype(np.float64) - lo.astype(np.float64)
        p[:, 0] -= s * self.le.offset(self.box)
        x, img = self.box.wrap(p)
        img[:, 1] = s.astype(np.int32)
        return x, img, s


@nb.njit(cache=True)
def _near_centres(x, centres, reach, Lx, Ly, Lz, dim, sheared, offset):
    """(counts (K,), indices grouped by centre): the rows of x within reach[k] of centre k, by
    the minimum image of :meth:`BodyImages.minimum_image` (the sheared one with ``offset``).
    Image numbers come from floor(d/L + 1/2), which differs from round-half-even only where
    both images are at the same distance L/2."""
    K, n = centres.shape[0], x.shape[0]
    ix, iy, iz = 1.0 / Lx, 1.0 / Ly, 1.0 / Lz
    counts = np.zeros(K, np.int64)
    hits = np.zeros(16, np.int64)  # grown as needed
    m = 0
    for k in range(K):
        rk = reach[k]
        r2max = rk * rk
        cx, cy, cz = centres[k, 0], centres[k, 1], centres[k, 2]
        for i in range(n):
            dy = x[i, 1] - cy
            s = math.floor(dy * iy + 0.5)
            dy -= s * Ly
            if dy > rk or dy < -rk:
                continue
            dx = x[i, 0] - cx
            if sheared:
                dx -= s * offset
            dx -= Lx * math.floor(dx * ix + 0.5)
            if dx > rk or dx < -rk:
                continue
            dz = 0.0
            if dim == 3:
                dz = x[i, 2] - cz
                dz -= Lz * math.floor(dz * iz + 0.5)
            if dx * dx + dy * dy + dz * dz <= r2max:
                if m == hits.shape[0]:
                    grown = np.zeros(2 * m, np.int64)
                    grown[:m] = hits
                    hits = grown
                hits[m] = i
                m += 1
                counts[k] += 1
    return counts, hits[:m]
