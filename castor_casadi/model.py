"""The symbolic model of a chair, built once per chair structure and set of options, exposed as CasADi
Functions.

Data flow: parameters -> components (castor_casadi.mechanics) assembled by a binding
(castor_casadi.bindings) -> this module (SX expressions) -> Functions -> (generated C | numerics).
`model()` is the thesis chair on the legacy parameter vector ``p`` (layout ``parameters.P_NAMES``);
`chair_model(structure)` is any chair structure on its own p (``structure.p_layout()``). Both have the same
interface: every Function takes the parameter vector p, so one build serves every design; the vectors are
``m.layouts`` ("q", "q_dot", "lambda", "p"), the castors ``m.castors`` and a castor's entries
``m.name(kind, castor)``.

Functions of a `Model` (name: inputs -> outputs):
    M_bar:     (q, p) -> M_bar                       generalized mass matrix (Eq. 48)
    f:         (q, qd, p) -> f                       generalized forces incl. convective terms (Eq. 48)
    C:         (q, qd, p) -> C                       constraint residuals (holonomic; nonholonomic)
    C_q:       (q, p) -> C_q                         constraint Jacobian (A.118)
    Cqq_qd:    (q, qd, p) -> C_qq q_dot              convective constraint term (A.121)
    eom_set:   (q, qd, p) -> (M_bar, C_q, f, Cqq_qd) the four in one Function
    rhs:       (q, qd, p) -> (q_dd, lambda)          Eq. 51
    reactions: (q, qd, p) -> (F_t per castor, F_P, M_prime_P)   Eqs. 54-56 (free mode: the applied F_P, M_P)
    energy:    (q, qd, p) -> (T, V)                  kinetic and potential energy
    contact:   (q, qd, p) -> (v_material, F_l, l, t) per castor (columns): material contact velocity,
                                                     rolling resistance, rolling and lateral directions
    castor_points: (q, p) -> (r_C, r_D, r_F, d3)     per castor (3 x n_castor each)
    rolling_resistance: (q, qd, p) -> F_l            per castor, signed along l (Eq. 10)
    project_q_step: (q, p) -> (q_next, C_h)      one Gauss-Newton step on the holonomic constraints (A.157)
    project_qd: (q, qd, p) -> qd_projected       least-norm velocity correction onto C_q qd = 0 (A.160)
    violation: (q, qd, p) -> violation           max(|C_h|, |C_q,h qd|, |C_nh|): the projection's residual
    initial_guess: (p) -> (q0, qd0)              Table II initial values before projection (Section V-A)
"""
from __future__ import annotations

import functools
from dataclasses import dataclass

import casadi as ca

from .bindings import ChairBinding, ThesisBinding
from .mechanics.components import CAREGIVER_MODES, ROLLING_MODES
from .mechanics.kinematics import kinematics_of
from .layout import REACTION, Layout
from .mechanics import system as mechanics
from .mechanics.parts import renamed

METHODS = tuple(mechanics.METHODS)
#: symbolic models built in this process (a warm process that loads its compiled Functions builds none:
#: tests/test_startup.py)
builds = 0


@dataclass(frozen=True)
class ModelOptions:
    caregiver: str = "constraint"   # "constraint" (Eqs. 43-44) or "free" (applied F_P, M_P)
    rolling: str = "exact"          # "exact" material-point no-slip, or "thesis" Eq. 40
    method: str = "tmt"             # "tmt" (F.D) or "lagrange" (F.C)

    def __post_init__(self):
        for name, allowed in (("caregiver", CAREGIVER_MODES),
                              ("rolling", ROLLING_MODES), ("method", METHODS)):
            if getattr(self, name) not in allowed:
                raise ValueError(f"{name} = {getattr(self, name)!r}; allowed: {', '.join(allowed)}")


