"""Writers and loggers (sdpd.io): thermo CSV, HOOMD-schema GSD, final-state files."""
import csv
import os

import gsd.hoomd
import numpy as np
import pytest

import sdpd
from sdpd.io import GSDWriter, ThermoLogger, make_frame, read_state, write_state


def small_sim(dim=3, seed=3):
    if dim == 3:
        st = sdpd.fluid_state("sc", 7, spacing=1.0, rho0=1.0, kT=0.01, seed=seed)
    else:
        st = sdpd.fluid_state("square", 9, spacing=1.0, rho0=1.0, kT=0.01, seed=seed)
    model = sdpd.IsothermalSDPD(sdpd.LucyKernel(rc=3.0, dim=dim), sdpd.TaitEOS(rho0=1.0, c0=10.0),
                                eta=1.0, kT=0.01)
    return sdpd.Simulation(st, model, sdpd.VelocityVerlet(dt=0.01), seed=11)


def test_thermo_logger_rows_columns_and_flush(tmp_path):
    sim = small_sim()
    path = tmp_path / "thermo.csv"
    log = ThermoLogger(path, period=5)
    sim.loggers.append(log)
    sim.run(20)
    # flushed after every row: readable before close()
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    assert [int(r["step"]) for r in rows] == [0, 5, 10, 15, 20]
    for key in ("time", "kT", "P_total", "P_conservative", "P_dissipative", "P_random", "Pxy",
                "px", "rho_mean"):
        assert key in rows[0]
    # the last row is exactly sim.thermo() at step 20 (repr round-trips floats)
    ref = sim.thermo()
    for key in ("kT", "P_total", "rho_mean", "time"):
        assert float(rows[-1][key]) == ref[key]
    assert log.rows == 5 and log.last["step"] == 20
    log.close()


def test_thermo_logger_selected_quantities_and_bad_period(tmp_path):
    sim = small_sim()
    log = ThermoLogger(tmp_path / "t.csv", period=10, quantities=["kT", "P_total"])
    sim.loggers.append(log)
    sim.run(10)
    log.close()
    header = (tmp_path / "t.csv").read_text().splitlines()[0]
    assert header == "step,kT,P_total"
    for bad in (0, -1, 2.5, True):
        with pytest.raises(ValueError, match="period"):
            ThermoLogger(tmp_path / "x.csv", period=bad)
    log2 = ThermoLogger(tmp_path / "y.csv", period=1, quantities=["no_such_thing"])
    with pytest.raises(KeyError, match="no_such_thing"):
        log2.act(sim)


def test_gsd_writer_hoomd_schema_3d(tmp_path):
    sim = small_sim()
    path = tmp_path / "traj.gsd"
    w = GSDWriter(path, period=10)
    sim.writers.append(w)
    sim.run(30)
    w.close()
    st = sim.state
    L = st.box.L
    with gsd.hoomd.open(path) as traj:
        assert len(traj) == 4
        assert [int(fr.configuration.step) for fr in traj] == [0, 10, 20, 30]
        fr = traj[-1]
        assert fr.configuration.dimensions == 3
        np.testing.assert_allclose(fr.configuration.box, [L[0], L[1], L[2], 0, 0, 0])
        order = np.argsort(st.id)
        ids = fr.log["particles/id"]
        assert np.array_equal(ids, st.id[order]) and np.all(np.diff(ids) > 0)  # sorted by id
        pos = fr.particles.position
        assert pos.dtype == np.float32
        # HOOMD box convention [-L/2, L/2)
        assert np.all(pos >= -L / 2) and np.all(pos < L / 2)
        np.testing.assert_allclose(pos, st.x[order] - L / 2, atol=1e-5)
        np.testing.assert_allclose(fr.particles.velocity, st.v[order], rtol=1e-6, atol=1e-9)
        np.testing.assert_array_equal(fr.particles.image, st.image[order])
        np.testing.assert_allclose(fr.particles.mass, st.mass[order])
        assert list(fr.particles.types) == ["A"]
        assert np.all(fr.particles.typeid == 0)
        np.testing.assert_allclose(fr.log["particles/density"], (st.mass * sim.density)[order])
        assert float(fr.log["sdpd/kT"][0]) == pytest.approx(sim.thermo()["kT"])
        # the same particle is in row k of every frame: unwrapped displacement over 10 steps
        # is at most a few thermal lengths (|v| dt ~ 0.1 * 0.01 * 10), never a box length
        u0 = traj[-2].particles.position + traj[-2].particles.image * L
        u1 = fr.particles.position + fr.particles.image * L
        assert np.abs(u1 - u0).max() < 0.1
    log = gsd.hoomd.read_log(str(path))
    assert log["log/sdpd/kT"].shape == (4,)


def test_gsd_writer_2d_box_has_lz_zero(tmp_path):
    sim = small_sim(dim=2)
    path = tmp_path / "t2.gsd"
    with GSDWriter(path, period=5) as w:
        sim.writers.append(w)
        sim.run(5)
    with gsd.hoomd.open(path) as traj:
        fr = traj[-1]
        assert fr.configuration.dimensions == 2
        assert fr.configuration.box[2] == 0.0  # HOOMD: Lz = 0 marks a 2D box
        assert np.all(fr.particles.position[:, 2] == 0.0)
        L = sim.state.box.L
        assert np.all(np.abs(fr.particles.position[:, :2]) <= L[:2] / 2)


