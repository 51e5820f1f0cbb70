"""Checkpoints and restarts (sdpd.io.checkpoint, `sdpd run --restart`): bit-identical
continuation with noise on, atomic writes (SIGKILL during a write), SIGTERM checkpoints."""
import csv
import glob
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import gsd.hoomd
import h5py
import numpy as np
import pytest

import sdpd
from sdpd.cli import main
from sdpd.io import (GSDWriter, H5MDWriter, ThermoLogger, VTKWriter, load_checkpoint, read_state,
                     save_checkpoint)
from sdpd.io.checkpoint import CheckpointError, read_checkpoint_info
from _helpers import tiny_case

TINY = tiny_case(20, title="tiny restart case", threads=1,
                 output={"thermo_period": 5, "trajectory_period": 5})


def isothermal_sim(lam=0.65, noise="vector", dim=3):
    # kT = 0.5 and a thin skin: the list is rebuilt every few steps, so the restart has to
    # reproduce the re-sorting; lam != 1/2 adds the v~ array the integrator carries
    if dim == 3:
        st = sdpd.fluid_state("sc", 7, spacing=1.0, rho0=1.0, kT=0.5, seed=3)
    else:
        st = sdpd.fluid_state("square", 10, spacing=1.0, rho0=1.0, kT=0.5, seed=3)
    model = sdpd.IsothermalSDPD(sdpd.LucyKernel(rc=3.0, dim=dim), sdpd.TaitEOS(rho0=1.0, c0=10.0),
                                eta=1.0, kT=0.5, noise=noise)
    return sdpd.Simulation(st, model, sdpd.VelocityVerlet(dt=0.01, lam=lam), seed=11, skin=0.1)


def thermal_sim(form):
    from sdpd.integrators.schemes import ThermalSplitting
    from sdpd.models.thermal import ThermalSDPD
    from sdpd.physics.thermodynamics import TaitThermalParticle
    st = sdpd.fluid_state("square", 10, spacing=1.0, rho0=1.0, kT=0.5, seed=5)
    rel = TaitThermalParticle(sdpd.TaitEOS(rho0=1.0, c0=10.0), cv=20.0, T_ref=0.5)
    model = ThermalSDPD(sdpd.LucyKernel(rc=3.0, dim=2), rel, eta=1.0, kappa=1.0, form=form,
                        initial_temperature=0.5)
    return sdpd.Simulation(st, model, ThermalSplitting(dt=0.005), seed=7, skin=0.1)


def dpd_sim(many_body):
    dpd = pytest.importorskip("sdpd.models.dpd")
    spacing = (1 / 3) ** (1 / 3)  # number density 3 (Groot & Warren)
    st = sdpd.fluid_state("sc", 7, spacing=spacing, rho0=3.0, kT=1.0, seed=4)  # m = 1
    if many_body:
        from sdpd.models.mdpd import ManyBodyDPD
        model = ManyBodyDPD(A=-40.0, B=25.0, gamma=4.5, r_d=0.75, kT=1.0, rc=1.0)
    else:
        model = dpd.DPD(a=25.0, gamma=4.5, kT=1.0, rc=1.0)
    return sdpd.Simulation(st, model, sdpd.VelocityVerlet(0.01, lam=0.65), seed=9, skin=0.05)


def sheared_sim(dim=2):
    # Lees-Edwards shear, hot and with a thin skin: rebuilds (offset drift and boundary crossings)
    # on both sides of the checkpoint; the offset delta(t) must continue from the saved time
    from sdpd.boundaries.lees_edwards import LeesEdwards, shear_velocities
    if dim == 2:
        st = sdpd.fluid_state("square", (12, 14), spacing=1.0, rho0=1.0, kT=0.5, seed=3)
    else:
        st = sdpd.fluid_state("sc", (10, 10, 7), spacing=1.0, rho0=1.0, kT=0.5, seed=3)
    shear_velocities(st, 0.3)
    model = sdpd.IsothermalSDPD(sdpd.LucyKernel(rc=3.0, dim=dim), sdpd.TaitEOS(rho0=1.0, c0=10.0),
                                eta=1.0, kT=0.5)
    return sdpd.Simulation(st, model, sdpd.VelocityVerlet(dt=0.01, lam=0.65), seed=13, skin=0.1,
                           lees_edwards=LeesEdwards(0.3))


