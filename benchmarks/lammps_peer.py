"""Run the LAMMPS peer of the sdpd benchmark and parse its log.

LAMMPS (PyPI wheel ``lammps[mpi]``) has ``pair_style sdpd/taitwater/isothermal`` (package
DPD-SMOOTH).  This module finds an installed LAMMPS from a virtual environment, runs one deck on a
given number of MPI ranks and returns the timings printed in its log ("Loop time of T on P procs
for S steps with N atoms").

Where LAMMPS is looked for (first hit wins):

1. the ``venv`` argument (``bench_engine.py --lammps-venv``), else ``$SDPD_LAMMPS_VENV`` (when one
   of these is given, nothing else is tried),
2. otherwise ``/work/lammps-venv`` and ``<repo>/../lammps-venv``.

The real binary of the wheel is ``<venv>/lib/python3.X/site-packages/lammps/lmp`` (the ``lmp`` in
``<venv>/bin`` is a Python shim); it needs ``LD_LIBRARY_PATH=<venv>/lib`` to find MPICH's
``libmpi.so.12``, and ``<venv>/bin/mpirun`` is MPICH's launcher.

Repeats: the deck must end with ``run ${nrun}`` after an untimed ``run ${nwarm}``; this module
appends ``repeats - 1`` further ``run ${nrun}`` lines to a copy of the deck, so one LAMMPS process
gives one warm-up loop and ``repeats`` timed loops, each reported in the log.
"""
from __future__ import annotations

import glob
import os
import re
import shutil
import statistics
import subprocess
import tempfile
import time
from dataclasses import dataclass

__all__ = ["LammpsInstall", "find_lammps", "run_deck", "parse_log"]

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)

_LOOP = re.compile(r"^Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps with (\d+) atoms", re.M)
_NEIGHS = re.compile(r"^Ave neighs/atom = ([0-9.eE+-]+)", re.M)
_BUILDS = re.compile(r"^Neighbor list builds = (\d+)", re.M)
_MEM = re.compile(r"Per MPI rank memory allocation \(min/avg/max\) = ([0-9.]+) \| ([0-9.]+) \| ([0-9.]+) Mbytes")
_VERSION = re.compile(r"^LAMMPS \((.+)\)", re.M)


@dataclass
class LammpsInstall:
    venv: str
    lmp: str
    mpirun: str | None
    libdir: str

    def env(self):
        env = dict(os.environ)
        env["LD_LIBRARY_PATH"] = self.libdir + (":" + env["LD_LIBRARY_PATH"] if env.get("LD_LIBRARY_PATH") else "")
        env["OMP_NUM_THREADS"] = "1"
        return env


def find_lammps(venv: str | None = None):
    """Return (LammpsInstall or None, note).  The note says where it looked when nothing is found."""
    explicit = venv or os.environ.get("SDPD_LAMMPS_VENV")
    candidates = [explicit] if explicit else ["/work/lammps-venv", os.path.join(os.path.dirname(REPO), "lammps-venv")]
    tried = []
    for c in candidates:
        if not c:
            continue
        c = os.path.abspath(os.path.expanduser(c))
        if c in tried:
            continue
        tried.append(c)
        lmps = sorted(glob.glob(os.path.join(c, "lib", "python3*", "site-packages", "lammps", "lmp")))
        if not lmps:
            continue
        mpirun = os.path.join(c, "bin", "mpirun")
        inst = LammpsInstall(c, lmps[-1], mpirun if os.path.exists(mpirun) else shutil.which("mpirun"),
                             os.path.join(c, "lib"))
        return inst, f"LAMMPS binary {inst.lmp}"
    return None, ("LAMMPS not found (looked in " + ", ".join(tried) + "); install it with "
                  "`python -m venv VENV && VENV/bin/pip install \"lammps[mpi]\"` and pass "
                  "--lammps-venv VENV or set SDPD_LAMMPS_VENV")


