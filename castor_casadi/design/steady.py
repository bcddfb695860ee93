"""The steady states the design optimiser works on: the one steady solver's equations, solves and sweeps.

The NLP's steady states are the residual of `castor_casadi.steady.equations.Equations` (the square system
`castor_casadi.steady.solve` solves by Newton) with its unknowns w as NLP variables:

    w = (per castor delta, z_D, theta_dot; the free positions (springs mode: heave, pitch, roll, the
         fixed wheels' sliders); every multiplier of the chair model)

`functions(structure, swivel)` gives the residual, the outputs (`Equations.out_layout`), each castor's
normal trail T_n = (t x (r_C - r_D)) . d3 (the moment arm of F_t about its swivel axis), the wheels'
normal forces and the start of w from a solved state (`SteadyFunctions`). ``swivel="eq23"`` is the
thesis's own swivel balance (Eq. 23, (r_C - r_D) x F_C . d3 = 0, its '.' markers) in place of each
castor's delta row of Eq. 48, the steady solver's option of that name (`steady.equations.options`); the
multibody balance is the default.

`solve` and `sweep` are `castor_casadi.steady.solve` / `castor_casadi.steady.sweep` with the swivel model
(``"eq23"``: thesis-shaped chairs only, the registry's rule). `root` is the full w of a solved state,
`derivatives` the exact partial derivatives the tolerance analysis needs (implicit function theorem on the
residual).
"""
from __future__ import annotations

import functools
import hashlib
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ..steady.equations import CASTOR_ROWS, CASTOR_UNKNOWNS

SWIVEL_MODELS = ("multibody", "eq23")
#: scale of a free position in the NLP (m or rad: the springs mode's heave, pitch, roll and sliders)
FREE_SCALE = 0.01


def check_swivel(swivel: str) -> None:
    from ..parameters import ParameterError
    if swivel not in SWIVEL_MODELS:
        raise ParameterError(f"swivel = {swivel!r}; allowed: {', '.join(SWIVEL_MODELS)}")


@dataclass(frozen=True)
class SteadyFunctions:
    """The steady-state Functions of one chair structure and swivel model (module docstring)."""
    castors: tuple          # castor names, in the order of w
    w_names: tuple          # the entries of w
    r_names: tuple          # the rows of the residual
    free: tuple             # the free positions (springs mode), after the castors' unknowns in w
    normal: tuple           # the multipliers that are wheel normal forces (springs mode), F_n = -lambda
    out_names: tuple        # the outputs (the steady solver's Equations.out_layout)
    residual: ca.Function   # (w, p) -> residual
    outputs: ca.Function    # (w, p) -> outputs
    T_n: ca.Function        # (w, p) -> per castor normal trail (m)
    F_n: ca.Function        # (w) -> the `normal` multipliers' forces (N)
    w_start: ca.Function    # (x, y, p) -> w from the castors' (delta, z_D, theta_dot) x and positions y
    M_P: ca.Function        # (w, p) -> M_P = M'_P + b_P F_P (Eq. 20) at the p entry b_P

    @property
    def n_x(self) -> int:
        return 3 * len(self.castors)

    def index(self, name: str) -> int:
        return self.out_names.index(name)


def digest(structure, swivel: str) -> str:
    """A short name of a structure and swivel model for compiled Functions (function_cache names)."""
    return hashlib.sha256(repr((structure, swivel)).encode()).hexdigest()[:12]


