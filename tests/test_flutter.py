"""Castor flutter (issue 20): tyres that slip and relax, sprung mounts, the fork's offset centre of mass.

- absent compliances are today's model (the same structure, p and Functions);
- Lagrange = TMT and the power balance (the tyre's spring and slip, the mount's spring and damper) on chairs
  with compliances;
- the benchmarks, from the 3D castor in the upright limit on a chair held on a straight path (f_rf = 0):
  the relaxing-tyre castor and the sprung pivot (Schwab & Meijaard 2003) against their closed forms
  (stability.closed_form) to 1e-8, their stability conditions and boundaries, the rigid limit;
- the flutter speeds (located to 1e-6 against the closed-form boundaries), the `stability` command's JSON on
  random draws, and a simulated flutter's growth rate and frequency against the linear analysis to 1 %.
"""
import json

import casadi as ca
import numpy as np
import pytest

from castor_casadi import stability as st, steady
from castor_casadi.chair import ChairError, builtin, load_chair
from castor_casadi.mechanics import system as mechanics
from castor_casadi.model import chair_model
from castor_casadi.stability import closed_form as cf
from castor_casadi.stability.flutter import flutter_speeds
from test_chair_invariants import consistent_state, random_state, random_values
from test_chair_model import relative_error

THESIS = builtin("thesis").with_(f_rf=0.0)          # the published benchmarks have no rolling resistance


def _sorted(lam):
    lam = np.asarray(lam, complex)
    return lam[np.lexsort((lam.imag, lam.real))]


def _close(a, b, tol):
    a, b = _sorted(a), _sorted(b)
    return a.shape == b.shape and np.abs(a - b).max() <= tol * np.abs(b).max(), (a, b)


def _eigenvalues(chair, v, caregiver="constraint"):
    return [m.eigenvalue for m in st.modes_at(chair, v, caregiver=caregiver)[0] if m.kind != "neutral"]


# --- absent is today ------------------------------------------------------------------------------------
def test_absent_compliances_are_todays_chair():
    """C_alpha = k_lat = inf, sigma_r = c_lat = a_fc = 0 given explicitly: the same structure and p as
    the built-in; the chair file of a compliant castor loads back identically and one without keeps
    today's keys."""
    for name in ("thesis", "four_wheel"):
        chair = builtin(name)
        same = chair.with_(**{f"{c.name}.{k}": v for c in chair.castors for k, v in
                              dict(C_alpha=np.inf, sigma_r=0.0, k_lat=np.inf, c_lat=0.0, a_fc=0.0).items()})
        assert same.structure == chair.structure and repr(same.structure) == repr(chair.structure)
        assert same.p_layout().names == chair.p_layout().names
        assert np.array_equal(same.to_vector(), chair.to_vector())
        assert "C_alpha" not in chair.to_toml() and "k_lat" not in chair.to_toml()
    soft = st.with_realistic_tyres(st.with_castor_masses(builtin("four_wheel")))
    assert soft.p_layout().names[soft.p_layout().index("f2.c_delta") + 1:][:6] == (
        "f2.C_alpha", "f2.sigma_r", "f2.k_lat", "f2.c_lat", "f2.a_fc", "f2.share")


def test_chair_file_round_trip(tmp_path):
    soft = st.with_realistic_tyres(st.with_castor_masses(builtin("four_wheel")))
    path = tmp_path / "soft.toml"
    soft.save_toml(path)
    assert load_chair(str(path)) == soft


@pytest.mark.parametrize("changes, text", [
    (dict(sigma_r=0.01), "f1.sigma_r = 0.01 m needs a tyre that slips"),
    (dict(c_lat=3.0), "f1.c_lat = 3.0 N s/m needs a sprung mount"),
    (dict(C_alpha=2000.0), "a tyre that slips needs a castor with swivel inertia"),
    (dict(k_lat=2e4), "a sprung mount needs a castor with mass on it"),
    (dict(C_alpha=-1.0), "C_alpha = -1.0 N/rad is outside the allowed range (0, inf) (finite or inf"),
    (dict(k_lat=0.0), "k_lat = 0.0 N/m is outside the allowed range"),
])
def test_refused_compliances(changes, text):
    with pytest.raises(ChairError, match=text.replace("(", r"\(").replace(")", r"\)")):
        builtin("thesis").with_(**changes)


