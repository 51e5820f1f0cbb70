"""Time integration: velocity Verlet with Groot-Warren lambda and the energy-conserving splitting
of thermal models (:mod:`.schemes`), and the time-step limits (:mod:`.timestep`)."""
from .schemes import ThermalSplitting, VelocityVerlet
from .spin import SpinVerlet
from .viscoelastic import ViscoelasticVerlet

__all__ = ["VelocityVerlet", "ThermalSplitting", "SpinVerlet", "ViscoelasticVerlet"]
