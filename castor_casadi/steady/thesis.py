"""The thesis API of the exact steady state: a binding onto the one steady-state solver, `castor_casadi.steady`.

The thesis chair's designs are `Parameters` on the legacy 32-entry parameter vector p (parameters.P_LAYOUT);
`steady.target` solves them on the thesis model (`model.model()`) with the same equations, kernels,
branch choice and verification as every chair (`castor_casadi.steady`: docs/steady_chairs.md). This
module converts: Parameters in; results in the thesis's own layouts and objects out (`SteadyState`, the
sweep's dict with the keys OUT_NAMES + CHECK_NAMES, the Functions of generated/). It implements no
formula of its own.

In uniform circular motion (Assumptions 12, 13) at yaw angle 0 the state is
``q = (0, 0, 0, 0, delta, z_D)``, ``qd = (v_wc, 0, v_wc kappa, theta_dot, 0, 0)``,
``qdd = (0, v_wc^2 kappa, 0, 0, 0, 0)``. The unknowns (root-vector layout ``W_NAMES``)::

    w = (delta, z_D, theta_dot, lambda_normal, lambda_longitudinal, lambda_tangent,
         lambda_B_tangent, lambda_fixed_velocity, lambda_fixed_rotation)

solve the nine equations (``R_NAMES``): the contact constraint (Eq. 39), the no-slip constraints along l
and t (Eqs. 40, 41; Eqs. 42-44 hold by construction), and the six rows of Eq. 48 (divided by m_wc g).
With a massless castor the delta row is the swivel-moment balance M_D . d3 = 0 as the multibody model
has it (``swivel="multibody"``: rolling resistance acts at the geometric contact point, which adds F_l rho
to Eq. 23 on a tilted axis, docs/physics.md section 1); ``swivel="eq23"`` replaces that row by the
thesis's Eq. 23, which is what the thesis's '.' markers show. The outputs (``OUT_NAMES``) include the
term split of Eqs. 15 and 21 (Fig. 9). The same functions are generated as C (`steady_functions`,
codegen/).

`solve_steady` (one point) and `sweep` (many) evaluate the same compiled kernel and verify alike: every
result is finite and its residual is at most ``tol``, else SteadyStateError names the residual and the
design. Every point reports its stability (``eigenvalue`` = d delta_dot / d delta, ``stable``) and the
flags of steady.checks (stem below the floor, turning centre inside the wheelbase, friction limit,
lift-off, ill-conditioned b_P, no stable branch).
"""
from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass

import numpy as np

from ..layout import OUT, R, W
from ..parameters import P_INDEX, P_NAMES, Parameters
from .equations import SWIVEL_MODELS, Options  # noqa: F401 (Options: for the API)
from .solve import BRANCHES, RESIDUAL_TOL, NoStableBranchError, SteadyStateError, solve_point
from .sweep import points, run
from .target import target
from .checks import CHECK_NAMES, FLAGS, warning_texts

__all__ = ["BRANCHES", "CHECK_NAMES", "JSON_KEYS", "NoStableBranchError", "OUT_NAMES", "RESIDUAL_TOL", "R_NAMES",
           "SWIVEL_MODELS", "SteadyState", "SteadyStateError", "W_NAMES", "point_function", "point_warnings",
           "root_vector", "solve_steady", "steady_functions", "sweep", "target"]

W_NAMES = W.names
R_NAMES = R.names
#: Output vector of `steady_outputs` (and of the sweep); units, symbols and equations in layout.OUT.
OUT_NAMES = OUT.names
_CHECKED_NAMES = OUT_NAMES + CHECK_NAMES
_CASTOR = "f1"
_UNSTABLE = FLAGS["unstable"]
#: OUT_NAMES + CHECK_NAMES -> the name of the same output in the one solver's layout (M_minus_P is
#: -M_prime_P there); the thesis chair's castor is f1
_FROM = {n: n for n in ("F_P", "M_prime_P", "F_rear_lateral", "residual", "F_P_inertial", "F_P_rear_rolling",
                        "F_P_castor_inertia", "M_inertial_term", "M_rear_rolling_term", "M_castor_inertia_term")}
