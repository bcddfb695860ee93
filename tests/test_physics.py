"""The claims of docs/physics.md, on the CasADi model.

- the contact point's swivel derivative is d3 × (r_C - r_D) + rho l, rho = -r_w (t·d3)/(t·s) (1e-12, random
  states and tilted designs);
- the material contact point moves at r_C_dot - (r_w theta_dot + rho delta_dot) l: Eq. 41 exact, Eq. 40
  off by rho delta_dot (1e-12);
- at the multibody steady state the Eq. 23 swivel moment equals -F_l rho, at the Eq. 23 state it is zero
  (1e-12 N·m), and the sizes quoted for phi_x = 0.1 rad, straight line (to the digits printed).
"""
from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from castor_casadi.layout import Q
from castor_casadi.bindings import castor_kinematics
from castor_casadi.parameters import P_NAMES, Parameters
from castor_casadi.steady.thesis import solve_steady

TOL = 1e-12


@pytest.fixture(scope="module")
def identities():
    q, qd, p, F = ca.SX.sym("q", len(Q)), ca.SX.sym("qd", len(Q)), ca.SX.sym("p", len(P_NAMES)), ca.SX.sym("F", 3)
    P = {n: p[i] for i, n in enumerate(P_NAMES)}
    k = castor_kinematics(q, qd, P)
    rho = -P["r_w"] * ca.dot(k.t, k.d3) / ca.dot(k.t, k.s)
    d_delta = ca.jacobian(k.r_C, q[Q.index("delta")])
    r_C_dot, v = k.velocity(k.r_C), k.v_contact_material
    theta_dot, delta_dot = qd[Q.index("theta")], qd[Q.index("delta")]
    F_l, F_t, F_n = F[0], F[1], F[2]
    eq23 = ca.dot(ca.cross(k.r_C - k.r_D, F_l * k.l + F_t * k.t + F_n * k.n), k.d3)
    return ca.Function("identities", [q, qd, p, F], [
        d_delta - (ca.cross(k.d3, k.r_C - k.r_D) + rho * k.l),
        v - (r_C_dot - (P["r_w"] * theta_dot + rho * delta_dot) * k.l),
        ca.dot(v, k.t) - ca.dot(r_C_dot, k.t), rho, eq23,
    ], ["q", "qd", "p", "F"], ["contact_slide", "v_material", "lateral", "rho", "eq23_moment"])


def test_contact_point_slides_along_the_rim_and_eq40_misses_it(identities, rng):
    for _ in range(20):
        P = Parameters.table_ii(phi_x=rng.uniform(-0.3, 0.3), phi_y=rng.uniform(-0.3, 0.3),
                                sigma=rng.uniform(-0.3, 0.3), L_ey=rng.uniform(-0.02, 0.02))
        q, qd = rng.normal(size=len(Q)), rng.normal(size=len(Q))
        slide, v, lateral, rho, _ = identities(q, qd, P.to_vector(), np.zeros(3))
        assert np.abs(slide.full()).max() <= TOL and np.abs(v.full()).max() <= TOL
        assert abs(float(lateral)) <= TOL
        assert abs(float(rho)) > 1e-4                 # a tilted axis: the term is really there
    P = Parameters.table_ii()                          # vertical swivel axis: no sliding
    assert abs(float(identities(rng.normal(size=len(Q)), rng.normal(size=len(Q)), P.to_vector(), np.zeros(3))[3])) \
        <= TOL


@pytest.mark.parametrize("surface, dF_t, dM", [("hard", 1.28, 0.50), ("carpet", 2.24, 0.87)])
def test_multibody_swivel_moment_is_eq23_plus_F_l_rho(identities, surface, dF_t, dM):
    P = Parameters.table_ii(surface, phi_x=0.1)
    states = {sw: solve_steady(P, 0.0, swivel=sw) for sw in ("multibody", "eq23")}
    moments = {}
    for sw, s in states.items():
        q = np.zeros(len(Q))
        q[Q.index("delta")], q[Q.index("z_D")] = s.delta, s.z_D
        out = identities(q, np.zeros(len(Q)), P.to_vector(), [s.F_l, s.F_t, s.F_n])
        moments[sw] = (float(out[4]), s.F_l * float(out[3]), float(out[3]))
    assert abs(moments["eq23"][0]) <= TOL
    assert moments["multibody"][0] == pytest.approx(-moments["multibody"][1], abs=TOL)
    assert moments["multibody"][2] == pytest.approx(0.0095, abs=5e-5)      # "about 9.5 mm"
    mb, e23 = states["multibody"], states["eq23"]
    assert round(e23.F_t - mb.F_t, 2) == dF_t and round(e23.M_minus_P - mb.M_minus_P, 2) == dM
    if surface == "hard":
        assert (round(e23.F_t, 2), round(mb.F_t, 2)) == (33.44, 32.17)
