"""The chain log: every ``period`` steps one row per polymer chain (chains.csv).

Columns: step, time, chain, Rg2 (the squared radius of gyration [length^2]), Rex, Rey, Rez
(the end-to-end vector [length]), bond_max (the longest bond of the chain [length]), and
X1x, X1y, X1z (the first Rouse mode [length]), whose autocorrelation gives the longest
relaxation time (:mod:`sdpd.analysis.polymers`).  Chains are made continuous across the box,
Lees-Edwards images included, before anything is computed.  A checkpoint keeps the rows, so a
restarted run's file ends as the uninterrupted run's.
"""
from __future__ import annotations

import numpy as np

from ..analysis.polymers import bond_lengths, chain_positions, end_to_end, radius_of_gyration_sq, rouse_modes
from ..builders.chains import Chains
from ..row_log import RowLogger
from .base import check_period

__all__ = ["ChainLogger"]


class ChainLogger(RowLogger):
    """One row per chain every ``period`` steps (module docstring); ``rows`` holds them and
    ``filename`` (optional) gets them as CSV (:class:`sdpd.row_log.RowLogger`)."""

    COLUMNS = ("step", "time", "chain", "Rg2", "Rex", "Rey", "Rez", "bond_max", "X1x", "X1y", "X1z")
    INT_COLUMNS = (0, 2)

    def __init__(self, chains: Chains, period: int = 100, filename=None):
        if not isinstance(chains, Chains):
            raise TypeError(f"ChainLogger: chains must be sdpd.builders.Chains, got {type(chains).__name__}")
        self.chains, self.period = chains, check_period(period, "ChainLogger")
        self._init_rows(filename)

    def measure(self, sim) -> np.ndarray:
        """(n_chains, 11) rows of the current state."""
        st = sim.state
        R = chain_positions(st.x[st.rows_of(self.chains.ids)], sim.box_vector(), st.dim)
        rg2 = radius_of_gyration_sq(R)
        re = end_to_end(R)
        bmax = bond_lengths(R).max(axis=1)
        x1 = rouse_modes(R, 1)[:, 1]
        n = self.chains.n_chains
        return np.column_stack([np.full(n, sim.step), np.full(n, sim.time), np.arange(n), rg2, re, bmax, x1])

    def act(self, sim):
        self._log(self.measure(sim))

    def summary(self, start_fraction=0.5) -> dict:
        """Means over the rows from ``start_fraction`` of the run on: R_g^2 and the squared
        end-to-end length R_e^2, and the longest bond seen [length^2, length^2, length]; {}
        without rows."""
        a = self.array()
        if a.shape[0] == 0:
            return {}
        steps = np.unique(a[:, 0])
        late = a[a[:, 0] >= steps[int(start_fraction * (steps.size - 1))]]
        return {"chains": int(self.chains.n_chains), "beads_per_chain": int(self.chains.n_beads),
                "chain_Rg2": float(late[:, 3].mean()), "chain_Re2": float((late[:, 4:7] ** 2).sum(1).mean()),
                "chain_bond_max": float(a[:, 7].max()), "chain_samples_from_step": int(late[0, 0])}
