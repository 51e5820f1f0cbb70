"""Built-in case files (TOML text), listed by ``sdpd cases`` and run by ``sdpd run NAME``.

``liquid3d`` is the default of ``sdpd run``: a 3D SDPD liquid (Wendland C4 kernel, rc =
2.5 Delta, Tait gamma = 7 with c0 = 10, eta = 1, kT = 0.01, rho0 = 1, Delta = 1, dt = 0.01).
Its scales: sound speed c0 = 10 against a thermal speed sqrt(kT/m) = 0.1 (Mach 0.01, a nearly
incompressible liquid); kinematic viscosity nu = eta/rho0 = 1; dt is 0.4 of the acoustic limit
0.25 Delta/c0.  ``liquid3d_lammps`` is the same liquid with the parameters of the example deck
of LAMMPS's ``pair_style sdpd/taitwater/isothermal`` (Lucy kernel, rc = 3 Delta): with that
kernel the liquid pairs (docs/io.md, "Pairing"), which the run reports as a warning.
``thermal_step3d`` is non-isothermal SDPD (docs/thermal.md); the flow and curved-wall cases are
described in docs/walls-and-flows.md.
"""
from __future__ import annotations

__all__ = ["CASES", "DEFAULT_CASE", "FLOW_CASES", "CURVED_WALL_CASES", "case_text", "case_summary"]

DEFAULT_CASE = "liquid3d"

_LIQUID3D = """\
title = "3D SDPD liquid: Wendland C4 rc = 2.5 Delta, Tait c0 = 10, eta = 1, kT = 0.01"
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
name = "wendland_c4"         # positive definite in 3D: no pairing at this support (docs/io.md, "Pairing")
rc_over_spacing = 2.5        # rc = 2.5 Delta, ~65 neighbours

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

# The parameters of LAMMPS's sdpd/taitwater/isothermal example: the Lucy kernel at rc = 3 Delta
# pairs (about 6% of the particles closer than 0.3 Delta by step 2000; LAMMPS itself, run with
# the same parameters, ends with 6.5%), so the run prints the pairing warning.  For comparisons
# with LAMMPS; not a liquid to measure anything in.
_LIQUID3D_LAMMPS = _LIQUID3D.replace(
    'title = "3D SDPD liquid: Wendland C4 rc = 2.5 Delta, Tait c0 = 10, eta = 1, kT = 0.01"',
    'title = "3D SDPD liquid with the parameters of LAMMPS\'s sdpd/taitwater/isothermal example: Lucy '
    'rc = 3 Delta (pairs: the run warns)"').replace(
    'name = "wendland_c4"         # positive definite in 3D: no pairing at this support (docs/io.md, "Pairing")\n'
    'rc_over_spacing = 2.5        # rc = 2.5 Delta, ~65 neighbours',
    'name = "lucy"                # not positive definite in 3D: the liquid pairs (docs/io.md, "Pairing")\n'
    'rc_over_spacing = 3.0        # rc = 3 Delta, ~113 neighbours').replace(
    'dir = "sdpd-output"', 'dir = "sdpd-output-lammps"')

_LIQUID2D = """\
title = "2D SDPD liquid: Wendland C4 rc = 2.5 Delta, Tait c0 = 10, eta = 1, kT = 0.01 on a hexagonal start"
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
name = "wendland_c4"         # the Lucy kernel at rc = 3 Delta pairs here too (docs/io.md, "Pairing")
rc_over_spacing = 2.5        # ~20 neighbours in 2D

[model]
eta = 1.0                    # 2D shear viscosity [mass/time]; a = 2 eta, b = 0 (docs/model.md)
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
name = "wendland_c4"
rc_over_spacing = 2.5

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

_THERMAL_STEP3D = """\
title = "3D non-isothermal SDPD: relaxation of a temperature step (hot half at 2 T0), energy form"
seed = 3

[system]
lattice = "sc"
n = [32, 12, 12]             # 4,608 particles; the step is along x (periodic: two fronts)
spacing = 1.0
rho0 = 1.0

[eos]
type = "tait"                # the liquid part of U(S, V) = Psi_Tait(V) + C T (docs/thermal.md)
c0 = 10.0
gamma = 7.0

[kernel]
name = "wendland_c4"         # resists the pairing of close particles that Lucy shows in warm liquids
rc_over_spacing = 3.0

[model]
eta = 0.5
kT = 0.005                   # initial Maxwell-Boltzmann velocities at T0

[thermal]
enabled = true
form = "energy"              # E = sum (m v^2/2 + U_i) conserved to round-off
relation = "tait_thermal"
cv = 100.0                   # C = 100 k_B per particle: temperature fluctuations ~10% per particle
kappa = 200.0                # chi = kappa/(rho cv) = 2: the longest mode decays in L^2/(4 pi^2 chi) = 13
T0 = 0.005                   # cold half; thermal speeds as in liquid3d or below (at rc = 3 Delta
T_hot = 0.01                 # hotter liquids pair: docs/io.md, "Pairing"; 0.2% paired here)
profile_bins = 32

[integrator]
dt = 0.01                    # limits: acoustic 0.025, thermal 0.0625 (sdpd.timestep)
steps = 2000

[output]
dir = "sdpd-output-thermal"
thermo_period = 20
trajectory_period = 200
"""

