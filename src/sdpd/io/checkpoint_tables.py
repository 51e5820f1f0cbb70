"""The fixed tables from which a checkpoint's model and integrator are rebuilt: their
``to_dict()`` descriptions name a type, and only the types registered here (``register_model``,
``register_integrator`` add entries) can be rebuilt; no code is taken from the file."""
from __future__ import annotations

from .checkpoint_format import CheckpointError

__all__ = ["model_from_dict", "integrator_from_dict", "register_model", "register_integrator"]



# ----------------------------------------------------------------------------- fixed tables
def _model_classes():
    from ..models import CentralSDPD, IsothermalSDPD
    table = {"isothermal_sdpd": IsothermalSDPD, "central_sdpd": CentralSDPD}
    try:
        from ..models.thermal import ThermalSDPD
        table["thermal_sdpd"] = ThermalSDPD
    except ImportError:  # pragma: no cover
        pass
    try:
        from ..models.dpd import DPD
        from ..models.mdpd import ManyBodyDPD
        from ..models.dpde import EnergyConservingDPD
        table["dpd"] = _pair_parameter_model(DPD)
        table["mdpd"] = _pair_parameter_model(ManyBodyDPD)
        table["dpde"] = EnergyConservingDPD
        from ..models.wca import WCARepulsion
        table["wca"] = _pair_parameter_model(WCARepulsion)
    except ImportError:  # pragma: no cover
        pass
    from ..models.spin import SpinSDPD
    table["spin_sdpd"] = SpinSDPD
    from ..models.viscoelastic import OldroydBSDPD
    table["oldroyd_b_sdpd"] = OldroydBSDPD
    table.update(_EXTRA_MODELS)
    return table


def _integrator_classes():
    from .. import integrators
    table = {"velocity_verlet": integrators.VelocityVerlet, "thermal_splitting": integrators.ThermalSplitting,
             "spin_verlet": integrators.SpinVerlet, "viscoelastic_verlet": integrators.ViscoelasticVerlet}
    table.update(_EXTRA_INTEGRATORS)
    return table


_EXTRA_MODELS: dict = {}
_EXTRA_INTEGRATORS: dict = {}


def _pair_parameter_model(cls):
    """Factory for the DPD-like models, whose ``params`` are stored as {"A-B": {key: value}}."""
    def build(params, type_names=("A",), **rest):
        from ..models.dpd import DPDParameters
        p = DPDParameters(type_names, keys=cls.param_keys)
        for pair, values in params.items():
            a, b = pair.split("-", 1)
            p[(a, b)] = values
        return cls(params=p, **rest)
    build.needs_type_names = True
    return build


def register_model(type_name: str, factory) -> None:
    """Make ``model_from_dict`` rebuild ``{"type": type_name, ...}`` as ``factory(**fields)``
    (with ``kernel`` and ``eos`` already turned into objects)."""
    _EXTRA_MODELS[str(type_name)] = factory


def register_integrator(type_name: str, factory) -> None:
    """Make ``integrator_from_dict`` rebuild ``{"type": type_name, ...}`` as ``factory(**fields)``."""
    _EXTRA_INTEGRATORS[str(type_name)] = factory


def _kernel_from_dict(d):
    from ..physics.kernels import KERNELS
    name = d.get("type")
    if name not in KERNELS:
        raise CheckpointError(f"kernel type {name!r} is not one of {sorted(KERNELS)}")
    return KERNELS[name](rc=float(d["rc"]), dim=int(d["dim"]))


def _eos_from_dict(d):
    from ..physics.eos import IdealGasEOS, LinearEOS, TaitEOS
    table = {"tait": TaitEOS, "linear": LinearEOS, "ideal_gas": IdealGasEOS}
    d = dict(d)
    name = d.pop("type", None)
    if name not in table:
        raise CheckpointError(f"equation of state {name!r} cannot be rebuilt from a file (known: "
                              f"{sorted(table)}; a CustomEOS holds code: pass model=... to "
                              f"load_checkpoint)")
    return table[name](**d)


def _relation_from_dict(d):
    from ..physics.thermodynamics import RELATIONS
    d = dict(d)
    name = d.pop("type", None)
    if name not in RELATIONS:
        raise CheckpointError(f"fundamental relation {name!r} is not one of {sorted(RELATIONS)}")
    if isinstance(d.get("eos"), dict):
        d["eos"] = _eos_from_dict(d["eos"])
    try:
        return RELATIONS[name](**d)
    except TypeError as exc:
        raise CheckpointError(f"fundamental relation {name!r}: {exc}") from None


def model_from_dict(d: dict, type_names=("A",)):
    """The model a ``model.to_dict()`` describes (fixed table; no code from the file).
    ``type_names``: the state's particle types (the DPD models key their parameters by them)."""
    d = dict(d)
    table = _model_classes()
    name = d.pop("type", None)
    if name not in table:
        raise CheckpointError(f"model type {name!r} is not one of {sorted(table)}; pass model=...")
    if getattr(table[name], "needs_type_names", False):
        d["type_names"] = tuple(type_names)
    if isinstance(d.get("kernel"), dict):
        d["kernel"] = _kernel_from_dict(d["kernel"])
    if isinstance(d.get("eos"), dict):
        d["eos"] = _eos_from_dict(d["eos"])
    if isinstance(d.get("relation"), dict):
        d["relation"] = _relation_from_dict(d["relation"])
    try:
        return table[name](**d)
    except CheckpointError:
        raise
    except (TypeError, ValueError) as exc:
        raise CheckpointError(f"model {name!r}: {exc}") from None


def integrator_from_dict(d: dict):
    """The integrator an ``integrator.to_dict()`` describes (fixed table)."""
    d = dict(d)
    table = _integrator_classes()
    name = d.pop("type", None)
    if name not in table:
        raise CheckpointError(f"integrator type {name!r} is not one of {sorted(table)}; "
                              f"pass integrator=...")
    try:
        return table[name](**d)
    except CheckpointError:
        raise
    except (TypeError, ValueError) as exc:
        raise CheckpointError(f"integrator {name!r}: {exc}") from None
