"""Measurement tools for validation runs (docs/model.md): time-series statistics, transverse
currents and viscosity fits, kinetic temperature per particle class, Taylor-Green vortices.

Everything here takes a :class:`~sdpd.state.State` (or plain arrays), never a model, so the
same tools serve any particle model (SDPD, DPD, ...).  Particle arrays may be re-sorted by the
engine at any step; the functions below are sums over particles or per-particle maps, so
they do not depend on the ordering.

Contents
--------
Time series
    :func:`autocorrelation_time`  integrated autocorrelation time tau_int (Sokal windowing)
    :func:`block_average`         mean and standard error from non-overlapping blocks
    :func:`slow_mode_temperature_variance`  the part of the error of <T_kin> from slow
                                  hydrodynamic modes that a finite window misses
    :class:`Recorder`             a logger (``.period``, ``.act(sim)``) that stores observables
Transverse current and shear viscosity (docs/model.md)
    :func:`wavenumber`, :func:`transverse_current`, :func:`shear_wave_velocity`,
    :func:`fit_decay_rate`, :func:`decay_fit_error`, :func:`viscosity_from_current`,
    :func:`linear_friction_rate`
Equipartition (docs/model.md, review Eq. (8))
    :func:`class_temperatures`, :func:`volume_classes`, :func:`velocity_variance_by_class`
Taylor-Green vortex (docs/model.md)
    :func:`taylor_green_velocity`, :func:`taylor_green_amplitude`
"""
from __future__ import annotations

import math

import numpy as np

__all__ = [
    "autocorrelation_time", "block_average", "slow_mode_temperature_variance", "Recorder",
    "wavenumber", "transverse_current", "shear_wave_velocity", "fit_decay_rate",
    "decay_fit_error", "viscosity_from_current", "linear_friction_rate",
    "class_temperatures", "volume_classes", "velocity_variance_by_class",
    "taylor_green_velocity", "taylor_green_amplitude",
]


# ====================================================================== time series
def autocorrelation_time(a, c: float = 5.0, return_window: bool = False):
    """Integrated autocorrelation time of a scalar series, in samples.

        tau_int = 1/2 + sum_{t=1}^{W} rho(t),     rho(t) = C(t)/C(0),

    with the autocovariance C(t) from an FFT and Sokal's self-consistent window: the smallest
    W with W >= c tau_int(W) (Sokal, "Monte Carlo methods in statistical mechanics", 1997;
    c = 5 is his recommendation for roughly exponential decay).  The variance of the mean of n
    samples is then 2 tau_int Var(a) / n; tau_int = 1/2 for uncorrelated samples.  Correlations
    slower than the window are missed (see :func:`slow_mode_temperature_variance`); with
    ``return_window=True`` the function returns (tau_int, W).
    """
    a = np.asarray(a, dtype=np.float64)
    n = a.size
    if n < 4:
        raise ValueError(f"autocorrelation_time: need at least 4 samples, got {n}")
    x = a - a.mean()
    nfft = 1 << (2 * n - 1).bit_length()
    fx = np.fft.rfft(x, nfft)
    acov = np.fft.irfft(fx * np.conj(fx), nfft)[:n] / n
    tau, w = 0.5, 0
    if acov[0] > 0:
        rho = acov / acov[0]
        for w in range(1, n):
            tau += rho[w]
            if w >= c * tau:
                break
    tau = max(float(tau), 0.5)
    return (tau, int(w)) if return_window else tau


