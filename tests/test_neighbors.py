"""Neighbour search: the cell-list half list equals the O(N^2) brute-force pair set,
in 2D and 3D, for box sizes that give 1, 2, 3 or many cells and slabs; it never misses a pair within
rc while the Verlet skin criterion holds; bad boxes raise."""
import numpy as np
import pytest

import sdpd
from sdpd.engine.neighbors import NeighborList, brute_force_pairs


def _set(i, j, ids=None):
    if ids is not None:
        i, j = ids[i], ids[j]
    lo, hi = np.minimum(i, j), np.maximum(i, j)
    return set(zip(lo.tolist(), hi.tolist()))


def _build(box, x, rc, skin, div=None, div_z=None):
    nl = NeighborList(rc, skin)
    nl.cell_divisions, nl.z_divisions = div, div_z
    perm = nl.sort_permutation(box, x)
    xs = x[perm]
    nl.build(box, xs)
    return nl, xs, perm


def test_brute_force_pairs_small_case():
    """Hand-made 2D case: a pair across the periodic x boundary, one in the interior, one just out."""
    box = sdpd.Box([10.0, 10.0])
    x = np.array([[0.2, 5.0, 0], [9.7, 5.0, 0], [4.0, 4.0, 0], [4.0, 4.9, 0], [7.0, 1.0, 0]])
    i, j = brute_force_pairs(box, x, 1.0)
    assert _set(i, j) == {(0, 1), (2, 3)}
    i, j = brute_force_pairs(box, x, 0.5)  # |x0 - x1| = 0.5 (image), |x2 - x3| = 0.9
    assert _set(i, j) == set()


@pytest.mark.parametrize("lengths,rc,skin", [
    ((7.0, 7.0, 7.0), 3.0, 0.3),       # 2.1 r_list per edge: the fewest cells allowed
    ((9.5, 7.3, 8.0), 2.0, 0.4),       # a few cells, odd and even counts
    ((12.0, 6.0, 7.0), 1.5, 0.0),      # no skin
    ((20.0, 7.0, 9.0), 1.2, 0.2),      # many slabs along x
    ((15.3, 15.3, 15.3), 1.0, 0.1),    # many cells on every axis
])
@pytest.mark.parametrize("div, div_z", [(None, None), (1, 1), (1, 3), (2, 2), (2, 5)])
def test_half_list_equals_brute_force_3d(lengths, rc, skin, div, div_z):
    rng = np.random.default_rng(int(sum(lengths) * 10))
    box = sdpd.Box(lengths)
    n = 1500
    x = rng.uniform(0, 1, (n, 3)) * box.L
    x[:40, 0] = rng.choice([0.0, 1e-12, box.L[0] * (1 - 1e-15)], 40)  # on the faces
    nl, xs, perm = _build(box, x, rc, skin, div, div_z)
    i, j = nl.pairs()
    listed = list(zip(np.minimum(i, j).tolist(), np.maximum(i, j).tolist()))
    assert len(listed) == len(set(listed)) == nl.n_pairs  # every unordered pair once
    assert not any(a == b for a, b in listed)
    bi, bj = brute_force_pairs(box, xs, rc + skin)
    assert set(listed) == _set(bi, bj)
    # in terms of the original particle order: the permutation is a permutation
    assert np.array_equal(np.sort(perm), np.arange(n))


@pytest.mark.parametrize("lengths,rc", [((6.6, 6.6), 3.0), ((11.0, 23.0), 2.5), ((30.0, 8.0), 1.0)])
@pytest.mark.parametrize("div", [1, 2])
def test_half_list_equals_brute_force_2d(lengths, rc, div):
    rng = np.random.default_rng(1)
    box = sdpd.Box(lengths)
    x = np.zeros((900, 3))
    x[:, :2] = rng.uniform(0, 1, (900, 2)) * box.L[:2]
    nl, xs, _ = _build(box, x, rc, 0.1 * rc, div)
    i, j = nl.pairs()
    bi, bj = brute_force_pairs(box, xs, 1.1 * rc)
    assert _set(i, j) == _set(bi, bj) and len(i) == len(bi)


def test_dense_cluster_is_not_truncated():
    """A cluster much denser than the average fills some cells with hundreds of particles: the
    list is sized by counting, so no pair is dropped (a pair is never silently dropped)."""
    rng = np.random.default_rng(2)
    box = sdpd.Box([12.0, 12.0, 12.0])
    x = np.concatenate([rng.uniform(0, 12, (500, 3)), 6.0 + rng.normal(0, 0.3, (700, 3))])
    nl, xs, _ = _build(box, x, 1.0, 0.1)
    i, j = nl.pairs()
    bi, bj = brute_force_pairs(box, xs, 1.1)
    assert len(bi) > 100000
    assert _set(i, j) == _set(bi, bj)


