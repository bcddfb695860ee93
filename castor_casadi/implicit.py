"""The free-input model in the form of MPC tools (acados, do-mpc): x, x_dot, u, z, p and f_impl = 0, for
the thesis chair (legacy p) or any chair (``implicit_model(chair=...)``).

The caregiver's push force and free moment are the controls, ``u = (F_P, M_P)`` (the free-input mode of
`castor_casadi.model`); everything else in the model's parameter vector is ``p``. Every vector is read
off the model's layouts (``m.layouts`` q, q_dot, lambda, p), so a chair's vectors follow its components::

    x = (q, qd)                    thesis: q = (x_B, y_B, zeta_z, theta, delta, z_D)    (Eqs. 2, 49)
                                   a chair: its q layout (per castor theta_NAME, delta_NAME, z_D_NAME; in
                                   springs mode heave, pitch, roll and the fixed wheels' sliders)
    u = (F_P, M_P)                 N, N m
    z = lambda                     the free-input mode's multipliers (Eq. 48): the holonomic contact rows
                                   first (one per castor; per fixed wheel in springs mode), then the
                                   nonholonomic rows (Eqs. 39-42 for each castor and the axle)
    p = the model's p without F_P, M_P   (thesis: castor_casadi.parameters; a chair: its p layout,
                                   NAME.PARAM per component; r_turn enters as kappa)

    f_impl(x, x_dot, u, z, p) = ( x_dot_q - qd                               n_q kinematic rows
                                  M_bar x_dot_qd + C_q^T z - f              n_q rows of Eq. 48
                                  d2/dt2 C_h, d/dt C_nh )                   n_lambda rows (A.120) = 0

``f_impl`` is an index-1 DAE in (x_dot, z): the constraints enter at acceleration level (index
reduction), so an integrator of it drifts off C_h = 0, C_nh = 0 like any index-reduced model; the
position- and velocity-level expressions are returned too (for projection, Baumgarte terms or path
constraints). ``f_expl(x, u, p)`` is Eq. 51 solved for x_dot (and z). Every vector entry is a named
scalar symbol; the thesis chair's names are `X_NAMES`, `U_NAMES`, `Z_NAMES`, `P_NAMES`, any model's
``im.x_names``, ... Docs: docs/implicit_model.md.
"""
from __future__ import annotations

import functools
from dataclasses import dataclass

import casadi as ca
import numpy as np

from . import parameters
from .layout import LAMBDA, Q
from .model import chair_model, model
from .parameters import Parameters

#: the thesis chair's vectors (the layouts of `castor_casadi.model.model("free")`)
U_NAMES = ("F_P", "M_P")
Q_NAMES = Q.names
X_NAMES = Q_NAMES + tuple(f"{n}_dot" for n in Q_NAMES)
Z_NAMES = tuple(f"lambda_{c}" for c in LAMBDA["free"].names)
P_NAMES = tuple(n for n in parameters.P_NAMES if n not in U_NAMES)
#: the constraints Eqs. 39-42 in the order of lambda: the first is holonomic, the rest nonholonomic
HOLONOMIC = LAMBDA["free"].names[:1]
NONHOLONOMIC = LAMBDA["free"].names[1:]
F_IMPL_NAMES = (tuple(f"kinematic_{n}" for n in Q_NAMES) + tuple(f"dynamic_{n}" for n in Q_NAMES)
                + tuple(f"holonomic_ddot_{c}" for c in HOLONOMIC)
                + tuple(f"nonholonomic_dot_{c}" for c in NONHOLONOMIC))


@dataclass(frozen=True)
class Names:
    """The names of the vectors of a free-input model, from its layouts (`names`)."""
    x: tuple
    u: tuple
    z: tuple
    p: tuple
    holonomic: tuple          # the constraint rows of lambda that are holonomic (C_h), in order
    nonholonomic: tuple       # the others (C_nh)
    model_p: tuple            # the model's own parameter vector (p and u together), its p layout
    f_impl: tuple


