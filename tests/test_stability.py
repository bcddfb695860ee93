"""castor_casadi.stability (issue 14 item 4): the prescribed-motion castor's eigenvalue is the steady-state
module's swivel eigenvalue (thesis chair, four_wheel's castors, in a turn too); the free chair's
eigenvalues against a direct simulation of a small disturbance (decay or growth rate and frequency);
Lagrange = TMT; body frame = inertial frame; the push-line choice; the `stability` command."""
import json

import numpy as np
import pytest

from castor_casadi import stability as st, steady
from castor_casadi.chair import builtin
from castor_casadi.layout import Q
from castor_casadi.parameters import Parameters
from castor_casadi.steady.thesis import solve_steady

THESIS_DESIGN = dict(phi_x=0.05, phi_y=0.1)                     # design.summary.THESIS_CHANGES


def _sorted(lam):
    lam = np.asarray(lam, complex)
    return lam[np.lexsort((lam.imag, lam.real))]


def _eig(modes, neutral=False):
    return _sorted([m.eigenvalue for m in modes if neutral or m.kind != "neutral"])


@pytest.mark.parametrize("masses", [0.0, 1.0])
@pytest.mark.parametrize("frame", st.FRAMES)
def test_prescribed_castor_is_steady_states_swivel_eigenvalue_thesis(masses, frame):
    """Thesis chair, Table II (v_wc = 0.8 m/s, straight): -16 1/s, as steady_state.solve_steady and
    castor_casadi.steady; castor masses do not change it (the motion is prescribed)."""
    chair = st.with_castor_masses(builtin("thesis"), masses)
    modes, lm, op = st.modes_at(chair, 0.8, caregiver="constraint", frame=frame)
    assert lm.states == (("zeta_z",) if frame == "inertial" else ()) + ("delta",)
    ref = solve_steady(Parameters().with_(**{k: getattr(chair.castors[0], k) for k in st.masses.MASS_KEYS}), 0.0)
    (lam,) = _eig(modes)
    assert abs(lam - ref.eigenvalue) <= 1e-9 * abs(ref.eigenvalue)
    assert abs(lam - op.steady.eigenvalue) <= 1e-9 * abs(ref.eigenvalue)
    assert abs(lam + 16.0) <= 1e-9 * 16
    assert [m.kind for m in modes].count("neutral") == (frame == "inertial")


@pytest.mark.parametrize("kappa", [0.0, 0.7, -1.5])
def test_prescribed_castors_of_four_wheel(kappa):
    """four_wheel (a modified and an upright castor): each castor's eigenvalue is the steady solver's, in the
    straight run and in steady turns (body frame)."""
    chair = builtin("four_wheel")
    modes, lm, op = st.modes_at(chair, 0.8, kappa=kappa, caregiver="constraint")
    assert lm.states == ("delta_f1", "delta_f2")
    ref = _sorted([c.eigenvalue for c in steady.solve(chair, kappa=kappa, v_wc=0.8, branch="trailing").castors])
    assert np.abs(_eig(modes) - ref).max() <= 1e-9 * np.abs(ref).max()
    assert {m.dominant for m in modes} == {"swivel f1", "swivel f2"}


@pytest.mark.heavy
def test_prescribed_castors_of_spring_castor():
    """Load mode springs, the caregiver's motion prescribed: the chair body bounces on its springs (heave,
    pitch, roll: damped oscillations). the steady solver's per-castor eigenvalue holds the body's pose; here the
    pose moves with the swivels (a swivelled castor's load and contact change), which shifts the swivel
    eigenvalues by ~3e-6 relative (checked to 1e-5), with and without castor masses."""
    for masses, tol in ((0.0, 1e-5), (1.0, 1e-5)):
        chair = st.with_castor_masses(builtin("spring_castor"), masses)
        modes, lm, op = st.modes_at(chair, 0.8, caregiver="constraint")
        assert lm.states[3:] == ("z_B", "zeta_y", "zeta_x", "z_B_dot", "zeta_y_dot", "zeta_x_dot")
        swivel = _sorted([m.eigenvalue for m in modes if m.kind == "real"])
        ref = _sorted([c.eigenvalue for c in op.steady.castors])
        assert np.abs(swivel - ref).max() <= tol * np.abs(ref).max()
        bounce = [m for m in modes if m.kind == "oscillatory"]
        assert len(bounce) == 6 and all(m.stable for m in bounce)
        assert {m.dominant for m in bounce} == {"heave", "pitch", "roll"}


