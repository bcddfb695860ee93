"""The exact steady state of any chair (castor_casadi.steady, the one solver): the thesis chair as a chair
equals the thesis binding (steady_state) to 1e-12, loads, branches per castor, verification."""
import dataclasses
import json
import math

import numpy as np
import pytest

from castor_casadi.steady import thesis as steady_state
from castor_casadi.chair import Chair, Share, Spring, builtin
from castor_casadi.steady import solve, sweep
from castor_casadi.steady.results import CHAIR_JSON_KEYS
from castor_casadi.parameters import Parameters
from castor_casadi.steady.checks import FLAGS
from castor_casadi.steady.thesis import NoStableBranchError, SteadyStateError

DESIGNS = [dict(phi_x=0.1), dict(phi_x=-0.15, phi_y=0.1, m_f=1.0, m_w=0.8, I_w_s=0.01, I_w_d=0.005),
           dict(phi_x=0.3, sigma=0.2, L_ey=0.01, b_f1=0.02, r_c=0.012), dict(phi_x=0.05, P_f=0.45)]
KAPPAS = [0.0, 0.5, -1.0, 3.0]


def _close(a, b, tol=1e-12):
    """Same keys, equal strings and booleans, numbers equal to tol relative to max(1, |a|)."""
    assert a.keys() == b.keys()
    for k in a:
        if isinstance(a[k], float) and not isinstance(a[k], bool):
            assert abs(a[k] - b[k]) <= tol * max(1.0, abs(a[k])), (k, a[k], b[k])
        else:
            assert a[k] == b[k], (k, a[k], b[k])


@pytest.mark.parametrize("design", DESIGNS)
def test_thesis_chair_equals_steady_state(design):
    """Every key of steady --json (and the chair-level keys) of the general solver on the thesis chair
    equals steady_state.solve_steady to 1e-12, on every branch option, forwards and backwards."""
    P = Parameters.table_ii(**design)
    for kappa in KAPPAS:
        for v in (1.0, -0.7):
            for branch in ("stable", "trailing", "leading"):
                a = steady_state.solve_steady(P, kappa, v, branch=branch)
                b = solve(P, kappa, v, branch=branch)
                j = b.as_json()
                _close(a.as_json(), {k: j[k] for k in a.as_json()})
                assert set(j) == set(a.as_json()) | {"castors", "wheels"}
                assert b.flags == a.flags and b.theta_dot == pytest.approx(a.theta_dot, rel=1e-12)
                assert [c["name"] for c in j["castors"]] == ["f1"]
                _close({k: j["castors"][0][k] for k in ("delta", "z_D", "F_t", "F_l", "F_n", "eigenvalue")},
                       {k: getattr(a, k) for k in ("delta", "z_D", "F_t", "F_l", "F_n", "eigenvalue")})


def test_thesis_chair_sweep_equals_steady_state_sweep():
    P = Parameters.table_ii("carpet", phi_x=0.12)
    k = np.linspace(-2, 2, 201)
    a, b = steady_state.sweep(P, kappa=k), sweep(P, kappa=k)
    for key in ("F_P", "M_prime_P", "M_minus_P", "M_P", "F_rear_lateral", "eigenvalue", "residual"):
        scale = np.maximum(1.0, np.abs(a[key]))
        assert np.all(np.abs(a[key] - b[key]) <= 1e-12 * scale + (1e-15 if key == "residual" else 0)), key
    for key in ("delta", "z_D", "F_t", "F_l", "F_n"):
        assert np.all(np.abs(a[key] - b[f"f1.{key}"]) <= 1e-12 * np.maximum(1.0, np.abs(a[key]))), key
    assert np.array_equal(a["flags"], b["flags"]) and np.array_equal(a["branch"], b["f1.branch"])
    # a sweep point is the single point
    s = solve(P, k[37])
    assert b["F_P"][37] == pytest.approx(s.F_P, rel=1e-12) and b["f1.delta"][37] == pytest.approx(s.delta, abs=1e-12)


