"""Writers and loggers (HOOMD-blue-like operations) and state files.

A writer or logger is an object with an integer ``period`` (steps) and ``act(sim)``; append it
to ``sim.writers`` or ``sim.loggers`` and :meth:`sdpd.Simulation.run` calls it at every step
divisible by its period.  ``close()`` closes its file.

* :class:`ThermoLogger`  CSV table of ``sim.thermo()``, flushed every row
* :class:`GSDWriter`     HOOMD-schema GSD trajectory (``gsd.hoomd``), sorted by global id
* :class:`H5MDWriter`    H5MD trajectory (h5py), with thermo observables
* :class:`VTKWriter`     ``.vtu`` frames + ``.pvd`` time index for ParaView
* :func:`save_checkpoint` / :func:`load_checkpoint`  bit-exact restarts (HDF5, atomic writes,
  checksummed); :func:`read_checkpoint_extras` the loggers' state saved with them
* :class:`RunLog`        human-readable run log (resolved parameters, progress, events)
* :func:`write_state` / :func:`read_state`  exact final state (``.npz``, no pickle) or a
  one-frame GSD
"""
from .thermo import ThermoLogger
from .gsd_writer import GSDWriter, make_frame, write_gsd_frame
from .state_file import read_state, write_state
from .h5md import H5MDWriter
from .vtk import VTKWriter
from .checkpoint import (CheckpointError, CheckpointStateError, CheckpointWriteError, load_checkpoint,
                         read_checkpoint_extras, read_checkpoint_info, save_checkpoint)
from .runlog import RunLog

__all__ = ["ThermoLogger", "GSDWriter", "make_frame", "write_gsd_frame", "write_state", "read_state",
           "H5MDWriter", "VTKWriter", "save_checkpoint", "load_checkpoint", "read_checkpoint_info",
           "read_checkpoint_extras", "CheckpointError", "CheckpointStateError",
           "CheckpointWriteError", "RunLog"]
