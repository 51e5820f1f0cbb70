"""Counter-based pair random numbers (docs/model.md).

A pair's random numbers are a pure function of ``(seed, step, min(id_i, id_j), max(id_i, id_j),
stream)``: a splitmix64 finaliser applied to a combination of the keys.  Nothing is stored
between steps, so trajectories do not depend on thread count, loop order, restarts or (later)
the MPI layout: whoever computes the pair gets the same numbers.

Two distributions are offered (docs/architecture.md):

* ``uniform`` (default): xi = sqrt(3) (2u - 1), mean 0, variance 1; three per 64-bit hash.
  Weak order O(dt) like the Gaussian in DPD/SDPD practice; about 8x cheaper.
* ``gaussian``: exact N(0, 1) by the Box-Muller transform, four per two hashes.

Sign convention.  The vector noise of construction (C) enters as e(e.xi), which is even in
e_ij, so the vector itself must be antisymmetric: the particle with the lower global id receives
+xi, the other -xi (``pair_sign``).
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

__all__ = ["step_key", "pair_hash", "pair_key", "particle_hash", "subkey", "uniform3", "gaussian3", "normal3", "pair_sign", "NOISE_DISTRIBUTIONS",
           "sample_pair_numbers"]

NOISE_DISTRIBUTIONS = {"uniform": 0, "gaussian": 1}

_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)
_GOLD = np.uint64(0x9E3779B97F4A7C15)
_S30 = np.uint64(30)
_S27 = np.uint64(27)
_S31 = np.uint64(31)
_S21 = np.uint64(21)
_S42 = np.uint64(42)
_S32 = np.uint64(32)
_MASK21 = np.uint64((1 << 21) - 1)
_MASK32 = np.uint64((1 << 32) - 1)
_INV21 = 1.0 / float(1 << 21)
_INV32 = 1.0 / float(1 << 32)
_SQRT3 = math.sqrt(3.0)
_TWO_PI = 2.0 * math.pi

_jit = dict(cache=True, inline="always")


@nb.njit(**_jit)
def _mix(z):
    """splitmix64 finaliser (Steele, Lea & Flood 2014): a bijective avalanche of 64 bits."""
    z = (z ^ (z >> _S30)) * _M1
    z = (z ^ (z >> _S27)) * _M2
    return z ^ (z >> _S31)


@nb.njit(**_jit)
def step_key(seed, step, stream):
    """64-bit key of one (seed, step, stream); computed once per step, outside the pair loop."""
    k = _mix(np.uint64(seed) * _GOLD + np.uint64(stream))
    return _mix(k ^ (np.uint64(step) * _M1))


@nb.njit(**_jit)
def pair_hash(skey, id_i, id_j):
    """Key of an unordered pair from a step key; symmetric in (id_i, id_j)."""
    lo = min(id_i, id_j)
    hi = max(id_i, id_j)
    k = _mix(skey ^ np.uint64(lo))
    return _mix(k ^ (np.uint64(hi) * _M2))


@nb.njit(**_jit)
def pair_key(seed, step, id_i, id_j, stream):
    """64-bit key of an unordered pair at one step; symmetric in (id_i, id_j).

    ``seed``, ``step``, ids and ``stream`` are non-negative integers; ``stream`` separates
    independent uses (momentum noise, heat noise, ...) within one step.  Equal to
    ``pair_hash(step_key(seed, step, stream), id_i, id_j)``.
    """
    return pair_hash(step_key(seed, step, stream), id_i, id_j)


@nb.njit(**_jit)
def particle_hash(skey, id_i):
    """Key of one particle from a step key, for per-particle noise (a thermostat's): a pure
    function of (seed, step, stream, id), combined otherwise than the pairs' keys."""
    return _mix(_mix(skey ^ (np.uint64(id_i) * _GOLD)) ^ _M1)


_SUB = np.uint64(0xD1B54A32D192ED03)


@nb.njit(**_jit)
def subkey(key, n):
    """An independent key derived from a pair key (n = 1, 2, ...), for more than 3 numbers.

    Distinct from the hashes that :func:`gaussian3` derives internally (key and key ^ GOLD)."""
    return _mix(key ^ (np.uint64(n) * _SUB))


@nb.njit(**_jit)
def pair_sign(id_i, id_j):
    """+1 for the particle with the lower global id, -1 for the other."""
    return 1.0 if id_i < id_j else -1.0


@nb.njit(**_jit)
def uniform3(key):
    """Three unit-variance uniform numbers sqrt(3)(2u-1), u on a 2^-21 grid, from one key."""
    h = key
    u0 = (float(h & _MASK21) + 0.5) * _INV21
    u1 = (float((h >> _S21) & _MASK21) + 0.5) * _INV21
    u2 = (float((h >> _S42) & _MASK21) + 0.5) * _INV21
    return _SQRT3 * (2.0 * u0 - 1.0), _SQRT3 * (2.0 * u1 - 1.0), _SQRT3 * (2.0 * u2 - 1.0)


@nb.njit(**_jit)
def gaussian3(key):
    """Three independent N(0,1) numbers by Box-Muller from two 64-bit hashes of ``key``."""
    h1 = key
    h2 = _mix(key ^ _GOLD)
    u1 = (float(h1 & _MASK32) + 0.5) * _INV32
    u2 = (float(h1 >> _S32) + 0.5) * _INV32
    u3 = (float(h2 & _MASK32) + 0.5) * _INV32
    u4 = (float(h2 >> _S32) + 0.5) * _INV32
    r1 = math.sqrt(-2.0 * math.log(u1))
    r2 = math.sqrt(-2.0 * math.log(u3))
    return r1 * math.cos(_TWO_PI * u2), r1 * math.sin(_TWO_PI * u2), r2 * math.cos(_TWO_PI * u4)


@nb.njit(**_jit)
def normal3(key, dist):
    """Three unit-variance numbers: ``dist`` 0 = uniform, 1 = Gaussian (NOISE_DISTRIBUTIONS)."""
    if dist == 0:
        return uniform3(key)
    return gaussian3(key)


@nb.njit(cache=True)
def sample_pair_numbers(seed, step, ids_i, ids_j, stream, dist):
    """Vectorised draw for testing: row k holds the 3 numbers of pair (ids_i[k], ids_j[k])."""
    n = ids_i.shape[0]
    out = np.empty((n, 3))
    for k in range(n):
        a, b, c = normal3(pair_key(seed, step, ids_i[k], ids_j[k], stream), dist)
        out[k, 0] = a
        out[k, 1] = b
        out[k, 2] = c
    return out