# --- Lagrange = TMT, power balance ------------------------------------------------------------------------
def _compliant(rng, chair, tyre):
    """Random compliances on every castor of ``chair`` (which has masses): tyre "slipping" or "relaxing",
    a sprung mount, an offset fork."""
    v = {}
    for c in chair.castors:
        v |= {f"{c.name}.C_alpha": rng.uniform(500, 5000), f"{c.name}.k_lat": rng.uniform(1e4, 1e5),
              f"{c.name}.c_lat": rng.uniform(0, 20), f"{c.name}.a_fc": rng.uniform(-0.01, 0.04)}
        v[f"{c.name}.sigma_r"] = rng.uniform(0.005, 0.05) if tyre == "relaxing" else 0.0
    return chair.with_(**v)


@pytest.mark.heavy
@pytest.mark.parametrize("name", ["thesis", "four_wheel"])
@pytest.mark.parametrize("tyre", ["slipping", "relaxing"])
@pytest.mark.parametrize("caregiver", ["constraint", "free"])
def test_lagrange_tmt_and_power(rng, name, tyre, caregiver):
    """On chairs with slipping or relaxing tyres, sprung mounts and offset forks: Lagrange = TMT to 1e-9;
    dE/dt = the power of every non-conservative force, moment and constraint plus the rate equations'
    (the tyre: F_t v_C.t and J_t_dot times its row's force) to 1e-12, E including the tyre's stored
    sigma_r F_t^2 / (2 C_alpha); the tyre's power is exactly -|v_C| F_t^2 / C_alpha (its slip dissipates,
    its spring stores)."""
    chair = _compliant(rng, st.with_castor_masses(builtin(name)), tyre)
    m = chair_model(chair.structure, caregiver)
    s = m.system
    M_l, f_l = mechanics.lagrange(s)
    lagrange = ca.Function("lagrange", [m.q, m.qd, m.p], [M_l, f_l])
    T, V = m["energy"](m.q, m.qd, m.p)
    E = T + V
    lam = ca.SX.sym("lam", m.n_c)
    terms = [ca.dot(F.vector_N, s.velocity(F.point_N)) for F in s.forces if F.potential is None]
    terms += [ca.dot(M.vector_N, M.omega_N) for M in s.moments]
    terms += [r.force * s.state.qd[r.coordinate] for r in s.rates] + [-ca.dot(lam, m.C_q @ m.qd)]
    names = [F.name for F in s.forces if F.potential is None] + [M.name for M in s.moments] + [
        r.name for r in s.rates] + ["constraints"]
    power = ca.Function("power", [m.q, m.qd, m.p, lam], [ca.vertcat(*terms)])
    grad = ca.Function("grad_E", [m.q, m.qd, m.p], [ca.gradient(E, m.q), ca.gradient(E, m.qd)])
    parts = [s[c] for c in m.castors]
    tyre_power = ca.Function("tyre", [m.q, m.qd, m.p], [ca.vertcat(*(
        -ca.sqrt(ca.dot(s.velocity(P["r_C"]), P["l"]) ** 2 + ca.dot(s.velocity(P["r_C"]), P["t"]) ** 2)
        * P["F_t"] ** 2 for P in parts))])
    for _ in range(2):
        v = random_values(rng, chair)
        p = m.layouts["p"].pack(v)
        q, qd = random_state(rng, m, v)
        M, f = lagrange(q, qd, p)
        assert relative_error(M, m["M_bar"](q, p)) <= 1e-9
        assert relative_error(f, m["f"](q, qd, p)) <= 1e-9
        q, qd = consistent_state(rng, m, p, v)
        qd = np.asarray(qd).ravel()
        qd[[m.layouts["q"].index(m.name("J_t", c)) for c in m.castors if tyre == "relaxing"]] = rng.normal(size=(
            len(m.castors) if tyre == "relaxing" else 0)) * 30
        qdd, lam_v = (x.full().ravel() for x in m["rhs"](q, qd, p))
        E_q, E_qd = (x.full().ravel() for x in grad(q, qd, p))
        dE = E_q @ qd + E_qd @ qdd
        P = power(q, qd, p, lam_v).full().ravel()
        scale = max(1.0, np.abs(P).max(), abs(E_q @ qd), abs(E_qd @ qdd))
        assert abs(dE - P.sum()) <= 1e-12 * scale
        tyre_terms = sum(P[i] for i, n in enumerate(names) if n in ("tyre_lateral", "tyre_relaxation"))
        C = np.array([v[f"{c}.C_alpha"] for c in m.castors])
        expected = (tyre_power(q, qd, p).full().ravel() / C).sum()
        assert abs(tyre_terms - expected) <= 1e-12 * scale and expected < 0


