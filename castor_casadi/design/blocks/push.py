"""Caregiver (push) position: b_P, one shared by every scenario or one per scenario, between the least
position (the outermost fixed wheel's b, b_r1, or beside the chair: b_r1 + a clearance) and the bar's
length; "fixed": the chair's own b_P."""
from __future__ import annotations

import numpy as np

from ..problem import Block

PUSH_MODES = ("shared", "per_scenario")


class Push(Block):
    name = "caregiver position"
    relaxable = True           # its physical bounds, when naming the blocks of an infeasible request
    initial_order = 1          # after the steady states (it uses their F_P and M'_P)

    def __init__(self, mode: str, n_scen: int):
        self.mode, self.n = mode, n_scen          # mode: "fixed", "shared", "per_scenario"

    @property
    def size(self):
        return {"fixed": 0, "shared": 1, "per_scenario": self.n}[self.mode]

    @property
    def key(self):
        return ("Push", self.mode, self.size)

    def build(self, b, ctx):
        names = ["b_P"] if self.mode == "shared" else [f"b_P[s{s}]" for s in range(self.size)]
        push = b.var("push", names)
        base = ctx.base
        ctx.push = push
        if self.mode == "shared":            # weight * b_P: 0 normally, -1 finds the farthest push position
            weight = b.par("push_weight", 1)
            b.obj("push_position", weight[0] * push[0])
        i = ctx.index("b_P")
        ctx.b_of = (lambda s: base[i]) if self.mode == "fixed" else \
            (lambda s: push[0]) if self.mode == "shared" else (lambda s: push[s])

    def numbers(self, num, req):
        if self.size:
            num.x("push", req.b_lo, req.bar)
        if self.mode == "shared":
            num.par("push_weight", 0.0)

    def reason(self, name, side, req):
        if side == "upper":
            return f"the end of the push bar, {req.bar:g} m from the symmetry plane (physical limit)"
        gap = req.b_lo - req.b_wheel
        if "b_P" in req.reasons:
            return req.reasons["b_P"] + " (physical limit)"
        if gap > 0:
            return (f"the caregiver stands beside the chair: b_P >= b_r1 + {gap:.3g} m = {req.b_lo:.4g} m "
                    "(physical limit)")
        return f"the rear wheel b_r1 = {req.b_wheel:g} m (physical limit: the bar starts there)"

    def initial(self, num, req, start):
        """x0: the least-squares push location of the initial states (shared) or each scenario's
        zero-moment location M'_{-P}/F_P (per scenario, or shared with zero_moment_start)."""
        if not self.size:
            start.push = np.array([req.chair.body.b_P])
            return
        F_P, M_m = start.F_P, -start.M_prime_P                      # M'_{-P} = -M'_P
        wt = np.array([s.weight for s in req.scenarios])
        with np.errstate(divide="ignore", invalid="ignore"):
            b_zero = np.clip(np.where(F_P != 0, M_m / np.where(F_P != 0, F_P, 1), req.bar), req.b_lo, req.bar)
        if self.mode == "shared":
            den = np.sum(wt * F_P ** 2)
            b = np.sum(wt * F_P * M_m) / den if den > 0 else req.b_lo
            x0 = [float(np.clip(b, req.b_lo, req.bar))] if not req.zero_moment_start else [b_zero.max()]
        else:
            x0 = b_zero
        start.push = np.asarray(x0, float)
        num.x("push", x0=x0)