def with_body_force(sim):
    from sdpd.forces.body import BodyForce
    sim.add_force(BodyForce([0.1, 0.0, 0.0]))  # rebuilt from its to_dict() on load
    return sim


def assert_same_state(a, b):
    for name in ("x", "v", "image", "id", "mass", "type"):
        assert np.array_equal(getattr(a.state, name), getattr(b.state, name)), name
    assert set(a.state.extra) == set(b.state.extra)
    for name in a.state.extra:
        assert np.array_equal(a.state.extra[name], b.state.extra[name]), name
    assert np.array_equal(a.f, b.f)
    assert a.step == b.step and a.time == b.time


@pytest.mark.parametrize("make", [
    pytest.param(lambda: isothermal_sim(0.65, "vector", 3), id="isothermal-3d-lambda0.65"),
    pytest.param(lambda: isothermal_sim(0.5, "matrix", 2), id="isothermal-2d-matrix"),
    pytest.param(lambda: with_body_force(isothermal_sim(0.5, "vector", 3)), id="isothermal-body-force"),
    pytest.param(lambda: thermal_sim("energy"), id="thermal-energy"),
    pytest.param(lambda: thermal_sim("entropy"), id="thermal-entropy"),
    pytest.param(lambda: dpd_sim(False), id="dpd"),
    pytest.param(lambda: dpd_sim(True), id="mdpd"),
    pytest.param(lambda: sheared_sim(2), id="lees-edwards-2d"),
    pytest.param(lambda: sheared_sim(3), id="lees-edwards-3d"),
])
def test_restart_is_bit_identical(tmp_path, make):
    n = 12
    ref = make().run(2 * n)
    first = make().run(n)
    path = sdpd.io.save_checkpoint(first, tmp_path / "ck.h5")
    builds_at_checkpoint = first.engine.nlist.n_builds
    resumed = sdpd.io.load_checkpoint(path)
    assert resumed.step == n and resumed.engine.nlist.n_builds == builds_at_checkpoint
    resumed.run(n)
    assert ref.engine.nlist.n_builds > builds_at_checkpoint  # rebuilds happened after the restart
    assert resumed.engine.nlist.n_builds == ref.engine.nlist.n_builds  # ... at the same steps
    assert_same_state(ref, resumed)
    if ref.lees_edwards is not None:
        le, le2 = ref.lees_edwards, resumed.lees_edwards
        assert le2.shear_rate == le.shear_rate and le2.time == le.time == ref.time
        assert le2.crossings == le.crossings > 0  # particles crossed the sheared boundary
        assert le2.offset(ref.state.box) == le.offset(ref.state.box) != 0.0


def test_checkpoint_is_self_describing_hdf5_without_pickle(tmp_path):
    sim = isothermal_sim().run(3)
    path = save_checkpoint(sim, tmp_path / "ck.h5", meta={"note": "hello"})
    info = read_checkpoint_info(path)
    assert info["format"] == "sdpd-checkpoint" and info["format_version"] == 2
    assert info["step"] == 3 and info["seed"] == 11 and info["sdpd_version"] == sdpd.__version__
    assert info["model"]["type"] == "isothermal_sdpd" and info["model"]["kT"] == 0.5
    assert info["integrator"] == {"type": "velocity_verlet", "dt": 0.01, "lam": 0.65}
    assert info["meta"] == {"note": "hello"}
    with h5py.File(path, "r") as f:
        kinds = []
        f.visititems(lambda name, obj: kinds.append(obj.dtype.kind)
                     if isinstance(obj, h5py.Dataset) else None)
        assert set(kinds) <= {"f", "i", "u", "S"}  # numbers and byte strings only: no objects
        assert "f" in f["simulation"] and "_vt" in f["simulation"] and "x_build" in f["engine"]
    assert not glob.glob(str(tmp_path / ".ck.h5.tmp-*"))  # the temporary file was renamed


