"""Slab-resolved pair virial for stress profiles (Irving-Kirkwood, segment convention).

Used only by the optional third variant of the force pass, ``force_pass_slab_virial``
(``force_pass_slab_virial`` of ``sdpd/engine/passes/force.mako``; requested through
:meth:`sdpd.engine.PairEngine.request_slab_virial`).  The default passes do not call it.

Convention (Irving & Kirkwood 1950; for slabs, Todd, Evans & Daivis, PRE 52, 1627, 1995:
the slab average of the method-of-planes stress): the pair virial r_ij^a f_ij^b of a pair is
shared among the slabs along ``axis`` in proportion to the length of the straight segment
from r_j (minimum image) to r_i that lies in each slab,

    W_k^{ab} = sum_pairs r_ij^a f_ij^b * |segment_ij  in slab k| / |segment_ij|,

so a pair's whole virial is booked once when the slabs tile the periodic box (the slab sums
add up to the box virial of ``force_pass_virial``).  A pair with no extent along ``axis``
(both particles in one plane) is booked in the slab holding that plane.  The slab stress is
then sigma_k^{ab} = -(kinetic_k^{ab} + W_k^{ab}) / V_slab (:class:`sdpd.io.profiles.ProfileLogger`).
"""
from __future__ import annotations

import math

import numba as nb

__all__ = ["deposit_segment"]


@nb.njit(cache=True, inline="always")
def _add9(sv, s, k, off, q, d0, d1, d2, f0, f1, f2):
    """sv[s, k, off + 3a + b] += q d_a f_b."""
    sv[s, k, off + 0] += q * d0 * f0
    sv[s, k, off + 1] += q * d0 * f1
    sv[s, k, off + 2] += q * d0 * f2
    sv[s, k, off + 3] += q * d1 * f0
    sv[s, k, off + 4] += q * d1 * f1
    sv[s, k, off + 5] += q * d1 * f2
    sv[s, k, off + 6] += q * d2 * f0
    sv[s, k, off + 7] += q * d2 * f1
    sv[s, k, off + 8] += q * d2 * f2


@nb.njit(cache=True, inline="always")
def deposit_segment(sv, s, ya, da, svg, d0, d1, d2, c0, c1, c2, e0, e1, e2, g0, g1, g2):
    """Book one pair's virial (categories conservative c, dissipative e, random g; layout
    9 cat + 3a + b as the box virial) into the slabs of ``sv[s]`` (shape (n_slab, bins, 27)).

    ``ya``: coordinate of particle i along the axis; ``da`` = (r_i - r_j) along the axis
    (minimum image), so the segment is [ya - da, ya] (wrapped periodically).
    ``svg`` = (axis, lo, width, bins, L_axis): the slabs [lo + k w, lo + (k+1) w), k < bins.
    """
    lo = svg[1]
    w = svg[2]
    nb_ = int(svg[3])
    La = svg[4]
    hi = lo + nb_ * w
    ell = abs(da)
    if ell == 0.0:
        k = int(math.floor((ya - lo) / w))
        if 0 <= k < nb_:
            _add9(sv, s, k, 0, 1.0, d0, d1, d2, c0, c1, c2)
            _add9(sv, s, k, 9, 1.0, d0, d1, d2, e0, e1, e2)
            _add9(sv, s, k, 18, 1.0, d0, d1, d2, g0, g1, g2)
        return
    inv = 1.0 / ell
    s0 = min(ya - da, ya)
    s1 = max(ya - da, ya)
    for m in range(-1, 2):  # the periodic images of the segment that can meet [0, L)
        a0 = s0 + m * La
        a1 = s1 + m * La
        if a1 <= lo or a0 >= hi:
            continue
        k0 = max(int(math.floor((a0 - lo) / w)), 0)
        k1 = min(int(math.floor((a1 - lo) / w)), nb_ - 1)
        for k in range(k0, k1 + 1):
            b0 = lo + k * w
            ov = min(a1, b0 + w) - max(a0, b0)
            if ov > 0.0:
                q = ov * inv
                _add9(sv, s, k, 0, q, d0, d1, d2, c0, c1, c2)
                _add9(sv, s, k, 9, q, d0, d1, d2, e0, e1, e2)
                _add9(sv, s, k, 18, q, d0, d1, d2, g0, g1, g2)
