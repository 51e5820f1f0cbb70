"""The isothermal SDPD model and integrator of a case's ``model.viscous`` (docs/model.md), in the
bulk or next to walls: the one place where bulk, flow and curved-wall cases choose between the
Español–Revenga, the central-force and the spin forms.

==================  =====================================  ======================================
``model.viscous``   bulk (and Lees–Edwards, body forces)   with ``[walls]`` (planar or curved)
==================  =====================================  ======================================
espanol_revenga     IsothermalSDPD + VelocityVerlet        WallSDPD + VelocityVerlet
[viscoelastic]      OldroydBSDPD + ViscoelasticVerlet      WallOldroydBSDPD + ViscoelasticVerlet
central             CentralSDPD + VelocityVerlet           WallCentralSDPD + VelocityVerlet
spin                SpinSDPD + SpinVerlet                  WallSpinSDPD + SpinVerlet
==================  =====================================  ======================================

With ``[thermal] enabled`` the central form is ThermalSDPD with zeta = (D+2) eta/D, for which
its a coefficient is 0 and every pair force is along e_ij (docs/thermal.md); the spin form has
no thermal variant.  A [viscoelastic] table (with the Español–Revenga form) selects the Oldroyd-B
fluid (docs/viscoelastic.md).
"""
from __future__ import annotations

from .schema import CaseError

__all__ = ["check_viscous", "isothermal_model", "central_zeta", "is_viscoelastic", "check_viscoelastic"]


def central_zeta(eta: float, dim: int) -> float:
    """(D+2) eta / D: the bulk viscosity of the central-force form, the zeta at which the
    Español–Revenga a = (D+2) eta/D - zeta is exactly 0 [as eta]."""
    return (dim + 2) * eta / dim


def check_viscous(case) -> None:
    """Refuse, with a :class:`CaseError` naming the key, what the chosen ``model.viscous`` does
    not take: central: a bulk viscosity (fixed at (D+2) eta/D) and a noise construction (one
    number per pair along e_ij); spin: another noise construction, a Groot–Warren lambda, the
    non-isothermal form; ``model.spin_inertia`` without the spin form."""
    m, v = case["model"], case["model"]["viscous"]
    why = f'model.viscous = "{v}"'
    thermal = case.get("thermal", {}).get("enabled", False)
    if v != "spin" and m.get("spin_inertia", 0.5) != 0.5:
        raise CaseError("model.spin_inertia: only the spin form has a moment of inertia; set "
                        "model.viscous = \"spin\" or remove model.spin_inertia")
    if v == "central":
        if m["zeta"] != 0.0:
            raise CaseError(f"model.zeta: {why} has no free bulk viscosity (it is (D+2) eta/D); "
                            f"remove model.zeta")
        if m["noise"] != "vector":
            raise CaseError(f"model.noise: {why} has one random number per pair along e_ij, no "
                            f"construction to choose; remove model.noise")
    elif v == "spin":
        if m["noise"] != "vector":
            raise CaseError(f"model.noise: {why} uses construction (C), the vector noise, only; "
                            f"remove model.noise")
        if thermal:
            raise CaseError(f"thermal.enabled: {why} is isothermal only; use model.viscous = "
                            f"\"central\" for a non-isothermal fluid that conserves angular momentum")
        if case["integrator"]["lam"] != 0.5:
            raise CaseError(f"integrator.lam: {why} is integrated by SpinVerlet (velocity Verlet, "
                            f"lambda = 1/2); remove integrator.lam")


def is_viscoelastic(case) -> bool:
    return case.get("viscoelastic", {}).get("relaxation_time", 0.0) > 0.0


