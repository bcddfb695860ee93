"""The main job's trade-off front: the least turning effort at `over` = eps (design/objectives/turning_effort.py).

An epsilon constraint on the push position b_P, or on one free design variable, for n values of eps, each
solve warm-started from its neighbour (continuation outwards from the chosen design, the same solver). For
b_P eps spans the push positions the other blocks allow, from b_lo to the farthest feasible b_P (the same
NLP with the objective -b_P); for a design variable its bounds, and a direction of the continuation ends at
its first infeasible eps. Points whose solve does not converge within CONSTRAINT_TOL are left out. Each
point's turning effort is re-evaluated by root solves over the band (as `summary.turning_effort`),
sqrt(mean over the floors of the squared ratio).
"""
from __future__ import annotations

import numpy as np

from . import problem as _problem
from . import verify


def front(r, req, n, reference, surfaces, curvature_band, over="b_P"):
    """The points (sorted by eps) and the range of eps (module docstring)."""
    from .summary import band, moment_curve, rms
    prob, base = r.prob, r.num
    names = prob.x_names[prob.xslice["design"]]
    if over == "b_P":
        index = prob.xslice["push"].start
        far = base.copy()
        far.par("push_weight", -1.0)
        far.par("te_weight", 0.0)
        sol = _problem.solve(prob, far, r.sol.x)
        viol, _ = verify.violation(sol.x, sol.g, far, (r.x_names, r.g_names))
        lo = req.b_lo
        hi = float(sol.x[index]) if sol.status in verify.SUCCESS_STATUSES and viol <= verify.CONSTRAINT_TOL \
            else req.bar
        stop_on_failure = False
    else:
        index = prob.xslice["design"].start + names.index(over)
        entry = next(e for e, nm in req.names.items() if nm == over)
        lo, hi = req.box[entry]
        stop_on_failure = True
    chosen = float(r.sol.x[index])
    eps = [e for e in np.linspace(lo, hi, n) if abs(e - chosen) > 1e-6 * (1 + abs(hi))]
    up = sorted(e for e in eps if e > chosen)
    down = sorted((e for e in eps if e < chosen), reverse=True)
    k = band(curvature_band)
    ref = {sf: rms(moment_curve(reference, sf, k, req.swivel)) for sf in surfaces}
    points = [_point(r, req, r.sol, over, names, True, ref, surfaces, k)]
    for branch in (up, down):
        x = r.sol.x
        for e in branch:
            num = base.copy()
            num.lbx[index] = num.ubx[index] = e
            sol = _problem.solve(prob, num, x)
            viol, _ = verify.violation(sol.x, sol.g, num, (r.x_names, r.g_names))
            if sol.status in verify.SUCCESS_STATUSES and viol <= verify.CONSTRAINT_TOL:
                points.append(_point(r, req, sol, over, names, False, ref, surfaces, k))
                x = sol.x
            elif stop_on_failure:
                break
    return sorted(points, key=lambda p: p["objectives"][over]), (lo, hi)


def design_dict(r, sol) -> dict:
    """The free design variables (the request's names) and b_P of a solution."""
    names = r.prob.x_names[r.prob.xslice["design"]]
    return {n: float(v) for n, v in zip(names, sol.x[r.prob.xslice["design"]])} | {
        "b_P": float(sol.x[r.prob.xslice["push"]][0])}


def design_chair(req, design: dict):
    """The chair of a front point's design (names as the request gave them, and b_P)."""
    back = {nm: e for e, nm in req.names.items()}
    return req.chair.with_(**{back.get(n, n): v for n, v in design.items() if n != "b_P"}, b_P=design["b_P"])


def _point(r, req, sol, over, names, chosen, ref_rms, surfaces, kappa):
    """One Pareto point; ref_rms: the reference chair's RMS of M_P per floor (as in summary.turning_effort)."""
    from .summary import moment_curve, rms
    design = {n: float(v) for n, v in zip(names, sol.x[r.prob.xslice["design"]])}
    b = float(sol.x[r.prob.xslice["push"]][0])
    back = {nm: e for e, nm in req.names.items()}
    chair = req.chair.with_(**{back.get(n, n): v for n, v in design.items()}, b_P=b)
    ratios = [rms(moment_curve(chair, sf, kappa, req.swivel)) / ref_rms[sf] for sf in surfaces]
    value = b if over == "b_P" else design[over]
    return {"objectives": {"turning_effort": float(np.sqrt(np.mean(np.square(ratios)))), over: value},
            "design": design | {"b_P": b}, "chosen": chosen,
            "turning_effort_per_floor": dict(zip(surfaces, ratios))}


