"""An independent plain-sympy derivation of a chair with any number of castors in the "shares" load mode.

The thesis's equations (Section IV, Appendices A and F; as in `reference_sympy`, which derives the
thesis's one-castor chair) for a planar chair (x_B, y_B, zeta_z) carrying castors (theta, delta, z_D each,
on constant-load sliders) and fixed wheels on one axle, without the CasADi mechanics code. The Lagrangian
and the generalized forces are sums over the parts, and each constraint row belongs to one part, so every
Lagrange term (A.126-A.134) and constraint Jacobian (A.118, A.121) is a sum of the parts' terms in their
own coordinates:

- a **castor block** (`reference_sympy.CastorTerms`; coordinates x_B, y_B, zeta_z, theta, delta, z_D):
  fork and wheel energies, the slider's constant load share m_wc g at D (Eq. 6), gravity, rolling
  resistance (Eq. 10), the contact row (Eq. 39) and the no-slip rows (Eq. 40 exact, Eq. 41);
- a **fixed-wheel block** (x_B, y_B, zeta_z): its rolling resistance share m_wc g f_rr along b1 at its
  ground point (Eq. 9, erratum 7);
- a **chair block** per caregiver mode (x_B, y_B, zeta_z): the chair's energy with G at (sum share a,
  sum share b) (Eq. 8 generalised), the lateral no-slip row at the axle's centre (Eq. 42) and the
  caregiver's rows (Eqs. 43, 44) or push force and free moment.

Each block is derived once for symbolic parameters and lambdified once (`functools.lru_cache`), then
evaluated per castor or wheel with its numbers and added into the chair's matrices, so the sympy cost does
not grow with the number of castors. `chair_reference(structure, caregiver)` returns numpy callables with
the signatures of the chair model's Functions (`castor_casadi.model.chair_model(structure, caregiver)`):

    M_bar(q, p) -> (n, n)      f(q, qd, p) -> (n, 1)      C(q, qd, p) -> (n_c, 1)
    C_q(q, p) -> (n_c, n)      Cqq_qd(q, qd, p) -> (n_c, 1)      energy(q, qd, p) -> (T, V)

with q = (x_B, y_B, zeta_z, then per castor theta, delta, z_D) and p in the chair's p layout
(``structure.p_layout()``, read by name), the rows in the order of CHAIRS.md: the castors' contacts, then
per castor longitudinal and tangent, then B_tangent, then the caregiver's.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import sympy as sp

from .reference_sympy import CAREGIVER_MODES, CASTOR_SYMBOLS, CastorTerms, _jac, _Rz

CHAIR_SYMBOLS = ("m_wc", "I_B3_G", "a_G", "b_G", "a_axle", "a_P", "b_P", "F_P", "M_P", "v_wc", "kappa")
WHEEL_SYMBOLS = ("a", "b", "F_n", "f_rr")


def _lagrange(T, V, Q_nc, q, qd):
    """A.132, A.133: M_bar = d2L/dqd2, f = Q_nc + dL/dq - Jacobian(dL/dqd, q) qd."""
    L = sp.Matrix([T - V])
    dL_dqd = _jac(L, qd).T
    return _jac(dL_dqd, qd), Q_nc + _jac(L, q).T - _jac(dL_dqd, q) * sp.Matrix(qd)


def _constraint_terms(C_h, C_nh, q, qd):
    """The rows' values, A.118 (C_q) and A.121 (C_qq q_dot)."""
    C_q = _jac(sp.Matrix(C_h), q).col_join(_jac(sp.Matrix(C_nh), qd)) if C_h else _jac(sp.Matrix(C_nh), qd)
    return sp.Matrix(C_h + C_nh), C_q, _jac(C_q * sp.Matrix(qd), q) * sp.Matrix(qd)


def _generalized(forces, q, n):
    Q = sp.zeros(n, 1)
    for F, r in forces:
        Q += _jac(r, q).T * F                                       # A.122
    return Q


def _lambdified(args, outputs):
    fn = sp.lambdify(args, outputs, modules="numpy", cse=True)
    return lambda *values: [np.asarray(x, float) for x in fn(*values)]


