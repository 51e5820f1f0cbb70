"""The cell walk: the candidates of one particle from the cell grid (docs/model.md).

Both the neighbour-list build (:mod:`sdpd.engine.neighbors`) and the engine's cell-walk pair passes
(the ``walk = "cell"`` variant of ``sdpd/engine/passes/``) find a particle's partners with the one
function here, :func:`walk_candidates`, so they see the same pairs in the same order.

The distance test of the common grid is vectorised by hand (:func:`distance_hits`): LANES
consecutive candidates of a run of cells are tested at once on the positions stored by axis
(``xs``, :func:`positions_by_axis`), and the indices of those within range are written
contiguously (a left-pack: the 8-bit mask of hits selects a row of a constant table of lane
offsets, which plus the first candidate's index is stored as one vector).  Per candidate the
arithmetic is the scalar test's, (x_i - x_j)^2 summed over the axes in order and compared with
r^2, without fused multiply-adds, so the partners are exactly those of the scalar test.
Branch-free on any x86-64 vector unit (AVX2 included).  Measured (benchmarks/README.md, one
thread, DPD at rho = 3, r_c = 1, 33 candidates for 6.3 partners per particle): on the 2-core
Xeon (AVX-512) with LLVM's compress store the walk alone took ~0.20 us per particle against
~0.31 with the scalar test; on a 2-core AMD EPYC (Zen 3, no AVX-512) LLVM expands the compress
store into a branch per lane, and the table left-pack made the force pass ~25% faster than that.
"""
from __future__ import annotations

import numba as nb
import numpy as np
from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

__all__ = ["LANES", "distance_hits", "positions_by_axis", "walk_candidates", "walk_candidates_fast",
           "walk_candidates_general"]

#: candidates per vector distance test (8 doubles: one AVX-512 register)
LANES = 8


#: row m: the lanes set in the LANES-bit mask m, in increasing order, then zeros
_COMPRESS_ROWS = [[k for k in range(LANES) if m >> k & 1] + [0] * (LANES - bin(m).count("1"))
                  for m in range(1 << LANES)]


def _compress_table(module, vi):
    """The module's constant [2^LANES x <LANES x i32>] table of _COMPRESS_ROWS (one per module)."""
    name = "sdpd_cell_walk_compress_rows"
    g = module.globals.get(name)
    if g is None:
        g = ir.GlobalVariable(module, ir.ArrayType(vi, len(_COMPRESS_ROWS)), name)
        g.linkage = "internal"
        g.global_constant = True
        g.align = 32
        g.initializer = ir.Constant(g.type.pointee, [ir.Constant(vi, r) for r in _COMPRESS_ROWS])
    return g


@intrinsic
def distance_hits(typingctx, x0, x1, x2, j, n, xi0, xi1, xi2, r2max, out, pos):
    """``distance_hits(x0, x1, x2, j, n, xi0, xi1, xi2, r2max, out, pos) -> int``

    Of the candidates k = j, j+1, ..., j+LANES-1, those among the first ``n`` with
    (xi0 - x0[k])^2 + (xi1 - x1[k])^2 + (xi2 - x2[k])^2 < r2max are written, in increasing
    order, to ``out[pos], out[pos+1], ...``; their number is returned.

    ``x0, x1, x2``: float64, contiguous, at least j + LANES long (the positions are padded:
    :func:`positions_by_axis`); ``out`` (int32) must have LANES free slots from ``pos``: all
    LANES are written, those past the returned count with arbitrary indices.
    Nothing is checked (a compiled inner loop).  The coordinates are separate arguments, not
    rows of one array: measured 25% faster (the compiler then keeps their pointers apart).
    """
    sig = types.int64(x0, x1, x2, types.int64, types.int64, types.float64, types.float64,
                      types.float64, types.float64, out, types.int64)

    def codegen(context, builder, signature, args):
        a0, a1, a2, j_, n_, c0, c1, c2, r2m, out_v, pos_ = args
        f64, i32 = ir.DoubleType(), ir.IntType(32)
        vd, vi = ir.VectorType(f64, LANES), ir.VectorType(i32, LANES)
        zeros = ir.Constant(ir.VectorType(i32, LANES), [0] * LANES)

        def splat(val, vt):
            v = builder.insert_element(ir.Constant(vt, ir.Undefined), val, ir.Constant(i32, 0))
            return builder.shuffle_vector(v, v, zeros)

        s = None
        for k, (arr, xi) in enumerate(((a0, c0), (a1, c1), (a2, c2))):
            data = context.make_array(signature.args[k])(context, builder, arr).data
            p = builder.bitcast(builder.gep(data, [j_]), vd.as_pointer())
            d = builder.fsub(splat(xi, vd), builder.load(p, align=8))
            q = builder.fmul(d, d)
            s = q if s is None else builder.fadd(s, q)  # no fast-math flags: no contraction
        iota = ir.Constant(vi, list(range(LANES)))
        hit = builder.and_(builder.fcmp_ordered("<", s, splat(r2m, vd)),
                           builder.icmp_signed("<", iota, splat(builder.trunc(n_, i32), vi)))
        # left-pack the hits' indices: the offsets of the set lanes of each 8-bit mask are a
        # row of a constant table (_COMPRESS_ROWS); row + j is stored as one vector of LANES
        # int32 (the caller guarantees LANES free slots), only the first popcount of which count
        bits = builder.bitcast(hit, ir.IntType(LANES))
        table = _compress_table(builder.module, vi)
        row = builder.load(builder.gep(table, [ir.Constant(i32, 0), builder.zext(bits, i32)]), align=32)
        dst = builder.gep(context.make_array(signature.args[9])(context, builder, out_v).data, [pos_])
        builder.store(builder.add(row, splat(builder.trunc(j_, i32), vi)),
                      builder.bitcast(dst, vi.as_pointer()), align=4)
        popc = cgutils.get_or_insert_function(
            builder.module, ir.FunctionType(bits.type, [bits.type]), f"llvm.ctpop.i{LANES}")
        return builder.zext(builder.call(popc, [bits]), ir.IntType(64))

    return sig, codegen


