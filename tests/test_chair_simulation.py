"""Simulation and statics on any chair (issue 10 item 6): the multibody simulation of a chair settles to
the chair's exact steady state, conserves energy in free rolling on every built-in chair in shares mode,
keeps the thesis's columns for a chair with one castor and writes per-castor columns otherwise; each
castor's static orientation and start-up barrier.

The chair simulations run on CasADi's virtual machine (CASTOR_CASADI_BACKEND=vm: no C compile of a chair's
ODE in the test run; the compiled kernels are the same SX, checked for the thesis chair in test_codegen)."""
import csv
import dataclasses
import math

import casadi as ca
import numpy as np
import pytest

from castor_casadi import steady
from castor_casadi.chair import BUILTINS, Body, Castor, Chair, FixedWheel, Spring, builtin
from castor_casadi.cli import main
from castor_casadi.design.summary import THESIS_CHANGES
from castor_casadi.model import chair_model
from castor_casadi.parameters import Parameters
from castor_casadi.simulation import SETTLE_TOL, Simulator, simulate, simulate_piecewise
from castor_casadi.static import preferred_orientation, preferred_orientations

MASSIVE = dict(m_w=1.5, m_f=1.0, I_w_s=0.007, I_w_d=0.0035, I_f1=0.002, I_f2=0.003, I_f3=0.0015)
SHARES_BUILTINS = [n for n in BUILTINS if builtin(n).load_mode == "shares"]


@pytest.fixture
def vm(monkeypatch):
    monkeypatch.setenv("CASTOR_CASADI_BACKEND", "vm")


@pytest.mark.heavy
@pytest.mark.parametrize("name", ["four_wheel", "four_wheel_both"])
def test_simulation_settles_to_the_chairs_steady_state(vm, name):
    chair = builtin(name).with_(r_turn=2.0)
    res = simulate(chair, t_end=10.0, delta_dot_tol=1e-10)
    assert res.reached_steady and res.max_violation <= 1e-9
    s = steady.solve(chair)
    f = res.final
    assert [c["name"] for c in f["castors"]] == ["f1", "f2"] == [c.name for c in s.castors]
    for c, exact in zip(f["castors"], s.castors):
        assert abs(c["delta"] - exact.delta) <= 1e-6, c["name"]
        assert abs(c["z_D"] - exact.z_D) <= 1e-6 and abs(c["F_t"] - exact.F_t) <= 1e-6, c["name"]
        assert c["F_n"] == pytest.approx(exact.F_n, rel=1e-9)                  # the constant share
    assert abs(f["F_P"] - s.F_P) <= 1e-6 and abs(f["M_prime_P"] - s.M_prime_P) <= 1e-6
    # the castors really differ (four_wheel: the upright f2 runs without lateral force)
    assert abs(s.castors[0].delta - s.castors[1].delta) > 0.01
    assert (abs(s.castors[1].F_t) <= 1e-9) == (name == "four_wheel")


def test_the_compiled_odes_jacobian_formulation_equals_ad_on_a_chair(rng):
    """The Jacobian that the compiled ODE gets (simulation_kernels: -A^-1 d(A s - b)/dY by a numerical QR)
    equals AD through the symbolic solve on four_wheel (9 coordinates, 9 multipliers) to 1e-11."""
    from castor_casadi import simulation_kernels
    chair = builtin("four_wheel").with_(r_turn=2.0)
    k = simulation_kernels.build("check", chair.structure, "constraint", "exact", "tmt")
    ode, jac = k["ode"], k["jac_ode"]
    assert jac.name() == f"jac_{ode.name()}"                      # where casadi.external finds it
    Y, P = ca.SX.sym("Y", ode.size1_in(1)), ca.SX.sym("P", ode.size1_in(3))
    out = ode(0, Y, ca.SX(0, 1), P, ca.SX(0, 1))[0]
    ref = ca.Function("ref", [Y, P], [out, ca.jacobian(out, Y)])
    n = Y.numel() // 2
    q0, qd0 = (v.full().ravel() for v in k["initial_guess"](chair.to_vector()))
    for _ in range(3):
        y = np.concatenate([q0 + rng.normal(0, 0.05, n), qd0 + rng.normal(0, 0.3, n)])
        pp = np.concatenate([chair.to_vector(), [rng.uniform(1e-3, 0.1)]])
        want, J = ref(y, pp)
        got = jac(0, y, [], pp, [], want, [], [], [])[jac.name_out().index("jac_ode_x")].full()
        assert np.abs(got - J.full()).max() <= 1e-11 * np.abs(J.full()).max()       # measured 3e-13


