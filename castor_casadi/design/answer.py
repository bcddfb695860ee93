"""The designer's answer beyond the optimum (issue 19; docs/design_report.md): the sections of the main
job's verdict and report that judge the chosen design as it will be built and used, each JSON-ready.

- `stability`: hands-off stability over the speed band for the design and the reference chair
  (design/hands_off.py), the cost of the stability constraint against the unconstrained design and the
  trade-off front (design/pareto.py `stability_front`);
- `flutter`: the flutter speed of the design and the reference castor with realistic masses, tyres and
  mounts, and the swivel damping that moves it above 3 m/s (castor_casadi.stability.flutter);
- `slopes`: the straight line on cross-slopes and a ramp (castor_casadi.steady.floors), design against reference;
- the tolerance verdict (design/adjustment.py) and the occupant (design/occupant.py);
- `bounds`: every bound of the problem with the rule behind it;
- `leaves_out`: what the model does not know, derived from what the project models today.
"""
from __future__ import annotations

import math

import numpy as np


def _floor_json(fs) -> dict:
    return fs.as_json()


def stability(plan, run, req, res, reference, surfaces, band, design_effort: dict, front_points: int = 0) -> dict:
    """Hands-off stability of the design and the reference chair on every floor (eigenvalues over the band,
    realistic castor masses), the requested constraint, whether it holds, and its cost (module docstring).
    Springs-mode chairs are not analysed (the note says why)."""
    from . import hands_off, pareto
    from .summary import turning_effort
    design = res.chair
    why = hands_off.analysable(design)
    V = plan.limits.get("stable_from")
    out = {"speeds": list(band), "stable_from": {"requested": V, "margin": None, "holds": None},
           "note": why or plan.limits.get("hands_off_note", "")}
    if why:
        return out | {"critical_speeds": {}, "growth_rate": {}, "e_folding_time": {}, "reference": {}, "front": []}
    swivel = plan.value("swivel")
    v_design = design.use.v_wc
    mine = {sf: hands_off.analyse(design, sf, band, v_design, swivel) for sf in surfaces}
    theirs = {sf: hands_off.analyse(reference, sf, band, v_design, swivel) for sf in surfaces}
    out |= _numbers(mine) | {"reference": _numbers(theirs)}
    out["floors"] = {sf: _floor_json(fs) for sf, fs in mine.items()}
    out["reference"]["floors"] = {sf: _floor_json(fs) for sf, fs in theirs.items()}
    lowest = _lowest(mine)
    out["lowest_stable_speed"] = lowest
    out["reference"]["lowest_stable_speed"] = _lowest(theirs)
    k, block = pareto.hands_off_block(run)
    if block is not None:
        from .blocks.hands_off import SPEED_MARGIN
        holds = lowest is not None and lowest <= V + 1e-9
        out["stable_from"] = {"requested": V, "margin": SPEED_MARGIN, "holds": holds,
                              "lowest_stable_speed": lowest,
                              "by": None if holds or lowest is None else lowest - V}
        free = pareto.unconstrained(run)
        if front_points:
            front, free_pt, free = pareto.stability_front(run, req, front_points, reference, surfaces,
                                                          plan.value("curvature_band"), band, free)
        else:
            front, free_pt = [], None
        if free is not None:
            d = pareto.design_dict(run, free)
            chair = pareto.design_chair(req, d)
            effort = {sf: turning_effort(chair, reference, sf, plan.value("curvature_band"), swivel=swivel)
                      for sf in surfaces}
            low = free_pt["objectives"]["stable_from"] if free_pt else hands_off.lowest_stable_speed(
                chair, surfaces, band, swivel)
            out["unconstrained"] = {"design": d, "turning_effort": effort, "lowest_stable_speed": low,
                                    "rms_M_P": _rms(chair, surfaces, plan.value("curvature_band"), swivel)}
        out["front"] = front
        out["cost"] = _cost(out, design, design_effort, surfaces, plan, swivel)
    else:
        out["front"] = []
        out["stable_from"] = {"requested": None, "margin": None, "holds": None, "lowest_stable_speed": lowest,
                              "by": None}
    return out


