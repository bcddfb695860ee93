"""An independent plain-sympy derivation of the multibody model (Section IV, Appendices A and F).

This module re-derives the equations of motion from the specification (docs/conventions.md,
docs/errata.md, thesis Appendix A and F) without using the CasADi model's kinematics, constraints or
dynamics. It serves two purposes: a cross-check of the CasADi model (tests/test_sympy_reference.py) and a
numpy implementation (via ``sympy.lambdify``) for benchmarks against the CasADi Functions.

Only the Lagrange route (F.C) is used, with the exact (material contact point) longitudinal rolling
constraint (erratum 12):

    M_bar = d^2 T / dqd^2                                   (A.132)
    f     = Q_nc + dL/dq - Jacobian(dL/dqd, q) qd           (A.133), L = T - V (A.126)
    C_q   = [Jacobian(C_h, q); Jacobian(C_nh, qd)]          (A.118)
    Cqq_qd = Jacobian(C_q qd, q) qd                         (A.121)

`reference_functions(caregiver)` returns numpy callables with the argument lists and output shapes of the
CasADi Functions ``castor_casadi.model.model(caregiver)[name]``:

    M_bar(q, p)       -> (6, 6)
    f(q, qd, p)       -> (6, 1)
    C_q(q, p)         -> (n_c, 6)     n_c = 6 ("constraint") or 4 ("free")
    Cqq_qd(q, qd, p)  -> (n_c, 1)
    C(q, qd, p)       -> (n_c, 1)     constraint residuals (C_h; C_nh), Eqs. 39-44

q, qd are 1-D arrays of length 6 (x_B, y_B, zeta_z, theta, delta, z_D) and p a 1-D array in the order of
``parameters.P_NAMES``. The build is symbolic differentiation plus ``lambdify(..., cse=True)``, no
``simplify``; the callables are plain numpy (``numpy.sign`` for the rolling-resistance directions).

Points are written as r_X = (x_B, y_B, 0) + R_NB rho_X with the castor offsets rho_X in B components
(identical to A.19-A.23, and it keeps the expressions small); body angular velocities are composed from the
relative rates, which the tests check against A.31-A.34.
"""
from __future__ import annotations

import functools

import numpy as np
import sympy as sp

from ..parameters import P_NAMES

CAREGIVER_MODES = ("constraint", "free")
FUNCTION_NAMES = ("M_bar", "f", "C_q", "Cqq_qd", "C")


# --- rotations (conventions.md: standard right-handed, columns are the rotated axes) ---------------
def _Rx(a):
    c, s = sp.cos(a), sp.sin(a)
    return sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])


def _Ry(a):
    c, s = sp.cos(a), sp.sin(a)
    return sp.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def _Rz(a):
    c, s = sp.cos(a), sp.sin(a)
    return sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _jac(expr: sp.Matrix, x) -> sp.Matrix:
    return expr.jacobian(sp.Matrix(x))


def _body_angular_velocity(R: sp.Matrix, q, qd) -> sp.Matrix:
    """Body-frame angular velocity of a triad with N-components ``R`` (A.31-A.34 written in the body
    frame: omega~ = R^T R_dot = sum_i R^T dR/dq_i qd_i). The skew part is taken as the antisymmetric
    average, so both copies of each element (A.34) are used."""
    W = sp.zeros(3, 3)
    for qi, qdi in zip(q, qd):
        dR = R.diff(qi)
        if dR.is_zero_matrix:
            continue
        W += (R.T * dR) * qdi
    return sp.Matrix([(W[2, 1] - W[1, 2]) / 2, (W[0, 2] - W[2, 0]) / 2, (W[1, 0] - W[0, 1]) / 2])


#: a castor's parameters in `castor_terms` (the chair's castor fields; a_f, b_f are the thesis's a_f1, b_f1),
#: plus its slider's constant load F_n (Eq. 6), its floor's rolling resistance f_rf and gravity g
CASTOR_SYMBOLS = ("a_f", "b_f", "phi_x", "phi_y", "sigma", "L_ex", "L_ey", "L_df", "r_w", "r_c", "m_f", "m_w",
                  "I_w_s", "I_w_d", "I_f1", "I_f2", "I_f3", "F_n", "f_rf", "g")


