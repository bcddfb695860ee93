"""The designer's answer for any chair (issue 19; docs/optimiser.md, docs/design_report.md): bounds derived
from the chair with their reasons, the reference chair, hands-off stability as a constraint (and its
criterion against the eigenvalues), the tolerance verdict and the adjustment, the occupant, the floors that
are not flat, the files a designer takes to the workshop and the JSON of `optimise`. The main jobs are
solved once per module (fixtures)."""
import json
import math

import numpy as np
import pytest

from castor_casadi.chair import builtin, load_chair
from castor_casadi.cli import main
from castor_casadi.design import adjustment, bounds, hands_off, occupant
from castor_casadi.design.chairs import marked_castors, reference_of
from castor_casadi.design.main_job import TODAY, design
from castor_casadi.parameters import ParameterError

#: seconds of CPU or more: left out of the fast tier (docs/testing.md)
pytestmark = pytest.mark.heavy

QUICK = {"flutter": False, "stability_points": 0, "pareto_points": 0}

#: a designer's four-wheeled chair: seat 0.45 m, wheelbase 0.42 m, 0.2 m castors at the front corners (the right
#: one to be designed), 0.6 m rear wheels, 95 kg
CHAIR_FILE = """
[chair]
name = "my_chair"
m_wc = 95.0
I_B3_G = 5.5
a_P = -0.1
b_P = 0.0

[load]
mode = "shares"

[use]
v_wc = 0.8

[[castor]]
name = "fr"
modify = true
a_f = 0.42
b_f = 0.2
L_ex = 0.05
L_df = 0.16
r_w = 0.1
load_share = 0.18

[[castor]]
name = "fl"
a_f = 0.42
b_f = -0.2
L_ex = 0.05
L_df = 0.16
r_w = 0.1
load_share = 0.18

[[wheel]]
name = "rr"
a = 0.0
b = 0.29
r = 0.3
load_share = 0.32

[[wheel]]
name = "rl"
a = 0.0
b = -0.29
r = 0.3
load_share = 0.32
"""


@pytest.fixture(scope="module")
def chair_file(tmp_path_factory):
    path = tmp_path_factory.mktemp("chair") / "my_chair.toml"
    path.write_text(CHAIR_FILE)
    return path


@pytest.fixture(scope="module")
def main_job(tmp_path_factory):
    """The default main job from the command line, with its report and JSON."""
    import contextlib
    import io
    out = tmp_path_factory.mktemp("main") / "opt"
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        assert main(["optimise", "--json", "--out", str(out), "--pareto-points", "3", "--stability-points", "8"]) == 0
    return json.loads(buf.getvalue()), out


@pytest.fixture(scope="module")
def today():
    res = design(**TODAY, **QUICK)
    assert res.success, res.message
    return res


# --- bounds from the chair -------------------------------------------------------------------------------
def test_each_bound_is_derived_from_the_chair_with_its_rule(chair_file):
    chair = load_chair(chair_file)
    b = bounds.castor_bounds(chair, "fr")
    assert b["phi_x"][:2] == b["phi_y"][:2] == b["sigma"][:2] == (-0.2, 0.2)
    assert b["L_ex"][:2] == pytest.approx((0.01, 0.1), abs=1e-15)              # a tenth of r_w .. r_w
    assert b["L_ey"][:2] == pytest.approx((-0.05, 0.05), abs=1e-15)            # half r_w either side
    assert b["L_df"][:2] == pytest.approx((0.14, 0.18), abs=1e-15)             # the chair's own stem +- 20 mm
    assert "head tube" in b["phi_x"][2] and "across the chair" in b["phi_x"][2]
    assert "along the chair" in b["phi_y"][2] and "shoulder" in b["sigma"][2]
    assert "tenth of the wheel radius" in b["L_ex"][2] and "r_w = 100.0 mm" in b["L_ex"][2]
    assert "half the wheel radius" in b["L_ey"][2]
    assert "L_df0 = 160.0 mm" in b["L_df"][2] and "D 260 mm above the floor" in b["L_df"][2]
    assert all("physical limit" in v[2] for v in b.values())
    lo, why = bounds.push_lower(chair, 0.07, 0.025)                            # outside the rear tyre
    assert lo == pytest.approx(0.29 + 0.0125 + 0.07, abs=1e-15) and "outermost wheel rr" in why
    wide = builtin("thesis").with_(L_df=0.3, L_ex=0.2)                        # a chair's own castor fits it
    w = bounds.castor_bounds(wide, "f1")
    assert w["L_df"][:2] == pytest.approx((0.28, 0.32)) and w["L_ex"][1] == 0.2 and "widened" in w["L_ex"][2]


