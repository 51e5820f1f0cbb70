"""Every built-in case of `sdpd cases` (besides the two 3D liquids of test_default_case.py and
test_lammps_case.py) run to its end through the real command line, `sdpd run NAME --out DIR`,
with the case's own physical check.  All at full length: each takes seconds to a minute on one
core.

The flow cases are deterministic (kT = 0), so their checks are the documented profile errors
(docs/walls-and-flows.md, "Built-in flow cases") with a margin of about 2x; the liquids are
checked like the default case (test_default_case.py); the temperature step against the decay of
its Fourier modes.
"""
import math

import numpy as np
import pytest

from sdpd.config.cases import CASES
from sdpd.config import loads_case
from _cases_cli import assert_momentum_conserved, assert_temperature, run_builtin, thermo_columns

IN_OWN_FILES = ("liquid3d", "liquid3d_lammps")  # test_default_case.py, test_lammps_case.py


def _case(name):
    return loads_case(CASES[name])


def _run(name, tmp_path):
    out = tmp_path / name
    p, summary = run_builtin(name, out)
    assert p.returncode == 0, p.stderr[-3000:]
    assert summary["status"] == "completed"
    assert summary["steps"] == _case(name)["integrator"]["steps"]  # run to its end
    assert "warning" not in p.stderr, p.stderr[-2000:]  # no guard warning (no pairing)
    return out, summary


def check_liquid(name, tmp_path):
    out, summary = _run(name, tmp_path)
    case = _case(name)
    kT = case["model"]["kT"]
    cols = thermo_columns(out)
    assert_temperature(cols, kT, name)
    assert_momentum_conserved(cols, math.sqrt(summary["N"] * kT), name)
    assert summary["pairing"]["paired_fraction"] < 0.01


def check_thermal_step(name, tmp_path):
    """Energy form: total energy conserved to round-off (docs/thermal.md: < 1e-11 after 10^4
    steps); the hot-minus-cold difference of the half means of T_i decays as the Fourier
    series of the step, (8/pi^2) sum_odd n^-2 exp(-n^2 t/tau), tau = L^2/(4 pi^2 chi),
    chi = kappa/(rho c_v).  Tolerance 15% of the predicted difference: the statistical error of
    the half means (T_i fluctuates by sqrt(k_B/C) = 10% per particle; 2,304 particles per
    half) is 2.5% of it, the kernel's conduction error (decay rate 0.986 chi k^2 at k rc = 0.94,
    less here at k rc = 0.59) at most 2%."""
    out, summary = _run(name, tmp_path)
    case = _case(name)
    cols = thermo_columns(out)
    E = cols["energy"]
    assert np.abs(E - E[0]).max() < 1e-11 * abs(E[0])
    th = case["thermal"]
    prof = np.genfromtxt(out / "temperature_profile.csv", delimiter=",", names=True)
    L = case["system"]["n"][0] * case["system"]["spacing"]
    hot = prof["x"] < L / 2
    w = prof["count"]
    diff = (np.sum(prof["T"][hot] * w[hot]) / w[hot].sum() - np.sum(prof["T"][~hot] * w[~hot]) / w[~hot].sum())
    chi = th["kappa"] / (case["system"]["rho0"] * th["cv"])
    tau = L ** 2 / (4 * math.pi ** 2 * chi)
    t = case["integrator"]["steps"] * case["integrator"]["dt"]
    ratio = 8 / math.pi ** 2 * sum(math.exp(-n * n * t / tau) / n ** 2 for n in range(1, 40, 2))
    expected = ratio * (th["T_hot"] - th["T0"])
    assert diff == pytest.approx(expected, rel=0.15), (diff, expected)


def _flow(name, tmp_path, l2_max):
    out, summary = _run(name, tmp_path)
    assert summary["profile_l2"] < l2_max, summary["profile_l2"]
    return out, summary


def check_poiseuille(name, tmp_path):
    _flow(name, tmp_path, 0.01)  # documented 0.45%


def check_couette(name, tmp_path):
    out, summary = _flow(name, tmp_path, 0.01)  # documented 0.43%
    case = _case(name)
    eta, U, H = case["model"]["eta"], case["walls"]["velocity_hi"], case["system"]["n"][1]
    stress = -np.array(summary["wall_forces"]["hi"])[0] / case["system"]["n"][0]  # per wall length
    assert stress == pytest.approx(eta * U / H, rel=0.05), stress  # wall shear stress eta U/H


def check_reverse_poiseuille(name, tmp_path):
    _flow(name, tmp_path, 0.01)  # documented 0.54%


def check_shear(name, tmp_path):
    """Lees-Edwards shear from the steady profile: it stays (L2 < 1%), and -<Pyx>/shear rate over
    the second half is eta within 2% (documented 0.998 eta)."""
    out, summary = _flow(name, tmp_path, 0.01)
    case = _case(name)
    cols = thermo_columns(out)
    pyx = cols["Pyx"][len(cols["Pyx"]) // 2:]
    eta = -pyx.mean() / case["flow"]["shear_rate"]
    assert eta == pytest.approx(case["model"]["eta"], rel=0.02), eta


def check_taylor_couette(name, tmp_path):
    """u_theta within 4% (relative L2, 12 rings) of A r + B/r (documented 2.4%, a discretisation
    error at R1 = 8 Delta), the torque on the outer cylinder within 5% of 4 pi eta B (1.03)."""
    out, summary = _flow(name, tmp_path, 0.04)
    case = _case(name)
    inner, outer = case["walls"]["cylinder"]
    R1, R2, om1, eta = inner["radius"], outer["radius"], inner["angular_velocity"], case["model"]["eta"]
    B = om1 * R1 ** 2 * R2 ** 2 / (R2 ** 2 - R1 ** 2)
    assert summary["wall_torques"]["outer"] / (4 * math.pi * eta * B) == pytest.approx(1.0, abs=0.05)


CHECKS = {"liquid2d": check_liquid, "smoke": check_liquid, "thermal_step3d": check_thermal_step,
          "poiseuille2d": check_poiseuille, "couette2d": check_couette,
          "reverse_poiseuille2d": check_reverse_poiseuille, "shear2d": check_shear,
          "taylor_couette2d": check_taylor_couette}


def test_every_built_in_case_has_a_check():
    assert set(CHECKS) | set(IN_OWN_FILES) == set(CASES)


@pytest.mark.parametrize("name", sorted(CHECKS))
def test_built_in_case_runs_to_its_end_and_passes_its_check(name, tmp_path):
    CHECKS[name](name, tmp_path)
