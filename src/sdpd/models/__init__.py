"""Pair models plugged into the one pair engine (:mod:`sdpd.engine`)."""
from .base import PairModel
from .isothermal import IsothermalSDPD, viscous_coefficients

__all__ = ["PairModel", "IsothermalSDPD", "viscous_coefficients"]
