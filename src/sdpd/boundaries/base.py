"""The interface of a boundary that acts on the particles around the drift of each step.

Walls that reflect fluid particles and the Lees-Edwards wrap are such boundaries; they are
added to ``sim.drift_hooks`` and called in every step of :meth:`sdpd.Simulation.run`, in the
order of the list: ``before_drift(sim)`` before the integrator's first half, ``after_drift(sim)``
after the step counter and the time advanced and before the neighbour update, ``after_forces(sim)``
after the step's force pass and the integrator's second half (rigid bodies: their second half kick).
"""
from __future__ import annotations

import abc

import numpy as np

__all__ = ["DriftHook"]


class DriftHook(abc.ABC):
    """Base of the boundaries that act around the drift."""

    #: Under a domain decomposition (:mod:`sdpd.parallel`): a function giving the rows of the
    #: domain's own particles, the only ones :meth:`counted_mask` counts (a ghost row is another
    #: rank's particle).  None: every row counts.
    counted_rows = None

    def set_time(self, t: float) -> None:
        """Set the boundary's clock to ``t`` [time] (a moving geometry, a sheared image offset);
        default: the boundary has none."""

    def event_counts(self) -> dict:
        """The boundary's event counters by name (particles reflected, wrapped, ...), as ints; a
        decomposed run sums them over the ranks.  Default: none."""
        return {}

    def set_event_counts(self, counts: dict) -> None:
        """Set the counters of :meth:`event_counts` (default: none to set)."""

    def counted_mask(self, rows) -> np.ndarray:
        """Which of the row indices ``rows`` count in :meth:`event_counts` (boolean, same length):
        all of them, or those among :attr:`counted_rows`."""
        rows = np.asarray(rows)
        if self.counted_rows is None:
            return np.ones(rows.shape[0], bool)
        return np.isin(rows, self.counted_rows())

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
