"""The profile, wall-force and wall-torque outputs of the flow cases ([profile] and [walls]):
their loggers, what a checkpoint keeps of them (so that a restart continues them exactly), and
profile.csv / radial_profile.csv, wall_forces.csv, wall_torques.csv at the end of a run.
"""
from __future__ import annotations

import os

__all__ = ["flow_operations", "flow_checkpoint_extras", "restore_flow_operations",
           "finish_flow_operations"]


def flow_operations(case, sim, out):
    """The profile, wall-force and (curved walls) wall-torque loggers of a case's [profile] /
    [walls] tables, attached to ``sim``: {"profile": ..., "walls": ..., "torques": ...} (None
    where the case has none)."""
    from ..config.curved import radial_profile_logger
    from ..config.flows import profile_logger
    from ..boundaries.curved import WallTorqueLogger
    from ..boundaries.walls import WallForceLogger
    ops = {"profile": None, "walls": None, "torques": None}
    if "profile" not in case:
        return ops
    chains = case.get("chains", {})
    if chains.get("number", 0) > 0 and chains["log_period"] > 0:  # polymer chains: chains.csv
        from ..builders.chains import Chains
        from ..io.chain_log import ChainLogger
        log = ChainLogger(Chains.from_state(sim.state), period=chains["log_period"],
                          filename=os.path.join(out, "chains.csv"))
        sim.loggers.append(log)
        ops["chains"] = log
    bodies = getattr(sim, "bodies", None)
    if bodies is not None:  # free rigid bodies: their state (kept in checkpoints) and bodies.csv
        from ..boundaries.bodies import RigidBodyLogger
        ops["bodies_state"] = bodies
        period = case["walls"]["force_period"]
        if period > 0:
            log = RigidBodyLogger(bodies, period=period, filename=os.path.join(out, "bodies.csv"))
            sim.loggers.append(log)
            ops["bodies"] = log
        return ops
    curved = getattr(sim, "curved_walls", None)
    prof = radial_profile_logger(case, sim) if curved is not None else profile_logger(case, sim)
    if prof is not None:
        sim.loggers.append(prof)
        ops["profile"] = prof
    ch = curved if curved is not None else getattr(sim, "channel", None)
    period = case.get("walls", {}).get("force_period", 0)
    if ch is not None and period > 0:
        wf = WallForceLogger(ch, period=period, filename=os.path.join(out, "wall_forces.csv"))
        sim.loggers.append(wf)
        ops["walls"] = wf
        if curved is not None:
            tq = WallTorqueLogger(curved, period=period, filename=os.path.join(out, "wall_torques.csv"))
            sim.loggers.append(tq)
            ops["torques"] = tq
    return ops


def flow_checkpoint_extras(ops) -> dict:
    """What a checkpoint keeps of the flow loggers: {name: {key: array}} (their samples and rows)."""
    return {name: op.saved_arrays() for name, op in ops.items() if op is not None}


def restore_flow_operations(ops, extras, sim) -> None:
    """Give the flow loggers of a restarted run what the checkpoint kept of them (the samples of
    the profile, the rows of the wall loads; their files are rewritten with those rows), so that
    every flow output ends as the uninterrupted run's."""
    for name, op in ops.items():
        if op is not None and name in extras:
            op.restore_arrays(extras[name], sim)


