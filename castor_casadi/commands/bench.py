"""`castor-casadi bench`: the benchmarks of `castor_casadi.benchmarks` (printed figures, never tests)."""
from __future__ import annotations

from ..benchmarks import run_all


def add_parser(sub):
    p = sub.add_parser("bench", help="benchmark generated C vs the CasADi VM vs sympy lambdify; steady "
                                     "root solves vs integrating to steady state; the optimiser")
    p.add_argument("--repeat", type=int, default=None, help="repeats per measurement, median printed "
                                                            "(default 7, --quick 3)")
    p.add_argument("--quick", action="store_true",
                   help="smoke run: fewer repeats, 1,000 mapped states and sweep points, two curvatures")
    p.add_argument("--no-sympy", action="store_true", help="skip the sympy lambdify build (about 10 s)")
    return p


def run(args) -> int:
    run_all(quick=args.quick, repeat=args.repeat, use_sympy=not args.no_sympy)
    return 0
