"""The interface of a boundary that acts on the particles around the drift of each step.

Walls that reflect fluid particles and the Lees-Edwards wrap are such boundaries; they are
added to ``sim.drift_hooks`` and called in every step of :meth:`sdpd.Simulation.run`, in the
order of the list: ``before_drift(sim)`` before the integrator's first half, ``after_drift(sim)``
after the step counter and the time advanced and before the neighbour update, ``after_forces(sim)``
after the step's force pass and the integrator's second half (rigid bodies: their second half kick).
"""
from __future__ import annotations

import abc

__all__ = ["DriftHook"]


class DriftHook(abc.ABC):
    """Base of the boundaries that act around the drift."""

    def before_drift(self, sim) -> None:
        """Called before the drift (default: nothing)."""

    @abc.abstractmethod
    def after_drift(self, sim) -> None:
        """Called after the drift, with ``sim.step`` and ``sim.time`` already advanced."""

    def after_forces(self, sim) -> None:
        """Called after the step's forces and the integrator's second half (default: nothing)."""

    def virial(self, sim):
        """(3, 3) virial [energy] of the forces the boundary itself exerts and the pair virial
        does not hold (rigid bodies: their constraint forces), added to the pressure tensor of
        :meth:`sdpd.Simulation.thermo`; None (the default) when there are none."""
        return None

    def frame_log(self, sim, order) -> dict:
        """Arrays the boundary adds to a trajectory frame's ``log/`` section (GSD), keyed by their
        path below ``log/``; per-particle arrays in the row order ``order`` (the frame's sort by
        global id).  Default: none."""
        return {}
