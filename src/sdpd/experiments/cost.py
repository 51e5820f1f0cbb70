"""Experiment "cost": is SDPD slower than DPD?  (review Sec. 9, Table 1.)

The review's two claims:

1. per pair, SDPD's force costs less than 2x DPD's (Table 1: 6k + 58 against 3k + 34 flops,
   k the cost of one random number);
2. per particle, the ratio is the ratio of neighbour counts, ~3 in 2D and ~6 in 3D at the
   resolved SDPD neighbour counts (r_c = 3 Delta: ~113 neighbours in 3D against ~17 in DPD).

Both models run on the same engine (one neighbour list, one generated force pass each), so the
comparison is of the pair functions and the neighbour counts, not of two codes.  Cases (3D):

* SDPD: simple cubic lattice, Delta = 1, Lucy kernel with r_c = 3, Tait EOS (c0 = 10), eta = 1,
  k_B T = 0.01, dt = 0.01 (the benchmark case of benchmarks/bench_engine.py);
* DPD: Groot-Warren, rho = 3, r_c = 1, a = 25, gamma = 4.5, k_B T = 1, dt = 0.04.

Timing: CPU time (``time.process_time``, all threads) of blocks of steps after a warm-up, the
minimum over repeats (the machine may be shared), divided by particle-steps and by pair-steps
(pairs within r_c, counted on the final configuration; the loop visits the Verlet list, also
reported).  Full steps include neighbour-list rebuilds, the SDPD density pass and integration;
the per-pair claim is checked on the force evaluation alone (density pass + force pass, per pair
of the Verlet list the loop visits), which is what Table 1 counts.
"""
from __future__ import annotations

import math
import os
import time

import numpy as np

from ..physics.eos import TaitEOS
from ..integrators.schemes import VelocityVerlet
from ..physics.kernels import LucyKernel
from ..models import DPD, IsothermalSDPD
from ..builders.lattice import fluid_state
from ..simulation import Simulation
from .common import format_table, new_figure, output_dir, random_fluid_state, save_figure, save_json

__all__ = ["run", "time_steps", "count_pairs"]


def count_pairs(state, rc, nlist):
    """(pairs within rc, pairs in the Verlet half list) of the current configuration."""
    start, nbr = nlist.start, nlist.neighbors
    n = state.N
    counts = np.diff(start) - 1  # the template loops start[i] .. start[i+1] - 2
    i = np.repeat(np.arange(n), np.maximum(counts, 0))
    j = np.concatenate([nbr[start[k]: start[k + 1] - 1] for k in range(n)]) if n else np.empty(0, int)
    dx = state.box.minimum_image(state.x[i] - state.x[j])
    r2 = (dx * dx).sum(1)
    return int((r2 < rc * rc).sum()), int(i.size)


def time_steps(sim, steps, repeats):
    """Minimum CPU seconds per step over ``repeats`` blocks of ``steps`` steps."""
    best = math.inf
    for _ in range(repeats):
        t0 = time.process_time()
        sim.run(steps)
        best = min(best, (time.process_time() - t0) / steps)
    return best


def time_force_pass(sim, repeats, calls=5):
    """Minimum CPU seconds of one force evaluation (density pass, fields and force pass, no
    neighbour rebuild, no integration) at the current configuration: the cost Table 1 counts."""
    st = sim.state
    f = np.empty_like(sim.f)
    best = math.inf
    for _ in range(repeats):
        t0 = time.process_time()
        for _ in range(calls):
            sim.engine.forces(st, st.v, sim.step, sim.integrator.dt, sim.seed, f)
        best = min(best, (time.process_time() - t0) / calls)
    return best


def _sdpd(n_cells, seed=1):
    st = fluid_state("sc", n_cells, spacing=1.0, rho0=1.0, kT=0.01, seed=seed)
    model = IsothermalSDPD(LucyKernel(3.0, 3), TaitEOS(rho0=1.0, c0=10.0), eta=1.0, kT=0.01)
    return Simulation(st, model, VelocityVerlet(0.01), seed=seed + 1), model