def parse_log(text: str):
    """All loops, neighbour statistics, memory and version from a LAMMPS log."""
    loops = [dict(seconds=float(t), procs=int(p), steps=int(s), atoms=int(a))
             for t, p, s, a in _LOOP.findall(text)]
    neighs = [float(x) for x in _NEIGHS.findall(text)]
    builds = [int(x) for x in _BUILDS.findall(text)]
    mem = [tuple(float(v) for v in m) for m in _MEM.findall(text)]
    ver = _VERSION.search(text)
    return dict(loops=loops, neighs_per_atom=neighs, neighbor_builds=builds, memory_mb=mem,
                version=ver.group(1) if ver else None)


def run_deck(inst: LammpsInstall, deck: str, ranks: int, variables: dict, repeats: int,
             timeout: float = 900.0, keep_dir: str | None = None):
    """Run ``deck`` on ``ranks`` MPI ranks and return a result dict.

    ``variables`` are passed as ``-var name value`` (e.g. n, nwarm, nrun).  The returned
    ``us_per_particle_step`` is the median over the ``repeats`` timed loops of
    loop_time / (steps * atoms); ``loops`` lists every loop (the first is the warm-up).
    """
    with open(deck) as fh:
        text = fh.read().rstrip("\n")
    if not re.search(r"^\s*run\s+\$\{nrun\}\s*$", text, re.M):
        raise ValueError(f"{deck}: the deck must contain a line `run ${{nrun}}` to be repeated")
    text += "\n" + "run ${nrun}\n" * (repeats - 1)
    work = keep_dir or tempfile.mkdtemp(prefix="sdpd-bench-lammps-")
    os.makedirs(work, exist_ok=True)
    deck_copy = os.path.join(work, "deck.in")
    with open(deck_copy, "w") as fh:
        fh.write(text + "\n")
    log = os.path.join(work, "log.lammps")
    cmd = [inst.lmp, "-in", deck_copy, "-log", log, "-screen", "none", "-nocite"]
    for k, v in variables.items():
        cmd += ["-var", str(k), str(v)]
    if ranks > 1 or inst.mpirun:
        if not inst.mpirun:
            raise RuntimeError("no mpirun found next to LAMMPS: cannot run on several ranks")
        cmd = [inst.mpirun, "-np", str(ranks)] + cmd
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=work, env=inst.env(), capture_output=True, text=True, timeout=timeout)
    wall = time.perf_counter() - t0
    logtext = open(log).read() if os.path.exists(log) else ""
    if proc.returncode != 0:
        tail = (proc.stdout + proc.stderr + logtext)[-1500:]
        raise RuntimeError(f"LAMMPS exited with status {proc.returncode}: {tail}")
    info = parse_log(logtext)
    loops = info["loops"]
    if len(loops) < repeats:
        raise RuntimeError(f"LAMMPS log has {len(loops)} loops, expected at least {repeats}")
    timed = loops[-repeats:]
    per = [lp["seconds"] / (lp["steps"] * lp["atoms"]) * 1e6 for lp in timed]
    if keep_dir is None:
        shutil.rmtree(work, ignore_errors=True)
    mem = info["memory_mb"][-1] if info["memory_mb"] else None
    natoms = timed[-1]["atoms"]
    return dict(
        ranks=ranks, N=natoms, procs_reported=timed[-1]["procs"],
        us_per_particle_step=statistics.median(per), us_per_particle_step_repeats=per,
        steps_per_repeat=timed[-1]["steps"], repeats=repeats, loops=loops,
        neighs_per_atom=info["neighs_per_atom"][-1] if info["neighs_per_atom"] else None,
        neighbor_builds_per_repeat=info["neighbor_builds"][-repeats:],
        memory_mb_per_rank_max=mem[2] if mem else None,
        bytes_per_particle=(mem[1] * ranks * 1048576 / natoms) if mem else None,
        version=info["version"], wall_s=wall, command=" ".join(cmd),
    )
