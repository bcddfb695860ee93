"""DESIGN.md: the design report a wheelchair designer reads (docs/design_report.md explains each part).

`write_design_report(summary, out_dir)` writes, all or nothing (`io.staged_folder`): ``DESIGN.md``, the
figures under ``figures/`` (`design.figures`) and ``design.toml`` (the design: a thesis-shaped chair as a
design file, loadable by ``--config`` and ``--chair``, any other chair as a chair file, loadable by
``--chair``; design/outputs.py).

Every number in DESIGN.md's tables is re-evaluated here by the exact root solve (`steady.solve`,
through `reevaluate`), not copied from the optimiser: the scenarios' M_P, F_P and zero-moment push position and
the turning effort; the tolerances are exact derivatives at those root solves (`design.tolerance`). The
report states the largest difference between the summary's (the optimiser's) numbers and the root solve;
`REEVALUATION_TOL` is the most it may be, else the report is refused.
"""
from __future__ import annotations

import math
import time
from pathlib import Path

from .. import provenance
from ..io import staged_folder, write_text
from ..output import write_toml
from ..parameters import SURFACES
from . import figures, tolerance
from .blocks.clearance import FLAG_TOL, WHEEL_CLEARANCE, wheel_clearance
from .chairs import castor_parameters
from .summary import DesignSummary, evaluate_scenarios, turning_effort

#: Largest difference (N m, N, m; absolute) allowed between the summary's numbers and the root solve.
REEVALUATION_TOL = 1e-8
#: Significant digits of the re-evaluated numbers in the tables (so that they can be checked to 1e-8).
DIGITS = 12
THESIS_CITATION = ('M. Leeuwis, "The Dynamics of Non-Upright Castor Wheels and Their Application for Pushing '
                   'Wheelchairs from the Side", MSc thesis, Delft University of Technology (TU Delft), 2022')
PAPER_CITATION = ('M. Leeuwis, J. Sesink, L. Bennett, E. Schippers, M. Vassen, K. Poggensee, H. Vallery, "A slanted '
                  'castor wheel enables pushing manual wheelchairs from the side to improve social interaction", '
                  'PLoS ONE 19(9): e0307759, 2024, DOI '
                  '[10.1371/journal.pone.0307759](https://doi.org/10.1371/journal.pone.0307759)')


class ReportError(RuntimeError):
    """The summary's numbers disagree with the root solve by more than REEVALUATION_TOL."""


def _num(x) -> str:
    """A re-evaluated number in a table (DIGITS significant digits; '-' for None)."""
    if x is None:
        return "-"
    x = float(x)
    return f"{0.0 if x == 0 else x:.{DIGITS}g}"


def reevaluate(summary: DesignSummary) -> dict:
    """The scenarios and turning efforts by the root solve, and the largest difference from the summary
    (``max_difference``, in N m / N / m / -). Turning-effort keys must be surface names."""
    scen = evaluate_scenarios(summary.chair, summary.scenarios, summary.swivel)
    diff = 0.0
    for mine, theirs in zip(scen, summary.scenarios):
        for key in ("M_P", "F_P", "b_P_zero"):
            a, b = mine[key], theirs.get(key)
            if (a is None) != (b is None):
                raise ReportError(f"scenario {tolerance.scenario_label(theirs)}: {key} is {b!r} in the summary "
                                  f"but {a!r} by the root solve")
            if a is not None:
                diff = max(diff, abs(a - b))
    effort = {}
    for key, value in summary.turning_effort.items():
        if key not in SURFACES:
            raise ReportError(f"turning_effort key {key!r}: allowed the surface names {', '.join(SURFACES)} "
                              "(the report re-evaluates each over the curvature band)")
        effort[key] = turning_effort(summary.chair, summary.reference_chair, key, summary.curvature_band,
                                     swivel=summary.swivel)
        diff = max(diff, abs(effort[key] - value))
    if not diff <= REEVALUATION_TOL:
        raise ReportError(f"the summary's numbers differ from the root solve by up to {diff:.3e} "
                          f"> {REEVALUATION_TOL:.0e}: the design report is not written")
    return {"scenarios": scen, "turning_effort": effort, "max_difference": diff}


