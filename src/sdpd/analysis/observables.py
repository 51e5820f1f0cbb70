"""Observables (docs/model.md and Sec. 5): kinetic temperature, pressure tensor with its
conservative, dissipative and random parts, momentum, density statistics.

Conventions:
* Kinetic temperature (docs/model.md): k_B T_kin = sum_i m_i |v_i - v_cm|^2 / (D (N - 1)),
  the N - 1 removing the conserved total momentum.
* Pressure tensor: P_ab = [sum_i m_i v_ia v_ib + sum_pairs r_ij,a f_ij,b] / V_box, with the pair
  sum split by force category (``virial`` of :class:`sdpd.engine.PairEngine`).  The scalar
  pressure is tr(P)/D.
"""
from __future__ import annotations

import numpy as np

__all__ = ["kinetic_temperature", "kinetic_tensor", "pressure_tensor", "density_stats"]


def kinetic_temperature(state, v=None) -> float:
    """k_B T_kin = sum m |v - v_cm|^2 / (D (N-1)) [energy]."""
    v = state.v if v is None else v
    D = state.dim
    m = state.mass
    vcm = (m[:, None] * v).sum(0) / m.sum()
    dv = v[:, :D] - vcm[:D]
    return float(np.sum(m[:, None] * dv * dv) / (D * (state.N - 1)))


def kinetic_tensor(state):
    D = state.dim
    v = state.v[:, :D]
    return np.einsum("i,ia,ib->ab", state.mass, v, v)


def pressure_tensor(state, virial):
    """Dict of D x D tensors: kinetic, conservative, dissipative, random and total [pressure]."""
    D = state.dim
    V = state.box.volume
    out = {"kinetic": kinetic_tensor(state) / V}
    for k, name in enumerate(("conservative", "dissipative", "random")):
        out[name] = virial[k, :D, :D] / V
    out["total"] = out["kinetic"] + out["conservative"] + out["dissipative"] + out["random"]
    return out


def density_stats(state, d):
    """Mean, standard deviation, min and max of the mass density rho_i = m_i d_i."""
    rho = state.mass * d
    return {"rho_mean": float(rho.mean()), "rho_std": float(rho.std()), "rho_min": float(rho.min()),
            "rho_max": float(rho.max())}