class CastorTerms:
    """One castor on the planar chair (Appendix A): its kinetic and potential energy, its non-conservative
    forces (F, r) and its constraint rows, written from the thesis's equations in plain sympy.

    ``P`` maps CASTOR_SYMBOLS to sympy expressions; ``q``/``qd`` are the coordinates the expressions are
    differentiated by (they must contain the chair's x_B, y_B, zeta_z and the castor's theta, delta, z_D,
    given as ``chair`` and ``castor`` triples of those symbols and ``rates`` the six rates in that order)."""

    def __init__(self, P, q, qd, chair, castor, rates):
        x_B, y_B, zeta = chair
        theta, delta, z_D = castor
        zeta_d, theta_d, delta_d = rates[2], rates[3], rates[4]
        e2, e3 = sp.Matrix([0, 1, 0]), sp.Matrix([0, 0, 1])

        def vel(r):                                   # A.29-A.30
            return _jac(r, q) * sp.Matrix(qd)

        # Rotations (A.1-A.5 with errata 1 and 2); the castor's triads are built in B components
        R_NB = _Rz(zeta)
        R_BD = _Ry(P["phi_y"]) * _Rx(P["phi_x"])
        R_BF = R_BD * _Rz(delta) * _Rx(P["sigma"])
        R_FW = _Ry(theta).T

        # Points (A.18-A.23 with erratum 3): r_X = (x_B, y_B, 0) + R_NB rho_X, rho_X in B components
        base = sp.Matrix([x_B, y_B, 0])
        n = sp.Matrix([0, 0, -1])                                   # A.11 (= A.15: R_NB n = n)
        s_B = R_BF * e2                                             # A.12
        sxn = s_B.cross(n)
        l_B = -sxn / sp.sqrt(sxn[0] ** 2 + sxn[1] ** 2)             # A.13 (sxn[2] = 0)
        rho_D = sp.Matrix([P["a_f"], P["b_f"], z_D])
        rho_F = rho_D + R_BD * sp.Matrix([0, 0, P["L_df"]])
        rho_A = rho_F + R_BF * sp.Matrix([-P["L_ex"], P["L_ey"], 0])
        rho_C = rho_A + (P["r_w"] - P["r_c"]) * l_B.cross(s_B) - P["r_c"] * n   # A.22-A.23, torus
        r_F, r_A, r_C = (base + R_NB * rho for rho in (rho_F, rho_A, rho_C))
        l = R_NB * l_B
        t = l.cross(n)                                              # A.14

        # Kinetic energy (A.123) of fork (at F) and wheel (at A). Body-frame angular velocities by
        # composition of the relative rates (yaw about b3, swivel about d3, spin -theta_dot about s,
        # R_FW = Ry(theta)^T); A.31-A.34 give the same (checked in the tests).
        d3_B = R_BD * e3
        w_F = R_BF.T * (zeta_d * e3 + delta_d * d3_B)
        w_W = R_FW.T * (w_F - theta_d * e2)
        self.R_NF, self.R_NW = R_NB * R_BF, R_NB * R_BF * R_FW
        self.w_F, self.w_W = w_F, w_W
        v_F, v_A = vel(r_F), vel(r_A)
        J_F = sp.diag(P["I_f1"], P["I_f2"], P["I_f3"])
        J_W = sp.diag(P["I_w_d"], P["I_w_s"], P["I_w_d"])
        self.T = (P["m_f"] * v_F.dot(v_F) + (w_F.T * J_F * w_F)[0]
                  + P["m_w"] * v_A.dot(v_A) + (w_W.T * J_W * w_W)[0]) / 2
        # Potential (A.124-A.125): the castor load as a constant-force spring at D, fork and wheel gravity
        g = P["g"]
        self.V = -P["F_n"] * z_D - P["m_f"] * g * r_F[2] - P["m_w"] * g * r_A[2]
        # rolling resistance at r_C along l, opposing the wheel's rolling (Eq. 10), f_rf times the contact's
        # normal load: the slider's load and the castor's weight
        normal_load = P["F_n"] + (P["m_f"] + P["m_w"]) * g
        self.forces = [(-sp.sign(theta_d) * normal_load * P["f_rf"] * l, r_C)]
        # Constraints (Eqs. 39-41; Eq. 40 as the exact material-point condition, erratum 12)
        v_mat = v_A + (self.R_NW * w_W).cross(r_C - r_A)
        self.C_h = [r_C.dot(n)]
        self.C_nh = [v_mat.dot(l), vel(r_C).dot(t)]


