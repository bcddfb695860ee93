"""The steady state of chairs whose castors slip or give (issue 20, item 3; castor_casadi.steady.compliant):
`steady.solve` / `steady.sweep` / `castor-casadi steady` report each castor's slip angle alpha and mount
slide y_D beside the rigid castors' outputs, on one path (the library routes the chair)."""
import contextlib
import io
import json
import math

import numpy as np
import pytest

from castor_casadi import stability as st
from castor_casadi import steady
from castor_casadi.chair import builtin
from castor_casadi.cli import main
from castor_casadi.stability.linear import linearisation

#: the thesis chair with realistic castor masses, solid tyres that slip and relax, a sprung stem mount
THESIS = st.with_realistic_tyres(st.with_castor_masses(builtin("thesis")))
#: the four-wheeled chair: f1 (slanted) on a sprung mount with a rigid tyre, f2 rigid
FOUR = builtin("four_wheel").with_(**{"f1.k_lat": 5e4, "f1.m_f": 0.5, "f1.m_w": 0.3, "f1.a_fc": 0.02})


def test_a_straight_line_is_the_rigid_castors_steady_state():
    """An upright castor in a straight line carries no lateral force: no slip, no slide, the rigid chair's
    swivel angle, F_P and M'_P (1e-12 relative)."""
    s, r = steady.solve(THESIS, 0.0, 0.8), steady.solve(THESIS.without_compliances(), 0.0, 0.8)
    (c,), (rc,) = s.castors, r.castors
    assert abs(c.F_t) <= 1e-9 and abs(c.alpha) <= 1e-12 and abs(c.y_D) <= 1e-12
    assert abs(c.delta - rc.delta) <= 1e-12 and abs(c.z_D - rc.z_D) <= 1e-12
    for k in ("F_P", "M_prime_P", "F_rear_lateral"):
        assert abs(getattr(s, k) - getattr(r, k)) <= 1e-12 * max(1.0, abs(getattr(r, k))), k
    assert s.residual <= 1e-12 and s.stable and c.eigenvalue < 0


def test_a_slanted_castor_on_a_sprung_mount_in_a_straight_line():
    """The four-wheeled chair's slanted f1 pushes sideways in a straight line: its rigid tyre keeps alpha = 0,
    its mount slides until the spring carries the castor's lateral load: the wheel rolls along b1, so t = b2
    and k_lat y_D = F_t (no centripetal force; 1e-9), and the rigid f2 is the rigid chair's (1e-12)."""
    s, r = steady.solve(FOUR, 0.0, 0.8), steady.solve(FOUR.without_compliances(), 0.0, 0.8)
    f1, f2 = s.castors
    assert f1.alpha == 0.0 and abs(f1.F_t) > 1.0
    assert abs(5e4 * f1.y_D - f1.F_t) <= 1e-9 * abs(f1.F_t)
    rf2 = r.castors[1]
    assert abs(f2.delta - rf2.delta) <= 1e-12 and f2.y_D == 0.0 and f2.eigenvalue == rf2.eigenvalue
    assert s.residual <= 1e-12


def test_in_a_turn_the_slip_angle_appears_and_the_point_is_steady():
    """In a turn the tyre carries F_t at alpha = -asin(F_t / C_alpha) (1e-12 relative), the point satisfies
    the compliant model's equations (its accelerations are uniform rotation's: |qdd| of the castor's own
    coordinates <= 1e-10 in SI units) and the mount carries the castor's lateral load (1 %)."""
    s = steady.solve(THESIS, 0.5, 0.8)
    (c,), castor = s.castors, THESIS.castors[0]
    assert abs(c.alpha) > 1e-6 and abs(c.y_D) > 1e-7
    assert abs(c.alpha + math.asin(c.F_t / castor.C_alpha)) <= 1e-12 * abs(c.alpha)
    assert s.residual <= 1e-12
    lin = linearisation(THESIS.structure, "constraint")
    op = lin.operating_point(THESIS, 0.8, 0.5)
    m = lin.model
    qdd = np.asarray(m["rhs"](op.q0, op.qd0, op.p)[0]).ravel()
    Lq = m.layouts["q"]
    own = [Lq.index(n) for n in ("delta", "y_D", "J_t", "z_D", "theta")]
    assert np.abs(qdd[own]).max() <= 1e-10
    rigid = steady.solve(THESIS.without_compliances(), 0.5, 0.8).castors[0]
    load = c.F_t * math.cos(c.delta) + rigid.F_l * math.sin(c.delta) - (castor.m_f + castor.m_w) * 0.8 ** 2 * 0.5
    assert abs(castor.k_lat * c.y_D - load) <= 1e-2 * abs(load)


