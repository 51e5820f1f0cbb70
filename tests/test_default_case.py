"""The README's first command, `sdpd run` with no case (the default `liquid3d`), to its end through
the real command line (the LAMMPS-parameter liquid beside it: test_lammps_case.py).

The default case must leave a healthy liquid: exit 0, no guard warning, no pairing, the input
temperature, conserved momentum, the density spread without drift over the second half, and the
pressure without the drift of a pairing liquid.  Tolerances: the block error of 5 blocks of the
second half (10 thermo rows, 200 steps = t = 2, twice the velocity relaxation time Delta^2/nu,
each) times the 99.9% quantile of Student's t with 4 degrees of freedom, 8.61
(_cases_cli.T_QUANTILE).  The pressure: from the simple-cubic start it rises to the
liquid's (about 1.57, reached from an sc, an fcc and a melted start alike in 4,000 steps;
docs/io.md, "Pairing") and still creeps up by about 1.5% between the third and the fourth
quarter of the 2,000 steps, against 6.4% in the pairing LAMMPS-parameter liquid: the
criterion is below 3%, and the LAMMPS-parameter liquid must exceed it.
"""
import json
import math
import os
import subprocess


from sdpd.config.cases import CASES, DEFAULT_CASE
from sdpd.config import loads_case
from _cases_cli import (PRESSURE_DRIFT, assert_momentum_conserved, assert_no_drift, assert_temperature,
                        relative_drift, sdpd_cmd, thermo_columns)


def test_sdpd_run_without_arguments_finishes_and_leaves_a_healthy_liquid(tmp_path):
    """`sdpd run` in an empty folder: the default case at full length into sdpd-output/."""
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    p = subprocess.run(sdpd_cmd() + ["run"], cwd=tmp_path, capture_output=True, text=True, timeout=1500,
                       env=env)
    assert p.returncode == 0, p.stderr[-3000:]
    out = tmp_path / "sdpd-output"
    case = loads_case(CASES[DEFAULT_CASE])
    summary = json.loads((out / "run.json").read_text())
    assert summary["status"] == "completed" and summary["steps"] == case["integrator"]["steps"]
    assert "warning" not in p.stderr and "warning" not in (out / "run.log").read_text()
    pairing = summary["pairing"]
    assert pairing["step"] == case["integrator"]["steps"] and pairing["paired_fraction"] < 0.01
    assert pairing["closest_pair"] > 0.3  # not a single close pair at the end
    cols = thermo_columns(out)
    kT = case["model"]["kT"]
    mean, err = assert_temperature(cols, kT, "liquid3d")
    print(f"liquid3d: kT = {mean:.6g} +- {err:.2g} (input {kT}); closest pair {pairing['closest_pair']:.3f}")
    N = summary["N"]
    assert_momentum_conserved(cols, math.sqrt(N * kT), "liquid3d")
    assert_no_drift(cols["rho_std"], "liquid3d rho_std")  # third against fourth quarter
    drift = relative_drift(cols["P_total"])
    print(f"liquid3d: pressure drift over the second half {100 * drift:.2f}%")
    assert abs(drift) < PRESSURE_DRIFT
    for name in ("case.toml", "thermo.csv", "trajectory.gsd", "final_state.npz", "checkpoint.h5", "run.log"):
        assert (out / name).is_file(), name