# --- the benchmarks ----------------------------------------------------------------------------------------
def _relaxing_draw(rng):
    """Realistic values of the relaxing-tyre castor: cornering stiffness, relaxation length, the wheel's
    mass and inertia, the fork's inertia, bearing damping, trail and speed."""
    return dict(C_alpha=rng.uniform(800, 6000), sigma_r=rng.uniform(0.005, 0.08), m_w=rng.uniform(0.1, 1.0),
                I_w_d=rng.uniform(2e-4, 3e-3), I_f3=rng.uniform(1e-4, 1e-3), c_delta=rng.uniform(0, 0.05),
                L_ex=rng.uniform(0.02, 0.08)), rng.uniform(0.2, 3.0)


def _sprung_draw(rng):
    """Realistic values of the sprung pivot: lateral stiffness, the fork's mass, its centre of mass's
    offset and inertia, the mount's and bearing's damping, trail and speed."""
    return dict(k_lat=rng.uniform(1e4, 2e5), m_f=rng.uniform(0.2, 1.5), a_fc=rng.uniform(-0.01, 0.06),
                I_f3=rng.uniform(1e-4, 1e-3), c_lat=rng.uniform(0, 20), c_delta=rng.uniform(0, 0.05),
                L_ex=rng.uniform(0.02, 0.08)), rng.uniform(0.2, 3.0)


def _relaxing_closed(x, v):
    return cf.relaxing_tyre(v, x["L_ex"], x["C_alpha"], x["sigma_r"], cf.swivel_inertia(**x), x["c_delta"])


def _sprung_closed(x, v):
    return cf.sprung_pivot(v, x["L_ex"], *cf.castor_mass_centre(**x), x["k_lat"], x["c_lat"], x["c_delta"])


def test_relaxing_tyre_castor_is_its_closed_form(rng):
    """The 3D castor upright on a chair held on its path: (delta, delta_dot, F_t) against the cubic
    J sigma s^3 + (c sigma + J v) s^2 + (c v + C e^2) s + C e v to 1e-8 relative, on random draws."""
    for _ in range(6):
        x, v = _relaxing_draw(rng)
        ok, detail = _close(_eigenvalues(THESIS.with_(**x), v), _relaxing_closed(x, v).eigenvalues, 1e-8)
        assert ok, detail


def test_sprung_pivot_is_its_closed_form(rng):
    """The towed wheel on a laterally sprung pivot (Schwab & Meijaard 2003), a tyre without slip:
    (delta, y_D, y_D_dot) against J_C s^3 + (m v (e - b) + e^2 c_lat + c) s^2 + e (c_lat v + e k) s + e k v
    to 1e-8 relative, on random draws."""
    for _ in range(6):
        x, v = _sprung_draw(rng)
        ok, detail = _close(_eigenvalues(THESIS.with_(**x), v), _sprung_closed(x, v).eigenvalues, 1e-8)
        assert ok, detail


