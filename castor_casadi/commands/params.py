"""`castor-casadi params`: the parameters, their units and the layout of p; optionally save a TOML."""
from __future__ import annotations

from . import HELP
from .common import add_chair_option, add_design_options, design_of_args


def add_parser(sub):
    p = sub.add_parser("params", help=HELP["params"])
    add_design_options(p)
    add_chair_option(p)
    p.add_argument("--save", metavar="FILE.toml",
                   help="write the design as TOML ('-': print only the TOML, to standard output); with "
                        "--chair, the chair file, which loads back identically")
    return p


def run(args) -> int:
    design = design_of_args(args)                  # thesis Parameters, or the chair of --chair
    if args.save == "-":
        design.save_toml("-")
        return 0
    layout, values = design.p_layout(), design.values()
    width = max(8, *(len(n) for n in layout.names))
    print(design.summary())
    print(f"{'index':>5}  {'name':<{width}} {'value':>14}  {'unit':<7} meaning")
    for i, e in enumerate(layout):                 # names, units and meanings from the layout of p
        print(f"{i:>5}  {e.name:<{width}} {values[e.name]:>14.6g}  {e.unit:<7} {e.doc}")
    if args.save:
        design.save_toml(args.save)
        print(f"wrote {args.save}")
    return 0
