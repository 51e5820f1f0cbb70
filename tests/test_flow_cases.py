"""Built-in flow cases, the [walls] / [flow] / [profile] case tables, `sdpd run` writing
profile.csv, and `sdpd resolution` (docs/walls-and-flows.md).

Short runs only (tens of steps): these check the wiring, not the physics, which
tests/test_poiseuille.py and tests/test_lees_edwards.py check on the same objects.
"""
import json
import math
import os

import numpy as np
import pytest

from sdpd import cli
from sdpd.config.cases import FLOW_CASES, case_text
from sdpd.config import CaseError, build_simulation, case_to_toml, loads_case
from sdpd.config.flows import exact_velocity, scaled_case
from sdpd.forces.body import BodyForce, ReversePoiseuilleForce
from sdpd.models.wall_sdpd import WallSDPD
from sdpd.io.profiles import read_profile_csv


@pytest.mark.parametrize("name", FLOW_CASES)
def test_flow_case_validates_builds_and_round_trips(name):
    case = loads_case(case_text(name), name)
    assert loads_case(case_to_toml(case)) == case
    sim = build_simulation(case)
    st = sim.state
    assert st.dim == 2
    ch = sim.channel
    if case["walls"]["type"] == "channel":
        assert isinstance(sim.model, WallSDPD)
        assert set(sim.frozen_types) == {1, 2}
        assert ch.height == pytest.approx(30.0)
        assert ch in sim.drift_hooks
        # the upper wall of the Couette case moves at its set velocity
        np.testing.assert_array_equal(st.v[st.type == 2, 0], case["walls"]["velocity_hi"])
    else:
        assert ch is None
    forces = sim.forces
    if name == "poiseuille2d":
        assert len(forces) == 1 and isinstance(forces[0], BodyForce) and forces[0].types == (0,)
    elif name == "reverse_poiseuille2d":
        assert len(forces) == 1 and isinstance(forces[0], ReversePoiseuilleForce)
    else:
        assert forces == []
    if name == "shear2d":
        assert sim.lees_edwards is not None and sim.engine.lees_edwards is not None
        # the start is the steady shear profile
        u = exact_velocity(case, st.x[:, 1], st.box.L[1])
        assert np.corrcoef(st.v[:, 0], u)[0, 1] > 0.99
    else:
        assert sim.lees_edwards is None
    # peak speeds of the documented Mach number ~0.05
    y = np.linspace(0.0, st.box.L[1], 401)
    umax = np.max(np.abs(exact_velocity(case, y[(y > 3) & (y < 33)] if ch else y, st.box.L[1])))
    assert 0.04 <= umax / case["eos"]["c0"] <= 0.055


@pytest.mark.parametrize("name", FLOW_CASES)
def test_short_cli_run_writes_profile(tmp_path, name, capsys):
    out = tmp_path / name
    rc = cli.main(["run", name, "--steps", "20", "--out", str(out), "--no-progress", "--quiet"])
    assert rc == 0, capsys.readouterr().err
    prof = read_profile_csv(out / "profile.csv")
    case = loads_case(case_text(name))
    assert len(prof["centre"]) == case["profile"]["bins"]
    for col in ("rho", "vx", "vx_err", "kT", "kT_err", "vx_exact", "syx", "syx_err", "syx_cons", "syx_diss",
                "sxx", "syy"):  # the stress profile has its pair part (Irving-Kirkwood)
        assert col in prof and np.all(np.isfinite(prof[col])), col
    # fluid density within a few per cent of rho0 in every slab
    assert np.all(np.abs(prof["rho"] - 1.0) < 0.1)
    summary = json.loads((out / "run.json").read_text())
    assert summary["status"] == "completed" and summary["steps"] == 20
    if case["walls"]["type"] == "channel":
        rows = (out / "wall_forces.csv").read_text().splitlines()
        assert rows[0].startswith("step,time,Fx_lo") and len(rows) == 1 + 3  # steps 0, 10, 20
    # `sdpd plot` draws the slab profile
    if name == "couette2d":
        assert cli.main(["plot", str(out)]) == 0
        assert (out / "profile.png").is_file()


