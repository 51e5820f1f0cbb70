"""Cell-walk pair passes (skin 0): the passes walk the cell grid instead of a stored neighbour list
(sdpd.engine.templates.specialise_cell_walk, sdpd.engine.neighbors.walk_candidates).  They visit the same
pairs in the same order as the list passes, so every result must be the same bit for bit: forces,
densities, the virial and the slab virial, over a run with a rebuild at every step."""
import numpy as np
import pytest

import sdpd
from sdpd.experiments.common import random_fluid_state
from sdpd.models import DPD, ManyBodyDPD
from sdpd.engine.neighbors import NeighborList


def _dpd_3d():
    st = random_fluid_state((6.0, 5.0, 7.0), 3.0, 1.0, seed=4)
    return st, DPD(a=25.0, gamma=4.5, kT=1.0, rc=1.0), sdpd.VelocityVerlet(0.04)


def _mdpd_3d():  # a density pass (the many-body density) as well as the force pass
    st = random_fluid_state((6.0, 6.0, 6.0), 3.0, 1.0, seed=5)
    return st, ManyBodyDPD(A=-40.0, B=25.0, gamma=4.5, r_d=0.75, kT=1.0, rc=1.0), sdpd.VelocityVerlet(0.02)


def _sdpd_2d():  # a kernel-summed density, 2D (z terms folded away), few cells along y
    st = sdpd.fluid_state("hexagonal", (12, 5), spacing=1.0, rho0=1.0, kT=0.5, seed=6)
    model = sdpd.IsothermalSDPD(sdpd.LucyKernel(rc=2.5, dim=2), sdpd.TaitEOS(rho0=1.0, c0=10.0),
                                eta=0.5, kT=0.5)
    return st, model, sdpd.VelocityVerlet(0.01)


def _run(make, cell_walk, slab, steps=25):
    st, model, integ = make()
    sim = sdpd.Simulation(st, model, integ, seed=9, skin=0.0, dt_policy="ignore", cell_walk=cell_walk)
    assert sim.engine.cell_walk is cell_walk and sim.engine.nlist.store_pairs is (not cell_walk)
    sim.run(steps)
    th = sim.thermo()  # the virial pass
    out = dict(P=np.array([th["P_conservative"], th["P_dissipative"], th["P_random"], th["Pxy"]]))
    o = np.argsort(sim.state.id)
    if slab:  # (a third compiled pass per variant: only where asked, it costs compile time)
        sim.engine.request_slab_virial(1, 0.0, float(st.box.L[1]), 4)
        f = np.empty_like(sim.f)
        sim.engine.forces(sim.state, sim.state.v, sim.step, integ.dt, sim.seed, f, True, None, None)
        out.update(f=f[o], slab=sim.engine.slab_virial.copy())
        assert np.abs(out["slab"]).max() > 0 and np.abs(f).max() > 0
    out.update(x=sim.state.x[o], v=sim.state.v[o], d=None if sim.engine.d is None else sim.engine.d[o].copy())
    return sim, out


@pytest.mark.parametrize("make,slab", [
    (_dpd_3d, True),    # force, virial and slab-virial passes
    # with the density pass (the many-body density).  The passes allow the compiler no
    # reassociation and no fused multiply-adds (sdpd.physics.FASTMATH), so the same pairs in
    # the same order give the same bits whatever code surrounds them
    (_mdpd_3d, False),
    pytest.param(_sdpd_2d, True, marks=pytest.mark.slow),  # 2D (compiles two more pass sets)
], ids=["dpd3d", "mdpd3d", "sdpd2d"])
def test_cell_walk_equals_list_bit_for_bit(make, slab):
    sim_l, ref = _run(make, False, slab)
    sim_w, got = _run(make, True, slab)
    assert sim_w.engine.nlist.n_builds == sim_l.engine.nlist.n_builds >= 25  # a build per step
    assert ref.keys() == got.keys()
    for key, a in ref.items():
        if a is None:
            assert got[key] is None
        else:
            assert np.array_equal(a, got[key]), key


def test_cell_walk_is_the_default_at_skin_zero_only():
    st, model, integ = _dpd_3d()
    assert sdpd.Simulation(st.copy(), model, integ, seed=1, skin=0.0).engine.cell_walk
    assert not sdpd.Simulation(st.copy(), model, integ, seed=1, skin=0.2).engine.cell_walk
    with pytest.raises(ValueError, match="cell_walk needs skin 0"):
        sdpd.Simulation(st.copy(), model, integ, seed=1, skin=0.2, cell_walk=True)


def test_cell_walk_list_on_demand_equals_stored_list():
    """Without stored pairs, reading start/neighbors builds the list of the last build's
    positions: the same as a list built directly (analysis and guards read it)."""
    st, model, integ = _dpd_3d()
    sim = sdpd.Simulation(st, model, integ, seed=1, skin=0.0)
    sim.run(3)
    nl = sim.engine.nlist
    assert nl._start is None and nl.grid is not None
    ref = NeighborList(nl.rc, 0.0)
    ref.build(sim.state.box, sim.state.x)
    (i, j), (ri, rj) = nl.pairs(), ref.pairs()  # (each row's last slot is scratch)
    assert np.array_equal(nl.start, ref.start) and np.array_equal(i, ri) and np.array_equal(j, rj)
    assert nl.n_pairs == ref.n_pairs > 0
    # the walk's per-particle buffer bounds every particle's candidates
    assert nl.walk_capacity() > ref.counts().max()
