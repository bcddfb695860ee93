"""Linearisation of the constrained equations of motion of an assembled vehicle about a steady motion.

Any system in the form of Eq. 48 with holonomic constraints ``C_h(q) = 0`` and nonholonomic constraints
``C_nh(q, q_dot) = 0`` (affine in q_dot)::

    M(q) q_dd + C_q^T lambda = f(q, q_dot),     C_q = d(C_h_dot, C_nh)/d q_dot

is linearised about a steady motion (q0, q_dot0) -- upright straight running for a bicycle, the exact
steady state for a chair -- in minimal coordinates:

1. the accelerations and multipliers at the operating point solve the KKT system; the operating point
   must satisfy the constraints and be steady (q_dd = 0), else `LinearisationError` says by how much;
2. the index-reduced equations (the KKT system with the acceleration-level constraints) are linearised
   in z = (q, q_dot) by implicit differentiation, the multipliers' change included (the normal forces
   give the stiffness of a leaning vehicle);
3. *ignorable* coordinates, those on which neither the equations nor the constraints depend at the
   operating point (a vehicle's position on the ground, its wheels' rotation angles), are dropped from
   the state (their rates stay);
4. the linearised constraints (C_h, its rate, C_nh) cut out the tangent space of the constraint
   manifold, an invariant subspace of the linear flow; it is parametrised by the chosen *independent*
   states (coordinates by name, speeds as ``NAME_dot``), and the state matrix is A restricted to it.

The second-order form in coordinates whose rates are independent speeds (for a bicycle lean and steer,
``M q_dd + C q_dot + K q = 0``) follows from the projected mass matrix ``S^T M S`` (S: the independent
speeds to q_dot) times the state matrix: the equations conjugate to those speeds (virtual power), the
normalisation of the canonical bicycle equations (Meijaard et al. 2007).

`sweep` linearises over a speed range; `crossings` finds the speeds where the largest real part of the
eigenvalues changes sign (bracketed on the sweep, refined by bisection to the float resolution).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import casadi as ca
import numpy as np


class LinearisationError(ValueError):
    """The operating point is not a steady motion on the constraints, or the chosen states are not a
    valid minimal set there; the message names the quantity and its value."""


@dataclass(frozen=True)
class ConstrainedEquations:
    """The symbolic equations of one assembled system (SX): symbols ``q``, ``qd``, ``p`` (parameters,
    may be empty), coordinate names ``q_names`` (rates are ``NAME_dot``), mass matrix ``M``, generalized
    forces ``f`` (convective terms included), holonomic residuals ``holonomic`` (of q) and
    nonholonomic residuals ``nonholonomic`` (affine in qd)."""
    q: ca.SX
    qd: ca.SX
    p: ca.SX
    q_names: tuple
    M: ca.SX
    f: ca.SX
    holonomic: ca.SX
    nonholonomic: ca.SX

    @classmethod
    def from_model(cls, m) -> "ConstrainedEquations":
        """The equations of a `castor_casadi.model.Model` (the thesis chair) or of any model with the
        same attributes (q, qd, p, M_bar, f, C_h, C_nh)."""
        from ..layout import Q
        return cls(m.q, m.qd, m.p, Q.names, m.M_bar, m.f, m.C_h, m.C_nh)

    @property
    def state_names(self) -> tuple:
        return tuple(self.q_names) + tuple(rate_name(n) for n in self.q_names)


def rate_name(coordinate: str) -> str:
    return coordinate + "_dot"


@dataclass(frozen=True)
class LinearModel:
    """The linearisation at one operating point. ``A`` acts on the minimal state ``states``
    (``d x/dt = A x``); ``basis`` maps the minimal state to the full reduced state ``full_states``
    (coordinates without the ignorable ones, then every rate); ``mass`` is the projected mass matrix
    S^T M S over the independent speeds ``speeds``."""
    states: tuple
    A: np.ndarray
    full_states: tuple
    basis: np.ndarray
    speeds: tuple
    mass: np.ndarray
    ignorable: tuple
    invariance: float = field(default=0.0)   # |A_full T - T A| / |A_full|: the subspace's invariance

    @property
    def eigenvalues(self) -> np.ndarray:
        return np.linalg.eigvals(self.A)

    def second_order(self, coordinates, tol: float = 1e-9):
        """(M, C, K) of ``M y_dd + C y_dot + K y = 0`` for ``coordinates`` y whose rates are independent
        speeds, the equations conjugate to those speeds. The subsystem must be closed at this point:
        its equations may not involve the other states or speeds (checked, relative ``tol``)."""
        coordinates = tuple(coordinates)
        rates = tuple(rate_name(c) for c in coordinates)
        for name in coordinates + rates:
            if name not in self.states:
                raise LinearisationError(f"{name!r} is not an independent state here; states: "
                                         f"{', '.join(self.states)}")
        for name in rates:
            if name not in self.speeds:
                raise LinearisationError(f"{name!r} is not an independent speed; speeds: {', '.join(self.speeds)}")
        rows = [self.states.index(r) for r in rates]
        u_rows = [self.speeds.index(r) for r in rates]
        acc = self.A[rows, :]                                     # d(y_dot)/dt = acc x
        eq = self.mass[u_rows, :] @ self.A[[self.states.index(s) for s in self.speeds], :]
        M = self.mass[np.ix_(u_rows, u_rows)]
        other_u = [i for i in range(len(self.speeds)) if i not in u_rows]
        kept = [self.states.index(s) for s in coordinates + rates]
        other = [i for i in range(len(self.states)) if i not in kept]
        scale = max(np.abs(eq).max(), np.abs(acc).max(), 1.0)
        coupling = max([np.abs(eq[:, other]).max() if other else 0.0,
                        np.abs(self.mass[np.ix_(u_rows, other_u)]).max() * max(np.abs(self.A).max(), 1.0)
                        if other_u else 0.0])
        if coupling > tol * scale:
            raise LinearisationError(f"the equations of {', '.join(coordinates)} are coupled to "
                                     f"{', '.join(self.states[i] for i in other) or 'other speeds'} "
                                     f"here (|coupling| = {coupling:.3g}, relative {coupling / scale:.3g} > {tol:g})")
        K = -eq[:, [self.states.index(c) for c in coordinates]]
        C = -eq[:, [self.states.index(r) for r in rates]]
        return M, C, K


def functions(equations: ConstrainedEquations, name: str = "") -> tuple:
    """The Functions `Linearisation.at` evaluates, (kkt, lin): ``kkt(q, qd, p)`` -> (the KKT matrix of
    (q_dd, lambda), the residual at q_dd = 0 and lambda = 0, M, the constraints and their rates) and
    ``lin(q, qd, (q_dd, lambda), p)`` -> (d residual / d (q, qd), d constraints / d (q, qd)); ``name``:
    a prefix of their names (unique names in a set of Functions)."""
    e = equations
    n = e.q.numel()
    qdd = ca.SX.sym("qdd", n)
    C_h = ca.vec(e.holonomic) if e.holonomic.numel() else ca.SX(0, 1)
    C_nh = ca.vec(e.nonholonomic) if e.nonholonomic.numel() else ca.SX(0, 1)
    g = ca.vertcat(ca.jtimes(C_h, e.q, e.qd), C_nh)                   # velocity-level constraints
    lam = ca.SX.sym("lam", g.numel())
    C_q = ca.jacobian(g, e.qd)
    accel = C_q @ qdd + ca.jtimes(g, e.q, e.qd)                        # d g / dt (no explicit time)
    R = ca.vertcat(e.M @ qdd + C_q.T @ lam - e.f, accel)
    z = ca.vertcat(e.q, e.qd)
    y = ca.vertcat(qdd, lam)
    KKT = ca.jacobian(R, y)
    R0 = ca.substitute(R, y, ca.DM.zeros(y.numel()))                   # R is affine in y
    G = ca.jacobian(ca.vertcat(C_h, g), z)
    opts = {"cse": True}
    return (ca.Function(f"{name}kkt", [e.q, e.qd, e.p], [KKT, R0, e.M, ca.vertcat(C_h, g)], opts),
            ca.Function(f"{name}lin", [e.q, e.qd, y, e.p], [ca.jacobian(R, z), G], opts))


class Linearisation:
    """The symbolic linearisation of ``equations``, built once; `at` evaluates it at an operating point.

    ``coordinates``: the independent coordinates, ``speeds``: the independent speeds (``NAME_dot``);
    together the minimal state. ``ignorable``: coordinates dropped from the state (None: every
    coordinate the linearisation does not depend on at the operating point). `from_functions`: the same
    from the Functions of `functions` (compiled, say) and the equations' `state_names`."""

    def __init__(self, equations: ConstrainedEquations, coordinates, speeds, ignorable=None):
        self.equations = equations
        self._setup(functions(equations), equations.state_names, coordinates, speeds, ignorable)

    @classmethod
    def from_functions(cls, kkt: ca.Function, lin: ca.Function, state_names, coordinates, speeds,
                       ignorable=None) -> "Linearisation":
        self = cls.__new__(cls)
        self.equations = None
        self._setup((kkt, lin), tuple(state_names), coordinates, speeds, ignorable)
        return self

    def _setup(self, kkt_lin, state_names, coordinates, speeds, ignorable) -> None:
        self.coordinates, self.speeds = tuple(coordinates), tuple(speeds)
        self.ignorable = None if ignorable is None else tuple(ignorable)
        self.state_names = tuple(state_names)
        for name in self.coordinates + self.speeds + (self.ignorable or ()):
            if name not in self.state_names:
                raise LinearisationError(f"unknown state {name!r}; allowed: {', '.join(self.state_names)}")
        self._kkt, self._jac = kkt_lin
        self.n = len(self.state_names) // 2

    def at(self, q0, qd0, p=(), tol: float = 1e-9) -> LinearModel:
        """The `LinearModel` at (q0, qd0) with parameters p (vectors in the equations' order)."""
        n, names = self.n, self.state_names
        q0, qd0 = np.asarray(q0, float).ravel(), np.asarray(qd0, float).ravel()
        p = np.asarray(p, float).ravel()
        KKT, R0, M, cons = (np.asarray(x, float) for x in self._kkt(q0, qd0, p))
        scale_v = max(np.abs(qd0).max(), 1.0)
        violation = np.abs(cons).max() if cons.size else 0.0
        if not violation <= tol * max(1.0, scale_v):
            raise LinearisationError(f"the operating point violates the constraints: max |C| = {violation:.3g}")
        try:
            y0 = -np.linalg.solve(KKT, R0.ravel())
        except np.linalg.LinAlgError:
            raise LinearisationError("singular KKT matrix at the operating point (dependent constraints "
                                     "or a massless unconstrained coordinate)") from None
        qdd0 = y0[:n]
        Rz, G = (np.asarray(x, float) for x in self._jac(q0, qd0, y0, p))
        dy = -np.linalg.solve(KKT, Rz)
        # steady: q_dd = 0 to tol, or to the rounding of the state in a stiff row (a stiff tyre's rates)
        z_scale = max(np.abs(q0).max() if n else 0.0, scale_v, 1.0)
        allowed = tol * max(1.0, scale_v ** 2) + 64 * np.finfo(float).eps * z_scale * np.abs(dy[:n]).max(axis=1)
        if not (np.abs(qdd0) <= allowed).all():
            worst = int(np.argmax(np.abs(qdd0) - allowed))
            raise LinearisationError(f"not a steady motion: max |q_dd| = {np.abs(qdd0).max():.3g} "
                                     f"(at {names[n + worst]}_dot)")
        A_full = np.zeros((2 * n, 2 * n))
        A_full[:n, n:] = np.eye(n)
        A_full[n:, :] = dy[:n, :]

        # a coordinate is unused where its column is negligible in every row, each row against its own
        # largest entry (rows of very different scales: a stiff tyre's force beside the swivel's rate)
        row_A = np.maximum(np.abs(A_full).max(axis=1, keepdims=True), 1.0)
        row_G = np.maximum(np.abs(G).max(axis=1, keepdims=True), 1.0) if G.size else np.ones((0, 1))
        unused = [j for j in range(n) if (np.abs(A_full[:, j:j + 1]) <= tol * row_A).all()
                  and (np.abs(G[:, j:j + 1]) <= tol * row_G).all()]
        if self.ignorable is None:
            ignorable = [j for j in unused if names[j] not in self.coordinates]
        else:
            ignorable = [names.index(c) for c in self.ignorable]
            wrong = [names[j] for j in ignorable if j not in unused]
            if wrong:
                raise LinearisationError(f"coordinates {', '.join(wrong)} are not ignorable here (the "
                                         "linearised equations depend on them)")
        keep = [j for j in range(2 * n) if j not in ignorable]
        A_r, G_r = A_full[np.ix_(keep, keep)], G[:, keep]
        full = tuple(names[j] for j in keep)

        U, s, Vt = np.linalg.svd(G_r)
        rank = int(np.sum(s > tol * max(s.max() if s.size else 1.0, 1.0)))
        if rank < G_r.shape[0]:
            raise LinearisationError(f"the constraints are dependent at the operating point (rank {rank} "
                                     f"of {G_r.shape[0]} rows)")
        N = Vt[rank:].T                                                # tangent space, orthonormal
        chosen = self.coordinates + self.speeds
        if len(chosen) != N.shape[1]:
            raise LinearisationError(f"{len(chosen)} independent states given ({', '.join(chosen)}), the "
                                     f"constraint manifold has {N.shape[1]} here")
        E = np.zeros((len(chosen), len(keep)))
        for i, name in enumerate(chosen):
            if name not in full:
                raise LinearisationError(f"{name!r} is ignorable here, it cannot be a state")
            E[i, full.index(name)] = 1.0
        EN = E @ N
        if np.linalg.cond(EN) > 1 / tol:
            raise LinearisationError(f"the states {', '.join(chosen)} do not parametrise the constraint "
                                     f"manifold here (condition number {np.linalg.cond(EN):.3g})")
        T = N @ np.linalg.inv(EN)
        A = E @ A_r @ T
        invariance = np.abs(A_r @ T - T @ A).max() / max(np.abs(A_r).max(), 1.0)
        if invariance > 1e3 * tol:
            raise LinearisationError(f"the constraint tangent space is not invariant (residual "
                                     f"{invariance:.3g}): inconsistent constraint derivatives")
        rate_rows = [full.index(names[n + j]) for j in range(n)]
        S = T[rate_rows][:, [chosen.index(u) for u in self.speeds]]
        # S maps the independent speeds to q_dot with the coordinates held: the velocity basis
        return LinearModel(states=chosen, A=A, full_states=full, basis=T, speeds=self.speeds,
                           mass=S.T @ M @ S, ignorable=tuple(names[j] for j in ignorable),
                           invariance=float(invariance))