_FROM |= {n: f"{_CASTOR}.{n}" for n in ("delta", "z_D", "theta_dot", "F_t", "F_l", "F_n", "F_B1_D", "F_B2_D",
                                         "M_B3_D", "F_P_castor", "stability", "trailing", *CHECK_NAMES)}
_FROM |= {"M_B3_D_term": f"{_CASTOR}.M_B3_D", "b_f1_F_B1_D_term": f"{_CASTOR}.b_f_F_B1_D_term",
          "a_f1_F_B2_D_term": f"{_CASTOR}.a_f_F_B2_D_term", "M_minus_P": "M_prime_P"}


@functools.lru_cache(maxsize=None)
def kernel_options(swivel: str = "multibody") -> Options:
    """The one solver's options for the thesis API: ``swivel`` for the castor, with the term split
    (`steady.target.Target.options` of the thesis binding)."""
    if swivel not in SWIVEL_MODELS:
        raise ValueError(f"swivel = {swivel!r}; allowed: {', '.join(SWIVEL_MODELS)}")
    return target(Parameters()).options(swivel, True)


@functools.lru_cache(maxsize=None)
def _rows(opts: Options) -> tuple:
    """(rows of _CHECKED_NAMES in the kernel's outputs, the position of M_minus_P, the kernel's output
    names, the row of the flags)."""
    names = target(Parameters()).layout(opts).names
    where = {n: i for i, n in enumerate(names)}
    return [where[_FROM[n]] for n in _CHECKED_NAMES], _CHECKED_NAMES.index("M_minus_P"), names, where["flags"]


def _check_branch(branch: str) -> None:
    if branch not in BRANCHES:
        raise ValueError(f"branch = {branch!r}; allowed: {', '.join(BRANCHES)}")


def _thesis_error(exc: NoStableBranchError) -> NoStableBranchError:
    """The one solver's error with the thesis's eigenvalues: {"trailing": 1/s, "leading": 1/s or None}."""
    return NoStableBranchError(str(exc), exc.eigenvalues[_CASTOR])


@dataclass(frozen=True)
class SteadyState:
    """One exact steady-state point (SI units, signs of docs/conventions.md).

    ``stability`` (also readable as ``eigenvalue``) is d delta_dot / d delta in 1/s, negative where the
    point is stable; ``flags`` is the steady.checks.FLAGS bit mask and ``warnings`` its sentences;
    ``z_F``, ``x_C``, ``y_C`` are steady.checks.CHECK_NAMES; ``kappa`` and ``v_wc`` the point solved."""
    delta: float
    z_D: float
    theta_dot: float
    F_t: float
    F_l: float
    F_n: float
    F_P: float
    M_prime_P: float
    M_minus_P: float
    b_P: float | None
    M_P: float
    F_rear_lateral: float
    branch: str
    stable: bool
    stability: float
    residual: float
    F_P_terms: dict
    M_minus_P_terms: dict
    F_B1_D: float
    F_B2_D: float
    M_B3_D: float
    flags: int = 0
    warnings: list = dataclasses.field(default_factory=list)
    kappa: float = math.nan
    v_wc: float = math.nan
    z_F: float = math.nan
    x_C: float = math.nan
    y_C: float = math.nan

    eigenvalue = property(lambda self: self.stability, doc="d delta_dot / d delta in 1/s (= stability)")

    @classmethod
    def _from_outputs(cls, d: dict, kappa: float, v_wc: float, params: Parameters, mask: int):
        """From the outputs OUT_NAMES + CHECK_NAMES (a dict, which becomes the instance's) and the flag
        mask, without __init__ (for speed): the outputs are the instance's attributes (those not among
        the fields, such as ``trailing`` or ``F_P_inertial``, are readable too), then the derived fields
        are added."""
        F_P = d["F_P"]
        d.update(
            b_P=d["M_minus_P"] / F_P if F_P != 0 else None, M_P=d["M_prime_P"] + params.b_P * F_P,
            branch="trailing" if d["trailing"] > 0 else "leading", stable=d["stability"] < 0,
            F_P_terms={"inertial": d["F_P_inertial"], "castor": d["F_P_castor"],
                       "rear_rolling": d["F_P_rear_rolling"], "castor_inertia": d["F_P_castor_inertia"]},
            M_minus_P_terms={"M_B3_D": d["M_B3_D_term"], "b_f1_F_B1_D": d["b_f1_F_B1_D_term"],
                             "a_f1_F_B2_D": d["a_f1_F_B2_D_term"], "inertial": d["M_inertial_term"],
                             "rear_rolling": d["M_rear_rolling_term"],
                             "castor_inertia": d["M_castor_inertia_term"]},
            flags=mask, warnings=warning_texts(mask, d, kappa, params.b_r1, params.mu) if mask else [],
            kappa=kappa, v_wc=v_wc)
        self = object.__new__(cls)
        object.__setattr__(self, "__dict__", d)
        return self

    def as_json(self) -> dict:
        """The keys of `castor-casadi steady --json`."""
        return {k: getattr(self, k) for k in JSON_KEYS} | {"warnings": list(self.warnings)}


