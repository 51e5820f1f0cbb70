"""Cost of viscoelastic SDPD: time per step of the Oldroyd-B fluid against isothermal SDPD.

The same 3D fluid (simple-cubic lattice, Delta = 1, rho0 = 1, quintic spline rc = 3 Delta, Tait
c0 = 10, eta(_s) = 1, kT = 0.1, dt = 0.01) runs as

* ``isothermal``: IsothermalSDPD + VelocityVerlet;
* ``oldroyd-b``: OldroydBSDPD with eta_p = 1, lambda = 1 (deterministic conformation) +
  ViscoelasticVerlet: the polymer force and nine velocity-gradient channels in the pair pass, the
  conformation update per particle;
* ``oldroyd-b, N_p = 10``: the same with the conformation noise (n_dumbbells = 10).

Each configuration is its own Simulation, compiled and warmed up first, then timed in alternating
rounds so that a shared machine's drift in speed hits all alike.  Reported: the median over the
rounds of wall time / (steps x N) in microseconds per particle-step, the ratio to isothermal
SDPD (median of the per-round ratios), and the share of the step in the conformation update.

    python benchmarks/bench_viscoelastic.py --quick    # n = 20 (N = 8,000), 10 steps x 5 rounds
    python benchmarks/bench_viscoelastic.py            # n = 30 (N = 27,000), 20 steps x 7 rounds

Options: ``--rounds``, ``--steps``, ``--threads``, ``--out FILE.json``.  Writes
benchmarks/results/viscoelastic-<date>.json and prints a table.
"""
from __future__ import annotations

import os
import sys

from statistics import median

from _rounds import CallTimer, alternating_rounds, per_round_ratios, round_arguments, save_json, steps_and_rounds

HERE = os.path.dirname(os.path.abspath(__file__))


def build(sdpd, n, kind, seed=3):
    st = sdpd.fluid_state("sc", (n, n, n), spacing=1.0, rho0=1.0, kT=0.1, seed=seed)
    kernel, eos = sdpd.QuinticSplineKernel(rc=3.0, dim=3), sdpd.TaitEOS(rho0=1.0, c0=10.0)
    timer = None
    if kind == "isothermal":
        sim = sdpd.Simulation(st, sdpd.IsothermalSDPD(kernel, eos, eta=1.0, kT=0.1), sdpd.VelocityVerlet(0.01),
                              seed=seed)
    else:
        polymer = dict(eta_p=1.0) if kind == "oldroyd-b" else dict(n_dumbbells=10.0)
        model = sdpd.OldroydBSDPD(kernel, eos, eta_s=1.0, kT=0.1, relaxation_time=1.0, **polymer)
        integ = sdpd.ViscoelasticVerlet(0.01)
        timer = CallTimer(integ, "_update_conformations")
        sim = sdpd.Simulation(st, model, integ, seed=seed)
    return sim, timer


def main():
    a = round_arguments(__doc__, "n = 20, 10 steps x 5 rounds").parse_args()
    steps, rounds = steps_and_rounds(a)
    n = 20 if a.quick else 30
    import numba
    sys.path.insert(0, HERE)
    from bench_engine import machine_info
    import sdpd
    if a.threads:
        numba.set_num_threads(a.threads)
    info = machine_info()
    print(f"{numba.get_num_threads()} threads, {steps} steps x {rounds} rounds "
          f"({info.get('cpu_model')}, load {os.getloadavg()[0]:.2f})")
    for kind in ("isothermal", "oldroyd-b", "oldroyd-b, N_p = 10"):
        build(sdpd, 8, kind)[0].run(3)   # compile / load first
    configs = {kind: build(sdpd, n, kind) for kind in ("isothermal", "oldroyd-b", "oldroyd-b, N_p = 10")}
    for sim, _ in configs.values():
        sim.run(a.warmup)
    per, share = alternating_rounds({name: (sim, (lambda t=timer: t.seconds) if timer else None)
                                     for name, (sim, timer) in configs.items()}, steps, rounds)
    ratio = per_round_ratios(per, "isothermal")
    N = configs["isothermal"][0].state.N
    print(f"\n3D: sc n = {n}, N = {N}, quintic spline rc = 3")
    print(f"{'configuration':22s} {'us/particle-step':>17s} {'/ isothermal':>13s} {'in c update':>12s}   rounds")
    rows = {}
    for name in configs:
        med, r, sh = median(per[name]), median(ratio[name]), median(share[name])
        print(f"{name:22s} {med:17.3f} {r:13.3f} {sh:11.1%}   " + " ".join(f"{u:.3f}" for u in per[name]))
        rows[name] = {"us_per_particle_step": per[name], "median_us_per_particle_step": med,
                      "over_isothermal": ratio[name], "over_isothermal_median": r,
                      "share_in_conformation_update": share[name]}
    info["loadavg_end"] = list(os.getloadavg())
    out = {"machine": info, "args": vars(a), "threads": numba.get_num_threads(), "steps": steps,
           "rounds": rounds, "n": n, "N": N, "configurations": rows}
    save_json(out, "viscoelastic", a.out)


if __name__ == "__main__":
    main()
