"""A Langevin heat bath on each particle: friction against a fixed background, and its noise.

    sim.add_force(LangevinForce(gamma=1.0, kT=1.0))               # every particle
    sim.add_force(LangevinForce(gamma=[0.0, 2.0], kT=1.0))        # per type: only type 1

On the particles of the types with gamma_t > 0, with v_i the velocity at which the forces are
evaluated (``Simulation.force_velocities``) and xi_i D independent unit-variance numbers per
particle and step:

    f_i += -gamma m_i v_i + sqrt(2 gamma m_i k_BT / dt) xi_i

gamma [1/time] is the friction rate (the velocity relaxes in 1/gamma; LAMMPS's ``fix langevin``
calls 1/gamma its damp), k_BT [energy].  The fluctuation-dissipation theorem of the Langevin
equation m dv = -gamma m v dt + sqrt(2 gamma m k_BT) dW gives <v_a^2> = k_BT/m per component,
with an O(gamma dt) error of the velocity-Verlet splitting.  The force is not Galilean invariant
and does not conserve momentum: it is a bath for systems without a solvent -- the free-draining
(Rouse) chain, where the beads feel the friction zeta = gamma m and no hydrodynamic
interaction (Doi & Edwards, *The Theory of Polymer Dynamics*, OUP 1986, Ch. 4) -- not a
thermostat of the SDPD fluid, which has its own fluctuation-dissipation balance.

The numbers xi_i are keyed by (seed, step, stream, id) (:func:`sdpd.physics.noise.particle_hash`),
so the force does not depend on the thread count, the row order or a restart.  It has no
energy and no virial (an external force).
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..physics import FASTMATH
from ..physics.noise import NOISE_DISTRIBUTIONS, normal3, particle_hash, step_key
from .base import Force, register_force

__all__ = ["LangevinForce"]

#: the noise stream of the Langevin force (separate from the pair models' streams)
LANGEVIN_STREAM = 0x4C414E47


@register_force("langevin")
class LangevinForce(Force):
    """Friction -gamma m v and its noise sqrt(2 gamma m kT/dt) xi on each particle (module docstring).

    Parameters
    ----------
    gamma : float or sequence
        Friction rate [1/time], >= 0; a scalar for every type, or one entry per type (0: no bath).
    kT : float
        Bath temperature k_BT [energy], >= 0.
    noise : {"gaussian", "uniform"}
        Distribution of the unit-variance numbers xi (default Gaussian: the bath's velocity
        distribution is then Maxwellian at every gamma dt).
    """

    name = "langevin"

    def __init__(self, gamma, kT, noise="gaussian"):
        g = np.atleast_1d(np.asarray(gamma, dtype=np.float64))
        if g.ndim != 1 or g.size == 0 or not np.all(np.isfinite(g)) or np.any(g < 0.0):
            raise ValueError(f"LangevinForce: gamma must be a finite number >= 0 or one per type, got {gamma!r}")
        kT = float(kT)
        if not (math.isfinite(kT) and kT >= 0.0):
            raise ValueError(f"LangevinForce: kT must be finite and >= 0, got {kT!r}")
        if noise not in NOISE_DISTRIBUTIONS:
            raise ValueError(f"LangevinForce: noise must be one of {sorted(NOISE_DISTRIBUTIONS)}, got {noise!r}")
        self.gamma, self.kT, self.noise = g, kT, noise
        self._scalar = np.ndim(gamma) == 0

    def attach(self, sim):
        n_types = len(sim.state.type_names)
        if not self._scalar and self.gamma.size != n_types:
            raise ValueError(f"LangevinForce: gamma has {self.gamma.size} entries, the state has {n_types} "
                             f"types {sim.state.type_names}")

    def _per_type(self, n_types):
        return np.full(n_types, self.gamma[0]) if self._scalar else self.gamma

    def add_to(self, sim, f, want_virial):
        st = sim.state
        gam = self._per_type(len(st.type_names))
        _langevin(f, sim.force_velocities, st.mass, st.type, st.id, gam, self.kT, sim.integrator.dt,
                  st.dim, sim.seed, sim.step, LANGEVIN_STREAM, NOISE_DISTRIBUTIONS[self.noise])
        self.energy = None
        self.virial = None

    def to_dict(self):
        return {"type": "langevin", "gamma": float(self.gamma[0]) if self._scalar else self.gamma.tolist(),
                "kT": self.kT, "noise": self.noise}

    def __repr__(self):
        g = float(self.gamma[0]) if self._scalar else self.gamma.tolist()
        return f"LangevinForce(gamma={g}, kT={self.kT}, noise={self.noise!r})"


@nb.njit(cache=True, parallel=True, fastmath=FASTMATH)
def _langevin(f, v, mass, ptype, ids, gamma, kT, dt, dim, seed, step, stream, dist):
    """f_i += -gamma_t m_i v_i + sqrt(2 gamma_t m_i kT / dt) xi_i for gamma_t > 0 (z left alone in 2D)."""
    skey = step_key(seed, step, stream)
    for i in nb.prange(f.shape[0]):
        g = gamma[ptype[i]]
        if g > 0.0:
            gm = g * mass[i]
            amp = math.sqrt(2.0 * gm * kT / dt)
            a, b, c = normal3(particle_hash(skey, ids[i]), dist)
            f[i, 0] += amp * a - gm * v[i, 0]
            f[i, 1] += amp * b - gm * v[i, 1]
            if dim == 3:
                f[i, 2] += amp * c - gm * v[i, 2]
