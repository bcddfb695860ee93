"""The thesis's small-angle steady-state approximation (Section III, Appendices B, C, D).

These are the formulas behind the thesis's 'x' markers: first order in the cant, rake and bank angles
(phi_x, phi_y, sigma; Assumption 14), exact in the swivel angle delta, for a massless castor (Assumption 15)
in uniform circular motion (Assumptions 12, 13). Conventions are those of docs/conventions.md: z down,
yaw and moments about b_3 (down), positive kappa = 1/r_turn is a right turn, ``F_C = F_l l + F_t t + F_n n``
with ``F_n = P_f m_wc g > 0`` and the *signed* rolling resistance ``F_l = -sgn(theta_dot) P_f m_wc g f_rf``.

Which formulas
--------------
The functions implement the formulas **as printed**, because the studies compare against the thesis's
plotted 'x' markers, with the sign and index corrections of docs/errata.md applied:
rolling resistance opposes each wheel's own rolling direction (erratum 7), Eq. 16 with P_f and P_r in
their places (erratum 4), ``B R_C`` of Eq. 28 without the spurious transpose of A.56/A.57 (erratum 22),
``a_f1 F_B2,D`` in A.54/A.65, not ``F_B1,f2`` (erratum 23), the arc tangent in A.86 (erratum 17), and
Appendix D's stationary points complete (erratum 21). `first_order_expansion` re-derives every formula
from the exact kinematics (docs/conventions.md; mechanics/kinematics.py) and shows that one printed formula is
*not* first-order correct: the turn radius A.75-A.77 lacks the rake term ``L_df phi_y cos(delta)``
(erratum 20). With ``corrected=True`` the functions that depend on it (`kappa_from_delta`,
`r_turn_from_delta`, `r_turn_small_delta`, `delta_from_kappa` and so `small_angle_steady_state` when
delta is not given) use the first-order-correct version. Nothing else needs a correction: Eqs. 25-34
(A.49-A.53, A.63, A.64) agree with the true first-order expansion. A.52 and A.53 keep some products of
first-order terms (second order, and incomplete at second order); they are kept as printed.

Swivel-moment model: Eq. 23 (ground force at the geometric contact point, no rolling-resistance couple).
The multibody model adds the couple F_l rho (docs/physics.md, section 1); it is not part of these
formulas.

Reverse motion (v_wc < 0)
-------------------------
A.77 is the forward (trailing, delta near 0) branch; the thesis notes the backward solution is lost.
Nothing else in Sections III and Appendix B assumes delta small, so reverse motion is handled with the
same formulas on the castor's reverse trailing branch, ``delta = pi + epsilon`` (the wheel trails ahead
of the stem, relative to the chair, because the chair moves backwards): linearising A.75 about pi gives
``epsilon = (L_ex + a_f1 [+ L_df phi_y]) kappa / (1 - b_f1 kappa + L_df phi_x kappa)``, i.e. A.77 with
``L_ex -> -L_ex``. delta is returned unwrapped (near pi). The sign of the rolling resistance is that of
the castor's own rolling rate, ``sgn(theta_dot) = sgn(v_C . l)`` with v_C the velocity of the contact
point in the uniform motion (`castor_rolling_sign`): on either trailing branch theta_dot > 0, so F_l < 0
(it points along -l, which is *forward* in B when delta is near pi: it opposes the backward motion).
F_l flips sign only on a *leading* branch (e.g. delta near 0 while reversing), which is what happens
when a delta of that branch is passed in.

Rear wheels: rolling resistance ``(P_r/2) m_wc g f_rr`` each, opposing their own forward speed
``v_wc (1 -/+ b_r1 kappa)`` (r1 right, r2 left). For ``|kappa| b_r1 < 1`` both have the sign of v_wc and
their moments about G cancel (Assumption 5, which Eq. 21 relies on); in a tighter turn the inner wheel
rolls backwards and M'_{-P} gets a fifth term ``b_r1 (F_B1,r2 - F_B1,r1)`` (key "rear_rolling", zero
otherwise), as in the multibody model.

All functions are plain numpy and broadcast over arrays. The formula functions also accept sympy
expressions for delta and a namespace of sympy symbols for the parameters (attribute names of
`Parameters`), which is how `first_order_expansion` checks the very same code against the exact
kinematics.
"""
from __future__ import annotations

import functools
from types import SimpleNamespace

import numpy as np

from ..parameters import Parameters

