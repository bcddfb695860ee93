"""The implicit model for MPC tools (castor_casadi.implicit) and the optimal-turn example with Opti."""
import math
import runpy
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from castor_casadi import parameters
from castor_casadi.implicit import (F_IMPL_NAMES, P_NAMES, U_NAMES, X_NAMES, Z_NAMES, implicit_model)
from castor_casadi.parameters import Parameters
from castor_casadi.simulation import Simulator

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "optimal_turn.py"


def test_layout_names_and_sizes():
    im = implicit_model()
    for sym, names in ((im.x, X_NAMES), (im.u, U_NAMES), (im.z, Z_NAMES), (im.p, P_NAMES)):
        assert [str(sym[i]) for i in range(sym.numel())] == list(names)
    assert im.x_dot.numel() == 12 and im.f_impl.numel() == len(F_IMPL_NAMES) == 12 + 4
    assert set(P_NAMES) | set(U_NAMES) == set(parameters.P_NAMES) and not set(P_NAMES) & set(U_NAMES)
    P = Parameters.table_ii(F_P=3.0, M_P=-2.0)
    full = im.full_parameter_vector(im.parameter_vector(P), [3.0, -2.0])
    assert np.array_equal(np.array(ca.DM(full)).ravel(), P.to_vector())


def _random_state(rng, sim, p):
    q, qd = sim.project(np.r_[rng.uniform(-1, 1, 5), -0.25], rng.uniform(-1, 1, 6), p)
    return np.concatenate([q, qd])


def test_f_impl_vanishes_at_f_expl_and_matches_eq_51(rng):
    """f_impl(x, f_expl, u, z_expl, p) = 0, and f_impl's dynamic rows are Eq. 48 of the model."""
    im, sim = implicit_model(), Simulator("free")
    for _ in range(5):
        P = Parameters.table_ii(phi_x=rng.uniform(-0.2, 0.2), phi_y=rng.uniform(-0.2, 0.2),
                                sigma=rng.uniform(-0.1, 0.1), m_w=1.5, m_f=1.0, I_w_s=0.007, I_w_d=0.0035)
        u = rng.uniform(-20, 20, 2)
        p = im.parameter_vector(P)
        x = _random_state(rng, sim, P.with_(F_P=u[0], M_P=u[1]).to_vector())
        x_dot, z = im["f_expl"](x, u, p)
        r = im["f_impl"](x, x_dot, u, z, p).full().ravel()
        assert np.abs(r).max() <= 1e-9 * max(1.0, np.abs(z.full()).max())
        # against the model's own rhs in the free-input mode
        qdd, lam = sim.m["rhs"](x[:6], x[6:], P.with_(F_P=u[0], M_P=u[1]).to_vector())
        assert np.allclose(x_dot.full().ravel()[6:], qdd.full().ravel(), rtol=0, atol=1e-12)
        assert np.allclose(z.full().ravel(), lam.full().ravel(), rtol=0, atol=1e-9)
        # and f_impl is not identically zero: a wrong acceleration or multiplier shows
        bumped = x_dot.full().ravel()
        bumped[8] += 1e-3
        assert np.abs(im["f_impl"](x, bumped, u, z, p).full()).max() > 1e-4


def test_constraint_derivatives_are_time_derivatives(rng):
    """holonomic_dot, holonomic_ddot and nonholonomic_dot are d/dt along x_dot (central differences)."""
    im = implicit_model()
    p = im.parameter_vector(Parameters.table_ii(phi_x=0.1, phi_y=0.05))
    F = {n: im[n] for n in im.constraints}
    for _ in range(3):
        x = np.r_[rng.uniform(-1, 1, 5), -0.25, rng.uniform(-1, 1, 6)]
        x_dot = np.r_[x[6:], rng.uniform(-1, 1, 6)]                 # kinematic rows satisfied
        eps = 1e-6
        d = lambda name: ((F[name](x + eps * x_dot, x_dot, p) - F[name](x - eps * x_dot, x_dot, p)) / (2 * eps)).full()  # noqa: B023 (called at once, in the loop)
        assert np.allclose(d("holonomic"), F["holonomic_dot"](x, x_dot, p).full(), rtol=0, atol=1e-8)
        assert np.allclose(d("holonomic_dot"), F["holonomic_ddot"](x, x_dot, p).full(), rtol=0, atol=1e-7)
        assert np.allclose(d("nonholonomic"), F["nonholonomic_dot"](x, x_dot, p).full(), rtol=0, atol=1e-7)
        r = im["f_impl"](x, x_dot, [0, 0], [0, 0, 0, 0], p).full().ravel()
        assert np.abs(r[:6]).max() == 0.0
        assert np.allclose(r[12:], np.r_[F["holonomic_ddot"](x, x_dot, p).full().ravel(),
                                         F["nonholonomic_dot"](x, x_dot, p).full().ravel()], rtol=0, atol=1e-12)