def test_sweep_over_a_parameter_and_speeds():
    P = Parameters.table_ii(phi_x=0.1)
    phi = np.linspace(-0.2, 0.2, 7)
    out = sweep(P, kappa=0.4, v_wc=-0.6, vary={"phi_x": phi})
    for i, x in enumerate(phi):
        ref = steady_state.solve_steady(P.with_(phi_x=float(x)), 0.4, -0.6)
        assert out["M_P"][i] == pytest.approx(ref.M_P, rel=1e-12, abs=1e-12)
        assert out["f1.branch"][i] == ref.branch
    with pytest.raises(ValueError, match="phi_x"):
        sweep(P, kappa=0.0, vary={"phi_x": [0.1, 2.0]})
    with pytest.raises(ValueError, match="not a parameter"):
        sweep(P, kappa=0.0, vary={"nonsense": [0.1]})


def test_total_vertical_load_is_the_weight():
    """Every wheel's normal force listed; they sum to m_wc g (plus the castor's own weight) to 1e-12."""
    for design in DESIGNS:
        P = Parameters.table_ii(**design)
        s = solve(P, 0.7)
        assert [w["name"] for w in s.wheels] == ["f1", "r1", "r2"]
        total = sum(w["F_n"] for w in s.wheels)
        assert abs(total - (P.m_wc + P.m_f + P.m_w) * P.g) <= 1e-12 * P.m_wc * P.g
        axle = [w["F_lateral_axle_sum"] for w in s.wheels if w["kind"] == "fixed"]
        assert axle == [s.F_rear_lateral] * 2 and s.wheels[0]["F_lateral"] == s.F_t


def test_non_converging_point_reports_its_residual():
    P = Parameters.table_ii(phi_x=0.1)
    with pytest.raises(SteadyStateError, match=r"did not converge .*residual \d\.\d{3}e-\d+ > 1\.0e-30"):
        solve(P, 0.5, tol=1e-30)
    with pytest.raises(SteadyStateError, match="residual nan"):
        solve(Parameters.table_ii(phi_x=0.0, a_f1=0.03), 100.0)
    with pytest.raises(SteadyStateError, match=r"2 of 2 steady states did not converge .*design: L_ex=0.0.*largest "
                                               r"residual"):
        sweep(Parameters.table_ii(L_ex=0.0), kappa=[-1.0, 0.0], branch="trailing")
    chair = builtin("four_wheel").with_(**{"f2.L_ex": 0.0})           # f2 upright: no trail at all
    with pytest.raises(SteadyStateError, match=r"2 of 2 steady states of four_wheel did not converge .*design: chair "
                                               r"four_wheel.*largest residual"):
        sweep(chair, kappa=[-1.0, 0.0], branch="trailing")


def test_no_stable_branch_names_the_castor():
    """A chair's error names the chair and the castor; thesis Parameters get the thesis API's message."""
    P = Parameters.table_ii(phi_y=-0.6)                 # both branches unstable at kappa = 0
    chair = Chair.from_parameters(P)
    with pytest.raises(NoStableBranchError, match=r"\(thesis: kappa = 0.0 .*\): castor f1: eigenvalue .* \+181\.3 "
                                                  r"1/s on the trailing branch, \+6.371 1/s on the leading") as err:
        solve(chair, 0.0)
    assert err.value.eigenvalues["f1"]["leading"] == pytest.approx(6.371, abs=1e-3)
    with pytest.raises(NoStableBranchError, match=r"design: phi_y=-0.6\): eigenvalue .* \+181\.3 1/s") as err:
        solve(P, 0.0)
    assert err.value.eigenvalues["f1"]["leading"] == pytest.approx(6.371, abs=1e-3)
    for design in (P, chair):
        s = solve(design, 0.0, branch="any")
        assert not s.stable and s.castors[0].branch == "trailing" and s.warnings[0].startswith("unstable")
    with pytest.raises(NoStableBranchError, match="of thesis have no stable branch .*castor f1"):
        sweep(chair, kappa=[0.0, -1.0])


def test_chair_level_json_keys():
    j = solve(Parameters.table_ii(phi_x=0.1), 0.5).as_json()
    assert set(CHAIR_JSON_KEYS) <= set(j) and math.isfinite(j["residual"])
    assert set(j["castors"][0]) == {"name", "delta", "z_D", "F_t", "F_l", "F_n", "stable", "eigenvalue", "branch"}