def test_load_rejects_other_files_and_custom_eos_needs_the_model(tmp_path):
    (tmp_path / "x.h5").write_bytes(b"not hdf5")
    with pytest.raises(CheckpointError, match="cannot open"):
        load_checkpoint(tmp_path / "x.h5")
    with h5py.File(tmp_path / "y.h5", "w") as f:
        f.attrs["format"] = "something else"
    with pytest.raises(CheckpointError, match="not an sdpd checkpoint"):
        load_checkpoint(tmp_path / "y.h5")
    st = sdpd.fluid_state("sc", 7, spacing=1.0, rho0=1.0, kT=0.01, seed=3)

    def tait_like(rho):
        return 100.0 / 7.0 * (rho ** 7 - 1.0)

    model = sdpd.IsothermalSDPD(sdpd.LucyKernel(rc=3.0, dim=3), sdpd.CustomEOS(tait_like),
                                eta=1.0, kT=0.01)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(dt=0.01), seed=1).run(2)
    sdpd.io.save_checkpoint(sim, tmp_path / "c.h5")
    with pytest.raises(CheckpointError, match="CustomEOS"):
        load_checkpoint(tmp_path / "c.h5")
    again = load_checkpoint(tmp_path / "c.h5", model=model)
    assert again.step == 2 and np.array_equal(again.state.x, sim.state.x)


def test_reopened_writers_drop_entries_past_the_checkpoint_and_append(tmp_path):
    def attach(sim, d, mode="w"):
        sim.writers += [GSDWriter(d / "t.gsd", period=4, mode=mode),
                        H5MDWriter(d / "t.h5", period=4, mode=mode),
                        VTKWriter(d / "p", period=8, mode=mode)]
        sim.loggers.append(ThermoLogger(d / "thermo.csv", period=2, mode=mode))
        return sim

    def close(sim):
        for op in sim.writers + sim.loggers:
            op.close()

    ref_dir, run_dir = tmp_path / "ref", tmp_path / "run"
    ref_dir.mkdir(), run_dir.mkdir()
    ref = attach(isothermal_sim(), ref_dir).run(24)
    close(ref)
    sim = attach(isothermal_sim(), run_dir).run(12)
    sdpd.io.save_checkpoint(sim, run_dir / "ck.h5")
    sim.run(6)  # the run goes on past the checkpoint, then "crashes"
    close(sim)
    resumed = load_checkpoint(run_dir / "ck.h5", reopen_operations=True)
    assert len(resumed.writers) == 3 and len(resumed.loggers) == 1
    resumed.run(12)
    close(resumed)
    assert_same_state(ref, resumed)
    assert (ref_dir / "thermo.csv").read_text() == (run_dir / "thermo.csv").read_text()
    with gsd.hoomd.open(ref_dir / "t.gsd") as a, gsd.hoomd.open(run_dir / "t.gsd") as b:
        assert [f.configuration.step for f in b] == list(range(0, 25, 4))
        assert np.array_equal(a[-1].particles.position, b[-1].particles.position)
    with h5py.File(ref_dir / "t.h5") as a, h5py.File(run_dir / "t.h5") as b:
        assert list(b["particles/all/position/step"][()]) == list(range(0, 25, 4))
        assert np.array_equal(a["particles/all/velocity/value"][()], b["particles/all/velocity/value"][()])
        assert np.array_equal(a["observables/kT/value"][()], b["observables/kT/value"][()])
    frames = sorted(os.path.basename(p) for p in glob.glob(str(run_dir / "p_*.vtu")))
    assert frames == [f"p_{s:09d}.vtu" for s in (0, 8, 16, 24)]


# ----------------------------------------------------------------------------- command line
def sdpd_cmd():
    return [sys.executable, "-m", "sdpd.cli"]


