"""The four-wheeled chair study, files and run: CSV files (headers with units from the layouts), REPORT.md
(its section: the headline table and the notes, every number from the run) and `run_four_wheel`."""
from __future__ import annotations

import json
import time
from pathlib import Path

import numpy as np

from .. import provenance
from ..chair.components import Body, field_meta, number_fields
from ..io import write_text
from ..output import write_csv
from ..parameters import Parameters, surface as surface_of, surface_names
from ..progress import Progress
from ..chair import builtin
from .four_wheel import (CHAIRS, MODIFIED, SPRING_CHAIR, MOMENT_TOL, RC_HEADLINE, SHARE_RANGE, TURNS, FourWheelResult,
                         compared_chairs, compute, describe, headline, share_columns, straight_cant,
                         with_castor_share)
from .protocol import _timed, _Work, unit_of

THESIS_CITE = ('M. Leeuwis, "The Dynamics of Non-Upright Castor Wheels and Their Application for Pushing '
               'Wheelchairs from the Side", MSc thesis, Delft University of Technology (TU Delft), 2022')
PAPER_CITE = ('M. Leeuwis, J. Sesink, L. Bennett, E. Schippers, M. Vassen, K. Poggensee, H. Vallery, "A slanted '
              'castor wheel enables pushing manual wheelchairs from the side to improve social interaction", '
              'PLoS ONE 19(9): e0307759, 2024, DOI 10.1371/journal.pone.0307759')
CSV_DIR = Path("csv") / "four_wheel"
BODY_FIELDS = tuple(f.name for f in number_fields(Body))


# --- CSV ----------------------------------------------------------------------------------------------


def column_unit(name: str, chair) -> str:
    """Unit of a column: the chair's p layout (NAME.PARAM, chair-level parameters), else the steady-state
    layouts and the thesis's p (castor_casadi.layout, parameters) by the quantity's own name."""
    if not isinstance(chair, Parameters):
        layout = chair.p_layout()
        if name in layout:
            return layout.unit(name)
        if name in BODY_FIELDS:
            return field_meta(Body, name)["unit"]
    return unit_of(name.split(".")[-1])


def _write(path, chair, columns, comments) -> Path:
    """``columns``: (name, quantity whose unit it has, array) triples."""
    head = [f"{n} [{column_unit(q, chair)}]" for n, q, _ in columns]
    fixed = _fixed(chair, {n for n, _, _ in columns})
    return write_csv(path, head, np.column_stack([np.asarray(a, float).ravel() for *_, a in columns]),
                     list(comments) + fixed)


def _fixed(chair, varied) -> list:
    if isinstance(chair, Parameters):
        values, unit = chair.as_dict(), lambda n: unit_of(n)
    else:
        values, unit = chair.values(), chair.p_layout().unit
    varied = set(varied) | {"kappa", "r_turn"}
    return ["fixed parameters (SI units):"] + [f"  {n} = {v!r} {unit(n)}" for n, v in values.items()
                                               if n not in varied]


def _castor_columns(r, castors) -> list:
    return [(f"{c}.{k}", k, r[f"{c}.{k}"]) for c in castors
            for k in ("delta", "F_t", "F_l", "F_n")]


