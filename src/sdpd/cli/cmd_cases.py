"""``sdpd cases [NAME]``: list the built-in cases, or print one as TOML."""
from __future__ import annotations

import sys

from ..config.cases import CASES, DEFAULT_CASE, case_summary, case_text
from .common import UserError


def add_parser(sub):
    c = sub.add_parser("cases", help="list the built-in cases, or print one as TOML",
                       description="Without NAME: list the built-in cases. With NAME: print that case "
                                   "as TOML (redirect it to a file to start your own case).")
    c.add_argument("name", nargs="?", metavar="NAME", help="a built-in case")


def command(args):
    if args.name is None:
        print("built-in cases (sdpd cases NAME prints one; sdpd run NAME runs it):")
        width = max(len(n) for n in CASES) + len(" (default)")
        for name in CASES:
            label = name + (" (default)" if name == DEFAULT_CASE else "")
            print(f"  {label:<{width}}  {case_summary(name)}")
        return 0
    try:
        sys.stdout.write(case_text(args.name))
    except KeyError as exc:
        raise UserError(exc.args[0]) from None
    return 0
