"""Results of a chair's steady state: per castor, per wheel and chair-level, with the plausibility flags.

The chair-level quantities are those of the thesis (F_P, M_prime_P, M_minus_P, b_P, M_P, F_rear_lateral,
branch, stable, eigenvalue, residual); each castor has its own branch, stability and forces. Every
wheel's normal force is listed (castors: -lambda_normal; fixed wheels in load mode "shares": their
constant share of m_wc g; "springs": -lambda of their contact rows); the lateral force is determinate per
castor (F_t) but only as a sum for the fixed wheels on one rigid axle (one lateral no-slip constraint),
which is reported as such (``F_lateral_axle_sum``, the same for each wheel of the axle).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .checks import FLAGS, warning_texts
from .equations import COMPLIANT_KEYS

#: chair-level keys of `ChairSteadyState.as_json` (for a chair with one castor the castor's
#: steady_state.JSON_KEYS are added at the top level as well)
CHAIR_JSON_KEYS = ("F_P", "M_prime_P", "M_minus_P", "b_P", "M_P", "F_rear_lateral", "branch", "stable",
                   "eigenvalue", "residual")
CASTOR_JSON_KEYS = ("name", "delta", "z_D", "F_t", "F_l", "F_n", "stable", "eigenvalue", "branch")
ONE_CASTOR_KEYS = ("delta", "z_D", "F_t", "F_l", "F_n")
#: a chair whose castors slip or give: each castor's COMPLIANT_KEYS (alpha, y_D) follow CASTOR_JSON_KEYS
#: (and ONE_CASTOR_KEYS at the top level)


@dataclass(frozen=True)
class CastorState:
    """One castor's steady state (SI units): ``eigenvalue`` = d delta_dot / d delta in 1/s."""
    name: str
    delta: float
    z_D: float
    theta_dot: float
    F_t: float
    F_l: float
    F_n: float
    eigenvalue: float
    branch: str
    stable: bool
    z_F: float
    x_C: float
    y_C: float
    z_D_N: float
    flags: int = 0
    F_B1_D: float | None = None        # with the term split (``terms``): Eqs. 30-32 of this castor
    F_B2_D: float | None = None
    M_B3_D: float | None = None
    alpha: float | None = None         # castors that slip or give (compliant.py): slip angle, rad
    y_D: float | None = None           # and mount slide, m (0 for a tyre that does not slip, a rigid mount)

    @property
    def keys(self) -> tuple:
        """The keys of `as_json`: CASTOR_JSON_KEYS, then COMPLIANT_KEYS on a chair whose castors slip or give."""
        return CASTOR_JSON_KEYS + (COMPLIANT_KEYS if self.alpha is not None else ())

    def as_json(self) -> dict:
        return {k: getattr(self, k) for k in self.keys}


@dataclass(frozen=True)
class ChairSteadyState:
    """One exact steady state of a chair. ``castors`` in the chair's order; ``wheels`` one mapping per
    wheel (castors first): name, kind, F_n, and F_lateral (castors) or F_lateral_axle_sum (fixed wheels).
    For a chair with one castor its delta, z_D, theta_dot, F_t, F_l, F_n are attributes too. ``swivel``:
    each castor's swivel row (multibody or eq23); with the ``terms`` option ``F_P_terms`` and
    ``M_minus_P_terms`` (flat mappings whose values sum to F_P and M_minus_P: `terms.split`), with
    ``small_angle`` the thesis's small-angle formulas at this state (`compare.small_angle`)."""
    chair: str
    kappa: float
    v_wc: float
    F_P: float
    M_prime_P: float
    M_minus_P: float
    b_P: float | None
    M_P: float
    F_rear_lateral: float
    branch: str
    stable: bool
    eigenvalue: float
    residual: float
    castors: tuple
    wheels: tuple
    flags: int = 0
    warnings: list = field(default_factory=list)
    pose: dict = field(default_factory=dict)
    #: the floor's grade and cross_slope (rad) on an inclined floor; empty on a level floor
    floor: dict = field(default_factory=dict)
    swivel: dict = field(default_factory=dict)
    F_P_terms: dict | None = None
    M_minus_P_terms: dict | None = None
    small_angle: dict | None = None

    def __getattr__(self, name):
        castors = self.__dict__.get("castors", ())
        if name in ("delta", "z_D", "theta_dot", "F_t", "F_l", "F_n", *COMPLIANT_KEYS) and len(castors) == 1:
            return getattr(castors[0], name)
        raise AttributeError(name)

    @property
    def stability(self) -> float:
        return self.eigenvalue

    def castor(self, name: str) -> CastorState:
        for c in self.castors:
            if c.name == name:
                return c
        raise KeyError(f"castor {name!r}; castors: {', '.join(c.name for c in self.castors)}")

    def as_json(self) -> dict:
        """The object of `castor-casadi steady --json` (on an inclined floor with its grade and
        cross_slope)."""
        out = {}
        if len(self.castors) == 1:
            c = self.castors[0]
            out |= {k: getattr(c, k) for k in ONE_CASTOR_KEYS + (COMPLIANT_KEYS if c.alpha is not None else ())}
        out |= {k: getattr(self, k) for k in CHAIR_JSON_KEYS}
        out |= {"pose": dict(self.pose)} if self.pose else {}
        out |= dict(self.floor)
        return out | {"castors": [c.as_json() for c in self.castors], "wheels": [dict(w) for w in self.wheels],
                      "warnings": list(self.warnings)}


def chair_branch(branches) -> str:
    """The chair-level branch: the castors' common branch, else ``mixed``."""
    branches = set(branches)
    return branches.pop() if len(branches) == 1 else "mixed"


def chair_warnings(state: ChairSteadyState, wheels: dict, mu: float, no_stable: bool) -> list[str]:
    """The sentences of a point's flags; a chair with one castor and the thesis's rear wheels gets
    steady.checks' sentences word for word, other chairs name the castor of each castor flag."""
    if len(state.castors) == 1 and len(wheels) == 2:
        c = state.castors[0]
        o = {"stability": c.eigenvalue, "z_D": c.z_D_N, "z_F": c.z_F, "F_t": c.F_t, "F_n": c.F_n,
             "F_P": state.F_P, "M_minus_P": state.M_minus_P}
        b_r1 = abs(next(iter(wheels.values()))[1])
        return warning_texts(state.flags, o, state.kappa, b_r1, mu)
    out = []
    for c in state.castors:
        mask = c.flags | (FLAGS["unstable"] if no_stable and not c.stable else 0)
        o = {"stability": c.eigenvalue, "z_D": c.z_D_N, "z_F": c.z_F, "F_t": c.F_t, "F_n": c.F_n,
             "F_P": np.inf, "M_minus_P": 0.0}
        out += [f"castor {c.name}: {line}" for line in warning_texts(mask, o, 0.0, 0.0, mu)]
    if state.flags & FLAGS["turn_centre_inside"]:
        out.append(f"turning centre inside the wheelbase: r_turn = {1 / state.kappa:.4g} m lies in the convex "
                   f"hull of the wheel contacts (fixed wheels {', '.join(wheels)} and the castors' contacts)")
    if state.flags & FLAGS["b_P_ill_conditioned"]:
        o = {"F_P": state.F_P, "M_minus_P": state.M_minus_P}
        out += warning_texts(FLAGS["b_P_ill_conditioned"], o, 0.0, 0.0, mu)
    return out
