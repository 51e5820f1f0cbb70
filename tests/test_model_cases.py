"""Every model from a case file: ``[model] type = "dpd" | "mdpd" | "dpde"`` with the DPD family's
[system] (a box at a number density, types by fractions) and the per-type-pair entries
[[model.pair]] (sdpd.config.dpd_family; docs/case-files.md)."""
import copy
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as hst

import sdpd
from sdpd.config import CaseError, build_simulation, case_to_toml, loads_case
from sdpd.config.dpd_family import type_counts
from sdpd.config.schema import DPD_MODELS, DPD_SYSTEM, PAIR_KEYS
from sdpd.experiments.common import random_fluid_state
from sdpd.models import DPD, EnergyConservingDPD, ManyBodyDPD

DPD_TWO_TYPES = """
seed = 5
[system]
box = [6.0, 6.0, 7.0]
types = ["W", "O"]
fractions = [0.75, 0.25]
[model]
type = "dpd"
kT = 1.0
a = 25.0
gamma = 4.5
[[model.pair]]
types = ["O", "W"]
a = 40.0
[[model.pair]]
types = ["O", "O"]
gamma = 3.0
[integrator]
dt = 0.04
lam = 0.65
steps = 10
"""

MDPD_SLAB = """
seed = 2
[system]
box = [5.0, 5.0, 12.0]
density = 6.0
start = "lattice"
slab = [3.0, 9.0]
[model]
type = "mdpd"
A = -40.0
B = 25.0
r_d = 0.75
gamma = 4.5
[integrator]
dt = 0.005
steps = 10
"""

DPDE = """
seed = 3
[system]
box = [5.0, 5.0, 5.0]
[model]
type = "dpde"
a = 25.0
gamma = 4.5
kappa = 1.0
heat_capacity = 100.0
[integrator]
dt = 0.01
steps = 10
"""


def error_of(text):
    with pytest.raises(CaseError) as info:
        loads_case(text, source="c.toml")
    return str(info.value)


@pytest.mark.parametrize("text", [DPD_TWO_TYPES, MDPD_SLAB, DPDE])
def test_dpd_family_cases_round_trip(text):
    case = loads_case(text)
    written = case_to_toml(case)
    assert loads_case(written) == case
    for table in ("eos", "kernel", "thermal", "walls", "flow", "profile"):
        assert table not in case and f"[{table}]" not in written


def test_dpd_case_builds_the_mixture():
    case = loads_case(DPD_TWO_TYPES)
    sim = build_simulation(case)
    st, m = sim.state, sim.model
    assert isinstance(m, DPD) and m.kT == 1.0 and m.rc == 1.0 and not m.uses_pair_table
    assert m.params[("W", "W")] == {"a": 25.0, "gamma": 4.5}
    assert m.params[("W", "O")] == {"a": 40.0, "gamma": 4.5}
    assert m.params[("O", "O")] == {"a": 25.0, "gamma": 3.0}
    assert st.N == round(3.0 * 6 * 6 * 7) and st.type_names == ("W", "O")
    assert np.bincount(st.type).tolist() == type_counts([0.75, 0.25], 2, st.N).tolist()
    assert (sim.integrator.dt, sim.integrator.lam) == (0.04, 0.65)
    assert np.allclose(st.mass, 1.0)
    assert sdpd.analysis.observables.kinetic_temperature(st) == pytest.approx(1.0)
    # deterministic from the seed: the same case gives the same state, another seed another one
    again = build_simulation(loads_case(DPD_TWO_TYPES)).state
    assert np.array_equal(again.x, st.x) and np.array_equal(again.type, st.type)
    other = build_simulation(loads_case(DPD_TWO_TYPES.replace("seed = 5", "seed = 6"))).state
    assert not np.array_equal(other.type, st.type)
    sim.run(10)
    assert np.isfinite(sim.state.v).all()


def test_one_type_case_is_the_python_api_run_bit_for_bit():
    """A one-type random start is random_fluid_state's; the run equals the API run."""
    text = DPD_TWO_TYPES.replace('types = ["W", "O"]\nfractions = [0.75, 0.25]\n', "")
    text = text[: text.index("[[model.pair]]")] + text[text.index("[integrator]"):]
    sim = build_simulation(loads_case(text))
    st = random_fluid_state((6.0, 6.0, 7.0), 3.0, 1.0, seed=5)
    ref = sdpd.Simulation(st, DPD(a=25.0, gamma=4.5, kT=1.0, rc=1.0), sdpd.VelocityVerlet(0.04, 0.65), seed=5)
    assert np.array_equal(sim.state.x, ref.state.x)
    sim.run(20)
    ref.run(20)
    assert np.array_equal(sim.state.x, ref.state.x) and np.array_equal(sim.state.v, ref.state.v)


