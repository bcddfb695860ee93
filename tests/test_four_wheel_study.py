"""`castor-casadi study four_wheel` (castor_casadi.studies.four_wheel*): the four-wheeled chair with one
modified castor.

(a) the zero-moment cants are roots (|M_P| <= 1e-9 N m) and equal an independent bisection on
    steady.solve, for M_P at b_P and M'_P, straight and in a turn, four-wheeled and thesis chairs;
(b) the load-sharing rule (the others keep their ratios, G follows), the springs-mode preload sweep
    (a root against a bisection, the load at the root) and the tyre study's r_c = 0 point, which is the
    flat disc's F_t bit for bit;
(c) the command end to end on the coarse grid: files, headers with units, headline numbers from the run,
    nothing written when the run fails.
"""
import contextlib
import dataclasses
import io
import json
from pathlib import Path

import numpy as np
import pytest

from castor_casadi import steady, studies
from castor_casadi.chair import builtin
from castor_casadi.cli import main as cli_main
from castor_casadi.steady.thesis import SteadyStateError
from castor_casadi.studies import four_wheel as fw

#: seconds of CPU or more: left out of the fast tier (docs/testing.md)
pytestmark = pytest.mark.heavy

ROOT = Path(__file__).resolve().parents[1]


def bisection(chair, name, kappa, b_P, lo=-0.5, hi=0.5):
    """The cant at which M_P (at b_P) vanishes, by bisection on steady.solve (independent of the
    study's vectorised false position)."""
    def M(phi):
        return steady.solve(chair.with_(**{name: phi, "b_P": b_P}), kappa=kappa, branch="trailing").M_P
    f_lo = M(lo)
    assert np.sign(f_lo) != np.sign(M(hi))
    for _ in range(55):
        mid = 0.5 * (lo + hi)
        f_mid = M(mid)
        lo, hi, f_lo = (mid, hi, f_mid) if np.sign(f_mid) == np.sign(f_lo) else (lo, mid, f_lo)
    return 0.5 * (lo + hi)


@pytest.fixture(scope="module")
def chair():
    return builtin("four_wheel")


@pytest.mark.parametrize("which,surface,kappa,moment", [
    ("four_wheel", "hard", 0.0, "M_P"), ("four_wheel", "carpet", 0.0, "M_P"),
    ("four_wheel", "hard", 0.5, "M_prime_P"), ("four_wheel", "carpet", -0.5, "M_P"),
    ("thesis", "hard", 0.0, "M_P"), ("thesis_same_load", "carpet", 0.5, "M_P")])
def test_zero_moment_cant_is_a_root_and_equals_a_bisection(chair, which, surface, kappa, moment):
    ch = fw.compared_chairs(chair)[which].on(surface)
    b_P = chair.body.b_P if moment == "M_P" else 0.0
    r = fw.zero_moment_cants(ch, kappa, {"b_P": b_P})
    phi = float(r["phi_x"][0])
    name = fw.phi_name(ch)
    check = steady.solve(ch.with_(**{name: phi, "b_P": b_P}), kappa=kappa, branch="trailing")
    assert abs(check.M_P) <= 1e-9 and abs(r["M_P"][0]) <= 1e-9
    assert check.M_P == pytest.approx(r["M_P"][0], abs=1e-12)
    assert phi == pytest.approx(bisection(ch, name, kappa, b_P), abs=1e-10)
    assert abs(phi) < 0.3 and r["stable"][0]


def test_zero_moment_cant_refuses_without_a_sign_change(chair):
    # a push far outside the chair (b_P = 20 m) needs more lateral force than any cant of the bracket gives
    with pytest.raises(SteadyStateError, match=r"no sign change for f1.phi_x in \[-1, 1\] rad.*b_P = 20"):
        fw.zero_moment_cants(chair, 0.0, {"b_P": 20.0})