def check_viscoelastic(case, errors) -> None:
    """Cross-checks of the [viscoelastic] table (appends CaseErrors; docs/viscoelastic.md)."""
    ve = case.get("viscoelastic", {})
    given = [k for k in ("eta_p", "n_dumbbells") if ve.get(k) is not None]
    if not is_viscoelastic(case):
        if given:
            errors.append(CaseError(f"viscoelastic.{given[0]}: set viscoelastic.relaxation_time > 0 for an "
                                    f"Oldroyd-B fluid"))
        return
    if len(given) != 1:
        errors.append(CaseError("viscoelastic.eta_p: give exactly one of eta_p (deterministic Oldroyd-B) and "
                                "n_dumbbells (conformation noise at model.kT)"))
    if ve.get("n_dumbbells") is not None and case["model"]["kT"] <= 0.0:
        errors.append(CaseError("viscoelastic.n_dumbbells: the conformation noise and G = N_p d kT need "
                                "model.kT > 0; use viscoelastic.eta_p for the deterministic fluid"))
    why = "viscoelastic.relaxation_time: the Oldroyd-B fluid"
    wt = case.get("walls", {}).get("type", "none")
    if wt not in ("none", "channel"):
        errors.append(CaseError(f"{why} runs in a periodic box or between planar walls (walls.type = \"none\" "
                                f"or \"channel\"), got walls.type = {wt!r}"))
    if case.get("thermal", {}).get("enabled"):
        errors.append(CaseError(f"{why} is isothermal; set thermal.enabled = false"))
    if case["model"]["viscous"] != "espanol_revenga":
        errors.append(CaseError(f"{why} has the Espanol-Revenga solvent friction; set model.viscous = "
                                f"\"espanol_revenga\""))
    if case["integrator"]["lam"] != 0.5:
        errors.append(CaseError(f"{why} is integrated by ViscoelasticVerlet (lambda = 1/2); remove integrator.lam"))


def isothermal_model(case, kernel, eos, spacing, walls=None):
    """(model, integrator) of an isothermal SDPD case: ``model.viscous`` of the [model] table,
    ``walls`` a Channel or CurvedWalls (with the [walls] table's beta_max and noise) or None.
    ``spacing`` [length]: the lattice spacing Delta of the spin model's moment of inertia."""
    from ..integrators.schemes import VelocityVerlet
    from ..integrators.spin import SpinVerlet
    from ..models import CentralSDPD, IsothermalSDPD, SpinSDPD
    from ..models.wall_sdpd import WallSDPD
    from ..models.wall_variants import WallCentralSDPD, WallSpinSDPD

    check_viscous(case)
    m, i = case["model"], case["integrator"]
    v = m["viscous"]
    wall = {} if walls is None else {"beta_max": case["walls"]["beta_max"],
                                     "wall_noise": case["walls"]["noise"]}
    if v == "central":
        if walls is None:
            model = CentralSDPD(kernel, eos, eta=m["eta"], kT=m["kT"], distribution=m["distribution"])
        else:
            model = WallCentralSDPD(kernel, eos, m["eta"], m["kT"], walls, distribution=m["distribution"], **wall)
        return model, VelocityVerlet(dt=i["dt"], lam=i["lam"])
    if v == "spin":
        common = dict(zeta=m["zeta"], inertia=m["spin_inertia"], distribution=m["distribution"])
        if walls is None:
            model = SpinSDPD(kernel, eos, m["eta"], m["kT"], spacing, **common)
        else:
            model = WallSpinSDPD(kernel, eos, m["eta"], m["kT"], spacing, walls, **common, **wall)
        return model, SpinVerlet(dt=i["dt"])
    common = dict(zeta=m["zeta"], noise=m["noise"], distribution=m["distribution"])
    if is_viscoelastic(case):
        from ..integrators.viscoelastic import ViscoelasticVerlet
        from ..models.viscoelastic import OldroydBSDPD
        ve = case["viscoelastic"]
        polymer = dict(eta_p=ve.get("eta_p"), n_dumbbells=ve.get("n_dumbbells"), mass=eos.rho0 * spacing ** kernel.dim)
        if walls is None:
            model = OldroydBSDPD(kernel, eos, eta_s=m["eta"], kT=m["kT"], relaxation_time=ve["relaxation_time"],
                                 **polymer, **common)
        else:
            from ..models.viscoelastic_walls import WallOldroydBSDPD
            if getattr(walls, "curved", False):
                raise CaseError("viscoelastic.relaxation_time: the Oldroyd-B fluid has planar walls only")
            model = WallOldroydBSDPD(kernel, eos, m["eta"], m["kT"], ve["relaxation_time"], walls, **polymer,
                                     **common, **wall)
        return model, ViscoelasticVerlet(dt=i["dt"])
    if walls is None:
        model = IsothermalSDPD(kernel, eos, eta=m["eta"], kT=m["kT"], **common)
    else:
        model = WallSDPD(kernel, eos, m["eta"], m["kT"], walls, **common, **wall)
    return model, VelocityVerlet(dt=i["dt"], lam=i["lam"])
