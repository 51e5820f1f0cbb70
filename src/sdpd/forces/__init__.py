"""Forces beside the pair model (``Simulation.forces``; the interface: :mod:`.base`).

* :mod:`.body`  -- body forces: a constant acceleration, the reverse-Poiseuille forcing
* :mod:`.bonded` -- bonds and angles of the state's topology (potentials: :mod:`.bond_potentials`,
  :mod:`.wormlike`)
* :mod:`.pair`  -- an extra pair model beside the simulation's model (another cut-off)
* :mod:`.langevin` -- a Langevin bath per particle (friction and noise against a fixed background)

Importing this package registers them (:func:`.base.register_force`) for checkpoints and case files.
"""
from .base import FORCE_TYPES, Force, force_from_dict, register_force
from .body import BodyForce, ReversePoiseuilleForce
from .bonded import AngleForce, BondForce
from .bond_potentials import FENEBond, HarmonicAngle, HarmonicBond
from .langevin import LangevinForce
from .pair import PairForce
from .wormlike import WormLikeBond

__all__ = ["Force", "register_force", "force_from_dict", "FORCE_TYPES", "BodyForce", "ReversePoiseuilleForce",
           "BondForce", "AngleForce", "HarmonicBond", "FENEBond", "WormLikeBond", "HarmonicAngle", "PairForce", "LangevinForce"]
