"""Transport coefficients of any particle model: shear viscosity from the decay of imposed
transverse waves and self-diffusion from the mean-square displacement (docs/model.md).

Both work with a :class:`~sdpd.simulation.Simulation` of any model (SDPD, DPD, MDPD), since they
only read the state (positions, velocities, masses, image counts, ids), never the model.

Shear viscosity (:func:`measure_shear_viscosity`)
    Superpose transverse waves v_c = U sin(k x_a) (k = 2 pi n/L_a) on the current velocities,
    follow the currents j_k(t) = sum_i m_i v_ic exp(i k x_ia) and fit the mean normalised
    projection C(t) = <Re[j(t) j(0)*]/|j(0)|^2> = exp(-nu k^2 t) (:func:`sdpd.analysis.measurements.viscosity_from_current`).
    One transverse wave is an exact solution whatever its amplitude (its advective term vanishes),
    so the default is a single mode.  Several modes (a, c) can be imposed at once (their average
    has 1/sqrt(n_modes) of the thermal noise), but their advective couplings act back on the
    imposed modes at third order in U: with three modes at Reynolds number U/(nu k) ~ 1.5 the
    DPD ideal gas decayed 21% too fast (0.414 +- 0.013 against 0.342 +- 0.019 with one mode, rho =
    30, gamma = 0.45, L = 8), so use them only at U/(nu k) << 1.  The thermal noise of one mode is an Ornstein-Uhlenbeck
    process with variance (M k_B T/2)/|j0|^2 (M the total mass) correlated at the decay rate;
    :func:`sdpd.analysis.measurements.decay_fit_error` turns it into the standard error of nu.
Self-diffusion (:class:`MSDRecorder`, :func:`self_diffusion_from_msd`)
    MSD(t) = <|r_i(t) - r_i(0)|^2>, r the unwrapped positions ``state.unwrapped()`` matched by the
    global id ``state.id`` (the engine re-sorts particles), centre-of-mass drift removed;
    D_s = slope / (2 D) of a straight-line fit over t_min <= t <= t_max (the diffusive regime).
    Periodic boxes lower D_s by the hydrodynamic finite-size term 2.837 k_B T/(6 pi eta L) (Yeh &
    Hummer 2004); compare codes at the same box.
"""
from __future__ import annotations

import math

import numpy as np

from .measurements import decay_fit_error, transverse_current, viscosity_from_current, wavenumber

__all__ = ["MSDRecorder", "self_diffusion_from_msd", "measure_self_diffusion", "measure_shear_viscosity",
           "DEFAULT_MODES"]

# (axis of k, velocity component) of mutually transverse waves in 3D and 2D (one per axis)
DEFAULT_MODES = {3: ((0, 1), (1, 2), (2, 0)), 2: ((0, 1), (1, 0))}


# ====================================================================== self-diffusion
class MSDRecorder:
    """Logger (``.period``, ``.act(sim)``) storing the mean-square displacement since the first call.

    ``msd[k]`` = (1/N) sum_i |dr_i - dR_cm|^2 at ``t[k]``, with dr_i the displacement of the
    unwrapped position of the particle with global id i (so the re-sorting of the state does not
    matter) and dR_cm the centre-of-mass displacement.
    """

    def __init__(self, period: int):
        self.period = int(period)
        if self.period < 1:
            raise ValueError("MSDRecorder: period must be >= 1")
        self.t: list = []
        self.msd: list = []
        self._x0 = None

    def act(self, sim):
        st = sim.state
        order = np.argsort(st.id, kind="stable")
        x = st.unwrapped()[order, : st.dim]
        m = st.mass[order]
        if self._x0 is None:
            self._x0 = x.copy()
            self._m = m / m.sum()
        dx = x - self._x0
        dx -= (self._m[:, None] * dx).sum(0)
        self.t.append(sim.time)
        self.msd.append(float((dx * dx).sum(1).mean()))

    def arrays(self):
        t = np.asarray(self.t)
        return t - t[0], np.asarray(self.msd)


def self_diffusion_from_msd(t, msd, dim: int, t_min: float, t_max=None):
    """D_s = slope/(2 dim) of a least-squares line through MSD(t) for t_min <= t <= t_max.

    Returns (D_s, intercept).  The intercept absorbs the ballistic start; t_min must lie in the
    diffusive regime (a few velocity relaxation times)."""
    t = np.asarray(t, dtype=np.float64)
    msd = np.asarray(msd, dtype=np.float64)
    sel = t >= t_min
    if t_max is not None:
        sel &= t <= t_max
    if sel.sum() < 3:
        raise ValueError(f"self_diffusion_from_msd: only {int(sel.sum())} points in [{t_min}, {t_max}]")
    slope, icpt = np.polyfit(t[sel], msd[sel], 1)
    return float(slope / (2 * dim)), float(icpt)