def _table(header, rows) -> list[str]:
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    out += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return out


def _glance(summary: DesignSummary, ev: dict) -> str:
    """One sentence from the re-evaluated numbers: straight line at nominal load, push position, effort."""
    from .free import wheel_b
    P_f = summary.load
    straight = [s for s in ev["scenarios"] if s["curvature"] == 0 and s["P_f"] == P_f]
    worst = max((abs(s["M_P"]) for s in straight), default=math.nan)
    effort = ", ".join(f"{v:.3g}x on {k}" for k, v in ev["turning_effort"].items())
    return (f"Pushed at b_P = {summary.b_P:.4g} m (b_r1 = {wheel_b(summary.chair):g} m), the straight line needs "
            f"|M_P| <= {worst:.3g} N m at P_f = {P_f:.4g} on {len(straight)} straight-line scenario(s); "
            f"turning effort {effort} the reference chair's (RMS of M_P over 1/r_turn in "
            f"[{summary.curvature_band[0]:g}, {summary.curvature_band[1]:g}] 1/m).")


def _geometry_section(summary: DesignSummary) -> list[str]:
    """Every modified castor's built dimensions at the straight-line running orientation (from the
    kinematics)."""
    mm = lambda x: f"{1000 * x:.1f}"                                  # noqa: E731
    L = ["## Geometry", "", "At the straight-line running orientation (hard floor), from the model's kinematics:", ""]
    many = len(summary.chair.castors) > 1
    for c in summary.modified:
        g = figures.castor_geometry(summary.chair, swivel=summary.swivel, castor=c)
        gap = wheel_clearance(castor_parameters(summary.chair, c))
        if many:
            L += [f"Castor {c}:", ""]
        L += _table(["quantity", "value"], [
            ("swivel angle delta", f"{g['delta']:+.4f} rad"),
            ("mechanical trail (swivel axis on the floor to contact point, along the rolling direction)",
             f"{mm(g['mechanical_trail'])} mm"),
            ("lateral mechanical trail (the same, sideways, positive to the right)", f"{mm(g['lateral_trail'])} mm"),
            ("height of the connection D above the floor", f"{mm(g['height_D'])} mm"),
            ("top of the wheel relative to D (positive: above D)", f"{mm(g['wheel_top_above_D'])} mm"),
            ("least gap between the wheel's top and D's level over a swivel turn", f"{mm(gap['least'])} mm")])
        if gap["least"] < WHEEL_CLEARANCE - FLAG_TOL:
            L += ["", f"**Check the clearance**{' of castor ' + c if many else ''}: over a swivel turn the wheel's "
                  f"top comes to {mm(gap['least'])} mm below the connection D (negative: above it; at delta = "
                  f"{gap['delta_least']:.3f} rad), less than the optimiser's default {mm(WHEEL_CLEARANCE)} mm, so "
                  "the wheel may hit the frame at D when it swivels."]
        L += [""]
    return L


def design_file(summary: DesignSummary) -> str:
    """The design as TOML: a thesis-shaped chair as a design file (--config and --chair read it), any other
    chair as a chair file (--chair)."""
    from .outputs import chair_text
    return chair_text(summary.chair, summary.modified)


