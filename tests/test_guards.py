"""Run guards (sdpd.guards): each guard on a run made to fail its way, stopping within a step or
two of the failure with the documented message; pairing reported as a warning, not a stop;
healthy runs never trip; no checkpoint of a rejected state; the [guards] table validated."""
import json
import math
import re

import gsd.hoomd
import numpy as np
import pytest

import sdpd
from sdpd.cli import main
from sdpd.config import CaseError, build_guards, loads_case
from sdpd.guards import GuardError, Guards, PairingWarning, nearest_partners2, scan_particles
from sdpd.models import DPD, EnergyConservingDPD, ThermalDomainError
from sdpd.models.mdpd import ManyBodyDPD
from sdpd.analysis.observables import kinetic_temperature

# the documented form (docs/io.md, sdpd.guards): step S: <quantity> <what> for particle ids [...];
# likely cause: ...
MESSAGE = re.compile(r"^step (\d+): (.+?) (is not finite|.+ outside the valid range .+|.+ below the "
                     r"stop distance .+|\|v\| dt = .+ above the limit .+|\|a\| dt\^2 = .+ above the "
                     r"limit .+|grew .+ x in one step .+ above the limit .+|limit .+ exceeded by dt = .+) for particle ids \[[\d, .]+\]; "
                     r"likely cause: .+")


def tait_valid_below_1_1(rho):
    """Tait (c0 = 10, gamma = 7) that, like a tabulated law, has no value above 1.1 rho0."""
    if rho < 1.1:
        return 100.0 / 7.0 * (rho ** 7 - 1.0)
    return math.nan


def unstable_sim(eos=None, seed=3):
    """2D liquid with eta = 10 (viscous limit 0.0125) run at 10x the dt limit."""
    eos = eos or sdpd.TaitEOS(rho0=1.0, c0=10.0)
    st = sdpd.fluid_state("square", 10, spacing=1.0, rho0=1.0, kT=0.01, seed=seed)
    model = sdpd.IsothermalSDPD(sdpd.LucyKernel(rc=3.0, dim=2), eos, eta=10.0, kT=0.01)
    probe = sdpd.Simulation(st.copy(), model, sdpd.VelocityVerlet(dt=1e-4), seed=1)
    limit = probe.timestep_limits()["limit"]
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(dt=10 * limit), seed=1, dt_policy="ignore")
    return sim, limit


def non_finite(sim):
    arrays = (sim.state.x, sim.state.v, sim.f, sim.density)
    return not all(np.isfinite(a).all() for a in arrays)


def first_step_where(sim, bad, max_steps=300):
    """Step the unguarded run one step at a time; the first step whose state is ``bad`` (or at
    which the run stops by itself)."""
    for _ in range(max_steps):
        try:
            sim.run(1)
        except sdpd.SimulationError:  # Simulation.run's own non-finite check, a model's domain
            return sim.step
        if bad(sim):
            return sim.step
    raise AssertionError("the case did not become unstable")


def test_unstable_case_stops_at_the_first_non_finite_value(tmp_path):
    eos = sdpd.CustomEOS(tait_valid_below_1_1)
    ref, limit = unstable_sim(eos)
    k0 = first_step_where(ref, non_finite)
    sim, _ = unstable_sim(eos)
    # only the non-finite check: speed, acceleration and density would stop it earlier
    sim.guards = Guards(max_displacement=0, max_kick=0, max_energy_growth=0, density_range=None,
                        stop_distance=0, last_frame=tmp_path / "last.gsd")
    with pytest.raises(GuardError) as e:
        sim.run(1000)
    err = e.value
    assert err.step == k0 == sim.step  # stopped at the step of the first non-finite value
    m = MESSAGE.match(str(err))
    assert m, str(err)
    assert int(m.group(1)) == k0 and err.quantity in ("density", "force", "velocity", "position")
    assert "is 10 x the viscous limit" in err.cause and "reduce dt" in err.cause
    assert err.ids and set(err.ids) <= set(sim.state.id.tolist())
    with gsd.hoomd.open(tmp_path / "last.gsd") as f:  # the offending state, for inspection
        assert int(f[0].configuration.step) == k0


