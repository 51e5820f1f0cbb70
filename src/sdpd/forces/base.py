"""The interface of a force beside the pair model: ``Simulation.forces`` is a list of these.

After the pair passes of a force evaluation (which overwrite ``sim.f``), the Simulation calls
every force of ``sim.forces`` in list order::

    force.add_to(sim, f, want_virial)

which adds the force's contribution [force] to ``f`` (N, 3) in the current row order of the
state (the engine re-sorts particles; select them by type, id or field, never by row), and sets

* ``force.energy``: its potential energy [energy] at this evaluation, or None if it has none;
* ``force.virial``: when ``want_virial``, sum over its interactions r^a f^b, a (3, 3) array
  [energy], or None if it has no virial (a body force in a periodic box).

``sim.thermo()`` reports both under the force's ``name`` (``E_<name>``, ``P_<name>``) and adds the
virial to the pressure.  A force that needs per-particle data declares it in ``fields()``
(:class:`sdpd.fields.Field`); the state then carries it through re-sorting, checkpoints and the
writers.  ``to_dict()`` describes it for checkpoints (``"type"`` names it in the table of
:func:`sdpd.io.checkpoint.force_from_dict`).
"""
from __future__ import annotations

import abc

__all__ = ["Force"]


class Force(abc.ABC):
    """Base of every force of ``Simulation.forces``."""

    #: the label of its thermo columns (E_<name>, P_<name>)
    name: str = "force"
    energy = None
    virial = None

    def attach(self, sim) -> None:
        """Called once when added to ``sim`` (check the state, allocate); default: nothing."""

    def fields(self) -> tuple:
        """Per-particle fields this force reads (:class:`sdpd.fields.Field`); default none."""
        return ()

    @abc.abstractmethod
    def add_to(self, sim, f, want_virial: bool) -> None:
        """Add this force to ``f`` (N, 3) [force]; set ``energy`` and (if asked) ``virial``."""

    @abc.abstractmethod
    def to_dict(self) -> dict:
        """Parameters with ``"type"``: enough to rebuild it from a checkpoint."""
