"""The plausibility flags of a steady state (steady.checks.FLAGS) as outputs of the compiled kernel, in SX.

A converged root is a valid answer of the equations, not necessarily a state the chair can be in
(steady/checks.py describes each check). The checks are comparisons of the root's own outputs, so the
kernel computes them with everything else, for one point and for every point of a sweep alike: per
castor ``NAME.flags`` (its stem below the floor, its friction limit, its lift-off) and the chair's
``flags`` (any castor's, the turning centre inside the convex hull of all wheel contacts, an
ill-conditioned b_P). Each is the sum of the FLAGS bits that hold (a float holding a whole number). The
one flag that is no property of the root, ``unstable`` (no stable root of a castor, ``branch="any"``),
is added by the branch choice (solve.py, sweep.py). `steady.checks.warning_texts` turns a mask into
sentences.
"""
from __future__ import annotations

import itertools

import casadi as ca

from .checks import B_P_MIN_F_P, FLAGS

CASTOR_FLAGS = ("stem_below_floor", "lift_off", "friction")


def castor_conditions(z_D, z_F, F_n, F_t, mu) -> dict:
    """Per castor flag -> 0/1: D or the stem's lower end F at or below the floor (z down, floor z = 0),
    lift-off (F_n <= 0), the lateral force beyond the friction limit (|F_t| > mu F_n with F_n > 0)."""
    return {"stem_below_floor": ca.logic_or(z_D >= 0, z_F >= 0), "lift_off": F_n <= 0,
            "friction": ca.logic_and(F_n > 0, ca.fabs(F_t) > mu * F_n)}


def in_triangle(kappa, vertices):
    """0/1: the turning centre (0, 1/kappa) lies in the closed triangle of ``vertices`` (three (a, b)
    pairs); never for kappa = 0. Each edge's side test (b - a) x (Q - a) is multiplied by kappa, which
    keeps 'all of one sign' and stays finite at kappa = 0."""
    (ax, ay), (bx, by), (cx, cy) = vertices
    s = [(bx - ax) * (1 - ay * kappa) + (by - ay) * ax * kappa,          # edge a -> b
         (cx - bx) * (1 - by * kappa) + (cy - by) * bx * kappa,          # edge b -> c
         (ax - cx) * (1 - cy * kappa) + (ay - cy) * cx * kappa]          # edge c -> a
    positive = ca.logic_and(ca.logic_and(s[0] >= 0, s[1] >= 0), s[2] >= 0)
    negative = ca.logic_and(ca.logic_and(s[0] <= 0, s[1] <= 0), s[2] <= 0)
    return ca.logic_and(ca.logic_or(positive, negative), kappa != 0)


def turn_centre_inside(kappa, contacts):
    """0/1: (0, 1/kappa) in the closed convex hull of ``contacts`` ((a, b) pairs relative to the axle):
    in 2-D a point is in the hull of a set exactly when it is in a triangle of three of its points."""
    inside = 0
    for tri in itertools.combinations(contacts, 3):
        inside = ca.logic_or(inside, in_triangle(kappa, tri))
    return inside


def outputs(castors: dict, wheels, kappa, mu, F_P) -> dict:
    """``NAME.flags`` per castor and the chair's ``flags`` (SX): ``castors`` maps each castor to its
    (z_D, z_F, F_n, F_t, x_C, y_C) (z_D: the height coordinate of D), ``wheels`` lists the fixed wheels'
    (a, b); the axle is at the first wheel's a."""
    out, any_of = {}, dict.fromkeys(CASTOR_FLAGS, 0)
    for c, (z_D, z_F, F_n, F_t, _, _) in castors.items():
        cond = castor_conditions(z_D, z_F, F_n, F_t, mu)
        out[f"{c}.flags"] = sum(FLAGS[k] * cond[k] for k in CASTOR_FLAGS)
        any_of = {k: ca.logic_or(any_of[k], cond[k]) for k in CASTOR_FLAGS}
    axle_a = wheels[0][0]
    contacts = [(a - axle_a, b) for a, b in wheels] + [(x - axle_a, y) for *_, x, y in castors.values()]
    out["flags"] = (sum(FLAGS[k] * any_of[k] for k in CASTOR_FLAGS)
                    + FLAGS["b_P_ill_conditioned"] * (ca.fabs(F_P) < B_P_MIN_F_P)
                    + FLAGS["turn_centre_inside"] * turn_centre_inside(kappa, contacts))
    return out