def test_make_frame_float32_edge_wraps_to_minus_half():
    # a particle just below L (within float32 rounding of L/2 after the shift) must be written as
    # -L/2 with its image raised, not as +L/2 outside HOOMD's half-open box
    box = sdpd.Box([8.0, 8.0, 8.0])
    x = np.array([[8.0 - 1e-9, 1.0, 1.0], [2.0, 2.0, 2.0]])
    st = sdpd.State(box, x)

    class Fake:
        state, step, density, drift_hooks = st, 0, None, ()

    fr = make_frame(Fake, thermo=False)
    assert fr.particles.position[0, 0] == np.float32(-4.0)
    assert fr.particles.image[0, 0] == st.image[0, 0] + 1
    # unwrapped position preserved to float32 precision
    assert fr.particles.position[0, 0] + 8.0 * fr.particles.image[0, 0] == pytest.approx(
        st.x[0, 0] - 4.0 + 8.0 * st.image[0, 0], abs=1e-6)


def test_final_state_npz_round_trip_is_exact(tmp_path):
    sim = small_sim()
    sim.run(15)
    path = tmp_path / "final_state.npz"
    write_state(path, sim)
    st2, meta = read_state(path)
    st = sim.state
    order = np.argsort(st.id)
    for name in ("x", "v", "image", "mass", "id", "type"):
        assert np.array_equal(getattr(st2, name), getattr(st, name)[order]), name
    assert st2.box.lengths == st.box.lengths and st2.type_names == st.type_names
    assert meta["step"] == 15 and meta["seed"] == 11 and meta["dt"] == 0.01
    assert meta["model"]["eta"] == 1.0 and meta["model"]["kernel"]["type"] == "lucy"
    # no pickled objects inside
    with np.load(path, allow_pickle=False) as z:
        assert all(z[k].dtype != object for k in z.files)


def test_final_state_gsd_is_double_precision(tmp_path):
    sim = small_sim()
    path = tmp_path / "final_state.gsd"
    write_state(path, sim)
    with gsd.hoomd.open(path) as traj:
        fr = traj[0]
        assert fr.particles.position.dtype == np.float64
        order = np.argsort(sim.state.id)
        np.testing.assert_allclose(fr.particles.position, sim.state.x[order] - sim.state.box.L / 2,
                                   rtol=0, atol=1e-12)


def test_read_state_rejects_other_npz(tmp_path):
    p = tmp_path / "other.npz"
    np.savez(p, x=np.zeros(3))
    with pytest.raises(ValueError, match="no 'position' array"):
        read_state(p)


def test_state_file_keeps_the_per_particle_fields(tmp_path):
    """final_state.npz is a whole state: the declared fields (a thermal model's internal energy
    or entropy) come back with their values, bit for bit, and their declarations."""
    import sdpd
    from sdpd.fields import Field
    from sdpd.io import read_state, write_state
    st = sdpd.fluid_state("square", (6, 5), spacing=1.0, rho0=1.0, kT=1.0, seed=2)
    st.declare_field(Field("U", "scalar", "energy", "internal energy"), np.linspace(1.0, 2.0, st.N))
    st.declare_field(Field("w", "vector", "1/time", "a spin"), np.arange(3.0 * st.N).reshape(st.N, 3))
    st.permute(np.random.default_rng(1).permutation(st.N))  # stored sorted by id, read back so
    write_state(tmp_path / "s.npz", st)
    back, _ = read_state(tmp_path / "s.npz")
    o, ob = np.argsort(st.id), np.argsort(back.id)
    for name in ("U", "w"):
        assert np.array_equal(back.extra[name][ob], st.extra[name][o]), name
        assert back.field_specs[name] == st.field_specs[name]
    assert not [p for p in os.listdir(tmp_path) if ".tmp" in p]  # written atomically


def test_gsd_file_gives_back_the_state_and_refuses_an_invalid_one(tmp_path):
    """read_state of a .gsd file (the last frame): the particles of final_state.gsd, positions
    back in [0, L) to round-off, ids, types, masses, velocities and fields exactly; a frame with
    a non-finite position or a duplicate id is a one-line StateError naming the file."""
    import gsd.hoomd
    import sdpd
    from sdpd.errors import StateError
    from sdpd.fields import Field
    from sdpd.io import read_state, write_state
    st = sdpd.fluid_state("square", (8, 7), spacing=1.0, rho0=1.0, kT=1.0, seed=3)
    st.declare_field(Field("U", "scalar", "energy"), np.linspace(1.0, 2.0, st.N))
    model = sdpd.IsothermalSDPD(sdpd.LucyKernel(rc=3.0, dim=2), sdpd.TaitEOS(rho0=1.0, c0=10.0), eta=1.0, kT=1.0)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(dt=0.01), seed=1, skin=0.1)
    sim.run(5)
    path = tmp_path / "s.gsd"
    write_state(path, sim)
    back, meta = read_state(path)
    assert meta["step"] == 5 and back.dim == 2 and back.N == st.N
    o, ob = np.argsort(sim.state.id), np.argsort(back.id)
    assert np.array_equal(back.id[ob], sim.state.id[o])
    assert np.allclose(back.x[ob], sim.state.x[o], rtol=0, atol=1e-12)
    for a, b in ((back.v, sim.state.v), (back.mass, sim.state.mass), (back.extra["U"], sim.state.extra["U"])):
        assert np.array_equal(a[ob], b[o])
    for damage, what in (("nan", "finite"), ("dup", "id")):
        with gsd.hoomd.open(str(path), "r") as t:
            fr = t[0]
        if damage == "nan":
            fr.particles.position[3, 0] = np.nan
        else:
            fr.log["particles/id"][4] = fr.log["particles/id"][5]
        bad = tmp_path / f"{damage}.gsd"
        with gsd.hoomd.open(str(bad), "w") as t:
            t.append(fr)
        with pytest.raises(StateError) as info:
            read_state(bad)
        assert "\n" not in str(info.value) and what in str(info.value) and str(bad) in str(info.value)
