"""Simulation: a state and its operations (model, integrator, writers, loggers), after HOOMD-blue.

    sim = Simulation(state, model, VelocityVerlet(dt=0.01), seed=1)
    sim.writers.append(GSDWriter("traj.gsd", period=100))
    sim.loggers.append(ThermoLogger("thermo.csv", period=10))
    sim.run(1000)

The order of work in a step is fixed (spec Sec. 11.2): drift + half kick, neighbour update,
density, per-particle fields, forces (noise keyed by the new step), second half kick, then the
operations whose period divides the new step.  Forces are computed once at construction, so
there is no set-up order to get wrong.
"""
from __future__ import annotations

import math
import time

import numpy as np

from .engine import PairEngine
from .integrators.schemes import VelocityVerlet
from .errors import SimulationError
from .models.base import PairModel
from .models.thermal import ThermalDomainError
from .analysis.observables import density_stats, kinetic_temperature, pressure_tensor
from .state import State, all_finite
from .integrators.timestep import check_timestep, timestep_limits

__all__ = ["Simulation", "SimulationError"]


class Simulation:
    """Parameters
    ----------
    state : State
    model : PairModel
    integrator : VelocityVerlet
    seed : int
        Seed of the pair noise (non-negative, < 2^63).
    skin : float, optional
        Verlet skin [length], default 0.05 rc.
    dt_policy : {"refuse", "warn", "ignore"}
        What to do when dt exceeds the spec Sec. 11.1 limits.
    lees_edwards : sdpd.boundaries.lees_edwards.LeesEdwards, optional
        Sheared periodic y boundary (spec Sec. 12); inert at shear rate 0.
    cell_walk : bool, optional
        Pair passes that walk the cell grid instead of a stored neighbour list (the same
        result bit for bit); default: when the skin is 0 (:class:`sdpd.engine.PairEngine`).

    Hooks (spec Sec. 12; :mod:`sdpd.boundaries.walls`, :mod:`sdpd.forces.body`):

    * ``frozen_types`` (set with :meth:`set_frozen_types`): particles of these types get
      1/m = 0 in the integrator, so they keep their velocity (a wall's set velocity) and drift
      with it; they still enter the density sums and receive pair forces.
    * ``drift_hooks``: objects with ``after_drift(sim)`` (and optionally ``before_drift(sim)``),
      called around the drift of each step, after ``step``/``time`` advanced and before the
      neighbour update (wall reflection, the Lees-Edwards wrap).
    * ``external_forces`` (add with :meth:`add_force`): objects with ``add_to(state, f)`` adding
      a force to ``f`` after every pair pass (body forces); they do not enter the virial.
    """

    def __init__(self, state: State, model: PairModel, integrator: VelocityVerlet, seed: int = 0,
                 skin=None, dt_policy: str = "refuse", step: int = 0, lees_edwards=None,
                 cell_walk=None):
        if not isinstance(state, State):
            raise TypeError("Simulation: state must be a sdpd.State")
        if not isinstance(model, PairModel):
            raise TypeError("Simulation: model must be a PairModel such as IsothermalSDPD")
        if model.dim != state.dim:
            raise ValueError(f"Simulation: the model is {model.dim}D (its kernel) but the state is {state.dim}D")
        seed = int(seed)
        if not 0 <= seed < 2 ** 63:
            raise ValueError(f"Simulation: seed must be in [0, 2^63), got {seed}")
        self.state, self.model, self.integrator = state, model, integrator
        self.seed, self.step, self.dt_policy = seed, int(step), dt_policy
        self.lees_edwards = lees_edwards
        v_rms = float(np.sqrt(np.mean(state.v[:, : state.dim] ** 2))) if state.N else 0.0
        self.engine = PairEngine(model, skin, lees_edwards=lees_edwards,
                                 dt=getattr(integrator, "dt", None), v_rms=v_rms, cell_walk=cell_walk)
        self.writers: list = []
        self.loggers: list = []
        self.drift_hooks: list = []
        self.external_forces: list = []
        self.frozen_types: tuple = ()
        self.time = self.step * integrator.dt
        if lees_edwards is not None:
            lees_edwards.set_time(self.time)
            if self.engine.lees_edwards is not None:
                self.drift_hooks.append(lees_edwards)
        n = state.N
        # f: the force (its conservative part for models with split_forces); f2: dissipative +
        # random part (split models only); sc: the model's per-particle scalar channels
        self.f = np.zeros((n, 3))
        self.f2 = np.zeros((n, 3)) if self.engine.split else None
        self.sc = np.zeros((n, self.engine.n_scalar)) if self.engine.n_scalar else None
        # force-evaluation velocities v~ (spec Sec. 11.2); only stored when lambda != 1/2
        self._vt = np.empty((n, 3)) if getattr(integrator, "needs_vt", False) else None
        self._inv_m = self._inverse_masses()
        self.integrator_arrays = None  # per-particle arrays an integrator carries between steps
        check = getattr(integrator, "check_model", None)
        if check is not None:
            check(model)
        self.timings = {"steps": 0, "seconds": 0.0}
        self._last_act = None  # the last step at which writers and loggers acted
        self.guards = None  # e.g. sdpd.guards.Guards(): checked after every step (check(sim))
        self._compute_forces(False, want_virial=True)
        check_timestep(integrator.dt, self.timestep_limits(), dt_policy)

    # ------------------------------------------------------------------ core
    def _compute_forces(self, use_vt, want_virial):
        st = self.state
        # f is overwritten by the force pass below, so only the predicted velocity travels
        carried = () if self._vt is None else (self._vt,)
        moved = self.engine.update_neighbors(st, carried=carried)
        if moved is not None:
            if self._vt is not None:
                self._vt = moved[0]
            self._inv_m = self._inverse_masses()
        v = self._vt if use_vt and self._vt is not None else st.v
        self.engine.forces(st, v, self.step, self.integrator.dt, self.seed, self.f, want_virial,
                           self.f2, self.sc)
        after = getattr(self.integrator, "after_forces", None)
        if after is not None:
            after(self, v)
        for ext in self.external_forces:
            ext.add_to(st, self.f)

    def _inverse_masses(self):
        """1/m_i, and 0 for particles of the frozen types (they are not kicked)."""
        inv = 1.0 / self.state.mass
        if self.frozen_types:
            inv[np.isin(self.state.type, self.frozen_types)] = 0.0
        return inv

    def set_frozen_types(self, types):
        """Freeze the particles of the given type indices (walls): no kick, drift at their velocity."""
        self.frozen_types = tuple(sorted(int(t) for t in types))
        self._inv_m = self._inverse_masses()

    def add_force(self, ext):
        """Register an external force (``ext.add_to(state, f)``) and add it to the current forces."""
        self.external_forces.append(ext)
        ext.add_to(self.state, self.f)

    def _wants(self, step):
        return [op for op in self.writers + self.loggers if step % op.period == 0]

    def _act(self, ops):
        for op in ops:
            op.act(self)
        self._last_act = self.step

    def run(self, steps: int, progress=None):
        """Advance ``steps`` time steps.  ``progress(sim)`` is called after every step if given.

        Writers and loggers act at every step divisible by their period, including the
        current step on the first call if they have not acted on it yet.
        """
        steps = int(steps)
        if steps < 0:
            raise ValueError("Simulation.run: steps must be >= 0")
        if self._last_act != self.step:
            self._act(self._wants(self.step))
        t0, step0 = time.perf_counter(), self.step
        if self.guards is not None:
            self.guards.begin(self)
        try:
            self._run_steps(steps, progress)
        except ThermalDomainError as exc:  # a model's own domain check, during the step's forces
            exc.args = (f"step {self.step}: {exc}",)
            raise
        finally:
            self.timings["steps"] += self.step - step0
            self.timings["seconds"] += time.perf_counter() - t0
        return self

    def _run_steps(self, steps, progress):
        st, integ = self.state, self.integrator
        hooks = self.drift_hooks
        for _ in range(steps):
            for h in hooks:
                before = getattr(h, "before_drift", None)
                if before is not None:
                    before(self)
            integ.first_half(self)
            self.step += 1
            self.time = self.step * integ.dt
            for h in hooks:
                h.after_drift(self)
            ops = self._wants(self.step)
            self._compute_forces(True, want_virial=bool(ops))
            integ.second_half(self)
            if self.guards is not None:
                self.guards.check(self)  # includes the finite check below
            elif not all_finite(self.f, st.v):
                self._check_finite()
            self._act(ops)
            if progress is not None:
                progress(self)

    def _check_finite(self):
        bad = ~np.isfinite(self.state.v).all(axis=1) | ~np.isfinite(self.f).all(axis=1)
        ids = self.state.id[bad][:10]
        raise SimulationError(f"non-finite velocity or force at step {self.step} for particle ids "
                              f"{ids.tolist()}: the run is unstable (dt too large, or c too small?)")

    # ------------------------------------------------------------------ observables
    @property
    def inverse_masses(self):
        """1/m_i of each particle, 0 for the frozen types (not integrated) [1/mass]."""
        return self._inv_m

    @property
    def density(self):
        """Number density d_i of each particle at the last force evaluation [1/length^D]."""
        return self.engine.d

    def thermo(self) -> dict:
        """Instantaneous thermodynamic quantities (spec Sec. 13.1; observables module).

        The pressure tensor's pair part is the virial of the force evaluation of the current
        step (forces at v~, with this step's noise).  If that step's evaluation did not collect
        it (no writer or logger acted), the forces are re-evaluated at the current velocities
        into a scratch array, with the same pair noise; the dynamics is not affected.
        """
        st = self.state
        if self.engine.virial_step != self.step:
            scratch = (None if self.f2 is None else np.empty_like(self.f2),
                       None if self.sc is None else np.empty_like(self.sc))
            self.engine.forces(st, st.v, self.step, self.integrator.dt, self.seed,
                               np.empty_like(self.f), True, *scratch)
        out = {"step": self.step, "time": self.time, "kT": kinetic_temperature(st)}
        out["kinetic_energy"] = st.kinetic_energy()
        mom = st.momentum()
        out.update({"px": float(mom[0]), "py": float(mom[1]), "pz": float(mom[2])})
        if self.engine.virial is not None:
            pt = pressure_tensor(st, self.engine.virial)
            D = st.dim
            for k in ("total", "kinetic", "conservative", "dissipative", "random"):
                out[f"P_{k}"] = float(np.trace(pt[k]) / D)
            out["Pxy"] = float(pt["total"][0, 1])  # kinetic + sum_pairs x_ij f_ij,y, over V
            # kinetic + sum_pairs y_ij f_ij,x, over V: the flux of x momentum across y planes.  The
            # ER-SDPD friction is not central (spec Sec. 9.1), so Pxy != Pyx; the shear viscosity of
            # a flow u_x(y) is eta = -<Pyx>/(du_x/dy) (docs/walls-and-flows.md)
            out["Pyx"] = float(pt["total"][1, 0])
        out["P_eos_mean"] = float(np.mean(self.model.pressures(st, self.engine.d)))
        if self.engine.d is not None:
            out.update(density_stats(st, self.engine.d))
        else:  # a model without a density pass (DPD): the box's mean mass density only
            rho = float(st.mass.sum() / st.box.volume)
            out.update({"rho_mean": rho, "rho_std": math.nan, "rho_min": math.nan, "rho_max": math.nan})
        extra = getattr(self.model, "thermo", None)
        if extra is not None:
            out.update(extra(st, self.engine.d))
        return out

    def timestep_limits(self):
        f = self.f if self.f2 is None else self.f + self.f2
        return timestep_limits(self.model, self.state, f, self.engine.d)

    def __repr__(self):
        return f"Simulation(step={self.step}, {self.state!r}, {self.model!r}, {self.integrator!r})"