def test_prescribed_castor_in_a_turn_thesis_design():
    chair = builtin("thesis").with_(**THESIS_DESIGN)
    for kappa in (0.5, -1.0):
        (lam,) = _eig(st.modes_at(chair, 0.8, kappa=kappa, caregiver="constraint")[0])
        ref = solve_steady(Parameters().with_(**THESIS_DESIGN), kappa).eigenvalue
        assert abs(lam - ref) <= 1e-9 * abs(ref)


def _simulated_rates(design, chair, v, pick, t_end, n_exp, swivel="delta"):
    """Simulate (simulation.py, free mode; ``design``: thesis Parameters on the thesis model, or a Chair
    on its chair model) from the steady run disturbed along the eigenvector of the mode ``pick`` picks
    (10^-4 rad of the castor's swivel ``swivel``); the exponents of that swivel's response by Prony's
    method (a sum of n_exp exponentials sampled every 10 ms)."""
    from castor_casadi.simulation import Simulator
    modes, lm, op = st.modes_at(chair, v)
    names = st.linearisation(chair.structure).model.layouts["q"].names
    w, V = np.linalg.eig(lm.A)
    i = pick(w)
    x = lm.basis @ V[:, i].real
    x *= 1e-4 / abs(x[lm.full_states.index(swivel)])
    q0, qd0 = op.q0.copy(), op.qd0.copy()
    for name, dx in zip(lm.full_states, x):            # body frame at zeta_z = 0: qd = u
        if name.endswith("_dot"):
            qd0[names.index(name[:-4])] += dx
        else:
            q0[names.index(name)] += dx
    design = design.with_(F_P=op.F_P, b_P=op.b_P, M_P=0.0)
    structure = None if isinstance(design, Parameters) else design.structure
    if structure is None:
        assert names == Q.names                          # the chair binding's q is the thesis model's
    dt = 0.01
    r = Simulator("free", structure=structure).run(design, t_end=t_end, dt_out=dt, stop_at_steady=False,
                                                   q0=q0, qd0=qd0)
    d = r.q[:, names.index(swivel)] - op.q0[names.index(swivel)]
    X = np.column_stack([d[n_exp - 1 - k:len(d) - 1 - k] for k in range(n_exp)])
    a = np.linalg.lstsq(X, d[n_exp:], rcond=None)[0]
    z = np.roots(np.concatenate([[1.0], -a])).astype(complex)
    return _sorted(np.log(z) / dt), complex(w[i])


def test_free_chair_oscillation_matches_simulation():
    """An upright castor with a long trail (L_ex = 0.1 m) at 0.2 m/s, realistic castor masses: a
    decaying swivel oscillation; its decay rate and frequency from the simulated swivel angle to 1 %."""
    P = Parameters().with_(L_ex=0.1, **st.castor_masses(0.095, 0.175))
    chair = builtin("thesis").with_(L_ex=0.1, **st.castor_masses(0.095, 0.175))
    sim, lam = _simulated_rates(P, chair, 0.2, lambda w: int(np.argmax(w.imag)), 4.0, 2)
    assert lam.imag > 0.5 and lam.real < 0
    assert abs(sim[1].real - lam.real) <= 0.01 * abs(lam.real)
    assert abs(sim[1].imag - lam.imag) <= 0.01 * abs(lam.imag)