def render(summary: DesignSummary, ev: dict, sens: list, table: list, mc: dict, figure_paths: dict,
           timings: dict, folder: Path, drawings: list = ()) -> str:
    """The text of DESIGN.md (figure paths relative to ``folder``; ``timings``: stage -> (wall, CPU or None))."""
    from . import report_answer as ra
    a = summary.answer
    L = ["# Design report", ""]
    L += ["## Verdict", ""] + [x for line in (summary.verdict or "(no verdict given)").splitlines() for x in (line, "")]
    L += [_glance(summary, ev), "", ra.NAMES, ""]
    L += ["## Scenarios (re-evaluated by the root solve)", "",
          f"Every number in the tables below is the exact root solve (`steady.solve`) of the design, printed to "
          f"{DIGITS} significant digits; the largest difference from the optimiser's numbers is "
          f"{ev['max_difference']:.2e} (N m, N, m; at most {REEVALUATION_TOL:.0e} is accepted). "
          "M_P is the free moment at the chosen push position, b_P zero the push position that needs none "
          "(Eq. 22).", ""]
    L += _table(["surface", "1/r_turn [1/m]", "P_f [-]", "v_wc [m/s]", "M_P [N m]", "F_P [N]", "b_P zero [m]"],
                [(s["surface"], _num(s["curvature"]), _num(s["P_f"]), _num(s["v_wc"]), _num(s["M_P"]),
                  _num(s["F_P"]), _num(s["b_P_zero"])) for s in ev["scenarios"]])
    L += ["", "Turning effort (RMS of M_P over the curvature band / the reference chair's RMS; the reference is "
          "the same chair with every modified castor upright, phi_x = phi_y = sigma = L_ey = 0, pushed from behind "
          "at b_P = 0):", ""]
    L += _table(["floor", "turning effort [-]"], [(k, _num(v)) for k, v in ev["turning_effort"].items()])
    L += [""] + ra.stability(a, summary.chair.use.v_wc) + ra.floors(a) + ra.flutter(a)
    L += ["## Active bounds", ""]
    if summary.active:
        L += ["Decision variables on a bound, with the objective's gain per unit of relaxing the bound (the "
              "NLP's multiplier) and why the bound is a physical limit:", ""]
        L += _table(["variable", "bound", "value", "multiplier", "reason"],
                    [(a["name"], a["bound"], _num(a["value"]),
                      "-" if a.get("multiplier") is None else f"{a['multiplier']:.3g}", a["reason"])
                     for a in summary.active])
    else:
        L += ["No decision variable is on a bound."]
    L += ["", f"Decision variables: {', '.join(summary.free)}.", ""]
    L += ra.bounds(a)
    L += _geometry_section(summary)
    L += ra.build_sheet(summary, drawings, folder) if a else []
    L += ["## Figures", ""]
    for stem, path in figure_paths.items():
        rel = path.relative_to(folder).as_posix()
        L += [f"### {figures.caption(stem)}", "", f"![{figures.caption(stem)}]({rel})", ""]
    L += ["## Tolerances", "",
          "Exact derivatives of M_P (implicit function theorem on the steady-state equations, CasADi) times "
          f"the tolerance a workshop holds ({tolerance.text('phi_x', tolerance.of(summary))} on angles, "
          f"{tolerance.text('L_ex', tolerance.of(summary))} on lengths): the change of M_P in N m at "
          f"each scenario; the worst one is named. The last column is the tolerance that keeps that parameter's "
          f"change of M_P within ±{tolerance.TARGET_DM_P:g} N m at every scenario (alone, linear).", ""]
    L += [f"- {row['sentence']}" for row in table]
    L += [""]
    L += _table(["parameter", "tolerance", *[f"S{i + 1}" for i in range(len(sens))], "worst [N m]",
                 f"needed for ±{tolerance.TARGET_DM_P:g} N m"],
                [(f"{r['words']} ({r['name']})", r["tolerance_text"], *[f"{x:.6g}" for x in r["dM_P"]],
                  f"{r['worst']:.6g}", r["needed_text"] or "any") for r in table])
    L += ["", "Scenarios: " + "; ".join(f"S{i + 1} = {s['scenario']}" for i, s in enumerate(sens)) + ".", ""]
    L += ["Sensitivities dM_P/dp (N m per rad or per m):", ""]
    names = list(sens[0]["dM_P"]) if sens else []
    L += _table(["scenario", *names], [(f"S{i + 1}", *[f"{s['dM_P'][n]:.6g}" for n in names])
                                      for i, s in enumerate(sens)])
    dist = ("uniform within the tolerances" if mc["distribution"] == "uniform"
            else "normal with the tolerance as 2 sigma")
    L += ["", "## Monte-Carlo check of the tolerances", "",
          f"{mc['n']} samples (seed {mc['seed']}) of manufacturing error of {', '.join(mc['parameters'])}, "
          f"{dist}, each solved exactly (one compiled sweep per scenario). The linear estimate holds when the "
          f"spread of M_P agrees within {100 * tolerance.AGREEMENT:.0f} %: "
          f"**{'it holds' if mc['holds'] else 'it does NOT hold'}** (largest relative difference "
          f"{100 * mc['max_rel_error']:.2f} %).", ""]
    L += _table(["scenario", "std linear [N m]", "std MC [N m]", "95 % range linear [N m]", "95 % range MC [N m]",
                 "worst case linear [N m]", "max MC [N m]", "difference [%]"],
                [(f"S{i + 1}", f"{r['std_linear']:.4g}", f"{r['std_mc']:.4g}", f"{r['range95_linear']:.4g}",
                  f"{r['range95_mc']:.4g}", f"{r['worst_case_linear']:.4g}", f"{r['max_abs_mc']:.4g}",
                  f"{100 * r['rel_error']:.2f}") for i, r in enumerate(mc["scenarios"])])
    L += [""] + ra.tolerance_verdict(a) + ra.occupant(a) + ra.leaves_out(a)
    text = design_file(summary)
    load = "--config design.toml" if summary.chair.thesis_shape_problem() == "" else "--chair design.toml"
    L += ["", "## The design as TOML", "", f"Also written as `design.toml` (`castor-casadi ... {load}`).",
          "", "```toml", text.rstrip(), "```", ""]
    L += ["## Timings", "", "Wall time and CPU time of this process in s, on a machine that may be shared with "
          "other work (then the wall time exceeds the CPU time):", ""]
    L += _table(["stage", "wall [s]", "CPU [s]"], [(k, f"{w:.3f}", "-" if c is None else f"{c:.3f}")
                                                  for k, (w, c) in timings.items()])
    L += ["", "## References", "", f"- {THESIS_CITATION}.", f"- {PAPER_CITATION}.", "",
          "## Provenance", ""]
    L += [f"- {line}" for line in provenance.lines(relative_to=folder)]
    return "\n".join(L) + "\n"