# --- chairs with several castors (chair binding of the mechanics components) ------------------------------
def _twin(P):
    """The thesis chair of P with its castor split into two identical castors at the same mount, each
    carrying half the thesis's front share."""
    th = Chair.from_parameters(P)
    c = th.castors[0]
    half = Share(P.P_f / 2)
    return dataclasses.replace(th, name="twin", castors=(dataclasses.replace(c, support=half),
                                                         dataclasses.replace(c, name="f2", support=half)))


def _mirrored(chair):
    """The chair mirrored in its b1-b3 plane: every b -> -b, cant, bank and lateral trail reversed."""
    castors = tuple(dataclasses.replace(c, b_f=-c.b_f, phi_x=-c.phi_x, sigma=-c.sigma, L_ey=-c.L_ey)
                    for c in chair.castors)
    wheels = tuple(dataclasses.replace(w, b=-w.b) for w in chair.wheels)
    return dataclasses.replace(chair, name=f"{chair.name}_mirrored", castors=castors, wheels=wheels,
                               body=dataclasses.replace(chair.body, b_P=-chair.body.b_P))


@pytest.mark.parametrize("design", [dict(phi_x=0.1), dict(phi_x=-0.2, phi_y=0.1, sigma=0.05, L_ey=0.01)])
def test_superposition_two_identical_castors_at_one_mount(design):
    P = Parameters.table_ii(**design)
    twin = _twin(P)
    for kappa in (0.0, 0.6, -1.5):
        a, b = steady_state.solve_steady(P, kappa), solve(twin, kappa)
        scale = abs(a.F_P) + abs(a.M_prime_P) + abs(a.F_t)
        for key in ("F_P", "M_prime_P", "M_P"):
            assert abs(getattr(a, key) - getattr(b, key)) <= 1e-9 * scale, key
        lateral = sum(c.F_t for c in b.castors) + b.F_rear_lateral
        assert abs(lateral - (a.F_t + a.F_rear_lateral)) <= 1e-9 * scale
        for c in b.castors:
            assert abs(c.delta - a.delta) <= 1e-9 and abs(c.F_t - a.F_t / 2) <= 1e-9 * scale
        assert [w["F_n"] for w in b.wheels[:2]] == pytest.approx([a.F_n / 2] * 2, rel=1e-12)


@pytest.mark.parametrize("name", ["four_wheel", "four_wheel_both"])
def test_mirrored_chair_on_mirrored_path(name):
    chair = builtin(name).with_(**{"f1.sigma": 0.04, "f1.L_ey": 0.005})
    mirrored = _mirrored(chair)
    for kappa, v in ((0.0, 0.8), (0.7, 1.1), (-1.3, -0.6)):
        a, b = solve(chair, kappa, v), solve(mirrored, -kappa, v)
        scale = abs(a.F_P) + abs(a.M_prime_P) + max(abs(c.F_t) for c in a.castors) + abs(a.F_rear_lateral)
        for key, sign in (("F_P", 1), ("M_prime_P", -1), ("M_P", -1), ("F_rear_lateral", -1)):
            assert abs(getattr(a, key) - sign * getattr(b, key)) <= 1e-12 * scale, key
        for ca_, cb in zip(a.castors, b.castors):
            assert abs(ca_.delta + cb.delta) <= 1e-12
            assert abs(ca_.F_t + cb.F_t) <= 1e-12 * scale and abs(ca_.F_n - cb.F_n) <= 1e-12 * scale
            assert abs(ca_.eigenvalue - cb.eigenvalue) <= 1e-12 * abs(ca_.eigenvalue)
            assert ca_.branch == cb.branch


@pytest.mark.parametrize("name", ["four_wheel", "four_wheel_both"])
def test_total_vertical_load_of_a_chair(name):
    chair = builtin(name).with_(**{"f1.m_f": 0.7, "f2.m_w": 0.4})
    for kappa in (0.0, 0.9):
        s = solve(chair, kappa)
        assert [w["name"] for w in s.wheels] == ["f1", "f2", "r1", "r2"]
        weight = (chair.body.m_wc + 0.7 + 0.4) * chair.environment.g
        assert abs(sum(w["F_n"] for w in s.wheels) - weight) <= 1e-12 * weight
        assert all(w["F_lateral_axle_sum"] == s.F_rear_lateral for w in s.wheels if w["kind"] == "fixed")