def sweep(linearisation: Linearisation, operating_point, speeds):
    """`LinearModel` at each speed; ``operating_point(v)`` returns (q0, qd0, p)."""
    return [linearisation.at(*operating_point(float(v))) for v in speeds]


@dataclass(frozen=True)
class Crossing:
    """A speed where the largest real part of the eigenvalues changes sign; ``eigenvalue`` the crossing
    one there (complex: an oscillatory mode), ``stabilising`` when the real part falls through zero."""
    speed: float
    eigenvalue: complex
    stabilising: bool

    @property
    def oscillatory(self) -> bool:
        return abs(self.eigenvalue.imag) > 1e-9 * max(1.0, abs(self.eigenvalue))


def crossings(eigenvalues, speeds, tol: float = 0.0, done=None) -> list[Crossing]:
    """The speeds in [speeds[0], speeds[-1]] where max Re(eigenvalues(v)) crosses zero: bracketed on the
    grid ``speeds`` (sorted), each refined by bisection until the bracket is below ``tol`` relative (0:
    to the float resolution, about 55 evaluations) or ``done(lo, hi)`` (if given) is true."""
    speeds = np.asarray(speeds, float)
    top = lambda v: float(np.max(np.asarray(eigenvalues(v)).real))    # noqa: E731
    values = [top(v) for v in speeds]
    out = []
    for a, b, fa, fb in zip(speeds[:-1], speeds[1:], values[:-1], values[1:]):
        if (fa > 0) == (fb > 0):
            continue
        lo, hi, flo = a, b, fa
        while hi - lo > tol * max(abs(hi), 1.0) or tol == 0:
            mid = 0.5 * (lo + hi)
            if not lo < mid < hi or (done is not None and done(lo, hi)):   # the float resolution
                break
            fm = top(mid)
            if (fm > 0) == (flo > 0):
                lo, flo = mid, fm
            else:
                hi = mid
        v = 0.5 * (lo + hi)
        lam = np.asarray(eigenvalues(v))
        out.append(Crossing(speed=float(v), eigenvalue=complex(lam[np.argmax(lam.real)]),
                            stabilising=bool(fa > 0)))
    return out
