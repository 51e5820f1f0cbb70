"""Lees-Edwards sheared periodic boundaries (docs/walls-and-flows.md)."""
import importlib.util
import os
import subprocess
import sys

import numba
import numpy as np
import pytest

import sdpd
from sdpd.engine import PairEngine
from sdpd.boundaries.lees_edwards import LeesEdwards, LeesEdwardsNeighborList, shear_stress, shear_velocities


def _model(D, rc=3.0, kT=0.0, eta=1.0):
    return sdpd.IsothermalSDPD(sdpd.LucyKernel(rc, D), sdpd.TaitEOS(1.0, 10.0, 7.0), eta, kT)


def _le_pairs_brute(box, x, shift, r):
    """All pairs with Lees-Edwards minimum-image distance < r (O(N^2))."""
    n = x.shape[0]
    ii, jj = np.triu_indices(n, 1)
    d = x[ii] - x[jj]
    sy = np.rint(d[:, 1] / box.L[1])
    d[:, 1] -= sy * box.L[1]
    d[:, 0] -= sy * shift
    d[:, 0] -= box.L[0] * np.rint(d[:, 0] / box.L[0])
    if box.dim == 3:
        d[:, 2] -= box.L[2] * np.rint(d[:, 2] / box.L[2])
    m = (d * d).sum(1) < r * r
    return set(zip(ii[m].tolist(), jj[m].tolist()))


@pytest.mark.parametrize("D,shift", [(2, 0.0), (2, 3.7), (2, -5.2), (3, 2.3)])
def test_neighbor_list_matches_brute_force(D, shift):
    rng = np.random.default_rng(4)
    L = [11.0, 10.0] if D == 2 else [10.0, 10.5, 9.6]
    box = sdpd.Box(L)
    n = 300 if D == 2 else 600
    x = np.zeros((n, 3))
    x[:, :D] = rng.random((n, D)) * box.L[:D]
    le = LeesEdwards(1.0)
    le.set_time(shift / (1.0 * box.L[1]))
    assert np.isclose(le.offset(box), shift)
    nl = LeesEdwardsNeighborList(3.0, 0.15, le)
    perm = nl.sort_permutation(box, x)
    xs = x[perm]
    nl.build(box, xs)
    i, j = nl.pairs()
    got = set(zip(np.minimum(i, j).tolist(), np.maximum(i, j).tolist()))
    assert len(got) == i.size  # each pair once
    assert got == _le_pairs_brute(box, xs, shift, nl.r_list)


@pytest.mark.parametrize("D,shift", [(2, 4.1), (3, -2.9)])
def test_neighbor_list_slab_colouring_is_race_free(D, shift):
    """Several y slabs: the list is still exact, and every pair stored in a row of slab s has its
    partner in slab s or s + 1 (mod n_slab), so the even slabs, then the odd ones, can run
    concurrently without two threads writing to one particle."""
    rng = np.random.default_rng(7)
    L = [10.0, 26.0] if D == 2 else [10.0, 14.0, 7.0]
    box = sdpd.Box(L)
    n = 700 if D == 2 else 900
    x = np.zeros((n, 3))
    x[:, :D] = rng.random((n, D)) * box.L[:D]
    le = LeesEdwards(1.0)
    le.set_time(shift / box.L[1])
    nl = LeesEdwardsNeighborList(3.0, 0.1, le)
    xs = x[nl.sort_permutation(box, x)]
    nl.build(box, xs)
    assert nl.n_slab == (8 if D == 2 else 4)
    i, j = nl.pairs()
    got = set(zip(np.minimum(i, j).tolist(), np.maximum(i, j).tolist()))
    assert len(got) == i.size and got == _le_pairs_brute(box, xs, shift, nl.r_list)
    slab = np.searchsorted(nl.slab_start, np.arange(n), side="right") - 1
    assert np.all((slab[j] - slab[i]) % nl.n_slab <= 1)
    phases = [set(nl.phase_slabs[nl.phase_ptr[k]:nl.phase_ptr[k + 1]].tolist())
              for k in range(nl.phase_ptr.size - 1)]
    assert phases == [set(range(0, nl.n_slab, 2)), set(range(1, nl.n_slab, 2))]


def test_sheared_passes_at_zero_offset_equal_periodic():
    """The Lees-Edwards variant of both passes, forced on at shear rate 0 (delta = 0), gives the
    periodic densities and forces (different list order: equal to round-off)."""
    st = sdpd.fluid_state("square", 12, 1.0, 1.0, kT=0.01, seed=3)
    st.x[:, :2] += np.random.default_rng(1).normal(0, 0.1, (st.N, 2))
    st.x, st.image = st.box.wrap(st.x)
    model = _model(2, kT=0.01)
    out = []
    for le in (None, LeesEdwards(0.0, active=True)):
        s = st.copy()
        eng = PairEngine(model, lees_edwards=le)
        eng.update_neighbors(s)
        f = np.zeros((s.N, 3))
        eng.forces(s, s.v, 3, 0.01, 7, f, want_virial=True)
        o = np.argsort(s.id)
        out.append((eng.d[o].copy(), f[o].copy(), eng.virial.copy()))
    assert np.allclose(out[0][0], out[1][0], rtol=1e-13, atol=0)
    assert np.allclose(out[0][1], out[1][1], rtol=1e-10, atol=1e-13)
    assert np.allclose(out[0][2], out[1][2], rtol=1e-10, atol=1e-12)


