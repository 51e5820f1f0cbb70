"""Run guards: stop a run within a step of a numerical blow-up, and report pairing as what it is.

    sim.guards = Guards(last_frame="out/last_frame.gsd")
    sim.run(10_000)       # raises GuardError naming the step, particles, quantity, likely cause

:meth:`sdpd.Simulation.run` calls :meth:`Guards.check` after every step (after the second half
kick, before the writers act), so a rejected step never enters a trajectory or a checkpoint.
With Delta the mean particle spacing and dt the time step, the checks are, in order (each can
be switched off; docs/io.md lists them with their defaults and causes):

Every step, from one compiled parallel pass over the particles (:func:`scan_particles`):

1. **non-finite values** in velocities, forces, densities (and every float extra; positions,
   which finite velocities keep finite, at the pair checks);
2. **speed**: ``max_i |v_i| dt`` > ``max_displacement`` Delta (default 1): a particle crossed a
   whole spacing in one step;
3. **acceleration**: ``max_i |a_i| dt^2`` > ``max_kick`` Delta (default 1): one step's force alone
   moves a particle by a spacing (16 x past the force limit of the time-step check);
   **kinetic energy**: the kinetic energy of the integrated particles grows by more than
   ``max_energy_growth`` (default 10) in one step (above a floor of every particle moving
   1e-3 Delta per step);
4. **density range**: rho_i = m_i d_i outside ``eos.valid_range`` if the EOS declares one, else
   ``density_range`` x rho0 (default [0.2, 5]);
5. **time step**: dt against the stability limits at the current state (sdpd.integrators.timestep), as
   ``sim.dt_policy`` says ("refuse": stop, "warn": warn once, "ignore": skip).

Every ``pair_period`` steps (default 500) and before every checkpoint, from the neighbour list
(:func:`nearest_partners2`; in cell-walk mode the list is built for the check and dropped):

6. **stop distance**: a pair closer than ``stop_distance`` Delta (default 1e-6).  Only there
   is the arithmetic in danger: the pair direction e_ij = r_ij/r_ij is computed from
   coordinates that agree to within (rounding of a coordinate) / r_ij ~ 1e-16 L / r_ij, and at
   r_ij = 0 it is 0/0;
7. **pairing** (models with an SPH kernel): the fraction of particles whose nearest neighbour is
   closer than ``pair_distance`` Delta (default 0.3).  Above ``paired_fraction`` (default 1%)
   a :class:`PairingWarning` is issued once, naming the kernel, rc/Delta and the remedy; the
   run goes on.  Kernels that are not positive definite (Lucy, the B-splines in 2D and 3D) let
   a kernel-summed-density liquid collapse into close pairs (Dehnen & Aly 2012, MNRAS 425,
   1068), and at large supports every kernel lets warm particles pair (the pair repulsion near
   r = 0 weakens as rc^-(D+2)); that is the model's behaviour, not a numerical blow-up
   (docs/io.md, "Pairing", has the measured kernels and supports).

Under a domain decomposition (:class:`sdpd.parallel.ParallelSimulation`) each rank checks the
rows of its own particles (``own_rows``) and every measurement is combined over the ranks
(``domains.allgather``) before a decision is taken, so every rank raises the same error at the
same check as the serial run.

The error message has the fixed form (``GuardError``)::

    step <S>: <quantity> <what> for particle ids [<ids>]; likely cause: <cause>

The cause says what the checks can tell apart: whether dt exceeded a stability limit at the
last good step (then: reduce dt), or was within every limit (then the forces changed within one
step: an interaction, an external force or the EOS, not the time step alone), or two particles
reached one position.  With ``last_frame`` the offending state is written there (one
double-precision GSD frame) before the error is raised.
"""
from __future__ import annotations

import math
import warnings

import numba as nb
import numpy as np

from .errors import SimulationError
from .physics.kernels import KERNELS
from .integrators.timestep import LIMIT_NAMES, TimeStepWarning, timestep_limits

__all__ = ["Guards", "GuardError", "PairingWarning", "scan_particles", "nearest_partners2"]

_CHUNKS = 64  # work units of the per-step scan (reduced serially afterwards)
_SPH_KERNELS = tuple(KERNELS.values())  # not the DPD family's pair weights: soft forces overlap


