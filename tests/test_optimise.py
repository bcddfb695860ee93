"""The design optimiser (castor_casadi.design.optimise): the thesis's special case, the one-push-location
question, agreement with the independent root solve, clear refusals, multi-start reporting, designer
constraints and the CLI. Numbers are documented in docs/optimiser.md."""
import copy
import dataclasses
import json
import math
import re

import casadi as ca
import numpy as np
import pytest

import castor_casadi.design.free as free_mod
import castor_casadi.design.problem as problem_mod
import castor_casadi.design.verify as verify_mod
from castor_casadi.cli import main
from castor_casadi.design.optimise import (CONSTRAINT_TOL, OptimisationFailed, Scenario, normal_trail, optimise,
                                           static_profile, swivel_grid)
from castor_casadi.parameters import Parameters, ParameterError
from castor_casadi.steady.thesis import SteadyStateError, solve_steady

TABLE_II = Parameters()


def _steady(params, surface, kappa=0.0, b_P=None):
    p = params.on(surface) if b_P is None else params.on(surface).with_(b_P=b_P)
    return solve_steady(p, kappa=kappa, branch="trailing")


# --- (a) the thesis's special case (Sections VII-C and VIII) -------------------------------------
def test_thesis_special_case_shortest_bar_per_surface():
    """Only phi_x free, straight line, both floors, one push location per floor with b_r1 <= b_P,
    shortest bar. Thesis: phi_x = 0.05 rad, bar b_P = 0.61 m (erratum 14). The exact steady state with
    the multibody swivel model gives phi_x = 0.051281 rad and 0.632628 m; the carpet needs b_P = b_r1
    (active) and the hard floor sets the bar length."""
    res = optimise(free=("phi_x",), objective="shortest_bar", push="per_scenario")
    assert res.success, res.message
    phi_x, bar = res.design["phi_x"], res.bar_length
    assert phi_x == pytest.approx(0.05, abs=0.003)                  # thesis, Section VIII
    assert bar == pytest.approx(0.61, abs=0.03)                     # thesis, Sections VII-C, VIII
    assert phi_x == pytest.approx(0.0512814089, abs=1e-8)           # this model (regression)
    assert bar == pytest.approx(0.6326280896, abs=1e-8)
    carpet, hard = _steady(res.params, "carpet"), _steady(res.params, "hard")
    assert abs(carpet.b_P - TABLE_II.b_r1) <= 1e-8                  # lower bound active
    assert abs(hard.b_P - bar) <= 1e-8                              # the hard floor sets the bar
    assert any(a.startswith("b_P[carpet") and "lower bound" in a for a in res.active)
    assert any(a.startswith("L_bar - b_P[hard") for a in res.active)


def test_thesis_special_case_with_eq23_swivel_model_gives_the_thesis_numbers():
    """With the thesis's own swivel balance (Eq. 23, its '.' markers) the same problem gives the
    thesis's 0.61 m: phi_x = 0.047788 rad, bar 0.613116 m."""
    res = optimise(free=("phi_x",), objective="shortest_bar", push="per_scenario", swivel="eq23", starts=2)
    assert res.success, res.message
    assert res.design["phi_x"] == pytest.approx(0.0477877, abs=1e-6)
    assert res.bar_length == pytest.approx(0.61, abs=0.005)
    hard = solve_steady(res.params.on("hard"), kappa=0.0, branch="trailing", swivel="eq23")
    assert abs(hard.b_P - res.bar_length) <= 1e-8


def test_one_push_location_with_only_cant_is_infeasible_and_says_so():
    """The thesis's conclusion: with phi_x alone no single push location serves both floors."""
    res = optimise(free=("phi_x",), objective="shortest_bar", push="shared", starts=3)
    assert not res.success
    assert res.status == "Infeasible_Problem_Detected"
    assert "FAILED" in res.message and "cannot all be met" in res.message
    with pytest.raises(OptimisationFailed, match="none of 3 starts converged"):
        res.raise_if_failed()


