"""Slab profiles with block-average errors (sdpd.io.profiles)."""
import numpy as np
import pytest

import sdpd
from sdpd.io.profiles import ProfileLogger, read_profile_csv


class _FakeSim:
    def __init__(self, state, step):
        self.state, self.step = state, step


def test_profile_of_a_known_field(tmp_path):
    """Velocities u_x = y plus a known random spread: mean, kT and density per slab."""
    st = sdpd.fluid_state("square", [10, 40], 0.5, 2.0)
    rng = np.random.default_rng(1)
    prof = ProfileLogger(axis=1, bins=4, period=1, pair_stress=False)  # a state only, no engine
    sig = 0.1
    for step in range(200):
        st.v[:, 0] = 1.0 + rng.normal(0, sig, st.N)
        st.v[:, 1] = rng.normal(0, sig, st.N)
        prof.act(_FakeSim(st, step))
    r = prof.result(n_blocks=10)
    m = st.mass[0]
    assert np.allclose(r["rho"], 2.0)
    assert np.allclose(r["n"], st.N / 4)
    # each slab: 100 particles x 200 samples -> relative error of kT ~ sqrt(2/20000) = 1%
    assert np.all(np.abs(r["kT"] / (m * sig ** 2) - 1) < 5 * np.sqrt(1 / 20000.0) * 1.5)
    assert np.all(np.abs(r["vx"] - 1.0) < 5 * r["vx_err"] + 1e-12)
    assert np.all(r["vx_err"] > 0) and np.all(r["vx_err"] < 3 * sig / np.sqrt(20000) * 1.5)
    p = prof.write_csv(tmp_path / "p.csv")
    back = read_profile_csv(p)
    assert np.allclose(back["vx"], r["vx"]) and np.allclose(back["centre"], r["centre"])


def test_profile_validation():
    with pytest.raises(ValueError):
        ProfileLogger(axis=3)
    with pytest.raises(ValueError):
        ProfileLogger(bins=0)
    prof = ProfileLogger(period=1, pair_stress=False)
    st = sdpd.fluid_state("square", 8, 1.0, 1.0)
    prof.act(_FakeSim(st, 0))
    with pytest.raises(ValueError):
        prof.result(n_blocks=10)


def test_resolution_orders():
    from sdpd.analysis.resolution import observed_orders, resolution_study
    rep = resolution_study(lambda h: 1.0 + 3.0 * h ** 2, [0.1, 0.05, 0.025], reference=1.0)
    assert np.allclose(rep["orders"], 2.0, rtol=1e-2)
    rep = resolution_study(lambda h: np.array([1.0, 2.0]) + h ** 3, [0.2, 0.1, 0.05])
    assert rep["order"] == pytest.approx(3.0, rel=1e-9)
    assert np.allclose(rep["extrapolated"], [1.0, 2.0], atol=1e-12)
    with pytest.raises(ValueError):
        observed_orders([0.1], [0.1])