@pytest.mark.heavy
@pytest.mark.slow
def test_optimal_turn_resimulates_to_1e_8():
    """The example's least-effort 90-degree turn: the end conditions hold and the piecewise-constant
    optimal inputs, re-simulated by the package's CVODES simulation, reproduce the NLP's states at every
    shooting node to 1e-8 (measured 1.9e-9)."""
    ex = runpy.run_path(str(EXAMPLE))
    r = ex["solve_optimal_turn"]()
    assert r.status == "Solve_Succeeded"
    X = {n: i for i, n in enumerate(X_NAMES)}
    end = r.x[-1]
    assert abs(end[X["zeta_z"]] - math.pi / 2) <= 1e-10
    assert abs(end[X["x_B"]] - 1.5) <= 1e-10 and abs(end[X["y_B"]] - 1.5) <= 1e-10
    speed = end[X["x_B_dot"]] * math.cos(end[X["zeta_z"]]) + end[X["y_B_dot"]] * math.sin(end[X["zeta_z"]])
    assert abs(speed - 0.8) <= 1e-10
    assert np.all(np.isfinite(r.u)) and r.effort > 0
    x_sim = ex["resimulate"](r)
    assert x_sim.shape == r.x.shape
    assert np.abs(x_sim - r.x).max() <= 1e-8


def test_optimal_turn_refuses_bad_options(capsys):
    ex = runpy.run_path(str(EXAMPLE))
    with pytest.raises(ValueError, match="radius = -1"):
        ex["solve_optimal_turn"](radius=-1.0)
    with pytest.raises(ValueError, match="n_intervals = 0"):
        ex["solve_optimal_turn"](n_intervals=0)
    assert ex["main"](["--radius", "-1"]) == 2                          # one line, no traceback
    assert capsys.readouterr().err == "optimal_turn: error: radius = -1.0 m: must be positive and finite\n"


def test_simulate_piecewise_carries_the_state_over():
    """Two segments with the same input give the one-segment run; a step in M_P changes the yaw."""
    from castor_casadi.simulation import simulate, simulate_piecewise
    P = Parameters.table_ii(phi_x=0.1, F_P=20.0)
    one = simulate(P, caregiver="free", t_end=0.6, dt_out=0.1, stop_at_steady=False)
    two = simulate_piecewise(P, [(0.3, {}), (0.3, {})], dt_out=0.1)
    assert np.allclose(two.t, one.t, rtol=0, atol=1e-12)
    assert np.abs(np.hstack([two.q, two.qd]) - np.hstack([one.q, one.qd])).max() <= 1e-9
    step = simulate_piecewise(P, [(0.3, {}), (0.3, {"M_P": 2.0})], dt_out=0.1)
    assert np.array_equal(step.q[:3], one.q[:3])                        # identical before the step
    assert abs(step.q[-1, 2] - one.q[-1, 2]) > 1e-3                     # M_P > 0 turns right (yaw up)
    assert step.q[-1, 2] > one.q[-1, 2]
    with pytest.raises(ValueError, match="segment 1: duration = 0"):
        simulate_piecewise(P, [(0.3, {}), (0.0, {})])


# --- any chair (issue 18 item 3): implicit_model(chair=...) -------------------------------------------------
def _chair(name):
    """four_wheel with massive castors (so that every term of Eq. 48 acts), or the three-wheeler on springs."""
    from castor_casadi.chair import builtin
    if name == "springs3":
        from test_chair_simulation import _springs_three_wheeler
        return _springs_three_wheeler().with_(f_rf=0.02, f_rr=0.005)
    masses = dict(m_w=1.5, m_f=1.0, I_w_s=0.007, I_w_d=0.0035, I_f1=0.002, I_f2=0.003, I_f3=0.0015)
    return builtin(name).with_(**{f"{c}.{k}": v for c in ("f1", "f2") for k, v in masses.items()},
                               **{"f2.phi_x": 0.08, "f2.c_delta": 0.05})


def test_a_chairs_vectors_come_from_its_layouts():
    from castor_casadi.chair import builtin
    from castor_casadi.model import chair_model
    chair = builtin("four_wheel").with_(F_P=3.0, M_P=-2.0)
    im = implicit_model(chair="four_wheel")
    assert implicit_model(chair=chair) is im                              # one model per chair structure
    lay = chair_model(chair.structure, "free").layouts
    assert im.x_names == lay["q"].names + lay["q_dot"].names
    assert im.z_names == tuple(f"lambda_{n}" for n in lay["lambda"].names)
    assert im.holonomic == ("normal_f1", "normal_f2") and im.nonholonomic[-1] == "B_tangent"
    assert im.p_names == tuple(n for n in chair.p_layout().names if n not in U_NAMES)
    for sym, names in ((im.x, im.x_names), (im.u, im.u_names), (im.z, im.z_names), (im.p, im.p_names)):
        assert [str(sym[i]) for i in range(sym.numel())] == list(names)
    assert im.f_impl.numel() == len(im.f_impl_names) == 18 + 7
    full = im.full_parameter_vector(im.parameter_vector(chair), [3.0, -2.0])
    assert np.array_equal(np.array(ca.DM(full)).ravel(), chair.to_vector())
    with pytest.raises(ValueError, match="takes a chair of structure"):
        im.parameter_vector(Parameters.table_ii())
    with pytest.raises(ValueError, match="takes thesis Parameters"):
        implicit_model().parameter_vector(chair)