def hands_off_block(r):
    """(index, block) of the run's hands-off stability block, or (None, None)."""
    from .blocks.hands_off import HandsOff
    return next(((k, b) for k, b in enumerate(r.blocks) if isinstance(b, HandsOff)), (None, None))


def _solved(r, num, x0):
    sol = _problem.solve(r.prob, num, x0)
    viol, _ = verify.violation(sol.x, sol.g, num, (r.x_names, r.g_names))
    return sol if sol.status in verify.SUCCESS_STATUSES and viol <= verify.CONSTRAINT_TOL else None


def unconstrained(r):
    """The main job's optimum without the hands-off constraint (its slope rows relaxed, warm-started from
    the optimum), or None when it does not converge."""
    k, block = hands_off_block(r)
    num = r.num.copy()
    block.relax(num, k)
    return _solved(r, num, r.sol.x)


def stability_front(r, req, n, reference, surfaces, curvature_band, band, free_sol=None):
    """The trade-off front turning effort against the lowest hands-off-stable speed: the epsilon constraint
    "stable from eps" for n - 1 values of eps from the band's bottom up to the unconstrained design's lowest
    stable speed (at most the band's top), continuation outwards from the chosen design (the same solver),
    and the unconstrained design; each point's turning effort re-evaluated by root solves and its lowest
    stable speed by the eigenvalues (design.hands_off.lowest_stable_speed). Returns (points sorted by the
    lowest stable speed, the unconstrained point or None)."""
    from .blocks.hands_off import SPEED_MARGIN
    from .hands_off import criterion_speed, lowest_stable_speed
    from .summary import band as curvatures
    from .summary import moment_curve, rms
    k_block, block = hands_off_block(r)
    names = r.prob.x_names[r.prob.xslice["design"]]
    kap = curvatures(curvature_band)
    ref = {sf: rms(moment_curve(reference, sf, kap, req.swivel)) for sf in surfaces}
    V0, top = req.limits["stable_from"], req.limits["hands_off_speeds"][1]

    def point(sol, eps, chosen=False, free=False):
        """A front point; its lowest stable speed by the eigenvalues for the chosen and the unconstrained
        design, by the criterion (5e-4 relative of the eigenvalues' for the default design) for the others."""
        p = _point(r, req, sol, "b_P", names, chosen, ref, surfaces, kap)
        chair = design_chair(req, p["design"])
        exact = chosen or free
        low = (lowest_stable_speed if exact else criterion_speed)(chair, surfaces, band, req.swivel)
        p["objectives"] = {"turning_effort": p["objectives"]["turning_effort"], "stable_from": low}
        p |= {"requested": eps, "unconstrained": free, "stable_from_by": "eigenvalues" if exact else "criterion"}
        return p
    free_sol = unconstrained(r) if free_sol is None else free_sol
    eps_top = band[1]
    points, xs = [point(r.sol, V0, chosen=True)], []
    if free_sol is not None:            # the front runs up to where the unconstrained design is stable
        low = criterion_speed(design_chair(req, design_dict(r, free_sol)), surfaces, band, req.swivel)
        eps_top = band[1] if low is None else min(band[1], low)
    eps = [e for e in np.linspace(band[0], eps_top, max(n - 1, 2)) if abs(e - V0) > 1e-6 and e < top]
    for branch in (sorted(e for e in eps if e > V0), sorted((e for e in eps if e < V0), reverse=True)):
        x = r.sol.x
        for e in branch:
            num = r.num.copy()
            block.set_speeds(num, req, e * (1 - SPEED_MARGIN), top)
            sol = _solved(r, num, x)
            if sol is None:
                break
            points.append(point(sol, e))
            xs.append(sol)
            x = sol.x
    # the unconstrained optimum: relaxed from the chosen design, or from a constrained point that does better
    # (the relaxed problem has local minima)
    for sol in sorted(xs, key=lambda s: s.f)[:1]:
        if free_sol is None or sol.f < free_sol.f:
            num = r.num.copy()
            block.relax(num, k_block)
            better = _solved(r, num, sol.x)
            if better is not None and (free_sol is None or better.f < free_sol.f):
                free_sol = better
    free_pt = point(free_sol, None, free=True) if free_sol is not None else None
    if free_pt is not None:
        points.append(free_pt)
    key = (lambda p: (p["objectives"]["stable_from"] is None, p["objectives"]["stable_from"] or 0.0))
    return sorted(points, key=key), free_pt, free_sol