def _free_rolling(name):
    c = builtin(name)
    masses = {f"{k.name}.{n}": v for k in c.castors for n, v in MASSIVE.items()}
    return c.with_(f_rf=0.0, f_rr=0.0, F_P=0.0, M_P=0.0, r_turn=3.0, **masses)


@pytest.mark.heavy
@pytest.mark.slow
@pytest.mark.parametrize("name", SHARES_BUILTINS)
def test_energy_conserved_in_free_rolling_on_every_builtin_chair(vm, name):
    chair = _free_rolling(name)
    m = chair_model(chair.structure, "free")
    q0 = m["initial_guess"](chair.to_vector())[0].full().ravel()
    for c, delta in zip(m.castors, (0.4, -0.3)):                   # swivelled castors: they shimmy
        q0[m.layouts["q"].index(m.name("delta", c))] = delta
    res = simulate(chair, caregiver="free", t_end=3.0, dt_out=0.05, stop_at_steady=False, q0=q0,
                   record_energy=True, drift_tol=1e-10)            # one Simulator per chair structure
    E = res.energy
    assert res.t[-1] == pytest.approx(3.0)
    for c in res.castors:
        assert np.ptp(res.castor(c, "delta")) > 0.1, c                 # every swivel really moved
    assert np.abs(E - E[0]).max() <= 1e-9 * abs(E[0])            # measured 1.3e-10 .. 1.9e-10
    assert res.max_violation <= 1e-9


def test_a_one_castor_chair_keeps_the_thesis_columns(vm):
    params = Parameters.table_ii(phi_x=0.1, phi_y=0.05, r_turn=2.0)
    a = simulate(params, t_end=0.3, stop_at_steady=False, record_energy=True)
    b = simulate(builtin("thesis").with_(phi_x=0.1, phi_y=0.05, r_turn=2.0), t_end=0.3, stop_at_steady=False,
                 record_energy=True)
    (head_a, data_a), (head_b, data_b) = a.columns(), b.columns()
    assert head_a == head_b and "delta [rad]" in head_a and "F_t [N]" in head_a
    scale = np.abs(data_a).max(axis=0) + 1.0
    assert np.all(np.abs(data_a - data_b) <= 1e-9 * scale)
    assert a.final.keys() == b.final.keys() and a.final["delta"] == pytest.approx(b.final["delta"], abs=1e-9)


def test_piecewise_inputs_on_a_chair(vm):
    chair = builtin("four_wheel")
    res = simulate_piecewise(chair, [(0.2, {"F_P": 20.0, "M_P": 0.0}), (0.2, {"F_P": 20.0, "M_P": 2.0})],
                             dt_out=0.05)
    assert res.chair == "four_wheel" and res.castors == ("f1", "f2") and res.t[-1] == pytest.approx(0.4)
    np.testing.assert_array_equal(res.column("reactions", "F_P"), 20.0)
    second = res.t >= 0.2
    M_prime_P = res.column("reactions", "M_prime_P")                   # Eq. 20: M'_P = M_P - b_P F_P
    np.testing.assert_allclose(M_prime_P[second], 2.0 - chair.body.b_P * 20.0, rtol=0, atol=1e-12)
    np.testing.assert_allclose(M_prime_P[~second], -chair.body.b_P * 20.0, rtol=0, atol=1e-12)
    assert np.ptp(res.castor("f1", "delta")) > 0 and res.max_violation <= 1e-9


def test_a_simulator_refuses_a_design_of_another_structure(vm):
    sim = Simulator(structure=builtin("four_wheel").structure)
    with pytest.raises(ValueError, match="this Simulator integrates chair structure .*got thesis Parameters"):
        sim.run(Parameters())
    with pytest.raises(ValueError, match="this Simulator integrates the thesis model; got a chair"):
        Simulator().initial_state(builtin("four_wheel"))


