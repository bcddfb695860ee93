"""The one optimiser on chairs that are not thesis-shaped (design/builder.py with the free_moment
objective: the least-squares problem of the former chair optimiser; `castor-casadi optimise --chair`).

Small scenario sets keep it fast: one chair structure (four_wheel), one or two scenarios, one start.
"""
import json

import numpy as np
import pytest

from castor_casadi import steady
from castor_casadi.chair import Chair, ChairError, builtin
from castor_casadi.cli import main
from castor_casadi.design import free as chair_free
from castor_casadi.design.builder import design
from castor_casadi.design.chairs import modified_castors
from castor_casadi.design.verify import VERIFY_ATOL, VERIFY_RTOL

#: the least-squares problem on a chair as the former chair optimiser posed it (docs/optimiser.md): the
#: modified castor's cant, rake and bank, both floors straight and turning either way, no regularisation,
#: every castor's steady state stable
CHAIR_PROBLEM = dict(objective="free_moment", curvatures=(-0.5, 0.0, 0.5), regularisation=0.0, starts=3,
                     castor_stability=True)


def optimise_chair(chair, **options):
    if "free" not in options:
        options["free"] = [f"{modified_castors(chair)[0]}.{g}" for g in ("phi_x", "phi_y", "sigma")]
    res = design(chair, **(CHAIR_PROBLEM | options))
    return res.result if res.result is not None else res


@pytest.fixture(scope="module")
def four_wheel():
    return builtin("four_wheel")


@pytest.fixture(scope="module")
def straight(four_wheel):
    """four_wheel, only f1's cant free, hard floor in a straight line."""
    return optimise_chair(four_wheel, free=["f1.phi_x"], surfaces=["hard"], curvatures=[0.0], starts=1)


def test_four_wheel_cant_zeroes_the_free_moment(straight, four_wheel):
    res = straight
    assert res.success, res.message
    assert list(res.design) == ["f1.phi_x"]
    assert abs(res.scenarios[0].M_P) <= 1e-9
    # the thesis's recommended cant (0.05 rad) leaves a free moment; the optimum's cant differs from it
    before = steady.solve(four_wheel.on("hard"), kappa=0.0, branch="trailing")
    assert abs(before.M_P - (-0.433)) < 5e-4                     # docs/optimiser.md, "On any chair"
    assert abs(res.design["f1.phi_x"] - 0.04338) < 5e-6
    # independent: the steady state of the optimum chair, solved again from scratch
    again = steady.solve(res.chair.on("hard"), kappa=0.0, branch="trailing")
    assert abs(again.M_P) <= 1e-9
    assert all(c.branch == "trailing" for c in again.castors)
    for c, nlp in zip(again.castors, res.scenarios[0].castors):
        for k in ("delta", "z_D", "theta_dot", "F_t", "F_l", "F_n"):
            assert abs(getattr(c, k) - nlp[k]) <= VERIFY_ATOL + VERIFY_RTOL * abs(getattr(c, k))
    # only the free parameter changed
    changed = {k for k, v in res.chair.values().items() if v != four_wheel.values()[k]}
    assert changed == {"f1.phi_x"}


def test_documented_numbers(four_wheel):
    carpet = optimise_chair(four_wheel, free=["f1.phi_x"], surfaces=["carpet"], curvatures=[0.0], starts=1)
    assert carpet.success and abs(carpet.design["f1.phi_x"] - 0.09723) < 5e-6
    default = optimise_chair(four_wheel, starts=1)               # f1's cant, rake, bank; six scenarios
    assert default.success, default.message
    assert len(default.scenarios) == 6
    assert abs(default.design["f1.phi_x"] - 0.1126) < 5e-5
    assert abs(default.design["f1.phi_y"] - 0.2) < 1e-9 and abs(default.design["f1.sigma"] + 0.2) < 1e-9
    assert abs(default.sum_M_P_sq - 44.48) < 5e-3
    assert {a["name"] for a in default.active_detail} >= {"f1.phi_y", "f1.sigma"}
    assert all(c["eigenvalue"] < 0 and c["T_n"] >= 1e-3 for s in default.scenarios for c in s.castors)
    assert sum(n.startswith("stability(") for n in default.problem["g_names"]) == 12       # 2 castors x 6


