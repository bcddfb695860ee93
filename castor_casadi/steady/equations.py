"""The exact steady state of a chair model with any number of castors, in SX.

In uniform circular motion at yaw 0 the chair's rates (x_B_dot, y_B_dot, zeta_z_dot) follow from the
chair-level constraints alone (the rigid axle's lateral no-slip B_tangent, the caregiver's Eqs. 43-44:
a linear solve, exact), its accelerations are those of uniform rotation, x_B_dd = -zeta_z_dot y_B_dot,
y_B_dd = zeta_z_dot x_B_dot, and each castor's swivel and slider stand still while its wheel spins at
theta_dot. The unknowns, per castor (in `m.castors` order) and then all multipliers::

    w = (delta_c, z_D_c, theta_dot_c for each castor c; the free positions; lambda in the model's layout)

solve the kinematic rows (every holonomic row: the castors' and, in load mode "springs", the fixed
wheels' contacts, Eq. 39; the castors' rolling rows, Eqs. 40, 41) and every row of Eq. 48,
``M_bar q_dd + C_q^T lambda - f = 0``, divided by m_wc g. The free positions are the coordinates that
are neither the chair's planar ones nor a castor's: in springs mode the chair's heave z_B, pitch zeta_y
and roll zeta_x and the fixed wheels' sliders, all at rest in the steady state.

Shares mode (no free positions): the kinematic rows do not involve lambda and Eq. 48 is linear in it:
Newton (CasADi's fast_newton, exact Jacobian) on the kinematics from a per-castor geometric start
(`start`), then one exact linear solve for the multipliers. Springs mode: the loads set the pose, so the
kinematics and the multipliers are solved together: Newton on the kinematic rows with the chair level
(heave, pitch, roll 0: the reference pose), the multipliers of that pose by least squares, then Newton
on the whole system from there.

Options (`Options`, `options`):

- ``swivel``, per castor: "multibody" (default) keeps the castor's swivel row of Eq. 48; "eq23" replaces
  it by the thesis's Eq. 23, (r_C - r_D) x F_C . d3 = 0: the ground force at the geometric contact point
  without the rolling-resistance couple F_l rho that the multibody row has on a tilted swivel axis
  (docs/physics.md, section 1). Eq. 23 is the row of a massless castor (Assumption 15). For an upright
  swivel axis the two rows agree.
- ``terms``: the outputs of the thesis's Fig. 9 split (Eqs. 15, 21, 30-32), per castor and for the axle,
  in load mode "shares" (`terms.py`).

Stability: castor c's eigenvalue is d(delta_dot_c)/d(delta_c) on its contact manifold (z_D_c following
delta_c through its contact row) with the velocities the constraints impose, everything else held (the
other castors; the chair's heave, pitch and roll). The caregiver's constraints prescribe the chair's
motion, so a castor's delta_dot depends on its own delta and z_D only: in shares mode the matrix
d(delta_dot_i)/d(delta_j) is diagonal and these per-castor values are its eigenvalues.
"""
from __future__ import annotations

from typing import NamedTuple

import casadi as ca

from ..layout import Entry, Layout
from ..mechanics.floor import FLOOR_KEYS, Gravity
from . import flags as plausibility
from . import terms as term_split
from .roles import Roles

#: chair-level rows that fix the chair's rates (the rigid axle's lateral no-slip, the caregiver's)
CHAIR_ROWS = ("B_tangent", "fixed_velocity", "fixed_rotation")
CHAIR_RATES = ("x_B", "y_B", "zeta_z")
#: a castor's kinematic unknowns and rows, in the order of w and of the residual
CASTOR_UNKNOWNS = ("delta", "z_D", "theta_dot")
CASTOR_ROWS = ("normal", "longitudinal", "tangent")
#: the chair body's free positions in springs mode (held at 0, the reference pose, for Newton's start)
BODY_POSE = ("z_B", "zeta_y", "zeta_x")
#: a castor's swivel row: the multibody model's row of Eq. 48, or the thesis's Eq. 23
SWIVEL_MODELS = ("multibody", "eq23")