def test_unsorted_positions_and_small_box_raise():
    rng = np.random.default_rng(3)
    box = sdpd.Box([10.0, 10.0, 10.0])
    x = rng.uniform(0, 10, (400, 3))
    nl = NeighborList(1.0, 0.1)
    perm = nl.sort_permutation(box, x)
    with pytest.raises(RuntimeError):
        nl.build(box, x[perm][::-1].copy())
    with pytest.raises(ValueError):
        NeighborList(3.0, 0.5).build(sdpd.Box([6.9, 10.0, 10.0]), x)  # edge < 2 (rc + skin)
    with pytest.raises(ValueError):
        NeighborList(0.0, 0.1)
    with pytest.raises(ValueError):
        NeighborList(1.0, -0.1)


def test_rebuild_criterion_two_largest_displacements():
    """The list is complete while the two largest displacements sum to less than the skin: one
    particle may move almost the whole skin if nobody else moves; two moving ones share it."""
    rng = np.random.default_rng(4)
    box = sdpd.Box([10.0, 10.0, 10.0])
    nl, xs, _ = _build(box, rng.uniform(0, 10, (300, 3)), 1.0, 0.4)
    assert not nl.needs_rebuild(box, xs)
    y = xs.copy()
    y[7, 1] += 0.39  # alone: < skin
    assert not nl.needs_rebuild(box, y)
    y[7, 1] += 0.02  # > skin
    assert nl.needs_rebuild(box, y)
    y = xs.copy()
    y[7, 1] += 0.19
    y[11, 2] -= 0.19  # 0.19 + 0.19 < skin
    y[12, 0] += 0.1  # a third, smaller move does not count
    assert not nl.needs_rebuild(box, y)
    y[11, 2] -= 0.03  # 0.19 + 0.22 > skin
    assert nl.needs_rebuild(box, y)
    z = xs.copy()
    z[3, 0] = (z[3, 0] + 9.95) % 10.0  # a 0.05 move across the periodic face is a small move
    assert not nl.needs_rebuild(box, z)


def test_two_largest_in_one_chunk_and_across_chunks():
    """The displacement reduction keeps the top two of each chunk: the two largest are found
    whether they sit in the same chunk or not."""
    from sdpd.engine.neighbors import _two_largest_displacements2
    box = sdpd.Box([10.0, 10.0, 10.0])
    x0 = np.full((1000, 3), 5.0)
    for a, b in ((3, 4), (3, 900), (999, 0)):
        x = x0.copy()
        x[a, 0] += 0.3
        x[b, 1] += 0.2
        m1, m2 = _two_largest_displacements2(x, x0, box.L, 1.0 / box.L)
        assert np.isclose(m1, 0.09) and np.isclose(m2, 0.04)


def test_one_pass_build_equals_count_and_fill():
    """The padded one-pass build (capacity from the last build, overflow retry, chunks of
    particles, a growing list) gives exactly the list of the count-and-fill build, on a uniform
    and on a clustered system."""
    rng = np.random.default_rng(8)
    box = sdpd.Box([12.0, 12.0, 12.0])
    for x in (rng.uniform(0, 12, (3000, 3)),
              np.concatenate([rng.uniform(0, 12, (500, 3)), 6.0 + rng.normal(0, 0.3, (700, 3)) % 12])):
        nl, xs, _ = _build(box, x, 1.0, 0.2)
        mean = int(nl.counts().mean())
        ref = NeighborList(1.0, 0.2)
        ref.build(box, xs)  # a first build: one chunk, counted then filled exactly
        ri, rj = ref.pairs()
        nl.PAD_MIN_CHUNK, nl.PAD_CHUNKS = 256, 7  # uneven chunks of >= 256 particles
        # all chunks overflow; chunks overflow where the particles crowd (a mix of both paths);
        # a capacity from the last build (the one-pass path); each list grown from a short guess
        for max_count in (1, mean, None):
            if max_count is not None:
                nl.max_count = max_count
            nl._last_length = 10
            nl.build(box, xs)
            i, j = nl.pairs()
            assert np.array_equal(nl.start, ref.start) and np.array_equal(i, ri) and np.array_equal(j, rj)
            # every scratch slot holds its row's own index (no stale memory in the list)
            assert np.array_equal(nl.neighbors[nl.start[1:] - 1], np.arange(xs.shape[0]))


class _CheckPairs:
    """Logger: every pair within rc at the current positions is in the engine's list."""

    period = 1

    def __init__(self):
        self.checked = 0

    def act(self, sim):
        st, nl = sim.state, sim.engine.nlist
        i, j = nl.pairs()
        bi, bj = brute_force_pairs(st.box, st.x, nl.rc)
        assert _set(bi, bj, st.id) <= _set(i, j, st.id)
        self.checked += 1


