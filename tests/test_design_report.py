"""The design report: DesignSummary, tolerances (exact derivatives, Monte Carlo), figures and DESIGN.md."""

import math
import re

import numpy as np
import pytest

from castor_casadi.design import figures, report, tolerance
from castor_casadi.design.summary import (REFERENCE_CHANGES, replace, summary_from_parameters,
                                          turning_effort)
from castor_casadi.parameters import Parameters
from castor_casadi.steady.thesis import solve_steady


@pytest.fixture(scope="module")
def summary():
    """A castor with cant and lateral trail, pushed where its straight-line M_P is zero on hard floor."""
    return summary_from_parameters(Parameters.table_ii(phi_x=0.05, L_ey=0.05))


def test_summary_push_position_and_reference(summary):
    straight = solve_steady(summary.params, 0.0)
    assert abs(straight.M_P) <= 1e-9
    assert summary.b_P == summary.params.b_P == pytest.approx(straight.b_P, abs=1e-12)
    assert {k: getattr(summary.reference, k) for k in REFERENCE_CHANGES} == REFERENCE_CHANGES
    t = summary.thesis
    assert (t.phi_x, t.phi_y, t.sigma, t.L_ex, t.L_ey, t.L_df) == (0.05, 0.1, 0.0, 0.05, 0.0, 0.175)
    assert abs(solve_steady(t, 0.0).M_P) <= 1e-9 and t.b_P > summary.params.b_r1    # its own push position
    assert summary.reference.L_ex == summary.params.L_ex and summary.reference.L_df == summary.params.L_df


def test_summary_scenarios_and_effort_are_root_solves(summary):
    for sc in summary.scenarios:
        s = solve_steady(summary.scenario_params(sc), sc["curvature"])
        assert sc["M_P"] == pytest.approx(s.M_P, abs=1e-9) and sc["F_P"] == pytest.approx(s.F_P, abs=1e-9)
    assert summary.turning_effort["hard"] == pytest.approx(
        turning_effort(summary.params, summary.reference, "hard"), rel=1e-12)
    assert turning_effort(summary.reference, summary.reference, "carpet") == 1.0
    assert sum(p["chosen"] for p in summary.pareto) == 1 and len(summary.pareto) >= 10


def test_summary_refuses_inconsistent_push_position(summary):
    with pytest.raises(ValueError, match="must carry the chosen push position"):
        replace(summary, b_P=summary.b_P + 0.01)
    with pytest.raises(ValueError, match="exactly 1"):
        replace(summary, pareto=[dict(p, chosen=True) for p in summary.pareto])


# --- tolerances --------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def sens(summary):
    return tolerance.sensitivities(summary)


def _fd(params, kappa, name, h=1e-3):
    """Central finite difference (five-point stencil, error O(h^4)) of solve_steady's M_P with respect to
    one parameter."""
    x = getattr(params, name)
    f = {k: solve_steady(params.with_(**{name: x + k * h}), kappa).M_P for k in (-2, -1, 1, 2)}
    return (f[-2] - 8 * f[-1] + 8 * f[1] - f[2]) / (12 * h)


@pytest.mark.parametrize("index", [0, 1, 5, 7])        # straight hard, left turn hard, right turn carpet, P_f 0.45
def test_sensitivities_match_central_differences(summary, sens, index):
    sc = summary.scenarios[index]
    params = summary.scenario_params(sc)
    for name, exact in sens[index]["dM_P"].items():
        fd = _fd(params, sc["curvature"], name)
        assert exact == pytest.approx(fd, rel=1e-6, abs=1e-9), name
    assert sens[index]["dM_P"]["b_P"] == pytest.approx(sc["F_P"], rel=1e-12)     # M_P = M'_P + b_P F_P


def test_tolerance_table_is_sensitivity_times_tolerance(summary, sens):
    table = tolerance.tolerance_table(summary, sens)
    assert [r["name"] for r in table] == list(tolerance.TOLERANCES)
    for row in table:
        assert row["dM_P"] == [abs(s["dM_P"][row["name"]]) * row["tolerance"] for s in sens]
        assert row["worst"] == max(row["dM_P"]) and f"±{row['worst']:.3g} N m" in row["sentence"]
        assert row["needed"] / row["tolerance"] * row["worst"] == pytest.approx(tolerance.TARGET_DM_P, rel=1e-12)
    assert table[0]["tolerance"] == pytest.approx(math.radians(0.5), rel=1e-15)
    assert table[3]["tolerance"] == 1e-3 and table[3]["tolerance_text"] == "±1 mm"


