"""The thesis's studies, files: the CSV files (every plotted series) and the generated REPORT.md (headline
table beside the thesis's numbers, explanations, figure captions)."""
from __future__ import annotations

from pathlib import Path

import numpy as np

from ..output import write_csv
from .. import provenance
from ..io import write_text
from ..parameters import Parameters, surface as surface_of, surface_names, unit
from .protocol import (B_P_LIMIT, DELTA_DOT_TOL, EXACT_KEYS, FIGURE_CANT, METHOD_TEXT, OUT_KEYS,
                       STRAIGHT_R_TURN, THESIS, Block, Study, StudyResult,
                       line_values, multibody_kappas, unit_of, x_grid)


# --- CSV ----------------------------------------------------------------------------------------------


def _fixed_parameter_comments(params: Parameters, varied) -> list:
    varied = set(varied) | ({"r_turn"} if "kappa" in varied else set())
    return ["fixed parameters (Table II, Table I surface; SI units):"] + [
        f"  {n} = {v!r} {unit(n)}" for n, v in params.as_dict().items() if n not in varied]


def _study_comment(st: Study) -> str:
    return (f"study {st.name} (thesis Table III): {st.title}; x axis {st.x} in [{st.x_range[0]:g}, "
            f"{st.x_range[1]:g}] {unit(st.x)}, lines {st.line} in [{st.line_range[0]:g}, {st.line_range[1]:g}] "
            f"{unit(st.line)}" + (f"; {st.note}" if st.note else ""))


def write_block_csv(path, block: Block, base: Parameters) -> Path:
    """One method of one study on one surface (all lines; all cants in separate files): long format."""
    st = block.study
    names = list(block.columns)
    keys = EXACT_KEYS if block.method in ("exact", "eq23") else OUT_KEYS
    head = [f"{n} [{unit(n)}]" for n in names] + [f"{k} [{unit_of(k)}]" for k in keys] + ["b_P_drawn [-]"]
    drawn = (np.abs(block.data["b_P"]) <= B_P_LIMIT).astype(float)
    data = np.column_stack([block.columns[n].ravel() for n in names] + [block.data[k].ravel() for k in keys]
                           + [drawn.ravel()])
    comments = [_study_comment(st), f"method: {METHOD_TEXT[block.method]}",
                f"surface: {surface_of(block.surface).text}"]
    if block.cant is not None:
        comments.append(f"cant phi_x = {block.cant:g} rad (Section V-A)")
    comments += ["signs and frames: docs/conventions.md; terms of Eq. 15 (F_P_*) and Eq. 21 (*_term) sum to "
                 "F_P and M_minus_P",
                 f"b_P_drawn = 1 where |b_P| <= {B_P_LIMIT:g} m (drawn in the figures; asymptotes where F_P = 0)"]
    comments += _fixed_parameter_comments(base.on(block.surface), names)
    return write_csv(path, head, data, comments)


FIG7_KEYS = ("delta", "F_t", "M_minus_P", "F_P")
FIG7_METHODS = ("multibody", "exact", "eq23", "small_angle", "small_angle_root", "small_angle_A77")
#: what each method of the Fig. 7 points is, and which delta the small-angle formulas use there
FIG7_METHOD_TEXT = {
    "multibody": f"integrated from the Table II initial state until |delta_dot| < {DELTA_DOT_TOL} rad/s "
                 f"(Section V-A); straight line run at r_turn = {STRAIGHT_R_TURN:g} m",
    "exact": METHOD_TEXT["exact"],
    "eq23": METHOD_TEXT["eq23"],
    "small_angle": "small-angle approximation (Eqs. 15, 21, 25) with delta = delta_multibody, the settled "
                   "simulation's delta (Section V-C; the thesis's 'x' markers)",
    "small_angle_root": "small-angle approximation with delta = delta_exact, the exact root's delta (the same "
                        "as delta_eq23): small_angle_root - eq23 is the small-angle error alone",
    "small_angle_A77": "small-angle approximation with delta from A.77 as printed",
}


