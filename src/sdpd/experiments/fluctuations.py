"""Experiment "fluctuations": the particle volume sets the thermal fluctuations in SDPD (review
Eq. (8), Sec. 4; docs/model.md).

    <v_i^2> = D k_B T / m_i = D k_B T / (rho0 V_i)

SDPD: one physical fluid (rho0, c0, eta, k_B T fixed) in one box, discretised with spacing
Delta = 1, 1/sqrt 2, 1/2 (particle volume V = Delta^D, mass m = rho0 V): the measured <v^2>
follows 1/V, a straight line of slope -1 in log-log.  DPD: the particle mass is an input,
unrelated to any volume; at fixed m, <v^2> = D k_B T/m is the same at every number density, slope
0 -- DPD has no particle size (review Sec. 3, "Size of DPD particle").

The review's water example (rho0 = 1000 kg/m^3, T = 298 K) in SI units with scipy's k_B:
per-component sqrt(k_B T/(rho0 V)) = 6.4e-11 m/s at V = 1e-3 m^3 (a 0.1 m particle resolving a
1 m sphere) and 2.03 m/s at V = 1e-24 m^3 (a 10 nm particle); the 3D rms speed is sqrt 3 larger.

Measurement: <v^2> = sum_i |v_i - v_cm|^2 / (N - 1) per snapshot (the N - 1 for the conserved
momentum), averaged over snapshots after equilibration; its error from block averages.  The
slope is the least-squares slope of ln <v^2> on ln V, with its standard error propagated from
the per-point errors.
"""
from __future__ import annotations

import math
import os
import time

import numpy as np

from ..analysis.measurements import block_average
from ..physics.eos import TaitEOS
from ..integrators.schemes import VelocityVerlet
from ..physics.kernels import LucyKernel
from ..models import DPD, IsothermalSDPD
from ..builders.lattice import fluid_state
from ..simulation import Simulation
from .common import format_table, new_figure, output_dir, random_fluid_state, save_figure, save_json

__all__ = ["run", "water_table", "velocity_variance", "loglog_slope"]

WATER_RHO0 = 1000.0  # kg/m^3
WATER_T = 298.0      # K


def water_table(volumes=(1e-3, 1e-9, 1e-15, 1e-21, 1e-24), rho0=WATER_RHO0, T=WATER_T):
    """Rows (V [m^3], particle size V^(1/3) [m], m [kg], per-component rms sqrt(k_B T/m) [m/s],
    3D rms speed [m/s]) for water (review Sec. 4; docs/model.md)."""
    from scipy.constants import k as k_B
    rows = []
    for V in volumes:
        m = rho0 * V
        s = math.sqrt(k_B * T / m)
        rows.append((float(V), float(V) ** (1.0 / 3.0), m, s, math.sqrt(3.0) * s))
    return rows


