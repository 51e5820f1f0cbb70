## The force pass, rendered three times into one module: force_pass (virial "none"),
## force_pass_virial ("box": the box virial by category) and force_pass_slab_virial ("slab": the
## box virial and the pair virial shared among slabs along an axis, Irving-Kirkwood segments).
## Flags: dim (2, 3), walk ("list", "cell"), le (Lees-Edwards images), n_scalar (the model's
## per-particle scalar channels), split (conservative force to f, dissipative + random to f2),
## table (the pass takes the model's per-type-pair table ``tab`` and hands it to the pair function).
## Plug-ins: the kernel function kf_mod.kf of u = r/h and the model's pair function pair_mod.pair.
<%namespace name="c" file="common.mako"/>\
<%def name="force_function(name, virial)">\
<%
    cell = walk == "cell"
    ret = "".join(f", s{k}i, s{k}j" for k in range(n_scalar))
    vx = "vi0 - v[j, 0] - sy * le_vel" if le else "vi0 - v[j, 0]"
    vz = "vi2 - v[j, 2]" if dim == 3 else "0.0"
    pairs = "grid, cap" if cell else "start, nbr"
%>\
@nb.njit(cache=True, parallel=True, fastmath=_FASTMATH)
def ${name}(x, v, ids, aux, ${"tab, " if table else ""}p, L, seed, step, slab_start, phase_slabs, phase_ptr, ${pairs},
               rc2, f_norm, inv_h, f, f2, sc, virial${", sv, svg" if virial == "slab" else ""}):
    """f_i = sum_j pair(i, j); f_j -= the same (half list).  virial[s, 9c + 3a + b] accumulates
    sum r_ij^a f_ij^b of category c (0 conservative, 1 dissipative, 2 random) for slab s."""
    n = x.shape[0]
% if cell:
${c.walk_prologue()}\
% endif
    for i in nb.prange(n):
% for a in range(3):
        f[i, ${a}] = 0.0
% endfor
% if split:
% for a in range(3):
        f2[i, ${a}] = 0.0
% endfor
% endif
% for k in range(n_scalar):
        sc[i, ${k}] = 0.0
% endfor
    virial[:, :] = 0.0
% if virial == "slab":
    sv[:, :, :] = 0.0
    sv_axis = int(svg[0])
% endif
    skey = _step_key(seed, step, 0)
    pt = (p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8], p[9], p[10], p[11], p[12], p[13],
          p[14], p[15])
${c.box(le)}\
${c.slab_loop()}\
% if cell:
                buf = np.empty(cap + 1, np.int32)  # partners of one particle
                sep = np.empty((cap + 1, 8))  # their d0, d1, d2, r^2, r, weight (rows of 64 B)
% endif
                for i in range(slab_start[s], slab_start[s + 1]):
                    xi0 = x[i, 0]
                    xi1 = x[i, 1]
                    xi2 = x[i, 2]
                    vi0 = v[i, 0]
                    vi1 = v[i, 1]
                    vi2 = v[i, 2]
                    idi = ids[i]
                    a0 = 0.0
                    a1 = 0.0
                    a2 = 0.0
% for k in range(n_scalar):
                    u${k} = 0.0
% endfor
% if split:
                    b0 = 0.0
                    b1 = 0.0
                    b2 = 0.0
% endif
% if cell:
## two stages: the separations, r^2, r and weight of every partner into a table, then the pair
## function over the table (short independent chains the CPU overlaps; the same arithmetic)
${c.walk()}\
                    for k in range(nhit):  # stage 1: separations and weights
                        j = buf[k]
${c.separations(dim, le)}\
                        r2 = d0 * d0 + d1 * d1 + d2 * d2
                        r = np.sqrt(r2)
                        sep[k, 0] = d0
                        sep[k, 1] = d1
                        sep[k, 2] = d2
                        sep[k, 3] = r2
                        sep[k, 4] = r
                        sep[k, 5] = f_norm * _kf(r * inv_h)
                    for k in range(nhit):  # stage 2: the pair forces
                        j = buf[k]
                        r2 = sep[k, 3]
                        if r2 < rc2 and r2 > 0.0:
                            d0 = sep[k, 0]
                            d1 = sep[k, 1]