@nb.njit(cache=True, parallel=True)
def _by_axis(x, perm, out):
    for k in nb.prange(perm.shape[0]):
        p = perm[k]
        out[0, k] = x[p, 0]
        out[1, k] = x[p, 1]
        out[2, k] = x[p, 2]


def positions_by_axis(x, perm=None):
    """(3, N + LANES) float64: the coordinates of ``x[perm]`` by axis, padded with zeros (the
    vector test may read past the last candidate; those lanes are masked)."""
    n = x.shape[0]
    out = np.empty((3, n + LANES))
    out[:, n:] = 0.0
    _by_axis(x, np.arange(n) if perm is None else perm, out)
    return out


@nb.njit(cache=True, inline="always")
def _wrap_cell(c, nc):
    """c mod nc for c in [-nc, 2 nc), without an integer division."""
    if c >= nc:
        return c - nc
    if c < 0:
        return c + nc
    return c


@nb.njit(cache=True, inline="always")
def walk_candidates(x, xs0, xs1, xs2, i, grid, fast, out, base, last):
    """Walk the half-stencil candidates of particle ``i`` of cell-sorted ``x``; write each partner
    within ``r2max`` (squared radius) to ``out[base + n]``, n = 0, 1, ..., and return their number.

    ``grid`` = (L, nc, cell_start, cell_of, offs, noffs, wrap_rule, reach_z, fast, r2max, xs)
    (:attr:`sdpd.engine.neighbors.NeighborList.grid`), where ``xs`` holds the coordinates of ``x`` by
    axis (:func:`positions_by_axis`); the caller passes its rows ``xs0, xs1, xs2`` (as arguments
    they compile to faster code than read from the tuple here).  The write position is clamped to ``base + last``, so ``out``
    must hold ``count + 1`` slots from ``base`` for the result to be complete (callers check).
    ``fast`` must be a literal: True compiles the common case (>= 5 cells along x and y, a z
    stencil that does not wrap onto itself), where every candidate's image is fixed per column;
    False adds the per-pair minimum image along the axes of fewer cells.  Both forms are this
    one function (:func:`walk_candidates_fast`, :func:`walk_candidates_general`).

    Ownership (see :mod:`sdpd.engine.neighbors`): particle indices are cell-major, hence slab-major, so
    a pair belongs to the lower index, except across the periodic x boundary (``wrap_rule``:
    n_slab >= 3) where it belongs to the higher one (slab n_slab - 1 precedes slab 0).  Every
    cell of a stencil column is either wholly before or wholly after i in index order (or is
    i's own cell), so ownership restricts each contiguous run of candidates ``[j0, j1)`` to
    ``[max(j0, i+1), j1)`` (or ``[j0, min(j1, i))`` for a column reached across the x
    boundary); columns wholly on the wrong side are skipped before their runs are looked up.
    For pairs within r_list this is the minimum-image rule exactly: with n_slab >= 3 there are
    >= 4 cells along x, so a cell reached by a wrapped offset holds the partner's minimum image
    and no other cell does.  Branch-free: the distance test is unpredictable, so it is
    arithmetic.  The fast form tests LANES consecutive candidates at a time
    (:func:`distance_hits`, the same arithmetic per candidate, so the same partners); the
    general form writes every candidate and advances the position only on a hit.
    """
    L, nc, cell_start, cell_of, offs, noffs, wrap_rule, reach_z, _, r2max, _ = grid
    L0 = L[0]
    L1 = L[1]
    L2 = L[2]
    h0 = 0.5 * L0
    h1 = 0.5 * L1
    h2 = 0.5 * L2
    nc0 = nc[0]
    nc1 = nc[1]
    nc2 = nc[2]
    full_z = (not fast) and nc2 < 2 * reach_z + 1
    # Along an axis of >= 5 cells each stencil cell is reached by one offset, and a partner
    # within r_list sits in the cell its minimum image falls in: the image is then fixed per
    # column (a shift of 0 or +-L), not per pair.  Axes of fewer cells use the minimum image.
    mi0 = (not fast) and nc0 < 5
    mi1 = (not fast) and nc1 < 5
    mi2 = full_z
    cx = cell_of[i, 0]
    cy = cell_of[i, 1]
    cz = cell_of[i, 2]
    cnt = 0
    for a in range(noffs[0]):
        rx = cx + offs[0, a]
        ccx = _wrap_cell(rx, nc0)
        before = wrap_rule and (rx < 0 or rx >= nc0)  # partners owned only if index < i
        if (ccx > cx) if before else (ccx < cx):
            continue  # the whole plane of columns is on the other side of i in index order
        xi0 = x[i, 0] + (0.0 if mi0 else (L0 if rx < 0 else (-L0 if rx >= nc0 else 0.0)))
        for b in range(noffs[1]):
            ry = cy + offs[1, b]
            ccy = _wrap_cell(ry, nc1)
            if ccx == cx and ccy < cy:
                continue  # a column wholly before i
            xi1 = x[i, 1] + (0.0 if mi1 else (L1 if ry < 0 else (-L1 if ry >= nc1 else 0.0)))
            col = (ccx * nc1 + ccy) * nc2
            # the z-stencil of this column is one or two contiguous runs of cells; with a
            # second run (across the z face) the first is the one below the face
            if full_z:
                z0, z1, z2, z3 = 0, nc2, 0, 0
                sz1 = 0.0
            else:
                lo = cz - reach_z
                hi = cz + reach_z + 1
                if lo < 0:
                    z0, z1, z2, z3 = 0, hi, lo + nc2, nc2
                    sz1 = L2
                elif hi > nc2:
                    z0, z1, z2, z3 = lo, nc2, 0, hi - nc2
                    sz1 = -L2
                else:
                    z0, z1, z2, z3 = lo, hi, 0, 0
                    sz1 = 0.0
            for seg in range(2 if z3 > z2 else 1):
                if seg == 0:
                    j0 = cell_start[col + z0]
                    j1 = cell_start[col + z1]
                    xi2 = x[i, 2]
                else:
                    j0 = cell_start[col + z2]
                    j1 = cell_start[col + z3]
                    xi2 = x[i, 2] + sz1
                if before:
                    j1 = min(j1, i)
                else:
                    j0 = max(j0, i + 1)
                if fast:  # LANES candidates per vector test while the region has room for them
                    for jb in range(j0, j1, LANES):
                        if cnt + LANES <= last:
                            cnt += distance_hits(xs0, xs1, xs2, jb, j1 - jb, xi0, xi1, xi2, r2max, out,
                                                 base + cnt)
                        else:
                            for j in range(jb, min(jb + LANES, j1)):
                                d0 = xi0 - x[j, 0]
                                d1 = xi1 - x[j, 1]
                                d2 = xi2 - x[j, 2]
                                out[base + min(cnt, last)] = j
                                cnt += 1 if d0 * d0 + d1 * d1 + d2 * d2 < r2max else 0
                    continue
                for j in range(j0, j1):
                    d0 = xi0 - x[j, 0]
                    d1 = xi1 - x[j, 1]
                    d2 = xi2 - x[j, 2]
                    if mi0:
                        d0 -= (L0 if d0 > h0 else 0.0) - (L0 if d0 < -h0 else 0.0)
                    if mi1:
                        d1 -= (L1 if d1 > h1 else 0.0) - (L1 if d1 < -h1 else 0.0)
                    if mi2:
                        d2 -= (L2 if d2 > h2 else 0.0) - (L2 if d2 < -h2 else 0.0)
                    out[base + min(cnt, last)] = j
                    cnt += 1 if d0 * d0 + d1 * d1 + d2 * d2 < r2max else 0
    return cnt


# The two compiled forms of the walk, each compiled once and called (not inlined) by the list
# pass and by the engine's cell-walk passes: inlined, the walk multiplied the compile time of
# every generated pass (measured: 60 s instead of 10 s); the call costs a few ns per particle.
@nb.njit(cache=True)
def walk_candidates_fast(x, xs0, xs1, xs2, i, grid, out, base, last):
    """:func:`walk_candidates` with ``fast = True`` (the grid's ``fast`` flag must be set)."""
    return walk_candidates(x, xs0, xs1, xs2, i, grid, True, out, base, last)


@nb.njit(cache=True)
def walk_candidates_general(x, xs0, xs1, xs2, i, grid, out, base, last):
    """:func:`walk_candidates` with ``fast = False`` (any grid)."""
    return walk_candidates(x, xs0, xs1, xs2, i, grid, False, out, base, last)