def test_bounds_of_the_request_and_their_reasons_in_the_result(chair_file):
    res = design(chair_file, bounds={"fr.L_ey": (-0.03, 0.03)}, stable_from="off", **QUICK)
    assert res.success, res.message
    rows = {(b["name"], b["side"]): b for b in res.summary.answer["bounds"]}
    assert rows[("fr.L_ey", "upper")]["value"] == 0.03 and "set by the request" in rows[("fr.L_ey", "upper")]["reason"]
    assert rows[("fr.L_df", "lower")]["value"] == pytest.approx(0.14) and "stem" in rows[("fr.L_df", "lower")]["reason"]
    assert rows[("b_P", "lower")]["value"] == pytest.approx(0.3725) and "tyre half width" in rows[("b_P", "lower")][
        "reason"]
    assert res.result.b_P >= 0.3725 - 1e-12
    for name in ("phi_x", "phi_y", "sigma", "L_ex", "L_ey", "L_df"):            # every design inside its box
        lo, hi = rows[(f"fr.{name}", "lower")]["value"], rows[(f"fr.{name}", "upper")]["value"]
        assert lo - 1e-9 <= res.result.design[f"fr.{name}"] <= hi + 1e-9


# --- the reference chair and the castors a design changes ----------------------------------------------
def test_reference_chair_is_the_users_chair_with_upright_castors_pushed_from_behind(chair_file, tmp_path):
    chair = load_chair(chair_file)
    assert marked_castors(chair) == ("fr",)
    mine = chair.with_(**{"fr.phi_x": 0.1, "fr.L_ey": 0.03, "fr.L_ex": 0.02, "fr.sigma": -0.1, "b_P": 0.4})
    ref = reference_of(mine, ("fr",))
    fr = ref.component("fr")
    assert (fr.phi_x, fr.phi_y, fr.sigma, fr.L_ey, ref.body.b_P) == (0.0, 0.0, 0.0, 0.0, 0.0)
    assert fr.L_ex == 0.02 and fr.L_df == mine.component("fr").L_df        # the trail and stem it is given
    assert ref.component("fl") == mine.component("fl")
    res = design(chair_file, stable_from="off", **QUICK)              # the main job: the file's own castor
    assert res.success, res.message
    r = res.summary.reference_chair
    assert r.component("fr").L_ex == 0.05 and r.component("fr").L_df == 0.16 and r.body.b_P == 0.0
    assert set(res.result.design) == {f"fr.{g}" for g in ("phi_x", "phi_y", "sigma", "L_ex", "L_ey", "L_df")}
    other = tmp_path / "ref.toml"                                      # --reference FILE.toml: at its own b_P
    other.write_text(CHAIR_FILE.replace('b_P = 0.0', 'b_P = 0.1'))
    theirs = design(chair_file, reference=load_chair(other), stable_from="off", **QUICK)
    assert theirs.summary.reference_chair.body.b_P == 0.1


def test_a_chair_with_several_upright_castors_and_no_mark_is_refused(chair_file, tmp_path):
    path = tmp_path / "plain.toml"
    path.write_text(CHAIR_FILE.replace("modify = true\n", ""))
    with pytest.raises(ParameterError, match="no castor to design.*modify = true"):
        design(path)
    assert main(["optimise", "--chair", str(path), "--out", str(tmp_path / "o")]) == 2


