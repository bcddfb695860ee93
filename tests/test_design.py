"""The designer's main job (castor_casadi.design.main_job) and its NLP blocks (castor_casadi.design):
zero straight-line free moment on both floors at one push position beside the chair, the turning effort
against the reference chair, active bounds with their multipliers, the Pareto front, robust scenarios,
unattainable requests, composability of the blocks: today's main job (issue 18's default, by the options
that name it, main_job.TODAY). One solved problem is shared (module fixture).
Numbers are documented in docs/optimiser.md ("The main job")."""
import math

import numpy as np
import pytest

from castor_casadi.chair import builtin
from castor_casadi.design import problem as problem_mod
from castor_casadi.design import verify
from castor_casadi.design.blocks.free_moment import FreeMoment
from castor_casadi.design.blocks.geometry import DEFAULT_BOUNDS, Geometry
from castor_casadi.design.blocks.push import Push
from castor_casadi.design.blocks.steady_states import SteadyStates
from castor_casadi.design.main_job import DESIGN_FREE, IPOPT_OPTIONS, TODAY, reference_chair
from castor_casadi.design.main_job import design as _design
from castor_casadi.design.request import Request
from castor_casadi.design.scenarios import Scenario
from castor_casadi.design.summary import reference_of, turning_effort
from castor_casadi.design.optimise import optimise
from castor_casadi.parameters import Parameters, ParameterError
from castor_casadi.steady.thesis import solve_steady, sweep

TABLE_II = Parameters()
#: the answer's report-only sections these tests do not read (fast)
QUICK = {"flutter": False, "stability_points": 0}
TODAY_ARGS = ["--stable-from", "off", "--bound-rules", "fixed", "--tyre-width", "0"]


def design(*args, **options):
    """Today's main job (issue 18's default, by the options docs/optimiser.md names: main_job.TODAY) with
    ``options``; the new default's own tests are in tests/test_design_answer.py."""
    return _design(*args, **(TODAY | QUICK | options))


@pytest.fixture(scope="module")
def default():
    res = design()
    assert res.success, res.message
    return res


def test_default_main_job_has_zero_straight_line_free_moment_on_both_floors_at_one_push_position(default):
    d = default.summary.params
    assert default.summary.b_P == d.b_P >= TABLE_II.b_r1 + 0.07 - 1e-12 >= 0.35 - 1e-12
    for surface in ("hard", "carpet"):         # re-evaluated here by the root solve, at the one b_P
        st = solve_steady(d.on(surface), 0.0, branch="trailing")
        assert abs(st.M_P) <= 1e-6
        assert st.b_P == pytest.approx(d.b_P, abs=1e-8)
    straight = [s for s in default.scenarios if s["curvature"] == 0 and s["P_f"] == TABLE_II.P_f and s["grade"] == 0
                and s["cross_slope"] == 0]
    assert {s["surface"] for s in straight} == {"hard", "carpet"}
    assert all(abs(s["M_P"]) <= 1e-6 for s in straight)
    assert default.result.verification_error <= 1e-8
    terms = default.problem["objective_terms"]              # the objective, term by term
    assert sum(terms.values()) == pytest.approx(default.result.objective, rel=1e-12)
    assert terms["turning_effort"] == pytest.approx(np.mean([v ** 2 for v in default.turning_effort_nlp.values()]),
                                                    rel=1e-9)


def test_every_reported_scenario_is_the_root_solve(default):
    d = default.summary.params
    level = [s for s in default.scenarios if s["floor"] == "level"]
    assert len(level) == 2 * 9 + 2 * 5                       # the NLP's band, and the load range's lines
    assert len(default.scenarios) == len(level) + 2 * 3      # and the floors that are not flat
    assert all(isinstance(s["grade"], float) and isinstance(s["cross_slope"], float) for s in default.scenarios)
    for s in level:
        assert {"surface", "curvature", "P_f", "M_P", "F_P", "b_P_zero"} <= set(s)
        st = solve_steady(d.on(s["surface"]).with_(P_f=s["P_f"]), s["curvature"], branch="trailing")
        assert abs(st.M_P - s["M_P"]) <= 1e-8 and abs(st.F_P - s["F_P"]) <= 1e-8
        if "M_P_nlp" in s:
            assert abs(s["M_P_nlp"] - s["M_P"]) <= 1e-8