__all__ = [
    "delta_from_kappa", "kappa_from_delta", "r_turn_from_delta", "r_turn_small_delta",
    "contact_position_D", "contact_position_D_A46", "contact_position_B", "contact_force_D",
    "contact_force_B", "lateral_force_coefficients", "swivel_moment", "lateral_force",
    "castor_forces_B", "moment_coefficients", "moment_at_D", "moment_at_B",
    "lateral_force_straight", "lateral_force_delta0", "moment_at_D_straight", "moment_at_B_delta0",
    "moment_at_B_straight", "normal_force", "longitudinal_force", "castor_rolling_sign",
    "rear_rolling_forces", "push_force_terms", "moment_terms", "push_location", "push_force_straight",
    "lateral_trail_eq37", "preferred_direction", "preferred_swivel_angle", "castor_height",
    "castor_height_slope", "castor_height_stationary_angles", "max_height_difference",
    "pitch_difference", "small_angle_steady_state", "first_order_expansion",
]


# --- helpers -----------------------------------------------------------------------------------
def _is_symbolic(x) -> bool:
    return type(x).__module__.startswith("sympy")


def _lib(*xs):
    """numpy, or sympy when any argument is a sympy object (so the formulas can be checked symbolically)."""
    if any(_is_symbolic(x) for x in xs):
        import sympy
        return sympy
    return np


def _cs(delta):
    lib = _lib(delta)
    return lib.cos(delta), lib.sin(delta)


def _C(p, c, s):
    """C = phi_y cos(delta) - phi_x sin(delta) (A.46): the first-order swivel-axis component along l,
    d3 . l (B triad)."""
    return p.phi_y * c - p.phi_x * s


def _sign(x):
    return np.sign(np.asarray(x, float))


def _divide_or_inf(num, den):
    """num / den, and a signed inf (no warning) where den = 0 (the sign of +-0 counts)."""
    num, den = np.broadcast_arrays(np.asarray(num, float), np.asarray(den, float))
    out = np.array(np.copysign(np.inf, num) * np.copysign(1.0, den), dtype=float)
    return np.divide(num, den, out=out, where=den != 0)


# --- Appendix C: turn radius and swivel angle --------------------------------------------------
def _wheelbase_along_l(p, delta, corrected):
    """r_C/B . l to first order: a_f1 cos + b_f1 sin - L_ex - L_df phi_x sin (+ L_df phi_y cos if
    corrected)."""
    c, s = _cs(delta)
    out = p.a_f1 * c + p.b_f1 * s - p.L_ex - p.L_df * p.phi_x * s
    return out + p.L_df * p.phi_y * c if corrected else out


def kappa_from_delta(p, delta, *, corrected=False):
    """A.75 written as a curvature, kappa = 1/r_turn = sin(delta) / (a_f1 cos(delta) + b_f1 sin(delta)
    - L_ex - L_df phi_x sin(delta)); finite (zero) at delta = 0. Valid for any delta (small phi only).

    corrected=True adds the rake term L_df phi_y cos(delta) to the denominator (erratum 20): the exact
    first-order relation is kappa = (l . b_2) / (r_C/B . l)."""
    return _cs(delta)[1] / _wheelbase_along_l(p, delta, corrected)


def r_turn_from_delta(p, delta, *, corrected=False):
    """A.75: r_turn = -(L_ex - a_f1 cos(delta) - b_f1 sin(delta) + L_df phi_x sin(delta)) / sin(delta).

    Infinite (signed inf, no warning) where sin(delta) = 0. corrected: see `kappa_from_delta`."""
    num = _wheelbase_along_l(p, delta, corrected)
    s = _cs(delta)[1]
    if _lib(delta, num) is not np:
        return num / s
    return _divide_or_inf(num, s)


def r_turn_small_delta(p, delta, *, corrected=False):
    """A.76: r_turn = -(L_ex - a_f1 - b_f1 delta + L_df delta phi_x) / delta (A.75 with delta small).
    corrected=True adds L_df phi_y to the numerator's a_f1 (erratum 20)."""
    num = p.a_f1 - p.L_ex + (p.b_f1 - p.L_df * p.phi_x) * delta
    if corrected:
        num = num + p.L_df * p.phi_y
    if _lib(delta, num) is not np:
        return num / delta
    return _divide_or_inf(num, delta)


def delta_from_kappa(p, kappa, *, reverse=False, corrected=False):
    """A.77 with kappa = 1/r_turn: delta = -(L_ex - a_f1) kappa / (1 - b_f1 kappa + L_df phi_x kappa).

    reverse=True: the reverse trailing branch, delta = pi + (L_ex + a_f1) kappa / (1 - b_f1 kappa
    + L_df phi_x kappa) (A.75 linearised about delta = pi; see the module docstring).
    corrected=True: a_f1 -> a_f1 + L_df phi_y in the numerator (erratum 20)."""
    arm = p.a_f1 + (p.L_df * p.phi_y if corrected else 0.0)
    den = 1 - p.b_f1 * kappa + p.L_df * p.phi_x * kappa
    if reverse:
        lib = _lib(kappa, den)
        return lib.pi + (arm + p.L_ex) * kappa / den
    return (arm - p.L_ex) * kappa / den