def test_fractions_by_largest_remainder():
    assert type_counts(None, 3, 10).tolist() == [4, 3, 3]
    assert type_counts([0.5, 0.3, 0.2], 3, 7).tolist() == [4, 2, 1]
    assert type_counts([1.0, 0.0], 2, 5).tolist() == [5, 0]
    assert type_counts([2, 1, 1], 3, 101).sum() == 101


def test_32_type_case_uses_the_pair_table():
    """32 types: model.a / model.gamma for every pair, two pairs overridden (LAMMPS's
    pair_coeff * * then pair_coeff i j); the model takes the table path."""
    names = [f"T{k}" for k in range(32)]
    text = (f"[system]\nbox = [6.0, 6.0, 6.0]\ntypes = {names!r}\n".replace("'", '"')
            + '[model]\ntype = "dpd"\na = 25.0\ngamma = 4.5\n'
            + '[[model.pair]]\ntypes = ["T3", "T17"]\na = 50.0\n'
            + '[[model.pair]]\ntypes = ["T31", "T31"]\ngamma = 1.0\n'
            + "[integrator]\ndt = 0.02\nsteps = 5\n")
    sim = build_simulation(loads_case(text))
    m = sim.model
    assert m.n_types == 32 and m.uses_pair_table
    tab = m.pair_table(0.02)
    assert tab[3 * 32 + 17, 0] == tab[17 * 32 + 3, 0] == 50.0 and tab[3 * 32 + 16, 0] == 25.0
    assert tab[31 * 32 + 31, 1] == 1.0 and tab[0, 1] == 4.5
    assert sorted(set(sim.state.type.tolist())) == list(range(32))
    sim.run(5)


def test_mdpd_slab_case_builds_a_lattice_slab():
    case = loads_case(MDPD_SLAB)
    sim = build_simulation(case)
    m, st = sim.model, sim.state
    assert isinstance(m, ManyBodyDPD) and (m.B, m.r_d) == (25.0, 0.75)
    assert m.params[("A", "A")] == {"A": -40.0, "gamma": 4.5}
    cells = [round(5.0 * 6 ** (1 / 3)), round(5.0 * 6 ** (1 / 3)), round(6.0 * 6 ** (1 / 3))]
    assert st.N == math.prod(cells)
    z = np.sort(np.unique(np.round(st.x[:, 2], 9)))
    assert z.size == cells[2] and 3.0 < z[0] and z[-1] < 9.0
    assert np.allclose(np.diff(z), 6.0 / cells[2])
    sim.run(10)


def test_dpde_case_builds_energy_conserving_dpd():
    case = loads_case(DPDE)
    assert "lam" not in case["integrator"]
    sim = build_simulation(case)
    m = sim.model
    assert isinstance(m, EnergyConservingDPD) and (m.a, m.gamma, m.kappa, m.C) == (25.0, 4.5, 1.0, 100.0)
    assert type(sim.integrator).__name__ == "ThermalSplitting"
    assert np.allclose(sim.state.extra["U"], 100.0)  # u = C T0, T0 = kT / kB
    E0 = m.total_energy(sim.state)
    sim.run(10)
    assert abs(m.total_energy(sim.state) / E0 - 1) < 1e-4


def test_time_step_is_checked_against_the_models_own_limits():
    msg = error_of_build(DPD_TWO_TYPES.replace("dt = 0.04", "dt = 0.1"))
    assert msg.startswith("integrator.dt:") and "acoustic" in msg
    msg = error_of_build(MDPD_SLAB.replace("dt = 0.005", "dt = 0.03"))
    assert msg.startswith("integrator.dt:")
    text = DPD_TWO_TYPES.replace("dt = 0.04", "dt = 0.1").replace("lam = 0.65", 'lam = 0.65\ndt_policy = "warn"')
    with pytest.warns(Warning):
        build_simulation(loads_case(text))


