"""What the side-by-side cost benchmarks share: their command line, timers of a part of the
step, alternating timed rounds, and the JSON result file.

``round_arguments`` is the common parser (--quick, --steps, --rounds, --warmup, --threads,
--out) and ``steps_and_rounds`` its (steps, rounds); ``CallTimer`` adds up the wall time of
methods of an object; ``alternating_rounds`` runs every configuration ``steps`` steps in turn,
``rounds`` times, so that a shared machine's drift in speed hits all alike; ``save_json`` writes
a result under benchmarks/results/<prefix>-<date>.json (or ``path``).
"""
from __future__ import annotations

import argparse
import datetime
import json
import os
import time

HERE = os.path.dirname(os.path.abspath(__file__))


def round_arguments(doc, quick_help):
    """The parser of a rounds benchmark whose module docstring is ``doc``; add script options to it."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help=quick_help)
    ap.add_argument("--steps", type=int, default=None)
    ap.add_argument("--rounds", type=int, default=None)
    ap.add_argument("--warmup", type=int, default=5)
    ap.add_argument("--threads", type=int, default=None)
    ap.add_argument("--out", default=None)
    return ap


def steps_and_rounds(a):
    """(steps, rounds) of parsed arguments: 10 x 5 with --quick, else 20 x 7, unless given."""
    steps, rounds = (10, 5) if a.quick else (20, 7)
    return a.steps or steps, a.rounds or rounds


class CallTimer:
    """Replaces the methods ``names`` of ``obj`` by timed wrappers; ``seconds`` adds up their wall time."""

    def __init__(self, obj, *names):
        self.seconds = 0.0
        for name in names:
            setattr(obj, name, self._timed(getattr(obj, name)))

    def _timed(self, fn):
        def call(*args, **kwargs):
            t0 = time.perf_counter()
            out = fn(*args, **kwargs)
            self.seconds += time.perf_counter() - t0
            return out
        return call


def alternating_rounds(configs, steps, rounds):
    """``configs``: name -> (Simulation, part), ``part`` a callable giving the cumulative seconds
    spent in a part of the step (or None).  Returns ({name: [us per particle-step per round]},
    {name: [share of the round in the part]})."""
    per = {name: [] for name in configs}
    share = {name: [] for name in configs}
    for _ in range(rounds):
        for name, (sim, part) in configs.items():
            p0 = part() if part else 0.0
            t0 = time.perf_counter()
            sim.run(steps)
            wall = time.perf_counter() - t0
            per[name].append(wall / (steps * sim.state.N) * 1e6)
            share[name].append((part() - p0) / wall if part else 0.0)
    return per, share


def per_round_ratios(per, reference):
    """{name: the per-round ratios of its us per particle-step to the ``reference`` configuration's}."""
    return {name: [u / f for u, f in zip(per[name], per[reference])] for name in per}


def save_json(payload, prefix, path=None):
    """Write ``payload`` to ``path`` or benchmarks/results/<prefix>-<date>.json; returns the path."""
    stamp = datetime.datetime.now().strftime("%Y%m%d-%H%M%S")
    path = path or os.path.join(HERE, "results", f"{prefix}-{stamp}.json")
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, "w") as fh:
        json.dump(payload, fh, indent=1)
    print("wrote", path)
    return path
