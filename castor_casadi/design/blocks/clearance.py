"""Wheel clearance under the frame, per modified castor: over a whole swivel turn the highest point of the
castor tyre stays at least ``wheel_clearance`` (m) below the level of the castor's connection D to the
frame, or the wheel hits the frame at D when it swivels. z is down in N and the chair's pitch is frozen,
so D's level is its z:

    h(delta_j) = z_top(delta_j) - z_D >= wheel_clearance   at the sampled swivel angles delta_j.

The highest point comes from the model's kinematics (`bindings.castor_kinematics`): it is the tyre's
lowest point (`mechanics.wheel.contact_point`) seen from above, n -> -n and l -> -l, i.e. the wheel centre r_A
plus (r_w - r_c) along the wheel plane's most-upward unit vector and r_c up (a torus tyre's crown; r_c = 0:
the thesis's disc, whose top is r_w from A). The castor's own frame: its castor view (design/chairs.py).
"""
from __future__ import annotations

import functools

import casadi as ca
import numpy as np

from ...parameters import N_P, P_NAMES, Parameters
from ..problem import Block
from ..statics import swivel_grid

#: Default least gap (m) between the wheel's top and the level of D (docs/optimiser.md, "Buildable geometry").
WHEEL_CLEARANCE = 0.01
#: The design report flags a least gap (on 360 swivel angles) below WHEEL_CLEARANCE - FLAG_TOL (m): the NLP
#: samples n_swivel angles and between them the gap may be a little smaller (1 um for the default design).
FLAG_TOL = 1e-4


@functools.lru_cache(maxsize=None)
def wheel_top_function() -> ca.Function:
    """(q, p) -> r_top, the highest point of the castor tyre, and r_D (N components, m)."""
    from ...layout import Q
    from ...bindings import castor_kinematics   # the symbolic model: only when built
    from ...mechanics.wheel import contact_point
    q, qd, p = ca.SX.sym("q", len(Q)), ca.SX.sym("qd", len(Q)), ca.SX.sym("p", N_P)
    P = {n: p[i] for i, n in enumerate(P_NAMES)}
    k = castor_kinematics(q, qd, P)
    top = contact_point(k.r_A, -k.l, k.s, -k.n, P["r_w"], P["r_c"])
    return ca.Function("wheel_top", [q, p], [top, k.r_D], ["q", "p"], ["r_top", "r_D"])


@functools.lru_cache(maxsize=None)
def clearance_function() -> ca.Function:
    """(delta, p) -> h = z_top - z_D (m; positive: the wheel's top is below D). The castor is rigid
    relative to D at a given swivel angle and the wheel's spin moves no point of the tyre's surface, so
    x_B, y_B, zeta_z, theta and z_D cancel in h and are set to 0."""
    from ...layout import Q
    delta, p = ca.SX.sym("delta"), ca.SX.sym("p", N_P)
    q = [0.0] * len(Q)
    q[Q.index("delta")] = delta
    top, r_D = wheel_top_function()(ca.vertcat(*q), p)
    return ca.Function("wheel_clearance", [delta, p], [top[2] - r_D[2]], ["delta", "p"], ["h"], {"cse": True})


def wheel_clearance(params: Parameters, n: int = 360) -> dict:
    """The gap h(delta) (m) between the wheel's top and D's level over a swivel turn (n samples), its least
    value ``least`` and where (``delta_least``, rad)."""
    grid = swivel_grid(n)
    h = np.asarray(clearance_function().map(n)(grid[None, :], params.to_vector()).full()).ravel()
    i = int(np.argmin(h))
    return {"delta": grid, "h": h, "least": float(h[i]), "delta_least": float(grid[i])}


class WheelClearance(Block):
    name = "wheel clearance"
    relaxable = True

    def __init__(self, n_swivel: int, castors):
        self.n_swivel, self.castors = n_swivel, tuple(castors)

    @property
    def key(self):
        return ("WheelClearance", self.n_swivel, self.castors)

    def build(self, b, ctx):
        h = clearance_function()
        grid = swivel_grid(self.n_swivel)
        for c in self.castors:
            t = ctx.label(c)
            b.con(f"wheel_clearance_{c}", ca.vertcat(*[ctx.castor_p(c, h, dj, load=False) for dj in grid]),
                  [f"{t}z_top - z_D at delta = {dj:.3f} rad >= wheel_clearance" for dj in grid])

    def numbers(self, num, req):
        for c in self.castors:
            num.g(f"wheel_clearance_{c}", req.limits["wheel_clearance"], np.inf)

    def reason(self, name, side, req):
        c = req.limits["wheel_clearance"]
        return (f"the wheel's top stays {1000 * c:g} mm below the castor's connection D over a whole swivel "
                "turn (physical limit: higher, the wheel hits the chair's frame at D when it swivels)")


def from_plan(plan, value) -> list:
    """The registry's ``wheel_clearance`` (m; negative: the wheel may rise that far above D), for every
    modified castor."""
    import math
    from ...parameters import ParameterError
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise ParameterError(f"wheel_clearance = {value!r} m; allowed: a finite number (negative: the wheel's top "
                             "may rise that far above D) or None (no clearance block)")
    plan.limits["wheel_clearance"] = float(value)
    return [WheelClearance(int(plan.value("n_swivel")), plan.modified)]
