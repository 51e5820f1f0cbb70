"""Case files with free rigid bodies (``walls.type = "bodies"``, ``[[walls.body]]`` entries;
docs/colloids.md): their checks and the Simulation they describe.

The lattice of [system] covers the box; the sites within each body's radius of its centre become
that body's particles (:class:`sdpd.boundaries.bodies.RigidSpheres`), the fluid's model is the
wall form of ``model.viscous`` (sdpd.config.viscous) with the bodies as its walls, and
``flow.body_force`` drives the fluid only; ``flow.shear_rate`` shears the periodic box by
Lees-Edwards boundaries, the bodies included (with ``flow.initial_shear`` the fluid and the free
bodies start on the linear profile, the bodies also with the fluid's rotation rate).  With ``walls.balance_forces`` (default) the fluid also
carries minus the bodies' total external force, spread over its mass: a periodic suspension
under gravity does not accelerate as a whole.
"""
from __future__ import annotations

import math

from .schema import CaseError

__all__ = ["body_entries", "check_bodies", "build_bodies_simulation"]


def body_entries(case):
    """The case's ``[[walls.body]]`` entries (a list, possibly empty)."""
    return list(case.get("walls", {}).get("body") or [])


def check_bodies(case, errors, rc, box_lengths):
    """Cross-checks of ``walls.type = "bodies"`` and its entries (appends CaseErrors)."""
    s, w = case["system"], case["walls"]
    entries = body_entries(case)
    if w["type"] != "bodies":
        if entries:
            errors.append(CaseError(f"walls.body: [[walls.body]] entries need walls.type = \"bodies\", got "
                                    f"walls.type = {w['type']!r}"))
        for key in ("contact_stiffness", "contact_range"):
            if w.get(key) not in (None, 0.0):
                errors.append(CaseError(f"walls.{key}: applies to walls.type = \"bodies\""))
        return
    if not entries:
        errors.append(CaseError("walls.type: \"bodies\" needs at least one [[walls.body]] entry"))
    for key in ("cylinder", "sphere"):
        if w.get(key):
            errors.append(CaseError(f"walls.{key}: walls.type = \"bodies\" takes [[walls.body]] entries only; "
                                    f"fixed obstacles are [[walls.body]] with fixed = true"))
    if w["layers"] is not None:
        errors.append(CaseError("walls.layers: applies to walls.type = \"channel\""))
    for key in ("velocity_lo", "velocity_hi"):
        if w[key] != 0.0:
            errors.append(CaseError(f"walls.{key}: applies to walls.type = \"channel\"; a body moves with "
                                    f"its own velocity"))
    if case["profile"]["bins"] > 0:
        errors.append(CaseError("profile.bins: the velocity profile is for channels and cylinders; with "
                                "bodies the body log (bodies.csv) is the output; set profile.bins = 0"))
    if s["lattice"] not in ("square", "sc"):
        errors.append(CaseError(f"system.lattice: bodies are cut from a square (2D) or sc (3D) lattice, got "
                                f"{s['lattice']!r}"))
    if case["integrator"]["lam"] != 0.5:
        errors.append(CaseError("integrator.lam: the bodies are integrated with velocity Verlet; remove "
                                "integrator.lam"))
    D = s["dimension"]
    L = [float(x) for x in box_lengths]
    placed = []
    for k, e in enumerate(entries):
        p = f"walls.body[{k}]"
        if e["radius"] is None:
            errors.append(CaseError(f"{p}.radius: required (the body's radius, a length > 0)"))
            continue
        sizes = [("center", D), ("velocity", D), ("force", D), ("angular_velocity", 3 if D == 3 else 1)]
        bad = False
        for key, n in sizes:
            v = e[key]
            if v is not None and len(v) != n:
                errors.append(CaseError(f"{p}.{key}: give {n} number{'s' if n > 1 else ''} "
                                        f"(system.dimension = {D}), got {len(v)}"))
                bad = True
        if bad:
            continue
        if e["center"] is None:
            e["center"] = [0.5 * L[a] for a in range(D)]
        a = e["radius"]
        if 2.0 * a >= min(L[:D]):
            errors.append(CaseError(f"{p}.radius: a = {a:g} does not fit in the box (edges {L[:D]}); use a "
                                    f"smaller radius or more cells (system.n)"))
            continue
        if a < s["spacing"]:
            errors.append(CaseError(f"{p}.radius: a = {a:g} is below the spacing {s['spacing']:g}; a body "
                                    f"needs several lattice sites"))
            continue
        for j, (cj, aj) in enumerate(placed):
            d = [((e["center"][i] - cj[i] + 0.5 * L[i]) % L[i]) - 0.5 * L[i] for i in range(D)]
            if math.sqrt(sum(x * x for x in d)) <= a + aj:
                errors.append(CaseError(f"{p}.center: overlaps walls.body[{j}] (centres "
                                        f"{math.sqrt(sum(x * x for x in d)):g} apart, radii {aj:g} + {a:g})"))
        placed.append((e["center"], a))
    names = [e["name"] for e in entries if e.get("name")]
    if len(set(names)) != len(names):
        errors.append(CaseError("walls.body: two bodies have the same name"))


