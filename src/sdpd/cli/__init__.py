"""The ``sdpd`` command line: ``sdpd run [CASE]``, ``sdpd run --restart CHECKPOINT``,
``sdpd cases [NAME]``, ``sdpd plot OUTDIR``, ``sdpd experiment NAME``, ``sdpd resolution CASE``.

User errors (a bad case file, an output folder that already holds a run, a dt beyond the
docs/model.md limits) print one ``sdpd: error: ...`` line per problem and exit with status 2,
without a traceback; a run that becomes unstable exits with status 1, an interrupted one
(Ctrl-C) with 130 after writing the state it reached.

Where each piece lives (``sdpd/cli/``)::

    __init__.py        main(): the top-level parser and the dispatch to the subcommands
    common.py          OUTPUTS, UserError, resolve_case (case file + overrides), threads, output folder
    cmd_run.py         sdpd run [CASE] / sdpd run --restart CHECKPOINT
    runner.py          run_case: build/restart, writers, checkpoints, run.log, run.json
    progress.py        the progress bar / status lines and the SIGINT/SIGTERM handling
    compile_watch.py   numba compilation: announced once, timed, its duration recorded per kind of case
    run_folder.py      run ids, run.json, which files a restart continues
    flow_outputs.py    the profile, wall-force and wall-torque loggers of [walls] and [profile]
    cmd_cases.py       sdpd cases [NAME]
    cmd_plot.py        sdpd plot OUTDIR
    cmd_experiment.py  sdpd experiment NAME
    cmd_resolution.py  sdpd resolution CASE --refine F...

A subcommand module has ``add_parser(sub)`` (its argparse sub-parser) and ``command(args)``
(returns the exit status).
"""
from __future__ import annotations

import argparse
import signal
import sys
import threading

from .._version import __version__
from ..config import CaseError
from . import cmd_cases, cmd_experiment, cmd_plot, cmd_resolution, cmd_run
# re-exported: sdpd.cli.run_case / resolve_case / UserError / OUTPUTS as before the split
from .common import OUTPUTS, UserError, resolve_case
from .runner import run_case

__all__ = ["main", "run_case"]

# in the order `sdpd --help` lists them
SUBCOMMANDS = {"run": cmd_run, "plot": cmd_plot, "cases": cmd_cases, "experiment": cmd_experiment,
               "resolution": cmd_resolution}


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
    for module in SUBCOMMANDS.values():
        module.add_parser(sub)
    return p


def main(argv=None) -> int:
    parser = _parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    from ..engine.codegen import CacheError
    from ..errors import StateError
    from ..io.checkpoint import CheckpointError, CheckpointWriteError
    from ..simulation import SimulationError
    if threading.current_thread() is threading.main_thread():
        # past a file-size limit a write then fails (EFBIG) and is reported, instead of the
        # signal killing the process
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    from .parallel_runner import launcher_rank

    def error(text):  # under mpiexec every rank stops with the same error: rank 0 says it
        if launcher_rank() == 0:
            for line in str(text).splitlines():
                print(f"sdpd: error: {line}", file=sys.stderr)
    try:
        return SUBCOMMANDS[args.command].command(args)
    except (CaseError, UserError, CheckpointError, StateError, CacheError) as exc:
        error(exc)
        return 2
    except CheckpointWriteError as exc:  # a full disk, a lost permission: as a failed run
        error(exc)
        return 1
    except SimulationError as exc:
        error(exc)
        return 1
    except KeyboardInterrupt:
        print("sdpd: interrupted", file=sys.stderr)
        return 130
