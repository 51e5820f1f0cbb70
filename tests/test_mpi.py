"""Domain decomposition under MPI against the serial engine.

Each test launches ``tests/mpi_driver.py`` under ``mpiexec`` (two ranks, four for the
crossing check; oversubscription is fine, one numba thread per rank) and reads the JSON it
prints on rank 0.  The comparisons are exact: the parallel run sums every particle's pairs in
the serial order (docs/mpi.md), so forces, fields and trajectories are equal bit for bit, not
only within a tolerance.  Skipped where mpi4py or mpiexec is missing (``pip install '.[mpi]'``).
"""
import json
import os
import shutil
import subprocess
import sys

import pytest

pytest.importorskip("mpi4py")

DRIVER = os.path.join(os.path.dirname(__file__), "mpi_driver.py")


def _mpiexec():
    here = os.path.join(os.path.dirname(sys.executable), "mpiexec")
    exe = here if os.path.exists(here) else shutil.which("mpiexec")
    if exe is None:
        pytest.skip("no mpiexec on PATH")
    version = subprocess.run([exe, "--version"], capture_output=True, text=True).stdout
    extra = ["--oversubscribe"] if "Open MPI" in version or "OpenRTE" in version else []
    return [exe, *extra]


def run_driver(n, *args, timeout=600, expect_ok=True):
    env = dict(os.environ, NUMBA_NUM_THREADS="1", OMP_NUM_THREADS="1")
    cmd = [*_mpiexec(), "-n", str(n), sys.executable, DRIVER, *args]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
    if expect_ok and p.returncode != 0:
        raise AssertionError(f"{' '.join(cmd)} failed ({p.returncode}):\n{p.stdout[-3000:]}\n{p.stderr[-3000:]}")
    results = [json.loads(line[len("RESULT "):]) for line in p.stdout.splitlines() if line.startswith("RESULT ")]
    return p, results


def assert_equal_everywhere(diff, label):
    unequal = {k: diff[k[: -len(":equal")]] for k, v in diff.items() if k.endswith(":equal") and not v}
    assert not unequal, f"{label}: differs from the serial run (max relative difference) {unequal}"
    assert any(k.endswith(":equal") for k in diff), f"{label}: nothing compared"


def test_every_model_equals_serial_bit_for_bit():
    """Forces and fields at the first evaluation and the state after 200 noisy steps (with
    list rebuilds and migrations), for isothermal SDPD (2D/3D, three kernels, list and cell walk,
    a body force), both thermal forms, DPD with three types, many-body DPD, DPDE, central-force
    and spin SDPD (the spins travel with the particles), chains with bonds and angles across the
    domain faces, steady Lees-Edwards shear in 2D and oscillatory shear in 3D, a disc obstacle
    moving through the fluid (a curved wall whose geometry changes with time); the boundaries'
    event counts (crossings of the sheared boundary, reflections at the disc: each rank counts its
    own particles) summed over the ranks equal the serial ones, and thermo() (energies, pressures
    by category) equals the serial one."""
    _, results = run_driver(2, "trajectory", "200")
    assert len(results) == 15, results
    counted = 0
    for r in results:
        par, ser = r["event_counts"]
        assert par == ser, f"{r['case']}: boundary event counts {par} vs serial {ser}"
        counted += sum(v for c in ser for v in c.values()) > 0
        assert not r["thermo_unequal"], f"{r['case']}: thermo() differs from the serial one in {r['thermo_unequal']}"
        assert_equal_everywhere(r["first"], f"{r['case']} first step")
        assert_equal_everywhere(r["last"], f"{r['case']} after 200 steps")
        assert r["builds"] >= 2, f"{r['case']}: no rebuild in 200 steps, migration untested"
    assert counted == 3, "the sheared and curved-wall cases must have crossings and reflections to compare"


@pytest.mark.parametrize("case", ["thermal3d_energy_review_noise", "shear2d_lees_edwards"])
def test_two_rank_checkpoint_restarts_on_one_and_two_ranks(tmp_path, case):
    """Thermal SDPD (energy form), and Lees-Edwards shear (the checkpoint keeps the image offset
    of the last list build): a checkpoint written at step 100 by two ranks, continued for 100
    steps by the serial Simulation and by two ranks, equals the uninterrupted run."""
    _, (r,) = run_driver(2, "restart", str(tmp_path), case)
    if r["sheared_crossings"] is not None:
        assert len(set(r["sheared_crossings"])) == 1, f"crossing counts (serial, restarted on 1, on 2): {r}"
    assert_equal_everywhere(r["restart_1"], "restarted on 1 rank")
    assert_equal_everywhere(r["restart_r"], "restarted on 2 ranks")
    assert_equal_everywhere(r["serial"], "uninterrupted 2-rank run against serial")