def test_flow_table_errors_name_the_key():
    base = case_text("poiseuille2d")
    with pytest.raises(CaseError, match=r"walls\.typ: unknown key \(did you mean 'type'\?\)"):
        loads_case(base.replace('type = "channel"', 'typ = "channel"'))
    with pytest.raises(CaseError, match=r"walls\.type: 'chanel' is not allowed \(did you mean 'channel'\?\)"):
        loads_case(base.replace('type = "channel"', 'type = "chanel"'))
    with pytest.raises(CaseError, match=r"flow\.shear_rate: Lees-Edwards shear needs a periodic box"):
        loads_case(base.replace("body_force = 0.02", "shear_rate = 0.1"))
    with pytest.raises(CaseError, match=r"walls\.layers: 2 layers of 1 are thinner than rc = 3"):
        loads_case(base.replace('type = "channel"', 'type = "channel"\nlayers = 2'))
    with pytest.raises(CaseError, match=r"walls\.type: a channel is built on a square"):
        loads_case(base.replace('lattice = "square"', 'lattice = "hexagonal"'))
    with pytest.raises(CaseError, match=r"walls\.velocity_hi: a wall velocity needs walls\.type"):
        loads_case(case_text("shear2d").replace("initial_shear = true", "initial_shear = true\n\n"
                                                "[walls]\nvelocity_hi = 0.1"))
    with pytest.raises(CaseError, match=r"flow\.shear_rate: the Lees-Edwards neighbour list needs"):
        loads_case(case_text("shear2d").replace("n = [20, 20]", "n = [20, 8]"))
    with pytest.raises(CaseError, match=r"profile\.start_fraction: 1\.5 is out of range"):
        loads_case(base.replace("start_fraction = 0.7", "start_fraction = 1.5"))


def test_default_case_is_unchanged_by_the_flow_tables():
    """The flow tables default to off: the default case builds the plain periodic simulation."""
    from sdpd.config.cases import DEFAULT_CASE
    from sdpd.models import IsothermalSDPD
    case = loads_case(case_text("smoke"))
    assert case["walls"]["type"] == "none" and case["flow"]["body_force"] == 0.0
    assert case["profile"]["bins"] == 0
    sim = build_simulation(case)
    assert type(sim.model) is IsothermalSDPD and sim.forces == [] and sim.lees_edwards is None
    assert DEFAULT_CASE == "liquid3d"


def test_scaled_case_keeps_physical_size_and_time():
    case = loads_case(case_text("poiseuille2d"))
    c2 = scaled_case(case, 2)
    assert c2["system"]["n"] == [24, 60] and c2["system"]["spacing"] == 0.5
    assert c2["kernel"]["rc_over_spacing"] == 3.0
    # acoustic limit halves (0.25 Delta/c0 = 0.0125), viscous quarters (0.125 Delta^2/nu = 0.00625)
    assert c2["integrator"]["dt"] == pytest.approx(0.02 * 0.00625 / 0.025)
    assert c2["integrator"]["dt"] * c2["integrator"]["steps"] == pytest.approx(
        case["integrator"]["dt"] * case["integrator"]["steps"])
    assert c2["profile"]["bins"] == 60
    # rc = 3 Delta shrinks with Delta, so do the walls (3 layers): lo = 3 -> 1.5, H = 30 stays
    yp = np.linspace(0.5, 29.5, 7)
    np.testing.assert_allclose(exact_velocity(c2, 1.5 + yp, 33.0), exact_velocity(case, 3.0 + yp, 36.0),
                               rtol=1e-12)


def test_resolution_command_on_a_tiny_case(tmp_path, capsys):
    """Two spacings of a small deterministic Couette channel (kT = 0), a few hundred steps:
    the table lists both errors and one observed order."""
    out = tmp_path / "res"
    rc = cli.main(["resolution", "couette2d", "--refine", "1", "2", "--steps", "100",
                   "--set", "system.n=[8,12]", "--set", "model.kT=0.0", "--set", "profile.bins=6",
                   "--set", "profile.period=5", "--set", "threads=1", "--out", str(out)])
    text = capsys.readouterr().out
    assert rc == 0, text
    assert "observed" in text or "order" in text
    rep = json.loads((out / "resolution.json").read_text())
    assert rep["factors"] == [1.0, 2.0] and len(rep["errors"]) == 2 and len(rep["orders"]) == 1
    assert all(math.isfinite(e) and e > 0 for e in rep["errors"])
    assert os.path.isfile(out / "profile_refine2.csv")
