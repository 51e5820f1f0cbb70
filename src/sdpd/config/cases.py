"""Built-in case files, listed by ``sdpd cases`` and run by ``sdpd run NAME``: the TOML files
of ``sdpd/config/builtin/`` (package data), one per case, each with its reasoning in comments.

``liquid3d`` is the default of ``sdpd run``: a 3D SDPD liquid (Wendland C4 kernel, rc =
2.5 Delta, Tait gamma = 7 with c0 = 10, eta = 1, kT = 0.01, rho0 = 1, Delta = 1, dt = 0.01).
Its scales: sound speed c0 = 10 against a thermal speed sqrt(kT/m) = 0.1 (Mach 0.01, a nearly
incompressible liquid); kinematic viscosity nu = eta/rho0 = 1; dt is 0.4 of the acoustic limit
0.25 Delta/c0.  ``liquid3d_lammps`` is the same liquid with the parameters of the example deck
of LAMMPS's ``pair_style sdpd/taitwater/isothermal`` (Lucy kernel, rc = 3 Delta): with that
kernel the liquid pairs (docs/io.md, "Pairing"), which the run reports as a warning.
``thermal_step3d`` is non-isothermal SDPD (docs/thermal.md); the flow and curved-wall cases are
described in docs/walls-and-flows.md, the bodies in docs/colloids.md, the polymer chains
(``polymer3d``, ``polymer_shear2d``) in docs/polymers.md.  ``dpd_water`` is Groot & Warren's DPD water (rho = 3, a = 25,
gamma = 4.5, dt = 0.04, lambda = 0.65) and ``mdpd_slab`` Warren's many-body DPD liquid (A = -40,
B = 25, r_d = 0.75) as a slab between two free surfaces (docs/dpd.md).
"""
from __future__ import annotations

from importlib import resources

__all__ = ["CASES", "DEFAULT_CASE", "FLOW_CASES", "CURVED_WALL_CASES", "BODY_CASES", "POLYMER_CASES", "VISCOELASTIC_CASES", "DPD_CASES",
           "case_text", "case_summary"]

DEFAULT_CASE = "liquid3d"

#: the built-in cases in the order ``sdpd cases`` lists them (each is ``builtin/NAME.toml``)
CASE_NAMES = ("liquid3d", "liquid3d_lammps", "liquid2d", "smoke", "thermal_step3d", "poiseuille2d",
              "couette2d", "reverse_poiseuille2d", "shear2d", "taylor_couette2d", "sedimentation3d", "suspension2d",
              "polymer3d", "polymer_shear2d", "viscoelastic_shear2d", "viscoelastic_poiseuille2d", "dpd_water",
              "mdpd_slab", "water_microchannel")


def _read(name: str) -> str:
    return resources.files(__package__).joinpath("builtin", f"{name}.toml").read_text(encoding="utf-8")


#: name -> TOML text of every built-in case
CASES = {name: _read(name) for name in CASE_NAMES}
#: the planar-wall, driven-flow and Lees-Edwards cases (docs/walls-and-flows.md)
FLOW_CASES = ("poiseuille2d", "couette2d", "reverse_poiseuille2d", "shear2d")
#: the curved-wall cases
CURVED_WALL_CASES = ("taylor_couette2d",)
#: the cases with free rigid bodies (docs/colloids.md)
BODY_CASES = ("sedimentation3d", "suspension2d")
#: the polymer cases (docs/polymers.md)
POLYMER_CASES = ("polymer3d", "polymer_shear2d")
#: the viscoelastic (Oldroyd-B) cases (docs/viscoelastic.md)
VISCOELASTIC_CASES = ("viscoelastic_shear2d", "viscoelastic_poiseuille2d")
#: the DPD-family cases (model.type = "dpd", "mdpd"; docs/dpd.md)
DPD_CASES = ("dpd_water", "mdpd_slab")


def case_text(name: str) -> str:
    """TOML text of a built-in case (KeyError naming the choices otherwise)."""
    try:
        return CASES[name]
    except KeyError:
        raise KeyError(f"no built-in case {name!r}; built-in cases: {', '.join(CASES)}") from None


def case_summary(name: str) -> str:
    """The case's title line."""
    import tomllib
    return tomllib.loads(CASES[name]).get("title", "")