def test_turning_effort_is_the_rms_ratio_against_the_reference_chair(default):
    """RMS of M_P over |1/r| <= 1 (41 points) over the reference's: the same chair, upright castor,
    pushed from behind. The default design needs about a tenth of the reference's moment to turn."""
    s = default.summary
    assert s.reference == TABLE_II.with_(phi_x=0.0, phi_y=0.0, sigma=0.0, L_ey=0.0, b_P=0.0)
    K = np.linspace(-1, 1, 41)
    for surface in ("hard", "carpet"):
        mine = sweep(s.params.on(surface), kappa=K, branch="trailing")["M_P"]
        ref = sweep(s.reference.on(surface), kappa=K, branch="trailing")["M_P"]
        ratio = math.sqrt(np.mean(mine ** 2) / np.mean(ref ** 2))
        assert default.turning_effort[surface] == pytest.approx(ratio, abs=1e-10)
    assert default.turning_effort["hard"] == pytest.approx(0.1123079, abs=1e-6)      # regression
    assert default.turning_effort["carpet"] == pytest.approx(0.0818533, abs=1e-6)
    # the NLP's 9 collocation curvatures agree with the 41-point band to 0.02 (in units of the
    # reference's RMS; the optimiser fits M_P at the nodes, between them the curve is slightly larger)
    for surface in ("hard", "carpet"):
        assert default.turning_effort_nlp[surface] == pytest.approx(default.turning_effort[surface], abs=0.02)
    assert "Turning effort" in default.verdict and "0.112x on hard" in default.verdict


def test_active_bounds_are_physical_limits_with_their_multipliers(default):
    """Every decision variable on a bound is reported with a physical-limit reason and IPOPT's
    multiplier; the multiplier is the objective's gain per unit of relaxation (checked by re-solving)."""
    x_names = set(DESIGN_FREE)
    on_bound = set()
    d = default.summary.params
    for name in x_names - {"b_P"}:
        lo, hi = DEFAULT_BOUNDS[name]
        v = getattr(d, name)
        if min(v - lo, hi - v) <= 1e-7:
            on_bound.add(name)
    if d.b_P - 0.35 <= 1e-7 or 0.65 - d.b_P <= 1e-7:
        on_bound.add("b_P")
    active = {a["name"]: a for a in default.active if a["kind"] == "variable"}
    assert on_bound == set(active) == {"L_ey", "b_P"}
    rows = [a for a in default.active if a["kind"] == "constraint"]
    assert [a["block"] for a in rows] == ["wheel clearance"]     # L_df rests on the wheel's clearance under D
    for a in list(active.values()) + rows:
        assert "physical limit" in a["reason"] and math.isfinite(a["multiplier"]) and a["multiplier"] != 0
        assert a["name"] in default.verdict and a["reason"] in default.verdict
    # relax the wheel clearance by 1 mm: the objective falls by |multiplier| * 1e-3 (to first order)
    h = 1e-3
    relaxed = design(wheel_clearance=0.01 - h, pareto_points=2)
    assert relaxed.success, relaxed.message
    gain = default.result.objective - relaxed.result.objective
    assert gain == pytest.approx(abs(rows[0]["multiplier"]) * h, rel=0.05)


def test_pareto_front_turning_effort_against_push_position(default):
    front = default.pareto
    assert len(front) >= 10
    assert sum(p["chosen"] for p in front) == 1
    b = [p["objectives"]["b_P"] for p in front]
    te = [p["objectives"]["turning_effort"] for p in front]
    assert b == sorted(b) and b[0] == pytest.approx(0.35, abs=1e-9) and b[-1] == pytest.approx(0.65, abs=1e-9)
    assert all(t2 > t1 for t1, t2 in zip(te, te[1:]))          # standing farther out costs turning effort
    assert te[0] == pytest.approx(0.0983, abs=5e-5) and te[-1] == pytest.approx(0.2454, abs=5e-5)
    chosen = next(p for p in front if p["chosen"])
    assert chosen["objectives"]["turning_effort"] == min(te)    # the documented rule
    assert chosen["objectives"]["b_P"] == pytest.approx(default.summary.b_P, abs=1e-12)
    far = front[-1]                                              # each point keeps M_P = 0 in a straight line
    p = TABLE_II.with_(**far["design"])
    for surface in ("hard", "carpet"):
        assert abs(solve_steady(p.on(surface), 0.0, branch="trailing").M_P) <= 1e-8
    h = math.sqrt(np.mean([turning_effort(p, reference_of(TABLE_II), sf) ** 2 for sf in ("hard", "carpet")]))
    assert far["objectives"]["turning_effort"] == pytest.approx(h, abs=1e-10)