# ---------------------------------------------------------------- a blow-up of each model
def _iso(dt):
    st = sdpd.fluid_state("sc", 8, spacing=1.0, rho0=1.0, kT=0.01, seed=1)
    m = sdpd.IsothermalSDPD(sdpd.WendlandC4Kernel(3.0, 3), sdpd.TaitEOS(rho0=1.0, c0=10.0), eta=1.0,
                            kT=0.01)
    return sdpd.Simulation(st, m, sdpd.VelocityVerlet(dt), seed=2, dt_policy="ignore"), 0.01


def _dpd(dt):
    st = sdpd.fluid_state("sc", 8, spacing=3 ** (-1 / 3), rho0=3.0, kT=1.0, seed=1)
    return sdpd.Simulation(st, DPD(a=25.0, gamma=4.5, kT=1.0, rc=1.0), sdpd.VelocityVerlet(dt), seed=2,
                           dt_policy="ignore"), 1.0


def _mdpd(dt):
    st = sdpd.fluid_state("sc", 8, spacing=6 ** (-1 / 3), rho0=6.0, kT=1.0, seed=1)
    return sdpd.Simulation(st, ManyBodyDPD(A=-40.0, B=25.0, gamma=4.5, kT=1.0), sdpd.VelocityVerlet(dt),
                           seed=2, dt_policy="ignore"), 1.0


def _dpde(dt):
    st = sdpd.fluid_state("sc", 8, spacing=3 ** (-1 / 3), rho0=3.0, kT=1.0, seed=1)
    m = EnergyConservingDPD(a=25.0, gamma=4.5, kappa=1.0, heat_capacity=100.0, rc=1.0,
                            initial_temperature=1.0)
    return sdpd.Simulation(st, m, sdpd.ThermalSplitting(dt), seed=2, dt_policy="ignore"), 1.0


def _thermal(dt):
    st = sdpd.fluid_state("sc", 8, spacing=1.0, rho0=1.0, kT=0.01, seed=1)
    rel = sdpd.TaitThermalParticle(sdpd.TaitEOS(rho0=1.0, c0=10.0), cv=100.0, T_ref=0.01)
    m = sdpd.ThermalSDPD(sdpd.WendlandC4Kernel(3.0, 3), rel, eta=10.0, kappa=1.0, initial_temperature=0.01)
    return sdpd.Simulation(st, m, sdpd.ThermalSplitting(dt), seed=2, dt_policy="ignore"), 0.01


@pytest.mark.parametrize("make, dt", [(_iso, 0.3), (_dpd, 0.3), (_mdpd, 0.3), (_dpde, 0.3), (_thermal, 0.1)],
                         ids=["isothermal_sdpd", "dpd", "mdpd", "dpde", "thermal_sdpd"])
def test_a_blow_up_stops_before_the_temperature_has_grown_tenfold(make, dt):
    """At dt well past the stability limits (dt_policy = "ignore"), the unguarded run's kinetic
    temperature passes 10 x its input at step k (or the model's own domain check stops it at
    k); the guarded run stops at a step <= k, so the last state it accepts is not exploded."""
    ref, kT0 = make(dt)
    k = first_step_where(ref, lambda s: kinetic_temperature(s.state) > 10 * kT0)
    sim, _ = make(dt)
    sim.guards = Guards()
    with pytest.raises(sdpd.SimulationError) as e:
        sim.run(300)
    assert sim.step <= k, (sim.step, k, str(e.value))
    assert str(e.value).startswith(f"step {sim.step}: ")
    if isinstance(e.value, GuardError):
        assert e.value.quantity in ("speed", "acceleration", "kinetic energy", "density"), str(e.value)
        assert MESSAGE.match(str(e.value)), str(e.value)
        assert "reduce dt" in e.value.cause  # dt was past a limit at the last good step
    else:  # the thermal model's own check (T <= 0) comes first: a clear error too
        assert isinstance(e.value, ThermalDomainError), repr(e.value)


