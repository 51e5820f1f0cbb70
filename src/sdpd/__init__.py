"""sdpd: smoothed dissipative particle dynamics in Python (Español & Revenga 2003;
Ellero & Español 2018).  Equations: ``shared/physics/SDPD-spec.md`` (cited as "spec Sec. n").

Layers, from the bottom up (no module imports from a layer above it):

    kernels, eos, thermodynamics, noise pure functions and small parameter objects
    state, neighbors                    particle arrays, box, neighbour lists
    models                              pair forces (IsothermalSDPD, ...)
    engine                              the single density and force pass, plug-ins generated in
    integrators, timestep, observables  time stepping and measurements
    simulation                          Simulation: state + operations
    io, config, cli                     writers, loggers, case files, command line
"""
__version__ = "0.1.0"

from .physics.kernels import (CubicSplineKernel, Kernel, LucyKernel, QuinticSplineKernel,  # noqa: E402
                      WendlandC2Kernel, WendlandC4Kernel, WendlandC6Kernel)
from .physics.eos import CustomEOS, IdealGasEOS, LinearEOS, TaitEOS  # noqa: E402
from .state import Box, State  # noqa: E402
from .builders.lattice import fluid_state, lattice, maxwell_boltzmann  # noqa: E402
from .physics.thermodynamics import IdealGasParticle, TaitThermalParticle, VanDerWaalsParticle  # noqa: E402
from .models import IsothermalSDPD, PairModel, ThermalSDPD, viscous_coefficients  # noqa: E402
from .integrators.schemes import ThermalSplitting, VelocityVerlet  # noqa: E402
from .integrators.timestep import TimeStepError, check_timestep, timestep_limits  # noqa: E402
from .simulation import Simulation, SimulationError  # noqa: E402

__all__ = [
    "Kernel", "LucyKernel", "CubicSplineKernel", "QuinticSplineKernel", "WendlandC2Kernel",
    "WendlandC4Kernel", "WendlandC6Kernel", "TaitEOS", "LinearEOS", "IdealGasEOS", "CustomEOS",
    "Box", "State", "fluid_state", "lattice", "maxwell_boltzmann", "IsothermalSDPD", "PairModel",
    "viscous_coefficients", "VelocityVerlet", "timestep_limits", "IdealGasParticle",
    "TaitThermalParticle", "VanDerWaalsParticle", "ThermalSDPD", "ThermalSplitting", "check_timestep", "TimeStepError",
    "Simulation", "SimulationError",
]

from .io import GSDWriter, ThermoLogger, read_state, write_state  # noqa: E402
__all__ += ["GSDWriter", "ThermoLogger", "read_state", "write_state"]
from .guards import GuardError, Guards, PairingWarning  # noqa: E402
__all__ += ["Guards", "GuardError", "PairingWarning"]
