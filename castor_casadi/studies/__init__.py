"""The thesis's studies: Table III simulations 1-7, Figures 7-12 and a generated report; the four-wheeled
chair study (four_wheel*.py).

`run_study(name, out)` computes, writes CSV files (every plotted series), PNG figures (SVG on request) and
``REPORT.md`` with the headline numbers beside the thesis's. Every number in the report is computed in
the run; only the thesis's values (comparison column) are constants.

The package: `protocol` (Table III, designs, grids, the computed blocks, headline numbers), `figures`
(the figure builders and the background `FigureQueue`), `report` (CSV files and REPORT.md); this module
runs a study and has the command-line helpers. The names of all four are importable from here.
"""
from __future__ import annotations

import argparse
import json
import math
import time
from pathlib import Path

import numpy as np

from .. import provenance
from ..io import staged_folder, write_text
from ..parameters import Parameters, surface as surface_of, surface_names
from ..progress import Progress
from ..steady.thesis import solve_steady
# what run_study needs, and the public names of the three modules (importable from castor_casadi.studies)
from .figures import (F_P_TERMS, FIGURES, M_TERMS, QUANTITY, TEXT_SYMBOL, FigureQueue,
                      b_P_with_gaps, default_workers, figure7, figure8, figure_sim7, figure_terms, render_figure)
from .protocol import (ANGLES, ANGLES_COARSE, B_P_LIMIT, CANTS, DEFAULT_OUT, DELTA_DOT_TOL, EXACT_KEYS,
                       FIGURE_CANT, METHOD_TEXT, OUT_KEYS, STRAIGHT_R_TURN, STUDY_NAMES,
                       SYMBOL, TABLE_III, THESIS, UNIT, Block, Study, StudyResult, _timed, _Work,
                       appendix_d, compute_study, design, headline, line_values, multibody_kappas,
                       settle_multibody, sim3_design, small_angle_points, smallest_straight_cant,
                       straight_push_location, unit_of, x_grid)
from .report import (FIG7_KEYS, FIG7_METHODS, _figure_caption, write_block_csv, write_points_csv,
                     write_report)


# --- the run ------------------------------------------------------------------------------------------


def _settle_check(res: StudyResult, simulator, tol=1e-8) -> dict:
    """Re-run the worst point of sim. 1 (largest abs(exact − settled) in F_P, hard floor) to rest."""
    pts = res.points["hard"]
    i = np.unravel_index(int(np.argmax(np.abs(pts["F_P_exact"] - pts["F_P_multibody"]))), pts["kappa"].shape)
    P = pts["designs"][i[0] * pts["kappa"].shape[1] + i[1]]
    f = simulator.run(P, t_end=10.0, dt_out=0.05, delta_dot_tol=tol).final
    s = solve_steady(P)
    return {"tol": tol, "F_P": abs(f["F_P"] - s.F_P), "M_minus_P": abs(f["M_minus_P"] - s.M_minus_P),
            "reached": bool(f["reached_steady"])}


def _figure_jobs(results: dict, multibody: bool, coarse: bool) -> list:
    """(builder, args, name, caption) of the figures of a run: those of the steady states, or Fig. 7.
    The coarse grid leaves out the supplements (Fig. 7 on carpet, Fig. 8 at phi_x = 0)."""
    if not multibody:
        jobs = _fig8_jobs(results, coarse)
        for res in results.values():
            jobs += _study_figure_jobs(res)
        return jobs
    jobs = []
    for res in results.values():
        for s in res.points:
            if coarse and s != "hard":
                continue
            jobs.append(("figure7", (res, s), f"fig7_{res.study.name}_{s}", _figure_caption("fig7") + (
                "" if s == "hard" else " Supplement: the thesis shows the hard floor only.")))
    return jobs


def _fig8_jobs(results: dict, coarse: bool) -> list:
    """Fig. 8 (and its phi_x = 0 supplement): it needs every study with a panel."""
    jobs = []
    fig8 = {n: r for n, r in results.items() if r.study.fig8_panel}
    if fig8:
        jobs.append(("figure8", (fig8, FIGURE_CANT), "fig8_F_t", _figure_caption("fig8", cant=FIGURE_CANT)))
        if any(r.study.cants for r in fig8.values()) and not coarse:
            jobs.append(("figure8", (fig8, 0.0), "fig8_F_t_phi_x_0", _figure_caption("fig8", cant=0.0)))
    return jobs


def _study_figure_jobs(res: StudyResult) -> list:
    """The steady-state figures of one study alone (its terms figure, sim. 7's figure)."""
    jobs = []
    if res.study.terms_figure:
        number = res.study.terms_figure.split()[-1]
        jobs.append(("figure_terms", (res,), f"fig{number}_{res.study.name}", _figure_caption("terms", res)))
    if res.study.name == "sim7":
        jobs.append(("figure_sim7", (res,), "figS_sim7", _figure_caption("sim7")))
    return jobs


