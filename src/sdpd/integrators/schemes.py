"""Time integration: DPD velocity Verlet (docs/model.md, Groot & Warren 1997) and the
energy-conserving splitting of non-isothermal SDPD (:class:`ThermalSplitting`, Secs. 11.4, 11.4a).

One step, with forces f(t) from the previous step:

    r(t+dt) = r + dt v + dt^2/(2m) f(t)
    v~      = v + lambda dt/m f(t)                 (lambda = 0.5: plain velocity Verlet)
    f(t+dt) = f(r(t+dt), v~)                       (fresh pair noise, keyed by step + 1)
    v(t+dt) = v + dt/(2m) (f(t) + f(t+dt))

The random force enters as xi sqrt(2 k_B T Gamma / dt), so its prefactor is recomputed from the
current dt every step (the model's ``parameters(dt)``).
"""
from __future__ import annotations

import math

import numba as nb
import numpy as np

from ..models.base import ThermalModel
from ..models.viscoelastic import OldroydBSDPD
from .base import Integrator, checked_time_step

__all__ = ["VelocityVerlet", "ThermalSplitting"]


@nb.njit(cache=True, inline="always")
def _wrap(xa, La):
    """(xa wrapped into [0, La), the number of box lengths removed), exact at the edges."""
    s = math.floor(xa / La)
    if s != 0.0:
        xa -= s * La
        if xa >= La:
            xa -= La
            s += 1.0
        if xa < 0.0:
            xa += La
            s -= 1.0
    return xa, s


@nb.njit(cache=True, parallel=True)
def _drift_kick(x, v, f, inv_m, image, L, dt, lam, vt, want_vt):
    """x += dt v + dt^2/2m f;  v += dt/2m f;  vt = v + (lam - 1/2) dt/m f (if want_vt);  wrap x."""
    n = x.shape[0]
    c = lam - 0.5
    for i in nb.prange(n):
        h = dt * inv_m[i]
        for a in range(3):
            fa = f[i, a]
            xa = x[i, a] + dt * v[i, a] + 0.5 * dt * h * fa
            va = v[i, a] + 0.5 * h * fa
            xa, s = _wrap(xa, L[a])
            if s != 0.0:
                image[i, a] += int(s)
            x[i, a] = xa
            v[i, a] = va
            if want_vt:
                vt[i, a] = va + c * h * fa


@nb.njit(cache=True, parallel=True)
def _kick(v, f, inv_m, dt):
    n = v.shape[0]
    for i in nb.prange(n):
        h = 0.5 * dt * inv_m[i]
        for a in range(3):
            v[i, a] += h * f[i, a]


class VelocityVerlet(Integrator):
    """DPD velocity Verlet (docs/model.md).

    Parameters
    ----------
    dt : float
        Time step [time], > 0.
    lam : float
        Groot-Warren lambda in [0, 1] for the force-evaluation velocity (0.5 = velocity Verlet;
        GW used 0.65).
    """

    def __init__(self, dt: float, lam: float = 0.5):
        dt = checked_time_step("VelocityVerlet", dt)
        lam = float(lam)
        if not (0.0 <= lam <= 1.0):
            raise ValueError(f"VelocityVerlet: lam must lie in [0, 1], got {lam!r}")
        self.dt, self.lam = dt, lam
        self.needs_predicted_velocities = lam != 0.5

    def check_model(self, model):
        if isinstance(model, OldroydBSDPD):
            raise TypeError("VelocityVerlet does not evolve the conformation tensors of OldroydBSDPD; use "
                            "ViscoelasticVerlet")

    def first_half(self, sim):
        """Drift and half kick; fills ``sim.predicted_velocities`` with v~ when lambda != 1/2
        (else v~ = v)."""
        state, vt = sim.state, sim.predicted_velocities
        want = vt is not None
        _drift_kick(state.x, state.v, sim.f, sim.inverse_masses, state.image, state.box.L, self.dt, self.lam,
                    vt if want else sim.f, want)

    def second_half(self, sim):
        _kick(sim.state.v, sim.f, sim.inverse_masses, self.dt)

    def to_dict(self):
        return {"type": "velocity_verlet", "dt": self.dt, "lam": self.lam}

    def __repr__(self):
        return f"VelocityVerlet(dt={self.dt}, lam={self.lam})"