def _numbers(floors: dict) -> dict:
    return {"critical_speeds": {sf: [c.as_json() for c in fs.critical_speeds] for sf, fs in floors.items()},
            "growth_rate": {sf: fs.growth_rate for sf, fs in floors.items()},
            "e_folding_time": {sf: fs.e_folding_time for sf, fs in floors.items()}}


def _lowest(floors: dict):
    """The lowest speed from which the chair is stable on every floor up to the band's top (None: not)."""
    values = [fs.stable_from for fs in floors.values()]
    if any(v is None or (isinstance(v, float) and math.isnan(v)) for v in values):
        return None
    return max(values)


def _rms(chair, surfaces, curvature_band, swivel) -> dict:
    from .summary import band, moment_curve, rms
    k = band(curvature_band)
    return {sf: rms(moment_curve(chair, sf, k, swivel)) for sf in surfaces}


def _cost(out, design, design_effort, surfaces, plan, swivel) -> dict:
    """The turning effort and the RMS free moment over the band of the design against the unconstrained
    design (what hands-off stability costs)."""
    free = out.get("unconstrained")
    if free is None:
        return {}
    mine = _rms(design, surfaces, plan.value("curvature_band"), swivel)
    return {"turning_effort": {sf: {"design": design_effort[sf], "unconstrained": free["turning_effort"][sf]}
                               for sf in surfaces},
            "rms_M_P": {sf: {"design": mine[sf], "unconstrained": free["rms_M_P"][sf]} for sf in surfaces}}


# --- flutter ------------------------------------------------------------------------------------------
#: speeds of the flutter line's bracket (0.1 m/s to the target) and of its damping check
FLUTTER_POINTS = 13


def realistic_castors(chair, castors):
    """``chair`` with the castors ``castors`` given realistic masses, solid tyres that slip and relax, sprung
    stem mounts, the fork's offset centre of mass and bearing damping (castor_casadi.stability `--castor-masses
    realistic --tyres realistic`, on these castors only: on the test rig, the chair held on its path, each
    castor's swivel modes are its own)."""
    from ..stability.masses import castor_masses
    from ..stability.tyres import castor_compliances
    chair = chair.without_compliances()
    masses = {f"{c}.{k}": v for c in castors for k, v in castor_masses(chair.component(c).r_w,
                                                                          chair.component(c).L_df).items()}
    chair = chair.with_(**masses)
    loads = chair.rest_loads()
    g = chair.environment.g
    tyres = {}
    for c in castors:
        k = chair.component(c)
        tyres |= {f"{c}.{x}": v for x, v in castor_compliances(k, loads[c] + (k.m_f + k.m_w) * g).items()}
    return chair.with_(**tyres)


def flutter(design, reference, castors, target: float = 3.0) -> dict:
    """The flutter line: the castors ``castors`` of each chair with realistic masses, tyres and mounts
    (`realistic_castors`), on the test rig: their flutter speeds over 0.1 m/s to ``target`` (bracketed on
    FLUTTER_POINTS speeds, located to 1e-6), the onset (None: none), and for the design the swivel damping
    c_delta (those castors alike) that keeps them from fluttering up to ``target`` (`damping_for`)."""
    from ..stability import flutter as fl
    from ..stability.tyres import SWIVEL_DAMPING
    out = {"target": target, "c_delta": SWIVEL_DAMPING}
    if design.load_mode != "shares":
        return out | {"note": f"chair {design.name} is in load mode {design.load_mode}: castors with compliances "
                              "are analysed in load mode shares only (castor_casadi.stability)"}
    for name, chair in (("design", design), ("reference", reference)):
        ch = realistic_castors(chair, castors)
        found = fl.flutter_speeds(ch, np.linspace(0.1, target, FLUTTER_POINTS), caregiver="constraint", tol=1e-6)
        onset = [f for f in found if f.direction == "onset"]
        low = max(fl.growth(fl.modes_at(ch, 0.1, caregiver="constraint")[0], c) for c in castors)
        out[name] = {"flutter_speeds": [f.as_json() for f in found], "onset": onset[0].speed if onset else None,
                     "flutters_at_lowest": bool(low > 0),
                     "frequency": onset[0].frequency if onset else None,
                     "c_delta_for_target": damping_for(ch, target, castors=castors) if name == "design" else None}
    return out