_CHAIR_OUT = (
    Entry("F_P", "N", "F_P", "Eq. 55", "push force along b1, F_P = -lambda_fixed_velocity"),
    Entry("M_prime_P", "N m", "M'_P", "Eq. 56", "free moment about B, M'_P = -lambda_fixed_rotation"),
    Entry("F_rear_lateral", "N", "", "Eq. 42",
          "lateral force of the ground on the rigid axle, the sum over its fixed wheels (-lambda_B_tangent)"),
    Entry("residual", "-", "", "", "max-norm of the scaled steady-state residual"),
    Entry("flags", "-", "", "", "bit mask of steady.checks.FLAGS of the root (all but 'unstable'; flags.py)"),
)
_POSE_OUT = {"z_B": Entry("z_B", "m", "z_B", "", "heave of the chair from its reference pose (springs mode)"),
             "zeta_y": Entry("zeta_y", "rad", "zeta_y", "", "pitch of the chair (springs mode; + lifts the front)"),
             "zeta_x": Entry("zeta_x", "rad", "zeta_x", "", "roll of the chair (springs mode; + lowers the right)")}
_CASTOR_OUT = (
    Entry("delta", "rad", "delta", "Eq. 2", "swivel angle, wrapped to (-pi, pi]"),
    Entry("z_D", "m", "z_D", "Eq. 2", "slider coordinate of D along b3"),
    Entry("theta_dot", "rad/s", "theta_dot", "Eq. 2", "wheel spin rate"),
    Entry("F_t", "N", "F_t", "Eq. 54", "lateral force of the ground on the castor along t"),
    Entry("F_l", "N", "F_l", "Eqs. 10, 40", "longitudinal force along l (rolling resistance + constraint)"),
    Entry("F_n", "N", "F_n", "Eq. 39", "normal force of the ground on the castor"),
    Entry("stability", "1/s", "", "", "d delta_dot / d delta on the contact manifold (negative: stable)"),
    Entry("trailing", "m/s", "", "", "theta_dot L_ex: positive when the wheel trails its stem"),
    Entry("z_F", "m", "z_F", "A.20", "height coordinate of the stem's lower end F"),
    Entry("x_C", "m", "", "A.22", "contact point C along n1 (B at the origin, yaw 0)"),
    Entry("y_C", "m", "", "A.22", "contact point C along n2"),
    Entry("z_D_N", "m", "", "A.19", "height coordinate of the connection D (z down; = z_D in shares mode)"),
    Entry("flags", "-", "", "", "bit mask of the castor's steady.checks.FLAGS (flags.py)"),
)
CASTOR_OUT_NAMES = tuple(e.name for e in _CASTOR_OUT)
#: a castor's outputs beside those above where the castors slip or give (C_alpha, k_lat; compliant.py): JSON
#: keys of each castor, CSV columns ``NAME.alpha``, ``NAME.y_D``, the table's columns
COMPLIANT_OUT = Layout("steady_compliant_out", [
    Entry("alpha", "rad", "alpha", "", "slip angle of the contact point's velocity against the rolling direction "
          "l, sin(alpha) = v_C . t / |v_C| (0: a tyre that does not slip)"),
    Entry("y_D", "m", "y_D", "", "slide of the mount D along b2 on its lateral spring (0: a rigid mount)"),
], "a castor's slip angle and mount slide in the steady state (castor_casadi.steady.compliant)")
COMPLIANT_KEYS = tuple(COMPLIANT_OUT.names)


class Options(NamedTuple):
    """What the steady-state equations depend on besides the model (hashable: kernels are cached by it):
    ``swivel`` one of SWIVEL_MODELS per castor (in the model's castor order), ``terms`` the Fig. 9 split,
    ``newton`` one of NEWTON: "reduced" (default) runs Newton on the castors' swivel angles alone where
    each castor's contact and rolling rows give its z_D and theta_dot exactly (shares mode), "full" on
    all 3 n kinematic unknowns. Both converge to the same root to round-off; the thesis binding keeps
    "full", the iteration whose round-off its stored numbers (tests/data) carry."""
    swivel: tuple
    terms: bool = False
    newton: str = "reduced"