#: keys of `SteadyState.as_json` besides ``warnings`` (and of the CLI's JSON points)
JSON_KEYS = ("delta", "z_D", "F_t", "F_l", "F_n", "F_P", "M_prime_P", "M_minus_P", "b_P", "M_P",
             "F_rear_lateral", "branch", "stable", "eigenvalue", "residual")


def solve_steady(params: Parameters, kappa: float | None = None, v_wc: float | None = None,
                 branch: str = "stable", swivel: str = "multibody", tol: float = RESIDUAL_TOL) -> SteadyState:
    """The exact steady state for a design at curvature kappa = 1/r_turn (default: params.kappa) and
    speed v_wc (default: params.v_wc), by the compiled kernel that `sweep` uses (same verification).

    ``branch`` (BRANCHES): "stable" returns the branch the simulation settles into and raises
    NoStableBranchError (naming both branches' eigenvalues) where neither branch is stable; "any" returns
    the stable root where one exists, else the trailing root with ``stable = False`` and an "unstable"
    warning; "trailing" / "leading" return that root. Raises SteadyStateError with the residual and the
    design when the residual stays above ``tol`` or a result is not finite. The result's ``warnings``
    name implausible states (steady.checks)."""
    t, opts = target(params), kernel_options(swivel)
    try:
        p, o, no_stable = solve_point(t, opts, kappa, v_wc, branch, tol)
    except NoStableBranchError as exc:
        raise _thesis_error(exc) from None
    idx, _, _, flags = _rows(opts)
    d = {name: o[i] for name, i in zip(_CHECKED_NAMES, idx)}
    d["M_minus_P"] = -d["M_minus_P"]
    mask = int(o[flags]) | (_UNSTABLE if no_stable[0] else 0)
    return SteadyState._from_outputs(d, float(p[_IK]), float(p[_IV]), params, mask)


def root_vector(params: Parameters, kappa: float, geo: str, swivel: str = "multibody",
                tol: float = RESIDUAL_TOL) -> tuple[np.ndarray, np.ndarray, bool]:
    """(w, p, verified): the full root vector w (W_NAMES) of the geometric branch `geo` ("behind" or
    "ahead") at curvature kappa by the Newton solve of `solve_steady`, the parameter vector p it was
    solved at, and whether it is verified (finite, residual <= tol) as `solve_steady` requires."""
    p = params.to_vector()
    p[P_INDEX["kappa"]] = kappa
    funs = steady_functions(swivel)
    w = np.asarray(funs[f"steady_solve_{geo}"](p)).ravel()
    res = np.asarray(funs["steady_residual"](w, p)).ravel()
    return w, p, bool(np.all(np.isfinite(w)) and np.max(np.abs(res)) <= tol)


