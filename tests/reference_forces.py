"""Independent O(N^2) numpy implementation of isothermal SDPD (docs/model.md).

Written from the spec, not from the engine: kernels from the table and derivative forms of spec
Sec. 3, the EOS laws of docs/model.md, the viscous coefficients and forces of docs/model.md, the
random-force constructions (A) and (C) of docs/model.md and the per-pair algorithm of spec
Sec. 5.3.  All pairs are found by an explicit minimum-image double loop (``np.triu_indices``).

The only things taken from the package are the pair random numbers, which must be the same draws
to compare forces to round-off (docs/model.md):

* key of the unordered pair at a step: ``sdpd.physics.noise.pair_key(seed, step, id_i, id_j, 0)``;
* three unit-variance numbers: ``sdpd.physics.noise.normal3(key, dist)``;
* vector construction (C): the particle with the lower global id receives +xi, the other -xi
  (xi is antisymmetric so that dp~_ji = -dp~_ij; docs/model.md);
* matrix construction (A): the first triple is (W_xx, W_yy, W_xy sqrt 2) of the symmetric matrix
  W^S, and in 3D a second triple ``normal3(subkey(key, 1), dist)`` gives (W_zz, W_xz sqrt 2,
  W_yz sqrt 2) -- off-diagonal entries of W^S = (W + W^T)/2 have variance 1/2 (docs/model.md (B)).
"""
from __future__ import annotations

import math

import numpy as np

from sdpd.physics import eos as _eos
from sdpd.physics import noise as _noise

# ----------------------------------------------------------------------------- kernels (docs/model.md)
# name -> (h / rc, {D: N_D}); W = N_D / h^D f(s), s = r / h.
KERNEL_TABLE = {
    "lucy": (1.0, {2: 5.0 / math.pi, 3: 105.0 / (16.0 * math.pi)}),
    "cubic": (0.5, {2: 10.0 / (7.0 * math.pi), 3: 1.0 / math.pi}),
    "quintic": (1.0 / 3.0, {2: 7.0 / (478.0 * math.pi), 3: 1.0 / (120.0 * math.pi)}),
    "wendland_c2": (1.0, {2: 7.0 / math.pi, 3: 21.0 / (2.0 * math.pi)}),
    "wendland_c4": (1.0, {2: 9.0 / math.pi, 3: 495.0 / (32.0 * math.pi)}),
    "wendland_c6": (1.0, {2: 78.0 / (7.0 * math.pi), 3: 1365.0 / (64.0 * math.pi)}),
}


def _shape(name, s):
    """(f(s), -f'(s)/s) of the docs/model.md table; s = r/h as a numpy array."""
    s = np.asarray(s, dtype=np.float64)
    f = np.zeros_like(s)
    g = np.zeros_like(s)
    if name == "lucy":  # (1+3s)(1-s)^3 ; f' = -12 s (1-s)^2
        m = s < 1
        t = 1 - s[m]
        f[m] = (1 + 3 * s[m]) * t ** 3
        g[m] = 12 * t ** 2
    elif name == "cubic":  # 1 - 1.5 s^2 + 0.75 s^3 ; 0.25 (2-s)^3
        m1 = s < 1
        m2 = (s >= 1) & (s < 2)
        f[m1] = 1 - 1.5 * s[m1] ** 2 + 0.75 * s[m1] ** 3
        g[m1] = 3 - 2.25 * s[m1]                           # f' = -3 s + 2.25 s^2
        f[m2] = 0.25 * (2 - s[m2]) ** 3
        g[m2] = 0.75 * (2 - s[m2]) ** 2 / s[m2]            # f' = -0.75 (2-s)^2
    elif name == "quintic":  # (3-s)^5 - 6 (2-s)^5 + 15 (1-s)^5, terms dropped past 1 and 2
        m1 = s < 1
        m2 = (s >= 1) & (s < 2)
        m3 = (s >= 2) & (s < 3)
        a = s[m1]
        f[m1] = (3 - a) ** 5 - 6 * (2 - a) ** 5 + 15 * (1 - a) ** 5
        # -f' = 5(3-s)^4 - 30(2-s)^4 + 75(1-s)^4 = 120 s - 120 s^3 + 50 s^4 (constant and s^2 cancel)
        g[m1] = 120 - 120 * a ** 2 + 50 * a ** 3
        a = s[m2]
        f[m2] = (3 - a) ** 5 - 6 * (2 - a) ** 5
        g[m2] = (5 * (3 - a) ** 4 - 30 * (2 - a) ** 4) / a
        a = s[m3]
        f[m3] = (3 - a) ** 5
        g[m3] = 5 * (3 - a) ** 4 / a
    elif name == "wendland_c2":  # (1-s)^4 (1+4s) ; W' = -20 s (1-s)^3 (docs/model.md, Mirheo form)
        m = s < 1
        t = 1 - s[m]
        f[m] = t ** 4 * (1 + 4 * s[m])
        g[m] = 20 * t ** 3
    elif name == "wendland_c4":  # (1-s)^6 (1+6s+35s^2/3) ; W' = -(56/3) s (1+5s)(1-s)^5
        m = s < 1
        t = 1 - s[m]
        f[m] = t ** 6 * (1 + 6 * s[m] + 35 * s[m] ** 2 / 3)
        g[m] = 56.0 / 3.0 * (1 + 5 * s[m]) * t ** 5
    elif name == "wendland_c6":  # (1-s)^8 (1+8s+25s^2+32s^3) ; W' = -22 s (1+7s+16s^2)(1-s)^7
        m = s < 1
        t = 1 - s[m]
        f[m] = t ** 8 * (1 + 8 * s[m] + 25 * s[m] ** 2 + 32 * s[m] ** 3)
        g[m] = 22 * (1 + 7 * s[m] + 16 * s[m] ** 2) * t ** 7
    else:
        raise KeyError(name)
    return f, g


