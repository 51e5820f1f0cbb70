"""The errors every layer may raise: :class:`SimulationError` (an unstable or invalid state
during a run) and :class:`StateError` (particle data that no simulation may start from: a
non-finite position, a duplicate id, a mass <= 0, ...).  They live at the bottom of the package
so that the state, models and the engine can raise them without importing the simulation;
:mod:`sdpd.simulation` re-exports ``SimulationError``."""
from __future__ import annotations

__all__ = ["SimulationError", "StateError", "OutputError"]


class SimulationError(RuntimeError):
    """A run cannot go on: a guard tripped, a value is not finite, a particle left its model's
    domain.  The message names the step where it is known."""


class StateError(ValueError):
    """Invalid particle data (:func:`sdpd.state.validate_state`): the one-line message names
    where the data came from (a file, or ``State``), the particle (its global id) and the
    problem.  A ``ValueError``, so code that caught the State constructor's ValueError still
    catches it."""


class OutputError(OSError):
    """A writer or logger could not write its file during a run (a full disk, a lost
    permission): the one-line message names the step, the file and the cause."""
