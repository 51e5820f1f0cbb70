"""``run_case``: run a resolved case into an output folder (build or restart the simulation, attach
the writers and loggers of [output], [profile] and [walls], checkpoint, write the final state,
run.log and run.json).
"""
from __future__ import annotations

import json
import os
import platform
import sys
import time

from .._version import __version__
from ..config import case_to_toml
from .common import check_out, prepare_out, set_threads
from .progress import Progress, StopRun, install_signals, restore_signals

__all__ = ["run_case", "CHECKPOINT"]


CHECKPOINT = "checkpoint.h5"


def _operations(case, out, append):
    """The writers and loggers the case's [output] table asks for (append mode on a restart)."""
    from ..io import GSDWriter, H5MDWriter, ThermoLogger, VTKWriter
    o = case["output"]
    mode = "a" if append else "w"
    thermo, writers = None, []
    if o["thermo_period"] > 0:
        thermo = ThermoLogger(os.path.join(out, "thermo.csv"), period=o["thermo_period"], mode=mode)
    if o["trajectory_period"] > 0:
        writers.append(GSDWriter(os.path.join(out, "trajectory.gsd"), period=o["trajectory_period"],
                                 mode=mode))
    if o.get("h5md_period", 0) > 0:
        writers.append(H5MDWriter(os.path.join(out, "trajectory.h5"), period=o["h5md_period"], mode=mode))
    if o.get("vtk_period", 0) > 0:
        writers.append(VTKWriter(os.path.join(out, "particles"), period=o["vtk_period"], mode=mode))
    return thermo, writers


def _log_parameters(log, sim, case, source, lim, threads):
    st, m = sim.state, sim.model
    log.section("resolved case (" + source + ")", case_to_toml(case))
    lines = [f"N = {st.N} particles in {st.dim}D, box {' x '.join(f'{x:g}' for x in st.box.lengths)}",
             f"particle mass m = {float(st.mass[0]):.6g}, mean spacing Delta = {st.spacing:.6g}, "
             f"rc = {m.rc:g} ({m.rc / st.spacing:.3g} Delta), skin = {sim.engine.skin:g}",
             f"model: {m!r}", f"integrator: {sim.integrator!r}",
             "dt limits (docs/model.md): " + ", ".join(f"{k} {v:.4g}" for k, v in lim.items()),
             f"threads = {threads}, seed = {sim.seed}"]
    units = case.get("units")
    lines.append("units: " + (json.dumps(units) if units else
                              "reduced (length, mass, time, energy in the case's own units)"))
    log.section("derived parameters", "\n".join(lines))