def damping_for(chair, target: float, tol: float = 2e-2, c_max: float = 10.0, castors=None):
    """The least swivel damping c_delta (N m s/rad, every castor alike) at which no castor flutters at any of
    FLUTTER_POINTS speeds from 5 % of ``target`` to ``target`` (bisection to ``tol`` relative; None: not
    even ``c_max``): stability.flutter.damping_for on a coarser check."""
    from ..stability import flutter as fl
    speeds = np.linspace(0.05 * target, target, FLUTTER_POINTS)
    names = tuple(k.name for k in chair.castors) if castors is None else tuple(castors)

    def fine(c):
        return not fl.flutter_band(chair.with_(**{f"{k}.c_delta": c for k in names}), speeds)
    c0 = max(chair.component(k).c_delta for k in names)
    if fine(c0):
        return c0
    lo, hi = c0, max(2 * c0, 1e-3)
    while not fine(hi):
        if hi >= c_max:
            return None
        lo, hi = hi, min(4 * hi, c_max)
    while hi - lo > tol * hi:
        mid = math.sqrt(lo * hi) if lo > 0 else 0.5 * hi
        lo, hi = (lo, mid) if fine(mid) else (mid, hi)
    return hi


# --- slopes -------------------------------------------------------------------------------------------
def slopes(design, reference, surfaces, floors=None) -> list:
    """The straight line on each floor of ``floors`` (default castor_casadi.steady.floors.FLOORS: +-2 % cross-slope,
    a 1:12 ramp up) and surface, for the design at its chosen push position and the reference chair pushed
    from behind (b_P = 0): one JSON entry each with numeric grade and cross_slope."""
    from ..steady import floors as fl
    floors = fl.FLOORS if floors is None else floors
    out = []
    for sf in surfaces:
        mine = fl.straight_runs(design.on(sf), floors, branch="trailing")
        theirs = fl.straight_runs(reference.on(sf), floors, branch="trailing")
        for a, b in zip(mine, theirs):
            out.append({"surface": sf, "curvature": 0.0, "floor": a.floor.name, "grade": a.floor.grade,
                        "cross_slope": a.floor.cross_slope, "M_P": a.M_P, "F_P": a.F_P, "M_prime_P": a.M_prime_P,
                        "b_P_chosen": a.b_P, "b_P_zero": a.b_P_zero, "reference_M_P": b.M_P,
                        "reference_b_P": b.b_P, "reference_b_P_zero": b.b_P_zero, "note": a.note})
    return out


# --- the bounds -----------------------------------------------------------------------------------------
def bounds(plan, req) -> list:
    """Every bound of the request with its reason: the free geometry's (design/bounds.py or --bound), the
    push position's and the constraints' limits."""
    from .blocks.push import Push
    out = []
    for e in plan.entries:
        lo, hi = plan.box[e]
        reason = plan.reasons.get(e, "")
        out += [{"name": plan.names[e], "side": "lower", "value": lo, "reason": reason},
                {"name": plan.names[e], "side": "upper", "value": hi, "reason": reason}]
    if plan.push_mode != "fixed":
        push = Push(plan.push_mode, plan.n_scen)
        out += [{"name": "b_P", "side": "lower", "value": plan.b_lo, "reason": push.reason("b_P", "lower", req)},
                {"name": "b_P", "side": "upper", "value": plan.b_hi, "reason": push.reason("b_P", "upper", req)}]
    if "wheel_clearance" in plan.limits:
        from .blocks.clearance import WheelClearance
        out.append({"name": "wheel's top below D", "side": "lower", "value": plan.limits["wheel_clearance"],
                    "reason": WheelClearance(0, ()).reason("", "lower", req)})
    if "stable_from" in plan.limits:
        from .blocks.hands_off import HandsOff
        out.append({"name": "stable_from", "side": "lower", "value": plan.limits["stable_from"],
                    "reason": HandsOff(plan.chair.structure, ()).reason("dM'_P", "lower", req)})
    out.append({"name": "T_n (every castor)", "side": "lower", "value": plan.value("min_trail"),
                "reason": "the castor must trail its swivel axis: the normal trail (moment arm of F_t about the "
                          "axis) at least min_trail in every scenario (--min-trail)"})
    return out


