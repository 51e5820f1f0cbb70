"""Equilibrium of non-isothermal SDPD with small particles (docs/thermal.md).

Ideal-gas particles with C = 5 k_B (N_m = 2 molecules of c_v = 5/2), 2D, 10 x 10 particles,
moving (not a frozen lattice), energy form with noise and heat conduction, dt = 0.01.  The
invariant measures of docs/thermal.md predict, for constant C = K k_B (K = 5):

* Convention ER (``kB_measure="ER"``, default):  <T_i> = T_kin  and  T_kin <1/T_i> = K/(K-1) = 1.25
* Convention E  (``kB_measure="energy"``):       T_kin <1/T_i> = 1  and  <T_i> = (1 + 1/K) T_kin = 1.2
* Without the k_B terms neither holds (docs/architecture.md item 7: 1.07 and 1.15 on a frozen lattice).

Estimators: T_kin = sum m v^2 / (D (N-1)) (kinetic); T_i = dU/dS of each particle (entropic),
averaged as <T_i> (mean) and 1/<1/T_i> (harmonic).

Tolerance: the issue asks for 1%.  The error of each ratio of time averages is the block
average (20 blocks of 1e4 steps = 100 time units, >> the T_kin correlation time ~0.5) of its
linearised series (numerator and denominator fluctuations together, correlations included):
~0.3% (measured).  The test asserts the 1% band and that it is at least 2.5 such errors wide,
so that it has power.

Each run goes to its own process (one core each).  The default suite runs 40,000 steps per
convention and asserts each identity within 4 of its errors (4 errors < 3%); the slow set runs
200,000 steps and asserts the issue's 1% band.
"""
import json
import os
import subprocess
import sys

import pytest

WORKER = os.path.join(os.path.dirname(__file__), "_thermal_worker.py")
K = 5.0