def names(m) -> Names:
    """The vector names of the free-input model ``m`` (a `castor_casadi.model.Model` of caregiver
    "free"): x = (q, q_dot), u = (F_P, M_P), z = lambda_<row>, p = the model's p without u."""
    if m.options.caregiver != "free":
        raise ValueError(f"the implicit model is the free-input mode; got caregiver = {m.options.caregiver!r}")
    lay = m.layouts
    q = lay["q"].names
    rows = lay["lambda"].names
    n_h = m.system.n_h
    return Names(x=q + lay["q_dot"].names, u=U_NAMES, z=tuple(f"lambda_{c}" for c in rows),
                 p=tuple(n for n in lay["p"].names if n not in U_NAMES), holonomic=rows[:n_h],
                 nonholonomic=rows[n_h:], model_p=lay["p"].names,
                 f_impl=(tuple(f"kinematic_{n}" for n in q) + tuple(f"dynamic_{n}" for n in q)
                         + tuple(f"holonomic_ddot_{c}" for c in rows[:n_h])
                         + tuple(f"nonholonomic_dot_{c}" for c in rows[n_h:])))


def _symbols(names) -> ca.SX:
    return ca.vertcat(*[ca.SX.sym(n) for n in names])


@dataclass(frozen=True)
class ImplicitModel:
    """Symbols, expressions and Functions of the free-input model for MPC tools, with the names of its
    vectors (``x_names``, ``u_names``, ``z_names``, ``p_names``, ``f_impl_names``) and the chair
    structure it belongs to (None: the thesis chair on the legacy p)."""
    x: ca.SX
    x_dot: ca.SX
    u: ca.SX
    z: ca.SX
    p: ca.SX
    f_impl: ca.SX                 # (x, x_dot, u, z, p), len(f_impl_names) = nx + nz rows
    f_expl: ca.SX                 # x_dot as a function of (x, u, p)
    z_expl: ca.SX                 # lambda as a function of (x, u, p)
    constraints: dict             # name -> expression, see `implicit_model`
    functions: dict               # name -> casadi.Function
    names: Names
    structure: object = None      # castor_casadi.chair.ChairStructure, or None for the thesis model

    def __getitem__(self, name) -> ca.Function:
        return self.functions[name]

    x_names = property(lambda self: self.names.x)
    u_names = property(lambda self: self.names.u)
    z_names = property(lambda self: self.names.z)
    p_names = property(lambda self: self.names.p)
    f_impl_names = property(lambda self: self.names.f_impl)
    holonomic = property(lambda self: self.names.holonomic)
    nonholonomic = property(lambda self: self.names.nonholonomic)

    def parameter_vector(self, design) -> np.ndarray:
        """p (layout ``p_names``) of a design: `Parameters` for the thesis model, a `Chair` of this
        model's structure for a chair's; F_P and M_P are the controls, not parameters."""
        structure = None if isinstance(design, Parameters) else getattr(design, "structure", "?")
        if structure != self.structure:
            want = "thesis Parameters" if self.structure is None else f"a chair of structure {self.structure}"
            raise ValueError(f"this implicit model takes {want}; got {type(design).__name__}"
                             + ("" if structure in (None, "?") else f" of structure {structure}"))
        full = dict(zip(self.names.model_p, design.to_vector()))
        return np.array([full[n] for n in self.names.p])

    def full_parameter_vector(self, p, u):
        """The model's own parameter vector (thesis: parameters.P_NAMES; a chair: its p layout) from
        (p, u); numbers or CasADi symbols (for the Functions of `castor_casadi.model`)."""
        return _full_parameter_vector(self.names, p, u)


def _full_parameter_vector(n: Names, p, u):
    parts = {**{name: p[i] for i, name in enumerate(n.p)}, **{name: u[i] for i, name in enumerate(n.u)}}
    return ca.vertcat(*[parts[name] for name in n.model_p])