def write_csvs(out: Path, res: FourWheelResult) -> list:
    chairs, csvs = compared_chairs(res.chair), []
    d = out / CSV_DIR
    for (key, s), r in res.cants.items():
        ch, name = chairs[key].on(s), "phi_x" if isinstance(chairs[key], Parameters) else f"{MODIFIED}.phi_x"
        castors = [c.name for c in ch.castors] if not isinstance(ch, Parameters) else [MODIFIED]
        cols = [("kappa", "kappa", r["kappa"]), ("b_P", "b_P", r["b_P_push"]), (name, "phi_x", r["phi_x"]),
                ("M_P", "M_P", r["M_P"]), ("F_P", "F_P", r["F_P"]), ("M_prime_P", "M_prime_P", r["M_prime_P"])]
        cols += _castor_columns(r, castors) + [("stable", "stable", r["stable"])]
        csvs.append(_write(d / f"cants_{key}_{s}.csv", ch, cols, [
            f"zero-moment cant: {CHAIRS[key]}; surface: {surface_of(s).text}",
            f"{name}: the cant of castor {MODIFIED} at which M_P (the free moment at the push position b_P of the "
            "row) is zero; b_P = 0 rows: M'_P = 0; M_P: the verified residual (|M_P| <= "
            f"{MOMENT_TOL:g} N m); kappa > 0: right turn"]))
        c = res.curves[(key, s)]
        cols = [("kappa", "kappa", c["kappa"]), (name, "phi_x", c["phi_x"]), ("M_P", "M_P", c["M_P"]),
                ("M_prime_P", "M_prime_P", c["M_prime_P"]), ("F_P", "F_P", c["F_P"])] + _castor_columns(c, castors)
        csvs.append(_write(d / f"moment_{key}_{s}.csv", ch, cols, [
            f"free moment against the cant: {CHAIRS[key]}; surface: {surface_of(s).text}",
            "exact steady state (castor_casadi.steady, every castor trailing)"]))
    for (key, s), r in res.shares.items():
        if key == "four_wheel":
            ch = res.chair.on(s)
            split = [with_castor_share(res.chair, MODIFIED, v) for v in r["share"]]
            cols = [(n, n, v) for n, v in share_columns(res.chair, MODIFIED, r["share"]).items()]
            cols += [("a_G", "a_G", [x.a_G for x in split]), ("b_G", "b_G", [x.b_G for x in split])]
            what = ("the modified castor f1's share swept, every other wheel keeping its ratio of the rest; "
                    "a_G, b_G: the centre of mass the shares put (Eq. 8 generalised)")
        else:
            ch = chairs["thesis"].on(s)
            cols, what = [("P_f", "P_f", r["share"])], "the thesis three-wheeler with the same castor, P_f swept"
        cols += [("phi_x" if key != "four_wheel" else f"{MODIFIED}.phi_x", "phi_x", r["phi_x"]),
                 ("M_P", "M_P", r["M_P"]), ("F_P", "F_P", r["F_P"]),
                 (f"{MODIFIED}.F_t", "F_t", r[f"{MODIFIED}.F_t"])]
        csvs.append(_write(d / f"shares_{key}_{s}.csv", ch, cols, [
            f"zero-moment cant (M_P = 0 at b_P, straight line) against the load share: {what}; surface: "
            f"{surface_of(s).text}"]))
    spring = builtin(SPRING_CHAIR)
    for s, r in res.springs.items():
        cols = [(f"{MODIFIED}.dz", f"{MODIFIED}.dz", r["dz"]), (f"{MODIFIED}.phi_x", "phi_x", r["phi_x"]),
                ("M_P", "M_P", r["M_P"]), ("F_P", "F_P", r["F_P"]), ("load_share", "P_f", r["share"])]
        cols += _castor_columns(r, [c.name for c in spring.castors])
        csvs.append(_write(d / f"springs_{s}.csv", spring.on(s), cols, [
            f"springs mode, chair {SPRING_CHAIR}: zero-moment cant (M_P = 0 at b_P, straight line) of castor "
            f"{MODIFIED} against its preload dz; load_share = {MODIFIED}.F_n / (m_wc g) at the root; surface: "
            f"{surface_of(s).text}"]))
    for s, t in res.tyre.items():
        ch = res.chair.on(s)
        cols = [(f"{MODIFIED}.r_c", f"{MODIFIED}.r_c", t["r_c"]), (f"{MODIFIED}.phi_x", "phi_x", t["phi_x"]),
                ("M_P", "M_P", t["M_P"]), ("F_t_at_cant", "F_t", t["F_t_root"]),
                ("F_t_default", "F_t", t["F_t"]), ("F_P_default", "F_P", t["F_P"]),
                ("M_P_default", "M_P", t["M_P_default"])]
        csvs.append(_write(d / f"tyre_{s}.csv", ch, cols, [
            f"tyre width of castor {MODIFIED}: zero-moment cant (M_P = 0 at b_P, straight line) and F_t there; "
            f"*_default: at the chair's own cant {res.chair.component(MODIFIED).phi_x:g} rad; surface: "
            f"{surface_of(s).text}"]))
        c = res.tyre_curvature[s]
        cols = [("kappa", "kappa", c["kappa"]), ("F_t_flat", "F_t", c["F_t_0"]), ("F_t_wide", "F_t", c["F_t_wide"])]
        csvs.append(_write(d / f"tyre_curvature_{s}.csv", ch, cols, [
            f"F_t of castor {MODIFIED} over the curvature: flat disc (r_c = 0) and r_c = {RC_HEADLINE:g} m (a "
            f"{2000 * RC_HEADLINE:g} mm wide tyre) at the chair's own cant; surface: {surface_of(s).text}"]))
    return csvs