def test_stability_conditions_without_damping(rng):
    """Without damping the boundaries do not depend on speed: the relaxing-tyre castor is stable iff its
    trail exceeds the relaxation length; the sprung pivot iff m b (e - b) > J_G (a fork with its mass on
    the axis and the wheel's at its hub never is)."""
    for sigma, stable in ((0.03, True), (0.07, False)):
        x = dict(C_alpha=3000.0, sigma_r=sigma, m_w=0.3, I_w_d=7e-4, I_f3=3e-4, c_delta=0.0, L_ex=0.05)
        for v in (0.3, 2.0):
            growth = max(np.real(_eigenvalues(THESIS.with_(**x), v)))
            assert (growth < 0) == stable and _relaxing_closed(x, v).stable == stable
    for a_fc, stable in ((0.025, True), (0.0, False)):
        x = dict(k_lat=5e4, m_f=1.0, a_fc=a_fc, I_f3=1e-4, c_lat=0.0, c_delta=0.0, L_ex=0.05)
        m, b, J_G = cf.castor_mass_centre(**x)
        assert (m * b * (x["L_ex"] - b) > J_G) == stable
        for v in (0.3, 2.0):
            growth = max(np.real(_eigenvalues(THESIS.with_(**x), v)))
            assert (growth < 0) == stable and _sprung_closed(x, v).stable == stable
    x = dict(k_lat=5e4, m_f=0.5, m_w=0.3, I_f3=3e-4, I_w_d=7e-4, L_ex=0.05)     # fork on the axis, wheel at A
    assert max(np.real(_eigenvalues(THESIS.with_(**x), 1.0))) > 0


def test_flutter_speeds_are_the_closed_form_boundaries():
    """With damping the boundaries are speeds, the roots of a quadratic: the model's flutter speeds
    (onset, then recovery at a much higher speed) equal them to 1e-6 relative, with the pair's frequency
    sqrt(a1 / a3) there to 1e-6."""
    cases = [(dict(k_lat=3e4, m_f=0.6, m_w=0.3, I_w_d=6e-4, a_fc=0.02, I_f3=3e-4, c_lat=4.0, c_delta=0.004,
                   L_ex=0.05), _sprung_closed, 300.0),
             (dict(C_alpha=2500.0, sigma_r=0.07, m_w=0.3, I_w_d=7e-4, I_f3=3e-4, c_delta=0.01, L_ex=0.05),
              _relaxing_closed, 300.0)]
    for x, closed, top in cases:
        exact = (cf.sprung_pivot_boundary(x["L_ex"], *cf.castor_mass_centre(**x), x["k_lat"], x["c_lat"],
                                          x["c_delta"]) if closed is _sprung_closed else
                 cf.relaxing_tyre_boundary(x["L_ex"], x["C_alpha"], x["sigma_r"], cf.swivel_inertia(**x),
                                           x["c_delta"]))
        found = flutter_speeds(THESIS.with_(**x), np.geomspace(0.1, top, 60), caregiver="constraint")
        assert len(exact) == 2 and exact[1] < top
        assert [f.direction for f in found] == ["onset", "recovery"]
        for f, v in zip(found, exact):
            assert abs(f.speed - v) <= 1e-6 * v
            assert abs(f.frequency - closed(x, v).frequency) <= 1e-6 * f.frequency