def test_castor_share_rule_keeps_the_others_ratios_and_moves_G(chair):
    ch = fw.with_castor_share(chair, "f1", 0.1)
    shares = {c.name: c.support.fraction for c in ch.components}
    assert shares["f1"] == 0.1
    assert sum(shares.values()) == pytest.approx(1.0, abs=1e-15)
    assert shares["f2"] == pytest.approx(0.9 / 5, rel=1e-14)            # the built-in's 1 : 2 : 2
    assert shares["r1"] == shares["r2"] == pytest.approx(0.9 * 2 / 5, rel=1e-14)
    assert ch.a_G == pytest.approx(0.44 * (0.1 + 0.18), rel=1e-14)       # Eq. 8 generalised
    assert ch.b_G == pytest.approx(0.2 * 0.1 - 0.2 * 0.18, rel=1e-12)
    # the study's one vectorised root solve over the shares (varied together) = one chair per share
    grid = fw.shares_grid(True)
    r = fw.zero_moment_cants(chair.on("carpet"), vary=fw.share_columns(chair, "f1", grid))
    for i in (0, 3):
        one = fw.zero_moment_cants(fw.with_castor_share(chair, "f1", grid[i]).on("carpet"))
        assert r["phi_x"][i] == pytest.approx(one["phi_x"][0], abs=1e-12)
        assert r["f1.F_n"][i] == pytest.approx(grid[i] * 1000.0, rel=1e-12)
    P = fw.thesis_counterpart(chair, P_f=0.1)
    c = chair.component("f1")
    assert (P.P_f, P.phi_x, P.phi_y, P.sigma, P.a_f1, P.b_f1, P.b_P) == (0.1, c.phi_x, c.phi_y, c.sigma, 0.44,
                                                                          0.0, chair.body.b_P)


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    out = tmp_path_factory.mktemp("four_wheel") / "out"
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("MPLBACKEND", "Agg")
        buf = io.StringIO()
        with contextlib.redirect_stdout(buf):
            assert cli_main(["study", "four_wheel", "--coarse", "--workers", "0", "--out", str(out)]) == 0
    return out, json.loads((out / "headline.json").read_text()), (out / "REPORT.md").read_text(), buf.getvalue()


def test_cli_writes_report_figures_csv(run):
    out, h, report, stdout = run
    assert h["coarse"] is True and h["chair"] == "four_wheel"
    for name in ("fw1_moment", "fw2_shares", "fw3_tyre"):
        assert (out / "figures" / f"{name}.png").stat().st_size > 10_000
        assert f"figures/{name}.png" in report
    assert not [q for q in out.parent.iterdir() if q.name.startswith(f".{out.name}")]   # no staging left
    lines = (out / "csv" / "four_wheel" / "cants_four_wheel_hard.csv").read_text().splitlines()
    header = next(l for l in lines if not l.startswith("#")).split(",")
    assert header[:4] == ["kappa [1/m]", "b_P [m]", "f1.phi_x [rad]", "M_P [N m]"]
    assert "f1.F_t [N]" in header and "f2.F_n [N]" in header
    assert "#   f1.phi_x = 0.05 rad" not in lines and "#   f2.phi_x = 0.0 rad" in lines
    header = next(l for l in (out / "csv" / "four_wheel" / "shares_four_wheel_carpet.csv").read_text()
                  .splitlines() if not l.startswith("#")).split(",")
    assert header[:6] == ["f1.share [-]", "f2.share [-]", "r1.share [-]", "r2.share [-]", "a_G [m]", "b_G [m]"]
    assert "## Headline numbers" in report and "DOI 10.1371/journal.pone.0307759" in report
    assert "Delft University of Technology (TU Delft), 2022" in report
    assert "24 mm wide tyre" in stdout


def test_headline_numbers_are_the_runs(run, chair):
    out, h, report, _ = run
    for s in ("hard", "carpet"):
        c = h["cants"]["four_wheel"][s]["straight"]["M_P"]
        assert abs(c["residual_M_P"]) <= 1e-9
        assert c["phi_x"] == pytest.approx(bisection(chair.on(s), "f1.phi_x", 0.0, chair.body.b_P), abs=1e-10)
        assert f"{c['phi_x']:+.4f} rad" in report
        t = h["tyre"][s]
        flat = steady.solve(chair.on(s), kappa=0.0).castor("f1").F_t
        assert t["F_t_flat"] == flat                         # r_c = 0 is the flat disc, bit for bit
        wide = steady.solve(chair.on(s).with_(**{"f1.r_c": 0.012}), kappa=0.0).castor("f1").F_t
        assert t["F_t_wide"] == pytest.approx(wide, rel=1e-12)
        assert t["dF_t_pct"] == pytest.approx(100 * (wide - flat) / abs(flat), rel=1e-9)
        assert 0 < t["dF_t_pct"] < 2                         # a small, positive correction here
        assert f"{t['dF_t']:+.4f} N ({t['dF_t_pct']:+.2f} %)" in report
        sh = h["shares"]["four_wheel"][s]
        assert sh["share"][0] == 0.05 and sh["share"][-1] == 0.3
        assert np.all(np.diff(sh["phi_x"]) < 0)              # more load on the castor: less cant
    assert h["max_residual_M_P"] <= 1e-9
    # M'_P of a straight push at the centre line needs no cant (symmetric chair, upright castor: F_t = 0)
    assert abs(h["cants"]["four_wheel"]["hard"]["straight"]["M_prime_P"]["phi_x"]) < 1e-12
    # springs mode: spring_castor with f1's preload swept; the load at the root from the chair's equilibrium
    sp = builtin("spring_castor")
    for s in ("hard", "carpet"):
        e = h["springs"][s]
        assert e["max_residual_M_P"] <= 1e-9 and e["dz"][0] == 0.010 and e["dz"][-1] == 0.030
        assert np.all(np.diff(e["share"]) > 0) and np.all(np.diff(e["phi_x"]) < 0)   # preload: load up, cant down
        assert 0.1 < e["share"][0] < e["share"][-1] < 0.35
        assert f"{e['phi_x'][0]:.4f} → {e['phi_x'][-1]:.4f} rad" in report
    e = h["springs"]["hard"]
    i = 1
    phi = bisection(sp.with_(**{"f1.dz": e["dz"][i]}), "f1.phi_x", 0.0, sp.body.b_P)
    assert e["phi_x"][i] == pytest.approx(phi, abs=1e-9)
    state = steady.solve(sp.with_(**{"f1.dz": e["dz"][i], "f1.phi_x": e["phi_x"][i]}), kappa=0.0)
    assert abs(state.M_P) <= 1e-9
    assert e["share"][i] == pytest.approx(state.castor("f1").F_n / (sp.body.m_wc * sp.environment.g), rel=1e-9)