# --- (b) one shared push location for both floors -------------------------------------------------
def test_one_shared_push_location_zero_free_moment_needs_lateral_trail():
    """Straight line, both floors, ONE push location b_P in [b_r1, 0.65 m].

    F_P is fixed by the rolling resistance (10 N hard, 21.67 N carpet, whatever the castor angles), so
    M_P = 0 on both floors at one b_P needs M'_{-P} to grow by the same factor 2.167 from hard to carpet.
    A cant alone gives an M'_{-P} that hardly depends on the floor (F_t ~ L_ex phi_x F_n). The floor
    enters M'_{-P} through the rolling resistance F_l and its moment arm about the swivel axis (lateral
    trail L_ey - r_w sigma, and rho of the multibody swivel model). With L_ey free in +-0.05 m (and
    phi_x, phi_y, sigma) the minimum of sum M_P^2 is ZERO: a negative cant supplies a floor-independent
    part and F_l times the lateral trail a part proportional to the rolling resistance. With L_ey = 0
    (only r_w sigma <= 1.9 cm of arm) the minimum is strictly positive: 1.2578 N^2 m^2."""
    free = ("phi_x", "phi_y", "sigma", "L_ey", "b_P")
    res = optimise(free=free, regularisation=0.0, starts=4)
    assert res.success, res.message
    assert res.sum_M_P_sq < 1e-16
    b = res.b_P
    assert TABLE_II.b_r1 <= b <= 0.65
    hard, carpet = _steady(res.params, "hard", b_P=b), _steady(res.params, "carpet", b_P=b)
    assert abs(hard.M_P) < 1e-8 and abs(carpet.M_P) < 1e-8
    assert hard.b_P == pytest.approx(b, abs=1e-8) and carpet.b_P == pytest.approx(b, abs=1e-8)
    ratio = carpet.F_P / hard.F_P
    assert ratio == pytest.approx(21.6666666667 / 10.0, rel=1e-9)
    assert carpet.M_minus_P / hard.M_minus_P == pytest.approx(ratio, rel=1e-7)
    assert res.design["phi_x"] < 0 and res.design["L_ey"] - TABLE_II.r_w * res.design["sigma"] > 0.02

    # without a lateral trail (L_ey = 0, the default problem) one push location cannot serve both
    base = optimise(free=("phi_x", "phi_y", "sigma", "b_P"), regularisation=0.0, starts=4)
    assert base.success, base.message
    assert base.sum_M_P_sq == pytest.approx(1.25781, abs=1e-4)
    assert [s.M_P for s in base.scenarios] == pytest.approx([-0.76771, 0.81758], abs=1e-4)
    assert base.b_P == pytest.approx(TABLE_II.b_r1, abs=1e-9)
    cant_only = optimise(free=("phi_x", "b_P"), regularisation=0.0, starts=2)
    assert cant_only.sum_M_P_sq == pytest.approx(5.95675, abs=1e-4)


# --- (c) the NLP against the independent root solve -------------------------------------------------
@pytest.mark.parametrize("curvatures", [(0.0,), (-0.4, 0.0, 0.4)])
def test_optimum_M_P_matches_solve_steady(curvatures):
    res = optimise(curvatures=curvatures, starts=3)
    assert res.success, res.message
    assert len(res.scenarios) == 2 * len(curvatures)
    for s in res.scenarios:
        ref = _steady(res.params, s.surface, s.curvature, b_P=s.b_P)
        assert abs(ref.M_P - s.M_P) <= 1e-8
        assert abs(ref.F_P - s.F_P) <= 1e-8 and abs(ref.F_t - s.F_t) <= 1e-8
        assert s.stable and ref.branch == "trailing"
    assert res.verification_error <= 1e-8


def test_default_problem_converges_and_saves_a_design(tmp_path):
    res = optimise()        # its wall time is a benchmark figure (castor-casadi bench), not a test
    assert res.success, res.message
    assert {"phi_y = -0.2 (lower bound)", "sigma = -0.2 (lower bound)"} <= set(res.active)
    path = tmp_path / "optimum.toml"
    res.params.save_toml(path)
    assert Parameters.from_toml(path) == res.params


# --- (d) clear refusals -----------------------------------------------------------------------------
def test_unknown_free_variable_is_refused():
    with pytest.raises(ParameterError, match=r"free variable 'phi_z' is unknown: .*; allowed: phi_x, .*b_P"):
        optimise(free=("phi_x", "phi_z"))