def _mean_wall_loads(sim, ops, log):
    """Mean force (and torque) of the fluid on each wall over the second half of the rows, for
    run.log and run.json: {"wall_forces": {name: [F_x, F_y(, F_z)]}, "wall_torques": {name: T_z
    (2D) or [T_x, T_y, T_z]}, "wall_loads_from_step": first step averaged}."""
    wf, tq = ops["walls"], ops["torques"]
    if wf is None or not wf.rows:
        return {}
    D = sim.state.dim
    start = wf.rows[len(wf.rows) // 2][0]
    forces = {name: [float(c) for c in F[:D]] for name, F in zip(wf.names, wf.mean(start_step=start))}
    out = {"wall_forces": forces, "wall_loads_from_step": int(start)}
    area = getattr(wf.channel, "area", None)
    parts = []
    for name, F in forces.items():
        text = f"{name} (" + ", ".join(f"{c:.6g}" for c in F) + ")"
        if area:
            text += f", F_x per wall area {F[0] / area:.6g}"
        parts.append(text)
    log.event(f"mean force of the fluid on each wall over steps >= {start}: " + "; ".join(parts))
    if tq is not None and tq.rows:
        torques = {name: (float(T[2]) if D == 2 else [float(c) for c in T])
                   for name, T in zip(tq.names, tq.mean(start_step=start))}
        out["wall_torques"] = torques
        log.event("mean torque of the fluid on each wall about its centre" + (" (z)" if D == 2 else "")
                  + ": " + "; ".join(f"{name} {T:.6g}" if D == 2 else f"{name} {T}"
                                     for name, T in torques.items()))
    return out


def finish_flow_operations(case, sim, out, ops, log, say):
    """Write profile.csv (radial_profile.csv with curved walls), close wall_forces.csv and
    wall_torques.csv; log each wall's mean force and torque.  Returns the run.json entries."""
    from ..config.flows import write_profile
    wf, prof = ops["walls"], ops["profile"]
    summary = {}
    for op in (wf, ops["torques"]):
        if op is not None:
            op.close()
    summary.update(_mean_wall_loads(sim, ops, log))
    chains = ops.get("chains")
    if chains is not None:
        chains.close()
        got = chains.summary()
        summary.update(got)
        if got:
            log.event(f"chains over steps >= {got['chain_samples_from_step']}: <R_g^2> = {got['chain_Rg2']:.5g}, "
                      f"<R_e^2> = {got['chain_Re2']:.5g}; longest bond over the run {got['chain_bond_max']:.4g}")
    bodies = ops.get("bodies_state")
    if bodies is not None:
        if ops.get("bodies") is not None:
            ops["bodies"].close()
        summary["bodies"] = {name: {"position": bodies.R[k, : sim.state.dim].tolist(),
                                    "velocity": bodies.V[k, : sim.state.dim].tolist()}
                             for k, name in enumerate(bodies.names)}
        if bodies.K > 1:
            summary["bodies_min_gap"] = bodies.min_gap_seen
            log.event(f"smallest surface gap between bodies over the run: {bodies.min_gap_seen:.4g}")
        log.event("bodies at the end: " + "; ".join(
            f"{name} at ({', '.join(f'{c:.5g}' for c in b['position'])}), velocity "
            f"({', '.join(f'{c:.4g}' for c in b['velocity'])})" for name, b in summary["bodies"].items()))
    if prof is not None and getattr(sim, "curved_walls", None) is not None:
        summary.update(_finish_radial_profile(case, sim, out, prof, log, say))
    elif prof is not None:
        path = os.path.join(out, "profile.csv")
        try:
            res = write_profile(case, sim, prof, path)
        except ValueError as exc:
            log.event(f"profile.csv not written: {exc}")
            return summary
        if res is None:
            log.event("profile.csv not written: fewer than 2 profile samples")
            say("profile.csv not written: fewer than 2 profile samples (run longer, or lower "
                "profile.period / profile.start_fraction)")
        else:
            import numpy as np
            from ..analysis.resolution import relative_l2
            line = f"profile.csv: mean peculiar kT {float(np.nanmean(res['kT'])):.5g}"
            if "vx_exact" in res:
                summary["profile_l2"] = relative_l2(res["vx"], res["vx_exact"])
                line += (f"; velocity profile within {100 * summary['profile_l2']:.3g}% "
                         f"(relative L2) of the analytic one")
            log.event(f"profile of {prof.n_samples} samples -> {path}; {line}")
            say(line)
    return summary


def _finish_radial_profile(case, sim, out, prof, log, say):
    """radial_profile.csv of a curved-wall case; returns {"profile_l2": ...} when the walls have
    the Taylor-Couette solution."""
    from ..config.curved import write_radial_profile
    path = os.path.join(out, "radial_profile.csv")
    try:
        res = write_radial_profile(case, sim, prof, path)
    except ValueError as exc:
        log.event(f"radial_profile.csv not written: {exc}")
        return {}
    if res is None:
        log.event("radial_profile.csv not written: fewer than 2 profile samples")
        say("radial_profile.csv not written: fewer than 2 profile samples (run longer, or lower "
            "profile.period / profile.start_fraction)")
        return {}
    line = f"radial_profile.csv: {prof.bins} rings over r = {prof.lo:g} .. {prof.hi:g}"
    if res["l2"] is not None:
        line += (f"; u_theta within {100 * res['l2']:.3g}% (relative L2) of the Taylor-Couette "
                 f"profile A r + B/r")
    log.event(f"radial profile of {prof.n_samples} samples -> {path}; {line}")
    say(line)
    return {} if res["l2"] is None else {"profile_l2": res["l2"]}


