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
writers.  ``to_dict()`` describes it (``"type"`` plus its parameters) and :meth:`Force.from_dict`
rebuilds it; a force class is registered once under its type name with :func:`register_force`,
which makes it known to checkpoints and case files (``[[forces]]``) alike.
"""
from __future__ import annotations

import abc

__all__ = ["Force", "register_force", "force_from_dict", "FORCE_TYPES"]

#: type name -> Force class (register_force)
FORCE_TYPES: dict = {}


def register_force(type_name: str):
    """Class decorator: register a Force class under ``type_name`` (its ``to_dict()["type"]``)."""
    def deco(cls):
        if not (isinstance(cls, type) and issubclass(cls, Force)):
            raise TypeError(f"register_force: {cls!r} is not a Force class")
        if type_name in FORCE_TYPES and FORCE_TYPES[type_name] is not cls:
            raise ValueError(f"register_force: {type_name!r} is already registered to {FORCE_TYPES[type_name].__name__}")
        FORCE_TYPES[type_name] = cls
        return cls
    return deco


def force_from_dict(d: dict, **context):
    """The force a ``to_dict()`` describes (``context``: e.g. ``model_from_dict`` and
    ``type_names`` for forces that hold a pair model)."""
    name = d.get("type")
    if name not in FORCE_TYPES:
        raise ValueError(f"unknown force type {name!r}; registered: {sorted(FORCE_TYPES)}")
    return FORCE_TYPES[name].from_dict(d, **context)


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

    @classmethod
    def from_dict(cls, d: dict, **context):
        """Rebuild from :meth:`to_dict` (default: the parameters are the constructor's keywords)."""
        return cls(**{k: v for k, v in d.items() if k != "type"})