# --- Appendix B: contact point and contact force -----------------------------------------------
def contact_position_D(p, delta):
    """A.49: r_C/D in triad D to first order in (phi_x, phi_y, sigma); returns (x, y, z) components."""
    c, s = _cs(delta)
    C = _C(p, c, s)
    return (p.r_w * p.sigma * s - p.L_ey * s - p.L_ex * c - p.r_w * c * C,
            p.L_ey * c - p.L_ex * s - p.r_w * p.sigma * c - p.r_w * s * C,
            p.L_df + p.r_w + p.L_ey * p.sigma + 0 * c)


def contact_position_D_A46(p, delta):
    """A.46 as printed, with A = 1/sqrt(B^2 + C^2), B = phi_x sigma cos + phi_y sigma sin - 1,
    C = phi_y cos - phi_x sin (kept for the first-order check; A.49 is what the formulas use)."""
    c, s = _cs(delta)
    lib = _lib(delta, p.phi_x)
    B = p.phi_x * p.sigma * c + p.phi_y * p.sigma * s - 1
    C = _C(p, c, s)
    A = 1 / lib.sqrt(B ** 2 + C ** 2)
    return (-p.L_ex * c - p.L_ey * s - A * C * p.r_w * c - A * B * p.r_w * p.sigma * s,
            p.L_ey * c - p.L_ex * s - A * C * p.r_w * s + A * B * p.r_w * p.sigma * c,
            p.L_df + p.L_ey * p.sigma - A * B * p.r_w)


def contact_position_B(p, delta):
    """A.63: r_C/D in triad B to first order; returns (x, y, z) components (z down)."""
    c, s = _cs(delta)
    return (p.L_df * p.phi_y + p.phi_y * p.r_w - p.L_ex * c - p.L_ey * s + p.r_w * p.sigma * s
            - p.phi_y * p.r_w * c ** 2 + p.phi_x * p.r_w * c * s,
            p.L_ey * c - p.L_df * p.phi_x - p.L_ex * s - p.r_w * p.sigma * c - p.phi_x * p.r_w * c ** 2
            - p.phi_y * p.r_w * c * s,
            p.L_df + p.r_w + p.L_ey * p.sigma + p.L_ex * p.phi_y * c + p.L_ey * p.phi_x * c
            + p.L_ey * p.phi_y * s - p.L_ex * p.phi_x * s)


def contact_force_D(p, delta, F_t, F_l, F_n):
    """A.51: the ground force on the castor, F_C = F_l l + F_t t + F_n n, in triad D to first order."""
    c, s = _cs(delta)
    return (p.phi_y * F_n + F_l * c - F_t * s,
            F_t * c - p.phi_x * F_n + F_l * s,
            p.phi_y * (F_l * c - F_t * s) - F_n - p.phi_x * (F_t * c + F_l * s))


def contact_force_B(delta, F_t, F_l, F_n):
    """Eq. 29 (A.58) with Eq. 28: F_C in triad B, l = (cos, sin, 0), t = (-sin, cos, 0), n = (0, 0, -1)."""
    c, s = _cs(delta)
    return F_l * c - F_t * s, F_t * c + F_l * s, -F_n + 0 * c


def lateral_force_coefficients(p, delta):
    """Eqs. 26, 27 (A and B of A.52): A_1 = -(r_C/D)_y, B_1 = -(r_C/D)_x of A.49. Returns (A_1, B_1)."""
    c, s = _cs(delta)
    C = _C(p, c, s)
    A1 = p.L_ex * s - p.L_ey * c + p.r_w * p.sigma * c + p.r_w * s * C
    B1 = p.L_ex * c + p.L_ey * s - p.r_w * p.sigma * s + p.r_w * c * C
    return A1, B1


def swivel_moment(p, delta, F_t, F_l, F_n):
    """A.52: M_D3 = (r_C/D x F_C) . d_3 = A_1 (phi_y F_n + F_l cos - F_t sin) - B_1 (F_t cos - phi_x F_n
    + F_l sin); zero in the steady state of a massless castor (Eq. 23)."""
    c, s = _cs(delta)
    A1, B1 = lateral_force_coefficients(p, delta)
    return A1 * (p.phi_y * F_n + F_l * c - F_t * s) - B1 * (F_t * c - p.phi_x * F_n + F_l * s)


def lateral_force(p, delta, F_l, F_n):
    """Eq. 25 (A.53): F_t = (A_1 (phi_y F_n + F_l cos) + B_1 (phi_x F_n - F_l sin)) / (B_1 cos + A_1 sin).
    The denominator is L_ex + r_w (phi_y cos - phi_x sin)."""
    c, s = _cs(delta)
    A1, B1 = lateral_force_coefficients(p, delta)
    return (A1 * (p.phi_y * F_n + F_l * c) + B1 * (p.phi_x * F_n - F_l * s)) / (B1 * c + A1 * s)