def write_points_csv(path, res: StudyResult, surface: str) -> Path:
    """Fig. 7's points: the settled multibody model and the steady-state solutions at the same points."""
    pts, st = res.points[surface], res.study
    cols = [(st.line, unit(st.line), pts[st.line]), ("kappa", "1/m", pts["kappa"]),
            ("t_settle", "s", pts["t_multibody"]), ("delta_dot_multibody", "rad/s", pts["delta_dot_multibody"]),
            ("reached_steady", "-", pts["reached_steady_multibody"])]
    cols += [(f"{k}_{m}", unit_of(k), pts[f"{k}_{m}"]) for m in FIG7_METHODS for k in FIG7_KEYS]
    comments = [_study_comment(st), f"surface: {surface_of(surface).text}",
                *[f"{m}: {FIG7_METHOD_TEXT[m]}" for m in FIG7_METHODS]]
    comments += _fixed_parameter_comments(res.base.on(surface), [st.line, "kappa"])
    return write_csv(path, [f"{n} [{u}]" for n, u, _ in cols], np.column_stack([c.ravel() for *_, c in cols]),
                     comments)


# --- report -------------------------------------------------------------------------------------------


def _f(x, digits=3):
    return f"{x:.{digits}f}"


def _headline_rows(h: dict, base: Parameters) -> list:
    """(quantity, ours, thesis, difference, why) rows of the report, all numbers from ``h``."""
    rows = []
    if "sim1" in h:
        for q, name, u, tk in (("M_minus_P", "M'_{-P}", "N·m", "M"), ("F_P", "F_P", "N", "F")):
            for s in surface_names():
                e = h["sim1"][s]
                for ref, ref_text, sa, delta_text in (
                        ("multibody", "settled multibody model", "small_angle", "the simulation's δ"),
                        ("eq23", "Eq. 23 exact", "small_angle_root", "the exact root's δ")):
                    d = e[f"{sa}-{ref}:{q}"]
                    a = e[f"small_angle_A77-{ref}:{q}"]
                    th = THESIS[f"sa_mb_{tk}"]
                    ours = (f"{_f(d['value'])} {u} ({d['pct']:.1f} % of {_f(d['reference'], 2)} at "
                            f"φx = {d['phi_x']:g}, κ = {d['kappa']:+.2f}; small-angle at {delta_text}); "
                            f"with A.77 δ: {_f(a['value'])}")
                    diff = f"{d['value'] - th:+.3f} {u}" if ref == "multibody" and s == "hard" else "—"
                    rows.append((f"sim 1: max abs(small-angle − {ref_text}) of {name}, {surface_of(s).description}",
                                 ours, f"{th} {u} ({THESIS[f'sa_mb_{tk}_pct']} %)" if ref == "multibody" else
                                 "—", diff, "A" if ref == "multibody" else "B"))
        for s in surface_names():
            e = h["sim1"][s]["exact-settled"]
            rows.append((f"sim 1: max abs(exact root solve − settled multibody), {surface_of(s).description}",
                         f"F_t {e['F_t']:.2e} N, M'_{{-P}} {e['M_minus_P']:.2e} N·m, F_P {e['F_P']:.2e} N, "
                         f"δ {e['delta']:.1e} rad", "(not given)", "—", "C"))
    if "F_P_straight" in h:
        r = h["F_P_straight"]
        rows.append(("range of F_P, straight line, Table II use variables (all designs of the run)",
                     f"{_f(r['min'], 2)} N to {_f(r['max'], 2)} N (ratio {r['max'] / r['min']:.2f}); Eq. 16: "
                     f"{_f(h['eq16']['hard'], 2)} and {_f(h['eq16']['carpet'], 2)} N",
                     f"{THESIS['F_P_min']} N to {THESIS['F_P_max']} N (ratio "
                     f"{THESIS['F_P_max'] / THESIS['F_P_min']:.2f})",
                     f"{r['min'] - THESIS['F_P_min']:+.2f} N, {r['max'] - THESIS['F_P_max']:+.2f} N", "D"))
    if "F_P_all" in h:
        lo, hi = h["F_P_all"]
        rows.append(("range of F_P over every steady state of the run (all curvatures, speeds, loads)",
                     f"{_f(lo, 2)} N to {_f(hi, 2)} N", "—", "—", "D"))
    for m, text in (("multibody", "multibody physics"), ("eq23", "Eq. 23 exact"),
                    ("small_angle", "small-angle")):
        c = h["cant"][m]
        rows.append((f"smallest cant for a straight push without free moment on both floors "
                     f"(b_P ≥ b_r1 = {base.b_r1:g} m), {text}",
                     f"φx = {c['phi_x']:.4f} rad; bar length (hard-floor b_P) {c['b_P_hard']:.3f} m; "
                     f"{c['limiting']} limits", f"{THESIS['cant']} rad; {THESIS['bar']} m",
                     f"{c['phi_x'] - THESIS['cant']:+.4f} rad; {c['b_P_hard'] - THESIS['bar']:+.3f} m", "E"))
    d = h["appendix_d"]
    rows.append(("Appendix D: height change of D over a swivel turn (φx = 6°, L_ex = 0.1 m, a_f1 = 0.5 m)",
                 f"{100 * d['height_change']:.3f} cm (A.85: {100 * d['A85']:.3f} cm)", f"{THESIS['dh_cm']} cm",
                 f"{100 * d['height_change'] - THESIS['dh_cm']:+.3f} cm", "F"))
    rows.append(("Appendix D: pitch arctan(Δh / a_f1)", f"{d['pitch_deg']:.3f}°", f"{THESIS['pitch_deg']}°",
                 f"{d['pitch_deg'] - THESIS['pitch_deg']:+.3f}°", "F"))
    g = _eq37_summary(h)
    rows.append((f"Eq. 37 design rule L_ey = r_w σ (sim 3's design, κ = 0, φx = {g['phi_x']:g} rad): "
                 f"ΔF_t = F_t(carpet) − F_t(hard) over σ in [{g['sigma_lo']:g}, {g['sigma_hi']:g}] rad",
                 f"multibody physics {g['mb_lo']:+.3f} to {g['mb_hi']:+.3f} N; Eq. 23 exact: max abs "
                 f"{g['eq23_abs']:.1e} N; small-angle Eq. 25: max abs {g['sa_abs']:.3f} N",
                 "0 (the floor drops out of F_t)", f"{g['mb_worst']:+.3f} N (multibody physics)", "G"))
    return rows