NEWTON = ("reduced", "full")


def options(castors, swivel="multibody", terms: bool = False, where: str = "steady state",
            newton: str = "reduced") -> Options:
    """The Options of a chair with castors ``castors`` (names, in order): ``swivel`` one model for every
    castor, or a mapping {castor: model} (castors not named keep "multibody"), or an Options."""
    if isinstance(swivel, Options):
        return swivel
    castors = tuple(castors)
    if isinstance(swivel, str):
        chosen = dict.fromkeys(castors, swivel)
    elif hasattr(swivel, "items"):
        unknown = [c for c in swivel if c not in castors]
        if unknown:
            raise ValueError(f"{where}: swivel for {', '.join(map(repr, unknown))}: not a castor of this chair; "
                             f"castors: {', '.join(castors)}")
        chosen = {c: swivel.get(c, "multibody") for c in castors}
    else:
        raise ValueError(f"{where}: swivel = {swivel!r}; allowed: {', '.join(SWIVEL_MODELS)} or a mapping "
                         "{castor: model}")
    for c, model in chosen.items():
        if model not in SWIVEL_MODELS:
            raise ValueError(f"{where}: swivel = {model!r}" + (f" (castor {c})" if len(castors) > 1 else "")
                             + f"; allowed: {', '.join(SWIVEL_MODELS)}")
    if not isinstance(terms, bool):
        raise ValueError(f"{where}: terms = {terms!r}; allowed: True or False")
    if newton not in NEWTON:
        raise ValueError(f"{where}: newton = {newton!r}; allowed: {', '.join(NEWTON)}")
    return Options(tuple(chosen[c] for c in castors), terms, newton)


def output_layout(castors, wheels, pose=(), terms: bool = False) -> Layout:
    """The kernel's output vector: chair-level entries (the chair's pose in springs mode; the Fig. 9
    terms with ``terms``), then ``NAME.<entry>`` per castor (and its terms), then ``NAME.F_n`` per fixed
    wheel. It follows from the names alone: a kernel loaded by model version needs no symbolic model."""
    entries = list(_CHAIR_OUT) + [_POSE_OUT[n] for n in pose]
    entries += list(term_split.CHAIR_ENTRIES) if terms else []
    per_castor = _CASTOR_OUT + (term_split.CASTOR_ENTRIES if terms else ())
    for c in castors:
        entries += [Entry(f"{c}.{e.name}", e.unit, e.symbol, e.equation, f"castor {c}: {e.doc}")
                    for e in per_castor]
    entries += [Entry(f"{w}.F_n", "N", "F_n", "Eq. 7", f"normal force of the ground on fixed wheel {w}")
                for w in wheels]
    return Layout("chair_steady_out", entries, "exact steady state of a chair (castor_casadi.steady)")


_OPTS = {"cse": True}
_NEWTON = {"abstol": 1e-14, "abstolStep": 1e-15, "max_iter": 30, "error_on_fail": False}   # the residual decides


def _max_abs(v):
    from ..model import max_abs                 # the max-norm that keeps NaN
    return max_abs(v)