# --- what the model leaves out -------------------------------------------------------------------------
def leaves_out(chair) -> list:
    """What the model does not know, one line each, from what the project models today: a later capability
    removes its line (each test below asks the project, not a list kept by hand)."""
    from ..stability.linear import CAREGIVERS
    from .builder import STEADY_COMPLIANCES
    lines = ["the objective judges steady motions only (straight runs and steady turns at constant speed): "
             "starting, stopping and the castor's swing from rest are judged only by the start-up barrier "
             "(--max-barrier) and by `simulate`"]
    if not STEADY_COMPLIANCES:
        lines.append("the design's steady states have rigid tyres that do not slip and rigid mounts (tyre slip, "
                     "relaxation and mount compliance enter the flutter line only)")
    if not any(c not in ("free", "constraint") for c in CAREGIVERS):
        lines.append("the caregiver's arms are not modelled: hands-off stability is that of a chair pushed by a "
                     "constant force and not steered, the worst case; real arms resist yaw")
    if chair.load_mode == "shares":
        lines.append("the loads are the thesis's shares: the occupant's weight does not move to the outer or "
                     "downhill wheels (a springs-mode chair file has load transfer)")
    if not _turns_on_slopes():
        lines.append("slopes are judged in a straight line only (a steady turn on a slope is not a steady state)")
    lines += ["the floor is a plane with the constant rolling resistance of Table I's two surfaces (no kerbs, "
              "thresholds or uneven ground)",
              "the occupant is one rigid body that does not shift or propel the chair",
              "the whole chair is not validated against measurements: the journal paper (Leeuwis et al. 2024) "
              "checks the castor's lateral-force law on a rig"]
    return lines


def _turns_on_slopes() -> bool:
    from ..steady import floors
    return bool(getattr(floors, "TURNS_ON_SLOPES", False))


# --- all of it ------------------------------------------------------------------------------------------
def evaluate(plan, run, req, res, summary, timings: dict) -> dict:
    """Every section of the answer for the main job's chosen design (module docstring); the time of each
    goes into ``timings``."""
    import time
    from . import adjustment, occupant
    from .chairs import reference_of
    v = plan.values
    surfaces = tuple(v["surfaces"])
    design, reference = res.chair, summary.reference_chair
    band = plan.limits.get("speed_band", tuple(v["speeds"]))
    out = {}
    t = time.perf_counter()

    def lap(name):
        nonlocal t
        now = time.perf_counter()
        timings[name] = now - t
        t = now
    out["bounds"] = bounds(plan, req)
    out["stability"] = stability(plan, run, req, res, reference, surfaces, band, summary.turning_effort,
                                 int(v["stability_points"]))
    lap("hands-off stability")
    tol = adjustment.tolerances(*v["tolerances"])
    plan.limits["tolerances"] = tol
    out["tolerance_verdict"] = adjustment.verdict(design, reference_of(plan.chair, plan.modified), plan.modified,
                                                  surfaces, tol, swivel=v["swivel"])
    lap("tolerance verdict")
    out["occupant"] = [c.as_json() for c in occupant.sensitivity(design, surfaces, v["swivel"])]
    out["occupant_sentence"] = occupant.sentence(occupant.sensitivity(design, surfaces, v["swivel"]), surfaces)
    lap("occupant")
    out["slopes"] = slopes(design, reference, surfaces)
    lap("slopes")
    out["flutter"] = flutter(design, reference, plan.modified) if v["flutter"] else {}
    lap("flutter")
    out["leaves_out"] = leaves_out(design)
    return out


