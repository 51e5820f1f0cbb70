"""Building the :class:`sdpd.Simulation` a validated case describes (state, EOS, kernel, model,
integrator); curved-wall cases (``walls.type = "curved"``) are handed to :mod:`sdpd.config.curved`,
other [walls] / [flow] cases to :mod:`sdpd.config.flows` ([chains]: :mod:`sdpd.config.chains`), the DPD family (``model.type = "dpd"``,
``"mdpd"``, ``"dpde"``) to :mod:`sdpd.config.dpd_family`.
"""
from __future__ import annotations

from .schema import EOS_PARAMS, CaseError
from .viscous import central_zeta, check_viscous, isothermal_model

__all__ = ["build_simulation", "build_guards"]


def build_guards(case: dict, last_frame=None, report=None):
    """The :class:`sdpd.guards.Guards` of the case's [guards] table, or None when
    ``guards.enabled`` is false.  ``last_frame`` and ``report``: see Guards."""
    from ..guards import Guards
    g = case["guards"]
    if not g["enabled"]:
        return None
    return Guards(max_displacement=g["max_displacement"], max_kick=g["max_kick"],
                  max_energy_growth=g["max_energy_growth"],
                  density_range=tuple(g["density_range"]) if g["density"] else None,
                  timestep=g["timestep"], stop_distance=g["stop_distance"],
                  pair_distance=g["pair_distance"], paired_fraction=g["paired_fraction"],
                  pair_period=g["pair_period"], last_frame=last_frame, report=report)


def build_simulation(case: dict, source=None):
    """Construct the :class:`sdpd.Simulation` a resolved case describes (no writers attached).

    Raises :class:`CaseError` for parameter combinations the objects refuse (e.g. a box
    shorter than 2 (rc + skin), or a dt beyond the docs/model.md limits) and for a
    ``system.from`` file that cannot start the run; with ``source`` (the case file's name) every
    line of the message starts with it, as validation errors do.
    """
    try:
        return _build_simulation(case)
    except CaseError as exc:
        if not source:
            raise
        raise CaseError("\n".join(line if line.startswith(f"{source}: ") else f"{source}: {line}"
                                  for line in str(exc).splitlines())) from None


def _build_simulation(case: dict):
    from ..physics.eos import IdealGasEOS, LinearEOS, TaitEOS
    from ..physics.kernels import KERNELS
    from ..builders.lattice import fluid_state
    from ..simulation import Simulation
    from ..integrators.timestep import TimeStepError

    if case["model"].get("type", "sdpd") != "sdpd":  # the DPD family: sdpd.config.dpd_family
        from .dpd_family import build_dpd_family_simulation
        try:
            return build_dpd_family_simulation(case)
        except TimeStepError as exc:
            msg = str(exc).split("; reduce dt")[0]
            raise CaseError(f"integrator.dt: {msg}; reduce integrator.dt, or set integrator.dt_policy = "
                            f"\"warn\" to run anyway") from None
        except CaseError:
            raise
        except ValueError as exc:
            raise CaseError(f"model: {exc}") from None
    s, e, k, m, i = (case[t] for t in ("system", "eos", "kernel", "model", "integrator"))
    params = {name: e[name] for name in EOS_PARAMS[e["type"]]}
    eos_cls = {"tait": TaitEOS, "linear": LinearEOS, "ideal_gas": IdealGasEOS}[e["type"]]
    stage = "system"
    try:
        if s.get("from") is not None:  # docs/io.md, "Starting from a file"
            from .initial_state import file_state
            from .validate import file_checks
            state = file_state(case, lambda spacing, dim: s["rho0"] * spacing ** dim)
            D, spacing = state.dim, state.spacing  # Delta = (V/N)^(1/D): rc_over_spacing refers to it
            problems = file_checks(case, D, spacing, state.box.lengths)
            if problems:
                raise CaseError("\n".join(str(p) for p in problems))
        else:
            D, spacing = s["dimension"], s["spacing"]
            state = fluid_state(s["lattice"], s["n"], spacing, s["rho0"], kT=m["kT"], seed=case["seed"])
        rc = k["rc"] if k["rc"] is not None else k["rc_over_spacing"] * spacing
        stage = "eos"
        eos = eos_cls(rho0=s["rho0"], **params)
        stage = "kernel"
        kernel = KERNELS[k["name"]](rc=rc, dim=D)
        stage = "model"
        from .flows import build_flow_simulation, has_flow
        check_viscous(case)
        if case.get("walls", {}).get("type") == "bodies":  # free rigid bodies: docs/colloids.md
            from .bodies import build_bodies_simulation
            stage = "walls"
            return build_bodies_simulation(case, kernel, eos)
        if case.get("walls", {}).get("type") == "curved":  # cylinders and spheres: docs/walls-and-flows.md
            from .curved import build_curved_simulation
            stage = "walls"
            return build_curved_simulation(case, kernel, eos)
        if has_flow(case):  # [walls] / [flow]: docs/walls-and-flows.md
            stage = "walls" if case["walls"]["type"] != "none" else "flow"
            return _with_chains(case, build_flow_simulation(case, kernel, eos))
        th = case.get("thermal", {"enabled": False})
        if th["enabled"]:
            model, integ = _thermal_model(case, kernel, eos, state)
        else:
            model, integ = isothermal_model(case, kernel, eos, spacing)
        stage = "system"
        return _with_chains(case, Simulation(state, model, integ, seed=case["seed"],
                                             skin=case["neighbors"]["skin"], dt_policy=i["dt_policy"]))
    except TimeStepError as exc:
        msg = str(exc).split("; reduce dt")[0]
        raise CaseError(f"integrator.dt: {msg}; reduce integrator.dt, or set integrator.dt_policy = "
                        f"\"warn\" to run anyway") from None
    except CaseError:
        raise
    except ValueError as exc:
        raise CaseError(f"{stage}: {exc}") from None


def _with_chains(case, sim):
    """``sim`` with the case's [chains] grown, bonded and their forces added (sdpd.config.chains)."""
    from .chains import add_chains, has_chains
    if has_chains(case):
        add_chains(case, sim)
    return sim


def _thermal_model(case, kernel, eos, state):
    """ThermalSDPD + ThermalSplitting of a case's [thermal] table (docs/thermal.md)."""
    import numpy as np

    from ..integrators.schemes import ThermalSplitting
    from ..models import ThermalSDPD
    from ..physics.thermodynamics import IdealGasParticle, TaitThermalParticle
    th, m = case["thermal"], case["model"]
    T0 = th["T0"] if th["T0"] is not None else m["kT"] / th["kB"]
    if th["relation"] == "ideal_gas":
        rel = IdealGasParticle(molecular_mass=th["molecular_mass"], cv=th["cv"], kB=th["kB"])
    else:
        rel = TaitThermalParticle(eos, cv=th["cv"], T_ref=T0, kB=th["kB"])
    # the central form: a = 0, every pair force along e_ij (sdpd.config.viscous)
    zeta = central_zeta(m["eta"], kernel.dim) if m["viscous"] == "central" else m["zeta"]
    model = ThermalSDPD(kernel, rel, eta=m["eta"], kappa=th["kappa"], zeta=zeta, form=th["form"],
                        kB_corrections=th["kB_corrections"], kB_measure=th["kB_measure"],
                        noise=th["noise"], distribution=m["distribution"], fluctuations=th["fluctuations"],
                        initial_temperature=T0)
    if th["T_hot"] is not None:
        state.extra["T0"] = np.where(state.x[:, 0] < 0.5 * state.box.L[0], th["T_hot"], T0)
    return model, ThermalSplitting(dt=case["integrator"]["dt"])