@pytest.mark.parametrize("name", ["four_wheel", "springs3"])
def test_a_chairs_residual_vanishes_on_its_simulated_trajectory(monkeypatch, name):
    """On the package's simulation of the chair (VM; F_P = 20 N, M_P = 2 N m, outputs every 2 ms): the
    position- and velocity-level constraints hold (1e-8), f_impl(x, f_expl, u, z_expl, p) = 0, z_expl is
    the simulation's lambda (same names, 1e-7 of the largest), and f_expl's accelerations are the
    trajectory's (central differences of step h = 1 ms within 2e-3 of the largest, shrinking as h^2); a
    wrong acceleration shows in f_impl."""
    from castor_casadi.simulation import simulate_piecewise
    monkeypatch.setenv("CASTOR_CASADI_BACKEND", "vm")
    chair = _chair(name)
    im = implicit_model(chair=chair)
    u = np.array([20.0, 2.0])
    res = simulate_piecewise(chair, [(0.3, {"F_P": u[0], "M_P": u[1]})], dt_out=1e-3)
    p = im.parameter_vector(chair)
    X = np.hstack([res.q, res.qd])
    n_q = res.q.shape[1]
    F = {k: im[k] for k in ("holonomic", "holonomic_dot", "nonholonomic")}
    lam = np.column_stack([res.column("lambda", z[len("lambda_"):]) for z in im.z_names])
    qdd = []
    for k, x in enumerate(X):
        for key, f in F.items():
            assert np.abs(f(x, np.zeros_like(x), p).full()).max() <= 1e-8, (key, k)
        x_dot, z = (v.full().ravel() for v in im["f_expl"](x, u, p))
        r = im["f_impl"](x, x_dot, u, z, p).full().ravel()
        assert np.abs(r).max() <= 1e-9 * max(1.0, np.abs(z).max())
        assert np.abs(z - lam[k]).max() <= 1e-7 * np.abs(lam).max()
        qdd.append(x_dot[n_q:])
        if k == len(X) // 2:
            bumped = x_dot.copy()
            bumped[n_q + im.x_names.index(res.names[chair.castors[0].name]["delta"])] += 1e-3
            assert np.abs(im["f_impl"](x, bumped, u, z, p).full()).max() > 1e-5
    qdd = np.array(qdd)
    h = 1e-3
    err_h = np.abs((res.qd[2:] - res.qd[:-2]) / (2 * h) - qdd[1:-1])[1:-1].max()
    err_2h = np.abs((res.qd[4:] - res.qd[:-4]) / (4 * h) - qdd[2:-2]).max()
    assert err_h <= 2e-3 * np.abs(qdd).max() and err_h <= 0.3 * err_2h     # second order in h: a derivative
    assert np.abs(qdd).max() > 1.0                                        # the chair accelerates


def test_a_chairs_constraint_derivatives_are_time_derivatives(rng):
    """As for the thesis chair: holonomic_dot, holonomic_ddot and nonholonomic_dot of four_wheel (two
    holonomic rows) are d/dt along x_dot (central differences)."""
    im = implicit_model(chair="four_wheel")
    p = im.parameter_vector(_chair("four_wheel"))
    F = {n: im[n] for n in im.constraints}
    n_q = len(im.x_names) // 2
    z_D = [im.x_names.index(n) for n in ("z_D_f1", "z_D_f2")]
    for _ in range(3):
        x = np.r_[rng.uniform(-1, 1, n_q), rng.uniform(-1, 1, n_q)]
        x[z_D] = -0.25
        x_dot = np.r_[x[n_q:], rng.uniform(-1, 1, n_q)]
        eps = 1e-6
        d = lambda name: ((F[name](x + eps * x_dot, x_dot, p) - F[name](x - eps * x_dot, x_dot, p)) / (2 * eps)).full()  # noqa: B023 (called at once, in the loop)
        assert np.allclose(d("holonomic"), F["holonomic_dot"](x, x_dot, p).full(), rtol=0, atol=1e-8)
        assert np.allclose(d("holonomic_dot"), F["holonomic_ddot"](x, x_dot, p).full(), rtol=0, atol=1e-7)
        assert np.allclose(d("nonholonomic"), F["nonholonomic_dot"](x, x_dot, p).full(), rtol=0, atol=1e-7)
        r = im["f_impl"](x, x_dot, [0, 0], np.zeros(len(im.z_names)), p).full().ravel()
        assert np.abs(r[:n_q]).max() == 0.0
        assert np.allclose(r[2 * n_q:], np.r_[F["holonomic_ddot"](x, x_dot, p).full().ravel(),
                                              F["nonholonomic_dot"](x, x_dot, p).full().ravel()], rtol=0, atol=1e-12)
