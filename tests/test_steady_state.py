"""Exact steady state: invariants (power balance, mirror symmetry, limits), agreement with the settled
multibody simulation, branches, bad input, and a property test over random designs."""
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from castor_casadi.parameters import ParameterError, Parameters
from castor_casadi.simulation import simulate
from castor_casadi.steady.thesis import NoStableBranchError, SteadyStateError, solve_steady, sweep

DESIGNS = [dict(phi_x=0.1), dict(phi_x=-0.15, phi_y=0.1), dict(phi_x=0.05, sigma=0.1, L_ey=0.01, b_f1=0.02),
           dict(phi_x=0.2, phi_y=-0.1, sigma=-0.05, L_ey=-0.005)]


def caregiver_power(s, P, kappa, v):
    """Caregiver power F_P (v - b_P zeta_dot) + M_P zeta_dot = F_P v + M'_P zeta_dot."""
    return s.F_P * v + s.M_prime_P * v * kappa


def rolling_dissipation(s, P, kappa, v):
    """Power of the three rolling resistances (Eqs. 9, 10), each at its own wheel speed."""
    zeta_dot = v * kappa
    castor = -s.F_l * s.theta_dot * P.r_w          # F_l < 0 along the rolling direction
    rear = sum((1 - P.P_f) / 2 * P.m_wc * P.g * P.f_rr * abs(v - b * zeta_dot) for b in (P.b_r1, -P.b_r1))
    return castor + rear


@pytest.mark.parametrize("surface", ["hard", "carpet"])
@pytest.mark.parametrize("design", DESIGNS)
@pytest.mark.parametrize("kappa", [-1.0, -0.3, 0.0, 0.5, 1.0])
def test_power_balance(surface, design, kappa):
    P = Parameters.table_ii(surface, **design)
    for v in (0.8, -0.5):
        s = solve_steady(P, kappa, v)
        assert s.residual <= 1e-10
        power, loss = caregiver_power(s, P, kappa, v), rolling_dissipation(s, P, kappa, v)
        assert power == pytest.approx(loss, rel=1e-12)      # the issue asks for 1e-6; round-off is 6e-15
        assert loss > 0


@pytest.mark.parametrize("design", DESIGNS)
@pytest.mark.parametrize("kappa", [0.0, 0.4, -0.9])
def test_mirror_symmetry(design, kappa):
    """phi_x -> -phi_x (with the other lateral quantities sigma, L_ey, b_f1) and r_turn -> -r_turn
    flips F_t, delta and M'_P and keeps F_P."""
    P = Parameters.table_ii(**design)
    M = P.with_(phi_x=-P.phi_x, sigma=-P.sigma, L_ey=-P.L_ey, b_f1=-P.b_f1)
    a, b = solve_steady(P, kappa), solve_steady(M, -kappa)
    scale = abs(a.F_t) + abs(a.M_prime_P) + abs(a.F_P)
    assert abs(a.F_t + b.F_t) <= 1e-12 * scale
    assert abs(a.M_prime_P + b.M_prime_P) <= 1e-12 * scale
    assert abs(a.F_P - b.F_P) <= 1e-12 * scale
    assert abs(a.delta + b.delta) <= 1e-12


def test_zero_angles_give_zero_lateral_force_straight():
    for surface in ("hard", "carpet"):
        s = solve_steady(Parameters.table_ii(surface), 0.0)
        assert abs(s.F_t) <= 1e-12 and abs(s.delta) <= 1e-14 and abs(s.M_prime_P) <= 1e-12
        P = Parameters.table_ii(surface)
        assert s.F_P == pytest.approx(P.m_wc * P.g * (P.P_f * P.f_rf + P.P_r * P.f_rr), rel=1e-12)  # Eq. 16


def test_eq15_and_eq21_terms_sum():
    s = solve_steady(Parameters.table_ii(phi_x=0.1, phi_y=0.05), 0.7)
    assert sum(s.F_P_terms.values()) == pytest.approx(s.F_P, rel=1e-12)
    assert sum(s.M_minus_P_terms.values()) == pytest.approx(s.M_minus_P, rel=1e-12)
    assert abs(s.F_P_terms["castor_inertia"]) <= 1e-12 and abs(s.M_minus_P_terms["castor_inertia"]) <= 1e-12


