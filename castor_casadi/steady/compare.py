"""The thesis's small-angle approximation beside an exact steady state (the ``small_angle`` option of
`solve` and `sweep`): the comparison of the thesis's Section V-C, on any chair in load mode "shares".

How it attaches, and why: the small-angle formulas (`castor_casadi.steady.small_angle`, Eqs. 25-34 as printed
with the errata fixed) are *castor* formulas: each castor's lateral force (Eq. 25) and its force and
moment at its mount D (Eqs. 30-32) follow from its own geometry, its swivel angle and its loads, first
order in its cant, rake and bank (Assumption 14) for a massless castor (Assumption 15) with a disc tyre.
So they apply castor by castor to any chair, at the swivel angle of the exact solution (as the thesis
does in Section V-C), with the castor's exact normal and rolling-resistance forces F_n, F_l. The chair's
F_P and M'_{-P} then follow from the Fig. 9 split (`terms`): the exact chair-level terms (inertial,
fixed wheels, axle) plus each castor's small-angle terms -F_B1,D and M_B3,D - b_f F_B1,D + a_f F_B2,D.
The difference from the exact solution is the small-angle error alone (the swivel angle is shared),
which is what `study` plots as 'x' for the thesis chair. For the thesis chair these are the numbers of
`castor_casadi.steady.small_angle.small_angle_steady_state` with the exact delta (tests/test_steady_options.py).
The small-angle formulas stay a module of their own: they are plain numpy (and sympy, which checks them
against the exact kinematics), not part of the compiled solve.
"""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from . import small_angle as sa

#: a castor's parameters that the small-angle formulas read (thesis names)
CASTOR_PARAMETERS = ("phi_x", "phi_y", "sigma", "L_ex", "L_ey", "L_df", "r_w")


def _castor(R, p, c):
    return SimpleNamespace(**{k: R.castor(p, c, k) for k in CASTOR_PARAMETERS})


def _castor_terms(R, p, c, delta, F_l, F_n):
    """Eqs. 25, 30-32 of castor c at swivel angle delta with loads F_l, F_n: F_t, F_B1_D, F_B2_D, M_B3_D
    and its F_P and M'_{-P} terms."""
    g = _castor(R, p, c)
    F_t = sa.lateral_force(g, delta, F_l, F_n)
    F_B1, F_B2 = sa.castor_forces_B(delta, F_t, F_l)
    M_B3 = sa.moment_at_D(g, delta, F_t, F_l)
    M = M_B3 - R.castor(p, c, "b_f") * F_B1 + R.castor(p, c, "a_f") * F_B2
    return {"F_t": F_t, "F_B1_D": F_B1, "F_B2_D": F_B2, "M_B3_D": M_B3}, -F_B1, M


def small_angle(t, p, state) -> dict:
    """The small-angle comparison of one solved point (a `ChairSteadyState` with its term split) of
    target ``t`` at parameters ``p``: {"F_P", "M_minus_P", "b_P" (None where F_P = 0), "castors": {name:
    {"F_t", "F_B1_D", "F_B2_D", "M_B3_D"}}}."""
    R = t.roles
    F_terms, M_terms = state.F_P_terms, state.M_minus_P_terms
    F_P = sum(v for k, v in F_terms.items() if "." not in k and k != "castor_inertia")
    M = sum(v for k, v in M_terms.items() if "." not in k and k != "castor_inertia")
    castors = {}
    for c in state.castors:
        castors[c.name], dF, dM = _castor_terms(R, p, c.name, c.delta, c.F_l, c.F_n)
        castors[c.name] = {k: float(v) for k, v in castors[c.name].items()}
        F_P, M = F_P + float(dF), M + float(dM)
    return {"F_P": F_P, "M_minus_P": M, "b_P": M / F_P if F_P != 0 else None, "castors": castors}


def small_angle_columns(t, out: dict, row) -> dict:
    """The small-angle comparison of a sweep's columns ``out`` (with its term columns; ``row(i)``: p
    entry i, a number or one value per point): ``small_angle.F_P``, ``small_angle.M_minus_P``,
    ``small_angle.b_P`` (NaN where F_P = 0) and ``NAME.small_angle.<F_t, F_B1_D, F_B2_D, M_B3_D>``."""
    R = t.roles

    class _P:
        def __getitem__(self, i):
            return row(i)
    p = _P()
    F_P = out["F_P_inertial"] + out["F_P_rear_rolling"]
    M = out["M_inertial_term"] + out["M_rear_rolling_term"] + out["M_axle_lateral_term"]
    res = {}
    for c in t.castors:
        own, dF, dM = _castor_terms(R, p, c, out[f"{c}.delta"], out[f"{c}.F_l"], out[f"{c}.F_n"])
        res |= {f"{c}.small_angle.{k}": np.asarray(v, float) for k, v in own.items()}
        F_P, M = F_P + dF, M + dM
    with np.errstate(divide="ignore", invalid="ignore"):
        b_P = np.where(F_P != 0, M / np.where(F_P != 0, F_P, 1), np.nan)
    return res | {"small_angle.F_P": F_P, "small_angle.M_minus_P": M, "small_angle.b_P": b_P}
