#!/usr/bin/env python
"""Benchmark of the sdpd engine side by side with LAMMPS.

    python benchmarks/bench_engine.py --quick          # ~2 min: N = 27,000 (3D) and 40,000 (2D)
    python benchmarks/bench_engine.py                  # ~10 min idle: adds N = 110,592 and 10^6
    python benchmarks/bench_engine.py --lammps-venv /work/lammps-venv --threads 1,2

Case (the deck benchmarks/lammps/sdpd3d.in): isothermal SDPD, Lucy kernel with support
rc = 3 Delta, Tait gamma = 7, rho0 = 1, c0 = 10, eta = 1, kT = 0.01, Delta = 1, dt = 0.01, simple
cubic lattice (square lattice in 2D). Verlet skin: each code its own default (sdpd 0.05 rc = 0.15,
the deck 0.1 rc = 0.3).

Every sdpd configuration (N, threads) runs in a fresh process with NUMBA_NUM_THREADS set; the
process first runs a tiny box to load the compiled kernels, then builds the case, runs the
warm-up steps and times ``repeats`` blocks of ``steps`` steps.  LAMMPS runs the same case with
``mpirun -np R`` (its SDPD pair style has no OpenMP variant).  Columns: see benchmarks/README.md.
Results go to benchmarks/results/bench-<date>.json (and the table to stdout).
"""
from __future__ import annotations

import argparse
import datetime as _dt
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)
sys.path.insert(0, HERE)

import lammps_peer  # noqa: E402

WORKER = os.path.join(HERE, "_worker.py")
LAMMPS_DECKS = {
    3: [os.path.join(HERE, "lammps", "sdpd3d.in")],
    2: [os.path.join(HERE, "lammps", "sdpd2d.in")],
}

# (dim, cells per axis, warm-up steps, steps per repeat, repeats)
PROFILES = {
    "quick": [(3, 30, 5, 20, 3), (2, 200, 5, 20, 3)],
    "default": [(3, 30, 10, 40, 3), (3, 48, 5, 20, 3), (3, 100, 2, 4, 3), (2, 200, 10, 40, 3)],
}
TARGETS = dict(ratio_vs_lammps=0.25, bytes_per_particle=500.0, warm_start_s=3.0)


