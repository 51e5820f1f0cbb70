"""Cost of polymer chains: time per step of a solution against the same solvent without chains.

The solvent of the ``polymer3d`` case (simple-cubic lattice, Delta = 1, rho0 = 1, Wendland C4 rc =
2.5 Delta, Tait c0 = 10, eta = 1, kT = 0.1, dt = 0.01, velocity Verlet) runs as

* ``solvent``: no chains;
* ``c = ...``: chains of 32 beads grown over the lattice (sdpd.builders.solvent_chains) so that
  the beads are a fraction c of the particles, with FENE bonds (k = 0.3, R0 = 3) and, in the last
  configuration, harmonic angles as well: the same N and pair count, plus the bonded loops.

Each configuration is its own Simulation, compiled and warmed up first, then timed in alternating
rounds (solvent, c1, c2, ..., solvent, ...) so that a shared machine's drift in speed hits all
alike.  Reported per configuration: the median over the rounds of wall time / (steps x N) in
microseconds per particle-step, the ratio to the solvent (median of the per-round ratios), and
the share of the step spent in the bonded forces (timed by wrapping their ``add_to``).

    python benchmarks/bench_chains.py --quick    # n = 20 (N = 8,000), 10 steps x 5 rounds
    python benchmarks/bench_chains.py            # n = 30 (N = 27,000), 20 steps x 7 rounds

Options: ``--rounds``, ``--steps``, ``--threads``, ``--out FILE.json``.  Writes
benchmarks/results/chains-<date>.json (machine facts of bench_engine.machine_info, the
arguments, every round) and prints a table.
"""
from __future__ import annotations

import math
import os
import sys

from statistics import median

from _rounds import CallTimer, alternating_rounds, per_round_ratios, round_arguments, save_json, steps_and_rounds

HERE = os.path.dirname(os.path.abspath(__file__))
FRACTIONS = (0.01, 0.05, 0.2)
BEADS = 32


def build(sdpd, n, fraction, angles=False, seed=3):
    from sdpd.builders import solvent_chains
    from sdpd.forces import AngleForce, BondForce, FENEBond, HarmonicAngle
    st = sdpd.fluid_state("sc", (n, n, n), spacing=1.0, rho0=1.0, kT=0.1, seed=seed)
    forces = []
    if fraction > 0:
        n_chains = max(1, int(round(fraction * st.N / BEADS)))
        solvent_chains(st, n_chains, BEADS, seed=seed).apply(st, angles=angles)
        forces.append(BondForce(FENEBond(k=0.3, r_max=3.0)))
        if angles:
            forces.append(AngleForce(HarmonicAngle(k=0.5, theta0=math.pi)))
    model = sdpd.IsothermalSDPD(sdpd.WendlandC4Kernel(rc=2.5, dim=3), sdpd.TaitEOS(rho0=1.0, c0=10.0),
                                eta=1.0, kT=0.1)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(0.01), seed=seed, forces=forces)
    timers = [CallTimer(f, "add_to") for f in sim.forces]
    return sim, timers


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
    build(sdpd, 10, 0.2, angles=True)[0].run(3)   # compile / load first
    configs = {"solvent": build(sdpd, n, 0.0)}
    for c in FRACTIONS:
        configs[f"c = {c:g}"] = build(sdpd, n, c)
    configs[f"c = {FRACTIONS[-1]:g} + angles"] = build(sdpd, n, FRACTIONS[-1], angles=True)
    for sim, _ in configs.values():
        sim.run(a.warmup)
    N = {name: sim.state.N for name, (sim, _) in configs.items()}
    per, share = alternating_rounds({name: (sim, lambda ts=timers: sum(t.seconds for t in ts))
                                     for name, (sim, timers) in configs.items()}, steps, rounds)
    ratio = per_round_ratios(per, "solvent")
    print(f"\n3D: sc n = {n}, N = {N['solvent']}, chains of {BEADS} beads")
    print(f"{'configuration':18s} {'beads':>6s} {'us/particle-step':>17s} {'/ solvent':>10s} {'in bonded':>10s}   rounds")
    rows = {}
    for name, (sim, _) in configs.items():
        beads = int((sim.state.type != 0).sum())
        med, r, sh = median(per[name]), median(ratio[name]), median(share[name])
        print(f"{name:18s} {beads:6d} {med:17.3f} {r:10.3f} {sh:9.1%}   " + " ".join(f"{u:.3f}" for u in per[name]))
        rows[name] = {"N": N[name], "beads": beads, "us_per_particle_step": per[name],
                      "median_us_per_particle_step": med, "over_solvent": ratio[name],
                      "over_solvent_median": r, "share_in_bonded": share[name]}
    info["loadavg_end"] = list(os.getloadavg())
    out = {"machine": info, "args": vars(a), "threads": numba.get_num_threads(), "steps": steps,
           "rounds": rounds, "n": n, "configurations": rows}
    save_json(out, "chains", a.out)

if __name__ == "__main__":
    main()
