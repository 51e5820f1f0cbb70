"""Writes that fail, through the real command line: a folder that cannot be written is refused
before the first step (exit 2); a disk that fills during a run stops it with one line naming the
file and the cause (exit 1), run.json says "failed", the last good checkpoint stays valid and
no temporary file is left; a full disk under the H5MD writer never crashes the interpreter.

A full disk is simulated with the process's file-size limit (RLIMIT_FSIZE, with SIGXFSZ
ignored, so that a write past the limit fails with EFBIG as a write to a full disk fails with
ENOSPC): it works without root and without mounting a small file system.
"""
import json
import os
import resource
import shutil
import signal
import subprocess
import sys

import pytest

from sdpd.io import load_checkpoint


def _sdpd():
    exe = shutil.which("sdpd")
    return [exe] if exe else [sys.executable, "-m", "sdpd.cli"]


def _limited(limit):
    def setup():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))
    return setup


def _run(args, limit=None, prefix=None):
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    cmd = (prefix or _sdpd()) + list(args)
    return subprocess.run(cmd, capture_output=True, text=True, timeout=600, env=env,
                          preexec_fn=None if limit is None else _limited(limit))


def _errors(p):
    lines = [line for line in p.stderr.splitlines() if line.strip()]
    assert "Traceback" not in p.stderr, p.stderr[-3000:]
    return [line for line in lines if line.startswith("sdpd: error:")]


def _no_temporaries(folder):
    left = [n for n in os.listdir(folder) if ".tmp" in n or n.startswith(".sdpd-write-test")]
    assert not left, left


def test_unwritable_folder_is_refused_before_the_first_step(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    p = _run(["run", "smoke", "--out", str(out), "--steps", "5", "-q"], limit=0)
    assert p.returncode == 2, p.stderr[-2000:]
    errs = _errors(p)
    assert len(errs) == 1 and "cannot write in the output folder" in errs[0] and str(out) in errs[0]
    assert os.listdir(out) == []  # nothing written, nothing left


def test_restart_in_an_unwritable_folder_is_refused_before_the_first_step(tmp_path):
    out = tmp_path / "out"
    assert _run(["run", "smoke", "--out", str(out), "--steps", "4", "-q"]).returncode == 0
    before = {n: (out / n).read_bytes() for n in os.listdir(out)}
    p = _run(["run", "--restart", str(out / "checkpoint.h5"), "--steps", "8", "-q"], limit=0)
    assert p.returncode == 2, p.stderr[-2000:]
    errs = _errors(p)
    assert len(errs) == 1 and "cannot write" in errs[0], p.stderr
    assert {n: (out / n).read_bytes() for n in os.listdir(out)} == before


def test_full_disk_during_a_run_stops_it_cleanly(tmp_path):
    """smoke with a trajectory frame (41 kB) every step and a checkpoint (146 kB) every 3 steps,
    under a 400 kB file-size limit: trajectory.gsd reaches the limit at about step 9."""
    out = tmp_path / "out"
    p = _run(["run", "smoke", "--out", str(out), "--steps", "30", "-q", "--checkpoint-period", "3",
              "--set", "output.trajectory_period=1"], limit=400_000)
    assert p.returncode == 1, (p.returncode, p.stderr[-3000:])
    errs = _errors(p)
    assert len(errs) == 1, p.stderr
    assert "trajectory.gsd" in errs[0] and "File too large" in errs[0], errs
    summary = json.loads((out / "run.json").read_text())
    assert summary["status"] == "failed" and "trajectory.gsd" in summary["error"]
    assert 3 <= summary["last_step"] < 30
    _no_temporaries(out)
    sim = load_checkpoint(out / "checkpoint.h5")  # the last good checkpoint (checksums verified)
    assert sim.step % 3 == 0 and 3 <= sim.step <= summary["last_step"]
    assert not (out / "final_state.npz").exists()  # no final state of a failed run
    # the run continues from that checkpoint once there is room again
    p2 = _run(["run", "--restart", str(out / "checkpoint.h5"), "--steps", "12", "-q"])
    assert p2.returncode == 0, p2.stderr[-3000:]
    assert json.loads((out / "run.json").read_text())["status"] == "completed"


def test_full_disk_under_h5md_stops_cleanly(tmp_path):
    """The H5MD writer checks for room before each frame (160 kB here) and refuses before the
    HDF5 library sees a failed write: exit 1 with one line, trajectory.h5 readable."""
    import h5py
    out = tmp_path / "out"
    p = _run(["run", "smoke", "--out", str(out), "--steps", "30", "-q", "--set", "output.h5md_period=1",
              "--set", "output.trajectory_period=0"], limit=2_000_000)
    assert p.returncode == 1, (p.returncode, p.stderr[-3000:])
    errs = _errors(p)
    assert len(errs) == 1 and "trajectory.h5" in errs[0], p.stderr
    with h5py.File(out / "trajectory.h5", "r") as f:
        steps = f["particles/all/position/step"][()]
    assert 1 <= len(steps) < 31 and list(steps) == list(range(len(steps)))
    _no_temporaries(out)


def test_failed_hdf5_write_does_not_crash_the_interpreter(tmp_path):
    """Without the room check (disabled here), the HDF5 library's write fails: the process ends
    with exit 1 and the error line, not with a segmentation fault (exit 139)."""
    out = tmp_path / "out"
    script = ("import sys, sdpd.io.h5md as h; h.room_for = lambda *a: None; "
              "from sdpd.cli import main; sys.exit(main(sys.argv[1:]))")
    p = _run(["run", "smoke", "--out", str(out), "--steps", "30", "-q", "--set", "output.h5md_period=1",
              "--set", "output.trajectory_period=0"], limit=2_000_000,
             prefix=[sys.executable, "-c", script])
    assert p.returncode == 1, (p.returncode, p.stderr[-3000:])
    # (the HDF5 library prints its own complaints about the objects of the failed file)
    errs = [line for line in p.stderr.splitlines() if line.startswith("sdpd: error:")]
    assert len(errs) == 1 and "trajectory.h5" in errs[0], p.stderr[-3000:]
    assert json.loads((out / "run.json").read_text())["status"] == "failed"


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes through permission bits")
def test_read_only_folder_is_refused(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    out.chmod(0o500)
    try:
        p = _run(["run", "smoke", "--out", str(out), "--steps", "5", "-q"])
        assert p.returncode == 2 and len(_errors(p)) == 1
    finally:
        out.chmod(0o700)
