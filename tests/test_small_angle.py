"""The small-angle steady-state formulas (Section III, Appendices B-D) against the exact kinematics.

(a) sympy: the printed formulas against the true first-order expansion (errata 20, 22, 24 of docs/errata.md);
(b) numbers: the exact kinematics (castor_casadi.mechanics.kinematics) against the formulas, error O(angle^2);
(c) the special cases of Section III-D and Appendix B-C; (d) Appendix D and Eq. 11.
"""
import casadi as ca
import numpy as np
import pytest
import sympy as sp

from castor_casadi.steady import small_angle as sa
from castor_casadi.bindings import castor_kinematics
from castor_casadi.parameters import P_NAMES, Parameters

DELTAS = np.array([-2.5, -1.0, -0.3, 0.2, 0.8, 2.8])   # away from a_f1 cos(delta) = L_ex (kappa = inf)


@pytest.fixture(scope="module")
def exact():
    """delta, p -> r_C - r_D, R_ND, l, t, n, d_3 (all in N = B, zeta_z = 0)."""
    q, qd, p = ca.SX.sym("q", 6), ca.SX.sym("qd", 6), ca.SX.sym("p", len(P_NAMES))
    k = castor_kinematics(q, qd, {n: p[i] for i, n in enumerate(P_NAMES)})
    f = ca.Function("exact", [q, p], [k.r_C - k.r_D, k.R_ND, k.l, k.t, k.n, k.d3])
    dh = ca.Function("dh", [q, p], [ca.jacobian((k.r_C - k.r_D)[2], q)[4]])

    def evaluate(params, delta):
        out = f([0, 0, 0, 0, delta, 0], params.to_vector())
        r, R, l, t, n, d3 = (x.full() for x in out)
        return dict(r=r.ravel(), R=R, l=l.ravel(), t=t.ravel(), n=n.ravel(), d3=d3.ravel())

    evaluate.height_slope = lambda params, delta: float(dh([0, 0, 0, 0, delta, 0], params.to_vector()))
    return evaluate


# --- (a) sympy: printed vs true first-order expansion --------------------------------------------
@pytest.fixture(scope="module")
def expansion():
    return sa.first_order_expansion()


@pytest.mark.parametrize("name", ["r_CD_D", "r_CD_D_A46", "F_C_D", "F_C_D_A50", "M_D3", "F_t", "r_CD_B",
                                  "F_C_B", "M_B3_D", "M_B3_B", "l_dot_b2"])
def test_printed_formula_is_first_order_exact(expansion, name):
    """A.46, A.49, A.50, A.51, A.52, A.53 (Eq. 25), A.63, Eq. 29, A.64 (Eq. 32), A.65 and the denominator
    of A.75 agree with the true first-order expansion of the exact kinematics."""
    d = expansion["diff"][name]
    assert (d.is_zero_matrix if isinstance(d, sp.MatrixBase) else d == 0), (name, d)


def test_turn_radius_lacks_rake_term(expansion):
    """Erratum 20: r_C/B . l (numerator of A.75) misses L_df phi_y cos(delta)."""
    s = expansion["symbols"]
    assert sp.simplify(expansion["diff"]["r_CB_dot_l"] - s.L_df * s.phi_y * sp.cos(s.delta)) == 0


def test_A57_transpose_is_spurious(expansion):
    """Erratum 22: with the printed transpose, B F_C differs by (-2 F_t sin, 2 F_l sin, 0)."""
    s = expansion["symbols"]
    d = expansion["diff"]["F_C_B_A57"]
    want = sp.Matrix([-2 * s.F_t * sp.sin(s.delta), 2 * s.F_l * sp.sin(s.delta), 0])
    assert (d - want).applyfunc(sp.simplify).is_zero_matrix


def test_eq38_sign_of_stem_length(expansion):
    """Erratum 24: the C-D height along d_3 is L_df + r_w + L_ey sigma (A.49), Eq. 38 prints -L_df."""
    s = expansion["symbols"]
    assert expansion["diff"]["C_D_height"] == 2 * s.L_df
    assert sp.expand(expansion["true"]["C_D_height"] - (s.L_df + s.r_w + s.L_ey * s.sigma)) == 0


