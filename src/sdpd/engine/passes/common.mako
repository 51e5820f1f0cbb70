## Pieces shared by the density and the force pass (sdpd.engine.codegen renders them).
## Every piece is written at the indentation it has in the pass.
<%def name="walk_prologue()">\
    fast = grid[8]
    xs0 = grid[10][0]  # the coordinates by axis
    xs1 = grid[10][1]
    xs2 = grid[10][2]
</%def>
<%def name="box(le)">\
    L0 = L[0]
    L1 = L[1]
    L2 = L[2]
    h0 = 0.5 * L0  # branch-free minimum image: wrapped positions give |d| < L
    h1 = 0.5 * L1
    h2 = 0.5 * L2
% if le:
    le_shift = L[3]
    le_vel = L[4]
% endif
</%def>
<%def name="slab_loop()">\
    queue = np.zeros(phase_ptr.shape[0], np.int64)  # slabs taken, per phase
    for ph in range(phase_ptr.shape[0] - 1):
        p0 = phase_ptr[ph]
        ns = phase_ptr[ph + 1] - p0
        for _w in nb.prange(ns):  # a worker: takes slabs until none is left
            while True:
                q = _next_slab(queue, ph)
                if q >= ns:
                    break
                s = phase_slabs[p0 + q]
</%def>
<%def name="walk()">\
                    if fast:  # the two compiled forms of the one walk (walk_candidates)
                        nhit = _walk_fast(x, xs0, xs1, xs2, i, grid, buf, 0, cap)
                    else:
                        nhit = _walk_general(x, xs0, xs1, xs2, i, grid, buf, 0, cap)
</%def>
<%def name="separations(dim, le)">\
% if le:
                        d1 = xi1 - x[j, 1]
                        sy = (1.0 if d1 > h1 else 0.0) - (1.0 if d1 < -h1 else 0.0)
                        d1 -= sy * L1
                        d0 = xi0 - x[j, 0] - sy * le_shift
                        d0 -= (L0 if d0 > h0 else 0.0) - (L0 if d0 < -h0 else 0.0)
% else:
                        d0 = xi0 - x[j, 0]
                        d0 -= (L0 if d0 > h0 else 0.0) - (L0 if d0 < -h0 else 0.0)
                        d1 = xi1 - x[j, 1]
                        d1 -= (L1 if d1 > h1 else 0.0) - (L1 if d1 < -h1 else 0.0)
% endif
% if dim == 3:
                        d2 = xi2 - x[j, 2]
                        d2 -= (L2 if d2 > h2 else 0.0) - (L2 if d2 < -h2 else 0.0)
% else:
                        d2 = 0.0  # 2D
% endif
</%def>