def test_cli_restart_continues_bit_identically_and_appends(tmp_path, capsys):
    (tmp_path / "case.toml").write_text(TINY)
    case = str(tmp_path / "case.toml")
    assert main(["run", case, "--out", str(tmp_path / "ref"), "-q"]) == 0
    assert main(["run", case, "--out", str(tmp_path / "run"), "--steps", "10", "-q"]) == 0
    ckpt = tmp_path / "run" / "checkpoint.h5"
    assert read_checkpoint_info(ckpt)["step"] == 10
    assert main(["run", "--restart", str(ckpt), "--steps", "20", "-q"]) == 0
    a, _ = read_state(tmp_path / "ref" / "final_state.npz")
    b, meta = read_state(tmp_path / "run" / "final_state.npz")
    assert meta["step"] == 20 and np.array_equal(a.x, b.x) and np.array_equal(a.v, b.v)
    assert (tmp_path / "ref" / "thermo.csv").read_text() == (tmp_path / "run" / "thermo.csv").read_text()
    with gsd.hoomd.open(tmp_path / "run" / "trajectory.gsd") as traj:
        assert [int(f.configuration.step) for f in traj] == [0, 5, 10, 15, 20]
    log = (tmp_path / "run" / "run.log").read_text()
    assert "restart from" in log and "resolved case" in log and "[model]" in log
    summary = json.loads((tmp_path / "run" / "run.json").read_text())
    assert summary["first_step"] == 10 and summary["last_step"] == 20
    capsys.readouterr()
    # changing the physics on a restart is refused with a sentence
    assert main(["run", "--restart", str(ckpt), "--dt", "0.005"]) == 2
    assert "cannot be combined" in capsys.readouterr().err


def _wait_for(pred, timeout=180):
    deadline = time.time() + timeout
    while time.time() < deadline:
        if pred():
            return True
        time.sleep(0.05)
    return False


def test_sigkill_during_a_checkpoint_write_keeps_the_previous_one(tmp_path):
    (tmp_path / "case.toml").write_text(TINY)
    env = dict(os.environ, SDPD_TEST_CHECKPOINT_STALL="2")  # the 2nd write stalls before its rename
    proc = subprocess.Popen(sdpd_cmd() + ["run", "case.toml", "--out", "out", "--steps", "100000",
                                          "--checkpoint-period", "4", "-q"],
                            cwd=tmp_path, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    out = tmp_path / "out"
    try:
        # the first checkpoint is complete and the second one is being written
        assert _wait_for(lambda: (out / "checkpoint.h5").exists()
                         and glob.glob(str(out / ".checkpoint.h5.tmp-*"))), "no checkpoint write seen"
    finally:
        proc.kill()
        proc.communicate(timeout=60)
    assert proc.returncode == -signal.SIGKILL
    assert read_checkpoint_info(out / "checkpoint.h5")["step"] == 4  # the previous, complete one
    assert main(["run", "--restart", str(out / "checkpoint.h5"), "--steps", "12", "-q"]) == 0
    assert not glob.glob(str(out / ".checkpoint.h5.tmp-*"))  # the stale temporary is cleaned up
    assert main(["run", str(tmp_path / "case.toml"), "--out", str(tmp_path / "ref"), "--steps", "12",
                 "-q"]) == 0
    a, _ = read_state(tmp_path / "ref" / "final_state.npz")
    b, meta = read_state(out / "final_state.npz")
    assert meta["step"] == 12 and np.array_equal(a.x, b.x) and np.array_equal(a.v, b.v)
    with open(out / "thermo.csv", newline="") as f:
        steps = [int(r["step"]) for r in csv.DictReader(f)]
    assert steps == [0, 5, 10]  # rows past the checkpoint were dropped, none repeated


def test_sigterm_writes_a_checkpoint_at_the_current_step(tmp_path):
    (tmp_path / "case.toml").write_text(TINY)
    proc = subprocess.Popen(sdpd_cmd() + ["run", "case.toml", "--out", "out", "--steps", "100000"],
                            cwd=tmp_path, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    thermo = tmp_path / "out" / "thermo.csv"
    assert _wait_for(lambda: thermo.exists() and len(thermo.read_text().splitlines()) > 3)
    proc.send_signal(signal.SIGTERM)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 143, stderr
    assert "Traceback" not in stderr and "SIGTERM" in stderr
    summary = json.loads((tmp_path / "out" / "run.json").read_text())
    assert summary["status"] == "interrupted" and summary["signal"] == "SIGTERM"
    info = read_checkpoint_info(tmp_path / "out" / "checkpoint.h5")
    assert info["step"] == summary["last_step"] > 0
    assert "checkpoint at step" in (tmp_path / "out" / "run.log").read_text()