def test_zero_moment_push_position_moves_with_the_load(default):
    """No castor gives zero free moment for every P_f at one push position: b_P(M_P = 0) grows with P_f."""
    for surface in ("hard", "carpet"):
        rows = [r for r in default.push_vs_P_f if r["surface"] == surface]
        assert [r["P_f"] for r in rows] == pytest.approx([0.25, 0.3, 0.35, 0.4, 0.45], abs=1e-12)
        b = [r["b_P_zero"] for r in rows]
        assert all(b2 > b1 + 0.01 for b1, b2 in zip(b, b[1:]))
        ends = {"hard": (0.3000, 0.4021), "carpet": (0.2844, 0.4266)}[surface]    # docs/optimiser.md
        assert (b[0], b[-1]) == pytest.approx(ends, abs=5e-5)
    assert default.summary.P_f_range == (0.25, 0.45)
    assert "moves with the occupant's load" in default.verdict


def test_robust_worst_case_over_the_load_range_beats_the_nominal_design(default):
    """Worst case over surfaces x P_f (5 values in 0.25-0.45) x speeds (0.5, 1.2 m/s): a straight line's
    steady state does not depend on the speed (massless castor), so the speeds change nothing here."""
    robust = design(robust="worst", robust_speeds=(0.5, 1.2), pareto_points=2)
    assert robust.success, robust.message
    straight = [s for s in robust.scenarios if s["curvature"] == 0 and s["v_wc"] != 0.8 and s["floor"] == "level"]
    assert {(s["P_f"], s["v_wc"]) for s in straight} == {(pf, v) for pf in (0.25, 0.3, 0.35, 0.4, 0.45)
                                                         for v in (0.5, 1.2)}
    worst = lambda res: max(abs(r["M_P"]) for r in res.push_vs_P_f)
    assert worst(robust) < worst(default) - 0.1
    assert worst(default) == pytest.approx(1.8375, abs=1e-6)              # the nominal design, carpet at 0.45
    assert worst(robust) == pytest.approx(1.5, abs=1e-6)                # regression (carpet ends of 0.25-0.45)
    assert max(abs(s["M_P"]) for s in straight) == pytest.approx(worst(robust), abs=1e-8)
    with pytest.raises(ParameterError, match="robust_speeds belong to the robust scenario set"):
        design(robust_speeds=(0.5,))


def test_turning_effort_cap_and_match_blocks():
    capped = design(turning_cap=0.21, bounds={"b_P": (0.6, 0.65)}, pareto_points=2)
    assert capped.success, capped.message
    assert max(capped.turning_effort_nlp.values()) <= 0.21 + 1e-9
    assert any(a["block"] == "turning effort cap" for a in capped.active)
    assert capped.summary.b_P >= 0.6 - 1e-12
    match = design(turning="match", pareto_points=2)            # turns like the reference chair
    assert match.success, match.message
    assert all(abs(v - 1) < 0.12 for v in match.turning_effort.values())


def test_unattainable_request_names_the_blocks_that_conflict():
    """At b_P >= 0.6 m the least turning effort is 0.19x; a cap of 0.15x is unattainable there, and
    attainable when either the cap or the push position's bound is relaxed."""
    res = design(turning_cap=0.15, bounds={"b_P": (0.6, 0.65)}, starts=1)
    assert not res.success and res.summary is None
    assert set(res.conflicts) == {"turning effort cap", "caregiver position"}
    assert "unattainable" in res.message and "caregiver position, turning effort cap" in res.message


