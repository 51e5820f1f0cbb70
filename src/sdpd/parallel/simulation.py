"""ParallelSimulation: one simulation over the ranks of an MPI communicator (docs/mpi.md).

Each rank holds a :class:`sdpd.Simulation` of its domain's particles and their ghosts
(:mod:`sdpd.parallel.exchange`), running the serial engine, model and integrator unchanged.
Rank 0 also holds a *view*: a serial Simulation of the whole system, filled from the gathered
particles at output steps, on which the writers, loggers and checkpoints act as in a serial run.
"""
from __future__ import annotations

import copy
import os
import sys
import time

import numpy as np

from ..boundaries.lees_edwards import LeesEdwardsNeighborList
from ..boundaries.oscillatory_shear import HomogeneousShearForce
from ..boundaries.curved import CurvedWalls
from ..boundaries.walls import Channel
from ..errors import SimulationError
from ..guards import GuardError, Guards
from ..forces.body import BodyForce, ReversePoiseuilleForce
from ..forces.bonded import AngleForce, BondForce
from ..io.checkpoint import save_checkpoint
from ..models.viscoelastic import OldroydBSDPD
from ..models.wall_sdpd import WallModel
from ..simulation import Simulation
from ..state import State
from .exchange import STATE_ARRAYS, GhostExchange
from .grid import DomainGrid, choose_grid

__all__ = ["NotDecomposedError", "ParallelSimulation", "share_cores", "world"]


class NotDecomposedError(SimulationError):
    """A feature of the simulation that does not run decomposed yet (raised before any step)."""


def world():
    """MPI.COMM_WORLD of mpi4py (ImportError with the install line when it is missing)."""
    try:
        from mpi4py import MPI
    except ImportError as exc:  # pragma: no cover - depends on the installation
        raise ImportError("sdpd.parallel needs mpi4py and an MPI library: pip install 'sdpd[mpi]' "
                          "(or mpi4py against the cluster's MPI; docs/mpi.md)") from exc
    return MPI.COMM_WORLD