def _dpd(L, seed=1):
    st = random_fluid_state((L, L, L), 3.0, 1.0, seed=seed)
    model = DPD(a=25.0, gamma=4.5, kT=1.0, rc=1.0)
    sim = Simulation(st, model, VelocityVerlet(0.04), seed=seed + 1)
    sim.run(50)  # relax the random start
    return sim, model


def _measure(name, sim, model, steps, repeats):
    sim.run(5)
    per_step = time_steps(sim, steps, repeats)
    per_force = time_force_pass(sim, repeats)
    within, listed = count_pairs(sim.state, model.rc, sim.engine.nlist)
    N = sim.state.N
    return {"model": name, "N": N, "neighbours": 2.0 * within / N, "pairs": within, "list_pairs": listed,
            "us_per_particle_step": per_step / N * 1e6, "ns_per_pair_step": per_step / within * 1e9,
            "ns_per_list_pair_step": per_step / listed * 1e9,
            "ns_per_pair_force": per_force / within * 1e9, "ns_per_list_pair_force": per_force / listed * 1e9,
            "us_per_particle_force": per_force / N * 1e6}


def run(quick=False, out=None, say=print) -> dict:
    t0 = time.perf_counter()
    d = output_dir(out)
    steps, repeats = (10, 2) if quick else (40, 3)
    n_sdpd, L_dpd = (16, 14.0) if quick else (30, 32.0)  # 4096 / 8232 and 27000 / 98304 particles
    sdpd_sim, sdpd_model = _sdpd(n_sdpd)
    dpd_sim, dpd_model = _dpd(L_dpd)
    rows = [_measure("SDPD", sdpd_sim, sdpd_model, steps, repeats),
            _measure("DPD", dpd_sim, dpd_model, steps, repeats)]
    s, p = rows
    per_pair = s["ns_per_pair_step"] / p["ns_per_pair_step"]
    per_pair_force = s["ns_per_list_pair_force"] / p["ns_per_list_pair_force"]
    per_particle = s["us_per_particle_step"] / p["us_per_particle_step"]
    nb_ratio = s["neighbours"] / p["neighbours"]
    say("cost: SDPD vs DPD on the same engine (review Sec. 9, Table 1), CPU time of all threads")
    say(format_table(["model", "N", "neighbours", "us/particle-step", "ns/pair-step", "ns/list-pair-step",
                      "force pass: ns/list-pair"],
                     [(r["model"], r["N"], r["neighbours"], r["us_per_particle_step"], r["ns_per_pair_step"],
                       r["ns_per_list_pair_step"], r["ns_per_list_pair_force"]) for r in rows]))
    say(format_table(["ratio SDPD/DPD", "measured", "review"],
                     [("per pair (force evaluation)", per_pair_force, "< 2 (Table 1: (6k+58)/(3k+34))"),
                      ("per pair (whole step)", per_pair, "-"),
                      ("per particle", per_particle, "~6 in 3D"),
                      ("neighbour count", nb_ratio, "113/17 ~ 6.6")]))
    res = {"rows": rows, "per_pair_ratio": per_pair, "per_pair_force_ratio": per_pair_force, "per_particle_ratio": per_particle,
           "neighbour_ratio": nb_ratio, "threads": os.environ.get("NUMBA_NUM_THREADS"), "quick": quick,
           "seconds": time.perf_counter() - t0}
    fig, (ax, bx) = new_figure(2)
    names = [r["model"] for r in rows]
    ax.bar(names, [r["ns_per_list_pair_force"] for r in rows], color=["C0", "C1"])
    ax.set_ylabel("ns per listed pair, force evaluation (CPU)")
    ax.set_title(f"per pair: SDPD/DPD = {per_pair_force:.2f} (review: < 2)")
    bx.bar(names, [r["us_per_particle_step"] for r in rows], color=["C0", "C1"])
    bx.set_ylabel("us per particle-step (CPU)")
    bx.set_title(f"per particle: {per_particle:.1f}x (review: ~6x)")
    save_figure(fig, os.path.join(d, "cost.png"))
    save_json(os.path.join(d, "cost.json"), res)
    say(f"wrote {os.path.join(d, 'cost.png')} and cost.json ({res['seconds']:.0f} s)")
    return res