def _eq37_summary(h: dict) -> dict:
    """The numbers of row and note G from h["eq37"] (the figure cant, and phi_x = 0)."""
    e, e0 = h["eq37"][f"{FIGURE_CANT:g}"], h["eq37"]["0"]
    mb = np.asarray(e["multibody"])
    return {"phi_x": e["phi_x"], "sigma_lo": min(e["sigma"]), "sigma_hi": max(e["sigma"]),
            "mb_lo": float(mb.min()), "mb_hi": float(mb.max()), "mb_mean": float(np.mean(np.abs(mb))),
            "mb_worst": float(mb[np.argmax(np.abs(mb))]),
            "eq23_abs": float(np.max(np.abs(e["eq23"]))), "sa_abs": float(np.max(np.abs(e["small_angle"]))),
            "mb0_abs": float(np.max(np.abs(e0["multibody"]))), "eq23_0_abs": float(np.max(np.abs(e0["eq23"])))}


def _explanations(h: dict, base: Parameters) -> dict:
    """The 'why' notes of the headline table; the numbers in them come from ``h``."""
    notes = {}
    if "sim1" in h:
        hm, cm = h["sim1"]["hard"], h["sim1"]["carpet"]
        notes["A"] = (
            "Small-angle against the multibody model. The difference has two parts: the small-angle error "
            "proper (terms of second order in φx, largest at |φx| = 0.2 rad in sharp turns; row B isolates it) "
            "and the rolling-resistance couple F_l ρ that the multibody model contains and Eq. 23/Eq. 25 "
            "leave out (rolling resistance acts at the geometric contact point, A.122; docs/physics.md, "
            "section 1, in the castor_casadi repository). The couple scales with f_rf, so "
            f"the carpet difference in M'_{{-P}} ({_f(cm['small_angle-multibody:M_minus_P']['value'])} N·m) is "
            f"larger than the hard floor's ({_f(hm['small_angle-multibody:M_minus_P']['value'])} N·m). The "
            "thesis gives neither its grid nor the base of its percentages; ours are relative to the multibody "
            "value at the point of the largest difference (for M'_{-P} this reproduces the thesis's 8 %). "
            "Here δ for the small-angle formulas is the settled simulation's, as Section V-C prescribes "
            f"(it is up to {hm['exact-settled']['delta']:.1e} rad off the exact root, note C); the A.77 δ "
            "variant is shown for comparison.")
        def cmp(q):
            return hm[f"small_angle_root-eq23:{q}"]["value"], hm[f"small_angle-multibody:{q}"]["value"]
        (bm, am), (bf, af) = cmp("M_minus_P"), cmp("F_P")
        a77 = hm["small_angle_A77-multibody:F_P"]["value"]
        lo, hi = sorted((af, a77))
        where = "lies between" if lo <= THESIS["sa_mb_F"] <= hi else "lies outside"
        notes["B"] = (
            "Small-angle against the exact solution with the same swivel balance (Eq. 23), both at the exact "
            "root's δ (the steady δ is kinematic: the Eq. 23 root's differs from it by "
            f"{hm['delta_eq23-exact']:.1e} rad): the small-angle error alone, without the "
            f"{hm['exact-settled']['delta']:.1e} rad by which the settled simulation's δ misses the root. On "
            f"the hard floor it is {bm:.3f} N·m in M'_{{-P}} against {am:.3f} N·m to the multibody model, "
            f"and {bf:.3f} N in F_P against {af:.3f} N. The thesis's 0.89 N in F_P {where} our value with "
            f"the simulation's δ ({af:.3f} N) and with A.77's δ ({a77:.3f} N; A.77 is linear in κ and loses "
            "accuracy in sharp turns, where F_B1,D = F_l cos δ − F_t sin δ is sensitive to δ); the thesis "
            "does not say which δ or grid it used.")
        e = hm["exact-settled"]
        notes["C"] = (
            "The multibody runs stop at the protocol's |δ̇| < 0.01 rad/s (Section V-A), before the castor has "
            "fully settled, so the stopped state differs from the exact steady state by this much (largest "
            f"in F_P, {e['F_P']:.3f} N). Run to rest (tests/test_steady_state.py, |δ̇| < 1e-11 rad/s) the two "
            "agree to 1e-6 relative." + (
                f" Measured here at the worst point, settled to |δ̇| < {h['settle_check']['tol']:g} rad/s: "
                f"abs(F_P difference) = {h['settle_check']['F_P']:.1e} N, abs(M'_{{-P}} difference) = "
                f"{h['settle_check']['M_minus_P']:.1e} N·m." if "settle_check" in h else ""))
    if "F_P_straight" in h:
        hard, carpet = surface_of("hard").coefficients, surface_of("carpet").coefficients
        mg = base.m_wc * base.g
        P_f_fit = (THESIS["F_P_min"] / mg - hard["f_rr"]) / (hard["f_rf"] - hard["f_rr"])
        carpet_fit = mg * (P_f_fit * carpet["f_rf"] + (1 - P_f_fit) * carpet["f_rr"])
        notes["D"] = (
            "In a straight line F_P is Eq. 16 with P_f and P_r in their places (erratum 4), "
            f"m_wc g (P_f f_rf + P_r f_rr) = {_f(h['eq16']['hard'], 2)} N (hard) and "
            f"{_f(h['eq16']['carpet'], 2)} N (carpet), independent of the castor geometry (the exact solutions "
            "agree to the last digit shown). Eq. 16 as printed (swapped) would give "
            f"{_f(h['eq16_printed']['hard'], 2)} N and {_f(h['eq16_printed']['carpet'], 2)} N, so the swap does "
            "not explain the thesis's numbers either. They are reproduced by the corrected Eq. 16 with "
            f"P_f = {P_f_fit:.3f} instead of Table II's {base.P_f:.4f}: the hard floor's 9.5 N needs that "
            f"P_f, and the carpet then gives {_f(carpet_fit, 2)} N (thesis 21.01 N). We take this as a "
            "different weight distribution in the thesis's run (our inference; the thesis does not say; "
            "erratum 28 in docs/errata.md).")
    c, ca, cs = h["cant"]["multibody"], h["cant"]["eq23"], h["cant"]["small_angle"]
    notes["E"] = (
        "Root solve on φx of min over the two floors of b_P(φx) − b_r1 at κ = 0 (carpet limits: its F_P is "
        "larger while M'_{-P} hardly changes); the bar length is the hard floor's b_P at that cant. The "
        f"small-angle formulas give φx = {cs['phi_x']:.4f} rad and {cs['b_P_hard']:.3f} m, which is the "
        "thesis's result (it rounds the cant to 0.05 rad; Section VII-C prints 0.5 rad, erratum 14). With the "
        f"multibody physics the cant is {c['phi_x']:.4f} rad and the bar {c['b_P_hard']:.3f} m: the rolling-"
        "resistance couple (note A) reduces F_t, and so M'_{-P}, more on carpet than on the hard floor. "
        f"Eq. 23 exact: {ca['phi_x']:.4f} rad, {ca['b_P_hard']:.3f} m.")
    d = h["appendix_d"]
    g = _eq37_summary(h)
    notes["G"] = (
        "The thesis's Eq. 37 design rule (Section III-D: L_ey = r_w σ makes F_t independent of the floor) "
        "holds only for Eq. 23's physics. Eq. 35 drops F_l from F_t when L_ey − r_w σ = 0, and the exact "
        f"Eq. 23 root agrees (ΔF_t at most {g['eq23_abs']:.1e} N; the small-angle Eq. 25 leaves "
        f"{g['sa_abs']:.3f} N because sim 3 uses the exact L_ey = r_w tan σ). Under the multibody physics "
        "the rolling resistance acts at the contact point and adds the couple F_l ρ about the tilted "
        "swivel axis (note A), which Eq. 37 does not cancel: at φx = "
        f"{g['phi_x']:g} rad ΔF_t stays between {g['mb_lo']:+.3f} and {g['mb_hi']:+.3f} N at every σ of "
        f"sim 3 (mean magnitude {g['mb_mean']:.2f} N), about what it is without the rule (σ = 0). Only an "
        f"upright swivel axis (φx = 0, ρ = 0) has no floor dependence: {g['mb0_abs']:.1e} N. So the "
        "thesis's remark that only Fig. 8b depends on the floor (Section VI-B) holds for Eq. 23's physics, "
        "not for the multibody model (Fig. 8c here).")
    notes["F"] = (
        "Δh from `static.preferred_orientation(...).height_change` (exact potential-energy geometry, "
        "Table II otherwise), equal to A.85's 2 L_ex sin φx. The pitch is the arc tangent of rise over run, "
        f"{d['pitch_deg']:.2f}°, which the thesis prints as tan(...) = 2.3° (erratum 17: 2.39° rounds to 2.4°).")
    return notes