def test_reference_chair_choices():
    assert reference_chair(TABLE_II) == reference_of(TABLE_II)
    t = reference_chair(TABLE_II, "thesis")
    assert (t.phi_x, t.phi_y) == (0.05, 0.1)
    assert abs(solve_steady(t.on("hard"), 0.0, branch="trailing").M_P) <= 1e-9
    other = TABLE_II.with_(phi_x=0.02, b_P=0.3)
    assert reference_chair(TABLE_II, other) is other
    with pytest.raises(ParameterError, match="reference = 'front'; allowed: upright, thesis"):
        reference_chair(TABLE_II, "front")


def test_refusals_name_the_parameter():
    with pytest.raises(ParameterError, match=r"bounds of b_P: lower 0\.2 m < b_r1 = 0\.28 m"):
        design(bounds={"b_P": (0.2, 0.6)})
    with pytest.raises(ParameterError, match="robust = 'best'; allowed: none, worst, sum"):
        design(robust="best")
    with pytest.raises(ParameterError, match="does not contain the straight line"):
        design(n_band=8)
    with pytest.raises(ParameterError, match=r"P_f_range = \(0\.2, 1\.2\); allowed: 0 < lo < hi < 1"):
        design(P_f_range=(0.2, 1.2))
    with pytest.raises(ParameterError, match="needs the push position free"):
        design(free=("phi_x", "L_ey"))
    with pytest.raises(ParameterError, match=r"clearance = -0\.1 m; allowed: a finite number >= 0"):
        design(clearance=-0.1)
    with pytest.raises(ParameterError, match=r"bar_length = 0\.3 m is shorter than b_r1 \+ clearance = 0\.35"):
        design(bar_length=0.3)
    with pytest.raises(ParameterError, match=r"pareto_points = 1; allowed: an integer >= 2"):
        design(pareto_points=1)


def test_blocks_compose_and_the_solver_is_reused():
    """The facade's default problem from its blocks directly: the same optimum; a second request with
    the same structure reuses the compiled solver (multistart, Pareto continuation)."""
    chair = builtin("thesis")
    entries, names = ("f1.phi_x", "f1.phi_y", "f1.sigma"), ("phi_x", "phi_y", "sigma")
    scen = [Scenario("hard"), Scenario("carpet")]

    def blocks():
        return [Geometry(chair.structure, entries, names), Push("shared", 2), SteadyStates(chair.structure, 2),
                FreeMoment(2)]
    req = Request(chair=chair, scenarios=scen, box={e: DEFAULT_BOUNDS[n] for e, n in zip(entries, names)},
                  names=dict(zip(entries, names)), b_lo=TABLE_II.b_r1, bar=0.65, b_wheel=TABLE_II.b_r1,
                  regularisation=1e-4, modified=("f1",))
    from castor_casadi.design.registry import IPOPT_STRAIGHT
    r = verify.run(blocks(), req, [{e: 0.0 for e in entries}], IPOPT_STRAIGHT)
    ref = optimise(starts=1)
    assert r.chk.ok and ref.success
    assert r.sol.f == pytest.approx(ref.objective, abs=1e-12)
    assert problem_mod.compile_problem(blocks(), IPOPT_STRAIGHT) is r.prob
    assert r.prob.x_names[:4] == ["phi_x", "phi_y", "sigma", "b_P"]


# --- the CLI main job ----------------------------------------------------------------------------------
@pytest.mark.heavy
def test_no_report_is_the_optimum_alone_without_the_front(tmp_path, capsys):
    """--no-report computes no Pareto front unless --pareto-points is given; the optimum is the same bit
    for bit (the front is solved after it)."""
    import json
    from castor_casadi.cli import main
    runs = {}
    for extra in ([], ["--pareto-points", "3"]):
        assert main(["optimise", "--json", "--no-report", "--out", str(tmp_path / str(len(extra))),
                     "--starts", "1", *extra]) == 0
        runs[len(extra)] = json.loads(capsys.readouterr().out)
    assert runs[0]["pareto"] == [] and len(runs[2]["pareto"]) >= 2
    assert "pareto" not in runs[0]["timings"] or runs[0]["timings"]["pareto"] < runs[2]["timings"]["pareto"]
    assert runs[0]["design"] == runs[2]["design"] and runs[0]["objective"] == runs[2]["objective"]
    assert runs[0]["success"] and runs[0]["checks"]["verified"]


