"""The Table III studies (castor_casadi.studies, studies/*.py, `castor-casadi study`).

(a) sim 1 end to end on the coarse grid (through studies/sim1.py): the files, and their numbers against
    independent computations (solve_steady, the small-angle module, static, an own root solve);
(b) every script in studies/ runs with --coarse;
(c) the report's headline numbers come from the run: a changed design changes them.
"""
import json
import math
import runpy
import sys
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from castor_casadi import studies
from castor_casadi.cli import main as cli_main
from castor_casadi.bindings import castor_kinematics
from castor_casadi.parameters import P_NAMES, Parameters
from castor_casadi.steady.small_angle import small_angle_steady_state
from castor_casadi.static import preferred_orientation
from castor_casadi.steady.thesis import solve_steady

#: seconds of CPU or more: left out of the fast tier (docs/testing.md)
pytestmark = pytest.mark.heavy

ROOT = Path(__file__).resolve().parents[1]
SCRIPTS = sorted(p.stem for p in (ROOT / "studies").glob("*.py"))


def run_script(name, out, *extra):
    """Run studies/<name>.py as a script (runpy), --coarse, into ``out``."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("MPLBACKEND", "Agg")
        mp.setattr(sys, "argv", [f"{name}.py", "--coarse", "--out", str(out), *extra])
        with pytest.raises(SystemExit) as exc:
            runpy.run_path(str(ROOT / "studies" / f"{name}.py"), run_name="__main__")
    assert exc.value.code == 0


def read_csv(path):
    lines = Path(path).read_text().splitlines()
    comments = [l[2:] for l in lines if l.startswith("# ")]
    rows = [l for l in lines if not l.startswith("#")]
    header = rows[0].split(",")
    data = np.array([[float(x) for x in r.split(",")] for r in rows[1:]])
    return comments, header, {h.split(" [")[0]: data[:, i] for i, h in enumerate(header)}


def own_smallest_cant(base, swivel="multibody"):
    """Bisection on phi_x of min over the floors of b_P(kappa = 0) - b_r1 (independent of studies.py)."""
    def g(phi):
        return min(solve_steady(base.on(s).with_(phi_x=phi), 0.0, swivel=swivel).b_P
                   for s in ("hard", "carpet")) - base.b_r1
    lo, hi = 0.0, 0.2
    assert g(lo) < 0 < g(hi)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if g(mid) < 0 else (lo, mid)
    phi = 0.5 * (lo + hi)
    return phi, solve_steady(base.on("hard").with_(phi_x=phi), 0.0, swivel=swivel).b_P


@pytest.fixture(scope="module")
def sim1(tmp_path_factory):
    out = tmp_path_factory.mktemp("sim1")
    run_script("sim1", out)
    return out, json.loads((out / "headline.json").read_text()), (out / "REPORT.md").read_text()


def _numbers(tree, path=""):
    """(path, number) for every number in a headline tree (booleans and strings are compared as equal)."""
    if isinstance(tree, dict):
        for k in sorted(tree):
            yield from _numbers(tree[k], f"{path}/{k}")
    elif isinstance(tree, list):
        for i, x in enumerate(tree):
            yield from _numbers(x, f"{path}[{i}]")
    else:
        yield path, tree


def test_sim1_headline_numbers_equal_those_stored_before_the_model_was_assembled(sim1):
    """Issue 10's regression: the studies' headline numbers through the assembled components equal the
    single-castor model's (stored from commit 4336097) to 1e-12."""
    stored = json.loads((ROOT / "tests" / "data" / "thesis_sim1_coarse_headline.json").read_text())["headline"]
    now, before = ({k: v for k, v in _numbers(tree) if not k.startswith("/provenance")} for tree in (sim1[1], stored))
    assert set(now) == set(before)
    for key, old in before.items():
        new = now[key]
        if isinstance(old, float) and not isinstance(old, bool):
            assert abs(new - old) <= 1e-12 * max(1.0, abs(old)), (key, new, old)
        else:
            assert new == old, (key, new, old)