def test_chair_sweep_equals_its_points_and_branches_per_castor():
    chair = builtin("four_wheel")
    k = np.linspace(-2, 2, 70)
    out = sweep(chair, kappa=k, v_wc=0.9)
    for i in (0, 33, 69):
        s = solve(chair, k[i], 0.9)
        assert out["F_P"][i] == pytest.approx(s.F_P, rel=1e-12)
        assert out["f2.delta"][i] == pytest.approx(s.castor("f2").delta, abs=1e-12)
        assert out.state(i).as_json() == s.as_json()
    # the leading root of one castor only: "stable" picks per castor, "leading" takes both
    lead = solve(chair, 0.3, branch="leading")
    assert [c.branch for c in lead.castors] == ["leading", "leading"] and not lead.stable
    assert lead.branch == "leading" and lead.eigenvalue == max(c.eigenvalue for c in lead.castors)


def test_chair_sweep_over_a_castor_parameter(tmp_path, capsys):
    """docs/steady_chairs.md's example: kappa and f1.phi_x per point; and the CSV of a chair sweep."""
    chair = builtin("four_wheel")
    out = sweep(chair, kappa=[-1, 0, 1], vary={"f1.phi_x": [0.0, 0.05, 0.1]})
    for i, (k, x) in enumerate(zip([-1, 0, 1], [0.0, 0.05, 0.1])):
        s = solve(chair.with_(**{"f1.phi_x": x}), k)
        assert out["M_P"][i] == pytest.approx(s.M_P, rel=1e-12, abs=1e-12)
    with pytest.raises(ValueError, match="f1.phi_x"):
        sweep(chair, kappa=0.0, vary={"f1.phi_x": [0.0, 3.0]})
    # the load sharing between the castors, varied together (the shares must still sum to 1)
    f1 = np.array([0.1, 1 / 6, 0.25])
    shares = sweep(chair, kappa=0.5, vary={"f1.share": f1, "f2.share": 1 / 3 - f1})
    assert shares["f1.F_n"] == pytest.approx(f1 * 1000.0, rel=1e-12)
    assert shares["F_P"][1] == pytest.approx(solve(chair, 0.5).F_P, rel=1e-12)
    with pytest.raises(ValueError, match="share"):
        sweep(chair, kappa=0.5, vary={"f1.share": f1})
    from castor_casadi.cli import main
    path = tmp_path / "s.csv"
    assert main(["steady", "--chair", "four_wheel", "--curvature", "0,1", "--csv", str(path)]) == 0
    rows = [r for r in path.read_text().splitlines() if not r.startswith("#")]
    head = rows[0].split(",")
    assert head[:3] == ["kappa [1/m]", "F_P [N]", "M_prime_P [N m]"] and "f2.delta [rad]" in head
    assert float(rows[2].split(",")[head.index("f1.delta [rad]")]) == pytest.approx(
        solve(chair, 1.0).castor("f1").delta, rel=1e-10)


def test_turning_centre_inside_the_four_wheelers_footprint_is_flagged():
    """The hull of all four contacts: r_turn = 0.1 m lies between the rear wheels (b = +-0.28 m)."""
    s = solve(builtin("four_wheel"), 10.0, branch="any")
    assert s.flags & FLAGS["turn_centre_inside"] and any("turning centre" in w for w in s.warnings)
    assert not solve(builtin("four_wheel"), 1.0).flags & FLAGS["turn_centre_inside"]


def test_each_castor_eigenvalue_is_its_own():
    """The stability matrix d(delta_dot_i)/d(delta_j) is diagonal under the caregiver's constraints: a
    castor's eigenvalue does not change when the other castor's geometry does."""
    chair = builtin("four_wheel")
    a = solve(chair, 0.5).castor("f1").eigenvalue
    b = solve(chair.with_(**{"f2.phi_y": 0.15, "f2.L_ex": 0.07}), 0.5).castor("f1").eigenvalue
    assert abs(a - b) <= 1e-12 * abs(a)


