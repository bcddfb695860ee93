"""Honest steady-state answers (issue 9 items 5 and 6): stability reported and enforced, implausible
states flagged, failures that say why, one solver for single points and sweeps, surprising defaults gone."""
import json
import math

import numpy as np
import pytest

from castor_casadi.cli import main
from castor_casadi.parameters import Parameters
from castor_casadi.steady.checks import CHECK_NAMES, FLAGS
from castor_casadi.steady.thesis import (OUT_NAMES, NoStableBranchError, SteadyState, SteadyStateError, point_warnings,
                                         solve_steady, sweep)

#: the outputs that are SteadyState fields too
COMMON = [n for n in OUT_NAMES + CHECK_NAMES if n in SteadyState.__dataclass_fields__]
NO_STABLE = Parameters.table_ii(phi_y=-0.6)             # eigenvalues +181 and +6.4 1/s at kappa = 0
STEM_BELOW = Parameters.table_ii(L_ex=0.2, phi_y=-0.7)  # stable root with the stem end F at z = +0.034 m


def test_no_stable_branch_is_an_error_naming_both_eigenvalues():
    with pytest.raises(NoStableBranchError, match=r"trailing branch.*leading branch.*branch='any'") as exc:
        solve_steady(NO_STABLE, 0.0)
    eig = exc.value.eigenvalues
    a, b = solve_steady(NO_STABLE, 0.0, branch="trailing"), solve_steady(NO_STABLE, 0.0, branch="leading")
    assert eig == {"trailing": a.eigenvalue, "leading": b.eigenvalue} and min(eig.values()) > 0
    s = solve_steady(NO_STABLE, 0.0, branch="any")
    assert not s.stable and s.branch == "trailing" and s.eigenvalue == a.eigenvalue
    assert s.flags & FLAGS["unstable"] and s.warnings[0].startswith("unstable")
    with pytest.raises(NoStableBranchError, match=r"2 of 2 steady states have no stable branch \(first at "
                       r"index 0, kappa = 0.0 1/m\): eigenvalue .* = \+\S+ 1/s on the trailing branch, \+\S+ "
                       r"1/s on the leading branch") as exc:
        sweep(NO_STABLE, kappa=[0.0, 0.1])
    assert exc.value.eigenvalues == eig
    out = sweep(NO_STABLE, kappa=[0.0, 0.1], branch="any")
    assert not out["stable"].any() and np.all(out["flags"] & FLAGS["unstable"])
    assert out["eigenvalue"][0] == s.eigenvalue and out["delta"][0] == s.delta
    # where a stable branch exists, "any" and "stable" agree, without the flag
    good = Parameters.table_ii(phi_x=0.1)
    assert solve_steady(good, 0.3, branch="any").delta == solve_steady(good, 0.3).delta
    assert solve_steady(good, 0.3, branch="any").flags == 0


def test_cli_stable_and_eigenvalue_keys(capsys):
    assert main(["steady", "--set", "phi_y=-0.6", "--json"]) == 2
    err = capsys.readouterr().err
    assert "no stable steady state" in err and "1/s on the leading branch" in err
    assert main(["steady", "--set", "phi_y=-0.6", "--branch", "any", "--json"]) == 0
    cap = capsys.readouterr()
    point = json.loads(cap.out)
    assert point["stable"] is False and point["eigenvalue"] > 0 and point["warnings"][0].startswith("unstable")
    assert cap.err.count("warning:") == 1 and "unstable" in cap.err
    assert main(["steady", "--set", "phi_x=0.1", "--json"]) == 0
    point = json.loads(capsys.readouterr().out)
    assert point["stable"] is True and point["eigenvalue"] < 0 and point["warnings"] == []


def test_stem_below_the_floor_is_flagged():
    s = solve_steady(STEM_BELOW, 0.0)
    assert s.stable and s.z_F > 0 > s.z_D
    assert s.flags == FLAGS["stem_below_floor"] and "stem below the floor" in s.warnings[0]
    ok = solve_steady(STEM_BELOW.with_(L_ex=0.1), 0.0)
    assert ok.z_F < 0 and ok.flags == 0