@functools.lru_cache(maxsize=None)
def steady_functions(swivel: str = "multibody") -> dict:
    """CasADi Functions of the steady state of the one solver's equations on the thesis model (all take
    the parameter vector p; for generated/, the design NLP and the tests):

    steady_residual: (w, p) -> residual (9)          R_NAMES
    steady_jacobian: (w, p) -> d residual / d w (9x9)
    steady_outputs:  (w, p) -> outputs               OUT_NAMES
    steady_checks:   (w, p) -> z_F, x_C, y_C         steady.checks.CHECK_NAMES (stem end height, contact)
    steady_solve_<behind|ahead>: (p) -> w            Newton from the geometric start (code-generatable)
    steady_point_<behind|ahead>: (p) -> outputs      solve + outputs
    """
    import casadi as ca

    from . import kernels
    opts = kernel_options(swivel)
    t = target(Parameters())
    eq = kernels.equations(t.model, opts)
    if (eq.w.numel(), eq.residual.numel()) != (len(W_NAMES), len(R_NAMES)) or \
            eq.out_layout.names != _rows(opts)[2]:
        raise RuntimeError("the thesis binding: the steady unknowns, rows or outputs do not follow layout.W, R, OUT")
    general = {n: eq.outputs[i] for i, n in enumerate(eq.out_layout.names)}
    pick = [general[_FROM[n]] for n in _CHECKED_NAMES]
    pick[_CHECKED_NAMES.index("M_minus_P")] = -general["M_prime_P"]
    outputs, checks = ca.vertcat(*pick[:len(OUT_NAMES)]), ca.vertcat(*pick[len(OUT_NAMES):])
    o = {"cse": True}
    res = ca.Function("steady_residual", [eq.w, eq.p], [eq.residual], ["w", "p"], ["residual"], o)
    jac = ca.Function("steady_jacobian", [eq.w, eq.p], [ca.jacobian(eq.residual, eq.w)], ["w", "p"], ["J"], o)
    out = ca.Function("steady_outputs", [eq.w, eq.p], [outputs], ["w", "p"], ["outputs"], o)
    funs = {"steady_residual": res, "steady_jacobian": jac, "steady_outputs": out,
            "steady_checks": ca.Function("steady_checks", [eq.w, eq.p], [checks], ["w", "p"], ["checks"], o)}
    for geo, sign in (("behind", 1.0), ("ahead", -1.0)):
        p = ca.SX.sym("p", len(P_NAMES))
        w = eq.solution(p, [sign])
        funs[f"steady_solve_{geo}"] = ca.Function(f"steady_solve_{geo}", [p], [w], ["p"], ["w"])
        funs[f"steady_point_{geo}"] = ca.Function(f"steady_point_{geo}", [p], [out(w, p)], ["p"], ["outputs"])
    return funs


@functools.lru_cache(maxsize=None)
def point_function(geo: str, swivel: str = "multibody"):
    """(p) -> outputs (OUT_NAMES) for one geometric branch, evaluated by compiled generated C when
    available (tests compare the sweep with it)."""
    from ..compiled.backend import compiled
    return compiled(steady_functions(swivel)[f"steady_point_{geo}"])


_IK, _IV = P_NAMES.index("kappa"), P_NAMES.index("v_wc")