def velocity_variance(sim, steps: int, period: int, n_blocks: int = 10):
    """Mean and standard error (block averages) of sum_i |v_i - v_cm|^2 / (N - 1) over ``steps`` steps."""
    vals = []
    for _ in range(steps // period):
        sim.run(period)
        st = sim.state
        D = st.dim
        m = st.mass
        vcm = (m[:, None] * st.v).sum(0) / m.sum()
        dv = st.v[:, :D] - vcm[:D]
        vals.append(float((dv * dv).sum() / (st.N - 1)))
    mean, err, _ = block_average(np.asarray(vals), n_blocks)
    return mean, err


def loglog_slope(V, v2, err):
    """Weighted least-squares slope of ln v2 against ln V and its standard error."""
    x = np.log(np.asarray(V, float))
    y = np.log(np.asarray(v2, float))
    s = np.asarray(err, float) / np.asarray(v2, float)
    w = 1.0 / np.maximum(s, 1e-12) ** 2
    xm = (w * x).sum() / w.sum()
    ym = (w * y).sum() / w.sum()
    sxx = (w * (x - xm) ** 2).sum()
    slope = (w * (x - xm) * (y - ym)).sum() / sxx
    return float(slope), float(math.sqrt(1.0 / sxx))


def _sdpd_run(spacing, box_len, kT, steps, seed, rho0=1.0, c0=1.0, eta=0.5):
    n = int(round(box_len / spacing))
    st = fluid_state("square", (n, n), spacing=box_len / n, rho0=rho0, kT=kT, seed=seed)
    d = st.spacing
    model = IsothermalSDPD(LucyKernel(3.0 * d, 2), TaitEOS(rho0=rho0, c0=c0), eta=eta, kT=kT)
    # the same fraction of the viscous limit 0.125 Delta^2/nu at every resolution (docs/model.md),
    # so the O(dt) temperature bias is the same relative error at every point
    dt = 0.8 * min(0.125 * d * d / (eta / rho0), 0.25 * d / c0)
    sim = Simulation(st, model, VelocityVerlet(dt), seed=seed + 100)
    sim.run(steps // 2)  # equilibration (the lattice start shares k_B T with the potential energy)
    v2, err = velocity_variance(sim, steps, max(1, steps // 100))
    return {"model": "SDPD", "Delta": d, "V": d * d, "m": float(st.mass[0]), "N": st.N, "dt": dt,
            "v2": v2, "err": err, "v2_expected": 2 * kT / float(st.mass[0])}


def _dpd_run(number_density, box_len, kT, steps, seed):
    st = random_fluid_state((box_len,) * 3, number_density, kT, mass=1.0, seed=seed)
    # the GW fluid's compressibility a rho ~ 75 kT held: a = 75 kT/rho (docs/dpd.md)
    model = DPD(a=75.0 * kT / number_density, gamma=4.5, kT=kT, rc=1.0)
    sim = Simulation(st, model, VelocityVerlet(0.01), seed=seed + 100)
    sim.run(300)  # relax the random start (its overlaps heat the fluid at first)
    v2, err = velocity_variance(sim, steps, max(1, steps // 100))
    return {"model": "DPD", "Delta": (1.0 / number_density) ** (1 / 3), "V": 1.0 / number_density, "m": 1.0,
            "N": st.N, "dt": 0.01, "v2": v2, "err": err, "v2_expected": 3 * kT}


def run(quick=False, out=None, say=print) -> dict:
    t0 = time.perf_counter()
    d = output_dir(out)
    kT = 1e-3
    box_len = 12.0 if quick else 24.0
    steps = 400 if quick else 2000
    spacings = (1.0, 2 ** -0.5, 0.5)
    rows = [_sdpd_run(s, box_len, kT, steps, seed=11 + i) for i, s in enumerate(spacings)]
    dpd_rows = [_dpd_run(n, 5.0 if quick else 8.0, 1.0, 200 if quick else 1000, seed=21 + i)
                for i, n in enumerate((3.0, 6.0, 12.0))]
    slope, slope_err = loglog_slope([r["V"] for r in rows], [r["v2"] for r in rows], [r["err"] for r in rows])
    dslope, dslope_err = loglog_slope([r["V"] for r in dpd_rows], [r["v2"] for r in dpd_rows],
                                      [r["err"] for r in dpd_rows])
    say("fluctuations: <v^2> against particle volume V (review Eq. (8): <v^2> = D kT/(rho0 V) for SDPD)")
    say(format_table(["model", "Delta", "V", "m", "N", "<v^2>", "+-", "D kT/m", "ratio"],
                     [(r["model"], r["Delta"], r["V"], r["m"], r["N"], r["v2"], r["err"], r["v2_expected"],
                       r["v2"] / r["v2_expected"]) for r in rows + dpd_rows]))
    say(f"SDPD log-log slope d ln<v^2>/d ln V = {slope:.4f} +- {slope_err:.4f} (expected -1)")
    say(f"DPD  (m = 1 at every number density)  slope = {dslope:.4f} +- {dslope_err:.4f} (no volume scale: 0)")
    water = water_table()
    say("\nwater, rho0 = 1000 kg/m^3, T = 298 K (review Sec. 4):")
    say(format_table(["V [m^3]", "size [m]", "m [kg]", "rms/component [m/s]", "3D rms [m/s]"], water,
                     floatfmt="{:.3g}"))
    res = {"sdpd": rows, "dpd": dpd_rows, "slope": slope, "slope_err": slope_err, "dpd_slope": dslope,
           "dpd_slope_err": dslope_err, "water": [dict(zip(("V", "size", "m", "rms_component", "rms_3d"), w))
                                                   for w in water],
           "kT": kT, "quick": quick, "seconds": time.perf_counter() - t0}
    fig, (ax, bx) = new_figure(2)
    V = np.array([r["V"] for r in rows])
    ax.errorbar(V, [r["v2"] for r in rows], [r["err"] for r in rows], fmt="o", label="SDPD measured")
    vv = np.geomspace(V.min() * 0.8, V.max() * 1.25)
    ax.plot(vv, 2 * kT / vv, "-", label=r"$D k_BT/(\rho_0 V)$")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("particle volume V")
    ax.set_ylabel(r"$\langle v^2\rangle$")
    ax.set_title(f"SDPD 2D: slope {slope:.3f}")
    ax.legend()
    wV = np.array([w[0] for w in water])
    bx.loglog(wV, [w[3] for w in water], "s-")
    bx.set_xlabel(r"V [m$^3$]")
    bx.set_ylabel(r"$\sqrt{k_BT/m}$ [m/s]")
    bx.set_title("water, 298 K (review Sec. 4)")
    save_figure(fig, os.path.join(d, "fluctuations.png"))
    save_json(os.path.join(d, "fluctuations.json"), res)
    say(f"wrote {os.path.join(d, 'fluctuations.png')} and fluctuations.json ({res['seconds']:.0f} s)")
    return res
