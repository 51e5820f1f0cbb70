"""The resolution study of a flow case (``sdpd resolution CASE --refine 1 2 4``): the case rerun
at finer spacings, its time-averaged velocity profile compared with the analytic one."""
from __future__ import annotations

import numpy as np

from ..analysis.resolution import resolution_study
from .build import build_simulation
from .flows import _profile_result, _slab_exact, exact_velocity, profile_logger, scaled_case
from .schema import CaseError

__all__ = ["resolution_case_study"]


def resolution_case_study(case, factors, say=print):
    """Run the case at spacings Delta/factor (coarse to fine) and compare the time-averaged
    velocity profile with the analytic one (relative L2 of the slab means against the slab
    averages of the exact profile); returns :func:`sdpd.analysis.resolution.resolution_study`'s report
    plus ``cases`` (the scaled cases) and ``profiles``."""
    if exact_velocity(case, np.zeros(1), 1.0) is None:
        raise CaseError("resolution: the case has no analytic velocity profile (it needs [walls] or "
                        "[flow] body_force / shear_rate)")
    if case["profile"]["bins"] == 0:
        raise CaseError("profile.bins: the resolution study needs a velocity profile; set profile.bins > 0")
    factors = [float(f) for f in factors]
    d0 = case["system"]["spacing"]
    cases, profiles, refs = {}, {}, {}

    def run(spacing):
        f = d0 / spacing
        c = scaled_case(case, f)
        sim = build_simulation(c)
        prof = profile_logger(c, sim)
        sim.loggers.append(prof)
        say(f"  Delta = {spacing:.6g}: {sim.state.N} particles, dt = {c['integrator']['dt']:.4g}, "
            f"{c['integrator']['steps']} steps ...")
        sim.run(c["integrator"]["steps"])
        if prof.n_samples < 2:
            raise CaseError("profile: fewer than 2 profile samples; increase integrator.steps or "
                            "lower profile.period")
        res = _profile_result(c, prof)
        refs[spacing] = _slab_exact(c, prof, sim.state.box.L[1], res)
        cases[spacing], profiles[spacing] = c, res
        return res["vx"]

    spacings = [d0 / f for f in factors]
    rep = resolution_study(run, spacings, reference=lambda h: refs[h])
    rep["factors"] = factors
    rep["profiles"] = profiles
    return rep