def test_a_stiff_tyre_tends_to_the_rigid_castor():
    """C_alpha -> inf (sigma_r = 0, rigid mount): the slip angle and the differences from the rigid chair
    shrink as 1 / C_alpha (a hundred times stiffer: a hundred times smaller, 1 %)."""
    base = builtin("thesis").with_(**{"f1.m_f": 0.5, "f1.m_w": 0.3})
    rigid = steady.solve(base, 0.5, 0.8)
    diffs = []
    for C in (1e5, 1e7):
        s = steady.solve(base.with_(**{"f1.C_alpha": C}), 0.5, 0.8)
        diffs.append(np.array([s.castors[0].alpha, s.delta - rigid.delta, s.F_P - rigid.F_P,
                               s.M_prime_P - rigid.M_prime_P]))
        assert abs(s.F_t - rigid.F_t) <= 1e-3 * abs(rigid.F_t) * (1e5 / C)
    assert np.all(np.abs(diffs[0]) > 0)
    assert np.allclose(diffs[1] * 1e2, diffs[0], rtol=1e-2, atol=0)
    assert abs(diffs[1][1]) <= 1e-8


def test_mirror_symmetry_right_and_left_turns():
    """The thesis chair is symmetric about its centre line: a left turn is the right turn mirrored (delta,
    F_t, alpha, y_D, M'_P change sign; F_P, F_n do not; 1e-12 relative)."""
    right, left = steady.solve(THESIS, 0.5, 0.8), steady.solve(THESIS, -0.5, 0.8)
    (a,), (b,) = right.castors, left.castors
    for k in ("delta", "F_t", "alpha", "y_D"):
        x, y = getattr(a, k), getattr(b, k)
        assert abs(x + y) <= 1e-12 * abs(x) and x != 0, k
    assert abs(right.M_prime_P + left.M_prime_P) <= 1e-12 * abs(right.M_prime_P)
    assert abs(right.F_P - left.F_P) <= 1e-12 * right.F_P and abs(a.F_n - b.F_n) <= 1e-12 * a.F_n


def test_a_sweep_is_its_points():
    """`sweep` gives every column of `solve` point by point, alpha and y_D included, and its states."""
    kappa = np.array([-0.5, 0.0, 0.25])
    out = steady.sweep(FOUR, kappa=kappa, v_wc=0.8)
    for i, k in enumerate(kappa):
        s = steady.solve(FOUR, k, 0.8)
        assert out.state(i) == s
        for c in s.castors:
            for key in ("delta", "F_t", "alpha", "y_D", "eigenvalue"):
                assert out[f"{c.name}.{key}"][i] == getattr(c, key)
        assert out["F_P"][i] == s.F_P and out["flags"][i] == s.flags


def test_the_castors_eigenvalues_are_the_held_chairs():
    """A compliant castor's eigenvalue is the largest real part of its own modes in the chair held on its
    path (`castor-casadi stability --caregiver constraint`); its states do not couple with the other
    castor's there, so the blocks hold every eigenvalue (1e-9)."""
    s = steady.solve(FOUR, 0.25, 0.8)
    lin = linearisation(FOUR.structure, "constraint")
    lm, _ = lin.at(FOUR, 0.8, 0.25)
    whole = np.sort_complex(lm.eigenvalues)
    own = [i for i, n in enumerate(lm.states) if lin.labels[n].endswith(" f1")]
    block = np.linalg.eigvals(lm.A[np.ix_(own, own)])
    rest = [i for i in range(len(lm.states)) if i not in own]
    union = np.sort_complex(np.concatenate([block, np.linalg.eigvals(lm.A[np.ix_(rest, rest)])]))
    assert np.abs(union - whole).max() <= 1e-9 * np.abs(whole).max()
    assert s.castors[0].eigenvalue == block.real.max()


def test_what_the_compliant_route_does_not_solve_is_refused():
    with pytest.raises(ValueError, match=r"chair thesis: castors that slip or give .* multibody swivel row"):
        steady.solve(THESIS, 0.5, 0.8, swivel="eq23")
    with pytest.raises(ValueError, match=r"chair thesis: castors that slip or give .*term split"):
        steady.solve(THESIS, 0.5, 0.8, terms=True)


def cli(args):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        status = main(args)
    return status, out.getvalue(), err.getvalue()


SOFT = ["steady", "--chair", "four_wheel", "--set", "f1.k_lat=5e4", "--set", "f1.m_f=0.5", "--set", "f1.m_w=0.3",
        "--set", "f2.C_alpha=2000", "--set", "f2.m_f=0.5", "--set", "f2.m_w=0.3"]


