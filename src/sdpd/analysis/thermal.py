"""Observables of non-isothermal SDPD: temperature profiles and the heat flux.

* :func:`temperature_profile` — particle temperatures T_i = dU/dS (and optionally the kinetic
  temperature per bin) binned along an axis.
* :func:`heat_flux` — the volume-averaged energy flux (Irving-Kirkwood form for pair exchanges)

      J = (1/V_box) [ sum_i (U_i + m_i v_i^2/2) v_i  +  sum_{i<j} q_ij r_ij ],
      q_ij = -2 kappa F_ij/(d_i d_j) (T_i - T_j)     (energy rate from j to i; docs/thermal.md)

  whose conduction part approximates -kappa grad T (the deterministic part only; the random
  heat flux averages to zero).  Evaluated over the engine's Verlet list in numpy (a diagnostic,
  not a hot loop).
"""
from __future__ import annotations

import numpy as np

__all__ = ["temperature_profile", "heat_flux"]


def temperature_profile(sim, axis: int = 0, bins: int = 20, kinetic: bool = False):
    """(centres, T per bin, counts) of the particle temperatures along ``axis``.

    With ``kinetic=True`` a fourth array gives the kinetic temperature per bin,
    sum m |v - v_bin|^2 / (D (n_bin - 1)), from the velocities relative to the bin's mean."""
    st, model = sim.state, sim.model
    T = model.temperatures(st, sim.engine.d)
    L = st.box.L[axis]
    edges = np.linspace(0.0, L, bins + 1)
    idx = np.clip(np.searchsorted(edges, st.x[:, axis], side="right") - 1, 0, bins - 1)
    counts = np.bincount(idx, minlength=bins)
    Tb = np.bincount(idx, weights=T, minlength=bins) / np.maximum(counts, 1)
    centres = 0.5 * (edges[1:] + edges[:-1])
    if not kinetic:
        return centres, Tb, counts
    D = st.dim
    m = st.mass
    tk = np.empty(bins)
    for b in range(bins):
        sel = idx == b
        if sel.sum() < 2:
            tk[b] = np.nan
            continue
        v = st.v[sel, :D]
        vm = (m[sel, None] * v).sum(0) / m[sel].sum()
        tk[b] = float(np.sum(m[sel, None] * (v - vm) ** 2) / (D * (sel.sum() - 1)))
    return centres, Tb, counts, tk


def _pairs(sim):
    """(i, j, r_ij) of the pairs within rc, from the engine's half list."""
    st, nl = sim.state, sim.engine.nlist
    counts = np.diff(nl.start) - 1  # one scratch slot per particle
    keep = np.ones(nl.start[-1], bool)
    keep[nl.start[1:] - 1] = False
    i = np.repeat(np.arange(st.N), counts)
    j = nl.neighbors[: nl.start[-1]][keep]
    r = st.box.minimum_image(st.x[i] - st.x[j])
    r2 = (r * r).sum(1)
    inside = (r2 < sim.model.kernel.rc ** 2) & (r2 > 0)
    return i[inside], j[inside], r[inside]


def heat_flux(sim, weight=None) -> dict:
    """Volume-averaged heat flux [energy/(length^(D-1) time)]: 'conduction', 'convection', 'total'
    (each a D-vector), for a model with ``kappa`` and per-particle temperatures.

    ``weight``: optional function of positions (n, 3) -> (n,) weighting each particle (convection)
    and each pair at its midpoint (conduction), e.g. 2 cos(k x) to project the flux on a Fourier
    mode."""
    st, model = sim.state, sim.model
    d = sim.engine.d
    D = st.dim
    T = model.temperatures(st, d)
    i, j, r = _pairs(sim)
    rn = np.sqrt((r * r).sum(1))
    g = model.kernel.F(rn) / (d[i] * d[j])
    q = -2.0 * model.kappa * g * (T[i] - T[j])
    e = model.internal_energy(st, d) + 0.5 * st.mass * (st.v * st.v).sum(1)
    if weight is not None:
        q = q * weight(st.x[j] + 0.5 * r)
        e = e * weight(st.x)
    V = st.box.volume
    cond = (q[:, None] * r).sum(0)[:D] / V
    conv = (e[:, None] * st.v).sum(0)[:D] / V
    return {"conduction": cond, "convection": conv, "total": cond + conv}
