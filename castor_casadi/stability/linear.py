"""The linearised equations of motion of a chair about its straight run or steady turn.

Operating point: the chair's exact steady state (castor_casadi.steady, uniform circular motion of
B at speed v_wc and curvature kappa; kappa = 0: the straight run), each castor on its ``branch``
(default "trailing": the wheel behind its stem, as a castor runs for v_wc > 0).

Caregiver (``caregiver``):

- ``"free"`` (the free chair): the caregiver's constraints (Eqs. 43-44) are replaced by the applied load
  of the free-input mode, a push force F_P along b1 at P and no free moment (M_P = 0). F_P is the steady
  state's (it balances the rolling resistance, F_P = -lambda_fixed_velocity, Eq. 55), and the push line
  is the one that needs no free moment there: b_P = -M'_P / F_P (Eq. 22's zero-moment push position), so
  that the straight run (or the turn) is a steady motion of the free equations. F_P stays constant and
  along b1 (a follower force) when the chair is disturbed; its moment about b3, -b_P F_P, is then
  constant too, so the linearisation is the same as with the chair's own b_P and a constant free moment
  M_P = M'_P + b_P F_P (tests/test_stability.py). The alternative, a caregiver holding the handle with a
  spring-damper, adds the caregiver's stiffness and damping to the chair's yaw and would measure the
  caregiver's tuning as much as the castor; the constant force isolates what the castor does to a chair
  that is pushed but not steered, the question of a weave or shimmy.
- ``"constraint"`` (the prescribed motion of the thesis): the chair moves as the caregiver prescribes;
  each castor's swivel is then a first-order system whose eigenvalue is the steady-state module's
  d(delta_dot)/d(delta).

Coordinates (``frame``):

- ``"body"`` (default): the chair's velocity in its own triad, u = (u_1, u_2, omega) with
  (x_B_dot, y_B_dot) = R(zeta_z) (u_1, u_2) and zeta_z_dot = omega; the equations are projected on u
  (M' = S^T M S, f' = S^T (f - M S_dot u), the constraints of (q, S u)). They do not depend on x_B, y_B,
  zeta_z (a chair on a level floor), which drop out as ignorable, and a steady turn is an operating point
  with constant u. The speeds are ``x_B_dot`` = u_1 (forward speed) and ``zeta_z_dot`` = omega (yaw rate).
- ``"inertial"``: the model's own coordinates (castor_casadi.stability.linearise as for the bicycle); straight
  running only (in a turn x_B_dot, y_B_dot are not constant); the heading zeta_z is then a state, with
  a zero eigenvalue. Both frames give the same eigenvalues otherwise (a test).

Minimal state: each castor's swivel delta (``delta`` or ``delta_NAME``), and for the free chair the
forward speed and the yaw rate (plus the heading in the inertial frame); in load mode "springs" (prescribed
motion only) the chair body's heave z_B, pitch zeta_y and roll zeta_x and their rates as well (the castors'
and wheels' sliders follow their contacts). The free chair's forward speed
is neutral in a straight run (any speed is a straight run with the same F_P: rolling resistance does not
depend on the speed, Eq. 10), as is its heading: structural zero eigenvalues.

On an inclined floor (castor_casadi.mechanics.floor) the equations depend on the heading zeta_z (the
weight's pull along the floor turns relative to the chair as it yaws), so zeta_z is a state in both
frames; only the straight run is a steady motion there (the steady solver refuses a turn). The heading enters
the equations through gravity alone, so it is neutral exactly when the potential's second derivatives
by the heading and the chair's other non-ignorable coordinates vanish at the operating point (the
weights' yaw stiffness, W (a_G sin(grade) - b_G sin(cross_slope)) for the chair's weight: a pure
cross-slope with G on the centre line); a change of heading then only changes the push the run needs
(a zero eigenvalue in a Jordan chain with the speed). Else (a grade) it has its own eigenvalue: going up
a ramp with G ahead of the axle the weight turns the chair across the slope (unstable), going down it
straightens it.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from .linearise import ConstrainedEquations, Linearisation, LinearisationError

CAREGIVERS = ("free", "constraint")
FRAMES = ("body", "inertial")
#: the chair body's coordinates (castor_casadi.mechanics.components.chair_body)
CHAIR_Q = ("x_B", "y_B", "zeta_z")
#: speeds of the free chair's minimal state
FREE_SPEEDS = ("x_B_dot", "zeta_z_dot")
#: the chair body's coordinates in load mode "springs" and their mode labels
POSE = {"z_B": "heave", "zeta_y": "pitch", "zeta_x": "roll"}
#: |F_P| / (m_wc g) below which the push force is taken as zero (no rolling resistance): the chair's own
#: b_P with the constant free moment M_P = M'_P + b_P F_P of the steady state (the same linearisation)
PUSH_TOL = 1e-9


def body_frame(m) -> ConstrainedEquations:
    """The equations of chair model ``m`` in body-frame velocities (see the module docstring)."""
    names = tuple(m.layouts["q"].names)
    n = len(names)
    ix, iy, iz = (names.index(c) for c in CHAIR_Q)
    zeta = m.q[iz]
    u = ca.SX.sym("u", n)
    S = ca.SX.eye(n)
    S[ix, ix], S[ix, iy], S[iy, ix], S[iy, iy] = ca.cos(zeta), -ca.sin(zeta), ca.sin(zeta), ca.cos(zeta)
    qd = S @ u
    S_dot_u = ca.jacobian(qd, zeta) * u[iz]                       # d(S u)/d zeta * zeta_dot, u held
    sub = lambda e: ca.substitute(e, m.qd, qd)                    # noqa: E731
    M = S.T @ m.M_bar @ S
    f = S.T @ (sub(m.f) - m.M_bar @ S_dot_u)
    return ConstrainedEquations(m.q, u, m.p, names, M, f, m.C_h, sub(m.C_nh))


def inertial_frame(m) -> ConstrainedEquations:
    return ConstrainedEquations(m.q, m.qd, m.p, tuple(m.layouts["q"].names), m.M_bar, m.f, m.C_h, m.C_nh)


@dataclass(frozen=True)
class OperatingPoint:
    """The steady motion a linearisation is taken about: state (q0, qd0) (qd0 in the frame's speeds),
    parameters p (free chair: F_P, the push line b_P, M_P = 0), and the steady state ``steady``
    (steady.ChairSteadyState) it comes from."""
    q0: np.ndarray
    qd0: np.ndarray
    p: np.ndarray
    steady: object
    F_P: float
    b_P: float


@dataclass(frozen=True)
class ModelNames:
    """The entry names a linearisation reads from its model (`castor_casadi.model.Model`): the q, p, lambda
    and reactions layouts' names, the castors with their entry suffixes and the number of holonomic rows.
    Saved beside its Functions (`ChairLinearisation`), so that a warm process needs no model."""
    q: tuple
    p: tuple
    lam: tuple
    reactions: tuple
    castors: tuple
    suffixes: tuple
    n_h: int

    @classmethod
    def of(cls, m) -> "ModelNames":
        return cls(*(tuple(m.layouts[k].names) for k in ("q", "p", "lambda", "reactions")), tuple(m.castors),
                   tuple(m.binding.suffix(c) for c in m.castors), m.system.n_h)

    @classmethod
    def from_json(cls, data: dict) -> "ModelNames":
        return cls(**{k: (v if k == "n_h" else tuple(v)) for k, v in data.items()})

    def as_json(self) -> dict:
        return {k: (v if k == "n_h" else list(v)) for k, v in self.__dict__.items()}

    def suffix(self, castor: str) -> str:
        return self.suffixes[self.castors.index(castor)]

    def name(self, kind: str, castor: str) -> str:
        """A castor's entry ``kind`` (``delta_f2``; ``delta`` for a chair with one castor), as `Model.name`."""
        return kind + self.suffix(castor)


def _set_name(structure, caregiver: str, method: str, frame: str) -> str:
    """The name of a linearisation's FunctionSet (function_cache.serialized_set) and the prefix of its
    Functions' names."""
    from ..compiled.function_cache import model_key
    return f"lin_{model_key(structure, caregiver, method, frame)}"


def _compliances(structure) -> dict:
    """castor -> its `Compliance` (issue 20; none for a structure without compliances)."""
    return {c: structure.compliance(c) for c in structure.castors} if hasattr(structure, "compliance") else {}


def _frame_equations(m, frame: str) -> ConstrainedEquations:
    return body_frame(m) if frame == "body" else inertial_frame(m)


def _build_set(name: str, structure, caregiver: str, method: str, frame: str):
    """The Functions of a linearisation from the symbolic models (what `ChairLinearisation` builds once per
    model version and keeps as serialised graphs; castor_casadi.compiled.function_cache.serialized_set):
    ``kkt``, ``lin`` (linearise.functions of the frame's equations); ``C``, ``C_q`` of the model and
    ``rates_C``, ``rates_C_q`` of the constraint-mode model (the steady rates); ``heading_stiffness`` (the
    row d2V / d zeta_z dq) and, for compliant castors, ``slip`` (`_SlipRefinement`); and as data the
    models' `ModelNames` and the equations' state names."""
    from ..compiled.function_cache import FunctionSet, renamed
    from ..model import chair_model
    from .linearise import functions
    m = chair_model(structure, caregiver, "exact", method)
    equations = _frame_equations(m, frame)
    kkt, lin = functions(equations, f"{name}_")
    rates = chair_model(structure, "constraint", "exact", method) if caregiver == "free" else m
    out = {"kkt": kkt, "lin": lin} | {f"{prefix}{k}": renamed(model[k], f"{name}_{prefix}{k}")
                                      for prefix, model in (("", m), ("rates_", rates)) for k in ("C", "C_q")}
    V = m["energy"](m.q, m.qd, m.p)[1]
    zeta = m.q[m.layouts["q"].index("zeta_z")]
    out["heading_stiffness"] = ca.Function(f"{name}_heading_stiffness", [m.q, m.p],
                                           [ca.jacobian(ca.gradient(V, zeta), m.q)], {"cse": True})
    meta = {"model": ModelNames.of(m).as_json(), "rates": ModelNames.of(rates).as_json(),
            "state_names": list(equations.state_names)}
    compliances = _compliances(structure)
    if any(not cm.rigid for cm in compliances.values()):
        out["slip"], meta["slip"] = _SlipRefinement.build(rates, compliances, f"{name}_slip")
    return FunctionSet(out, meta)


class ChairLinearisation:
    """The linearisation of one chair structure's model (caregiver, method, frame), built once
    (`linearisation` caches it); `at` evaluates it for a chair of that structure.

    Its Functions are built once per model version and kept in the compile cache as CasADi's serialised
    graphs (castor_casadi.compiled.function_cache.serialized_set; `_build_set`): a warm process loads them
    and builds no model (they are called a few hundred times a run: compiling them would save little and
    cost seconds per chair structure on a cold cache); `model` builds the caregiver's model on demand (for
    callers that need its expressions)."""

    def __init__(self, structure, caregiver: str = "free", method: str = "tmt", frame: str = "body"):
        from ..compiled import function_cache
        for name, value, allowed in (("caregiver", caregiver, CAREGIVERS), ("frame", frame, FRAMES)):
            if value not in allowed:
                raise ValueError(f"{name} = {value!r}; allowed: {', '.join(allowed)}")
        if structure.load_mode == "springs" and caregiver == "free":
            raise ValueError("load mode 'springs' with the free caregiver is not analysed: the steady state "
                             "(castor_casadi.steady) is the prescribed motion's, whose free moment acts about n3 "
                             "(Eq. 44), "
                             "while the free chair's M_P acts about the pitched and rolled b3, so the free chair "
                             "runs straight in another pose, which is not solved here; allowed: load mode "
                             "'shares', or --caregiver constraint")
        self.structure, self.caregiver, self.method, self.frame = structure, caregiver, method, frame
        #: the castors' compliances (issue 20): a sprung mount's slide y_D is a coordinate, a relaxing tyre's
        #: force J_t_dot a speed; a tyre that slips frees the swivel's rate (no Eq. 41 to fix it), a sprung
        #: mount on a tyre that does not slip the mount's rate
        self.compliances = _compliances(structure)
        if any(not cm.rigid for cm in self.compliances.values()) and structure.load_mode == "springs":
            raise ValueError("castor compliances (C_alpha, k_lat, a_fc) in load mode 'springs' are not analysed "
                             "here (the operating point's refinement holds the pose); allowed: load mode 'shares'")
        name = _set_name(structure, caregiver, method, frame)
        fs = self.functions = function_cache.serialized_set(
            name, lambda: _build_set(name, structure, caregiver, method, frame))
        names = self.names = ModelNames.from_json(fs.meta["model"])
        self.rates_names = ModelNames.from_json(fs.meta["rates"])
        self.castors = names.castors
        self.swivels = tuple(names.name("delta", c) for c in self.castors)
        #: springs mode: the chair body's heave, pitch and roll (on the castors' and wheels' springs)
        self.pose = tuple(n for n in POSE if n in names.q)
        mounts, rates, self.compliance_labels = (), (), {}
        for c, cm in self.compliances.items():
            if cm.mount == "sprung":
                mounts += (names.name("y_D", c),)
                rates += (names.name("y_D", c) + "_dot",)
            if cm.tyre != "rolling":
                rates += (names.name("delta", c) + "_dot",)
            if cm.tyre == "relaxing":
                rates += (names.name("J_t", c) + "_dot",)
            suffix = names.suffix(c)
            self.compliance_labels |= {f"y_D{suffix}": f"mount {c}", f"y_D{suffix}_dot": f"mount {c}",
                                       f"J_t{suffix}_dot": f"tyre {c}"}
        #: an inclined floor: the heading is a state in both frames (the equations depend on it)
        self.inclined = getattr(structure, "floor", "level") == "inclined"
        coordinates = (("zeta_z",) if frame == "inertial" or self.inclined else ()) + self.swivels + mounts + self.pose
        speeds = (FREE_SPEEDS if caregiver == "free" else ()) + rates + tuple(f"{n}_dot" for n in self.pose)
        self.linearisation = Linearisation.from_functions(fs["kkt"], fs["lin"], fs.meta["state_names"],
                                                          coordinates, speeds)
        #: what each state of the minimal state is, for the mode labels
        self.labels = {"zeta_z": "heading", "x_B_dot": "speed", "zeta_z_dot": "yaw"} | {
            s: f"swivel {c}" for s, c in zip(self.swivels, self.castors)} | {
            s + "_dot": f"swivel {c}" for s, c in zip(self.swivels, self.castors)} | {
            n: POSE[n] for n in self.pose} | {f"{n}_dot": POSE[n] for n in self.pose} | self.compliance_labels
        #: the columns of the heading stiffness row (d2V / d zeta_z dq) of the non-ignorable coordinates
        self._heading_columns = [names.q.index(n) for n in coordinates]
        self._slip = _SlipRefinement(fs["slip"], fs.meta["slip"]) if "slip" in fs.functions else None

    @functools.cached_property
    def model(self):
        """The caregiver's symbolic model (castor_casadi.model.chair_model), built on first use."""
        from ..model import chair_model
        return chair_model(self.structure, self.caregiver, "exact", self.method)

    def scales(self, chair) -> dict:
        """Amplitude scales of the compliances' states for the mode labels (modes.classify): a mount's slide
        over the castor's trail, a tyre's force over its cornering stiffness (both then angles)."""
        m, out = self.names, {}
        for c, cm in self.compliances.items():
            castor = chair.component(c)
            if cm.mount == "sprung":
                out |= {m.name("y_D", c): 1 / castor.L_ex, m.name("y_D", c) + "_dot": 1 / castor.L_ex}
            if cm.tyre == "relaxing":
                out[m.name("J_t", c) + "_dot"] = 1 / castor.C_alpha
        return out

    def neutral(self, kappa: float, op: "OperatingPoint | None" = None, tol: float = 1e-12) -> int:
        """The number of structural zero eigenvalues: the free chair's forward speed in a straight run (a
        straight run at any speed needs the same F_P, on any floor) and the heading: always in the inertial
        frame on a level floor; on an inclined floor where the weights' heading stiffness vanishes at the
        operating point ``op`` (see the module docstring; relative ``tol`` of m_wc g times 1 m)."""
        heading = self.frame == "inertial"
        if self.inclined:
            if op is None:
                raise ValueError("an inclined floor: the heading's neutrality needs the operating point")
            Lp = self.names.p
            weight = float(op.p[Lp.index("m_wc")] * op.p[Lp.index("g")])
            row = self.functions["heading_stiffness"](op.q0, op.p).full().ravel()[self._heading_columns]
            stiffness = np.abs(row).max()
            heading = stiffness <= tol * weight
        return int(heading) + (self.caregiver == "free" and kappa == 0)

    def operating_point(self, chair, v_wc: float, kappa: float = 0.0, branch: str = "trailing",
                        rigid=None) -> OperatingPoint:
        """The steady motion of ``chair`` at speed ``v_wc`` > 0 and curvature ``kappa``, from the rigid castors'
        steady state ``rigid`` (steady.ChairSteadyState of ``chair.without_compliances()`` at that point;
        default: solved here on ``branch``)."""
        from .. import steady
        if not (isinstance(v_wc, (int, float)) and math.isfinite(v_wc) and v_wc > 0):
            raise ValueError(f"v_wc = {v_wc!r} m/s; allowed: finite speeds > 0 (the castors trail their stems)")
        if not math.isfinite(kappa):
            raise ValueError(f"kappa = {kappa!r} 1/m; allowed: finite curvatures")
        if kappa != 0 and self.frame == "inertial":
            raise ValueError(f"kappa = {kappa!r} 1/m: a turn is not a steady motion in the inertial frame's "
                             "coordinates (x_B_dot, y_B_dot rotate); use frame='body'")
        if chair.structure != self.structure:
            raise ValueError(f"chair {chair.name}: its structure is not the one this linearisation was built for")
        s = rigid if rigid is not None else steady.solve(chair.without_compliances(), kappa=kappa, v_wc=v_wc,
                                                         branch=branch)
        m = self.names
        Lq, Lp = m.q, m.p
        q0 = np.zeros(len(Lq))
        known = {"x_B", "y_B", "zeta_z"}
        for c in s.castors:
            for kind in ("delta", "z_D"):
                q0[Lq.index(m.name(kind, c.name))] = getattr(c, kind)
                known.add(m.name(kind, c.name))
            known.add(m.name("theta", c.name))
        for name, value in (getattr(s, "pose", None) or {}).items():
            q0[Lq.index(name)] = value
            known.add(name)
        p = np.array(chair.to_vector(), float)
        p[Lp.index("v_wc")], p[Lp.index("kappa")] = v_wc, kappa
        q0 = self._contacts(q0, p, [j for j, n in enumerate(Lq) if n not in known and n in self._holonomic])
        qd0 = self._rates(q0, p)
        F_P, b_P, M_prime_P = s.F_P, float(p[Lp.index("b_P")]), s.M_prime_P
        if self._slip is not None:       # compliances: the tyres' slip and the mounts' deflection under F_t
            q0, qd0, F_P, M_prime_P = self._slip.refine(q0, qd0, p)
        if self.caregiver == "free":
            weight = float(p[Lp.index("m_wc")] * p[Lp.index("g")])
            if abs(F_P) > PUSH_TOL * weight:
                b_P, M_P = -M_prime_P / F_P, 0.0
            else:                        # no rolling resistance: no push line; the same constant moment
                M_P = M_prime_P + b_P * F_P
            p[Lp.index("F_P")], p[Lp.index("b_P")], p[Lp.index("M_P")] = F_P, b_P, M_P
        return OperatingPoint(q0, qd0, p, s, F_P, b_P)

    @functools.cached_property
    def _holonomic(self) -> set:
        """The coordinates the holonomic rows solve for (the fixed wheels' sliders); the compliances'
        coordinates (y_D, J_t) are not among them."""
        return {n for n in self.names.q if not n.startswith(("y_D", "J_t"))}

    def _contacts(self, q0, p, unknown, tol: float = 1e-14):
        """q0 with the coordinates ``unknown`` (springs mode: the fixed wheels' sliders) solved from the
        holonomic rows (Newton, least squares)."""
        if not unknown:
            return q0
        fs, n_h = self.functions, self.names.n_h
        q = q0.copy()
        for _ in range(20):
            C = fs["C"](q, np.zeros(q.size), p).full().ravel()[:n_h]
            if np.abs(C).max() <= tol:
                return q
            J = fs["C_q"](q, p).full()[:n_h][:, unknown]
            q[unknown] -= np.linalg.lstsq(J, C, rcond=None)[0]
        raise LinearisationError(f"the contacts of {', '.join(self.names.q[j] for j in unknown)} did not "
                                 f"converge: max |C_h| = {np.abs(C).max():.3g} m")

    def _rates(self, q0, p):
        """The steady rates at q0: the swivels, sliders and pose stand still; the chair's (x_B, y_B, zeta_z)
        and the wheels' spin rates solve the nonholonomic rows of the constraint-mode model (the rigid
        axle's lateral no-slip, the caregiver's Eqs. 43-44 with v_wc and kappa, each castor's rolling
        row), which are affine in them."""
        m, fs = self.rates_names, self.functions
        Lq, Ll = m.q, m.lam
        unknown = [Lq.index(n) for n in ("x_B", "y_B", "zeta_z")] + [Lq.index(m.name("theta", c)) for c in m.castors]
        rows = [Ll.index(r) for r in ("B_tangent", "fixed_velocity", "fixed_rotation")]
        rows += [Ll.index(m.name("longitudinal", c)) for c in m.castors]
        b = fs["rates_C"](q0, np.zeros(q0.size), p).full().ravel()[rows]
        J = fs["rates_C_q"](q0, p).full()[rows][:, unknown]
        qd0 = np.zeros(q0.size)
        qd0[unknown] = np.linalg.solve(J, -b)
        return qd0

    def at(self, chair, v_wc: float, kappa: float = 0.0, branch: str = "trailing"):
        """(linearise.LinearModel, OperatingPoint) of ``chair`` at (v_wc, kappa)."""
        op = self.operating_point(chair, v_wc, kappa, branch)
        try:
            lm = self.linearisation.at(op.q0, op.qd0, op.p)
        except LinearisationError as exc:
            raise LinearisationError(f"chair {chair.name} at v_wc = {v_wc:g} m/s, kappa = {kappa:g} 1/m: "
                                     f"{exc}") from None
        return lm, op


class _SlipRefinement:
    """The steady motion of a chair whose castors have compliances (issue 20), from the rigid castors'
    (castor_casadi.steady) by Newton's method on the constraint-mode model's own equations: for each compliant
    castor, its delta, z_D, theta_dot and (sprung mount) y_D, (relaxing tyre) J_t_dot such that its
    contact and rolling rows (a tyre that does not slip: its lateral row too) hold and delta (a tyre that
    slips), y_D and J_t_dot do not accelerate (the tyre's force then
    equals -C_alpha sin(alpha), the mount's spring carries it). The chair's motion is the caregiver's
    (prescribed) one, so the other castors keep their states. F_P and M'_P are the refined state's."""

    def __init__(self, f: ca.Function, meta: dict):
        self.f = f
        self.q_unknown, self.qd_unknown = meta["q_unknown"], meta["qd_unknown"]
        self._F_P, self._M_prime_P = meta["F_P"], meta["M_prime_P"]

    @staticmethod
    def build(m, compliances: dict, name: str = "slip_refinement") -> tuple:
        """(the Function (q, qd, p) -> (residual, its Jacobian by the unknowns, the reactions), the data of
        `__init__`: the unknowns' indices and the reactions' F_P and M'_P) of the constraint-mode model ``m``."""
        Lq, Ll = m.layouts["q"], m.layouts["lambda"]
        q_unknown, qd_unknown, rows, accel = [], [], [], []
        for c, cm in compliances.items():
            if cm.rigid:
                continue
            q_unknown += [Lq.index(m.name("delta", c)), Lq.index(m.name("z_D", c))]
            qd_unknown += [Lq.index(m.name("theta", c))]
            rows += [Ll.index(m.name("normal", c)), Ll.index(m.name("longitudinal", c))]
            if cm.tyre == "rolling":     # a tyre without slip (on a sprung mount): its Eq. 41 fixes delta
                rows.append(Ll.index(m.name("tangent", c)))
            else:                        # a tyre that slips: the swivel does not accelerate
                accel += [Lq.index(m.name("delta", c))]
            if cm.mount == "sprung":
                q_unknown.append(Lq.index(m.name("y_D", c)))
                accel.append(Lq.index(m.name("y_D", c)))
            if cm.tyre == "relaxing":
                qd_unknown.append(Lq.index(m.name("J_t", c)))
                accel.append(Lq.index(m.name("J_t", c)))
        residual = ca.vertcat(ca.vertcat(m.C_h, m.C_nh)[rows], m.qdd[accel])
        x = ca.vertcat(m.q[q_unknown], m.qd[qd_unknown])
        f = ca.Function(name, [m.q, m.qd, m.p], [residual, ca.jacobian(residual, x), m.reaction_expr],
                        {"cse": True})
        reactions = m.layouts["reactions"]
        return f, {"q_unknown": q_unknown, "qd_unknown": qd_unknown, "F_P": reactions.index("F_P"),
                   "M_prime_P": reactions.index("M_prime_P")}

    def refine(self, q0, qd0, p, tol: float = 1e-13, max_iter: int = 30):
        """Newton until each residual row over its Jacobian row's norm (the unknowns' distance to its root,
        whatever the row's scale: a stiff tyre's force rate beside a contact in m) is below ``tol`` times
        the unknowns' size."""
        q, qd = np.array(q0, float), np.array(qd0, float)
        nq = len(self.q_unknown)
        for _ in range(max_iter):
            r, J, _ = (np.asarray(v, float) for v in self.f(q, qd, p))
            r = r.ravel()
            distance = np.abs(r) / np.maximum(np.abs(J).max(axis=1), 1e-300)
            size = max(1.0, np.abs(q[self.q_unknown]).max(), np.abs(qd[self.qd_unknown]).max())
            if distance.max() <= tol * size:
                break
            dx = np.linalg.solve(J, -r)
            q[self.q_unknown] += dx[:nq]
            qd[self.qd_unknown] += dx[nq:]
        else:
            raise LinearisationError(f"the steady motion with the castors' compliances did not converge: max "
                                     f"|residual| / |d residual / d unknowns| = {distance.max():.3g}")
        reactions = np.asarray(self.f(q, qd, p)[2], float).ravel()
        return q, qd, float(reactions[self._F_P]), float(reactions[self._M_prime_P])


@dataclass(frozen=True)
class CompliantCastor:
    """One castor's steady state with its compliances (issue 20): swivel delta (rad), the tyre's lateral
    force F_t (N, along t), its slip angle alpha (rad; 0 for a tyre without slip) and the mount's slide
    y_D (m; 0 for a rigid mount)."""
    name: str
    delta: float
    F_t: float
    alpha: float
    y_D: float


def compliant_steady(chair, v_wc: float, kappa: float = 0.0, branch: str = "trailing") -> dict:
    """The steady motion of ``chair`` with its castors' compliances (castor_casadi.steady.solve, which
    refines the rigid castors' state by `_SlipRefinement`): per castor a `CompliantCastor`, and the
    caregiver's F_P and M'_P. In a straight line it is the rigid castors' wherever F_t = 0 (an upright
    castor); in a turn a tyre's slip angle alpha = -asin(F_t / C_alpha) appears and a sprung mount deflects
    under the castor's lateral load (its tyre's F_t, the b2 part of its rolling resistance and its
    centripetal force), k_lat y_D."""
    from .. import steady
    s = steady.solve(chair, kappa=kappa, v_wc=v_wc, branch=branch)
    castors = [CompliantCastor(c.name, c.delta, c.F_t, c.alpha or 0.0, c.y_D or 0.0) for c in s.castors]
    return {"castors": castors, "F_P": s.F_P, "M_prime_P": s.M_prime_P}


@functools.lru_cache(maxsize=None)
def linearisation(structure, caregiver: str = "free", method: str = "tmt", frame: str = "body") -> ChairLinearisation:
    """The `ChairLinearisation` of a structure and options, built once per process."""
    return ChairLinearisation(structure, caregiver, method, frame)