def castor_forces_B(delta, F_t, F_l):
    """Eqs. 30, 31 (A.59, A.60): the castor's force on the chair at D, (F_B1,D, F_B2,D)."""
    c, s = _cs(delta)
    return F_l * c - F_t * s, F_t * c + F_l * s


def moment_coefficients(p, delta):
    """Eqs. 33, 34 (A and B of A.64). A_2 = r_C/D . l = -L_ex + L_df (phi_y cos - phi_x sin).
    Returns (A_2, B_2)."""
    c, s = _cs(delta)
    A2 = -p.L_ex + p.L_df * p.phi_y * c - p.L_df * p.phi_x * s
    B2 = (p.r_w * p.sigma - p.L_ey + p.phi_x * p.r_w * c + p.phi_y * p.r_w * s + p.L_df * p.phi_x * c
          + p.L_df * p.phi_y * s)
    return A2, B2


def moment_at_D(p, delta, F_t, F_l):
    """Eq. 32 (A.64; Section III cites A.67, which is the F_l-small case): M_B3,D = F_t A_2 + F_l B_2,
    the castor's moment on the chair about D along b_3 (A.55)."""
    A2, B2 = moment_coefficients(p, delta)
    return F_t * A2 + F_l * B2


def moment_at_B(p, delta, F_t, F_l):
    """A.65 (A.54 with the index typo fixed): M_B3,B = M_B3,D - b_f1 F_B1,D + a_f1 F_B2,D."""
    F1, F2 = castor_forces_B(delta, F_t, F_l)
    return moment_at_D(p, delta, F_t, F_l) - p.b_f1 * F1 + p.a_f1 * F2


# --- Section III-D, Appendix B-C: special cases ------------------------------------------------
def lateral_force_straight(p, F_l, F_n):
    """Eq. 35 (A.71), delta = 0 and phi_y = 0: F_t = -(F_l (L_ey - r_w sigma) - L_ex phi_x F_n) / L_ex."""
    return -(F_l * (p.L_ey - p.r_w * p.sigma) - p.L_ex * p.phi_x * F_n) / p.L_ex


def lateral_force_delta0(p, F_l, F_n):
    """A.69, delta = 0: F_t = -((F_l + phi_y F_n)(L_ey - r_w sigma) - phi_x F_n (L_ex + phi_y r_w))
    / (L_ex + phi_y r_w)."""
    den = p.L_ex + p.phi_y * p.r_w
    return -((F_l + p.phi_y * F_n) * (p.L_ey - p.r_w * p.sigma) - p.phi_x * F_n * den) / den


def moment_at_D_straight(p, F_t, F_l):
    """Eq. 36, delta = 0 and phi_y = 0, about D: M_B3,D = F_l (L_df phi_x - L_ey + phi_x r_w + r_w sigma)
    - F_t L_ex."""
    return F_l * (p.L_df * p.phi_x - p.L_ey + p.phi_x * p.r_w + p.r_w * p.sigma) - F_t * p.L_ex


def moment_at_B_delta0(p, F_t, F_l):
    """A.70, delta = 0, about **B** (A.65 at delta = 0; printed as M_B3): F_l (L_df phi_x - b_f1 - L_ey
    + phi_x r_w + r_w sigma) + F_t (a_f1 - L_ex + L_df phi_y)."""
    return (F_l * (p.L_df * p.phi_x - p.b_f1 - p.L_ey + p.phi_x * p.r_w + p.r_w * p.sigma)
            + F_t * (p.a_f1 - p.L_ex + p.L_df * p.phi_y))


def moment_at_B_straight(p, F_t, F_l):
    """A.72, delta = 0 and phi_y = 0, about B: F_l (L_df phi_x - b_f1 - L_ey + phi_x r_w + r_w sigma)
    - F_t (L_ex - a_f1). (Eq. 36 is the same case about D.)"""
    return (F_l * (p.L_df * p.phi_x - p.b_f1 - p.L_ey + p.phi_x * p.r_w + p.r_w * p.sigma)
            - F_t * (p.L_ex - p.a_f1))


def lateral_trail_eq37(p):
    """Eq. 37: the lateral trail L_ey = r_w sigma for which F_l does not enter F_t in a straight line."""
    return p.r_w * p.sigma


# --- Section II-C, III-A/B: loads, rolling resistance, caregiver -------------------------------
def normal_force(p):
    """Eq. 6: F_n = F_B3,D = P_f m_wc g (> 0, pushes the castor up)."""
    return p.P_f * p.m_wc * p.g


def longitudinal_force(p, rolling_sign):
    """Eq. 10 with erratum 7: F_l = -sgn(theta_dot) P_f m_wc g f_rf (negative when rolling forward)."""
    return -rolling_sign * p.P_f * p.m_wc * p.g * p.f_rf


