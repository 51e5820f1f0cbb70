"""Brownian motion of a free colloid (docs/colloids.md, "Brownian motion"; the set-up of
benchmarks/colloid_brownian.py): the thermal fluid's noise is all that moves the body, so its
translation and rotation must take the fluid's temperature; and the analysis helpers of
sdpd.analysis.colloids on cases with known answers."""
import math

import numpy as np
import pytest

import sdpd
from sdpd.analysis.colloids import (axis_correlation, block_standard_error, body_axes,
                                    mean_squared_displacement, rotational_diffusion,
                                    stokes_einstein_periodic)
from sdpd.boundaries.bodies import RigidSpheres

KT, DT = 0.1, 0.02


SETUPS = {2: dict(lattice="square", site=0.25, rc=3.0, eta=1.25),
          3: dict(lattice="sc", site=0.5, rc=2.5, eta=1.0)}


def _free_body(t_run, dim=2, seed=1, L=16, a=3.0, t_equilibrate=50.0, stride=10):
    """A free disc (sphere) in the thermal fluid (Lucy, Tait c0 = 10, central form; 2D rc = 3,
    eta = 1.25; 3D rc = 2.5, eta = 1), total momentum zero.  Returns the samples every
    ``stride`` steps: V (n, dim), omega (n, 3), R (n, 3) unwrapped, q (n, 4); and M, I (3,),
    M_tot and the fluid's mean kinetic temperature."""
    s = SETUPS[dim]
    st = sdpd.fluid_state(s["lattice"], L, spacing=1.0, rho0=1.0, kT=KT, seed=seed)
    bodies = RigidSpheres(st.box, [[0.5 * L + s["site"]] * dim], a)
    st = bodies.carve(st)
    st.v[st.type != 0] = 0.0
    fl = st.type == 0
    st.v[fl] -= st.v[fl].mean(0)
    model = sdpd.WallCentralSDPD(sdpd.LucyKernel(rc=s["rc"], dim=dim), sdpd.TaitEOS(1.0, 10.0, 7.0),
                                 s["eta"], KT, bodies)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(dt=DT), seed=seed)
    bodies.attach(sim)
    sim.run(int(round(t_equilibrate / DT)))
    rec = {k: [] for k in ("V", "omega", "R", "q")}
    tk = []
    for _ in range(int(round(t_run / DT)) // stride):
        sim.run(stride)
        rec["V"].append(bodies.V[0, :dim].copy())
        rec["omega"].append(bodies.angular_velocity()[0])
        rec["R"].append(bodies.R[0].copy())
        rec["q"].append(bodies.q[0].copy())
        v = sim.state.v[sim.state.type == 0]
        tk.append(np.mean(v[:, :dim] ** 2))
    rec = {k: np.array(v) for k, v in rec.items()}
    return rec, float(bodies.M[0]), bodies.inertia[0].copy(), float(np.sum(sim.state.mass)), float(np.mean(tk))


def _one_thread(fn, *args, **kw):
    threads = sdpd.get_num_threads()
    sdpd.set_num_threads(1)  # a few thousand particles: one thread is several times faster than two
    try:
        return fn(*args, **kw)
    finally:
        sdpd.set_num_threads(threads)


def test_free_disc_takes_the_fluid_temperature():
    """M <V^2>/(kT (1 - M/M_tot)) and I <omega^2>/kT over t = 800 after t = 50.  A 2,000-unit run
    of the benchmark gave 0.996 +- 0.017 and 0.998 +- 0.023 (errors from five blocks); at t = 800
    these become 0.027 and 0.036, and the bounds 0.10 and 0.15 are about four of them.  A body
    that missed the fluid's noise, or whose friction did not match it, would sit far outside."""
    rec, M, I, M_tot, tkin = _one_thread(_free_body, 800.0)
    V, om, I = rec["V"], rec["omega"][:, 2], I[2]
    assert abs(tkin / KT - 1) < 0.01, tkin / KT
    trans, err_t = block_standard_error((M * V ** 2).mean(1) / (KT * (1 - M / M_tot)), 4)
    rot, err_r = block_standard_error(I * om ** 2 / KT, 4)
    assert abs(trans - 1) < 0.10, (trans, err_t)
    assert abs(rot - 1) < 0.15, (rot, err_r)


def test_body_axes_of_a_known_rotation():
    """A quarter turn about z takes the body's x axis to y and y to -x."""
    h = math.sqrt(0.5)
    U = body_axes([[h, 0.0, 0.0, h], [1.0, 0.0, 0.0, 0.0]])
    np.testing.assert_allclose(U[0], [[0, 1, 0], [-1, 0, 0], [0, 0, 1]], atol=1e-15)
    np.testing.assert_allclose(U[1], np.eye(3), atol=1e-15)
    assert axis_correlation(U, [1])[0] == pytest.approx(1 / 3)


def test_mean_squared_displacement_of_uniform_motion_and_bad_lags():
    t = np.arange(50.0)
    X = np.stack([0.5 * t, -t, 0 * t], 1)
    np.testing.assert_allclose(mean_squared_displacement(X, [1, 7]), [1.25, 1.25 * 49])
    with pytest.raises(ValueError, match="lag 50"):
        mean_squared_displacement(X, [50])
    with pytest.raises(ValueError, match="blocks"):
        block_standard_error(t, 1)


def test_stokes_einstein_formulas():
    """D_L and D_r against their closed forms; the box term vanishes as L grows."""
    d0 = 0.1 / (6 * math.pi * 2.0 * 3.0)
    assert stokes_einstein_periodic(0.1, 2.0, 3.0, 30.0) == pytest.approx(d0 * (1 - 2.837297 * 3 / 30))
    assert stokes_einstein_periodic(0.1, 2.0, 3.0, 1e12) == pytest.approx(d0)
    assert rotational_diffusion(0.1, 2.0, 3.0) == pytest.approx(0.1 / (8 * math.pi * 2.0 * 27))


@pytest.mark.slow
def test_free_sphere_diffuses_by_stokes_einstein():
    """3D, the set-up of benchmarks/colloid_brownian.py (sphere a = 3, M = 114, in L = 16), one
    seed of t = 3,000 in ten blocks of 300, against Stokes with the drag radius of the same body
    in the same thermal fluid and box, R_h = 0.975 a (benchmarks/colloid_drag.py --kT 0.1).  The
    benchmark's t = 20,000 gave equipartition 1.003 +- 0.004 (translation) and 1.000 +- 0.004
    (rotation); D_r (Green-Kubo to t = 10) 1.02 +- 0.03 of kT/(8 pi eta R_h^3) and D
    (Green-Kubo to t = 40) 1.10 +- 0.06 of D_L = kT/(6 pi eta R_h) - 2.837297 kT/(6 pi eta L).
    One seed has 2.6 times those errors, 0.07 and 0.16: the bounds are about three of them
    about 1 (D_r: 0.2; D: 0.5, which still rejects the uncorrected kT/(6 pi eta R_h) = 2.08 D_L)."""
    from sdpd.analysis.correlations import autocorrelation_of_series

    rec, M, I, M_tot, tkin = _one_thread(_free_body, 3000.0, dim=3, seed=11)
    assert abs(tkin / KT - 1) < 0.01
    trans, _ = block_standard_error((M * rec["V"] ** 2).mean(1) / (KT * (1 - M / M_tot)), 10)
    rot, _ = block_standard_error((I * rec["omega"] ** 2).mean(1) / KT, 10)
    assert abs(trans - 1) < 0.05 and abs(rot - 1) < 0.05, (trans, rot)
    h = 10 * DT
    gk = [h * (c.sum() - 0.5 * (c[0] + c[-1])) for c in
          (autocorrelation_of_series(b, 200) for b in np.array_split(rec["V"], 10))]
    gkr = [h * (c.sum() - 0.5 * (c[0] + c[-1])) for c in
           (autocorrelation_of_series(b, 50) for b in np.array_split(rec["omega"], 10))]
    Rh, L = 0.975 * 3.0, 16.0
    D = np.mean(gk) / stokes_einstein_periodic(KT, 1.0, Rh, L)
    Dr = np.mean(gkr) / rotational_diffusion(KT, 1.0, Rh)
    assert abs(Dr - 1) < 0.2, Dr
    assert abs(D - 1) < 0.5, D
