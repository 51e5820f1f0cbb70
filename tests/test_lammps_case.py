"""`sdpd run liquid3d_lammps` to its end through the real command line: the default liquid with the
parameters of LAMMPS's sdpd/taitwater/isothermal example (Lucy kernel, rc = 3 Delta), which pairs.
(A file of its own, so that the two 3D liquids run on the two test processes side by side.)
"""
from sdpd.config.cases import CASES
from sdpd.config import loads_case
from _cases_cli import PRESSURE_DRIFT, assert_temperature, relative_drift, run_builtin, thermo_columns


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
    cols = thermo_columns(out)
    assert_temperature(cols, kT, "liquid3d_lammps")
    assert relative_drift(cols["P_total"]) > PRESSURE_DRIFT  # pairs form: the pressure climbs
