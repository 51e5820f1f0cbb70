"""Case files with polymer chains (the ``[chains]`` table; docs/polymers.md): their checks, and the
bonds, angles and chain log they add to a Simulation.

``chains.number`` chains of ``chains.beads`` beads each are grown as self-avoiding walks over
nearest neighbours of the fluid lattice (:func:`sdpd.builders.solvent_chains`): those SDPD
particles become the beads (type "bead"), bonded by ``chains.bond`` springs, optionally with
bending angles, and optionally a WCA repulsion between beads (``chains.wca_epsilon``).  The beads stay SDPD particles (Litvinov et al. 2008), so the solvent's
hydrodynamics and the pressure's excluded volume act on them.  Chains run in a periodic box,
also with a body force or Lees-Edwards shear; not with walls, rigid bodies, the thermal model or
a starting file.
"""
from __future__ import annotations

import math

from .schema import CaseError

__all__ = ["has_chains", "check_chains", "add_chains", "chain_potentials", "bead_repulsion"]


def has_chains(case) -> bool:
    return case.get("chains", {}).get("number", 0) > 0


def check_chains(case, errors, box_lengths=None, n_particles=None):
    """Cross-checks of the [chains] table (appends CaseErrors)."""
    c = case.get("chains")
    if not c or c["number"] == 0:
        return
    s = case["system"]
    if s.get("from") is not None:
        errors.append(CaseError("chains.number: chains are grown on the lattice; not with system.from"))
    if case.get("thermal", {}).get("enabled"):
        errors.append(CaseError("chains.number: chains are implemented with isothermal SDPD; set "
                                "thermal.enabled = false"))
    if case.get("walls", {}).get("type", "none") != "none":
        errors.append(CaseError(f"chains.number: chains run in a periodic box (walls.type = \"none\"), got "
                                f"walls.type = {case['walls']['type']!r}"))
    if s.get("lattice") not in ("square", "sc"):
        errors.append(CaseError(f"chains.number: chains are grown on a square (2D) or sc (3D) lattice, got "
                                f"system.lattice = {s.get('lattice')!r}"))
    spacing = s["spacing"]
    if c["bond"] in ("fene", "wormlike") and not c["r_max"] > spacing:
        errors.append(CaseError(f"chains.r_max: the bonds start at the lattice spacing {spacing:g}; r_max must "
                                f"exceed it, got {c['r_max']:g}"))
    if c["bond"] == "fene" and c["k"] <= 0.0:
        errors.append(CaseError("chains.k: a FENE spring needs k > 0"))
    if c["bond"] == "harmonic" and c["k"] <= 0.0:
        errors.append(CaseError("chains.k: a harmonic spring needs k > 0"))
    if c["bond"] == "wormlike" and case["model"]["kT"] <= 0.0:
        errors.append(CaseError("chains.bond: the worm-like spring's stiffness is k_BT / p; it needs model.kT > 0"))
    if not 0.0 <= c["theta0"] <= math.pi:
        errors.append(CaseError(f"chains.theta0: must be in [0, pi] (radians), got {c['theta0']:g}"))
    if c["wca_epsilon"] > 0.0 and case.get("flow", {}).get("shear_rate", 0.0) != 0.0:
        errors.append(CaseError("chains.wca_epsilon: the beads' WCA repulsion is an extra pair force, which does "
                                "not yet run with Lees-Edwards shear (flow.shear_rate); set wca_epsilon = 0"))
    if box_lengths is not None:
        half = 0.5 * min(box_lengths[: s["dimension"]])
        if c["bond"] in ("fene", "wormlike") and c["r_max"] >= half:
            errors.append(CaseError(f"chains.r_max: {c['r_max']:g} must be shorter than half the box ({half:g}) "
                                    f"so that a bond is its minimum image"))
    if n_particles is not None and c["number"] * c["beads"] > n_particles // 2:
        errors.append(CaseError(f"chains.number: {c['number']} x {c['beads']} beads would be more than half of the "
                                f"{n_particles} particles; this is a dilute-solution builder"))


def chain_potentials(case):
    """(bond potential, angle potential or None) of the [chains] table."""
    from ..forces import FENEBond, HarmonicAngle, HarmonicBond, WormLikeBond
    c = case["chains"]
    if c["bond"] == "fene":
        bond = FENEBond(k=c["k"], r_max=c["r_max"])
    elif c["bond"] == "harmonic":
        bond = HarmonicBond(k=c["k"], r0=c["r0"])
    else:
        bond = WormLikeBond(kT=case["model"]["kT"], persistence_length=c["persistence_length"], r_max=c["r_max"])
    angle = HarmonicAngle(k=c["angle_k"], theta0=c["theta0"]) if c["angle_k"] > 0.0 else None
    return bond, angle


def add_chains(case, sim):
    """Grow the case's chains in ``sim``'s fluid, bond them and add their forces; returns the
    :class:`sdpd.builders.Chains`."""
    from ..builders.chains import solvent_chains
    from ..forces import AngleForce, BondForce, PairForce
    c = case["chains"]
    try:
        chains = solvent_chains(sim.state, c["number"], c["beads"], seed=case["seed"])
    except ValueError as exc:
        raise CaseError(f"chains.number: {exc}") from None
    bond, angle = chain_potentials(case)
    chains.apply(sim.state, angles=angle is not None)
    sim.add_force(BondForce(bond, name="bond"))
    if angle is not None:
        sim.add_force(AngleForce(angle, name="angle"))
    if c["wca_epsilon"] > 0.0:
        sim.add_force(PairForce(bead_repulsion(sim.state.type_names, c["wca_epsilon"], c["wca_sigma"],
                                               sim.state.dim), name="ev"))
    return chains


def bead_repulsion(type_names, epsilon, sigma, dim):
    """WCARepulsion with ``epsilon``, ``sigma`` between "bead" particles only (every other pair eps = 0)."""
    from ..models import DPDParameters, WCARepulsion
    p = DPDParameters(type_names, keys=WCARepulsion.param_keys, nonnegative=WCARepulsion.param_keys)
    for i, a in enumerate(type_names):
        for b in type_names[i:]:
            both = a == b == "bead"
            p[(a, b)] = dict(epsilon=epsilon if both else 0.0, sigma=sigma)
    return WCARepulsion(p, dim=dim)