@pytest.mark.parametrize("distribution", tolerance.DISTRIBUTIONS)
def test_monte_carlo_agrees_with_linear_estimate(summary, sens, distribution):
    mc = tolerance.monte_carlo(summary, n=10_000, seed=7, distribution=distribution, sens=sens)
    assert mc["n"] == 10_000 and len(mc["scenarios"]) == len(summary.scenarios)
    assert mc["holds"] and mc["max_rel_error"] <= tolerance.AGREEMENT
    for row in mc["scenarios"]:
        assert row["std_mc"] > 0 and abs(row["std_mc"] / row["std_linear"] - 1) <= 0.1
    again = tolerance.monte_carlo(summary, n=10_000, seed=7, distribution=distribution, sens=sens)
    assert again["scenarios"] == mc["scenarios"]                          # seeded


def test_monte_carlo_refuses_bad_input(summary, sens):
    with pytest.raises(ValueError, match="distribution = 'triangular'"):
        tolerance.monte_carlo(summary, distribution="triangular", sens=sens)
    with pytest.raises(ValueError, match="n = 5"):
        tolerance.monte_carlo(summary, n=5, sens=sens)


def test_sweep_vary_equals_a_list_of_parameters():
    from castor_casadi.parameters import ParameterError
    from castor_casadi.steady.thesis import sweep
    p = Parameters.table_ii(phi_x=0.05, L_ey=0.05, b_P=0.5)
    phi_y, b_P = [0.0, 0.01, -0.02], [0.5, 0.6, 0.7]
    fast = sweep(p, kappa=0.3, vary={"phi_y": phi_y, "b_P": b_P})
    slow = sweep([p.with_(phi_y=a, b_P=b) for a, b in zip(phi_y, b_P)], kappa=0.3)
    for key in ("M_P", "F_P", "delta", "flags"):
        assert list(fast[key]) == list(slow[key])
    with pytest.raises(ParameterError, match=r"phi_x = 2.0 rad is outside the allowed range"):
        sweep(p, vary={"phi_x": [0.0, 2.0]})
    with pytest.raises(ParameterError, match="unknown parameter 'phi_q'"):
        sweep(p, vary={"phi_q": [0.0]})
    with pytest.raises(ValueError, match="give curvatures as kappa="):
        sweep(p, vary={"kappa": [0.0]})


# --- DESIGN.md and its figures -----------------------------------------------------------------------


@pytest.fixture(scope="module")
def written(summary, tmp_path_factory):
    out = tmp_path_factory.mktemp("design") / "out"
    paths = report.write_design_report(summary, out, n_mc=10_000, seed=3)
    return out, paths, (out / "DESIGN.md").read_text()


def _rows(text, header_start):
    """The rows (lists of cells) of the Markdown table whose header starts with ``header_start``."""
    lines = text.splitlines()
    i = next(k for k, line in enumerate(lines) if line.startswith(header_start))
    rows = []
    for line in lines[i + 2:]:
        if not line.startswith("|"):
            break
        rows.append([c.strip() for c in line.strip("|").split("|")])
    return rows


def test_design_md_has_every_figure_the_verdict_and_the_citation(summary, written):
    out, paths, text = written
    assert paths[0] == out / "DESIGN.md" and all(p.is_file() for p in paths)
    for stem in figures.FIGURES:
        png = out / "figures" / f"{stem}.png"
        data = png.read_bytes()
        assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 10_000, stem
        assert b"Software" in data[:4096] and b"castor_casadi" in data[:4096]           # provenance chunk
        assert f"](figures/{stem}.png)" in text
    assert "## Verdict\n\n" + summary.verdict in text
    assert "DOI [10.1371/journal.pone.0307759]" in text and "Delft University of Technology (TU Delft), 2022" in text
    assert "## Provenance" in text and "model sha256" in text
    assert not re.search(r"\b(nan|inf)\b", text, re.IGNORECASE)
    assert Parameters.from_toml(out / "design.toml") == summary.params


def test_design_md_scenario_numbers_are_root_solves(summary, written):
    rows = _rows(written[2], "| surface | 1/r_turn")
    assert len(rows) == len(summary.scenarios)
    for row, sc in zip(rows, summary.scenarios):
        s = solve_steady(summary.scenario_params(sc), float(row[1]))
        assert row[0] == sc["surface"] and abs(float(row[2]) - sc["P_f"]) <= 1e-12
        assert abs(float(row[4]) - s.M_P) <= 1e-8 and abs(float(row[5]) - s.F_P) <= 1e-8
        assert abs(float(row[6]) - s.b_P) <= 1e-8
    effort = _rows(written[2], "| floor | turning effort")
    for floor, value in effort:
        assert abs(float(value) - turning_effort(summary.params, summary.reference, floor)) <= 1e-8


def test_design_md_tolerance_table_is_sensitivity_times_tolerance(summary, sens, written):
    rows = _rows(written[2], "| parameter | tolerance")
    assert len(rows) == len(tolerance.TOLERANCES)
    for row, (name, tol) in zip(rows, tolerance.TOLERANCES.items()):
        assert row[0].endswith(f"({name})") and row[1] == tolerance.TOLERANCE_TEXT[name]
        for cell, s in zip(row[2:-2], sens):
            assert float(cell) == pytest.approx(abs(s["dM_P"][name]) * tol, rel=1e-5)
    assert "±0.5° of cant (phi_x) changes M_P by up to ±" in written[2]
    assert "±1 mm of lateral trail (L_ey) changes M_P by up to ±" in written[2]


