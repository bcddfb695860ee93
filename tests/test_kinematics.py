"""Appendix A: the angular velocities of A.31-A.34 equal the sum of relative rates the model uses, and
the unit vectors and contact geometry have the properties A.13-A.23 state."""
import casadi as ca
import numpy as np

from castor_casadi.layout import Q
from castor_casadi.mechanics.frames import angular_velocity
from castor_casadi.bindings import castor_kinematics
from castor_casadi.parameters import P_NAMES
from conftest import random_design


def _functions():
    q, qd, p = ca.SX.sym("q", len(Q)), ca.SX.sym("qd", len(Q)), ca.SX.sym("p", len(P_NAMES))
    k = castor_kinematics(q, qd, {n: p[i] for i, n in enumerate(P_NAMES)})
    a31 = [angular_velocity(R, q, qd) for R in (k.R_NB, k.R_NF, k.R_NW)]
    used = [k.omega_B, k.omega_F, k.omega_W]
    geometry = [ca.dot(k.l, k.s), ca.dot(k.l, k.n), ca.dot(k.t, k.t), ca.dot(k.r_C - k.r_A, k.r_C - k.r_A),
                ca.dot(k.r_C - k.r_A, k.s), ca.dot(k.r_T - k.r_A, k.s)]
    return ca.Function("w", [q, qd, p], a31 + used), ca.Function("g", [q, qd, p], geometry)


def test_angular_velocities_a31_equal_relative_rates(rng):
    f, _ = _functions()
    for _ in range(20):
        p = random_design(rng).to_vector()
        q, qd = rng.uniform(-np.pi, np.pi, len(Q)), rng.normal(size=len(Q))
        out = [x.full().ravel() for x in f(q, qd, p)]
        for a, b in zip(out[:3], out[3:]):
            assert np.abs(a - b).max() <= 1e-12 * max(1.0, np.abs(a).max())


def test_unit_vectors_and_contact_geometry(rng):
    _, g = _functions()
    for _ in range(20):
        P = random_design(rng)
        q, qd = rng.uniform(-np.pi, np.pi, len(Q)), rng.normal(size=len(Q))
        l_s, l_n, t_t, rCA2, rCA_s, rTA_s = (float(x) for x in g(q, qd, P.to_vector()))
        assert abs(l_s) <= 1e-14 and abs(l_n) <= 1e-14 and abs(t_t - 1) <= 1e-14    # A.13, A.14
        assert abs(rCA2 - P.r_w ** 2) <= 1e-15 and abs(rCA_s) <= 1e-15               # A.22, A.23
        assert abs(rTA_s) <= 1e-15                                                  # A.24: T on the rim