def test_lower_bound_above_upper_bound_is_refused():
    with pytest.raises(ParameterError, match=r"bounds of phi_x: lower 0\.1 rad > upper -0\.1 rad"):
        optimise(bounds={"phi_x": (0.1, -0.1)})


def test_bounds_outside_the_admissible_range_are_refused():
    with pytest.raises(ParameterError, match=r"bounds \[-0\.1, 0\.0\] m of L_df leave the admissible "
                                             r"range \(0, inf\) m"):
        optimise(free=("phi_x", "L_df", "b_P"), bounds={"L_df": (-0.1, 0.0)})


def test_bar_shorter_than_the_rear_wheel_is_refused():
    with pytest.raises(ParameterError, match=r"bar_length = 0\.2 m is shorter than b_r1 = 0\.28 m"):
        optimise(bar_length=0.2)


def test_bounds_for_a_fixed_or_unknown_name_are_refused():
    with pytest.raises(ParameterError, match=r"bounds given for 'a_f1'.*allowed: phi_x"):
        optimise(bounds={"a_f1": (0.3, 0.5)})


def test_unknown_objective_surface_and_push_mode_are_refused():
    with pytest.raises(ParameterError, match=r"objective = 'fastest'; allowed: turning_effort, free_moment, "
                                             r"shortest_bar"):
        optimise(objective="fastest")
    with pytest.raises(ParameterError, match=r"surface = 'ice' is unknown; allowed: hard, carpet"):
        optimise(surfaces=("hard", "ice"))
    with pytest.raises(ParameterError, match=r"push = 'both'; allowed: shared, per_scenario"):
        optimise(push="both")


def test_unattainable_constraint_fails_with_a_message():
    """F_P in a straight line is 21.67 N on carpet whatever the castor: max_F_P = 15 N is infeasible."""
    res = optimise(max_F_P=15.0, starts=2)
    assert not res.success and res.status == "Infeasible_Problem_Detected"
    assert "FAILED" in res.message and all(not o.success for o in res.starts)


# --- (e) multi-start ----------------------------------------------------------------------------------
def test_multi_start_reports_every_start():
    res = optimise(starts=5)
    assert [o.index for o in res.starts] == list(range(5))
    assert res.starts[0].initial == {"phi_x": 0.0, "phi_y": 0.0, "sigma": 0.0}
    assert len({tuple(o.initial.values()) for o in res.starts}) == 5          # spread, no duplicates
    for o in res.starts:
        assert o.status and o.iterations > 0 and o.objective is not None
    best = min(o.objective for o in res.starts if o.success)
    assert res.objective == pytest.approx(best, abs=1e-12)
    given = optimise(starts=[{"phi_x": 0.1}, {"phi_x": -0.1, "sigma": 0.05}])
    assert [o.initial for o in given.starts] == [{"phi_x": 0.1, "phi_y": 0.0, "sigma": 0.0},
                                                 {"phi_x": -0.1, "phi_y": 0.0, "sigma": 0.05}]
    with pytest.raises(ParameterError, match="'L_ey' is not a free design variable"):
        optimise(starts=[{"L_ey": 0.01}])


# --- designer constraints -------------------------------------------------------------------------------
def test_max_lateral_force_is_respected_and_reported_active():
    res = optimise(max_F_t=8.0, starts=3)
    assert res.success, res.message
    assert max(abs(s.F_t) for s in res.scenarios) <= 8.0 + 1e-9
    assert any("max_F_t (active)" in a for a in res.active)
    assert res.sum_M_P_sq > 1.2578        # tighter than the unconstrained optimum


