"""Floors that are not flat (issue 21; docs/slopes.md): the inclined floor's model, its closed forms, the
loads on a slope, its invariants (Lagrange = TMT, power balance with gravity's work, mirror symmetry) and
the level floor unchanged."""
import json
import re
import math

import casadi as ca
import numpy as np
import pytest

from castor_casadi import steady
from castor_casadi.steady import floors
from castor_casadi.chair import Body, Castor, Chair, ChairError, FixedWheel, Share, builtin, load_chair
from castor_casadi.cli import main
from castor_casadi.mechanics import system as mechanics
from castor_casadi.model import chair_model, model
from castor_casadi.parameters import P_LAYOUT, ParameterError, Parameters
from test_chair_invariants import (_mirror_maps, _power_functions, consistent_state, mirror_values, random_state,
                                   random_values)
from test_chair_model import relative_error
from test_chair_springs import springs_chair

W = 1000.0                                   # Table II: m_wc g
RAMP = 0.08314                               # 1:12, the must-show
THESIS = builtin("thesis")


def _json(capsys, *argv) -> dict:
    assert main(["steady", *argv, "--json"]) == 0
    return json.loads(capsys.readouterr().out)


def _u(grade, cross_slope=0.0):
    s_g, s_c = math.sin(grade), math.sin(cross_slope)
    return -s_g, s_c, math.sqrt(1 - s_g ** 2 - s_c ** 2)


# --- the level floor is today's model -----------------------------------------------------------------------
def test_level_floor_has_no_slope_terms():
    """A level chair's structure, p and file are those of before the floor (no grade, no cross_slope); the
    thesis binding's p is the legacy 32 entries; the floor is a chair's, not the Parameters'."""
    assert THESIS.structure.floor == "level" and "grade" not in THESIS.p_layout()
    assert repr(THESIS.structure) == ("ChairStructure(load_mode='shares', castors=('f1',), wheels=('r1', 'r2'), "
                                      "rigid=())")
    assert model().layouts["p"] is P_LAYOUT and len(P_LAYOUT) == 32
    assert "grade" not in THESIS.to_toml() and "cross_slope" not in THESIS.to_toml()
    inclined = THESIS.with_(grade=RAMP)
    assert inclined.structure.floor == "inclined" and inclined.p_layout().names[12:14] == ("grade", "cross_slope")
    assert inclined.with_(grade=0.0).structure == THESIS.structure
    with pytest.raises(ChairError, match="inclined floor"):
        inclined.to_parameters()
    with pytest.raises(ParameterError, match="unknown parameter 'grade'"):
        Parameters().with_(grade=0.1)


@pytest.mark.parametrize("name", ["thesis", "three_springs"])
def test_inclined_model_at_level_equals_the_level_model(rng, name):
    """The inclined floor's model at grade = cross_slope = 0 equals the level model (M_bar, f, C, C_q,
    Cqq_qd, T, V) to 1e-12 at random designs and states: the slope terms vanish there."""
    chair = springs_chair() if name == "three_springs" else builtin(name)
    level, inclined = chair_model(chair.structure, "free"), chair_model(chair.structure_on(True), "free")
    for _ in range(2):
        v = random_values(rng, chair)
        p, p_i = level.layouts["p"].pack(v), inclined.layouts["p"].pack(v | {"grade": 0.0, "cross_slope": 0.0})
        q, qd = random_state(rng, level, v)
        for f, args in (("M_bar", (q,)), ("f", (q, qd)), ("C", (q, qd)), ("C_q", (q,)), ("Cqq_qd", (q, qd))):
            assert relative_error(inclined[f](*args, p_i), level[f](*args, p)) <= 1e-12
        for a, b in zip(inclined["energy"](q, qd, p_i), level["energy"](q, qd, p)):
            assert abs(float(a) - float(b)) <= 1e-12 * max(1.0, abs(float(b)))