def castor_rolling_sign(p, kappa, delta, v_wc=None):
    """sgn(theta_dot) in the uniform motion: sgn(v_C . l), with v_C = v_wc (1 - kappa y_C, kappa x_C) the
    velocity of the contact point (B, first order: A.61, A.63) and l = (cos, sin) (Eq. 28)."""
    v = p.v_wc if v_wc is None else v_wc
    c, s = _cs(delta)
    x, y, _ = contact_position_B(p, delta)
    return _sign(v * ((1 - kappa * (y + p.b_f1)) * c + kappa * (x + p.a_f1) * s))


def rear_rolling_forces(p, kappa, v_wc=None):
    """Eq. 9 with erratum 7, per wheel: F_B1,ri = -sgn(v_ri) (P_r/2) m_wc g f_rr with the wheel's own
    forward speed v_r1 = v_wc (1 - b_r1 kappa) (right), v_r2 = v_wc (1 + b_r1 kappa) (left).
    Returns (F_B1,r1, F_B1,r2)."""
    v = p.v_wc if v_wc is None else v_wc
    f = 0.5 * (1 - p.P_f) * p.m_wc * p.g * p.f_rr
    return -_sign(v * (1 - p.b_r1 * kappa)) * f, -_sign(v * (1 + p.b_r1 * kappa)) * f


def push_force_terms(p, kappa, F_B1_D, v_wc=None):
    """Eq. 15 term by term: F_P = -m_wc a_G zeta_dot^2 - F_B1,D - sum F_B1,ri, zeta_dot = v_wc kappa (Eq. 12).
    Returns {"inertial", "castor", "rear_rolling"}."""
    v = p.v_wc if v_wc is None else v_wc
    r1, r2 = rear_rolling_forces(p, kappa, v)
    return {"inertial": -p.m_wc * p.a_G * (v * kappa) ** 2 + 0 * F_B1_D,
            "castor": -F_B1_D + 0 * kappa,
            "rear_rolling": -(r1 + r2) + 0 * F_B1_D}


def moment_terms(p, kappa, M_B3_D, F_B1_D, F_B2_D, v_wc=None):
    """Eq. 21 term by term: M'_{-P} = M_B3,D - b_f1 F_B1,D + a_f1 F_B2,D - m_wc zeta_dot^2 r_turn a_G,
    with zeta_dot^2 r_turn = v_wc^2 kappa (finite at kappa = 0). Keys: "M_B3_D", "b_f1_F_B1_D" (the value
    -b_f1 F_B1,D), "a_f1_F_B2_D", "inertial", and "rear_rolling" = b_r1 (F_B1,r2 - F_B1,r1), zero unless
    |kappa| b_r1 > 1 (then the inner rear wheel rolls backwards; see the module docstring)."""
    v = p.v_wc if v_wc is None else v_wc
    r1, r2 = rear_rolling_forces(p, kappa, v)
    zero = 0 * (M_B3_D + F_B1_D + F_B2_D + kappa)
    return {"M_B3_D": M_B3_D + zero, "b_f1_F_B1_D": -p.b_f1 * F_B1_D + zero,
            "a_f1_F_B2_D": p.a_f1 * F_B2_D + zero, "inertial": -p.m_wc * v ** 2 * kappa * p.a_G + zero,
            "rear_rolling": p.b_r1 * (r2 - r1) + zero}


def push_location(M_minus_P, F_P):
    """Eq. 22: b_P = M'_{-P} / F_P (no free moment needed); nan where F_P = 0."""
    M, F = np.broadcast_arrays(np.asarray(M_minus_P, float), np.asarray(F_P, float))
    return np.divide(M, F, out=np.full(M.shape, np.nan), where=F != 0)


def push_force_straight(p, v_wc=None):
    """Eq. 16 corrected (erratum 4): F_P = m_wc g (P_f f_rf + P_r f_rr) in a straight line forward;
    -m_wc g (...) in reverse (the castor on its reverse trailing branch), 0 at rest."""
    v = p.v_wc if v_wc is None else v_wc
    return _sign(v) * p.m_wc * p.g * (p.P_f * p.f_rf + (1 - p.P_f) * p.f_rr)


# --- Section II-D and Appendix D: preferred direction and height of D --------------------------
def preferred_direction(p):
    """Eq. 11: l_pref = -(d_3 - (d_3 . n) n) / |...|, in B: (-sin phi_y cos phi_x, sin phi_x, 0) / norm.

    Valid for sigma = L_ey = 0 and (erratum 21) a trail L_ex > r_w sin(alpha), alpha the tilt of d_3
    from the vertical (cos alpha = cos phi_x cos phi_y); undefined (nan) for an upright axis."""
    v = np.array([-np.sin(p.phi_y) * np.cos(p.phi_x), np.sin(p.phi_x), 0.0])
    norm = np.hypot(v[0], v[1])
    return v / norm if norm > 0 else np.full(3, np.nan)