def _stack_params(plist, n) -> tuple:
    """Base Parameters and the p rows that vary over a list of Parameters (only those rows are kept)."""
    if len(plist) == 1:
        return {}
    if len(plist) != n:
        raise ValueError(f"{len(plist)} parameter sets but {n} curvatures/speeds: lengths must match or be 1")
    P = np.array([target(p).p for p in plist])            # n x N_P, transient
    rows = np.flatnonzero(np.ptp(P, axis=0) > 0)
    return {int(i): np.ascontiguousarray(P[:, i]) for i in rows}


def sweep(params, kappa=None, v_wc=None, branch="stable", swivel="multibody", progress=False,
          chunk=65536, tol=RESIDUAL_TOL, threads=None, vary=None) -> dict:
    """Many steady states in one call: ``params`` is one Parameters or a sequence (one per point);
    ``kappa`` and ``v_wc`` broadcast against it. Returns a dict of arrays: OUT_NAMES, CHECK_NAMES, b_P
    (NaN where F_P = 0), M_P, branch, stable, eigenvalue (= stability), kappa, v_wc and ``flags``
    (steady.checks.FLAGS bit mask per point; `point_warnings` gives the sentences). ``branch`` as in
    `solve_steady`; raises SteadyStateError naming the points whose residual exceeds ``tol`` and
    NoStableBranchError for ``branch="stable"`` where a point has no stable branch. ``threads``: cores
    to use (default: all this process may use); ``chunk``: points per progress step. ``vary``: a mapping
    {parameter name: per-point values} of other parameters of ``params``, the fast path for many designs
    (no Parameters object per point; the values are checked as Parameters checks them)."""
    from ..parameters import _check_name
    from . import kernels
    _check_branch(branch)
    opts = kernel_options(swivel)
    threads = kernels.check_threads(threads)
    plist = [params] if isinstance(params, Parameters) else list(params)
    if not plist:
        raise ValueError("sweep: no parameter sets given")
    for name in vary or {}:
        if name not in ("r_turn", "kappa", "v_wc"):
            _check_name(name)                               # the thesis's message (best matches)
    t = target(plist[0])
    sizes = [np.size(x) for x in (kappa, v_wc, *(vary or {}).values()) if x is not None]
    n_list = max([len(plist), *sizes])
    n, base, varying = points(t, kappa, v_wc, vary, _stack_params(plist, n_list))
    try:
        O, no_stable = run(t, opts, n, base, varying, branch, threads, progress, tol, chunk)
    except NoStableBranchError as exc:
        raise _thesis_error(exc) from None
    idx, minus, _, flags = _rows(opts)
    out = {name: O[i] for name, i in zip(_CHECKED_NAMES, idx)}
    out["M_minus_P"] = -O[idx[minus]]
    row = lambda i: varying.get(i, base[i])                    # noqa: E731  scalar or per point
    F_P = out["F_P"]
    with np.errstate(divide="ignore", invalid="ignore"):
        out["b_P"] = np.where(F_P != 0, out["M_minus_P"] / np.where(F_P != 0, F_P, 1), np.nan)
    out["M_P"] = out["M_prime_P"] + row(P_INDEX["b_P"]) * F_P
    out["branch"] = np.where(out["trailing"] > 0, "trailing", "leading")
    out["stable"] = out["stability"] < 0
    out["eigenvalue"] = out["stability"]
    out["kappa"] = np.broadcast_to(row(_IK), (n,)).astype(float)
    out["v_wc"] = np.broadcast_to(row(_IV), (n,)).astype(float)
    out["flags"] = O[flags].astype(np.uint8) | np.where(no_stable[:, 0], _UNSTABLE, 0).astype(np.uint8)
    return out


def point_warnings(out: dict, i: int, params) -> list[str]:
    """The warning sentences of point i of a `sweep` result (``params``: what was passed to sweep)."""
    P = params if isinstance(params, Parameters) else list(params)[i if len(list(params)) > 1 else 0]
    o = {k: float(out[k][i]) for k in _CHECKED_NAMES}
    return warning_texts(int(out["flags"][i]), o, float(out["kappa"][i]), P.b_r1, P.mu)
