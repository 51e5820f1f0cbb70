"""Classical dissipative particle dynamics (Groot & Warren 1997; docs/dpd.md, review Eq. (6)).

Pair forces on i from j, r_ij = r_i - r_j, e_ij = r_ij/r_ij, v_ij = v_i - v_j:

    F^C_ij =  a_ij w^C(r_ij) e_ij,                       w^C = max(1 - r/r_c, 0)
    F^D_ij = -gamma_ij w^D(r_ij) (e_ij . v_ij) e_ij,      w^D = (w^R)^2
    F^R_ij =  sigma_ij w^R(r_ij) xi_ij e_ij / sqrt(dt),   w^R = w^C,  xi_ij = xi_ji
    sigma_ij^2 = 2 gamma_ij k_B T                         (fluctuation-dissipation)

(the minus on F^D is missing in the extracted review text; docs/dpd.md).  xi_ij has zero mean
and unit variance: the first number of the pair's counter-based draw (:mod:`sdpd.physics.noise`), uniform
(default, as Groot & Warren used) or Gaussian (as LAMMPS's ``pair_style dpd``).  There is no
energy equation and no SPH density; the engine skips its density pass (``uses_density = False``).

Per-type-pair parameters, HOOMD style::

    params = DPDParameters(("A", "B"))
    params[("A", "A")] = dict(a=25.0, gamma=4.5)
    params[("A", "B")] = dict(a=40.0, gamma=4.5)      # same as params[("B", "A")]
    params[("B", "B")] = dict(a=25.0, gamma=4.5)
    model = DPD(params, kT=1.0, rc=1.0)

or, for one type, ``DPD(a=25, gamma=4.5, kT=1, rc=1)``.  Any number of types up to
:data:`MAX_TYPES`; every unordered pair must be set.

How it plugs into the engine (contract in :mod:`sdpd.models.base`): the model's ``kernel`` is a
:class:`PairWeight` whose F(r) is w^R(r) = 1 - r/r_c itself (``f_norm`` = 1), so the pair
function receives the weight as ``fk`` and the force pass cuts at r_c.  ``aux[:, 0]`` holds the
particle's type index (read only when there are several types).

Two renderings of the force pass, chosen by the number of types:

* up to three types (``TUPLE_TYPES``): ``uses_pair_table = False``, pair function
  :func:`dpd_pair`; the parameters of the (at most six) unordered type pairs live in the
  16-float parameter tuple, which the pass holds in registers: slot 2 k for pair k = lo (5 - lo)/2
  + hi of types lo <= hi: a_k at 2 k, gamma_k at 2 k + 1; one type: a, gamma, sigma = sqrt(2 gamma
  k_B T/dt) in slots 0, 1, 2.  This is the path (and the compiled code) of earlier versions
  unchanged, so their one- and three-type runs are reproduced bit for bit.
* more types: ``uses_pair_table = True``, pair function :func:`dpd_pair_table`, reading row
  ``t_i * n_types + t_j`` (symmetric) of :meth:`DPD.pair_table`, an (n_types^2, 3) array of
  (a_ij, gamma_ij, sigma_ij), sigma_ij = sqrt(gamma_ij * (2 k_B T/dt)) at the step's dt.
  ``DPD(..., table=True)`` takes this path for any number of types (its forces equal the tuple
  path's to rounding: the compiler contracts the multiply-adds of the two differently).

Parameter tuple (``parameters(dt)``): slot 12 = 2 k_B T/dt, 13 = 1/r_c, (14: B of many-body
DPD), 15 = code = m + 8 * distribution (0 uniform, 1 Gaussian) with m = n_types on the tuple
path and m = 0 on the table path, where slot 0 holds n_types.
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..physics.kernels import Kernel
from ..physics.noise import NOISE_DISTRIBUTIONS, normal3
from .base import PairModel
from ..physics import FASTMATH

__all__ = ["thermal_skin", "DPD", "DPDParameters", "PairWeight", "dpd_pair", "dpd_pair_table", "dpd_weight",
           "marsh_viscosity", "marsh_self_diffusion", "MAX_TYPES", "TUPLE_TYPES"]

#: the most particle types a DPD-family model takes (its pair table has MAX_TYPES^2 rows)
MAX_TYPES = 1024
#: up to this many types the pair parameters travel in the parameter tuple (module docstring)
TUPLE_TYPES = 3
# parameter tuple layout (module docstring)
_KT2DT, _INV_RC, _CODE = 12, 13, 15   # 2 k_B T/dt, 1/r_c, n_types (0: table) + 8 * distribution
_SIGMA1 = 2                           # single type: sqrt(2 gamma k_B T/dt) (pair slot 1 unused)
_NT = 0                               # table path: n_types
_TA, _TG, _TS = 0, 1, 2               # pair-table columns: a_ij, gamma_ij, sigma_ij


def pair_index(ti: int, tj: int) -> int:
    """Index 0..5 of the unordered type pair (ti, tj), ti, tj < 3: lo (5 - lo)/2 + hi."""
    lo, hi = min(ti, tj), max(ti, tj)
    return (lo * (5 - lo)) // 2 + hi


# ----------------------------------------------------------------------------- weights
@nb.njit(cache=True, inline="always", fastmath=False)
def dpd_weight(u):
    """w(u) = max(1 - u, 0), u = r / r_c: the DPD conservative and random weight."""
    return max(1.0 - u, 0.0)


def thermal_skin(rc: float, dt=None, v_rms=None) -> float:
    """Verlet skin [length] for fast thermal particles (DPD-like models) at time step ``dt`` with
    an rms velocity component ``v_rms`` [length/time].

    Each rebuild must follow the fastest particles, ~5 v_rms (the tail of ~10^5 Maxwell speeds);
    a pair can come into range once the two largest displacements since the build sum to the
    skin (:meth:`sdpd.engine.neighbors.NeighborList.needs_rebuild`).  When a skin of 0.2 r_c would not
    last two steps the list is rebuilt every step with no skin (it then holds only the pairs
    within r_c); otherwise 0.2 r_c.  Measured (rho = 3, a = 25, k_B T = 1, N = 24,000, one
    thread, CPU us per particle-step): dt = 0.04: skin 0: 0.34, 0.5: 0.49, 0.8: 0.61;
    dt = 0.01: skin 0: 0.37, 0.2: 0.34, 0.3: 0.34.
    """
    if dt is None or v_rms is None:
        return 0.2 * rc
    return 0.2 * rc if 2.0 * 5.0 * float(v_rms) * float(dt) <= 0.1 * rc else 0.0


class PairWeight(Kernel):
    """A kernel-like weight for the engine: ``F(r) = f_norm * shape_f(r/h)`` is handed to the pair
    function as ``fk``; ``W(r) = w_norm * shape_w(r/h)`` is summed in the density pass (if the model
    uses it), ``W0`` is the self term.  For DPD: h = r_c, shape = 1 - u, f_norm = w_norm = 1, so F(r)
    is the DPD weight w^R(r) and the force pass cuts at r_c.

    Parameters
    ----------
    rc : float
        Cut-off of the force pass [length] (the model's neighbour-list radius).
    dim : int
        2 or 3.
    h : float, optional
        Scale of the shapes' argument u = r/h [length], default rc; shapes must vanish for u >= 1
        when h < rc (so the density sum needs no cut).
    shape_w, shape_f : numba functions of u, module-level (the engine imports them by name).
    w_norm, f_norm, w0 : float
        Prefactors of W and F, and the self term of the density sum.
    """

    name = "pair_weight"
    norm = {2: 1.0, 3: 1.0}

    def __init__(self, rc, dim=3, h=None, shape_w=dpd_weight, shape_f=dpd_weight, w_norm=1.0,
                 f_norm=1.0, w0=0.0):
        super().__init__(rc, dim)
        if h is not None:
            h = float(h)
            if not (math.isfinite(h) and 0.0 < h <= self.rc):
                raise ValueError(f"PairWeight: h must lie in (0, rc = {self.rc}], got {h!r}")
            self.h = h
            self.inv_h = 1.0 / h
        self._shape_w, self._shape_f = shape_w, shape_f
        self.w_norm, self.f_norm, self._w0 = float(w_norm), float(f_norm), float(w0)

    @property
    def shape_w(self):
        return self._shape_w

    @property
    def shape_f(self):
        return self._shape_f

    @property
    def W0(self) -> float:
        return self._w0

    def W(self, r):
        r = np.asarray(r, dtype=np.float64)
        out = np.array([self._shape_w(x) for x in (r.ravel() * self.inv_h)]).reshape(r.shape)
        return self.w_norm * np.where(r < self.rc, out, 0.0)

    def F(self, r):
        r = np.asarray(r, dtype=np.float64)
        out = np.array([self._shape_f(x) for x in (r.ravel() * self.inv_h)]).reshape(r.shape)
        return self.f_norm * np.where(r < self.rc, out, 0.0)

    def to_dict(self) -> dict:
        return {"type": self.name, "rc": self.rc, "dim": self.dim, "h": self.h}

    def __repr__(self):
        return f"PairWeight(rc={self.rc}, dim={self.dim}, h={self.h})"


# ----------------------------------------------------------------------------- pair force
@nb.njit(cache=True, inline="always", fastmath=FASTMATH)
def dpd_thermostat(p, ka, w, dx, dy, dz, r, vx, vy, vz, key):
    """Dissipative and random pair forces of DPD with weight w = w^R, parameter-tuple slot ``ka``
    of the pair: -gamma w^2 (e.v) e and sqrt(2 gamma k_B T/dt) w xi e.  Returns (e, fd (3), fr (3))."""
    ir = 1.0 / r
    ex = dx * ir
    ey = dy * ir
    ez = dz * ir
    code = p[_CODE]
    if code < 8.0:
        dist = 0
        ntypes = code
    else:
        dist = 1
        ntypes = code - 8.0
    gamma = p[ka + 1]
    if ntypes == 1.0:
        sig = p[_SIGMA1]
    else:
        sig = math.sqrt(gamma * p[_KT2DT])
    ev = ex * vx + ey * vy + ez * vz
    xi, _x1, _x2 = normal3(key, dist)
    s = -gamma * w * w * ev + sig * w * xi
    # split for the virial: dissipative and random parts along e
    d_ = -gamma * w * w * ev
    r_ = s - d_
    return ex, ey, ez, d_ * ex, d_ * ey, d_ * ez, r_ * ex, r_ * ey, r_ * ez


@nb.njit(cache=True, inline="always", fastmath=FASTMATH)
def dpd_pair(p, aux, i, j, dx, dy, dz, r, vx, vy, vz, fk, key, sgn):
    """Groot-Warren DPD pair force on i from j, up to three types, the pair parameters in the
    parameter tuple (contract: sdpd.models.base); fk = w^R(r)."""
    ka = 0
    code = p[_CODE]
    ntypes = code - 8.0 if code >= 8.0 else code
    if ntypes != 1.0:
        ti = int(aux[i, 0])
        tj = int(aux[j, 0])
        lo = min(ti, tj)
        hi = max(ti, tj)
        ka = 2 * ((lo * (5 - lo)) // 2 + hi)
    ex, ey, ez, fdx, fdy, fdz, frx, fry, frz = dpd_thermostat(p, ka, fk, dx, dy, dz, r, vx, vy, vz, key)
    c = p[ka] * fk
    return c * ex, c * ey, c * ez, fdx, fdy, fdz, frx, fry, frz


@nb.njit(cache=True, inline="always", fastmath=FASTMATH)
def dpd_thermostat_table(gamma, sig, dist, w, dx, dy, dz, r, vx, vy, vz, key):
    """:func:`dpd_thermostat` with the pair's ``gamma`` and ``sig`` = sqrt(2 gamma k_B T/dt) given."""
    ir = 1.0 / r
    ex = dx * ir
    ey = dy * ir
    ez = dz * ir
    ev = ex * vx + ey * vy + ez * vz
    xi, _x1, _x2 = normal3(key, dist)
    d_ = -gamma * w * w * ev
    r_ = sig * w * xi
    return ex, ey, ez, d_ * ex, d_ * ey, d_ * ez, r_ * ex, r_ * ey, r_ * ez


@nb.njit(cache=True, inline="always", fastmath=FASTMATH)
def dpd_pair_table(p, aux, tab, i, j, dx, dy, dz, r, vx, vy, vz, fk, key, sgn):
    """Groot-Warren DPD pair force on i from j, any number of types: a_ij, gamma_ij, sigma_ij from
    row t_i * n_types + t_j of the pair table ``tab`` (types in aux[:, 0]); fk = w^R(r)."""
    k = int(aux[i, 0]) * int(p[_NT]) + int(aux[j, 0])
    dist = 0 if p[_CODE] < 8.0 else 1
    ex, ey, ez, fdx, fdy, fdz, frx, fry, frz = dpd_thermostat_table(tab[k, _TG], tab[k, _TS], dist, fk,
                                                                    dx, dy, dz, r, vx, vy, vz, key)
    c = tab[k, _TA] * fk
    return c * ex, c * ey, c * ez, fdx, fdy, fdz, frx, fry, frz


# ----------------------------------------------------------------------------- parameters
class DPDParameters:
    """Per-type-pair parameters: ``params[("A", "B")] = dict(key=value, ...)``, symmetric.

    Parameters
    ----------
    type_names : sequence of str
        The particle types, in the order of ``State.type`` indices (``State.type_names``); 1 to
        :data:`MAX_TYPES`.
    keys : tuple of str
        The parameter names every pair must give (DPD: ``("a", "gamma")``).
    nonnegative : tuple of str
        Keys that must be >= 0.
    """

    def __init__(self, type_names=("A",), keys=("a", "gamma"), nonnegative=("gamma",)):
        names = tuple(str(t) for t in type_names)
        if not 1 <= len(names) <= MAX_TYPES:
            raise ValueError(f"DPDParameters: 1 to {MAX_TYPES} particle types are supported, got "
                             f"{len(names)}" + (f": {names}" if len(names) <= 8 else ""))
        if len(set(names)) != len(names):
            raise ValueError(f"DPDParameters: type names must be distinct, got {names}")
        self.type_names, self.keys, self.nonnegative = names, tuple(keys), tuple(nonnegative)
        self._index = {t: k for k, t in enumerate(names)}
        self._values: dict = {}
        self.version = 0  # bumped by every assignment (models cache their tables on it)

    def _pair(self, key):
        if not (isinstance(key, tuple) and len(key) == 2):
            raise TypeError(f"DPDParameters: index with a pair of type names, e.g. [('A', 'B')], got {key!r}")
        for t in key:
            if t not in self._index:
                raise KeyError(f"DPDParameters: unknown type {t!r}; types are {self.type_names}")
        i, j = (self._index[t] for t in key)
        return (min(i, j), max(i, j))

    def __setitem__(self, key, value):
        k = self._pair(key)
        if not isinstance(value, dict):
            raise TypeError(f"DPDParameters[{key}]: give a dict with keys {self.keys}, got {type(value).__name__}")
        missing = [n for n in self.keys if n not in value]
        extra = [n for n in value if n not in self.keys]
        if missing or extra:
            raise ValueError(f"DPDParameters[{key}]: needs exactly the keys {self.keys}"
                             + (f"; missing {missing}" if missing else "") + (f"; unknown {extra}" if extra else ""))
        out = {}
        for n in self.keys:
            x = float(value[n])
            if not math.isfinite(x):
                raise ValueError(f"DPDParameters[{key}]: {n} must be finite, got {value[n]!r}")
            if n in self.nonnegative and x < 0:
                raise ValueError(f"DPDParameters[{key}]: {n} must be >= 0, got {x}")
            out[n] = x
        self._values[k] = out
        self.version += 1

    def __getitem__(self, key):
        k = self._pair(key)
        if k not in self._values:
            raise KeyError(f"DPDParameters: pair {key} is not set")
        return dict(self._values[k])

    def check_complete(self):
        n = len(self.type_names)
        if len(self._values) == n * (n + 1) // 2:
            return
        unset = [(self.type_names[i], self.type_names[j]) for i in range(n) for j in range(i, n)
                 if (i, j) not in self._values]
        shown = ", ".join(f"({a!r}, {b!r})" for a, b in unset[:10]) + (", ..." if len(unset) > 10 else "")
        raise ValueError(f"DPDParameters: every type pair must be set; missing {len(unset)} of "
                         f"{n * (n + 1) // 2}: {shown}")

    def table(self, key):
        """(n, n) symmetric array of parameter ``key``."""
        self.check_complete()
        n = len(self.type_names)
        t = np.empty((n, n))
        for (i, j), v in self._values.items():
            t[i, j] = t[j, i] = v[key]
        return t

    def to_dict(self):
        return {f"{self.type_names[i]}-{self.type_names[j]}": dict(v) for (i, j), v in sorted(self._values.items())}


def _single_type_params(keys, values, cls_name):
    p = DPDParameters(("A",), keys=keys)
    if any(v is None for v in values.values()):
        raise ValueError(f"{cls_name}: give either params or all of {sorted(values)}")
    p[("A", "A")] = values
    return p


def _check_scalar(cls_name, name, val, positive=False):
    x = float(val)
    if not math.isfinite(x) or x < 0 or (positive and x == 0):
        raise ValueError(f"{cls_name}: {name} must be finite and {'> 0' if positive else '>= 0'}, got {val!r}")
    return x


class DPD(PairModel):
    """Groot-Warren DPD (docs/dpd.md) on the shared pair engine.

    Parameters
    ----------
    params : DPDParameters, optional
        Per-type-pair a_ij [energy/length] and gamma_ij [mass/time]; or give ``a`` and ``gamma``
        for a single type.
    kT : float
        k_B T [energy], >= 0 (0: no random force).
    rc : float
        Cut-off r_c [length], one for all pairs.
    dim : int
        2 or 3.
    distribution : {"uniform", "gaussian"}
        Distribution of xi_ij (unit variance).
    table : bool, optional
        The per-type-pair table (``uses_pair_table``) instead of the parameter tuple; default:
        the table beyond :data:`TUPLE_TYPES` types (module docstring).
    """

    uses_density = False
    param_keys = ("a", "gamma")
    #: (tuple path, table path): the pair functions of the two renderings (module docstring)
    pair_functions = (dpd_pair, dpd_pair_table)

    def __init__(self, params=None, kT=1.0, rc=1.0, dim=3, a=None, gamma=None, distribution="uniform",
                 table=None):
        name = type(self).__name__
        if params is None:
            params = _single_type_params(self.param_keys, {"a": a, "gamma": gamma}, name)
        elif a is not None or gamma is not None:
            raise ValueError(f"{name}: give either params or a/gamma, not both")
        if not isinstance(params, DPDParameters):
            raise TypeError(f"{name}: params must be a DPDParameters, got {type(params).__name__}")
        if params.keys != self.param_keys:
            raise ValueError(f"{name}: params must have the keys {self.param_keys}, got {params.keys}")
        params.check_complete()
        if distribution not in NOISE_DISTRIBUTIONS:
            raise ValueError(f"{name}: distribution must be one of {sorted(NOISE_DISTRIBUTIONS)}, got {distribution!r}")
        self.params, self.distribution = params, distribution
        self.kT = _check_scalar(name, "kT", kT)
        rc = _check_scalar(name, "rc", rc, positive=True)
        self.kernel = PairWeight(rc, dim)
        self.n_types = len(params.type_names)
        if table is not None and not isinstance(table, bool):
            raise TypeError(f"{name}: table must be True, False or None, got {table!r}")
        if table is False and self.n_types > TUPLE_TYPES:
            raise ValueError(f"{name}: {self.n_types} types need the pair table (the parameter tuple "
                             f"holds up to {TUPLE_TYPES})")
        self.table = table
        self._tab = None  # ((params.version, dt, kT), table) of the last pair_table call

    # ------------------------------------------------------------------ engine interface
    @property
    def uses_pair_table(self) -> bool:
        """True beyond TUPLE_TYPES types (or with ``table=True``): the force pass hands
        :meth:`pair_table` to the pair function."""
        return self.n_types > TUPLE_TYPES if self.table is None else self.table

    @property
    def pair_function(self):
        """:func:`dpd_pair` (parameter tuple) or :func:`dpd_pair_table` (``pair_functions``)."""
        return self.pair_functions[1 if self.uses_pair_table else 0]

    def default_skin(self, dt=None, v_rms=None) -> float:
        """Verlet skin suggested to the engine [length]: :func:`thermal_skin`."""
        return thermal_skin(self.rc, dt, v_rms)

    def _tuple_pairs(self):
        p = np.zeros(16)
        n = self.n_types
        for i in range(n):
            for j in range(i, n):
                v = self.params[(self.params.type_names[i], self.params.type_names[j])]
                k = 2 * pair_index(i, j)
                p[k], p[k + 1] = v[self.param_keys[0]], v["gamma"]
        return p

    def parameters(self, dt: float) -> np.ndarray:
        """The 16-float parameter tuple at time step ``dt`` (layout: module docstring)."""
        dist = NOISE_DISTRIBUTIONS[self.distribution]
        if self.uses_pair_table:
            p = np.zeros(16)
            p[_NT] = self.n_types
            p[_KT2DT] = 2.0 * self.kT / dt
            p[_INV_RC] = 1.0 / self.rc
            p[_CODE] = 8 * dist
            return p
        p = self._tuple_pairs()
        p[_KT2DT] = 2.0 * self.kT / dt
        p[_INV_RC] = 1.0 / self.rc
        p[_CODE] = self.n_types + 8 * dist
        if self.n_types == 1:
            p[_SIGMA1] = math.sqrt(p[1] * p[_KT2DT])
        return p[: 16]

    def pair_table(self, dt: float) -> np.ndarray:
        """(n_types^2, 3) C-contiguous float64: row t_i * n_types + t_j (symmetric) holds a_ij
        (A_ij for many-body DPD), gamma_ij and sigma_ij = sqrt(gamma_ij * (2 k_B T/dt)) at ``dt``.
        Cached until ``dt``, ``kT`` or the parameters change."""
        key = (self.params.version, float(dt), self.kT)
        if self._tab is None or self._tab[0] != key:
            n = self.n_types
            g = self.params.table("gamma").reshape(n * n)
            tab = np.empty((n * n, 3))
            tab[:, _TA] = self.params.table(self.param_keys[0]).reshape(n * n)
            tab[:, _TG] = g
            tab[:, _TS] = np.sqrt(g * (2.0 * self.kT / dt))
            self._tab = (key, tab)
        return self._tab[1]

    def _check_types(self, state):
        names = tuple(state.type_names)
        if names[: self.n_types] != self.params.type_names or len(names) != self.n_types:
            raise ValueError(f"{type(self).__name__}: the state's types {names} differ from the model's "
                             f"{self.params.type_names}")
        if state.N and (state.type.min() < 0 or state.type.max() >= self.n_types):
            raise ValueError(f"{type(self).__name__}: state.type holds indices outside 0..{self.n_types - 1}")

    def particle_fields(self, state, d, out=None):
        """aux[:, 0] = type index (as float)."""
        n = state.N
        if out is None or out.shape != (n, 1):
            self._check_types(state)
            out = np.empty((n, 1))
        if self.n_types > 1:
            out[:, 0] = state.type
        return out

    def pressures(self, state, d):
        """Groot-Warren's EOS estimate P = rho k_B T + alpha a rho^2 (alpha = 0.101, docs/dpd.md),
        3D single type only, else nan (a per-particle pressure is not defined in DPD)."""
        if self.n_types != 1 or state.dim != 3:
            return np.full(state.N, np.nan)
        rho = state.number_density
        a = self.params.table(self.param_keys[0])[0, 0]
        return np.full(state.N, rho * self.kT + 0.101 * a * rho * rho * self.rc ** 4)

    def timestep_limits(self, state, forces=None, d=None, vmax=None, amax=None) -> dict:
        """Stability limits of DPD velocity Verlet [time] (keys as :func:`sdpd.integrators.timestep.timestep_limits`).

        ``acoustic``: the conservative springs.  A particle in its cage feels the stiffness
        k_eff = (a_max/r_c) n_c/D from its n_c = n V_D(r_c) neighbours (the curvature of the
        soft potential a r_c (1 - r/r_c)^2/2 is a/r_c); velocity Verlet needs omega dt < 2, we ask
        omega dt <= 0.6 (Groot & Warren's dt = 0.04-0.06 at a = 25, rho = 3 gives 0.4-0.6).
        ``viscous``: the pair friction, gamma_max <w^D> n_c dt/(D m) <= 0.5.  ``force`` is not
        used (the random force scales as dt^-1/2, so a force-based limit has no meaning here).
        """
        D = state.dim
        n = state.number_density
        vol = (4.0 / 3.0 * math.pi if D == 3 else math.pi) * self.rc ** D
        nc = n * vol  # neighbours within r_c
        m = float(state.mass.min())
        amax = max(abs(self.params.table(self.param_keys[0])).max(), 1e-300)
        gmax = max(self.params.table("gamma").max(), 1e-300)
        omega = math.sqrt(amax / self.rc * nc / D / m)
        wd_mean = 2.0 / ((D + 1) * (D + 2))  # <(1 - r/r_c)^2> over the D-ball of radius r_c
        friction = gmax * wd_mean * nc / (D * m)
        out = {"acoustic": 0.6 / omega, "viscous": 0.5 / friction, "force": math.inf}
        out["limit"] = min(out["acoustic"], out["viscous"])
        return out

    def to_dict(self) -> dict:
        d = {"type": "dpd", "params": self.params.to_dict(), "kT": self.kT, "rc": self.rc,
             "dim": self.dim, "distribution": self.distribution}
        if self.table is not None:
            d["table"] = self.table
        return d

    def __repr__(self):
        return f"DPD(types={self.params.type_names}, kT={self.kT}, rc={self.rc}, dim={self.dim})"


# ----------------------------------------------------------------------------- estimates
def marsh_self_diffusion(gamma, n, kT, rc, dim=3):
    """Kinetic-theory self-diffusion of DPD without conservative forces (Marsh, Backx & Ernst,
    PRE 56, 1676 (1997); docs/dpd.md): D = k_B T / zeta with the mean-field friction
    zeta = (gamma n / D) int w^D(r) d^D r, w^D = (1 - r/r_c)^2:
    3D: zeta = 2 pi gamma n r_c^3/45 (D_self = 45 k_B T/(2 pi gamma n r_c^3)); 2D: pi gamma n r_c^2/12."""
    zeta = gamma * n * (2.0 * math.pi * rc ** 3 / 45.0 if dim == 3 else math.pi * rc ** 2 / 12.0)
    return kT / zeta


def marsh_viscosity(gamma, n, kT, rc, m=1.0, dim=3):
    """Kinematic viscosity of DPD without conservative forces (review Eq. (7); Marsh et al. 1997):

        nu = nu_K + nu_D,   nu_K = D_self/2,
        nu_D = gamma n int r^2 w^D(r) d^D r / (2 D (D+2) m)

    3D: nu = 45 k_B T/(4 pi gamma n r_c^3) + 2 pi gamma n r_c^5/(1575 m) (review Eq. (7) with m = 1);
    2D: nu = 6 k_B T/(pi gamma n r_c^2) + pi gamma n r_c^4/(480 m).  Returns (nu, nu_K, nu_D)."""
    nu_k = 0.5 * marsh_self_diffusion(gamma, n, kT, rc, dim)
    if dim == 3:
        nu_d = 2.0 * math.pi * gamma * n * rc ** 5 / (1575.0 * m)
    else:
        nu_d = math.pi * gamma * n * rc ** 4 / (480.0 * m)
    return nu_k + nu_d, nu_k, nu_d
