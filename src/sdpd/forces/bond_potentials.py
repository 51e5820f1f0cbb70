"""Bonded forces (polymer chains): the compiled loops and the parameter objects.

Two-body bonds between the particles a, b of each bond, r_ab = x_a - x_b (minimum image),
r = ``|r_ab|``, and the force on a, f_ab = -dU/dr r_ab / r (f_ba = -f_ab):

* :class:`HarmonicBond` -- U(r) = (k/2) (r - r0)^2, k [energy/length^2], r0 [length]
  (the textbook harmonic spring, e.g. Allen & Tildesley, *Computer Simulation of Liquids*,
  2nd ed., OUP 2017, Sec. 1.3.3; Doi & Edwards, *The Theory of Polymer Dynamics*, OUP 1986,
  Ch. 4 for the Rouse/Gaussian chain with r0 = 0):

      f_ab = -k (r - r0) r_ab / r                     (f_ab = -k r_ab when r0 = 0)

* :class:`FENEBond` -- the finitely extensible nonlinear elastic spring (Warner, Ind. Eng.
  Chem. Fundam. 11, 379 (1972); Bird, Curtiss, Armstrong & Hassager, *Dynamics of Polymeric
  Liquids*, Vol. 2, 2nd ed., Wiley 1987, Sec. 13.5), k [energy/length^2], R0 = ``r_max``
  [length], plus optionally the repulsive Weeks-Chandler-Andersen core of the Kremer-Grest
  bead-spring model (Kremer & Grest, J. Chem. Phys. 92, 5057 (1990): k = 30 eps/sigma^2,
  R0 = 1.5 sigma), eps [energy], sigma [length]:

      U_FENE = -(k/2) R0^2 ln(1 - (r/R0)^2),           r < R0
      U_WCA  = 4 eps [(sigma/r)^12 - (sigma/r)^6] + eps,   r < 2^(1/6) sigma (0 beyond)
      f_ab   = [-k / (1 - (r/R0)^2) + (24 eps / r^2) (2 (sigma/r)^12 - (sigma/r)^6)] r_ab

  A bond with r >= R0 has no finite energy: the loop adds nothing and :func:`bond_forces`
  raises :class:`BondOverstretched` (too large a time step, or an initial configuration with
  bonds longer than R0).

Three-body angles (i, j, k), j the vertex, r_1 = x_i - x_j, r_2 = x_k - x_j (minimum images),
n = r_1 x r_2, theta = ``atan2(|n|, r_1 . r_2)`` in [0, pi]:

* :class:`HarmonicAngle` -- U = (k/2) (theta - theta0)^2, k [energy/rad^2], theta0 [rad]
  in [0, pi] (the textbook harmonic bending potential, e.g. Allen & Tildesley, Sec. 1.3.3)::

      f_i = k (theta - theta0) (n^ x r_1) / |r_1|^2,   f_k = k (theta - theta0) (r_2 x n^) / |r_2|^2,
      f_j = -(f_i + f_k),   n^ = n / |n|

  (``n^ x r_1 / |r_1|`` is the unit vector perpendicular to r_1 in the plane, towards r_2: the
  force closes the angle when theta > theta0).  theta from atan2 is accurate near 0 and pi,
  where acos of the cosine loses half the digits.  **Choice at sin theta = 0** (collinear
  i, j, k, or an arm of zero length): the plane, hence the direction of the force, is
  undefined; the force is set to zero when sin theta <= 1e-10 (``_SIN_MIN``; theta from
  0 or pi by less than 1e-10 rad).  For theta0 = pi (resp. 0) this is the limit of the force
  itself (``|f_i| = k |theta - theta0| / |r_1|`` -> 0).  For any other theta0 the straight (folded)
  configuration is the tip of a cone of U: every perpendicular displacement lowers U, the
  gradient does not exist, and zero (the mean over the directions) is the symmetric choice;
  the unstable equilibrium is left at the first perturbation.  The energy is always
  (k/2) (theta - theta0)^2.

Conventions (as in the pair passes): positions x (N, 3) float64 wrapped into [0, L) (2D
states have z = 0: every force then has f_z = 0); L the box edges (L_x, L_y, L_z) or, with
Lees-Edwards shear, the 5-vector (L_x, L_y, L_z, delta, gamma-dot L_y): the y image is taken
first, s_y = [d_y > L_y/2] - [d_y < -L_y/2], d_y -= s_y L_y, d_x -= s_y delta, then the x and z
minimum images.  A bond (arm) must be shorter than half the box (the minimum image is the
bonded neighbour); FENE guarantees it when R0 < L/2.

The loops are serial and add the forces in bond-list order: the result, bit for bit, depends
on the list and on each particle's coordinates only -- not on the thread count nor on the row
order of the particles.  The caller maps global particle ids to rows (the engine re-sorts the
rows) and passes ``ids`` to name the particles in error messages.

Virial W^{ab} [energy] (the bonded part of the pressure tensor, P_bond = W / V):
bonds  sum_b r_ab^a f_ab^b (symmetric, the forces are central); angles
sum (r_1^a f_i^b + r_2^a f_k^b).  For a configuration that does not cross the box both equal
sum_i x_i^a f_i^b of the forces the call added.
"""
from __future__ import annotations

