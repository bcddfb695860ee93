"""Castor stability: every castor's steady state stable in every scenario, its eigenvalue d delta_dot /
d delta <= 0 (the steady solver's, on its contact manifold with the chair's motion prescribed: the castor swings
back to its steady orientation). Not the chair's hands-off stability (that of the whole chair when the
caregiver lets go, `castor_casadi.stability`)."""
from __future__ import annotations

import casadi as ca
import numpy as np

from ..problem import Block


class CastorStability(Block):
    name = "castor stability"
    relaxable = True

    def __init__(self, n_scen: int, castors):
        self.n, self.castors = n_scen, tuple(castors)

    @property
    def key(self):
        return ("CastorStability", self.n, self.castors)

    def build(self, b, ctx):
        tag = (lambda c: "") if len(ctx.castors) == 1 else (lambda c: f"({c})")
        b.con("stable", ca.vertcat(*(ctx.states[c].eigenvalue[s] for s in range(self.n) for c in self.castors)),
              [f"stability{tag(c)}[s{s}] <= 0" for s in range(self.n) for c in self.castors])

    def numbers(self, num, req):
        num.g("stable", -np.inf, 0.0)

    def reason(self, name, side, req):
        return "every castor's steady state stable: d delta_dot/d delta <= 0 (requested)"


def from_plan(plan, value) -> list:
    """The registry's ``castor_stability``: every castor of the chair."""
    return [CastorStability(plan.n_scen, tuple(c.name for c in plan.chair.castors))]
