"""What the side-by-side cost benchmarks share: alternating timed rounds, and the JSON result file.

``alternating_rounds`` runs every configuration ``steps`` steps in turn, ``rounds`` times, so that
a shared machine's drift in speed hits all alike; ``save_json`` writes a result under
benchmarks/results/<prefix>-<date>.json (or ``path``).
"""
from __future__ import annotations

import datetime
import json
import os
import time

HERE = os.path.dirname(os.path.abspath(__file__))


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