def preferred_swivel_angle(p):
    """The swivel angle at which l = l_pref of Eq. 11 (sigma = 0): delta = atan2(sin phi_x cos phi_y,
    -sin phi_y) (the spin axis s is then perpendicular to l_pref). nan for an upright axis."""
    if p.phi_x == 0 and p.phi_y == 0:
        return np.nan
    return float(np.arctan2(np.sin(p.phi_x) * np.cos(p.phi_y), -np.sin(p.phi_y)))


def _check_pure_cant(p):
    if p.phi_y != 0 or p.L_ey != 0 or p.sigma != 0:
        raise ValueError("A.82-A.85 hold for phi_y = L_ey = sigma = 0 only (pure cant); got "
                         f"phi_y = {p.phi_y}, L_ey = {p.L_ey}, sigma = {p.sigma}")


def castor_height(p, delta):
    """A.82: height of D above the ground (= -z_D), exact for phi_y = L_ey = sigma = 0:
    h = L_df cos(phi_x) + r_w sqrt(cos(phi_x)^2 + sin(delta)^2 sin(phi_x)^2) - L_ex sin(delta) sin(phi_x)."""
    _check_pure_cant(p)
    cx, sx, s = np.cos(p.phi_x), np.sin(p.phi_x), np.sin(delta)
    return p.L_df * cx + p.r_w * np.sqrt(cx ** 2 + s ** 2 * sx ** 2) - p.L_ex * s * sx


def castor_height_slope(p, delta):
    """A.83: dh/ddelta = r_w cos sin sin(phi_x)^2 / sqrt(cos(phi_x)^2 + sin^2 sin(phi_x)^2)
    - L_ex cos sin(phi_x)."""
    _check_pure_cant(p)
    cx, sx, c, s = np.cos(p.phi_x), np.sin(p.phi_x), np.cos(delta), np.sin(delta)
    return p.r_w * c * s * sx ** 2 / np.sqrt(cx ** 2 + s ** 2 * sx ** 2) - p.L_ex * c * sx


def castor_height_stationary_angles(p):
    """Zeros of A.83 in (-pi, pi]. A.84 lists delta = +-pi/2 (or phi_x = 0); that is complete only when
    |L_ex| >= r_w |sin phi_x|. Otherwise (erratum 21) there are two more, where
    sin(delta) = L_ex cos(phi_x) / (sin(phi_x) sqrt(r_w^2 - L_ex^2)). Returns a sorted array."""
    _check_pure_cant(p)
    if p.phi_x == 0:
        raise ValueError("phi_x = 0: the height of D does not depend on delta (every delta is stationary)")
    out = [-np.pi / 2, np.pi / 2]
    if abs(p.L_ex) < p.r_w * abs(np.sin(p.phi_x)):
        s0 = p.L_ex * np.cos(p.phi_x) / (np.sin(p.phi_x) * np.sqrt(p.r_w ** 2 - p.L_ex ** 2))
        d0 = float(np.arcsin(s0))
        out += [d0, float(np.pi - d0 if d0 >= 0 else -np.pi - d0)]
    return np.sort(np.array(out))


def max_height_difference(p):
    """A.85: Delta h_max = |h(pi/2) - h(-pi/2)| = 2 L_ex |sin(phi_x)| (the range of h when A.84 holds)."""
    return 2 * abs(p.L_ex * np.sin(p.phi_x))


def pitch_difference(p):
    """A.86 with erratum 17: zeta_y = arctan(Delta h_max / a_f1), in rad."""
    return float(np.arctan(max_height_difference(p) / p.a_f1))


