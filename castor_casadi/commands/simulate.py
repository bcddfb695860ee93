"""`castor-casadi simulate`: integrate the multibody model (Section IV-D) of any chair (--chair) until steady
state or --t-end; the CSV has a column per entry of the chair's q, q_dot, lambda and reactions (per
castor: ``delta_f2``, ``lambda_normal_f2``, ``F_t_f2``; a chair with one castor has the thesis's columns)."""
from __future__ import annotations

import math
from pathlib import Path

from . import HELP
from .common import add_chair_option, add_design_options, design_of_args

#: most output rows (t_end / dt_out) of one run: about 0.3 GB of CSV
MAX_ROWS = 1_000_000


def add_parser(sub):
    p = sub.add_parser("simulate", help=HELP["simulate"])
    add_design_options(p)
    add_chair_option(p)
    p.add_argument("--t-end", type=float, default=5.0, help="end time in s (default 5)")
    p.add_argument("--dt-out", type=float, default=0.01,
                   help=f"output interval in s (default 0.01; at most {MAX_ROWS:.0e} rows, t_end/dt_out)")
    p.add_argument("--delta-dot-tol", type=float, default=0.01,
                   help="stop when |delta_dot| is below this (rad/s; Section V-A: 0.01)")
    p.add_argument("--settle-tol", type=float, default=None,
                   help="load mode springs: the chair has settled when the rates of its heave, pitch, roll and "
                        "the wheels' sliders are below this (m/s, rad/s; default 1e-4: loads within about 1 N)")
    p.add_argument("--no-stop", action="store_true", help="run to --t-end even after steady state")
    p.add_argument("--caregiver", choices=["constraint", "free"], default="constraint",
                   help="uniform motion (Eqs. 43-44) or applied F_P, M_P (--set F_P=..., M_P=...)")
    p.add_argument("--rolling", choices=["exact", "thesis"], default="exact",
                   help="castor no-slip condition: material point (exact) or Eq. 40 as printed")
    p.add_argument("--out", default="castor_out/simulate", help="output folder (default castor_out/simulate)")
    p.add_argument("--no-plot", action="store_true", help="write the CSV only (no figure: no matplotlib)")
    return p


def check_times(t_end: float, dt_out: float, delta_dot_tol: float, settle_tol: float = 1.0) -> None:
    """--t-end, --dt-out, --delta-dot-tol, --settle-tol: finite and positive, dt_out <= t_end, at most
    MAX_ROWS rows."""
    for option, value, unit in (("--t-end", t_end, "s"), ("--dt-out", dt_out, "s"),
                                ("--delta-dot-tol", delta_dot_tol, "rad/s"), ("--settle-tol", settle_tol, "m/s")):
        if not (math.isfinite(value) and value > 0):
            raise ValueError(f"{option} = {value!r} {unit}: allowed a finite number > 0")
    if dt_out > t_end:
        raise ValueError(f"--dt-out = {dt_out!r} s: allowed (0, t_end] = (0, {t_end!r}] s")
    if t_end / dt_out > MAX_ROWS:
        raise ValueError(f"--t-end / --dt-out = {t_end!r} s / {dt_out!r} s = {t_end / dt_out:.3g} output rows: "
                         f"allowed at most {MAX_ROWS:.0e} (use --dt-out >= {t_end / MAX_ROWS:.3g} s)")


def run(args) -> int:
    from ..simulation import SETTLE_TOL
    settle_tol = SETTLE_TOL if args.settle_tol is None else args.settle_tol
    check_times(args.t_end, args.dt_out, args.delta_dot_tol, settle_tol)
    design = design_of_args(args)
    from ..io import check_folder, staged_folder
    from ..output import save_figure, write_csv
    check_folder(args.out)
    from ..simulation import simulate
    res = simulate(design, caregiver=args.caregiver, rolling=args.rolling, t_end=args.t_end,
                   dt_out=args.dt_out, delta_dot_tol=args.delta_dot_tol, stop_at_steady=not args.no_stop,
                   record_energy=True, progress=True, settle_tol=settle_tol)
    out = Path(args.out)
    head, data = res.columns()
    comments = [f"castor_casadi simulate, caregiver={args.caregiver}, rolling={args.rolling}", *design.describe()]
    fig = None if args.no_plot else _plot(res)
    with staged_folder(out) as stage:               # both files or neither (Ctrl-C, a full disk)
        write_csv(stage / "simulation.csv", head, data, comments)
        if fig is not None:
            save_figure(fig, stage / "simulation.png", dpi=120)
    csv, png = out / "simulation.csv", out / "simulation.png"
    f = res.final
    swivel = max(abs(c["delta_dot"]) for c in f["castors"])
    state = "steady state reached" if f["reached_steady"] else "end time reached (not steady)"
    print(f"{state} at t = {f['t']:.3f} s (|delta_dot| = {swivel:.3e} rad/s"
          + ("" if len(f["castors"]) == 1 else ", the largest of the castors'") + ")")
    if len(f["castors"]) == 1:
        print(f"delta = {f['delta']:.6f} rad   z_D = {f['z_D']:.6f} m")
        print(f"F_t = {f['F_t']:.6f} N   F_P = {f['F_P']:.6f} N   M'_P = {f['M_prime_P']:.6f} N m"
              f"   (M'_-P = {f['M_minus_P']:.6f} N m)")
    else:
        for c in f["castors"]:
            print(f"castor {c['name']}: delta = {c['delta']:.6f} rad   z_D = {c['z_D']:.6f} m   "
                  f"F_t = {c['F_t']:.6f} N   F_n = {c['F_n']:.6f} N")
        print(f"F_P = {f['F_P']:.6f} N   M'_P = {f['M_prime_P']:.6f} N m   (M'_-P = {f['M_minus_P']:.6f} N m)")
    b_P = getattr(design, "body", design).b_P             # M_P at the push position (Eq. 20): a chair or Parameters
    print(f"M_P = {f['M_prime_P'] + b_P * f['F_P']:.6f} N m at the push position b_P = {b_P:.6f} m "
          "(M_P = M'_P + b_P F_P, Eq. 20)")
    if "wheels" in f:
        print("fixed wheels: " + "   ".join(f"{w['name']}: F_n = {w['F_n']:.6f} N" for w in f["wheels"]))
    print(f"max constraint violation {res.max_violation:.2e}, {res.projections} re-projections")
    print(f"wrote {csv}" + ("" if fig is None else f" and {png}"))
    return 0


def _plot(res):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(2, 2, figsize=(9, 6), sharex=True, constrained_layout=True)
    one = len(res.castors) == 1
    series = [([(c, res.castor(c, "delta")) for c in res.castors], "swivel angle $\\delta$ [rad]"),
              ([(c, res.castor(c, "F_t")) for c in res.castors], "$F_t$ [N]"),
              ([("", res.column("reactions", "F_P"))], "$F_P$ [N]"),
              ([("", res.column("reactions", "M_prime_P"))], "$M'_P$ [N m]")]
    styles = ("k-", "b--", "r-.", "g:")
    for ax, (lines, label) in zip(axes.flat, series):
        for (name, y), style in zip(lines, styles * len(lines)):
            ax.plot(res.t, y, "k-" if one or not name else style, label=None if one or not name else name)
        if not one and len(lines) > 1:
            ax.legend(title="castor", fontsize="small")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("time t [s]")
    title = f"Multibody simulation ({res.caregiver} caregiver)"
    fig.suptitle(title if res.chair == "thesis" else f"{title}, chair {res.chair}")
    return fig
