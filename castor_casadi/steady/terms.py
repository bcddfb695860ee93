"""The thesis's Fig. 9 split of the push force F_P (Eq. 15) and of the moment M'_{-P} (Eq. 21) into their
terms, on any chair in load mode "shares" (the `terms` option of `solve` and `sweep`).

The chair moves in uniform rotation at yaw 0 (B frame = N frame horizontally), rate zeta_z_dot = w, with
B's velocity (x_B_dot, y_B_dot) and acceleration (-w y_B_dot, w x_B_dot); its mass centre G at (a_G, b_G)
accelerates by a_G = a_B - w^2 (a_G, b_G). Newton along b1 and the moment balance about B (b3, down):

    F_P = m_wc a_G,1 - sum_castors F_B1,D - sum_wheels F_B1,w + castor inertia
    M'_{-P} = sum_castors (M_B3,D - b_f F_B1,D + a_f F_B2,D) - m_wc (a_G a_G,2 - b_G a_G,1)
              - sum_wheels b_w F_B1,w + a_axle F_axle,2 + castor inertia

with each castor's ground force F_C at its contact carried to its mount D = (a_f, b_f) (Eqs. 30-32:
F_B1,D, F_B2,D its b1, b2 components, M_B3,D = ((r_C - r_D) x F_C) . b3), each fixed wheel's rolling
resistance F_B1,w along b1 at (a_w, b_w) (Eq. 9), and the axle's lateral force (F_rear_lateral, Eq. 42)
at the axle's point (a_axle, 0). "castor inertia" is what the rest leaves (the castors' own masses;
zero for massless castors). For the thesis chair (one castor, rear wheels at (0, +-b_r1), G at
(a_f1 P_f, 0)) these are the terms of Eqs. 15 and 21, and the axle term is zero.

The outputs (names in the steady kernel's layout): chair-level `CHAIR_ENTRIES`, per castor
``NAME.<CASTOR_ENTRIES>``. In load mode "springs" and on an inclined floor the split is refused
(`SPRINGS_REFUSAL`, `SLOPE_REFUSAL`).
"""
from __future__ import annotations

import casadi as ca

from ..layout import Entry

CHAIR_ENTRIES = (
    Entry("F_P_inertial", "N", "", "Eq. 15", "F_P term: m_wc times the acceleration of G along b1"),
    Entry("F_P_rear_rolling", "N", "", "Eq. 15", "F_P term: the fixed wheels' rolling resistance, -sum F_B1,w"),
    Entry("F_P_castor_inertia", "N", "", "Eq. 15", "F_P term: the castors' inertia (0 for massless castors)"),
    Entry("M_inertial_term", "N m", "", "Eq. 21", "M'_{-P} term: -m_wc (a_G a_G,2 - b_G a_G,1)"),
    Entry("M_rear_rolling_term", "N m", "", "Eq. 21", "M'_{-P} term: the fixed wheels' rolling resistance, "
                                                     "-sum b_w F_B1,w"),
    Entry("M_axle_lateral_term", "N m", "", "Eq. 42", "M'_{-P} term: the axle's lateral force at its point, "
                                                      "a_axle F_rear_lateral (0 for an axle through B)"),
    Entry("M_castor_inertia_term", "N m", "", "Eq. 21", "M'_{-P} term: the castors' inertia"),
)
CASTOR_ENTRIES = (
    Entry("F_B1_D", "N", "F_B1,D", "Eq. 30", "castor force on the chair at D along b1"),
    Entry("F_B2_D", "N", "F_B2,D", "Eq. 31", "castor force on the chair at D along b2"),
    Entry("M_B3_D", "N m", "M_B3,D", "Eq. 32", "castor moment on the chair about b3 at D (an M'_{-P} term)"),
    Entry("F_P_castor", "N", "", "Eq. 15", "F_P term: the castor's force, -F_B1,D"),
    Entry("b_f_F_B1_D_term", "N m", "", "Eq. 21", "M'_{-P} term: -b_f F_B1,D"),
    Entry("a_f_F_B2_D_term", "N m", "", "Eq. 21", "M'_{-P} term: a_f F_B2,D"),
)
#: the F_P and M'_{-P} terms of one point by name: chair-level entry -> key, castor entry -> key prefix
F_P_KEYS = {"F_P_inertial": "inertial", "F_P_rear_rolling": "rear_rolling", "F_P_castor_inertia": "castor_inertia"}
M_KEYS = {"M_inertial_term": "inertial", "M_rear_rolling_term": "rear_rolling",
          "M_axle_lateral_term": "axle_lateral", "M_castor_inertia_term": "castor_inertia"}