# --- (b) exact geometry: error O(angle^2) --------------------------------------------------------
def _errors(exact, params, F_l):
    F_n = sa.normal_force(params)
    err = {}

    def put(key, value):
        err[key] = max(err.get(key, 0.0), float(np.max(np.abs(value))))

    for d in DELTAS:
        e = exact(params, d)
        r, R, l, t, n, d3 = e["r"], e["R"], e["l"], e["t"], e["n"], e["d3"]
        put("A.49 r_C/D (D)", R.T @ r - np.array(sa.contact_position_D(params, d)))
        put("A.63 r_C/D (B)", r - np.array(sa.contact_position_B(params, d)))
        # Eq. 23 exactly: ((r_C - r_D) x (F_l l + F_t t + F_n n)) . d_3 = 0 is linear in F_t
        F_t = -np.cross(r, F_l * l + F_n * n) @ d3 / (np.cross(r, t) @ d3)
        F_t_sa = sa.lateral_force(params, d, F_l, F_n)
        put("Eq. 25 F_t", F_t - F_t_sa)
        F = F_l * l + F_t * t + F_n * n
        put("A.51 F_C (D)", R.T @ F - np.array(sa.contact_force_D(params, d, F_t, F_l, F_n)))
        put("A.52 M_D3", sa.swivel_moment(params, d, F_t, F_l, F_n))
        put("Eqs. 30-31 F_B,D", F[:2] - np.array(sa.castor_forces_B(d, F_t_sa, F_l)))
        put("Eq. 32 M_B3,D", np.cross(r, F)[2] - sa.moment_at_D(params, d, F_t_sa, F_l))
        r_CB = r[:2] + np.array([params.a_f1, params.b_f1])
        kappa = l[1] / (r_CB @ l[:2])                      # A.73-A.74 exactly
        put("A.75 corrected", kappa - sa.kappa_from_delta(params, d, corrected=True))
        put("A.75 printed", kappa - sa.kappa_from_delta(params, d))
    return err


@pytest.mark.parametrize("surface", ["hard", "carpet"])
def test_error_shrinks_quadratically(exact, surface):
    base = dict(phi_x=0.2, phi_y=-0.16, sigma=0.12)
    errs = []
    for k in range(4):                                     # three halvings of all three angles
        params = Parameters.table_ii(surface, L_ey=0.015, b_f1=0.03,
                                     **{a: v * 2.0 ** -k for a, v in base.items()})
        F_l = sa.longitudinal_force(params, 1.0)
        errs.append(_errors(exact, params, F_l))
    for key in errs[0]:
        e = [x[key] for x in errs]
        if key == "A.75 printed":                          # erratum 20: only first order (phi_y != 0)
            assert all(1.7 < e[i] / e[i + 1] < 3.0 for i in range(3)), (key, e)
        else:
            assert all(e[i + 1] <= e[i] / 3.8 for i in range(3)), (key, e)


def test_printed_turn_radius_is_exact_to_first_order_without_rake(exact):
    params = Parameters.table_ii(phi_x=0.1, sigma=0.05, L_ey=0.01)
    e = [_errors(exact, p, sa.longitudinal_force(p, 1.0))["A.75 printed"]
         for p in (params.with_(phi_x=0.1 * 2.0 ** -k, sigma=0.05 * 2.0 ** -k) for k in range(4))]
    assert all(e[i + 1] <= e[i] / 3.5 for i in range(3)), e


# --- (c) special cases and the steady-state entry point ------------------------------------------
def test_straight_line_special_cases(rng):
    for _ in range(20):
        p = Parameters.table_ii(phi_x=rng.uniform(-0.2, 0.2), sigma=rng.uniform(-0.2, 0.2),
                                L_ey=rng.uniform(-0.02, 0.02), b_f1=rng.uniform(-0.05, 0.05))
        F_l, F_n, F_t = rng.uniform(-15, 15), sa.normal_force(p), rng.uniform(-40, 40)
        assert np.isclose(sa.lateral_force_straight(p, F_l, F_n), sa.lateral_force(p, 0.0, F_l, F_n),
                          rtol=1e-13, atol=1e-12)                                     # Eq. 35 = Eq. 25
        assert np.isclose(sa.moment_at_D_straight(p, F_t, F_l), sa.moment_at_D(p, 0.0, F_t, F_l),
                          rtol=1e-13, atol=1e-12)                                     # Eq. 36 = Eq. 32
        assert np.isclose(sa.moment_at_B_straight(p, F_t, F_l), sa.moment_at_B(p, 0.0, F_t, F_l),
                          rtol=1e-13, atol=1e-12)                                     # A.72 = A.65
        q = p.with_(phi_y=rng.uniform(-0.2, 0.2))
        assert np.isclose(sa.lateral_force_delta0(q, F_l, F_n), sa.lateral_force(q, 0.0, F_l, F_n),
                          rtol=1e-13, atol=1e-12)                                     # A.69 = Eq. 25
        assert np.isclose(sa.moment_at_B_delta0(q, F_t, F_l), sa.moment_at_B(q, 0.0, F_t, F_l),
                          rtol=1e-13, atol=1e-12)                                     # A.70 = A.65


