"""Time-step limits (docs/model.md), with Delta the particle spacing (not rc)::

    acoustic   dt <= 0.25 Delta / (c + |v|_max)
    viscous    dt <= 0.125 Delta^2 / nu,  nu = eta / rho0
    force      dt <= 0.25 sqrt(Delta / |a|_max)
    thermal    dt <= 0.125 Delta^2 / chi,  chi = kappa / (rho c_v) = max_i kappa / (d_i C_i)
               (non-isothermal models; C_i the particle's heat capacity)

The acoustic limit uses Delta because with rc LAMMPS's own rule admits dt = 0.05 at c0 = 10,
Delta = 1, rc = 3, which blows up (measured with LAMMPS 22 Jul 2025, DPD-SMOOTH).
"""
from __future__ import annotations

import warnings

__all__ = ["timestep_limits", "check_timestep", "TimeStepError", "TimeStepWarning", "LIMIT_NAMES"]

#: the keys of a limits dict besides "limit" (the smallest), in the order messages list them
LIMIT_NAMES = ("acoustic", "viscous", "force", "thermal", "friction")


class TimeStepError(ValueError):
    pass


class TimeStepWarning(UserWarning):
    pass


def timestep_limits(model, state, forces=None, d=None, vmax=None, amax=None) -> dict:
    """Return {'acoustic', 'viscous', 'force', 'thermal', 'limit'} [time] for ``model`` on ``state``:
    :meth:`sdpd.models.base.PairModel.timestep_limits` (the SPH limits above, or the model's own).

    Thermal models (a fundamental relation instead of an EOS) need the number densities ``d`` of
    the last force evaluation for c, rho and chi.  ``vmax`` [length/time] and ``amax``
    [length/time^2], when given, replace the largest speed of ``state`` and the largest
    acceleration of ``forces`` (the run guards compute both in their per-step pass)."""
    return model.timestep_limits(state, forces, d=d, vmax=vmax, amax=amax)


def check_timestep(dt, limits, policy="refuse"):
    """Warn (``policy="warn"``) or raise :class:`TimeStepError` (``"refuse"``) when dt > limit."""
    if policy not in ("refuse", "warn", "ignore"):
        raise ValueError(f"check_timestep: policy must be 'refuse', 'warn' or 'ignore', got {policy!r}")
    if policy == "ignore" or dt <= limits["limit"]:
        return
    names = [k for k in LIMIT_NAMES if k in limits]
    which = min(names, key=lambda k: limits[k])
    msg = (f"dt = {dt:g} exceeds the {which} limit {limits[which]:.4g} (docs/model.md; limits: "
           + ", ".join(f"{k} {limits[k]:.4g}" for k in names) + ")")
    if policy == "refuse":
        raise TimeStepError(msg + "; reduce dt, or pass dt_policy='warn' to run anyway")
    warnings.warn(msg, TimeStepWarning, stacklevel=3)
