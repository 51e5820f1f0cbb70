"""Time-averaged profiles along an axis (docs/walls-and-flows.md): density, velocity,
temperature and stress (kinetic + pair, Irving-Kirkwood) in slabs, with block-average error bars::

    prof = ProfileLogger(axis=1, bins=30, period=10, types=[0])
    sim.loggers.append(prof)
    sim.run(20000)
    table = prof.result(start_step=5000)       # dict of arrays: centre, rho, vx, kT, ... and *_err
    prof.write_csv("profile.csv", start_step=5000)

Every ``period`` steps the logger bins the selected particles by position along ``axis`` into
``bins`` slabs of [lo, hi) (default the whole box) and stores the per-slab sums

    n, sum m, sum m v_a, sum m v_a v_b      (a, b = x, y, z)

of that sample and, with ``pair_stress`` (default), the slab's share W_k^{ab} of the pair virial
sum r_ij^a f_ij^b, split into the conservative, dissipative and random forces.  A result is
formed over blocks of consecutive samples (``n_blocks``):

    rho    = <sum m> / V_slab
    v_a    = sum m v_a / sum m                          (mass-weighted mean velocity)
    kT_a   = (sum m v_a^2 - (sum m v_a)^2/sum m) / n     (per component, about the slab's mean
    kT     = mean of kT_a over the D components          velocity: peculiar temperature)
    K_ab   = sum m v_a v_b - (sum m v_a)(sum m v_b)/sum m              (peculiar kinetic part)
    s_ab   = -(K_ab + W_ab) / V_slab                    (stress, columns sxx, sxy, ...)

each block giving one value; the estimate is the mean of the blocks and its error the standard
error of the block means (honest when a block is much longer than the correlation time;
:func:`sdpd.analysis.measurements.block_average`).  The stress comes with its parts s_ab_kin = -K_ab / V_slab
and s_ab_cons, s_ab_diss, s_ab_rand = -W_ab / V_slab of the conservative, dissipative and random
pair forces (columns ``sxy_kin``, ``sxy_cons``, ...); without ``pair_stress`` only ``sxy_kin``.

Pair part (Irving & Kirkwood 1950, segment convention; :mod:`sdpd.engine.slab_virial`): each
pair's r_ij^a f_ij^b is shared among the slabs in proportion to the length of the segment r_j
-> r_i inside each slab, which makes the slab stress the slab average of the method-of-planes
stress (Todd, Evans & Daivis 1995).  The forces are the model's own pair forces of the step's
force evaluation (at v~, with the step's noise, as the virial of ``Simulation.thermo``;
docs/walls-and-flows.md), shared by the engine's slab-virial pass (:meth:`sdpd.engine.PairEngine.request_slab_virial`),
so the slab sums W_k add up to the box virial when the slabs tile the box.  Every pair counts,
whatever the ``types`` selection (fluid-wall pairs of a channel included, for the part of their
segment inside [lo, hi)); the kinetic part and the other columns use the selected types only.
External (body) forces are not stresses and do not enter.  For a flow u_x(y) along y slabs the
shear stress is s_yx = -(x-momentum flux across y planes): eta du_x/dy in a Newtonian fluid.
The ER-SDPD friction is not central (docs/model.md), so s_xy != s_yx.

A flow gradient inside a slab adds (du/dy * width)^2 m/12 to kT: use slabs narrow enough.
"""
from __future__ import annotations

import csv
import math

import numpy as np

__all__ = ["ProfileLogger", "read_profile_csv", "write_profile_table"]

_COMP = "xyz"
_NKIN = 14  # n, sum m, sum m v (3), sum m v v (9)
_CATEGORIES = ("cons", "diss", "rand")  # pair virial categories of the engine (C, D, R)


