"""The Whipple bicycle benchmark (J. P. Meijaard, J. M. Papadopoulos, A. Ruina, A. L. Schwab, Proc. R. Soc.
A 463:1955-1982, 2007): the published values in tests/data/whipple_benchmark.json and their consistency."""
import json
from pathlib import Path

import numpy as np
import pytest

from castor_casadi.stability.linearise import crossings

DATA = Path(__file__).parent / "data" / "whipple_benchmark.json"


@pytest.fixture(scope="module")
def published():
    return json.loads(DATA.read_text())


def _complex(pairs):
    return np.array([re + 1j * im for re, im in pairs])


def _sorted(lam):
    lam = np.asarray(lam)
    return lam[np.lexsort((lam.imag, lam.real))]


def _printed_eigenvalues(published, v):
    """Eigenvalues of the printed canonical matrices at speed v (g = 9.81)."""
    M, C1, K0, K2 = (np.array(published[k]) for k in ("M", "C1", "K0", "K2"))
    A = np.zeros((4, 4))
    A[:2, 2:] = np.eye(2)
    A[2:, :2] = -np.linalg.solve(M, published["parameters"]["g"] * K0 + v ** 2 * K2)
    A[2:, 2:] = -np.linalg.solve(M, v * C1)
    return np.linalg.eigvals(A)


def test_published_values_are_consistent(published):
    """The transcription: Table 2's eigenvalues and speeds follow from the printed M, C1, K0, K2 (both
    printed to 14 decimals: agreement to 1e-12)."""
    table = published["eigenvalues"]
    for v, values in zip(table["speeds"], table["values"]):
        assert np.abs(_sorted(_printed_eigenvalues(published, v)) - _sorted(_complex(values))).max() <= 1e-12
    found = crossings(lambda v: _printed_eigenvalues(published, v), np.linspace(0.0, 10.0, 21))
    assert [c.oscillatory for c in found] == [True, False]
    assert abs(found[0].speed - published["speeds"]["weave_speed"]) <= 1e-12
    assert abs(found[1].speed - published["speeds"]["capsize_speed"]) <= 1e-12


# --- the bicycle assembled from the shared components (castor_casadi.vehicles.bicycle) -----------------

from castor_casadi.vehicles import bicycle as bike          # noqa: E402

MATRICES = ("M", "C1", "K0", "K2")


@pytest.fixture(scope="module", params=["tmt", "lagrange"])
def canonical(request):
    return bike.canonical(method=request.param)


def test_parameters_are_table_1(published):
    """The package's parameter values are the paper's Table 1 (lam = pi/10, the rest as printed)."""
    table = dict(published["parameters"], lam=np.pi / 10)
    assert set(table) == set(bike.P.names) == set(bike.BENCHMARK)
    assert all(bike.BENCHMARK[k] == table[k] for k in table)


def test_canonical_matrices_equal_published(canonical, published):
    """M, C1, K0, K2 from linearising the assembled constrained equations about upright straight
    running, both derivations, equal the published values to 1e-10 (the entries printed as 0 too)."""
    for name in MATRICES:
        assert np.abs(getattr(canonical, name) - np.array(published[name])).max() <= 1e-10, name
    assert canonical.g == published["parameters"]["g"]
    assert canonical.structure <= 1e-12          # C(v) = v C1 and K(v) = g K0 + v^2 K2 hold at v = 5


def test_lagrange_equals_tmt():
    a, b = bike.canonical(method="tmt"), bike.canonical(method="lagrange")
    for name in MATRICES:
        assert np.abs(getattr(a, name) - getattr(b, name)).max() <= 1e-12, name


def test_weave_and_capsize_speeds(canonical, published):
    """Root solves on the largest real part (bracketed on a grid over 0..10 m/s) give the published
    speeds to 1e-8 m/s; the bicycle is self-stable between them and only there."""
    s = bike.stability(canonical, np.linspace(0.0, 10.0, 41))
    assert abs(s.weave_speed - published["speeds"]["weave_speed"]) <= 1e-8
    assert abs(s.capsize_speed - published["speeds"]["capsize_speed"]) <= 1e-8
    stable = s.eigenvalues.real.max(axis=1) < 0
    assert np.array_equal(stable, (s.speeds > s.weave_speed) & (s.speeds < s.capsize_speed))
    at_weave = canonical.eigenvalues(s.weave_speed)
    assert abs(np.abs(at_weave.imag).max() - published["speeds"]["weave_frequency_at_weave_speed"]) <= 1e-10
    assert np.abs(canonical.eigenvalues(s.capsize_speed)).min() <= 1e-10


def test_eigenvalues_at_table_2_speeds(canonical, published):
    """Table 2: the eigenvalues at v = 0, 1, ..., 10 m/s to 1e-10, and where the capsize and weave
    roots merge (v_d) their mean (the well-conditioned part of a double root)."""
    table = published["eigenvalues"]
    for v, values in zip(table["speeds"], table["values"]):
        assert np.abs(canonical.eigenvalues(v) - _sorted(_complex(values))).max() <= 1e-10, v
    merged = canonical.eigenvalues(published["speeds"]["v_d"])[2:]
    assert abs(merged.real.mean() - published["speeds"]["eigenvalue_at_v_d"]) <= 1e-10


