"""PNG plots of a run's output folder (``sdpd plot OUTDIR``), with matplotlib's Agg backend.

* ``thermo.png``: the thermo quantities of ``thermo.csv`` against time, one panel per group
  (temperature; pressures; kinetic energy; momentum; density statistics; any other column).
* ``<name>.png`` for every ``profile*.csv`` (columns ``position``, ``value`` and optionally
  ``error``, e.g. a velocity profile with its standard error), drawn with error bars.

No display is needed (Agg); the files are written next to the data.
"""
from __future__ import annotations

import csv
import glob
import math
import os

__all__ = ["plot_outdir", "plot_thermo", "plot_profile", "plot_slab_profile"]

_GROUPS = [
    ("temperature", ["kT", "T_mean"]),
    ("pressure", ["P_total", "P_kinetic", "P_conservative", "P_dissipative", "P_random", "P_eos_mean"]),
    ("shear stress", ["Pxy", "Pyx"]),
    ("energy", ["kinetic_energy", "internal_energy", "total_energy"]),
    ("momentum", ["px", "py", "pz"]),
    ("density", ["rho_mean", "rho_min", "rho_max"]),
]


def _pyplot():
    import matplotlib
    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt
    return plt


def _read_columns(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    cols = {}
    if not rows:
        return cols
    for key in rows[0]:
        vals = []
        for r in rows:
            try:
                vals.append(float(r[key]))
            except (TypeError, ValueError):
                vals.append(math.nan)
        cols[key] = vals
    return cols


def plot_thermo(csv_path, png_path=None):
    """Plot every numeric column of a thermo CSV against time; returns the PNG path (or None)."""
    cols = _read_columns(csv_path)
    if not cols:
        return None
    t = cols.get("time") or cols.get("step")
    xlabel = "time" if "time" in cols else "step"
    used = {"step", "time"}
    panels = []
    for title, names in _GROUPS:
        present = [n for n in names if n in cols]
        if present:
            panels.append((title, present))
            used.update(present)
    others = [k for k in cols if k not in used and k != "rho_std"]
    panels += [(k, [k]) for k in others]
    if not panels:
        return None
    plt = _pyplot()
    ncol = 2
    nrow = math.ceil(len(panels) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(11, 3.0 * nrow), squeeze=False, sharex=True)
    for ax, (title, names) in zip(axes.flat, panels):
        for n in names:
            ax.plot(t, cols[n], label=n, lw=1)
        if title == "density" and "rho_std" in cols and "rho_mean" in cols:
            lo = [m - s for m, s in zip(cols["rho_mean"], cols["rho_std"])]
            hi = [m + s for m, s in zip(cols["rho_mean"], cols["rho_std"])]
            ax.fill_between(t, lo, hi, alpha=0.25, label="rho_mean +- rho_std")
        ax.set_title(title)
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    for ax in axes.flat[len(panels):]:
        ax.set_visible(False)
    for ax in axes[-1]:
        ax.set_xlabel(xlabel)
    fig.suptitle(os.path.basename(os.path.dirname(os.path.abspath(csv_path))) + ": thermo")
    fig.tight_layout()
    png_path = png_path or os.path.splitext(csv_path)[0] + ".png"
    fig.savefig(png_path, dpi=100)
    plt.close(fig)
    return png_path


def plot_profile(csv_path, png_path=None):
    """Plot a profile CSV (position, value[, error]) with error bars; returns the PNG path."""
    cols = _read_columns(csv_path)
    if "centre" in cols:  # a slab profile of sdpd.io.profiles
        return plot_slab_profile(csv_path, png_path, cols)
    if "position" not in cols or "value" not in cols:
        return None
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6, 4))
    err = cols.get("error")
    ax.errorbar(cols["position"], cols["value"], yerr=err, fmt="o-", ms=3, lw=1, capsize=2)
    ax.set_xlabel("position")
    ax.set_ylabel("value")
    ax.set_title(os.path.basename(csv_path))
    ax.grid(alpha=0.3)
    fig.tight_layout()
    png_path = png_path or os.path.splitext(csv_path)[0] + ".png"
    fig.savefig(png_path, dpi=100)
    plt.close(fig)
    return png_path


def plot_slab_profile(csv_path, png_path=None, cols=None):
    """Plot a slab profile CSV of :mod:`sdpd.io.profiles` (``centre`` and quantities with ``*_err``
    columns): velocity (with ``vx_exact`` as a line when present), temperature, density."""
    cols = cols or _read_columns(csv_path)
    panels = [(t, [n for n in names if n in cols]) for t, names in
              (("velocity", ["vx", "vy", "vz"]), ("temperature", ["kT"]), ("density", ["rho"]))]
    panels = [(t, n) for t, n in panels if n]
    if not panels:
        return None
    plt = _pyplot()
    fig, axes = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 3.8), squeeze=False)
    y = cols["centre"]
    for ax, (title, names) in zip(axes.flat, panels):
        for n in names:
            ax.errorbar(y, cols[n], yerr=cols.get(n + "_err"), fmt="o", ms=3, capsize=2, label=n)
        if title == "velocity" and "vx_exact" in cols:
            ax.plot(y, cols["vx_exact"], "k-", lw=1, label="vx exact")
        ax.set_xlabel("position along the profile axis")
        ax.set_title(title)
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    fig.suptitle(os.path.basename(csv_path))
    fig.tight_layout()
    png_path = png_path or os.path.splitext(csv_path)[0] + ".png"
    fig.savefig(png_path, dpi=100)
    plt.close(fig)
    return png_path


def plot_outdir(outdir):
    """Write the PNG plots of an output folder; returns the list of files written."""
    written = []
    thermo = os.path.join(outdir, "thermo.csv")
    if os.path.exists(thermo):
        p = plot_thermo(thermo)
        if p:
            written.append(p)
    for path in sorted(glob.glob(os.path.join(glob.escape(outdir), "profile*.csv"))):
        p = plot_profile(path)
        if p:
            written.append(p)
    return written