def test_turning_centre_inside_the_wheelbase_is_flagged():
    P = Parameters.table_ii(phi_x=0.1)                  # b_r1 = 0.28 m
    for r_turn, inside in ((0.27, True), (-0.2, True), (1e-6, True), (0.29, False), (-0.3, False)):
        s = solve_steady(P, 1 / r_turn)
        assert bool(s.flags & FLAGS["turn_centre_inside"]) == inside, r_turn
    assert not solve_steady(P, 0.0).flags & FLAGS["turn_centre_inside"]
    out = sweep(P, kappa=1 / np.array([0.27, -0.2, 0.29, -0.3]))
    assert (out["flags"] & FLAGS["turn_centre_inside"] > 0).tolist() == [True, True, False, False]
    assert "turning centre inside the wheelbase" in point_warnings(out, 0, P)[0]


def test_friction_limit_and_lift_off_are_flagged():
    P = Parameters.table_ii(phi_x=0.8)                  # F_t ~ F_n tan(0.8) = 1.03 F_n
    s = solve_steady(P, 0.0)
    assert abs(s.F_t) > P.mu * s.F_n and s.flags & FLAGS["friction"]
    assert "friction limit" in s.warnings[0] and f"mu = {P.mu:g}" in s.warnings[0]
    assert not solve_steady(P.with_(mu=1.2), 0.0).flags & FLAGS["friction"]
    assert not solve_steady(Parameters.table_ii(phi_x=0.1), 0.0).flags & FLAGS["friction"]
    # the mask itself (the kernel's flags, steady/flags.py), on made-up values: lift-off and the stem checks
    o = {"z_D": -1.0, "z_F": -1.0, "F_n": 0.0, "F_t": -1.0, "x_C": 0.5, "y_C": 0.0, "F_P": 5.0}
    assert made_up_flags(o) == FLAGS["lift_off"]
    assert made_up_flags(o | {"z_F": 0.0}) == FLAGS["lift_off"] | FLAGS["stem_below_floor"]
    assert made_up_flags(o | {"F_n": 10.0, "F_t": 9.0}) == FLAGS["friction"]
    assert made_up_flags(o | {"F_n": 10.0, "F_P": 0.5}) == FLAGS["b_P_ill_conditioned"]


def made_up_flags(o, kappa=0.0, mu=0.8, b_r1=0.28):
    """The flag mask of the kernel's flags (castor_casadi.steady.flags) for made-up outputs of one castor."""
    import casadi as ca

    from castor_casadi.steady.flags import outputs
    x = ca.SX.sym("x", 7)
    out = outputs({"f1": tuple(x[i] for i in range(6))}, [(0.0, b_r1), (0.0, -b_r1)], kappa, mu, x[6])
    f = ca.Function("flags", [x], [out["flags"]])
    return int(f([o[k] for k in ("z_D", "z_F", "F_n", "F_t", "x_C", "y_C", "F_P")]))


def test_ill_conditioned_b_P_is_flagged():
    P = Parameters.table_ii(phi_x=0.1)
    k = np.linspace(-0.6, -0.4, 201)                   # F_P changes sign in here
    out = sweep(P, kappa=k)
    small = np.abs(out["F_P"]) < 1.0
    assert 0 < small.sum() < k.size
    assert np.array_equal(out["flags"] & FLAGS["b_P_ill_conditioned"] > 0, small)
    i = int(np.argmin(np.abs(out["F_P"])))
    assert abs(out["b_P"][i]) > 1.0                    # metres: the value is meaningless, hence the flag
    s = solve_steady(P, k[i])
    assert s.flags & FLAGS["b_P_ill_conditioned"] and "ill-conditioned" in s.warnings[-1]


def test_single_point_and_sweep_use_the_same_solver():
    """kappa = 1e6 (r_turn = 1 um) converged in a sweep but raised CasADi's rootfinder error alone."""
    P = Parameters.table_ii()
    s = solve_steady(P, 1e6)
    out = sweep(P, kappa=[1e6, 0.0])
    for name in COMMON:
        assert out[name][0] == getattr(s, name), name  # the same compiled kernel: bit for bit
    assert out["F_P_inertial"][0] == s.F_P_terms["inertial"] and out["M_B3_D_term"][0] == s.M_minus_P_terms["M_B3_D"]
    assert s.flags & FLAGS["turn_centre_inside"]
    k = np.linspace(-2, 2, 13)
    out = sweep(Parameters.table_ii("carpet", phi_x=0.12), kappa=k)
    for i, kappa in enumerate(k):
        single = solve_steady(Parameters.table_ii("carpet", phi_x=0.12), kappa)
        assert [out[n][i] for n in COMMON] == [getattr(single, n) for n in COMMON]
        assert out["flags"][i] == single.flags