@pytest.mark.parametrize("v", [0.0, 3.0, 5.0, 8.0])
def test_full_linearisation_has_the_benchmark_eigenvalues(v, published):
    """The first-order linearisation of the whole constrained bicycle (minimal state psi, phi, delta,
    phi_dot, delta_dot, theta_R_dot) has the four benchmark eigenvalues plus two zeros (heading and speed),
    with no canonical form in between; position and wheel angles are ignorable."""
    p = bike.parameter_vector()
    lm = bike.linearisation().at(*bike.operating_point(v, p), p)
    assert lm.states == ("psi", "phi", "delta", "phi_dot", "delta_dot", "theta_R_dot")
    assert lm.ignorable == ("x_R", "y_R", "theta_R", "theta_F")
    assert lm.invariance <= 1e-12
    lam = lm.eigenvalues
    zeros = np.argsort(np.abs(lam))[:2]
    assert np.abs(lam[zeros]).max() <= 1e-12
    rest = _sorted(np.delete(lam, zeros))
    expected = _sorted(_printed_eigenvalues(published, v))
    assert np.abs(rest - expected).max() <= 1e-10


def test_bicycle_command_json(tmp_path, capsys, published):
    from castor_casadi.cli import main
    assert main(["bicycle", "--speeds", "0:10:11", "--json", "--out", str(tmp_path)]) == 0
    d = json.loads(capsys.readouterr().out)
    assert list(d)[:8] == ["speeds", "eigenvalues", "weave_speed", "capsize_speed", "M", "C1", "K0", "K2"]
    assert d["speeds"] == [float(v) for v in range(11)]
    for v, row, values in zip(d["speeds"], d["eigenvalues"], published["eigenvalues"]["values"]):
        assert all(len(pair) == 2 for pair in row)
        assert np.abs(_complex(row) - _sorted(_complex(values))).max() <= 1e-10, v
    assert abs(d["weave_speed"] - published["speeds"]["weave_speed"]) <= 1e-8
    assert abs(d["capsize_speed"] - published["speeds"]["capsize_speed"]) <= 1e-8
    for name in MATRICES:
        assert np.abs(np.array(d[name]) - np.array(published[name])).max() <= 1e-10
    rows = [r for r in (tmp_path / "bicycle.csv").read_text().splitlines() if not r.startswith("#")]
    assert rows[0].split(",")[:3] == ["v [m/s]", "eig1_re [1/s]", "eig1_im [1/s]"] and len(rows) == 12
    assert (tmp_path / "bicycle.png").stat().st_size > 10_000