@pytest.mark.parametrize("method", ["slope", "sampled"])
def test_preferred_orientation_sector(method):
    """A positive rake turns the preferred static orientation backwards (delta ~ pi, Section VII-C):
    with sigma = 0 (Eq. 11 holds) a preferred orientation within +-pi/2 and a rake >= 0.05 rad is
    infeasible. (With sigma free it is not: a bank of 0.2 rad and a cant of 0.106 rad bring the preferred
    orientation of a 0.05 rad rake round to pi/2.)"""
    sector = (-math.pi / 2, math.pi / 2)
    assert static_profile(TABLE_II.with_(phi_x=0.05, phi_y=0.1))["preferred"] > math.pi / 2
    assert static_profile(TABLE_II.with_(phi_x=0.05))["preferred"] == pytest.approx(math.pi / 2, abs=1e-6)
    assert static_profile(TABLE_II)["preferred"] is None                  # upright: no preference
    # the thesis design's free moment on both floors, but the castor must not prefer to point backwards
    res = optimise(TABLE_II.with_(phi_x=0.05), free=("phi_x", "phi_y", "b_P"), preferred_sector=sector,
                   sector_method=method, starts=2)
    assert res.success, res.message
    prof = static_profile(res.params, 3600)
    assert res.preferred_delta == pytest.approx(prof["preferred"], abs=1e-6)
    assert sector[0] - 1e-6 <= res.preferred_delta <= sector[1] + 1e-6
    free_opt = optimise(TABLE_II.with_(phi_x=0.05), free=("phi_x", "phi_y", "b_P"), starts=2)
    assert free_opt.design["phi_y"] > 0.1                                 # unconstrained: rake forward
    assert res.sum_M_P_sq > free_opt.sum_M_P_sq
    assert res.design["phi_y"] == pytest.approx(0.0, abs=1e-5)            # the sector edge is active
    bad = optimise(free=("phi_x", "phi_y", "b_P"), preferred_sector=sector, sector_method=method,
                   bounds={"phi_y": (0.05, 0.2)}, starts=2)
    assert not bad.success and "FAILED" in bad.message


def test_max_height_change_of_D_over_a_swivel_turn():
    res = optimise(max_dz_D=0.002, starts=3)
    assert res.success, res.message
    assert res.dz_D <= 0.002 * 1.01           # sampled on 36 angles; 720-sample check within 1 %
    assert any("max_dz_D (active)" in a for a in res.active)
    assert swivel_grid(4) == pytest.approx([0, math.pi / 2, math.pi, 3 * math.pi / 2])


def test_weighted_scenarios_and_reverse_motion():
    res = optimise(scenarios=[Scenario("hard", 0.0, 3.0), Scenario("carpet", 0.2, 1.0)], starts=2)
    assert res.success and [s.weight for s in res.scenarios] == [3.0, 1.0]
    rev = optimise(TABLE_II.with_(v_wc=-0.8), free=("phi_x", "b_P"), starts=2)
    assert rev.success, rev.message
    for s in rev.scenarios:
        ref = _steady(rev.params, s.surface, b_P=s.b_P)
        assert ref.branch == "trailing" and abs(ref.M_P - s.M_P) <= 1e-8


# --- CLI --------------------------------------------------------------------------------------------------
def test_cli_json_and_design_file(tmp_path, capsys):
    out = tmp_path / "opt"
    rc = main(["optimise", "--objective", "free_moment", "--json", "--out", str(out),
               "--save", str(tmp_path / "d.toml"), "--starts", "2"])
    assert rc == 0
    data = json.loads(capsys.readouterr().out)
    assert {"phi_x", "phi_y", "sigma", "b_P", "objective", "status", "scenarios", "starts"} <= set(data)
    assert {"surface", "curvature", "M_P", "F_P", "F_t"} <= set(data["scenarios"][0])
    assert len(data["starts"]) == 2 and data["status"] == "Solve_Succeeded"
    assert (out / "optimise.png").stat().st_size > 10000
    design = Parameters.from_toml(out / "optimum.toml")
    assert design == Parameters.from_toml(tmp_path / "d.toml")
    assert re.search(r"# verified: constraint violation \S+ <= 1e-09; steady.solve re-evaluation agrees to "
                     r"\S+ N m in M_P", (out / "optimum.toml").read_text())
    assert design.phi_x == pytest.approx(data["phi_x"], abs=1e-15) and design.b_P == data["b_P"]
    assert main(["params", "--config", str(out / "optimum.toml")]) == 0


def test_cli_refuses_unknown_free_name(tmp_path, capsys):
    assert main(["optimise", "--free", "phi_x,phi_q", "--out", str(tmp_path)]) == 2
    assert "free variable 'phi_q' is unknown" in capsys.readouterr().err


