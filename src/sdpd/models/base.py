"""Interface of a pair model.

A model supplies, for the engine (:mod:`sdpd.engine.pairs`):

* ``kernel`` — the :class:`~sdpd.physics.kernels.Kernel` whose W is summed for the number density and
  whose F(r) = -W'(r)/r is handed to the pair function;
* ``pair_function`` — a module-level numba function obeying the contract documented in
  :mod:`sdpd.engine.templates`;
* :meth:`parameters` — the float64 parameter vector for the current time step (noise
  prefactors depend on dt, spec Sec. 11.2);
* :meth:`particle_fields` — the per-particle array ``aux`` read by the pair function, computed
  from the number densities after the density pass;
* optionally ``scalar_channels`` (per-particle scalar sums returned by the pair function, e.g.
  energy increments) and ``split_forces`` (conservative part apart from dissipative + random);
  see :mod:`sdpd.engine.templates`.
"""
from __future__ import annotations

import numpy as np


class PairModel:
    kernel = None
    pair_function = None
    uses_density = True
    scalar_channels = 0
    split_forces = False

    @property
    def rc(self) -> float:
        return self.kernel.rc

    @property
    def dim(self) -> int:
        return self.kernel.dim

    def parameters(self, dt: float) -> np.ndarray:
        raise NotImplementedError

    def particle_fields(self, state, d: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def to_dict(self) -> dict:
        raise NotImplementedError