@pytest.mark.parametrize("surface", ["hard", "carpet"])
def test_eq16_is_eq15_in_a_straight_line(surface):
    for angles in (dict(), dict(phi_x=0.1, phi_y=-0.1, sigma=0.05, L_ey=0.01)):
        p = Parameters.table_ii(surface, **angles)
        out = sa.small_angle_steady_state(p, 0.0)
        assert out["delta"] == 0
        assert np.isclose(out["F_P"], sa.push_force_straight(p), rtol=1e-14)
        assert np.isclose(out["F_P"], p.m_wc * p.g * (p.P_f * p.f_rf + p.P_r * p.f_rr), rtol=1e-14)
        back = sa.small_angle_steady_state(p.with_(v_wc=-0.8), 0.0)
        assert np.isclose(back["F_P"], -sa.push_force_straight(p), rtol=1e-14)


def test_steady_state_terms_and_shapes():
    p = Parameters.table_ii(phi_x=0.1, phi_y=0.05, b_f1=0.02)
    kappa = np.linspace(-1, 1, 21)
    out = sa.small_angle_steady_state(p, kappa)
    for key in ("delta", "F_t", "F_l", "F_n", "F_B1_D", "F_B2_D", "M_B3_D", "F_P", "M_minus_P", "b_P"):
        assert out[key].shape == kappa.shape, key
        assert np.all(np.isfinite(out[key])), key
    assert np.allclose(sum(out["F_P_terms"].values()), out["F_P"], rtol=0, atol=1e-12)
    assert np.allclose(sum(out["M_minus_P_terms"].values()), out["M_minus_P"], rtol=0, atol=1e-12)
    assert set(out["F_P_terms"]) == {"inertial", "castor", "rear_rolling"}
    assert {"M_B3_D", "b_f1_F_B1_D", "a_f1_F_B2_D", "inertial"} <= set(out["M_minus_P_terms"])
    assert np.all(out["M_minus_P_terms"]["rear_rolling"] == 0)             # |kappa| b_r1 < 1
    assert np.allclose(out["b_P"], out["M_minus_P"] / out["F_P"])
    assert np.all(out["F_l"] < 0) and np.all(out["branch"] == "trailing")
    assert np.allclose(out["M_minus_P_terms"]["inertial"], -p.m_wc * p.v_wc ** 2 * kappa * p.a_G)
    # Section V-C: the multibody delta can be passed in; the default is A.77
    again = sa.small_angle_steady_state(p, kappa, delta=sa.delta_from_kappa(p, kappa))
    assert np.array_equal(again["F_t"], out["F_t"])
    corr = sa.small_angle_steady_state(p, kappa, corrected=True)
    assert np.allclose(corr["delta"], kappa * (p.a_f1 - p.L_ex + p.L_df * p.phi_y)
                       / (1 - p.b_f1 * kappa + p.L_df * p.phi_x * kappa))
    rest = sa.small_angle_steady_state(p.with_(v_wc=0.0), 0.0)
    assert rest["F_l"] == 0 and rest["F_P"] == 0 and np.isnan(rest["b_P"])


def test_tight_turn_inner_rear_wheel_reverses():
    p = Parameters.table_ii()
    f = 0.5 * p.P_r * p.m_wc * p.g * p.f_rr
    out = sa.small_angle_steady_state(p, 5.0)                              # r_turn = 0.2 m < b_r1
    assert out["F_B1_r1"] == f and out["F_B1_r2"] == -f
    assert out["F_P_terms"]["rear_rolling"] == 0
    assert np.isclose(out["M_minus_P_terms"]["rear_rolling"], -2 * p.b_r1 * f)


def test_turn_radius_round_trip():
    p = Parameters.table_ii(phi_x=0.1, phi_y=0.1, b_f1=0.03)
    for reverse in (False, True):
        for corrected in (False, True):
            for kappa in (-0.02, 0.01):
                d = sa.delta_from_kappa(p, kappa, reverse=reverse, corrected=corrected)
                eps = d - np.pi if reverse else d
                k2 = sa.kappa_from_delta(p, d, corrected=corrected)
                assert abs(k2 / kappa - 1) < 2 * eps ** 2                 # A.77 linearises A.75
                assert np.isclose(1 / sa.r_turn_from_delta(p, d, corrected=corrected), k2)
            assert np.isclose(1 / sa.r_turn_small_delta(p, 1e-3, corrected=corrected),
                              sa.kappa_from_delta(p, 1e-3, corrected=corrected), rtol=1e-5)
    assert sa.r_turn_from_delta(p, 0.0) == np.inf and sa.r_turn_small_delta(p, 0.0) == np.inf


