"""``sdpd plot OUTDIR``: PNG plots of a run's thermo quantities and profiles."""
from __future__ import annotations

import os

from .common import UserError


def add_parser(sub):
    pl = sub.add_parser("plot", help="PNG plots of a run's thermo quantities and profiles",
                        description="Write PNG plots into OUTDIR: thermo.png (the thermo.csv "
                                    "quantities over time) and one PNG per profile*.csv (columns "
                                    "position, value[, error]).")
    pl.add_argument("outdir", metavar="OUTDIR", help="an output folder of `sdpd run`")


def command(args):
    from ..io.plots import plot_outdir
    if not os.path.isdir(args.outdir):
        raise UserError(f"{args.outdir}: no such output folder")
    written = plot_outdir(args.outdir)
    if not written:
        raise UserError(f"{args.outdir}: nothing to plot (no thermo.csv or profile*.csv)")
    for path in written:
        print(path)
    return 0