def block_average(a, n_blocks: int = 20):
    """Mean of a series and its standard error from ``n_blocks`` non-overlapping blocks.

        mean = <a>,   err = std(block means, ddof=1) / sqrt(n_blocks)

    The error is honest when each block is much longer than the autocorrelation time (check
    with :func:`autocorrelation_time`: block length >= ~5 tau_int).  The leading samples that
    do not fill a block are dropped.  Returns (mean, err, block_length).
    """
    a = np.asarray(a, dtype=np.float64)
    n_blocks = int(n_blocks)
    if n_blocks < 2:
        raise ValueError("block_average: need at least 2 blocks")
    bl = a.size // n_blocks
    if bl < 1:
        raise ValueError(f"block_average: {a.size} samples cannot fill {n_blocks} blocks")
    blocks = a[a.size - bl * n_blocks:].reshape(n_blocks, bl).mean(axis=1)
    return float(blocks.mean()), float(blocks.std(ddof=1) / math.sqrt(n_blocks)), bl


def slow_mode_temperature_variance(box, n_particles: int, nu: float, gamma_l: float,
                                   duration: float, window: float) -> float:
    """Variance of the time average of T_kin/T due to slow hydrodynamic modes that a
    correlation window of length ``window`` [time] does not see.

    T_kin/T = (1/(D N)) sum_dof x_dof with x = m v^2/(k_B T) per normal-mode degree of
    freedom, Var(x) = 2.  Most dofs relax within a few pair-friction times, but the
    hydrodynamic modes of wavevector k = 2 pi n/L relax slowly: a transverse velocity mode at
    nu k^2, so x has the correlation time tau_T = 1/(2 nu k^2); a sound mode (underdamped)
    exchanges kinetic and potential energy quickly, but its energy E relaxes at 2 Gamma_L k^2,
    a slow part of x with variance 1 and tau_L = 1/(2 Gamma_L k^2) (docs/model.md; Gamma_L
    is the sound attenuation, [2(1 - 1/D) eta + zeta]/(2 rho0) for SDPD).  A window W
    captures the fraction 1 - exp(-W/tau) of an exponential correlation, so the missed
    variance of the mean over a run of length ``duration`` is

        sum_{k != 0} [(D-1) 2 Var_T tau_T e^{-W/tau_T} + 2 Var_L tau_L e^{-W/tau_L}]
        / ((D N)^2 duration),

    Var_T = 2, Var_L = 1, summed over the wavevectors of the periodic box (each k and -k) up
    to the zone edge pi (N/V)^(1/D) (modes that fast are inside any sensible window anyway).
    In 2D the sum grows like ln N (long-wavelength modes are many and slow), and it can be
    comparable with the short-time variance; in 3D it is usually small.  Add it to the squared
    standard error from :func:`autocorrelation_time` or :func:`block_average`.
    """
    D = box.dim
    L = box.L[:D]
    # modes with tau > window/25 can matter (e^-25 ~ 1e-11); tau = 1/(2 nu_min k^2)
    nu_min = min(nu, gamma_l)
    kmax = math.pi * (n_particles / box.volume) ** (1.0 / D)
    if window > 0:
        kmax = min(kmax, math.sqrt(25.0 / (2.0 * nu_min * window)))
    nmax = [int(math.ceil(kmax * La / (2 * math.pi))) for La in L]
    grids = np.meshgrid(*[np.arange(-m, m + 1) for m in nmax], indexing="ij")
    kk = sum((2 * math.pi * g.ravel() / La) ** 2 for g, La in zip(grids, L))
    kk = kk[kk > 0]
    tau_t = 1.0 / (2.0 * nu * kk)
    tau_l = 1.0 / (2.0 * gamma_l * kk)
    tot = ((D - 1) * 2 * 2.0 * tau_t * np.exp(-window / tau_t)).sum()
    tot += (2 * 1.0 * tau_l * np.exp(-window / tau_l)).sum()
    return float(tot / (D * n_particles) ** 2 / duration)


