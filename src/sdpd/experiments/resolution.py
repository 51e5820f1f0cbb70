"""Experiment "resolution": does the fluid stay the same when the particles get smaller?
(review Sec. 3 "Resolution in DPD", Eq. (7); Sec. 4.)

The same fluid (mass density rho0, temperature k_B T, one periodic box) is discretised with
particle spacing Delta, Delta/sqrt 2 and Delta/2 (s = Delta/Delta_0 = 1, 0.707, 0.5), and its
kinematic viscosity nu is measured from imposed transverse waves
(:func:`sdpd.analysis.transport.measure_shear_viscosity`).

SDPD (2D, Lucy kernel, r_c = 3 Delta, Tait EOS): the input eta, rho0, c0, k_B T are physical
parameters; the particle mass follows m = rho0 Delta^D.  The measured nu must stay at eta/rho0.

DPD (3D): the DPD practitioner's refinement.  The DPD number density per r_c^3 stays 3 (so
r_c = 3^(1/3) Delta), the mass density stays rho0 (m = rho0 Delta^3), and the model parameters
a [force], gamma [mass/time], k_B T are held at their values in physical units.  Each run is done
in its own DPD units (r_c = m = k_B T = 1); there the parameters become

    a_s = a_0 s,   gamma_s = gamma_0 s^(1 - D/2),   nu_phys = nu_s s^(1 - D/2)

(length unit r_c ~ s, time unit r_c sqrt(m/k_B T) ~ s^(1 + D/2)), and because viscosity is
intensive each run can use the same box size in its own units (same cost).  Review Eq. (7) with
these parameters predicts nu_phys = nu_K + nu_D with nu_K unchanged and nu_D ~ 1/s; the measured
change is reported next to it (Eq. (7) neglects the conservative forces, so it is only an
estimate, review Sec. 3).
"""
from __future__ import annotations

import os
import time

import numpy as np

from ..physics.eos import TaitEOS
from ..integrators.schemes import VelocityVerlet
from ..physics.kernels import LucyKernel
from ..models import DPD, IsothermalSDPD, marsh_viscosity
from ..builders.lattice import fluid_state
from ..simulation import Simulation
from ..analysis.transport import measure_shear_viscosity
from .common import format_table, new_figure, output_dir, random_fluid_state, save_figure, save_json

__all__ = ["run", "sdpd_viscosity", "dpd_viscosity", "SCALES"]

SCALES = (1.0, 2 ** -0.5, 0.5)

# SDPD fluid (units: Delta_0 = 1, rho0 = 1); as tests/test_viscosity.py: c0 = 2 keeps the lattice's
# spurious shear modulus negligible, k_B T small so the wave dominates the thermal noise
SDPD_FLUID = dict(rho0=1.0, eta=2.0, c0=2.0, kT=1e-5, U=0.1)
# DPD fluid at s = 1 (Groot-Warren): rho = 3 / r_c^3, a = 25, gamma = 4.5, k_B T = 1
# one transverse wave (no advective coupling) at U = 0.5, with an unperturbed twin subtracted
# (sdpd.analysis.transport.measure_shear_viscosity(subtract=True)): the thermal noise of DPD (k_B T = 1)
# would otherwise dominate the quick runs
DPD_FLUID = dict(a=25.0, gamma=4.5, kT=1.0, rho=3.0, U=0.5)


def sdpd_viscosity(s, box=(24.0, 8.0), t_end=12.0, seed=1):
    """Measured nu of the SDPD fluid at spacing s (2D square lattice in a fixed box)."""
    f = SDPD_FLUID
    nx, ny = (int(round(L / s)) for L in box)
    st = fluid_state("square", (nx, ny), spacing=box[0] / nx, rho0=f["rho0"], kT=f["kT"], seed=seed)
    d = st.spacing
    model = IsothermalSDPD(LucyKernel(3.0 * d, 2), TaitEOS(rho0=f["rho0"], c0=f["c0"]), eta=f["eta"], kT=f["kT"])
    dt = 0.02 * d * d  # viscous limit 0.125 Delta^2 / nu = 0.0625 Delta^2 (docs/model.md)
    sim = Simulation(st, model, VelocityVerlet(dt), seed=seed + 1)
    period = max(1, int(round(0.2 / dt)))
    r = measure_shear_viscosity(sim, f["U"], t_end, kT=f["kT"], period=period, modes=((0, 1),), t_min=1.0)
    return {"s": s, "Delta": d, "N": st.N, "dt": dt, "nu": r["nu"], "err": r["err"], "nu_input": f["eta"] / f["rho0"],
            "k_rc": r["k"] * 3.0 * d}


