"""Experiment "pairing": which kernels and supports let an SDPD liquid form close particle pairs.

The pairing (clumping) instability of SPH: particles of a kernel-summed density fluid collapse
into close pairs when the kernel's Fourier transform W^(k) is negative for some wavenumbers
(Dehnen & Aly 2012, MNRAS 425, 1068, Sec. 3: linear stability of a particle lattice under the
SPH pressure force; a non-negative W^(k) is necessary for stability).  In D dimensions, for a
radial kernel,

    W^(k) = 4 pi / k  \\int_0^rc W(r) r sin(k r) dr           (3D)
    W^(k) = 2 pi      \\int_0^rc W(r) r J_0(k r) dr           (2D)

The Wendland functions are positive definite in the dimension they are built for (Wendland
1995), so their W^(k) >= 0; Lucy's kernel is Wendland's C2 function for one dimension and the
B-splines are products of sinc^n only in 1D, so neither need be positive definite in 2D or 3D.

Measurement: isothermal SDPD with the parameters of the built-in liquids (rho0 = 1, Delta = 1,
Tait c0 = 10, gamma = 7, eta = 1, kT = 0.01, dt = 0.01) for every kernel, 2D and 3D,
rc/Delta in {2, 2.5, 3, 4}, from a lattice start (simple cubic in 3D, hexagonal in 2D) and from
an equilibrated liquid (the lattice melted at kT = 0.5 and cooled back to kT = 0.01 with the
Wendland C6 kernel at rc = 3 Delta, which does not pair).  Every ``sample`` steps: the paired
fraction (particles whose nearest neighbour is closer than 0.3 Delta; a minimum-image k-d tree
of scipy) and the smallest pair distance; g(r) for r < 2 Delta accumulated over the second half
of the run.  A combination *pairs* when the paired fraction averaged over the last fifth of the
run exceeds ``PAIRED_THRESHOLD`` (1%).

    sdpd experiment pairing [--quick] [--out DIR]

writes ``pairing.json`` (every run's series and g(r)), ``pairing.png`` (g(r) of the default
liquid's kernel and of the LAMMPS-parameter liquid, Lucy rc = 3 Delta) and prints the table.
The full study runs 96 runs of 10^4 steps (about an hour on two cores); ``--quick`` runs Lucy
and Wendland C4 in 3D at rc = 2.5 and 3 Delta from the lattice for 2,000 steps.
"""
from __future__ import annotations

import math
import os
import time

import numpy as np

from ..physics.eos import TaitEOS
from ..integrators.schemes import VelocityVerlet
from ..physics.kernels import KERNELS
from ..models import IsothermalSDPD
from ..builders.lattice import fluid_state, maxwell_boltzmann
from ..simulation import Simulation, SimulationError
from .common import format_table, new_figure, output_dir, save_figure, save_json

__all__ = ["run", "run_one", "fourier_minimum", "paired_fraction", "pair_histogram", "markdown_table", "merge",
           "PAIR_DISTANCE", "PAIRED_THRESHOLD", "RC_OVER_SPACING"]

PAIR_DISTANCE = 0.3        # [Delta]: a particle with a neighbour this close is "paired"
PAIRED_THRESHOLD = 0.01    # fraction of paired particles above which a run is said to pair
RC_OVER_SPACING = (2.0, 2.5, 3.0, 4.0)
LIQUID = dict(rho0=1.0, c0=10.0, gamma=7.0, eta=1.0, kT=0.01, dt=0.01)
GR_MAX, GR_BINS = 2.0, 40  # g(r) on [0, 2 Delta) in bins of 0.05 Delta