def test_density_guard_stops_a_compression_beyond_the_range():
    """A standing compression wave (v_x = 0.5 sin(2 pi x / L), Mach 0.05) compresses the liquid
    by ~5%: beyond a declared valid range of +-2%, within the limits of dt."""
    st = sdpd.fluid_state("square", 20, spacing=1.0, rho0=1.0, kT=0.0, seed=1)
    st.v[:, 0] = 0.5 * np.sin(2 * np.pi * st.x[:, 0] / st.box.L[0])
    model = sdpd.IsothermalSDPD(sdpd.WendlandC4Kernel(3.0, 2), sdpd.TaitEOS(rho0=1.0, c0=10.0), eta=0.1, kT=0.0)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(0.01), seed=1)
    rho0 = float(np.median(sim.state.mass * sim.density))  # the lattice's kernel-summed density
    sim.guards = Guards(density_range=(0.98 * rho0, 1.02 * rho0))
    with pytest.raises(GuardError) as e:
        sim.run(500)
    assert e.value.quantity == "density" and MESSAGE.match(str(e.value)), str(e.value)
    assert "Mach number" in e.value.cause and "within every limit" in e.value.cause


def test_stop_distance_names_two_particles_at_one_position():
    st = sdpd.fluid_state("sc", 8, spacing=1.0, rho0=1.0, kT=0.0, seed=1)
    st.x[7] = st.x[3] + [1e-8, 0.0, 0.0]
    model = sdpd.IsothermalSDPD(sdpd.WendlandC4Kernel(3.0, 3), sdpd.TaitEOS(rho0=1.0, c0=10.0), eta=1.0, kT=0.0)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(0.001), seed=1)
    sim.guards = Guards(pair_period=1, max_kick=0)
    with pytest.raises(GuardError) as e:
        sim.run(5)
    assert e.value.step == 1 and e.value.quantity == "pair distance", str(e.value)
    assert sorted(e.value.ids) == [3, 7] and MESSAGE.match(str(e.value))
    assert "two particles at one position" in e.value.cause


def _pairing_sim(kernel_cls, rc, seed=1):
    """The 2D liquid of the pairing study (hexagonal start, 1,600 particles, kT = 0.01)."""
    st = sdpd.fluid_state("hexagonal", (40, 20), spacing=1.0, rho0=1.0, kT=0.01, seed=seed)
    model = sdpd.IsothermalSDPD(kernel_cls(rc, 2), sdpd.TaitEOS(rho0=1.0, c0=10.0), eta=1.0, kT=0.01)
    return sdpd.Simulation(st, model, sdpd.VelocityVerlet(0.01), seed=seed + 1)


def test_pairing_is_a_warning_with_the_kernel_and_the_remedy_not_a_stop():
    """Lucy, rc = 3 Delta, 2D: a combination of the pairing study that pairs (8% of the particles
    by 10^4 steps from the lattice); more than 1% are paired within 1,500 steps, and the run
    goes on."""
    sim = _pairing_sim(sdpd.LucyKernel, 3.0)
    sim.guards = Guards()
    with pytest.warns(PairingWarning) as w:
        sim.run(1500)
    assert sim.step == 1500
    text = str(w[0].message)
    for part in ("pairing:", "lucy", "rc = 3 Delta", "not positive definite in 2D", "Wendland",
                 "not a numerical blow-up"):
        assert part in text, text
    step, frac, closest = sim.guards.pairing
    assert step == 1500 and frac > 0.01 and closest < 0.3


def test_a_wendland_liquid_does_not_pair():
    """Wendland C4 at rc = 2.5 Delta (the default): no particle closer than 0.5 Delta in the study."""
    sim = _pairing_sim(sdpd.WendlandC4Kernel, 2.5)
    reports = []
    sim.guards = Guards(report=reports.append)
    sim.run(1500)
    assert reports == [] and sim.guards.pairing[1] == 0.0 and sim.guards.pairing[2] > 0.5


def test_nearest_partners_see_both_ends_of_every_pair():
    rng = np.random.default_rng(4)
    st = sdpd.State(sdpd.Box([6.0, 6.0, 6.0]), rng.uniform(0, 6, (300, 3)))
    nl = sdpd.engine.neighbors.NeighborList(1.5, 0.0)
    perm = nl.sort_permutation(st.box, st.x)
    x = st.x[perm]
    nl.build(st.box, x)
    near2, partner = nearest_partners2(x, st.box.L, 0.0, nl.start, nl.neighbors)
    d = x[:, None, :] - x[None, :, :]
    d -= 6.0 * np.round(d / 6.0)
    r2 = (d ** 2).sum(-1)
    np.fill_diagonal(r2, np.inf)
    r2[r2 >= 1.5 ** 2] = np.inf
    assert np.allclose(near2, r2.min(1)) and np.array_equal(partner[np.isfinite(near2)],
                                                            r2.argmin(1)[np.isfinite(near2)])


