"""The CasADi model agrees with an independent plain-sympy derivation (castor_casadi/reference_sympy.py)."""
import numpy as np
import pytest
import sympy as sp

from castor_casadi.model import model
from castor_casadi.parameters import Parameters
from castor_casadi.reference_sympy import _body_angular_velocity, derivation, reference_functions
from conftest import random_design

RTOL = 1e-9
N_STATES = 12


def random_state(rng):
    q = np.array([rng.normal(), rng.normal(), rng.uniform(-np.pi, np.pi), rng.uniform(-np.pi, np.pi),
                  rng.uniform(-np.pi, np.pi), rng.uniform(-0.35, -0.2)])
    return q, rng.normal(size=6)


def rel_err(a, b):
    return np.abs(a - b).max() / max(1.0, np.abs(a).max())


@pytest.mark.parametrize("caregiver", ["constraint", "free"])
def test_sympy_reference_equals_casadi(rng, caregiver):
    ref, cas = reference_functions(caregiver), model(caregiver)
    worst = dict.fromkeys(("M_bar", "f", "C_q", "Cqq_qd", "C"), 0.0)
    for i in range(N_STATES):
        p = random_design(rng, masses=i < N_STATES - 2).to_vector()    # the last two: massless castor
        q, qd = random_state(rng)
        for name, args in (("M_bar", (q, p)), ("f", (q, qd, p)), ("C_q", (q, p)),
                           ("Cqq_qd", (q, qd, p)), ("C", (q, qd, p))):
            a, b = cas[name](*args).full(), ref[name](*args)
            assert a.shape == b.shape, (name, a.shape, b.shape)
            worst[name] = max(worst[name], rel_err(a, b))
    assert max(worst.values()) <= RTOL, worst


def test_angular_velocities_match_A33(rng):
    """Composed body angular velocities equal A.31-A.34 applied to the rotation matrices."""
    d = derivation("constraint")
    args = [d.q, d.qd, d.p]
    for R, w in ((d.R_NF, d.w_F), (d.R_NW, d.w_W)):
        a33 = sp.lambdify(args, _body_angular_velocity(R, d.q, d.qd), cse=True)
        comp = sp.lambdify(args, w, cse=True)
        for _ in range(3):
            p = random_design(rng).to_vector()
            q, qd = random_state(rng)
            assert rel_err(np.asarray(a33(q, qd, p), float), np.asarray(comp(q, qd, p), float)) <= 1e-12


def test_reference_upright_castor_rolls_forward():
    """Independent of CasADi: an upright castor trailing straight behind its stem, with its contact point on
    the ground, satisfies every constraint when rolling forward with theta_dot = v_wc / r_w (Eq. 40)."""
    P = Parameters.table_ii(r_turn=1e12)
    z_D = -(P.L_df + P.r_w)
    q = np.array([0.3, -0.2, 0.0, 0.7, 0.0, z_D])
    qd = np.array([P.v_wc, 0, 0, P.v_wc / P.r_w, 0, 0])
    C = reference_functions("constraint")["C"](q, qd, P.to_vector())
    assert np.abs(C).max() < 1e-12
