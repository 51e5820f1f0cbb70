"""Old commit against new commit, in one run: ``bench_engine.py --against REV`` and
``bench_dpd.py --against REV`` (not meant to be run by hand).

The commit ``REV`` is checked out into a temporary git worktree; every measurement runs in a
fresh process with ``PYTHONPATH`` set to the ``src/`` of one tree (the working tree, "new", or
the worktree, "old"), alternating old and new ``rounds`` times so that the machine's drift hits
both alike.  Each measurement is the benchmark's own worker (``_worker.py case`` for SDPD,
``bench_dpd.sdpd_worker`` for DPD).  Reported per case and thread count: the median over rounds
of each code's microseconds per particle-step, the median of the per-round ratios new/old (the
number that counts: only ratios from one run are comparable), and the peak memory per particle
(SDPD worker).
"""
from __future__ import annotations

import contextlib
import datetime as _dt
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(HERE)


@contextlib.contextmanager
def worktree(rev):
    """A temporary checkout of ``rev`` (removed afterwards); yields its root."""
    tmp = tempfile.mkdtemp(prefix="sdpd-against-")
    path = os.path.join(tmp, "tree")
    subprocess.run(["git", "-C", REPO, "worktree", "add", "--detach", path, rev], check=True,
                   capture_output=True, text=True)
    try:
        yield path
    finally:
        subprocess.run(["git", "-C", REPO, "worktree", "remove", "--force", path], capture_output=True)
        shutil.rmtree(tmp, ignore_errors=True)


def _run(code_or_args, tree_src, threads, timeout):
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads), PYTHONPATH=tree_src, OMP_NUM_THREADS="1")
    proc = subprocess.run([sys.executable] + code_or_args, env=env, capture_output=True, text=True,
                          timeout=timeout, cwd=HERE)
    lines = [x for x in proc.stdout.splitlines() if x.startswith("RESULT ")]
    if proc.returncode != 0 or not lines:
        raise RuntimeError((proc.stdout + proc.stderr)[-2000:])
    return json.loads(lines[-1][len("RESULT "):])


def _measure_engine(tree_src, case, threads, timeout):
    return _run([os.path.join(HERE, "_worker.py"), "case", json.dumps(case)], tree_src, threads, timeout)


def _measure_dpd(tree_src, case, threads, timeout):
    code = ("import sys, json; sys.path.insert(0, {here!r}); import bench_dpd; "
            "print('RESULT ' + json.dumps(bench_dpd.sdpd_worker({L}, {steps}, {repeats}, {neq}, None)))"
            ).format(here=HERE, **case)
    return _run(["-c", code], tree_src, threads, timeout)


def _cpu_model():
    import bench_engine  # (its machine facts: CPU model, usable CPUs)
    return bench_engine.machine_info().get("cpu_model")


def compare(rev, kind, cases, threads, rounds, timeout, out=None):
    """Measure ``cases`` (dicts for the worker) for the old (``rev``) and the new code; print the
    table and write the JSON (benchmarks/results/against-<kind>-<date>.json)."""
    measure = {"engine": _measure_engine, "dpd": _measure_dpd}[kind]
    new_src = os.path.join(REPO, "src")
    head = subprocess.run(["git", "-C", REPO, "rev-parse", "HEAD"], capture_output=True, text=True).stdout.strip()
    old_sha = subprocess.run(["git", "-C", REPO, "rev-parse", rev], capture_output=True, text=True).stdout.strip()
    rows = []
    with worktree(rev) as old_root:
        old_src = os.path.join(old_root, "src")
        for case in cases:
            for th in threads:
                for tree, src in (("old", old_src), ("new", new_src)):  # compile both first
                    measure(src, dict(case, steps=2, repeats=1) if kind == "engine" else dict(case, steps=2, repeats=1, neq=2), th, timeout)
                per = {"old": [], "new": []}
                mem = {"old": [], "new": []}
                for rnd in range(rounds):
                    order = (("old", old_src), ("new", new_src)) if rnd % 2 == 0 else (("new", new_src), ("old", old_src))
                    for tree, src in order:
                        print(f"  {kind} {case} threads={th} round {rnd} {tree} ...", file=sys.stderr, flush=True)
                        r = measure(src, case, th, timeout)
                        per[tree].append(r["us_per_particle_step"])
                        mem[tree].append(r.get("peak_rss_growth_bytes_per_particle"))
                ratios = [n / o for n, o in zip(per["new"], per["old"])]
                rows.append(dict(case=case, threads=th, old_us=per["old"], new_us=per["new"],
                                 old_median=statistics.median(per["old"]), new_median=statistics.median(per["new"]),
                                 ratio_median=statistics.median(ratios), ratios=ratios,
                                 old_peak_bytes_per_particle=mem["old"], new_peak_bytes_per_particle=mem["new"]))
    print(f"\n{kind}: new = {head[:10]} (working tree) against old = {old_sha[:10]} ({rev}); "
          f"{rounds} alternating rounds; ratio = median of per-round new/old")
    print(" case                              | thr | old us/p-step | new us/p-step | new/old | peak B/particle old -> new")
    for r in rows:
        c = ", ".join(f"{k}={v}" for k, v in r["case"].items() if k in ("dim", "n", "L"))
        mo = [m for m in r["old_peak_bytes_per_particle"] if m]
        mn = [m for m in r["new_peak_bytes_per_particle"] if m]
        mem = f"{statistics.median(mo):.0f} -> {statistics.median(mn):.0f}" if mo and mn else "-"
        print(f" {c:33s} | {r['threads']:3d} | {r['old_median']:13.3f} | {r['new_median']:13.3f} | "
              f"{r['ratio_median']:7.3f} | {mem}")
    stamp = _dt.datetime.now().strftime("%Y%m%d-%H%M%S")
    out = out or os.path.join(HERE, "results", f"against-{kind}-{stamp}.json")
    os.makedirs(os.path.dirname(out), exist_ok=True)
    with open(out, "w") as fh:
        json.dump(dict(kind=kind, new=head, old=old_sha, old_rev=rev, rounds=rounds, date=stamp,
                       cpu=_cpu_model(), loadavg_end=list(os.getloadavg()), rows=rows), fh, indent=1)
    print(f"wrote {out}")
    return rows

