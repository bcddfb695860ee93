"""`castor-casadi static`: the preferred static castor orientation (Eq. 11, exact) and the start-up barrier,
per castor of any chair (--chair)."""
from __future__ import annotations

import math

from . import HELP
from .common import add_chair_option, add_design_options, design_of_args, dumps


def add_parser(sub):
    p = sub.add_parser("static", help=HELP["static"])
    add_design_options(p)
    add_chair_option(p)
    p.add_argument("--curvature", type=float, default=0.0,
                   help="running orientation = steady state at this curvature (1/m, default 0)")
    p.add_argument("--json", action="store_true",
                   help="one JSON object (with --chair: the list castors, one object per castor)")
    return p


def run(args) -> int:
    from ..static import statics
    res = statics(design_of_args(args), args.curvature)
    if args.json:
        print(dumps(res.as_json()))
        return 0
    if len(res.castors) == 1:
        _print_castor(res.castors[0], args.curvature)
        return 0
    print(f"chair {res.design.name}: {len(res.castors)} castors (each on its own constant-force slider: statically "
          "independent)")
    for s in res.castors:
        print(f"castor {s.castor}:")
        _print_castor(s, args.curvature, indent="  ")
        if s.flat:
            print("  flat potential (upright swivel axis): every orientation is at rest, no barrier")
    return 0


def _print_castor(s, curvature, indent=""):
    print(f"{indent}preferred orientation: delta = {s.delta_pref:.6f} rad ({math.degrees(s.delta_pref):.2f} "
          f"deg), l = ({s.l_pref[0]:.4f}, {s.l_pref[1]:.4f}) in B (b1 forward, b2 right)")
    print(f"{indent}running orientation at kappa = {curvature:g} 1/m: delta = {s.delta_run:.6f} rad")
    print(f"{indent}start-up barrier (energy to swing the castor to running): {s.barrier:.6f} J")
    print(f"{indent}height change of D over a full swivel turn: {100 * s.height_change:.4f} cm")
