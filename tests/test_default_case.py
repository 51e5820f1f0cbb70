"""The README's first command, `sdpd run` with no case (the default `liquid3d`), to its end through
the real command line, and the LAMMPS-parameter liquid beside it.

The default case must leave a healthy liquid: exit 0, no guard warning, no pairing, the input
temperature, conserved momentum, and no drift of the pressure or the density spread over the
second half.  Tolerances: the block error of 5 blocks of the second half (10 thermo rows, 200
steps = t = 2, each; the velocity relaxation time Delta^2/nu = 1), 4 of them.
"""
import json
import math
import os
import subprocess

import numpy as np

from sdpd.cases import CASES, DEFAULT_CASE
from sdpd.config import loads_case
from _cases_cli import (assert_momentum_conserved, assert_no_drift, assert_temperature, run_builtin,
                        sdpd_cmd, thermo_columns)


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
    for name in ("P_total", "rho_std"):
        assert_no_drift(cols[name], f"liquid3d {name}")  # third against fourth quarter
    assert np.allclose(cols["rho_mean"], cols["rho_mean"][0], rtol=2e-3)
    for name in ("case.toml", "thermo.csv", "trajectory.gsd", "final_state.npz", "checkpoint.h5", "run.log"):
        assert (out / name).is_file(), name


def test_lammps_parameter_liquid_finishes_and_reports_its_pairing(tmp_path):
    """`liquid3d_lammps` (Lucy, rc = 3 Delta): the liquid pairs; the run warns (stderr, run.log,
    run.json) with the kernel and the remedy, and still finishes (exit 0): pairing is the
    model's behaviour, not a numerical blow-up."""
    out = tmp_path / "lammps"
    p, summary = run_builtin("liquid3d_lammps", out)
    assert p.returncode == 0, p.stderr[-3000:]
    assert summary["status"] == "completed"
    pairing = summary["pairing"]
    assert pairing["paired_fraction"] > 0.01, pairing
    for text in (pairing["warning"], p.stderr, (out / "run.log").read_text()):
        assert "pairing:" in text and "lucy" in text and "Wendland" in text
    status = [ln for ln in p.stdout.splitlines() if ln.startswith("step ")]
    assert "paired%" in status[-1]  # the status lines follow the paired fraction once warned
    kT = loads_case(CASES["liquid3d_lammps"])["model"]["kT"]
    assert_temperature(thermo_columns(out), kT, "liquid3d_lammps")
