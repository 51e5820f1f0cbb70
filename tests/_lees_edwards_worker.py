"""A short noisy sheared run, for the thread-count test of tests/test_lees_edwards.py.

``python _lees_edwards_worker.py OUT.npz`` runs it in 2D and 3D with the process's numba threads
(NUMBA_NUM_THREADS from the environment) and writes positions, velocities, images, forces (in
global-id order), the virial and the list statistics, keyed "<dim>/<name>"."""
import sys

import numpy as np

import sdpd
from sdpd.boundaries.lees_edwards import LeesEdwards, shear_velocities


def sheared_run(dim, steps=40):
    """Hot (kT = 0.5) fluid under gamma-dot = 0.2 with a thin skin: the list is rebuilt (and the
    state re-sorted) every few steps, particles cross the sheared boundary; L_y = 14 > 4 (rc +
    skin) gives 4 y slabs, i.e. two colour phases of two slabs each."""
    if dim == 2:
        st = sdpd.fluid_state("square", (12, 14), spacing=1.0, rho0=1.0, kT=0.5, seed=3)
    else:
        st = sdpd.fluid_state("sc", (10, 14, 7), spacing=1.0, rho0=1.0, kT=0.5, seed=3)
    gd = 0.2
    shear_velocities(st, gd)
    model = sdpd.IsothermalSDPD(sdpd.LucyKernel(3.0, dim), sdpd.TaitEOS(1.0, 10.0), eta=1.0, kT=0.5)
    le = LeesEdwards(gd)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(0.01, lam=0.65), seed=5, skin=0.1,
                          lees_edwards=le)
    sim.run(steps)
    sim.thermo()  # the virial of the last step
    s = sim.state
    o = np.argsort(s.id)
    nl = sim.engine.nlist
    return dict(x=s.x[o], v=s.v[o], image=s.image[o], f=sim.f[o], id=s.id, virial=sim.engine.virial,
                n_builds=nl.n_builds, n_slab=nl.n_slab, crossings=le.crossings)


if __name__ == "__main__":
    np.savez(sys.argv[1], **{f"{dim}/{k}": v for dim in (2, 3) for k, v in sheared_run(dim).items()})
