"""Many-body DPD (Warren, PRE 68, 066702 (2003)) on the shared engine."""
import math

import numpy as np
import pytest

import sdpd
from sdpd.experiments.common import random_fluid_state
from sdpd.models import DPDParameters, ManyBodyDPD
from sdpd.models.mdpd import mdpd_density_norm
from _helpers import pair_geometry


def reference_forces(state, A, B, r_d, gamma, rc):
    """Brute force: rhobar_i = sum_{j != i} w_rho, F = A w_C e + B (rhobar_i + rhobar_j) w_d e
    - gamma w_C^2 (e.v) e."""
    v = state.v
    n = state.N
    norm = mdpd_density_norm(r_d, state.dim)
    rho = np.zeros(n)
    for i in range(n):
        _, r, _ = pair_geometry(state, i, r_d)
        rho[i] = (norm * (1 - r / r_d) ** 2).sum()
    f = np.zeros((n, 3))
    for i in range(n):
        m, r, e = pair_geometry(state, i, rc)
        wc = 1 - r / rc
        wd = np.clip(1 - r / r_d, 0, None)
        ev = (e * (v[i] - v[m])).sum(1)
        f[i] = ((A * wc + B * (rho[i] + rho[m]) * wd - gamma * wc * wc * ev)[:, None] * e).sum(0)
    return f, rho


def test_density_weight_is_normalised():
    """int w_rho d^D r = 1 with w_rho = N_D (1 - r/r_d)^2 (Warren 2003): 3D N = 15/(2 pi r_d^3)."""
    r_d = 0.75
    r = np.linspace(0, r_d, 200001)
    for dim, shell in ((3, 4 * math.pi * r ** 2), (2, 2 * math.pi * r)):
        w = mdpd_density_norm(r_d, dim) * (1 - r / r_d) ** 2
        assert abs(np.trapezoid(w * shell, r) - 1.0) < 1e-8
    assert mdpd_density_norm(r_d, 3) == pytest.approx(15 / (2 * math.pi * r_d ** 3))


def test_forces_and_density_match_brute_force():
    st = random_fluid_state((4.0, 4.0, 4.5), 6.0, 1.0, seed=2)
    model = ManyBodyDPD(A=-40.0, B=25.0, r_d=0.75, gamma=4.5, kT=0.0, rc=1.0)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(0.005), seed=1)
    f, rho = reference_forces(sim.state, -40.0, 25.0, 0.75, 4.5, 1.0)
    assert np.allclose(sim.density, rho, rtol=1e-12, atol=1e-12)
    assert np.allclose(sim.f, f, rtol=1e-9, atol=1e-9)
    assert np.abs(sim.f.sum(0)).max() < 1e-9


def test_validation():
    with pytest.raises(ValueError, match="r_d"):
        ManyBodyDPD(A=-40.0, B=25.0, r_d=1.2, gamma=4.5, rc=1.0)
    with pytest.raises(ValueError, match="B"):
        ManyBodyDPD(A=-40.0, B=-1.0, gamma=4.5)
    p = DPDParameters(("A", "B"), keys=("A", "gamma"))
    p[("A", "A")] = dict(A=-40.0, gamma=4.5)
    with pytest.raises(ValueError, match="missing"):
        ManyBodyDPD(p, B=25.0)


def test_liquid_slab_coexists_with_vapour():
    """Warren's liquid (A = -40, B = 25, r_d = 0.75, gamma = 4.5, k_B T = 1) in a periodic box
    (4.4 x 4.4 x 16) as a slab: the density profile along z has a liquid plateau (Warren: rho_l ~ 6)
    and a vapour plateau of vanishing density (the model's vapour is nearly empty).

    Start: a simple cubic slab at rho = 6 (thickness 6) in the middle; 1000 steps (dt = 0.005)
    to relax, then the profile (0.5-wide bins, relative to the slab's centre of mass found by a
    circular mean) is averaged over 10 snapshots, 40 steps apart.  Liquid plateau: the 6 bins
    within 1.5 of the centre, each within 10% of their mean (statistical scatter of one bin:
    ~sqrt(rho/(10 * 9.7 * corr)) ~ 0.3 = 5%); the mean in [5.5, 7]; vapour: the 10 bins farthest
    from the centre, mean < 0.05 rho_l.
    """
    n = (8, 8, 11)
    a = 6.0 ** (-1.0 / 3.0)
    g = np.stack(np.meshgrid(*[np.arange(k) for k in n], indexing="ij"), -1).reshape(-1, 3) * a + a / 2
    Lx, Lz = n[0] * a, 16.0
    g[:, 2] += 0.5 * (Lz - n[2] * a)
    N = g.shape[0]
    st = sdpd.State(sdpd.Box([Lx, Lx, Lz]), g, v=sdpd.maxwell_boltzmann(np.ones(N), 1.0, 3, 3))
    model = ManyBodyDPD(A=-40.0, B=25.0, r_d=0.75, gamma=4.5, kT=1.0, rc=1.0)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(0.005), seed=4)
    sim.run(1000)
    nb = 32
    edges = np.linspace(0.0, Lz, nb + 1)
    H = np.zeros(nb)
    for _ in range(10):
        sim.run(40)
        z = sim.state.x[:, 2]
        zc = (np.angle(np.exp(2j * np.pi * z / Lz).mean()) / (2 * np.pi) * Lz) % Lz
        H += np.histogram((z - zc + 0.5 * Lz) % Lz, edges)[0]
    prof = H / 10 / (Lx * Lx * Lz / nb)
    centre = 0.5 * (edges[1:] + edges[:-1]) - 0.5 * Lz
    liquid = prof[np.abs(centre) < 1.5]
    vapour = prof[np.argsort(-np.abs(centre))[:10]]
    rho_l = liquid.mean()
    print("profile", np.round(prof, 2), "rho_l", rho_l, "vapour", vapour.mean(), "T", sim.thermo()["kT"])
    assert 5.5 < rho_l < 7.0
    assert np.all(np.abs(liquid / rho_l - 1.0) < 0.10)
    assert vapour.mean() < 0.05 * rho_l