def run_case(case, out, progress="lines", say=print, overwrite=False, restart=None,
             checkpoint_period=None, source="case"):
    """Run a resolved case, writing the output folder ``out``; returns the run summary dict.

    ``progress``: "bar" (tqdm), "lines" (status lines) or "none".  ``restart``: a checkpoint
    file to continue from (the outputs in ``out`` are appended to); ``checkpoint_period``
    overrides ``output.checkpoint_period``.
    """
    from ..config import build_guards, build_simulation
    from ..guards import GuardError
    from ..io import RunLog, save_checkpoint, write_state
    from ..simulation import SimulationError

    if restart is None:
        check_out(out, overwrite)
    case = json.loads(json.dumps(case))
    case["output"]["dir"] = out
    threads = set_threads(case["threads"])
    t0 = time.perf_counter()
    say("building the simulation (compiles the pair passes on first use; cached afterwards) ...")
    if restart is None:
        sim = build_simulation(case)
    else:
        sim = _load_restart(case, restart)
        import glob
        folder = os.path.dirname(os.path.abspath(restart))
        for stale in glob.glob(os.path.join(glob.escape(folder), f".{os.path.basename(restart)}.tmp-*")):
            os.remove(stale)  # a checkpoint write killed before its rename
    t_build = time.perf_counter() - t0
    if restart is None:
        prepare_out(out, overwrite)
        header = (f"resolved by sdpd {__version__}; repeat with: sdpd run "
                  f"{os.path.join(out, 'case.toml')} --out OTHER_DIR\n{case.get('title', '')}")
        with open(os.path.join(out, "case.toml"), "w") as f:
            f.write(case_to_toml(case, header=header))
    os.makedirs(out, exist_ok=True)
    log = RunLog(os.path.join(out, "run.log"), mode="a" if restart else "w")
    st = sim.state
    case_start = sim.step
    nl = sim.engine.nlist
    lim = sim.timestep_limits()
    if restart is None:
        log.event(f"sdpd {__version__}: new run of {source}; command: {' '.join(sys.argv)}")
    else:
        log.event(f"sdpd {__version__}: restart from {restart} at step {sim.step} (time "
                  f"{sim.time:g}); command: {' '.join(sys.argv)}")
    _log_parameters(log, sim, case, source, lim, threads)
    say(f"{st.N} particles in {st.dim}D, box {' x '.join(f'{x:g}' for x in st.box.lengths)}, "
        f"{2 * nl.n_pairs / st.N:.1f} neighbours per particle within rc + skin; built in {t_build:.1f} s")
    say(f"dt = {sim.integrator.dt:g} (limits, docs/model.md: acoustic {lim['acoustic']:.3g}, viscous "
        f"{lim['viscous']:.3g}, force {lim['force']:.3g}); {threads} thread(s); output -> {out}/")

    thermo, writers = _operations(case, out, append=restart is not None)
    if restart is not None:  # drop what the files hold past the checkpoint, then append
        for op in ([thermo] if thermo else []) + writers:
            type(op).truncate_after(op.filename, sim.step)
    ops = ([thermo] if thermo else []) + writers
    if thermo is not None:
        sim.loggers.append(thermo)
    sim.writers.extend(writers)

    def pairing_report(text):
        log.event(f"warning: {text}")
        print(f"sdpd: warning: {text}", file=sys.stderr, flush=True)

    sim.guards = build_guards(case, last_frame=os.path.join(out, "last_frame.gsd"), report=pairing_report)
    flow_ops = _flow_operations(case, sim, out, restart is not None)
    flow_summary = {}

    total = case["integrator"]["steps"]
    steps = max(0, total - sim.step)
    period = case["output"]["checkpoint_period"] if checkpoint_period is None else checkpoint_period
    ckpt_path = os.path.join(out, CHECKPOINT)
    meta = {"case": case, "source": str(source)}

    def checkpoint(sim_):
        if sim_.guards is not None:  # the pair checks too: no checkpoint of a rejected state
            sim_.guards.check_pairs(sim_)
        save_checkpoint(sim_, ckpt_path, meta=meta)
        log.event(f"checkpoint at step {sim_.step} -> {ckpt_path}")

    prog = Progress(sim, steps, thermo, progress, checkpoint=checkpoint if period else None,
                     checkpoint_period=period, log=log)
    status, error = "completed", None
    t1 = time.perf_counter()
    previous = install_signals(prog)
    log.event(f"running {steps} steps from step {sim.step} (to step {total})")
    try:
        sim.run(steps, progress=prog)
    except StopRun:
        status = "interrupted"  # at the end of a step: the state is consistent
    except KeyboardInterrupt:
        status = "aborted"  # second Ctrl-C, possibly mid-step: no final state
    except GuardError as exc:
        status, error = "unstable", str(exc)
    except SimulationError as exc:
        status, error = "unstable", str(exc)
    finally:
        restore_signals(previous)
        prog.close()
        for op in ops:
            op.close()
        flow_summary = _finish_flow_operations(case, sim, out, flow_ops, log, say)
        _write_temperature_profile(case, sim, out, log, say)
    wall = time.perf_counter() - t1
    done = sim.step - case_start
    if status in ("completed", "interrupted"):
        from ..io.checkpoint import CheckpointError
        try:
            checkpoint(sim)
        except CheckpointError as exc:  # e.g. a model or body force without to_dict()
            log.event(f"no checkpoint written: {exc}")
        except GuardError as exc:
            status, error = "unstable", str(exc)
    if status in ("completed", "interrupted"):
        if case["output"]["final_state"]:
            write_state(os.path.join(out, "final_state.npz"), sim)
            write_state(os.path.join(out, "final_state.gsd"), sim)
    summary = {
        "sdpd_version": __version__, "python": platform.python_version(), "status": status,
        "command": sys.argv, "threads": threads, "N": st.N, "dimension": st.dim,
        "steps": done, "first_step": case_start, "last_step": sim.step,
        "build_seconds": t_build, "run_seconds": wall,
        "steps_per_second": done / wall if wall > 0 else None,
        "us_per_particle_step": 1e6 * wall / (done * st.N) if done else None,
    }
    if prog.signal_name:
        summary["signal"] = prog.signal_name
    if sim.guards is not None and sim.guards.pairing is not None:
        step_, frac, closest = sim.guards.pairing
        summary["pairing"] = {"step": step_, "paired_fraction": frac, "closest_pair": closest,
                              "pair_distance": sim.guards.pair_distance * st.spacing}
        if sim.guards.pairing_warning:
            summary["pairing"]["warning"] = sim.guards.pairing_warning
    if restart is not None:
        summary["restarted_from"] = os.fspath(restart)
    summary.update(flow_summary)
    if status != "unstable":
        summary["final_thermo"] = _final_thermo(sim, thermo)
    if thermo is not None and thermo.rows:
        summary["mean_kT_second_half"] = _mean_second_half(os.path.join(out, "thermo.csv"), "kT")
    if error:
        summary["error"] = error
        log.event(f"stopped: {error}")
        if os.path.exists(ckpt_path):
            log.event(f"the last good checkpoint is {ckpt_path}; the offending state is in "
                      f"{os.path.join(out, 'last_frame.gsd')}")
    log.event(f"{status}: {done} steps in {wall:.1f} s" + (f" ({prog.signal_name})" if prog.signal_name else ""))
    log.close()
    with open(os.path.join(out, "run.json"), "w") as f:
        json.dump(summary, f, indent=2)
    if error:
        raise SimulationError(error)
    return summary