@functools.lru_cache(maxsize=None)
def functions(structure, swivel: str = "multibody") -> SteadyFunctions:
    """The Functions of `SteadyFunctions` (built once per structure and swivel model and process)."""
    from ..model import chair_model
    from ..steady import kernels
    from ..steady.equations import options
    check_swivel(swivel)
    m = chair_model(structure)
    eq = kernels.equations(m, options(tuple(m.castors), swivel))
    n = len(eq.castors)
    eom, residual = eq.eom, eq.residual
    _, _, _, t = m["contact"](eq.q, eq.qd, eq.p)
    r_C, r_D, _, d3 = m["castor_points"](eq.q, eq.p)
    T_n = ca.vertcat(*(ca.dot(ca.cross(t[:, i], r_C[:, i] - r_D[:, i]), d3[:, i]) for i in range(n)))
    opts = {"cse": True}
    Ll = m.layouts["lambda"]
    free = tuple(eq.free)
    w_names = tuple(f"{cn}.{k}" for cn in eq.castors for k in CASTOR_UNKNOWNS) + free \
        + tuple(f"lambda_{k}" for k in Ll.names)
    rows = [m.name(k, cn) for cn in eq.castors for k in CASTOR_ROWS]
    rows += [Ll.names[r] for r in eq.holonomic if Ll.names[r] not in rows]         # as Equations orders them
    r_names = tuple(f"constraint {k}" for k in rows) + tuple(f"Eq. 48 {k}" for k in m.layouts["q"].names)
    if len(r_names) != residual.numel() or len(w_names) != eq.w.numel():
        raise RuntimeError("design: the steady-state residual is not the square system of steady.equations "
                           "(per castor delta, z_D, theta_dot, the free positions and the multipliers)")
    normal = tuple(k for k in Ll.names if k.startswith("normal")) if free else ()
    A = ca.jacobian(eom, eq.lam)
    c = ca.substitute(eom, eq.lam, ca.SX.zeros(eq.lam.numel()))
    residual_f = ca.Function("design_residual", [eq.w, eq.p], [residual], opts)
    if free:        # springs mode: least-squares multipliers of the solved pose, then Newton on all of w
        lam0 = ca.Function("design_lambda0", [eq.x, eq.y, eq.p], [ca.solve(A.T @ A, -A.T @ c)], opts)
        newton = ca.rootfinder("design_w", "newton", residual_f, {"abstol": 1e-14, "max_iter": 20,
                                                                  "error_on_fail": False})
        x, y, p = ca.MX.sym("x", eq.x.numel()), ca.MX.sym("y", eq.y.numel()), ca.MX.sym("p", eq.p.numel())
        w_start = ca.Function("design_w_start", [x, y, p], [newton(ca.vertcat(x, y, lam0(x, y, p)), p)])
    else:           # shares mode: Eq. 48 is linear in the multipliers, one exact solve
        w_start = ca.Function("design_w_start", [eq.x, eq.y, eq.p], [ca.vertcat(eq.x, ca.solve(A, -c))], opts)
    outputs = eq.outputs
    out_names = tuple(eq.out_layout.names)
    if out_names != output_names(structure):
        raise RuntimeError("design: the steady solver's output layout is not output_layout(castors, wheels, pose)")
    o_fn = ca.Function("design_outputs", [eq.w, eq.p], [outputs], opts)
    b_P = eq.p[eq.roles.layout.index("b_P")]
    M_P = outputs[out_names.index("M_prime_P")] + b_P * outputs[out_names.index("F_P")]
    return SteadyFunctions(
        castors=tuple(eq.castors), w_names=w_names, r_names=r_names, free=free, normal=normal,
        out_names=out_names, residual=residual_f, outputs=o_fn,
        T_n=ca.Function("design_T_n", [eq.w, eq.p], [T_n], opts),
        F_n=ca.Function("design_F_n", [eq.lam], [ca.vertcat(*(-eq.lam[Ll.index(k)] for k in normal))], opts),
        w_start=w_start, M_P=ca.Function("design_M_P", [eq.w, eq.p], [M_P], opts))


def output_names(structure) -> tuple:
    """The names of the steady solver's outputs for a structure, without building its model."""
    from ..steady.equations import BODY_POSE, output_layout
    pose = BODY_POSE if structure.load_mode == "springs" else ()
    return tuple(output_layout(structure.castors, structure.wheels, pose).names)


@functools.lru_cache(maxsize=None)
def start_function(structure, swivel: str = "multibody") -> ca.Function:
    """`SteadyFunctions.w_start`, compiled and found by model version in a new process (shares mode; the
    springs mode's Newton start is built in the process)."""
    if structure.load_mode != "shares":
        return functions(structure, swivel).w_start
    from ..compiled.function_cache import cached
    name = f"design_w_start_{digest(structure, swivel)}"

    def build():
        f = functions(structure, swivel).w_start
        args = [ca.SX.sym(n, f.size1_in(i)) for i, n in enumerate(("x", "y", "p"))]
        return ca.Function(name, args, [f(*args)], ["x", "y", "p"], ["w"])
    return cached(name, build)


@functools.lru_cache(maxsize=None)
def derivatives(structure, swivel: str = "multibody") -> ca.Function:
    """(w, p) -> (dR/dw, dR/dp, dM_P/dw, dM_P/dp) at fixed w (partial derivatives), compiled and found by
    model version (`function_cache.cached`)."""
    from ..compiled.function_cache import cached
    name = f"design_M_P_sensitivity_{digest(structure, swivel)}"

    def build():
        f = functions(structure, swivel)
        n_w, n_p = f.residual.size1_in(0), f.residual.size1_in(1)
        w, p = ca.SX.sym("w", n_w), ca.SX.sym("p", n_p)
        R, M_P = f.residual(w, p), f.M_P(w, p)
        return ca.Function(name, [w, p], [ca.jacobian(R, w), ca.jacobian(R, p), ca.jacobian(M_P, w),
                                          ca.jacobian(M_P, p)], ["w", "p"], ["R_w", "R_p", "M_w", "M_p"],
                           {"cse": True})
    return cached(name, build)