class Equations:
    """Steady-state residual, Newton start and outputs of chair model ``m`` (the chair Model interface)
    with `Options` ``opts`` (default: every castor's multibody swivel row, no term split)."""

    def __init__(self, m, opts: Options | None = None):
        self.m, self.roles = m, Roles.of(m)
        Lq, Ll, Lp = m.layouts["q"], m.layouts["lambda"], m.layouts["p"]
        self.castors = cs = tuple(m.castors)
        self.options = opts = options(cs) if opts is None else opts
        if len(opts.swivel) != len(cs):
            raise ValueError(f"steady state: {len(opts.swivel)} swivel models for {len(cs)} castors")
        n = len(cs)
        self._qi = {(k, c): Lq.index(m.name(k, c)) for c in cs for k in ("delta", "z_D", "theta")}
        own = set(self._qi.values()) | {Lq.index(n_) for n_ in CHAIR_RATES}
        self.free = tuple(name for i, name in enumerate(Lq.names) if i not in own)
        if opts.terms and self.free:
            raise ValueError(term_split.SPRINGS_REFUSAL)
        self.p = p = ca.SX.sym("p", len(Lp))
        self.x = x = ca.SX.sym("x", 3 * n)
        self.y = y = ca.SX.sym("y", len(self.free))
        self.lam = lam = ca.SX.sym("lam", len(Ll))
        self.w = ca.vertcat(x, y, lam)
        q, qd, qdd = (ca.SX.zeros(len(Lq)) for _ in range(3))
        for i, c in enumerate(cs):
            q[self._qi["delta", c]], q[self._qi["z_D", c]] = x[3 * i], x[3 * i + 1]
            qd[self._qi["theta", c]] = x[3 * i + 2]
        for j, name in enumerate(self.free):
            q[Lq.index(name)] = y[j]
        self.rates = rates = self._chair_rates(q, qd, p)
        chair = [Lq.index(n_) for n_ in CHAIR_RATES]
        for j, r in zip(chair, rates):
            qd[j] = r
        qdd[chair[0]], qdd[chair[1]] = -rates[2] * rates[1], rates[2] * rates[0]     # uniform rotation
        self.q, self.qd, self.qdd = q, qd, qdd

        qd_sym = ca.SX.sym("qd", len(Lq))
        C_any = m["C"](q, qd_sym, p)
        self.holonomic = [i for i in range(C_any.numel()) if not ca.depends_on(C_any[i], qd_sym)]
        self.contact = C_any                 # the holonomic rows need no velocities
        C = m["C"](q, qd, p)
        rows = [Ll.index(m.name(k, c)) for c in cs for k in CASTOR_ROWS]
        rows += [r for r in self.holonomic if r not in rows]          # springs mode: the wheels' contacts
        self.kinematic = ca.vertcat(*(C[r] for r in rows))
        self.scale = scale = self.roles.chair(p, "m_wc") * self.roles.chair(p, "g")
        self.eom = (m["M_bar"](q, p) @ qdd + m["C_q"](q, p).T @ lam - m["f"](q, qd, p)) / scale
        for i, c in enumerate(cs):
            if opts.swivel[i] == "eq23":                                    # Eq. 23 for castor c
                self.eom[self._qi["delta", c]] = self.swivel_moment(i) / scale
        self.residual = ca.vertcat(self.kinematic, self.eom)
        self.out_layout = output_layout(cs, self.roles.wheels, [n_ for n_ in BODY_POSE if n_ in self.free],
                                        opts.terms)
        self.outputs = self._outputs(Ll)

    def castor_force(self, i):
        """(F_C, r_C, r_D, d3) of castor i: the ground's force on it at its contact C, F_C = F_l l + F_t t
        + F_n n (Eq. 24; n up), and its points (N components at yaw 0, B at the origin)."""
        if not hasattr(self, "_castor_vectors"):
            m, L = self.m, self.m.layouts["lambda"]
            _, F_rr, l, t = m["contact"](self.q, self.qd, self.p)
            r_C, r_D, _, d3 = m["castor_points"](self.q, self.p)
            vectors = []
            for k, c in enumerate(self.castors):
                lam = {kind: self.lam[L.index(m.name(kind, c))] for kind in CASTOR_ROWS}
                F_C = ((F_rr[k] - lam["longitudinal"]) * l[:, k] - lam["tangent"] * t[:, k]
                       - lam["normal"] * ca.vertcat(0, 0, -1))
                vectors.append((F_C, r_C[:, k], r_D[:, k], d3[:, k]))
            self._castor_vectors = vectors
        return self._castor_vectors[i]

    def swivel_moment(self, i):
        """Eq. 23's M_D . d3 of castor i: the moment of its contact force F_C about the swivel axis through
        D, (r_C - r_D) x F_C . d3."""
        F_C, r_C, r_D, d3 = self.castor_force(i)
        return ca.dot(ca.cross(r_C - r_D, F_C), d3)

    def _chair_rates(self, q, qd, p):
        """(x_B_dot, y_B_dot, zeta_z_dot) from the chair-level rows, which are affine in them."""
        m, Ll = self.m, self.m.layouts["lambda"]
        u = ca.SX.sym("u", 3)
        qd_u = ca.SX(qd)
        for j, name in enumerate(CHAIR_RATES):
            qd_u[m.layouts["q"].index(name)] = u[j]
        C = m["C"](q, qd_u, p)
        rows = ca.vertcat(*(C[Ll.index(r)] for r in CHAIR_ROWS))
        if ca.depends_on(rows, self.x):
            raise ValueError("steady state: the chair-level constraints involve castor coordinates; "
                             "the chair's rates are not determined by them alone")
        J = ca.jacobian(rows, u)
        rates = ca.solve(J, -ca.substitute(rows, u, ca.SX.zeros(3)))
        return [rates[j] for j in range(3)]

    def _outputs(self, Ll):
        m, R, p, lam = self.m, self.roles, self.p, self.lam
        L = {name: lam[i] for i, name in enumerate(Ll.names)}
        out = {"F_P": -L["fixed_velocity"], "M_prime_P": -L["fixed_rotation"],
               "F_rear_lateral": -L["B_tangent"], "residual": _max_abs(self.residual)}
        out |= {name: self.y[j] for j, name in enumerate(self.free) if name in BODY_POSE}
        floor = {k: R.chair(p, k) for k in FLOOR_KEYS if k in R.layout}
        weight = Gravity({"g": R.chair(p, "g")} | floor).normal(R.chair(p, "m_wc"))   # the normal component
        for w in R.wheels:                    # springs: the wheel's contact multiplier; shares: its share
            out[f"{w}.F_n"] = -L[f"normal_{w}"] if f"normal_{w}" in L else R.wheel(p, w, "share") * weight
        F_rr = m["rolling_resistance"](self.q, self.qd, p)
        r_C, r_D, r_F, _ = m["castor_points"](self.q, p)
        stability = self._stability()
        for i, c in enumerate(self.castors):
            delta, z_D, theta_dot = (self.x[3 * i + k] for k in range(3))
            out |= {f"{c}.delta": ca.atan2(ca.sin(delta), ca.cos(delta)), f"{c}.z_D": z_D,
                    f"{c}.theta_dot": theta_dot, f"{c}.F_t": -L[m.name("tangent", c)],
                    f"{c}.F_l": F_rr[i] - L[m.name("longitudinal", c)], f"{c}.F_n": -L[m.name("normal", c)],
                    f"{c}.stability": stability[i], f"{c}.trailing": theta_dot * R.castor(p, c, "L_ex"),
                    f"{c}.z_F": r_F[2, i], f"{c}.x_C": r_C[0, i], f"{c}.y_C": r_C[1, i],
                    f"{c}.z_D_N": r_D[2, i]}
        castors = {c: tuple(out[f"{c}.{k}"] for k in ("z_D_N", "z_F", "F_n", "F_t", "x_C", "y_C"))
                   for c in self.castors}
        wheels = [(R.wheel(p, w, "a"), R.wheel(p, w, "b")) for w in R.wheels]
        out |= plausibility.outputs(castors, wheels, R.chair(p, "kappa"), R.chair(p, "mu"), out["F_P"])
        if self.options.terms:
            out |= term_split.outputs(self, out)
        return ca.vertcat(*(out.pop(n) for n in self.out_layout.names))

    def _stability(self):
        """Per castor: d(delta_dot)/d(delta) on its contact manifold (see the module's docstring): the
        castor's three rows (the rate of its contact, its two rolling rows) solved for its own rates
        (theta_dot, delta_dot, z_D_dot) with the chair's rates and nothing else moving."""
        m, q, p = self.m, self.q, self.p
        Ll = m.layouts["lambda"]
        C_q = m["C_q"](q, p)
        held = ca.SX(self.qd)
        for c in self.castors:
            held[self._qi["theta", c]] = 0
        values = []
        for i, c in enumerate(self.castors):
            rows = [Ll.index(m.name(k, c)) for k in CASTOR_ROWS]
            cols = [self._qi[k, c] for k in ("theta", "delta", "z_D")]
            A = ca.vertcat(*(ca.horzcat(*(C_q[r, j] for j in cols)) for r in rows))
            rhs = -ca.vertcat(*(C_q[r, :] @ held for r in rows))
            delta_dot = ca.solve(A, rhs)[1]
            delta, z_D = self.x[3 * i], self.x[3 * i + 1]
            dC = ca.jacobian(self.contact[rows[0]], ca.vertcat(delta, z_D))
            g = ca.jacobian(delta_dot, ca.vertcat(delta, z_D))
            values.append(g[0] - g[1] * dC[0] / dC[1])
        return values

    def start(self, p, branch):
        """Newton's start per castor from the planar geometry at its mount: the rolling direction
        perpendicular to the line from the turn centre (0, r_turn) to the contact, the contact L_ex behind
        the stem's lower end F, ``kappa a_F cos(delta) + (kappa b_F - 1) sin(delta) = kappa L_ex`` (A.77 to
        first order); ``branch[i]`` = +1 puts castor i's wheel behind its stem (the + root), -1 ahead.
        Returns x (3 n): each castor's delta, z_D = -(r_w + L_df), theta_dot = v_wc cos(delta) / r_w."""
        R = self.roles
        kappa, v = R.chair(p, "kappa"), R.chair(p, "v_wc")
        x = []
        for i, c in enumerate(self.castors):
            P = {k: R.castor(p, c, k) for k in ("a_f", "b_f", "L_df", "phi_x", "phi_y", "L_ex", "r_w")}
            a_F = P["a_f"] + P["L_df"] * ca.sin(P["phi_y"]) * ca.cos(P["phi_x"])
            b_F = P["b_f"] - P["L_df"] * ca.sin(P["phi_x"])
            A, B = kappa * a_F, kappa * b_F - 1
            cos_ = ca.fmin(1, ca.fmax(-1, kappa * P["L_ex"] / ca.sqrt(A ** 2 + B ** 2)))
            delta = ca.atan2(B, A) + branch[i] * ca.acos(cos_)
            delta = ca.atan2(ca.sin(delta), ca.cos(delta))
            x += [delta, -(P["r_w"] + P["L_df"]), v * ca.cos(delta) / P["r_w"]]
        return ca.vertcat(*x)

    def _eliminated(self):
        """Each castor's z_D and theta_dot as functions of its delta, where the rows allow it exactly:
        the contact row affine in z_D (the slider moves D along the vertical b3) and the longitudinal
        row affine in theta_dot (a velocity constraint); then only the tangent rows remain, one equation
        in delta per castor. Returns (x as an SX of the deltas, the tangent rows of the deltas), or None
        where a row is not affine (Newton then runs on all 3 n unknowns)."""
        n = len(self.castors)
        deltas = [self.x[3 * i] for i in range(n)]
        x, rows = [], []
        for i in range(n):
            contact, longitudinal, tangent = (self.kinematic[3 * i + k] for k in range(3))
            z, th = self.x[3 * i + 1], self.x[3 * i + 2]
            dc, dl = ca.jacobian(contact, z), ca.jacobian(longitudinal, th)
            if ca.depends_on(dc, z) or ca.depends_on(contact, th) or ca.depends_on(dl, th):
                return None
            z_of = -ca.substitute(contact, z, 0) / dc
            th_of = ca.substitute(-ca.substitute(longitudinal, th, 0) / dl, z, z_of)
            x += [deltas[i], z_of, th_of]
            rows.append(ca.substitute(ca.substitute(tangent, th, th_of), z, z_of))
        x = ca.vertcat(*x)
        others = ca.vertcat(*(self.x[3 * i + k] for i in range(n) for k in (1, 2)))
        if ca.depends_on(ca.vertcat(x, *rows), others):
            return None                    # a castor's rows involve another castor's z_D or theta_dot
        return x, ca.vertcat(*rows)

    def solution(self, p, branch):
        """The root w of parameters ``p`` from the start of ``branch`` (SX or MX of the inputs): Newton
        from `start` (shares mode: on the deltas alone where `_eliminated` applies and the options ask
        for it, else on all kinematic unknowns; then the multipliers), or the springs mode's solve
        (`_springs`). The Newton and multiplier Functions are built once and shared by every call."""
        if self._root is None:
            self._root = self._springs() if self.free else self._shares()
        return self._root(self.start(p, branch), p)

    _root = None

    def point(self) -> ca.Function:
        """(p, branch) -> outputs of the root from `solution` (one point)."""
        p = ca.SX.sym("p", self.p.numel())
        branch = ca.SX.sym("branch", len(self.castors))
        out = ca.Function("steady_root_outputs", [self.w, self.p], [self.outputs], _OPTS)
        return ca.Function("steady_point", [p, branch], [out(self.solution(p, branch), p)], ["p", "branch"],
                           ["out"], _OPTS)

    def _shares(self):
        A = ca.jacobian(self.eom, self.lam)
        c = ca.substitute(self.eom, self.lam, ca.SX.zeros(self.lam.numel()))
        lin = ca.Function("steady_multipliers", [self.x, self.p], [ca.solve(A, -c)], _OPTS)
        reduced = self._eliminated() if self.options.newton == "reduced" else None
        if reduced is None:
            kin = ca.Function("steady_kinematics", [self.x, self.p], [self.kinematic], _OPTS)
            newton = ca.rootfinder("steady_newton", "fast_newton", kin, _NEWTON)

            def root(x0, p):
                x = newton(x0, p)
                return ca.vertcat(x, lin(x, p))
            return root
        x_of, rows = reduced
        d = ca.vertcat(*(self.x[3 * i] for i in range(len(self.castors))))
        tangent = ca.Function("steady_tangent", [d, self.p], [rows], _OPTS)
        newton = ca.rootfinder("steady_newton", "fast_newton", tangent, _NEWTON)
        x_of = ca.Function("steady_x", [d, self.p], [x_of], _OPTS)

        def root(x0, p):
            x = x_of(newton(x0[::3], p), p)
            return ca.vertcat(x, lin(x, p))
        return root

    def _springs(self):
        """Springs mode: Newton on the kinematic rows at the reference pose of the chair (heave, pitch,
        roll 0; the wheels' sliders and the castors free), the multipliers of that pose by least squares,
        then Newton on the whole system (every unknown, every row) from there."""
        Lq = self.m.layouts["q"]
        body = [j for j, name in enumerate(self.free) if name in BODY_POSE]
        sliders = [j for j in range(len(self.free)) if j not in body]
        u = ca.vertcat(self.x, *(self.y[j] for j in sliders))
        level = ca.vertcat(*(self.y[j] for j in body))
        kin = ca.substitute(self.kinematic, level, ca.SX.zeros(level.numel()))
        if kin.numel() != u.numel():
            raise ValueError(f"steady state: {kin.numel()} kinematic rows for {u.numel()} unknowns at the "
                             "reference pose; the chair's free positions are not the springs mode's")
        first = ca.rootfinder("steady_pose", "fast_newton",
                              ca.Function("steady_pose_rows", [u, self.p], [kin], _OPTS), _NEWTON)
        A = ca.jacobian(self.eom, self.lam)
        c = ca.substitute(self.eom, self.lam, ca.SX.zeros(self.lam.numel()))
        least = ca.Function("steady_lambda0", [self.x, self.y, self.p], [ca.solve(A.T @ A, -A.T @ c)], _OPTS)
        whole = ca.rootfinder("steady_newton", "fast_newton",
                              ca.Function("steady_rows", [self.w, self.p], [self.residual], _OPTS), _NEWTON)

        def root(x0, p):
            q0 = self.m["initial_guess"](p)[0]
            u1 = first(ca.vertcat(x0, *(q0[Lq.index(self.free[j])] for j in sliders)), p)
            y1 = ca.vertcat(*[u1[self.x.numel() + sliders.index(j)] if j in sliders else 0
                              for j in range(len(self.free))])
            x1 = u1[:self.x.numel()]
            return whole(ca.vertcat(x1, y1, least(x1, y1, p)), p)
        return root