class Recorder:
    """A logger that stores observables of a running simulation.

        rec = Recorder(period=10, time=lambda sim: sim.time, T=lambda sim: sim.thermo()["kT"])
        sim.loggers.append(rec); sim.run(1000)
        t, T = rec.array("time"), rec.array("T")

    Each keyword maps a name to a function ``f(sim)``; its values are collected at every step
    divisible by ``period`` (the simulation's logger protocol: ``.period`` and ``.act(sim)``).
    """

    def __init__(self, period: int, **observables):
        self.period = int(period)
        if self.period < 1:
            raise ValueError("Recorder: period must be >= 1")
        if not observables:
            raise ValueError("Recorder: give at least one observable name=function")
        self.functions = dict(observables)
        self.data = {k: [] for k in observables}

    def act(self, sim):
        for k, fn in self.functions.items():
            self.data[k].append(fn(sim))

    def array(self, name):
        return np.asarray(self.data[name])

    def clear(self):
        for k in self.data:
            self.data[k] = []


# ====================================================================== transverse current
def wavenumber(box, n: int = 1, axis: int = 0) -> float:
    """k = 2 pi n / L_axis, the n-th wavenumber of the periodic box along ``axis``."""
    return 2.0 * math.pi * n / float(box.L[axis])


def transverse_current(state, n: int = 1, axis: int = 0, component: int = 1) -> complex:
    """Transverse momentum current (docs/model.md)

        j_k = sum_i m_i v_{i,c} exp(i k x_{i,a}),    k = 2 pi n / L_a,

    with a = ``axis`` (the wavevector direction) and c = ``component`` != a.  Periodicity
    makes j_k independent of the periodic image of x_i.  In equilibrium <|j_k|^2> = N m k_B T
    (equal masses; in general sum_i m_i k_B T up to the momentum constraint).
    """
    if component == axis:
        raise ValueError("transverse_current: component must differ from axis")
    k = wavenumber(state.box, n, axis)
    ph = np.exp(1j * k * state.x[:, axis])
    return complex(np.sum(state.mass * state.v[:, component] * ph))


def shear_wave_velocity(x, box, U: float, n: int = 1, axis: int = 0, component: int = 1):
    """Velocity field of a transverse (shear) wave, v_c = U sin(k x_a), other components 0.

    For this field j_k = i U sum_i m_i sin^2(k x_i) ~ i U M/2 (M the total mass), so it is the
    initial condition of the decaying-current measurement of docs/model.md: in the Stokes
    limit v_c(x, t) = U sin(k x) exp(-nu k^2 t) exactly (the advective term v.grad v vanishes
    for a transverse wave, whatever the amplitude).  Returns an (N, 3) array.
    """
    x = np.asarray(x, dtype=np.float64)
    k = wavenumber(box, n, axis)
    v = np.zeros((x.shape[0], 3))
    v[:, component] = U * np.sin(k * x[:, axis])
    return v


def fit_decay_rate(t, c, t_min=None, t_max=None, c_min: float = 0.05, weighted: bool = True):
    """Fit C(t) = C0 exp(-s t) over a window; returns (s, C0, stderr(s)).

    Method: linear least squares on ln C(t) = ln C0 - s t for t_min <= t <= t_max and
    C > c_min (the log of a noisy C is undefined or strongly biased where C approaches the
    noise level; the cut keeps the fit on the clean part).  With ``weighted=True`` each point
    has weight C(t)^2: for additive noise of constant variance sigma^2 on C, Var(ln C) =
    sigma^2 / C^2, so this weighting makes the log fit equivalent, to first order in the
    noise, to a direct nonlinear exponential fit of C -- without its iterations or its need
    for a starting guess.  C0 is a free parameter, so an initial start-up transient that
    only rescales the amplitude does not bias s.

    The standard error is the least-squares one from the residuals; it assumes independent
    points, so for a densely sampled, time-correlated noise it is a lower bound (use
    independent runs or a coarser sampling for an honest error bar).
    """
    t = np.asarray(t, dtype=np.float64)
    c = np.asarray(c, dtype=np.float64)
    if t.shape != c.shape:
        raise ValueError("fit_decay_rate: t and c must have the same shape")
    sel = c > c_min
    if t_min is not None:
        sel &= t >= t_min
    if t_max is not None:
        sel &= t <= t_max
    if sel.sum() < 3:
        raise ValueError(f"fit_decay_rate: only {int(sel.sum())} usable points in the window")
    tt, yy = t[sel], np.log(c[sel])
    w = c[sel] ** 2 if weighted else np.ones_like(tt)
    W = w.sum()
    tm, ym = (w * tt).sum() / W, (w * yy).sum() / W
    stt = (w * (tt - tm) ** 2).sum()
    slope = (w * (tt - tm) * (yy - ym)).sum() / stt
    icpt = ym - slope * tm
    res = yy - icpt - slope * tt
    dof = max(tt.size - 2, 1)
    s2 = (w * res ** 2).sum() / dof
    return float(-slope), float(math.exp(icpt)), float(math.sqrt(s2 / stt))