def test_particles_crossing_faces_and_edges_keep_their_data():
    """Four ranks on a 2 x 2 x 1 grid; a cellular flow carries particles across every face and
    diagonally through the edges.  Ids, masses, types and a per-particle vector field survive
    the migrations, and the run equals the serial one."""
    _, (r,) = run_driver(4, "crossing")
    assert r["ids_ok"] and r["mass_ok"] and r["type_ok"] and r["tag_ok"], r
    assert min(r["crossings"].values()) >= 1, r["crossings"]
    assert r["migrations"] >= 5, r
    assert_equal_everywhere(r["serial"], "crossing run")


def test_failure_in_one_rank_stops_all_with_its_message(tmp_path):
    """An exception raised on rank 1 at step 30 stops every rank (non-zero exit, no hang), the
    message names the rank and the step, and the checkpoint written at step 20 still loads."""
    import sdpd
    p, results = run_driver(2, "fault", str(tmp_path), timeout=300, expect_ok=False)
    assert p.returncode != 0
    assert not results, "the run went on after the failure"
    assert "rank 1 of 2 failed at step 30" in p.stderr and "injected failure" in p.stderr, p.stderr[-2000:]
    sim = sdpd.load_checkpoint(str(tmp_path / "fault.h5"))
    assert sim.step == 20


def test_guard_trips_on_every_rank_with_the_serial_message(tmp_path):
    """A particle kicked to 1.5 spacings per step: on two ranks the speed guard raises the
    serial GuardError (same step, quantity, ids and cause) on every rank, without MPI_Abort,
    and rank 0 writes the whole system's last frame, equal to the serial one."""
    _, (r,) = run_driver(2, "guard", str(tmp_path))
    assert r["serial"] is not None and r["serial"].startswith("step 1: speed"), r
    assert r["parallel"] == r["serial"] and r["every_rank_raised"] and r["frame_equal"] and r["step"] == 1, r


def test_features_not_decomposed_are_refused_before_the_run():
    """The viscoelastic model and forces other than body forces raise SimulationError when the
    ParallelSimulation is built, naming the feature (on a one-rank communicator)."""
    from mpi4py import MPI
    import sdpd
    from sdpd.forces.langevin import LangevinForce
    from sdpd.parallel import ParallelSimulation
    st = sdpd.fluid_state("sc", 6, spacing=1.0, rho0=1.0, kT=0.01, seed=1)
    kern, eos = sdpd.LucyKernel(rc=2.0, dim=3), sdpd.TaitEOS(rho0=1.0, c0=10.0)
    visco = sdpd.OldroydBSDPD(kern, eos, eta_s=1.0, kT=0.01, relaxation_time=1.0, eta_p=1.0)
    with pytest.raises(sdpd.SimulationError, match="OldroydBSDPD"):
        ParallelSimulation(st, visco, sdpd.VelocityVerlet(dt=0.01), comm=MPI.COMM_SELF)
    iso = sdpd.IsothermalSDPD(kern, eos, eta=1.0, kT=0.01)
    with pytest.raises(sdpd.SimulationError, match="LangevinForce"):
        ParallelSimulation(st, iso, sdpd.VelocityVerlet(dt=0.01), forces=[LangevinForce(1.0, 0.01)],
                           comm=MPI.COMM_SELF)


def _sdpd_cmd():
    exe = shutil.which("sdpd")
    return [exe] if exe else [sys.executable, "-m", "sdpd.cli"]


def _cli(args, n=1, timeout=300):
    env = dict(os.environ, NUMBA_NUM_THREADS="1", OMP_NUM_THREADS="1")
    cmd = ([*_mpiexec(), "-n", str(n)] if n > 1 else []) + _sdpd_cmd() + args
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
    assert p.returncode == 0, f"{' '.join(cmd)}:\n{p.stdout[-2000:]}\n{p.stderr[-2000:]}"
    return p


def test_cli_under_mpiexec_writes_the_serial_files(tmp_path):
    """`mpiexec -n 2 sdpd run` of the default case writes thermo.csv, trajectory.gsd and the final
    state byte for byte as `sdpd run` does; its checkpoint continued on 1 rank gives the files of
    the serial run continued from its own checkpoint (2 ranks on 2: the restart check above)."""
    import numpy as np
    args = ["run", "--steps", "30", "--set", "output.thermo_period=10", "--set", "output.trajectory_period=15",
            "--no-progress"]
    serial, par = tmp_path / "serial", tmp_path / "mpi"
    _cli(args + ["--out", str(serial)])
    p = _cli(args + ["--out", str(par)], n=2)
    assert p.stdout.count("completed: 30 steps") == 1, p.stdout  # rank 0 alone prints
    for name in ("thermo.csv", "trajectory.gsd"):
        assert (serial / name).read_bytes() == (par / name).read_bytes(), name
    a, b = np.load(serial / "final_state.npz"), np.load(par / "final_state.npz")
    assert all(np.array_equal(a[k], b[k]) for k in a.files)
    run = json.loads((par / "run.json").read_text())
    assert run["status"] == "completed" and run["mpi_ranks"] == 2 and run["grid"] == [2, 1, 1]
    _cli(["run", "--restart", str(serial / "checkpoint.h5"), "--steps", "45", "--no-progress"])
    _cli(["run", "--restart", str(par / "checkpoint.h5"), "--steps", "45", "--no-progress"])
    for folder in (par,):
        assert (serial / "thermo.csv").read_bytes() == (folder / "thermo.csv").read_bytes(), folder
        a, b = np.load(serial / "final_state.npz"), np.load(folder / "final_state.npz")
        assert all(np.array_equal(a[k], b[k]) for k in a.files), folder