def test_free_chair_divergence_matches_simulation():
    """The thesis design pushed on its zero-moment push line at 0.3 m/s: a real unstable mode (the chair
    slowly turns away); its growth rate from the simulated swivel angle to 1 %."""
    masses = st.castor_masses(0.095, 0.175)
    P = Parameters().with_(**THESIS_DESIGN, **masses)
    chair = builtin("thesis").with_(**THESIS_DESIGN, **masses)
    sim, lam = _simulated_rates(P, chair, 0.3, lambda w: int(np.argmax(w.real)), 1.5, 1)
    assert lam.real > 0.5 and lam.imag == 0
    assert abs(sim[0].real - lam.real) <= 0.01 * lam.real and abs(sim[0].imag) <= 1e-9


def test_four_wheel_free_chair_matches_simulation(monkeypatch):
    """four_wheel (the modified castor f1 and an upright f2) with realistic masses at 0.25 m/s, simulated on
    its chair model: the divergence's growth rate and the swivel oscillation's decay rate and frequency
    from the simulated swivel angles to 1 % (CasADi's VM: no compile of this chair's C)."""
    monkeypatch.setenv("CASTOR_CASADI_BACKEND", "vm")
    chair = st.with_castor_masses(builtin("four_wheel"))
    sim, lam = _simulated_rates(chair, chair, 0.25, lambda w: int(np.argmax(w.real)), 1.5, 1, "delta_f1")
    assert lam.real > 0.3 and lam.imag == 0
    assert abs(sim[0].real - lam.real) <= 0.01 * lam.real and abs(sim[0].imag) <= 1e-9
    sim, lam = _simulated_rates(chair, chair, 0.25, lambda w: int(np.argmax(w.imag)), 1.0, 2, "delta_f2")
    assert lam.real < -1 and lam.imag > 0.3
    assert abs(sim[1].real - lam.real) <= 0.01 * abs(lam.real)
    assert abs(sim[1].imag - lam.imag) <= 0.01 * abs(lam.imag)


def test_lagrange_equals_tmt():
    """four_wheel with realistic castor masses, the thesis design on both castors, straight and turning."""
    chair = st.with_castor_masses(builtin("four_wheel_both"))
    for v, kappa in ((0.3, 0.0), (1.2, 0.0), (0.8, 0.6)):
        a, b = (_eig(st.modes_at(chair, v, kappa, method=m)[0], neutral=True) for m in ("tmt", "lagrange"))
        assert np.abs(a - b).max() <= 1e-9 * np.abs(a).max()


def test_body_frame_equals_inertial_frame_straight():
    """The inertial frame has the heading as an extra neutral state; the rest agree."""
    for name in ("thesis", "four_wheel"):
        chair = st.with_castor_masses(builtin(name))
        body, inertial = (st.modes_at(chair, 0.5, frame=f)[0] for f in st.FRAMES)
        assert [m.kind for m in body].count("neutral") == 1                    # the forward speed
        assert [m.kind for m in inertial].count("neutral") == 2                # + the heading
        assert np.abs(_eig(body) - _eig(inertial)).max() <= 1e-9 * np.abs(_eig(body)).max()


def test_push_line_equals_constant_free_moment():
    """F_P on the zero-moment push line with M_P = 0 linearises as the chair's own b_P with the constant
    free moment M_P = M'_P + b_P F_P: the push force is a follower force, its moment constant."""
    chair = st.with_castor_masses(builtin("thesis").with_(**THESIS_DESIGN))
    lin = st.linearisation(chair.structure)
    op = lin.operating_point(chair, 0.6)
    assert op.b_P == pytest.approx(-op.steady.M_prime_P / op.F_P, rel=1e-15) and abs(op.b_P) > 0.5
    Lp = lin.model.layouts["p"]
    p = op.p.copy()
    p[Lp.index("b_P")] = chair.to_vector()[Lp.index("b_P")]                  # Table II: 0.283 m
    assert p[Lp.index("b_P")] == 0.283
    p[Lp.index("M_P")] = op.steady.M_prime_P + p[Lp.index("b_P")] * op.F_P
    a = lin.linearisation.at(op.q0, op.qd0, op.p).A
    b = lin.linearisation.at(op.q0, op.qd0, p).A
    assert np.abs(a - b).max() <= 1e-12 * np.abs(a).max()


