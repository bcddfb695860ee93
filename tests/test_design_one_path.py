"""One optimiser for every chair (issue 18): the registry the CLI derives from, per-castor blocks on a chair
with two modified castors, the occupant's load fraction, and the main job's report on a four-wheeled chair."""
import math

import numpy as np
import pytest

from castor_casadi.chair import Chair, builtin
from castor_casadi.cli import build_parser, main
from castor_casadi.design import registry
from castor_casadi.design.builder import design
from castor_casadi.design.chairs import castor_parameters, load_fraction, with_load
from castor_casadi.parameters import ParameterError


@pytest.fixture
def dummy(monkeypatch):
    """A registered dummy objective (the free_moment class under another name) and an option of its own."""
    monkeypatch.setattr(registry.REGISTRY, "rows", list(registry.REGISTRY.rows))
    registry.REGISTRY.register(registry.Objective("dummy", "a dummy objective for the test",
                                                  "castor_casadi.design.objectives.free_moment",
                                                  {"starts": 1, "regularisation": 0.0}))
    registry.REGISTRY.register(registry.Option("dummy_weight", "a dummy option", parse=float, objectives=("dummy",)))
    return "dummy"


def test_a_registered_objective_appears_in_the_command_line(dummy, tmp_path):
    """One row: the objective is a choice of --objective with its help, its option an option of the parser
    in the objective's group; the library refuses the option for any other objective, from the registry."""
    parser = build_parser("optimise")
    sub = next(a for a in parser._actions if a.dest == "command").choices["optimise"]
    objective = next(a for a in sub._actions if a.dest == "objective")
    assert dummy in objective.choices and "a dummy objective for the test" in objective.help
    assert set(registry.REGISTRY.objectives) <= set(objective.choices)
    group = next(g for g in sub._action_groups if g.title == "options of --objective dummy")
    assert [a.option_strings for a in group._group_actions] == [["--dummy-weight"]]
    args = parser.parse_args(["optimise", "--objective", "dummy", "--dummy-weight", "2", "--out", str(tmp_path)])
    assert args.dummy_weight == "2"
    with pytest.raises(ParameterError, match="--dummy-weight belongs to --objective dummy; --objective "
                                             "turning_effort does not take it"):
        design(dummy_weight=2.0)
    res = design(objective=dummy, free=("phi_x", "b_P"), dummy_weight=2.0)     # the objective's file solves
    assert res.success and res.objective == dummy and res.result.problem["objective_name"] == dummy


def test_every_objective_and_block_option_is_in_the_one_table():
    """The optimiser's objectives, and every option that adds a block, come from the registry; each block
    option names a module with from_plan (one file per block)."""
    import importlib
    assert list(registry.REGISTRY.objectives) == ["turning_effort", "free_moment", "shortest_bar"]
    blocks = [o for o in registry.REGISTRY.options.values() if o.block]
    assert [o.name for o in blocks] == ["zero_straight", "castor_stability", "stable_from", "cross_slopes",
                                        "turning_cap", "max_F_t", "max_F_P", "preferred_sector", "max_dz_D",
                                        "max_barrier", "wheel_clearance"]
    for o in blocks:
        assert callable(importlib.import_module(o.block).from_plan)
    for row in registry.REGISTRY.objectives.values():
        obj = row.load()
        for method in ("default_free", "push_mode", "prepare", "blocks", "problem", "finish", "title"):
            assert callable(getattr(obj, method))


def test_per_castor_blocks_on_a_chair_with_two_modified_castors():
    """four_wheel_both: the wheel clearance, height change and force limits of both modified castors, each
    row named with its castor and equal to that castor's own function (its castor view) to 1e-12."""
    import casadi as ca
    from castor_casadi.design import problem
    from castor_casadi.design.blocks.clearance import WheelClearance, wheel_clearance
    from castor_casadi.design.blocks.dz_D import HeightChange
    from castor_casadi.design.blocks.geometry import Geometry
    from castor_casadi.design.blocks.max_F_t import MaxFt
    from castor_casadi.design.blocks.push import Push
    from castor_casadi.design.blocks.steady_states import SteadyStates
    from castor_casadi.design.registry import IPOPT_STRAIGHT
    from castor_casadi.design.statics import static_profile
    chair = builtin("four_wheel_both").with_(**{"f2.L_df": 0.2, "f2.sigma": 0.05})
    entries = ("f1.L_df", "f2.L_df")
    blocks = [Geometry(chair.structure, entries), Push("fixed", 1), SteadyStates(chair.structure, 1),
              MaxFt(1, ("f1", "f2")), HeightChange(36, ("f1", "f2")), WheelClearance(36, ("f1", "f2"))]
    prob = problem.compile_problem(blocks, IPOPT_STRAIGHT)
    assert [n for n in prob.g_names if n.startswith("|F_t")] == ["|F_t(f1)[s0]| <= max_F_t", "|F_t(f2)[s0]| <= max_F_t"]
    assert "f2: z_top - z_D at delta = 0.000 rad >= wheel_clearance" in prob.g_names
    assert "f1: z_hi - z_lo <= max_dz_D" in prob.g_names and "f2: z_hi - z_lo <= max_dz_D" in prob.g_names
    g = ca.Function("g", [prob.x, prob.p], [prob.g])
    num = prob.numbers()
    num.par("p_base", chair.to_vector())
    x = np.zeros(len(prob.x_names))
    x[prob.xslice["design"]] = [chair.castors[0].L_df, chair.castors[1].L_df]      # the chair itself
    rows = np.asarray(g(x, num.p)).ravel()
    for c in ("f1", "f2"):
        mine = rows[prob.gslice[f"wheel_clearance_{c}"]]
        theirs = wheel_clearance(castor_parameters(chair, c), 36)["h"]
        assert np.max(np.abs(mine - theirs)) <= 1e-12
    assert castor_parameters(chair, "f2").sigma == 0.05 and castor_parameters(chair, "f1").sigma == 0.0
    z_f2 = static_profile(castor_parameters(chair, "f2"), 36)["z_D"]
    z_hi = rows[prob.gslice["dz_hi_f2"]]                  # z_hi - z_D(delta_j) at z_hi = 0
    assert np.max(np.abs(-z_hi - z_f2)) <= 1e-12