def _load_restart(case, path):
    """The Simulation saved in the checkpoint ``path``.  A wall case's checkpoint only names its
    wall geometry (the drift hook) and its model holds that geometry: both, and the body forces,
    are rebuilt from the case, then every array is restored from the file (bit-identical
    continuation, as for the other runs)."""
    from ..io import load_checkpoint, read_checkpoint_info
    info = read_checkpoint_info(path)
    if not info["drift_hooks"] or case.get("walls", {}).get("type", "none") == "none":
        return load_checkpoint(path)
    from ..config import build_simulation
    from ..boundaries.lees_edwards import LeesEdwards
    built = build_simulation(case)
    hooks = [h for h in built.drift_hooks if not isinstance(h, LeesEdwards)]
    sim = load_checkpoint(path, model=built.model, drift_hooks=hooks,
                          forces=list(built.forces))
    sim.channel = getattr(built, "channel", None)
    walls = getattr(built, "curved_walls", None)
    if walls is not None:
        walls.set_time(sim.time)
        sim.curved_walls = walls
    return sim


def _final_thermo(sim, thermo):
    """Thermo at the last step.  The pressure needs the pair virial, which the engine only
    accumulates at steps where a writer or logger acts: if none acted at the last step, the
    pressure entries are left out rather than reported from an earlier step."""
    if thermo is not None and thermo.last is not None and thermo.last["step"] == sim.step:
        return dict(thermo.last)
    row = sim.thermo()
    stale = {"P_total", "P_conservative", "P_dissipative", "P_random", "Pxy", "Pyx"}
    return {k: v for k, v in row.items() if k not in stale}


def _mean_second_half(path, column):
    import csv
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    vals = [float(r[column]) for r in rows[len(rows) // 2:]]
    return sum(vals) / len(vals) if vals else None


def _flow_operations(case, sim, out, restart):
    """The profile, wall-force and (curved walls) wall-torque loggers of a case's [profile] /
    [walls] tables."""
    from ..config.curved import radial_profile_logger
    from ..config.flows import profile_logger
    from ..boundaries.curved import WallTorqueLogger
    from ..boundaries.walls import WallForceLogger
    ops = {"profile": None, "walls": None, "torques": None}
    if restart or "profile" not in case:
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


def _finish_flow_operations(case, sim, out, ops, log, say):
    """Write profile.csv (radial_profile.csv with curved walls), close wall_forces.csv and
    wall_torques.csv; log each wall's mean force and torque.  Returns the run.json entries."""
    from ..config.flows import write_profile
    wf, prof = ops["walls"], ops["profile"]
    summary = {}
    for op in (wf, ops["torques"]):
        if op is not None:
            op.close()
    summary.update(_mean_wall_loads(sim, ops, log))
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


def _write_temperature_profile(case, sim, out, log, say):
    """temperature_profile.csv (x, particle T_i per slab, kinetic T per slab, count) of a thermal
    case with thermal.profile_bins > 0 (docs/thermal.md)."""
    th = case.get("thermal", {})
    bins = th.get("profile_bins", 0) if th.get("enabled") else 0
    if not bins:
        return
    from ..io.profiles import write_profile_table
    from ..analysis.thermal import temperature_profile
    path = os.path.join(out, "temperature_profile.csv")
    try:
        x, T, n, tk = temperature_profile(sim, axis=0, bins=bins, kinetic=True)
        write_profile_table(path, {"x": x, "T": T, "kT_kinetic": tk, "count": n})
    except (ValueError, FloatingPointError) as exc:  # a failed run may have no valid temperatures
        log.event(f"temperature_profile.csv not written: {exc}")
        return
    line = f"temperature_profile.csv: T from {T.min():.5g} to {T.max():.5g} over {bins} slabs along x"
    log.event(line)
    say(line)