def test_zero_shear_rate_is_bit_identical_to_periodic():
    """gamma-dot = 0: the trajectory (with noise) equals the periodic one bit for bit."""
    res = []
    for le in (None, LeesEdwards(0.0)):
        st = sdpd.fluid_state("square", 12, 1.0, 1.0, kT=0.01, seed=3)
        sim = sdpd.Simulation(st, _model(2, kT=0.01), sdpd.VelocityVerlet(0.01), seed=9, lees_edwards=le)
        sim.run(200)
        o = np.argsort(sim.state.id)
        res.append((sim.state.x[o], sim.state.v[o]))
    assert np.array_equal(res[0][0], res[1][0]) and np.array_equal(res[0][1], res[1][1])


def test_crossing_the_sheared_boundary_shifts_x_and_vx():
    st = sdpd.fluid_state("square", 12, 1.0, 1.0)
    gd = 0.1
    le = LeesEdwards(gd)
    sim = sdpd.Simulation(st, _model(2), sdpd.VelocityVerlet(0.01), seed=1, lees_edwards=le)
    s = sim.state
    k = int(np.argmax(s.x[:, 1]))
    pid = s.id[k]
    s.x[k, 1] = s.box.L[1] - 0.02
    s.v[k, 1] = 5.0  # crosses the top within one step (the acoustic check saw v = 0)
    x0 = s.x[k].copy()
    vx0 = s.v[k, 0]
    sim.run(1)
    k = int(np.nonzero(sim.state.id == pid)[0][0])
    delta = le.offset(s.box)
    assert le.crossings == 1
    assert sim.state.x[k, 1] < 1.0
    dx = (sim.state.x[k, 0] - x0[0] + delta) % s.box.L[0]
    assert min(dx, s.box.L[0] - dx) < 0.05  # x moved by -delta (plus a tiny drift)
    assert abs(sim.state.v[k, 0] - (vx0 - gd * s.box.L[1])) < 0.05


@pytest.mark.parametrize("D,n,steps", [(2, 12, 500), pytest.param(3, 10, 500, marks=pytest.mark.slow)])
def test_shear_stress_gives_viscosity(D, n, steps):
    """Deterministic simple shear u_x = gamma-dot (y - L/2) started on the lattice: the x-momentum
    flux across y planes / gamma-dot = eta within 3%, averaged over one period 1/gamma-dot of
    the lattice layers' sliding (the stress oscillates with their registry)."""
    gd, eta, dt = 0.1, 1.0, 0.02
    st = sdpd.fluid_state("square" if D == 2 else "sc", n, 1.0, 1.0)
    shear_velocities(st, gd)
    le = LeesEdwards(gd)
    sim = sdpd.Simulation(st, _model(D, eta=eta), sdpd.VelocityVerlet(dt), seed=1, lees_edwards=le)
    vals = []
    for _ in range(steps // 5):
        sim.run(5)
        vals.append(shear_stress(sim, gd) / gd)
    ratio = float(np.mean(vals))
    print(f"{D}D Lees-Edwards eta_measured/eta = {ratio:.4f}")
    assert abs(ratio / eta - 1) < 0.03, ratio
    # the profile stayed the imposed one (no slip at the sheared boundary)
    s = sim.state
    u = gd * (s.x[:, 1] - 0.5 * s.box.L[1])
    assert np.sqrt(np.mean((s.v[:, 0] - u) ** 2)) < 0.01 * gd * s.box.L[1]



def test_sheared_run_is_bit_identical_on_one_and_two_threads(tmp_path):
    """Under shear the passes run slab-coloured along y (LeesEdwardsNeighborList): a noisy run
    with rebuilds and boundary crossings gives the same bits on 1 thread (here) and on 2
    threads (a subprocess with NUMBA_NUM_THREADS=2, started after this process compiled and
    cached the passes), in 2D and 3D."""
    worker = os.path.join(os.path.dirname(__file__), "_lees_edwards_worker.py")
    spec = importlib.util.spec_from_file_location("_lees_edwards_worker", worker)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    sheared_run = mod.sheared_run
    old = numba.get_num_threads()
    try:
        numba.set_num_threads(1)
        one = {D: sheared_run(D) for D in (2, 3)}
    finally:
        numba.set_num_threads(old)
    out = tmp_path / "two.npz"
    proc = subprocess.run([sys.executable, worker, str(out)], capture_output=True, text=True,
                          timeout=600, env=dict(os.environ, NUMBA_NUM_THREADS="2"))
    assert proc.returncode == 0, proc.stderr[-3000:]
    two = dict(np.load(out))
    for D in (2, 3):
        assert one[D]["n_slab"] >= 4 and one[D]["n_builds"] > 2 and one[D]["crossings"] > 0
        for k in ("x", "v", "image", "f", "id", "virial", "n_builds", "crossings"):
            assert np.array_equal(one[D][k], two[f"{D}/{k}"]), (D, k)