# --- (a) sim 1 end to end --------------------------------------------------------------------------
def test_sim1_writes_report_figures_and_csv(sim1):
    out, h, report = sim1
    for name in ("fig7_sim1_hard", "fig8_F_t", "fig9_sim1"):            # coarse: no supplements
        assert (out / "figures" / f"{name}.png").stat().st_size > 10_000, name
        assert not (out / "figures" / f"{name}.svg").exists()           # SVG only with --svg
        assert f"figures/{name}.png" in report
    assert h["coarse"] is True
    for method in ("exact", "eq23", "small_angle", "small_angle_A77"):
        for s in ("hard", "carpet"):
            comments, header, _ = read_csv(out / "csv" / "sim1" / f"{method}_{s}.csv")
            assert comments[0].startswith("written by castor_casadi") and comments[1].startswith("command: ")
            assert comments[2].startswith("study sim1 (thesis Table III): cant angle")
            assert any(c.startswith("method: ") for c in comments)
            assert "  L_ex = 0.05 m" in comments and "  v_wc = 0.8 m/s" in comments
            assert "  phi_x = 0.0 rad" not in comments                  # varied, so a column
            assert header[:2] == ["phi_x [rad]", "kappa [1/m]"]
            assert "F_t [N]" in header and "M_minus_P [N m]" in header and "b_P [m]" in header
    assert (out / "csv" / "sim1" / "fig7_points_hard.csv").exists()


@pytest.mark.parametrize("surface", ["hard", "carpet"])
def test_sim1_csv_straight_line_equals_solve_steady(sim1, surface):
    out = sim1[0]
    _, _, exact = read_csv(out / "csv" / "sim1" / f"exact_{surface}.csv")
    _, _, eq23 = read_csv(out / "csv" / "sim1" / f"eq23_{surface}.csv")
    _, _, sa = read_csv(out / "csv" / "sim1" / f"small_angle_{surface}.csv")
    rows = np.flatnonzero(exact["kappa"] == 0.0)
    assert rows.size == len(studies.TABLE_III["sim1"].lines_coarse)
    for i in rows:
        P = Parameters.table_ii(surface, phi_x=exact["phi_x"][i])
        s = solve_steady(P, 0.0)
        assert exact["F_t"][i] == pytest.approx(s.F_t, rel=1e-9, abs=1e-9)
        assert exact["F_P"][i] == pytest.approx(s.F_P, rel=1e-9)
        assert exact["M_minus_P"][i] == pytest.approx(s.M_minus_P, rel=1e-9, abs=1e-9)
        assert eq23["F_t"][i] == pytest.approx(solve_steady(P, 0.0, swivel="eq23").F_t, rel=1e-9, abs=1e-9)
        a = small_angle_steady_state(P, 0.0, delta=exact["delta"][i])
        assert sa["F_t"][i] == pytest.approx(float(a["F_t"]), rel=1e-9, abs=1e-9)
    # the terms of Eqs. 15 and 21 add up, the castor-inertia remainders vanish (massless castor)
    assert np.allclose(exact["F_P_inertial"] + exact["F_P_castor"] + exact["F_P_rear_rolling"], exact["F_P"])
    assert np.max(np.abs(exact["F_P_castor_inertia"])) < 1e-9
    assert np.max(np.abs(exact["M_castor_inertia_term"])) < 1e-9


def test_sim1_multibody_points_settled_by_the_protocol(sim1):
    out, h, _ = sim1
    for s in ("hard", "carpet"):
        _, _, p = read_csv(out / "csv" / "sim1" / f"fig7_points_{s}.csv")
        assert np.all(p["reached_steady"] == 1) and np.all(np.abs(p["delta_dot_multibody"]) < 0.01)
        # stopped at |delta_dot| < 0.01 rad/s: close to, not at, the exact steady state
        d = np.abs(p["F_P_exact"] - p["F_P_multibody"])
        assert d.max() < 0.1
        assert h["sim1"][s]["exact-settled"]["F_P"] == pytest.approx(d.max(), abs=1e-9)