class ProfileLogger:
    """Slab profiles along ``axis`` (see the module docstring).

    Parameters
    ----------
    axis : int
        0, 1 or 2 (x, y, z).
    bins : int
        Number of slabs, >= 1.
    period : int
        Steps between samples, >= 1.
    types : sequence of int, optional
        Particle types included (default all).
    lo, hi : float, optional
        Binned range [length]; default [0, L_axis).
    start_step : int
        Samples before this step are not stored (equilibration).
    pair_stress : bool
        Also bin the pair virial (needs a :class:`~sdpd.simulation.Simulation`; the first use
        compiles the engine's slab-virial pass).  Default True.
    particle_stress : bool
        Also bin the model's per-particle stresses tau_i (:meth:`sdpd.models.base.PairModel.particle_stresses`:
        the polymer stress of a viscoelastic model) as sum_i tau_i / d_i / V_slab, the columns
        ``tau_xx``, ``tau_yy``, ``tau_xy`` (3D also ``tau_zz``) and ``N1`` = tau_xx - tau_yy.
        They are part of the pair virial too (their force is a pair force), so ``s_ab_cons``
        includes them; these columns give them apart.  Default False.
    """

    def __init__(self, axis: int = 1, bins: int = 20, period: int = 10, types=None, lo=None, hi=None,
                 start_step: int = 0, pair_stress: bool = True, particle_stress: bool = False):
        if axis not in (0, 1, 2):
            raise ValueError(f"ProfileLogger: axis must be 0, 1 or 2, got {axis!r}")
        if isinstance(bins, bool) or not isinstance(bins, int) or bins < 1:
            raise ValueError(f"ProfileLogger: bins must be an integer >= 1, got {bins!r}")
        if isinstance(period, bool) or not isinstance(period, int) or period < 1:
            raise ValueError(f"ProfileLogger: period must be an integer >= 1, got {period!r}")
        self.axis, self.bins, self.period = axis, bins, period
        self.types = None if types is None else tuple(int(t) for t in np.atleast_1d(types))
        self.lo, self.hi, self.start_step = lo, hi, int(start_step)
        self.pair_stress = bool(pair_stress)
        self.particle_stress = bool(particle_stress)
        self._npair = 27 if self.pair_stress else 0
        self._ncol = _NKIN + self._npair + (6 if self.particle_stress else 0)
        self.steps: list = []
        self._samples: list = []  # each (bins, 1 + 1 + 3 + 9 [+ 27 pair virial] [+ 6 particle stress])
        self._dim = None
        self._slab_volume = None

    def _range(self, box):
        lo = 0.0 if self.lo is None else float(self.lo)
        hi = box.L[self.axis] if self.hi is None else float(self.hi)
        if not hi > lo:
            raise ValueError(f"ProfileLogger: need hi > lo, got [{lo}, {hi})")
        if lo < 0.0 or hi > box.L[self.axis] * (1.0 + 1e-12):
            raise ValueError(f"ProfileLogger: [{lo}, {hi}) must lie inside the box [0, {box.L[self.axis]})")
        return lo, hi

    def _pair_virial(self, sim, lo, hi):
        """(bins, 27) slab pair virial of the current step (module docstring).

        From the step's own force evaluation when it collected it (the engine's request is this
        logger's and the step's evaluation wanted the virial: every step at which a logger
        acts); otherwise (the first sample, or another request active) from a re-evaluation at
        the current velocities with the same pair noise, which leaves the engine's virial of the
        step, and any other request, as they were."""
        eng = sim.engine
        req = (self.axis, float(lo), float(hi), self.bins)
        if eng.slab_virial_request == req and eng.slab_virial_step == sim.step:
            return eng.slab_virial.reshape(self.bins, 27).copy()
        other = eng.slab_virial_request if eng.slab_virial_request != req else None
        saved = (eng.virial, eng.virial_step, eng.slab_virial, eng.slab_virial_step)
        eng.request_slab_virial(*req)
        st = sim.state
        f2 = None if sim.f2 is None else np.empty_like(sim.f2)
        sc = None if sim.sc is None else np.empty_like(sim.sc)
        eng.forces(st, st.v, sim.step, sim.integrator.dt, sim.seed, np.empty_like(sim.f), True, f2, sc)
        out = eng.slab_virial.reshape(self.bins, 27).copy()
        eng.virial, eng.virial_step, eng.slab_virial, eng.slab_virial_step = saved
        if other is not None:  # another logger's request stays active
            eng.request_slab_virial(*other)
        return out

    def act(self, sim):
        if sim.step < self.start_step:
            return
        st = sim.state
        lo, hi = self._range(st.box)
        self._dim = st.dim
        self._box_edge = float(st.box.L[self.axis])
        self._slab_volume = st.box.volume / st.box.L[self.axis] * (hi - lo) / self.bins
        sel = np.ones(st.N, bool) if self.types is None else np.isin(st.type, self.types)
        y = st.x[sel, self.axis]
        b = np.floor((y - lo) / (hi - lo) * self.bins).astype(np.int64)
        ok = (b >= 0) & (b < self.bins)
        b = b[ok]
        m = st.mass[sel][ok]
        v = st.v[sel][ok]
        out = np.zeros((self.bins, self._ncol))
        out[:, 0] = np.bincount(b, minlength=self.bins)
        out[:, 1] = np.bincount(b, weights=m, minlength=self.bins)
        for a in range(3):
            out[:, 2 + a] = np.bincount(b, weights=m * v[:, a], minlength=self.bins)
            for c in range(3):
                out[:, 5 + 3 * a + c] = np.bincount(b, weights=m * v[:, a] * v[:, c], minlength=self.bins)
        if self.pair_stress:
            out[:, _NKIN:_NKIN + 27] = self._pair_virial(sim, lo, hi)
        if self.particle_stress:
            tau = sim.model.particle_stresses(st, sim.density)
            if tau is None:
                raise ValueError(f"ProfileLogger: particle_stress needs a model with per-particle stresses; "
                                 f"{type(sim.model).__name__} has none")
            w = (1.0 / sim.density)[sel][ok]
            for k in range(6):
                out[:, _NKIN + self._npair + k] = np.bincount(b, weights=tau[sel][ok][:, k] * w, minlength=self.bins)
        self.steps.append(sim.step)
        self._samples.append(out)

    @property
    def n_samples(self) -> int:
        return len(self._samples)

    def saved_arrays(self) -> dict:
        """Everything the logger has accumulated, as arrays (a checkpoint stores them, so that a
        restarted run's profile equals the uninterrupted run's): the sample steps, the samples
        (n_samples, bins, columns), the start step, and the geometry of the last sample."""
        geo = [np.nan if v is None else float(v) for v in (self._dim, getattr(self, "_box_edge", None),
                                                           self._slab_volume)]
        return {"steps": np.asarray(self.steps, dtype=np.int64),
                "samples": np.asarray(self._samples, dtype=np.float64).reshape(-1, self.bins, self._ncol),
                "start_step": np.array([self.start_step], dtype=np.int64),
                "geometry": np.array(geo)}

    def restore_arrays(self, arrays: dict, sim=None) -> None:
        """Continue from :meth:`saved_arrays` (of a logger with the same bins, columns and range).
        With ``sim`` and samples of the pair stress, the slab-virial request that the first
        sample made is renewed on ``sim``'s engine, so that the next samples come from their
        steps' own force evaluations, as they did before the checkpoint."""
        samples = np.asarray(arrays["samples"], dtype=np.float64)
        if samples.ndim != 3 or samples.shape[1:] != (self.bins, self._ncol):
            raise ValueError(f"ProfileLogger: saved samples of shape {samples.shape[1:]} do not fit "
                             f"{self.bins} bins x {self._ncol} columns")
        self.steps = [int(s) for s in arrays["steps"]]
        self._samples = list(samples.copy())
        self.start_step = int(arrays["start_step"][0])
        dim, edge, vol = (float(v) for v in arrays["geometry"])
        if not math.isnan(dim):
            self._dim, self._box_edge, self._slab_volume = int(dim), edge, vol
        if sim is not None and self.pair_stress and self.steps:
            lo, hi = self._range(sim.state.box)
            sim.engine.request_slab_virial(self.axis, float(lo), float(hi), self.bins)

    def _blocks(self, start_step, n_blocks):
        keep = [s for st, s in zip(self.steps, self._samples) if st >= start_step]
        if len(keep) < n_blocks:
            raise ValueError(f"ProfileLogger: {len(keep)} samples after step {start_step} cannot fill "
                             f"{n_blocks} blocks")
        a = np.array(keep)
        bl = a.shape[0] // n_blocks
        a = a[a.shape[0] - bl * n_blocks:]
        return a.reshape(n_blocks, bl, self.bins, self._ncol).sum(axis=1), bl  # (blocks, bins, ncol)

    def result(self, start_step: int = 0, n_blocks: int = 10) -> dict:
        """Profiles with standard errors from ``n_blocks`` blocks of samples (module docstring)."""
        S, bl = self._blocks(start_step, n_blocks)
        n, M = S[..., 0], S[..., 1]
        with np.errstate(invalid="ignore", divide="ignore"):
            P = S[..., 2:5]
            MV = S[..., 5:_NKIN].reshape(S.shape[0], self.bins, 3, 3)
            vel = P / M[..., None]
            cov = MV - P[..., :, None] * P[..., None, :] / M[..., None, None]
            kTa = np.stack([cov[..., a, a] / n for a in range(3)], -1)
            stress = -cov / (bl * self._slab_volume)
        D = self._dim
        q = {"n": n / bl, "rho": M / (bl * self._slab_volume)}
        for a in range(D):
            q[f"v{_COMP[a]}"] = vel[..., a]
            q[f"kT{_COMP[a]}"] = kTa[..., a]
        q["kT"] = kTa[..., :D].mean(-1)
        q["sxy_kin"] = stress[..., 0, 1]
        if self.pair_stress:
            Wc = -S[..., _NKIN:_NKIN + 27].reshape(S.shape[0], self.bins, 3, 3, 3) / (bl * self._slab_volume)
            total = stress + Wc.sum(axis=2)
            for a in range(D):
                for c in range(D):
                    ab = _COMP[a] + _COMP[c]
                    q[f"s{ab}"] = total[..., a, c]
                    q[f"s{ab}_kin"] = stress[..., a, c]
                    for k, cat in enumerate(_CATEGORIES):
                        q[f"s{ab}_{cat}"] = Wc[..., k, a, c]
        if self.particle_stress:
            T = S[..., _NKIN + self._npair:] / (bl * self._slab_volume)
            q["tau_xx"], q["tau_yy"], q["tau_xy"] = T[..., 0], T[..., 1], T[..., 3]
            if D == 3:
                q["tau_zz"] = T[..., 2]
            q["N1"] = T[..., 0] - T[..., 1]
        out = {}
        for k, arr in q.items():
            out[k] = np.nanmean(arr, axis=0)
            out[k + "_err"] = np.nanstd(arr, axis=0, ddof=1) / math.sqrt(arr.shape[0])
        out = {"centre": self.centres(), **out}
        out["samples"] = np.full(self.bins, float(bl * n_blocks))
        return out

    def centres(self):
        if self._slab_volume is None:
            raise ValueError("ProfileLogger: no samples yet")
        lo = 0.0 if self.lo is None else float(self.lo)
        hi = self._hi_value()
        w = (hi - lo) / self.bins
        return lo + (np.arange(self.bins) + 0.5) * w

    def _hi_value(self):
        if self.hi is not None:
            return float(self.hi)
        return self._box_edge

    def write_csv(self, path, start_step: int = 0, n_blocks: int = 10):
        """Write :meth:`result` as CSV, one row per slab (header: column names)."""
        return write_profile_table(path, self.result(start_step, n_blocks))


def write_profile_table(path, table: dict):
    """Write a dict of equal-length arrays (a :meth:`ProfileLogger.result`, possibly with extra
    columns such as ``vx_exact``) as CSV: a header of column names, one row per slab."""
    names = list(table)
    rows = len(table[names[0]])
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(names)
        for k in range(rows):
            w.writerow([repr(float(table[c][k])) for c in names])
    return path


def read_profile_csv(path) -> dict:
    """Columns of a profile CSV as float arrays."""
    with open(path, newline="") as fh:
        rows = list(csv.reader(fh))
    names = rows[0]
    data = np.array([[float(v) for v in r] for r in rows[1:]])
    return {n: data[:, k] for k, n in enumerate(names)}