def test_simulate_command_on_a_chair_writes_per_castor_columns(vm, tmp_path, capsys):
    out = tmp_path / "sim"
    assert main(["simulate", "--chair", "four_wheel", "--set", "r_turn=2", "--set", "f2.phi_x=0.02",
                 "--t-end", "2", "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "castor f1: delta = " in text and "castor f2: delta = " in text
    with open(out / "simulation.csv") as fh:
        rows = [r for r in csv.reader(line for line in fh if not line.startswith("#"))]
    head = rows[0]
    for col in ("delta_f1 [rad]", "delta_f2 [rad]", "z_D_f2 [m]", "delta_f2_dot [rad/s]",
                "lambda_normal_f2 [N]", "lambda_tangent_f1 [N]", "lambda_B_tangent [N]", "F_t_f1 [N]",
                "F_t_f2 [N]", "F_P [N]", "M_prime_P [N m]", "E [J]"):
        assert col in head, col
    assert "delta [rad]" not in head and len(set(head)) == len(head)
    last = dict(zip(head, map(float, rows[-1])))
    s = steady.solve(builtin("four_wheel").with_(r_turn=2.0, **{"f2.phi_x": 0.02}))
    assert abs(last["delta_f2 [rad]"] - s.castor("f2").delta) <= 1e-2       # protocol stop, 0.01 rad/s
    assert (out / "simulation.png").stat().st_size > 0


def _springs_three_wheeler(c=4000.0):
    """The thesis's three-wheeler in load mode springs (upright castor, k = 100 kN/m; rear 150 kN/m), well
    damped (it settles within a second), straight and without rolling resistance."""
    th = builtin("thesis")
    castor = Castor("f1", 0.44, 0.0, support=Spring(k=1.0e5, c=c))
    wheels = tuple(FixedWheel(w.name, w.a, w.b, w.r, support=Spring(k=1.5e5, c=c)) for w in th.wheels)
    env = dataclasses.replace(th.environment, f_rf=0.0, f_rr=0.0)
    return Chair("springs3", Body(a_G=th.a_G, b_G=0.0), (castor,), wheels, "springs", env, th.use).with_(
        r_turn=1e9)


@pytest.mark.heavy
def test_springs_mode_simulation_settles_to_the_chair_steady_state_in_a_turn(vm, capsys):
    """Turning with rolling resistance, the chair on springs heaves, pitches and rolls into the steady solver's
    steady state: every wheel's load, the castor's delta and z_D, the pose, F_P and M'_P to 1e-6."""
    chair = _springs_three_wheeler().with_(r_turn=3.0, f_rf=0.02, f_rr=0.005)
    res = simulate(chair, t_end=3.0, delta_dot_tol=1e-10, stop_at_steady=False)
    for n in ("z_B", "zeta_y", "zeta_x", "z_D", "z_H_r1", "z_H_r2"):
        assert np.ptp(res.column("q", n)) > 1e-5, n                 # the chair heaved, pitched and rolled
        assert abs(res.column("q_dot", n + "_dot")[-1]) <= 1e-8, n  # and settled on its springs
    assert res.max_violation <= 1e-9
    s = steady.solve(chair)
    f = res.final
    loads = {c["name"]: c["F_n"] for c in f["castors"]} | {w["name"]: w["F_n"] for w in f["wheels"]}
    assert loads.keys() == {w["name"] for w in s.wheels}
    for w in s.wheels:
        assert abs(loads[w["name"]] - w["F_n"]) <= 1e-6, w["name"]
    assert len({round(v) for v in loads.values()}) == 3                 # the turn loads r1 and r2 unequally
    # vertically: the weight and the push along the pitched chair's b1 (its n3 component -F_P sin zeta_y)
    weight = chair.body.m_wc * chair.environment.g
    down = weight - f["F_P"] * math.sin(res.column("q", "zeta_y")[-1])
    assert abs(sum(loads.values()) - down) <= 1e-9 * weight and abs(down - weight) > 1e-2
    # the chair's rest loads (castor_casadi.chair.statics) put the castor's load at its contact, a trail
    # behind its mount, as the settled chair does (up to the turn and the pitch: 2 %)
    level = weight * chair.a_G / (0.44 - chair.castors[0].L_ex)
    assert chair.rest_loads()["f1"] == pytest.approx(level, rel=1e-12)
    assert loads["f1"] == pytest.approx(level, rel=2.5e-2)
    c, exact = f["castors"][0], s.castors[0]
    assert abs(c["delta"] - exact.delta) <= 1e-6 and abs(c["z_D"] - exact.z_D) <= 1e-6
    for n, v in s.pose.items():
        assert abs(res.column("q", n)[-1] - v) <= 1e-6, n
    assert abs(f["F_P"] - s.F_P) <= 1e-6 and abs(f["M_prime_P"] - s.M_prime_P) <= 1e-6
    # the protocol's stop waits for the chair to settle on its springs too
    from castor_casadi.simulation import _simulator
    assert _simulator("constraint", "exact", chair.structure).settling == (
        "delta", "z_B", "zeta_y", "zeta_x", "z_H_r1", "z_H_r2")
    assert _simulator("constraint", "exact", builtin("four_wheel").structure).settling == ("delta_f1", "delta_f2")
    short = simulate(chair, t_end=3.0)
    assert short.reached_steady and short.t[-1] < 1.0
    for n in ("z_B", "zeta_y", "zeta_x", "z_H_r1", "z_H_r2"):
        assert abs(short.column("q_dot", n + "_dot")[-1]) < SETTLE_TOL, n
    assert abs(short.castor("f1", "delta_dot")[-1]) < 0.01
    early = {c["name"]: c["F_n"] for c in short.final["castors"]} | {w["name"]: w["F_n"] for w in short.final["wheels"]}
    assert max(abs(early[w["name"]] - w["F_n"]) for w in s.wheels) <= 1.0                  # measured 0.28 N
    with pytest.raises(SystemExit):
        main(["simulate", "--help"])
    assert SETTLE_TOL == 1e-4 and "default 1e-4" in " ".join(capsys.readouterr().out.split())


# --- statics per castor ---------------------------------------------------------------------------------

def test_both_modified_castors_have_the_thesis_preferred_orientation():
    chair = builtin("four_wheel_both")
    share = chair.castors[0].support.fraction
    thesis = Parameters.table_ii(**THESIS_CHANGES, P_f=share)
    ref = preferred_orientation(thesis, delta_run=0.2)
    statics = preferred_orientations(chair, {"f1": 0.2, "f2": 0.2})
    assert [s.castor for s in statics] == ["f1", "f2"]
    for s in statics:
        assert not s.flat and ref.barrier > 0.1
        assert s.delta_pref == pytest.approx(ref.delta_pref, abs=1e-12)
        assert np.allclose(s.l_pref, ref.l_pref, atol=1e-12, rtol=0)
        assert s.V_pref == pytest.approx(ref.V_pref, rel=1e-12)
        assert s.barrier == pytest.approx(ref.barrier, rel=1e-12)
        assert s.height_change == pytest.approx(ref.height_change, rel=1e-12)


def test_the_upright_castor_of_four_wheel_has_a_flat_potential():
    statics = {s.castor: s for s in preferred_orientations(builtin("four_wheel"), {"f1": 0.1, "f2": 0.1})}
    up, modified = statics["f2"], statics["f1"]
    assert up.flat and 0.0 <= up.barrier <= 1e-12 and up.height_change <= 1e-12
    assert not modified.flat and modified.barrier > 0.1
    # the modified castor is the thesis's castor with its share: its preferred orientation (Eq. 11 exact)
    ref = preferred_orientation(Parameters.table_ii(**THESIS_CHANGES, P_f=1 / 6), delta_run=0.1)
    assert modified.delta_pref == pytest.approx(ref.delta_pref, abs=1e-12)
    assert modified.barrier == pytest.approx(ref.barrier, rel=1e-12)


def test_static_command_on_a_chair_lists_every_castor(capsys):
    import json
    assert main(["static", "--chair", "four_wheel", "--curvature", "0.5", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert [c["name"] for c in out["castors"]] == ["f1", "f2"] and "delta_pref" not in out
    s = steady.solve(builtin("four_wheel"), kappa=0.5)
    for c, exact in zip(out["castors"], s.castors):
        assert c["delta_run"] == pytest.approx(exact.delta, abs=1e-12)
    assert out["castors"][1]["flat"] and out["castors"][1]["barrier"] <= 1e-12
    assert not out["castors"][0]["flat"] and out["castors"][0]["barrier"] > 0.1
    # a chair with one castor: the thesis's keys at the top level, with the same values
    assert main(["static", "--chair", "thesis", "--set", "phi_x=0.1", "--json"]) == 0
    one = json.loads(capsys.readouterr().out)
    assert main(["static", "--set", "phi_x=0.1", "--json"]) == 0
    legacy = json.loads(capsys.readouterr().out)
    for k in ("delta_pref", "V_pref", "delta_run", "barrier", "height_change"):
        assert one[k] == pytest.approx(legacy[k], rel=1e-12, abs=1e-12), k
    assert set(legacy) == {"delta_pref", "l_pref", "V_pref", "delta_run", "barrier", "height_change", "provenance"}
    # the text names each castor; a chair in springs mode is refused in one line
    assert main(["static", "--chair", "four_wheel"]) == 0
    text = capsys.readouterr().out
    assert "castor f1:" in text and "castor f2:" in text and "flat potential" in text
    assert main(["static", "--chair", "spring_castor"]) == 2
    assert "load mode 'springs'" in capsys.readouterr().err
    assert math.isfinite(s.F_P)