class GuardError(SimulationError):
    """A guard tripped; ``step``, ``quantity``, ``ids`` (global ids), ``cause`` attributes."""

    def __init__(self, step, quantity, what, ids, cause):
        self.step, self.quantity, self.ids, self.cause = int(step), quantity, list(ids), cause
        shown = ", ".join(str(i) for i in self.ids[:10]) + (", ..." if len(self.ids) > 10 else "")
        super().__init__(f"step {self.step}: {quantity} {what} for particle ids [{shown}]; "
                         f"likely cause: {cause}")


class PairingWarning(UserWarning):
    """A model with an SPH kernel formed close particle pairs (see :class:`Guards`)."""


@nb.njit(cache=True, parallel=True)
def _scan(v, f, f2, inv_m, mass, rho, n_chunks):
    """Per chunk: z (0 if every entry is finite, else NaN: x * 0 is 0 only for finite x),
    max |v|^2, max |a|^2, sum m |v|^2 and sum m of the integrated particles, min and max rho.
    Branch-free reductions, so the loop is as cheap as reading the arrays."""
    n = v.shape[0]
    out = np.empty((n_chunks, 7))
    size = (n + n_chunks - 1) // n_chunks
    has_f2 = f2.shape[0] == n
    has_rho = rho.shape[0] == n
    for c in nb.prange(n_chunks):
        z, v2m, a2m, mv2, msum = 0.0, 0.0, 0.0, 0.0, 0.0
        rlo, rhi = np.inf, -np.inf
        for i in range(c * size, min(n, (c + 1) * size)):
            v0, v1, v2 = v[i, 0], v[i, 1], v[i, 2]
            f0, f1, fz = f[i, 0], f[i, 1], f[i, 2]
            if has_f2:
                f0 += f2[i, 0]
                f1 += f2[i, 1]
                fz += f2[i, 2]
            z += (v0 * 0.0 + v1 * 0.0 + v2 * 0.0) + (f0 * 0.0 + f1 * 0.0 + fz * 0.0)
            s = v0 * v0 + v1 * v1 + v2 * v2
            v2m = max(v2m, s)
            w = inv_m[i]
            a2m = max(a2m, (f0 * f0 + f1 * f1 + fz * fz) * w * w)
            m = mass[i] if w > 0.0 else 0.0
            mv2 += m * s
            msum += m
            if has_rho:
                r = rho[i]
                z += r * 0.0
                rlo = min(rlo, r)
                rhi = max(rhi, r)
        out[c, 0], out[c, 1], out[c, 2], out[c, 3], out[c, 4], out[c, 5], out[c, 6] = \
            z, v2m, a2m, mv2, msum, rlo, rhi
    return out


def scan_particles(v, f, inv_m, mass, f2=None, rho=None) -> dict:
    """One parallel pass over the particles: ``finite`` (every entry of v, f (+ f2) and rho is
    finite), ``v2max`` = ``max |v_i|^2`` [length^2/time^2], ``a2max`` = ``max |f_i (+ f2_i)|^2 inv_m_i^2``
    [length^2/time^4] (inv_m = 0 for particles that are not integrated), ``rho_min``,
    ``rho_max`` [mass/length^D] (inf/-inf without ``rho``), ``kinetic_energy`` =
    ``sum m_i |v_i|^2 / 2`` [energy] and ``mass`` = sum m_i [mass] over the integrated particles."""
    out = _scan(v, f, np.empty((0, 3)) if f2 is None else f2, inv_m, mass,
                np.empty(0) if rho is None else rho, _CHUNKS)
    return {"finite": bool(out[:, 0].sum() == 0.0), "v2max": float(out[:, 1].max()),
            "a2max": float(out[:, 2].max()), "kinetic_energy": 0.5 * float(out[:, 3].sum()),
            "mass": float(out[:, 4].sum()), "rho_min": float(out[:, 5].min()),
            "rho_max": float(out[:, 6].max())}


