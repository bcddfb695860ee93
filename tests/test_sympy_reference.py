"""The CasADi model agrees with an independent plain-sympy derivation: the thesis chair
(castor_casadi/bench/reference_sympy.py) and chairs with several castors in shares mode
(castor_casadi/bench/reference_sympy_chair.py)."""
import dataclasses

import numpy as np
import pytest
import sympy as sp

from castor_casadi.chair import Castor, Chair, Share, builtin
from castor_casadi.model import chair_model, model
from castor_casadi.parameters import Parameters
from castor_casadi.bench.reference_sympy import _body_angular_velocity, derivation, reference_functions
from castor_casadi.bench.reference_sympy_chair import chair_reference
from conftest import random_design

#: seconds of CPU or more: left out of the fast tier (docs/testing.md)
pytestmark = pytest.mark.heavy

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


# --- chairs with several castors (castor_casadi/bench/reference_sympy_chair.py) -------------------------------------
CHAIR_RTOL = 1e-11


def _random_chair_p(rng, m, base: dict) -> np.ndarray:
    """A random design of a shares chair: every castor's geometry, torus tyre, masses and inertias, mount
    and share (the shares renormalised to sum to 1), the rear wheels' positions; random use."""
    v = dict(base)
    for c in m.castors:
        r_w = rng.uniform(0.05, 0.12)
        v |= {f"{c}.phi_x": rng.uniform(-0.2, 0.2), f"{c}.phi_y": rng.uniform(-0.2, 0.2),
              f"{c}.sigma": rng.uniform(-0.2, 0.2), f"{c}.L_ex": rng.uniform(0.03, 0.08),
              f"{c}.L_ey": rng.uniform(-0.02, 0.02), f"{c}.L_df": rng.uniform(0.1, 0.25), f"{c}.r_w": r_w,
              f"{c}.r_c": rng.uniform(0, 0.5) * r_w, f"{c}.m_w": rng.uniform(0.2, 2),
              f"{c}.m_f": rng.uniform(0.2, 2), f"{c}.I_w_s": rng.uniform(1e-3, 1e-2),
              f"{c}.I_w_d": rng.uniform(5e-4, 5e-3), **{f"{c}.I_f{i}": rng.uniform(1e-4, 5e-3) for i in (1, 2, 3)},
              f"{c}.a_f": rng.uniform(0.3, 0.6), f"{c}.b_f": rng.uniform(-0.25, 0.25)}
    shares = [n for n in v if n.endswith(".share")]
    drawn = rng.uniform(0.1, 1.0, len(shares))
    v |= dict(zip(shares, drawn / drawn.sum()))
    axle = rng.uniform(-0.05, 0.05)
    v |= {n: axle for n in v if n.endswith(".a") and n[0] == "r"}
    v |= {"v_wc": rng.choice([-1, 1]) * rng.uniform(0.3, 1.2), "kappa": rng.uniform(-1, 1),
          "F_P": rng.uniform(-20, 20), "M_P": rng.uniform(-5, 5), "I_B3_G": rng.uniform(2, 10),
          "a_P": rng.uniform(-0.2, 0.5), "b_P": rng.uniform(-0.3, 0.3), "f_rf": rng.uniform(0.005, 0.05),
          "f_rr": rng.uniform(0.005, 0.05)}
    return m.layouts["p"].pack(v)


def _chair_state(rng, m):
    q = {n: rng.normal() for n in m.layouts["q"].names}
    q |= {n: rng.uniform(-np.pi, np.pi) for n in q if n.startswith(("theta", "delta", "zeta"))}
    q |= {m.name("z_D", c): rng.uniform(-0.35, -0.2) for c in m.castors}
    return m.layouts["q"].pack(q), rng.normal(size=len(q))


def _three_castors() -> Chair:
    """The thesis's chair with three castors: one on the centre line in front of the axle, two at the front
    corners (shares 0.2, 0.15, 0.15; rear wheels 0.25 each)."""
    th = builtin("thesis")
    castors = (Castor("f1", 0.2, 0.0, phi_x=0.05, phi_y=0.1, support=Share(0.2)),
               Castor("f2", 0.44, 0.2, support=Share(0.15)), Castor("f3", 0.44, -0.2, support=Share(0.15)))
    wheels = tuple(dataclasses.replace(w, support=Share(0.25)) for w in th.wheels)
    return Chair("three_castors", th.body, castors, wheels, "shares", th.environment, th.use)


@pytest.mark.parametrize("chair, caregiver", [("four_wheel", "constraint"), ("four_wheel", "free"),
                                              ("four_wheel_both", "constraint"), ("four_wheel_both", "free"),
                                              ("three_castors", "constraint")])
def test_sympy_chair_reference_equals_the_chair_model(rng, chair, caregiver):
    """chair_model (components, TMT) against the independent sympy derivation (Lagrange, per part) of a
    chair with two (three) castors: M_bar, f, C, C_q, Cqq_qd, T and V to 1e-11 relative, at the built-in
    design and at random designs (geometry, torus tyres, masses, inertias, mounts, shares) and states."""
    built = _three_castors() if chair == "three_castors" else builtin(chair)
    structure, base = built.structure, dict(zip(built.p_layout().names, built.to_vector()))
    m, ref = chair_model(structure, caregiver), chair_reference(structure, caregiver)
    assert ref.q_names == m.layouts["q"].names and ref.constraint_names == m.constraint_names
    F = ref.functions()
    worst = dict.fromkeys(("M_bar", "f", "C", "C_q", "Cqq_qd", "T", "V"), 0.0)
    for i in range(4):
        p = m.layouts["p"].pack(base) if i == 0 else _random_chair_p(rng, m, base)
        q, qd = _chair_state(rng, m)
        for name, args in (("M_bar", (q, p)), ("f", (q, qd, p)), ("C_q", (q, p)), ("C", (q, qd, p)),
                           ("Cqq_qd", (q, qd, p))):
            a, b = m[name](*args).full(), F[name](*args)
            assert a.shape == b.shape, (name, a.shape, b.shape)
            worst[name] = max(worst[name], rel_err(a, b))
        for name, a, b in zip("TV", (x.full() for x in m["energy"](q, qd, p)), F["energy"](q, qd, p)):
            worst[name] = max(worst[name], rel_err(a, np.array(b)))
    assert max(worst.values()) <= CHAIR_RTOL, worst


def test_sympy_chair_reference_of_one_castor_is_the_thesis_reference(rng):
    """The per-part reference of the thesis-shaped chair (its p in the chair layout, b_f1 = 0) equals the
    thesis reference derivation (one expression for the whole chair, reference_sympy.Derivation)."""
    thesis = reference_functions("free")
    for _ in range(3):
        params = random_design(rng, b_f1=0.0, r_c=rng.uniform(0, 0.02))
        chair = Chair.from_parameters(params)
        F = chair_reference(chair.structure, "free").functions()
        q, qd = random_state(rng)
        for name, args in (("M_bar", (q,)), ("f", (q, qd)), ("C_q", (q,)), ("Cqq_qd", (q, qd)), ("C", (q, qd))):
            assert rel_err(F[name](*args, chair.to_vector()), thesis[name](*args, params.to_vector())) <= 1e-12
