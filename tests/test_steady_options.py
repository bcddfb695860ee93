"""The thesis's extras as options of the one steady-state solver (castor_casadi.steady), on chairs other
than the thesis's: the Fig. 9 term split (``terms``), the Eq. 23 swivel row (``swivel``, per castor), the
small-angle comparison (``small_angle``); and the routing of a chair given as a name, a file, a Chair
or thesis Parameters."""
import dataclasses

import numpy as np
import pytest

from castor_casadi import steady
from castor_casadi.chair import Chair, builtin
from castor_casadi.parameters import Parameters
from castor_casadi.steady.small_angle import small_angle_steady_state
from castor_casadi.stability import with_castor_masses
from castor_casadi.steady.thesis import solve_steady

FOUR = builtin("four_wheel")          # f1: cant 0.05 rad, rake 0.1 rad; f2: an upright castor


def _sums(s):
    scale = abs(s.F_P) + abs(s.M_minus_P) + sum(abs(v) for v in s.M_minus_P_terms.values())
    return (abs(sum(s.F_P_terms.values()) - s.F_P) / scale, abs(sum(s.M_minus_P_terms.values()) - s.M_minus_P) / scale)


@pytest.mark.parametrize("kappa, v", [(0.0, 0.8), (0.7, 0.8), (-1.3, -0.6)])
def test_term_split_sums_to_F_P_and_M_minus_P_on_four_wheel(kappa, v):
    """Eqs. 15 and 21 per castor and for the axle: the terms sum to F_P and M'_-P to 1e-12; with massless
    castors the castors' inertia is zero, each castor's F_P term is -F_B1,D and its moment terms are
    M_B3,D - b_f F_B1,D + a_f F_B2,D."""
    s = steady.solve(FOUR, kappa, v, terms=True)
    assert max(_sums(s)) <= 1e-12
    assert set(s.F_P_terms) == {"inertial", "f1.castor", "f2.castor", "rear_rolling", "castor_inertia"}
    assert {"f1.M_B3_D", "f2.b_f_F_B1_D", "f2.a_f_F_B2_D", "axle_lateral"} <= set(s.M_minus_P_terms)
    assert abs(s.F_P_terms["castor_inertia"]) <= 1e-12 * abs(s.F_P) + 1e-13
    assert abs(s.M_minus_P_terms["castor_inertia"]) <= 1e-12 * max(1.0, abs(s.M_minus_P))
    for c in s.castors:
        castor = FOUR.component(c.name)
        assert s.F_P_terms[f"{c.name}.castor"] == -c.F_B1_D
        assert s.M_minus_P_terms[f"{c.name}.M_B3_D"] == c.M_B3_D
        assert s.M_minus_P_terms[f"{c.name}.b_f_F_B1_D"] == pytest.approx(-castor.b_f * c.F_B1_D, rel=1e-14, abs=1e-14)
    assert s.M_minus_P_terms["axle_lateral"] == 0.0                  # the axle through B
    # the inertial terms: the mass centre G in uniform rotation (Eq. 14), b_G = 0 here
    w = v * kappa
    assert s.F_P_terms["inertial"] == pytest.approx(-FOUR.body.m_wc * FOUR.a_G * w ** 2, rel=1e-12, abs=1e-12)
    assert s.M_minus_P_terms["inertial"] == pytest.approx(-FOUR.body.m_wc * FOUR.a_G * w * v, rel=1e-12, abs=1e-12)


def test_term_split_with_castor_masses_and_an_axle_behind_B():
    """Castor masses: their inertia is the remainder (nonzero in a turn), the sums still hold. An axle at
    a = -0.1 m (B ahead of it): B slips sideways, y_B_dot = 0.1 zeta_z_dot, the axle's lateral force has a
    moment about B, and the split still sums to 1e-12."""
    heavy = with_castor_masses(FOUR)
    s = steady.solve(heavy, 0.9, terms=True)
    assert max(_sums(s)) <= 1e-12 and abs(s.F_P_terms["castor_inertia"]) > 1e-3
    behind = dataclasses.replace(FOUR, name="axle_behind", wheels=tuple(dataclasses.replace(w, a=-0.1)
                                                                        for w in FOUR.wheels))
    s = steady.solve(behind, 0.9, terms=True)
    assert max(_sums(s)) <= 1e-12
    assert s.M_minus_P_terms["axle_lateral"] == pytest.approx(-0.1 * s.F_rear_lateral, rel=1e-12)
    out = steady.sweep(behind, kappa=[0.0, 0.9], terms=True)
    assert out["M_axle_lateral_term"][1] == s.M_minus_P_terms["axle_lateral"]
    total = out["F_P_inertial"] + out["F_P_rear_rolling"] + out["F_P_castor_inertia"]
    total = total + sum(out[f"{c}.F_P_castor"] for c in ("f1", "f2"))
    assert np.allclose(total, out["F_P"], rtol=1e-12, atol=1e-12)


