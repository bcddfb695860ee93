"""`castor-casadi optimise`: the design optimiser on any chair (IPOPT): argument parsing and printing only.

The options come from the design registry (castor_casadi.design.registry: the objectives and the options
each takes); the library's `design.builder.design` does the work for every chair and objective, and
`design.outputs.write` writes <out>/optimum.toml and, unless --no-report, DESIGN.md with its figures (the
main job) or optimise.png, only when the optimum is verified; otherwise nothing is written, one line says
why (for an unattainable request: the blocks that conflict) and the exit status is 1. With no --chair the
chair is the thesis's (--chair thesis).
"""
from __future__ import annotations

import os
import sys

if "numpy" not in sys.modules:
    # a new `optimise` process: one OpenBLAS thread (as `steady`). numpy and CasADi each start a pool of
    # BLAS threads as they load (about 70 ms of CPU on two cores); IPOPT's sparse solver works on fronts
    # far too small for BLAS threads to pay. An explicit setting is kept.
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from ..design.registry import MAIN_JOB, REGISTRY, objective_help  # noqa: E402 (after the BLAS thread setting)
from . import HELP  # noqa: E402
from .common import add_chair_option, add_design_options, chair_from_args, dumps  # noqa: E402

#: The thesis's recommended design (Section VIII), drawn beside the optimum (codegen/layout.py reads it too).
THESIS_DESIGN = {"phi_x": 0.05, "phi_y": 0.1}
#: `castor-casadi optimise` ends its process without the interpreter's finalisation (cli.end_process):
#: its files are written whole and closed (the figures by matplotlib in this process) before `run` returns
EXIT_WITHOUT_FINALISING = True


def _group_title(objectives: tuple) -> str:
    main = " (the main job)" if objectives == (MAIN_JOB,) else ""
    return "options of --objective " + " and ".join(objectives) + main


def add_parser(sub):
    p = sub.add_parser("optimise", help=HELP["optimise"], description=__doc__.split("\n\n")[0].split(": ", 1)[1])
    add_design_options(p)
    add_chair_option(p)
    p.add_argument("--objective", choices=list(REGISTRY.objectives), default=MAIN_JOB, help=objective_help())
    groups = {}
    for option in REGISTRY.options.values():
        if not option.cli:
            continue
        key = option.objectives
        if key not in groups:
            groups[key] = p.add_argument_group(_group_title(key)) if key else p
        kwargs = {"dest": option.name, "default": None, "help": option.help}
        if option.kind == "flag":
            kwargs["action"] = "store_true"
        else:
            if option.kind == "append":
                kwargs["action"] = "append"
            if option.metavar:
                kwargs["metavar"] = option.metavar
            if option.choices:
                kwargs["choices"] = option.choices
        groups[key].add_argument(option.cli, **kwargs)
    p.add_argument("--json", action="store_true", help="print one JSON object (file notes go to stderr)")
    p.add_argument("--out", default="castor_out/optimise", help="output folder (default castor_out/optimise)")
    p.add_argument("--save", metavar="FILE.toml", help="also write the optimum design here")
    p.add_argument("--no-report", "--no-plot", dest="no_plot", action="store_true",
                   help="skip DESIGN.md, the figures and (unless --pareto-points is given) the Pareto front "
                        "(--no-plot is the same)")
    return p


def options_from_args(args) -> dict:
    """The registry options the command line sets (the library's values)."""
    given = {}
    for option in REGISTRY.options.values():
        value = getattr(args, option.name, None) if option.cli else None
        if value is None or value is False:
            continue
        given[option.name] = option.parse(value) if option.parse else value
    # --no-report is the optimum alone: the main job's fronts and flutter line are the report's (unless asked for)
    if args.no_plot and REGISTRY.options["pareto_points"].takes(args.objective):
        for name, off in (("pareto_points", 0), ("stability_points", 0), ("flutter", False)):
            given.setdefault(name, off)
    return given


def run(args) -> int:
    import time

    from ..design.figure_workers import Workers, default_workers
    from ..io import check_folder
    check_folder(args.out)                         # before the solve, not after it
    # the main job's report draws its figures in worker processes, spawned now: they import matplotlib
    # while the design is solved, and draw while this process computes the report's numbers
    drawing = not args.no_plot and args.objective == MAIN_JOB
    with Workers(default_workers() if drawing else 0) as workers:
        return _run(args, workers, time.perf_counter())