@pytest.mark.parametrize("speeds", ["1:0:5", "0:10", "0:10:0", "0:nan:3", "a:b:c", "0:10:2.5", "0:10:100001"])
def test_bicycle_command_refuses_bad_speeds(speeds, tmp_path, capsys):
    from castor_casadi.cli import main
    out = tmp_path / "out"
    assert main(["bicycle", "--speeds", speeds, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert err.startswith(f"castor-casadi bicycle: error: --speeds {speeds!r}: expected START:STOP:N")
    assert not out.exists()


def test_no_weave_or_capsize_outside_the_range(capsys, tmp_path):
    from castor_casadi.cli import main
    assert main(["bicycle", "--speeds", "0:4:9", "--json", "--out", str(tmp_path)]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["weave_speed"] is None and d["capsize_speed"] is None


def _appendix_a(p):
    """The canonical matrices by the closed form of the paper's Appendix A (its eqs. A1-A27, written
    here from the paper; wheels axisymmetric, I_zz = I_xx): an independent derivation for any parameters."""
    sin, cos = np.sin(p["lam"]), np.cos(p["lam"])
    w, c, rR, rF = p["w"], p["c"], p["r_R"], p["r_F"]
    mR, mB, mH, mF = p["m_R"], p["m_B"], p["m_H"], p["m_F"]
    mT = mR + mB + mH + mF
    xT = (p["x_B"] * mB + p["x_H"] * mH + w * mF) / mT
    zT = (-rR * mR + p["z_B"] * mB + p["z_H"] * mH - rF * mF) / mT
    ITxx = p["I_Rxx"] + p["I_Bxx"] + p["I_Hxx"] + p["I_Fxx"] + mR * rR ** 2 + mB * p["z_B"] ** 2 \
        + mH * p["z_H"] ** 2 + mF * rF ** 2
    ITxz = p["I_Bxz"] + p["I_Hxz"] - mB * p["x_B"] * p["z_B"] - mH * p["x_H"] * p["z_H"] + mF * w * rF
    ITzz = p["I_Rxx"] + p["I_Bzz"] + p["I_Hzz"] + p["I_Fxx"] + mB * p["x_B"] ** 2 + mH * p["x_H"] ** 2 \
        + mF * w ** 2
    mA = mH + mF
    xA, zA = (p["x_H"] * mH + w * mF) / mA, (p["z_H"] * mH - rF * mF) / mA
    IAxx = p["I_Hxx"] + p["I_Fxx"] + mH * (p["z_H"] - zA) ** 2 + mF * (rF + zA) ** 2
    IAxz = p["I_Hxz"] - mH * (p["x_H"] - xA) * (p["z_H"] - zA) + mF * (w - xA) * (rF + zA)
    IAzz = p["I_Hzz"] + p["I_Fxx"] + mH * (p["x_H"] - xA) ** 2 + mF * (w - xA) ** 2
    uA = (xA - w - c) * cos - zA * sin
    IAll = mA * uA ** 2 + IAxx * sin ** 2 + 2 * IAxz * sin * cos + IAzz * cos ** 2
    IAlx = -mA * uA * zA + IAxx * sin + IAxz * cos
    IAlz = mA * uA * xA + IAxz * sin + IAzz * cos
    mu = c / w * cos
    SR, SF = p["I_Ryy"] / rR, p["I_Fyy"] / rF
    ST, SA = SR + SF, mA * uA + mu * mT * xT
    M = np.array([[ITxx, IAlx + mu * ITxz], [IAlx + mu * ITxz, IAll + 2 * mu * IAlz + mu ** 2 * ITzz]])
    K0 = np.array([[mT * zT, -SA], [-SA, -SA * sin]])
    K2 = np.array([[0.0, (ST - mT * zT) / w * cos], [0.0, (SA + SF * sin) / w * cos]])
    C1 = np.array([[0.0, mu * ST + SF * cos + ITxz / w * cos - mu * mT * zT],
                   [-(mu * ST + SF * cos), IAlz / w * cos + mu * (SA + ITzz / w * cos)]])
    return dict(M=M, C1=C1, K0=K0, K2=K2)


def test_appendix_a_closed_form_for_other_bicycles():
    """Beyond the one benchmark point: for random bicycles (every Table 1 value changed by up to 25 %,
    the tilt from 0 to 0.5 rad) the assembled, linearised equations equal the paper's closed form."""
    rng = np.random.default_rng(14)
    closed = _appendix_a(bike.BENCHMARK)
    for name in MATRICES:                    # the closed form itself reproduces the published values
        assert np.abs(closed[name] - getattr(bike.canonical(), name)).max() <= 1e-10
    for _ in range(4):
        values = {k: v * rng.uniform(0.75, 1.25) for k, v in bike.BENCHMARK.items()}
        values["lam"] = rng.uniform(0.0, 0.5)
        canon = bike.canonical(bike.parameter_vector(values))
        ref = _appendix_a(values)
        for name in MATRICES:
            scale = np.abs(ref[name]).max()
            assert np.abs(getattr(canon, name) - ref[name]).max() <= 1e-12 * scale, name


def test_bicycle_and_chair_share_the_wheel_and_steered_axis_code(monkeypatch):
    """Components written once: building the thesis chair's model and the bicycle both go through
    mechanics.wheel.rolling_wheel (contact point of the torus, rolling frame, material contact velocity,
    the no-slip rows) and mechanics.steered.steered_axis (the fork on a tilted axis with trail)."""
    from castor_casadi.mechanics import steered, wheel
    from castor_casadi.mechanics.components import castor
    from castor_casadi.model import Model, ModelOptions
    calls = []

    def counting(module, name):
        original = getattr(module, name)

        def wrapper(*args, **kwargs):
            calls.append(name)
            return original(*args, **kwargs)
        monkeypatch.setattr(module, name, wrapper)
    counting(wheel, "rolling_wheel")
    counting(wheel, "contact_point")
    counting(steered, "steered_axis")
    Model(ModelOptions())                                     # the thesis chair (one castor)
    chair = sorted(calls)
    calls.clear()
    bike.bicycle.__wrapped__("tmt")                           # uncached: the four bodies built now
    assert chair == ["contact_point", "rolling_wheel", "steered_axis"]
    assert sorted(calls) == ["contact_point", "contact_point", "rolling_wheel", "rolling_wheel", "steered_axis"]
    assert bike.wheel is castor.wheel and bike.steered is castor.steered


def test_state_matrix_equals_sympys_kane_derivation(published):
    """An independent derivation: the state matrix printed by sympy's Kane's-method bicycle test, to
    1e-12 (it prints 15 significant digits)."""
    ref = published["sympy_state_matrix"]
    canon = bike.canonical()
    for v in (0.0, 1.0, 3.0, 6.0):
        expected = np.array(ref["A0"]) + v * np.array(ref["A1"]) + v ** 2 * np.array(ref["A2"])
        assert np.abs(canon.state_matrix(v)[2:] - expected).max() <= 1e-12 * max(1.0, v ** 2), v
