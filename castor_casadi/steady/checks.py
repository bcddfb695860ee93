"""Plausibility checks of exact steady states: the answers the root solve gives but the chair cannot have.

A converged root of the steady-state equations (`castor_casadi.steady`) is a valid answer of the
equations, not necessarily a state the chair can be in. Each point gets a bit mask of flags (`FLAGS`),
computed for one point or vectorised over a sweep (per castor `castor_flags`; the chair's mask is
`steady.results.chair_flags`), and `warning_texts` turns a point's mask into the sentences that
``castor-casadi steady`` prints (JSON key ``warnings`` and one line on stderr). The checks:

``unstable``
    the point is unstable, d delta_dot / d delta >= 0 (a castor's "stability"), and no
    stable branch exists (only reported for ``branch="any"``; ``branch="stable"`` raises instead).
``stem_below_floor``
    z down and the floor is z = 0: the castor's connection D and the lower end F of its stem must both
    be above the floor, z_D < 0 and z_F < 0. A root with either on the wrong side is the castor folded
    through the floor.
``turn_centre_inside``
    the turning centre (0, r_turn) (B frame: on the rear axle, r_turn = 1/kappa) lies in the closed
    convex hull of the wheel contacts; for the thesis chair the rear wheels at (0, +-b_r1) and the
    castor's contact C. With C off the rear axle line that is |r_turn| <= b_r1: a rear wheel would roll
    backwards around a centre between the wheels, which the steady-state model allows but no chair
    pushed from the side does.
``friction``
    the castor's lateral force exceeds the friction limit, |F_t| > mu F_n (parameter ``mu``, default 0.8):
    the tyre would slide sideways, which the no-slip constraints of the model forbid.
``lift_off``
    the castor's normal force F_n <= 0: the floor would have to pull the castor down.
``b_P_ill_conditioned``
    b_P = M_minus_P / F_P (Eq. 22) with |F_P| < 1 N (`B_P_MIN_F_P`): a small error in F_P moves b_P by
    metres.
"""
from __future__ import annotations

import numpy as np

from ..parameters import FIELD_NAMES, Parameters

FLAGS = {"unstable": 1, "stem_below_floor": 2, "turn_centre_inside": 4, "friction": 8, "lift_off": 16,
         "b_P_ill_conditioned": 32}
#: |F_P| below which b_P = M_minus_P / F_P is flagged as ill-conditioned, in N.
B_P_MIN_F_P = 1.0
#: Quantities the checks need besides the thesis outputs `steady_state.OUT_NAMES`, computed with them
#: (kinematics of the root: per castor ``NAME.z_F``, ``NAME.x_C``, ``NAME.y_C`` in `castor_casadi.steady`).
CHECK_NAMES = ("z_F", "x_C", "y_C")


def warning_texts(mask: int, o: dict, kappa: float, b_r1: float, mu: float) -> list[str]:
    """The sentences for one point's flag mask (``o``: that point's OUT_NAMES and CHECK_NAMES values)."""
    out = []
    if mask & FLAGS["unstable"]:
        out.append(f"unstable: no stable branch here, eigenvalue d delta_dot/d delta = {o['stability']:+.4g} 1/s "
                   ">= 0 (the castor does not return to this orientation)")
    if mask & FLAGS["stem_below_floor"]:
        out.append(f"castor stem below the floor: z_D = {o['z_D']:.4g} m, z_F = {o['z_F']:.4g} m (z down, "
                   "floor z = 0: the connection D and the stem's lower end F must have z < 0)")
    if mask & FLAGS["turn_centre_inside"]:
        out.append(f"turning centre inside the wheelbase: r_turn = {1 / kappa:.4g} m lies in the convex hull of "
                   f"the wheel contacts (rear wheels at b_2 = +-{b_r1:g} m, castor contact)")
    if mask & FLAGS["friction"]:
        out.append(f"castor lateral force exceeds the friction limit: |F_t| = {abs(o['F_t']):.4g} N > "
                   f"mu F_n = {mu * o['F_n']:.4g} N (mu = {mu:g})")
    if mask & FLAGS["lift_off"]:
        out.append(f"castor lifts off: normal force F_n = {o['F_n']:.4g} N <= 0")
    if mask & FLAGS["b_P_ill_conditioned"]:
        out.append(f"b_P = M_minus_P / F_P is ill-conditioned: |F_P| = {abs(o['F_P']):.3g} N < "
                   f"{B_P_MIN_F_P:g} N (b_P = {o['M_minus_P'] / o['F_P'] if o['F_P'] else float('inf'):.4g} m)")
    return out


def flag_counts(mask: np.ndarray) -> dict:
    """How many points carry each flag (flags that no point carries are left out)."""
    counts = {name: int(np.count_nonzero(mask & bit)) for name, bit in FLAGS.items()}
    return {k: v for k, v in counts.items() if v}


def design_changes(params: Parameters) -> str:
    """The parameters that differ from Table II, as ``name=value`` (the design in an error message)."""
    default = Parameters()
    changed = [f"{n}={getattr(params, n)!r}" for n in FIELD_NAMES
               if n != "r_turn" and getattr(params, n) != getattr(default, n)]
    return ", ".join(changed) if changed else "Table II"