# --- REPORT.md ----------------------------------------------------------------------------------------


def _rows(h: dict) -> list:
    """(quantity, four-wheeled, thesis P_f = 1/3, thesis same load, note) rows, all numbers from ``h``."""
    rows, c = [], h["cants"]
    paths = [("straight", "straight line")] + [
        (f"turn_{'right' if k > 0 else 'left'}", f"r_turn = {abs(1 / k):g} m {'right' if k > 0 else 'left'} turn")
        for k in TURNS]
    for moment, what in (("M_P", f"M_P = 0 at b_P = {h['b_P']:g} m"), ("M_prime_P", "M'_P = 0 (b_P = 0)")):
        for path, text in paths:
            for s in surface_names():
                vals = [c[k][s][path][moment] for k in CHAIRS]
                rows.append((f"cant φx for {what}, {text}, {surface_of(s).description}",
                             *[f"{v['phi_x'] + 0.0:+.4f} rad (F_t {v['F_t'] + 0.0:.2f} N)" for v in vals],
                             "A" if moment == "M_P" else "B"))
    for s in surface_names():
        t = h["tyre"][s]
        rows.append((f"F_t of the modified castor with a {2000 * RC_HEADLINE:g} mm wide tyre (r_c = "
                     f"{1000 * RC_HEADLINE:g} mm) vs flat disc, φx = {h['phi_x_default']:g} rad, straight line, "
                     f"{surface_of(s).description}",
                     f"{t['F_t_wide']:.3f} N vs {t['F_t_flat']:.3f} N: {t['dF_t']:+.4f} N ({t['dF_t_pct']:+.2f} %)",
                     "—", "—", "C"))
    for s in surface_names():
        sh = h["shares"]["four_wheel"][s]
        sl = h["shares"]["thesis_same_load"][s]
        rows.append((f"zero-moment cant (M_P, straight) at the modified castor's share {sh['share'][0]:g} → "
                     f"{sh['share'][-1]:g}, {surface_of(s).description}",
                     f"{sh['phi_x'][0]:.4f} → {sh['phi_x'][-1]:.4f} rad", "—",
                     f"{sl['phi_x'][0]:.4f} → {sl['phi_x'][-1]:.4f} rad", "D"))
    for s in surface_names():
        sp = h["springs"][s]
        rows.append((f"springs mode, chair {h['springs']['chair']}: zero-moment cant (M_P, straight) at f1's "
                     f"preload dz {1000 * sp['dz'][0]:g} → {1000 * sp['dz'][-1]:g} mm, {surface_of(s).description}",
                     f"{sp['phi_x'][0]:.4f} → {sp['phi_x'][-1]:.4f} rad (f1's load at the root "
                     f"{sp['share'][0]:.3f} → {sp['share'][-1]:.3f} of m_wc g)", "—", "—", "E"))
    return rows


