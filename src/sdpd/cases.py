"""Built-in case files (TOML text), listed by ``sdpd cases`` and run by ``sdpd run NAME``.

``liquid3d`` is the default of ``sdpd run``: the LAMMPS-comparable 3D SDPD liquid of
``shared/peers/lammps/sdpd3d.in`` (Lucy kernel rc = 3 Delta, Tait gamma = 7 with c0 = 10,
eta = 1, kT = 0.01, rho0 = 1, Delta = 1, dt = 0.01).  Its scales: sound speed c0 = 10 against a
thermal speed sqrt(kT/m) = 0.1 (Mach 0.01, a nearly incompressible liquid); kinematic
viscosity nu = eta/rho0 = 1; dt is 0.13 of the acoustic limit 0.25 Delta/c0 (spec Sec. 11.1).
"""
from __future__ import annotations

__all__ = ["CASES", "DEFAULT_CASE", "case_text", "case_summary"]

DEFAULT_CASE = "liquid3d"

_LIQUID3D = """\
title = "3D SDPD liquid: Lucy rc = 3 Delta, Tait c0 = 10, eta = 1, kT = 0.01 (LAMMPS sdpd3d.in parameters)"
seed = 1
threads = 0                  # 0 = every core numba sees

[system]
lattice = "sc"               # simple cubic start, relaxes to a liquid within a few sound-crossing times
n = 26                       # 26^3 = 17,576 particles, box side 26 Delta
spacing = 1.0                # Delta [length]
rho0 = 1.0                   # [mass/length^3]; particle mass m = rho0 Delta^3 = 1

[eos]
type = "tait"                # P = (rho0 c0^2/gamma) [(rho/rho0)^gamma - 1]
c0 = 10.0                    # [length/time]
gamma = 7.0

[kernel]
name = "lucy"
rc_over_spacing = 3.0        # rc = 3 Delta, ~113 neighbours

[model]
eta = 1.0                    # shear viscosity [mass/(length time)]; nu = eta/rho0 = 1
zeta = 0.0
kT = 0.01                    # thermal speed sqrt(kT/m) = 0.1 = c0/100

[integrator]
dt = 0.01                    # acoustic limit 0.25 Delta/c0 = 0.025
steps = 2000                 # t = 20: 8 sound-crossing times of the box

[output]
dir = "sdpd-output"
thermo_period = 20
trajectory_period = 200
"""

_LIQUID2D = """\
title = "2D SDPD liquid: Lucy rc = 3 Delta, Tait c0 = 10, eta = 1, kT = 0.01 on a hexagonal start"
seed = 1

[system]
lattice = "hexagonal"
n = [100, 58]                # 11,600 particles in a near-square box (100 x 100.5 Delta)
spacing = 1.0
rho0 = 1.0

[eos]
type = "tait"
c0 = 10.0
gamma = 7.0

[kernel]
name = "lucy"
rc_over_spacing = 3.0        # ~28 neighbours in 2D

[model]
eta = 1.0                    # 2D shear viscosity [mass/time]; a = 2 eta, b = 0 (spec Sec. 5.1)
kT = 0.01

[integrator]
dt = 0.01
steps = 2000

[output]
dir = "sdpd-output-2d"
thermo_period = 20
trajectory_period = 200
"""

_SMOKE = """\
title = "Smoke test: 1,000 particles, 200 steps (a few seconds after compilation)"
seed = 7

[system]
lattice = "sc"
n = 10

[kernel]
name = "lucy"
rc_over_spacing = 3.0

[model]
eta = 1.0
kT = 0.01

[integrator]
dt = 0.01
steps = 200

[output]
dir = "sdpd-output-smoke"
thermo_period = 10
trajectory_period = 50
"""

CASES = {"liquid3d": _LIQUID3D, "liquid2d": _LIQUID2D, "smoke": _SMOKE}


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