def _launch(measure, corrections, dt, steps, seed, variant=("energy", 2, "vector")):
    """One worker run; ``variant``: (form, dimension, noise)."""
    env = dict(os.environ, NUMBA_NUM_THREADS="1")
    return subprocess.Popen([sys.executable, WORKER, measure, "1" if corrections else "0", str(dt),
                             str(steps), str(seed), *map(str, variant)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=env)


def _result(p):
    out, err = p.communicate(timeout=1500)
    assert p.returncode == 0, err[-3000:]
    return json.loads(out.strip().splitlines()[-1])


def _launch_all(steps):
    procs = {"ER": _launch("ER", True, 0.01, steps, 4), "energy": _launch("energy", True, 0.01, steps, 4)}
    res = {k: _result(p) for k, p in procs.items()}
    for k, r in res.items():
        q = _ratios(r)
        print(f"{k} ({steps} steps): <T_i>/T_kin = {q['mean_over_kin'][0]:.4f} +- {q['mean_over_kin'][1]:.4f}, "
              f"T_kin <1/T_i> = {q['kin_times_inv'][0]:.4f} +- {q['kin_times_inv'][1]:.4f}")
    return res


@pytest.fixture(scope="module")
def short_runs():
    """Default suite: 40,000 steps each (the three runs at once, ~1 minute on 2 cores).  Without
    k_B terms the deviation is ~10%, so 20,000 steps resolve it."""
    none = _launch("ER", False, 0.01, 20_000, 4)
    res = _launch_all(40_000)
    res["none"] = _result(none)
    return res


@pytest.fixture(scope="module")
def long_runs():
    """The issue's 1% band: 200,000 steps each (~4 minutes on 2 cores; slow set)."""
    return _launch_all(200_000)


def _ratios(r):
    tk, tm, ti = r["Tkin"], r["T_mean"], r["inv_T_mean"]
    return {"mean_over_kin": (tm / tk, r["err_mean_over_kin"]),
            "kin_times_inv": (tk * ti, r["err_kin_times_inv"])}


ER_IDENTITIES = (("mean_over_kin", 1.0), ("kin_times_inv", K / (K - 1.0)))
ENERGY_IDENTITIES = (("kin_times_inv", 1.0), ("mean_over_kin", 1.0 + 1.0 / K))


def _assert_within(q, identities, band):
    """Each identity holds within ``band`` (relative), the band at least 2.5 errors wide."""
    for name, pred in identities:
        val, err = q[name]
        assert 2.5 * err < band, (name, err)
        assert abs(val / pred - 1.0) < band, (name, val, pred, err)


def _assert_within_errors(q, identities):
    """Short runs: each identity within 4 standard errors, and 4 errors below 3%, so that the
    test still separates the identities from the ~7-15% deviation without the k_B terms."""
    for name, pred in identities:
        val, err = q[name]
        assert 4 * err < 0.03, (name, err)
        assert abs(val / pred - 1.0) < 4 * err, (name, val, pred, err)


def test_ER_convention_identities(short_runs):
    _assert_within_errors(_ratios(short_runs["ER"]), ER_IDENTITIES)
    assert short_runs["ER"]["energy_drift"] < 1e-10  # energy form: exact energy conservation with noise


def test_energy_convention_identities(short_runs):
    _assert_within_errors(_ratios(short_runs["energy"]), ENERGY_IDENTITIES)


@pytest.mark.slow
def test_both_conventions_within_one_percent(long_runs):
    _assert_within(_ratios(long_runs["ER"]), ER_IDENTITIES, 0.01)
    _assert_within(_ratios(long_runs["energy"]), ENERGY_IDENTITIES, 0.01)
    assert long_runs["ER"]["energy_drift"] < 1e-10


@pytest.mark.slow
@pytest.mark.parametrize("variant,steps", [(("entropy", 2, "vector"), 40_000), (("energy", 3, "vector"), 40_000),
                                           (("energy", 2, "review"), 80_000)],
                         ids=["entropy-2D", "energy-3D", "review-noise-2D"])
def test_identities_in_the_entropy_form_in_3d_and_with_the_review_noise(variant, steps):
    """The same identities, both conventions, for the entropy form (2D), in 3D (6^3 particles,
    rc = 2.4 Delta) and with the review's noise construction (2D): each within 4 of its standard
    errors, 4 errors below 3%.  40,000 steps each (~1 minute on 2 cores per variant); the review
    noise's T_kin <1/T_i> series decorrelates more slowly (error 0.8% at 40,000 steps), so it runs
    80,000."""
    procs = {k: _launch(k, True, 0.01, steps, 4, variant) for k in ("ER", "energy")}
    res = {k: _result(p) for k, p in procs.items()}
    for k, r in res.items():
        q = _ratios(r)
        print(f"{variant} {k}: <T_i>/T_kin = {q['mean_over_kin'][0]:.4f} +- {q['mean_over_kin'][1]:.4f}, "
              f"T_kin <1/T_i> = {q['kin_times_inv'][0]:.4f} +- {q['kin_times_inv'][1]:.4f}")
    _assert_within_errors(_ratios(res["ER"]), ER_IDENTITIES)
    _assert_within_errors(_ratios(res["energy"]), ENERGY_IDENTITIES)
    if variant[0] == "energy":
        assert res["ER"]["energy_drift"] < 1e-10


def test_without_kB_corrections_both_identities_fail(short_runs):
    q = _ratios(short_runs["none"])
    # ER identities
    assert abs(q["mean_over_kin"][0] - 1.0) > 0.03 + 4 * q["mean_over_kin"][1]
    assert abs(q["kin_times_inv"][0] / (K / (K - 1)) - 1.0) > 0.03 + 4 * q["kin_times_inv"][1]
    # energy-convention identities
    assert abs(q["kin_times_inv"][0] - 1.0) > 0.03 + 4 * q["kin_times_inv"][1]
    assert abs(q["mean_over_kin"][0] / (1 + 1 / K) - 1.0) > 0.03 + 4 * q["mean_over_kin"][1]