def _run(args, workers, t0) -> int:
    import time
    from ..design import outputs
    from ..design.builder import design
    chair = chair_from_args(args)
    options = options_from_args(args)
    res = design(chair, objective=args.objective, nlp_cache=True, **options)
    note = sys.stderr if args.json else sys.stdout
    files, sensitivity = [], []
    printed = []

    def result():                                  # the result, printed before the report is drawn
        if args.json:
            return
        if res.summary is not None:
            print(res.verdict)
            nlp = sum(res.timings.get(k, 0) for k in ("setup", "build", "nlp", "pareto"))
            print(f"  (NLP {nlp:.2f} s including the Pareto front; "
                  + ", ".join(f"{k} {v:.2f} s" for k, v in res.timings.items()) + ")", flush=True)
        elif res.result is not None:
            _print(res.result)
            sys.stdout.flush()
        printed.append(True)
    if res.success:
        if args.json and res.summary is not None:              # dM_P/dp per scenario (design.tolerance, exact)
            from ..design.tolerance import sensitivities
            t1 = time.perf_counter()
            sensitivity = sensitivities(res.summary)
            res.timings["sensitivity"] = time.perf_counter() - t1
        t1 = time.perf_counter()
        files = outputs.write(res, args.out, report=not args.no_plot, save=args.save, workers=workers,
                              before_report=result)
        if res.summary is not None and not args.no_plot:
            res.timings["report"] = time.perf_counter() - t1
    res.timings["total (in process)"] = time.perf_counter() - t0
    if args.json:
        print(dumps(res.as_json() | {"sensitivity": sensitivity, "files": files}))
    elif not printed:
        result()
    if files:
        print("wrote " + ", ".join(files), file=note)
    if not res.success:
        print(f"castor-casadi optimise: failed: {res.message}", file=sys.stderr)
        return 1
    return 0


def _print(res) -> None:
    """The table of a straight-line problem's result."""
    from ..design.summary import unit_of
    ok = sum(s.success for s in res.starts)
    state = f"IPOPT {res.status}" if res.success else f"FAILED (IPOPT {res.status}, not verified)"
    print(f"optimum of chair {res.chair.name}: {state}, {ok} of {len(res.starts)} starts converged, "
          f"{res.wall_time:.2f} s")
    print("  " + "   ".join(f"{k} = {v:.6f} {unit_of(k)}" for k, v in res.design.items()))
    if res.problem["push"] == "shared" and res.b_P is not None:
        print(f"  b_P = {res.b_P:.6f} m (one push location; bar {res.problem['bar_length']:g} m)")
    elif res.problem["push"] == "fixed":
        print(f"  b_P = {res.chair.body.b_P:.6f} m (fixed)")
    if res.objective is None:
        print("  objective = - (IPOPT stopped at a non-finite point)")
    elif "L_bar" in res.problem["x_names"]:                 # the shortest-bar block's variable
        print(f"  shortest bar L_bar = {res.bar_length:.6f} m")
        print(f"  objective = {res.objective:.8g} m")
    else:
        sq = "-" if res.sum_M_P_sq is None else f"{res.sum_M_P_sq:.6g} N^2 m^2"
        print(f"  objective = {res.objective:.8g} N^2 m^2 (sum of weight M_P^2 + regularisation); "
              f"sum of M_P^2 = {sq}")
    if res.preferred_delta is not None:
        print(f"  preferred static swivel angle = {res.preferred_delta} rad")
    if res.dz_D is not None:
        print(f"  height change of D over a swivel turn = {res.dz_D} m")
    print(f"  {'scenario':<22} {'F_P [N]':>9} {'M_-P [N m]':>11} {'b_P(M_P=0) [m]':>15} {'b_P [m]':>8} "
          f"{'M_P [N m]':>11}   castors: F_t [N], delta [rad]")
    if not res.success:
        print("  (where IPOPT stopped; not a steady state where the constraints are violated)")
    for s in res.scenarios:
        bz = "inf" if s.b_P_zero is None else f"{s.b_P_zero:.6f}"
        castors = "; ".join(f"{c['name']} {c['F_t']:+.4f} {c['delta']:+.4f}" + ("" if c["stable"] else " (unstable)")
                            for c in s.castors)
        print(f"  {s.surface + ', 1/r=' + format(s.curvature, 'g'):<22} {s.F_P:9.4f} {s.M_minus_P:11.6f} {bz:>15} "
              f"{s.b_P:8.4f} {s.M_P:11.3e}   {castors}")
    if res.success and res.verification_error is not None:
        print(f"  M_P re-evaluated by the root solve {res.checks['solver']} agrees to {res.verification_error:.1e} N m")
    print("  active: " + ("; ".join(res.active) if res.active else "none"))
    print("  starts:")
    for o in res.starts:
        init = ", ".join(f"{k}={v:.3g}" for k, v in o.initial.items())
        f = "-" if o.objective is None else f"{o.objective:.8g}"
        check = "" if o.verified is None else ", verified" if o.verified else f", NOT verified: {o.check}"
        print(f"    #{o.index} from ({init}): {o.status}, objective {f}, {o.iterations} iterations{check}")
    if not res.success:
        print(f"  {res.message}")