def test_optimum_file_loads_back(straight, tmp_path):
    path = tmp_path / "optimum.toml"
    straight.chair.save_toml(path)
    back = Chair.from_toml(path)
    np.testing.assert_array_equal(back.to_vector(), straight.chair.to_vector())


def test_default_free_is_the_modified_castor(four_wheel):
    from castor_casadi.design.objectives.free_moment import Objective as FreeMoment
    from castor_casadi.design.objectives.turning_effort import Objective as TurningEffort
    assert FreeMoment().default_free(four_wheel) == ("f1.phi_x", "f1.phi_y", "f1.sigma", "b_P")
    assert TurningEffort().default_free(four_wheel) == ("f1.phi_x", "f1.phi_y", "f1.sigma", "f1.L_ex", "f1.L_ey",
                                                        "f1.L_df", "b_P")
    only_f2 = four_wheel.with_(**{"f1.phi_x": 0.0, "f1.phi_y": 0.0, "f2.sigma": 0.03})
    assert FreeMoment().default_free(only_f2)[:3] == ("f2.phi_x", "f2.phi_y", "f2.sigma")
    upright = four_wheel.with_(**{"f1.phi_x": 0.0, "f1.phi_y": 0.0})
    assert FreeMoment().default_free(upright)[:3] == ("f1.phi_x", "f1.phi_y", "f1.sigma")
    both = builtin("four_wheel_both")
    assert modified_castors(both) == ("f1", "f2") and len(FreeMoment().default_free(both)) == 7
    assert FreeMoment().default_free(builtin("thesis")) == ("phi_x", "phi_y", "sigma", "b_P")


def test_any_castor_and_the_push_point(four_wheel):
    """The ordinary castor's cant alone zeroes M_P (f1 keeps the thesis's design); the push location alone
    is Eq. 22's b_P = M'_{-P}/F_P; with both free, one b_P for both floors is infeasible by cant alone,
    as the thesis concludes for its chair (docs/optimiser.md), and reported so."""
    res = optimise_chair(four_wheel, free=["f2.phi_x"], surfaces=["hard"], curvatures=[0.0], starts=1)
    assert res.success, res.message
    assert abs(res.scenarios[0].M_P) <= 1e-9 and abs(res.scenarios[0].M_P_check) <= 1e-9
    assert res.chair.castors[0] == four_wheel.castors[0]                  # f1 untouched
    push = optimise_chair(four_wheel, free=["b_P"], surfaces=["hard"], curvatures=[0.0], starts=1)
    assert push.success, push.message
    eq22 = steady.solve(four_wheel.on("hard"), kappa=0.0, branch="trailing").b_P
    assert abs(push.b_P - eq22) <= 1e-9 and push.chair.body.b_P == push.b_P
    both = design(four_wheel, **(CHAIR_PROBLEM | dict(free=["f2.phi_x", "b_P"], surfaces=["hard", "carpet"],
                                                      curvatures=[0.0], starts=1, zero_straight=True)))
    assert not both.success and both.result.status == "Infeasible_Problem_Detected"
    assert "caregiver position" in both.conflicts


