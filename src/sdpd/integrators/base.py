"""The interface of an integrator: what :class:`sdpd.Simulation` calls in every step.

One step (``Simulation.run``)::

    integrator.first_half(sim)        drift (and the first half kick); x, v advance
    sim.step += 1; drift hooks         walls, Lees-Edwards wrap
    forces at the new positions        pair passes (velocities: sim.predicted_velocities if
                                       needs_predicted_velocities, else state.v), then
    integrator.after_forces(sim, v)    every other force of sim.forces
    integrator.second_half(sim)        the second half kick

What an integrator may read and write of the simulation (the public API, nothing private):
``sim.state`` (x, v, image and the per-particle fields), ``sim.f`` (N, 3) the force [force]
(its conservative part for models with ``split_forces``), ``sim.f2`` the dissipative + random
part (split models), ``sim.sc`` the model's per-particle scalar channels, ``sim.inverse_masses``
(1/m, 0 for frozen particles) [1/mass], ``sim.predicted_velocities`` (v~ of the force
evaluation, written by the first half), ``sim.density`` (number densities d_i [1/length^D]),
``sim.pair_fields`` (the model's per-particle array of the last pass), ``sim.model`` and
``sim.integrator_arrays`` (a dict the integrator owns, carried between steps and checkpointed
implicitly by recomputing the forces on restart).
"""
from __future__ import annotations

import abc
import math

__all__ = ["Integrator", "checked_time_step"]


def checked_time_step(owner: str, dt) -> float:
    """``dt`` [time] as a float; ValueError naming ``owner`` unless it is finite and > 0."""
    x = float(dt)
    if not (math.isfinite(x) and x > 0):
        raise ValueError(f"{owner}: dt must be positive and finite, got {dt!r}")
    return x


class Integrator(abc.ABC):
    """Base of every integrator.  ``dt`` [time] is the time step."""

    dt: float
    #: True when forces are evaluated at predicted velocities v~ != v (Groot-Warren lambda != 1/2):
    #: the Simulation then keeps ``sim.predicted_velocities`` (N, 3) for the first half to fill
    needs_predicted_velocities: bool = False

    def check_model(self, model) -> None:
        """Raise TypeError if this integrator cannot integrate ``model`` (default: any model)."""

    def after_forces(self, sim, v) -> None:
        """Called after each force evaluation made with velocities ``v`` (default: nothing)."""

    @abc.abstractmethod
    def first_half(self, sim) -> None:
        """Advance positions (and the first half of the velocities) by one step."""

    @abc.abstractmethod
    def second_half(self, sim) -> None:
        """Complete the step with the forces at the new positions."""

    @abc.abstractmethod
    def to_dict(self) -> dict:
        """Parameters, with ``"type"``: enough to rebuild the integrator from a checkpoint."""