# --- hands-off stability ------------------------------------------------------------------------------
def test_the_criterion_is_exact_in_v_squared_and_its_tangent_is_the_derivative(today):
    """S(v) = dM'_P/dkappa at kappa = 0 is S_0 + S_2 v^2 (to 1e-9 of S) and the tangent's slope equals the
    central difference of the root solve's M'_P over kappa (to 1e-6 relative)."""
    from castor_casadi.design import steady
    chair = hands_off.with_realistic_masses(today.chair).on("hard")
    crit = hands_off.criterion(chair)
    for v in (0.3, 0.8, 1.5):
        assert hands_off.slope(chair, v) == pytest.approx(crit.at(v), rel=1e-9, abs=1e-9)
    h = 1e-4
    M = [steady.solve(chair.with_(b_P=0.0), k, branch="trailing").M_prime_P for k in (-h, h)]
    assert hands_off.slope(chair, chair.use.v_wc) == pytest.approx((M[1] - M[0]) / (2 * h), rel=1e-6)


def test_an_unstable_design_is_repaired_by_the_constraint(today, main_job):
    """Without the constraint (today's main job) the design turns away hands-off at 0.8 m/s (the
    eigenvalues: critical speed 0.934 m/s, growth +0.50 1/s at 0.8 m/s); the default main job
    (--stable-from v_wc) is stable from below 0.8 m/s to 1.5 m/s on both floors, and the criterion's
    critical speed agrees with the eigenvalues' to 2e-3 relative (the castors' inertia under the chair's
    acceleration, which the criterion leaves out; within the 1 % margin)."""
    free = hands_off.analyse(today.chair, "hard")
    assert free.growth_rate == pytest.approx(0.499, abs=2e-3)          # the issue: +0.50 1/s at 0.8 m/s
    assert [c.speed for c in free.critical_speeds] == pytest.approx([0.9339], abs=1e-3)
    assert free.criterion.critical_speed == pytest.approx(free.critical_speeds[0].speed, rel=1e-3)
    data, _ = main_job
    st = data["stability"]
    assert st["stable_from"]["requested"] == 0.8 and st["stable_from"]["holds"] is True
    for sf in ("hard", "carpet"):
        assert st["growth_rate"][sf] < 0 and all(c["speed"] <= 0.8 for c in st["critical_speeds"][sf])
        assert all(g < 0 for v, g in zip(st["floors"][sf]["speeds"], st["floors"][sf]["growth"]) if v >= 0.8)
        crit = st["floors"][sf]["criterion"]["critical_speed"]
        assert crit == pytest.approx(st["critical_speeds"][sf][0]["speed"], rel=2e-3)
    assert st["e_folding_time"]["hard"] == pytest.approx(1 / abs(st["growth_rate"]["hard"]))
    cost = st["cost"]["turning_effort"]                      # it costs turning effort: against the unconstrained
    assert all(cost[sf]["design"] > cost[sf]["unconstrained"] for sf in cost)
    assert st["unconstrained"]["lowest_stable_speed"] > 0.9
    front = st["front"]
    assert len(front) >= 8 and sum(p["chosen"] for p in front) == 1 and any(p["unconstrained"] for p in front)
    low = [p["objectives"]["stable_from"] for p in front]
    assert low == sorted(low)


def test_stability_command_on_the_written_design_finds_it_stable_from_the_design_speed(main_job, capsys):
    """`castor-casadi stability --config design.toml` (realistic castor masses): stable at every speed from
    0.8 to 1.5 m/s on both floors."""
    _, out = main_job
    for surface in ("hard", "carpet"):
        assert main(["stability", "--config", str(out / "design.toml"), "--surface", surface, "--speeds",
                     "0.8:1.5:8", "--trails", "0.02:0.03:2", "--mass-scales", "1:1:1", "--json",
                     "--out", str(out / f"st_{surface}")]) == 0
        data = json.loads(capsys.readouterr().out)
        assert data["castor_masses"] == "realistic" and not data["critical_speeds"]
        worst = [max(z[0] for z, m in zip(row, modes) if m["kind"] != "neutral")
                 for row, modes in zip(data["eigenvalues"], data["modes"])]
        assert max(worst) < 0, (surface, worst)