def _figure_caption(kind: str, res=None, cant=None) -> str:
    lines_text = ("Lines: the exact steady state with the multibody physics (steady_state.sweep, "
                  "swivel='multibody'), which equals the multibody model settled by the protocol (measured "
                  "over sim. 1 in the table above); dense grid.")
    if kind == "fig7":
        return ("Sim. 1: F_t, M'_{-P}, F_P against 1/r_turn, a line per cant φx. Lines: the multibody model "
                "integrated until |δ̇| < 0.01 rad/s (Section V-A); '+': the exact root solve of the same "
                "physics; '.': exact steady state with Eq. 23 (the thesis's '.'); '×': the small-angle "
                "formulas (Eqs. 15, 21, 25) with δ from the simulation (the thesis's '×'). The '.' markers sit "
                "off the lines because Eq. 23 leaves out the rolling-resistance couple F_l ρ.")
    if kind == "fig8":
        extra = "" if cant == FIGURE_CANT else " Supplement: the same at φx = 0 (Section V-A)."
        return ("F_t against 1/r_turn for sims. 1-6 (sims. 2-6 at φx = %g rad), hard floor solid, carpet "
                "dashed. %s Markers: Eq. 25 (small angle) with δ from the exact solution, which the thesis "
                "plots; it depends on the floor only through L_ey − r_w σ (sim. 2), while the multibody "
                "physics also through the rolling-resistance couple. Sim. 5: for v_wc < 0 the castor trails "
                "at δ ≈ π, so t and F_t point the other way; |v_wc| does not change F_t, so the lines of "
                "equal |v_wc| coincide.%s" % (cant, lines_text, extra))
    if kind == "terms":
        st = res.study
        return (f"Sim. {st.number} ({st.title}): (a) F_P split into the terms of Eq. 15 and (b) M'_{{-P}} into "
                "those of Eq. 21, hard floor (the b_f1 F_B1,D term is zero because b_f1 = 0, erratum 13); (c) "
                "F_P and (d) b_P = M'_{-P}/F_P on both floors, the red line at b_r1, the asymptotes where F_P "
                f"changes sign left as gaps (|b_P| > {B_P_LIMIT:g} m not drawn). {lines_text}")
    return (f"Sim. 7: F_t, M'_{{-P}}, F_P and b_P against P_f in a straight line, a line per cant, both floors. "
            f"{lines_text}")