@pytest.mark.heavy
def test_cli_main_job_json_fast_path(tmp_path, capsys):
    import json
    from castor_casadi.cli import main
    from castor_casadi.design.summary import GEOMETRY
    out = tmp_path / "opt"
    assert main(["optimise", "--json", "--no-report", "--out", str(out), "--starts", "1", *TODAY_ARGS,
                 "--wheel-clearance", "0.012", "--pareto-points", "11"]) == 0
    data = json.loads(capsys.readouterr().out)
    for key in ("phi_x", "phi_y", "sigma", "design", "b_P", "objective", "status", "scenarios", "starts",
                "checks", "active", "verdict", "turning_effort", "pareto", "sensitivity", "files"):
        assert key in data, key
    assert data["success"] and data["checks"]["verified"] and data["b_P"] >= 0.35
    assert data["verdict"].startswith("Design found: no free moment in a straight line")
    assert set(data["turning_effort"]) == {"hard", "carpet"}
    assert len(data["pareto"]) >= 10 and sum(p["chosen"] for p in data["pareto"]) == 1
    assert all(set(DESIGN_FREE) <= set(p["design"]) for p in data["pareto"])
    assert all(a["reason"] and "multiplier" in a for a in data["active"])
    for s in data["scenarios"]:
        assert {"surface", "curvature", "P_f", "M_P"} <= set(s)
    assert len(data["sensitivity"]) == 10
    for s in data["sensitivity"]:
        assert set(s["dM_P"]) == set(GEOMETRY) and all(math.isfinite(v) for v in s["dM_P"].values())
    assert data["files"] == [str(out / "optimum.toml")]
    assert sorted(p.name for p in out.iterdir()) == ["optimum.toml"]
    design_file = Parameters.from_toml(out / "optimum.toml")
    assert design_file.b_P == data["b_P"] and design_file.L_ey == data["design"]["L_ey"]
    from castor_casadi.design.blocks.clearance import wheel_clearance
    assert data["problem"]["wheel_clearance"] == 0.012                    # --wheel-clearance reaches the NLP
    assert 0.012 - 1e-9 <= wheel_clearance(design_file, 36)["least"] <= 0.012 + 1e-6      # and is active
    assert any(a["block"] == "wheel clearance" and "physical limit" in a["reason"] for a in data["active"])


@pytest.mark.heavy
def test_cli_main_job_writes_the_design_report(tmp_path, capsys):
    from castor_casadi.cli import main
    out = tmp_path / "opt"
    assert main(["optimise", "--out", str(out), "--starts", "1", "--pareto-points", "10"]) == 0
    text = capsys.readouterr().out
    assert text.startswith("Design found: no free moment in a straight line on carpet and hard")
    assert "Turning effort over 1/r_turn in [-1, 1] 1/m" in text and "physical limit" in text
    report = (out / "DESIGN.md").read_text()
    assert text.splitlines()[0] in report                        # the verdict is the report's
    for name in ("castor_views", "moment_curves", "push_lines", "pareto_front", "potential"):
        assert (out / "figures" / f"{name}.png").stat().st_size > 5000
    assert Parameters.from_toml(out / "optimum.toml") == Parameters.from_toml(out / "design.toml")


@pytest.mark.heavy
def test_cli_unattainable_request_names_the_conflict_and_writes_nothing(tmp_path, capsys):
    from castor_casadi.cli import main
    out = tmp_path / "opt"
    rc = main(["optimise", "--turning-cap", "0.15", "--bound", "b_P=0.6:0.65", "--no-report", "--starts", "1",
               *TODAY_ARGS, "--out", str(out)])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 1 and len(err) == 1
    assert "unattainable" in err[0] and "conflict" in err[0] and "caregiver position, turning effort cap" in err[0]
    assert not out.exists()


