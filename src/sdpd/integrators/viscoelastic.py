"""Velocity Verlet with the conformation tensors of :class:`sdpd.models.OldroydBSDPD`
(docs/viscoelastic.md).

One step of length dt:

    x, v    velocity Verlet (lambda = 1/2) with the forces of the pass, whose polymer stress is
            that of c at the pass
    c       at the second half kick, with kappa_i of the pass just made (Lie splitting):
            1. deformation   c <- (I + dt kappa) c (I + dt kappa)^T
            2. relaxation    c <- c_eq + (c - c_eq) exp(-dt/lambda)              (exact)
            3. noise         c <- c + sqrt(dt/(lambda N_p)) (L Xi + Xi^T L^T),   L L^T = c
                             (Euler-Maruyama, Xi a D x D matrix of N(0, 1) numbers)

Steps 1 and 2 keep c symmetric positive definite for any dt; step 3 (only with N_p) can break it
when sqrt(dt/(lambda N_p)) is not small, and then :class:`ConformationError` names the particle
and the step before anything is changed.  Step 1 equals c + dt (kappa c + c kappa^T) to O(dt^2).
The noise numbers are keyed by (seed, step, id) (:func:`sdpd.physics.noise.particle_hash`), so
the trajectory does not depend on the thread count, the row order or a restart.
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..models.viscoelastic import ConformationError, OldroydBSDPD
from ..physics.noise import gaussian3, particle_hash, step_key, subkey
from .base import Integrator
from .schemes import _drift_kick, _kick

__all__ = ["ViscoelasticVerlet", "CONFORMATION_STREAM", "update_conformations"]

#: the noise stream of the conformation tensors
CONFORMATION_STREAM = 0x434F4E46

_SYM = ((0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2))


@nb.njit(cache=True)
def _cholesky(c, L, D):
    """Lower Cholesky factor of the D x D block of c into L; False if c is not positive definite."""
    for a in range(3):
        for b in range(3):
            L[a, b] = 0.0
    for a in range(D):
        for b in range(a + 1):
            s = c[a, b]
            for k in range(b):
                s -= L[a, k] * L[b, k]
            if a == b:
                if not s > 0.0:
                    return False
                L[a, a] = math.sqrt(s)
            else:
                L[a, b] = s / L[b, b]
    return True


@nb.njit(cache=True, parallel=True)
def update_conformations(c6, kappa, ids, dt, lam, c_eq, amp, dim, seed, step, stream, bad):
    """The three sub-steps of the module docstring on every particle's c (N, 6) in place, kappa
    (N, D*D) row-major; ``amp`` = sqrt(dt/(lambda N_p)) (0: no noise).  bad[i] = 1 where c_i would
    leave the positive definite cone (c_i is then left unchanged)."""
    n = c6.shape[0]
    decay = math.exp(-dt / lam)
    skey = step_key(seed, step, stream)
    for i in nb.prange(n):
        c = np.zeros((3, 3))
        A = np.zeros((3, 3))
        t = np.zeros((3, 3))
        L = np.zeros((3, 3))
        for k in range(6):
            a, b = _SYM[k]
            c[a, b] = c6[i, k]
            c[b, a] = c6[i, k]
        for a in range(dim):
            for b in range(dim):
                A[a, b] = dt * kappa[i, a * dim + b]
            A[a, a] += 1.0
        # 1. deformation: A c A^T
        for a in range(dim):
            for b in range(dim):
                s = 0.0
                for k in range(dim):
                    s += A[a, k] * c[k, b]
                t[a, b] = s
        for a in range(dim):
            for b in range(dim):
                s = 0.0
                for k in range(dim):
                    s += t[a, k] * A[b, k]
                c[a, b] = s
        # 2. exact relaxation towards c_eq I
        for a in range(dim):
            for b in range(dim):
                eq = c_eq if a == b else 0.0
                c[a, b] = eq + (c[a, b] - eq) * decay
        # 3. noise: c += amp (L Xi + Xi^T L^T)
        if amp > 0.0:
            if not _cholesky(c, L, dim):
                bad[i] = 1
                continue
            key = particle_hash(skey, ids[i])
            x0, x1, x2 = gaussian3(key)
            x3, x4, x5 = gaussian3(subkey(key, 1))
            x6, x7, x8 = gaussian3(subkey(key, 2))
            xi = np.empty((3, 3))
            if dim == 2:
                xi[0, 0], xi[0, 1], xi[1, 0], xi[1, 1] = x0, x1, x2, x3
            else:
                xi[0, 0], xi[0, 1], xi[0, 2] = x0, x1, x2
                xi[1, 0], xi[1, 1], xi[1, 2] = x3, x4, x5
                xi[2, 0], xi[2, 1], xi[2, 2] = x6, x7, x8
            for a in range(dim):
                for b in range(dim):
                    s = 0.0
                    for k in range(dim):
                        s += L[a, k] * xi[k, b]
                    t[a, b] = s
            for a in range(dim):
                for b in range(a, dim):
                    w = c[a, b] + amp * (t[a, b] + t[b, a])
                    c[a, b] = w
                    c[b, a] = w
            if not _cholesky(c, L, dim):
                bad[i] = 1
                continue
        for k in range(6):
            a, b = _SYM[k]
            if a < dim and b < dim:
                c6[i, k] = c[a, b]


class ViscoelasticVerlet(Integrator):
    """Velocity Verlet of x and v with the conformation update of OldroydBSDPD (module docstring).

    Parameters
    ----------
    dt : float
        Time step [time], > 0.
    """

    def __init__(self, dt: float):
        dt = float(dt)
        if not (math.isfinite(dt) and dt > 0):
            raise ValueError(f"ViscoelasticVerlet: dt must be positive and finite, got {dt!r}")
        self.dt = dt

    def check_model(self, model):
        if not isinstance(model, OldroydBSDPD):
            raise TypeError(f"ViscoelasticVerlet integrates OldroydBSDPD, got {type(model).__name__}; "
                            f"use VelocityVerlet")

    def first_half(self, sim):
        st = sim.state
        _drift_kick(st.x, st.v, sim.f, sim.inverse_masses, st.image, st.box.L, self.dt, 0.5, sim.f, False)

    def second_half(self, sim):
        """The conformation update (checked first: a failure changes nothing), then the half kick."""
        model, st = sim.model, sim.state
        c = model.conformations(st)
        new = c.copy()
        bad = np.zeros(st.N, dtype=np.int8)
        amp = 0.0 if model.n_dumbbells is None else math.sqrt(self.dt / (model.relaxation_time * model.n_dumbbells))
        update_conformations(new, np.ascontiguousarray(sim.sc[:, : st.dim ** 2]), st.id, self.dt,
                             model.relaxation_time, model.equilibrium_conformation, amp, st.dim, sim.seed,
                             sim.step, CONFORMATION_STREAM, bad)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise ConformationError(
                f"the conformation tensor of particle id {int(st.id[i])} is no longer positive definite after "
                f"the noise of step {sim.step} ({int(bad.sum())} particle(s)); the conformation noise "
                f"sqrt(dt/(lambda N_p)) = {amp:.3g} is too large: reduce dt or raise n_dumbbells")
        c[:] = new
        _kick(st.v, sim.f, sim.inverse_masses, self.dt)

    def to_dict(self):
        return {"type": "viscoelastic_verlet", "dt": self.dt}

    def __repr__(self):
        return f"ViscoelasticVerlet(dt={self.dt})"
