"""Running a built-in case through the real command line, as a user does (``sdpd run NAME --out
DIR``), and reading what it leaves: shared by test_default_case.py and test_builtin_cases.py."""
import csv
import json
import os
import shutil
import subprocess
import sys

import numpy as np

from sdpd.analysis.measurements import block_average

#: the largest relative change of the mean pressure from the third to the fourth quarter of a
#: healthy built-in liquid (test_default_case.py explains the value); a pairing liquid exceeds it
PRESSURE_DRIFT = 0.03


def sdpd_cmd():
    exe = shutil.which("sdpd")
    return [exe] if exe else [sys.executable, "-m", "sdpd.cli"]


def run_builtin(name, out, extra=(), threads=1, timeout=1500):
    """``sdpd run NAME --out OUT [extra]``; returns (CompletedProcess, run.json as a dict).

    ``threads``: NUMBA_NUM_THREADS of the process (the case's ``threads = 0`` means every core
    numba sees; the suite runs two test processes on two cores, and results do not depend on
    the thread count, tests/test_reproducibility.py)."""
    env = dict(os.environ, NUMBA_NUM_THREADS=str(threads))
    p = subprocess.run(sdpd_cmd() + ["run", name, "--out", str(out)] + list(extra), capture_output=True,
                       text=True, timeout=timeout, env=env)
    summary = json.loads((out / "run.json").read_text()) if (out / "run.json").is_file() else {}
    return p, summary


def thermo_columns(out):
    with open(out / "thermo.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


#: blocks of a thermo series (the second half of the 3D liquid: 50 rows = 1,000 steps, so blocks
#: of t = 2, twice Delta^2/nu, the velocity relaxation time at the particle scale)
N_BLOCKS = 5
#: the tolerance in block errors: the two-sided 99.9% quantile of Student's t with N_BLOCKS - 1
#: degrees of freedom (8.61), since the error itself is estimated from N_BLOCKS block means; a
#: correct run fails a check 1 time in 1,000 (4 errors would fail it 1.6 times in 100)
T_QUANTILE = float(__import__("scipy.stats", fromlist=["t"]).t.ppf(0.9995, N_BLOCKS - 1))


def mean_and_error(values, n_blocks=N_BLOCKS):
    """Block mean and its standard error (sdpd.analysis.measurements.block_average)."""
    mean, err, _ = block_average(values, n_blocks)
    return mean, err


def quarter_means(series):
    """Block means and errors of the third and the fourth quarter of ``series``."""
    q = len(series) // 4
    return mean_and_error(series[2 * q: 3 * q]), mean_and_error(series[3 * q:])


def assert_no_drift(series, label, n_sigma=T_QUANTILE):
    """The third and the fourth quarter of ``series`` agree within n_sigma combined block errors."""
    (a, ea), (b, eb) = quarter_means(series)
    assert abs(a - b) < n_sigma * np.hypot(ea, eb), f"{label} drifts: {a:.5g} +- {ea:.2g} -> {b:.5g} +- {eb:.2g}"


def relative_drift(series):
    """(mean of the fourth quarter) / (mean of the third) - 1."""
    (a, _), (b, _) = quarter_means(series)
    return b / a - 1.0


def assert_temperature(cols, kT, label, n_sigma=T_QUANTILE):
    """Mean kT over the second half within n_sigma block errors of the input."""
    kt = cols["kT"][len(cols["kT"]) // 2:]
    mean, err = mean_and_error(kt)
    assert abs(mean - kT) < n_sigma * err, f"{label}: kT {mean:.6g} +- {err:.2g}, input {kT}"
    return mean, err


def assert_momentum_conserved(cols, scale, label):
    """Total momentum at round-off: below 1e-10 of sqrt(N m kT) (its thermal scale)."""
    p = np.sqrt(cols["px"] ** 2 + cols["py"] ** 2 + cols["pz"] ** 2)
    assert p.max() < 1e-10 * scale, f"{label}: |p| reaches {p.max():.3g}"
