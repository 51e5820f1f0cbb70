"""sdpd: smoothed dissipative particle dynamics in Python (Español & Revenga 2003;
Ellero & Español 2018).  The equations of every model are in the project's docs/.

Layers, from the bottom up (no module imports from a layer above it; docs/architecture.md):

    physics, fields, topology, errors   kernels, EOS, noise, fundamental relations; small values
    state, builders                     particle arrays, box, initial states
    engine                              neighbour search, code generation, the pair passes
    models                              pair models (IsothermalSDPD, ThermalSDPD, DPD, ...)
    forces, boundaries                  bonds, body forces, extra pair forces; walls, Lees-Edwards
    integrators, analysis               time stepping; observables and statistics
    simulation                          Simulation: state + model + integrator + forces + operations
    guards, io, config, cli             run checks, writers, loggers, case files, command line
"""
from ._version import __version__  # noqa: E402,F401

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
