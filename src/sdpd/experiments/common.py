"""Shared helpers of the experiments: random fluid states, tables, output files, plots."""
from __future__ import annotations

import json
import math
import os

import numpy as np

from ..builders.lattice import maxwell_boltzmann
from ..state import Box, State

__all__ = ["random_fluid_state", "format_table", "output_dir", "save_json", "new_figure", "save_figure"]


def random_fluid_state(lengths, number_density: float, kT: float, mass: float = 1.0, seed: int = 0) -> State:
    """Uniformly random positions at ``number_density`` (N = round(n V)) with Maxwell-Boltzmann
    velocities at ``kT`` and zero total momentum: the usual DPD start (soft forces allow overlaps)."""
    box = Box(lengths)
    n = int(round(number_density * box.volume))
    rng = np.random.default_rng(seed)
    x = rng.uniform(0.0, 1.0, (n, box.dim)) * np.asarray(box.lengths)
    m = np.full(n, float(mass))
    return State(box, x, v=maxwell_boltzmann(m, kT, box.dim, seed + 1), mass=m)


def format_table(headers, rows, floatfmt="{:.4g}") -> str:
    """A plain-text table (right-aligned columns)."""
    cells = [[h for h in headers]] + [[(floatfmt.format(v) if isinstance(v, float) else str(v)) for v in r]
                                      for r in rows]
    w = [max(len(r[i]) for r in cells) for i in range(len(headers))]
    lines = ["  ".join(c.rjust(w[i]) for i, c in enumerate(r)) for r in cells]
    lines.insert(1, "  ".join("-" * x for x in w))
    return "\n".join(lines)


def output_dir(out) -> str:
    d = os.path.abspath(out or ".")
    os.makedirs(d, exist_ok=True)
    return d


def _clean(o):
    if isinstance(o, dict):
        return {str(k): _clean(v) for k, v in o.items()}
    if isinstance(o, (list, tuple)):
        return [_clean(v) for v in o]
    if isinstance(o, np.ndarray):
        return _clean(o.tolist())
    if isinstance(o, (np.floating, float)):
        return None if not math.isfinite(float(o)) else float(o)
    if isinstance(o, np.integer):
        return int(o)
    return o


def save_json(path, data):
    with open(path, "w") as fh:
        json.dump(_clean(data), fh, indent=1)


def new_figure(ncols=1, size=(5.5, 4.0)):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, ncols, figsize=(size[0] * ncols, size[1]))
    return fig, axes


def save_figure(fig, path):
    import matplotlib.pyplot as plt
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