def implicit_model(rolling: str = "exact", method: str = "tmt", *, chair=None) -> ImplicitModel:
    """The free-input model as (x, x_dot, u, z, p, f_impl, f_expl) plus its constraints, of the thesis
    chair (``chair=None``: the legacy p of castor_casadi.parameters) or of any chair (a `Chair`, a built-in
    name or a chair file; one model per chair structure, its p layout).

    ``constraints`` (expressions; names of the rows in ``holonomic`` and ``nonholonomic``):
        holonomic(x)               C_h = 0, Eq. 39 (each contact point on the ground)
        holonomic_dot(x)           d/dt C_h = dC_h/dq qd
        holonomic_ddot(x, x_dot)   d2/dt2 C_h
        nonholonomic(x)            C_nh = 0, Eqs. 40-42 (rolling, no side slip of castors and chair)
        nonholonomic_dot(x, x_dot) d/dt C_nh
    The last two are the bottom rows of f_impl. Functions: ``f_impl(x, x_dot, u, z, p)``,
    ``f_expl(x, u, p) -> (x_dot, z)`` and one per constraint, ``<name>(x, x_dot, p)`` (x_dot is unused by
    the position- and velocity-level ones). Built once per process and model."""
    structure = None
    if chair is not None:
        from .chair import load_chair
        structure = chair.structure if hasattr(chair, "structure") else load_chair(chair).structure
    return _implicit_model(structure, rolling, method)


@functools.lru_cache(maxsize=None)
def _implicit_model(structure, rolling: str, method: str) -> ImplicitModel:
    m = model("free", rolling, method) if structure is None else chair_model(structure, "free", rolling, method)
    n = names(m)
    x, u, z, p = (_symbols(v) for v in (n.x, n.u, n.z, n.p))
    x_dot = _symbols(f"der_{v}" for v in n.x)
    n_q = m.q.numel()
    q, qd = x[:n_q], x[n_q:]
    terms = ca.Function("terms", [m.q, m.qd, m.p], [m.M_bar, m.f, m.C_q, m.C_h, m.C_nh, m.qdd, m.lam])
    M_bar, f, C_q, C_h, C_nh, qdd, lam = terms(q, qd, _full_parameter_vector(n, p, u))

    C_h_dot = ca.jtimes(C_h, q, qd)
    C_h_ddot = ca.jtimes(C_h_dot, x, x_dot)
    C_nh_dot = ca.jtimes(C_nh, x, x_dot)
    f_impl = ca.vertcat(x_dot[:n_q] - qd, M_bar @ x_dot[n_q:] + C_q.T @ z - f, C_h_ddot, C_nh_dot)
    f_expl = ca.vertcat(qd, qdd)
    constraints = {"holonomic": C_h, "holonomic_dot": C_h_dot, "holonomic_ddot": C_h_ddot,
                   "nonholonomic": C_nh, "nonholonomic_dot": C_nh_dot}

    opts = {"cse": True}
    fn = {"f_impl": ca.Function("f_impl", [x, x_dot, u, z, p], [f_impl], ["x", "x_dot", "u", "z", "p"],
                                ["f_impl"], opts),
          "f_expl": ca.Function("f_expl", [x, u, p], [f_expl, lam], ["x", "u", "p"], ["x_dot", "z"], opts)}
    for name, expr in constraints.items():
        fn[name] = ca.Function(name, [x, x_dot, p], [expr], ["x", "x_dot", "p"], [name], opts)
    if f_impl.numel() != len(n.f_impl):
        raise RuntimeError("f_impl's rows do not follow the names of the model's layouts")
    return ImplicitModel(x=x, x_dot=x_dot, u=u, z=z, p=p, f_impl=f_impl, f_expl=f_expl, z_expl=lam,
                         constraints=constraints, functions=fn, names=n, structure=structure)