def kernel_WF(name, dim, rc, r):
    """(W(r), F(r) = -W'(r)/r) for a kernel of the docs/model.md table with support ``rc``."""
    h_over_rc, norms = KERNEL_TABLE[name]
    h = rc * h_over_rc
    nd = norms[dim]
    r = np.asarray(r, dtype=np.float64)
    f, g = _shape(name, r / h)
    inside = r < rc
    return np.where(inside, nd / h ** dim * f, 0.0), np.where(inside, nd / h ** (dim + 2) * g, 0.0)


# ----------------------------------------------------------------------------- EOS (docs/model.md)
def pressure(eos, rho):
    """P(rho) from the docs/model.md laws, re-implemented; unknown laws fall back to ``eos``."""
    rho = np.asarray(rho, dtype=np.float64)
    if isinstance(eos, _eos.TaitEOS):
        B = eos.rho0 * eos.c0 ** 2 / eos.gamma
        return B * ((rho / eos.rho0) ** eos.gamma - 1.0) + eos.background_pressure
    if isinstance(eos, _eos.LinearEOS):
        return eos.c ** 2 * (rho - eos.rho0) + eos.background_pressure
    if isinstance(eos, _eos.IdealGasEOS):
        return rho / eos.molecular_mass * eos.kT0
    return np.asarray(eos.pressure(rho), dtype=np.float64)


# ----------------------------------------------------------------------------- pairs
def all_pairs(L, dim, x, rc):
    """Index pairs i < j with 0 < |r_ij| < rc, minimum image; returns (i, j, r_vec, r)."""
    n = x.shape[0]
    i, j = np.triu_indices(n, 1)
    d = x[i] - x[j]
    d[:, dim:] = 0.0
    d[:, :dim] -= L[:dim] * np.round(d[:, :dim] / L[:dim])
    r = np.sqrt((d * d).sum(1))
    m = (r < rc) & (r > 0)
    return i[m], j[m], d[m], r[m]


def density(state, name, rc):
    """d_i = sum_j W_ij including the self term W(0) (docs/model.md)."""
    dim = state.dim
    i, j, _, r = all_pairs(state.box.L, dim, state.x, rc)
    W, _ = kernel_WF(name, dim, rc, r)
    W0, _ = kernel_WF(name, dim, rc, np.zeros(1))
    d = np.full(state.N, W0[0])
    np.add.at(d, i, W)
    np.add.at(d, j, W)
    return d