# --- no false success (issue 9 item 1) ---------------------------------------------------------------
def test_fixed_L_ex_zero_is_refused_up_front(tmp_path, capsys):
    """L_ex = 0 fixed: no trail, the steady state is singular (on main the optimiser claimed success
    with M_P = 0 while solve_steady found 3.3 and 7.7 N m). Refused before any solve, with the range."""
    for value in (0.0, -0.02):
        with pytest.raises(ParameterError, match=rf"L_ex = {value!r} m is fixed \(not a decision variable\)"
                                                 r".*allowed: L_ex in \(0, inf\) m"):
            optimise(TABLE_II.with_(L_ex=value))
    out = tmp_path / "opt"
    assert main(["optimise", "--objective", "free_moment", "--set", "L_ex=0", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "L_ex = 0.0 m is fixed" in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_fixed_L_ex_zero_is_refused_up_front_by_the_main_job(tmp_path, capsys):
    """The default objective (design.main_job) refuses L_ex = 0 too, before any solve: fixed, or as the
    reference chair's (L_ex free). Before, its first sweep failed with only 'did not converge'."""
    from castor_casadi.design.main_job import design
    with pytest.raises(ParameterError, match=r"L_ex = 0.0 m is fixed .*allowed: L_ex in \(0, inf\) m"):
        design(TABLE_II.with_(L_ex=0.0), free="phi_x,phi_y,sigma,b_P")
    with pytest.raises(ParameterError, match=r"L_ex = 0.0 m leaves the reference chair without a trail"
                                             r".*allowed: L_ex in \(0, inf\) m"):
        design(TABLE_II.with_(L_ex=0.0))
    out = tmp_path / "opt"
    for extra, text in (([], "L_ex = 0.0 m leaves the reference chair"),
                        (["--free", "phi_x,phi_y,sigma,b_P"], "L_ex = 0.0 m is fixed")):
        assert main(["optimise", "--set", "L_ex=0", "--out", str(out), *extra]) == 2
        err = capsys.readouterr().err
        assert text in err and "Traceback" not in err and len(err.strip().splitlines()) == 1
        assert not out.exists()


def test_bounds_that_include_a_zero_trail_are_refused(tmp_path, capsys):
    """Decision: refuse (not clip) bounds of L_ex that include L_ex <= 0."""
    with pytest.raises(ParameterError, match=r"bounds \[0\.0, 0\.1\] m of L_ex include L_ex <= 0"):
        optimise(free=("phi_x", "L_ex", "b_P"), bounds={"L_ex": (0.0, 0.1)})
    assert main(["optimise", "--free", "phi_x,L_ex,b_P", "--bound", "L_ex=0:0.1", "--out", str(tmp_path)]) == 2
    assert "allowed: 0 < lower <= upper" in capsys.readouterr().err
    assert not (tmp_path / "optimum.toml").exists()


def test_normal_trail_is_the_moment_arm_of_the_lateral_force():
    """T_n = L_ex + r_w sin(phi_y) for phi_x = sigma = L_ey = 0 at delta = 0, L_ex - r_w sin(phi_y) at pi."""
    for phi_y in (-0.2, 0.0, 0.13):
        p = TABLE_II.with_(phi_y=phi_y)
        assert normal_trail(p, 0.0) == pytest.approx(p.L_ex + p.r_w * math.sin(phi_y), abs=1e-15)
        assert normal_trail(p, math.pi) == pytest.approx(p.L_ex - p.r_w * math.sin(phi_y), abs=1e-15)


def test_fixed_geometry_without_normal_trail_is_refused():
    """With only b_P free, a design whose castor leads (T_n < 0) is refused up front."""
    with pytest.raises(ParameterError, match=r"normal trail T_n = -0\.00887359 m .* below min_trail = 0\.001 m"):
        optimise(TABLE_II.with_(L_ex=0.01, phi_y=-0.2), free=("b_P",))


def test_rake_that_makes_the_castor_lead_is_not_an_optimum():
    """A short fixed trail L_ex = 0.01 m and a backward rake phi_y in [-0.2, -0.15] rad: T_n < 0, the
    castor leads and its steady state is unstable. On main IPOPT 'succeeded' there (theta_dot > 0 and
    solve_steady's trailing test theta_dot L_ex > 0 both hold); the normal-trail constraint makes the
    request infeasible, and it fails."""
    res = optimise(TABLE_II.with_(L_ex=0.01), free=("phi_y", "b_P"), bounds={"phi_y": (-0.2, -0.15)}, starts=2)
    assert not res.success and res.status == "Infeasible_Problem_Detected"


def test_min_trail_constraint_is_respected_and_reported_active():
    res = optimise(free=("phi_x", "phi_y", "sigma", "L_ex", "b_P"), min_trail=0.02, starts=3)
    assert res.success, res.message
    for s in res.scenarios:
        assert normal_trail(res.params.on(s.surface), s.delta) >= 0.02 - 1e-9
    assert {"T_n[hard, kappa=0] >= min_trail (active)", "T_n[carpet, kappa=0] >= min_trail (active)"} \
        <= set(res.active)
    with pytest.raises(ParameterError, match=r"min_trail = 0\.0 m; allowed: a positive finite number"):
        optimise(min_trail=0.0)


def test_checks_are_reported_with_their_tolerances():
    res = optimise(starts=2)
    assert res.success and res.checks["verified"] and res.checks["reason"] == ""
    assert res.checks["constraint_violation"] <= CONSTRAINT_TOL == 1e-9
    assert res.checks["verification_error"] == res.verification_error <= 1e-8
    assert (res.checks["verify_atol"], res.checks["verify_rtol"]) == (1e-6, 1e-8)
    assert all(o.verified for o in res.starts)


def _without_the_refusal(monkeypatch):
    monkeypatch.setattr(free_mod, "check_fixed_geometry", lambda *args: None)


def test_the_re_evaluation_alone_catches_a_degenerate_design(monkeypatch):
    """The L_ex = 0 request of the issue with its up-front refusal switched off: no false success. On main's
    thesis wing IPOPT succeeded from the raw root vector and only the re-evaluation caught it; the steady solver's
    solve refuses the degenerate steady state (non-finite, no trailing branch) already at the starts, so no
    start is made and the request fails, saying why."""
    _without_the_refusal(monkeypatch)
    res = optimise(TABLE_II.with_(L_ex=0.0), starts=3)
    assert not res.success and not any(o.success or o.verified for o in res.starts)
    assert all(o.status.startswith("not started: steady state at the initial design") for o in res.starts)
    assert "the geometry is degenerate" in res.message or "not on the trailing branch" in res.message


_REEVALUATE = verify_mod.reevaluate


def _perturbed_solve_steady(monkeypatch, dM):
    real = _REEVALUATE

    def fake(*args, **kwargs):
        r = real(*args, **kwargs)
        return dataclasses.replace(r, M_P=r.M_P + dM)
    monkeypatch.setattr(verify_mod, "reevaluate", fake)


def test_a_disagreeing_re_evaluation_is_a_failure(monkeypatch):
    """M_P off by 2e-6 N m (> 1e-6 + 1e-8 |M_P|) fails; by 5e-7 N m it passes."""
    _perturbed_solve_steady(monkeypatch, 5e-7)
    assert optimise(starts=1).success
    _perturbed_solve_steady(monkeypatch, 2e-6)
    res = optimise(starts=1)
    assert not res.success and not res.starts[0].verified
    assert re.search(r"re-evaluation by steady.solve disagrees: M_P\[(hard|carpet), kappa=0\] = \S+ there, "
                     r"\S+ in the NLP \(difference 2\.00e-06 > 1e-06 \+ 1e-08 \|value\|\)", res.message)
    with pytest.raises(OptimisationFailed, match="disagrees"):
        res.raise_if_failed()


def test_a_raising_re_evaluation_is_a_failure(monkeypatch):
    def fail(*args, **kwargs):
        raise SteadyStateError("steady state did not converge: residual 3.0e-02 > 1.0e-10")
    monkeypatch.setattr(verify_mod, "reevaluate", fail)
    res = optimise(starts=1)
    assert not res.success and res.verification_error is None
    assert "the re-evaluation by steady.solve failed (hard, kappa=0): steady state did not converge: " \
           "residual 3.0e-02" in res.message


def test_a_constraint_violation_above_tolerance_is_a_failure_whatever_ipopt_says(monkeypatch):
    """IPOPT's status is not trusted alone: the violation is computed from g at the solution. Here the
    solution's swivel angle of the first scenario is moved by 1e-6 rad and g re-evaluated."""
    real = problem_mod.solve

    def shifted(prob, num, x0=None):
        sol = real(prob, num, x0)
        x = sol.x.copy()
        x[prob.xslice["w"].start] += 1e-6                  # delta[hard] (scale 1)
        g = np.asarray(ca.Function("g", [prob.x, prob.p], [prob.g])(x, num.p).full()).ravel()
        return dataclasses.replace(sol, x=x, g=g)
    monkeypatch.setattr(problem_mod, "solve", shifted)
    res = optimise(starts=1)
    assert res.status == "Solve_Succeeded" and not res.success
    assert re.search(r"but constraint violation \S+e-0[67] > 1e-09 \(at [^()]+\[hard, kappa=0\]\)", res.message)


def test_cli_failure_writes_nothing_and_keeps_an_old_design(tmp_path, capsys, monkeypatch):
    out = tmp_path / "opt"
    out.mkdir()
    old = out / "optimum.toml"
    old.write_text("# an earlier optimum\n")
    _perturbed_solve_steady(monkeypatch, 1e-3)
    assert main(["optimise", "--objective", "free_moment", "--out", str(out), "--starts", "1", "--save",
                 str(tmp_path / "d.toml")]) == 1
    cap = capsys.readouterr()
    err = cap.err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("castor-casadi optimise: failed: optimisation FAILED: IPOPT "
                                               "Solve_Succeeded, but the independent re-evaluation")
    assert "FAILED (IPOPT Solve_Succeeded, not verified)" in cap.out and "wrote" not in cap.out
    assert old.read_text() == "# an earlier optimum\n"
    assert sorted(p.name for p in out.iterdir()) == ["optimum.toml"]
    assert not (tmp_path / "d.toml").exists()


@pytest.mark.heavy
def test_cli_no_report_is_no_plot(tmp_path, capsys):
    for flag in ("--no-report", "--no-plot"):
        out = tmp_path / flag.strip("-")
        assert main(["optimise", flag, "--out", str(out), "--starts", "1", "--json"]) == 0
        data = json.loads(capsys.readouterr().out)
        assert data["checks"]["verified"] and data["files"] == [str(out / "optimum.toml")]
        assert sorted(p.name for p in out.iterdir()) == ["optimum.toml"]


def test_an_interrupted_ipopt_solve_ends_the_optimisation(monkeypatch):
    """IPOPT's User_Requested_Stop (Ctrl-C) is not a failed start to skip: it raises KeyboardInterrupt."""
    real = problem_mod.compile_problem

    class Interrupted:
        def __init__(self, solver):
            self.solver = solver

        def __call__(self, **kwargs):
            return self.solver(**kwargs)

        def stats(self):
            return dict(self.solver.stats(), return_status="User_Requested_Stop")

    def compile_problem(blocks, options):
        prob = copy.copy(real(blocks, options))
        prob.solver = Interrupted(prob.solver)
        return prob
    monkeypatch.setattr(problem_mod, "compile_problem", compile_problem)
    with pytest.raises(KeyboardInterrupt):
        optimise(starts=2)


@pytest.mark.parametrize("as_json", [False, True])
def test_ipopt_stopping_at_nan_fails_cleanly(monkeypatch, tmp_path, capsys, as_json):
    """Invalid_Number_Detected with a NaN iterate: a failure with its reason, no NaN printed or written."""
    def nan_solve(prob, num, x0=None):
        x, g = np.full(prob.x.numel(), np.nan), np.full(prob.g.numel(), np.nan)
        return problem_mod.Solution(x, g, math.nan, "Invalid_Number_Detected", 3, x, g)
    monkeypatch.setattr(problem_mod, "solve", nan_solve)
    res = optimise(starts=2)
    assert not res.success and res.objective is None and res.design == {} and res.b_P is None
    assert "Invalid_Number_Detected: the model returned NaN" in res.message
    out = tmp_path / "opt"
    rc = main(["optimise", "--objective", "free_moment", "--out", str(out), "--starts", "2"]
              + (["--json"] if as_json else []))
    cap = capsys.readouterr()
    assert rc == 1, cap.err
    assert "Traceback" not in cap.err and not re.search(r"\bnan\b", cap.out) and not out.exists()
    if as_json:
        data = json.loads(cap.out)
        assert data["success"] is False and data["checks"]["constraint_violation"] is None
