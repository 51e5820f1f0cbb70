"""Pair random numbers (docs/model.md): symmetric in (i, j), mean 0, unit variance, uncorrelated
across steps, pairs, components, seeds and streams; for both distributions.

Tolerances are standard errors of the estimators for n independent draws:
  mean:            SE = 1/sqrt(n)
  variance:        SE = sqrt((mu4 - 1)/n), mu4 = 9/5 (uniform), 3 (Gaussian)
  correlation:     SE = 1/sqrt(n) (product of independent unit-variance numbers has variance 1)
and the bound is 5 SE (two-sided probability 6e-7 per check for a correct generator); the seeds are
fixed, so the outcome is deterministic.
"""
import math

import numpy as np
import pytest
from scipy import stats

from sdpd.physics.noise import NOISE_DISTRIBUTIONS, normal3, pair_key, pair_sign, sample_pair_numbers

DISTS = sorted(NOISE_DISTRIBUTIONS)
MU4 = {"uniform": 9.0 / 5.0, "gaussian": 3.0}
K = 5.0


def _pairs(n, seed=0, max_id=10 ** 6):
    rng = np.random.default_rng(seed)
    i = rng.integers(0, max_id, n)
    j = rng.integers(0, max_id, n)
    j = np.where(j == i, j + 1, j)
    return i.astype(np.int64), j.astype(np.int64)


def _draw(dist, seed=1, step=0, n=60000, stream=0, pair_seed=0):
    i, j = _pairs(n, pair_seed)
    return sample_pair_numbers(seed, step, i, j, stream, NOISE_DISTRIBUTIONS[dist])


@pytest.mark.parametrize("dist", DISTS)
def test_symmetric_in_pair_order(dist):
    i, j = _pairs(5000)
    a = sample_pair_numbers(7, 3, i, j, 0, NOISE_DISTRIBUTIONS[dist])
    b = sample_pair_numbers(7, 3, j, i, 0, NOISE_DISTRIBUTIONS[dist])
    assert np.array_equal(a, b)
    for k in range(20):
        assert pair_key(7, 3, int(i[k]), int(j[k]), 0) == pair_key(7, 3, int(j[k]), int(i[k]), 0)
    # the vector construction's sign: +1 for the lower id, -1 for the other (antisymmetric xi)
    assert pair_sign(3, 8) == 1.0 and pair_sign(8, 3) == -1.0


@pytest.mark.parametrize("dist", DISTS)
def test_sample_is_normal3_of_pair_key(dist):
    i, j = _pairs(50)
    a = sample_pair_numbers(11, 42, i, j, 2, NOISE_DISTRIBUTIONS[dist])
    for k in range(50):
        key = np.uint64(pair_key(11, 42, int(i[k]), int(j[k]), 2))
        assert np.array_equal(a[k], np.array(normal3(key, NOISE_DISTRIBUTIONS[dist])))


@pytest.mark.parametrize("dist", DISTS)
def test_moments(dist):
    x = _draw(dist)
    n = x.shape[0]
    assert np.all(np.isfinite(x))
    for c in range(3):
        assert abs(x[:, c].mean()) < K / math.sqrt(n)
        assert abs(x[:, c].var() - 1.0) < K * math.sqrt((MU4[dist] - 1.0) / n)
        # fourth moment identifies the distribution (uniform 1.8, Gaussian 3); its SE from mu8
        mu8 = {"uniform": 81.0 / 9.0, "gaussian": 105.0}[dist]
        assert abs(np.mean(x[:, c] ** 4) - MU4[dist]) < K * math.sqrt((mu8 - MU4[dist] ** 2) / n)
    if dist == "uniform":  # sqrt(3)(2u - 1) lies in [-sqrt 3, sqrt 3]
        assert np.abs(x).max() <= math.sqrt(3.0)


@pytest.mark.parametrize("dist", DISTS)
def test_distribution_shape(dist):
    """Kolmogorov-Smirnov against the nominal law, per component.  The threshold p > 1e-6 matches
    the 5-SE convention above (false alarm ~1e-6 per check); with n = 2e5 it still detects a CDF
    deviation of 0.006.  (Over 300 seeds at n = 2e4 the p-values were uniform on [0, 1], KS p = 0.44
    for uniform, 0.25 for Gaussian numbers, so small p-values are chance, not bias.)"""
    x = _draw(dist, n=200000)
    cdf = stats.norm.cdf if dist == "gaussian" else stats.uniform(loc=-math.sqrt(3), scale=2 * math.sqrt(3)).cdf
    for c in range(3):
        assert stats.kstest(x[:, c], cdf).pvalue > 1e-6


