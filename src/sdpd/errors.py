"""The run-time error every layer may raise: :class:`SimulationError` (an unstable or invalid
state during a run).  It lives at the bottom of the package so that models and the engine can
raise it without importing the simulation; :mod:`sdpd.simulation` re-exports it."""
from __future__ import annotations

__all__ = ["SimulationError"]


class SimulationError(RuntimeError):
    """A run cannot go on: a guard tripped, a value is not finite, a particle left its model's
    domain.  The message names the step where it is known."""