def test_sim1_report_numbers_are_recomputed(sim1):
    out, h, report = sim1
    for s in ("hard", "carpet"):
        _, _, p = read_csv(out / "csv" / "sim1" / f"fig7_points_{s}.csv")
        for q, unit in (("M_minus_P", "N·m"), ("F_P", "N")):
            # against the settled simulation: delta of the simulation (Section V-C); against Eq. 23: the
            # exact root's delta, so that the row is the small-angle error alone
            for ref, sa in (("multibody", "small_angle"), ("eq23", "small_angle_root")):
                d = np.max(np.abs(p[f"{q}_{sa}"] - p[f"{q}_{ref}"]))
                got = h["sim1"][s][f"{sa}-{ref}:{q}"]["value"]
                assert got == pytest.approx(d, abs=1e-8)
                assert f"| {d:.3f} {unit} (" in report
    # the small-angle values at the multibody points use the simulation's delta (Section V-C)
    _, _, p = read_csv(out / "csv" / "sim1" / "fig7_points_hard.csv")
    P = Parameters.table_ii("hard", phi_x=p["phi_x"][0])
    a = small_angle_steady_state(P, p["kappa"][0], delta=p["delta_multibody"][0])
    assert p["M_minus_P_small_angle"][0] == pytest.approx(float(a["M_minus_P"]), rel=1e-9)
    # smallest cant for a straight push on both floors: own root solve; thesis about 0.05 rad, 0.61 m
    phi, bar = own_smallest_cant(Parameters.table_ii())
    c = h["cant"]["multibody"]
    assert c["phi_x"] == pytest.approx(phi, abs=1e-9) and c["b_P_hard"] == pytest.approx(bar, abs=1e-8)
    assert 0.045 < phi < 0.055 and 0.58 < bar < 0.66 and c["limiting"] == "carpet"
    assert f"φx = {phi:.4f} rad; bar length (hard-floor b_P) {bar:.3f} m" in report
    phi23, _ = own_smallest_cant(Parameters.table_ii(), "eq23")
    assert h["cant"]["eq23"]["phi_x"] == pytest.approx(phi23, abs=1e-9)
    # Appendix D
    P = Parameters.table_ii(phi_x=math.radians(6), L_ex=0.1, a_f1=0.5)
    dh = preferred_orientation(P).height_change
    assert h["appendix_d"]["height_change"] == pytest.approx(dh, rel=1e-12)
    assert f"{100 * dh:.3f} cm" in report and f"{math.degrees(math.atan(dh / 0.5)):.3f}°" in report
    # straight-line push force: Eq. 16 with P_f and P_r in their places (erratum 4)
    lo, hi = h["F_P_straight"]["min"], h["F_P_straight"]["max"]
    assert lo == pytest.approx(1000 * (0.02 / 3 + 0.005 * 2 / 3), rel=1e-9)
    assert hi == pytest.approx(1000 * (0.035 / 3 + 0.015 * 2 / 3), rel=1e-9)
    assert f"{lo:.2f} N to {hi:.2f} N" in report


def test_b_P_gaps_never_join_across_a_zero_of_F_P():
    x = np.linspace(-1, 1, 41)
    F = x - 0.3                                          # changes sign between two grid points
    b = 1.0 / F
    xg, yg = studies.b_P_with_gaps(x, b, F, limit=3.0)
    ok = np.isfinite(yg)
    assert np.all(np.abs(yg[ok]) <= 3.0)
    for i in range(len(yg) - 1):                         # every drawn segment keeps the sign of F_P
        if ok[i] and ok[i + 1]:
            assert np.sign(xg[i] - 0.3) == np.sign(xg[i + 1] - 0.3)


def test_sim3_design_keeps_the_contact_point_fixed():
    """Erratum 25: with L_ey = r_w tan(sigma) and L_df = L_df0 + r_w - L_ey sin(sigma) - r_w cos(sigma),
    r_C - r_D (exact kinematics) does not depend on sigma for an upright axis (any delta) or at delta = 0."""
    q, qd, p = ca.SX.sym("q", 6), ca.SX.sym("qd", 6), ca.SX.sym("p", len(P_NAMES))
    k = castor_kinematics(q, qd, {n: p[i] for i, n in enumerate(P_NAMES)})
    f = ca.Function("rCD", [q, p], [k.r_C - k.r_D, k.r_C - k.r_F])
    st = studies.TABLE_III["sim3"]
    for cant in (0.0, 0.1):
        for delta in (0.0, 0.4, -1.2):
            ref = None
            for sigma in st.lines:
                P = studies.design(st, Parameters.table_ii(), "hard", cant, sigma)
                assert P.L_ey == pytest.approx(P.r_w * math.tan(sigma)) and P.phi_x == cant
                r_CD, r_CF = (v.full().ravel() for v in f([0, 0, 0, 0, delta, 0], P.to_vector()))
                ref = r_CD if ref is None else ref
                # exact for an upright axis (any delta) and at delta = 0; else second order (erratum 25)
                exact = cant == 0.0 or delta == 0.0
                assert np.max(np.abs(r_CD - ref)) < (1e-14 if exact else 4e-4)
                if cant == 0.0 and delta == 0.0:          # C straight below F: no lateral offset
                    assert r_CF[1] == pytest.approx(0.0, abs=1e-14)