# --- the verdict's lines ----------------------------------------------------------------------------------
def _speed(v):
    return "-" if v is None else f"{v:.3g} m/s"


def stability_line(st: dict, v_wc: float) -> str:
    """Hands-off stability in words: whether the request holds, by how much it fails, what it costs."""
    if st.get("note") and not st.get("growth_rate"):
        return f"Hands-off stability is not analysed: {st['note']}."
    floors = st["floors"]
    def side(c):
        return "stable above" if c["stabilising"] else "unstable above"
    crit = "; ".join(f"{sf}: " + (", ".join(f"{c['speed']:.3f} m/s ({side(c)})" for c in fs["critical_speeds"])
                                  or "none in the band") for sf, fs in floors.items())
    g = st["growth_rate"]
    at = "; ".join(f"{sf}: {'decays' if g[sf] < 0 else 'grows'} at {abs(g[sf]):.3g} 1/s, e-folding time "
                   f"{st['e_folding_time'][sf]:.3g} s" for sf in g)
    ref = st["reference"]
    lowest = st["lowest_stable_speed"]
    sf = st["stable_from"]
    band = st["speeds"]
    head = ("Hands-off (pushed by a constant force, not steered; realistic castor masses), over "
            f"{band[0]:g}-{band[1]:g} m/s: critical speeds {crit}; at the design speed {v_wc:g} m/s a disturbance "
            f"{at}. ")
    if sf["requested"] is not None:
        if sf["holds"]:
            head += (f"The requested stability from {sf['requested']:g} m/s holds: stable from {_speed(lowest)} to "
                     f"{band[1]:g} m/s on every floor.")
        else:
            head += (f"The requested stability from {sf['requested']:g} m/s does NOT hold: stable only from "
                     f"{_speed(lowest)}" + (f", {sf['by']:.3g} m/s too high." if sf["by"] is not None else "."))
        free, cost = st.get("unconstrained"), st.get("cost", {})
        if free and cost:
            te = cost["turning_effort"]
            rm = cost["rms_M_P"]
            head += (" It costs turning effort: " + ", ".join(
                f"{x['design']:.3g}x instead of {x['unconstrained']:.3g}x on {k}" for k, x in te.items())
                + " (RMS free moment over the band " + ", ".join(
                f"{x['design']:.3g} instead of {x['unconstrained']:.3g} N m" for x in rm.values())
                + f") against the design without the constraint, which is stable only from "
                  f"{_speed(free['lowest_stable_speed'])}.")
    else:
        state = ("stable at the design speed" if lowest is not None and lowest <= v_wc else
                 "UNSTABLE at the design speed: the chair turns away by itself")
        head += (f"Not constrained (--stable-from off): the design is stable from {_speed(lowest)}, {state}.")
    head += (" The reference chair is stable from " + _speed(ref.get("lowest_stable_speed")) + " (growth "
             + ", ".join(f"{v:.3g} 1/s on {k}" for k, v in ref["growth_rate"].items()) + f" at {v_wc:g} m/s).")
    return head