def test_the_thesis_chair_as_a_chair_has_the_thesis_terms():
    """The thesis chair given as a Chair (its chair model) has Fig. 9's terms of the thesis binding."""
    P = Parameters.table_ii(phi_x=0.1, phi_y=0.05)
    a, b = solve_steady(P, 0.7), steady.solve(Chair.from_parameters(P), 0.7, terms=True)
    pairs = [("inertial", "inertial"), ("castor", "f1.castor"), ("rear_rolling", "rear_rolling")]
    for key, other in pairs:
        assert b.F_P_terms[other] == pytest.approx(a.F_P_terms[key], rel=1e-12, abs=1e-12)
    for key, other in [("M_B3_D", "f1.M_B3_D"), ("a_f1_F_B2_D", "f1.a_f_F_B2_D"), ("inertial", "inertial")]:
        assert b.M_minus_P_terms[other] == pytest.approx(a.M_minus_P_terms[key], rel=1e-12, abs=1e-12)


def test_terms_refused_in_springs_mode():
    with pytest.raises(ValueError, match=r"chair spring_castor: terms: the Fig. 9 split .* load mode 'shares'"):
        steady.solve("spring_castor", 0.0, terms=True)


def test_eq23_row_equals_the_multibody_row_for_an_upright_massless_castor():
    """Eq. 23 on four_wheel's upright castor f2 only: the rolling resistance's couple F_l rho vanishes on a
    vertical swivel axis, so the state is the multibody one to 1e-12 (a lateral trail L_ey gives f2 a
    lateral force); on the canted f1 the two rows differ by about r_w phi_x F_l / L_ex."""
    chair = FOUR.with_(**{"f2.L_ey": 0.01})
    a, b = steady.solve(chair, 0.5), steady.solve(chair, 0.5, swivel={"f2": "eq23"})
    assert b.swivel == {"f1": "multibody", "f2": "eq23"}
    scale = max(c.F_n for c in a.castors)
    for x, y in ((a.F_P, b.F_P), (a.M_prime_P, b.M_prime_P), (a.F_rear_lateral, b.F_rear_lateral)):
        assert abs(x - y) <= 1e-12 * scale
    for ca_, cb in zip(a.castors, b.castors):
        assert abs(ca_.F_t - cb.F_t) <= 1e-12 * scale and ca_.delta == cb.delta
    assert abs(a.castor("f2").F_t) > 0.5                  # -F_l L_ey / L_ex = 0.67 N
    both = steady.solve(chair, 0.5, swivel="eq23")
    f1 = chair.component("f1")
    assert abs(both.castor("f2").F_t - a.castor("f2").F_t) <= 1e-12 * scale
    couple = f1.r_w * f1.phi_x * abs(a.castor("f1").F_l) / f1.L_ex
    assert 0.5 * couple < abs(both.castor("f1").F_t - a.castor("f1").F_t) < 2 * couple


def test_eq23_of_the_thesis_chair_as_a_chair_is_the_thesis_binding_s():
    P = Parameters.table_ii(phi_x=0.1)
    a, b = solve_steady(P, 0.3, swivel="eq23"), steady.solve(Chair.from_parameters(P), 0.3, swivel="eq23")
    for key in ("F_t", "F_P", "M_prime_P", "delta"):
        assert getattr(b, key) == pytest.approx(getattr(a, key), rel=1e-12, abs=1e-12), key


def test_swivel_option_refusals():
    with pytest.raises(ValueError, match=r"swivel for 'f3': not a castor of this chair; castors: f1, f2"):
        steady.solve(FOUR, 0.0, swivel={"f3": "eq23"})
    with pytest.raises(ValueError, match=r"swivel = 'eq22' \(castor f2\); allowed: multibody, eq23"):
        steady.solve(FOUR, 0.0, swivel={"f2": "eq22"})
    with pytest.raises(ValueError, match=r"swivel = 'eq22'; allowed: multibody, eq23"):
        solve_steady(Parameters(), 0.0, swivel="eq22")