def test_cli_steady_chair_json_keys(capsys):
    from castor_casadi.cli import main
    assert main(["steady", "--chair", "four_wheel", "--set", "f1.phi_x=0.08", "--r-turn", "2", "--json"]) == 0
    point = json.loads(capsys.readouterr().out)
    assert list(point) == [*CHAIR_JSON_KEYS, "castors", "wheels", "warnings", "provenance"]
    assert [c["name"] for c in point["castors"]] == ["f1", "f2"]
    assert set(point["castors"][0]) == {"name", "delta", "z_D", "F_t", "F_l", "F_n", "stable", "eigenvalue", "branch"}
    assert [(w["name"], w["kind"]) for w in point["wheels"]] == [("f1", "castor"), ("f2", "castor"), ("r1", "fixed"),
                                                                ("r2", "fixed")]
    s = solve(builtin("four_wheel").with_(**{"f1.phi_x": 0.08}), 0.5)
    assert point["F_P"] == s.F_P and point["castors"][0]["delta"] == s.castors[0].delta
    # a sweep: one object per point, the same keys; the thesis chair's JSON has the lists too
    assert main(["steady", "--chair", "four_wheel", "--curvature", "0,0.5", "--json"]) == 0
    points = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert [p["F_P"] for p in points][1] == point["F_P"] or len(points) == 2
    assert all(list(p) == list(point) for p in points)
    assert main(["steady", "--json"]) == 0
    thesis = json.loads(capsys.readouterr().out)
    assert [c["name"] for c in thesis["castors"]] == ["f1"] and len(thesis["wheels"]) == 3
    assert thesis["castors"][0]["delta"] == thesis["delta"]
    assert main(["steady", "--chair", "four_wheel", "--swivel", "eq23"]) == 0        # tests/test_steady_cli.py


# --- load mode "springs": the loads follow from the chair's equilibrium on its springs -------------------
def _on_springs(chair, k, a_G, b_G):
    """The chair with every wheel on a spring k (no preload), G at (a_G, b_G), no rolling resistance."""
    return dataclasses.replace(
        chair, name=f"{chair.name}_springs", load_mode="springs",
        castors=tuple(dataclasses.replace(c, support=Spring(k=k)) for c in chair.castors),
        wheels=tuple(dataclasses.replace(w, support=Spring(k=k)) for w in chair.wheels),
        body=dataclasses.replace(chair.body, a_G=a_G, b_G=b_G),
        environment=dataclasses.replace(chair.environment, f_rf=0.0, f_rr=0.0))


def _plate_loads(chair, s):
    """Rigid plate on equal springs (closed form): the springs' forces are linear in their mounts'
    positions (a plane of deflection: F = z0 + alpha a + beta b) and the ground's normal forces at the
    contacts balance the weight at G: sum F = W, sum F a_C = W a_G, sum F b_C = W b_G."""
    mounts = np.array([[1, c.a_f, c.b_f] for c in chair.castors] + [[1, w.a, w.b] for w in chair.wheels])
    contacts = np.array([[1, c.x_C, c.y_C] for c in s.castors] + [[1, w.a, w.b] for w in chair.wheels])
    W = chair.body.m_wc * chair.environment.g
    return mounts @ np.linalg.solve(contacts.T @ mounts, W * np.array([1, chair.body.a_G, chair.body.b_G]))


@pytest.fixture
def vm_backend(monkeypatch):
    """The springs kernels evaluated by CasADi's virtual machine: these tests need a few points, not
    the seconds of compiling their C (the CLI and sweeps compile as for every chair)."""
    monkeypatch.setenv("CASTOR_CASADI_BACKEND", "vm")


@pytest.mark.heavy
def test_springs_four_wheeler_gives_the_rigid_plate_loads(vm_backend):
    """Upright castors and equal stiff springs: the plate loads to 1e-6 relative; the difference is the
    geometric effect of the springs' deflection and falls like 1/k; total load m_wc g to 1e-12."""
    fw = builtin("four_wheel")
    upright = dataclasses.replace(fw, castors=tuple(dataclasses.replace(c, phi_x=0.0, phi_y=0.0)
                                                    for c in fw.castors))
    errors = []
    for k in (1e6, 1e7, 1e9):
        chair = _on_springs(upright, k, 0.12, 0.03)
        s = solve(chair, 0.0)
        F = np.array([w["F_n"] for w in s.wheels])
        W = chair.body.m_wc * chair.environment.g
        assert abs(F.sum() - W) <= 1e-12 * W
        errors.append(np.max(np.abs(F - _plate_loads(chair, s))) / np.max(F))
        assert set(s.as_json()["pose"]) == {"z_B", "zeta_y", "zeta_x"} and s.residual <= 1e-10
    assert errors[2] <= 1e-6
    assert errors[0] / errors[1] == pytest.approx(10, rel=0.01)            # the deflection effect ~ 1/k