def test_table_iii_as_printed():
    t = studies.TABLE_III
    assert list(t) == [f"sim{i}" for i in range(1, 8)]
    assert [(s.x, s.x_range, s.line, s.line_range) for s in t.values()] == [
        ("kappa", (-1.0, 1.0), "phi_x", (-0.2, 0.2)), ("kappa", (-1.0, 1.0), "sigma", (-0.2, 0.2)),
        ("kappa", (-1.0, 1.0), "sigma", (-0.2, 0.2)), ("kappa", (-1.0, 1.0), "phi_y", (-0.2, 0.2)),
        ("kappa", (-1.0, 1.0), "v_wc", (-0.8, 0.8)), ("kappa", (-1.0, 1.0), "P_f", (0.0, 1.0)),
        ("P_f", (0.0, 0.1), "phi_x", (-0.2, 0.2))]
    assert all(s.cants == (0.0, 0.1) for n, s in t.items() if n in ("sim2", "sim3", "sim4", "sim5", "sim6"))
    assert t["sim3"].eq37_38 and t["sim1"].multibody


# --- (b) the scripts --------------------------------------------------------------------------------
@pytest.mark.parametrize("name", [n for n in SCRIPTS if n != "sim1"])   # sim1: the fixture above
def test_script_runs_coarse(name, tmp_path):
    extra = ("--workers", "2", "--svg") if name == "all" else ()
    run_script(name, tmp_path, *extra)
    report = (tmp_path / "REPORT.md").read_text()
    pngs = sorted(p.name for p in (tmp_path / "figures").glob("*.png"))
    assert pngs and all(f"figures/{p}" in report for p in pngs)
    assert all((tmp_path / "figures" / p.replace(".png", ".svg")).exists() == (name == "all") for p in pngs)
    assert (f"{pngs[0][:-4]}.svg)" in report) == (name == "all")
    want = {"sim2": ["fig8_F_t.png"], "sim4": ["fig10_sim4.png"], "sim5": ["fig11_sim5.png"],
            "sim6": ["fig12_sim6.png"], "sim7": ["figS_sim7.png"],
            "all": ["fig7_sim1_hard.png", "fig8_F_t.png", "fig9_sim1.png", "fig10_sim4.png", "fig11_sim5.png",
                    "fig12_sim6.png", "figS_sim7.png"]}.get(name, [])
    assert set(want) <= set(pngs)
    # study all: the free chair's stability section (castor_casadi.studies.stability_report; coarse: the documented
    # optimum), before the wall times
    stability = report.find("## Straight-running stability of the free chair")
    assert (stability >= 0) == (name == "all") and stability < report.find("## Wall times")
    doc = (ROOT / "studies" / f"{name}.py").read_text()
    for section in ("Objectives", "States", "Fixed parameters", "Free parameters"):
        assert section in doc


def test_cli_knows_the_study_command(capsys):
    with pytest.raises(SystemExit) as exc:
        cli_main(["study", "--help"])
    help_text = capsys.readouterr().out
    assert exc.value.code == 0 and "sim1" in help_text and "--coarse" in help_text
    with pytest.raises(SystemExit) as exc:
        cli_main(["study", "sim9"])
    assert exc.value.code == 2 and "invalid choice" in capsys.readouterr().err