def test_cli_unstable_run_under_mpiexec_stops_as_the_serial_one(tmp_path):
    """The default case at dt = 0.2 (8.6 x the acoustic limit, the dt check off) blows up: on
    two ranks the guards stop it at the serial step with the serial message (printed once), exit
    status 1, run.json "unstable" with that error, and the same thermo.csv and last_frame.gsd."""
    env = dict(os.environ, NUMBA_NUM_THREADS="1", OMP_NUM_THREADS="1")
    args = ["run", "--steps", "100", "--set", "integrator.dt=0.2", "--set", "integrator.dt_policy=ignore",
            "--no-progress"]
    runs = {}
    for n, name in ((1, "serial"), (2, "mpi")):
        cmd = ([*_mpiexec(), "-n", str(n)] if n > 1 else []) + _sdpd_cmd() + args + ["--out", str(tmp_path / name)]
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=300, env=env)
        assert p.returncode == 1, (name, p.returncode, p.stderr[-2000:])
        assert p.stderr.count("sdpd: error:") == 1, p.stderr[-2000:]
        runs[name] = json.loads((tmp_path / name / "run.json").read_text())
    assert runs["mpi"]["status"] == runs["serial"]["status"] == "unstable"
    assert runs["mpi"]["error"] == runs["serial"]["error"], (runs["mpi"]["error"], runs["serial"]["error"])
    for f in ("thermo.csv", "last_frame.gsd"):
        assert (tmp_path / "serial" / f).read_bytes() == (tmp_path / "mpi" / f).read_bytes(), f


@pytest.mark.parametrize("case", [
    "shear2d",
    pytest.param("taylor_couette2d", marks=pytest.mark.slow),  # curved walls: the moving disc of the trajectory check
    pytest.param("polymer3d", marks=pytest.mark.slow),  # (the default case above has a sibling run)
    pytest.param("couette2d", marks=pytest.mark.slow),
    pytest.param("polymer_shear2d", marks=pytest.mark.slow)])
def test_builtin_cases_under_mpiexec_equal_serial(tmp_path, case):
    """Built-in cases that run decomposed (Lees-Edwards shear with its velocity profile; rotating
    coaxial cylinders with the radial profile, the wall forces and torques; a bonded
    chain with its chain log; a channel between planar walls, one of them moving, with the
    velocity profile and the wall loads; FENE chains under shear, bonds across the sheared
    boundary): 20 steps on 2 ranks write the data files of the serial run byte for byte."""
    serial, par = tmp_path / "serial", tmp_path / "mpi"
    args = ["run", case, "--steps", "20", "--set", "output.thermo_period=10", "--no-progress"]
    _cli(args + ["--out", str(serial)])
    _cli(args + ["--out", str(par)], n=2)
    names = [n for n in ("thermo.csv", "trajectory.gsd", "final_state.npz", "chains.csv", "profile.csv",
                         "wall_forces.csv", "wall_torques.csv", "radial_profile.csv") if (serial / n).exists()]
    assert "thermo.csv" in names
    for name in names:
        assert (par / name).exists(), f"{case}: {name} not written under MPI"
        assert (serial / name).read_bytes() == (par / name).read_bytes(), f"{case}: {name} differs"


@pytest.mark.parametrize("case", ["sedimentation3d"])
def test_cli_refuses_rigid_bodies_under_mpiexec(tmp_path, case):
    """A case with rigid bodies stops before its first step on 2 ranks with a message saying it
    does not run under MPI yet (and leaves no run behind)."""
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    out = tmp_path / "o"
    cmd = [*_mpiexec(), "-n", "2"] + _sdpd_cmd() + ["run", case, "--steps", "5", "--out", str(out)]
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=120, env=env)
    assert p.returncode == 2, (p.returncode, p.stderr[-2000:])  # a user error, as in docs/cli.md
    assert "run under MPI yet" in p.stderr, p.stderr[-2000:]
    assert not (out / "run.json").exists()