def test_no_rolling_resistance_keeps_the_push_line():
    """f_r = 0: F_P is zero (to rounding), there is no push line; the chair's b_P is kept with the steady
    state's constant free moment, and the rake's divergence stays (it is the load's, not the push's)."""
    chair = builtin("thesis").with_(phi_y=0.1, f_rf=0.0, f_rr=0.0)
    modes, lm, op = st.modes_at(chair, 0.3)
    assert abs(op.F_P) <= 1e-12 and op.b_P == 0.283
    assert modes[0].kind == "real" and modes[0].eigenvalue.real > 1.0


def test_critical_speed_and_modes():
    """The thesis design's divergence stops at a critical speed (a real mode, stabilising); the growth
    rate there is zero and changes sign across it."""
    chair = st.with_castor_masses(builtin("thesis").with_(**THESIS_DESIGN))
    (c,) = st.critical_speeds(chair, [0.1, 3.0])
    assert c.stabilising and not c.oscillatory and 0.3 < c.speed < 0.8
    below, above = (st.sweep(chair, "v_wc", [c.speed * (1 - 1e-6), c.speed * (1 + 1e-6)]).growth)
    assert below > 0 > above
    s = st.sweep(chair, "castor_mass", [0.0, 1.0, 2.0], v_wc=0.8)
    assert s.states == ("delta", "x_B_dot", "zeta_z_dot") and s.eigenvalues.shape == (3, 3)
    assert all([m.kind for m in row].count("neutral") == 1 for row in s.modes)
    assert all(m.stable is None for row in s.modes for m in row if m.kind == "neutral")


def test_masses():
    m = st.castor_masses(0.095, 0.175)
    assert (m["m_f"], m["m_w"]) == (0.5, 0.3)
    assert m["I_w_s"] == pytest.approx(0.3 * 0.095 ** 2 / 2, rel=1e-15) and m["I_w_d"] == m["I_w_s"] / 2
    assert st.castor_masses(0.095, 0.175, 2.0)["I_f3"] == pytest.approx(2 * m["I_f3"], rel=1e-15)
    with pytest.raises(ValueError, match="castor mass scale = -1"):
        st.castor_masses(0.095, 0.175, -1)


def test_refused_inputs():
    chair = builtin("thesis")
    with pytest.raises(ValueError, match=r"v_wc = 0\.0 m/s; allowed: finite speeds > 0"):
        st.modes_at(chair, 0.0)
    with pytest.raises(ValueError, match="not a steady motion in the inertial frame"):
        st.modes_at(chair, 0.8, kappa=0.5, frame="inertial")
    with pytest.raises(ValueError, match="load mode 'springs' with the free caregiver is not analysed"):
        st.modes_at(builtin("spring_castor"), 0.8)
    with pytest.raises(ValueError, match="sweep over 'phi_x'; allowed: v_wc, L_ex, castor_mass"):
        st.sweep(chair, "phi_x", [0.1], v_wc=0.8)


def test_stability_command_json(tmp_path, capsys):
    from castor_casadi.cli import main
    assert main(["stability", "--chair", "four_wheel", "--speeds", "0.2:1.6:8", "--trails", "0.02:0.1:3",
                 "--mass-scales", "0:2:3", "--json", "--out", str(tmp_path)]) == 0
    d = json.loads(capsys.readouterr().out)
    assert list(d)[:3] == ["speeds", "eigenvalues", "modes"]
    assert d["speeds"] == pytest.approx(np.linspace(0.2, 1.6, 8).tolist(), abs=1e-15)
    assert d["states"] == ["delta_f1", "delta_f2", "x_B_dot", "zeta_z_dot"]
    assert all(len(row) == 4 and all(len(pair) == 2 for pair in row) for row in d["eigenvalues"])
    chair = st.with_castor_masses(builtin("four_wheel"))
    ref = _eig(st.modes_at(chair, 0.6)[0], neutral=True)
    assert np.abs(_sorted([complex(*z) for z in d["eigenvalues"][2]]) - ref).max() <= 1e-12 * np.abs(ref).max()
    for row in d["modes"]:
        assert [m["kind"] for m in row].count("neutral") == 1
        assert set(row[0]) == set(st.MODE_KEYS) and all(m["kind"] in st.KINDS for m in row)
    assert set(d["sweeps"]) == {"L_ex", "castor_mass"} and len(d["sweeps"]["L_ex"]["values"]) == 3
    rows = [r for r in (tmp_path / "stability.csv").read_text().splitlines() if not r.startswith("#")]
    assert rows[0].split(",")[:5] == ["v_wc [m/s]", "b_P [m]", "F_P [N]", "growth [1/s]", "eig1_re [1/s]"]
    assert len(rows) == 9
    assert (tmp_path / "stability.png").stat().st_size > 10_000