def test_small_angle_of_the_thesis_chair_is_section_v_c_s():
    """The small-angle comparison at the exact swivel angle: for the thesis chair the numbers of
    small_angle_steady_state with the exact delta (the thesis's Section V-C), to 1e-12."""
    P = Parameters.table_ii(phi_x=0.1, phi_y=0.05, sigma=0.03, L_ey=0.005)
    for kappa in (0.0, 0.6, -1.0):
        s = steady.solve(P, kappa, small_angle=True)
        ref = small_angle_steady_state(P, kappa, delta=s.delta)
        assert s.small_angle["F_P"] == pytest.approx(float(ref["F_P"]), rel=1e-12, abs=1e-12)
        assert s.small_angle["M_minus_P"] == pytest.approx(float(ref["M_minus_P"]), rel=1e-12, abs=1e-12)
        assert s.small_angle["castors"]["f1"]["F_t"] == pytest.approx(float(ref["F_t"]), rel=1e-12)
        assert abs(s.small_angle["castors"]["f1"]["F_t"] - s.F_t) < 0.05 * abs(s.F_t)    # first order


def test_small_angle_on_four_wheel_per_castor():
    """On four_wheel the upright castor's small-angle forces are its exact ones (Eqs. 25 and 32 are exact
    for a vertical swivel axis with a disc tyre); the modified castor's agree to first order; a sweep has
    the same numbers as its points."""
    chair = FOUR.with_(**{"f2.L_ey": 0.01})
    s = steady.solve(chair, 0.5, small_angle=True)
    up, exact = s.small_angle["castors"]["f2"], s.castor("f2")
    for key in ("F_t", "F_B1_D", "F_B2_D", "M_B3_D"):
        assert abs(up[key] - getattr(exact, key)) <= 1e-12 * exact.F_n, key
    f1 = s.small_angle["castors"]["f1"]
    assert f1["F_t"] != s.castor("f1").F_t and abs(f1["F_t"] - s.castor("f1").F_t) < 0.05 * abs(s.castor("f1").F_t)
    out = steady.sweep(chair, kappa=[0.0, 0.5], small_angle=True)
    assert out["small_angle.F_P"][1] == pytest.approx(s.small_angle["F_P"], rel=1e-13)
    assert out["f2.small_angle.F_t"][1] == pytest.approx(up["F_t"], rel=1e-13)


def test_a_chair_given_by_name_file_object_or_parameters(tmp_path):
    """One solve for every form of a chair: a built-in name, a chair file, a Chair, thesis Parameters."""
    path = tmp_path / "four.toml"
    FOUR.save_toml(path)
    by = [steady.solve(x, 0.5) for x in ("four_wheel", path, str(path), FOUR)]
    assert all(s.as_json() == by[0].as_json() for s in by)
    t = steady.solve(Parameters.table_ii(), 0.5)
    assert t.chair == "thesis" and [w["name"] for w in t.wheels] == ["f1", "r1", "r2"]
    with pytest.raises(TypeError, match="expected a chair .* got int"):
        steady.solve(3, 0.5)
    with pytest.raises(ValueError, match="not a built-in chair"):
        steady.solve("three_wheel", 0.5)


def test_statics_take_a_chair_by_name_as_well():
    """static.statics (what `castor-casadi static` prints) routes like steady.solve: a name is the chair."""
    from castor_casadi.static import statics
    by_name, by_chair = statics("four_wheel", 0.5), statics(FOUR, 0.5)
    assert by_name.as_json() == by_chair.as_json() and [s.castor for s in by_name.castors] == ["f1", "f2"]
    assert set(statics(Parameters.table_ii(phi_x=0.1)).as_json()) == {"delta_pref", "l_pref", "V_pref", "delta_run",
                                                                     "barrier", "height_change"}


def test_a_chair_whose_castor_slips_is_solved_with_its_slip():
    """(tests/test_steady_compliant.py has the physics.) The slipping castor gets its slip angle, the rigid
    one alpha = y_D = 0; the rigid chair's result has neither key."""
    chair = with_castor_masses(FOUR).with_(**{"f1.C_alpha": 2e4})
    s, rigid = steady.solve(chair, 0.3), steady.solve(chair.without_compliances(), 0.3)
    assert s.castors[0].alpha < 0 and s.castors[1].alpha == 0.0 and s.castors[1].y_D == 0.0
    assert s.castors[0].delta != rigid.castors[0].delta and "alpha" not in rigid.castors[0].as_json()
