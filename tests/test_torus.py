"""The castor tyre as a torus (tube radius r_c, centre circle r_w - r_c; r_c = 0 is the thesis's flat disc):
the flat-disc limit, the contact point against an independent lowest-point search, Lagrange = TMT, the
sympy reference, power balance and the steady state of a 24 mm wide tyre."""
import casadi as ca
import numpy as np
import pytest

from castor_casadi.steady import thesis as steady_state
from castor_casadi.mechanics import wheel
from castor_casadi.model import Model, ModelOptions, model
from castor_casadi.parameters import ParameterError, Parameters
from castor_casadi.steady.equations import Equations
from castor_casadi.steady.thesis import solve_steady, steady_functions
from conftest import random_design
from test_dynamics import random_state

R_C_WIDE = 0.012          # a 24 mm wide tyre


def torus_design(rng, masses=True):
    r_w = rng.uniform(0.05, 0.12)
    return random_design(rng, masses=masses, r_w=r_w, r_c=rng.uniform(0.1, 0.9) * r_w)


def flat_disc(r_A, l, s, n, r_w, r_c):
    """The thesis's contact point A.22-A.23 of a flat disc."""
    return r_A + r_w * ca.cross(l, s)


def test_r_c_range_is_checked():
    for bad in (-0.001, 0.095, 0.2):
        with pytest.raises(ParameterError, match=r"r_c = .* outside the allowed range \[0, r_w\)|r_c = -0.001"):
            Parameters.table_ii(r_c=bad)
    with pytest.raises(ParameterError, match=r"r_c = 0.05 m .*\[0, r_w\) = \[0, 0.04\)"):
        Parameters.table_ii(r_w=0.04, r_c=0.05)
    assert Parameters.table_ii(r_c=0.094).r_c == 0.094


def test_flat_disc_limit(rng, monkeypatch):
    """r_c = 0 gives the thesis's flat disc to 1e-15: C, M_bar, f, C_q and the steady outputs."""
    torus, steady = model(), steady_functions()      # built (and cached) before anything is patched
    monkeypatch.setattr(wheel, "contact_point", flat_disc)
    flat = Model(ModelOptions())
    for _ in range(10):
        p = random_design(rng).to_vector()
        q, qd = random_state(rng)
        for name, args in (("C", (q, qd, p)), ("M_bar", (q, p)), ("f", (q, qd, p)), ("C_q", (q, p)),
                           ("Cqq_qd", (q, qd, p))):
            a, b = torus[name](*args).full(), flat[name](*args).full()
            assert np.abs(a - b).max() <= 1e-15 * max(1.0, np.abs(b).max()), name
    # steady outputs: the flat-disc steady equations (the one solver's, castor_casadi.steady, on the flat
    # model) evaluated at the torus model's root (r_c = 0), mapped to the thesis's outputs
    s = Equations(flat, steady_state.kernel_options("multibody"))
    names = list(s.out_layout.names)
    pick = [names.index(steady_state._FROM[n]) for n in steady_state.OUT_NAMES]
    sign = np.array([-1.0 if n == "M_minus_P" else 1.0 for n in steady_state.OUT_NAMES])
    out = ca.Function("out", [s.w, s.p], [ca.vertcat(*(s.outputs[i] for i in pick)), s.residual])
    for design in (dict(phi_x=0.1), dict(phi_x=-0.15, phi_y=0.1, sigma=0.05, L_ey=0.01)):
        p = Parameters.table_ii(**design, r_turn=2.0).to_vector()
        w = steady["steady_solve_behind"](p)
        a = steady["steady_outputs"](w, p).full().ravel()
        b, res = (x.full().ravel() for x in out(w, p))
        b = sign * b
        assert np.abs(a - b).max() <= 1e-15 * np.abs(b).max()
        assert np.abs(res).max() <= 1e-13


def _lowest_point_of_torus(A, e1, e2, s, R, r):
    """Independent of the model: the point of the torus A + (R + r cos b) e(a) + r sin b s, e(a) =
    cos a e1 + sin a e2, with the largest z (z down), by a dense grid search and Newton on the gradient."""
    def z_derivatives(a, b):
        E, Ea = np.cos(a) * e1[2] + np.sin(a) * e2[2], -np.sin(a) * e1[2] + np.cos(a) * e2[2]
        rho = R + r * np.cos(b)
        g = np.array([rho * Ea, -r * np.sin(b) * E + r * np.cos(b) * s[2]])
        H = np.array([[-rho * E, -r * np.sin(b) * Ea],
                      [-r * np.sin(b) * Ea, -r * np.cos(b) * E - r * np.sin(b) * s[2]]])
        return g, H

    a, b = np.meshgrid(np.linspace(-np.pi, np.pi, 721), np.linspace(-np.pi, np.pi, 361))
    z = (R + r * np.cos(b)) * (np.cos(a) * e1[2] + np.sin(a) * e2[2]) + r * np.sin(b) * s[2]
    i = np.unravel_index(np.argmax(z), z.shape)
    x = np.array([a[i], b[i]])
    for _ in range(20):
        g, H = z_derivatives(*x)
        x = x - np.linalg.solve(H, g)
    g, H = z_derivatives(*x)
    assert np.abs(g).max() < 1e-14 and np.all(np.linalg.eigvalsh(H) < 0)      # a maximum of z
    a, b = x
    return A + (R + r * np.cos(b)) * (np.cos(a) * e1 + np.sin(a) * e2) + r * np.sin(b) * s