def _notes(h: dict) -> dict:
    c = h["cants"]
    fw_h, th_h, sl_h = (straight_cant(h, k, "hard") for k in CHAIRS)
    fw_c = straight_cant(h, "four_wheel", "carpet")
    F = {k: c[k]["hard"]["straight"]["M_P"]["F_t"] for k in CHAIRS}
    P = {k: c[k]["hard"]["straight"]["M_P"]["F_P"] for k in CHAIRS}
    t = h["tyre"]
    sh = h["shares"]["four_wheel"]
    prod = {s: np.asarray(sh[s]["phi_x_times_share"]) for s in surface_names()}
    sp_h = h["springs"]["hard"]
    sp_prod = [p * x for p, x in zip(sp_h["phi_x"], sp_h["share"])]
    inverse = all(np.ptp(v) <= 0.2 * abs(np.mean(v)) for v in prod.values())   # cant about ∝ 1/share
    notes = {"A": (
        f"Root solve on the modified castor's cant of M_P = M'_P + b_P F_P (Eq. 20) at the configured push "
        f"position b_P = {h['b_P']:g} m, each evaluation the exact steady state (castor_casadi.steady, "
        f"multibody physics, every castor trailing), verified: the largest |M_P| left at any root of the run is "
        f"{h['max_residual_M_P']:.1e} N m (required ≤ {MOMENT_TOL:g} N m). In a straight line on the hard floor "
        f"chair {h['chair']} needs φx = {fw_h:.4f} rad against the three-wheeler's {th_h:.4f} rad "
        f"(same rake φy = {h['phi_y']:g} rad, bank σ = {h['sigma']:g} rad, P_f = 1/3), with F_t = "
        f"{F['four_wheel']:.3f} N against {F['thesis']:.3f} N at the root"
        + (": the moment to balance is the same (the ordinary castor carries no lateral force in a straight "
           "line and the two castors' rolling resistances cancel about the centre line)"
           if abs(F["four_wheel"] - F["thesis"]) <= 0.01 * abs(F["thesis"]) else "")
        + f", and the modified castor carries {h['modified_share']:.4g} of m_wc g against 1/3; F_t grows about "
        "in proportion to cant × load. At the same castor load the three-wheeler "
        f"needs {sl_h:.4f} rad: more of its weight rides on the rear wheels' smaller rolling resistance, so "
        f"its push force is smaller (F_P = {P['thesis_same_load']:.2f} N against {P['four_wheel']:.2f} N), "
        f"and so is the moment F_P b_P that F_t must balance (F_t = {F['thesis_same_load']:.3f} N). On "
        f"carpet (larger rolling resistance, so a larger F_P b_P to balance) chair {h['chair']} needs "
        f"{fw_c:.4f} rad. In the turns (r_turn = {h['turn_r']:g} m; κ > 0 turns towards the caregiver at "
        "b_P > 0) the centripetal load moves the balance, so no single cant suits a straight line and both "
        "turns: the study reports each."),
        "B": ("M'_P is the free moment of a push at b_P = 0 (on the chair's centre line). In a straight line it "
              "is zero at φx = 0 for every chair here: an upright castor has no lateral force in a straight "
              "line and the chairs are symmetric in their rolling resistances; a push from the side needs "
              "the cant of note A."),
        "C": (f"The modified castor's tyre as a torus of crown radius r_c (r_w the outer radius; r_c = 0 the "
              f"thesis's flat disc). With r_c = {1000 * RC_HEADLINE:g} mm (a {2000 * RC_HEADLINE:g} mm wide "
              f"tyre) F_t at the default design changes by {t['hard']['dF_t']:+.4f} N "
              f"({t['hard']['dF_t_pct']:+.2f} %) on the hard floor and {t['carpet']['dF_t']:+.4f} N "
              f"({t['carpet']['dF_t_pct']:+.2f} %) on carpet in a straight line; over the curvatures "
              f"-1 to 1 1/m the largest relative change is {t['hard']['dF_t_pct_max_curvature']:+.2f} % "
              f"(hard floor, κ = {t['hard']['at_kappa']:+.2f} 1/m). The zero-moment cant moves from "
              f"{t['hard']['phi_x_flat']:.4f} to {t['hard']['phi_x_wide']:.4f} rad (hard floor): tyre width "
              "is a small correction to the thesis's flat-disc results at these angles."),
        "D": (f"The modified castor's share from {SHARE_RANGE[0]:g} to {SHARE_RANGE[1]:g} of m_wc g, the other "
              f"castors and the fixed wheels keeping their ratios of the rest ({h['ratios']}), so the "
              "centre of mass moves with the shares (Eq. 8 generalised, a_G = Σ share · a, b_G = Σ share · b). "
              + ("The cant falls roughly as 1/share: " if inverse else "The cant is not ∝ 1/share here (the "
                 "other castors' cants carry part of the moment): ")
              + f"cant × share stays between {prod['hard'].min():.4f} and {prod['hard'].max():.4f} rad on the "
              f"hard floor ({prod['carpet'].min():.4f} to {prod['carpet'].max():.4f} rad on carpet). The "
              "three-wheeler with P_f = the same share is the comparison at equal castor load."),
        "E": (f"Springs mode: the built-in {h['springs']['chair']} chair (the thesis's recommendation: the "
              "modified castor f1 on the centre line at (0.2, 0) m on a 10 kN/m spring beside two ordinary "
              "castors at (0.44, ±0.2) m, every wheel on a spring; docs/chairs.md) with f1's preload dz swept; "
              "its load is no share but follows from the chair's equilibrium on its springs in the steady state "
              "at the root (heave, pitch and roll solved with it; castor_casadi.steady). The cant falls as the preload "
              f"raises f1's load: on the hard floor from {sp_h['phi_x'][0]:.4f} rad at {sp_h['share'][0]:.3f} of "
              f"m_wc g to {sp_h['phi_x'][-1]:.4f} rad at {sp_h['share'][-1]:.3f}; cant × load share "
              f"{min(sp_prod):.4f} to {max(sp_prod):.4f} rad, larger than chair {h['chair']}'s: f1 is mounted at "
              f"a_f = {builtin(SPRING_CHAIR).component(MODIFIED).a_f:g} m, nearer the rear axle than the front "
              f"castors, so its F_t has the shorter lever (F_t at the roots {min(sp_h['F_t']):.1f} to "
              f"{max(sp_h['F_t']):.1f} N on the hard floor). The sweep starts at dz = 10 mm: with less preload f1 "
              "carries too little load for a zero-moment cant within ±1 rad on carpet (at dz = 5 mm M_P keeps "
              "its sign there; at dz = 0 f1 carries about 20 N at φx = 0 and lifts off at |φx| ≈ 0.8 rad; "
              "found when the study was written). Verified like the others: the largest |M_P| at its roots is "
              f"{max(h['springs'][s]['max_residual_M_P'] for s in surface_names()):.1e} N m.")}
    return notes


