"""`castor-casadi steady`: exact steady states (uniform circular motion) by root solving."""
from __future__ import annotations

import numpy as np

from ..output import write_csv
from ..steady_state import BRANCHES, SWIVEL_MODELS, solve_steady, sweep
from .common import add_design_options, design_from_args, dumps, parse_curvatures

JSON_KEYS = ("delta", "z_D", "F_t", "F_l", "F_n", "F_P", "M_prime_P", "M_minus_P", "b_P", "M_P",
             "F_rear_lateral", "branch", "residual")
UNITS = dict(delta="rad", z_D="m", F_t="N", F_l="N", F_n="N", F_P="N", M_prime_P="N m", M_minus_P="N m",
             b_P="m", M_P="N m", F_rear_lateral="N")


def add_parser(sub):
    p = sub.add_parser("steady", help="exact steady state(s) by root solving (no small-angle approximation)")
    add_design_options(p)
    g = p.add_mutually_exclusive_group()
    g.add_argument("--r-turn", type=float, help="turn radius in m (positive: right turn)")
    g.add_argument("--curvature", help="curvature 1/r_turn in 1/m: K, K1,K2,... or a range START:STOP:N")
    o = p.add_mutually_exclusive_group()
    o.add_argument("--json", action="store_true", help="one JSON object per point")
    o.add_argument("--csv", metavar="FILE", help="write the points to a CSV file")
    p.add_argument("--branch", choices=BRANCHES, default="stable", help="kinematic branch (default stable)")
    p.add_argument("--swivel", choices=SWIVEL_MODELS, default="multibody",
                   help="swivel-moment model: multibody (default) or the thesis's Eq. 23")
    return p


def run(args) -> int:
    params = design_from_args(args)
    if args.r_turn is not None:
        if args.r_turn == 0 or not np.isfinite(args.r_turn):
            raise ValueError(f"--r-turn = {args.r_turn} m: allowed non-zero finite values "
                             "(use --curvature 0 for a straight line)")
        kappa = np.array([1.0 / args.r_turn])
    elif args.curvature is not None:
        kappa = parse_curvatures(args.curvature)
    else:
        kappa = np.array([params.kappa])
    if kappa.size == 1:
        points = [solve_steady(params, float(kappa[0]), branch=args.branch, swivel=args.swivel).as_json()]
    else:
        out = sweep(params, kappa=kappa, branch=args.branch, swivel=args.swivel, progress=True)
        points = [{k: (None if k == "b_P" and not np.isfinite(out[k][i]) else
                       (str(out[k][i]) if k == "branch" else float(out[k][i]))) for k in JSON_KEYS}
                  for i in range(kappa.size)]
    if args.json:
        for point in points:
            print(dumps(point))
    elif args.csv:
        keys = [k for k in JSON_KEYS if k not in ("branch", "b_P")]
        head = ["kappa [1/m]"] + [f"{k} [{UNITS.get(k, '-')}]" for k in keys] + ["trailing [-]"]
        data = [[k] + [p[key] for key in keys] + [p["branch"] == "trailing"] for k, p in zip(kappa, points)]
        comments = [f"castor_casadi steady, branch={args.branch}, swivel={args.swivel}",
                    "b_P = M_minus_P / F_P (Eq. 22) is left out: it is infinite where F_P = 0"]
        comments += [f"{k} = {v!r}" for k, v in params.as_dict().items()]
        print(f"wrote {write_csv(args.csv, head, data, comments)}")
    else:
        print(f"{'kappa':>8} {'delta':>10} {'F_t':>10} {'F_P':>10} {'M_prime_P':>10} {'b_P':>9} "
              f"{'M_P':>9}  branch")
        for k, p in zip(kappa, points):
            b_P = "inf" if p["b_P"] is None else f"{p['b_P']:9.4f}"
            print(f"{k:8.4f} {p['delta']:10.6f} {p['F_t']:10.4f} {p['F_P']:10.4f} {p['M_prime_P']:10.4f} "
                  f"{b_P:>9} {p['M_P']:9.4f}  {p['branch']}")
        print("units: kappa 1/m, delta rad, forces N, moments N m, b_P m (docs/conventions.md)")
    return 0