def fourier_minimum(kernel_name: str, dim: int, n_r: int = 4000, k_max: float = 60.0, n_k: int = 3000):
    """min_k W^(k) / W^(0) of the kernel (scale-free: rc = 1), by quadrature on n_r points.

    Negative: the kernel is not positive definite in ``dim`` dimensions (pairing possible)."""
    from scipy.special import j0
    kern = KERNELS[kernel_name](rc=1.0, dim=dim)
    r = (np.arange(n_r) + 0.5) / n_r
    w = kern.W(r) / n_r
    k = np.linspace(0.05, k_max, n_k)
    if dim == 3:
        ft = np.array([4 * math.pi * np.sum(w * r * r * np.sinc(kk * r / math.pi)) for kk in k])
        f0 = 4 * math.pi * np.sum(w * r * r)
    else:
        ft = np.array([2 * math.pi * np.sum(w * r * j0(kk * r)) for kk in k])
        f0 = 2 * math.pi * np.sum(w * r)
    return float(ft.min() / f0)


def _tree(state):
    from scipy.spatial import cKDTree
    D = state.dim
    L = np.asarray(state.box.lengths[:D], float)
    x = np.mod(state.x[:, :D], L)
    x[x >= L] = 0.0  # np.mod can return L itself for tiny negative inputs
    return cKDTree(x, boxsize=L)


def paired_fraction(state, r_pair: float):
    """(fraction of particles whose nearest neighbour is closer than r_pair, smallest distance)."""
    d, _ = _tree(state).query(np.mod(state.x[:, : state.dim], state.box.lengths[: state.dim]), k=2)
    nearest = d[:, 1]
    return float(np.mean(nearest < r_pair)), float(nearest.min())


def pair_histogram(state, r_max: float, bins: int):
    """Counts of unordered pairs in ``bins`` equal bins of [0, r_max)."""
    tree = _tree(state)
    pairs = tree.query_pairs(r_max, output_type="ndarray")
    if len(pairs) == 0:
        return np.zeros(bins)
    D = state.dim
    L = np.asarray(state.box.lengths[:D], float)
    dx = state.x[pairs[:, 0], :D] - state.x[pairs[:, 1], :D]
    dx -= L * np.round(dx / L)
    r = np.sqrt((dx * dx).sum(1))
    return np.histogram(r, bins=bins, range=(0.0, r_max))[0].astype(float)


def g_of_r(counts, n_frames, N, volume, dim, r_max, bins):
    """g(r) from unordered-pair counts summed over n_frames frames of N particles."""
    edges = np.linspace(0.0, r_max, bins + 1)
    shell = (4.0 / 3.0 * math.pi * np.diff(edges ** 3)) if dim == 3 else math.pi * np.diff(edges ** 2)
    ideal = 0.5 * N * (N / volume) * shell * n_frames
    return 0.5 * (edges[1:] + edges[:-1]), counts / ideal


def _model(kernel_name, rc, dim, kT):
    p = LIQUID
    return IsothermalSDPD(KERNELS[kernel_name](rc=rc, dim=dim),
                          TaitEOS(rho0=p["rho0"], c0=p["c0"], gamma=p["gamma"]), eta=p["eta"], kT=kT)


def lattice_state(dim, n, seed=1):
    kind, cells = ("sc", n) if dim == 3 else ("hexagonal", n)
    return fluid_state(kind, cells, spacing=1.0, rho0=LIQUID["rho0"], kT=LIQUID["kT"], seed=seed)


def liquid_state(dim, n, melt_steps=1000, cool_steps=1000, seed=1):
    """The lattice melted at kT = 0.5 and cooled to kT = 0.01 with Wendland C6, rc = 3 Delta."""
    st = lattice_state(dim, n, seed)
    st.v[:] = maxwell_boltzmann(st.mass, 0.5, dim, seed + 10)
    integ = VelocityVerlet(dt=LIQUID["dt"])
    sim = Simulation(st, _model("wendland_c6", 3.0, dim, 0.5), integ, seed=seed, dt_policy="warn")
    sim.run(melt_steps)
    st = _by_id(sim.state)
    st.v[:] = maxwell_boltzmann(st.mass, LIQUID["kT"], dim, seed + 20)
    sim = Simulation(st, _model("wendland_c6", 3.0, dim, LIQUID["kT"]), integ, seed=seed + 1,
                     dt_policy="warn")
    sim.run(cool_steps)
    return _by_id(sim.state)


def _by_id(state):
    st = state.copy()
    st.permute(st.sorted_by_id())
    return st