def test_the_load_fraction_sets_shares_or_the_centre_of_mass():
    """The occupant's load as one number P_f, the castors' share of the weight at rest: in shares mode the
    castors' shares scale to P_f together and the wheels' to 1 - P_f (the thesis chair: P_f itself); in springs
    mode G moves along b1 until the castors' rest loads carry P_f."""
    thesis = builtin("thesis")
    assert load_fraction(thesis) == thesis.castors[0].support.fraction == pytest.approx(1 / 3, abs=1e-15)
    assert with_load(thesis, 0.4) == thesis.with_(P_f=0.4)
    four = with_load(builtin("four_wheel"), 0.4)
    assert [c.support.fraction for c in four.components] == pytest.approx([0.2, 0.2, 0.3, 0.3], abs=1e-15)
    assert load_fraction(four) == pytest.approx(0.4, abs=1e-15)
    springs = builtin("spring_castor")
    moved = with_load(springs, 0.5)
    assert load_fraction(moved) == pytest.approx(0.5, abs=1e-9) and moved.a_G > springs.a_G
    assert moved.castors == springs.castors and moved.body.b_G == springs.body.b_G


@pytest.mark.heavy
def test_four_wheel_main_job_writes_the_report_and_a_chair_file(tmp_path, capsys):
    """`optimise --chair four_wheel --out DIR`: the same report code as the thesis chair's runs for the chair:
    DESIGN.md with its sections and figures (castor views of the modified castor, M_P curves, push lines,
    Pareto front, potential), the tolerances of f1's geometry, and DIR/optimum.toml a chair file of the design."""
    from castor_casadi import steady
    out = tmp_path / "opt"
    assert main(["optimise", "--chair", "four_wheel", "--starts", "1", "--pareto-points", "3", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert text.startswith("Design found: no free moment in a straight line on carpet and hard")
    report = (out / "DESIGN.md").read_text()
    for section in ("## Verdict", "## Scenarios (re-evaluated by the root solve)", "## Active bounds", "## Geometry",
                    "## Figures", "## Tolerances", "## Monte-Carlo check of the tolerances", "## The design as TOML",
                    "## Timings", "## References", "## Provenance"):
        assert section in report, section
    for name in ("castor_views", "moment_curves", "push_lines", "pareto_front", "potential"):
        assert (out / "figures" / f"{name}.png").stat().st_size > 5000, name
    assert "±0.5° of cant of castor f1 (f1.phi_x) changes M_P by up to" in report
    assert "f2.phi_x" not in report.split("## Tolerances")[1].split("## Monte-Carlo")[0]      # f2 is not designed
    chair = Chair.from_toml(out / "optimum.toml")
    assert chair.name == "four_wheel" and len(chair.castors) == 2
    assert Chair.from_toml(out / "design.toml") == chair
    for surface in ("hard", "carpet"):                 # the verdict's straight line, re-solved from the file
        assert abs(steady.solve(chair.on(surface), kappa=0.0, branch="trailing").M_P) <= 1e-8
    import dataclasses                                 # f2 unchanged, marked as not designed
    assert not math.isnan(chair.castors[0].phi_x) and chair.castors[0].modify is True
    assert chair.castors[1] == dataclasses.replace(builtin("four_wheel").castors[1], modify=False)


def test_chairs_the_optimiser_does_not_design_are_refused_with_the_reason(tmp_path, capsys):
    """A chair on an inclined floor and a castor with compliances (a slipping tyre) are refused by the
    library before any solve, in one line: the optimiser designs on the level floor with no-slip castors."""
    four = builtin("four_wheel")
    with pytest.raises(ParameterError, match="stands on an inclined floor .* designs on the level floor"):
        design(four.with_(grade=0.03))
    with pytest.raises(ParameterError, match=r"castor f1 has compliances .*Chair\.without_compliances"):
        design(four.with_(**{"f1.I_f3": 0.001, "f1.C_alpha": 2000.0}))
    assert main(["optimise", "--chair", "four_wheel", "--set", "f1.I_f3=0.001", "--set", "f1.C_alpha=2000",
                 "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "has compliances" in err[0] and not (tmp_path / "o").exists()