@functools.lru_cache(maxsize=None)
def castor_block():
    """(q6, qd6, params) -> [M (6x6), f (6x1), C (3x1), C_q (3x6), Cqq_qd (3x1), T, V] of one castor in its
    local coordinates (x_B, y_B, zeta_z, theta, delta, z_D), rows (contact, longitudinal, tangent)."""
    q = list(sp.symbols("x_B y_B zeta_z theta delta z_D"))
    qd = list(sp.symbols("xd_B yd_B zetad_z thetad deltad zd_D"))
    p = list(sp.symbols(" ".join("c_" + n for n in CASTOR_SYMBOLS)))
    c = CastorTerms(dict(zip(CASTOR_SYMBOLS, p)), q, qd, q[:3], q[3:], qd)
    M, f = _lagrange(c.T, c.V, _generalized(c.forces, q, 6), q, qd)
    C, C_q, Cqq = _constraint_terms(c.C_h, c.C_nh, q, qd)
    return _lambdified([q, qd, p], [M, f, C, C_q, Cqq, c.T, c.V])


@functools.lru_cache(maxsize=None)
def wheel_block():
    """(q3, qd3, params) -> [Q (3x1)]: a fixed wheel's rolling resistance (Eq. 9, erratum 7)."""
    q, qd = list(sp.symbols("x_B y_B zeta_z")), list(sp.symbols("xd_B yd_B zetad_z"))
    P = dict(zip(WHEEL_SYMBOLS, sp.symbols(" ".join("w_" + n for n in WHEEL_SYMBOLS))))
    R_NB = _Rz(q[2])
    r = sp.Matrix([q[0], q[1], 0]) + R_NB * sp.Matrix([P["a"], P["b"], 0])
    rolling = (_jac(r, q) * sp.Matrix(qd)).dot(R_NB[:, 0])
    F = -sp.sign(rolling) * P["F_n"] * P["f_rr"] * R_NB[:, 0]
    return _lambdified([q, qd, list(P.values())], [_generalized([(F, r)], q, 3)])


@functools.lru_cache(maxsize=None)
def chair_block(caregiver: str):
    """(q3, qd3, params) -> [M (3x3), f (3x1), C, C_q, Cqq_qd, T]: the chair body (mass at G, yaw inertia;
    its weight is carried by the sliders' loads, Appendix D), the axle's lateral row (Eq. 42) and the
    caregiver (Eqs. 43-44, or the push force at P and the free moment M_P about b3)."""
    if caregiver not in CAREGIVER_MODES:
        raise ValueError(f"caregiver = {caregiver!r}; allowed: {', '.join(CAREGIVER_MODES)}")
    q, qd = list(sp.symbols("x_B y_B zeta_z")), list(sp.symbols("xd_B yd_B zetad_z"))
    P = dict(zip(CHAIR_SYMBOLS, sp.symbols(" ".join("b_" + n for n in CHAIR_SYMBOLS))))
    R_NB = _Rz(q[2])
    b1, b2 = R_NB[:, 0], R_NB[:, 1]
    base = sp.Matrix([q[0], q[1], 0])

    def vel(r):
        return _jac(r, q) * sp.Matrix(qd)

    v_G = vel(base + R_NB * sp.Matrix([P["a_G"], P["b_G"], 0]))
    T = (P["m_wc"] * v_G.dot(v_G) + P["I_B3_G"] * qd[2] ** 2) / 2
    Q = sp.zeros(3, 1)
    C_nh = [vel(base + R_NB * sp.Matrix([P["a_axle"], 0, 0])).dot(b2)]                  # Eq. 42
    if caregiver == "free":
        Q = _generalized([(P["F_P"] * b1, base + R_NB * sp.Matrix([P["a_P"], P["b_P"], 0]))], q, 3)
        Q[2] += P["M_P"]
    else:
        C_nh += [vel(base).dot(b1) - P["v_wc"], qd[2] - P["v_wc"] * P["kappa"]]         # Eqs. 43, 44
    M, f = _lagrange(T, 0, Q, q, qd)
    C, C_q, Cqq = _constraint_terms([], C_nh, q, qd)
    return _lambdified([q, qd, list(P.values())], [M, f, C, C_q, Cqq, T])


