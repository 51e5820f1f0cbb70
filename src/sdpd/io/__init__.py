"""Writers and loggers (HOOMD-blue-like operations) and state files.

A writer or logger is an object with an integer ``period`` (steps) and ``act(sim)``; append it
to ``sim.writers`` or ``sim.loggers`` and :meth:`sdpd.Simulation.run` calls it at every step
divisible by its period.  ``close()`` closes its file.

* :class:`ThermoLogger`  CSV table of ``sim.thermo()``, flushed every row
* :class:`GSDWriter`     HOOMD-schema GSD trajectory (``gsd.hoomd``), sorted by global id
* :func:`write_state` / :func:`read_state`  exact final state (``.npz``, no pickle) or a
  one-frame GSD
"""
from .thermo import ThermoLogger
from .gsd_writer import GSDWriter, make_frame, write_gsd_frame
from .state_file import read_state, write_state

__all__ = ["ThermoLogger", "GSDWriter", "make_frame", "write_gsd_frame", "write_state", "read_state"]