# --- closed forms (docs/slopes.md) --------------------------------------------------------------------------
def test_ramp_push_force_is_the_closed_form(capsys):
    """Must-show: `steady --set grade=0.08314 --set b_P=0.35 --json` on the thesis chair (upright castor)
    gives F_P = W sin(grade) + the rolling resistance of the normal loads, f_rf P_f W cos + f_rr (1 - P_f) W
    cos, to 1e-9, and |M_P| = 0.35 F_P; the normal loads are the shares of W cos(grade)."""
    d = _json(capsys, "--set", f"grade={RAMP}", "--set", "b_P=0.35")
    assert d["grade"] == RAMP and d["cross_slope"] == 0.0
    cos = math.cos(RAMP)
    closed = W * math.sin(RAMP) + (0.02 / 3 + 0.005 * 2 / 3) * W * cos
    assert abs(d["F_P"] - closed) <= 1e-9
    assert abs(abs(d["M_P"]) - 0.35 * d["F_P"]) <= 1e-9 and abs(d["M_prime_P"]) <= 1e-12
    loads = {w["name"]: w["F_n"] for w in d["wheels"]}
    assert max(abs(loads[n] - W * cos / 3) for n in loads) <= 1e-9
    assert abs(d["F_P"] - (W * math.sin(RAMP) + 0.02 * loads["f1"] + 0.005 * (loads["r1"] + loads["r2"]))) <= 1e-9


def test_ramp_push_force_with_castor_masses_and_cross_slope():
    """With castor masses (fork 0.5 kg, wheel 0.3 kg) and a cross-slope too: F_P = (m_wc + m_c) g sin(grade)
    + f_rf (P_f m_wc + m_c) g u_3 + f_rr (1 - P_f) m_wc g u_3 (u_3 = sqrt(1 - sin^2 grade - sin^2 cross)),
    to 1e-9: the push carries every weight's downhill component and the rolling resistance of the loads."""
    chair = THESIS.with_(m_f=0.5, m_w=0.3, I_w_s=1e-3, I_w_d=5e-4, grade=-0.05, cross_slope=0.03)
    s = steady.solve(chair, kappa=0.0)
    m_wc, m_c, g = chair.body.m_wc, 0.8, 9.81
    u = _u(-0.05, 0.03)
    closed = -(m_wc + m_c) * g * u[0] + 0.02 * (m_wc / 3 + m_c) * g * u[2] + 0.005 * (2 / 3) * m_wc * g * u[2]
    assert abs(s.F_P - closed) <= 1e-9


def test_cross_slope_free_moment_is_the_lateral_balance(capsys):
    """Must-show: on a cross-slope the upright-castor chair's free moment follows from the lateral balance
    of the weight at G against the fixed wheels' axle: dM_P/d(cross_slope) = -W a_G at 0 (central
    difference at +-1e-4 rad, to 1e-6 relative), M_P(+-1e-4) = M_P(0) +- 1e-4 dM_P/d(cross_slope) to first
    order, and `steady --set cross_slope=0.02` gives the exact M_P = -W a_G sin + b_P F_P(0) cos (1e-9)."""
    rate = floors.cross_slope_moment_rate(THESIS)
    assert rate == pytest.approx(-W * 0.44 / 3, rel=1e-15)
    M = {h: _json(capsys, "--set", f"cross_slope={h!r}")["M_P"] for h in (-1e-4, 1e-4)}
    M[0.0] = _json(capsys)["M_P"]
    assert abs((M[1e-4] - M[-1e-4]) / 2e-4 - rate) <= 1e-6 * abs(rate)
    for h in (-1e-4, 1e-4):                      # first order: the rest is b_P F_P (cos - 1), 1.4e-8 N m
        assert abs(M[h] - M[0.0] - h * rate) <= 1e-6 * abs(h * rate)
    d = _json(capsys, "--set", "cross_slope=0.02")
    assert abs(d["M_P"] - (rate * math.sin(0.02) + 0.283 * 10.0 * math.cos(0.02))) <= 1e-9
    assert abs(d["M_P"] - (M[0.0] + 0.02 * rate)) <= 1e-3 * abs(0.02 * rate)          # to first order