def run_study(name: str = "all", out=DEFAULT_OUT, coarse: bool = False, base: Parameters | None = None,
              progress: bool = False, workers: int = 1, figures: bool = True, formats=("png",),
              chair=None) -> dict:
    """Run one study of Table III (``"sim1"`` ... ``"sim7"``), ``"all"`` (Table III) or ``"four_wheel"`` (the
    four-wheeled chair with one modified castor, castor_casadi.studies.four_wheel; ``base`` does not apply):
    CSV files, figures (``formats``, of figures.FORMATS; default PNG) and REPORT.md in ``out``. ``base``
    replaces Table II (the surfaces of Table I are applied on top).
    The figures of the steady states are drawn in ``workers`` background processes while the multibody
    runs go on (0: everything in this process); ``figures=False`` writes none (numbers only).
    The files are written into a staging folder and moved into ``out`` at the end (an interrupted or
    failed run leaves ``out`` as it was; castor_casadi.io.staged_folder).
    ``chair`` (study four_wheel only): the chair instead of the built-in four_wheel (a Chair in shares
    mode with a modified castor f1; studies.four_wheel.check_chair).
    Returns {"report", "figures", "csv", "headline", "timings"}."""
    if name not in STUDY_NAMES:
        raise ValueError(f"study {name!r} is unknown; allowed: {', '.join(STUDY_NAMES)}")
    if chair is not None and name != "four_wheel":
        raise ValueError(f"--chair {getattr(chair, 'name', chair)}: study {name} is the thesis chair's (Table "
                         "II); allowed: --chair with study four_wheel only")
    if chair is not None:
        from .four_wheel import check_chair
        check_chair(chair)
    base = Parameters.table_ii() if base is None else base
    out = Path(out)
    with staged_folder(out) as stage:
        if name == "four_wheel":
            from .four_wheel_report import run_four_wheel
            r = run_four_wheel(stage, coarse, progress, workers, figures, formats, chair)
        else:
            r = _run_study(name, stage, coarse, base, progress, workers, figures, formats)
    moved = lambda p: out / Path(p).relative_to(stage)
    return r | {"report": moved(r["report"]), "figures": [moved(p) for p in r["figures"]],
                "csv": [moved(p) for p in r["csv"]]}


def _run_study(name, out: Path, coarse, base, progress, workers, figures, formats=("png",)) -> dict:
    """`run_study` writing into ``out`` directly."""
    studies = [TABLE_III[n] for n in (list(TABLE_III) if name == "all" else [name])]
    t_start = time.perf_counter()
    compiled_before = _compiled_files()
    timings, results, csvs = {}, {}, []
    n_mb = sum(len(line_values(s, coarse)) * multibody_kappas(coarse).size * len(surface_names())
               for s in studies if s.multibody)
    # a background process pays off while the multibody runs go on, or when there are several
    workers = workers if figures and (n_mb or workers > 1) else 0
    kinds = " + ".join(f.upper() for f in formats)
    fig_phase = f"figures ({kinds})" if workers == 0 else \
        f"figures ({kinds}) in {workers} background process(es), first job to last file, overlapping"
    with Progress(f"study {name}", enabled=progress) as bar:
        work = _Work(bar, n_mb + 4 * len(studies) + 12)
        with FigureQueue(out, workers, work, formats) as queue:
            def submit(jobs):
                if not figures:
                    return
                with _timed(timings if workers == 0 else {}, fig_phase):
                    for job in jobs:
                        queue.submit(*job)

            t_figures = time.perf_counter()
            for st in studies:                      # each study's own figures as soon as it is computed
                results[st.name] = compute_study(st, base, coarse, work, timings)
                submit(_study_figure_jobs(results[st.name]))
            submit(_fig8_jobs(results, coarse))
            if n_mb:
                from ..simulation import Simulator
                simulator = Simulator()
                for res in results.values():
                    if res.study.multibody:
                        settle_multibody(res, simulator, work, timings)
            with _timed(timings, "headline numbers (root solves, Appendix D)"):
                h = headline(results, base, coarse)
            if "sim1" in results and not coarse:
                with _timed(timings, "multibody (settled by the protocol)"):
                    h["settle_check"] = _settle_check(results["sim1"], simulator)
            work.step(1, "headline numbers")
            with _timed(timings, "CSV files"):
                for res in results.values():
                    d = out / "csv" / res.study.name
                    for (method, s, c), b in res.blocks.items():
                        tag = "" if c is None else f"_phi_x_{c:g}"
                        csvs.append(write_block_csv(d / f"{method}_{s}{tag}.csv", b, base))
                    for s in res.points:
                        csvs.append(write_points_csv(d / f"fig7_points_{s}.csv", res, s))
            submit(_figure_jobs(results, multibody=True, coarse=coarse))
            sections = []
            if name == "all":       # the free chair's stability of the designs (docs/stability.md), computed
                with _timed(timings, "free chair's stability (castor_casadi.stability"     # while the figure
                            + (")" if coarse else ", the optimiser run)")):              # workers draw
                    from .stability_report import report_lines
                    sections = report_lines(optimise=not coarse)   # coarse: the documented optimum
            drawn = queue.wait()
            if workers:
                timings[fig_phase] = time.perf_counter() - t_figures
        timings["total (wall)"] = time.perf_counter() - t_start
        compiled = len(_compiled_files() - compiled_before)
        report = write_report(out / "REPORT.md", name, h, base, timings, drawn, csvs, results, coarse, compiled,
                              sections)
        write_text(out / "headline.json",
                   json.dumps(_jsonable(h | {"provenance": provenance.info()}), indent=1) + "\n")
        work.step(1, "report")
    return {"report": report, "figures": [out / "figures" / f"{n}.png" for n, _ in drawn], "csv": csvs,
            "headline": h, "timings": timings}


