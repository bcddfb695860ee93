"""`castor-casadi explore`: the design explorer, a local page in the browser (docs/explore.md).

It shows the chair from above to scale and each castor in front, side and top view; sliders and number
boxes for every castor's cant, rake and bank (degrees), trails and stem (mm), the push position, the
occupant's mass and centre of mass, the floor and the speed; live plots with their numbers on hover: the
free moment M_P over curvature on both floors beside the reference chair (the same chair with its castors
upright, pushed from behind), the zero-moment push position b_P(1/r), the swivel potential with its
barrier and the hands-off stability over speed; buttons "optimise from here" (the main job from the
current values, off the page, with Cancel), "save chair file" and "write DESIGN.md". Warnings and refused
values are said beside their control. Needs the optional extra: pip install ".[explore]".
"""
from __future__ import annotations

from . import HELP
from .common import add_chair_option, add_design_options, chair_from_args

DEFAULT_PORT = 5006


def add_parser(sub):
    p = sub.add_parser("explore", help=HELP["explore"], description=__doc__.split("\n", 2)[2])
    add_design_options(p)
    add_chair_option(p)
    p.add_argument("--port", type=int, default=DEFAULT_PORT,
                   help=f"the local port of the page, http://127.0.0.1:PORT/ (default {DEFAULT_PORT}; 1-65535)")
    p.add_argument("--no-browser", action="store_true", help="serve the page without opening a browser")
    return p


def run(args) -> int:
    if not 1 <= args.port <= 65535:
        raise ValueError(f"--port {args.port}: allowed 1-65535")
    chair = chair_from_args(args)
    try:
        import panel  # noqa: F401
    except ImportError as exc:
        raise RuntimeError(f"the explorer needs the optional extra: pip install \".[explore]\" ({exc})") from None
    source = args.chair or args.config or "built-in thesis"
    from ..explore.app import serve
    return serve(chair, source, args.port, show=not args.no_browser, surface=args.surface or "hard")