def test_eq23_variant_differs_by_the_rolling_resistance_couple():
    """Model 2 (multibody) vs Eq. 23: equal when F_l = 0 or the swivel axis is vertical."""
    P = Parameters.table_ii(phi_x=0.1)
    a, b = solve_steady(P, 0.0), solve_steady(P, 0.0, swivel="eq23")
    assert b.F_t == pytest.approx(P.phi_x * 0 + b.F_n * math.sin(P.phi_x) / math.cos(P.phi_x), rel=0.02)
    assert 1.0 < b.F_t - a.F_t < 1.6                    # ~ r_w phi_x F_l / L_ex, note: about 1.3 N
    P0 = P.with_(f_rf=0.0)
    assert solve_steady(P0, 0.3).F_t == pytest.approx(solve_steady(P0, 0.3, swivel="eq23").F_t, rel=1e-10)
    Pv = Parameters.table_ii(phi_x=0.0)
    assert solve_steady(Pv, 0.3).F_t == pytest.approx(solve_steady(Pv, 0.3, swivel="eq23").F_t, abs=1e-10)


def test_branches():
    P = Parameters.table_ii(phi_x=0.1)
    fwd = solve_steady(P, 0.5)
    assert fwd.branch == "trailing" and fwd.stable and abs(fwd.delta) < 1
    other = solve_steady(P, 0.5, branch="leading")
    assert other.branch == "leading" and not other.stable
    assert abs(math.remainder(other.delta - math.pi, 2 * math.pi)) < 1 and -math.pi < other.delta <= math.pi
    rev = solve_steady(P, 0.5, v_wc=-0.8)
    assert rev.branch == "trailing" and rev.stable and rev.delta == pytest.approx(other.delta, abs=1e-12)


def test_sweep_equals_single_solves():
    P = Parameters.table_ii("carpet", phi_x=0.12, phi_y=0.05)
    k = np.linspace(-1, 1, 9)
    out = sweep(P, kappa=k)
    for i, kappa in enumerate(k):
        s = solve_steady(P, kappa)
        for key in ("delta", "F_t", "F_P", "M_prime_P", "M_P"):
            assert out[key][i] == pytest.approx(getattr(s, key), rel=1e-12, abs=1e-12)
    plist = [P.with_(phi_x=x) for x in (-0.1, 0.0, 0.1)]
    out = sweep(plist, kappa=0.2)
    assert out["F_t"][0] == pytest.approx(solve_steady(plist[0], 0.2).F_t, rel=1e-12)


@pytest.mark.parametrize("bad", [dict(v_wc=0.0), dict(kappa=math.nan), dict(kappa=math.inf)])
def test_bad_input_is_refused(bad):
    with pytest.raises(ParameterError, match="v_wc = 0|kappa = (nan|inf)"):
        solve_steady(Parameters.table_ii(phi_x=0.1), **bad)
    with pytest.raises(ParameterError):
        sweep(Parameters.table_ii(), kappa=[0.0, bad.get("kappa", 0.0)], v_wc=bad.get("v_wc", 0.8))


def test_non_convergence_reports_the_residual():
    with pytest.raises(SteadyStateError, match=r"did not converge.*residual [0-9.e+-]+ > 1.0e-30"):
        solve_steady(Parameters.table_ii(phi_x=0.1), 0.3, tol=1e-30)
    # the turn centre lies within one trail length of the stem: no trailing castor can follow
    P = Parameters.table_ii(phi_x=0.0, a_f1=0.03, L_ex=0.05)
    with pytest.raises(SteadyStateError, match=r"did not converge.*kappa = 100.0.*design: a_f1=0.03.*residual"):
        solve_steady(P, 100.0)
    with pytest.raises(SteadyStateError, match=r"1 of 2 steady states did not converge.*largest residual"):
        sweep(P, kappa=[0.5, 100.0])
    with pytest.raises(SteadyStateError, match=r"non-finite results \(.*stability"):
        solve_steady(Parameters.table_ii(phi_x=0.1, L_ex=0.0, a_f1=0.0), 0.5)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(phi_x=st.floats(-0.2, 0.2), phi_y=st.floats(-0.2, 0.2), sigma=st.floats(-0.2, 0.2),
       L_ey=st.floats(-0.02, 0.02), L_ex=st.floats(0.02, 0.1), kappa=st.floats(-1, 1),
       v=st.sampled_from([-1.0, -0.3, 0.5, 1.2]), P_f=st.floats(0.05, 0.95),
       surface=st.sampled_from(["hard", "carpet"]))
