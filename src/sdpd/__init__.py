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

# kernels, equations of state, fundamental relations
from .physics.kernels import (CubicSplineKernel, Kernel, LucyKernel, QuinticSplineKernel,  # noqa: E402
                              WendlandC2Kernel, WendlandC4Kernel, WendlandC6Kernel)
from .physics.eos import CustomEOS, IdealGasEOS, LinearEOS, TaitEOS  # noqa: E402
from .physics.thermodynamics import IdealGasParticle, TaitThermalParticle, VanDerWaalsParticle  # noqa: E402
# particles and initial states
from .state import Box, State  # noqa: E402
from .topology import Topology  # noqa: E402
from .builders.lattice import fluid_state, lattice, maxwell_boltzmann  # noqa: E402
# pair models
from .models import (DPD, CentralSDPD, DPDParameters, EnergyConservingDPD, IsothermalSDPD, ManyBodyDPD,  # noqa: E402
                     PairModel, ThermalSDPD, viscous_coefficients)
from .models.wall_sdpd import WallSDPD  # noqa: E402
from .models.spin import SpinSDPD  # noqa: E402
from .models.wall_variants import WallCentralSDPD, WallSpinSDPD  # noqa: E402
from .models.viscoelastic import OldroydBSDPD, ConformationError  # noqa: E402
# forces beside the model
from .forces import (AngleForce, BodyForce, BondForce, FENEBond, Force, HarmonicAngle,  # noqa: E402
                     HarmonicBond, PairForce, ReversePoiseuilleForce)
# walls and boundaries
from .boundaries.walls import Channel, WallForceLogger, channel_state  # noqa: E402
from .boundaries.curved import (CurvedWalls, CylinderWall, SphereWall, WallTorqueLogger,  # noqa: E402
                                pipe_state, taylor_couette_state)
from .boundaries.lees_edwards import LeesEdwards  # noqa: E402
from .boundaries.oscillatory_shear import HomogeneousShearForce, OscillatoryLeesEdwards  # noqa: E402
# integrators, time step, observables
from .integrators.schemes import ThermalSplitting, VelocityVerlet  # noqa: E402
from .integrators.spin import SpinVerlet  # noqa: E402
from .integrators.viscoelastic import ViscoelasticVerlet  # noqa: E402
from .integrators.timestep import TimeStepError, check_timestep, timestep_limits  # noqa: E402
from .analysis.observables import RingMeanFlow, ShearFlow, SlabMeanFlow  # noqa: E402
# the simulation
from .simulation import Simulation, SimulationError, get_num_threads, set_num_threads  # noqa: E402
# guards, writers, loggers, state files, checkpoints
from .guards import GuardError, Guards, PairingWarning  # noqa: E402
from .io import (GSDWriter, H5MDWriter, ThermoLogger, VTKWriter, load_checkpoint, read_state,  # noqa: E402
                 save_checkpoint, write_state)
from .io.profiles import ProfileLogger  # noqa: E402
from .io.radial_profiles import RadialProfileLogger  # noqa: E402
# case files and units
from .config import build_simulation, load_case  # noqa: E402
from .config.units import UnitSystem, flow_report, si_case  # noqa: E402

__all__ = [
    "__version__",
    # kernels, equations of state, fundamental relations
    "Kernel", "LucyKernel", "CubicSplineKernel", "QuinticSplineKernel", "WendlandC2Kernel",
    "WendlandC4Kernel", "WendlandC6Kernel", "TaitEOS", "LinearEOS", "IdealGasEOS", "CustomEOS",
    "IdealGasParticle", "TaitThermalParticle", "VanDerWaalsParticle",
    # particles and initial states
    "Box", "State", "Topology", "fluid_state", "lattice", "maxwell_boltzmann",
    # pair models
    "PairModel", "IsothermalSDPD", "CentralSDPD", "viscous_coefficients", "ThermalSDPD", "WallSDPD", "SpinSDPD", "WallCentralSDPD",
    "WallSpinSDPD", "OldroydBSDPD", "ConformationError", "DPD",
    "DPDParameters", "ManyBodyDPD", "EnergyConservingDPD",
    # forces beside the model
    "Force", "BodyForce", "ReversePoiseuilleForce", "BondForce", "AngleForce", "HarmonicBond",
    "FENEBond", "HarmonicAngle", "PairForce",
    # walls and boundaries
    "Channel", "channel_state", "CylinderWall", "SphereWall", "CurvedWalls", "taylor_couette_state",
    "pipe_state", "LeesEdwards", "OscillatoryLeesEdwards", "HomogeneousShearForce",
    # integrators, time step, observables
    "VelocityVerlet", "ThermalSplitting", "SpinVerlet", "ViscoelasticVerlet", "timestep_limits", "check_timestep", "TimeStepError",
    "SlabMeanFlow", "RingMeanFlow", "ShearFlow",
    # the simulation
    "Simulation", "SimulationError", "set_num_threads", "get_num_threads",
    # guards, writers, loggers, state files, checkpoints
    "Guards", "GuardError", "PairingWarning", "ThermoLogger", "GSDWriter", "H5MDWriter", "VTKWriter",
    "ProfileLogger", "RadialProfileLogger", "WallForceLogger", "WallTorqueLogger", "read_state",
    "write_state", "save_checkpoint", "load_checkpoint",
    # case files and units
    "load_case", "build_simulation", "UnitSystem", "si_case", "flow_report",
]
