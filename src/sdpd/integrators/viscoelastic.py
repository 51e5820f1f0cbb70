"""Velocity Verlet with the conformation tensors of :class:`sdpd.models.OldroydBSDPD`
(docs/viscoelastic.md).

One step of length dt::

    x, v    velocity Verlet (lambda = 1/2) with the forces of the pass, whose polymer stress is
            that of c at the pass
    c       at the second half kick, with kappa_i of the pass just made, i.e. at the positions
            x(t + dt) and the half-step velocities v(t + dt/2):
            1. deformation   c <- (I + dt kappa) c (I + dt kappa)^T
            2. relaxation    c <- c_r I + (c - c_r I) exp(-dt/lambda)            (exact)
            3. noise         c <- (L + a Xi^T)(L + a Xi^T)^T,   L L^T = c
                               = c + a (L Xi + Xi^T L^T) + a^2 Xi^T Xi

with Xi a D x D matrix of independent N(0, 1) numbers and, h = dt/lambda,
a^2 = (1 - e^(-2h))/(2 N_p) = dt/(lambda N_p) (1 - h + ...).  Step 3 is the Euler-Maruyama step
of the noise plus a^2 Xi^T Xi, whose mean D a^2 I is part of the Ito drift (D + 1)/(lambda N_p) I;
the relaxation target c_r = 1 + (D + 1)/N_p - D (1 + e^(-h))/(2 N_p) (-> 1 + 1/N_p as h -> 0;
c_r = 1 without noise) carries the rest, so the stationary mean is c_eq = 1 + (D + 1)/N_p at any
h, and a^2 makes the stationary variance of a mode with additive noise exact at any h (with
a^2 = h/N_p it would be high by a factor 1 + h).  The extra fluctuation of a^2 Xi^T Xi is
O(dt^2) per step (weak order 1 kept).  Every sub-step keeps c
symmetric positive (semi-)definite by construction, for any dt: 1 and 3 are congruences / Gram
matrices, 2 a convex combination with c_r I.  Plain Euler-Maruyama (c + a (L Xi + Xi^T L^T))
does not: at N_p = 5, dt = 0.01 lambda it left the cone about once in 10^5 particle-steps.  A
conformation that still fails the Cholesky factorisation (a singular or non-finite c) raises
:class:`ConformationError`, naming the particle and the step, before anything is changed.
Step 1 is exp(dt kappa) c exp(dt kappa)^T to O(dt^2) (A = I + K + K^2/2, K = dt kappa).

The force of the pass at x(t + dt) needs c(t + dt), which the pass's own kappa determines; it
uses instead the linear extrapolation c + dc, dc = c(t) - c(t - dt) the last step's increment
(the ``conformation_increment`` field; zero before the first step), which is c(t + dt) to
O(dt^2).  The plain lag, the force at c(t), is an anti-damping of the elastic coupling at a rate
of order G dt / (rho Delta^2) and heats the fluid: at G = 50 k_BT/Delta^D, dt = 0.01 the kinetic
temperature of a 2D fluid came out 9% high; the extrapolation leaves an error of order
(omega dt)^3 (docs/viscoelastic.md, "Time step").
The noise numbers are keyed by (seed, step, id) (:func:`sdpd.physics.noise.particle_hash`), so
the trajectory does not depend on the thread count, the row order or a restart.
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..models.viscoelastic import ConformationError, OldroydBSDPD
from ..physics.noise import gaussian3, particle_hash, step_key, subkey
from .base import Integrator, checked_time_step
from .schemes import _drift_kick, _kick

__all__ = ["ViscoelasticVerlet", "CONFORMATION_STREAM", "update_conformations", "noise_parameters"]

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


@nb.njit(cache=True, inline="always")
def _product(X, Y, out, dim, y_transposed):
    """out = X Y (or X Y^T) over the leading dim x dim blocks (out must not alias X or Y)."""
    for a in range(dim):
        for b in range(dim):
            s = 0.0
            for k in range(dim):
                s += X[a, k] * (Y[b, k] if y_transposed else Y[k, b])
            out[a, b] = s


@nb.njit(cache=True, parallel=True)
def update_conformations(c6, kappa, ids, inv_m, dt, lam, c_relax, amp, dim, seed, step, stream, bad):
    """The three sub-steps of the module docstring on every particle's c (N, 6) in place, kappa
    (N, D*D) row-major, relaxation towards ``c_relax`` I; ``amp`` = sqrt(dt/(lambda N_p)) (0: no
    noise).  Frozen particles (inv_m = 0: walls) keep their c.  bad[i] = 1 where c_i is not
    positive definite to the Cholesky factorisation (c_i is then left unchanged)."""
    n = c6.shape[0]
    decay = math.exp(-dt / lam)
    skey = step_key(seed, step, stream)
    for i in nb.prange(n):
        if inv_m[i] == 0.0:
            continue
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
                t[a, b] = dt * kappa[i, a * dim + b]
        _product(t, t, A, dim, False)       # A = I + K + K^2/2, K = dt kappa: exp(K) to second order
        for a in range(dim):
            for b in range(dim):
                A[a, b] = t[a, b] + 0.5 * A[a, b]
            A[a, a] += 1.0
        # 1. deformation: A c A^T
        _product(A, c, t, dim, False)
        _product(t, A, c, dim, True)
        # 2. exact relaxation towards c_eq I
        for a in range(dim):
            for b in range(dim):
                eq = c_relax if a == b else 0.0
                c[a, b] = eq + (c[a, b] - eq) * decay
        # 3. noise: c <- (L + amp Xi^T)(L + amp Xi^T)^T = c + amp (L Xi + Xi^T L^T) + amp^2 Xi^T Xi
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
                    t[a, b] = L[a, b] + amp * xi[b, a]
            _product(t, t, c, dim, True)    # a Gram matrix: symmetric to the bit, positive semi-definite
            if not _cholesky(c, L, dim):
                bad[i] = 1
                continue
        for k in range(6):
            a, b = _SYM[k]
            if a < dim and b < dim:
                c6[i, k] = c[a, b]


def noise_parameters(dt, lam, n_p, dim):
    """(a, c_r) of the noise and relaxation sub-steps (module docstring) for h = dt/lambda:
    a^2 = (1 - e^(-2h)) / (2 N_p) and c_r = c_eq - D (1 + e^(-h)) / (2 N_p), so that the stationary
    mean is c_eq = 1 + (D + 1)/N_p exactly and the variance of a linear (additive-noise) mode is
    exact at any h; (0, 1) without noise (n_p None)."""
    if n_p is None:
        return 0.0, 1.0
    h = dt / lam
    amp = math.sqrt(-math.expm1(-2.0 * h) / (2.0 * n_p))
    c_relax = 1.0 + (dim + 1) / n_p - dim * (1.0 + math.exp(-h)) / (2.0 * n_p)
    return amp, c_relax


class ViscoelasticVerlet(Integrator):
    """Velocity Verlet of x and v with the conformation update of OldroydBSDPD (module docstring).

    Parameters
    ----------
    dt : float
        Time step [time], > 0.
    """

    def __init__(self, dt: float):
        dt = checked_time_step("ViscoelasticVerlet", dt)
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
        self._update_conformations(sim)
        _kick(sim.state.v, sim.f, sim.inverse_masses, self.dt)

    def _update_conformations(self, sim):
        model, st = sim.model, sim.state
        c = model.conformations(st)
        new = c.copy()
        bad = np.zeros(st.N, dtype=np.int8)
        amp, c_relax = noise_parameters(self.dt, model.relaxation_time, model.n_dumbbells, st.dim)
        update_conformations(new, np.ascontiguousarray(sim.sc[:, : st.dim ** 2]), st.id, sim.inverse_masses, self.dt,
                             model.relaxation_time, c_relax, amp, st.dim, sim.seed, sim.step,
                             CONFORMATION_STREAM, bad)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise ConformationError(
                f"the conformation tensor of particle id {int(st.id[i])} is not positive definite at step "
                f"{sim.step} ({int(bad.sum())} particle(s)): c = {np.round(c[i], 6).tolist()} (xx, yy, zz, xy, "
                f"xz, yz) before the update; a singular or non-finite c comes from a flow the time step "
                f"does not resolve (dt |kappa| = {self.dt * np.abs(sim.sc[i, : st.dim ** 2]).max():.3g})")
        model.conformation_increments(st)[:] = new - c
        c[:] = new

    def to_dict(self):
        return {"type": "viscoelastic_verlet", "dt": self.dt}

    def __repr__(self):
        return f"ViscoelasticVerlet(dt={self.dt})"
