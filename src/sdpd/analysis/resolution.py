"""Resolution studies (review Sec. 8, Eq. (19)): rerun a case at several spacings Delta with
rc/Delta fixed and report how an output converges.

Review Eq. (19): ||f - <f>_{Delta, rc}|| = O((rc/R)^n) + O((Delta/rc)^m).  At fixed rc/Delta the
second term is constant and the error falls as Delta^n (n = 2 for a normalised symmetric
kernel).  With errors e_k against a reference at spacings Delta_k, the observed order is

    p_k = log(e_k / e_{k+1}) / log(Delta_k / Delta_{k+1});

without a reference, three spacings with a fixed ratio r give (Richardson)

    p = log(|f_1 - f_2| / |f_2 - f_3|) / log r,    f_extrapolated = f_3 + (f_3 - f_2)/(r^p - 1).

    study = resolution_study(run, spacings=[1/30, 1/60], reference=exact)
    # run(spacing) -> the output (a number or an array on a fixed grid); exact likewise

Outputs may be arrays (a profile on a common grid): errors are relative L2 norms.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["observed_orders", "richardson", "resolution_study", "relative_l2"]


def relative_l2(a, b) -> float:
    """||a - b|| / ||b|| (absolute |a - b| when b = 0)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    nb = float(np.sqrt(np.mean(b * b)))
    d = float(np.sqrt(np.mean((a - b) ** 2)))
    return d / nb if nb > 0 else d


def observed_orders(spacings, errors):
    """p_k = log(e_k/e_{k+1}) / log(Delta_k/Delta_{k+1}) for successive resolutions."""
    h, e = np.asarray(spacings, float), np.asarray(errors, float)
    if h.shape != e.shape or h.size < 2:
        raise ValueError("observed_orders: need >= 2 spacings and as many errors")
    if np.any(h <= 0) or np.any(e <= 0):
        raise ValueError("observed_orders: spacings and errors must be positive")
    return np.log(e[:-1] / e[1:]) / np.log(h[:-1] / h[1:])


def richardson(values, ratio: float):
    """(order, extrapolated value) from three outputs at spacings Delta, Delta/r, Delta/r^2."""
    f1, f2, f3 = (np.asarray(v, float) for v in values)
    d12, d23 = relative_l2(f1, f2) * max(float(np.sqrt(np.mean(f2 * f2))), 1e-300), \
        relative_l2(f2, f3) * max(float(np.sqrt(np.mean(f3 * f3))), 1e-300)
    if d23 <= 0 or d12 <= 0:
        raise ValueError("richardson: the outputs do not change with resolution")
    p = math.log(d12 / d23) / math.log(float(ratio))
    return p, f3 + (f3 - f2) / (float(ratio) ** p - 1.0)


def resolution_study(run, spacings, reference=None) -> dict:
    """Run ``run(spacing)`` at each spacing (coarse to fine) and report convergence.

    ``reference``: the exact output (or a callable of the spacing returning it, e.g. an
    analytic profile sampled where that run sampled).  Returns a dict with ``spacings``,
    ``outputs``, and ``errors`` + ``orders`` (with a reference) or ``order`` +
    ``extrapolated`` (Richardson, three or more spacings with a constant ratio).
    """
    h = [float(s) for s in spacings]
    if len(h) < 2 or any(s <= 0 for s in h) or any(b >= a for a, b in zip(h, h[1:])):
        raise ValueError("resolution_study: give >= 2 positive spacings, coarse to fine")
    outs = [run(s) for s in h]
    rep = {"spacings": h, "outputs": outs}
    if reference is not None:
        refs = [reference(s) if callable(reference) else reference for s in h]
        errs = [relative_l2(o, r) for o, r in zip(outs, refs)]
        rep["errors"] = errs
        rep["orders"] = observed_orders(h, errs).tolist()
    elif len(h) >= 3:
        r = h[-3] / h[-2]
        if not math.isclose(h[-2] / h[-1], r, rel_tol=1e-6):
            raise ValueError("resolution_study: Richardson needs a constant spacing ratio")
        rep["order"], rep["extrapolated"] = richardson(outs[-3:], r)
    return rep


def format_study(rep) -> str:
    """A small text table of a study."""
    lines = ["spacing        error          order"]
    errs = rep.get("errors")
    ords = [math.nan] + list(rep.get("orders", []))
    for k, s in enumerate(rep["spacings"]):
        e = errs[k] if errs else math.nan
        lines.append(f"{s:<14.6g} {e:<14.6g} {ords[k] if k < len(ords) else math.nan:.3g}")
    if "order" in rep:
        lines.append(f"Richardson order {rep['order']:.3g}")
    return "\n".join(lines)