class Model:
    """Symbols, expressions and Functions of one chair and model variant. Build with `model(...)` (the
    thesis chair) or `chair_model(structure, ...)`."""

    def __init__(self, options: ModelOptions, binding=None):
        global builds
        builds += 1
        self.options = options
        binding = self.binding = ThesisBinding() if binding is None else binding
        self.castors = binding.castors
        self.p = ca.SX.sym("p", len(binding.p_layout))
        self.P = {name: self.p[i] for i, name in enumerate(binding.p_layout.names)}
        self.components = binding.components(self.P, options.caregiver, options.rolling)
        system = self.system = mechanics.System(self.components, name=binding.name)
        self.q, self.qd = system.q, system.qd
        self.layouts = binding.layouts(system, options.caregiver)
        self.constraint_names = self.layouts["lambda"].names
        self.n_c = len(self.constraint_names)
        n_q = self.q.numel()
        parts = [system[c] for c in self.castors]
        if len(self.castors) == 1:
            self.kin = kinematics_of(system, self.castors[0])

        self.M_bar, self.f = mechanics.METHODS[options.method](system)
        self.C_h, self.C_nh, self.C_q, self.Cqq_qd = mechanics.constraint_jacobians(system)
        self.F_l = ca.vertcat(*(part["F_l"] for part in parts))

        A = ca.blockcat([[self.M_bar, self.C_q.T], [self.C_q, ca.SX.zeros(self.n_c, self.n_c)]])
        sol = ca.solve(A, ca.vertcat(self.f, -self.Cqq_qd))       # Eq. 51 (sign erratum of Eq. 48)
        self.qdd, self.lam = sol[:n_q], sol[n_q:n_q + self.n_c]
        lam = {c: self.lam[i] for i, c in enumerate(self.constraint_names)}
        self.layouts["reactions"] = Layout(REACTION.name, [renamed(REACTION["F_t"], self.binding.suffix(c))
                                                           for c in self.castors]
                                           + [REACTION["F_P"], REACTION["M_prime_P"]], REACTION.doc)
        # F_t: the no-slip row's reaction (Eq. 54), or a tyre's force where it slips (issue 20)
        reactions = {self.name("F_t", c): part["F_t"] if "F_t" in part.outputs else -lam[self.name("tangent", c)]
                     for c, part in zip(self.castors, parts)}
        if options.caregiver == "constraint":
            reactions.update(F_P=-lam["fixed_velocity"], M_prime_P=-lam["fixed_rotation"])
        else:
            reactions.update(F_P=self.P["F_P"], M_prime_P=self.P["M_P"] - self.P["b_P"] * self.P["F_P"])
        self.reaction_expr = ca.vertcat(*(reactions[n] for n in self.layouts["reactions"].names))

        q, qd, p = self.q, self.qd, self.p
        F = _function
        columns = lambda key: ca.horzcat(*(part[key] for part in parts))      # noqa: E731 (one per castor)
        self.functions = {
            "M_bar": F("M_bar", [q, p], [self.M_bar], ["q", "p"], ["M_bar"]),
            "f": F("f", [q, qd, p], [self.f], ["q", "qd", "p"], ["f"]),
            "C": F("C", [q, qd, p], [ca.vertcat(self.C_h, self.C_nh)], ["q", "qd", "p"], ["C"]),
            "C_q": F("C_q", [q, p], [self.C_q], ["q", "p"], ["C_q"]),
            "Cqq_qd": F("Cqq_qd", [q, qd, p], [self.Cqq_qd], ["q", "qd", "p"], ["Cqq_qd"]),
            # the full EoM set in one Function (common subexpressions shared across the four outputs)
            "eom_set": F("eom_set", [q, qd, p], [self.M_bar, self.C_q, self.f, self.Cqq_qd], ["q", "qd", "p"],
                         ["M_bar", "C_q", "f", "Cqq_qd"]),
            "rhs": F("rhs", [q, qd, p], [self.qdd, self.lam], ["q", "qd", "p"], ["qdd", "lam"]),
            "reactions": F("reactions", [q, qd, p], [self.reaction_expr], ["q", "qd", "p"],
                           ["_".join(self.layouts["reactions"].names)]),
            "energy": F("energy", [q, qd, p], [mechanics.kinetic_energy(system), self._potential_energy()],
                        ["q", "qd", "p"], ["T", "V"]),
            "contact": F("contact", [q, qd, p], [columns("v_material"), self.F_l, columns("l"), columns("t")],
                         ["q", "qd", "p"], ["v_material", "F_l", "l", "t"]),
            "castor_points": F("castor_points", [q, p], [columns(k) for k in ("r_C", "r_D", "r_F", "d3")],
                               ["q", "p"], ["r_C", "r_D", "r_F", "d3"]),
            "rolling_resistance": F("rolling_resistance", [q, qd, p], [self.F_l], ["q", "qd", "p"], ["F_l"]),
            **self._projection_functions(),
        }

    def _potential_energy(self):
        """V: the conservative forces' potentials and the energy the first-order states store (a relaxing
        tyre's lateral spring, mechanics.system.stored_energy; none on the thesis's castors)."""
        V = mechanics.potential_energy(self.system)
        return V + mechanics.stored_energy(self.system) if self.system.rates else V

    def name(self, kind: str, castor: str) -> str:
        """The q, q_dot, lambda or reactions entry ``kind`` of a castor (``delta_f2``; ``delta`` for a chair
        with one castor)."""
        if castor not in self.castors:
            raise KeyError(f"castor {castor!r} is not in this chair; castors: {', '.join(self.castors)}")
        name = kind + self.binding.suffix(castor)
        lays = [lay for key, lay in self.layouts.items() if key != "p"]
        if not any(name in lay for lay in lays):
            raise KeyError(f"no castor entry {kind!r}: not in the layouts {', '.join(l.name for l in lays)}")
        return name

    def _projection_functions(self) -> dict:
        """Appendix F.E: A.157 (a Gauss-Newton step on C_h = 0), A.160 (the velocities) and the violation
        that judges the result (holonomic constraints, their rates, nonholonomic constraints); and the
        Table II initial values (everything zero but z_D = -r_w - L_df; v_wc forward, yaw rate v_wc kappa,
        rolling)."""
        q, qd, p = self.q, self.qd, self.p
        n_h = self.system.n_h
        G = self.C_q[:n_h, :]                                          # dC_h/dq (the holonomic rows)
        if n_h == 1:
            q_next = q - G.T * self.C_h / ca.dot(G, G)
        else:
            q_next = q - G.T @ ca.solve(G @ G.T, self.C_h)
        C_dot = ca.vertcat(G @ qd, self.C_nh)                                     # affine in qd
        correct = lambda v: v - self.C_q.T @ ca.solve(self.C_q @ self.C_q.T, ca.substitute(C_dot, qd, v))
        qd_proj = correct(correct(qd))        # once more for the rounding of the symbolic solve
        violation = max_abs(ca.vertcat(self.C_h, self.C_nh, G @ qd))
        q0, qd0 = self._initial_values()
        return {"project_q_step": _function("project_q_step", [q, p], [q_next, self.C_h], ["q", "p"],
                                            ["q_next", "C_h"]),
                "project_qd": _function("project_qd", [q, qd, p], [qd_proj], ["q", "qd", "p"], ["qd_projected"]),
                "violation": _function("violation", [q, qd, p], [violation], ["q", "qd", "p"], ["violation"]),
                "initial_guess": _function("initial_guess", [p], [q0, qd0], ["p"], ["q0", "qd0"])}

    def _initial_values(self):
        P, zero = self.P, ca.SX.zeros(1)
        q0, qd0 = {}, {"x_B": P["v_wc"], "zeta_z": P["v_wc"] * P["kappa"]}
        for component in self.components:
            if hasattr(component, "initial"):
                q_c, qd_c = component.initial(P["v_wc"])
                q0 |= q_c
                qd0 |= qd_c
        names = self.layouts["q"].names
        return (ca.vertcat(*(q0.get(n, zero) for n in names)), ca.vertcat(*(qd0.get(n, zero) for n in names)))

    def __getitem__(self, name) -> ca.Function:
        return self.functions[name]


def max_abs(v):
    """max |v_i| that keeps NaN (CasADi's fmax drops it: a NaN entry would be skipped, a NaN vector read 0)."""
    return ca.if_else(ca.sum1(ca.fabs(v)) <= float("inf"), ca.norm_inf(v), float("nan"))


def _function(name, inputs, outputs, in_names, out_names):
    return ca.Function(name, inputs, outputs, in_names, out_names, {"cse": True})


@functools.lru_cache(maxsize=None)
def model(caregiver: str = "constraint", rolling: str = "exact", method: str = "tmt") -> Model:
    """The thesis chair's model variant for these options (legacy p), built once per process."""
    return Model(ModelOptions(caregiver, rolling, method))


@functools.lru_cache(maxsize=None)
def chair_model(structure, caregiver: str = "constraint", rolling: str = "exact", method: str = "tmt") -> Model:
    """The model of a chair structure ("shares" load mode) on p = structure.p_layout(), built once per
    structure and options."""
    return Model(ModelOptions(caregiver, rolling, method), ChairBinding(structure))