@nb.njit(cache=True, parallel=True)
def _drift(x, v, image, L, dt):
    """x += dt v, wrapped into the box."""
    n = x.shape[0]
    for i in nb.prange(n):
        for a in range(3):
            xa = x[i, a] + dt * v[i, a]
            xa, s = _wrap(xa, L[a])
            if s != 0.0:
                image[i, a] += int(s)
            x[i, a] = xa


@nb.njit(cache=True, parallel=True)
def _thermal_half_kick(dv, dU, v, f, f2, sc, inv_m, pi, vstar, h, energy_form, cross):
    """One half kick of the thermal velocity Verlet: dv = h (f + f2)/m, and its energy booking.

    ``f`` (conservative) and ``f2`` (dissipative + random) come from the last force pass, at
    velocities ``vstar`` = v*; delta = v - v* (zero at the kick right after the pass, the
    previous kick's dv at the one before the next pass, plus any change made in between); sc_i0 = the pair sums of the dissipative energy
    rates (reinjection and heat conduction), sc_i1 = G_i = sum_j F_ij r_ij . v*_ij,
    pi_i = P_i/d_i^2 of the pass.  With a = f/m, b = f2/m, k = dv:

        energy form:   dU_i = h (sc_i0 - pi_i G_i) - m_i delta_i . k_i - (m_i/2)|k_i|^2
        entropy form:  dU_i = h sc_i0 - m_i delta_i . (h b_i) - c m_i h^2 a_i . b_i - (m_i/2) h^2 |b_i|^2

    Summed over particles, the first is exactly minus the kick's kinetic-energy change
    (sum_i h v*_i . f_i = h sum_i pi_i G_i for the conservative force, and the pair reinjection
    sums to h sum_i v*_i . f2_i); the second is minus the change due to f2, with the conservative
    part of the kick taken first in the kick after the pass (c = 1) and last in the kick before
    the next pass (c = 0), so that around each pass the sequence is C(h) FD(dt) C(h): velocity
    Verlet for the reversible part with the dissipation at its midpoint."""
    n = dv.shape[0]
    for i in nb.prange(n):
        if inv_m[i] == 0.0:  # a frozen particle (wall): not kicked
            for a in range(3):
                dv[i, a] = 0.0
            dU[i] = h * sc[i, 0] - (h * pi[i] * sc[i, 1] if energy_form else 0.0)
            continue
        m = 1.0 / inv_m[i]
        q = 0.0
        for a in range(3):
            ka = h * f[i, a] * inv_m[i]
            kb = h * f2[i, a] * inv_m[i]
            k = ka + kb
            dv[i, a] = k
            if energy_form:
                q += m * (v[i, a] - vstar[i, a]) * k + 0.5 * m * k * k
            else:
                q += m * (v[i, a] - vstar[i, a]) * kb + cross * m * ka * kb + 0.5 * m * kb * kb
        dU[i] = h * sc[i, 0] - q - (h * pi[i] * sc[i, 1] if energy_form else 0.0)


