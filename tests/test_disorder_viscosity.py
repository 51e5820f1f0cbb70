"""Why driven flows with thermal noise come out slow (docs/walls-and-flows.md,
"Thermal noise and the effective viscosity"): the particle arrangement, not the noise.

Reverse Poiseuille (docs/walls-and-flows.md) with the parameters of the built-in case
``reverse_poiseuille2d`` (12 x 40 Delta, Lucy rc = 3 Delta, Tait c0 = 10, eta = 5, g = 0.045,
dt = 0.02), deterministic (kT = 0), started from the analytic profile, twice:

* on the square lattice the rows slide past each other: the pair friction carries the whole
  shear stress (conservative share 0.0 measured) and the profile is the analytic one to the
  lattice's friction sum (u/u_exact = 1.009 measured);
* on the same lattice with every particle displaced by up to 0.4 Delta (a disordered
  arrangement like the one thermal noise produces from the lattice within t ~ 100-300 at
  kT = 0.001-0.01) the motion is not affine and the pressure forces carry 6.6% of the shear
  stress (measured over t = 25-50; 9% in noise-aged arrangements): the flow is 3.4% slow
  (u/u_exact = 0.966) although the noise is off.

In both runs the Irving-Kirkwood stress profile s_yx (kinetic + all pair forces) equals the
stress that the body force demands, rho g (L_y/4 - y') in the lower half (momentum balance),
within 1%: the body force, the profile logger and the analytic reference are right, and the
slower flow is a higher stress per shear rate, eta_eff = s_yx / (du/dy) > eta.
Deterministic runs (no statistical error; the block errors are the slow drift of the arrangement,
~0.2%), so the bounds are the measured values with margins of >= 1% (2.5 s on one thread).
"""
import numpy as np

import sdpd
from sdpd.analysis.reference_flows import reverse_poiseuille_profile
from sdpd.forces.body import ReversePoiseuilleForce
from sdpd.io.profiles import ProfileLogger

ETA, G, LY, DT = 5.0, 0.045, 40, 0.02


def _run(jitter, steps=2500, start=1250, kT=0.0):
    st = sdpd.fluid_state("square", [12, LY], 1.0, 1.0, kT=kT, seed=1)
    if jitter:
        rng = np.random.default_rng(11)
        st.x[:, :2] = (st.x[:, :2] + rng.uniform(-jitter, jitter, (st.N, 2))) % st.box.L[:2]
    st.v[:, 0] += reverse_poiseuille_profile(st.x[:, 1], G, ETA, LY)
    model = sdpd.IsothermalSDPD(sdpd.LucyKernel(3.0, 2), sdpd.TaitEOS(1.0, 10.0, 7.0), ETA, kT)
    sim = sdpd.Simulation(st, model, sdpd.VelocityVerlet(DT), seed=1)
    sim.add_force(ReversePoiseuilleForce(G))
    prof = ProfileLogger(axis=1, bins=LY, period=10)
    sim.loggers.append(prof)
    sim.run(steps)
    r = prof.result(start_step=start, n_blocks=5)
    c = r["centre"]
    w = c[1] - c[0]
    edges = np.append(c - w / 2, c[-1] + w / 2)
    u_edges = reverse_poiseuille_profile(edges, G, ETA, LY)
    u_slab = np.array([reverse_poiseuille_profile(a + w * (np.arange(64) + 0.5) / 64, G, ETA, LY).mean()
                       for a in edges[:-1]])
    sigma = ETA * np.diff(u_edges) / w  # the slab average of rho g (L_y/4 - y'), +- by halves

    def share(key):  # least-squares amplitude of a stress part on sigma, and its standard error
        return (float(r[key] @ sigma / (sigma @ sigma)),
                float(np.sqrt(np.sum((sigma * r[key + "_err"]) ** 2)) / (sigma @ sigma)))

    out = {"A": float(r["vx"] @ u_slab / (u_slab @ u_slab))}
    for k in ("syx", "syx_cons", "syx_diss", "syx_kin"):
        out[k[4:] or "total"], out[(k[4:] or "total") + "_err"] = share(k)
    return out


def test_lattice_slides_and_disorder_gives_a_conservative_shear_stress():
    lat = _run(0.0)
    dis = _run(0.4)
    print("lattice", lat, "\ndisordered", dis)
    for res in (lat, dis):
        assert abs(res["total"] - 1.0) < 0.01, res  # momentum balance: the stress the force demands
        assert abs(res["kin"]) < 1e-3, res
    assert abs(lat["cons"]) < 0.005 and abs(lat["A"] - 1.0) < 0.02, lat
    assert dis["cons"] > 0.04, dis
    assert dis["A"] < 0.975, dis


def test_noise_aged_arrangement_is_slow_by_its_conservative_stress():
    """kT = 0.01 (thermal speed 0.1): the noise turns the lattice into a disordered arrangement
    (t ~ 50); over t = 150-300 the pressure forces carry 9.4 +- 0.3% of the shear stress and the
    profile is 5.9% slow (u/u_exact = 0.941; eta_eff = 1.06 eta).  Bounds: the conservative share
    > 6% is 10 standard errors below the measured value, A < 0.97 is 10 block errors (0.3%)
    above it; the total stress equals the momentum-balance stress within 4 of its standard
    errors (the random forces make it noisy: 1.1%; measured 1.022)."""
    res = _run(0.0, steps=15000, start=7500, kT=0.01)
    print(res)
    assert abs(res["total"] - 1.0) < 4 * res["total_err"], res
    assert res["cons"] > 0.06 and res["A"] < 0.97, res
