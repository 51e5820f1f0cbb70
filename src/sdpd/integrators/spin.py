"""Velocity Verlet for particles with spin (:class:`sdpd.models.SpinSDPD`, docs/model.md "Spin SDPD").

One step of length dt, with the force f and torque N of the previous pass:

    v     += dt/(2m) f,      omega += dt/(2I) N          (half kicks)
    x     += dt v                                          (drift)
    f, N   = pair pass at (x, v, omega)                    (fresh pair noise, keyed by step + 1)
    v     += dt/(2m) f,      omega += dt/(2I) N          (half kicks)

The positions and velocities follow exactly the arithmetic of VelocityVerlet with lambda = 1/2.
Each half kick changes sum_i (r_i x m_i v_i + I_i omega_i) by (dt/2) sum_pairs (r_ij x f_ij +
2 N_ij) = 0 and the drift leaves it unchanged (r x v changes by dt v x v = 0), so the scheme
conserves the total angular momentum of a cluster to round-off.  Frozen particles (1/m = 0)
are not kicked, in v nor in omega.
"""
from __future__ import annotations


import numpy as np

from ..models.spin import SpinSDPD
from .base import Integrator, checked_time_step
from .schemes import _drift_kick, _kick

__all__ = ["SpinVerlet"]


class SpinVerlet(Integrator):
    """Velocity Verlet of x, v and the spin omega (module docstring).

    Parameters
    ----------
    dt : float
        Time step [time], > 0.
    """

    def __init__(self, dt: float):
        dt = checked_time_step("SpinVerlet", dt)
        self.dt = dt

    def check_model(self, model):
        if not isinstance(model, SpinSDPD):
            raise TypeError(f"SpinVerlet integrates SpinSDPD, got {type(model).__name__}; use VelocityVerlet")

    def _spin_kick(self, sim):
        """omega_a += dt/(2 I) N_a for the evolving components (N: the model's scalar channels)."""
        model, st = sim.model, sim.state
        w = model.spins(st)
        inv_i = np.where(sim.inverse_masses > 0.0, 1.0 / model.moments_of_inertia(st), 0.0)
        h = 0.5 * self.dt * inv_i
        for k, a in enumerate(model.spin_components):
            w[:, a] += h * sim.sc[:, k]

    def first_half(self, sim):
        st = sim.state
        _drift_kick(st.x, st.v, sim.f, sim.inverse_masses, st.image, st.box.L, self.dt, 0.5, sim.f, False)
        self._spin_kick(sim)

    def second_half(self, sim):
        _kick(sim.state.v, sim.f, sim.inverse_masses, self.dt)
        self._spin_kick(sim)

    def to_dict(self):
        return {"type": "spin_verlet", "dt": self.dt}

    def __repr__(self):
        return f"SpinVerlet(dt={self.dt})"