# --- entry point ------------------------------------------------------------------------------
def small_angle_steady_state(params: Parameters, kappa, delta=None, *, corrected=False) -> dict:
    """The small-angle steady state at curvature(s) kappa = 1/r_turn (params.r_turn is not used).

    delta: the swivel angle(s); default A.77 (the trailing branch for the sign of params.v_wc; see the
    module docstring), or pass the multibody delta as in Section V-C. Arrays broadcast.
    corrected: use the first-order-correct A.77 (erratum 20) for the default delta.

    Returns arrays: kappa, delta, theta_dot_sign, branch ("trailing"/"leading"), F_n, F_l, F_t (Eq. 25),
    F_B1_D, F_B2_D (Eqs. 30, 31), M_B3_D (Eq. 32), F_B1_r1, F_B1_r2 (Eq. 9), F_P (Eq. 15), M_minus_P
    (Eq. 21), M_prime_P (= -M_minus_P, Eq. 19), b_P (Eq. 22, nan where F_P = 0), F_rear_lateral (Eq. 17),
    and the term breakdowns F_P_terms {"inertial", "castor", "rear_rolling"} and M_minus_P_terms
    {"M_B3_D", "b_f1_F_B1_D", "a_f1_F_B2_D", "inertial", "rear_rolling"}.
    """
    p = params
    kappa = np.asarray(kappa, float)
    v = p.v_wc
    if delta is None:
        delta = delta_from_kappa(p, kappa, reverse=v < 0, corrected=corrected)
    kappa, delta = np.broadcast_arrays(kappa, np.asarray(delta, float))
    kappa, delta = kappa.copy(), delta.copy()
    sign = castor_rolling_sign(p, kappa, delta, v)
    F_n = normal_force(p) + 0 * kappa
    F_l = longitudinal_force(p, sign)
    F_t = lateral_force(p, delta, F_l, F_n)
    F_B1_D, F_B2_D = castor_forces_B(delta, F_t, F_l)
    M_B3_D = moment_at_D(p, delta, F_t, F_l)
    r1, r2 = rear_rolling_forces(p, kappa, v)
    F_P_terms = push_force_terms(p, kappa, F_B1_D, v)
    M_terms = moment_terms(p, kappa, M_B3_D, F_B1_D, F_B2_D, v)
    F_P = sum(F_P_terms.values())
    M_minus_P = sum(M_terms.values())
    return {
        "kappa": kappa, "delta": delta, "theta_dot_sign": sign,
        "branch": np.where(sign > 0, "trailing", "leading"),
        "F_n": F_n, "F_l": F_l, "F_t": F_t, "F_B1_D": F_B1_D, "F_B2_D": F_B2_D, "M_B3_D": M_B3_D,
        "F_B1_r1": r1 + 0 * kappa, "F_B1_r2": r2 + 0 * kappa,
        "F_P": F_P, "M_minus_P": M_minus_P, "M_prime_P": -M_minus_P, "b_P": push_location(M_minus_P, F_P),
        "F_rear_lateral": p.m_wc * v ** 2 * kappa - F_B2_D,
        "F_P_terms": F_P_terms, "M_minus_P_terms": M_terms,
    }