# ---------------------------------------------------------------------------------------- helpers
def machine_info():
    cpu = platform.processor() or ""
    try:
        with open("/proc/cpuinfo") as fh:
            for line in fh:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    mem = None
    try:
        with open("/proc/meminfo") as fh:
            mem = int(fh.readline().split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    info = dict(cpu_model=cpu, logical_cpus=os.cpu_count(),
                usable_cpus=len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else None,
                memory_bytes=mem, platform=platform.platform(), python=platform.python_version(),
                date=_dt.datetime.now().astimezone().isoformat(timespec="seconds"),
                loadavg_start=list(os.getloadavg()))
    for mod in ("numba", "numpy", "sdpd"):
        try:
            info[f"{mod}_version"] = __import__(mod).__version__
        except Exception as exc:  # noqa: BLE001 - report, do not fail
            info[f"{mod}_version"] = f"unavailable: {exc}"
    try:
        rev = subprocess.run(["git", "-C", REPO, "rev-parse", "HEAD"], capture_output=True, text=True)
        dirty = subprocess.run(["git", "-C", REPO, "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True)
        info["git_commit"] = rev.stdout.strip() or None
        info["git_dirty"] = bool(dirty.stdout.strip())
    except OSError:
        info["git_commit"] = None
    return info


def run_worker(mode, params, env_extra, timeout):
    env = dict(os.environ)
    env.update({"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"})
    env.update(env_extra)
    t0 = time.perf_counter()
    proc = subprocess.run([sys.executable, WORKER, mode, json.dumps(params)], env=env,
                          capture_output=True, text=True, timeout=timeout)
    wall = time.perf_counter() - t0
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith("RESULT ")]
    if proc.returncode != 0 or not lines:
        raise RuntimeError(f"worker {mode} {params} failed (status {proc.returncode}):\n"
                           + (proc.stdout + proc.stderr)[-2000:])
    out = json.loads(lines[-1][len("RESULT "):])
    out["process_wall_s"] = wall
    return out


def parse_threads(text):
    vals = sorted({int(t) for t in text.split(",") if t.strip()})
    if not vals or min(vals) < 1:
        raise argparse.ArgumentTypeError("--threads: a comma-separated list of positive integers")
    return vals


def parse_cases(text):
    """'3d:30,2d:200' or '3d:30:10:40:3' (dim:cells[:warmup:steps:repeats])."""
    out = []
    for item in text.split(","):
        parts = item.strip().lower().split(":")
        if len(parts) not in (2, 5) or parts[0] not in ("2d", "3d"):
            raise argparse.ArgumentTypeError(f"--cases: bad item {item!r} (use e.g. 3d:48 or 3d:48:5:20:3)")
        dim, n = int(parts[0][0]), int(parts[1])
        if len(parts) == 5:
            w, s, r = (int(x) for x in parts[2:])
        else:
            w, s, r = (10, 40, 3) if n ** dim <= 50_000 else (5, 20, 3) if n ** dim <= 200_000 else (2, 4, 3)
        out.append((dim, n, w, s, r))
    return out


# ---------------------------------------------------------------------------------------- report
def fmt(v, spec, width):
    return (format(v, spec) if isinstance(v, (int, float)) and v is not None else "-").rjust(width)


def table(rows, lammps, notes):
    head = (f"{'case':<8}{'N':>9}{'cores':>6}  {'sdpd us/pstep':>13}{'(mean)':>8}{'ns/pair':>8}"
            f"{'pairs/p':>8}{'builds':>7}{'peak B/p':>9}{'arr B/p':>8}  {'LAMMPS us':>9}"
            f"{'ns/pair':>8}{'B/p':>6}{'ratio':>7}")
    lines = [head, "-" * len(head)]
    for r in rows:
        key = (r["dim"], r["N"], r["threads"])
        lm = lammps.get(key)
        ratio = r["us_per_particle_step"] / lm["us_per_particle_step"] if lm else None
        mean = statistics.fmean(r["us_per_particle_step_repeats"])
        lines.append(
            f"{str(r['dim']) + 'D':<8}{r['N']:>9}{r['threads']:>6}  {fmt(r['us_per_particle_step'], '.3f', 13)}"
            f"{fmt(mean, '.3f', 8)}{fmt(r['ns_per_pair'], '.1f', 8)}{fmt(r['pairs_per_particle'], '.1f', 8)}"
            f"{'/'.join(map(str, r['neighbor_builds_per_repeat'])):>7}"
            f"{fmt(r['peak_rss_growth_bytes_per_particle'], '.0f', 9)}"
            f"{fmt(r['resident_arrays_bytes_per_particle'], '.0f', 8)}  "
            f"{fmt(lm and lm['us_per_particle_step'], '.3f', 9)}{fmt(lm and lm.get('ns_per_pair'), '.1f', 8)}"
            f"{fmt(lm and lm.get('bytes_per_particle'), '.0f', 6)}{fmt(ratio, '.3f', 7)}")
        r["lammps_us_per_particle_step"] = lm and lm["us_per_particle_step"]
        r["ratio_vs_lammps"] = ratio
    for n in notes:
        lines.append("note: " + n)
    return "\n".join(lines)


def linearity(rows):
    """us per particle-step at each N relative to the smallest 3D N, per thread count."""
    out = {}
    for th in sorted({r["threads"] for r in rows}):
        r3 = sorted((r for r in rows if r["dim"] == 3 and r["threads"] == th), key=lambda r: r["N"])
        if len(r3) >= 2:
            base = r3[0]["us_per_particle_step"]
            out[str(th)] = {str(r["N"]): r["us_per_particle_step"] / base for r in r3}
    return out


# ---------------------------------------------------------------------------------------- main
def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter,
                                 epilog="Columns and method: benchmarks/README.md")
    ap.add_argument("--quick", action="store_true", help="N = 27,000 (3D) and 40,000 (2D) only, short runs")
    ap.add_argument("--cases", type=parse_cases, default=None,
                    help="override the cases: e.g. 3d:30,3d:48,2d:200 or 3d:48:5:20:3 "
                         "(dim:cells per axis[:warm-up:steps per repeat:repeats])")
    ap.add_argument("--threads", type=parse_threads, default=[1, 2],
                    help="comma-separated numba thread counts = LAMMPS MPI ranks (default 1,2)")
    ap.add_argument("--lammps-venv", default=None,
                    help="virtual environment holding `pip install \"lammps[mpi]\"` (else $SDPD_LAMMPS_VENV)")
    ap.add_argument("--lammps-deck", default=None, help="3D LAMMPS deck (default benchmarks/lammps/sdpd3d.in)")
    ap.add_argument("--no-lammps", action="store_true", help="skip the LAMMPS rows")
    ap.add_argument("--no-startup", action="store_true", help="skip the cold/warm start measurement")
    ap.add_argument("--out", default=None, help="JSON output path (default benchmarks/results/bench-<date>.json)")
    ap.add_argument("--timeout", type=float, default=900.0, help="seconds allowed per subprocess (default 900)")
    ap.add_argument("--against", default=None, metavar="REV",
                    help="instead of LAMMPS, time the code of git commit REV against the working tree, "
                         "alternating --rounds times (benchmarks/_commits.py)")
    ap.add_argument("--rounds", type=int, default=3, help="alternations old/new with --against (default 3)")
    args = ap.parse_args(argv)
    if args.against:
        import _commits
        cases = [dict(dim=d, n=n, warmup=w, steps=s, repeats=r)
                 for d, n, w, s, r in (args.cases or PROFILES["quick" if args.quick else "default"])]
        _commits.compare(args.against, "engine", cases, args.threads, args.rounds, args.timeout, args.out)
        return 0

    cases = args.cases or PROFILES["quick" if args.quick else "default"]
    profile = "custom" if args.cases else ("quick" if args.quick else "default")
    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    out_path = args.out or os.path.join(HERE, "results", f"bench-{profile}-{stamp}.json")
    os.makedirs(os.path.dirname(os.path.abspath(out_path)), exist_ok=True)
    result = dict(machine=machine_info(), profile=profile, threads=args.threads,
                  case=dict(kernel="lucy", rc=3.0, eos="tait", gamma=7.0, rho0=1.0, c0=10.0, eta=1.0,
                            kT=0.01, spacing=1.0, dt=0.01, skin="sdpd default (0.05 rc); LAMMPS deck 0.1 rc", lattice={"3": "sc", "2": "square"}),
                  methods=dict(
                      us_per_particle_step="median over repeats of wall time of sim.run(steps) / (steps N)",
                      ns_per_pair="us_per_particle_step * 1000 / (pairs within rc per particle), pairs counted "
                                  "from sdpd's Verlet half list with distance < rc at the end of the timed run; "
                                  "the LAMMPS row uses the pair count of the sdpd run of the same case",
                      peak_memory="growth of the peak resident set size (VmHWM, reset via /proc/self/clear_refs) "
                                  "from just before building the case to the end of the timed run, over N; "
                                  "kernels are loaded beforehand on a tiny box",
                      resident_arrays="sum of nbytes of the numpy arrays held by Simulation, State, PairEngine "
                                      "and NeighborList after the run, over N",
                      lammps_memory="LAMMPS's own 'Per MPI rank memory allocation' (avg) * ranks / N",
                      startup="fresh process, 3D N = 27,000: import sdpd + build state/model/Simulation + "
                              "run(1); cold = empty SDPD_CACHE_DIR and NUMBA_CACHE_DIR, warm = the next process "
                              "with those caches filled; wall includes interpreter start"),
                  sdpd=[], lammps=[], startup=None, notes=[])
    notes = result["notes"]
    ncpu = result["machine"]["usable_cpus"] or os.cpu_count() or 1
    if result["machine"]["loadavg_start"][0] > 0.5:
        notes.append(f"load average {result['machine']['loadavg_start'][0]:.2f} at the start on {ncpu} CPUs: "
                     "other jobs were running, timings (2-core runs most) are unreliable")
    notes.append("the CPU is shared with other jobs: compare sdpd and LAMMPS as a ratio within one run; "
                 "load averages are recorded per row")

    def save():
        with open(out_path, "w") as fh:
            json.dump(result, fh, indent=1)

    # ---- sdpd
    for dim, n, warm, steps, reps in cases:
        for th in args.threads:
            label = f"sdpd {dim}D n={n} threads={th}"
            print(f"running {label} ...", file=sys.stderr, flush=True)
            load = list(os.getloadavg())
            try:
                r = run_worker("case", dict(dim=dim, n=n, warmup=warm, steps=steps, repeats=reps),
                               {"NUMBA_NUM_THREADS": str(th)}, args.timeout)
                r["loadavg_before"] = load
                if r["threads"] != th:
                    notes.append(f"{label}: numba reports {r['threads']} threads")
                result["sdpd"].append(r)
            except (RuntimeError, subprocess.TimeoutExpired) as exc:
                notes.append(f"{label} failed: {str(exc)[-400:]}")
            save()

    # ---- LAMMPS
    lammps = {}
    inst, lnote = (None, "LAMMPS skipped (--no-lammps)") if args.no_lammps else lammps_peer.find_lammps(args.lammps_venv)
    if inst is None:
        notes.append(lnote + ": the LAMMPS columns are empty")
    else:
        result["lammps_install"] = dict(venv=inst.venv, lmp=inst.lmp, mpirun=inst.mpirun)
        pairs = {(r["dim"], r["N"]): r["pairs_per_particle"] for r in result["sdpd"]}
        for dim, n, warm, steps, reps in cases:
            decks = ([args.lammps_deck] if (args.lammps_deck and dim == 3) else []) + LAMMPS_DECKS[dim]
            deck = next((d for d in decks if d and os.path.exists(d)), None)
            if deck is None:
                notes.append(f"LAMMPS {dim}D: no deck found (looked for {decks})")
                continue
            for ranks in args.threads:
                label = f"LAMMPS {dim}D n={n} ranks={ranks}"
                print(f"running {label} ...", file=sys.stderr, flush=True)
                load = list(os.getloadavg())
                try:
                    r = lammps_peer.run_deck(inst, deck, ranks, dict(n=n, nwarm=warm, nrun=steps), reps,
                                             timeout=args.timeout)
                except (RuntimeError, ValueError, OSError, subprocess.TimeoutExpired) as exc:
                    notes.append(f"{label} failed: {str(exc)[-400:]}")
                    continue
                r.update(dim=dim, n=n, deck=deck, loadavg_before=load)
                pp = pairs.get((dim, r["N"]))
                r["ns_per_pair"] = r["us_per_particle_step"] * 1e3 / pp if pp else None
                lammps[(dim, r["N"], ranks)] = r
                result["lammps"].append(r)
                save()

    # ---- start-up
    if not args.no_startup:
        print("running start-up (cold, warm) ...", file=sys.stderr, flush=True)
        tmp = tempfile.mkdtemp(prefix="sdpd-bench-cache-")
        env = {"SDPD_CACHE_DIR": os.path.join(tmp, "sdpd"), "NUMBA_CACHE_DIR": os.path.join(tmp, "numba")}
        try:
            cold = run_worker("startup", dict(dim=3, n=30), env, args.timeout)
            warm = run_worker("startup", dict(dim=3, n=30), env, args.timeout)
            result["startup"] = dict(cold=cold, warm=warm)
        except (RuntimeError, subprocess.TimeoutExpired) as exc:
            notes.append(f"start-up measurement failed: {str(exc)[-400:]}")
        finally:
            shutil.rmtree(tmp, ignore_errors=True)

    # ---- report
    result["machine"]["loadavg_end"] = list(os.getloadavg())
    result["linearity"] = linearity(result["sdpd"])
    text = table(result["sdpd"], lammps, [])
    m = result["machine"]
    print(f"\nsdpd {m.get('sdpd_version')} (git {str(m.get('git_commit'))[:10]}{'+dirty' if m.get('git_dirty') else ''})"
          f", numba {m.get('numba_version')}, {m['cpu_model']}, {m['usable_cpus']} usable CPUs, {m['date']}")
    print("3D Lucy rc = 3, Tait gamma = 7, c0 = 10, eta = 1, kT = 0.01, dt = 0.01; cores = numba threads = "
          "LAMMPS MPI ranks; ratio = sdpd / LAMMPS (target <= 0.25)\n")
    print(text)
    if result["linearity"]:
        print("\ncost linear in N (us/pstep relative to the smallest 3D N): " + "; ".join(
            f"{th} thr: " + ", ".join(f"N={k}: {v:.2f}" for k, v in d.items()) for th, d in result["linearity"].items()))
    for dim in (3, 2):
        rows = [r for r in result["sdpd"] if r["dim"] == dim and r.get("peak_rss_growth_bytes_per_particle")]
        if rows:
            big = max(rows, key=lambda r: (r["N"], -r["peak_rss_growth_bytes_per_particle"]))
            print(f"peak memory {dim}D: {big['peak_rss_growth_bytes_per_particle']:.0f} B/particle at N = {big['N']} "
                  f"(peak RSS growth; arrays held {big['resident_arrays_bytes_per_particle']:.0f} B/particle; "
                  f"target <= {TARGETS['bytes_per_particle']:.0f})")
    if result["startup"]:
        for k in ("cold", "warm"):
            s = result["startup"][k]
            print(f"{k} start (N = {s['N']}): {s['process_wall_s']:.2f} s process wall = import {s['import_s']:.2f}"
                  f" + set-up/compile {s['setup_s']:.2f} + first step {s['first_step_s']:.2f} (+ interpreter)"
                  + (f"; target <= {TARGETS['warm_start_s']:.0f} s" if k == "warm" else ""))
    for n in notes:
        print("note: " + n)
    print(f"load average start {m['loadavg_start'][0]:.2f}, end {m['loadavg_end'][0]:.2f} (1 min)")
    save()
    print(f"JSON: {out_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