def test_rigid_limit_recovers_todays_swivel_eigenvalue():
    """C_alpha -> inf, sigma_r -> 0: the slow eigenvalue is today's -v/L_ex (upright castor) and the general
    castor's steady-state swivel eigenvalue (the thesis design with realistic masses, castor_casadi.steady), to
    1e-6; the other eigenvalues run off to -inf."""
    masses = st.castor_masses(0.095, 0.175)
    for design, v in ((dict(), 0.8), (dict(phi_x=0.05, phi_y=0.1), 1.1)):
        rigid = THESIS.with_(**masses, **design)
        ref = steady.solve(rigid, kappa=0.0, v_wc=v).castors[0].eigenvalue
        if not design:
            assert abs(ref + v / 0.05) <= 1e-9 * v / 0.05
        for tyre in (dict(C_alpha=1e8, sigma_r=0.0), dict(C_alpha=1e8, sigma_r=1e-5)):
            lam = _eigenvalues(rigid.with_(**tyre), v)
            slow = min(lam, key=lambda z: abs(z - ref))
            assert abs(slow - ref) <= 1e-6 * abs(ref)
            assert all(abs(z.real) > 1e3 * abs(ref) for z in lam if z is not slow)


# --- the command ------------------------------------------------------------------------------------------
def _command(tmp_path, capsys, sets, speed):
    from castor_casadi.cli import main
    argv = ["stability", "--caregiver", "constraint", "--castor-masses", "chair", "--set", "f_rf=0",
            "--speeds", f"{speed!r}:{speed!r}:1", "--trails", "0.05:0.05:1", "--mass-scales", "1:1:1",
            "--chart-dampings", "0:0:1", "--json", "--out", str(tmp_path / "out")]
    for k, val in sets.items():
        argv += ["--set", f"{k}={val!r}"]
    assert main(argv) == 0
    d = json.loads(capsys.readouterr().out)
    return [complex(*z) for z in d["eigenvalues"][0]], d


@pytest.mark.heavy
def test_stability_command_gives_the_closed_forms(rng, tmp_path, capsys):
    """`stability --caregiver constraint --castor-masses chair --set C_alpha=... --set sigma_r=... --set
    m_w=... --set I_w_d=... --set I_f3=... --set c_delta=... --set f_rf=0 --speeds V:V:1 --json` on the
    thesis chair: the relaxing-tyre castor's eigenvalues; and with k_lat, m_f, a_fc, I_f3 the sprung
    pivot's; to 1e-8 relative on random draws in realistic ranges; flutter_speeds and swivel_modes keys."""
    for draw, closed in ((_relaxing_draw, _relaxing_closed), (_sprung_draw, _sprung_closed)):
        x, v = draw(rng)
        x.pop("L_ex")                                   # the thesis chair's trail, 0.05 m
        x["L_ex"] = 0.05
        eig, d = _command(tmp_path, capsys, {k: x[k] for k in x if k != "L_ex"}, v)
        ok, detail = _close(eig, closed(x, v).eigenvalues, 1e-8)
        assert ok, detail
        assert d["flutter_speeds"] == [] and set(d["swivel_modes"]) <= {"f1"}
        assert set(d["flutter_charts"]) == {"L_ex", "c_delta"} and d["tyres"] == "chair"


def test_stability_command_flutter_speeds(tmp_path, capsys):
    """The sprung pivot's onset in --json's flutter_speeds (speed, frequency, castor, direction) at the
    closed form's speed to 1e-6 (its recovery is at 223 m/s)."""
    from castor_casadi.cli import main
    x = dict(k_lat=3e4, m_f=0.6, m_w=0.3, I_w_d=6e-4, a_fc=0.02, I_f3=3e-4, c_lat=4.0, c_delta=0.004, L_ex=0.05)
    argv = ["stability", "--caregiver", "constraint", "--castor-masses", "chair", "--set", "f_rf=0",
            "--speeds", "0.1:6:12", "--trails", "0.05:0.05:1", "--mass-scales", "1:1:1", "--chart-dampings",
            "0:0.01:2", "--json", "--out", str(tmp_path / "out")]
    for k, val in x.items():
        argv += ["--set", f"{k}={val!r}"]
    assert main(argv) == 0
    d = json.loads(capsys.readouterr().out)
    exact = cf.sprung_pivot_boundary(x["L_ex"], *cf.castor_mass_centre(**x), x["k_lat"], x["c_lat"], x["c_delta"])
    assert [f["direction"] for f in d["flutter_speeds"]] == ["onset"]
    for f, v in zip(d["flutter_speeds"], exact):
        assert set(f) == {"speed", "frequency", "castor", "direction"} and f["castor"] == "f1"
        assert abs(f["speed"] - v) <= 1e-6 * v
    assert (tmp_path / "out" / "flutter.png").stat().st_size > 10_000
    assert (tmp_path / "out" / "flutter_c_delta.csv").exists()


