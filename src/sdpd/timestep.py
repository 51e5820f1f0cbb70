"""Time-step limits (SDPD-spec Sec. 11.1), with Delta the particle spacing (not rc):

    acoustic   dt <= 0.25 Delta / (c + |v|_max)
    viscous    dt <= 0.125 Delta^2 / nu,  nu = eta / rho0
    force      dt <= 0.25 sqrt(Delta / |a|_max)

The acoustic limit uses Delta because with rc LAMMPS's own rule admits dt = 0.05 at c0 = 10,
Delta = 1, rc = 3, which blows up (shared/peers/README.md).
"""
from __future__ import annotations

import math
import warnings

import numpy as np

__all__ = ["timestep_limits", "check_timestep", "TimeStepError", "TimeStepWarning"]


class TimeStepError(ValueError):
    pass


class TimeStepWarning(UserWarning):
    pass


def timestep_limits(model, state, forces=None) -> dict:
    """Return {'acoustic', 'viscous', 'force', 'limit'} [time] for ``model`` on ``state``."""
    delta = state.spacing
    c = model.eos.sound_speed()
    vmax = float(np.sqrt((state.v ** 2).sum(1)).max())
    out = {"acoustic": 0.25 * delta / (c + vmax)}
    nu = model.eta / model.rho0
    out["viscous"] = 0.125 * delta ** 2 / nu if nu > 0 else math.inf
    if forces is not None:
        amax = float(np.sqrt((forces ** 2).sum(1) / state.mass ** 2).max())
        out["force"] = 0.25 * math.sqrt(delta / amax) if amax > 0 else math.inf
    else:
        out["force"] = math.inf
    out["limit"] = min(out["acoustic"], out["viscous"], out["force"])
    return out


def check_timestep(dt, limits, policy="refuse"):
    """Warn (``policy="warn"``) or raise :class:`TimeStepError` (``"refuse"``) when dt > limit."""
    if policy not in ("refuse", "warn", "ignore"):
        raise ValueError(f"check_timestep: policy must be 'refuse', 'warn' or 'ignore', got {policy!r}")
    if policy == "ignore" or dt <= limits["limit"]:
        return
    which = min(("acoustic", "viscous", "force"), key=lambda k: limits[k])
    msg = (f"dt = {dt:g} exceeds the {which} limit {limits[which]:.4g} (spec Sec. 11.1; limits: "
           + ", ".join(f"{k} {limits[k]:.4g}" for k in ("acoustic", "viscous", "force")) + ")")
    if policy == "refuse":
        raise TimeStepError(msg + "; reduce dt, or pass dt_policy='warn' to run anyway")
    warnings.warn(msg, TimeStepWarning, stacklevel=3)