def tolerance_line(tv: dict) -> str:
    from .adjustment import adjustment_text
    from .tolerance import DEG
    ang, lng = tv["tolerances"]["angle"] / DEG, 1e3 * tv["tolerances"]["length"]
    spread = ", ".join(f"±{tv['spread_95'][sf]:.2f} N m on {sf}" for sf in tv["spread_95"])
    up = ", ".join(f"{abs(tv['upright_straight_moment'][sf]):.2f} N m on {sf}" for sf in tv["upright_straight_moment"])
    worse = [sf for sf, x in tv["exceeds"].items() if x]
    gain = (f"larger than the design's gain on {', '.join(worse)}: a chair built within these tolerances may need "
            "more straight-line moment than an upright castor" if worse else
            "within the design's gain on every floor")
    adj = tv["adjustment"]
    res = ", ".join(f"{adj['residual_95'][sf]:.2f} N m on {sf}" for sf in adj["residual_95"])
    return (f"Built to the workshop's ±{ang:.2g}° and ±{lng:.2g} mm, 95 % of the chairs need a straight-line free "
            f"moment within {spread}, against the {up} an upright castor needs pushed from the side at the same "
            f"b_P: the tolerance band is {gain}. After assembly the fitter nulls it by setting "
            f"{adjustment_text(adj)}; the free moment left is at most {res} (95 %, solved exactly).")


def slopes_line(runs: list) -> str:
    cross = [r for r in runs if r["cross_slope"] != 0 and r["grade"] == 0]
    ramp = [r for r in runs if r["grade"] > 0]
    parts = []
    for sf in dict.fromkeys(r["surface"] for r in cross):
        rs = [r for r in cross if r["surface"] == sf]
        parts.append(f"on {sf}: " + "; ".join(
            f"{r['floor'].replace('cross-slope ', '')}: {r['M_P']:+.2f} N m with the design at b_P = "
            f"{r['b_P_chosen']:.3f} m, {r['reference_M_P']:+.2f} N m with the reference chair pushed from behind"
            for r in rs))
    text = "On a 2 % cross-slope the caregiver holds " + " | ".join(parts) + "."
    if ramp:
        text += " Up a 1:12 ramp: " + "; ".join(
            f"{r['surface']}: F_P = {r['F_P']:.1f} N, M_P = {r['M_P']:+.2f} N m (reference {r['reference_M_P']:+.2f} "
            "N m)" for r in ramp) + "."
    notes = {r["note"] for r in runs if r["note"]}
    if notes:
        text += " Note: " + " ".join(notes)
    return text


def flutter_line(fl: dict) -> str:
    if not fl:
        return ""
    if "note" in fl:
        return f"Flutter is not analysed: {fl['note']}."
    d, r = fl["design"], fl["reference"]
    c = d["c_delta_for_target"]

    def when(x):
        if x["onset"] is not None and not x.get("flutters_at_lowest"):
            return f"from {x['onset']:.3g} m/s" + (f" ({x['frequency']:.3g} Hz)" if x["frequency"] else "")
        if x.get("flutters_at_lowest"):
            return f"already at 0.1 m/s (over the whole range to {fl['target']:g} m/s unless it recovers)"
        return f"not below {fl['target']:g} m/s"
    fluttering = d["onset"] is not None or d.get("flutters_at_lowest")
    damp = (f"a swivel damping c_delta = {c:.2g} N m s/rad (the bearing's {fl['c_delta']:g}) keeps it from "
            f"fluttering up to {fl['target']:g} m/s" if c is not None and fluttering else
            "no swivel damping up to 10 N m s/rad moves it above the target" if c is None else "")
    onset, ref = when(d), when(r)
    return (f"Flutter (realistic castor masses, solid tyres that slip and relax, sprung stem mounts; the chair held "
            f"on its path): the design's castor flutters {onset}, the reference castor {ref}"
            + (f"; {damp}." if damp else "."))


def lines(answer: dict, v_wc: float) -> list:
    """The verdict's lines of the answer (each section in words)."""
    out = []
    if "stability" in answer:
        out.append(stability_line(answer["stability"], v_wc))
    if "tolerance_verdict" in answer:
        out.append(tolerance_line(answer["tolerance_verdict"]))
    if "occupant_sentence" in answer:
        out.append("Who sits in the chair: " + answer["occupant_sentence"] + ".")
    if answer.get("slopes"):
        out.append(slopes_line(answer["slopes"]))
    if answer.get("flutter"):
        out.append(flutter_line(answer["flutter"]))
    if answer.get("leaves_out"):
        out.append("What the model leaves out: " + "; ".join(answer["leaves_out"]) + ".")
    return out