@pytest.mark.parametrize("argv, text", [
    (["--speeds", "0:1:5"], "--speeds '0:1:5': expected START:STOP:N with finite START < STOP > 0 in m/s"),
    (["--speeds", "a:b:c"], "--speeds 'a:b:c': expected START:STOP:N"),
    (["--trails", "0.1:0.05:3"], "--trails '0.1:0.05:3': expected START:STOP:N"),
    (["--mass-scales", "-1:2:3"], "--mass-scales '-1:2:3': expected START:STOP:N with finite START < STOP >= 0"),
    (["--speed", "-1"], "--speed -1.0: allowed: a finite speed > 0 m/s"),
    (["--chair", "spring_castor"], "load mode 'springs' with the free caregiver is not analysed"),
    (["--chair", "nosuch"], "chair = 'nosuch' is not a built-in chair"),
])
def test_stability_command_refuses_bad_input(argv, text, tmp_path, capsys):
    from castor_casadi.cli import main
    out = tmp_path / "out"
    assert main(["stability", *argv, "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith(f"castor-casadi stability: error: {text}"), err
    assert not out.exists()


def test_report_section_numbers():
    """docs/stability.md's results table (REPORT.md's section, with the documented optimum): upright
    stable throughout, the rake's divergence below a critical speed, the optimiser's design unstable at
    0.8 m/s; the prescribed eigenvalue = steady_state's; the swivel stiffness's sign gives the cause."""
    from castor_casadi.studies import stability_report as report
    rows = {d.name: d for d in report.compare()}
    up, thesis, opt = rows["upright castor (Table II)"], rows["thesis design"], rows["optimiser's design"]
    cant, rake = rows["thesis cant alone"], rows["thesis rake alone"]
    assert up.prescribed == pytest.approx(-16.0, abs=1e-9) and up.critical == [] and up.growth[1] < 0
    assert up.oscillatory.size and up.oscillatory.max() < 0.2 and up.swivel_stiffness == 0
    assert thesis.prescribed == pytest.approx(solve_steady(Parameters().with_(**THESIS_DESIGN), 0.0).eigenvalue,
                                              rel=1e-9)
    for d, speed in ((thesis, 0.519), (opt, 0.934), (rake, 0.523)):
        (c,) = d.critical
        assert c.stabilising and c.mode.kind == "real" and round(c.speed, 3) == speed, d.name
        assert d.swivel_stiffness < -1.8
    assert cant.critical == [] and cant.growth[1] < 0 and cant.swivel_stiffness > 0
    assert opt.modes[0].eigenvalue.real == pytest.approx(0.499, abs=5e-4) and opt.modes[0].dominant == "yaw"
    assert round(thesis.b_P, 3) == 0.653 and round(opt.b_P, 3) == 0.356
    lines = report.section(list(rows.values()), "the documented optimum")
    assert lines[0] == "## Straight-running stability of the free chair"
    assert sum(line.startswith("| ") for line in lines) == 1 + len(rows)
    assert "PLoS ONE 19(9): e0307759" in lines[2] and "TU Delft" in lines[2]
    (c,) = st.critical_speeds(st.with_castor_masses(builtin("four_wheel")), [0.1, 3.0])
    assert round(c.speed, 3) == 0.374
