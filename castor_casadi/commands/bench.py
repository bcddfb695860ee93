"""`castor-casadi bench`: the benchmarks of `castor_casadi.bench.suite` (printed figures, never tests)."""
from __future__ import annotations

import contextlib
import io

from . import HELP


def add_parser(sub):
    p = sub.add_parser("bench", help=HELP["bench"])
    p.add_argument("--repeat", type=int, default=None, help="repeats per measurement, median printed "
                                                            "(default 7, --quick 3)")
    p.add_argument("--quick", action="store_true",
                   help="smoke run: fewer repeats, 1,000 states and sweep points, two curvatures, "
                        "`study sim7 --coarse` instead of `study all`, no scaling runs")
    p.add_argument("--no-peers", action="store_true",
                   help="skip the peers (sympy lambdify, symengine, PyDy: their builds take seconds)")
    p.add_argument("--no-processes", action="store_true", help="skip the whole-process timings")
    p.add_argument("--json", action="store_true",
                   help="print one JSON object: every figure, its ratio and goal, and the machine")
    return p


def run(args) -> int:
    from ..bench.suite import run_all, summary
    if args.json:
        import json
        with contextlib.redirect_stdout(io.StringIO()):
            figures = run_all(quick=args.quick, repeat=args.repeat, peers=not args.no_peers,
                              processes=not args.no_processes)
        from .. import provenance
        print(json.dumps(summary(figures) | {"provenance": provenance.info()}, indent=1, allow_nan=False))
    else:
        run_all(quick=args.quick, repeat=args.repeat, peers=not args.no_peers, processes=not args.no_processes)
    return 0