def test_property_every_result_converged_or_clear_error(phi_x, phi_y, sigma, L_ey, L_ex, kappa, v, P_f, surface):
    P = Parameters.table_ii(surface, phi_x=phi_x, phi_y=phi_y, sigma=sigma, L_ey=L_ey, L_ex=L_ex, P_f=P_f)
    try:
        s = solve_steady(P, kappa, v)
    except NoStableBranchError as exc:
        assert all(e is None or e >= 0 for e in exc.eigenvalues.values()) and "leading branch" in str(exc)
        return
    except SteadyStateError as exc:
        assert "residual" in str(exc)
        return
    assert s.residual <= 1e-10
    assert all(math.isfinite(x) for x in (s.delta, s.F_t, s.F_P, s.M_prime_P, s.M_P))


SIM_CASES = [  # (surface, kappa, v_wc, design)
    ("hard", 0.5, 0.8, dict(phi_x=0.1)),
    ("carpet", -1.0, 0.8, dict(phi_x=-0.2)),
    ("hard", 1.0, 0.8, dict(phi_x=0.2)),
    ("carpet", 0.3, 0.8, dict(phi_x=0.1, phi_y=0.08, sigma=0.1, L_ey=0.01, b_f1=0.03)),
    ("hard", -0.6, -0.8, dict(phi_x=0.1)),
    ("carpet", 0.4, -0.6, dict(phi_x=-0.05, phi_y=-0.05, sigma=-0.1, L_ey=-0.008, b_f1=-0.02)),
]


@pytest.mark.slow
@pytest.mark.parametrize("surface, kappa, v, design", SIM_CASES)
def test_root_solve_equals_settled_simulation(surface, kappa, v, design):
    P = Parameters.table_ii(surface, r_turn=1 / kappa, v_wc=v, **design)
    s = solve_steady(P)
    q0 = np.array([0, 0, 0, 0, 0.0 if v > 0 else math.pi, -P.r_w - P.L_df])
    sim = simulate(P, t_end=8.0, dt_out=0.05, delta_dot_tol=1e-11, q0=q0)
    f = sim.final
    assert f["reached_steady"]
    for key in ("F_t", "F_P", "M_prime_P"):
        assert f[key] == pytest.approx(getattr(s, key), rel=1e-8), key   # issue: 1e-6; measured <= 3e-9


def test_root_vector_is_the_point_solve_and_its_verification():
    """steady_state.root_vector (the full w of one branch, shared by the design NLP and the tolerances)
    is the root solve_steady reports: same delta, z_D, theta_dot, solved at p with kappa set; a negative
    tol verifies nothing."""
    from castor_casadi.layout import W
    from castor_casadi.parameters import P_INDEX
    from castor_casadi.steady.thesis import root_vector
    P = Parameters.table_ii().with_(phi_x=0.1)
    s = solve_steady(P, 0.3, branch="trailing")
    w, p, verified = root_vector(P, 0.3, "behind")
    assert verified and w.shape == (len(W.names),) and p[P_INDEX["kappa"]] == 0.3
    for name, value in (("delta", s.delta), ("z_D", s.z_D), ("theta_dot", s.theta_dot)):
        assert abs(w[W.index(name)] - value) <= 1e-12 * max(1.0, abs(value))
    assert root_vector(P, 0.3, "behind", tol=-1.0)[2] is False