def run_one(state, kernel_name, rc, steps, sample=100, seed=5):
    """One run from a copy of ``state``; returns the series and g(r) (see the module doc)."""
    st = state.copy()
    dim = st.dim
    sim = Simulation(st, _model(kernel_name, rc, dim, LIQUID["kT"]), VelocityVerlet(dt=LIQUID["dt"]),
                     seed=seed, dt_policy="warn")
    steps_done, frac, rmin = [], [], []
    counts, frames = np.zeros(GR_BINS), 0
    status = "completed"
    t0 = time.perf_counter()
    try:
        for k in range(steps // sample):
            sim.run(sample)
            f, m = paired_fraction(sim.state, PAIR_DISTANCE)
            steps_done.append(sim.step)
            frac.append(f)
            rmin.append(m)
            if sim.step > steps // 2:
                counts += pair_histogram(sim.state, GR_MAX, GR_BINS)
                frames += 1
    except SimulationError as exc:
        status = f"unstable: {exc}"
    r, g = g_of_r(counts, max(frames, 1), st.N, st.box.volume, dim, GR_MAX, GR_BINS)
    tail = frac[-max(1, len(frac) // 5):] if frac else [math.nan]
    return {"kernel": kernel_name, "dim": dim, "rc": rc, "N": st.N, "steps": sim.step,
            "status": status, "seconds": time.perf_counter() - t0,
            "neighbours": (4.0 / 3.0 * math.pi * rc ** 3 if dim == 3 else math.pi * rc ** 2),
            "step": steps_done, "paired_fraction": frac, "min_distance": rmin,
            "paired_final": float(np.mean(tail)), "paired_max": float(max(frac)) if frac else math.nan,
            "min_distance_run": float(min(rmin)) if rmin else math.nan,
            "g_r": r, "g": g, "g_below_half": float(np.mean(g[r < 0.5])),
            "pairs": bool(np.mean(tail) > PAIRED_THRESHOLD)}


def run(quick=False, out=None, say=print, dims=(3, 2), starts=("lattice", "liquid"),
        kernels=None, rcs=None, steps=None, json_name="pairing.json") -> dict:
    """Run the study (or its quick form), print the table, write pairing.json and pairing.png."""
    out = output_dir(out)
    if quick:
        dims, starts = (3,), ("lattice",)
        kernels, rcs, steps = kernels or ("lucy", "wendland_c4"), rcs or (2.5, 3.0), steps or 2000
    kernels = tuple(kernels or KERNELS)
    rcs = tuple(rcs or RC_OVER_SPACING)
    steps = int(steps or 10_000)
    size = {3: 10, 2: (40, 20)}  # 1,000 and 1,600 particles; the box fits 2 (rc + skin) at rc = 4
    runs = []
    for dim in dims:
        for start in starts:
            say(f"{dim}D, {start} start: preparing ...")
            base = lattice_state(dim, size[dim]) if start == "lattice" else liquid_state(dim, size[dim])
            for name in kernels:
                for rc in rcs:
                    res = run_one(base, name, rc, steps)
                    res["start"] = start
                    runs.append(res)
                    say(f"  {name:<12} rc = {rc:g}: paired {100 * res['paired_final']:.2f}% (max "
                        f"{100 * res['paired_max']:.2f}%), r_min {res['min_distance_run']:.3f}, "
                        f"g(r<0.5) {res['g_below_half']:.3f}, {res['seconds']:.0f} s")
    fourier = {f"{k}/{d}D": fourier_minimum(k, d) for k in kernels for d in dims}
    data = {"parameters": dict(LIQUID, pair_distance=PAIR_DISTANCE, paired_threshold=PAIRED_THRESHOLD,
                               steps=steps, quick=quick),
            "fourier_minimum": fourier, "runs": runs}
    save_json(os.path.join(out, json_name), data)
    say(table(data))
    plot_gr(data, os.path.join(out, os.path.splitext(json_name)[0] + ".png"))
    return data


def table(data) -> str:
    """Paired fraction (%) at the end of each run, by kernel, dimension, start and rc."""
    rows = []
    runs = data["runs"]
    keys = sorted({(r["dim"], r["start"], r["kernel"]) for r in runs}, key=lambda k: (-k[0], k[1], k[2]))
    rcs = sorted({r["rc"] for r in runs})
    for dim, start, kernel in keys:
        row = [f"{dim}D", start, kernel, f"{data['fourier_minimum'].get(f'{kernel}/{dim}D', math.nan):.2g}"]
        for rc in rcs:
            hit = [r for r in runs if (r["dim"], r["start"], r["kernel"], r["rc"]) == (dim, start, kernel, rc)]
            row.append(f"{100 * hit[0]['paired_final']:.2f}" + ("*" if hit[0]["pairs"] else "") if hit else "")
        rows.append(row)
    head = ["dim", "start", "kernel", "min W^/W^(0)"] + [f"rc={rc:g}" for rc in rcs]
    return ("paired particles (%, nearest neighbour < 0.3 Delta, last fifth of the run; * = pairs):\n"
            + format_table(head, rows))


def markdown_table(data, quantity="paired") -> str:
    """The docs' tables by kernel, dimension and rc, lattice / liquid start: ``"paired"`` the
    paired % (* = pairs), ``"g"`` the mean g(r) over r < 0.5 Delta (second half of the run)."""
    runs = data["runs"]
    rcs = sorted({r["rc"] for r in runs})
    starts = [s for s in ("lattice", "liquid") if any(r["start"] == s for r in runs)]
    lines = ["| kernel | D | min Ŵ/Ŵ(0) | " + " | ".join(f"rc = {rc:g}Δ" for rc in rcs) + " |",
             "|---|---|---|" + "---|" * len(rcs)]
    kernels = [k for k in KERNELS if any(r["kernel"] == k for r in runs)]
    for dim in sorted({r["dim"] for r in runs}, reverse=True):
        for k in kernels:
            cells = []
            for rc in rcs:
                vals = []
                for s in starts:
                    hit = [r for r in runs if (r["dim"], r["kernel"], r["rc"], r["start"]) == (dim, k, rc, s)]
                    if not hit:
                        vals.append("–")
                    elif quantity == "g":
                        vals.append(f"{hit[0]['g_below_half']:.3f}")
                    else:
                        vals.append(f"{100 * hit[0]['paired_final']:.2f}" + ("*" if hit[0]["pairs"] else ""))
                cells.append(" / ".join(vals))
            fm = data["fourier_minimum"].get(f"{k}/{dim}D")
            lines.append(f"| {k} | {dim} | {'≥ 0' if fm is not None and fm >= 0 else f'{fm:.2g}'} | "
                         + " | ".join(cells) + " |")
    return "\n".join(lines)


def merge(paths, out_path):
    """One study file from the JSON files of partial runs (e.g. one per start, run in parallel)."""
    import json
    datas = [json.load(open(p)) for p in paths]
    merged = {"parameters": datas[0]["parameters"], "fourier_minimum": {}, "runs": []}
    for d in datas:
        merged["fourier_minimum"].update(d["fourier_minimum"])
        merged["runs"] += d["runs"]
    save_json(out_path, merged)
    return merged


def plot_gr(data, path, cases=(("lucy", 3.0), ("wendland_c4", 2.5))):
    """g(r) at small r of the 3D runs of ``cases`` (kernel, rc), one curve per start."""
    fig, ax = new_figure()
    for r in data["runs"]:
        if r["dim"] == 3 and (r["kernel"], r["rc"]) in cases:
            ax.plot(r["g_r"], r["g"], label=f"{r['kernel']} rc={r['rc']:g} ({r['start']})")
    ax.axvline(PAIR_DISTANCE, color="0.6", lw=0.8, ls=":")
    ax.set_xlabel("r / Delta")
    ax.set_ylabel("g(r)")
    ax.set_title("3D SDPD liquid, kT = 0.01, c0 = 10")
    ax.legend(fontsize=7)
    save_figure(fig, path)