@pytest.mark.parametrize("dim", [2, 3])
def test_engine_list_never_misses_a_pair_during_a_run(dim):
    """Hot fluid, small skin: many rebuilds; at every step the Verlet list covers all pairs < rc."""
    if dim == 3:
        st = sdpd.fluid_state("sc", 7, spacing=1.0, rho0=1.0, kT=2.0, seed=1)
    else:
        st = sdpd.fluid_state("hexagonal", (8, 5), spacing=1.0, rho0=1.0, kT=2.0, seed=1)
    model = sdpd.IsothermalSDPD(sdpd.LucyKernel(rc=2.5, dim=dim), sdpd.TaitEOS(rho0=1.0, c0=10.0),
                                eta=0.5, kT=2.0)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(dt=0.01), seed=3, skin=0.15, dt_policy="warn")
    chk = _CheckPairs()
    sim.loggers.append(chk)
    sim.run(60)
    assert chk.checked == 61 and sim.engine.nlist.n_builds > 5


def test_vector_distance_test_equals_scalar_test():
    """sdpd.engine.cell_walk.distance_hits (LANES candidates per vector test, left-packed store) writes
    exactly the candidates the scalar test keeps, in order, for every count of valid lanes,
    including pairs placed within one rounding of the radius."""
    import numba as nb
    from sdpd.engine.cell_walk import LANES, distance_hits, positions_by_axis

    @nb.njit
    def run(xs, starts, ns, xi, r2, out):
        counts = np.empty(starts.shape[0], np.int64)
        for q in range(starts.shape[0]):
            counts[q] = distance_hits(xs[0], xs[1], xs[2], starts[q], ns[q], xi[q, 0], xi[q, 1],
                                      xi[q, 2], r2, out, q * LANES)
        return counts

    rng = np.random.default_rng(3)
    n = 400
    x = rng.uniform(0.0, 3.0, (n, 3))
    xi = rng.uniform(0.0, 3.0, (n, 3))
    d = xi - x
    r2 = 1.0
    # a third of the candidates exactly at, or a rounding from, the radius
    near = rng.random(n) < 0.3
    x[near] = xi[near] - d[near] / np.linalg.norm(d[near], axis=1)[:, None] * (1.0 + rng.choice([-1, 0, 1], near.sum())[:, None] * 1e-16)
    xs = positions_by_axis(x)
    assert xs.shape == (3, n + LANES) and np.array_equal(xs[:, :n].T, x)
    starts = rng.integers(0, n, n)
    ns = rng.integers(0, LANES + 3, n)  # 0 .. more than LANES valid lanes
    out = np.full(n * LANES, -1, np.int32)
    counts = run(xs, starts, ns, xi, r2, out)
    xpad = xs.T
    for q in range(n):
        k = starts[q] + np.arange(min(ns[q], LANES))
        dd = xi[q] - xpad[k]
        keep = k[(dd[:, 0] * dd[:, 0] + dd[:, 1] * dd[:, 1]) + dd[:, 2] * dd[:, 2] < r2]
        assert counts[q] == keep.shape[0]
        assert np.array_equal(out[q * LANES: q * LANES + counts[q]], keep)


def test_sort_and_build_equals_sort_permute_build():
    """NeighborList.sort_and_build (the cells computed once) gives the permutation, grid and
    list of sort_permutation, permuting, then build; without a stored list the build positions
    come from the grid's coordinates by axis."""
    rng = np.random.default_rng(5)
    box = sdpd.Box([9.0, 7.0, 8.0])
    x = rng.uniform(0, 1, (2500, 3)) * box.L
    ref, xs, perm = _build(box, x, 1.0, 0.0)
    for store in (True, False):
        nl = NeighborList(1.0, 0.0, store_pairs=store)
        p = nl.sort_and_build(box, x)
        assert np.array_equal(p, perm)
        assert np.array_equal(nl.slab_start, ref.slab_start)
        assert np.array_equal(nl.x_build64, xs)
        assert np.array_equal(nl.start, ref.start) and np.array_equal(nl.neighbors, ref.neighbors)
    cells = sdpd.engine.neighbors._cell_coords(xs, box.L, nl.nc)  # the cells of the sorted positions
    assert np.array_equal(nl.grid[3], cells)


def test_counting_sort_is_the_stable_sort():
    """neighbors._counting_sort_starts returns the stable order of the keys and each key's
    first position (the cell starts of the sorted particles)."""
    from sdpd.engine.neighbors import _counting_sort_starts
    rng = np.random.default_rng(11)
    for n, nkeys in ((50_000, 3000), (20_000, 40_000), (9000, 1), (3, 7)):
        keys = rng.integers(0, nkeys, n).astype(np.int64)
        ref = np.argsort(keys, kind="stable")
        perm, start = _counting_sort_starts(keys, nkeys)
        assert np.array_equal(perm, ref)
        assert np.array_equal(start, np.searchsorted(keys[ref], np.arange(nkeys + 1)))