def test_cli_writes_chair_file_and_json(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["optimise", "--chair", "four_wheel", "--objective", "free_moment", "--free", "f1.phi_x",
                 "--surfaces", "hard", "--curvatures", "0", "--regularisation", "0", "--starts", "1", "--json",
                 "--out", str(out)]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["success"] and d["chair"] == "four_wheel" and list(d["design"]) == ["f1.phi_x"]
    s = d["scenarios"][0]
    assert abs(s["M_P"]) <= 1e-9 and abs(s["M_P_check"]) <= 1e-9
    assert [c["name"] for c in s["castors"]] == ["f1", "f2"]
    assert {"delta", "z_D", "F_t", "F_l", "F_n", "T_n", "stable"} <= set(s["castors"][0])
    assert d["files"] == [str(out / "optimum.toml"), str(out / "optimise.png")]
    assert (out / "optimise.png").stat().st_size > 10000          # the same figure as the thesis chair's
    back = Chair.from_toml(out / "optimum.toml")
    assert back.castors[0].phi_x == d["design"]["f1.phi_x"]
    assert abs(steady.solve(back.on("hard"), kappa=0.0, branch="trailing").M_P) <= 1e-9


@pytest.mark.parametrize("argv, words", [
    (["--free", "f1.phi_q"], ["--free f1.phi_q", "castor f1 has no parameter 'phi_q'", "allowed: ", "f1.phi_x"]),
    (["--free", "f3.phi_x"], ["--free f3.phi_x", "no castor or wheel 'f3'", "allowed: "]),
    (["--free", "f1.m_f"], ["--free f1.m_f cannot be a decision variable", "allowed: f1.phi_x"]),
    (["--free", "phi_x"], ["--free phi_x", "2 castors", "f1.phi_x"]),
    (["--free", "f1.phi_x,b_P", "--bound", "f1.phi_x=-3:3"], ["--bound f1.phi_x", "admissible range", "rad"]),
    (["--free", "f1.phi_x,b_P", "--bound", "f1.phi_y=-0.1:0.1"], ["--bound f1.phi_y", "not free"]),
    (["--swivel", "eq23"], ["--swivel = 'eq23' does not apply to chair four_wheel", "thesis-shaped"]),
])
def test_cli_refuses_bad_requests(argv, words, tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["optimise", "--chair", "four_wheel", *argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "chair four_wheel" in err and "Traceback" not in err
    for w in words:
        assert w in err
    assert not out.exists()


@pytest.fixture(scope="module")
def spring_castor():
    return builtin("spring_castor")


@pytest.mark.heavy
def test_spring_castor_preload_sets_the_castor_load(spring_castor):
    """The thesis's recommendation: the modified castor on a spring whose preload sets its load. With f1.dz
    free, M_P = 0 on a hard floor in a straight line at the fixed push point; the castor's load rises by
    a little less than k * (the preload's change) (the stiffer springs of the other wheels let the chair
    rise and pitch a little), the loads sum to the weight less the push force's vertical part."""
    res = optimise_chair(spring_castor, free=["f1.dz"], bounds={"f1.dz": (0.0, 0.1)}, surfaces=["hard"],
                         curvatures=[0.0], starts=1)
    assert res.success, res.message
    s = res.scenarios[0].as_json()
    assert abs(s["M_P"]) <= 1e-9 and abs(s["M_P_check"]) <= 1e-9
    assert abs(res.design["f1.dz"] - 0.05196) < 5e-5                  # docs/optimiser.md
    before = steady.solve(spring_castor.on("hard"), kappa=0.0, branch="trailing")
    again = steady.solve(res.chair.on("hard"), kappa=0.0, branch="trailing")      # independent
    assert abs(again.M_P) <= 1e-9
    k = spring_castor.castors[0].support.k
    load = lambda st: {w["name"]: w["F_n"] for w in st.wheels}               # noqa: E731
    rise = load(again)["f1"] - load(before)["f1"]
    assert 0.95 * k * (res.design["f1.dz"] - 0.015) < rise < k * (res.design["f1.dz"] - 0.015)
    assert abs(load(again)["f1"] - 528.72) < 0.01 and abs(load(before)["f1"] - 166.43) < 0.01
    assert abs(before.M_P - 2.05) < 5e-3 and 0.975 < rise / (k * (res.design["f1.dz"] - 0.015)) < 0.985
    for name, F_n in s["loads"].items():
        assert abs(F_n - load(again)[name]) <= 1e-6 + 1e-8 * F_n
    weight = spring_castor.body.m_wc * spring_castor.environment.g
    for st in (before, again):
        assert abs(sum(load(st).values()) - (weight - st.F_P * np.sin(st.pose["zeta_y"]))) <= 1e-9
    assert set(s["pose"]) == {"z_B", "zeta_y", "zeta_x"}
    assert all(abs(s["pose"][k] - again.pose[k]) <= 1e-6 for k in s["pose"])


def test_spring_castor_stiffness_sets_the_same_load(spring_castor):
    """f1.k free instead of f1.dz: M_P = 0 needs the same castor load (528.72 N), whichever of the two sets
    it; the seeded start is drawn geometrically over the stiffness's three decades."""
    from castor_casadi.design.free import _spread
    assert abs(_spread(1e3, 1e6, 0.5) - 10 ** 4.5) < 1e-9 and _spread(-0.2, 0.2, 0.5) == 0.0
    assert _spread(0.01, 0.15, 0.5) == pytest.approx(0.08, abs=1e-15)       # a trail's range: linear
    res = optimise_chair(spring_castor, free=["f1.k"], surfaces=["hard"], curvatures=[0.0], starts=2)
    assert res.success and all(o.verified for o in res.starts), res.message
    assert abs(res.scenarios[0].M_P) <= 1e-9
    assert abs(res.scenarios[0].loads["f1"] - 528.72) < 0.01
    assert abs(res.design["f1.k"] - 33226.3) < 0.5                     # docs/optimiser.md


def test_spring_castor_cli(tmp_path, capsys, spring_castor):
    out = tmp_path / "o"
    assert main(["optimise", "--chair", "spring_castor", "--objective", "free_moment", "--free", "f1.dz", "--bound",
                 "f1.dz=0:0.1", "--surfaces", "hard", "--curvatures", "0", "--starts", "1", "--json", "--out",
                 str(out)]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["success"] and abs(d["scenarios"][0]["M_P"]) <= 1e-9
    back = Chair.from_toml(out / "optimum.toml")
    assert back.load_mode == "springs" and back.castors[0].support.dz == d["design"]["f1.dz"]
    for argv, words in ((["--free", "r1.dz"], "--free r1.dz cannot be a decision variable; allowed: f1.phi_x"),
                        (["--free", "f1.share"], "springs mode"),
                        (["--preferred-sector=-1.5:1.5"], "needs each castor's constant load share (load mode "
                                                          "shares); chair spring_castor is in springs mode"),
                        (["--max-barrier", "1"], "--max-barrier = 1.0 does not apply to chair spring_castor")):
        assert main(["optimise", "--chair", "spring_castor", *argv, "--out", str(tmp_path / "x")]) == 2
        err = capsys.readouterr().err
        assert words in err and len(err.strip().splitlines()) == 1
    assert "f1.dz" in chair_free.allowed(spring_castor) and "f1.k" in chair_free.allowed(spring_castor)
    assert "r1.dz" not in chair_free.allowed(spring_castor)


def test_non_convergence_reports_residual_and_writes_nothing(tmp_path, capsys):
    out = tmp_path / "o"
    out.mkdir()
    assert main(["optimise", "--chair", "four_wheel", "--objective", "free_moment", "--free", "f1.phi_x,f2.phi_x",
                 "--surfaces", "hard", "--curvatures", "0", "--starts", "1", "--min-trail", "0.5", "--out",
                 str(out)]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1
    assert "FAILED" in err[0] and "Infeasible_Problem_Detected" in err[0]
    assert "residual (constraint violation) 4.500e-01 at T_n(" in err[0]
    assert list(out.iterdir()) == []
    assert main(["optimise", "--chair", "four_wheel", "--objective", "free_moment", "--free", "f1.phi_x",
                 "--max-iter", "1", "--starts", "1", "--json", "--out", str(out)]) == 1
    captured = capsys.readouterr()
    d = json.loads(captured.out)
    assert not d["success"] and d["status"] == "Maximum_Iterations_Exceeded" and d["files"] == []
    assert "residual (constraint violation)" in captured.err and len(captured.err.strip().splitlines()) == 1
    assert list(out.iterdir()) == []
    # a fixed castor whose trail cannot meet --min-trail is refused before any solve, naming it
    assert main(["optimise", "--chair", "four_wheel", "--objective", "free_moment", "--free", "f1.phi_x",
                 "--min-trail", "0.5", "--out", str(out)]) == 2
    assert "castor f2: the fixed design's normal trail T_n = 0.05 m" in capsys.readouterr().err


def test_verification_rejects_a_wrong_state(straight, four_wheel):
    """The check compares with steady.solve: a state moved off the root fails it, naming the output."""
    from castor_casadi.design import problem, verify
    from castor_casadi.design.blocks.free_moment import FreeMoment
    from castor_casadi.design.blocks.geometry import Geometry
    from castor_casadi.design.blocks.push import Push
    from castor_casadi.design.blocks.steady_states import SteadyStates
    from castor_casadi.design.registry import IPOPT_STRAIGHT
    from castor_casadi.design.request import Request
    from castor_casadi.design.scenarios import Scenario
    req = Request(chair=four_wheel, scenarios=[Scenario("hard", 0.0)], box={"f1.phi_x": (-0.2, 0.2)},
                  names={"f1.phi_x": "f1.phi_x"}, b_wheel=0.28, modified=("f1",))
    blocks = [Geometry(four_wheel.structure, ("f1.phi_x",)), Push("fixed", 1), SteadyStates(four_wheel.structure, 1),
              FreeMoment(1)]
    prob = problem.compile_problem(blocks, IPOPT_STRAIGHT)
    num = prob.numbers()
    for b in blocks:
        b.numbers(num, req)
    x0 = verify.initialise(prob, num, blocks, req, {"f1.phi_x": straight.design["f1.phi_x"]})
    sol = problem.solve(prob, num, x0)
    names = (prob.x_names, prob.g_names)
    good = verify.check(prob, num, req, sol.x, sol.g, names, True)
    assert good.ok, good.reason
    x = sol.x.copy()
    x[prob.xslice["w"].start] += 1e-3                     # f1's delta, 1 mrad off its root
    g = np.asarray(__import__("casadi").Function("g", [prob.x, prob.p], [prob.g])(x, num.p)).ravel()
    bad = verify.check(prob, num, req, x, g, names, True)
    assert not bad.ok and "f1.delta" in bad.reason and "steady.solve disagrees" in bad.reason
    assert "constraint violation" in bad.reason


def test_thesis_chair_path_unchanged(tmp_path, capsys):
    """optimise with no --chair is --chair thesis: the same code and the same optimum (NAME.PARAM free names
    are the thesis chair's plain names)."""
    runs = []
    for argv in (["--free", "phi_x,b_P"], ["--chair", "thesis", "--free", "f1.phi_x,b_P"]):
        assert main(["optimise", "--objective", "free_moment", "--starts", "1", "--no-report", "--json",
                     "--out", str(tmp_path / str(len(runs))), *argv]) == 0
        runs.append(json.loads(capsys.readouterr().out))
    assert list(runs[0]["design"].values()) == list(runs[1]["design"].values()) and runs[0]["b_P"] == runs[1]["b_P"]
    assert runs[0]["objective"] == runs[1]["objective"]


def test_api_refusals(four_wheel):
    with pytest.raises(ChairError, match="given twice"):
        optimise_chair(four_wheel, free=["f1.phi_x", "f1.phi_x"])
    with pytest.raises(ChairError, match=r"bounds of f1.phi_x: lower 0.1 rad > upper -0.1 rad"):
        optimise_chair(four_wheel, free=["f1.phi_x"], bounds={"f1.phi_x": (0.1, -0.1)})
    with pytest.raises(ChairError, match="L_ex <= 0"):
        optimise_chair(four_wheel, free=["f1.L_ex"], bounds={"f1.L_ex": (0.0, 0.1)})


def test_the_one_path_on_the_thesis_chair_agrees_with_the_thesis_solver():
    """The thesis chair through the one optimiser (the steady solver's residual): every scenario's M_P and F_t at the
    optimum agree with the thesis wing's own solver (steady_state.solve_steady, an independent implementation
    of the same equations) to 1e-8."""
    from castor_casadi.design.optimise import optimise
    from castor_casadi.parameters import Parameters
    from castor_casadi.steady.thesis import solve_steady
    res = optimise(Parameters(), free=("phi_x",), curvatures=(0.0, 0.4), regularisation=0.0, starts=1)
    assert res.success, res.message
    for s in res.scenarios:
        st = solve_steady(res.params.on(s.surface), kappa=s.curvature, branch="trailing")
        assert abs(st.M_P - s.M_P) <= 1e-8 and abs(st.F_t - s.F_t) <= 1e-8 and abs(st.delta - s.delta) <= 1e-8