def test_a_stability_request_that_cannot_be_met_exits_1_naming_the_conflict(tmp_path, capsys):
    res = design(stable_from=0.1, turning_cap=0.5, starts=1, **QUICK)
    assert not res.success and "hands-off stability" in res.conflicts and "turning effort cap" in res.conflicts
    rc = main(["optimise", "--stable-from", "0.1", "--turning-cap", "0.5", "--starts", "1", "--no-report",
               "--out", str(tmp_path / "o")])
    err = capsys.readouterr().err
    assert rc == 1 and "hands-off stability" in err and "turning effort cap" in err and "conflict" in err
    assert not (tmp_path / "o").exists()


def test_zero_moment_out_of_reach_says_what_is_missing():
    res = design(free=["phi_x", "phi_y", "sigma", "b_P"], stable_from="off", starts=1, **QUICK)
    assert not res.success and "zero free moment" in res.conflicts
    assert "What is missing" in res.message and "L_ey" in res.message and "N m on hard" in res.message


def test_stable_from_refusals():
    with pytest.raises(ParameterError, match="not below the speed band's top"):
        design(stable_from=2.0)
    with pytest.raises(ParameterError, match="does not apply.*load mode springs"):
        design("spring_castor", stable_from=0.8)
    with pytest.raises(ParameterError, match=r"speeds = \(1\.0, 0\.5\)"):
        design(speeds=(1.0, 0.5))


# --- the workshop's tolerances and the adjustment -------------------------------------------------------
def test_the_adjustment_leaves_the_residual_the_report_states(main_job):
    """The recommended adjustment, set per sample from the sensitivities, leaves on each sample (re-solved
    here independently) at most the report's largest residual; the b_P-only candidate's residual is exact."""
    from castor_casadi import steady
    data, out = main_job
    tv = data["tolerance_verdict"]
    adj = tv["adjustment"]
    assert adj["exact"] and max(adj["residual_95"].values()) <= adjustment.TARGET
    assert tv["upright_straight_moment"]["hard"] == pytest.approx(data["b_P"] * 10.0, rel=1e-9)   # F_P b_P
    chair = load_chair(out / "design.toml")
    ref = reference_of(chair, ("f1",))
    tol = adjustment.tolerances()
    vary, M, F, sens = adjustment.samples(chair, ("f1",), ("hard", "carpet"), tol, n=int(tv["n"]), seed=int(tv["seed"]))
    entries = tuple("b_P" if p == "b_P" else f"f1.{p}" for p in adj["parameters"])
    row = adjustment.candidate(entries, chair, sens, M, F, ("hard", "carpet"))
    assert row["range_95"] == pytest.approx(adj["range_95"], rel=1e-9)
    rng = np.random.default_rng(1)
    for i in rng.choice(int(tv["n"]), 12, replace=False):
        changes = {e: float(v[i]) for e, v in vary.items()}
        b = chair.body.b_P
        for j, e in enumerate(entries):
            if e == "b_P":
                b += row["_a"][i, j]
            else:
                changes[e] += row["_a"][i, j]
        for sf in ("hard", "carpet"):
            s = steady.solve(chair.with_(**changes, b_P=b).on(sf), 0.0, branch="trailing")
            assert abs(s.M_P) <= adj["residual_max"][sf] + 1e-9
    assert tv["spread_95"]["hard"] == pytest.approx(2.831, abs=5e-3)     # docs/design_report.md
    assert adjustment.verdict(chair, ref, ("f1",), n=200)["candidates"][0]["parameters"] == ["b_P"]