def build_bodies_simulation(case, kernel, eos):
    """The Simulation of a ``walls.type = "bodies"`` case (called by build_simulation).
    ``sim.bodies`` holds the RigidSpheres, ``sim.channel`` and ``sim.curved_walls`` are None."""
    from ..boundaries.bodies import RigidSpheres
    from ..boundaries.lees_edwards import LeesEdwards, shear_velocities
    from ..builders.lattice import fluid_state
    from ..forces.body import BodyForce
    from ..simulation import Simulation
    from .viscous import isothermal_model

    s, m, i, w, fl = (case[t] for t in ("system", "model", "integrator", "walls", "flow"))
    D = s["dimension"]
    lattice = fluid_state(s["lattice"], s["n"], s["spacing"], s["rho0"], kT=m["kT"], seed=case["seed"])
    entries = body_entries(case)

    def vec(e, key, n):
        v = e[key]
        return [0.0] * n if v is None else list(v)

    gdot = fl["shear_rate"]
    le = None
    if gdot != 0.0:
        le = LeesEdwards(gdot)
        if fl["initial_shear"]:
            shear_velocities(lattice, gdot)
    sheared = gdot != 0.0 and fl["initial_shear"]
    Ly = float(lattice.box.L[1])
    om, vel = [], []
    for e in entries:
        # under an initial shear profile a free body starts with the local fluid velocity
        # u_x = gamma-dot (y - L_y/2) and the fluid's vorticity rate -gamma-dot/2 about z
        free = sheared and not e["fixed"]
        v = vec(e, "angular_velocity", 3 if D == 3 else 1)
        if free and e["angular_velocity"] is None:
            v = [0.0, 0.0, -0.5 * gdot] if D == 3 else [-0.5 * gdot]
        om.append(v if D == 3 else [0.0, 0.0, v[0]])
        u = vec(e, "velocity", D)
        if free and e["velocity"] is None:
            u[0] = gdot * (e["center"][1] - 0.5 * Ly)
        vel.append(u)
    bodies = RigidSpheres(lattice.box, [e["center"] for e in entries], [e["radius"] for e in entries],
                          velocities=vel, angular_velocities=om,
                          names=[e["name"] or f"body{k + 1}" for k, e in enumerate(entries)],
                          fixed=[bool(e["fixed"]) for e in entries],
                          forces=[vec(e, "force", D) for e in entries],
                          contact_stiffness=w["contact_stiffness"], contact_range=w["contact_range"])
    state = bodies.carve(lattice)
    model, integ = isothermal_model(case, kernel, eos, s["spacing"], bodies)
    sim = Simulation(state, model, integ, seed=case["seed"], skin=case["neighbors"]["skin"],
                     dt_policy=i["dt_policy"], lees_edwards=le)
    bodies.attach(sim)
    g = [fl["body_force"], 0.0, 0.0]
    total = bodies.external_forces.sum(0)
    if w["balance_forces"] and total.any():  # minus the bodies' weight, spread over the fluid's mass
        m_fluid = float(sim.state.mass[sim.state.type == 0].sum())
        g = [g[a] - total[a] / m_fluid for a in range(3)]
    if any(c != 0.0 for c in g):
        sim.add_force(BodyForce(g, types=[0]))
    sim.channel = None
    sim.curved_walls = None
    sim.bodies = bodies
    return sim