def test_scan_particles_finds_the_extremes_and_the_non_finite():
    rng = np.random.default_rng(5)
    n = 1000
    v, f = rng.normal(size=(n, 3)), rng.normal(size=(n, 3))
    inv_m = rng.uniform(0.5, 2.0, n)
    inv_m[:10] = 0.0  # frozen: no acceleration, not in the kinetic energy
    mass = 1.0 / np.where(inv_m > 0, inv_m, 1.0)
    rho = rng.uniform(0.9, 1.1, n)
    s = scan_particles(v, f, inv_m, mass, rho=rho)
    assert s["finite"]
    assert s["v2max"] == (v ** 2).sum(1).max()
    a2 = (f ** 2).sum(1) * inv_m ** 2
    assert s["a2max"] == pytest.approx(a2.max(), rel=1e-15)
    assert s["kinetic_energy"] == pytest.approx(0.5 * (mass * (v ** 2).sum(1))[10:].sum(), rel=1e-12)
    assert s["mass"] == pytest.approx(mass[10:].sum(), rel=1e-12)
    assert s["rho_min"] == rho.min() and s["rho_max"] == rho.max()
    for arr, where in ((v, (17, 1)), (f, (3, 0)), (rho, (5,))):
        for bad in (np.nan, np.inf, -np.inf):
            keep = arr[where]
            arr[where] = bad
            assert not scan_particles(v, f, inv_m, mass, rho=rho)["finite"]
            arr[where] = keep
    v[0, 0] = 1e200  # finite, but its square overflows: not "non-finite", an infinite speed
    s = scan_particles(v, f, inv_m, mass, rho=rho)
    assert s["finite"] and s["v2max"] == np.inf


def test_healthy_runs_pass_every_guard_every_step():
    st = sdpd.fluid_state("square", 10, spacing=1.0, rho0=1.0, kT=0.01, seed=3)
    model = sdpd.IsothermalSDPD(sdpd.WendlandC4Kernel(rc=3.0, dim=2), sdpd.TaitEOS(rho0=1.0, c0=10.0),
                                eta=1.0, kT=0.01)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(dt=0.01), seed=1)
    sim.guards = Guards(pair_period=1)
    sim.run(100)
    assert sim.step == 100


def test_cell_walk_guards_keep_no_list():
    """At skin 0 (DPD's default here) the pair check builds the list and drops it again."""
    st = sdpd.fluid_state("sc", 8, spacing=3 ** (-1 / 3), rho0=3.0, kT=1.0, seed=1)
    sim = sdpd.Simulation(st, DPD(a=25.0, gamma=4.5, kT=1.0, rc=1.0), sdpd.VelocityVerlet(0.04), seed=2)
    assert sim.engine.cell_walk
    sim.guards = Guards(pair_period=5)
    sim.run(20)
    assert not sim.engine.nlist.has_pairs
    assert sim.guards.pairing is None  # DPD's soft particles overlap by design: no pairing report


def test_timestep_guard_follows_the_dt_policy():
    sim, limit = unstable_sim()
    sim.dt_policy = "warn"
    sim.guards = Guards(max_displacement=0, max_kick=0, max_energy_growth=0, stop_distance=0,
                        density_range=None)
    with pytest.warns(sdpd.integrators.timestep.TimeStepWarning, match="viscous"):
        sim.run(1)
    sim.dt_policy = "refuse"
    with pytest.raises(GuardError, match=r"^step 2: viscous time step limit .* exceeded by dt"):
        sim.run(1)


@pytest.mark.parametrize("kwargs", [{"max_displacement": -1.0}, {"max_kick": math.nan},
                                    {"max_energy_growth": 0.5},
                                    {"stop_distance": -1e-6}, {"pair_distance": 0.0},
                                    {"paired_fraction": 1.5}, {"pair_period": 0},
                                    {"pair_period": 2.5}, {"density_range": (2.0, 1.0)}])
def test_guard_parameters_are_validated(kwargs):
    with pytest.raises(ValueError, match="Guards"):
        Guards(**kwargs)