# --- the occupant ---------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["thesis", "spring_castor"])
def test_occupant_sensitivities_against_finite_differences(name):
    chair = builtin(name).with_(b_P=0.33)
    for kind in ("mass", "a_G", "b_G"):
        d = occupant.derivatives(chair, kind, "hard")
        h = 1e-5
        hi, lo = (occupant._straight(occupant.changed(chair, kind, x), "hard", 0.33, "multibody") for x in (h, -h))
        assert d["b_P_zero"] == pytest.approx((hi[0] - lo[0]) / (2 * h), rel=1e-5, abs=1e-7), kind
        assert d["M_P"] == pytest.approx((hi[1] - lo[1]) / (2 * h), rel=1e-5, abs=1e-7), kind
    changes = occupant.sensitivity(chair, ("hard",))
    assert [c.name for c in changes] == [n for n, _, _ in occupant.CHANGES]
    forward = next(c for c in changes if c.name == "G 5 cm forward")
    if chair.load_mode == "shares":                         # the three-wheeler's castor takes 0.05/a_f more
        assert forward.shares["f1"] == pytest.approx(1 / 3 + 0.05 / 0.44, abs=1e-12)
        assert sum(forward.shares.values()) == pytest.approx(1.0, abs=1e-12)
    else:
        assert forward.shares == {}


# --- the files, the JSON and the other commands ------------------------------------------------------------
def test_a_chair_file_gets_the_whole_report_and_a_chair_file_of_the_design(chair_file, tmp_path, capsys):
    out = tmp_path / "opt"
    assert main(["optimise", "--chair", str(chair_file), "--out", str(out), "--json", "--pareto-points", "2",
                 "--stability-points", "3"]) == 0
    data = json.loads(capsys.readouterr().out)
    for key in ("verdict", "turning_effort", "stability", "tolerance_verdict", "occupant", "bounds", "active",
                "scenarios"):
        assert key in data, key
    for key in ("critical_speeds", "growth_rate", "e_folding_time", "speeds", "stable_from"):
        assert key in data["stability"], key
    for key in ("range_95", "upright_straight_moment", "adjustment"):
        assert key in data["tolerance_verdict"], key
    assert isinstance(data["occupant"], list) and {"name", "delta", "b_P_zero", "M_P"} <= set(data["occupant"][0])
    assert isinstance(data["bounds"], list) and {"name", "value", "reason"} <= set(data["bounds"][0])
    assert all(isinstance(s["grade"], float) and isinstance(s["cross_slope"], float) for s in data["scenarios"])
    assert any(s["cross_slope"] != 0 for s in data["scenarios"]) and any(s["grade"] > 0 for s in data["scenarios"])
    assert data["b_P_chosen"] == data["b_P"]
    for name in ("DESIGN.md", "optimum.toml", "design.toml", "drawings/castor_fr.svg", "drawings/castor_fr.pdf",
                 "figures/hands_off.png", "figures/stability_front.png", "figures/castor_views.png"):
        assert (out / name).stat().st_size > 1000, name
    report = (out / "DESIGN.md").read_text()
    for section in ("## Verdict", "## Hands-off stability", "## Floors that are not flat", "## Flutter",
                    "## Bounds and their reasons", "## Build sheet", "## Tolerance verdict", "## Who sits in the chair",
                    "## What the model leaves out", "## Active bounds", "## Geometry", "## Monte-Carlo check"):
        assert section in report, section
    text = (out / "optimum.toml").read_text()
    assert "r_turn =" not in text and "[[castor]]" in text
    chair = load_chair(out / "optimum.toml")
    assert chair.body.b_P == data["b_P"] and [c.modify for c in chair.castors] == [True, False]
    assert chair.component("fr").phi_x == data["design"]["fr.phi_x"]                # full precision
    for surface in ("hard", "carpet"):                   # steady --chair FILE reproduces the claimed M_P
        assert main(["steady", "--chair", str(out / "optimum.toml"), "--surface", surface, "--json"]) == 0
        point = json.loads(capsys.readouterr().out.splitlines()[0])
        claimed = next(s for s in data["scenarios"] if s["surface"] == surface and s["curvature"] == 0
                       and s["floor"] == "level" and s["P_f"] == pytest.approx(0.36))
        assert abs(point["M_P"] - claimed["M_P"]) <= 1e-9 and abs(point["M_P"]) <= 1e-8     # at kappa = 0