class ThermalSplitting(Integrator):
    """Energy-conserving velocity Verlet for non-isothermal SDPD (docs/model.md).

    It integrates any model with an internal-energy (``field = "U"``) or entropy (``"S"``)
    variable whose pair function follows ThermalSDPD's channels; ``books_compression_work``
    tells whether the conservative force is a compression of the particles' own energy (SDPD,
    energy form) or a potential that the half kicks conserve reversibly (entropy form; DPDE).

    One step of length dt for a :class:`~sdpd.models.ThermalSDPD` model, with one force pass,
    structured as DPD velocity Verlet (lambda = 1/2): the whole pair force f = f^C + f^D + f^R
    of a pass, evaluated at the velocities v* after the first half kick, is applied in two half
    kicks (the second half of this step and the first half of the next one):

        half kick  ->  drift  ->  force pass (f, energy rates)  ->  half kick

    * **Reversible part.**  The conservative SDPD force is -dU(S_i, V_i(r))/dr at fixed S_i.
      Entropy form: S_i is not changed by it, so E = KE + sum_i U_i is conserved to O(dt^2)
      without drift.  Energy form: each half kick's kinetic-energy change is taken from the
      internal energies, dU_i = -h (P_i/d_i^2) sum_j F_ij r_ij.v*_ij (the compression work of
      docs/thermal.md) plus a per-particle remainder that makes the sum exact
      (:func:`_thermal_half_kick`).
    * **Fluctuation-dissipation.**  The pair increments -Gamma'_ij v*_ij dt + dp~_ij (spec
      Secs. 6.2-6.3) at the velocities of the pass, for all pairs at once, with energy
      reinjection as in SER (docs/thermal.mda): each particle of a pair gets -(1/2) f^{D+R}_ij.v*_ij
      plus an antisymmetric mass term (1/4)(1/m_i - 1/m_j)|f^{D+R}_ij|^2 dt, and the quadratic
      remainder of the kinetic-energy change is booked on the particle that receives it.  Summed
      this is exactly -Delta KE; in expectation it is the Ito term
      -(1/4) sum_j (1/m_i + 1/m_j) tr K_ij dt of docs/thermal.md
    * **Heat conduction.**  q_ij = -2 kappa g_ij T_ij + C_ij zeta_ij/sqrt(dt) (rates, docs/thermal.md)
      added to U_i and taken from U_j, half in each kick (antisymmetric, exact).

    The energy form therefore conserves E = sum_i (m_i v_i^2/2 + U_i) to round-off at every step,
    with or without noise.  The entropy form maps each half kick's dissipative energy increment to
    S_i exactly through the fundamental relation, S_i' = S(U(S_i, V_i) + dU_i, V_i).  Applying
    the friction in two half kicks (rather than one Euler-Maruyama step) keeps the O(gamma dt)
    temperature bias of the pair thermostat at the level of isothermal velocity Verlet.

    A half kick that would leave the relation's domain (T_i <= 0, say) raises ThermalDomainError
    before the velocities and thermal variables change; nothing is clamped.

    The arrays carried from one step to the next (v* and pi of the last pass) are in
    ``sim.integrator_arrays``; ``sim.f``, ``sim.f2``, ``sim.sc`` hold the pass itself.

    Parameters
    ----------
    dt : float
        Time step [time], > 0.
    """

    def __init__(self, dt: float):
        dt = checked_time_step("ThermalSplitting", dt)
        self.dt = dt

    def check_model(self, model):
        if not isinstance(model, ThermalModel):
            raise TypeError(f"ThermalSplitting integrates thermal models such as ThermalSDPD, got "
                            f"{type(model).__name__}; use VelocityVerlet")

    def after_forces(self, sim, v):
        """Called by the Simulation after each force pass made with velocities ``v``: keep v*
        and pi_i = P_i/d_i^2 of the pass (a later thermo() evaluation may redo engine.aux)."""
        arr = sim.integrator_arrays
        if arr is None or arr["vstar"].shape != v.shape:
            arr = sim.integrator_arrays = {"vstar": np.empty_like(v), "pi": np.empty(v.shape[0])}
        arr["vstar"][:] = v
        arr["pi"][:] = sim.pair_fields[:, 1]

    def _half_kick(self, sim, arr, cross):
        st, model = sim.state, sim.model
        d = sim.density
        energy_form = model.books_compression_work
        dU = np.empty(st.N)
        dv = np.empty((st.N, 3))
        U = model.internal_energy(st, d)
        _thermal_half_kick(dv, dU, st.v, sim.f, sim.f2, sim.sc, sim.inverse_masses, arr["pi"], arr["vstar"],
                           0.5 * self.dt, energy_form, cross)
        U = U + dU
        model.check_domain(st, d, U)  # raises before anything changes: the kick is rejected
        st.v += dv
        model.set_internal_energy(st, d, U)

    def first_half(self, sim):
        st = sim.state
        self._half_kick(sim, sim.integrator_arrays, 0.0)
        _drift(st.x, st.v, st.image, st.box.L, self.dt)

    def second_half(self, sim):
        self._half_kick(sim, sim.integrator_arrays, 1.0)

    def to_dict(self):
        return {"type": "thermal_splitting", "dt": self.dt}

    def __repr__(self):
        return f"ThermalSplitting(dt={self.dt})"