def test_springs_mode_is_solved_in_steady_state_now(monkeypatch):
    """castor_casadi.steady solves springs mode (the spring_castor chair's steady state; its loads sum to m_wc g
    up to the vertical components of the push and rolling forces along the pitched chair's b1, ~1e-5 of
    the weight), which the study's preload sweep uses."""
    monkeypatch.setenv("CASTOR_CASADI_BACKEND", "vm")        # a few points: no seconds of compiling
    sp = builtin("spring_castor")
    s = steady.solve(sp, kappa=0.0)
    assert s.residual <= 1e-10 and [c.name for c in s.castors] == ["f1", "f2", "f3"]
    weight = sp.body.m_wc * sp.environment.g
    assert abs(sum(w["F_n"] for w in s.wheels) - weight) <= 1e-4 * weight


def test_failed_run_writes_nothing(tmp_path, monkeypatch):
    from castor_casadi.studies import four_wheel_report
    def fail(*a, **k):
        raise RuntimeError("report failed")
    monkeypatch.setattr(four_wheel_report, "write_report", fail)
    out = tmp_path / "out"
    with pytest.raises(RuntimeError, match="report failed"):
        studies.run_study("four_wheel", out=out, coarse=True, workers=0, figures=False)
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_four_wheel_is_a_study_but_not_in_all():
    assert "four_wheel" in studies.STUDY_NAMES and "four_wheel" not in studies.TABLE_III
    assert studies.protocol.EXTRA_STUDIES == ("four_wheel",)
    assert "`all` runs Table III only" in (ROOT / "docs" / "studies.md").read_text()


@pytest.mark.parametrize("argv,message", [
    (["study", "sim1", "--chair", "four_wheel"], "--chair four_wheel: study sim1 is the thesis chair's (Table II); "
                                                 "allowed: --chair with study four_wheel only"),
    (["study", "four_wheel", "--chair", "spring_castor"], "study four_wheel: chair spring_castor is in load mode "
                                                          "'springs'; allowed: 'shares'"),
    (["study", "four_wheel", "--chair", "nosuch"], "chair = 'nosuch' is not a built-in chair")])
def test_bad_chair_is_refused_in_one_line_and_writes_nothing(tmp_path, capsys, argv, message):
    assert cli_main(argv + ["--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert list(tmp_path.iterdir()) == []


def test_other_chairs_are_described_from_their_data():
    text = fw.describe(builtin("four_wheel_both"))
    assert ("f1 at (0.44, +0.2) m (φx = 0.05, φy = 0.1, σ = 0 rad, share 0.1667), f2 at (0.44, -0.2) m "
            "(φx = 0.05, φy = 0.1, σ = 0 rad, share 0.1667)") in text
    th = builtin("thesis")
    renamed = dataclasses.replace(th, castors=(dataclasses.replace(th.castors[0], name="m1"),))
    with pytest.raises(ValueError, match=r"chair thesis has no castor 'f1' \(castors: m1\)"):
        fw.check_chair(renamed)
    assert fw.check_chair(th) is th                      # the thesis-shaped chair itself is allowed