# --- (c) the headline numbers come from the run ------------------------------------------------------
def test_headline_numbers_follow_the_design(tmp_path):
    a = studies.run_study("sim2", out=tmp_path / "a", coarse=True, figures=False)
    changed = Parameters.table_ii(P_f=0.4, a_f1=0.5)
    b = studies.run_study("sim2", out=tmp_path / "b", coarse=True, figures=False, base=changed)
    ra, rb = (p / "REPORT.md" for p in (tmp_path / "a", tmp_path / "b"))
    ca_, cb = a["headline"]["cant"]["multibody"], b["headline"]["cant"]["multibody"]
    phi, bar = own_smallest_cant(changed)
    assert cb["phi_x"] == pytest.approx(phi, abs=1e-9) and abs(cb["phi_x"] - ca_["phi_x"]) > 1e-3
    assert f"φx = {phi:.4f} rad" in rb.read_text() and f"φx = {phi:.4f} rad" not in ra.read_text()
    F = b["headline"]["F_P_straight"]
    assert F["min"] == pytest.approx(1000 * (0.4 * 0.02 + 0.6 * 0.005), rel=1e-9)   # Eq. 16, P_f = 0.4
    assert f"{F['min']:.2f} N to" in rb.read_text()
    assert not list((tmp_path / "b").glob("figures/*"))


# --- fidelity items (issue 9) ------------------------------------------------------------------------
def test_fig7_points_small_angle_deltas_are_named_and_used(sim1):
    """small_angle uses the settled simulation's delta, small_angle_root the exact root's; the header
    says which, and the two differ (the simulation stops at |delta_dot| < 0.01 rad/s, ~6e-4 rad off)."""
    out = sim1[0]
    for s in ("hard", "carpet"):
        comments, _, p = read_csv(out / "csv" / "sim1" / f"fig7_points_{s}.csv")
        assert any(c.startswith("small_angle: ") and "delta = delta_multibody" in c for c in comments)
        assert any(c.startswith("small_angle_root: ") and "delta = delta_exact" in c for c in comments)
        assert not any("small_angle: " in c and "delta from the exact solution" in c for c in comments)
        assert np.max(np.abs(p["delta_eq23"] - p["delta_exact"])) < 1e-12       # delta is kinematic
        for i in range(p["kappa"].size):
            P = Parameters.table_ii(s, phi_x=p["phi_x"][i])
            root = small_angle_steady_state(P, p["kappa"][i], delta=p["delta_exact"][i])
            settled = small_angle_steady_state(P, p["kappa"][i], delta=p["delta_multibody"][i])
            for q in ("F_t", "M_minus_P", "F_P"):
                assert p[f"{q}_small_angle_root"][i] == pytest.approx(float(root[q]), rel=1e-9, abs=1e-9)
                assert p[f"{q}_small_angle"][i] == pytest.approx(float(settled[q]), rel=1e-9, abs=1e-9)
        assert 1e-4 < np.max(np.abs(p["delta_multibody"] - p["delta_exact"])) < 2e-3
        assert np.max(np.abs(p["F_P_small_angle_root"] - p["F_P_small_angle"])) > 1e-3


def test_report_small_angle_minus_eq23_row_uses_the_exact_delta(sim1):
    out, h, report = sim1
    _, _, p = read_csv(out / "csv" / "sim1" / "fig7_points_hard.csv")
    root = np.max(np.abs(p["F_P_small_angle_root"] - p["F_P_eq23"]))
    settled = np.max(np.abs(p["F_P_small_angle"] - p["F_P_eq23"]))
    assert abs(root - settled) > 5e-3                     # the choice of delta shows in the third digit
    row = next(l for l in report.splitlines()
               if l.startswith("| sim 1: max abs(small-angle − Eq. 23 exact) of F_P, hard smooth floor"))
    assert f"| {root:.3f} N (" in row and "small-angle at the exact root's δ" in row
    assert f"{settled:.3f} N (" not in row
    assert f"{h['sim1']['hard']['exact-settled']['delta']:.1e} rad" in report