# ---------------------------------------------------------------- flows (docs/walls-and-flows.md)
# Shared choices of the four 2D flow cases: square start with Delta = 1, rho0 = 1 (m = 1), Lucy
# rc = 3 Delta, Tait c0 = 10 and eta = 5 (nu = 5).  Peak speeds ~0.45-0.5 give Ma = 0.05 (review
# Sec. 11: Ma < 0.1 keeps the density within ~0.25% of rho0) and Re = V H/nu
# ~ 3 (laminar).  dt = 0.02 is 0.84 of the acoustic limit 0.25 Delta/(c0 + |v|max) = 0.0238 and
# 0.8 of the viscous one 0.125 Delta^2/nu = 0.025.  kT = 0 (deterministic): the profiles are
# compared with the analytic ones at the input eta, which holds while the square start slides in
# rows; thermal noise (even kT = 0.001, thermal speed 0.03) disorders the particle arrangement
# within t ~ 100-300, and the disordered arrangement has an effective viscosity 5-7% above eta
# (Lucy; the pressure forces carry ~9% of the shear stress), so noisy runs come out that much
# slow (docs/walls-and-flows.md, "Thermal noise and the effective viscosity").  threads = 1: a
# few hundred particles are faster on one thread than on several.
_FLOW_COMMON = """\
seed = 1
threads = 1                  # small 2D system: one thread is fastest

[eos]
type = "tait"
c0 = 10.0                    # Ma = 0.45/10 = 0.05
gamma = 7.0

[kernel]
name = "lucy"
rc_over_spacing = 3.0

[model]
eta = 5.0                    # nu = eta/rho0 = 5 [length^2/time]
kT = 0.0                     # deterministic; with --set model.kT=0.001 the disordered particles
                             # give eta_eff ~ 1.05-1.07 eta (docs/walls-and-flows.md)

[integrator]
dt = 0.02                    # acoustic limit 0.0238, viscous 0.025
"""

_POISEUILLE2D = """\
title = "2D Poiseuille channel: H = 30 Delta between Morris no-slip walls, body force g = 0.02, v_max = g H^2/(8 nu) = 0.45"
""" + _FLOW_COMMON + """\
steps = 7500                 # t = 150 = 8 tau, tau = H^2/(pi^2 nu) = 18.2 (slowest start-up mode)

[system]
lattice = "square"
n = [12, 30]                 # 12 cells along x; 30 fluid layers: H = 30 Delta (rc/H = 0.1); 3 wall layers each side
spacing = 1.0
rho0 = 1.0

[walls]
type = "channel"             # frozen-particle walls at y = 3 and y = 33, both at rest

[flow]
body_force = 0.02            # g along x on the fluid

[profile]
bins = 30                    # one slab per fluid layer
start_fraction = 0.7         # samples from t = 5.7 tau on: the start-up is below 0.4% of v_max

[output]
dir = "sdpd-output-poiseuille"
thermo_period = 50
trajectory_period = 500
"""

_COUETTE2D = """\
title = "2D Couette flow: upper wall moving at U = 0.5, lower wall at rest, H = 30 Delta; wall shear stress = eta U/H = 0.0833"
""" + _FLOW_COMMON + """\
steps = 5500                 # 6 tau, tau = H^2/(pi^2 nu) = 18.2

[system]
lattice = "square"
n = [12, 30]                 # H = 30 Delta
spacing = 1.0
rho0 = 1.0

[walls]
type = "channel"
velocity_hi = 0.5            # U [length/time]: shear rate U/H = 0.0167
force_period = 10            # wall_forces.csv: F_x / L_x on the upper wall -> -eta U/H

[profile]
bins = 30
start_fraction = 0.75

[output]
dir = "sdpd-output-couette"
thermo_period = 50
trajectory_period = 500
"""

_REVERSE_POISEUILLE2D = """\
title = "2D reverse Poiseuille flow: periodic box, +g below L_y/2 and -g above, no walls; peak g L_y^2/(32 nu) = 0.45"
""" + _FLOW_COMMON + """\
steps = 2500                 # t = 50 = 6 tau, tau = (L_y/2)^2/(pi^2 nu) = 8.1

[system]
lattice = "square"
n = [12, 40]                 # L_y = 40 Delta: two streams 20 Delta wide
spacing = 1.0
rho0 = 1.0

[flow]
body_force = 0.045           # g [length/time^2]
forcing = "reverse_poiseuille"

[profile]
bins = 40
start_fraction = 0.5         # samples from 3 tau on

[output]
dir = "sdpd-output-reverse-poiseuille"
thermo_period = 50
trajectory_period = 500
"""