def dpd_viscosity(s, box_len=8.0, t_end=6.0, seed=3, dim=3):
    """Measured nu (in the units of s = 1) of the DPD fluid refined to s, with a, gamma, k_B T and
    the mass density held (module docstring)."""
    f = DPD_FLUID
    a = f["a"] * s
    gamma = f["gamma"] * s ** (1.0 - dim / 2.0)
    st = random_fluid_state((box_len,) * dim, f["rho"], f["kT"], seed=seed)
    sim = Simulation(st, DPD(a=a, gamma=gamma, kT=f["kT"], rc=1.0, dim=dim), VelocityVerlet(0.01), seed=seed + 7)
    sim.run(200)
    r = measure_shear_viscosity(sim, f["U"], t_end, kT=f["kT"], period=10, subtract=True)
    to_phys = s ** (1.0 - dim / 2.0)
    nu_m, nu_k, nu_d = marsh_viscosity(gamma, f["rho"], f["kT"], 1.0, 1.0, dim)
    return {"s": s, "a": a, "gamma": gamma, "N": st.N, "nu_dpd_units": r["nu"], "nu": r["nu"] * to_phys,
            "err": r["err"] * to_phys, "nu_eq7": nu_m * to_phys, "nu_eq7_K": nu_k * to_phys, "nu_eq7_D": nu_d * to_phys}


def run(quick=False, out=None, say=print) -> dict:
    t0 = time.perf_counter()
    d = output_dir(out)
    sd = [sdpd_viscosity(s, t_end=6.0 if quick else 16.0) for s in SCALES]
    dp = [dpd_viscosity(s, box_len=8.0 if quick else 10.0, t_end=6.0 if quick else 8.0) for s in SCALES]
    nu0 = sd[0]["nu_input"]
    sd_spread = max(abs(r["nu"] / nu0 - 1.0) for r in sd)
    dp_change = dp[-1]["nu"] / dp[0]["nu"] - 1.0
    eq7_change = dp[-1]["nu_eq7"] / dp[0]["nu_eq7"] - 1.0
    say("resolution: the same fluid at Delta, Delta/sqrt2, Delta/2 (review Sec. 3)")
    say("SDPD (2D, Lucy, rc = 3 Delta): input nu = eta/rho0 = %g" % nu0)
    say(format_table(["Delta", "N", "dt", "k rc", "nu measured", "+-", "nu/nu_input"],
                     [(r["Delta"], r["N"], r["dt"], r["k_rc"], r["nu"], r["err"], r["nu"] / nu0) for r in sd]))
    say("DPD (3D, a, gamma, kT and mass density held; nu in units of the Delta_0 run):")
    say(format_table(["s", "a (DPD units)", "gamma (DPD units)", "nu measured", "+-", "Eq. 7", "nu/nu(s=1)",
                      "Eq.7/Eq.7(s=1)"],
                     [(r["s"], r["a"], r["gamma"], r["nu"], r["err"], r["nu_eq7"], r["nu"] / dp[0]["nu"],
                       r["nu_eq7"] / dp[0]["nu_eq7"]) for r in dp]))
    say(f"SDPD: max |nu/nu_input - 1| = {sd_spread:.3f};  DPD: nu(Delta/2)/nu(Delta) - 1 = {dp_change:+.3f} "
        f"(Eq. 7 predicts {eq7_change:+.3f})")
    res = {"sdpd": sd, "dpd": dp, "sdpd_max_deviation": sd_spread, "dpd_change": dp_change,
           "eq7_change": eq7_change, "quick": quick, "seconds": time.perf_counter() - t0}
    fig, ax = new_figure(1)
    S = np.array(SCALES)
    ax.errorbar(S, [r["nu"] / nu0 for r in sd], [r["err"] / nu0 for r in sd], fmt="o-", label="SDPD measured / input")
    ax.errorbar(S, [r["nu"] / dp[0]["nu"] for r in dp], [r["err"] / dp[0]["nu"] for r in dp], fmt="s-",
                label=r"DPD measured / measured at $\Delta_0$")
    ax.plot(S, [r["nu_eq7"] / dp[0]["nu_eq7"] for r in dp], "k--", label="DPD, review Eq. (7)")
    ax.axhline(1.0, color="grey", lw=0.5)
    ax.set_xlabel(r"$\Delta/\Delta_0$")
    ax.set_ylabel(r"$\nu / \nu_{\rm ref}$")
    ax.invert_xaxis()
    ax.legend()
    save_figure(fig, os.path.join(d, "resolution.png"))
    save_json(os.path.join(d, "resolution.json"), res)
    say(f"wrote {os.path.join(d, 'resolution.png')} and resolution.json ({res['seconds']:.0f} s)")
    return res