def decay_fit_error(t, c, sigma: float, corr_rate: float, t_min=None, t_max=None,
                    c_min: float = 0.05, weighted: bool = True) -> float:
    """Standard error of the rate s of :func:`fit_decay_rate` when C(t) = C_det(t) + dC(t), with
    dC a stationary Gaussian noise of variance sigma^2 and correlation exp(-corr_rate |t - t'|)
    (an Ornstein-Uhlenbeck process: the thermal part of a hydrodynamic mode, whose equilibrium
    correlation decays at the mode's own rate, docs/model.md).

    Linearising the weighted log fit, ds = -sum_i a_i dC_i with a_i = w_i (t_i - t_m) /
    (C_i S_tt), w_i = C_i^2, S_tt = sum_i w_i (t_i - t_m)^2; hence

        Var(s) = sigma^2 sum_ij a_i a_j exp(-corr_rate |t_i - t_j|),

    which, unlike the residual error of the fit, accounts for the time correlation of the noise.
    ``t``, ``c`` and the window arguments must be those passed to :func:`fit_decay_rate`.
    """
    t = np.asarray(t, dtype=np.float64)
    c = np.asarray(c, dtype=np.float64)
    sel = c > c_min
    if t_min is not None:
        sel &= t >= t_min
    if t_max is not None:
        sel &= t <= t_max
    tt, cc = t[sel], c[sel]
    w = cc ** 2 if weighted else np.ones_like(tt)
    tm = (w * tt).sum() / w.sum()
    a = w * (tt - tm) / cc
    a /= (w * (tt - tm) ** 2).sum()
    K = np.exp(-corr_rate * np.abs(tt[:, None] - tt[None, :]))
    return float(sigma * math.sqrt(max(float(a @ K @ a), 0.0)))


def viscosity_from_current(t, j, k: float, **fit):
    """Kinematic viscosity from a decaying transverse current (docs/model.md).

    C(t) = Re[j(t) j(0)*] / |j(0)|^2 = exp(-nu k^2 t)   =>   nu = s / k^2,

    with s from :func:`fit_decay_rate` (keyword arguments are passed on).  ``j`` is the
    complex series of :func:`transverse_current`; projecting on the initial phase keeps the
    sign and averages the thermal noise of the other quadrature out.  For an equilibrium
    autocorrelation, pass the already averaged, normalised C(t) as a real ``j`` with j[0] = 1.
    Returns (nu, stderr(nu), C(t)).
    """
    j = np.asarray(j)
    C = np.real(j * np.conj(j[0])) / abs(j[0]) ** 2
    s, _, err = fit_decay_rate(t, C, **fit)
    return s / k ** 2, err / k ** 2, C