@nb.njit(cache=True)
def nearest_partners2(x, L, shift, start, nbr):
    """Squared distance from each particle to its nearest listed partner (inf if none), and that
    partner's index (-1), over the half list ``start``/``nbr`` (both ends of every pair).

    Minimum images along each axis; ``shift`` is the Lees-Edwards offset of the image above the
    box (0 for an ordinary periodic box), applied to x when a pair crosses the y boundary."""
    n = x.shape[0]
    out = np.full(n, np.inf)
    partner = np.full(n, -1, np.int64)
    L0, L1, L2 = L[0], L[1], L[2]
    h0, h1, h2 = 0.5 * L0, 0.5 * L1, 0.5 * L2
    for i in range(n):
        xi0, xi1, xi2 = x[i, 0], x[i, 1], x[i, 2]
        for k in range(start[i], start[i + 1] - 1):
            j = nbr[k]
            d1 = xi1 - x[j, 1]
            sy = (1.0 if d1 > h1 else 0.0) - (1.0 if d1 < -h1 else 0.0)
            d1 -= sy * L1
            d0 = xi0 - x[j, 0] - sy * shift
            d0 -= (L0 if d0 > h0 else 0.0) - (L0 if d0 < -h0 else 0.0)
            d2 = xi2 - x[j, 2]
            d2 -= (L2 if d2 > h2 else 0.0) - (L2 if d2 < -h2 else 0.0)
            s = d0 * d0 + d1 * d1 + d2 * d2
            if s < out[i]:
                out[i], partner[i] = s, j
            if s < out[j]:
                out[j], partner[j] = s, i
    return out, partner


def _fraction(value, name, lo_open=False):
    v = float(value)
    if not (math.isfinite(v) and (v > 0 if lo_open else v >= 0)):
        raise ValueError(f"Guards: {name} must be {'>' if lo_open else '>='} 0, got {value!r}")
    return v