import abc
import math

import numba as nb
import numpy as np

from ..errors import SimulationError
from ..physics import FASTMATH

__all__ = ["BondedPotential", "HarmonicBond", "FENEBond", "HarmonicAngle", "BondOverstretched", "bond_forces",
           "angle_forces", "potential_from_dict"]

_WCA_RC2 = 2.0 ** (1.0 / 3.0)   # (2^(1/6))^2: the WCA cut-off squared over sigma^2
_SIN_MIN = 1e-10                # sin theta below which an angle's force is set to zero


class BondOverstretched(SimulationError):
    """A finitely extensible bond (FENE, worm-like) reached r >= its maximum (its energy is
    infinite).  Attributes: ``bond`` (index in the bond list), ``ids`` (the two particles' global
    ids, or rows when no ids were given), ``r`` and ``r_max`` [length]; ``step`` (the time step,
    set by the simulation, else None)."""

    def __init__(self, bond, ids, r, r_max, named_by="id", kind="FENE", step=None):
        self.bond, self.ids, self.r, self.r_max = int(bond), (int(ids[0]), int(ids[1])), float(r), float(r_max)
        self.named_by, self.kind, self.step = named_by, kind, step
        at = "" if step is None else f" at step {int(step)}"
        super().__init__(
            f"{kind} bond {self.bond} between particles {named_by} {self.ids[0]} and {named_by} {self.ids[1]} "
            f"is overstretched{at}: r = {self.r:.6g} >= R0 = {self.r_max:.6g} (infinite energy; "
            f"too large a time step, or bonds longer than R0 in the initial configuration)")

    def at_step(self, step) -> "BondOverstretched":
        """The same error, naming the time step ``step``."""
        return BondOverstretched(self.bond, self.ids, self.r, self.r_max, self.named_by, self.kind, step)


class BondedPotential(abc.ABC):
    """The interface of a bond or angle potential (one parameter set per type).

    ``arity`` (2 for bonds, 3 for angles), ``n_types``, ``kind`` (a name for messages);
    ``_loop(x, L, rows, types, f)`` adds the forces in list order and returns (energy, virial,
    bad), bad the index of the first tuple without a finite energy (then nothing was added;
    the potential has ``r_max``) or -1; ``to_dict()`` (with ``"type"``)."""

    arity: int = 2
    n_types: int = 1
    kind: str = "bond"

    @abc.abstractmethod
    def _loop(self, x, L, rows, types, f):
        """Add the forces; (energy [energy], virial (3, 3) [energy], bad index or -1)."""

    @abc.abstractmethod
    def to_dict(self) -> dict:
        """Parameters with ``"type"`` (a key of the registry of :func:`potential_from_dict`)."""