def test_failure_shows_residual_and_design_not_casadi_internals(capfd):
    P = Parameters.table_ii(phi_x=0.0, a_f1=0.03, L_ex=0.05)
    assert main(["steady", "--set", "a_f1=0.03", "--curvature", "100"]) == 2
    cap = capfd.readouterr()
    assert "did not converge" in cap.err and "residual" in cap.err and "design: a_f1=0.03" in cap.err
    assert "rootfinder" not in cap.err + cap.out and "Input 0" not in cap.err + cap.out
    with pytest.raises(SteadyStateError, match="residual nan"):
        solve_steady(P, 100.0)


def test_a_failed_sweep_names_its_point_in_plain_numbers():
    """The message shows kappa and v_wc as numbers (NumPy 2 would print np.float64(-1.0))."""
    with pytest.raises(SteadyStateError) as err:
        sweep(Parameters.table_ii(L_ex=0.0), kappa=[-1.0, 0.0], branch="trailing")
    assert "did not converge (first at index 0, kappa = -1.0 1/m, v_wc = 0.8 m/s" in str(err.value)
    assert "np." not in str(err.value)


def test_default_curvature_is_straight_unless_r_turn_given(tmp_path, capsys):
    assert main(["steady", "--set", "phi_x=0.1", "--json"]) == 0
    point = json.loads(capsys.readouterr().out)
    straight = solve_steady(Parameters.table_ii(phi_x=0.1), 0.0)
    assert point["delta"] == straight.delta == 0.0 and point["F_rear_lateral"] == straight.F_rear_lateral
    assert main(["steady", "--set", "phi_x=0.1", "--set", "r_turn=2", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["F_t"] == solve_steady(Parameters.table_ii(phi_x=0.1), 0.5).F_t
    design = tmp_path / "d.toml"
    design.write_text("[design]\nphi_x = 0.1\n[use]\nr_turn = 1000.0\n")
    assert main(["steady", "--config", str(design), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["F_t"] == solve_steady(Parameters.table_ii(phi_x=0.1), 1e-3).F_t
    design.write_text("[design]\nphi_x = 0.1\n")
    assert main(["steady", "--config", str(design), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["delta"] == 0.0


def test_sweep_size_is_capped_before_anything_is_allocated(capsys):
    assert main(["steady", "--curvature", "0:1:1000000000000"]) == 2
    assert "1000000000000 points is more than the 1000000" in capsys.readouterr().err


def test_csv_has_stability_and_flags(tmp_path, capsys):
    path = tmp_path / "s.csv"
    assert main(["steady", "--set", "phi_x=0.8", "--curvature", "0,0.5", "--csv", str(path)]) == 0
    assert "2 of 2 points flagged (friction: 2)" in capsys.readouterr().err
    rows = [l for l in path.read_text().splitlines() if not l.startswith("#")]
    head = rows[0].split(",")
    data = np.array([[float(x) for x in r.split(",")] for r in rows[1:]])
    assert head[-3:] == ["trailing [-]", "stable [-]", "flags [-]"] and "eigenvalue [1/s]" in head
    assert data[:, -1].tolist() == [FLAGS["friction"]] * 2 and data[:, -2].tolist() == [1, 1]
    s = solve_steady(Parameters.table_ii(phi_x=0.8), 0.5)
    assert data[1, head.index("eigenvalue [1/s]")] == pytest.approx(s.eigenvalue, rel=1e-11)
    assert math.isfinite(s.eigenvalue)


def test_help_states_the_defaults(capsys):
    with pytest.raises(SystemExit):
        main(["steady", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "Default 0 (straight line), unless r_turn is set explicitly" in text
    assert "any (the stable root, else the trailing root flagged unstable)" in text
    assert "cores for a sweep (default: all this process may use)" in text