def test_report_says_eq37_holds_only_for_eq23_physics(sim1):
    """Sim 3's design (L_ey = r_w tan(sigma), Eq. 38), kappa = 0, phi_x = 0.1: Delta F_t = F_t(carpet) -
    F_t(hard) is 0 with Eq. 23 but about -1 N at every sigma with the multibody physics; computed, not
    typed into the report."""
    _, h, report = sim1
    e = h["eq37"]["0.1"]
    base = Parameters.table_ii()
    for k, sigma in enumerate(e["sigma"]):
        F = {sw: {s: solve_steady(base.on(s).with_(phi_x=0.1, **studies.sim3_design(base, sigma)), 0.0,
                                  swivel=sw).F_t for s in ("hard", "carpet")} for sw in ("multibody", "eq23")}
        assert e["multibody"][k] == pytest.approx(F["multibody"]["carpet"] - F["multibody"]["hard"], abs=1e-12)
        assert abs(F["eq23"]["carpet"] - F["eq23"]["hard"]) < 1e-9 and abs(e["eq23"][k]) < 1e-9
        assert 0.9 < -e["multibody"][k] < 1.05
    assert e["sigma"] == list(studies.ANGLES)
    assert max(abs(v) for v in h["eq37"]["0"]["multibody"]) < 1e-9       # upright axis: no couple
    assert "holds only for Eq. 23's physics" in report
    lo, hi = min(e["multibody"]), max(e["multibody"])
    assert f"ΔF_t stays between {lo:+.3f} and {hi:+.3f} N at every σ" in report
    assert f"multibody physics {lo:+.3f} to {hi:+.3f} N" in report


def test_report_and_study_sources_refer_to_no_path_outside_the_repository(sim1):
    """The report cites the repository's docs, never ../shared (its provenance line may name the user's
    own paths, which is not a reference)."""
    for bad in ("../", "shared/notes", "/work/shared"):
        assert bad not in sim1[2], bad
    for p in (ROOT / "castor_casadi" / "studies").glob("*.py"):
        for bad in ("../", "/work/", "shared/notes", "/home/", "/tmp/"):
            assert bad not in p.read_text(), (p.name, bad)
    assert "docs/physics.md" in sim1[2]


def test_conclusion_push_forces_are_eq16_with_P_f_030():
    """Erratum 28: 9.5 N and 21.01 N (Section VIII) are Eq. 16 (erratum 4) with P_f = 0.30, not 1/3."""
    from castor_casadi.steady.small_angle import push_force_straight
    F = {s: float(push_force_straight(Parameters.table_ii(s, P_f=0.30))) for s in ("hard", "carpet")}
    assert F["hard"] == pytest.approx(9.5, abs=1e-12) and F["carpet"] == pytest.approx(21.01, abs=0.011)
    F13 = {s: float(push_force_straight(Parameters.table_ii(s))) for s in ("hard", "carpet")}
    assert F13["hard"] == pytest.approx(10.0, abs=1e-12) and abs(F13["carpet"] - 21.01) > 0.6
    errata = (ROOT / "docs" / "errata.md").read_text()
    assert "| 28 | Section VIII" in errata and "P_f = 0.30" in errata


def test_eq21_centripetal_term_has_the_yaw_rate():
    """Erratum 29: the inertial term of M'_{-P} is -m_wc zeta_dot_z^2 r_turn a_G (zeta_dot_z = v kappa)."""
    P = Parameters.table_ii()
    for kappa in (0.5, -0.8):
        s = solve_steady(P, kappa)
        zeta_dot = P.v_wc * kappa
        assert s.M_minus_P_terms["inertial"] == pytest.approx(-P.m_wc * zeta_dot ** 2 / kappa * P.a_G, rel=1e-12)
        assert abs(s.M_minus_P_terms["inertial"]) > 1.0        # zeta_z^2 = 0 would drop it


def test_eq9_is_the_rolling_resistance_of_each_rear_wheel():
    """Erratum 31: each rear wheel carries P_r/2 m_wc g; in a straight line both together resist with
    P_r m_wc g f_rr, twice Eq. 9's value."""
    for s in ("hard", "carpet"):
        P = Parameters.table_ii(s)
        eq9 = P.m_wc * P.g * P.P_r / 2 * P.f_rr
        assert solve_steady(P, 0.0).F_P_terms["rear_rolling"] == pytest.approx(2 * eq9, rel=1e-12)


def test_errata_are_numbered_and_cover_the_independent_check():
    rows = [l for l in (ROOT / "docs" / "errata.md").read_text().splitlines() if l.startswith("| ") and
            l.split("|")[1].strip().isdigit()]
    assert [int(r.split("|")[1]) for r in rows] == list(range(1, len(rows) + 1)) and len(rows) >= 32
    where = {int(r.split("|")[1]): r.split("|")[2].strip() for r in rows}
    assert (where[29], where[30], where[31], where[32]) == ("Eq. 21", "Fig. 1b caption", "Eq. 9", "A.138")