# --- simulate a flutter -----------------------------------------------------------------------------------
def test_simulated_flutter_matches_the_linear_analysis():
    """A fluttering castor (the relaxing tyre with a trail shorter than its relaxation length) on a chair
    held on its path, disturbed along its flutter mode: the growth rate and frequency of the simulated
    swivel angle (Prony's method) equal the linear analysis's to 1 %."""
    from castor_casadi.simulation import Simulator
    v = 1.0
    chair = THESIS.with_(C_alpha=2500.0, sigma_r=0.07, m_w=0.3, I_w_d=7e-4, I_f3=3e-4, c_delta=0.0, v_wc=v,
                         r_turn=1e12)            # the simulation's straight line (kappa = 1e-12 1/m)
    modes, lm, op = st.modes_at(chair, v, kappa=chair.use.kappa, caregiver="constraint")
    w, V = np.linalg.eig(lm.A)
    i = int(np.argmax(w.real + 1e-9 * w.imag))
    lam = complex(w[i])
    assert lam.real > 0 and lam.imag > 0
    names = st.linearisation(chair.structure, "constraint").model.layouts["q"].names
    x = lm.basis @ V[:, i].real
    x *= 1e-4 / abs(x[lm.full_states.index("delta")])
    q0, qd0 = op.q0.copy(), op.qd0.copy()
    for name, dx in zip(lm.full_states, x):
        (qd0 if name.endswith("_dot") else q0)[names.index(name.removesuffix("_dot"))] += dx
    dt = 2 * np.pi / lam.imag / 40
    r = Simulator("constraint", structure=chair.structure).run(chair, t_end=120 * dt, dt_out=dt,
                                                               stop_at_steady=False, q0=q0, qd0=qd0)
    d = r.q[:, names.index("delta")] - op.q0[names.index("delta")]
    n = 2                                       # the disturbance excites the pair alone
    X = np.column_stack([d[n - 1 - k:len(d) - 1 - k] for k in range(n)])
    a = np.linalg.lstsq(X, d[n:], rcond=None)[0]
    z = np.log(np.roots(np.concatenate([[1.0], -a])).astype(complex)) / dt
    sim = max(z, key=lambda s: s.imag)
    assert abs(sim.real - lam.real) <= 0.01 * abs(lam.real)
    assert abs(sim.imag - lam.imag) <= 0.01 * abs(lam.imag)
    assert abs(d[-40:]).max() > 1.15 * abs(d[:40]).max()      # it grows (e^(2 T Re) = 1.17 a period apart)


