"""Case-file support for walls, driven flows and Lees-Edwards shear (docs/walls-and-flows.md).

The case tables ``[walls]``, ``[flow]`` and ``[profile]`` (declared in :data:`sdpd.config.SCHEMA`)
are turned into objects here, so that :func:`sdpd.config.build_simulation` only dispatches:

* ``[walls] type = "channel"``: :func:`sdpd.boundaries.walls.channel_state` (square / simple-cubic lattice,
  ``system.n`` counts the *fluid* cells, the ``walls.layers`` wall layers are added on both
  sides along y), :class:`sdpd.models.WallSDPD` (Morris no-slip, docs/walls-and-flows.md), and the walls
  frozen and moving at ``walls.velocity_lo`` / ``walls.velocity_hi`` along x.
* ``[flow] body_force``: :class:`sdpd.forces.body.BodyForce` (g along x on the fluid, spec
  Sec. 13.6); with ``flow.forcing = "reverse_poiseuille"`` the periodic two-stream force of
  docs/walls-and-flows.md (:class:`sdpd.forces.body.ReversePoiseuilleForce`).
* ``[flow] shear_rate``: Lees-Edwards boundaries (:class:`sdpd.boundaries.lees_edwards.LeesEdwards`);
  with ``flow.initial_shear`` the initial velocities get the profile u_x = gamma-dot (y - L_y/2).

:func:`exact_velocity` is the analytic steady profile u_x(y) of such a case (sdpd.analysis.reference_flows), used
for the ``vx_exact`` column of ``profile.csv`` and as the reference of a resolution study
(:func:`sdpd.config.resolution.resolution_case_study`).
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["has_flow", "wall_layers", "build_flow_simulation", "mean_flow_frame", "exact_velocity", "profile_logger", "profile_start",
           "write_profile", "scaled_case"]


def has_flow(case) -> bool:
    """True when the case uses walls, a body force or Lees-Edwards shear."""
    w, fl = case.get("walls", {}), case.get("flow", {})
    return (w.get("type", "none") != "none" or fl.get("body_force", 0.0) != 0.0
            or fl.get("shear_rate", 0.0) != 0.0)


def _cells(n, D):
    return [int(n)] * D if not isinstance(n, list) else [int(k) for k in n]


def wall_layers(case) -> int:
    """walls.layers, or its default ceil(rc / spacing) (a wall at least rc thick)."""
    s, k, w = case["system"], case["kernel"], case["walls"]
    if w.get("layers") is not None:
        return w["layers"]
    rc = k["rc"] if k["rc"] is not None else k["rc_over_spacing"] * s["spacing"]
    return int(math.ceil(rc / s["spacing"] - 1e-9))


def build_flow_simulation(case, kernel, eos):
    """The Simulation of a case with walls / body force / shear (called by build_simulation).

    Returns the Simulation with ``sim.channel`` (the :class:`sdpd.boundaries.walls.Channel` or None) set.
    ValueError from the objects propagates (build_simulation names the stage).
    """
    from ..forces.body import BodyForce, ReversePoiseuilleForce
    from ..boundaries.lees_edwards import LeesEdwards, shear_velocities
    from .viscous import isothermal_model
    from ..builders.lattice import fluid_state
    from ..simulation import Simulation
    from ..boundaries.walls import FLUID, channel_state

    s, m, i, w, fl = (case[t] for t in ("system", "model", "integrator", "walls", "flow"))
    D, spacing = s["dimension"], s["spacing"]
    channel = None
    if w["type"] == "channel":
        cells = _cells(s["n"], D)
        tang = [c for a, c in enumerate(cells) if a != 1]
        vel = ((w["velocity_lo"], 0.0, 0.0), (w["velocity_hi"], 0.0, 0.0))
        state, channel = channel_state(s["lattice"], tang, cells[1], spacing, s["rho0"], kernel.rc,
                                       kT=m["kT"], seed=case["seed"], wall_layers=wall_layers(case),
                                       velocities=vel)
    else:
        state = fluid_state(s["lattice"], s["n"], spacing, s["rho0"], kT=m["kT"], seed=case["seed"])
    model, integ = isothermal_model(case, kernel, eos, spacing, channel)
    le = None
    if fl["shear_rate"] != 0.0:
        le = LeesEdwards(fl["shear_rate"])
        if fl["initial_shear"]:
            shear_velocities(state, fl["shear_rate"])
    sim = Simulation(state, model, integ, seed=case["seed"], skin=case["neighbors"]["skin"],
                     dt_policy=i["dt_policy"], lees_edwards=le)
    if channel is not None:
        channel.attach(sim)
    g = fl["body_force"]
    if g != 0.0:
        if fl["forcing"] == "reverse_poiseuille":
            sim.add_force(ReversePoiseuilleForce(g))
        else:
            sim.add_force(BodyForce(g, types=[FLUID] if channel is not None else None))
    sim.channel = channel
    sim.mean_flow = mean_flow_frame(case, channel)
    return sim


def mean_flow_frame(case, channel=None):
    """The fluid's mean-flow frame of ``thermo`` (Simulation.mean_flow) for a case with a
    planar flow: one slab per lattice layer along y, over the fluid of a channel or the whole box
    of reverse Poiseuille; None otherwise (Lees-Edwards: the Simulation's own imposed profile; a
    uniform body force: the centre of mass; curved walls: sdpd.config.curved)."""
    from ..analysis.observables import SlabMeanFlow
    fl = case.get("flow", {})
    reverse = fl.get("body_force", 0.0) != 0.0 and fl.get("forcing") == "reverse_poiseuille"
    if channel is None and not reverse:
        return None
    layers = _cells(case["system"]["n"], case["system"]["dimension"])[1]
    if channel is not None:
        return SlabMeanFlow(axis=channel.axis, bins=layers, lo=channel.lo, hi=channel.hi)
    return SlabMeanFlow(axis=1, bins=layers)


def exact_velocity(case, y, box_ly):
    """Analytic steady u_x(y) [length/time] of a flow case, or None when there is none.

    Channel: Poiseuille g y'(H - y')/(2 nu) plus the Couette part u_lo + (u_hi - u_lo) y'/H,
    y' = y - lo (docs/walls-and-flows.md); reverse Poiseuille (docs/walls-and-flows.md); Lees-Edwards shear:
    gamma-dot (y - L_y/2).  nu = eta / rho0.
    """
    from ..analysis.reference_flows import couette_profile, poiseuille_profile, reverse_poiseuille_profile
    s, m, w, fl = (case[t] for t in ("system", "model", "walls", "flow"))
    nu = m["eta"] / s["rho0"]
    y = np.asarray(y, float)
    if w["type"] == "channel":
        lo, H = wall_layers(case) * s["spacing"], _cells(s["n"], s["dimension"])[1] * s["spacing"]
        yp = y - lo
        u = w["velocity_lo"] + couette_profile(yp, w["velocity_hi"] - w["velocity_lo"], H)
        if fl["body_force"] != 0.0:
            u = u + poiseuille_profile(yp, fl["body_force"], nu, H)
        return u
    if fl["shear_rate"] != 0.0:
        return fl["shear_rate"] * (y - 0.5 * box_ly)
    if fl["body_force"] != 0.0 and fl["forcing"] == "reverse_poiseuille":
        return reverse_poiseuille_profile(y, fl["body_force"], nu, box_ly)
    return None


def profile_logger(case, sim):
    """The ProfileLogger of a case's [profile] table (None when profile.bins = 0).

    Along y; with walls the fluid only, over [lo, hi) (one slab per fluid layer when
    profile.bins = system.n along y).  It samples the whole run; :func:`profile_start`
    picks the samples that enter the averages.
    """
    from ..io.profiles import ProfileLogger
    p = case["profile"]
    if p["bins"] == 0:
        return None
    ch = getattr(sim, "channel", None)
    polymer = sim.model.particle_stresses(sim.state, sim.density) is not None
    if ch is not None:
        return ProfileLogger(axis=1, bins=p["bins"], period=p["period"], types=[0], lo=ch.lo, hi=ch.hi,
                             start_step=sim.step, particle_stress=polymer)
    return ProfileLogger(axis=1, bins=p["bins"], period=p["period"], start_step=sim.step, particle_stress=polymer)


def profile_start(case, prof):
    """First step averaged: start_fraction of the sampled steps, or the first sample when fewer
    than 2 samples would remain (a very short run)."""
    if not prof.steps:
        return 0
    first, last = prof.steps[0], prof.steps[-1]
    start = first + math.ceil(case["profile"]["start_fraction"] * (last - first) - 1e-9)
    if sum(1 for st in prof.steps if st >= start) < 2:
        return first
    return start


def _profile_result(case, prof):
    start = profile_start(case, prof)
    n = sum(1 for st in prof.steps if st >= start)
    nb = min(case["profile"]["blocks"], n)
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return prof.result(start_step=start, n_blocks=nb)


def _slab_exact(case, prof, box_ly, res=None):
    """The analytic profile averaged over each slab (64 points per slab).

    Under Lees-Edwards shear a uniform velocity is not fixed by the boundaries (each wrap
    across y changes the box momentum by m gamma-dot L_y), so the exact profile is shifted by
    the measured mass-weighted mean velocity of ``res`` (the slab result)."""
    c = prof.centres()
    w = c[1] - c[0] if c.size > 1 else (prof._hi_value() - (prof.lo or 0.0))
    off = (np.arange(64) + 0.5) / 64 - 0.5
    u = exact_velocity(case, c[:, None] + w * off[None, :], box_ly)
    if u is None:
        return None
    u = u.mean(axis=1)
    if case["flow"]["shear_rate"] != 0.0 and res is not None:
        rho = res["rho"]
        u = u + float(np.sum(rho * (res["vx"] - u)) / np.sum(rho))
    return u


def write_profile(case, sim, prof, path):
    """Write ``prof``'s result to ``path`` (CSV) with a ``vx_exact`` column (the analytic
    profile averaged over each slab) when the case has one.  Blocks: min(profile.blocks,
    samples; from :func:`profile_start`); returns the result dict, or None when fewer than 2
    samples were taken."""
    from ..io.profiles import write_profile_table
    if prof.n_samples < 2:
        return None
    res = _profile_result(case, prof)
    ex = _slab_exact(case, prof, sim.state.box.L[1], res)
    if ex is not None:
        res["vx_exact"] = ex
    write_profile_table(path, res)
    return res


# ----------------------------------------------------------------------------- resolution
def scaled_case(case, factor: float):
    """The case refined by ``factor`` at fixed physical size and rc/Delta (review Eq. 19):
    spacing / factor, cells and profile bins * factor, and dt at the same fraction of the
    tighter of the acoustic (∝ Delta) and viscous (∝ Delta^2) limits (docs/model.md);
    integrator.steps and the output periods scaled so the physical times stay the same."""
    import copy
    c = copy.deepcopy(case)
    f = float(factor)
    s, k, i, m = c["system"], c["kernel"], c["integrator"], c["model"]
    if k["rc"] is not None:
        k["rc_over_spacing"], k["rc"] = k["rc"] / s["spacing"], None
    n = _cells(s["n"], s["dimension"])
    nn = [int(round(v * f)) for v in n]
    if any(abs(a - v * f) > 1e-9 for a, v in zip(nn, n)):
        raise ValueError(f"refinement factor {factor:g} does not give whole cell counts from system.n = {s['n']}")
    s["n"] = nn
    if c["walls"].get("layers") is not None:
        c["walls"]["layers"] = int(round(c["walls"]["layers"] * f))
    d0 = s["spacing"]
    d1 = d0 / f
    s["spacing"] = d1
    c0 = c["eos"].get("c0", c["eos"].get("c", 1.0))
    nu = m["eta"] / s["rho0"]
    lim0 = min(0.25 * d0 / c0, 0.125 * d0 * d0 / nu if nu > 0 else math.inf)
    lim1 = min(0.25 * d1 / c0, 0.125 * d1 * d1 / nu if nu > 0 else math.inf)
    ratio = lim1 / lim0
    dt1 = i["dt"] * ratio
    scale = i["dt"] / dt1
    i["dt"] = dt1
    i["steps"] = int(math.ceil(i["steps"] * scale - 1e-9))
    o, p = c["output"], c["profile"]
    for key in ("thermo_period", "trajectory_period"):
        if o.get(key):
            o[key] = max(1, int(round(o[key] * scale)))
    p["period"] = max(1, int(round(p["period"] * scale)))
    p["bins"] = int(round(p["bins"] * f))
    return c