class Guards:
    """The run checks of a simulation (module docstring); lengths are in units of the mean
    spacing Delta, and 0 or None switches a check off.

    Parameters
    ----------
    max_displacement : float
        Largest ``|v| dt`` per step [Delta], default 1.
    max_kick : float
        Largest ``|a| dt^2`` per step [Delta], default 1.
    max_energy_growth : float
        Largest growth factor of the kinetic energy of the integrated particles in one step,
        default 10, checked above a floor of sum m (1e-3 Delta/dt)^2 / 2 (every particle moving
        a thousandth of a spacing per step).
    density_range : (float, float) or None
        Allowed rho/rho0 when the EOS declares no ``valid_range``; default (0.2, 5).
    timestep : bool
        Check dt against the stability limits every step (policy: ``sim.dt_policy``).
    stop_distance : float
        Stop when a pair is closer than this [Delta], default 1e-6.
    pair_distance : float
        A particle with a partner closer than this [Delta] is paired, default 0.3.
    paired_fraction : float
        Warn (PairingWarning, once) when more than this fraction of the particles is paired,
        default 0.01; 0 never warns.  Only for models with an SPH kernel.
    pair_period : int
        Steps between the pair-distance checks (stop distance, pairing), default 500.
    last_frame : str or path, optional
        Write the offending state to this GSD file when a guard trips.
    report : callable, optional
        ``report(text)`` receives the pairing warning; default ``warnings.warn`` with
        :class:`PairingWarning`.
    """

    def __init__(self, max_displacement=1.0, max_kick=1.0, max_energy_growth=10.0, density_range=(0.2, 5.0),
                 timestep: bool = True, stop_distance=1e-6, pair_distance=0.3,
                 paired_fraction=0.01, pair_period: int = 500, last_frame=None, report=None):
        self.max_displacement = _fraction(max_displacement or 0.0, "max_displacement")
        self.max_kick = _fraction(max_kick or 0.0, "max_kick")
        self.max_energy_growth = _fraction(max_energy_growth or 0.0, "max_energy_growth")
        if 0 < self.max_energy_growth <= 1:
            raise ValueError(f"Guards: max_energy_growth must be > 1 (or 0 = off), got {max_energy_growth!r}")
        self.stop_distance = _fraction(stop_distance or 0.0, "stop_distance")
        self.pair_distance = _fraction(pair_distance, "pair_distance", lo_open=True)
        self.paired_fraction = _fraction(paired_fraction or 0.0, "paired_fraction")
        if self.paired_fraction > 1:
            raise ValueError(f"Guards: paired_fraction must be <= 1, got {paired_fraction!r}")
        if isinstance(pair_period, bool) or not isinstance(pair_period, (int, np.integer)) or pair_period < 1:
            raise ValueError(f"Guards: pair_period must be an integer >= 1, got {pair_period!r}")
        if density_range is not None:
            lo, hi = (float(v) for v in density_range)
            if not (0 <= lo < hi):
                raise ValueError(f"Guards: density_range must be (lo, hi) with 0 <= lo < hi, got "
                                 f"{density_range!r}")
            density_range = (lo, hi)
        self.density_range, self.timestep, self.pair_period = density_range, bool(timestep), int(pair_period)
        self.last_frame, self.report = last_frame, report
        self.last_limits = None  # dt limits at the last good step
        self._limits_now = None  # and at the step being checked
        self.pairing = None      # (step, paired fraction, smallest pair distance) of the last check
        self.pairing_warning = None  # the warning's text once issued
        self._warned_dt = False
        self._kinetic_energy = None  # at the last good step
        # under a domain decomposition (sdpd.parallel): the rows of the domain's own particles
        # (a function), the communicator whose allgather combines the domains' measurements,
        # and quiet (no warnings or reports: the ranks other than 0).  Every decision is taken on
        # the combined numbers, so every rank raises the same GuardError at the same check.
        self.own_rows = None
        self.domains = None
        self.quiet = False

    # ------------------------------------------------------------------ helpers
    def _tightest(self, sim):
        """(name, limit, dt/limit, where) of the tightest dt limit: the last good step's, or this
        step's on the first check."""
        lim, where = self.last_limits, "at the last good step"
        if lim is None:
            lim, where = self._limits_now, "at this step"
        names = [k for k in LIMIT_NAMES if k in lim]
        which = min(names, key=lambda k: lim[k])
        ratio = sim.integrator.dt / lim[which] if lim[which] > 0 else math.inf
        return which, lim[which], ratio, where

    def _cause(self, sim):
        """What the checks can tell: dt against the stability limits."""
        dt = sim.integrator.dt
        if self.last_limits is None and self._limits_now is None:
            return f"dt = {dt:g} too large for the initial state, or a force that is not finite"
        which, limit, ratio, where = self._tightest(sim)
        if ratio > 1:
            return (f"dt = {dt:g} is {ratio:.3g} x the {which} limit {limit:.3g} {where}: reduce dt"
                    + (", or raise the sound speed" if which == "acoustic" else ""))
        return (f"not the time step alone: dt = {dt:g} was within every stability limit {where} "
                f"(tightest: {which}, {ratio:.2g} x its limit {limit:.3g}), so a force grew within "
                f"one step -- check the interaction parameters, external and wall forces and the EOS "
                f"at these particles (last_frame.gsd)")

    def _density_cause(self, sim, vmax):
        """A density out of range: dt past a limit, or a flow fast enough to compress the liquid."""
        which, limit, ratio, where = self._tightest(sim)
        eos = sim.model.eos
        if ratio > 1 or eos is None:
            return self._cause(sim)
        mach = vmax / eos.sound_speed()
        return (f"the flow compresses the liquid beyond the range: largest Mach number |v|/c = "
                f"{mach:.2g} (a weakly compressible liquid changes its density by about Ma), with dt "
                f"within every limit {where}; raise the sound speed, slow the flow, or widen the "
                f"range if the EOS holds beyond it")

    def _trip(self, sim, quantity, what, ids, cause=None):
        if self.last_frame is not None and self.own_rows is None:  # (decomposed: sdpd.parallel writes it)
            try:
                from .io.gsd_writer import write_gsd_frame
                write_gsd_frame(self.last_frame, sim)
            except Exception as exc:  # the error below matters more than the frame
                warnings.warn(f"Guards: could not write the last frame ({exc})")
        raise GuardError(sim.step, quantity, what, np.sort(np.asarray(ids)), cause or self._cause(sim))

    def density_bounds(self, sim):
        """(lo, hi) mass-density bounds, or None (no check: no range, or a model without an EOS)."""
        eos = sim.model.eos
        if eos is None:
            return None
        vr = eos.valid_range
        if vr is not None:
            return float(vr[0]), float(vr[1])
        if self.density_range is None:
            return None
        return self.density_range[0] * eos.rho0, self.density_range[1] * eos.rho0

    @staticmethod
    def _largest(values, k=10):
        return np.argsort(values)[-k:][::-1]

    @staticmethod
    def _speeds(st):
        """|v_i| of every particle (for the ids of a message; the checks use the scan)."""
        return np.sqrt((st.v ** 2).sum(1))

    # ------------------------------------------------------------------ over the domains
    def _own(self, a):
        """``a`` (per row) on the rows this check covers: all, or the domain's own."""
        return a if a is None or self.own_rows is None else a[self.own_rows()]

    def _gather(self, value) -> list:
        return [value] if self.own_rows is None else self.domains.allgather(value)

    def _any(self, flag) -> bool:
        return any(self._gather(bool(flag)))

    def _top_ids(self, sim, values, k=10):
        """Global ids of the particles with the ``k`` largest ``values`` (per row), over every domain."""
        vals, ids = self._own(values), self._own(sim.state.id)
        top = self._largest(vals, k)
        parts = self._gather((vals[top], ids[top]))
        v, i = (np.concatenate([p[n] for p in parts]) for n in (0, 1))
        return i[self._largest(v, k)]

    def _ids_where(self, sim, mask):
        """Global ids of the particles of ``mask`` (per row), over every domain."""
        return np.concatenate(self._gather(self._own(sim.state.id)[self._own(mask)]))

    def _scan(self, sim, rho=None) -> dict:
        """:func:`scan_particles` of the covered rows, combined over the domains."""
        st = sim.state
        s = scan_particles(self._own(st.v), self._own(sim.f), self._own(sim.inverse_masses), self._own(st.mass),
                           self._own(sim.f2), self._own(rho))
        if self.own_rows is None:
            return s
        parts = self.domains.allgather(s)
        out = {k: max(p[k] for p in parts) for k in ("v2max", "a2max", "rho_max")}
        out.update({k: sum(p[k] for p in parts) for k in ("kinetic_energy", "mass")})
        out["rho_min"] = min(p["rho_min"] for p in parts)
        out["finite"] = all(p["finite"] for p in parts)
        return out

    def _limits(self, sim, d, vmax, amax) -> dict:
        """The dt limits at the largest speed and acceleration of every domain, each the
        smallest of the domains' (the serial limit where a limit is a minimum over particles;
        a limit from a mean, as DPDE's conduction limit from the mean temperature, is then the
        most restrictive domain's)."""
        lim = timestep_limits(sim.model, sim.state, d=d, vmax=vmax, amax=amax)
        if self.own_rows is None:
            return lim
        parts = self.domains.allgather(lim)
        return {k: min(p[k] for p in parts) for k in lim}

    # ------------------------------------------------------------------ the checks
    def begin(self, sim):
        """Take the current state as the last good one (called by Simulation.run before its
        first step): its kinetic energy and dt limits are the references of the next check."""
        s = self._scan(sim)
        if s["finite"]:
            self._kinetic_energy = s["kinetic_energy"]
            self.last_limits = self._limits(sim, sim.density, math.sqrt(s["v2max"]), math.sqrt(s["a2max"]))

    def check(self, sim, full=False):
        """Raise :class:`GuardError` if the state after the current step is bad; ``full``: the
        pair-distance checks too, whatever the step (before a checkpoint)."""
        st = sim.state
        d = sim.density
        rho = st.mass * d if d is not None and d.shape[0] == st.N else None
        s = self._scan(sim, rho)
        self._limits_now = None
        if not s["finite"]:
            self._non_finite(sim, rho)
        bad_fields = [name for name, a in st.extra.items() if a.dtype.kind == "f" and not np.isfinite(self._own(a)).all()]
        bad_fields = set().union(*self._gather(bad_fields))
        for name, a in st.extra.items():
            if name in bad_fields:
                self._trip(sim, name, "is not finite", self._ids_where(sim, ~np.isfinite(a.reshape(a.shape[0], -1)).all(axis=1)))
        dt, delta = sim.integrator.dt, st.spacing
        vmax, amax = math.sqrt(s["v2max"]), math.sqrt(s["a2max"])
        lim = self._limits(sim, d, vmax, amax)
        self._limits_now = lim
        if self.max_displacement and vmax * dt > self.max_displacement * delta:
            self._trip(sim, "speed", f"|v| dt = {vmax * dt / delta:.3g} Delta per step, above the limit "
                       f"{self.max_displacement:g} Delta,", self._top_ids(sim, self._speeds(st)))
        if self.max_kick and amax * dt * dt > self.max_kick * delta:
            f = sim.f if sim.f2 is None else sim.f + sim.f2
            acc = np.sqrt((f ** 2).sum(1)) * sim.inverse_masses
            self._trip(sim, "acceleration", f"|a| dt^2 = {amax * dt * dt / delta:.3g} Delta per step, "
                       f"above the limit {self.max_kick:g} Delta,", self._top_ids(sim, acc))
        ke, ke_prev = s["kinetic_energy"], self._kinetic_energy
        floor = 0.5 * s["mass"] * (1e-3 * delta / dt) ** 2
        if self.max_energy_growth and ke_prev is not None and ke > self.max_energy_growth * max(ke_prev, floor):
            speed = self._speeds(st) * (sim.inverse_masses > 0)
            self._trip(sim, "kinetic energy", f"grew {ke / ke_prev:.3g} x in one step ({ke_prev:.4g} -> "
                       f"{ke:.4g}), above the limit {self.max_energy_growth:g} x,", self._top_ids(sim, speed))
        bounds = self.density_bounds(sim) if rho is not None else None
        if bounds is not None and (s["rho_min"] < bounds[0] or s["rho_max"] > bounds[1]):
            lo, hi = bounds
            worst = s["rho_min"] if s["rho_min"] < lo else s["rho_max"]
            self._trip(sim, "density", f"{worst:.4g} outside the valid range [{lo:.4g}, {hi:.4g}]",
                       self._ids_where(sim, (rho < lo) | (rho > hi)), self._density_cause(sim, vmax))
        if self.timestep and sim.dt_policy != "ignore" and dt > lim["limit"]:
            which = min((k for k in LIMIT_NAMES if k in lim),
                        key=lambda k: lim[k])
            msg = f"limit {lim[which]:.4g} exceeded by dt = {dt:g}"
            if sim.dt_policy == "refuse":
                big = (np.sqrt((sim.f ** 2).sum(1)) * sim.inverse_masses if which == "force"
                       else (st.v ** 2).sum(1))
                self.last_limits = lim
                self._trip(sim, f"{which} time step", msg, self._top_ids(sim, big))
            elif not self._warned_dt:
                self._warned_dt = True
                if not self.quiet:
                    warnings.warn(f"step {sim.step}: {which} {msg}", TimeStepWarning, stacklevel=3)
        if full or sim.step % self.pair_period == 0:
            self.check_pairs(sim)
        self.last_limits = lim
        self._kinetic_energy = ke

    def _non_finite(self, sim, rho):
        st = sim.state
        arrays = [("position", st.x), ("velocity", st.v), ("force", sim.f)]
        if sim.f2 is not None:
            arrays.append(("force", sim.f2))
        if rho is not None:
            arrays.append(("density", rho))
        for name, a in arrays:
            bad = ~np.isfinite(a.reshape(a.shape[0], -1)).all(axis=1)
            if self._any(self._own(bad).any()):
                cause = None
                if name in ("force", "density") and not self._any(not np.isfinite(self._own(st.x)).all()):
                    near = self._own(self._nearest(sim)[0])[self._own(bad)]
                    close = min(self._gather(float(near.min()) if near.size else math.inf))
                    if self.stop_distance and close < (self.stop_distance * st.spacing) ** 2:
                        cause = self._coincidence_cause(sim, math.sqrt(close))
                self._trip(sim, name, "is not finite", self._ids_where(sim, bad), cause)

    def _nearest(self, sim):
        nl = sim.engine.nlist
        stored = nl.has_pairs  # a list the engine keeps (not one built for this check)
        le = sim.engine.lees_edwards
        shift = le.offset(sim.state.box) if le is not None else 0.0
        out = nearest_partners2(sim.state.x, sim.state.box.L, shift, nl.start, nl.neighbors)
        if not stored:
            nl.drop_pairs()
        return out

    def _coincidence_cause(self, sim, r):
        kern = sim.model.kernel
        text = (f"two particles at one position ({r:.3g} apart, Delta = {sim.state.spacing:.3g}): "
                f"the pair direction is lost to rounding")
        sph = isinstance(kern, _SPH_KERNELS)
        if sph and (self.pairing_warning is not None or sim.state.dim not in kern.positive_definite_dims):
            text += (f"; the liquid pairs with the {kern.name} kernel at rc = {kern.rc / sim.state.spacing:.3g} "
                     f"Delta in {sim.state.dim}D (docs/io.md, \"Pairing\"): use a Wendland kernel at a "
                     f"smaller rc")
        elif self.last_limits is not None or self._limits_now is not None:
            if self._tightest(sim)[2] > 1:  # thrown together by a too-large step
                text += "; " + self._cause(sim)
        return text

    def check_pairs(self, sim):
        """The stop distance and the pairing measurement (see the module docstring)."""
        st = sim.state
        bad_x = ~np.isfinite(st.x).all(axis=1)
        if self._any(self._own(bad_x).any()):  # (finite velocities keep them finite; checked here too)
            self._trip(sim, "position", "is not finite", self._ids_where(sim, bad_x))
        if not (self.stop_distance or self.paired_fraction):
            return
        near2 = self._nearest(sim)[0]
        own = self._own(near2)
        parts = self._gather((float(own.min()) if own.size else math.inf, own.shape[0],
                              int(np.count_nonzero(own < (self.pair_distance * st.spacing) ** 2))))
        nearest, n, n_paired = min(p[0] for p in parts), sum(p[1] for p in parts), sum(p[2] for p in parts)
        delta = st.spacing
        if self.stop_distance and nearest < (self.stop_distance * delta) ** 2:
            r = math.sqrt(nearest)
            self._trip(sim, "pair distance", f"{r:.3g} below the stop distance "
                       f"{self.stop_distance * delta:.3g}", self._ids_where(sim, near2 < (self.stop_distance * delta) ** 2),
                       self._coincidence_cause(sim, r))
        kern = sim.model.kernel
        if not isinstance(kern, _SPH_KERNELS) or n == 0:
            return  # DPD-like soft forces overlap by design: no pairing to report
        frac = n_paired / n
        self.pairing = (sim.step, frac, math.sqrt(nearest))
        if self.paired_fraction and frac > self.paired_fraction and self.pairing_warning is None:
            self.pairing_warning = pairing_message(sim.step, frac, self.pairing[2], self.pair_distance,
                                                   kern, delta, st.dim)
            if self.quiet:
                pass
            elif self.report is not None:
                self.report(self.pairing_warning)
            else:
                warnings.warn(self.pairing_warning, PairingWarning, stacklevel=3)


