"""The chair's loads at rest on its supports (pure numpy; docs/chairs.md, "Load distribution").

Shares mode: each support carries its share of m_wc g (Eq. 6, Eq. 8 generalised); on an inclined floor
its share of the normal component m_wc g u_3 (castor_casadi.mechanics.floor: no load transfers).

Springs mode, the linearised plate: the chair has small heave w (along b3, down), pitch theta (about b2)
and roll phi (about b1). Each wheel hangs from its mount on a slider along b3 that carries the spring (or
rigid support) and passes every other force and moment to the chair, so a wheel turns and tilts with the
chair: its ground contact is a point of the chair but for the slide. Both the spring's extra compression
and the load therefore sit at the wheel's **contact** at the reference pose (`contact_position`; a
castor's at delta = 0, L_ex behind the mount of an upright castor), not at its mount: the contact at
(a, b) moves down by u = w - a theta + b phi, a spring carries k (dz + u) (plus, for a castor, its own
weight: fork and wheel hang below the spring), a rigid support holds u = -dz and carries what
equilibrium needs. Equilibrium of the whole chair (body and castors) under m_wc g at G and the castors'
weights at their fork's and wheel's centres: sum N = weight, sum N (a, b) = sum of weight * (a, b). This
is the small-deflection (reference-geometry) limit of the springs-mode model's rest state with the
castors held at delta = 0 (tests/test_chair_statics.py checks both).

On an inclined floor (gravity g u in the floor's frame, u = (u_1, u_2, u_3)) each weight m g presses with
its normal component m g u_3, and its component along the floor, held in the floor's plane (by the push
and the wheels' contacts, as in a straight run at constant speed), acts at the weight's height h above the
floor: sum N = sum m g u_3, sum N a = sum m g (u_3 a + u_1 h), sum N b = sum m g (u_3 b + u_2 h). A grade
(u_1 = -sin(grade)) moves load to the rear wheels, a cross-slope (u_2 = sin(cross_slope)) to the downhill
side (tests/test_slopes.py: the springs-mode model's straight run on a slope).
"""
from __future__ import annotations

import numpy as np

from .components import Castor, Rigid, position


def support_rows(points) -> np.ndarray:
    """Rows [1, -a, b]: the points' downward motion per unit heave, pitch and roll."""
    return np.array([[1.0, -a, b] for a, b in points], float).reshape(-1, 3)


def _moment_rows(points) -> np.ndarray:
    """Rows [1, a, b]: a vertical unit force's contribution to (sum F, sum F a, sum F b)."""
    return np.array([[1.0, a, b] for a, b in points], float).reshape(-1, 3)


def _rx(x):
    c, s = np.cos(x), np.sin(x)
    return np.array([[1.0, 0, 0], [0, c, -s], [0, s, c]])


def _ry(x):
    c, s = np.cos(x), np.sin(x)
    return np.array([[c, 0, s], [0, 1.0, 0], [-s, 0, c]])


def castor_points(c: Castor) -> dict:
    """The castor's points at the reference pose (chair level, delta = 0), in B components from the mount
    D: "F" (the fork's centre, A.20), "A" (the hub, A.21) and "C" (the contact, the lowest point of the
    torus tyre, A.22-A.23; docs/physics.md section 3)."""
    R_BD = _ry(c.phi_y) @ _rx(c.phi_x)                                 # A.2
    R_BF = R_BD @ _rx(c.sigma)                                         # A.3-A.4 at delta = 0
    r_F = R_BD @ np.array([0.0, 0.0, c.L_df])
    r_A = r_F + R_BF @ np.array([-c.L_ex, c.L_ey, 0.0])
    s, n = R_BF[:, 1], np.array([0.0, 0.0, -1.0])
    s_x_n = np.cross(s, n)
    l = -s_x_n / np.linalg.norm(s_x_n)                                 # A.13
    r_C = r_A + (c.r_w - c.r_c) * np.cross(l, s) - c.r_c * n
    return {"F": r_F, "A": r_A, "C": r_C}


def contact_position(c) -> tuple:
    """(a, b) of a wheel's ground contact at the reference pose, m from B: a castor's at delta = 0
    (`castor_points`), a fixed wheel's below its hub."""
    if not isinstance(c, Castor):
        return position(c)
    r_C = castor_points(c)["C"]
    return (c.a_f + float(r_C[0]), c.b_f + float(r_C[1]))