def _offset_chair() -> Chair:
    """A four-wheeled shares chair with G off the centre line (b_G = 0.02 m) and canted, raked, banked
    castors of different trails."""
    castors = (Castor("f1", 0.45, 0.2, phi_x=0.08, phi_y=0.12, sigma=0.03, L_ex=0.06, support=Share(0.2)),
               Castor("f2", 0.42, -0.18, phi_x=-0.04, L_ex=0.045, r_c=0.01, support=Share(0.15)))
    wheels = (FixedWheel("r1", 0.0, 0.28, support=Share(0.35)), FixedWheel("r2", 0.0, -0.28, support=Share(0.3)))
    return Chair("offset", Body(), castors, wheels, "shares")


@pytest.mark.parametrize("chair", [builtin("four_wheel"), _offset_chair()], ids=["four_wheel", "offset"])
def test_shares_closed_forms_for_any_castor(chair):
    """A shares chair with massless castors on any floor: F_P = u_3 F_P(level) + W sin(grade) and
    M'_P = u_3 M'_P(level) - W (a_G sin(cross_slope) + b_G sin(grade)), to 1e-9, whatever its castors'
    geometry (their forces scale with the normal load); the zero-moment push position moves by
    W a_G tan(cross_slope) / F_P on a cross-slope."""
    runs = floors.straight_runs(chair, (floors.LEVEL, *floors.FLOORS, floors.Floor("both", -0.06, 0.04)))
    level = runs[0]
    assert level.floor.grade == level.floor.cross_slope == 0.0
    for r in runs:
        g, c = r.floor.grade, r.floor.cross_slope
        assert abs(r.F_P - floors.shares_push_force(chair, level.F_P, g, c)) <= 1e-9
        assert abs(r.M_prime_P - floors.shares_free_moment(chair, level.M_prime_P, g, c)) <= 1e-9
        assert abs(r.M_P - (r.M_prime_P + chair.body.b_P * r.F_P)) <= 1e-12
        assert r.note.startswith(f"chair {chair.name} is in shares mode") == (g != 0 or c != 0)
        assert r.state.floor == {"grade": g, "cross_slope": c}         # the inclined model, also at 0
    right = runs[1]
    shift = W * chair.a_G * math.tan(right.floor.cross_slope) / level.F_P
    assert abs(right.b_P_zero - (level.b_P_zero + shift)) <= 1e-9