def write_report(path, h: dict, res: FourWheelResult, timings: dict, figures: list, csvs: list) -> Path:
    md = ["# Four-wheeled chair with one modified castor: `castor-casadi study four_wheel`"
          + (" (coarse grid)" if h["coarse"] else ""), "",
          "Generated by `castor_casadi.studies.run_study('four_wheel')`; every number is computed in this run. "
          "Units SI; signs and frames as in docs/conventions.md (b > 0: right). The " + describe(res.chair)
          + "; loads by shares, Table II otherwise (docs/chairs.md). The built-in `four_wheel` is Table II's "
          "chair with two castors at (0.44, ±0.2) m, the right one (f1) modified with the thesis's recommended "
          "design, the left one (f2) an ordinary upright castor. The thesis's three-wheeler is the comparison; "
          "the physics and protocol follow the thesis (" + THESIS_CITE + ") and the journal paper ("
          + PAPER_CITE + "), which study the three-wheeler only.", "",
          "## Headline numbers", "",
          f"| quantity | chair {res.chair.name} | thesis three-wheeler, same castor, P_f = 1/3 | thesis three-wheeler, "
          "same castor load | note |", "|---|---|---|---|---|"]
    md += [f"| {' | '.join(r)} |" for r in _rows(h)]
    md += ["", "Notes:", ""] + [f"- **{k}.** {v}" for k, v in _notes(h).items()]
    md += ["", "## Wall times (this run)", "", "| phase | s |", "|---|---|"]
    md += [f"| {k} | {v:.2f} |" for k, v in timings.items()]
    md += ["", "## Figures", ""]
    for name, caption in figures:
        svg = f" ({name}.svg)" if (Path(path).parent / "figures" / f"{name}.svg").exists() else ""
        md += [f"![{name}](figures/{name}.png)", "", f"*{name}*{svg}: {caption}", ""]
    md += ["## CSV files", "", "Comment lines name the chair, the floor and every fixed parameter with its unit; "
           "the header names the columns with units (from the chair's parameter layout and the steady-state "
           "layouts):", ""]
    md += [f"- `{Path(c).relative_to(Path(path).parent)}`" for c in csvs]
    md += ["", "## Provenance", ""] + [f"- {line}" for line in provenance.lines(Path(path).parent)]
    write_text(path, "\n".join(md) + "\n")
    return Path(path)