def _corr_ok(a, b):
    n = a.shape[0]
    return abs(np.mean(a * b)) < K / math.sqrt(n)


@pytest.mark.parametrize("dist", DISTS)
def test_uncorrelated_components(dist):
    x = _draw(dist)
    sq = (x ** 2 - 1.0) / math.sqrt(MU4[dist] - 1.0)  # standardised squares: dependence beyond correlation
    for c1, c2 in ((0, 1), (0, 2), (1, 2)):
        assert _corr_ok(x[:, c1], x[:, c2])
        assert _corr_ok(sq[:, c1], sq[:, c2])


@pytest.mark.parametrize("dist", DISTS)
def test_subkey_triples_are_independent(dist):
    """More than three numbers per pair (the 3D matrix construction (A) draws six) come from
    normal3(key) and normal3(subkey(key, n)).  All cross-correlations vanish and no number of one
    triple repeats a number of another (a Gaussian triple hashes key and key ^ GOLD internally)."""
    from sdpd.physics.noise import subkey
    i, j = _pairs(30000)
    d = NOISE_DISTRIBUTIONS[dist]
    t = np.empty((3, len(i), 3))
    for k in range(len(i)):
        key = np.uint64(pair_key(1, 0, int(i[k]), int(j[k]), 0))
        t[0, k] = normal3(key, d)
        t[1, k] = normal3(np.uint64(subkey(key, 1)), d)
        t[2, k] = normal3(np.uint64(subkey(key, 2)), d)
    for p, q in ((0, 1), (0, 2), (1, 2)):
        for c1 in range(3):
            for c2 in range(3):
                assert not np.array_equal(t[p, :, c1], t[q, :, c2]), (p, q, c1, c2)
                assert _corr_ok(t[p, :, c1], t[q, :, c2]), (p, q, c1, c2)
    for p in (1, 2):
        for c in range(3):
            assert abs(t[p, :, c].mean()) < K / math.sqrt(len(i))
            assert abs(t[p, :, c].var() - 1) < K * math.sqrt((MU4[dist] - 1) / len(i))


@pytest.mark.parametrize("dist", DISTS)
def test_uncorrelated_across_steps_seeds_streams(dist):
    base = _draw(dist, seed=1, step=100)
    others = {
        "next step": _draw(dist, seed=1, step=101),
        "step + 2^32": _draw(dist, seed=1, step=100 + 2 ** 32),
        "other seed": _draw(dist, seed=2, step=100),
        "other stream": _draw(dist, seed=1, step=100, stream=1),
    }
    for name, o in others.items():
        assert not np.array_equal(o, base), name
        for c1 in range(3):
            for c2 in range(3):
                assert _corr_ok(base[:, c1], o[:, c2]), (name, c1, c2)


@pytest.mark.parametrize("dist", DISTS)
def test_uncorrelated_across_pairs(dist):
    """Pairs sharing a particle, and neighbouring id pairs, draw independent numbers."""
    n = 60000
    i = np.arange(n, dtype=np.int64)
    d = NOISE_DISTRIBUTIONS[dist]
    x_ij = sample_pair_numbers(5, 9, i, i + 1, 0, d)        # (k, k+1)
    x_ik = sample_pair_numbers(5, 9, i, i + 2, 0, d)        # (k, k+2): shares particle k
    x_jk = sample_pair_numbers(5, 9, i + 1, i + 2, 0, d)    # (k+1, k+2) = next row's (k, k+1)
    assert np.array_equal(x_jk[:-1], x_ij[1:])
    for o in (x_ik, x_ij[1:], x_ij[::-1]):
        m = min(len(o), n)
        for c in range(3):
            assert _corr_ok(x_ij[:m, c], o[:m, c])
    # low-id structure: mean and variance over consecutive small ids are still right
    for c in range(3):
        assert abs(x_ij[:, c].mean()) < K / math.sqrt(n)
        assert abs(x_ij[:, c].var() - 1) < K * math.sqrt((MU4[dist] - 1) / n)


@pytest.mark.parametrize("dist", DISTS)
def test_serial_correlation_along_steps(dist):
    """One pair followed over many steps: a white sequence (lag-1 and lag-2 autocorrelation ~ 0)."""
    steps = 40000
    d = NOISE_DISTRIBUTIONS[dist]
    x = np.array([normal3(np.uint64(pair_key(3, s, 10, 20, 0)), d)[0] for s in range(steps)])
    assert abs(x.mean()) < K / math.sqrt(steps)
    assert abs(x.var() - 1) < K * math.sqrt((MU4[dist] - 1) / steps)
    for lag in (1, 2, 7):
        assert abs(np.mean(x[lag:] * x[:-lag])) < K / math.sqrt(steps - lag)