def floor_direction(environment) -> np.ndarray:
    """Gravity's unit vector u in the floor's frame (castor_casadi.mechanics.floor; (0, 0, 1) when level)."""
    s_g, s_c = np.sin(environment.grade), np.sin(environment.cross_slope)
    return np.array([-s_g, s_c, np.sqrt(1.0 - s_g ** 2 - s_c ** 2)])


def _weights(chair) -> tuple:
    """(weights (N), their (a, b, h)): the body's m_wc g at G (height h_G) and every castor's fork and
    wheel (heights above the floor at the reference pose)."""
    g = chair.environment.g
    weights, points = [chair.body.m_wc * g], [(chair.a_G, chair.b_G, chair.body.h_G)]
    for c in chair.castors:
        r = castor_points(c)
        for mass, key in ((c.m_f, "F"), (c.m_w, "A")):
            weights.append(mass * g)
            points.append((c.a_f + r[key][0], c.b_f + r[key][1], float(r["C"][2] - r[key][2])))
    return np.array(weights), points


def _weight_moments(chair, W, points) -> np.ndarray:
    """(sum N, sum N a, sum N b) that equilibrium needs of the normal loads under the weights W at
    ``points`` (a, b, h) on the chair's floor (module docstring; level: the weights at (a, b))."""
    u = floor_direction(chair.environment)
    if not chair.inclined:
        return _moment_rows([(a, b) for a, b, _ in points]).T @ W
    rows = np.array([[u[2], u[2] * a + u[0] * h, u[2] * b + u[1] * h] for a, b, h in points])
    return rows.T @ W


def rest_loads_of(chair) -> dict:
    """Wheel name -> normal load at rest (N, positive pressing on the ground)."""
    weight = chair.body.m_wc * chair.environment.g
    parts = chair.components
    u = floor_direction(chair.environment) if chair.inclined else None
    if chair.load_mode == "shares":
        normal = weight if u is None else weight * u[2]
        return {c.name: c.support.fraction * normal for c in parts}
    rigid = [c for c in parts if isinstance(c.support, Rigid)]
    springs = [c for c in parts if not isinstance(c.support, Rigid)]
    S, R = (support_rows([contact_position(c) for c in cs]) for cs in (springs, rigid))
    A_s, A_r = (_moment_rows([contact_position(c) for c in cs]) for cs in (springs, rigid))
    k = np.array([c.support.k for c in springs])
    dz_s, dz_r = np.array([c.support.dz for c in springs]), np.array([c.support.dz for c in rigid])
    g_n = chair.environment.g if u is None else chair.environment.g * u[2]
    own = np.array([(c.m_f + c.m_w) * g_n if isinstance(c, Castor) else 0.0 for c in springs])
    W, points = _weights(chair)
    n_r = len(rigid)
    kkt = np.zeros((3 + n_r, 3 + n_r))
    kkt[:3, :3] = A_s.T @ (k[:, None] * S)
    kkt[:3, 3:], kkt[3:, :3] = A_r.T, R
    rhs = np.concatenate([_weight_moments(chair, W, points) - A_s.T @ (k * dz_s + own), -dz_r])
    x = np.linalg.solve(kkt, rhs)
    loads = dict(zip((c.name for c in springs), k * (dz_s + S @ x[:3]) + own))
    loads |= dict(zip((c.name for c in rigid), x[3:]))
    return {c.name: float(loads[c.name]) for c in parts}


def shares_for_centre(chair, a_G: float, b_G: float) -> dict:
    """Shares mode: the load shares (``NAME.share`` -> fraction) that put the centre of mass G at
    (a_G, b_G), m from B (Eq. 8 generalised: sum share = 1, sum share * (a, b) = (a_G, b_G), at the
    castors' mounts and the fixed wheels' hubs), with the least change of the chair's own shares (least
    sum of squares): unique for three supports (the thesis chair: castor share P_f = a_G / a_f1, the rear
    wheels split the rest by b_G), the smallest redistribution for more. A share within 1e-12 of 0 is 0
    (G on a line of supports: the others carry nothing); one outside [0, 1] (G outside the supports'
    polygon) is the chair's to refuse (Chair.with_)."""
    parts = chair.components
    A = _moment_rows([position(c) for c in parts]).T
    s0 = np.array([c.support.fraction for c in parts])
    s = s0 + A.T @ np.linalg.solve(A @ A.T, np.array([1.0, a_G, b_G]) - A @ s0)
    s[np.abs(s) < 1e-12] = 0.0
    return {f"{c.name}.share": float(x) for c, x in zip(parts, s)}