def error_of_build(text):
    with pytest.raises(CaseError) as info:
        build_simulation(loads_case(text))
    return str(info.value)


@pytest.mark.parametrize("text, path, what", [
    # a pair without a value, and without a default
    ('[system]\nbox = [5.0, 5.0, 5.0]\ntypes = ["W", "O"]\n[model]\ntype = "dpd"\ngamma = 4.5\n'
     '[[model.pair]]\ntypes = ["W", "W"]\na = 25.0\n[[model.pair]]\ntypes = ["O", "O"]\na = 25.0\n',
     "model.a", "('W', 'O')"),
    ('[system]\nbox = [5.0, 5.0, 5.0]\n[model]\ntype = "dpd"\na = 25.0\n', "model.gamma", "('A', 'A')"),
    # an unknown type, a pair set twice, a pair of three
    ('[system]\nbox = [5.0, 5.0, 5.0]\ntypes = ["W", "O"]\n[model]\ntype = "dpd"\na = 25.0\ngamma = 4.5\n'
     '[[model.pair]]\ntypes = ["W", "X"]\na = 1.0\n', "model.pair[0].types", "unknown type 'X'"),
    ('[system]\nbox = [5.0, 5.0, 5.0]\ntypes = ["W", "O"]\n[model]\ntype = "dpd"\na = 25.0\ngamma = 4.5\n'
     '[[model.pair]]\ntypes = ["W", "O"]\na = 1.0\n[[model.pair]]\ntypes = ["O", "W"]\na = 2.0\n',
     "model.pair[1].types", "already set by model.pair[0]"),
    ('[system]\nbox = [5.0, 5.0, 5.0]\n[model]\ntype = "dpd"\na = 25.0\ngamma = 4.5\n'
     '[[model.pair]]\ntypes = ["A", "A", "A"]\na = 1.0\n', "model.pair[0].types", "two type names"),
    ('[system]\nbox = [5.0, 5.0, 5.0]\n[model]\ntype = "dpd"\na = 25.0\ngamma = 4.5\n'
     '[[model.pair]]\na = 1.0\n', "model.pair[0].types", "required"),
    # negative friction, per pair and as the default
    ('[system]\nbox = [5.0, 5.0, 5.0]\n[model]\ntype = "dpd"\na = 25.0\ngamma = 4.5\n'
     '[[model.pair]]\ntypes = ["A", "A"]\ngamma = -1.0\n', "model.pair[0].gamma", ">= 0"),
    ('[system]\nbox = [5.0, 5.0, 5.0]\n[model]\ntype = "dpd"\na = 25.0\ngamma = -4.5\n', "model.gamma", ">= 0"),
    # a parameter of another model, a key of another pair model, an SDPD table
    ('[system]\nbox = [5.0, 5.0, 5.0]\n[model]\ntype = "dpd"\na = 25.0\ngamma = 4.5\neta = 1.0\n',
     "model.eta", 'a key of model.type = "sdpd", not of "dpd"'),
    ('[system]\nbox = [5.0, 5.0, 5.0]\n[model]\ntype = "dpd"\nA = -40.0\ngamma = 4.5\n',
     "model.A", 'a key of model.type = "mdpd", not of "dpd"'),
    ('[model]\neta = 1.0\na = 25.0\n', "model.a", 'not of "sdpd"'),
    ('[model]\neta = 1.0\n[[model.pair]]\ntypes = ["A", "A"]\na = 1.0\n', "model.pair", 'not of "sdpd"'),
    ('[system]\nbox = [5.0, 5.0, 5.0]\n[model]\ntype = "dpd"\na = 25.0\ngamma = 4.5\n[eos]\nc0 = 10.0\n',
     "eos", 'is for model.type = "sdpd"'),
    ('[system]\nbox = [5.0, 5.0, 5.0]\n[model]\ntype = "mdpd"\nA = -40.0\ngamma = 4.5\n[kernel]\nrc = 1.0\n',
     "kernel", "model.rc"),
    ('[system]\nbox = [5.0, 5.0, 5.0]\n[model]\ntype = "dpde"\na = 25.0\ngamma = 4.5\n[thermal]\nkappa = 1.0\n',
     "thermal", "in [model]"),
    ('[system]\nbox = [5.0, 5.0, 5.0]\nn = 10\n[model]\ntype = "dpd"\na = 25.0\ngamma = 4.5\n',
     "system.n", "system.box and system.density"),
    ('[system]\nbox = [5.0, 5.0, 5.0]\n', "system.box", "DPD-family"),
    # the DPD family's [system]
    ('[model]\ntype = "dpd"\na = 25.0\ngamma = 4.5\n', "system.box", "required"),
    ('[system]\nbox = [5.0, 5.0, 5.0, 5.0]\n[model]\ntype = "dpd"\na = 25.0\ngamma = 4.5\n', "system.box",
     "2 or 3"),
    ('[system]\nbox = [2.0, 5.0, 5.0]\n[model]\ntype = "dpd"\na = 25.0\ngamma = 4.5\n', "system.box",
     "2 (rc + skin)"),
    ('[system]\nbox = [5.0, 5.0, 5.0]\ntypes = ["W", "W"]\n[model]\ntype = "dpd"\na = 25.0\ngamma = 4.5\n',
     "system.types", "distinct"),
    ('[system]\nbox = [5.0, 5.0, 5.0]\ntypes = ["W-1"]\n[model]\ntype = "dpd"\na = 25.0\ngamma = 4.5\n',
     "system.types", "not a valid name"),
    ('[system]\nbox = [5.0, 5.0, 5.0]\ntypes = ["W", "O"]\nfractions = [1.0]\n[model]\ntype = "dpd"\n'
     'a = 25.0\ngamma = 4.5\n', "system.fractions", "one fraction per type"),
    ('[system]\nbox = [5.0, 5.0, 5.0]\ntypes = ["W", "O"]\nfractions = [1.0, -0.5]\n[model]\ntype = "dpd"\n'
     'a = 25.0\ngamma = 4.5\n', "system.fractions", ">= 0"),
    ('[system]\nbox = [5.0, 5.0, 5.0]\nslab = [2.0, 6.0]\n[model]\ntype = "dpd"\na = 25.0\ngamma = 4.5\n',
     "system.slab", "hi <= 5"),
    ('[system]\nbox = [5.0, 5.0, 5.0]\ndensity = 0.01\n[model]\ntype = "dpd"\na = 25.0\ngamma = 4.5\n',
     "system.density", "at least 2"),
    ('[system]\nbox = [5.0, 5.0, 5.0]\ndensity = -3.0\n[model]\ntype = "dpd"\na = 25.0\ngamma = 4.5\n',
     "system.density", "> 0"),
    # model-specific cross-checks
    ('[system]\nbox = [5.0, 5.0, 5.0]\n[model]\ntype = "mdpd"\nA = -40.0\ngamma = 4.5\nr_d = 1.0\n',
     "model.r_d", "smaller than model.rc"),
    ('[system]\nbox = [5.0, 5.0, 5.0]\n[model]\ntype = "mdpd"\nA = -40.0\ngamma = 4.5\nB = 0.0\n',
     "model.B", "> 0"),
    ('[system]\nbox = [5.0, 5.0, 5.0]\n[model]\ntype = "dpde"\ngamma = 4.5\n', "model.a", "required"),
    ('[system]\nbox = [5.0, 5.0, 5.0]\ntypes = ["A", "B"]\n[model]\ntype = "dpde"\na = 25.0\ngamma = 4.5\n',
     "system.types", "one particle type"),
    ('[system]\nbox = [5.0, 5.0, 5.0]\n[model]\ntype = "dpde"\na = 25.0\ngamma = 4.5\n[[model.pair]]\n'
     'types = ["A", "A"]\na = 1.0\n', "model.pair", 'not of "dpde"'),
    ('[system]\nbox = [5.0, 5.0, 5.0]\n[model]\ntype = "dpde"\na = 25.0\ngamma = 4.5\n[integrator]\nlam = 0.65\n',
     "integrator.lam", "ThermalSplitting"),
    ('[model]\ntype = "dpdx"\n', "model.type", "did you mean 'dpd'"),
])
def test_bad_dpd_family_cases_name_the_key(text, path, what):
    msg = error_of(text)
    lines = msg.splitlines()
    assert len(lines) == 1, msg  # one problem, one line
    assert msg.startswith(f"c.toml: {path}:"), msg
    assert what in msg, msg


