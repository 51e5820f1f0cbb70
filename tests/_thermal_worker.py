"""Worker for tests/test_thermal_equilibrium.py: one equilibrium run of ThermalSDPD with small
ideal-gas particles (C = 5 k_B), run in its own process so that two runs use the two cores.

    python _thermal_worker.py MEASURE CORRECTIONS DT STEPS SEED [FORM DIM NOISE]  -> one JSON line

FORM: energy (default) or entropy; DIM: 2 (default; 10 x 10 square lattice, rc = 3 Delta) or 3
(6^3 simple cubic, rc = 2.4 Delta); NOISE: vector (default) or review.
"""
import json
import sys

import numpy as np

import sdpd
from sdpd.analysis.measurements import block_average
from sdpd.analysis.observables import kinetic_temperature

SAMPLE = 5


def run(measure, corrections, dt, steps, seed, form="energy", dim=2, noise="vector"):
    # 2D: 10 x 10 square lattice, rc = 3 Delta; 3D: 6^3 simple cubic, rc = 2.4 Delta; Delta = 1,
    # m = 1; ideal-gas particles of N_m = 2 molecules with c_v = 5/2: C = 5 k_B (docs/thermal.md)
    if dim == 2:
        st = sdpd.fluid_state("square", 10, spacing=1.0, rho0=1.0, kT=1.0, seed=5)
        kernel = sdpd.LucyKernel(3.0, 2)
    else:
        st = sdpd.fluid_state("sc", 6, spacing=1.0, rho0=1.0, kT=1.0, seed=5)
        kernel = sdpd.LucyKernel(2.4, 3)
    rel = sdpd.IdealGasParticle(molecular_mass=0.5, cv=2.5, kB=1.0)
    model = sdpd.ThermalSDPD(kernel, rel, eta=0.5, kappa=0.5, kB_corrections=corrections, form=form,
                             noise=noise, kB_measure=measure, initial_temperature=1.0)
    sim = sdpd.Simulation(st, model, sdpd.ThermalSplitting(dt), seed=seed)
    sim.run(int(round(5.0 / dt)))  # equilibration: 5 time units, >> the energy-exchange time ~0.5
    tk, tm, ti = [], [], []
    e0 = model.total_energy(st, sim.engine.d)
    for _ in range(steps // SAMPLE):
        sim.run(SAMPLE)
        T = model.temperatures(st, sim.engine.d)
        tk.append(kinetic_temperature(st))
        tm.append(T.mean())
        ti.append(np.mean(1.0 / T))
    tk, tm, ti = map(np.asarray, (tk, tm, ti))
    # relative errors of the two ratios of means, linearised: the ratio a/b of means has the
    # relative error of the series a_t/<a> - b_t/<b> (a product: a_t/<a> + b_t/<b>), whose block
    # average (20 blocks) includes the correlation between numerator and denominator
    rel = lambda x: x / x.mean()  # noqa: E731
    out = {"Tkin": tk.mean(), "T_mean": tm.mean(), "inv_T_mean": ti.mean(),
           "err_mean_over_kin": block_average(rel(tm) - rel(tk), 20)[1],
           "err_kin_times_inv": block_average(rel(tk) + rel(ti), 20)[1],
           "err_Tkin": block_average(tk, 20)[1] / tk.mean(),
           "energy_drift": abs(model.total_energy(st, sim.engine.d) - e0) / abs(e0)}
    return {k: float(v) for k, v in out.items()}


if __name__ == "__main__":
    m, c, dt, steps, seed = sys.argv[1:6]
    form, dim, noise = (sys.argv[6:9] + ["energy", "2", "vector"][len(sys.argv[6:9]):])
    print(json.dumps(run(m, c == "1", float(dt), int(steps), int(seed), form, int(dim), noise)))
