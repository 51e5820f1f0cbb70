"""The review's experiments in their reduced (--quick) size: each runs, writes its PNG
and JSON, and shows the qualitative result the review argues for.

* resolution: SDPD's measured nu within 5% of the input at Delta, Delta/sqrt2, Delta/2 (measured
  0.983, 0.992, 0.996: the kernel mollification ~ -(k r_c)^2 at k r_c = 0.79, 0.55, 0.39;
  statistical error ~0.9%); DPD's (a, gamma, k_B T and mass density held) changes by more than
  20% between Delta and Delta/2 (Eq. (7): +17%; measured +73% (quick run: 0.284, 0.386, 0.492
  +- ~0.007), with the twin-subtracted
  single-wave measurement whose scatter is ~3% per run).
* fluctuations: the SDPD log-log slope of <v^2> against V within -1 +- 5% (statistical error
  ~0.7% from the block errors of three points over a factor 4 in V); the water example.
* cost: runs and reports positive per-pair and per-particle costs (no timing assertion).
"""
import json
import os

import pytest

from sdpd.cli import main
from sdpd.experiments import EXPERIMENTS, run_experiment
from sdpd.experiments.fluctuations import water_table
from sdpd.experiments.pairing import markdown_table as pairing_markdown, table as pairing_table


def test_water_example_matches_review():
    """Review Sec. 4 / docs/model.md: per-component 6.4e-11 m/s at V = 1e-3 m^3, 2.03 m/s at 1e-24."""
    rows = {r[0]: r[3] for r in water_table((1e-3, 1e-24))}
    assert rows[1e-3] == pytest.approx(6.41e-11, rel=2e-3)
    assert rows[1e-24] == pytest.approx(2.027, rel=2e-3)


def test_resolution_experiment(tmp_path):
    res = run_experiment("resolution", quick=True, out=tmp_path, say=lambda *a: None)
    assert os.path.getsize(tmp_path / "resolution.png") > 0
    assert json.load(open(tmp_path / "resolution.json"))["quick"] is True
    for r in res["sdpd"]:
        assert abs(r["nu"] / r["nu_input"] - 1.0) < 0.05, r
    assert abs(res["dpd_change"]) > 0.20, res["dpd"]


def test_fluctuations_experiment(tmp_path):
    res = run_experiment("fluctuations", quick=True, out=tmp_path, say=lambda *a: None)
    assert os.path.getsize(tmp_path / "fluctuations.png") > 0
    assert abs(res["slope"] + 1.0) < 0.05, res["slope"]
    assert abs(res["dpd_slope"]) < 0.05 + 4 * res["dpd_slope_err"]


def test_cost_experiment_cli(tmp_path, capsys):
    assert main(["experiment", "cost", "--quick", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "per pair" in out and "per particle" in out
    res = json.load(open(tmp_path / "cost.json"))
    assert res["per_pair_ratio"] > 0 and res["per_particle_ratio"] > 0
    assert set(EXPERIMENTS) == {"resolution", "fluctuations", "cost", "pairing"}


def test_pairing_experiment_quick(tmp_path):
    """Lucy (not positive definite in 3D) pairs at rc = 2.5 and 3 Delta within 2,000 steps;
    Wendland C4 at rc = 2.5 Delta does not (the study's full table: docs/io.md, "Pairing")."""
    res = run_experiment("pairing", quick=True, out=tmp_path, say=lambda *a: None)
    assert (tmp_path / "pairing.json").is_file() and (tmp_path / "pairing.png").is_file()
    runs = {(r["kernel"], r["rc"]): r for r in res["runs"]}
    assert runs[("lucy", 2.5)]["pairs"] and runs[("lucy", 3.0)]["pairs"]
    assert runs[("wendland_c4", 2.5)]["paired_max"] < 0.01 and not runs[("wendland_c4", 2.5)]["pairs"]
    assert res["fourier_minimum"]["lucy/3D"] < 0 <= res["fourier_minimum"]["wendland_c4/3D"]
    assert "lucy" in pairing_table(res) and "rc = 2.5" in pairing_markdown(res)