# --- sympy: the first-order expansion of the exact kinematics ----------------------------------
@functools.lru_cache(maxsize=None)
def first_order_expansion() -> dict:
    """Re-derive Appendix B/C to first order from the exact kinematics, and compare with the printed
    formulas (this module's functions evaluated on sympy symbols).

    Exact vectors as in mechanics/kinematics.py, in triad D (zeta_z = 0, so B = N): R_BD = Ry(phi_y) Rx(phi_x),
    R_DF = Rz(delta) Rx(sigma), n = R_BD^T (0, 0, -1), s = R_DF e_2, l = (n x s)/|n x s| (A.13),
    t = l x n (A.14), r_C/A = r_w l x s = r_w ((n.s) s - n)/|n x s| (A.22; |n x s| = sqrt(1 - (n.s)^2)),
    r_C/D = (0, 0, L_df) + R_DF (-L_ex, L_ey, 0) + r_C/A (A.20, A.21 erratum 3, A.23).
    The angles are scaled by epsilon and each quantity is replaced by f(0) + epsilon f'(0) (then
    epsilon = 1). Products (moments) are truncated to first order after multiplying first-order factors,
    which is exact at first order.

    Returns {"symbols": namespace, "true": {name: expr}, "printed": {name: expr},
    "diff": {name: simplified first-order(true) - first-order(printed)}} for the names
    r_CD_D (A.49), r_CD_D_A46 (A.46), F_C_D (A.51), F_C_D_A50 (A.50), M_D3 (A.52), F_t (A.53, Eq. 25),
    r_CD_B (A.63), F_C_B (Eq. 29/A.58), F_C_B_A57 (A.57 with its transpose), M_B3_D (A.64, Eq. 32),
    M_B3_B (A.65), l_dot_b2 and r_CB_dot_l (the numerator and denominator of A.75), C_D_height
    (z-row of A.49, used by Eq. 38). Vector entries are sympy Matrices.
    """
    import sympy as sp

    eps = sp.Symbol("epsilon")
    names = "phi_x phi_y sigma L_ex L_ey L_df r_w a_f1 b_f1"
    sym = SimpleNamespace(**{n: sp.Symbol(n, real=True) for n in names.split()})
    delta = sp.Symbol("delta", real=True)
    F_l, F_t, F_n = sp.symbols("F_l F_t F_n", real=True)
    sym.delta, sym.F_l, sym.F_t, sym.F_n, sym.epsilon = delta, F_l, F_t, F_n, eps
    small = {sym.phi_x: eps * sym.phi_x, sym.phi_y: eps * sym.phi_y, sym.sigma: eps * sym.sigma}

    def rot(axis, a):
        c, s = sp.cos(a), sp.sin(a)
        return {"x": sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]]),
                "y": sp.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
                "z": sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]

    def first(e):
        """f(0) + f'(0) for angles scaled by epsilon (result at epsilon = 1)."""
        if isinstance(e, sp.MatrixBase):
            return e.applyfunc(first)
        return sp.expand(e.subs(eps, 0) + sp.diff(e, eps).subs(eps, 0))

    def first_printed(e):
        if isinstance(e, (tuple, list)):
            return sp.Matrix([first_printed(x) for x in e])
        return first(sp.sympify(e).subs(small, simultaneous=True))

    R_BD = rot("y", eps * sym.phi_y) * rot("x", eps * sym.phi_x)
    R_DF = rot("z", delta) * rot("x", eps * sym.sigma)
    n = R_BD.T * sp.Matrix([0, 0, -1])
    s = R_DF[:, 1]
    ns = n.dot(s)
    norm = sp.sqrt(1 - ns ** 2)
    l = n.cross(s) / norm
    t = l.cross(n)
    r_CD = sp.Matrix([0, 0, sym.L_df]) + R_DF * sp.Matrix([-sym.L_ex, sym.L_ey, 0]) \
        + sym.r_w * (ns * s - n) / norm
    F_C = F_l * l + F_t * t + F_n * n
    r_D, F_D = first(r_CD), first(F_C)
    r_B, F_B, l_B = first(R_BD * r_CD), first(R_BD * F_C), first(R_BD * l)
    M_D3 = first(r_D.cross(F_D)[2].subs(small, simultaneous=True))
    M_B3_D = first(r_B.cross(F_B)[2].subs(small, simultaneous=True))
    r_CB = r_B + sp.Matrix([sym.a_f1, sym.b_f1, 0])
    M_B3_B = first(r_CB.cross(F_B)[2].subs(small, simultaneous=True))
    a, b = M_D3.subs(F_t, 0), sp.diff(M_D3, F_t)       # M_D3 = a + b F_t (linear in F_t)
    F_t_true = first((-a / b).subs(small, simultaneous=True))
    true = {
        "r_CD_D": r_D, "r_CD_D_A46": r_D, "F_C_D": F_D, "F_C_D_A50": F_D, "M_D3": M_D3, "F_t": F_t_true,
        "r_CD_B": r_B, "F_C_B": F_B, "F_C_B_A57": F_B, "M_B3_D": M_B3_D, "M_B3_B": M_B3_B,
        "l_dot_b2": l_B[1], "r_CB_dot_l": first((r_CB[0] * l_B[0] + r_CB[1] * l_B[1]).subs(
            small, simultaneous=True)),
        "C_D_height": r_D[2],
    }
    c, sn = sp.cos(delta), sp.sin(delta)
    F_C_B_A57 = sp.Matrix([[c, -sn, 0], [sn, c, 0], [0, 0, 1]]).T * sp.Matrix([F_l, F_t, -F_n])
    F_C_D_A50 = list(contact_force_D(sym, delta, F_t, F_l, F_n))
    F_C_D_A50[1] += sym.phi_y * sym.phi_x * (F_l * c - F_t * sn)
    printed = {
        "r_CD_D": contact_position_D(sym, delta), "r_CD_D_A46": contact_position_D_A46(sym, delta),
        "F_C_D": contact_force_D(sym, delta, F_t, F_l, F_n), "F_C_D_A50": tuple(F_C_D_A50),
        "M_D3": swivel_moment(sym, delta, F_t, F_l, F_n), "F_t": lateral_force(sym, delta, F_l, F_n),
        "r_CD_B": contact_position_B(sym, delta), "F_C_B": contact_force_B(delta, F_t, F_l, F_n),
        "F_C_B_A57": tuple(F_C_B_A57), "M_B3_D": moment_at_D(sym, delta, F_t, F_l),
        "M_B3_B": moment_at_B(sym, delta, F_t, F_l),
        "l_dot_b2": sn, "r_CB_dot_l": _wheelbase_along_l(sym, delta, corrected=False),
        "C_D_height": -sym.L_df + sym.r_w + sym.L_ey * sym.sigma,              # Eq. 38 as printed
    }
    diff = {}
    for key in true:
        d = true[key] - first_printed(printed[key])
        diff[key] = d.applyfunc(_trig_reduce) if isinstance(d, sp.MatrixBase) else _trig_reduce(d)
    return {"symbols": sym, "true": true, "printed": printed, "diff": diff}


def _trig_reduce(e):
    """Simplify a polynomial/rational expression in sin(delta), cos(delta) using sin^2 + cos^2 = 1."""
    import sympy as sp
    e = sp.together(sp.expand(e))
    num, den = sp.fraction(e)
    num = sp.expand(num)
    if num == 0:
        return sp.Integer(0)
    delta = sp.Symbol("delta", real=True)
    S, C = sp.Dummy("S"), sp.Dummy("C")
    poly = num.subs({sp.sin(delta): S, sp.cos(delta): C})
    _, rem = sp.reduced(sp.expand(poly), [S ** 2 + C ** 2 - 1], S, C)
    rem = sp.expand(rem).subs({S: sp.sin(delta), C: sp.cos(delta)})
    return sp.Integer(0) if rem == 0 else sp.trigsimp(sp.factor(rem) / den)
