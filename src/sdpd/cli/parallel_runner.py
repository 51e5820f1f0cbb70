"""``sdpd run`` under ``mpiexec``: a case on the ranks of MPI.COMM_WORLD (docs/mpi.md).

Every rank builds the case (or loads the checkpoint) and the run goes on as a
:class:`sdpd.parallel.ParallelSimulation`; rank 0 alone prints, writes the output folder (thermo,
trajectories, checkpoints, final state, run.log, run.json) from the gathered particles, so the
folder holds the files a serial run of the same case writes, with the same contents.  A failure
on any rank stops all of them with that rank's message; the last checkpoint stays valid.
"""
from __future__ import annotations

import json
import os
import sys
import time

from .._version import __version__
from ..config import case_to_toml
from ..errors import SimulationError
from .common import UserError, prepare_out
from .run_folder import RUN_JSON, check_writable, write_json

__all__ = ["mpi_world_size", "run_case_parallel"]

# set by the launchers of MPICH (Hydra), Open MPI, PMIx (Slurm's srun) and MVAPICH
_LAUNCHER_VARIABLES = ("PMI_SIZE", "PMI_RANK", "OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "MV2_COMM_WORLD_SIZE")


def mpi_world_size() -> int:
    """The number of ranks this process was started with by an MPI launcher (1 without one;
    mpi4py is imported only under a launcher)."""
    if not any(k in os.environ for k in _LAUNCHER_VARIABLES):
        return 1
    try:
        from mpi4py import MPI
    except ImportError:
        raise UserError("started by an MPI launcher, but mpi4py is not installed: pip install 'sdpd[mpi]' "
                        "(docs/mpi.md)") from None
    return MPI.COMM_WORLD.Get_size()


def launcher_rank() -> int:
    """This process's rank as the MPI launcher's environment gives it (0 without a launcher)."""
    for k in ("PMI_RANK", "OMPI_COMM_WORLD_RANK", "PMIX_RANK", "MV2_COMM_WORLD_RANK"):
        if os.environ.get(k, "").isdigit():
            return int(os.environ[k])
    return 0


def _agree(comm, fn):
    """``fn()`` on rank 0, its result (or its exception, raised) on every rank."""
    out, err = None, None
    if comm.Get_rank() == 0:
        try:
            out = fn()
        except Exception as exc:  # noqa: BLE001 - raised on every rank below
            err = exc
    out, err = comm.bcast((out, err), root=0)
    if err is not None:
        raise err
    return out


def run_case_parallel(case, out, say=print, overwrite=False, restart=None, checkpoint_period=None,
                      source="case"):
    """Run a resolved case on the ranks of MPI.COMM_WORLD into ``out``; returns the summary
    dict (the one written to run.json) on every rank.  ``say`` prints on rank 0 only."""
    from ..config import build_guards, build_simulation
    from ..guards import GuardError
    from ..io import RunLog, write_state
    from ..io.checkpoint import read_checkpoint_extras
    from ..parallel import ParallelSimulation, world
    from ..parallel.simulation import NotDecomposedError, share_cores
    from .flow_outputs import (finish_flow_operations, flow_checkpoint_extras, flow_operations,
                               restore_flow_operations)
    from .runner import (CHECKPOINT, _final_thermo, _load_restart, _mean_second_half, _operations, _Reporter,
                         run_identity)

    comm = world()
    rank, size = comm.Get_rank(), comm.Get_size()
    root = rank == 0
    say = say if root else (lambda *a, **k: None)
    case = json.loads(json.dumps(case))
    case["output"]["dir"] = out

    def check_folder():
        run_id, append = run_identity(out, overwrite, restart)
        check_writable(out)
        return run_id, append
    run_id, append = _agree(comm, check_folder)

    t0 = time.perf_counter()
    say(f"building the simulation on {size} ranks ...")
    threads = case["threads"] or None
    share_cores(comm, threads)  # before the build's first force evaluation
    try:
        if restart is None:
            ps = ParallelSimulation.from_simulation(build_simulation(case, source=source), comm=comm,
                                                    threads=threads)
        else:
            ps = ParallelSimulation.from_simulation(_load_restart(case, restart), comm=comm, threads=threads)
    except NotDecomposedError as exc:  # the same on every rank
        raise UserError(str(exc)) from None
    t_build = time.perf_counter() - t0
    view = ps.view
    st = view.state if root else None
    case_start, total = ps.step, case["integrator"]["steps"]
    steps = max(0, total - case_start)
    period = case["output"]["checkpoint_period"] if checkpoint_period is None else checkpoint_period
    ckpt_path = os.path.join(out, CHECKPOINT)
    meta = {"case": case, "source": str(source), "run_id": run_id}
    started = log = thermo = None
    flow_ops = {}
    report = _Reporter(say) if root else None
    # the guards on every rank, deciding on the combined numbers; rank 0 reports and writes the
    # last frame (ParallelSimulation.guards)
    ps.guards = build_guards(case, last_frame=os.path.join(out, "last_frame.gsd"),
                             report=report.warning if root else None)

    def open_outputs():
        nonlocal started, log, thermo, flow_ops
        if not append:
            prepare_out(out, overwrite or restart is not None)
        with open(os.path.join(out, "case.toml"), "w") as f:
            f.write(case_to_toml(case, header=f"resolved by sdpd {__version__}; repeat with: sdpd run "
                                              f"{os.path.join(out, 'case.toml')} --out OTHER_DIR\n"
                                              f"{case.get('title', '')}"))
        started = {"sdpd_version": __version__, "run_id": run_id, "status": "running", "command": sys.argv,
                   "N": st.N, "dimension": st.dim, "first_step": case_start, "mpi_ranks": size,
                   "grid": list(ps.grid), "threads_per_rank": ps.threads}
        write_json(os.path.join(out, RUN_JSON), started)
        log = RunLog(os.path.join(out, "run.log"), mode="a" if append else "w")
        report.attach(log)
        log.event(f"sdpd {__version__}: {'restart from ' + str(restart) if restart else 'new run'} {run_id} of "
                  f"{source} on {size} MPI ranks (grid {' x '.join(map(str, ps.grid))}, {ps.threads} thread(s) "
                  f"each); command: {' '.join(sys.argv)}")
        thermo, writers = _operations(case, out, append=append)
        if append:
            for op in ([thermo] if thermo else []) + writers:
                type(op).truncate_after(op.filename, ps.step)
        ps.loggers.extend([thermo] if thermo else [])
        ps.writers.extend(writers)
        # the chain log and the profiles act on the view, as on a serial run's simulation
        view.loggers = []
        flow_ops = flow_operations(case, view, out)
        if restart is not None:
            restore_flow_operations(flow_ops, read_checkpoint_extras(restart), view)
        ps.loggers.extend(view.loggers)
        say(f"{st.N} particles in {st.dim}D on {size} ranks (grid {' x '.join(map(str, ps.grid))}, "
            f"{ps.threads} thread(s) per rank); built in {t_build:.1f} s; output -> {out}/")
    if root:
        try:
            open_outputs()
        except Exception as exc:  # noqa: BLE001 - every rank stops
            ps.abort(exc)
    comm.Barrier()

    def checkpoint():
        ps.check_pairs()  # the guards' pair checks: no checkpoint of a rejected state
        ps.save_checkpoint(ckpt_path, meta=meta, extras=flow_checkpoint_extras(flow_ops) if root else None)
        if root:
            log.event(f"checkpoint at step {ps.step} -> {ckpt_path}")

    t1 = time.perf_counter()
    chunk = period if period else max(1, steps // 10)
    status, error = "completed", None
    try:
        while ps.step < total:
            nxt = min(total, (ps.step // chunk + 1) * chunk)
            ps.run(nxt - ps.step)
            if period and ps.step % period == 0 and ps.step < total:
                checkpoint()
            if root:
                rate = (ps.step - case_start) / max(time.perf_counter() - t1, 1e-9)
                say(f"step {ps.step}/{total} ({rate:.1f} steps/s)")
        run_seconds = time.perf_counter() - t1
        checkpoint()
    except GuardError as exc:  # the same on every rank: the last good checkpoint stays
        status, error = "unstable", str(exc)
        run_seconds = time.perf_counter() - t1
    view = ps.update_view(want_virial=False)
    summary = None
    if root:
        try:
            for op in ps.loggers + ps.writers:
                if op not in flow_ops.values():
                    op.close()
            flow_summary = finish_flow_operations(case, view, out, flow_ops, log, say)
            if case["output"]["final_state"] and error is None:
                write_state(os.path.join(out, "final_state.npz"), view)
                write_state(os.path.join(out, "final_state.gsd"), view)
            done = ps.step - case_start
            summary = dict(started)
            summary.update({"status": status, "steps": done, "last_step": ps.step,
                            "build_seconds": t_build, "run_seconds": run_seconds,
                            "total_seconds": time.perf_counter() - t0,
                            "steps_per_second": done / run_seconds if run_seconds > 0 else None,
                            "us_per_particle_step": 1e6 * run_seconds / (done * st.N) if done else None,
                            "compile_seconds": 0.0,
                            })
            if error is None:
                summary["final_thermo"] = _final_thermo(view, thermo)
            else:
                summary["error"] = error
                log.event(f"stopped: {error}")
                if os.path.exists(ckpt_path):
                    log.event(f"the last good checkpoint is {ckpt_path}; the offending state is in "
                              f"{os.path.join(out, 'last_frame.gsd')}")
            guards = ps.guards
            if guards is not None and guards.pairing is not None:
                step_, frac, closest = guards.pairing
                summary["pairing"] = {"step": step_, "paired_fraction": frac, "closest_pair": closest,
                                      "pair_distance": guards.pair_distance * st.spacing}
                if guards.pairing_warning:
                    summary["pairing"]["warning"] = guards.pairing_warning
            summary.update(flow_summary)
            if thermo is not None and thermo.rows:
                summary["mean_kT_second_half"] = _mean_second_half(os.path.join(out, "thermo.csv"), "kT")
            log.event(f"{status}: {done} steps in {run_seconds:.1f} s on {size} ranks")
            log.close()
            write_json(os.path.join(out, RUN_JSON), summary)
        except Exception as exc:  # noqa: BLE001 - every rank stops
            ps.abort(exc)
    if error is not None:
        raise SimulationError(error)
    return comm.bcast(summary, root=0)