def linear_friction_rate(state, weight, rc: float, kvec, polarisation, a: float, b: float = 0.0,
                         particle_factor=None) -> float:
    """Initial decay rate of a velocity plane wave under a pair friction, by a direct pair sum.

    For a pair friction f_i = -sum_j c_i c_j w(r_ij) [a v_ij + b e_ij (e_ij . v_ij)] (SDPD,
    docs/model.md, with w = F and c_i = 1/d_i; DPD has a = 0) and a velocity field
    v(x) = p cos(k . x) with unit polarisation p (p . k = 0 for a transverse wave), the
    acceleration of particle i along p is -s_i v_i . p with

        s_i = (1/m_i) sum_j c_i c_j w(r_ij) [a + b (e_ij . p)^2] (1 - cos(k . r_ij)),

    (the sin part cancels between j and its mirror image on a symmetric neighbourhood).  The
    function returns the mass-weighted mean  s = sum_i m_i s_i / sum_i m_i, which is the decay
    rate of the mode at the current positions: on a lattice it is the discrete counterpart of
    nu k^2 and contains both the kernel mollification (1 - O((k rc)^2)) and the lattice-sum
    (density summation) errors.  ``weight(r)`` is a vectorised radial function, ``rc`` its
    support; ``particle_factor`` gives c_i (default 1).  Pairs are found by a periodic k-d tree.
    """
    from scipy.spatial import cKDTree

    D = state.dim
    x = state.x[:, :D]
    L = state.box.L[:D]
    kvec = np.asarray(kvec, dtype=np.float64)[:D]
    p = np.asarray(polarisation, dtype=np.float64)[:D]
    p = p / np.linalg.norm(p)
    tree = cKDTree(x, boxsize=L)
    pairs = tree.query_pairs(rc, output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    dx = x[i] - x[j]
    dx -= L * np.round(dx / L)
    r = np.sqrt((dx * dx).sum(1))
    ok = r > 0
    i, j, dx, r = i[ok], j[ok], dx[ok], r[ok]
    c = np.ones(state.N) if particle_factor is None else np.asarray(particle_factor, dtype=np.float64)
    ep = (dx @ p) / r
    term = c[i] * c[j] * weight(r) * (a + b * ep * ep) * (1.0 - np.cos(dx @ kvec))
    acc = np.bincount(i, weights=term, minlength=state.N) + np.bincount(j, weights=term, minlength=state.N)
    # acc_i / m_i is s_i; the mass-weighted mean of s_i is sum_i acc_i / sum_i m_i
    return float(acc.sum() / state.mass.sum())


# ====================================================================== equipartition
def class_temperatures(state, labels, n_classes=None, v=None):
    """Kinetic temperature of each particle class (docs/model.md).

        k_B T_c = sum_{i in c} m_i |v_i - v_cm|^2 / (D sum_{i in c} (1 - m_i/M)),

    M the total mass.  The denominator is the exact canonical expectation with the total
    momentum fixed: <m_i |v_i - v_cm|^2> = D k_B T (1 - m_i/M) (it sums to D (N-1) k_B T for
    equal masses, the usual N - 1).  ``labels`` (N,) are integers in [0, n_classes); a class
    with no particle gives nan.  Returns an array of n_classes temperatures [energy].
    """
    labels = np.asarray(labels, dtype=np.int64)
    if labels.shape != (state.N,):
        raise ValueError("class_temperatures: need one label per particle")
    n_classes = int(labels.max()) + 1 if n_classes is None else int(n_classes)
    D = state.dim
    v = state.v if v is None else v
    m = state.mass
    M = m.sum()
    vcm = (m[:, None] * v).sum(0) / M
    e2 = m * ((v[:, :D] - vcm[:D]) ** 2).sum(1)
    num = np.bincount(labels, weights=e2, minlength=n_classes)[:n_classes]
    den = D * np.bincount(labels, weights=1.0 - m / M, minlength=n_classes)[:n_classes]
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(den > 0, num / np.where(den > 0, den, 1.0), np.nan)


def volume_classes(volumes, edges):
    """Labels 0 .. len(edges) - 2 of particle volumes V_i = 1/d_i binned by ``edges``
    (increasing); volumes outside [edges[0], edges[-1]) get -1."""
    V = np.asarray(volumes, dtype=np.float64)
    edges = np.asarray(edges, dtype=np.float64)
    lab = np.digitize(V, edges) - 1
    lab[(lab < 0) | (lab >= edges.size - 1)] = -1
    return lab


def velocity_variance_by_class(state, labels, n_classes, volumes=None):
    """Per class: the mean squared velocity <|v_i|^2> (all D components, centre-of-mass frame),
    the mean particle volume <V_i> (if ``volumes`` is given, else nan), and the count.

    Equipartition (docs/model.md; review Eq. (8)): <|v_i|^2> = D k_B T / m_i =
    D k_B T / (rho0 V_i), so <|v|^2> is proportional to 1/V across resolutions.  Particles
    with a negative label are ignored.  Returns (v2 (n_classes,), V (n_classes,), counts).
    """
    labels = np.asarray(labels, dtype=np.int64)
    D = state.dim
    m = state.mass
    vcm = (m[:, None] * state.v).sum(0) / m.sum()
    v2 = ((state.v[:, :D] - vcm[:D]) ** 2).sum(1)
    ok = labels >= 0
    lab = labels[ok]
    cnt = np.bincount(lab, minlength=n_classes)[:n_classes].astype(float)
    with np.errstate(invalid="ignore", divide="ignore"):
        mv2 = np.bincount(lab, weights=v2[ok], minlength=n_classes)[:n_classes] / cnt
        if volumes is None:
            mV = np.full(n_classes, np.nan)
        else:
            Vv = np.asarray(volumes, dtype=np.float64)[ok]
            mV = np.bincount(lab, weights=Vv, minlength=n_classes)[:n_classes] / cnt
    return mv2, mV, cnt.astype(np.int64)


# ====================================================================== Taylor-Green vortex
def _tg_modes(x, box, n):
    if box.dim != 2:
        raise ValueError("Taylor-Green vortex: the box must be 2D")
    if not math.isclose(box.L[0], box.L[1], rel_tol=1e-12):
        raise ValueError(f"Taylor-Green vortex: needs a square box, got {box.lengths}")
    k = wavenumber(box, n, 0)
    x = np.asarray(x, dtype=np.float64)
    sx, cx = np.sin(k * x[:, 0]), np.cos(k * x[:, 0])
    sy, cy = np.sin(k * x[:, 1]), np.cos(k * x[:, 1])
    return sx * cy, -cx * sy


def taylor_green_velocity(x, box, U: float, n: int = 1):
    """2D Taylor-Green vortex (docs/model.md) on a square periodic box of side L:

        u = U sin(k x) cos(k y),   v = -U cos(k x) sin(k y),   k = 2 pi n / L.

    It is divergence-free and an exact Navier-Stokes solution: U(t) = U exp(-2 nu k^2 t),
    with the pressure p = p0 - rho0 U(t)^2 (cos 2kx + cos 2ky)/4 balancing the advection.
    Returns an (N, 3) array (z = 0).
    """
    fx, fy = _tg_modes(x, box, n)
    v = np.zeros((np.asarray(x).shape[0], 3))
    v[:, 0] = U * fx
    v[:, 1] = U * fy
    return v


def taylor_green_amplitude(state, n: int = 1) -> float:
    """Least-squares amplitude of the Taylor-Green mode in the current velocities:

        A = sum_i m_i v_i . phi(x_i) / sum_i m_i |phi(x_i)|^2,
        phi = (sin kx cos ky, -cos kx sin ky),

    evaluated at the current (Lagrangian) positions, so it stays the mode's amplitude while
    the particles move.  A(t) / A(0) is compared with exp(-2 nu k^2 t) (docs/model.md).
    """
    fx, fy = _tg_modes(state.x, state.box, n)
    m = state.mass
    num = np.sum(m * (state.v[:, 0] * fx + state.v[:, 1] * fy))
    den = np.sum(m * (fx * fx + fy * fy))
    return float(num / den)
