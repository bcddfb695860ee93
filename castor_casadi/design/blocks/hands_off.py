"""Hands-off stability as constraints of the NLP: the chair, with realistic castor masses, pushed by a
constant force on the line that needs no free moment and not steered, stays on a straight line at every
speed from V (``stable_from``) to the top of the speed band, on every floor (design/hands_off.py explains
the criterion; docs/optimiser.md, "Hands-off stability").

Per floor f and speed v_k (k = 0: V (1 - SPEED_MARGIN), k = 1: the band's top) the block adds

* the straight-line steady state w_fk of the chair with realistic castor masses (`stability.masses`; their
  inertias follow the design's stem and wheel) on its own p, the steady solver's residual R(w, p) = 0;
* its tangent over the curvature, z_fk = dw/dkappa, as the linear equations R_w z + dR/dkappa = 0 (the
  implicit function theorem; `design.steady.tangent`);
* the row  S_fk = dM'_P/dkappa = M'_P,w z + dM'_P/dkappa >= 0  (scaled by m_wc g x 1 m^2).

S(v) = S_0 + S_2 v^2 exactly (in uniform circular motion every inertial force scales with v^2 and rolling
resistance does not depend on v), so S >= 0 at both ends of [V, top] is S >= 0 at every speed between.
"""
from __future__ import annotations

import casadi as ca
import numpy as np

from .. import steady
from ..problem import Block
from .steady_states import floor_pairs, straight_state_bounds

#: the constraint's lower speed is V (1 - SPEED_MARGIN): the chair is then stable at V itself, not
#: marginally (the criterion leaves out the castors' inertia under the chair's own acceleration, a
#: relative 5e-4 of the critical speed for the default design; design/hands_off.py)
SPEED_MARGIN = 0.01
#: the scale of a slope row: m_wc g x 1 m^2 (N m per 1/m)
ROWS = ("f_rf", "f_rr", "v_wc")


def mass_entries(structure, p) -> dict:
    """p entry -> SX of every castor's realistic masses and inertias (`stability.masses.castor_masses`) from
    its wheel radius and stem length in ``p`` (SX, the chair's layout)."""
    from ...stability.masses import castor_masses
    layout = structure.p_layout()
    out = {}
    for c in structure.castors:
        r_w, L_df = p[layout.index(f"{c}.r_w")], p[layout.index(f"{c}.L_df")]
        out |= {f"{c}.{k}": v for k, v in castor_masses(r_w, L_df).items()}
    return out


class HandsOff(Block):
    name = "hands-off stability"
    relaxable = True

    def __init__(self, structure, surfaces, swivel: str = "multibody"):
        self.structure, self.surfaces, self.swivel = structure, tuple(surfaces), swivel

    @property
    def n(self) -> int:
        return 2 * len(self.surfaces)

    @property
    def key(self):
        return ("HandsOff", self.structure, self.n, self.swivel)

    def labels(self):
        return [f"{sf}, v{k}" for sf in self.surfaces for k in (0, 1)]

    def build(self, b, ctx):
        fn = steady.functions(self.structure, self.swivel)
        tan = steady.tangent(self.structure, self.swivel)
        nw = len(fn.w_names)
        data = b.par("ho_scenario", len(ROWS) * self.n).reshape((len(ROWS), self.n))
        w_scale = b.par("ho_w_scale", nw)
        labels = self.labels()
        xi = b.var("ho_w", [f"{w}[{lab}]" for lab in labels for w in fn.w_names]).reshape((nw, self.n))
        zeta = b.var("ho_z", [f"d{w}/dkappa[{lab}]" for lab in labels for w in fn.w_names]).reshape((nw, self.n))
        masses = mass_entries(self.structure, ctx.p_of())
        rows, tangents, slopes = [], [], []
        scale = ctx.mg * 0.01
        for k in range(self.n):
            p = ctx.p_of(masses | {"kappa": 0.0} | {r: data[i, k] for i, r in enumerate(ROWS)})
            w, z = xi[:, k] * w_scale, zeta[:, k] * w_scale
            rows.append(fn.residual(w, p))
            t_rows, slope = tan(w, p, z)
            tangents.append(t_rows)
            slopes.append(slope)
        b.con("ho_steady", rows, [f"{r}[hands-off {lab}]" for lab in labels for r in fn.r_names])
        b.con("ho_tangent", tangents, [f"d/dkappa {r}[hands-off {lab}]" for lab in labels for r in fn.r_names])
        b.con("ho_slope", [s / scale for s in slopes],
              [f"dM'_P/dkappa[hands-off {lab}] >= 0" for lab in labels])
        b.output("ho_slope", ca.vertcat(*slopes))

    def set_speeds(self, num, req, lo: float, hi: float) -> None:
        """The constraint's two speeds (m/s) in ``num`` (the front moves the lower one)."""
        num.par("ho_scenario", floor_pairs(req.chair, self.surfaces, lo, hi).ravel())

    def relax(self, num, index):
        """Only the slope rows: the block's steady states and tangents stay solved (and its variables
        determined)."""
        num.g("ho_slope", -np.inf, np.inf)

    def numbers(self, num, req):
        lo, hi = req.limits["hands_off_speeds"]
        num.par("ho_scenario", floor_pairs(req.chair, self.surfaces, lo, hi).ravel())
        names = [n.split("[")[0] for n in num.prob.x_names[num.prob.xslice["ho_w"]]][:len(num.prob.x_names[
            num.prob.xslice["ho_w"]]) // self.n]
        scale = steady.scale(req.chair, names)
        num.par("ho_w_scale", scale)
        lo_w, hi_w = straight_state_bounds(names, self.n)
        num.x("ho_w", (lo_w / scale).ravel(), (hi_w / scale).ravel())
        num.g("ho_slope", 0.0, np.inf)

    def initial(self, num, req, start):
        """w and its tangent from the solved straight-line state at the start's design (root solve and the
        implicit function theorem, exact)."""
        from ..hands_off import straight_tangent, with_realistic_masses
        lo, hi = req.limits["hands_off_speeds"]
        scale = num.p[num.prob.pslice["ho_w_scale"]]
        try:
            chair = with_realistic_masses(req.chair.with_(**start.design))
        except ValueError as exc:
            return f"the initial design is not a valid chair: {exc}"
        W, Z = [], []
        for sf in self.surfaces:
            for v in (lo, hi):
                try:
                    w, z, _ = straight_tangent(chair.on(sf), v, self.swivel)
                except RuntimeError as exc:
                    return f"the straight line with realistic castor masses did not converge ({sf}, {v:g} m/s): {exc}"
                W.append(w / scale)
                Z.append(z / scale)
        num.x("ho_w", x0=np.concatenate(W))
        num.x("ho_z", x0=np.concatenate(Z))
        return None

    def reason(self, name, side, req):
        if name.startswith("dM'_P"):
            V = req.limits["stable_from"]
            return (f"hands-off stable from {V:g} m/s (with a {100 * SPEED_MARGIN:g} % speed margin) to "
                    f"{req.limits['hands_off_speeds'][1]:g} m/s: the free moment's slope over the curvature "
                    "dM'_P/dkappa >= 0 (requested, --stable-from)")
        return "branch constraint (keeps every castor on its trailing branch)"


def from_plan(plan, value) -> list:
    """The registry's ``stable_from``: "v_wc" (the chair's speed), a speed (m/s), or "off"."""
    from ..hands_off import check_stable_from
    V = check_stable_from(plan, value)
    if V is None:
        return []
    return [HandsOff(plan.chair.structure, plan.value("surfaces"), plan.value("swivel"))]
