"""A second (third, ...) pair force beside the simulation's model: ``PairForce(model)``.

    repulsion = DPD(params, kT=0.0, rc=0.5)            # a - b repulsion only (other pairs a = 0)
    sim.add_force(PairForce(repulsion, name="contact"))

The extra model runs on its own :class:`sdpd.engine.PairEngine`, with its own cut-off and
compiled passes, on a copy of the state sorted by its own cells (the simulation's model owns
the order of the state's rows): at each evaluation the copy is made, sorted, and its cells
walked (no stored list), and the forces are scattered back to the rows.  The copy costs about
the state's size in memory and an O(N) sort per evaluation.  Its force is added to ``sim.f``
after the model's; its pair virial (all three categories summed) is reported as ``P_<name>``
and enters the pressure.  The model must be a plain pair force (no split forces, no scalar
channels: those belong to the integrated model) in the simulation's dimension, without a
Lees-Edwards boundary.  Its noise, if any, is keyed like the model's by (seed, step, ids), with
the seed XOR ``NOISE_STREAM`` so that it is independent of the model's noise.  Results do not
depend on the thread count or on the row order of the state.
"""
from __future__ import annotations

import numpy as np

from ..engine import PairEngine
from ..models.base import PairModel
from .base import Force, register_force

__all__ = ["PairForce"]


#: XOR-ed into the simulation's seed for the noise of an extra pair force
NOISE_STREAM = 0x5DEECE66D


@register_force("pair_force")
class PairForce(Force):
    """An extra pair model acting beside ``Simulation.model``.

    Parameters
    ----------
    model : PairModel
        Without ``split_forces`` and ``scalar_channels``.
    name : str
        Label of the thermo columns (default "pair2").
    """

    def __init__(self, model, name="pair2"):
        if not isinstance(model, PairModel):
            raise TypeError(f"PairForce: model must be a PairModel, got {type(model).__name__}")
        if model.split_forces or model.scalar_channels:
            raise ValueError(f"PairForce: {type(model).__name__} splits its forces or has scalar channels; "
                             f"only the simulation's model may")
        self.model, self.name = model, str(name)
        self.engine = None

    def attach(self, sim):
        if self.model.dim != sim.state.dim:
            raise ValueError(f"PairForce {self.name!r}: the model is {self.model.dim}D, the state {sim.state.dim}D")
        if sim.lees_edwards is not None and sim.lees_edwards.active:
            raise ValueError(f"PairForce {self.name!r}: an extra pair force with Lees-Edwards is not supported")
        self.engine = PairEngine(self.model, 0.0, dt=sim.integrator.dt, cell_walk=True)

    def add_to(self, sim, f, want_virial):
        st = sim.state
        sub = st.copy()
        rows, v = self.engine.rebuild(sub, carried=(np.arange(st.N, dtype=np.int64), sim.force_velocities))
        fs = np.empty((st.N, 3))
        self.engine.forces(sub, v, sim.step, sim.integrator.dt, sim.seed ^ NOISE_STREAM, fs, want_virial)
        f[rows] += fs
        self.virial = self.engine.virial.sum(axis=0) if want_virial else None

    def to_dict(self):
        return {"type": "pair_force", "name": self.name, "model": self.model.to_dict()}

    @classmethod
    def from_dict(cls, d, model_from_dict=None, type_names=("A",), **context):
        if model_from_dict is None:
            raise ValueError("PairForce.from_dict needs model_from_dict (sdpd.io.checkpoint.model_from_dict)")
        return cls(model_from_dict(d["model"], type_names), name=d["name"])