@pytest.mark.parametrize("line, path", [("max_kick = -1.0", "guards.max_kick"),
                                        ("density_range = [2.0, 1.0]", "guards.density_range"),
                                        ("density_range = [0.5]", "guards.density_range"),
                                        ("pair_period = 0", "guards.pair_period"),
                                        ("paired_fraction = 2.0", "guards.paired_fraction"),
                                        ("enabled = 1", "guards.enabled"),
                                        ("max_energy_growth = 1.0", "guards.max_energy_growth"),
                                        ("stop_distanse = 1e-6", "guards.stop_distanse")])
def test_guards_table_is_validated(line, path):
    with pytest.raises(CaseError, match=re.escape(path)):
        loads_case(f"[guards]\n{line}\n")


def test_guards_table_builds_the_guards():
    case = loads_case("[guards]\nmax_kick = 0.5\ndensity = false\npair_period = 7\n")
    g = build_guards(case)
    assert (g.max_kick, g.density_range, g.pair_period, g.max_displacement) == (0.5, None, 7, 1.0)
    assert build_guards(loads_case("[guards]\nenabled = false\n")) is None


def test_cli_unstable_run_stops_with_the_message_and_keeps_a_good_checkpoint(tmp_path, capsys):
    """`sdpd run smoke --dt 0.3` (12.7 x the acoustic limit) with dt_policy = "ignore": unguarded,
    kT goes 0.01, 0.018, 1.24, 1.6e5 at steps 0-3; guarded, the run stops at step 2 and the
    checkpoint (every step) holds step 1, the last state that passed every guard."""
    out = tmp_path / "out"
    args = ["run", "smoke", "--out", str(out), "-q", "--dt", "0.3", "--set", 'integrator.dt_policy="ignore"',
            "--set", "output.thermo_period=1", "--set", "output.trajectory_period=1",
            "--set", "output.checkpoint_period=1"]
    assert main(args) == 1
    err = capsys.readouterr().err
    assert "Traceback" not in err
    line = err.strip().splitlines()[-1]
    assert line.startswith("sdpd: error: step ")
    m = MESSAGE.match(line[len("sdpd: error: "):])
    assert m, line
    step = int(m.group(1))
    assert step <= 3 and "reduce dt" in line
    from sdpd.io import load_checkpoint, read_checkpoint_info
    assert read_checkpoint_info(out / "checkpoint.h5")["step"] == step - 1  # the last good step
    good = load_checkpoint(out / "checkpoint.h5")
    assert kinetic_temperature(good.state) < 10 * 0.01  # not an exploded state
    with gsd.hoomd.open(out / "last_frame.gsd") as f:
        assert int(f[0].configuration.step) == step
    with gsd.hoomd.open(out / "trajectory.gsd") as f:
        assert int(f[-1].configuration.step) == step - 1  # the bad step is not in the trajectory
    log = (out / "run.log").read_text()
    assert "stopped: step" in log and "the last good checkpoint is" in log
    assert json.loads((out / "run.json").read_text())["status"] == "unstable"


def test_cli_blow_up_in_the_first_step_leaves_no_checkpoint(tmp_path, capsys):
    """2D, eta = 10 at 10 x the viscous limit: the kinetic energy grows 12 x in the first step
    (unguarded: kT 0.01, 0.12, 2.5, 59, ...): stopped at step 1, and no checkpoint is written."""
    case = tmp_path / "case.toml"
    case.write_text('seed = 3\nthreads = 1\n[system]\nlattice = "square"\nn = 10\n'
                    '[model]\neta = 10.0\nkT = 0.01\n'
                    '[integrator]\ndt = 0.125\nsteps = 1000\ndt_policy = "ignore"\n'
                    "[output]\nthermo_period = 1\ntrajectory_period = 1\ncheckpoint_period = 1\n")
    out = tmp_path / "out"
    assert main(["run", str(case), "--out", str(out), "-q"]) == 1
    line = capsys.readouterr().err.strip().splitlines()[-1]
    assert line.startswith("sdpd: error: step 1: kinetic energy grew ") and MESSAGE.match(line[13:]), line
    assert "is 10 x the viscous limit" in line
    assert not (out / "checkpoint.h5").exists()
    assert "the last good checkpoint" not in (out / "run.log").read_text()