def test_contact_point_is_the_lowest_point_of_the_torus(rng):
    m = model()
    k = m.kin
    geometry = ca.Function("g", [m.q, m.p], [k.r_A, k.R_NF, k.r_C])
    worst = 0.0
    for _ in range(20):
        r_w = rng.uniform(0.05, 0.15)
        P = Parameters.table_ii(r_w=r_w, r_c=rng.uniform(0.02, 0.95) * r_w, phi_x=rng.uniform(-1.2, 1.2),
                                phi_y=rng.uniform(-1.2, 1.2), sigma=rng.uniform(-1.2, 1.2),
                                L_ey=rng.uniform(-0.05, 0.05))
        q = np.array([rng.normal(), rng.normal(), *rng.uniform(-np.pi, np.pi, 3), rng.uniform(-0.4, 0.1)])
        A, R_NF, C = (x.full() for x in geometry(q, P.to_vector()))
        e1, s, e3 = R_NF.T                           # f_1, f_2 = s (spin axis), f_3
        ref = _lowest_point_of_torus(A.ravel(), e1, e3, s, P.r_w - P.r_c, P.r_c)
        worst = max(worst, np.abs(C.ravel() - ref).max())
    assert worst <= 1e-12, worst


@pytest.mark.parametrize("caregiver", ["constraint", "free"])
def test_lagrange_equals_tmt_with_a_torus(rng, caregiver):
    tmt, lag = model(caregiver, "exact", "tmt"), model(caregiver, "exact", "lagrange")
    for i in range(8):
        p = torus_design(rng, masses=i < 6).to_vector()
        q, qd = random_state(rng)
        for name, args in (("M_bar", (q, p)), ("f", (q, qd, p))):
            a, b = tmt[name](*args).full(), lag[name](*args).full()
            assert np.abs(a - b).max() <= 1e-9 * max(1.0, np.abs(a).max()), name


@pytest.mark.heavy
def test_sympy_reference_with_a_torus(rng):
    from castor_casadi.bench.reference_sympy import reference_functions
    ref, cas = reference_functions("constraint"), model("constraint")
    for _ in range(4):
        p = torus_design(rng).to_vector()
        q, qd = random_state(rng)
        for name, args in (("M_bar", (q, p)), ("f", (q, qd, p)), ("C_q", (q, p)), ("Cqq_qd", (q, qd, p)),
                           ("C", (q, qd, p))):
            a, b = cas[name](*args).full(), ref[name](*args)
            assert np.abs(a - b).max() <= 1e-9 * max(1.0, np.abs(a).max()), name


def _castor_rolling_power(s, P, kappa, v):
    """F_l l . d r_C / dt at the steady state: the power of the castor's rolling resistance at the
    (geometric) contact point of the torus, from the model's kinematics."""
    m = model()
    speed = ca.Function("v_C_l", [m.q, m.qd, m.p], [ca.dot(m.kin.velocity(m.kin.r_C), m.kin.l)])
    q = [0, 0, 0, 0, s.delta, s.z_D]
    qd = [v, 0, v * kappa, s.theta_dot, 0, 0]
    return -s.F_l * abs(float(speed(q, qd, P.to_vector())))


@pytest.mark.parametrize("kappa", [0.0, 0.5, -1.0])
def test_power_balance_with_a_torus(kappa):
    for surface in ("hard", "carpet"):
        P = Parameters.table_ii(surface, phi_x=0.1, phi_y=-0.05, r_c=R_C_WIDE)
        for v in (0.8, -0.5):
            s = solve_steady(P, kappa, v)
            assert s.residual <= 1e-10
            power = s.F_P * v + s.M_prime_P * v * kappa
            rear = sum((1 - P.P_f) / 2 * P.m_wc * P.g * P.f_rr * abs(v - b * v * kappa) for b in (P.b_r1, -P.b_r1))
            assert power == pytest.approx(_castor_rolling_power(s, P, kappa, v) + rear, rel=1e-12)


def test_wide_tyre_steady_state(capsys):
    """A 24 mm wide tyre (r_c = 12 mm) at phi_x = 0.1 in a straight line: converges; its effect on F_t."""
    lines, F_t = [], {}
    for surface in ("hard", "carpet"):
        disc = solve_steady(Parameters.table_ii(surface, phi_x=0.1), 0.0)
        wide = solve_steady(Parameters.table_ii(surface, phi_x=0.1, r_c=R_C_WIDE), 0.0)
        assert wide.residual <= 1e-10 and wide.stable and disc.stable
        # the contact moves r_c (1 - cos) towards the wheel's low side; F_t changes, but by little
        assert wide.F_t != disc.F_t and abs(wide.F_t - disc.F_t) <= 0.1 * abs(disc.F_t)
        assert abs(wide.z_D - disc.z_D) <= R_C_WIDE * (1 - np.cos(0.1)) * 1.5 + 1e-6
        F_t[surface] = (disc.F_t, wide.F_t)
        lines.append(f"{surface}: F_t flat disc {disc.F_t:.6f} N, r_c = 12 mm {wide.F_t:.6f} N, "
                     f"change {wide.F_t - disc.F_t:+.6f} N ({(wide.F_t / disc.F_t - 1) * 100:+.3f} %)")
    # the numbers docs/physics.md (section 3) quotes, to their printed precision
    assert np.round(F_t["hard"], 3).tolist() == [32.168, 32.329]
    assert np.round(F_t["carpet"], 3).tolist() == [31.210, 31.492]
    with capsys.disabled():
        print("\n" + "\n".join(lines))
