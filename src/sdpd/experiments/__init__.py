"""The review's DPD-versus-SDPD arguments as runnable experiments (review Secs. 3, 4, 9).

Each experiment is a module with ``run(quick=False, out=None, say=print) -> dict``: it prints a
table, saves a PNG plot (matplotlib, Agg backend) and a JSON file of its numbers in ``out``
(default: the current directory), and returns the numbers.  From the command line::

    sdpd experiment resolution [--quick] [--out DIR]
    sdpd experiment fluctuations [--quick] [--out DIR]
    sdpd experiment cost [--quick] [--out DIR]
    sdpd experiment pairing [--quick] [--out DIR]

* ``resolution``   the same fluid at Delta, Delta/sqrt 2, Delta/2: SDPD's viscosity stays at the
                   input eta; DPD's, with its parameters held, changes (review Sec. 3, Eq. (7)).
* ``fluctuations`` <v^2> against the particle volume: k_B T/(rho0 V) for SDPD (review Eq. (8)),
                   the review's water example in SI units (Sec. 4; docs/model.md).
* ``cost``         per-pair and per-particle cost of SDPD and DPD on this machine, against Table 1
                   ("less than 2x per pair") and Sec. 9 ("~6x per particle in 3D").
* ``pairing``      the paired fraction and g(r) of the SDPD liquid for every kernel, 2D and 3D,
                   four supports, two starts (docs/io.md, "Pairing"; about an hour, --quick a
                   minute).
"""
from __future__ import annotations

import importlib

EXPERIMENTS = {
    "resolution": "SDPD viscosity independent of resolution, DPD's not (review Sec. 3, Eq. 7)",
    "fluctuations": "<v^2> ~ k_B T/(rho0 V) for SDPD, water example in SI units (review Eq. 8, Sec. 4)",
    "cost": "per-pair and per-particle cost of SDPD vs DPD (review Sec. 9, Table 1)",
    "pairing": "which kernels and supports let the SDPD liquid pair (docs/io.md, \"Pairing\")",
}

__all__ = ["EXPERIMENTS", "get_experiment", "run_experiment"]


def get_experiment(name: str):
    if name not in EXPERIMENTS:
        raise ValueError(f"unknown experiment {name!r}; choose one of {sorted(EXPERIMENTS)}")
    return importlib.import_module(f"{__name__}.{name}")


def run_experiment(name: str, quick: bool = False, out=None, say=print) -> dict:
    return get_experiment(name).run(quick=quick, out=out, say=say)