def _figure_order(name: str):
    digits = "".join(c for c in name[3:].split("_")[0] if c.isdigit())
    return (int(digits) if digits else 99, name)


def write_report(path, name, h, base, timings, figures, csvs, results, coarse, compiled=0, sections=()) -> Path:
    """REPORT.md; ``sections``: further markdown lines (e.g. castor_casadi.studies.stability_report), before the
    wall times."""
    rows = _headline_rows(h, base)
    notes = _explanations(h, base)
    md = [f"# Table III studies: `castor-casadi study {name}`" + (" (coarse grid)" if coarse else ""), "",
          "Generated by `castor_casadi.studies.run_study`; every number below is computed in this run "
          "(only the *thesis* column is quoted). Units SI; signs and frames as in docs/conventions.md. "
          "Protocol: Table II defaults, sims. 2-6 for φx = 0 and 0.1 rad, both floors of Table I, the "
          "multibody model settled until |δ̇| < 0.01 rad/s.", "", "## Headline numbers", "",
          "| quantity | ours | thesis | ours − thesis | why |", "|---|---|---|---|---|"]
    md += [f"| {q} | {o} | {t} | {d} | {w} |" for q, o, t, d, w in rows]
    md += ["", "Why:", ""] + [f"- **{k}.** {v}" for k, v in notes.items()]
    md += ["", "## Studies (Table III as run)", "",
           "| sim | x axis | range | lines | values drawn | φx runs | note |", "|---|---|---|---|---|---|---|"]
    for res in results.values():
        st = res.study
        md.append(f"| {st.number} | {st.x} [{unit(st.x)}] | {st.x_range[0]:g} to {st.x_range[1]:g} "
                  f"({x_grid(st, coarse).size} points) | {st.line} [{unit(st.line)}] | "
                  f"{', '.join(f'{v:g}' for v in line_values(st, coarse))} | "
                  f"{', '.join(f'{c:g}' for c in st.cants) if st.cants else '(lines)'} | {st.note} |")
    if "sim1" in results:
        md.append(f"\nMultibody runs (sim. 1): {multibody_kappas(coarse).size} curvatures per line, "
                  f"both floors; all reached the protocol's steady state: "
                  f"{all(h['sim1'][s]['all_reached_steady'] for s in surface_names())}, latest at "
                  f"t = {max(h['sim1'][s]['max_t_settle'] for s in surface_names()):.2f} s.")
    md += ([""] + list(sections)) if sections else []
    md += ["", "## Wall times (this run)", "", "| phase | s |", "|---|---|"]
    md += [f"| {k} | {v:.2f} |" for k, v in timings.items()]
    if compiled:
        md.append(f"\n{compiled} CasADi functions were compiled to C in this run (the first run after a model "
                  "change does this; later runs load them from the cache, and the steady-state phase takes "
                  "about 2 s).")
    md += ["", "## Figures", ""]
    for fig_name, caption in sorted(figures, key=lambda f: _figure_order(f[0])):
        svg = f" ({fig_name}.svg)" if (Path(path).parent / "figures" / f"{fig_name}.svg").exists() else ""
        md += [f"![{fig_name}](figures/{fig_name}.png)", "", f"*{fig_name}*{svg}: {caption}", ""]
    md += ["## CSV files", "", "Every plotted series, with comment lines naming the study, the method, the "
           "fixed parameters and units, and a header naming the columns with units:", ""]
    md += [f"- `{Path(c).relative_to(Path(path).parent)}`" for c in csvs]
    md += ["", "## Provenance", ""] + [f"- {line}" for line in provenance.lines(Path(path).parent)]
    write_text(path, "\n".join(md) + "\n")
    return Path(path)