def test_reverse_motion_is_the_trailing_branch(exact):
    p = Parameters.table_ii(phi_x=0.1, v_wc=-0.8)
    kappa = np.array([-0.5, 0.0, 0.5])
    out = sa.small_angle_steady_state(p, kappa)
    assert np.all(np.abs(out["delta"] - np.pi) < 0.3)
    assert np.all(out["theta_dot_sign"] == 1) and np.all(out["branch"] == "trailing")
    assert np.all(out["F_l"] < 0) and out["F_B1_D"][1] > 0                # straight: pushes forward
    for k, d, F_l in zip(kappa, out["delta"], out["F_l"]):
        e = exact(p, d)
        x, y = e["r"][0] + p.a_f1, e["r"][1] + p.b_f1
        v_C = p.v_wc * np.array([1 - k * y, k * x])                        # contact point velocity
        assert v_C @ e["l"][:2] > 0 and F_l * e["l"][:2] @ v_C < 0           # F_l opposes the rolling
    lead = sa.small_angle_steady_state(p, 0.1, delta=sa.delta_from_kappa(p, 0.1))
    assert lead["theta_dot_sign"] == -1 and lead["F_l"] > 0 and lead["branch"] == "leading"


# --- (d) Appendix D and Eq. 11 -------------------------------------------------------------------
def test_A85_A86_published_numbers():
    p = Parameters.table_ii(phi_x=np.radians(6), L_ex=0.1, a_f1=0.5, L_ey=0.0)
    assert round(sa.max_height_difference(p) * 100, 2) == 2.09                 # A.85: 2.09 cm
    assert round(np.degrees(sa.pitch_difference(p)), 2) == 2.39                 # A.86 (erratum 17)
    assert np.isclose(sa.castor_height(p, np.pi / 2) - sa.castor_height(p, -np.pi / 2),
                      -sa.max_height_difference(p), rtol=1e-14)


@pytest.mark.parametrize("phi_x, L_ex, r_w", [(np.radians(6), 0.1, 0.095), (0.2, 0.05, 0.095),
                                              (-0.15, 0.03, 0.12), (0.2, 0.005, 0.095)])
def test_A82_is_the_exact_height_of_D(exact, phi_x, L_ex, r_w):
    p = Parameters.table_ii(phi_x=phi_x, L_ex=L_ex, r_w=r_w)
    for d in np.linspace(-np.pi, np.pi, 41):
        h = exact(p, d)["r"][2]              # z of C below D; C on the ground, so h = -z_D
        assert abs(sa.castor_height(p, d) - h) < 1e-12
        assert abs(sa.castor_height_slope(p, d) - exact.height_slope(p, d)) < 1e-12     # A.83


def _stationary_on_grid(p, n=19999):
    d = np.linspace(-np.pi, np.pi, n)
    g = sa.castor_height_slope(p, d)
    i = np.nonzero(np.sign(g[:-1]) * np.sign(g[1:]) < 0)[0]
    return d[i], d[np.argmin(sa.castor_height(p, d))]


def test_A84_extremes_at_plus_minus_half_pi():
    p = Parameters.table_ii(phi_x=np.radians(6), L_ex=0.1, a_f1=0.5)
    roots, argmin = _stationary_on_grid(p)
    assert np.allclose(np.sort(roots), [-np.pi / 2, np.pi / 2], atol=1e-3)
    assert np.allclose(sa.castor_height_stationary_angles(p), [-np.pi / 2, np.pi / 2])
    assert abs(argmin - np.pi / 2) < 1e-3                    # positive cant: lowest with l along b_2


def test_A84_misses_stationary_points_for_short_trail():
    """Erratum 21: with L_ex < r_w |sin phi_x| there are two more extremes (and +-pi/2 are not both
    the extremes of the range)."""
    p = Parameters.table_ii(phi_x=0.2, L_ex=0.005)
    roots, argmin = _stationary_on_grid(p)
    want = sa.castor_height_stationary_angles(p)
    assert len(want) == 4 and np.allclose(np.sort(roots), want, atol=1e-3)
    assert np.allclose(sa.castor_height_slope(p, want), 0, atol=1e-15)
    assert abs(argmin - np.pi / 2) > 0.5                     # the lowest point is not at pi/2 any more


@pytest.mark.parametrize("phi_x, phi_y", [(0.1, 0.0), (0.0, 0.15), (-0.12, 0.08), (0.2, -0.2)])
def test_eq11_preferred_direction(exact, phi_x, phi_y):
    """With sigma = L_ey = 0 (and L_ex > r_w sin(tilt)), l at the lowest D is Eq. 11's l_pref."""
    p = Parameters.table_ii(phi_x=phi_x, phi_y=phi_y)
    d = sa.preferred_swivel_angle(p)
    e = exact(p, d)
    assert np.allclose(e["l"], sa.preferred_direction(p), rtol=0, atol=1e-12)
    assert abs(exact.height_slope(p, d)) < 1e-13
    grid = np.linspace(-np.pi, np.pi, 721)
    assert e["r"][2] <= min(exact(p, x)["r"][2] for x in grid) + 1e-15