@pytest.mark.heavy
def test_cli_text_json_and_csv_have_alpha_and_y_D(tmp_path):
    chair = builtin("four_wheel").with_(**{"f1.k_lat": 5e4, "f1.m_f": 0.5, "f1.m_w": 0.3, "f2.C_alpha": 2000,
                                           "f2.m_f": 0.5, "f2.m_w": 0.3})
    want = [steady.solve(chair, k, 0.8) for k in (0.0, 0.5)]
    status, text, err = cli(SOFT + ["--curvature", "0,0.5", "--json"])
    assert status == 0 and err == ""
    points = [json.loads(line) for line in text.splitlines()]
    for p, s in zip(points, want):
        assert [c["name"] for c in p["castors"]] == ["f1", "f2"]
        for c, w in zip(p["castors"], s.castors):
            assert list(c)[-2:] == ["alpha", "y_D"] and c["alpha"] == w.alpha and c["y_D"] == w.y_D
    assert points[1]["castors"][1]["alpha"] < 0 and points[1]["castors"][0]["y_D"] != 0
    status, text, _ = cli(SOFT + ["--r-turn", "2", "--json"])
    assert status == 0 and json.loads(text)["castors"][1]["alpha"] == want[1].castors[1].alpha
    path = tmp_path / "soft.csv"
    status, _, _ = cli(SOFT + ["--curvature", "0,0.5", "--csv", str(path)])
    lines = [line for line in path.read_text().splitlines() if not line.startswith("#")]
    head = lines[0].split(",")
    for c in ("f1", "f2"):
        assert f"{c}.alpha [rad]" in head and f"{c}.y_D [m]" in head
    row = dict(zip(head, map(float, lines[2].split(","))))
    assert row["f2.alpha [rad]"] == pytest.approx(want[1].castors[1].alpha, rel=1e-11)
    assert row["f1.y_D [m]"] == pytest.approx(want[1].castors[0].y_D, rel=1e-11)
    status, text, _ = cli(SOFT + ["--curvature", "0.5"])
    header, row = text.splitlines()[1:3]
    assert "f1.alpha" in header and "f2.y_D" in header and f"{want[0].castors[0].y_D:.4e}" not in row
    assert f"{want[1].castors[1].alpha:12.4e}" in row and "alpha rad, y_D m" in text


def test_cli_rigid_chairs_have_no_compliant_columns():
    status, text, _ = cli(["steady", "--chair", "four_wheel", "--json"])
    assert status == 0 and "alpha" not in json.loads(text)["castors"][0]


@pytest.mark.parametrize("extra, message", [
    (["--swivel", "eq23"], "castors that slip or give"),
    (["--set", "f2.C_alpha=-1"], "C_alpha"),
])
def test_cli_bad_input_is_one_line_with_exit_2(extra, message):
    status, text, err = cli(SOFT + extra)
    assert status == 2 and text == "" and len(err.strip().splitlines()) == 1 and message in err


def test_cli_tyres_give_the_realistic_tyres_of_the_stability():
    """`steady --tyres realistic|pneumatic`: the steady state of the chair with stability.tyres' tyres and
    mounts, on realistic castor masses where the chair's castors have none (a tyre that slips needs
    them), bit for bit the library's; --set of a compliance overrides the tyre's number; a right and a left
    turn mirror each other; the default is the chair's own (rigid) castors."""
    for choice, kind in (("realistic", "solid"), ("pneumatic", "pneumatic")):
        chair = st.with_realistic_tyres(st.with_castor_masses(builtin("thesis")), kind)
        status, text, err = cli(["steady", "--tyres", choice, "--curvature", "-0.5,0.5", "--json"])
        assert status == 0 and err == ""
        left, right = (json.loads(line) for line in text.splitlines())
        want = steady.solve(chair, 0.5, 0.8)
        (c,), (w,) = right["castors"], want.castors
        assert c["alpha"] == w.alpha and c["y_D"] == w.y_D and right["F_P"] == want.F_P and c["alpha"] < 0
        assert left["castors"][0]["alpha"] == pytest.approx(-c["alpha"], rel=1e-9, abs=1e-15)
        assert left["castors"][0]["y_D"] == pytest.approx(-c["y_D"], rel=1e-9, abs=1e-15)
    stiff = 100 * chair.castors[0].C_alpha
    status, text, _ = cli(["steady", "--tyres", "realistic", "--set", f"f1.C_alpha={stiff}", "--curvature", "0.5",
                           "--json"])
    soft = st.with_realistic_tyres(st.with_castor_masses(builtin("thesis"))).with_(**{"f1.C_alpha": stiff})
    assert status == 0 and json.loads(text)["castors"][0]["alpha"] == steady.solve(soft, 0.5, 0.8).castors[0].alpha
    status, text, _ = cli(["steady", "--curvature", "0.5", "--json"])
    assert status == 0 and "alpha" not in json.loads(text)["castors"][0]
    err = io.StringIO()
    with contextlib.redirect_stderr(err), pytest.raises(SystemExit) as refused:      # argparse's refusal
        main(["steady", "--tyres", "soft"])
    assert refused.value.code == 2 and len(err.getvalue().strip().splitlines()) == 1 and "--tyres" in err.getvalue()