# ----------------------------------------------------------------------------- property-based
BASES = {"dpd": DPD_TWO_TYPES, "mdpd": MDPD_SLAB, "dpde": DPDE}


def _keys(mtype):
    out = [("system", k, key) for k, key in DPD_SYSTEM.items()]
    out += [("model", k, key) for k, key in DPD_MODELS[mtype].items() if k != "type"]
    out += [("model.pair[0]", k, key) for k, key in PAIR_KEYS.get(mtype, {}).items()]
    return out


def _bad_value(draw, key):
    kind = key.kind
    if kind == "float":
        if key.minimum is not None and draw(hst.booleans()):
            return key.minimum - draw(hst.floats(0 if key.exclusive else 1e-6, 1e3))
        return draw(hst.one_of(hst.text(max_size=4), hst.booleans(), hst.sampled_from([math.nan, math.inf]),
                               hst.lists(hst.floats(0, 1), max_size=2)))
    if kind == "floats":
        return draw(hst.one_of(hst.floats(allow_nan=False), hst.text(max_size=3), hst.just([]),
                               hst.lists(hst.booleans(), min_size=1, max_size=2)))
    if kind == "strs":
        return draw(hst.one_of(hst.integers(), hst.just([]), hst.lists(hst.integers(), min_size=1, max_size=2),
                               hst.lists(hst.sampled_from(["a b", "x-y", ""]), min_size=1, max_size=2)))
    if kind == "str":
        return draw(hst.one_of(hst.integers(), hst.text(max_size=6).filter(lambda v: v not in (key.choices or ()))))
    return draw(hst.one_of(hst.integers(), hst.text(max_size=3)))  # bool