_SHEAR2D = """\
title = "2D Lees-Edwards simple shear: shear rate 0.05 in a periodic 20 x 20 Delta box; -Pyx / shear rate -> eta = 5"
""" + _FLOW_COMMON + """\
steps = 2000                 # t = 40: 8 viscous times L_y^2/(pi^2 nu) (the start is already the steady profile)

[system]
lattice = "square"
n = [20, 20]                 # L_x = L_y = 20 Delta >= 3 (rc + skin) for the sheared neighbour list
spacing = 1.0
rho0 = 1.0

[flow]
shear_rate = 0.05            # velocity jump across the box 0.05 x 20 = 1 (|u| <= 0.5, Ma = 0.05)
initial_shear = true         # start from u_x = 0.05 (y - 10)

[profile]
bins = 20
start_fraction = 0.25

[output]
dir = "sdpd-output-shear"
thermo_period = 10           # thermo.csv column Pyx: the x-momentum flux; its mean = -eta x shear rate
trajectory_period = 500
"""

CASES = {"liquid3d": _LIQUID3D, "liquid3d_lammps": _LIQUID3D_LAMMPS, "liquid2d": _LIQUID2D, "smoke": _SMOKE, "thermal_step3d": _THERMAL_STEP3D}
CASES.update({"poiseuille2d": _POISEUILLE2D, "couette2d": _COUETTE2D,
              "reverse_poiseuille2d": _REVERSE_POISEUILLE2D, "shear2d": _SHEAR2D})
FLOW_CASES = ("poiseuille2d", "couette2d", "reverse_poiseuille2d", "shear2d")

# ---------------------------------------------------------------- curved walls (docs/walls-and-flows.md)
# Circular Couette flow between coaxial cylinders (sdpd.wall_geometry), in the lattice units of the
# flow cases above: Delta = 1, rho0 = 1, Lucy rc = 3 Delta, Tait c0 = 10, eta = 5 (nu = 5), dt = 0.02,
# kT = 0 (deterministic).  Inner solid cylinder R1 = 8 rotating at omega1 = 0.0625 (rim speed 0.5,
# Ma = 0.05, Re = 0.5 x 12/5 = 1.2), outer cylinder R2 = 20 at rest: the steady profile is
# u_theta = A r + B/r (sdpd.wall_geometry.taylor_couette_velocity), A = -omega1 R1^2/(R2^2 - R1^2)
# = -0.0119, B = omega1 R1^2 R2^2/(R2^2 - R1^2) = 4.76; torque on the outer cylinder 4 pi eta B = 299.
# Measured: u_theta within 2.4% (relative L2, 12 rings) of it, outer torque 1.03 x 4 pi eta B;
# ~10 s on one thread.
_TAYLOR_COUETTE2D = """\
title = "2D circular (Taylor-) Couette flow: inner cylinder R1 = 8 Delta rotating at omega1 = 0.0625 (rim speed 0.5), outer R2 = 20 Delta at rest; u_theta = A r + B/r"
seed = 1
threads = 1                  # ~2,100 particles: one thread is fastest

[system]
lattice = "square"           # cut by the two cylinders: fluid ring, solid inner disc, outer annulus
n = 54                       # box 54 Delta >= 2 (R2 + 2 rc) = 52: the outer wall annulus fits
spacing = 1.0
rho0 = 1.0

[eos]
type = "tait"
c0 = 10.0                    # Ma = 0.5/10 = 0.05
gamma = 7.0

[kernel]
name = "lucy"
rc_over_spacing = 3.0        # the gap R2 - R1 = 12 Delta = 4 rc

[model]
eta = 5.0                    # nu = 5
kT = 0.0                     # deterministic

[integrator]
dt = 0.02                    # acoustic limit 0.028, viscous 0.025
steps = 1500                 # t = 30 = 10 tau, tau = (gap/pi)^2/nu = 2.92 (slowest start-up mode)

[walls]
type = "curved"
force_period = 10            # wall_forces.csv and wall_torques.csv (Tz_outer -> 4 pi eta B = 299)

[[walls.cylinder]]
name = "inner"
radius = 8.0                 # R1; centre: the box centre
fluid = "outside"            # an obstacle: a solid disc, the fluid around it
angular_velocity = 0.0625    # omega1 [1/time], counter-clockwise

[[walls.cylinder]]
name = "outer"
radius = 20.0                # R2
fluid = "inside"             # a circular channel: wall annulus R2 .. R2 + 2 rc
angular_velocity = 0.0

[profile]
bins = 12                    # rings of 1 Delta from R1 to R2 (radial_profile.csv)
start_fraction = 0.6         # averaged over t = 6 .. 10 tau

[output]
dir = "sdpd-output-taylor-couette"
thermo_period = 50
trajectory_period = 500
"""

CASES["taylor_couette2d"] = _TAYLOR_COUETTE2D
CURVED_WALL_CASES = ("taylor_couette2d",)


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