def share_cores(comm, threads=None):
    """Threads per rank: ``threads`` when given (>= 1); otherwise, without ``NUMBA_NUM_THREADS``
    set, the ranks on one node share its cores (numba's thread count divided by the ranks on the
    node, at least 1), so that ``mpiexec -n R`` on a node does not start R times as many threads
    as cores.  Returns the count in use.  Collective."""
    import numba
    if threads:
        numba.set_num_threads(min(int(threads), numba.config.NUMBA_NUM_THREADS))
        return numba.get_num_threads()
    if "NUMBA_NUM_THREADS" in os.environ or comm.Get_size() == 1:
        return numba.get_num_threads()
    from mpi4py import MPI
    node = comm.Split_type(MPI.COMM_TYPE_SHARED)
    per_node = node.Get_size()
    node.Free()
    n = max(1, numba.config.NUMBA_NUM_THREADS // per_node)
    numba.set_num_threads(min(n, numba.config.NUMBA_NUM_THREADS))
    return n


def serial_skin(model, dt, state, skin=None):
    """The Verlet skin the serial run would use [length] (PairEngine's default from the
    velocities of the whole system)."""
    if skin is not None:
        return float(skin)
    v_rms = float(np.sqrt(np.mean(state.v[:, : state.dim] ** 2))) if state.N else 0.0
    s = model.default_skin(dt, v_rms)
    return 0.05 * model.rc if s is None else float(s)


class ParallelSimulation:
    """A simulation decomposed over the ranks of ``comm`` into a Cartesian grid of domains.

    Parameters
    ----------
    state : State
        The whole system, the same on every rank (each keeps its domain's particles).
    model, integrator, seed, skin, dt_policy, step, forces
        As for :class:`sdpd.Simulation`; the trajectory is the serial one.
    comm : mpi4py.MPI.Comm, optional
        Default :func:`world`.
    grid : (int, int, int), optional
        Ranks along x, y, z; default :func:`sdpd.parallel.grid.choose_grid`.
    threads : int, optional
        numba threads per rank; default :func:`share_cores` (the ranks of a node share it).
    walls : sdpd.boundaries.walls.Channel or sdpd.boundaries.curved.CurvedWalls, optional
        Planar or curved walls of frozen particles (the model a wall model, e.g.
        :class:`sdpd.WallSDPD`, of these walls): each rank freezes the wall types and reflects its
        fluid particles at the wall surfaces, with its own copy of the walls (and of the model).
    lees_edwards : sdpd.boundaries.lees_edwards.LeesEdwards, optional
        A sheared y boundary (also the oscillatory one).  The domains are then not cut along x,
        the direction of the image offset (the grid is 1 x p_y x p_z).

    Notes
    -----
    ``writers`` and ``loggers`` act on rank 0, on the view of the whole system, at the steps
    divisible by their periods (rank 0's lists count; the other ranks may hold the same objects
    or none); :meth:`gather`, :meth:`thermo` and :meth:`save_checkpoint`
    are collective (every rank calls them).  An exception in one rank stops every rank
    (``comm.Abort``) after that rank has written its message to stderr.
    """

    def __init__(self, state: State, model, integrator, seed: int = 0, skin=None, dt_policy="refuse",
                 step: int = 0, forces=(), comm=None, grid=None, threads=None, walls=None, lees_edwards=None,
                 _restored=None):
        comm = world() if comm is None else comm
        self.comm, self.rank, self.size = comm, comm.Get_rank(), comm.Get_size()
        _refuse_unsupported(model, forces)
        self.threads = share_cores(comm, threads)
        self.n_global = state.N
        box = state.box
        skin = serial_skin(model, integrator.dt, state, skin)
        self.skin = skin
        halo = model.rc + skin
        sheared = lees_edwards is not None and lees_edwards.active
        if sheared and grid is not None and int(grid[0]) != 1:
            raise NotDecomposedError(f"ParallelSimulation: grid {tuple(grid)} cuts x, the direction of the Lees-Edwards "
                                     f"image offset; under shear the domains are cut along y and z only")
        self.grid = tuple(int(k) for k in (grid or choose_grid(box.L, state.dim, self.size,
                                                               fixed={0: 1} if sheared else None)))
        self.domains = DomainGrid(box.L, self.grid)
        if self.domains.n_ranks != self.size:
            raise ValueError(f"ParallelSimulation: grid {self.grid} has {self.domains.n_ranks} ranks, "
                             f"the communicator {self.size}")
        # the view: a serial Simulation of the whole system on rank 0 (its constructor checks
        # dt as the serial run does); the verdict goes to every rank
        if walls is not None and not isinstance(walls, (Channel, CurvedWalls)):
            raise NotDecomposedError(f"ParallelSimulation: the boundary {type(walls).__name__} does not run under "
                                     f"MPI yet (planar and curved walls do); run on one rank")
        self.view = None
        err = None
        if self.rank == 0:
            try:
                if _restored is not None:
                    self.view = _restored
                else:
                    self.view = Simulation(state.copy(), model, integrator, seed=seed, skin=skin,
                                           dt_policy=dt_policy, step=step, forces=list(forces),
                                           lees_edwards=lees_edwards)
                    if walls is not None:
                        walls.attach(self.view)
            except Exception as exc:  # noqa: BLE001 - re-raised on every rank
                err = exc
        if self.size > 1:
            err = comm.bcast(err, root=0)
        if err is not None:
            raise err
        self.exchange = GhostExchange(comm, self.domains, halo)
        arrays = {k: getattr(state, k) for k in STATE_ARRAYS}
        arrays.update({f"extra/{k}": a for k, a in state.extra.items()})
        positions = None
        if _restored is not None:  # every array a restart needs, decided where the saved run did
            arrays.update(_restart_arrays(_restored))
            positions = arrays.get("x_build")
        rows = self.exchange.initial_rows(arrays, positions)
        local = State.from_arrays(box, *(rows[k] for k in STATE_ARRAYS), type_names=state.type_names,
                                  extra={k[6:]: a for k, a in rows.items() if k.startswith("extra/")},
                                  source=f"rank {self.rank}")
        local.spacing_count = state.N  # Delta (the guards, the dt limits) is the whole system's
        for spec in state.field_specs.values():
            local.declare_field(spec)
        if state.topology.groups():  # bonds and angles: those whose particles are all local rows
            self.exchange.topology = state.topology.copy()
            local.topology = self.exchange.local_topology(local.id)
        # the local simulation has its own copies of the boundaries (their time and counters are
        # the domain's; a model that reads the wall geometry reads the local copy) and of the
        # forces (a force keeps the energy and virial of its last evaluation: on rank 0 the
        # view's, of the whole system, must not be those of the domain)
        local_le = copy.copy(lees_edwards)
        local_walls = copy.deepcopy(walls)
        local_model = model
        if isinstance(model, WallModel) and walls is not None and model.walls is walls:
            local_model = model.with_walls(local_walls)
        self._boundaries = [(b, lb) for b, lb in ((walls, local_walls), (lees_edwards, local_le)) if b is not None]
        self._counts0 = [b.event_counts() for b, _ in self._boundaries]
        for _, lb in self._boundaries:  # each rank counts the events of its own particles
            lb.set_event_counts({k: 0 for k in lb.event_counts()})
            lb.counted_rows = lambda: self.exchange._rows(self.local.state)
        self.local = Simulation(local, local_model, integrator, seed=seed, skin=skin, dt_policy="ignore",
                                step=step, forces=[copy.copy(f) for f in forces], lees_edwards=local_le,
                                prepare_engine=lambda eng: self.exchange.attach(eng, self.n_global, local))
        if local_walls is not None:  # the reflection before the exchange, as in the serial step
            local_walls.attach(self.local)
        self.local.drift_hooks.append(self.exchange)
        self.local.keep_force_inputs = True  # the view's virial at output steps needs them
        self.local.dt_policy = dt_policy  # (for the guards' dt check; the view checked dt at the start)
        if _restored is not None:
            self._restore_local(_restored, rows)
        self.writers: list = []
        self.loggers: list = []
        # wall seconds: of run(), and of its output steps by part (the gather to rank 0; rank 0's
        # filling of the view with its list build; its virial pass; its writers and loggers)
        self.timings = {"steps": 0, "seconds": 0.0, "output_gather": 0.0, "output_view": 0.0,
                        "output_virial": 0.0, "output_write": 0.0}

    @classmethod
    def from_checkpoint(cls, path, comm=None, grid=None, threads=None):
        """Continue the run of a checkpoint (written by any number of ranks, or by a serial run)
        on the ranks of ``comm``: the same trajectory as the uninterrupted run.  Every rank reads
        the file."""
        from ..io.checkpoint import load_checkpoint
        return cls.from_simulation(load_checkpoint(path), comm=comm, grid=grid, threads=threads)

    @classmethod
    def from_simulation(cls, sim: Simulation, comm=None, grid=None, threads=None):
        """Continue the serial Simulation ``sim`` (the same one on every rank: built from the same
        inputs, or loaded from the same checkpoint) decomposed over ``comm``, from its current
        step and force evaluation: the same trajectory as ``sim.run``.  On rank 0, ``sim`` becomes
        the view (do not run it any more); its writers, loggers and guards are not carried over.
        Planar and curved walls (:class:`sdpd.boundaries.walls.Channel`,
        :class:`sdpd.boundaries.curved.CurvedWalls`) and Lees-Edwards boundaries run decomposed;
        rigid bodies are refused (they do not yet)."""
        walls = [h for h in sim.drift_hooks if type(h) in (Channel, CurvedWalls)]
        others = [h for h in sim.drift_hooks if h not in walls and h is not sim.lees_edwards]
        if others or len(walls) > 1:
            names = ", ".join(sorted({type(h).__name__ for h in others})) or "two wall sets"
            raise NotDecomposedError(f"ParallelSimulation: the boundaries {names} (rigid bodies) "
                                     f"do not run under MPI yet; run on one rank")
        wall_types = set(walls[0].wall_types) if walls else set()
        if set(sim.frozen_types) != wall_types:
            raise NotDecomposedError("ParallelSimulation: frozen particle types other than a channel's walls do not "
                                     "run under MPI yet; run on one rank")
        return cls(sim.state, sim.model, sim.integrator, seed=sim.seed, skin=sim.engine.skin,
                   dt_policy=sim.dt_policy, step=sim.step, forces=sim.forces, comm=comm, grid=grid,
                   threads=threads, walls=walls[0] if walls else None, lees_edwards=sim.lees_edwards,
                   _restored=sim)

    def _restore_local(self, src, rows):
        """The local simulation continues ``src`` (a loaded checkpoint): the forces and arrays of
        the last step, and the list of the last build, on the local rows."""
        sim = self.local
        sim.set_frozen_types(src.frozen_types)
        sim.step, sim.time = src.step, src.time
        if sim.lees_edwards is not None:
            sim.lees_edwards.set_time(src.time)
        nl = sim.engine.nlist
        st = sim.state
        # the constructor's evaluation sorted the rows: align the saved arrays with them
        cur = st.rows_of(rows["id"])
        inv = np.empty_like(cur)
        inv[cur] = np.arange(cur.shape[0])
        rows = {k: a[inv] for k, a in rows.items()}
        xb = rows.get("x_build")
        if xb is None:  # no list saved: built afresh at the next step
            nl.x_build = None
            perm = np.arange(st.N)
        else:
            perm = nl.sort_permutation(st.box, xb, st.id)
            st.permute(perm)
        take = {k: a[perm] for k, a in rows.items()}
        for name in ("f", "f2", "sc"):
            if name in take:
                setattr(sim, name, np.ascontiguousarray(take[name]))
        if "vt" in take:
            sim._vt = np.ascontiguousarray(take["vt"])
        arr = {k[11:]: np.ascontiguousarray(a) for k, a in take.items() if k.startswith("integrator/")}
        sim.integrator_arrays = arr or None
        if xb is not None:
            _build_as_saved(nl, st.box, take, src.engine.nlist)
            nl.n_builds = src.engine.nlist.n_builds
            if sim.model.uses_density:
                d = sim.engine.density(st)
                self.exchange.exchange_density(d)
        sim._v_forces = st.v
        sim.engine.virial, sim.engine.virial_step = None, None

    # ------------------------------------------------------------------ properties
    @property
    def guards(self):
        """The run guards (:class:`sdpd.Guards`), or None.  Every rank checks its own particles
        after each step and the domains' measurements are combined (``allgather``), so every
        rank takes the serial decision and raises the same :class:`sdpd.GuardError`; the
        ``last_frame`` (the whole system) is then written by rank 0, warnings and reports come
        from rank 0.  Set them on every rank."""
        return self.local.guards

    @guards.setter
    def guards(self, value):
        if value is not None:
            if not isinstance(value, Guards):
                raise TypeError(f"ParallelSimulation.guards: expected sdpd.Guards, got {type(value).__name__}")
            value.own_rows = lambda: self.exchange._rows(self.local.state)
            value.domains = self.comm
            value.quiet = self.rank != 0
        self.local.guards = value

    @property
    def step(self) -> int:
        return self.local.step

    @property
    def time(self) -> float:
        return self.local.time

    @property
    def model(self):
        return self.local.model

    @property
    def integrator(self):
        return self.local.integrator

    @property
    def seed(self):
        return self.local.seed

    # ------------------------------------------------------------------ running
    def run(self, steps: int, progress=None):
        """Advance ``steps`` steps on every rank; the writers and loggers due act on rank 0.
        ``progress(self)`` is called on rank 0 after each stretch of steps between outputs."""
        steps = int(steps)
        if steps < 0:
            raise ValueError("ParallelSimulation.run: steps must be >= 0")
        t0, step0 = time.perf_counter(), self.step
        try:
            self._output_if_due(first=True)
            end = self.step + steps
            # the writers and loggers that count are rank 0's (other ranks may hold none)
            periods = sorted({op.period for op in self.writers + self.loggers}) if self.rank == 0 else None
            periods = self.comm.bcast(periods, root=0) if self.size > 1 else periods
            while self.step < end:
                nxt = min([end] + [(self.step // p + 1) * p for p in periods])
                self.local.run(nxt - self.step)
                self._output_if_due()
                if progress is not None and self.rank == 0:
                    progress(self)
        except GuardError as exc:  # raised by every rank at the same check (combined decisions)
            self._write_last_frame()
            raise exc
        except Exception as exc:  # noqa: BLE001 - one rank's failure stops them all
            self.abort(exc)
        finally:
            self.timings["steps"] += self.step - step0
            self.timings["seconds"] += time.perf_counter() - t0
        return self

    def check_pairs(self):
        """The guards' pair-distance checks now (before a checkpoint, as a serial run does);
        a tripped guard writes the last frame and raises :class:`sdpd.GuardError` on every rank.
        Nothing without guards.  Collective."""
        g = self.local.guards
        if g is None:
            return
        try:
            g.check_pairs(self.local)
        except GuardError:
            self._write_last_frame()
            raise

    def _write_last_frame(self):
        """After a tripped guard (every rank here): the rejected state of the whole system to the
        guards' ``last_frame``, by rank 0 (collective)."""
        g = self.local.guards
        if g is None or g.last_frame is None:
            return
        view = self.update_view()
        if self.rank == 0:
            try:
                from ..io.gsd_writer import write_gsd_frame
                write_gsd_frame(g.last_frame, view)
            except Exception as exc:  # noqa: BLE001 - the guard's error matters more than the frame
                sys.stderr.write(f"sdpd: could not write the last frame ({exc})\n")

    def abort(self, exc):
        """Stop every rank after writing rank ``self.rank``'s message (a failed rank cannot
        leave the others waiting in a collective).  With one rank the exception is re-raised."""
        if self.size == 1:
            raise exc
        sys.stderr.write(f"sdpd: rank {self.rank} of {self.size} failed at step {self.step}: "
                         f"{type(exc).__name__}: {exc}\n")
        sys.stderr.flush()
        self.comm.Abort(1)

    def _due(self, step):
        return [op for op in self.writers + self.loggers if step % op.period == 0]

    def _output_if_due(self, first=False):
        """Rank 0's writers and loggers due at this step act on the view (their objects stay on
        rank 0: only whether any is due goes to the other ranks, which join the gather)."""
        ops = []
        if self.rank == 0:
            ops = self._due(self.step)
            if first:
                ops = [op for op in ops if self.view.last_acted(op) != self.step]
        due = self.comm.bcast(bool(ops), root=0) if self.size > 1 else bool(ops)
        if not due:
            return
        view = self.update_view(want_virial=True)
        if self.rank == 0:
            t0 = time.perf_counter()
            view.writers = list(self.writers)
            view.loggers = list(self.loggers)
            view._act(ops)
            self.timings["output_write"] += time.perf_counter() - t0

    # ------------------------------------------------------------------ gathering
    def gather(self):
        """On rank 0: every particle's arrays in global-id order (x, v, image, mass, id, type, each
        field as ``extra/<name>``, and ``f``, ``f2``, ``sc``, ``vt``, ``v_forces`` and
        ``force_fields/<name>`` (the velocities and float fields of the last force evaluation), ``x_build``,
        ``integrator/<name>``); None on the other ranks.  Collective."""
        sim = self.local
        st = sim.state
        rows = self.exchange._rows(st)
        out = {k: getattr(st, k)[rows] for k in STATE_ARRAYS}
        out.update({f"extra/{k}": a[rows] for k, a in st.extra.items()})
        out.update({k: a[rows] for k, a in _restart_arrays(sim).items()})  # f, f2, sc, vt, x_build, integrator/
        out["v_forces"] = sim.force_velocities[rows]
        for k, a in (sim.force_fields or {}).items():
            out[f"force_fields/{k}"] = a[rows]
        parts = self.comm.gather(out, root=0) if self.size > 1 else [out]
        if self.rank != 0:
            return None
        full = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
        order = np.argsort(full["id"], kind="stable")
        return {k: a[order] for k, a in full.items()}

    def update_view(self, want_virial=False):
        """Fill rank 0's serial view with the gathered particles, rows in the serial order, its
        list rebuilt from the positions of the last build (collective; returns the view on
        rank 0, None elsewhere).  ``want_virial``: also evaluate this step's pair virial at the
        step's force velocities, as the serial run's pass collects it."""
        counts = [lb.event_counts() for _, lb in self._boundaries]
        if counts and self.size > 1:  # the events of every rank's own particles
            flat = self.comm.allreduce(np.array([v for c in counts for v in c.values()], np.int64))
            it = iter(flat.tolist())
            counts = [{k: next(it) for k in c} for c in counts]
        t0 = time.perf_counter()
        g = self.gather()
        t1 = time.perf_counter()
        self.timings["output_gather"] += t1 - t0
        if self.rank != 0:
            return None
        view, sim = self.view, self.local
        nl = view.engine.nlist
        xb = g.get("x_build")
        perm = nl.sort_permutation(view.state.box, xb if xb is not None else g["x"], g["id"])
        g = {k: a[perm] for k, a in g.items()}
        view.replace_particles({k: g[k] for k in STATE_ARRAYS},
                               {k[6:]: a for k, a in g.items() if k.startswith("extra/")}, g.get("vt"))
        for name in ("f", "f2", "sc"):
            if name in g:
                setattr(view, name, g[name])
        arr = {k[11:]: a for k, a in g.items() if k.startswith("integrator/")}
        view.integrator_arrays = arr or None
        view.step, view.time = sim.step, sim.time
        for (b, _), c0, c in zip(self._boundaries, self._counts0, counts):
            b.set_time(sim.time)  # (the geometry the view's model and virial read)
            b.set_event_counts({k: c0[k] + c[k] for k in c})
        if xb is not None:
            _build_as_saved(nl, view.state.box, g, sim.engine.nlist)
            nl.n_builds = sim.engine.nlist.n_builds
        else:
            view.engine.update_neighbors(view.state)
        view._v_forces = g["v_forces"]
        # a virial already collected at this step (an earlier output of the same step, or the
        # evaluation of a serial Simulation this one continues) is the serial run's: kept
        t2 = time.perf_counter()
        self.timings["output_view"] += t2 - t1
        if want_virial and view.engine.virial_step != view.step:
            scratch = (None if view.f2 is None else np.empty_like(view.f2),
                       None if view.sc is None else np.empty_like(view.sc))
            # at the inputs of the step's force evaluation: its velocities and fields (the
            # integrator's second half has changed both since)
            fields = dict(view.state.extra)
            view.state.extra.update({k[13:]: a for k, a in g.items() if k.startswith("force_fields/")})
            view.engine.forces(view.state, g["v_forces"], view.step, view.integrator.dt, view.seed,
                               np.empty_like(view.f), True, *scratch)
            view.state.extra = fields
        if want_virial and view._forces_virial_step != view.step:
            fs = np.zeros_like(view.f)
            for force in view.forces:
                force.add_to(view, fs, True)
            view._forces_virial_step = view.step
        elif view.model.uses_density:
            view.engine.density(view.state)
        self.timings["output_virial"] += time.perf_counter() - t2
        return view

    def thermo(self) -> dict:
        """The serial :meth:`sdpd.Simulation.thermo` of the whole system, on every rank
        (collective)."""
        # as the serial thermo(): the virial of this step's force evaluation if an output
        # collected it, else re-evaluated at the current velocities
        view = self.update_view(want_virial=False)
        th = view.thermo() if self.rank == 0 else None
        return self.comm.bcast(th, root=0) if self.size > 1 else th

    def save_checkpoint(self, path, meta=None, extras=None):
        """Write the checkpoint of the whole system (rank 0 writes it from the gathered
        particles, as a serial run's; any number of ranks restarts from it).  ``meta`` and
        ``extras``: as for :func:`sdpd.io.checkpoint.save_checkpoint` (rank 0's count).
        Collective."""
        view = self.update_view()
        out = None
        if self.rank == 0:
            view.writers, view.loggers = list(self.writers), list(self.loggers)
            view._last_act = self.view._last_act
            out = save_checkpoint(view, path, meta=meta, extras=extras)
        if self.size > 1:
            self.comm.Barrier()
        return out


def _restart_arrays(src):
    """The per-particle arrays of a Simulation besides the state's that a continuation needs
    (forces, v~, the positions of the last build, the integrator's arrays), in its row order."""
    out = {}
    for name in ("f", "f2", "sc"):
        a = getattr(src, name)
        if a is not None:
            out[name] = a
    if src.predicted_velocities is not None:
        out["vt"] = src.predicted_velocities
    nl = src.engine.nlist
    xb = nl.x_build64
    if xb is not None and xb.shape[0] == src.state.N:
        out["x_build"] = xb
        img_y = nl._img_y_build if isinstance(nl, LeesEdwardsNeighborList) else None
        if img_y is not None and img_y.shape[0] == src.state.N:
            out["le_img_y_build"] = img_y
    for k, a in (src.integrator_arrays or {}).items():
        out[f"integrator/{k}"] = a
    return out


def _build_as_saved(nl, box, arrays, built):
    """Build ``nl`` from the positions of the last build in ``arrays`` (``x_build``; under shear
    also that build's image offset, from the list ``built``, and y images)."""
    x = np.ascontiguousarray(arrays["x_build"])
    if isinstance(nl, LeesEdwardsNeighborList):
        nl.build(box, x, shift=built._shift_build)
        img_y = arrays.get("le_img_y_build")
        nl._img_y_build = None if img_y is None else np.ascontiguousarray(img_y)
    else:
        nl.build(box, x)


def _refuse_unsupported(model, forces):
    """The features that do not run decomposed yet, refused before anything is built."""
    if isinstance(model, OldroydBSDPD):
        raise NotDecomposedError("ParallelSimulation: the viscoelastic model (OldroydBSDPD) does not run under MPI "
                              "yet; run it on one rank")
    for f in forces:
        if not isinstance(f, (BodyForce, ReversePoiseuilleForce, BondForce, AngleForce, HomogeneousShearForce)):
            raise NotDecomposedError(f"ParallelSimulation: the force {type(f).__name__} does not run under MPI yet "
                                  f"(body, bond and angle forces do); run it on one rank")