CAPTIONS = {
    "figure_fw_moment": "The free moment against the modified castor's cant: top M_P at the configured b_P, "
                        "bottom M'_P (b_P = 0); straight line and r_turn = 2 m either way; the four-wheeled "
                        "chair and the thesis's three-wheeler with the same castor (P_f = 1/3 and at the same "
                        "castor load), both floors; stars: the zero-moment cants of the root solve.",
    "figure_fw_shares": "The zero-moment cant (M_P = 0 at b_P, straight line) and F_t there against the "
                        "modified castor's share of m_wc g; the chair in shares mode (the others keep their "
                        "ratios), the three-wheeler at P_f = the same share, and the spring_castor chair in "
                        "springs mode with f1's preload dz swept (x: f1's load at the root over m_wc g).",
    "figure_fw_tyre": "Tyre width of the modified castor: (a) the zero-moment cant and (b) F_t at the default "
                      "design against the crown radius r_c; (c) the relative change of F_t by a 24 mm wide "
                      "tyre (r_c = 12 mm) over the curvature.",
}
FIGURE_NAMES = {"figure_fw_moment": "fw1_moment", "figure_fw_shares": "fw2_shares", "figure_fw_tyre": "fw3_tyre"}


# --- the run ------------------------------------------------------------------------------------------


def run_four_wheel(out: Path, coarse: bool = False, progress: bool = False, workers: int = 0,
                   figures: bool = True, formats=("png",), chair=None) -> dict:
    """The study into ``out`` directly (run_study stages it): numbers, CSV, figures, REPORT.md and
    headline.json. Returns {"report", "figures", "csv", "headline", "timings"}."""
    from .figures import FigureQueue
    t_start, timings = time.perf_counter(), {}
    workers = workers if figures else 0
    with Progress("study four_wheel", enabled=progress) as bar:
        work = _Work(bar, 5 + (len(FIGURE_NAMES) if figures else 0))
        with FigureQueue(out, workers, work, formats) as queue:
            res = compute(chair, coarse, work, timings)
            with _timed(timings, "headline numbers"):
                h = headline(res)
                c = res.chair.component(MODIFIED)
                others = [x for x in res.chair.components if x.name != MODIFIED]
                ratios = " : ".join(f"{x.name} {x.support.fraction / others[0].support.fraction:.4g}" for x in others)
                h |= {"phi_x_default": c.phi_x, "phi_y": c.phi_y, "sigma": c.sigma, "ratios": ratios}
            if figures:
                with _timed(timings if workers == 0 else {}, "figures"):
                    for builder, name in FIGURE_NAMES.items():
                        queue.submit(builder, (res,), name, CAPTIONS[builder])
            with _timed(timings, "CSV files"):
                csvs = write_csvs(out, res)
            work.step(1, "CSV files")
            t_wait = time.perf_counter()
            drawn = queue.wait()
            if workers:
                timings["figures (waiting for the background processes)"] = time.perf_counter() - t_wait
        timings["total (wall)"] = time.perf_counter() - t_start
        report = write_report(out / "REPORT.md", h, res, timings, drawn, csvs)
        from . import _jsonable
        write_text(out / "headline.json", json.dumps(_jsonable(h | {"provenance": provenance.info()}), indent=1)
                   + "\n")
        work.step(1, "report")
    return {"report": report, "figures": [out / "figures" / f"{n}.png" for n, _ in drawn], "csv": csvs,
            "headline": h, "timings": timings}


def summary_lines(r: dict) -> list:
    h = r["headline"]
    lines = [f"wrote {r['report']} ({len(r['figures'])} figures, {len(r['csv'])} CSV files) in "
             f"{r['timings']['total (wall)']:.1f} s"]
    for s in surface_names():
        lines.append(f"zero-moment cant (M_P = 0 at b_P = {h['b_P']:g} m, straight line), {surface_of(s).description}: "
                     f"chair {h['chair']} {straight_cant(h, 'four_wheel', s):.4f} rad, thesis three-wheeler "
                     f"{straight_cant(h, 'thesis', s):.4f} rad")
    t = h["tyre"]["hard"]
    lines.append(f"24 mm wide tyre (r_c = 12 mm), hard floor: F_t {t['F_t_flat']:.3f} -> {t['F_t_wide']:.3f} N "
                 f"({t['dF_t']:+.4f} N, {t['dF_t_pct']:+.2f} %)")
    return lines
