"""`castor-casadi steady`: exact steady states (uniform circular motion) by root solving."""
from __future__ import annotations

import os
import sys
from pathlib import Path

if "numpy" not in sys.modules:
    # a new `steady` process: one OpenBLAS thread. numpy and CasADi each start a pool of BLAS threads as
    # they load, about 70 ms of CPU on two cores, and a steady point or sweep does no BLAS work (its
    # kernels are compiled C; a sweep's threads are CasADi's own). An explicit setting is kept.
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402 (after the BLAS thread setting)

from ..steady import BRANCHES, SWIVEL_MODELS
from ..steady.checks import flag_counts
from . import HELP
from .common import (add_chair_option, add_design_options, chair_from_args, design_of_args, dumps,
                     parse_assignments, parse_curvatures)

#: the most points one `steady` run solves (a sweep's arrays and its output stay well within memory)
MAX_POINTS = 10 ** 6
#: `castor-casadi steady` ends its process without the interpreter's finalisation (cli.end_process): its
#: outputs are written whole and closed, its threads (a sweep's) joined, before `run` returns
EXIT_WITHOUT_FINALISING = True


def add_parser(sub):
    p = sub.add_parser("steady", help=HELP["steady"])
    add_design_options(p)
    add_chair_option(p)
    g = p.add_mutually_exclusive_group()
    g.add_argument("--r-turn", type=float, help="turn radius in m (positive: right turn)")
    g.add_argument("--curvature", help="curvature 1/r_turn in 1/m: K, K1,K2,... or a range START:STOP:N "
                   f"(at most {MAX_POINTS} points). Default 0 (straight line), unless r_turn is set "
                   "explicitly with --set r_turn=... or in the --config file: then 1/r_turn")
    o = p.add_mutually_exclusive_group()
    o.add_argument("--json", action="store_true", help="one JSON object per point")
    o.add_argument("--csv", metavar="FILE", help="write the points to a CSV file")
    p.add_argument("--branch", choices=BRANCHES, default="stable",
                   help="stable (default; an error where no branch is stable), any (the stable root, else "
                        "the trailing root flagged unstable), trailing or leading")
    p.add_argument("--swivel", choices=SWIVEL_MODELS, default="multibody",
                   help="swivel-moment row of every castor: multibody (default) or the thesis's Eq. 23")
    p.add_argument("--threads", type=int, default=None,
                   help="cores for a sweep (default: all this process may use)")
    p.add_argument("--tyres", choices=TYRES, default="chair",
                   help="chair: the chair's own castor tyres and mounts (the built-ins': rigid, no slip; "
                        "default); realistic: solid castor tyres that slip and sprung stem mounts, pneumatic: "
                        "the same with pneumatic tyres (castor_casadi.stability.tyres, docs/stability.md), on "
                        "castors with the chair's own masses, or realistic ones (0.5 kg fork, 0.3 kg wheel) "
                        "where all are massless (a tyre that slips needs them); each castor's slip angle alpha "
                        "and mount slide y_D are then reported. --set of C_alpha, sigma_r, k_lat, c_lat "
                        "overrides the tyres' numbers")
    return p


#: --tyres: the kind of castor_casadi.stability.tyres each choice gives (None: the chair's own)
TYRES = {"chair": None, "realistic": "solid", "pneumatic": "pneumatic"}


def design_of(args):
    """The design of the options (commands.common.design_of_args), its castors given the tyres and mounts
    of --tyres, and masses where they have none (before the --set of their compliances, which override
    them)."""
    kind = TYRES[args.tyres]
    if kind is None:
        return design_of_args(args)
    from ..stability.masses import own_or_realistic_masses
    from ..stability.tyres import with_realistic_tyres
    return chair_from_args(args, then=lambda chair: with_realistic_tyres(own_or_realistic_masses(chair), kind))


def _r_turn_given(args) -> bool:
    """Whether the user set r_turn: in --set or in the --config or --chair file (the design's own turn)."""
    if "r_turn" in parse_assignments(args.set):
        return True
    path = args.config or (args.chair if args.chair and args.chair.endswith(".toml") else None)
    if path:
        from ..limits import read_toml
        data = read_toml(Path(path))
        return "r_turn" in data or any(isinstance(v, dict) and "r_turn" in v for v in data.values())
    return False


def _curvatures(args, kappa_given: float) -> np.ndarray:
    if args.r_turn is not None:
        if args.r_turn == 0 or not np.isfinite(args.r_turn):
            raise ValueError(f"--r-turn = {args.r_turn} m: allowed non-zero finite values "
                             "(use --curvature 0 for a straight line)")
        return np.array([1.0 / args.r_turn])
    if args.curvature is not None:
        return parse_curvatures(args.curvature, max_points=MAX_POINTS)
    return np.array([kappa_given if _r_turn_given(args) else 0.0])


def _summary(flags) -> None:
    """One stderr line for a sweep's flagged points (after the output: the last thing the user sees)."""
    counts = flag_counts(flags)
    if counts:
        print(f"castor-casadi steady: warning: {np.count_nonzero(flags)} of {flags.size} points flagged ("
              + ", ".join(f"{k}: {v}" for k, v in counts.items()) + "); see the JSON key warnings or the "
              "CSV column flags", file=sys.stderr)


def run(args) -> int:
    from .. import steady
    from ..steady.table import CHUNK_ROWS, json_template, presentation
    t = steady.target(design_of(args))                      # the library routes the chair
    kappa = _curvatures(args, t.kappa)
    options = dict(branch=args.branch, swivel=args.swivel)
    if kappa.size == 1 and not args.csv:
        s = steady.solve(t, float(kappa[0]), **options)
        for line in s.warnings:
            print(f"castor-casadi steady: warning: kappa = {kappa[0]:g} 1/m: {line}", file=sys.stderr)
        if args.json:
            print(dumps(s.as_json()))
        else:
            for line in presentation(t).lines(kappa, [s.as_json()]):
                print(line)
        return 0
    out = steady.sweep(t, kappa=kappa, threads=args.threads, progress=True, **options)
    if args.csv:
        from ..output import write_csv           # the writers (and their imports) only for a file
        if write_csv(args.csv, *presentation(t).csv(out, args.branch, args.swivel)) != "-":
            print(f"wrote {args.csv}")
    else:
        from ..compiled import formatter
        from ..provenance import info
        if args.json:                            # JSON lines and the table: a chunk of rows at a time
            template = json_template(out, info())
            template.check_finite(lambda f, row: "refusing to print a non-finite number as JSON")
            head, tail = [], []
        else:
            view = presentation(t)
            template, head, tail = view.row_template(out), view.header(), [view.footer()]
        sys.stdout.write("".join(line + "\n" for line in head))
        formatter.write(sys.stdout, template, kappa.size, CHUNK_ROWS)
        sys.stdout.write("".join(line + "\n" for line in tail))
    if kappa.size > 1:
        _summary(out["flags"])
    return 0