@pytest.mark.heavy
def test_documented_flutter_numbers():
    """docs/stability.md's table: Table II's upright castor, the thesis design and the optimiser's design with
    realistic masses and solid tyres, on the test rig over 0.1-3 m/s: flutter onsets 2.470 m/s (45 Hz), none,
    0.140 m/s (16 Hz); the swivel damping that keeps them from fluttering up to 3 m/s 0.0094 and 0.126
    N m s/rad (to 2 %, damping_for's two digits); the mechanism: the sprung mount alone flutters from
    1.846 m/s, the tyre alone never."""
    from castor_casadi.stability.flutter import design_flutter
    from castor_casadi.studies.stability_report import DOCUMENTED_OPTIMUM
    real = lambda chair: st.with_realistic_tyres(st.with_castor_masses(chair))     # noqa: E731
    upright = real(builtin("thesis"))
    d = design_flutter(upright)
    assert [(round(f["speed"], 3), f["direction"]) for f in d["flutter_speeds"]] == [(2.470, "onset")]
    assert round(d["flutter_speeds"][0]["frequency"]) == 45
    assert abs(d["c_delta_for_target"] - 0.0094) <= 2e-4
    d = design_flutter(real(builtin("thesis").with_(**DOCUMENTED_OPTIMUM)))
    assert [(round(f["speed"], 3), round(f["frequency"])) for f in d["flutter_speeds"]] == [(0.140, 16)]
    assert abs(d["c_delta_for_target"] - 0.126) <= 0.003
    assert design_flutter(real(builtin("thesis").with_(phi_x=0.05, phi_y=0.1)))["flutter_speeds"] == []
    grid = np.linspace(0.1, 3.0, 41)
    mount = flutter_speeds(upright.with_(C_alpha=np.inf, sigma_r=0.0), grid, caregiver="constraint")
    assert [round(f.speed, 3) for f in mount] == [1.846]
    assert flutter_speeds(upright.with_(k_lat=np.inf, c_lat=0.0), grid, caregiver="constraint") == []


def test_codegen_of_a_chair_with_compliances(tmp_path):
    """`codegen --chair` of a chair whose castors slip and give: the model's C with the tyres' and mounts'
    states in its q layout (the steady-state kernel is the rigid castors', left out)."""
    from castor_casadi.cli import main
    soft = st.with_realistic_tyres(st.with_castor_masses(builtin("four_wheel")))
    path = tmp_path / "soft_four.toml"
    soft.save_toml(path)
    assert main(["codegen", "--chair", str(path), "--out", str(tmp_path / "c")]) == 0
    header = (tmp_path / "c" / "four_wheel_model.h").read_text()        # named after the chair
    assert "FOUR_WHEEL_Q_J_T_F1" in header and "FOUR_WHEEL_Q_Y_D_F2" in header and "_steady(" not in header


def test_steady_state_with_compliances():
    """The steady state with tyres that slip and a sprung mount: in a straight line an upright castor's is
    the rigid castor's (F_t = 0, no slip, no deflection); in a turn with castor masses the tyre carries the
    castor's centripetal force at the slip angle alpha = -asin(F_t / C_alpha) (1e-9) and the mount deflects
    by about the castor's lateral load over k_lat, F_t cos(delta) + F_l sin(delta) - m v^2 kappa (1 %: the
    centripetal force taken at D)."""
    chair = st.with_realistic_tyres(st.with_castor_masses(builtin("thesis")))
    s = st.compliant_steady(chair, 0.8, 0.0)
    (c,) = s["castors"]
    rigid = steady.solve(chair.without_compliances(), kappa=0.0, v_wc=0.8)
    assert abs(c.F_t) <= 1e-9 and abs(c.alpha) <= 1e-12 and abs(c.y_D) <= 1e-12
    assert abs(c.delta - rigid.castors[0].delta) <= 1e-12 and abs(s["F_P"] - rigid.F_P) <= 1e-9
    s = st.compliant_steady(chair, 0.8, 0.5)
    (c,) = s["castors"]
    castor = chair.castors[0]
    assert abs(c.F_t) > 0.1 and c.alpha != 0.0
    assert abs(np.sin(c.alpha) + c.F_t / castor.C_alpha) <= 1e-9 * abs(c.alpha)
    rigid = steady.solve(chair.without_compliances(), kappa=0.5, v_wc=0.8).castors[0]
    load = c.F_t * np.cos(c.delta) + rigid.F_l * np.sin(c.delta) - (castor.m_f + castor.m_w) * 0.8 ** 2 * 0.5
    assert abs(castor.k_lat * c.y_D - load) <= 1e-2 * abs(load)
