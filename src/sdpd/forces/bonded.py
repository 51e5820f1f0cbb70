"""Bonded forces of ``Simulation.forces``: bonds and angles of the state's topology.

    state.topology.set("bonds", [[0, 1], [1, 2]])          # by global id
    sim.add_force(BondForce(FENEBond(k=30.0, r_max=1.5, epsilon=1.0, sigma=1.0)))
    sim.add_force(AngleForce(HarmonicAngle(k=5.0, theta0=math.pi)))

Each evaluation maps the group's global ids to the current rows (:meth:`sdpd.State.rows_of`),
adds the forces of :mod:`sdpd.forces.bond_potentials` (serial, in list order: the same bits
whatever the row order or thread count), and records the energy and the virial (thermo
columns ``E_bond``, ``P_bond`` / ``E_angle``, ``P_angle``).  A Lees-Edwards box is handled
(the images across the sheared boundary are shifted as in the pair passes).
"""
from __future__ import annotations

from .base import Force, register_force
from .bond_potentials import (BondedPotential, BondOverstretched, FENEBond, HarmonicAngle, HarmonicBond,
                              angle_forces, bond_forces, potential_from_dict)

__all__ = ["BondForce", "AngleForce", "HarmonicBond", "FENEBond", "HarmonicAngle"]


class _TopologyForce(Force):
    group = "bonds"
    _kernel = None

    def __init__(self, potential, name=None):
        if not isinstance(potential, BondedPotential) or potential.arity != (2 if self.group == "bonds" else 3):
            raise TypeError(f"{type(self).__name__}: {type(potential).__name__} is not a potential of "
                            f"{self.group}")
        self.potential = potential
        self.name = name or self.group[:-1]

    def attach(self, sim):
        topo = sim.state.topology
        topo.check_ids(sim.state.id)
        types = topo.types(self.group)
        if types.size and types.max() >= self.potential.n_types:
            raise ValueError(f"{type(self).__name__}: the topology has {self.group} of type "
                             f"{int(types.max())} but the potential has {self.potential.n_types} type(s)")

    def add_to(self, sim, f, want_virial):
        st = sim.state
        topo = st.topology
        ids = topo.ids(self.group)
        rows = st.rows_of(ids)
        L = sim.box_vector()
        try:
            e, w = type(self)._kernel(self.potential, st.x, L, rows, topo.types(self.group), f, ids=st.id)
        except BondOverstretched as err:
            raise err.at_step(sim.step) from None
        self.energy = e
        self.virial = w if want_virial else None

    def to_dict(self):
        return {"type": self.group[:-1] + "_force", "name": self.name, "potential": self.potential.to_dict()}

    @classmethod
    def from_dict(cls, d, **context):
        return cls(potential_from_dict(d["potential"]), name=d.get("name"))


@register_force("bond_force")
class BondForce(_TopologyForce):
    """Forces of the ``"bonds"`` group with a bond potential (HarmonicBond, FENEBond, WormLikeBond)."""
    group = "bonds"
    _kernel = staticmethod(bond_forces)


@register_force("angle_force")
class AngleForce(_TopologyForce):
    """Forces of the ``"angles"`` group with an angle potential (HarmonicAngle)."""
    group = "angles"
    _kernel = staticmethod(angle_forces)