def test_the_default_main_jobs_report_and_verdict(main_job):
    data, out = main_job
    v = data["verdict"]
    for text in ("Hands-off", "critical speeds", "holds", "It costs turning effort", "upright castor needs",
                 "After assembly the fitter", "Who sits in the chair", "On a 2 % cross-slope", "Flutter",
                 "What the model leaves out"):
        assert text in v, text
    report = (out / "DESIGN.md").read_text()
    assert "### Trade-off: turning effort against hands-off stability" in report and "**chosen**" in report
    assert data["flutter"]["reference"]["onset"] == pytest.approx(2.47, abs=0.01)       # docs/stability.md
    assert data["flutter"]["design"]["c_delta_for_target"] > data["flutter"]["c_delta"]
    text = (out / "design.toml").read_text()
    assert "r_turn =" not in text


def test_what_the_model_leaves_out_follows_what_the_project_models(monkeypatch):
    from castor_casadi.steady import floors
    from castor_casadi.design.answer import leaves_out
    lines = leaves_out(builtin("thesis"))
    assert any("straight line only" in x for x in lines) and any("shares" in x for x in lines)
    monkeypatch.setattr(floors, "TURNS_ON_SLOPES", True, raising=False)
    assert not any("straight line only" in x for x in leaves_out(builtin("thesis")))
    assert not any("shares" in x for x in leaves_out(builtin("spring_castor")))
    from castor_casadi.design import report_answer                     # DESIGN.md's paragraph: names as written
    paragraph = report_answer.leaves_out({"leaves_out": lines})[2]
    assert paragraph[0].isupper() and "Table I" in paragraph and "Leeuwis et al." in paragraph


def test_cross_slope_band_in_the_objective():
    """--cross-slopes: the worst |M_P| over the band joins the objective relative to the reference chair's;
    in shares mode the cross-slope's moment does not depend on the castor (docs/slopes.md), so the term is 1."""
    res = design(cross_slopes=(-0.02, 0.02), **TODAY, **QUICK)
    assert res.success, res.message
    assert res.problem["objective_terms"]["cross_slopes"] == pytest.approx(1.0, abs=1e-6)
    worst = max(abs(r["M_P"]) for r in res.summary.answer["slopes"] if r["grade"] == 0)
    assert worst == pytest.approx(2.9327, abs=1e-4)           # 2 % either way, design and reference alike
    with pytest.raises(ParameterError, match="cross_slopes"):
        design(cross_slopes=(0.02, -0.02))


def test_simulate_prints_the_free_moment_at_the_push_position(tmp_path, capsys):
    assert main(["simulate", "--set", "phi_x=0.05", "--t-end", "0.5", "--out", str(tmp_path)]) == 0
    text = capsys.readouterr().out
    assert "M'_P =" in text and "M_P = " in text and "at the push position b_P = 0.283000 m" in text


def test_tolerances_option_and_names():
    from castor_casadi.design.registry import tolerances
    assert tolerances("0.5deg:1mm") == pytest.approx((math.radians(0.5), 1e-3))
    assert tolerances("0.01:0.002") == (0.01, 0.002)
    with pytest.raises(ParameterError, match="--tolerances"):
        tolerances("1:x")
    assert set(adjustment.tolerances(0.01, 0.002).values()) == {0.01, 0.002}


def test_modify_marks_in_chair_files(chair_file, tmp_path):
    from castor_casadi.chair import ChairError
    chair = load_chair(chair_file)
    assert [c.modify for c in chair.castors] == [True, None]
    path = tmp_path / "back.toml"
    chair.save_toml(path)
    assert load_chair(path) == chair
    bad = tmp_path / "bad.toml"
    bad.write_text(CHAIR_FILE.replace("modify = true", 'modify = "yes"'))
    with pytest.raises(ChairError, match=r"fr.modify = 'yes' is not allowed: true or false"):
        load_chair(bad)
    assert marked_castors(builtin("four_wheel")) == ("f1",) and marked_castors(builtin("thesis")) == ()