class Derivation:
    """All symbolic quantities of one caregiver mode (sympy Matrices; symbols ``q``, ``qd``, ``p``)."""

    def __init__(self, caregiver: str):
        if caregiver not in CAREGIVER_MODES:
            raise ValueError(f"caregiver = {caregiver!r}; allowed: {', '.join(CAREGIVER_MODES)}")
        self.q = q = list(sp.symbols("x_B y_B zeta_z theta delta z_D"))
        self.qd = qd = list(sp.symbols("xd_B yd_B zetad_z thetad deltad zd_D"))
        self.p = list(sp.symbols(" ".join("p_" + n for n in P_NAMES)))
        P = dict(zip(P_NAMES, self.p))
        x_B, y_B, zeta = q[:3]

        def vel(r):                                   # A.29-A.30
            return _jac(r, q) * sp.Matrix(qd)

        castor_P = {k: P.get({"a_f": "a_f1", "b_f": "b_f1"}.get(k, k)) for k in CASTOR_SYMBOLS}
        castor_P["F_n"] = P["P_f"] * P["m_wc"] * P["g"]                                   # Eq. 6
        castor = CastorTerms(castor_P, q, qd, q[:3], q[3:], qd)
        self.R_NF, self.R_NW, self.w_F, self.w_W = castor.R_NF, castor.R_NW, castor.w_F, castor.w_W
        R_NB = _Rz(zeta)
        b1, b2 = R_NB[:, 0], R_NB[:, 1]
        base = sp.Matrix([x_B, y_B, 0])
        r_B = sp.Matrix([x_B, y_B, -P["r_r"]])
        a_G = P["a_f1"] * P["P_f"]                                  # Eq. 8
        r_G = r_B + R_NB * sp.Matrix([a_G, 0, 0])                   # fixed height (Appendix D)
        v_G, v_B = vel(r_G), vel(r_B)
        T = (P["m_wc"] * v_G.dot(v_G) + P["I_B3_G"] * qd[2] ** 2) / 2 + castor.T
        V = castor.V

        # Non-conservative generalized forces (A.122, Q = sum F . dr/dq)
        forces = list(castor.forces)                                # castor rolling resistance at r_C
        for b_ri in (P["b_r1"], -P["b_r1"]):                        # rear wheels, Eqs. 9-10, erratum 7
            r_ri = base + R_NB * sp.Matrix([0, b_ri, 0])
            v_ri = vel(r_ri).dot(b1)
            forces.append((-sp.sign(v_ri) * (1 - P["P_f"]) / 2 * P["m_wc"] * P["g"] * P["f_rr"] * b1, r_ri))
        moment = sp.zeros(6, 1)
        if caregiver == "free":
            r_P = base + R_NB * sp.Matrix([P["a_P"], P["b_P"], 0])
            forces.append((P["F_P"] * b1, r_P))
            moment[2] = P["M_P"]                                    # moment about b3 on zeta_z
        Q_nc = moment
        for F, r in forces:
            Q_nc += _jac(r, q).T * F

        # Lagrange (A.126-A.133)
        L = T - V
        qdv = sp.Matrix(qd)
        dL_dqd = _jac(sp.Matrix([L]), qd).T
        self.M_bar = _jac(dL_dqd, qd)                               # A.132
        self.f = Q_nc + _jac(sp.Matrix([L]), q).T - _jac(dL_dqd, q) * qdv   # A.133

        # Constraints (Eqs. 39-44, A.113-A.114)
        C_h = sp.Matrix(castor.C_h)
        C_nh = castor.C_nh + [v_B.dot(b2)]
        if caregiver == "constraint":
            C_nh += [v_B.dot(b1) - P["v_wc"], qd[2] - P["v_wc"] * P["kappa"]]
        self.C = C_h.col_join(sp.Matrix(C_nh))
        self.T, self.V, self.Q_nc = T, V, Q_nc
        self.C_q = _jac(C_h, q).col_join(_jac(sp.Matrix(C_nh), qd))       # A.118
        self.Cqq_qd = _jac(self.C_q * qdv, q) * qdv                      # A.121


def _lambdify(args, expr):
    fn = sp.lambdify(args, expr, modules="numpy", cse=True)

    def call(*values):
        return np.asarray(fn(*(np.asarray(v, float).ravel() for v in values)), float)

    call.__doc__ = f"numpy implementation, output shape {expr.shape}"
    return call


@functools.lru_cache(maxsize=None)
def derivation(caregiver: str = "constraint") -> Derivation:
    """The symbolic derivation of one caregiver mode, built once per process (about 3-6 s)."""
    return Derivation(caregiver)


@functools.lru_cache(maxsize=None)
def reference_functions(caregiver: str = "constraint") -> dict:
    """Numpy callables for one caregiver mode, built once per process (about 5-10 s):

        {"M_bar": (q, p), "f": (q, qd, p), "C_q": (q, p), "Cqq_qd": (q, qd, p), "C": (q, qd, p)}

    with the output shapes of the CasADi Functions of the same name (2-D arrays; f, Cqq_qd and the
    constraint residuals C = (C_h; C_nh) are columns)."""
    d = derivation(caregiver)
    q, qd, p = d.q, d.qd, d.p
    return {"M_bar": _lambdify([q, p], d.M_bar), "f": _lambdify([q, qd, p], d.f),
            "C_q": _lambdify([q, p], d.C_q), "Cqq_qd": _lambdify([q, qd, p], d.Cqq_qd),
            "C": _lambdify([q, qd, p], d.C)}