CASTOR_F_P_KEYS = {"F_P_castor": "castor"}
CASTOR_M_KEYS = {"M_B3_D": "M_B3_D", "b_f_F_B1_D_term": "b_f_F_B1_D", "a_f_F_B2_D_term": "a_f_F_B2_D"}

SLOPE_REFUSAL = ("terms: the Fig. 9 split of F_P and M'_-P is defined on a level floor; on an inclined floor "
                 "the weights' components along the floor are forces the split does not have")
SPRINGS_REFUSAL = ("terms: the Fig. 9 split of F_P and M'_-P is defined in load mode 'shares'; in load mode "
                   "'springs' the chair pitches and rolls, which tilts gravity and the wheels' normal forces "
                   "into b1 and b2, terms the split does not have")


def outputs(eq, out: dict) -> dict:
    """The term outputs of `equations.Equations` ``eq`` (shares mode), given its other outputs ``out``
    (F_P, M_prime_P, F_rear_lateral by name)."""
    m, R, p = eq.m, eq.roles, eq.p
    x_dot, y_dot, w = eq.rates
    body, axle = m.system["body"], m.system["axle"]
    r_G = ca.Function("r_G", [m.q, m.p], [body["r_G"]])(eq.q, p)
    a_G, b_G = r_G[0], r_G[1]                       # B at the origin, yaw 0
    acc = (-w * y_dot - w ** 2 * a_G, w * x_dot - w ** 2 * b_G)
    mass = R.chair(p, "m_wc")
    rolling = ca.Function("F_rolling", [m.q, m.qd, m.p],
                          [ca.vertcat(*(axle[f"F_rolling_{n}"] for n in R.wheels))])(eq.q, eq.qd, p)
    res = {"F_P_inertial": mass * acc[0],
           "F_P_rear_rolling": -ca.sum1(rolling),
           "M_inertial_term": -mass * (a_G * acc[1] - b_G * acc[0]),
           "M_rear_rolling_term": -sum(R.wheel(p, n, "b") * rolling[k] for k, n in enumerate(R.wheels)),
           "M_axle_lateral_term": R.wheel(p, R.wheels[0], "a") * out["F_rear_lateral"]}
    F_sum = res["F_P_inertial"] + res["F_P_rear_rolling"]
    M_sum = res["M_inertial_term"] + res["M_rear_rolling_term"] + res["M_axle_lateral_term"]
    for i, c in enumerate(eq.castors):
        F_C, r_C, r_D, _ = eq.castor_force(i)
        F_B1, F_B2 = F_C[0], F_C[1]
        own = {"F_B1_D": F_B1, "F_B2_D": F_B2, "M_B3_D": ca.cross(r_C - r_D, F_C)[2], "F_P_castor": -F_B1,
               "b_f_F_B1_D_term": -R.castor(p, c, "b_f") * F_B1, "a_f_F_B2_D_term": R.castor(p, c, "a_f") * F_B2}
        F_sum += own["F_P_castor"]
        M_sum += own["M_B3_D"] + own["b_f_F_B1_D_term"] + own["a_f_F_B2_D_term"]
        res |= {f"{c}.{k}": v for k, v in own.items()}
    res["F_P_castor_inertia"] = out["F_P"] - F_sum
    res["M_castor_inertia_term"] = -out["M_prime_P"] - M_sum
    return res


def split(d: dict, castors) -> tuple[dict, dict]:
    """(F_P terms, M'_{-P} terms) of one point as flat mappings whose values sum to F_P and M'_{-P}: the
    chair-level keys of F_P_KEYS / M_KEYS and per castor ``NAME.<key>``; ``d`` maps the kernel's output
    names to numbers (or to a sweep's arrays)."""
    F_P = {key: d[name] for name, key in F_P_KEYS.items() if name != "F_P_castor_inertia"}
    M = {key: d[name] for name, key in M_KEYS.items() if name != "M_castor_inertia_term"}
    for c in castors:
        F_P |= {f"{c}.{key}": d[f"{c}.{name}"] for name, key in CASTOR_F_P_KEYS.items()}
        M |= {f"{c}.{key}": d[f"{c}.{name}"] for name, key in CASTOR_M_KEYS.items()}
    F_P["castor_inertia"], M["castor_inertia"] = d["F_P_castor_inertia"], d["M_castor_inertia_term"]
    return F_P, M