def test_springs_three_wheeler_is_statically_determinate(vm_backend):
    """The thesis chair on springs: its loads are the determinate ones of the contacts (independent of
    k up to the deflection's geometric effect, ~1/k) and sum to m_wc g; in a turn the chair rolls."""
    th = Chair.from_parameters(Parameters.table_ii(phi_x=0.1))
    errors = []
    for k in (1e5, 1e6):
        chair = _on_springs(th, k, th.a_G, 0.0)
        s = solve(chair, 0.0)
        F = np.array([w["F_n"] for w in s.wheels])
        assert abs(F.sum() - chair.body.m_wc * chair.environment.g) <= 1e-12 * F.sum()
        errors.append(np.max(np.abs(F - _plate_loads(chair, s))) / np.max(F))
    assert errors[0] / errors[1] == pytest.approx(10, rel=0.02) and errors[1] < 1e-3
    turn = solve(_on_springs(th, 1e5, th.a_G, 0.0), 0.8)
    assert abs(turn.pose["zeta_x"]) > 0 and turn.stable and [c.branch for c in turn.castors] == ["trailing"]


def test_stable_branch_flips_one_castor_only():
    """A castor with negative trail: its first root (wheel behind the stem's line of the start) is
    unstable, so "stable" takes its other root; the other castor keeps its first. The sweep (in chunks,
    with a mixed branch pattern) equals the points, and the thesis chair flips as steady_state does."""
    chair = builtin("four_wheel").with_(**{"f1.L_ex": -0.05})
    first = solve(chair, 0.4, branch="trailing")
    s = solve(chair, 0.4)
    assert not first.castor("f1").stable and first.castor("f2").stable
    assert s.stable and s.castor("f1").delta != first.castor("f1").delta
    assert s.castor("f2").delta == pytest.approx(first.castor("f2").delta, abs=1e-13)
    k = np.linspace(-1, 1, 41)
    out = sweep(chair, kappa=k, chunk=16)
    assert np.all(out["stable"]) and np.array_equal(out["F_P"], sweep(chair, kappa=k)["F_P"])
    for i in (0, 20, 40):
        assert out.state(i).as_json() == solve(chair, k[i]).as_json()
    P = Parameters.table_ii(L_ex=-0.05, phi_x=0.1)
    _close(steady_state.solve_steady(P, 0.4).as_json(), {key: solve(P, 0.4).as_json()[key]
                                                          for key in steady_state.solve_steady(P, 0.4).as_json()})


def test_cli_steady_chair_file(tmp_path, capsys):
    """A chair file (params --chair --save) gives the built-in's steady state; its [use] r_turn is the
    default curvature, as a --config file's is."""
    from castor_casadi.cli import main
    path = tmp_path / "chair.toml"
    assert main(["params", "--chair", "four_wheel", "--save", str(path)]) == 0
    path.write_text(path.read_text().replace("r_turn = 1000.0", "r_turn = 2.0"))
    capsys.readouterr()
    assert main(["steady", "--chair", str(path), "--set", "f2.phi_x=0.02", "--json"]) == 0
    point = json.loads(capsys.readouterr().out)
    s = solve(builtin("four_wheel").with_(**{"f2.phi_x": 0.02}), 0.5)
    assert point["F_P"] == pytest.approx(s.F_P, rel=1e-12) and point["castors"][1]["F_t"] == pytest.approx(
        s.castor("f2").F_t, rel=1e-12)


def test_every_castor_rolls_on_its_contact_normal_load():
    """Eq. 10 on the contact's normal force (docs/physics.md, section 4): F_l = -f_rf F_n on every castor
    of a shares chair with castor masses, straight and turning, to 1e-12."""
    from castor_casadi.stability import with_castor_masses
    chair = with_castor_masses(builtin("four_wheel")).with_(**{"f1.phi_x": 0.08, "f1.sigma": -0.05})
    f_rf = chair.environment.f_rf
    for kappa in (0.0, -0.6):
        s = solve(chair, kappa=kappa)
        for c in s.castors:
            assert c.F_l == pytest.approx(-f_rf * c.F_n, rel=1e-12, abs=1e-12)