def _noise_vectors(seed, step, idi, idj, dim, dist, construction):
    """Per-pair unit-variance random numbers, in the package's pair-key semantics.

    ``sample_pair_numbers(seed, step, ids_i, ids_j, 0, dist)`` is row-wise
    ``normal3(pair_key(seed, step, id_i, id_j, 0), dist)`` (checked in test_noise.py)."""
    n = idi.shape[0]
    first = _noise.sample_pair_numbers(seed, step, idi.astype(np.int64), idj.astype(np.int64), 0, dist)
    if construction == "vector":
        xi = first * np.where(idi < idj, 1.0, -1.0)[:, None]
        xi[:, dim:] = 0.0
        return xi
    s2 = 1.0 / math.sqrt(2.0)
    ws = np.zeros((n, 3, 3))
    ws[:, 0, 0], ws[:, 1, 1] = first[:, 0], first[:, 1]
    ws[:, 0, 1] = ws[:, 1, 0] = first[:, 2] * s2
    if dim == 3:
        for k in range(n):
            key = np.uint64(_noise.pair_key(seed, step, int(idi[k]), int(idj[k]), 0))
            w22, w02, w12 = _noise.normal3(np.uint64(_noise.subkey(key, 1)), dist)
            ws[k, 2, 2] = w22
            ws[k, 0, 2] = ws[k, 2, 0] = w02 * s2
            ws[k, 1, 2] = ws[k, 2, 1] = w12 * s2
    return ws


def viscous_coefficients(eta, zeta, dim):
    """a = (D+2) eta/D - zeta, b = (D+2)[zeta + (D-2) eta/D] (docs/model.md)."""
    return (dim + 2) * eta / dim - zeta, (dim + 2) * (zeta + (dim - 2) * eta / dim)


def reference_forces(state, model, step, dt, seed, v=None):
    """Forces of isothermal SDPD on every particle by an O(N^2) pair search (docs/model.md).

    Returns a dict with ``d`` (number densities), ``fC``, ``fD``, ``fR`` (N, 3) conservative,
    dissipative and random forces, ``f`` their sum, and ``virial`` (3, 3, 3): per category
    sum over pairs of r_ij,a f_ij,b (f_ij the force on i from j).
    """
    dim = state.dim
    kname, rc = model.kernel.name, model.kernel.rc
    v = state.v if v is None else v
    x, L, m, ids = state.x, state.box.L, state.mass, state.id
    d = density(state, kname, rc)
    P = pressure(model.eos, m * d)
    pi = P / d ** 2
    i, j, rv, r = all_pairs(L, dim, x, rc)
    _, F = kernel_WF(kname, dim, rc, r)
    e = rv / r[:, None]
    vij = v[i] - v[j]
    vij[:, dim:] = 0.0
    fC = ((pi[i] + pi[j]) * F)[:, None] * rv                       # (P_i/d_i^2 + P_j/d_j^2) F r_ij
    g = F / (d[i] * d[j])
    a, b = viscous_coefficients(model.eta, model.zeta, dim)
    ev = (e * vij).sum(1)
    fD = -g[:, None] * (a * vij + b * e * ev[:, None])            # -g [a v + b e (e.v)]
    fR = np.zeros_like(fC)
    kT = model.kT
    dist = _noise.NOISE_DISTRIBUTIONS[model.distribution]
    if kT > 0 and len(i):
        if model.noise == "vector":                                 # construction (C)
            xi = _noise_vectors(seed, step, ids[i], ids[j], dim, dist, "vector")
            exi = (e * xi).sum(1)[:, None]
            spar = np.sqrt(2 * kT * (a + b) * g)[:, None]
            sperp = np.sqrt(2 * kT * a * g)[:, None]
            fR = (spar * exi * e + sperp * (xi - exi * e)) / math.sqrt(dt)
        else:                                                       # construction (A)
            ws = _noise_vectors(seed, step, ids[i], ids[j], dim, dist, "matrix")
            tr = np.trace(ws, axis1=1, axis2=2) / dim               # tr dW / D
            wbar = ws - tr[:, None, None] * np.eye(3)[None]
            if dim == 2:
                wbar[:, 2, 2] = 0.0
            A = np.sqrt(4 * kT * a * g)
            B = np.sqrt(2 * kT * max(dim * b - (dim - 2) * a, 0.0) * g)
            fR = (A[:, None] * np.einsum("kab,kb->ka", wbar, e) + (B * tr)[:, None] * e) / math.sqrt(dt)
    out = {"d": d, "pairs": (i, j)}
    vir = np.zeros((3, 3, 3))
    for name, fp, c in (("fC", fC, 0), ("fD", fD, 1), ("fR", fR, 2)):
        fi = np.zeros((state.N, 3))
        np.add.at(fi, i, fp)
        np.add.at(fi, j, -fp)
        out[name] = fi
        vir[c] = np.einsum("ka,kb->ab", rv, fp)
    out["f"] = out["fC"] + out["fD"] + out["fR"]
    out["virial"] = vir
    return out
