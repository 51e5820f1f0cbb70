"""Pair models plugged into the one pair engine (:mod:`sdpd.engine`)."""
from .base import PairModel
from .isothermal import IsothermalSDPD, viscous_coefficients
from .central import CentralSDPD
from .dpd import DPD, DPDParameters, PairWeight, marsh_self_diffusion, marsh_viscosity
from .mdpd import ManyBodyDPD
from .thermal import ThermalSDPD, ThermalDomainError
from .dpde import EnergyConservingDPD
from .spin import SpinSDPD
from .wca import WCARepulsion
from .viscoelastic import OldroydBSDPD, ConformationError
from .wall_variants import WallCentralSDPD, WallSpinSDPD

__all__ = ["PairModel", "IsothermalSDPD", "CentralSDPD", "viscous_coefficients", "DPD", "DPDParameters", "PairWeight",
           "ManyBodyDPD", "EnergyConservingDPD", "ThermalSDPD", "ThermalDomainError", "SpinSDPD", "WallCentralSDPD", "WallSpinSDPD", "WCARepulsion", "OldroydBSDPD", "ConformationError", "marsh_viscosity", "marsh_self_diffusion"]
