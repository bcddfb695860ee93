"""turning_effort, the designer's main job (`castor-casadi optimise` with no arguments): castors a caregiver can
push from the side, with no free moment in a straight line on every floor at one push position beside the
chair, that turn with the least effort compared with a reference chair.

* scenarios: every floor x the collocation curvatures of the band (default 9 in |1/r| <= 1 1/m) at the
  chair's own load (and, for a robust problem, the straight line at each load fraction P_f of the range and
  each of the given speeds; design/chairs.py: P_f is the share of the weight on the castors);
* `ZeroMoment`: M_P = 0 in the straight line on every floor at the chair's load (or, robust="worst",
  `WorstCase`: the least max |M_P| over the load range; robust="sum": least sum of M_P^2 over it);
* `TurningEffort`: minimise the mean over floors of (RMS of M_P over the band / the reference's)^2, or
  least squares on the reference's curve (turning="match"); the options add `TurningCap` (at most X times
  the reference), the wheel clearance of every modified castor (default 0.01 m) and the other limits;
* the push position b_P is shared and beside the chair: b_r1 + 0.07 m <= b_P <= the bar (b_r1 the outermost
  fixed wheel's b).

The chosen design (rule, docs/optimiser.md): the least turning effort with zero straight-line free moment
on every floor at one push position beside the chair. The finish adds the Pareto front (design/pareto.py),
the summary the report reads (design/summary.py) and the verdict.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...parameters import ParameterError
from ..builder import Finish
from ..chairs import GEOMETRY, display, modified_castors
from ..scenarios import Scenario

ROBUST_MODES = ("none", "worst", "sum")
TURNING_MODES = ("minimise", "match")
REFERENCES = ("upright", "thesis")
#: reasons of the bounds of auxiliary rows and variables (steady-state branch, epigraphs): not reported
#: as the design's active bounds (the JSON's result keeps them under "result_active")
AUXILIARY = ("branch constraint", "epigraph")
OBJECTIVE_TEXT = {"none": "the mean over the floors of the squared turning-effort ratio",
                  "worst": "worst-case |M_P| over the load range in N m + the mean squared turning-effort ratio",
                  "sum": "sum of M_P^2 over the load range in N^2 m^2 + the mean squared turning-effort ratio"}


@dataclass(frozen=True)
class MainJob:
    """What `Objective.prepare` keeps for the finish (the plan's ``extra``)."""
    K: np.ndarray            # the collocation curvatures of the band (1/m)
    P_fs: np.ndarray         # the load fractions of the range (-)
    reference: object        # the reference chair (a Chair)
    robust_idx: tuple        # the robust set's scenarios
    surfaces: tuple          # the floors


def _grid(lo, hi, n, name, unit):
    if isinstance(n, bool) or int(n) != n or n < 2:
        raise ParameterError(f"{name} points = {n!r}; allowed: an integer >= 2")
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ParameterError(f"{name} = ({lo!r}, {hi!r}) {unit}; allowed: finite lo < hi")
    return np.linspace(lo, hi, int(n))


def reference_chair(chair, reference="upright", swivel: str = "multibody", castors=None):
    """The chair the turning effort is compared with: "upright" (the same chair, every modified castor
    upright, phi_x = phi_y = sigma = L_ey = 0, pushed from behind at b_P = 0), "thesis" (the thesis's design,
    phi_x = 0.05, phi_y = 0.1 rad with the Table II castor, pushed where its straight line on a hard floor
    needs no free moment) or a chair (a file: pushed at its own b_P). The same type as ``chair`` for the
    first two (Parameters or a Chair)."""
    from ..chairs import reference_of, thesis_of
    if not isinstance(reference, str):
        return reference
    if reference == "upright":
        return reference_of(chair, castors)
    if reference == "thesis":
        return thesis_of(chair, castors, swivel)
    raise ParameterError(f"reference = {reference!r}; allowed: {', '.join(REFERENCES)} or a chair file")


class Objective:
    name = "turning_effort"
    zero_moment_start = False

    def title(self, plan) -> str:
        return f"turning_effort ({plan.value('turning')})"

    def default_free(self, chair) -> tuple:
        """All the buildable geometry of every modified castor, and the push position: with L_ex and L_df
        free as well the thesis chair's turning effort drops from 2.6x to 0.1x the reference chair's. A chair
        with several castors says which it modifies (design/chairs.py, `marked_castors`), else it is refused."""
        from ..chairs import marked_castors
        if len(chair.castors) > 1 and not marked_castors(chair):
            names = ", ".join(c.name for c in chair.castors)
            raise ParameterError(f"chair {chair.name}: no castor to design: none of its castors ({names}) is marked "
                                 "modify = true and none differs from upright (phi_x, phi_y, sigma, L_ey all 0); "
                                 "mark the castor(s) to design with modify = true in its [[castor]] table, or name "
                                 f"the free geometry with --free (e.g. {chair.castors[0].name}.phi_x,...,b_P)")
        return tuple(display(chair, f"{c}.{g}") for c in modified_castors(chair) for g in GEOMETRY) + ("b_P",)

    def push_mode(self, plan, push_free: bool) -> str:
        if not push_free:
            raise ParameterError("the main job needs the push position free: add b_P to free")
        return "shared"

    def prepare(self, plan) -> None:
        from .. import steady
        from ..chairs import as_chair
        v = plan.values
        if v["pareto_over"] != "b_P" and v["pareto_over"] not in plan.names.values():
            raise ParameterError(f"pareto_over = {v['pareto_over']!r}: the front is drawn over a decision variable; "
                                 f"allowed: {', '.join(list(plan.names.values()) + ['b_P'])}")
        pp = v["pareto_points"]
        if isinstance(pp, bool) or int(pp) != pp or pp == 1 or pp < 0:
            raise ParameterError(f"pareto_points = {pp!r}; allowed: an integer >= 2, or 0 for no front")
        K = _grid(*v["curvature_band"], v["n_band"], "curvature_band", "1/m")
        if not np.any(np.abs(K) < 1e-15):
            raise ParameterError(f"curvature_band with {v['n_band']} points does not contain the straight line "
                                 "1/r = 0; allowed: a band and an odd number of points symmetric about 0, e.g. "
                                 "(-1, 1), 9")
        P_fs = _grid(*v["P_f_range"], v["n_P_f"], "P_f_range", "-")
        if not (0 < P_fs[0] and P_fs[-1] < 1):
            raise ParameterError(f"P_f_range = {tuple(v['P_f_range'])!r}; allowed: 0 < lo < hi < 1")
        ref = reference_chair(plan.chair, v["reference"], v["swivel"], plan.modified)
        ref = as_chair(ref)
        for c in ref.castors:          # checked here: its sweep below would only say "did not converge"
            if not c.L_ex > 0:
                name = display(ref, f"{c.name}.L_ex")
                raise ParameterError(f"{name} = {c.L_ex!r} m leaves the reference chair without a trail: its steady "
                                     "states (the turning effort is measured against them) are singular at L_ex = 0 "
                                     f"and have no trailing branch for L_ex < 0; allowed: {name} in (0, inf) m")
        surfaces = tuple(v["surfaces"])
        robust, speeds = v["robust"], v["robust_speeds"]
        scen = [Scenario(sf, float(k)) for sf in surfaces for k in K]
        groups = [tuple(range(i * len(K), (i + 1) * len(K))) for i in range(len(surfaces))]
        straight = [i for i, s in enumerate(scen) if s.kappa == 0]
        robust_idx = []
        if speeds is not None and robust == "none":
            raise ParameterError("robust_speeds belong to the robust scenario set: give robust='worst' or 'sum' too")
        for s in speeds or ():
            if isinstance(s, bool) or not isinstance(s, (int, float)) or not math.isfinite(s) or s == 0:
                raise ParameterError(f"speed v_wc = {s!r} m/s; allowed: finite and != 0")
        if robust != "none":
            for sf in surfaces:
                for pf in P_fs:
                    for sp in speeds or (None,):
                        robust_idx.append(len(scen))
                        scen.append(Scenario(sf, 0.0, 1.0, float(pf), None if sp is None else float(sp)))
        # the reference's M_P at the collocation scenarios (exact root solves), quadrature: the mean over the band
        M_ref = np.zeros(len(scen))
        for i, sf in enumerate(surfaces):
            M_ref[list(groups[i])] = steady.sweep(ref.on(sf), kappa=K, branch="trailing", swivel=v["swivel"])["M_P"]
        quad = np.zeros(len(scen))
        quad[[s for g in groups for s in g]] = 1.0 / len(K)
        quad[list(robust_idx)] = 1.0
        if robust == "sum":                    # the weights of the free-moment sum: the load scenarios only
            scen = [Scenario(s.surface, s.kappa, 1.0 if k in robust_idx else 0.0, s.P_f, s.v_wc)
                    for k, s in enumerate(scen)]
        plan.scenarios, plan.groups, plan.straight = scen, tuple(groups), tuple(straight)
        plan.M_ref, plan.quad = M_ref, quad
        plan.extra = MainJob(K, P_fs, ref, tuple(robust_idx), surfaces)

    def blocks(self, plan) -> list:
        from ..blocks.free_moment import FreeMoment, ZeroMoment
        from ..blocks.robust import WorstCase
        from ..blocks.turning_effort import TurningEffort
        robust = plan.value("robust")
        first = WorstCase(plan.extra.robust_idx) if robust == "worst" else \
            FreeMoment(plan.n_scen) if robust == "sum" else ZeroMoment(plan.straight)
        return [first, TurningEffort(plan.groups, plan.value("turning"))]

    def missing(self, plan, conflicts) -> str:
        """What is missing when zero straight-line free moment is out of reach: the least straight-line
        |M_P| the same free variables and bounds reach (the straight-line objective free_moment) and the
        bounds it ends on."""
        from ..builder import design
        if "zero free moment" not in conflicts:
            return ""
        v = plan.values
        names = [plan.names[e] for e in plan.entries] + ["b_P"]
        bounds = dict(v["bounds"] or {}) | {"b_P": (plan.b_lo, plan.b_hi)}
        try:
            best = design(plan.chair, objective="free_moment", free=names, bounds=bounds, surfaces=v["surfaces"],
                          regularisation=0.0, starts=3, swivel=v["swivel"], min_trail=v["min_trail"])
        except (ParameterError, RuntimeError):
            return ""
        r = best.result
        if r is None or not r.scenarios:
            return ""
        worst = ", ".join(f"{abs(s.M_P):.3g} N m on {s.surface}" for s in r.scenarios)
        at = [a for a in r.active_detail if a["kind"] == "variable" and not a["reason"].startswith(AUXILIARY)]
        ends = ", ".join(f"{a['name']} at its {a['bound']} bound" for a in at) or "no bound"
        geometry = [g for g in ("L_ey", "L_ex", "sigma", "phi_y", "phi_x") if not any(
            plan.names[e].endswith(g) for e in plan.entries)]
        hint = (f"free more of the castor's geometry ({', '.join(geometry)}: the lateral trail L_ey gives the rolling "
                "resistance the floor-dependent arm that one push position on two floors needs)" if geometry else
                "widen the bounds that hold it (--bound) or move the push range (--bound b_P=LO:HI)")
        return (f". What is missing: with these free variables and bounds the least straight-line free moment is "
                f"{worst} (the least sum of M_P^2, objective free_moment), with {ends}; {hint}")

    def problem(self, plan) -> dict:
        v = plan.values
        return {"robust": v["robust"], "curvature_band": list(v["curvature_band"]),
                "collocation_curvatures": plan.extra.K.tolist(), "P_f_range": list(v["P_f_range"]),
                "speeds": None if v["robust_speeds"] is None else [float(s) for s in v["robust_speeds"]],
                "robust_speeds": None if v["robust_speeds"] is None else [float(s) for s in v["robust_speeds"]],
                "speed_band": list(v["speeds"]), "stable_from": plan.limits.get("stable_from"),
                "reference": v["reference"] if isinstance(v["reference"], str) else "file"}

    def finish(self, plan, run, req, res, timings) -> Finish:
        import time
        from ..pareto import front
        from ..summary import replace
        v = plan.values
        t1 = time.perf_counter()
        pareto, span = (front(run, req, v["pareto_points"], plan.extra.reference, plan.extra.surfaces,
                              v["curvature_band"], v["pareto_over"]) if v["pareto_points"] else ([], None))
        res.problem["pareto_over"], res.problem["pareto_range"] = v["pareto_over"], None if span is None else list(span)
        timings["pareto"] = time.perf_counter() - t1
        ratios = np.sqrt(run.prob.outputs(run.sol.x, run.num.p)["turning_ratio_sq"].ravel())
        te_nlp = {sf: float(x) for sf, x in zip(plan.extra.surfaces, ratios)}
        t2 = time.perf_counter()
        summary, push_vs_P_f, every = _summary(res, req, plan, pareto)
        timings["summary"] = time.perf_counter() - t2
        from ..answer import evaluate
        answer = evaluate(plan, run, req, res, summary, timings)
        summary = replace(summary, answer=answer, tolerances=plan.limits.get("tolerances"))
        every = [dict(s, grade=0.0, cross_slope=0.0, floor="level") for s in every] + [
            dict(s, P_f=summary.load, v_wc=summary.chair.use.v_wc) for s in answer["slopes"]]
        verdict = _verdict(res, summary, push_vs_P_f, v["robust"], v["reference"])
        summary = replace(summary, verdict=verdict)
        return Finish(verdict=verdict, summary=summary, pareto=pareto, active=summary.active,
                      turning_effort=dict(summary.turning_effort), turning_effort_nlp=te_nlp,
                      push_vs_P_f=push_vs_P_f, scenarios=every)


def _summary(res, req, plan, pareto):
    """The DesignSummary of the chosen design: its scenarios with the root solve's numbers, the turning
    effort over the band (design.summary.turning_effort), the push position of zero free moment over the
    load range, the active bounds with their multipliers and reasons."""
    from .. import steady
    from ..chairs import load_fraction, thesis_of, with_load
    from ..summary import DesignSummary, turning_effort
    v = plan.values
    design, swivel, P_fs = res.chair, v["swivel"], plan.extra.P_fs
    surfaces, band = plan.extra.surfaces, tuple(v["curvature_band"])
    nominal, speed = load_fraction(design), design.use.v_wc
    band_ends = {0.0, float(band[0]), float(band[1])}
    every = []
    for s, sc in zip(res.scenarios, req.scenarios):
        every.append({"surface": s.surface, "curvature": s.curvature, "P_f": s.P_f,
                      "v_wc": speed if sc.v_wc is None else sc.v_wc, "M_P": s.M_P_check, "M_P_nlp": s.M_P,
                      "F_P": s.F_P, "b_P_zero": s.b_P_zero, "F_t": s.F_t, "delta": s.delta, "stable": s.stable,
                      "castors": [dict(c) for c in s.castors]})
    push_vs_P_f = []
    for sf in surfaces:
        for pf in P_fs:
            st = steady.solve(with_load(design.on(sf), float(pf)), 0.0, branch="trailing", swivel=swivel)
            push_vs_P_f.append({"surface": sf, "P_f": float(pf), "b_P_zero": st.b_P, "M_P": st.M_P})
            if not any(sc["surface"] == sf and sc["curvature"] == 0 and abs(sc["P_f"] - pf) < 1e-12
                       and sc["v_wc"] == speed for sc in every):
                one = len(st.castors) == 1
                every.append({"surface": sf, "curvature": 0.0, "P_f": float(pf), "v_wc": speed, "M_P": st.M_P,
                              "F_P": st.F_P, "b_P_zero": st.b_P, "F_t": st.castors[0].F_t if one else None,
                              "delta": st.castors[0].delta if one else None, "stable": bool(st.stable)})
    # the report's scenarios: straight line and band ends at the chair's load, the load range's ends
    scenarios = [{k: s[k] for k in ("surface", "curvature", "P_f", "v_wc", "M_P", "F_P", "b_P_zero")}
                 for s in every if s["v_wc"] == speed and (
                     (s["P_f"] == nominal and s["curvature"] in band_ends)
                     or (s["curvature"] == 0 and s["P_f"] in (float(P_fs[0]), float(P_fs[-1]))))]
    ref = plan.extra.reference
    effort = {sf: turning_effort(design, ref, sf, band, swivel=swivel) for sf in surfaces}
    active = [{k: a[k] for k in ("name", "bound", "value", "multiplier", "reason", "gain", "block", "kind")}
              for a in res.active_detail if not a["reason"].startswith(AUXILIARY)]
    summary = DesignSummary(chair=design, reference_chair=ref, thesis_chair=thesis_of(design, plan.modified, swivel),
                            b_P=design.body.b_P, scenarios=scenarios, turning_effort=effort, pareto=pareto,
                            active=active, curvature_band=band, P_f_range=(float(P_fs[0]), float(P_fs[-1])),
                            free=tuple(res.problem["free"]), swivel=swivel, modified=tuple(plan.modified))
    return summary, push_vs_P_f, every


def _verdict(res, summary, push_vs_P_f, robust, reference) -> str:
    from ..chairs import load_fraction
    chair = summary.chair
    P_f = load_fraction(chair)
    straight = [s for s in res.scenarios if s.curvature == 0 and s.P_f == P_f]
    worst = max(abs(s.M_P_check) for s in straight) if straight else float("nan")
    geo = "; ".join(
        (f"castor {c}: " if len(chair.castors) > 1 else "")
        + ", ".join(f"{n} = {getattr(chair.component(c), n):.4g}" for n in ("phi_x", "phi_y", "sigma")) + " rad, "
        + ", ".join(f"{n} = {getattr(chair.component(c), n):.4g}" for n in ("L_ex", "L_ey", "L_df")) + " m"
        for c in summary.modified)
    ref = reference if isinstance(reference, str) else "chair file"
    ref_text = {"upright": "the same chair with upright castors pushed from behind" if len(summary.modified) > 1
                else "the same chair with an upright castor pushed from behind",
                "thesis": "the thesis's design (phi_x = 0.05, phi_y = 0.1 rad)"}.get(
                    ref, "the chair of the reference file")
    te = ", ".join(f"{x:.3g}x on {sf}" for sf, x in summary.turning_effort.items())
    goal = ("no free moment in a straight line" if robust == "none"
            else "the least worst-case free moment over the load range" if robust == "worst"
            else "the least sum of squared free moments over the load range")
    lines = [f"Design found: {goal} on {' and '.join(sorted({s.surface for s in straight}))} "
             f"(|M_P| <= {worst:.1e} N m at P_f = {P_f:.4g}, re-evaluated by the root solve) with the "
             f"caregiver at ONE push position b_P = {chair.body.b_P:.4f} m beside the chair; {geo}.",
             f"Turning effort over 1/r_turn in [{summary.curvature_band[0]:g}, {summary.curvature_band[1]:g}] "
             f"1/m: {te} the RMS free moment of {ref_text}."]
    by = {}
    for p in push_vs_P_f:
        by.setdefault(p["surface"], []).append(p)
    moves = "; ".join(f"{sf}: {x[0]['b_P_zero']:.4f} m at P_f = {x[0]['P_f']:.3g} to {x[-1]['b_P_zero']:.4f} m "
                      f"at P_f = {x[-1]['P_f']:.3g}" for sf, x in by.items())
    lines.append(f"The zero-moment push position moves with the occupant's load: {moves} (no castor gives "
                 "zero free moment for every P_f at one push position).")
    from ..answer import lines as answer_lines
    lines += answer_lines(summary.answer, chair.use.v_wc)
    if summary.active:
        from ..summary import unit_of
        act = "; ".join(f"{a['name']} at its {a['bound']} bound {a['value']:.4g} {unit_of(a['name'])} "
                        f"({a['reason']}; multiplier {a['multiplier']:.3g}: relaxing it by 1 "
                        f"{unit_of(a['name']) or 'unit'} lowers the objective by {abs(a['multiplier']):.3g})"
                        for a in summary.active if a["kind"] == "variable")
        cons = [f"{a['name']} ({a['reason']}; multiplier {a['multiplier']:.3g}: relaxing it by 1 m lowers "
                f"the objective by {abs(a['multiplier']):.3g})"
                if a["block"] == "wheel clearance" else a["name"]
                for a in summary.active if a["kind"] == "constraint"]
        lines.append(f"Active bounds (objective: {OBJECTIVE_TEXT[robust]}): " + (act or "none")
                     + (f"; active constraints: {', '.join(cons)}" if cons else ""))
    else:
        lines.append("No bound is active.")
    return "\n".join(lines)
