"""Builders of initial states: lattices, Maxwell-Boltzmann velocities, masses from rho0 and the
spacing (:mod:`.lattice`)."""
from .lattice import fluid_state, lattice, maxwell_boltzmann

__all__ = ["fluid_state", "lattice", "maxwell_boltzmann"]