def _compiled_files() -> set:
    from ..compiled.backend import cache_dir
    d = cache_dir()
    return set(d.glob("*.so")) if d.is_dir() else set()


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, (bool, str)) or x is None:
        return x
    if isinstance(x, (np.integer, int)):
        return int(x)
    x = float(x)
    return x if math.isfinite(x) else None


def summary_lines(r: dict) -> list:
    """A few lines for the terminal: where the report is and the headline numbers."""
    if r["headline"].get("chair") is not None:              # the four-wheeled chair study
        from .four_wheel_report import summary_lines as four_wheel_lines
        return four_wheel_lines(r)
    h, lines = r["headline"], [f"wrote {r['report']} ({len(r['figures'])} figures, {len(r['csv'])} CSV files) "
                                f"in {r['timings']['total (wall)']:.1f} s"]
    for s in h.get("sim1", {}):
        e = h["sim1"][s]
        lines.append(f"sim 1, {surface_of(s).description}: max abs(small-angle - multibody) M'_-P "
                     f"{e['small_angle-multibody:M_minus_P']['value']:.3f} N m, F_P "
                     f"{e['small_angle-multibody:F_P']['value']:.3f} N (thesis {THESIS['sa_mb_M']} N m, "
                     f"{THESIS['sa_mb_F']} N)")
    c = h["cant"]["multibody"]
    lines.append(f"smallest cant for a straight push on both floors: phi_x = {c['phi_x']:.4f} rad, bar "
                 f"{c['b_P_hard']:.3f} m (thesis {THESIS['cant']} rad, {THESIS['bar']} m)")
    return lines


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """--out, --coarse, --workers, --svg, --no-plot, --chair (shared by `castor-casadi study` and the scripts
    in studies/)."""
    parser.add_argument("--out", default=str(DEFAULT_OUT),
                        help="output folder (default castor_out/study in the current directory)")
    parser.add_argument("--coarse", action="store_true", help="reduced grids (a quick check)")
    parser.add_argument("--workers", type=int, default=default_workers(),
                        help="background processes that draw the figures (default: 2, or 1 on a single "
                             f"core; here {default_workers()}; 0: none)")
    parser.add_argument("--svg", action="store_true", help="also write every figure as SVG (default PNG only)")
    parser.add_argument("--no-plot", action="store_true",
                        help="no figures (the numbers, CSV files, REPORT.md and headline.json only)")
    parser.add_argument("--chair", metavar="NAME|FILE.toml",
                        help="study four_wheel only: the chair (a built-in or a chair file, docs/chairs.md; "
                             "default four_wheel), in shares mode with the modified castor named f1")


def run_from_args(name: str, args) -> int:
    if args.workers < 0:
        raise ValueError(f"--workers = {args.workers}: allowed 0 or more")
    chair = None
    if getattr(args, "chair", None):
        if name != "four_wheel":
            raise ValueError(f"--chair {args.chair}: study {name} is the thesis chair's (Table II); allowed: "
                             "--chair with study four_wheel only")
        from ..chair import load_chair
        chair = load_chair(args.chair)
    r = run_study(name, out=args.out, coarse=args.coarse, progress=True, workers=args.workers,
                  figures=not args.no_plot, formats=("png", "svg") if args.svg else ("png",), chair=chair)
    print("\n".join(summary_lines(r)))
    return 0


def main(name: str, argv=None) -> int:
    """Entry point of the scripts in studies/ (``--out DIR``, ``--coarse``, ``--workers N``,
    ``--traceback``), with the command line's handling of errors and Ctrl-C (castor_casadi.cli.guarded)."""
    import sys

    from ..cli import guarded
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = argparse.ArgumentParser(description=f"Table III study {name} (castor_casadi.studies)")
    add_arguments(parser)
    parser.add_argument("--traceback", action="store_true", help="show the full traceback of an error")
    args = parser.parse_args(argv)
    return guarded(f"studies/{name}.py", lambda: run_from_args(name, args), args.traceback)
