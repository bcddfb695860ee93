"""The worst straight-line free moment over a cross-slope band, part of the main job's objective
(``--cross-slopes LO:HI``, rad; docs/optimiser.md, "Floors that are not flat").

Per floor surface and each end of the band (the free moment of a straight run is all but linear in the
cross-slope, so its worst case over the band sits at an end), the straight run on the inclined floor's model
(the steady solver's residual of the chair on the floor of that cross-slope, its unknowns w NLP variables), its
M_P at the shared push position, and an epigraph variable t >= |M_P|; the objective adds (t / t_ref)^2,
t_ref the reference chair's worst |M_P| over the same band (pushed from behind), so that it weighs like the
turning effort's squared ratios.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from .. import steady
from ..problem import Block
from .steady_states import floor_pairs, straight_state_bounds

ROWS = ("f_rf", "f_rr", "cross_slope")


class CrossSlopes(Block):
    name = "cross-slope band"
    relaxable = False
    initial_order = 2              # after the push position (its start)

    def __init__(self, structure, surfaces, swivel: str = "multibody"):
        self.structure, self.surfaces, self.swivel = structure, tuple(surfaces), swivel

    @property
    def inclined(self):
        import dataclasses
        return dataclasses.replace(self.structure, floor="inclined")

    @property
    def n(self) -> int:
        return 2 * len(self.surfaces)

    @property
    def key(self):
        return ("CrossSlopes", self.structure, self.n, self.swivel)

    def build(self, b, ctx):
        inc = self.inclined
        fn = steady.functions(inc, self.swivel)
        nw = len(fn.w_names)
        level, layout = ctx.layout, inc.p_layout()
        data = b.par("cs_scenario", len(ROWS) * self.n).reshape((len(ROWS), self.n))
        w_scale = b.par("cs_w_scale", nw)
        t_ref = b.par("cs_ref", 1)
        labels = [f"{sf}, {end}" for sf in self.surfaces for end in ("low", "high")]
        xi = b.var("cs_w", [f"{w}[cross-slope {lab}]" for lab in labels for w in fn.w_names]).reshape((nw, self.n))
        t = b.var("cs_worst", ["worst |M_P| over the cross-slope band"])
        base = ctx.p_of({"kappa": 0.0})
        rows, bounds = [], []
        for k in range(self.n):
            given = {r: data[i, k] for i, r in enumerate(ROWS)} | {"grade": 0.0}
            p = ca.vertcat(*[given[n] if n in given else base[level.index(n)] for n in layout.names])
            w = xi[:, k] * w_scale
            rows.append(fn.residual(w, p))
            M_P = fn.M_P(w, ca.vertcat(*[ctx.b_of(0) if n == "b_P" else p[i] for i, n in enumerate(layout.names)]))
            bounds += [t[0] - M_P, t[0] + M_P]
        b.con("cs_steady", rows, [f"{r}[cross-slope {lab}]" for lab in labels for r in fn.r_names])
        b.con("cs_epigraph", bounds, [f"worst >= {s}M_P[cross-slope {lab}]" for lab in labels for s in ("", "-")])
        b.obj("cross_slopes", (t[0] / t_ref[0]) ** 2)
        b.output("cs_worst", t)

    def numbers(self, num, req):
        lo, hi = req.limits["cross_slopes"]
        num.par("cs_scenario", floor_pairs(req.chair, self.surfaces, lo, hi).ravel())
        names = [n.split("[")[0] for n in num.prob.x_names[num.prob.xslice["cs_w"]]]
        names = names[:len(names) // self.n]
        scale = steady.scale(req.chair, names)
        num.par("cs_w_scale", scale)
        num.par("cs_ref", req.limits["cross_slopes_ref"])
        lo_w, hi_w = straight_state_bounds(names, self.n)
        num.x("cs_w", (lo_w / scale).ravel(), (hi_w / scale).ravel())
        num.x("cs_worst", 0.0, np.inf)
        num.g("cs_epigraph", 0.0, np.inf)

    def initial(self, num, req, start):
        lo, hi = req.limits["cross_slopes"]
        scale = num.p[num.prob.pslice["cs_w_scale"]]
        chair = req.chair.with_(**start.design)
        b = float(start.push[0]) if start.push is not None and start.push.size else chair.body.b_P
        W, worst = [], 0.0
        for sf in self.surfaces:
            for x in (lo, hi):
                ch = chair.on(sf).with_(cross_slope=x, b_P=b)
                try:
                    st = steady.solve(ch, 0.0, branch="trailing", swivel=self.swivel)
                except RuntimeError as exc:
                    return f"the straight run on the cross-slope {x:g} rad did not converge ({sf}): {exc}"
                W.append(steady.root(ch, st, self.swivel) / scale)
                worst = max(worst, abs(st.M_P))
        num.x("cs_w", x0=np.concatenate(W))
        num.x("cs_worst", x0=[worst])
        return None

    def reason(self, name, side, req):
        return "the worst free moment over the cross-slope band (--cross-slopes)"


def from_plan(plan, value) -> list:
    """The registry's ``cross_slopes`` (LO, HI) in rad."""
    import math

    from ...steady import floors
    from ...parameters import ParameterError
    lo, hi = (float(x) for x in value)
    if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi and max(abs(lo), abs(hi)) < math.pi / 4):
        raise ParameterError(f"cross_slopes = ({lo!r}, {hi!r}) rad (--cross-slopes LO:HI); allowed: LO <= HI within "
                             "(-pi/4, pi/4), e.g. -0.02:0.02")
    if plan.chair.load_mode != "shares" and plan.chair.structure.compliant:
        raise ParameterError("cross_slopes: a chair with compliances is not designed")
    plan.limits["cross_slopes"] = (lo, hi)
    ref = plan.extra.reference
    worst = 0.0
    for sf in plan.value("surfaces"):
        runs = floors.straight_runs(ref.on(sf), [floors.Floor("lo", 0.0, lo), floors.Floor("hi", 0.0, hi)],
                                    branch="trailing")
        worst = max([worst] + [abs(r.M_P) for r in runs])
    plan.limits["cross_slopes_ref"] = max(worst, 1e-3)
    return [CrossSlopes(plan.chair.structure, plan.value("surfaces"), plan.value("swivel"))]
