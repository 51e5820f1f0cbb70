"""Builders of initial states: lattices, Maxwell-Boltzmann velocities, masses from rho0 and the
spacing (:mod:`.lattice`); linear polymer chains (:mod:`.chains`)."""
from .chains import Chains, random_walk_chains, solvent_chains
from .lattice import fluid_state, lattice, maxwell_boltzmann

__all__ = ["fluid_state", "lattice", "maxwell_boltzmann", "Chains", "random_walk_chains", "solvent_chains"]