@hst.composite
def bad_dpd_cases(draw):
    import tomllib
    mtype = draw(hst.sampled_from(sorted(BASES)))
    data = tomllib.loads(BASES[mtype])
    if mtype != "dpde":
        data["model"].setdefault("pair", [{"types": ["A", "A"] if mtype == "mdpd" else ["W", "O"], "gamma": 4.0}])
    table, name, key = draw(hst.sampled_from(_keys(mtype)))
    if draw(hst.booleans()):  # an unknown key
        name = draw(hst.from_regex(r"[a-z][a-z0-9_]{0,8}", fullmatch=True).filter(
            lambda n: n not in DPD_SYSTEM and all(n not in k for k in DPD_MODELS.values())
            and n not in ("pair", "types", "a", "A", "gamma")))
        value = 1
    else:
        value = _bad_value(draw, key)
    target = data["model"]["pair"][0] if table == "model.pair[0]" else data[table]
    target[name] = value
    return data, f"{table}.{name}"


@settings(max_examples=200, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(bad=bad_dpd_cases())
def test_every_bad_dpd_family_key_is_refused_naming_its_path(bad):
    from sdpd.config import validate_case
    data, path = bad
    with pytest.raises(CaseError) as info:
        validate_case(copy.deepcopy(data), "c.toml")
    assert any(f": {path}" in ln for ln in str(info.value).splitlines()), (path, str(info.value))


def test_the_bases_are_valid():
    from sdpd.config import validate_case
    import tomllib
    for mtype, text in BASES.items():
        data = tomllib.loads(text)
        if mtype != "dpde":
            data["model"]["pair"] = [{"types": ["A", "A"] if mtype == "mdpd" else ["W", "O"], "gamma": 4.0}]
        validate_case(data)


def test_help_lists_the_dpd_family_keys():
    from sdpd.config import schema_help
    text = schema_help()
    for k in ("system.box (dpd family)", "model.a (dpd)", "model.B (mdpd)", "model.heat_capacity (dpde)",
              "model.pair[k].types (dpd)", "model.type"):
        assert k in text, k


def test_the_examples_of_the_case_files_doc_build():
    """The three DPD-family examples of docs/case-files.md validate and build."""
    import os
    import re
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "docs", "case-files.md")
    text = open(path, encoding="utf-8").read()
    part = text[text.index("## The DPD family"):text.index("## Validation")]
    blocks = re.findall(r"```toml\n(.*?)```", part, re.S)
    assert len(blocks) == 3
    kinds = []
    for block in blocks:
        sim = build_simulation(loads_case(block, "docs"))
        kinds.append(type(sim.model).__name__)
    assert kinds == ["DPD", "ManyBodyDPD", "EnergyConservingDPD"]
