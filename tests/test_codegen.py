"""The generated pair passes: rendered from the Mako templates with explicit flags.

Golden files (``tests/data/golden/*.py.txt``) hold six rendered modules in full, so a change of
the generated code shows in review as a diff; ``GOLDEN_DIGESTS`` covers all 30 variants (every
dimension x pair source x Lees-Edwards x scalar channels x split).  The rendered code of every
variant was checked, token for token (docstrings aside), against the modules of the previous
string-substitution generator when the templates replaced it.  Regenerate after an intended
change with ``python tests/test_codegen.py --write``.
"""
import hashlib
import itertools
import json
import os
import sys

import pytest

from sdpd.engine.codegen import PassVariant, reachable_modules, render_passes
from sdpd.models.isothermal import isothermal_pair
from sdpd.physics.kernels import lucy_f, lucy_w

GOLDEN = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data", "golden")
DIGESTS = os.path.join(GOLDEN, "digests.json")
MODES = {"list": ("list", False), "cell_walk": ("cell", False), "lees_edwards": ("list", True)}
CHANNELS = ((0, False), (0, True), (1, False), (2, True))


def variants():
    """(file name, source) of every rendered variant."""
    for dim, mode in itertools.product((2, 3), MODES):
        walk, le = MODES[mode]
        for k, (n_scalar, split) in enumerate(CHANNELS):
            dens, force = render_passes(lucy_w, lucy_f, isothermal_pair,
                                        PassVariant(dim, walk, le, n_scalar, split))
            if k == 0:
                yield f"density_{dim}d_{mode}", dens
            yield f"force_{dim}d_{mode}_s{n_scalar}{'_split' if split else ''}", force


def _digest(src):
    return hashlib.sha256(src.encode()).hexdigest()


def test_rendered_sources_are_the_golden_ones():
    with open(DIGESTS) as fh:
        want = json.load(fh)
    got = dict(variants())
    assert sorted(got) == sorted(want)
    for name, src in got.items():
        path = os.path.join(GOLDEN, name + ".py.txt")
        if os.path.exists(path):
            with open(path) as fh:
                assert src == fh.read(), name
        assert _digest(src) == want[name], name
        compile(src, name, "exec")  # valid Python


def test_variant_flags_are_checked():
    for bad in (dict(dim=1), dict(walk="tree"), dict(walk="cell", lees_edwards=True), dict(n_scalar=-1),
                dict(n_scalar=True), dict(split=1)):
        with pytest.raises(ValueError):
            PassVariant(**bad)
    with pytest.raises(TypeError):
        render_passes(lucy_w, lucy_f, isothermal_pair, {"dim": 3})


def test_a_missing_flag_raises_in_every_python_mode():
    from sdpd.engine import codegen
    with pytest.raises(NameError):
        codegen._template("density.mako").render(kw_mod="sdpd.physics.kernels", kw="lucy_w", dim=3, walk="list")


def test_the_cache_key_covers_what_a_pass_can_inline():
    """The generated module's name hashes the modules it reaches by import: the plug-ins and what
    they call, not the command line or the writers."""
    _, force = render_passes(lucy_w, lucy_f, isothermal_pair, PassVariant(3, "cell"))
    mods = reachable_modules(force)
    for needed in ("sdpd.physics.kernels", "sdpd.physics.noise", "sdpd.models.isothermal",
                   "sdpd.engine.cell_walk", "sdpd.engine.slab_queue"):
        assert needed in mods
    assert not [m for m in mods if m.startswith(("sdpd.cli", "sdpd.io", "sdpd.config", "sdpd.simulation"))]


def test_two_stage_cell_walk_and_two_dimensional_passes():
    """What the flags change, by construction: 2D has no z separation, the cell walk no list."""
    dens, force = render_passes(lucy_w, lucy_f, isothermal_pair, PassVariant(2, "cell", False, 1, False))
    assert "d2 = 0.0  # 2D" in force and "vi2 - v[j, 2]" not in force
    assert "nbr" not in force and "stage 2" in force and "grid, cap" in dens
    _, le = render_passes(lucy_w, lucy_f, isothermal_pair, PassVariant(3, "list", True))
    assert le.count("vi0 - v[j, 0] - sy * le_vel") == 3  # the three force functions
    _, tab = render_passes(lucy_w, lucy_f, isothermal_pair, PassVariant(3, "list", table=True))
    assert tab.count("aux, tab, p, L") == 3 and tab.count("pt, aux, tab, i, j") == 3


if __name__ == "__main__" and "--write" in sys.argv:
    got = dict(variants())
    with open(DIGESTS, "w") as fh:
        json.dump({k: _digest(v) for k, v in sorted(got.items())}, fh, indent=1)
        fh.write("\n")
    for name in os.listdir(GOLDEN):
        if name.endswith(".py.txt"):
            with open(os.path.join(GOLDEN, name), "w") as fh:
                fh.write(got[name[: -len(".py.txt")]])
    print(f"wrote {DIGESTS}")