% if dim == 3:
                            d2 = sep[k, 2]
% else:
                            d2 = 0.0  # 2D
% endif
                            r = sep[k, 4]
                            fk = sep[k, 5]
% else:
                    for k in range(start[i], start[i + 1] - 1):
                        j = nbr[k]
${c.separations(dim, le)}\
                        r2 = d0 * d0 + d1 * d1 + d2 * d2
                        if r2 < rc2 and r2 > 0.0:
                            r = np.sqrt(r2)
                            fk = f_norm * _kf(r * inv_h)
% endif
                            idj = ids[j]
                            key = _pair_hash(skey, idi, idj)
                            sgn = 1.0 if idi < idj else -1.0
                            c0, c1, c2, e0, e1, e2, g0, g1, g2${ret} = _pair(
                                pt, aux, ${"tab, " if table else ""}i, j, d0, d1, d2, r,
                                ${vx}, vi1 - v[j, 1], ${vz}, fk, key, sgn)
% if split:
## grouped like the summed order below (interleaving per component measured slower)
% for a in range(3):
                            a${a} += c${a}
% endfor
% for a in range(3):
                            f[j, ${a}] -= c${a}
% endfor
% for a in range(3):
                            t${a} = e${a} + g${a}
% endfor
% for a in range(3):
                            b${a} += t${a}
% endfor
% for a in range(3):
                            f2[j, ${a}] -= t${a}
% endfor
% else:
## the measured order of the summed force (interleaving per component cost 10-17%)
% for a in range(3):
                            t${a} = c${a} + e${a} + g${a}
% endfor
% for a in range(3):
                            a${a} += t${a}
% endfor
% for a in range(3):
                            f[j, ${a}] -= t${a}
% endfor
% endif
% for k in range(n_scalar):
                            u${k} += s${k}i
                            sc[j, ${k}] += s${k}j
% endfor
% if virial != "none":

                            if True:
% for cat in ("c", "e", "g"):
% for a in range(3):
% for b in range(3):
                                virial[s, ${9 * "ceg".index(cat) + 3 * a + b}] += d${a} * ${cat}${b}
% endfor
% endfor
% endfor
% if virial == "slab":
                                ya = xi0 if sv_axis == 0 else (xi1 if sv_axis == 1 else xi2)
                                da = d0 if sv_axis == 0 else (d1 if sv_axis == 1 else d2)
                                _deposit_segment(sv, s, ya, da, svg, d0, d1, d2, c0, c1, c2,
                                                 e0, e1, e2, g0, g1, g2)
% endif

% endif
% for a in range(3):
                    f[i, ${a}] += a${a}
% endfor
% if split:
% for a in range(3):
                    f2[i, ${a}] += b${a}
% endfor
% endif
% for k in range(n_scalar):
                    sc[i, ${k}] += u${k}
% endfor
</%def>\
# generated by sdpd.engine.codegen -- do not edit
import numba as nb
import numpy as np
from sdpd.physics import FASTMATH as _FASTMATH
from sdpd.engine.slab_queue import next_slab as _next_slab
% if walk == "cell":
from sdpd.engine.cell_walk import walk_candidates_fast as _walk_fast, walk_candidates_general as _walk_general
% endif
from ${kf_mod} import ${kf} as _kf
from ${pair_mod} import ${pair} as _pair
from sdpd.physics.noise import pair_hash as _pair_hash, step_key as _step_key
from sdpd.engine.slab_virial import deposit_segment as _deposit_segment


${force_function("force_pass", "none")}

${force_function("force_pass_virial", "box")}

${force_function("force_pass_slab_virial", "slab")}\