def pairing_message(step, fraction, r_min, pair_distance, kernel, delta, dim):
    """The pairing warning's text: what was measured, what it is, the remedy."""
    text = (f"step {step}: pairing: {100 * fraction:.3g}% of the particles have a partner closer than "
            f"{pair_distance:g} Delta (closest pair {r_min / delta:.3g} Delta); kernel {kernel.name}, "
            f"rc = {kernel.rc / delta:.3g} Delta. ")
    if dim not in kernel.positive_definite_dims:
        text += (f"The {kernel.name} kernel is not positive definite in {dim}D (its Fourier transform "
                 f"is negative at some wavenumbers), which lets a kernel-summed-density liquid "
                 f"collapse into close pairs (the pairing instability; Dehnen & Aly 2012). ")
    text += ("At large supports every kernel lets warm particles pair: the pair repulsion near r = 0, "
             "(P_i/d_i^2 + P_j/d_j^2) F(0) r, weakens as rc^-(D+2). ")
    return text + ("This is the model's behaviour, not a numerical blow-up: the run goes on. Remedy: "
                   "a Wendland kernel (wendland_c2, wendland_c4, wendland_c6) at a smaller support, "
                   "e.g. wendland_c4 at rc = 2.5 Delta; measured kernels and supports: docs/io.md, "
                   "\"Pairing\".")