@dataclass(frozen=True)
class ChairReference:
    """The reference equations of one shares-mode chair structure and caregiver mode (numpy)."""
    structure: object
    caregiver: str = "constraint"

    def __post_init__(self):
        if self.structure.load_mode != "shares":
            raise ValueError(f"load_mode = {self.structure.load_mode!r}; the sympy reference derives the "
                             "shares mode only")
        if self.caregiver not in CAREGIVER_MODES:
            raise ValueError(f"caregiver = {self.caregiver!r}; allowed: {', '.join(CAREGIVER_MODES)}")

    @property
    def castors(self) -> tuple:
        return tuple(self.structure.castors)

    def _suffix(self, castor):
        return "" if len(self.castors) == 1 else f"_{castor}"

    @property
    def q_names(self) -> tuple:
        return ("x_B", "y_B", "zeta_z") + tuple(
            n + self._suffix(c) for c in self.castors for n in ("theta", "delta", "z_D"))

    @property
    def constraint_names(self) -> tuple:
        s = self._suffix
        return (tuple("normal" + s(c) for c in self.castors)
                + tuple(n + s(c) for c in self.castors for n in ("longitudinal", "tangent"))
                + ("B_tangent",) + (("fixed_velocity", "fixed_rotation") if self.caregiver == "constraint" else ()))

    def evaluate(self, q, qd, p) -> dict:
        """Every reference quantity at (q, qd, p): M_bar, f, C, C_q, Cqq_qd, T, V."""
        q, qd = np.asarray(q, float).ravel(), np.asarray(qd, float).ravel()
        P = dict(zip(self.structure.p_layout().names, np.asarray(p, float).ravel()))
        n, N = len(q), len(self.castors)
        weight = P["m_wc"] * P["g"]
        parts = list(self.castors) + list(self.structure.wheels)
        share = {c: P[f"{c}.share"] for c in parts}
        a = {c: P[f"{c}.a_f" if c in self.castors else f"{c}.a"] for c in parts}
        b = {c: P[f"{c}.b_f" if c in self.castors else f"{c}.b"] for c in parts}
        chair = dict(m_wc=P["m_wc"], I_B3_G=P["I_B3_G"], a_G=sum(share[c] * a[c] for c in parts),   # Eq. 8
                     b_G=sum(share[c] * b[c] for c in parts), a_axle=a[self.structure.wheels[0]],
                     **{k: P[k] for k in ("a_P", "b_P", "F_P", "M_P", "v_wc", "kappa")})
        M_c, f_c, C_c, Cq_c, Cqq_c, T_c = chair_block(self.caregiver)(q[:3], qd[:3], [chair[k] for k in CHAIR_SYMBOLS])
        n_c = 3 * N + len(C_c)
        M, f = np.zeros((n, n)), np.zeros(n)
        C, C_q, Cqq = np.zeros(n_c), np.zeros((n_c, n)), np.zeros(n_c)
        M[:3, :3] += M_c
        f[:3] += f_c.ravel()
        C[3 * N:], C_q[3 * N:, :3], Cqq[3 * N:] = C_c.ravel(), Cq_c, Cqq_c.ravel()
        T, V = float(T_c), 0.0
        for w in self.structure.wheels:
            f[:3] += wheel_block()(q[:3], qd[:3], [a[w], b[w], share[w] * weight, P["f_rr"]])[0].ravel()
        for i, c in enumerate(self.castors):
            idx = [0, 1, 2, 3 + 3 * i, 4 + 3 * i, 5 + 3 * i]
            values = {k: P[f"{c}.{k}"] for k in CASTOR_SYMBOLS if f"{c}.{k}" in P}
            values |= dict(F_n=share[c] * weight, f_rf=P["f_rf"], g=P["g"])             # Eq. 6
            M_i, f_i, C_i, Cq_i, Cqq_i, T_i, V_i = castor_block()(q[idx], qd[idx], [values[k] for k in CASTOR_SYMBOLS])
            M[np.ix_(idx, idx)] += M_i
            f[idx] += f_i.ravel()
            rows = [i, N + 2 * i, N + 2 * i + 1]                   # contact; longitudinal, tangent
            C[rows], Cqq[rows] = C_i.ravel(), Cqq_i.ravel()
            C_q[np.ix_(rows, idx)] = Cq_i
            T, V = T + float(T_i), V + float(V_i)
        return {"M_bar": M, "f": f[:, None], "C": C[:, None], "C_q": C_q, "Cqq_qd": Cqq[:, None], "T": T, "V": V}

    def functions(self) -> dict:
        """Callables with the chair model's Function signatures (2-D arrays; energy -> (T, V))."""
        zero = lambda q: np.zeros(len(np.ravel(q)))                # noqa: E731 (C_q and M_bar need no qd)
        return {"M_bar": lambda q, p: self.evaluate(q, zero(q), p)["M_bar"],
                "C_q": lambda q, p: self.evaluate(q, zero(q), p)["C_q"],
                **{k: (lambda q, qd, p, k=k: self.evaluate(q, qd, p)[k]) for k in ("f", "C", "Cqq_qd")},
                "energy": lambda q, qd, p: (lambda e: (e["T"], e["V"]))(self.evaluate(q, qd, p))}


def chair_reference(structure, caregiver: str = "constraint") -> ChairReference:
    """The reference derivation of a shares-mode chair structure (castor_casadi.chair.ChairStructure)."""
    return ChairReference(structure, caregiver)