def measure_self_diffusion(sim, duration: float, period: int = 10, t_min=None, n_origins: int = 1):
    """Run ``sim`` for ``duration`` [time] and return D_s from the MSD (fit over
    t_min <= t <= duration/n_origins, default t_min = 0.2 * that window).

    ``n_origins`` > 1 splits the run into consecutive windows with their own time origin and
    returns the mean D_s and its standard error over the windows: (D_s, err, per-window values).
    """
    dt = sim.integrator.dt
    n_origins = int(n_origins)
    win = duration / n_origins
    steps = int(round(win / dt))
    t_min = 0.2 * win if t_min is None else float(t_min)
    vals = []
    for _ in range(n_origins):
        rec = MSDRecorder(period)
        rec.act(sim)
        sim.loggers.append(rec)
        try:
            sim.run(steps)
        finally:
            sim.loggers.remove(rec)
        t, msd = rec.arrays()
        vals.append(self_diffusion_from_msd(t, msd, sim.state.dim, t_min)[0])
    vals = np.asarray(vals)
    err = float(vals.std(ddof=1) / math.sqrt(vals.size)) if vals.size > 1 else math.nan
    return float(vals.mean()), err, vals


# ====================================================================== shear viscosity
class _CurrentRecorder:
    """Logger of the transverse currents j_k of several (axis, component) modes."""

    def __init__(self, period, n, modes):
        self.period, self.n, self.modes = int(period), int(n), modes
        self.t, self.j = [], []

    def act(self, sim):
        if self.t and sim.time == self.t[-1]:
            return  # already sampled at this step
        self.t.append(sim.time)
        self.j.append([transverse_current(sim.state, self.n, a, c) for a, c in self.modes])


def measure_shear_viscosity(sim, U: float, t_end: float, kT: float, period: int = 10, n: int = 1,
                            modes=None, t_min: float = 0.0, c_min: float = 0.1, subtract: bool = False):
    """Kinematic shear viscosity of the model in ``sim`` from imposed transverse waves.

    Parameters
    ----------
    sim : Simulation
        An equilibrated simulation of any model; its velocities receive the waves.
    U : float
        Wave amplitude [length/time]; choose U^2 >> k_B T/m N^-1 (signal over thermal noise) and
        k U small compared with the model's velocity relaxation rate (linear response).
    t_end : float
        Duration of the decay [time], a few 1/(nu k^2).
    kT : float
        Thermal energy of the model (sets the expected noise of C for the error bar).
    n : int
        Wavenumber index, k = 2 pi n / L_a.
    modes : sequence of (axis, component), optional
        Default ((0, 1),): v_y = U sin(k x).  More modes, e.g. DEFAULT_MODES[D] (one per axis), must
        have the same k (equal box edges along their axes); see the coupling caveat above.
    t_min, c_min : fit window, as :func:`sdpd.analysis.measurements.fit_decay_rate`.
    subtract : bool
        Also run an unperturbed twin (a copy of the state, the same seed and step, hence the same
        pair noise) and fit the difference of the currents (the subtraction technique of
        non-equilibrium MD, Ciccotti & Jacucci 1975): the thermal part common to both runs
        cancels, as long as the twins stay correlated, for twice the cost.  ``err`` is then the
        residual error of the fit (the OU noise model does not apply).

    Returns dict: nu, err (statistical, from the Ornstein-Uhlenbeck noise model), nu_fit_err (the
    residual error of the fit), t, C (mean normalised projection), C_modes, k.
    """
    st = sim.state
    D = st.dim
    modes = tuple(((0, 1),) if modes is None else modes)
    ks = np.array([wavenumber(st.box, n, a) for a, _ in modes])
    if np.ptp(ks) > 1e-12 * ks.max():
        raise ValueError("measure_shear_viscosity: the chosen modes have different k (box edges differ); "
                         "pass modes along equal edges")
    k = float(ks[0])
    twin = None
    if subtract:
        import copy

        from ..simulation import Simulation
        twin = Simulation(st.copy(), sim.model, copy.deepcopy(sim.integrator), seed=sim.seed,
                          skin=sim.engine.skin, dt_policy="ignore", step=sim.step)
    for a, c in modes:
        st.v[:, c] += U * np.sin(k * st.x[:, a])
    if twin is not None:  # recompute the current forces with the perturbed velocities (as sim)
        sim.engine.forces(st, st.v, sim.step, sim.integrator.dt, sim.seed, sim.f)
    steps = int(round(t_end / sim.integrator.dt))
    recs = []
    for s_ in (sim, twin) if twin is not None else (sim,):
        rec = _CurrentRecorder(period, n, modes)
        s_.loggers.append(rec)
        try:
            rec.act(s_)
            s_.run(steps)
        finally:
            s_.loggers.remove(rec)
        recs.append(rec)
    t = np.asarray(recs[0].t) - recs[0].t[0]
    J = np.asarray(recs[0].j)  # (n_t, n_modes)
    if twin is not None:
        J = J - np.asarray(recs[1].j)
    Cm = np.real(J * np.conj(J[0])) / np.abs(J[0]) ** 2
    C = Cm.mean(axis=1)
    nu, fit_err, _ = viscosity_from_current(t, C, k, t_min=t_min, c_min=c_min)
    M = float(st.mass.sum())
    sigma_C = math.sqrt(M * kT / 2.0) / np.abs(J[0]).mean() / math.sqrt(len(modes)) if kT > 0 else 0.0
    if subtract:
        err = fit_err
    else:
        err = decay_fit_error(t, C, sigma_C, nu * k * k, t_min=t_min, c_min=c_min) / k ** 2
    return {"nu": nu, "err": err, "nu_fit_err": fit_err, "t": t, "C": C, "C_modes": Cm, "k": k}