def test_design_md_monte_carlo_holds(written):
    text = written[2]
    assert "10000 samples (seed 3)" in text and "**it holds**" in text
    for row in _rows(text, "| scenario | std linear"):
        assert abs(float(row[2]) / float(row[1]) - 1) <= 0.1 and float(row[-1]) <= 10


def test_report_refuses_numbers_the_root_solve_does_not_confirm(summary, tmp_path):
    bad = [dict(s, M_P=s["M_P"] + 1e-6) if i == 2 else s for i, s in enumerate(summary.scenarios)]
    with pytest.raises(report.ReportError, match=r"differ from the root solve by up to 1\.0+e-06 > 1e-08"):
        report.write_design_report(replace(summary, scenarios=bad), tmp_path / "out")
    with pytest.raises(report.ReportError, match="turning_effort key 'robust'"):
        report.write_design_report(replace(summary, turning_effort={"robust": 1.0}), tmp_path / "out")
    with pytest.raises(report.ReportError, match="differ from the root solve"):     # the swivel model is used
        report.reevaluate(replace(summary, swivel="eq23"))
    assert not (tmp_path / "out").exists()                      # nothing written


def test_drawing_points_come_from_the_kinematics(summary):
    g = figures.castor_geometry(summary.params)
    p = summary.params
    assert g["C"][2] == pytest.approx(0.0, abs=1e-12)                          # contact on the floor
    assert np.linalg.norm(g["F"] - g["D"]) == pytest.approx(p.L_df, rel=1e-12)
    assert np.linalg.norm(g["C"] - g["A"]) == pytest.approx(p.r_w, rel=1e-12)
    assert np.allclose(np.linalg.norm(g["rim"] - g["A"][:, None], axis=0), p.r_w, rtol=1e-12)
    assert np.degrees(np.arcsin(-g["d3"][1])) == pytest.approx(np.degrees(p.phi_x), rel=1e-12)   # cant
    assert g["G_axis"][2] == pytest.approx(0.0, abs=1e-12)
    assert g["delta"] == pytest.approx(solve_steady(p, 0.0).delta, abs=1e-15)
    # an upright castor with no lateral trail: the trail is L_ex, the lateral trail zero
    assert g["height_D"] == pytest.approx(-solve_steady(p, 0.0).z_D, rel=1e-12)
    assert g["wheel_top_above_D"] == pytest.approx(2 * p.r_w - g["height_D"], abs=1e-3)   # wheel tilted 0.05 rad
    r = figures.castor_geometry(summary.reference)
    assert r["mechanical_trail"] == pytest.approx(p.L_ex, rel=1e-12) and abs(r["lateral_trail"]) <= 1e-12


def test_figures_edge_cases(summary, tmp_path):
    fig = figures.pareto_front(replace(summary, pareto=[]))
    assert [t.get_text() for t in fig.axes[0].texts] == ["no trade-off front was computed"]
    with pytest.raises(ValueError, match="fmt = 'jpg'; allowed: png, svg, pdf"):
        figures.write_figures(summary, tmp_path, fmt="jpg")


def test_report_is_written_whole_or_not_at_all(summary, tmp_path, monkeypatch):
    def fail(*args, **kwargs):
        (args[1]).mkdir(parents=True)
        (args[1] / "castor_views.png").write_bytes(b"partial")
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(figures, "write_figures", fail)
    with pytest.raises(OSError, match="No space left"):
        report.write_design_report(summary, tmp_path / "out", n_mc=100)
    assert not (tmp_path / "out").exists() and list(tmp_path.iterdir()) == []


@pytest.mark.heavy                                  # a spawned worker process draws every figure again
def test_figures_drawn_by_a_worker_process_are_the_same_files(summary, written, tmp_path):
    """Issue 23 item 4: with a figure worker (castor_casadi.design.figure_workers) the report's files are those
    drawn in this process, byte for byte, and DESIGN.md differs only in its timings."""
    from castor_casadi.design.figure_workers import Workers
    out = tmp_path / "out"
    with Workers(1) as workers:
        assert workers.pool is not None
        paths = report.write_design_report(summary, out, n_mc=10_000, seed=3, workers=workers)
    ref_out, ref_paths, ref_text = written
    assert [p.relative_to(out) for p in paths] == [p.relative_to(ref_out) for p in ref_paths]
    for p, q in zip(paths[1:], ref_paths[1:]):
        assert p.read_bytes() == q.read_bytes(), p.name
    text = paths[0].read_text()
    cut = lambda t: (t.split("## Timings")[0], t.split("## References")[1])     # noqa: E731
    assert cut(text) == cut(ref_text) and "drawn by worker processes meanwhile" in text