@functools.lru_cache(maxsize=None)
def tangent(structure, swivel: str = "multibody") -> ca.Function:
    """(w, p, z) -> (R_w z + dR/dkappa, dM'_P = M'_P,w z + dM'_P/dkappa): the tangent of the steady states
    over the curvature kappa, the implicit function theorem as equations linear in z = dw/dkappa (the
    first output is zero exactly when z is the derivative of the solution w(kappa)); the second output is
    then the slope dM'_P/dkappa of the free moment about B over the curvature (N m per 1/m): its sign at
    kappa = 0 decides the chair's hands-off stability (design/hands_off.py)."""
    f = functions(structure, swivel)
    n_w, n_p = f.residual.size1_in(0), f.residual.size1_in(1)
    w, p, z = ca.SX.sym("w", n_w), ca.SX.sym("p", n_p), ca.SX.sym("z", n_w)
    i = structure.p_layout().index("kappa")
    e = ca.DM.zeros(n_p)
    e[i] = 1.0
    R = f.residual(w, p)
    M = f.outputs(w, p)[f.index("M_prime_P")]
    rows = ca.jtimes(R, w, z) + ca.jtimes(R, p, e)
    slope = ca.jtimes(M, w, z) + ca.jtimes(M, p, e)
    return ca.Function("design_tangent", [w, p, z], [rows, slope], ["w", "p", "z"], ["rows", "slope"],
                       {"cse": True})


def scale(chair, w_names) -> np.ndarray:
    """Scaling of w (entries ``w_names``) in the NLP: per castor delta 1, z_D 0.1 m, theta_dot |v_wc|/r_w;
    the free positions FREE_SCALE; multipliers 0.01 m_wc g."""
    mg = chair.body.m_wc * chair.environment.g
    r_w = {c.name: c.r_w for c in chair.castors}
    out = []
    for name in w_names:
        owner, _, kind = name.rpartition(".")
        out.append(1.0 if kind == "delta" and owner in r_w else 0.1 if kind == "z_D" and owner in r_w
                   else abs(chair.use.v_wc) / r_w[owner] if kind == "theta_dot" and owner in r_w
                   else 0.01 * mg if name.startswith("lambda_") else FREE_SCALE)
    return np.array(out)


# --- solves and sweeps ---------------------------------------------------------------------------------
def solve(chair, kappa: float | None = None, branch: str = "stable", swivel: str = "multibody",
          v_wc: float | None = None):
    """One verified steady state (a `castor_casadi.steady.ChairSteadyState`) of a Chair (module docstring)."""
    from .. import steady as solver
    _check_shape(chair, swivel)
    return solver.solve(chair, kappa=kappa, v_wc=v_wc, branch=branch, swivel=swivel)


def sweep(chair, kappa=None, branch: str = "stable", swivel: str = "multibody", vary=None) -> dict:
    """Steady states over kappa (and ``vary``: {p entry: values}) of a Chair (`castor_casadi.steady.sweep`)."""
    from .. import steady as solver
    _check_shape(chair, swivel)
    return solver.sweep(chair, kappa=kappa, branch=branch, vary=vary, swivel=swivel)


def _check_shape(chair, swivel):
    from ..chair import ChairError
    why = chair.thesis_shape_problem() if swivel == "eq23" else ""
    if why:
        raise ChairError(f"swivel = {swivel!r} is the thesis's Eq. 23 swivel balance, solved for thesis-shaped "
                         f"chairs only; chair {chair.name}: {why}")


def state_x(state) -> np.ndarray:
    """The castors' unknowns (delta, z_D, theta_dot per castor) of a solved state, in the order of w."""
    return np.array([getattr(c, k) for c in state.castors for k in CASTOR_UNKNOWNS])


def root(chair, state, swivel: str = "multibody", p=None) -> np.ndarray:
    """The full w (module docstring) of a solved state of ``chair`` (p: its vector, default the chair's
    with the state's curvature): the castors' unknowns, in springs mode the pose and the sliders, and the
    multipliers (their exact linear solve, or Newton on the whole residual in springs mode)."""
    if p is None:
        p = chair.to_vector()
        p[chair.p_layout().index("kappa")] = state.kappa
    x = state_x(state)
    free = functions(chair.structure, swivel).free if chair.load_mode == "springs" else ()
    if free:
        from ..model import chair_model
        m = chair_model(chair.structure)
        q0 = dict(zip(m.layouts["q"].names, np.asarray(m["initial_guess"](p)[0]).ravel()))
        y = np.array([state.pose.get(k, q0[k]) for k in free])      # sliders from the rest pose
    else:
        y = np.zeros(0)
    return np.asarray(start_function(chair.structure, swivel)(x, y, p)).ravel()