def test_a_turn_on_a_slope_is_refused(capsys):
    """A steady turn on a slope is not a steady state: refused in one line with the reason (library and
    command line, exit 2); a straight run through the level floor and a turn on the level are not."""
    with pytest.raises(ParameterError, match="a steady turn on a slope is not a steady state"):
        steady.solve(THESIS.with_(cross_slope=0.02), kappa=0.5)
    with pytest.raises(ParameterError, match=r"point 1 of 2\): a steady turn"):
        steady.sweep(THESIS, kappa=0.5, vary={"grade": [0.0, 0.05]})
    out = steady.sweep(THESIS, kappa=0.0, vary={"grade": [0.0, 0.05]})
    assert out["F_P"][0] == pytest.approx(10.0, abs=1e-12) and list(out["grade"]) == [0.0, 0.05]
    assert main(["steady", "--set", "grade=0.05", "--curvature", "0.5"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "not a steady state" in err and "Traceback" not in err
    assert main(["steady", "--set", "grade=0.9"]) == 2
    assert "grade = 0.9 rad is outside the allowed range (-0.785398, 0.785398)" in capsys.readouterr().err


def test_floor_in_files_and_design_files(tmp_path):
    """grade and cross_slope in a chair file's [environment] (written when not 0, loaded back identically)
    and in a single-castor design file (its chair on that floor)."""
    chair = builtin("four_wheel").with_(grade=0.05, cross_slope=-0.02)
    chair.save_toml(tmp_path / "c.toml")
    assert load_chair(tmp_path / "c.toml") == chair.with_() and "cross_slope = -0.02" in chair.to_toml()
    (tmp_path / "d.toml").write_text("[design]\nphi_x = 0.1\n\n[environment]\nf_rf = 0.03\ngrade = 0.05\n")
    design = load_chair(tmp_path / "d.toml")
    assert design.environment.grade == 0.05 and design.environment.f_rf == 0.03 and design.castors[0].phi_x == 0.1
    (tmp_path / "e.toml").write_text("[environment]\ngrade = 1.0\n")
    with pytest.raises(ChairError, match=r"e.toml: \[environment\]: grade = 1.0 rad is outside"):
        load_chair(tmp_path / "e.toml")


# --- loads on a slope (springs mode) -------------------------------------------------------------------------
@pytest.mark.heavy
@pytest.mark.parametrize("floor", [dict(grade=RAMP), dict(cross_slope=0.02), dict(grade=-RAMP, cross_slope=-0.02)])
def test_springs_loads_follow_the_slope(floor):
    """spring_castor with G 0.5 m high (no rolling resistance): its straight run's loads equal the plate's
    equilibrium on the slope (chair.rest_loads(): normal weights, the along-floor components at their
    heights) to within W times the chair's tilt on its springs; a ramp up moves load to the rear wheels,
    a cross-slope to the downhill side, by far more than that; the push is the weight's downhill component
    (exactly, through the chair's pitch)."""
    chair = builtin("spring_castor").with_(h_G=0.5, f_rf=0.0, f_rr=0.0, **floor)
    level = builtin("spring_castor").with_(h_G=0.5, f_rf=0.0, f_rr=0.0)
    s = steady.solve(chair, kappa=0.0)
    loads, plate, flat = {w["name"]: w["F_n"] for w in s.wheels}, chair.rest_loads(), level.rest_loads()
    tilt = abs(s.pose["zeta_y"]) + abs(s.pose["zeta_x"])
    assert max(abs(loads[n] - plate[n]) for n in loads) <= W * tilt
    assert abs(sum(plate.values()) - W * _u(chair.environment.grade, chair.environment.cross_slope)[2]) <= 1e-9
    g, c = chair.environment.grade, chair.environment.cross_slope
    rear = plate["r1"] + plate["r2"] - flat["r1"] - flat["r2"]
    right = plate["r1"] + plate["f2"] - flat["r1"] - flat["f2"] - (plate["r2"] + plate["f3"] - flat["r2"] - flat["f3"])
    assert np.sign(rear) == np.sign(g) and abs(rear) > 20 * W * tilt if g else True
    assert np.sign(right) == np.sign(c) and abs(right) > 20 * W * tilt if c else True
    # power balance: F_P v_wc = W sin(grade) |v_B|, with v_wc = v_B . b1 = |v_B| cos(pitch); pitch and roll
    # together yaw the fixed wheels' axle by about their product, so the run is that far off n1 (a pull of
    # W sin(cross_slope) pitch roll on the cross-slope)
    assert abs(s.F_P - W * math.sin(g) / math.cos(s.pose["zeta_y"])) <= W * tilt ** 2


def test_springs_counterpart_and_load_note():
    """The springs counterpart of a shares chair keeps G (shares' a_G, b_G) at the given height on equal
    springs preloaded with its level rest loads, so that the three-wheeler stands level on the level floor;
    its loads transfer on a ramp (the castor loses 30 % up 1:12) where the shares chair's do not (note)."""
    springs = floors.springs_counterpart(THESIS.with_(f_rf=0.0, f_rr=0.0), h_G=0.5)
    assert springs.load_mode == "springs" and springs.body.a_G == THESIS.a_G and springs.body.h_G == 0.5
    level, ramp = floors.straight_runs(springs, (floors.LEVEL, floors.FLOORS[2]))
    assert max(abs(x) for x in level.state.pose.values()) <= 1e-12
    f1 = [r.state.castor("f1").F_n for r in (level, ramp)]
    assert f1[1] == pytest.approx(0.70 * f1[0], abs=0.01 * f1[0]) and ramp.note == ""
    assert "do not transfer" in floors.load_note(THESIS, floors.FLOORS[2])
    assert floors.load_note(THESIS, floors.LEVEL) == ""


# --- invariants on an inclined floor -------------------------------------------------------------------------
CASES = [("thesis", "constraint"), ("thesis", "free"), ("four_wheel", "free"), ("three_springs", "free")]


@pytest.fixture(params=CASES, ids=[f"{n}-{c}" for n, c in CASES])
def inclined(request):
    name, caregiver = request.param
    chair = (springs_chair() if name == "three_springs" else builtin(name)).with_(grade=0.06, cross_slope=-0.03)
    return chair, chair_model(chair.structure, caregiver)


def _draws(rng, chair, m, n=3):
    out = []
    for _ in range(n):
        v = random_values(rng, chair) | {"grade": rng.uniform(-0.2, 0.2), "cross_slope": rng.uniform(-0.2, 0.2)}
        out.append((v, m.layouts["p"].pack(v)))
    return out


def test_inclined_lagrange_equals_tmt(rng, inclined):
    """Lagrange (gravity as the potential of the floor's weights) = TMT (their generalized forces), 1e-9."""
    chair, m = inclined
    M_l, f_l = mechanics.lagrange(m.system)
    lagrange = ca.Function("lagrange", [m.q, m.qd, m.p], [M_l, f_l])
    for v, p in _draws(rng, chair, m):
        q, qd = random_state(rng, m, v)
        M, f = lagrange(q, qd, p)
        assert relative_error(M, m["M_bar"](q, p)) <= 1e-9 and relative_error(f, m["f"](q, qd, p)) <= 1e-9


def test_inclined_power_balance(rng, inclined):
    """dE/dt (E = T + V, V with the floor's gravity) = the power of the non-conservative forces and the
    constraints, 1e-12; in free rolling on the slope E is conserved while the chair runs down it (T and V
    exchange energy)."""
    chair, m = inclined
    grad_E, power, _ = _power_functions(m)
    free = m.options.caregiver == "free"
    for i, (v, p) in enumerate(_draws(rng, chair, m)):
        if i == 0 and free:
            v = v | {"f_rf": 0.0, "f_rr": 0.0, "F_P": 0.0, "M_P": 0.0} | {
                f"{c.name}.c": 0.0 for c in chair.components if chair.load_mode == "springs"} | {
                f"{c.name}.c_delta": 0.0 for c in chair.castors}
            p = m.layouts["p"].pack(v)
        q, qd = consistent_state(rng, m, p, v)
        qdd, lam = (x.full().ravel() for x in m["rhs"](q, qd, p))
        E_q, E_qd = (x.full().ravel() for x in grad_E(q, qd, p))
        dE = [E_q @ np.asarray(qd).ravel(), E_qd @ qdd]
        P = power(q, qd, p, lam).full().ravel()
        scale = max(1.0, np.abs(P).max(), *np.abs(dE))
        assert abs(sum(dE) - P.sum()) <= 1e-12 * scale
        if i == 0 and free:
            assert np.abs(P).max() <= 1e-12 * scale and abs(sum(dE)) <= 1e-12 * scale
            assert abs(dE[0]) > 1.0                  # gravity does work on the moving chair


def test_inclined_mirror_symmetry(rng, inclined):
    """cross_slope -> -cross_slope with the mirrored chair (mounts, cants, banks, lateral trails, G's b_G,
    push point, curvature, free moment) gives the mirrored motion, 1e-12; the grade stays."""
    chair, m = inclined
    (iq, sq), (il, sl), (ir, sr) = _mirror_maps(m, {c.name: c.name for c in chair.components})
    for v, p in _draws(rng, chair, m, 2):
        mirrored = mirror_values(v, {c.name: c.name for c in chair.components})
        assert mirrored["grade"] == v["grade"] and mirrored["cross_slope"] == v["cross_slope"]
        p_m = m.layouts["p"].pack(mirrored | {"cross_slope": -v["cross_slope"]})
        q, qd = random_state(rng, m, v)
        q_m, qd_m = (sq * np.asarray(q).ravel())[iq], (sq * np.asarray(qd).ravel())[iq]
        qdd, lam = (x.full().ravel() for x in m["rhs"](q, qd, p))
        qdd_m, lam_m = (x.full().ravel() for x in m["rhs"](q_m, qd_m, p_m))
        assert relative_error(qdd_m, (sq * qdd)[iq]) <= 1e-12
        assert relative_error(lam_m, (sl * lam)[il]) <= 1e-12
        r, r_m = m["reactions"](q, qd, p).full().ravel(), m["reactions"](q_m, qd_m, p_m).full().ravel()
        assert relative_error(r_m, (sr * r)[ir]) <= 1e-12


# --- stability and simulation on a slope ---------------------------------------------------------------------
def test_stability_heading_on_slopes():
    """The free chair on a slope: the heading is a state; on a pure cross-slope (G on the centre line) it is
    neutral (a change of heading only changes the push the run needs); up a ramp it is unstable (G ahead of
    the axle: the weight turns the chair across the slope), down a ramp stable."""
    from castor_casadi import stability as st
    growth = {}
    for name, floor in (("cross", dict(cross_slope=0.02)), ("up", dict(grade=0.05)), ("down", dict(grade=-0.05))):
        modes, lm, _ = st.sweeps.modes_at(THESIS.with_(**floor), 0.8)
        assert lm.states[0] == "zeta_z"
        kinds = [m.kind for m in modes]
        assert kinds.count("neutral") == (2 if name == "cross" else 1)
        growth[name] = st.modes.growth(modes)
    assert growth["up"] > 0.1 and growth["down"] < 0 and growth["cross"] < 0


def test_simulation_settles_to_the_ramp_steady_state(tmp_path):
    """The multibody simulation (prescribed motion) up a 1:12 ramp with a canted castor settles to the
    steady state's push force and free moment (to 1e-3: the protocol stops at |delta_dot| < 0.01 rad/s)."""
    from castor_casadi.simulation import simulate
    chair = THESIS.with_(grade=RAMP, phi_x=0.1)
    res = simulate(chair, t_end=2.0, dt_out=0.05)
    s = steady.solve(chair, kappa=0.0)
    assert res.final["reached_steady"]
    assert res.final["F_P"] == pytest.approx(s.F_P, rel=1e-3)
    assert res.final["M_prime_P"] == pytest.approx(s.M_prime_P, rel=1e-3)


def test_floor_of_a_plane_in_any_heading():
    """A plane's grade and cross-slope along and across the path in any heading: the weight's pull along the
    floor has the plane's magnitude sin(slope) W in every heading, along the fall line."""
    slope = floors.RAMP_1_12
    assert floors.Floor.of_plane("up", slope, math.pi).grade == pytest.approx(slope, abs=1e-15)
    across = floors.Floor.of_plane("across", slope, math.pi / 2)
    assert across.cross_slope == pytest.approx(slope, abs=1e-15) and abs(across.grade) <= 1e-16
    for heading in np.linspace(-3, 3, 7):
        f = floors.Floor.of_plane("f", slope, heading)
        u = _u(f.grade, f.cross_slope)
        assert math.hypot(u[0], u[1]) == pytest.approx(math.sin(slope), rel=1e-14)
        assert math.atan2(u[1], u[0]) == pytest.approx(heading, abs=1e-12)


def _richter_chair(P_f: float) -> Chair:
    """docs/slopes.md's chair of Richter et al.'s kind: W = 850 N, two upright castors at (0.40, +-0.20) m
    carrying P_f together, rear wheels at +-0.28 m."""
    castors = tuple(Castor(n, 0.40, b, support=Share(P_f / 2)) for n, b in (("f1", 0.2), ("f2", -0.2)))
    wheels = tuple(FixedWheel(n, 0.0, b, support=Share((1 - P_f) / 2)) for n, b in (("r1", 0.28), ("r2", -0.28)))
    return Chair("richter", Body(m_wc=850.0 / 9.81), castors, wheels, "shares")


def test_downhill_moment_per_degree_against_richter():
    """docs/slopes.md's comparison: the downhill turning moment per degree of cross-slope, the secant from
    the level run at Richter et al.'s 3 and 6 degrees, is W a_G pi/180 to the stated digits: 0.890 and
    0.888 N m/deg for a self-propelled chair with 15 % on its castors (Richter: 0.87 on average, 0.25 to
    1.80 across users), 2.559 and 2.555 for Table II's chair, above their largest user."""
    deg = [floors.Floor(f"{d}", 0.0, math.radians(d)) for d in (3.0, 6.0)]
    for chair, expect in ((_richter_chair(0.15), (0.890, 0.888)), (THESIS, (2.559, 2.555))):
        runs = floors.straight_runs(chair, (floors.LEVEL, *deg))
        rate = [-(r.M_prime_P - runs[0].M_prime_P) / d for r, d in zip(runs[1:], (3.0, 6.0))]
        assert [round(x, 3) for x in rate] == list(expect)
        assert -floors.cross_slope_moment_rate(chair) * math.pi / 180 == pytest.approx(rate[0], rel=2e-3)
    assert abs(0.890 - 0.87) / 0.87 < 0.03 and 2.559 > 1.80


def test_docs_floor_table():
    """docs/slopes.md's table of the thesis chair and four_wheel on the default floors (2 decimals)."""
    table = {"thesis": [(10.00, 0.00, 2.83), (10.00, -2.93, -0.10), (10.00, 2.93, 5.76), (93.01, 0.00, 26.32)],
             "four_wheel": [(10.00, -3.26, -0.43), (10.00, -6.19, -3.37), (10.00, -0.33, 2.50),
                            (93.01, -3.25, 23.07)]}
    for name, rows in table.items():
        runs = floors.straight_runs(builtin(name))
        assert [(round(r.F_P, 2), round(r.M_prime_P, 2) + 0.0, round(r.M_P, 2)) for r in runs] == rows


def test_floor_on_other_commands(capsys, tmp_path):
    """static runs the chair on the floor (the castor's barrier scales with the normal load), params lists
    its p with the floor; optimise refuses a floor in one line (it designs on the level; the floors come
    with its report)."""
    assert main(["static", "--set", "phi_x=0.1", "--set", "grade=0.05", "--json"]) == 0
    sloped = json.loads(capsys.readouterr().out)
    assert main(["static", "--set", "phi_x=0.1", "--json"]) == 0
    level = json.loads(capsys.readouterr().out)
    assert sloped["barrier"] == pytest.approx(level["barrier"] * math.cos(0.05), rel=1e-9)
    assert main(["optimise", "--set", "cross_slope=0.02", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "designs on the level floor" in err
    assert main(["params", "--set", "cross_slope=0.02"]) == 0
    assert re.search(r"\n +13  cross_slope +0.02  rad ", capsys.readouterr().out)


def test_generated_c_ranges_of_an_inclined_chair():
    """codegen --chair of a chair on an inclined floor: grade and cross_slope are p entries with the
    environment's range (-pi/4, pi/4), open."""
    from codegen.chair_targets import chair_ranges
    ranges = chair_ranges(THESIS.with_(grade=0.05).structure)
    assert ranges["grade"] == ranges["cross_slope"] == {"lo": -math.pi / 4, "hi": math.pi / 4, "lo_open": True,
                                                         "hi_open": True}
