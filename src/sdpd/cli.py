"""The ``sdpd`` command line: ``sdpd run [CASE]``, ``sdpd cases [NAME]``.

User errors (a bad case file, an output folder that already holds a run, a dt beyond the
spec Sec. 11.1 limits) print one ``sdpd: error: ...`` line per problem and exit with status 2,
without a traceback; a run that becomes unstable exits with status 1, an interrupted one
(Ctrl-C) with 130 after writing the state it reached.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import platform
import signal
import sys
import time

from . import __version__
from .cases import CASES, DEFAULT_CASE, case_summary, case_text
from .config import CaseError, case_to_toml, schema_help, set_override, validate_case

__all__ = ["main", "run_case"]

OUTPUTS = {
    "case.toml": "the resolved case (every default filled in): `sdpd run DIR/case.toml` repeats the run",
    "thermo.csv": "thermo table every output.thermo_period steps: step, time, kT, kinetic_energy, "
                  "px/py/pz, P_total and its kinetic/conservative/dissipative/random parts, Pxy, "
                  "P_eos_mean, rho_mean/std/min/max",
    "trajectory.gsd": "HOOMD-schema GSD frames every output.trajectory_period steps (sorted by id; "
                      "log/particles/id, log/particles/density, log/sdpd/<thermo>)",
    "final_state.npz": "exact final state (float64, sorted by id; sdpd.io.read_state)",
    "final_state.gsd": "the final state as a one-frame double-precision GSD file",
    "run.json": "performance and summary: N, steps, wall time, steps/s, us per particle-step, "
                "final thermo, mean kT over the second half",
}


class UserError(Exception):
    pass


# ----------------------------------------------------------------------------- parser
def _parser():
    p = argparse.ArgumentParser(
        prog="sdpd",
        description="Smoothed dissipative particle dynamics (isothermal SDPD of Espanol & Revenga): "
                    "run case files and built-in cases.",
        epilog="Examples:\n"
               "  sdpd run                      the default case (3D liquid, ~1 minute on 2 cores)\n"
               "  sdpd run case.toml --out out  a case file, writing into ./out\n"
               "  sdpd cases                    list built-in cases\n"
               "  sdpd cases liquid2d > my.toml start a case file from a built-in one\n\n"
               "`sdpd run --help` lists every case-file key with its default and unit.",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--version", action="version", version=f"sdpd {__version__}")
    sub = p.add_subparsers(dest="command", metavar="COMMAND")

    r = sub.add_parser(
        "run", help="run a case file or a built-in case",
        description="Run a TOML case file (or a built-in case by name; default: "
                    f"{DEFAULT_CASE!r}). The case is validated before anything runs; the output "
                    "folder receives:\n" + "\n".join(f"  {k:<16} {v}" for k, v in OUTPUTS.items()),
        epilog="Case-file keys (TOML; tables in brackets, e.g. [model] eta = 1.0; units are the "
               "case's reduced units, D = dimension):\n" + schema_help()
               + "\n\nEvery key may be overridden on the command line with --set TABLE.KEY=VALUE "
                 "(VALUE in TOML syntax, e.g. --set model.eta=2.0 --set system.n=[40,40,20]).",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    r.add_argument("case", nargs="?", metavar="CASE",
                   help=f"a .toml case file or a built-in case name ({', '.join(CASES)}); "
                        f"default {DEFAULT_CASE}")
    r.add_argument("--out", metavar="DIR", help="output folder (default: the case's output.dir)")
    r.add_argument("--steps", type=int, metavar="N", help="number of steps (integrator.steps)")
    r.add_argument("--threads", type=int, metavar="N", help="numba threads, 0 = all (threads)")
    r.add_argument("--seed", type=int, metavar="N", help="noise and velocity seed (seed)")
    r.add_argument("--dt", type=float, metavar="DT", help="time step (integrator.dt)")
    r.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override any case key, e.g. --set model.kT=0.02 (repeatable)")
    r.add_argument("--overwrite", action="store_true",
                   help="replace the outputs of an earlier run in the output folder")
    r.add_argument("--dry-run", action="store_true",
                   help="validate the case, build the simulation, print the resolved case; do not run")
    r.add_argument("--no-progress", action="store_true",
                   help="no progress bar; print status lines instead")
    r.add_argument("--quiet", "-q", action="store_true", help="print only errors and the final summary")

    c = sub.add_parser("cases", help="list the built-in cases, or print one as TOML",
                       description="Without NAME: list the built-in cases. With NAME: print that case "
                                   "as TOML (redirect it to a file to start your own case).")
    c.add_argument("name", nargs="?", metavar="NAME", help="a built-in case")
    return p


# ----------------------------------------------------------------------------- case loading
def _load_raw(arg):
    import tomllib
    if arg is None:
        return tomllib.loads(CASES[DEFAULT_CASE]), f"built-in case {DEFAULT_CASE!r}"
    if os.path.isfile(arg):
        try:
            with open(arg, "rb") as f:
                return tomllib.load(f), arg
        except tomllib.TOMLDecodeError as exc:
            raise CaseError(f"{arg}: not valid TOML: {exc}") from None
        except (OSError, UnicodeDecodeError) as exc:
            raise CaseError(f"{arg}: cannot read the case file ({exc})") from None
    if arg in CASES:
        return tomllib.loads(CASES[arg]), f"built-in case {arg!r}"
    raise UserError(f"{arg}: no such case file, and not a built-in case ({', '.join(CASES)})")


def resolve_case(args):
    data, source = _load_raw(args.case)
    overrides = list(args.set)
    for flag, key in (("steps", "integrator.steps"), ("threads", "threads"), ("seed", "seed"),
                      ("dt", "integrator.dt")):
        value = getattr(args, flag)
        if value is not None:
            overrides.append(f"{key}={value!r}")
    for item in overrides:
        set_override(data, item)
    if args.out is not None:
        data.setdefault("output", {})
        if isinstance(data["output"], dict):
            data["output"]["dir"] = args.out
    return validate_case(data, source), source


def _set_threads(n):
    import numba
    avail = numba.config.NUMBA_NUM_THREADS
    if n > avail:
        raise CaseError(f"threads: {n} exceeds the {avail} threads numba can use here "
                        f"(NUMBA_NUM_THREADS); use 0 for all")
    numba.set_num_threads(avail if n == 0 else n)
    return numba.get_num_threads()


def _check_out(out, overwrite):
    """The earlier outputs in ``out`` (UserError if there are some and not ``overwrite``)."""
    if os.path.exists(out) and not os.path.isdir(out):
        raise UserError(f"output folder {out!r} exists and is not a folder")
    present = [name for name in OUTPUTS if os.path.exists(os.path.join(out, name))]
    if present and not overwrite:
        raise UserError(f"output folder {out!r} already holds a run ({', '.join(present)}); "
                        f"pass --overwrite, or choose another folder with --out DIR")
    return present


def _prepare_out(out, overwrite):
    present = _check_out(out, overwrite)
    os.makedirs(out, exist_ok=True)
    for name in present:
        os.remove(os.path.join(out, name))


# ----------------------------------------------------------------------------- progress
def _fmt_time(s):
    if not math.isfinite(s):
        return "?"
    s = int(round(s))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}" if s >= 3600 else f"{s // 60}:{s % 60:02d}"


class _Stop(Exception):
    """Raised by the progress callback at the end of a step after Ctrl-C."""


def _install_sigint(prog):
    """First Ctrl-C: stop at the end of the current step; second: KeyboardInterrupt."""
    import threading
    if threading.current_thread() is not threading.main_thread():
        return None

    def handler(signum, frame):
        if prog.stop_requested:
            raise KeyboardInterrupt
        prog.stop_requested = True
        print("\nsdpd: stopping at the end of this step (Ctrl-C again to abort)", file=sys.stderr)

    return signal.signal(signal.SIGINT, handler)


class _Progress:
    """tqdm bar on a terminal, status lines otherwise (every 10% of the run and at least every
    ``line_seconds``), or nothing when quiet.  Also the place where a Ctrl-C stops the run."""

    line_seconds = 60.0

    def __init__(self, sim, steps, thermo_logger, mode, stream=sys.stdout):
        self.sim, self.steps, self.logger, self.mode, self.stream = sim, steps, thermo_logger, mode, stream
        self.start_step, self.t0 = sim.step, time.perf_counter()
        self.every = max(1, steps // 10)
        self.stop_requested = False
        self._last_line = self.t0
        self.bar = None
        self._rows = -1
        if mode == "bar":
            from tqdm import tqdm
            self.bar = tqdm(total=steps, unit="step", file=stream, dynamic_ncols=True,
                            desc="sdpd", smoothing=0.1)

    def _values(self):
        row = self.logger.last if self.logger is not None else None
        if row is None:
            from .observables import kinetic_temperature
            return {"T": kinetic_temperature(self.sim.state)}
        out = {"T": row["kT"]}
        if "P_total" in row:
            out["P"] = row["P_total"]
        return out

    def __call__(self, sim):
        done = sim.step - self.start_step
        if self.stop_requested:
            raise _Stop
        if self.mode == "none":
            return
        if self.bar is not None:
            self.bar.update(1)
            rows = self.logger.rows if self.logger is not None else done // self.every
            if rows != self._rows:
                self._rows = rows
                self.bar.set_postfix({k: f"{v:.4g}" for k, v in self._values().items()}, refresh=False)
        elif done % self.every == 0 or done == self.steps or \
                time.perf_counter() - self._last_line >= self.line_seconds:
            self._last_line = now = time.perf_counter()
            el = now - self.t0
            rate = done / el if el > 0 else math.inf
            eta = (self.steps - done) / rate if rate > 0 else math.inf
            vals = "  ".join(f"{k} = {v:.5g}" for k, v in self._values().items())
            print(f"step {sim.step:>8d}  {100 * done / self.steps:5.1f}%  {rate:8.1f} steps/s  "
                  f"elapsed {_fmt_time(el)}  ETA {_fmt_time(eta)}  {vals}", file=self.stream, flush=True)

    def close(self):
        if self.bar is not None:
            self.bar.close()


# ----------------------------------------------------------------------------- running
def run_case(case, out, progress="lines", say=print, overwrite=False):
    """Run a resolved case, writing the output folder ``out``; returns the run summary dict.

    ``progress``: "bar" (tqdm), "lines" (status lines) or "none".
    """
    from .config import build_simulation
    from .io import GSDWriter, ThermoLogger, write_state
    from .simulation import SimulationError

    _check_out(out, overwrite)
    case = json.loads(json.dumps(case))
    case["output"]["dir"] = out
    threads = _set_threads(case["threads"])
    t0 = time.perf_counter()
    say("building the simulation (compiles the pair passes on first use; cached afterwards) ...")
    sim = build_simulation(case)
    t_build = time.perf_counter() - t0
    _prepare_out(out, overwrite)
    header = (f"resolved by sdpd {__version__}; repeat with: sdpd run {os.path.join(out, 'case.toml')} "
              f"--out OTHER_DIR\n{case.get('title', '')}")
    with open(os.path.join(out, "case.toml"), "w") as f:
        f.write(case_to_toml(case, header=header))
    st = sim.state
    case_start = sim.step
    nl = sim.engine.nlist
    lim = sim.timestep_limits()
    say(f"{st.N} particles in {st.dim}D, box {' x '.join(f'{x:g}' for x in st.box.lengths)}, "
        f"{2 * nl.n_pairs / st.N:.1f} neighbours per particle within rc + skin; built in {t_build:.1f} s")
    say(f"dt = {sim.integrator.dt:g} (limits, spec Sec. 11.1: acoustic {lim['acoustic']:.3g}, viscous "
        f"{lim['viscous']:.3g}, force {lim['force']:.3g}); {threads} thread(s); output -> {out}/")

    o = case["output"]
    ops = []
    thermo = None
    if o["thermo_period"] > 0:
        thermo = ThermoLogger(os.path.join(out, "thermo.csv"), period=o["thermo_period"])
        sim.loggers.append(thermo)
        ops.append(thermo)
    if o["trajectory_period"] > 0:
        traj = GSDWriter(os.path.join(out, "trajectory.gsd"), period=o["trajectory_period"])
        sim.writers.append(traj)
        ops.append(traj)

    steps = case["integrator"]["steps"]
    prog = _Progress(sim, steps, thermo, progress)
    status, error = "completed", None
    t1 = time.perf_counter()
    previous = _install_sigint(prog)
    try:
        sim.run(steps, progress=prog)
    except _Stop:
        status = "interrupted"  # at the end of a step: the state is consistent
    except KeyboardInterrupt:
        status = "aborted"  # second Ctrl-C, possibly mid-step: no final state
    except SimulationError as exc:
        status, error = "unstable", str(exc)
    finally:
        if previous is not None:
            signal.signal(signal.SIGINT, previous)
        prog.close()
        for op in ops:
            op.close()
    wall = time.perf_counter() - t1
    done = sim.step - case_start
    if o["final_state"] and status in ("completed", "interrupted"):
        write_state(os.path.join(out, "final_state.npz"), sim)
        write_state(os.path.join(out, "final_state.gsd"), sim)
    summary = {
        "sdpd_version": __version__, "python": platform.python_version(), "status": status,
        "command": sys.argv, "threads": threads, "N": st.N, "dimension": st.dim,
        "steps": done, "build_seconds": t_build, "run_seconds": wall,
        "steps_per_second": done / wall if wall > 0 else None,
        "us_per_particle_step": 1e6 * wall / (done * st.N) if done else None,
    }
    if status != "unstable":
        summary["final_thermo"] = _final_thermo(sim, thermo)
    if thermo is not None and thermo.rows:
        summary["mean_kT_second_half"] = _mean_second_half(os.path.join(out, "thermo.csv"), "kT")
    if error:
        summary["error"] = error
    with open(os.path.join(out, "run.json"), "w") as f:
        json.dump(summary, f, indent=2)
    if error:
        raise SimulationError(error)
    return summary


def _final_thermo(sim, thermo):
    """Thermo at the last step.  The pressure needs the pair virial, which the engine only
    accumulates at steps where a writer or logger acts: if none acted at the last step, the
    pressure entries are left out rather than reported from an earlier step."""
    if thermo is not None and thermo.last is not None and thermo.last["step"] == sim.step:
        return dict(thermo.last)
    row = sim.thermo()
    stale = {"P_total", "P_conservative", "P_dissipative", "P_random", "Pxy"}
    return {k: v for k, v in row.items() if k not in stale}


def _mean_second_half(path, column):
    import csv
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    vals = [float(r[column]) for r in rows[len(rows) // 2:]]
    return sum(vals) / len(vals) if vals else None


# ----------------------------------------------------------------------------- commands
def _cmd_cases(args):
    if args.name is None:
        print("built-in cases (sdpd cases NAME prints one; sdpd run NAME runs it):")
        for name in CASES:
            mark = " (default)" if name == DEFAULT_CASE else ""
            print(f"  {name:<10}{mark:<10} {case_summary(name)}")
        return 0
    try:
        sys.stdout.write(case_text(args.name))
    except KeyError as exc:
        raise UserError(exc.args[0]) from None
    return 0


def _cmd_run(args):
    case, source = resolve_case(args)
    out = case["output"]["dir"]
    quiet = args.quiet
    say = (lambda *a, **k: None) if quiet else print
    if args.dry_run:
        from .config import build_simulation
        _set_threads(case["threads"])
        sim = build_simulation(case)
        sys.stdout.write(case_to_toml(case, header=f"resolved from {source} (dry run)"))
        print(f"# ok: {sim.state.N} particles, {case['integrator']['steps']} steps", file=sys.stderr)
        return 0
    if quiet:
        mode = "none"
    elif args.no_progress or not sys.stdout.isatty():
        mode = "lines"
    else:
        mode = "bar"
    _check_out(out, args.overwrite)  # fail before printing anything if the folder is taken
    say(f"sdpd {__version__}: {source}" + (f": {case['title']}" if case.get("title") else ""))
    s = run_case(case, out, progress=mode, say=say, overwrite=args.overwrite)
    ft = s.get("final_thermo", {})
    rate = s["steps_per_second"]
    line = (f"{s['status']}: {s['steps']} steps of {s['N']} particles in {s['run_seconds']:.1f} s"
            + (f" ({rate:.1f} steps/s, {s['us_per_particle_step']:.2f} us per particle-step)"
               if rate else ""))
    print(line)
    if ft:
        kT = case["model"]["kT"]
        mean = s.get("mean_kT_second_half")
        extra = f"; mean kT over the second half {mean:.5g}" if mean is not None else ""
        pressure = f"; P = {ft['P_total']:.5g}" if "P_total" in ft else ""
        print(f"final kT = {ft['kT']:.5g} (target {kT:g}){extra}{pressure}")
    print(f"outputs in {out}/: " + ", ".join(n for n in OUTPUTS if os.path.exists(os.path.join(out, n))))
    return 130 if s["status"] in ("interrupted", "aborted") else 0


def main(argv=None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    from .simulation import SimulationError
    try:
        return _cmd_cases(args) if args.command == "cases" else _cmd_run(args)
    except (CaseError, UserError) as exc:
        for line in str(exc).splitlines():
            print(f"sdpd: error: {line}", file=sys.stderr)
        return 2
    except SimulationError as exc:
        print(f"sdpd: error: {exc}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print("sdpd: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