def test_cli_main_job_refuses_straight_line_options(tmp_path, capsys):
    """An option the objective does not take is refused with one line from the registry."""
    from castor_casadi.cli import main
    for argv, owner in ((["--curvatures", "0"], "--curvatures belongs to --objective free_moment or shortest_bar"),
                        (["--push", "per_scenario"], "--push belongs to --objective free_moment or shortest_bar"),
                        (["--objective", "free_moment", "--turning-cap", "2"],
                         "--turning-cap belongs to --objective turning_effort")):
        assert main(["optimise", *argv, "--out", str(tmp_path / "o")]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and owner in err[0] and "does not take it" in err[0]
    assert not (tmp_path / "o").exists()


@pytest.mark.heavy
def test_start_up_barrier_and_designer_limits_in_the_main_job(default):
    """max_barrier at half the default design's start-up barrier (max V - min V over a swivel turn, J):
    respected on a 720-sample check within 1 % (the NLP samples 36 angles) and reported active; the
    sector, height-change and force blocks compose with the main job's."""
    from castor_casadi.design.statics import static_profile
    b0 = static_profile(default.summary.params, 720)["barrier"]
    assert b0 == pytest.approx(4.2768, abs=1e-3)
    res = design(max_barrier=b0 / 2, pareto_points=2)
    assert res.success, res.message
    assert static_profile(res.summary.params, 720)["barrier"] <= b0 / 2 * 1.01
    assert any(a["name"] == "V_hi - V_lo <= max_barrier" and "requested" in a["reason"] for a in res.active)
    assert not any(a["reason"].startswith("branch constraint") for a in res.active)
    both = design(preferred_sector=(-math.pi / 2, math.pi / 2), max_dz_D=0.004, max_F_t=40.0, max_F_P=30.0,
                  pareto_points=2)
    assert both.success, both.message
    prof = static_profile(both.summary.params, 720)
    assert -math.pi / 2 - 1e-6 <= math.remainder(prof["preferred"], 2 * math.pi) <= math.pi / 2 + 1e-6
    assert prof["dz_D"] <= 0.004 and max(abs(s["F_t"]) for s in both.scenarios[:18]) <= 40.0 + 1e-9
    assert all(abs(s["M_P"]) <= 1e-6 for s in both.scenarios if s["curvature"] == 0 and s["P_f"] == 1 / 3
               and s["floor"] == "level")


@pytest.mark.heavy
def test_pareto_over_a_design_variable_and_what_the_trail_does():
    """docs/optimiser.md: over L_df the least turning effort hardly changes (0.0983 -> 0.0992; below
    L_df = 0.1129 m the wheel would rise to within 10 mm of D, the front's first point); without L_ex
    and L_df free the zero-moment chair needs 2.58 / 2.57 x the reference's moment to turn."""
    res = design(pareto_over="L_df")
    assert res.success, res.message
    front = res.pareto
    assert len(front) == 11 and [p["chosen"] for p in front].count(True) == 1 and front[0]["chosen"]
    L = [p["objectives"]["L_df"] for p in front]
    te = [p["objectives"]["turning_effort"] for p in front]
    assert L[0] == pytest.approx(0.11287, abs=1e-5) and L[-1] == pytest.approx(0.40, abs=1e-12)
    assert te[0] == pytest.approx(0.09827, abs=1e-5) and te[-1] == pytest.approx(0.09923, abs=1e-5)
    assert all(t2 > t1 for t1, t2 in zip(te, te[1:]))
    four = design(free=("phi_x", "phi_y", "sigma", "L_ey", "b_P"), pareto_points=2)
    assert four.success, four.message
    assert four.turning_effort["hard"] == pytest.approx(2.5849, abs=1e-3)
    assert four.turning_effort["carpet"] == pytest.approx(2.5650, abs=1e-3)
    assert four.problem["pareto_range"] == pytest.approx([0.35, 0.3839], abs=1e-4)
    trail = design(free=("phi_x", "phi_y", "sigma", "L_ex", "L_ey", "b_P"), pareto_points=2)
    stem = design(free=("phi_x", "phi_y", "sigma", "L_ey", "L_df", "b_P"), pareto_points=2)
    assert trail.success and stem.success
    assert [trail.turning_effort[f] for f in ("hard", "carpet")] == pytest.approx([0.1126, 0.0820], abs=1e-4)
    assert [stem.turning_effort[f] for f in ("hard", "carpet")] == pytest.approx([2.4111, 2.3846], abs=1e-4)
    assert trail.summary.params.L_ex == pytest.approx(0.018, abs=5e-4)
    with pytest.raises(ParameterError, match="pareto_over = 'r_w'"):
        design(pareto_over="r_w")


# --- the wheel's clearance under the frame at D ---------------------------------------------------------
def _wheel_gap_numpy(params, deltas):
    """z_top - z_D (m) from the kinematics' points and the fork's triad (design.figures), on the static
    contact manifold's z_D (design.statics): the top of a torus tyre in the wheel plane (R_NF columns 0
    and 2), r_w - r_c above the centre A along the plane's most-upward direction and r_c higher."""
    import casadi as ca
    from castor_casadi.design.figures import _geometry_function
    from castor_casadi.design.statics import static_function
    from castor_casadi.layout import Q
    p = params.to_vector()
    out = []
    for d in deltas:
        q = np.zeros(len(Q))
        q[Q.index("delta")], q[Q.index("z_D")] = d, float(static_function()(d, p)[0])
        r_D, _, r_A, _, _, R_NF, _, _ = (np.asarray(ca.DM(v)) for v in _geometry_function()(q, p))
        up = math.hypot(R_NF[2, 0], R_NF[2, 2])             # z of the in-plane unit vector most upward: -up
        out.append(r_A[2, 0] - (params.r_w - params.r_c) * up - params.r_c - r_D[2, 0])
    return np.array(out)


def test_wheel_clearance_block_is_the_kinematics_wheel_top(default):
    """The block's constraint rows (z_top - z_D at 36 swivel angles) equal a numpy computation of the
    wheel's top from the kinematics to 1e-12, for the default design and for a torus tyre."""
    import casadi as ca
    from castor_casadi.design.blocks.clearance import WheelClearance, wheel_clearance
    from castor_casadi.design.statics import swivel_grid
    names = ("phi_x", "phi_y", "sigma", "L_ex", "L_ey", "L_df")
    chair = builtin("thesis")
    prob = problem_mod.compile_problem([Geometry(chair.structure, [f"f1.{n}" for n in names], names),
                                        WheelClearance(36, ("f1",))], IPOPT_OPTIONS)
    g = ca.Function("g", [prob.x, prob.p], [prob.g[prob.gslice["wheel_clearance_f1"]]])
    d = default.summary.params
    for params in (d, d.with_(r_c=0.02)):
        num = prob.numbers()
        num.par("p_base", chair.from_parameters(params).to_vector())
        num.par("regularisation", 0.0)
        rows = np.asarray(g([getattr(params, n) for n in names], num.p)).ravel()
        assert np.max(np.abs(rows - _wheel_gap_numpy(params, swivel_grid(36)))) <= 1e-12
        fine = wheel_clearance(params, 720)
        assert np.max(np.abs(fine["h"] - _wheel_gap_numpy(params, fine["delta"]))) <= 1e-12
    assert prob.g_names[0].startswith("z_top - z_D at delta = 0.000 rad")


def test_default_design_clears_the_frame_and_a_violating_design_is_refused_and_flagged(default):
    """The default design: the wheel's top stays >= 10 mm below D on the NLP's 36 swivel angles (1e-9)
    and on a 3600-angle turn within 2 um (between the samples); the rule's active constraint is this one.
    A stem too short for the wheel (L_df <= 0.08 m, r_w = 0.095 m) is refused with the block named, and
    the report flags such a design (and is quiet for the default one)."""
    from castor_casadi.design import report
    from castor_casadi.design.blocks.clearance import wheel_clearance
    from castor_casadi.design.summary import replace, thesis_of
    d = default.summary.params
    assert wheel_clearance(d, 36)["least"] >= 0.01 - 1e-9
    assert wheel_clearance(d, 3600)["least"] >= 0.01 - 2e-6
    assert default.problem["wheel_clearance"] == 0.01 and "wheel clearance" in default.problem["blocks"]
    assert wheel_clearance(thesis_of(TABLE_II), 360)["least"] == pytest.approx(0.0733, abs=1e-4)
    res = design(bounds={"L_df": (0.05, 0.08)}, starts=1, pareto_points=2)
    assert not res.success and res.conflicts == ["wheel clearance"] and "unattainable" in res.message
    quiet = "\n".join(report._geometry_section(default.summary))
    assert "Check the clearance" not in quiet and "least gap between the wheel's top" in quiet
    short = replace(default.summary, params=d.with_(L_df=0.05))
    flagged = "\n".join(report._geometry_section(short))
    gap = wheel_clearance(short.params)["least"]
    assert gap < -0.05 and f"comes to {1000 * gap:.1f} mm below the connection D" in flagged
    with pytest.raises(ParameterError, match=r"wheel_clearance = nan m; allowed: a finite number"):
        design(wheel_clearance=float("nan"))


# --- the one path: today's main job, by default and by the options that name it ---------------------------
#: today's main job's design (main before the one path, the thesis wing's NLP; full precision)
MAIN_JOB_DESIGN = {"phi_x": 0.09916845031139157, "phi_y": 0.05090045290353906, "sigma": -0.04461921196780612,
                   "L_ex": 0.01950912844765552, "L_ey": 0.049999999108445096, "L_df": 0.11287015622096058}
MAIN_JOB_B_P = 0.3500000002199903
MAIN_JOB_EFFORT = {"hard": 0.11230787224111163, "carpet": 0.08185332411999263}


def test_the_main_job_on_chair_steadys_equations_is_todays_to_1e8(default):
    """The one path (the steady solver's residual, the thesis chair as a Chair) gives the thesis wing's main-job
    design to 1e-8: phi_x = 0.09917, phi_y = 0.05090, sigma = -0.04462 rad, L_ex = 0.01951, L_ey = 0.05,
    L_df = 0.1129 m, b_P = 0.35 m, turning effort 0.11230787224 / 0.08185332412 (measured: 6e-13)."""
    for name, value in MAIN_JOB_DESIGN.items():
        assert abs(default.result.design[name] - value) <= 1e-8, name
    assert abs(default.result.b_P - MAIN_JOB_B_P) <= 1e-8
    for floor, value in MAIN_JOB_EFFORT.items():
        assert abs(default.turning_effort[floor] - value) <= 1e-8
    assert default.result.chair.name == "thesis" and default.problem["chair"] == "thesis"


def _docs_command(marker: str) -> list:
    """The command line of docs/optimiser.md that follows ``marker`` (an indented block)."""
    from pathlib import Path
    text = (Path(__file__).resolve().parents[1] / "docs" / "optimiser.md").read_text()
    block = text.split(marker, 1)[1].split("\n\n", 2)[1]
    line = " ".join(part.strip().rstrip("\\").strip() for part in block.splitlines())
    assert line.startswith("castor-casadi optimise "), line
    return line.split()[1:]


def test_todays_problem_stays_nameable_by_options(default, tmp_path):
    """docs/optimiser.md names the options that reproduce today's main job whatever the default becomes:
    parsed from the docs and solved, they give the default's design bit for bit (the same NLP)."""
    from castor_casadi.cli import build_parser
    from castor_casadi.commands.common import chair_from_args
    from castor_casadi.commands.optimise import options_from_args
    argv = _docs_command("<!-- today's main job -->")
    args = build_parser("optimise").parse_args(argv + ["--out", str(tmp_path), "--pareto-points", "0"])
    options = options_from_args(args)
    assert {"objective", "free", "reference", "curvature_band", "n_band", "robust", "wheel_clearance"} - {
        "objective"} <= set(options) and args.objective == "turning_effort"
    res = _design(chair_from_args(args), objective=args.objective, **(QUICK | options))
    assert res.success, res.message
    assert res.result.design == default.result.design and res.result.b_P == default.result.b_P
    assert res.problem["blocks"] == default.problem["blocks"]


@pytest.mark.heavy
def test_no_chair_is_the_thesis_chair(tmp_path, capsys):
    """`optimise` with no --chair is `optimise --chair thesis`: the same code, the same optimum."""
    import json
    from castor_casadi.cli import main
    runs = []
    for extra in ([], ["--chair", "thesis"]):
        assert main(["optimise", "--json", "--no-report", "--starts", "1", "--out", str(tmp_path / str(len(runs))),
                     *extra]) == 0
        runs.append(json.loads(capsys.readouterr().out))
    assert runs[0]["design"] == runs[1]["design"] and runs[0]["objective"] == runs[1]["objective"]
    assert runs[0]["chair"] == runs[1]["chair"] == "thesis"
