"""Timed runs of the engine benchmark's case for ``bench_mpi.py`` (not meant to be run by hand).

    python _mpi_worker.py serial '{"n": 100, ...}'               -> one JSON line on stdout
    mpiexec -n R python _mpi_worker.py parallel '{"n": 100, ...}' -> one JSON line (rank 0)

The thread count is fixed by the parent through ``NUMBA_NUM_THREADS``.  Both modes load the
compiled kernels on a tiny box first, build the case of ``_worker.build`` (the deck
benchmarks/lammps/sdpd3d.in), run the warm-up steps, then time ``repeats`` blocks of ``steps``
steps; the parallel mode also reports each rank's seconds in the ghost exchange.
"""
from __future__ import annotations

import json
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

from _worker import _status_kb, case_parts  # noqa: E402


def _case(sdpd, n, dim=3):
    return case_parts(sdpd, dim, n)


def _output_step(sdpd, sim, run, step_s, writes):
    """Seconds one step with a thermo row and a GSD frame costs beyond a plain step: the serial
    run collects the virial in its pass and writes; the parallel one gathers to rank 0, which
    evaluates the virial on its view and writes."""
    import tempfile
    folder = tempfile.mkdtemp(prefix="sdpd-bench-mpi-")
    if writes:
        sim.writers.append(sdpd.GSDWriter(os.path.join(folder, "t.gsd"), period=1))
        sim.loggers.append(sdpd.ThermoLogger(os.path.join(folder, "t.csv"), period=1))
    t0 = time.perf_counter()
    run(1)
    dt = time.perf_counter() - t0
    for op in sim.writers + sim.loggers:
        op.close()
    sim.writers.clear()
    sim.loggers.clear()
    return dt - step_s


def _per_rank_write(comm, ps):
    """Seconds for every rank to write its own particles as one GSD frame of its own file (the
    arrays of a trajectory frame: position, velocity, image, type, mass, id, density), all ranks
    at once: the parallel-writing alternative to the gathered frame (the slowest rank counts)."""
    import tempfile

    import gsd.fl
    import numpy as np
    st, rows = ps.local.state, ps.exchange._rows(ps.local.state)
    d = ps.local.density
    chunks = {"particles/N": np.array([rows.shape[0]], np.uint32),
              "particles/position": st.x[rows].astype(np.float32), "particles/velocity": st.v[rows].astype(np.float32),
              "particles/image": st.image[rows].astype(np.int32), "particles/typeid": st.type[rows].astype(np.uint32),
              "particles/mass": st.mass[rows].astype(np.float32), "log/particles/id": st.id[rows].astype(np.int64),
              "log/particles/density": (st.mass * d)[rows]}
    folder = tempfile.mkdtemp(prefix="sdpd-bench-mpi-rank-")
    comm.Barrier()
    t0 = time.perf_counter()
    with gsd.fl.open(name=os.path.join(folder, f"rank{comm.Get_rank()}.gsd"), mode="w", application="bench",
                     schema="hoomd", schema_version=[1, 4]) as f:
        for name, a in chunks.items():
            f.write_chunk(name=name, data=np.ascontiguousarray(a))
        f.end_frame()
    comm.Barrier()
    return time.perf_counter() - t0


def serial(p):
    import numba
    import sdpd
    tiny = sdpd.Simulation(*_case(sdpd, 8), seed=1)
    tiny.run(2)
    del tiny
    t0 = time.perf_counter()
    sim = sdpd.Simulation(*_case(sdpd, int(p["n"])), seed=1)
    setup = time.perf_counter() - t0
    sim.run(int(p["warmup"]))
    times, b0 = [], sim.engine.nlist.n_builds
    for _ in range(int(p["repeats"])):
        t0 = time.perf_counter()
        sim.run(int(p["steps"]))
        times.append(time.perf_counter() - t0)
    N = sim.state.N
    out_s = _output_step(sdpd, sim, sim.run, statistics.median(times) / int(p["steps"]), True)
    print(json.dumps(dict(mode="serial", output_step_extra_s=out_s, ranks=1, threads=numba.get_num_threads(), N=N, setup_s=setup,
                          us_per_particle_step=statistics.median(t / (int(p["steps"]) * N) * 1e6 for t in times),
                          repeats_s=times, builds=int(sim.engine.nlist.n_builds - b0),
                          rss_mb=[(_status_kb("VmHWM") or 0) / 1024])))


def parallel(p):
    import numba
    import sdpd
    from sdpd.parallel import ParallelSimulation, world
    comm = world()
    rank = comm.Get_rank()
    st, model, integ = _case(sdpd, 8)
    ParallelSimulation(st, model, integ, seed=1, comm=comm).run(2)
    comm.Barrier()
    t0 = time.perf_counter()
    ps = ParallelSimulation(*_case(sdpd, int(p["n"])), seed=1, comm=comm)
    comm.Barrier()
    setup = time.perf_counter() - t0
    ps.run(int(p["warmup"]))
    ex = ps.exchange
    sec0 = dict(ex.seconds)
    b0 = ps.local.engine.nlist.n_builds
    times = []
    for _ in range(int(p["repeats"])):
        comm.Barrier()
        t0 = time.perf_counter()
        ps.run(int(p["steps"]))
        comm.Barrier()
        times.append(time.perf_counter() - t0)
    total = sum(times)
    before = dict(ps.timings)
    out_s = _output_step(sdpd, ps, ps.run, statistics.median(times) / int(p["steps"]), rank == 0)
    parts = {k[7:]: ps.timings[k] - before[k] for k in ps.timings if k.startswith("output_")}
    per_rank_write = _per_rank_write(comm, ps)
    exch = {k: (v - sec0[k]) / total for k, v in ex.seconds.items()}
    st = ps.local.state
    n_own = ex.owned_ids.shape[0]
    rows = comm.gather(dict(own=n_own, ghosts=st.N - n_own, exchange_fraction=exch,
                            rss_mb=(_status_kb("VmHWM") or 0) / 1024), root=0)
    if rank == 0:
        N = ps.n_global
        print(json.dumps(dict(mode="parallel", output_step_extra_s=out_s, ranks=comm.Get_size(), threads=numba.get_num_threads(), N=N,
                              grid=list(ps.grid), setup_s=setup, output_parts_s=parts,
                              per_rank_write_s=per_rank_write,
                              us_per_particle_step=statistics.median(t / (int(p["steps"]) * N) * 1e6
                                                                     for t in times),
                              repeats_s=times, builds=int(ps.local.engine.nlist.n_builds - b0),
                              ghost_fraction=sum(r["ghosts"] for r in rows) / N, per_rank=rows,
                              rss_mb=[r["rss_mb"] for r in rows])), flush=True)


if __name__ == "__main__":
    {"serial": serial, "parallel": parallel}[sys.argv[1]](json.loads(sys.argv[2]))