# ----------------------------------------------------------------------------- parameters
def _per_type(owner, **values):
    """Each value as a 1-D float64 array, one entry per type; a scalar is repeated to the length
    of the sequences (all sequences must have the same length, at least 1)."""
    arrays, n = {}, None
    for name, v in values.items():
        try:
            a = np.array(v, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError(f"{owner}: {name} must be a number or a 1-D sequence of numbers, got {v!r}") from None
        if a.ndim > 1:
            raise ValueError(f"{owner}: {name} must be a scalar or 1-D (one entry per type), got shape {a.shape}")
        if a.ndim == 1:
            if a.size == 0:
                raise ValueError(f"{owner}: {name} is empty (give one entry per type)")
            if n is not None and a.size != n:
                raise ValueError(f"{owner}: one entry per type: the sequences have mismatched lengths "
                                 f"({', '.join(f'{k}: {np.size(x)}' for k, x in arrays.items() if np.ndim(x))}, "
                                 f"{name}: {a.size})")
            n = a.size
        if not np.all(np.isfinite(a)):
            raise ValueError(f"{owner}: {name} must be finite, got {v!r}")
        arrays[name] = a
    n = 1 if n is None else n
    return [np.ascontiguousarray(np.broadcast_to(a, (n,))) for a in arrays.values()]


def _require(owner, name, a, ok, what):
    if not np.all(ok):
        raise ValueError(f"{owner}: {name} must be {what}, got {a.tolist()}")


class HarmonicBond(BondedPotential):
    """Harmonic bond U(r) = (k/2) (r - r0)^2 per bond type.

    Parameters
    ----------
    k : float or sequence
        Spring constant [energy/length^2], >= 0; one entry per bond type (a scalar is repeated).
    r0 : float or sequence
        Rest length [length], >= 0 (0: the Gaussian/Rouse spring).
    """

    arity = 2
    kind = "harmonic"

    def __init__(self, k, r0):
        self.k, self.r0 = _per_type("HarmonicBond", k=k, r0=r0)
        _require("HarmonicBond", "k", self.k, self.k >= 0.0, ">= 0")
        _require("HarmonicBond", "r0", self.r0, self.r0 >= 0.0, ">= 0")
        self.n_types = int(self.k.size)

    def _loop(self, x, L, rows, types, f):
        return _harmonic_bonds(x, L, rows, types, self.k, self.r0, f)

    def to_dict(self) -> dict:
        return {"type": "harmonic", "k": self.k.tolist(), "r0": self.r0.tolist()}

    def __repr__(self):
        return f"HarmonicBond(k={self.k.tolist()}, r0={self.r0.tolist()})"


class FENEBond(BondedPotential):
    """FENE bond U = -(k/2) R0^2 ln(1 - (r/R0)^2), optionally plus the WCA core
    4 eps [(sigma/r)^12 - (sigma/r)^6] + eps for r < 2^(1/6) sigma (Kremer & Grest 1990).

    Parameters
    ----------
    k : float or sequence
        Spring constant [energy/length^2], >= 0; one entry per bond type.
    r_max : float or sequence
        Maximum extension R0 [length], > 0.
    epsilon : float or sequence, optional
        WCA depth [energy], >= 0 (default 0: no core).
    sigma : float or sequence, optional
        WCA diameter [length], > 0 (default 1).  Kremer-Grest: k = 30 eps/sigma^2, R0 = 1.5 sigma.
    """

    arity = 2
    kind = "FENE"

    def __init__(self, k, r_max, epsilon=0.0, sigma=1.0):
        self.k, self.r_max, self.epsilon, self.sigma = _per_type(
            "FENEBond", k=k, r_max=r_max, epsilon=epsilon, sigma=sigma)
        _require("FENEBond", "k", self.k, self.k >= 0.0, ">= 0")
        _require("FENEBond", "r_max", self.r_max, self.r_max > 0.0, "> 0")
        _require("FENEBond", "epsilon", self.epsilon, self.epsilon >= 0.0, ">= 0")
        _require("FENEBond", "sigma", self.sigma, self.sigma > 0.0, "> 0")
        self.n_types = int(self.k.size)

    def _loop(self, x, L, rows, types, f):
        return _fene_bonds(x, L, rows, types, self.k, self.r_max, self.epsilon, self.sigma, f)

    def to_dict(self) -> dict:
        return {"type": "fene", "k": self.k.tolist(), "r_max": self.r_max.tolist(),
                "epsilon": self.epsilon.tolist(), "sigma": self.sigma.tolist()}

    def __repr__(self):
        return (f"FENEBond(k={self.k.tolist()}, r_max={self.r_max.tolist()}, "
                f"epsilon={self.epsilon.tolist()}, sigma={self.sigma.tolist()})")


class HarmonicAngle(BondedPotential):
    """Harmonic bending U = (k/2) (theta - theta0)^2, theta the angle at the vertex j of (i, j, k).

    Parameters
    ----------
    k : float or sequence
        Bending constant [energy/rad^2], >= 0; one entry per angle type.
    theta0 : float or sequence
        Rest angle [rad], in [0, pi] (pi: a straight chain is the minimum).
    """

    arity = 3
    kind = "harmonic angle"

    def __init__(self, k, theta0):
        self.k, self.theta0 = _per_type("HarmonicAngle", k=k, theta0=theta0)
        _require("HarmonicAngle", "k", self.k, self.k >= 0.0, ">= 0")
        _require("HarmonicAngle", "theta0", self.theta0, (self.theta0 >= 0.0) & (self.theta0 <= math.pi),
                 "in [0, pi] (radians)")
        self.n_types = int(self.k.size)

    def _loop(self, x, L, rows, types, f):
        return _harmonic_angles(x, L, rows, types, self.k, self.theta0, f)

    def to_dict(self) -> dict:
        return {"type": "harmonic_angle", "k": self.k.tolist(), "theta0": self.theta0.tolist()}

    def __repr__(self):
        return f"HarmonicAngle(k={self.k.tolist()}, theta0={self.theta0.tolist()})"


_BY_NAME = {"harmonic": HarmonicBond, "fene": FENEBond, "harmonic_angle": HarmonicAngle}


def potential_from_dict(d: dict):
    """The potential of a :meth:`to_dict` dictionary (checkpoints, case files)."""
    d = dict(d)
    name = d.pop("type", None)
    if name not in _BY_NAME:
        raise ValueError(f"bonded potential: unknown type {name!r}; known: {sorted(_BY_NAME)}")
    return _BY_NAME[name](**d)


# ----------------------------------------------------------------------------- compiled loops
@nb.njit(cache=True, inline="always", fastmath=FASTMATH)
def _separation(x, L, a, b):
    """Minimum-image x_a - x_b (the pair passes' convention; L of size 5: Lees-Edwards)."""
    dx = x[a, 0] - x[b, 0]
    dy = x[a, 1] - x[b, 1]
    dz = x[a, 2] - x[b, 2]
    L0 = L[0]
    L1 = L[1]
    L2 = L[2]
    h0 = 0.5 * L0
    h1 = 0.5 * L1
    h2 = 0.5 * L2
    if L.shape[0] >= 5:
        sy = (1.0 if dy > h1 else 0.0) - (1.0 if dy < -h1 else 0.0)
        dy -= sy * L1
        dx -= sy * L[3]
    else:
        dy -= (L1 if dy > h1 else 0.0) - (L1 if dy < -h1 else 0.0)
    dx -= (L0 if dx > h0 else 0.0) - (L0 if dx < -h0 else 0.0)
    dz -= (L2 if dz > h2 else 0.0) - (L2 if dz < -h2 else 0.0)
    return dx, dy, dz


@nb.njit(cache=True, inline="always", fastmath=FASTMATH)
def _add_central(f, W, a, b, c, dx, dy, dz):
    """f_a += c r_ab, f_b -= c r_ab, W += c r_ab r_ab (symmetric bit for bit)."""
    fx = c * dx
    fy = c * dy
    fz = c * dz
    f[a, 0] += fx
    f[a, 1] += fy
    f[a, 2] += fz
    f[b, 0] -= fx
    f[b, 1] -= fy
    f[b, 2] -= fz
    xy = c * (dx * dy)
    xz = c * (dx * dz)
    yz = c * (dy * dz)
    W[0, 0] += c * (dx * dx)
    W[1, 1] += c * (dy * dy)
    W[2, 2] += c * (dz * dz)
    W[0, 1] += xy
    W[1, 0] += xy
    W[0, 2] += xz
    W[2, 0] += xz
    W[1, 2] += yz
    W[2, 1] += yz


@nb.njit(cache=True, fastmath=FASTMATH)
def _harmonic_bonds(x, L, rows, btype, k, r0, f):
    """Harmonic bonds: adds f_ab = -k (r - r0) r_ab / r to f[a] (minus to f[b]) in list order.
    Returns (energy [energy], virial W (3, 3) [energy], -1).  At r = 0 with r0 > 0 the
    direction is undefined: no force (the energy is k r0^2 / 2)."""
    W = np.zeros((3, 3))
    e = 0.0
    for q in range(rows.shape[0]):
        a = rows[q, 0]
        b = rows[q, 1]
        t = btype[q]
        dx, dy, dz = _separation(x, L, a, b)
        r = math.sqrt(dx * dx + dy * dy + dz * dz)
        kt = k[t]
        rt = r0[t]
        e += 0.5 * kt * (r - rt) * (r - rt)
        if rt == 0.0:
            c = -kt
        elif r > 0.0:
            c = -kt * (r - rt) / r
        else:
            c = 0.0
        _add_central(f, W, a, b, c, dx, dy, dz)
    return e, W, -1


@nb.njit(cache=True, fastmath=FASTMATH)
def _fene_bonds(x, L, rows, btype, k, r_max, eps, sigma, f):
    """FENE (+ WCA) bonds: adds f_ab = [-k/(1 - r^2/R0^2) + 24 eps/r^2 (2 (s/r)^12 - (s/r)^6)] r_ab
    (WCA part for r^2 < 2^(1/3) s^2 only) in list order.  Returns (energy, virial W (3, 3), bad):
    bad = the index of the first bond with r >= R0, in which case nothing was added to f
    (energy and W are then 0), else -1."""
    W = np.zeros((3, 3))
    for q in range(rows.shape[0]):  # check first: no force at all when a bond is overstretched
        dx, dy, dz = _separation(x, L, rows[q, 0], rows[q, 1])
        rm = r_max[btype[q]]
        r2 = dx * dx + dy * dy + dz * dz
        u = r2 / (rm * rm)  # the same expression as below
        if not (u < 1.0):
            return 0.0, W, q
    e = 0.0
    for q in range(rows.shape[0]):
        a = rows[q, 0]
        b = rows[q, 1]
        t = btype[q]
        dx, dy, dz = _separation(x, L, a, b)
        r2 = dx * dx + dy * dy + dz * dz
        rm = r_max[t]
        u = r2 / (rm * rm)  # < 1 (checked)
        e -= 0.5 * k[t] * rm * rm * math.log1p(-u)
        c = -k[t] / (1.0 - u)
        et = eps[t]
        if et > 0.0:
            s2 = sigma[t] * sigma[t]
            if r2 < _WCA_RC2 * s2:
                sr2 = s2 / r2
                sr6 = sr2 * sr2 * sr2
                e += 4.0 * et * (sr6 * sr6 - sr6) + et
                c += 24.0 * et * sr6 * (2.0 * sr6 - 1.0) / r2
        _add_central(f, W, a, b, c, dx, dy, dz)
    return e, W, -1


@nb.njit(cache=True, fastmath=FASTMATH)
def _harmonic_angles(x, L, rows, atype, k, theta0, f):
    """Harmonic angles (i, j, k), j the vertex: adds f_i = k (theta - theta0) (n^ x r_1)/r_1^2,
    f_k = k (theta - theta0) (r_2 x n^)/r_2^2, f_j = -(f_i + f_k), in list order; no force when
    sin theta <= _SIN_MIN (module docstring).  Returns (energy, virial
    W = sum r_1 f_i + r_2 f_k (3, 3), -1)."""
    W = np.zeros((3, 3))
    e = 0.0
    for q in range(rows.shape[0]):
        i = rows[q, 0]
        j = rows[q, 1]
        m = rows[q, 2]
        t = atype[q]
        ax, ay, az = _separation(x, L, i, j)   # r_1 = x_i - x_j
        bx, by, bz = _separation(x, L, m, j)   # r_2 = x_k - x_j
        nx = ay * bz - az * by
        ny = az * bx - ax * bz
        nz = ax * by - ay * bx
        sn = math.sqrt(nx * nx + ny * ny + nz * nz)   # |r_1| |r_2| sin theta
        cs = ax * bx + ay * by + az * bz              # |r_1| |r_2| cos theta
        th = math.atan2(sn, cs)
        dth = th - theta0[t]
        e += 0.5 * k[t] * dth * dth
        a2 = ax * ax + ay * ay + az * az
        b2 = bx * bx + by * by + bz * bz
        if not (sn > _SIN_MIN * math.sqrt(a2 * b2)):
            continue  # collinear (or an arm of zero length): no force (module docstring)
        g = k[t] * dth / sn
        ga = g / a2
        gb = g / b2
        fix = ga * (ny * az - nz * ay)   # n x r_1
        fiy = ga * (nz * ax - nx * az)
        fiz = ga * (nx * ay - ny * ax)
        fkx = gb * (by * nz - bz * ny)   # r_2 x n
        fky = gb * (bz * nx - bx * nz)
        fkz = gb * (bx * ny - by * nx)
        f[i, 0] += fix
        f[i, 1] += fiy
        f[i, 2] += fiz
        f[m, 0] += fkx
        f[m, 1] += fky
        f[m, 2] += fkz
        f[j, 0] -= fix + fkx
        f[j, 1] -= fiy + fky
        f[j, 2] -= fiz + fkz
        W[0, 0] += ax * fix + bx * fkx
        W[0, 1] += ax * fiy + bx * fky
        W[0, 2] += ax * fiz + bx * fkz
        W[1, 0] += ay * fix + by * fkx
        W[1, 1] += ay * fiy + by * fky
        W[1, 2] += ay * fiz + by * fkz
        W[2, 0] += az * fix + bz * fkx
        W[2, 1] += az * fiy + bz * fky
        W[2, 2] += az * fiz + bz * fkz
    return e, W, -1


# ----------------------------------------------------------------------------- entry points
def _prepare(potential, arity, x, L, rows, types, f, what):
    """Check and convert the arguments of a bonded call (every check raises)."""
    if not isinstance(potential, BondedPotential) or potential.arity != arity:
        raise TypeError(f"{what}: {potential!r} is not a {arity}-particle potential")
    x = np.ascontiguousarray(x, dtype=np.float64)
    if x.ndim != 2 or x.shape[1] != 3:
        raise ValueError(f"{what}: positions must have shape (N, 3), got {x.shape}")
    n = x.shape[0]
    if not isinstance(f, np.ndarray) or f.dtype != np.float64 or f.shape != (n, 3) or not f.flags.writeable:
        raise ValueError(f"{what}: f must be a writable float64 array of shape ({n}, 3), got "
                         f"{getattr(f, 'dtype', type(f))} {getattr(f, 'shape', '')}")
    L = np.ascontiguousarray(L, dtype=np.float64).ravel()
    if L.size not in (3, 5) or not np.all(np.isfinite(L)) or not np.all(L[:3] > 0.0):
        raise ValueError(f"{what}: L must be the 3 positive box edges or the Lees-Edwards 5-vector "
                         f"(L_x, L_y, L_z, delta, gamma-dot L_y), got {L.tolist()}")
    rows = np.asarray(rows)
    types = np.asarray(types)
    if rows.size == 0:
        rows = rows.reshape(0, arity)
    if rows.ndim != 2 or rows.shape[1] != arity or (rows.size and rows.dtype.kind not in "iu"):
        raise ValueError(f"{what}: rows must be an integer array of shape (M, {arity}), got "
                         f"{rows.dtype} {rows.shape}")
    m = rows.shape[0]
    if types.shape != (m,) or (m and types.dtype.kind not in "iu"):
        raise ValueError(f"{what}: the types must be an integer array of shape ({m},), got "
                         f"{types.dtype} {types.shape}")
    rows = np.ascontiguousarray(rows, dtype=np.int64)
    types = np.ascontiguousarray(types, dtype=np.int32)
    if m:
        if rows.min() < 0 or rows.max() >= n:
            raise ValueError(f"{what}: rows must lie in [0, {n}), got [{rows.min()}, {rows.max()}]")
        if types.min() < 0 or types.max() >= potential.n_types:
            raise ValueError(f"{what}: types must lie in [0, {potential.n_types}) for {potential!r}, "
                             f"got [{types.min()}, {types.max()}]")
        same = rows[:, 0] == rows[:, 1]
        for c in range(2, arity):
            same |= (rows[:, c] == rows[:, c - 1]) | (rows[:, c] == rows[:, 0])
        if same.any():
            q = int(np.argmax(same))
            raise ValueError(f"{what}: entry {q} joins a particle to itself (rows {rows[q].tolist()})")
    return x, L, rows, types


def bond_forces(potential, x, L, rows, bond_type, f, ids=None):
    """Add the forces of the bonds to ``f`` (N, 3) [force] (serial, in bond-list order).

    Parameters
    ----------
    potential : a bond potential (HarmonicBond, FENEBond, WormLikeBond)
    x : (N, 3) float64
        Wrapped positions [length].
    L : (3,) or (5,) float
        Box edges [length], or the Lees-Edwards (L_x, L_y, L_z, delta, gamma-dot L_y).
    rows : (M, 2) int64
        Rows of the two particles a, b of each bond (the caller maps global ids to rows).
    bond_type : (M,) int32
        Type of each bond, in [0, potential.n_types).
    f : (N, 3) float64, modified in place.
    ids : (N,) int, optional
        Global ids of the rows, to name the particles in :class:`BondOverstretched`.

    Returns
    -------
    energy : float
        Total bond energy [energy].
    virial : (3, 3) ndarray
        sum_b r_ab^a f_ab^b [energy], r_ab = x_a - x_b (minimum image), f_ab the force on a.

    Raises
    ------
    BondOverstretched
        A FENE bond with r >= R0 (names ``ids[rows[b]]``, else the rows); f is then unchanged.
    """
    x, L, rows, bond_type = _prepare(potential, 2, x, L, rows, bond_type, f, "bond_forces")
    e, W, bad = potential._loop(x, L, rows, bond_type, f)
    if bad >= 0:
        a, b = rows[bad]
        d = np.array(_separation(x, L, a, b))
        r = math.sqrt(float(d @ d))
        named = (a, b) if ids is None else (np.asarray(ids)[a], np.asarray(ids)[b])
        raise BondOverstretched(bad, named, r, potential.r_max[bond_type[bad]],
                                named_by="row" if ids is None else "id", kind=potential.kind)
    return float(e), W


def angle_forces(potential, x, L, rows, angle_type, f, ids=None):
    """Add the forces of the angles to ``f`` (N, 3) [force] (serial, in angle-list order).

    ``rows``: (M, 3) int64 rows of (i, j, k), j the vertex; ``angle_type``: (M,) int32 in
    [0, potential.n_types); x, L, f, ids as in :func:`bond_forces` (``ids`` is accepted for the
    symmetry of the two calls; no angle potential raises).

    Returns the total angle energy [energy] and the virial sum (r_ij^a f_i^b + r_kj^a f_k^b)
    [energy], r_ij = x_i - x_j, r_kj = x_k - x_j (minimum images), a (3, 3) array.
    """
    x, L, rows, angle_type = _prepare(potential, 3, x, L, rows, angle_type, f, "angle_forces")
    e, W, _ = potential._loop(x, L, rows, angle_type, f)
    return float(e), W
