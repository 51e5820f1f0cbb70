"""Reproducibility (docs/architecture.md, "Determinism"): same seed => bit-identical trajectory, another seed
differs, and 1 vs 2 numba threads give bit-identical positions and velocities."""
import numba
import numpy as np
import pytest

import sdpd


def _run(dim, seed, steps=50, noise="vector", dist="uniform", threads=None):
    """A hot (kT = 1) fluid with a small skin, so the neighbour list is rebuilt (and the state
    re-sorted) several times in 50 steps; returns (x, v, image) in global-id order and the sim."""
    if dim == 3:
        # 14 x 7 x 7 cells of 1: with rc + skin = 3.1, 4 cells along x -> 4 slabs, two parallel phases
        st = sdpd.fluid_state("sc", (14, 7, 7), spacing=1.0, rho0=1.0, kT=1.0, seed=3)
    else:
        st = sdpd.fluid_state("square", (26, 14), spacing=1.0, rho0=1.0, kT=1.0, seed=3)
    model = sdpd.IsothermalSDPD(sdpd.LucyKernel(rc=3.0, dim=dim), sdpd.TaitEOS(rho0=1.0, c0=10.0),
                                eta=1.0, kT=1.0, noise=noise, distribution=dist)
    old = numba.get_num_threads()
    try:
        if threads is not None:
            numba.set_num_threads(threads)
        sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(dt=0.01), seed=seed, skin=0.1)
        sim.run(steps)
    finally:
        numba.set_num_threads(old)
    o = np.argsort(sim.state.id)
    return sim.state.x[o].copy(), sim.state.v[o].copy(), sim.state.image[o].copy(), sim


@pytest.mark.parametrize("dim", [2, 3])
def test_same_seed_identical_other_seed_differs(dim):
    x1, v1, i1, s1 = _run(dim, seed=17)
    x2, v2, i2, s2 = _run(dim, seed=17)
    assert s1.engine.nlist.n_builds > 2
    assert np.array_equal(x1, x2) and np.array_equal(v1, v2) and np.array_equal(i1, i2)
    assert np.array_equal(s1.f[np.argsort(s1.state.id)], s2.f[np.argsort(s2.state.id)])
    x3, v3, _, _ = _run(dim, seed=18)
    # a different seed gives different noise from step 1: every particle's velocity differs
    assert np.all(np.any(v3[:, :dim] != v1[:, :dim], axis=1))
    assert np.abs(v3 - v1).max() > 1e-3


@pytest.mark.skipif(numba.config.NUMBA_NUM_THREADS < 2, reason="numba has a single thread here")
@pytest.mark.parametrize("dim,noise,dist", [(3, "vector", "uniform"), (2, "matrix", "gaussian"),
                                            (3, "matrix", "gaussian")])
def test_thread_count_does_not_change_trajectory(dim, noise, dist):
    """Bitwise identical after 50 noisy steps with neighbour-list rebuilds (docs/model.md: pair noise
    keyed by global ids; slab colouring gives a fixed summation order)."""
    x1, v1, i1, s1 = _run(dim, seed=23, noise=noise, dist=dist, threads=1)
    x2, v2, i2, s2 = _run(dim, seed=23, noise=noise, dist=dist, threads=2)
    assert s1.engine.nlist.n_builds > 2 and s1.engine.nlist.n_slab >= 4  # parallel phases exist
    assert np.array_equal(x1, x2)
    assert np.array_equal(v1, v2)
    assert np.array_equal(i1, i2)
    assert np.array_equal(s1.state.id, s2.state.id)  # same spatial sort


def test_slab_queue_hands_out_each_slab_once():
    """sdpd.engine.slab_queue.next_slab (the dynamic hand-out of a phase's slabs to the threads,
    templates.dynamic_slabs): with workers taking slabs until none is left, every slab is taken
    exactly once, by whichever thread, and the counter ends past the slab count by one per worker."""
    from sdpd.engine.slab_queue import next_slab

    @numba.njit(parallel=True)
    def take(ns, reps):
        queue = np.zeros(2, np.int64)
        taken = np.zeros(ns, np.int64)
        for _w in numba.prange(ns):
            while True:
                q = next_slab(queue, 1)
                if q >= ns:
                    break
                for r in range(reps):  # some work, so that the workers overlap
                    taken[q] += 1
        return taken, queue

    old = numba.get_num_threads()
    try:
        for t in sorted({1, old}):
            numba.set_num_threads(t)
            taken, queue = take(64, 10_000)
            assert np.all(taken == 10_000)
            assert queue[0] == 0 and queue[1] == 64 + 64  # each of the 64 iterations stopped once
    finally:
        numba.set_num_threads(old)