def write_design_report(summary: DesignSummary, out_dir, fmt: str = "png", n_mc: int = 10_000,
                        seed: int = 20240909, distribution: str = "uniform", workers=None) -> list[Path]:
    """DESIGN.md, figures/ and design.toml into ``out_dir``, whole or not at all; returns their paths (in
    ``out_dir``). Raises ReportError when the summary disagrees with the root solve. With ``workers``
    (`castor_casadi.design.figure_workers.Workers`) the figures and drawings are drawn there, while this process
    computes the report's numbers."""
    t = {}
    clock = (time.perf_counter(), time.process_time())

    def lap(name):                      # (wall, CPU of this process) of a stage
        nonlocal clock
        now = (time.perf_counter(), time.process_time())
        t[name] = (now[0] - clock[0], now[1] - clock[1])
        clock = now

    out = Path(out_dir)
    with staged_folder(out) as stage:
        drawn = []
        if summary.answer:                # the drawings first: the longest jobs (workers draw in this order)
            from .drawing import write_drawings
            drawn = write_drawings(summary, stage / "drawings", workers=workers)
        paths = figures.write_figures(summary, stage / "figures", fmt=fmt, workers=workers)
        if workers is None:
            lap("figures and drawings")
        ev = reevaluate(summary)
        lap("re-evaluation (root solves)")
        sens = tolerance.sensitivities(summary)
        table = tolerance.tolerance_table(summary, sens)
        lap("sensitivities")
        mc = tolerance.monte_carlo(summary, n=n_mc, seed=seed, distribution=distribution, sens=sens)
        lap(f"Monte Carlo ({n_mc} x {len(summary.scenarios)} steady states)")
        write_toml(stage / "design.toml", design_file(summary))
        if workers is not None:
            workers.wait()
            lap("waiting for the figures and drawings (drawn by worker processes meanwhile)")
        timings = {f"{k} (before the report)": (v, None) for k, v in summary.timings.items()} | t
        text = render(summary, ev, sens, table, mc, paths, timings, stage, drawn)
        write_text(stage / "DESIGN.md", text)
    return [out / "DESIGN.md", out / "design.toml"] + [out / p.relative_to(stage) for p in paths.values()] + [
        out / p.relative_to(stage) for p in drawn]
