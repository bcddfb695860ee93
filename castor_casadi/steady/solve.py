"""The exact steady state of any chair, one point: `solve` (and `solve_point`, the verified kernel call
that `solve` and the thesis binding `castor_casadi.steady.thesis` share).

Branches, per castor: the kinematics of the castors do not couple (each castor's contact and rolling
rows involve its own delta, z_D, theta_dot and the chair's prescribed motion), so each castor has its
own two roots, its wheel behind or ahead of its stem, and its own stability (equations.py). ``branch``:

- "stable" (default): every castor on its trailing root (behind its stem for v_wc > 0) where that root is
  stable, else on its leading root where that one is stable; NoStableBranchError naming the castor and
  both of its eigenvalues where neither is;
- "any": as "stable", but a castor with no stable root stays trailing and is flagged ``unstable``;
- "trailing" / "leading": every castor on that root, stable or not.

The multipliers (forces) depend on all castors' roots together and are solved once the roots are
chosen. On an inclined floor only the straight run is a steady state (`target.check_floor`).
Verification: every output finite and the scaled residual at most ``tol`` (RESIDUAL_TOL), else
SteadyStateError with the residual, the point and the design.
"""
from __future__ import annotations

import math

import numpy as np

from ..mechanics.floor import FLOOR_KEYS
from ..parameters import ParameterError
from .checks import FLAGS
from . import kernels
from .equations import BODY_POSE
from .results import CastorState, ChairSteadyState, chair_branch, chair_warnings
from .target import Target, check_floor, target

#: "stable": the stable root (an error where neither is); "any": the stable root where one exists, else
#: the trailing root flagged unstable; "trailing" / "leading": that root, stable or not.
BRANCHES = ("stable", "any", "trailing", "leading")
#: the largest max-norm of the scaled residual (divided by m_wc g) of a verified steady state
RESIDUAL_TOL = 1e-10


class SteadyStateError(RuntimeError):
    """The steady-state solve did not converge; the message gives the residual, the point and the design."""


class NoStableBranchError(SteadyStateError):
    """``branch="stable"`` where a castor's two roots are both unstable; ``eigenvalues`` maps castor ->
    {"trailing": 1/s, "leading": 1/s or None (did not converge)}."""

    def __init__(self, message, eigenvalues):
        super().__init__(message)
        self.eigenvalues = eigenvalues


def check_branch(branch):
    if branch not in BRANCHES:
        raise ValueError(f"branch = {branch!r}; allowed: {', '.join(BRANCHES)}")


class Index:
    """Rows of a kernel's output layout by name (``ix["F_P"]``), with the castors' stability rows, and
    the rows of kappa and v_wc in the parameter vector."""

    def __init__(self, layout, castors, p_layout):
        self.layout, self.castors = layout, tuple(castors)
        self.names = layout.names                # (a tuple built once: a sweep's flagged points read it)
        self._i = {n: i for i, n in enumerate(self.names)}
        self.residual = self._i["residual"]
        self.stability = [self._i[f"{c}.stability"] for c in self.castors]
        self.kappa, self.v_wc = p_layout.index("kappa"), p_layout.index("v_wc")
        self.inclined = FLOOR_KEYS[0] in p_layout

    def __getitem__(self, name) -> int:
        return self._i[name]


_INDEX: dict = {}


def index(t: Target, opts) -> Index:
    """The Index of target ``t``'s kernel outputs with ``opts`` (one per target key and options)."""
    key = (t.key, opts)
    ix = _INDEX.get(key)
    if ix is None:
        ix = _INDEX[key] = Index(t.layout(opts), t.castors, t.roles.layout)
    return ix


def _point_vector(t: Target, ix: Index, kappa, v_wc) -> tuple:
    """(p, kappa, v_wc) of a point of target t: its parameter vector with kappa and v_wc set (where given),
    both checked, as floats."""
    p = t.p.copy()
    if kappa is not None:
        p[ix.kappa] = kappa
    if v_wc is not None:
        p[ix.v_wc] = v_wc
    k, v = float(p[ix.kappa]), float(p[ix.v_wc])
    if not (math.isfinite(k) and math.isfinite(v)):
        name, value = ("kappa", k) if not math.isfinite(k) else ("v_wc", v)
        raise ParameterError(f"{name} = {value!r} is not finite; allowed: finite numbers")
    if v == 0:
        raise ParameterError("v_wc = 0 m/s: the steady state needs motion (allowed: v_wc != 0; "
                             "use the potential energy for the static orientation)")
    if ix.inclined:
        check_floor(t, k)
    return p, k, v


def start(n: int, v_wc, branch: str):
    """The start sign per castor (+1: wheel behind its stem) of ``branch``'s first solve: a list of n
    signs for one speed, an array of one sign per point for an array of speeds."""
    if getattr(v_wc, "ndim", 0) == 0:
        return [1.0 if (v_wc > 0) != (branch == "leading") else -1.0] * n
    return np.where((np.asarray(v_wc) > 0) != (branch == "leading"), 1.0, -1.0)


def failure(o: list, ix: Index, tol):
    """Why one point's outputs (a list) are not a verified steady state, as (what, detail); None when
    they are."""
    residual = o[ix.residual]
    if residual <= tol and math.isfinite(sum(o)):                # the common case
        return None
    if not all(map(math.isfinite, o)):
        bad = [n for n, x in zip(ix.layout.names, o) if not math.isfinite(x)]
        if any(n.endswith(".delta") for n in bad):
            return "did not converge", "residual nan (Newton diverged to a non-finite iterate)"
        return (f"has non-finite results ({', '.join(bad)})", f"residual {residual:.3e}: the geometry is "
                "degenerate (e.g. no castor trail or a vertical spin axis)")
    return "did not converge", f"residual {residual:.3e} > {tol:.1e}"


def where(t: Target, p, branch) -> str:
    k, v = (float(p[t.roles.layout.index(n)]) for n in ("kappa", "v_wc"))
    return (("" if t.thesis else f"{t.name}: ")
            + f"kappa = {k!r} 1/m, v_wc = {v!r} m/s, branch {branch}, design: {t.design}")


def no_stable_message(t: Target, what, castor, first, other, other_failure) -> tuple:
    """(message, eigenvalues) of a NoStableBranchError for castor ``castor`` of target ``t``."""
    text = (f"{other:+.4g} 1/s on the leading branch" if other_failure is None
            else f"the leading branch {other_failure[0]} ({other_failure[1]})")
    return (f"{what}: {'' if t.thesis else f'castor {castor}: '}eigenvalue d delta_dot/d delta = {first:+.4g} "
            f"1/s on the trailing branch, {text} (stable needs < 0); branch='any' (--branch any) returns the "
            f"trailing root, flagged",
            {castor: {"trailing": first, "leading": other if other_failure is None else None}})


def solve_point(t: Target, opts, kappa=None, v_wc=None, branch: str = "stable", tol: float = RESIDUAL_TOL):
    """(p, outputs, no_stable): the verified steady state of target ``t`` with kernel options ``opts`` at
    curvature kappa and speed v_wc (defaults: the target's own), on ``branch``: the parameter vector
    solved, the kernel's outputs (a list in ``t.layout(opts)``) and, per castor, whether it was returned
    unstable (``branch="any"``). Raises SteadyStateError / NoStableBranchError as `solve`."""
    if branch not in BRANCHES:
        check_branch(branch)
    ix = index(t, opts)
    p, _, v = _point_vector(t, ix, kappa, v_wc)
    n = len(ix.castors)
    signs = [1.0 if (v > 0) != (branch == "leading") else -1.0] * n            # `start` of one speed
    o = kernels.solve_point(t, opts, p, signs)
    if not (o[ix.residual] <= tol and math.isfinite(sum(o))):     # `failure`, its common case first
        why = failure(o, ix, tol)
        raise SteadyStateError(f"steady state {why[0]} ({where(t, p, branch)}): {why[1]}")
    no_stable = [False] * n
    if branch in ("stable", "any") and any(not o[i] < 0 for i in ix.stability):
        flipped = {}
        for i, c in enumerate(t.castors):
            if o[ix.stability[i]] < 0:
                continue
            s = list(signs)
            s[i] = -s[i]
            other = kernels.solve_point(t, opts, p, s)
            other_failure = failure(other, ix, tol)
            if other_failure is None and other[ix.stability[i]] < 0:
                flipped[i] = other
            elif branch == "any":
                no_stable[i] = True
            else:
                eig = other[ix.stability[i]] if other_failure is None else None
                raise NoStableBranchError(*no_stable_message(t, f"no stable steady state ({where(t, p, branch)})",
                                                             c, o[ix.stability[i]], eig, other_failure))
        if len(flipped) == 1:
            o = next(iter(flipped.values()))
        elif flipped:
            for i in flipped:
                signs[i] = -signs[i]
            o = kernels.solve_point(t, opts, p, signs)
            why = failure(o, ix, tol)
            if why is not None:
                raise SteadyStateError(f"steady state {why[0]} ({where(t, p, branch)}): {why[1]}")
    return p, o, no_stable


def solve(chair, kappa: float | None = None, v_wc: float | None = None, branch: str = "stable",
          tol: float = RESIDUAL_TOL, swivel="multibody", terms: bool = False,
          small_angle: bool = False) -> ChairSteadyState:
    """The exact steady state of ``chair`` (a built-in name, a chair file, a Chair or thesis Parameters;
    `target.target`) at curvature kappa and speed v_wc (defaults: the chair's own), by the compiled
    kernel that `sweep` uses. ``branch``: see the module docstring. ``swivel``: "multibody" or "eq23" for
    every castor, or {castor: model} (`equations.options`); ``terms``: the result's F_P_terms and
    M_minus_P_terms (the Fig. 9 split, `terms.py`); ``small_angle``: the thesis's small-angle formulas at
    the solved swivel angles beside it (`compare.small_angle`). A chair whose castors slip or give (C_alpha,
    k_lat) gets each castor's slip angle ``alpha`` and mount slide ``y_D`` (`compliant`). Raises
    SteadyStateError (residual and design) when it is not verified."""
    t = target(chair)
    opts = t.options(swivel, terms or small_angle)
    p, o, no_stable = solve_point(t, opts, kappa, v_wc, branch, tol)
    state = state_of(t, opts, p, o, no_stable)
    if t.compliant:                              # castors that slip or give: from the rigid castors' state
        from .compliant import state as compliant_state
        return compliant_state(t, state)
    if small_angle:
        from .compare import small_angle as compare
        object.__setattr__(state, "small_angle", compare(t, p, state))
    return state


def wheel_positions(t: Target, p) -> dict:
    """Fixed wheel -> (a, b) in B at parameters p."""
    R = t.roles
    return {w: (float(R.wheel(p, w, "a")), float(R.wheel(p, w, "b"))) for w in R.wheels}


def state_of(t: Target, opts, p, o, no_stable) -> ChairSteadyState:
    """The result object of one verified point (``o``: the kernel's outputs)."""
    R, ix = t.roles, index(t, opts)
    d = dict(zip(ix.names, o if isinstance(o, list) else o.tolist()))
    kappa, v_wc = (float(p[R.layout.index(n)]) for n in ("kappa", "v_wc"))
    mu = float(R.chair(p, "mu"))
    castors = []
    for c in t.castors:
        e = {k: d[f"{c}.{k}"] for k in ("delta", "z_D", "theta_dot", "F_t", "F_l", "F_n", "z_F", "x_C", "y_C",
                                        "z_D_N")}
        if opts.terms:
            e |= {k: d[f"{c}.{k}"] for k in ("F_B1_D", "F_B2_D", "M_B3_D")}
        eig = d[f"{c}.stability"]
        castors.append(CastorState(name=c, eigenvalue=eig, stable=eig < 0,
                                   branch="trailing" if d[f"{c}.trailing"] > 0 else "leading",
                                   flags=int(d[f"{c}.flags"]), **e))
    F_P, M_prime_P = d["F_P"], d["M_prime_P"]
    wheels = tuple({"name": c.name, "kind": "castor", "F_n": c.F_n, "F_lateral": c.F_t} for c in castors)
    wheels += tuple({"name": w, "kind": "fixed", "F_n": d[f"{w}.F_n"], "F_lateral_axle_sum": d["F_rear_lateral"]}
                    for w in R.wheels)
    positions = t.positions                     # kappa and v_wc do not move the wheels
    unstable = bool(any(no_stable))
    mask = int(d["flags"]) | (FLAGS["unstable"] if unstable else 0)
    extra = {}
    if opts.terms:
        from .terms import split
        extra["F_P_terms"], extra["M_minus_P_terms"] = split(d, t.castors)
    state = ChairSteadyState(
        chair=t.name, kappa=kappa, v_wc=v_wc, F_P=F_P, M_prime_P=M_prime_P, M_minus_P=-M_prime_P,
        b_P=-M_prime_P / F_P if F_P != 0 else None, M_P=M_prime_P + float(R.chair(p, "b_P")) * F_P,
        F_rear_lateral=d["F_rear_lateral"], branch=chair_branch(c.branch for c in castors),
        stable=all(c.stable for c in castors), eigenvalue=max(c.eigenvalue for c in castors),
        residual=d["residual"], castors=tuple(castors), wheels=wheels, flags=mask,
        pose={k: d[k] for k in BODY_POSE if k in d}, swivel=dict(zip(t.castors, opts.swivel)),
        floor={k: float(R.chair(p, k)) for k in FLOOR_KEYS if k in R.layout}, **extra)
    if mask:
        object.__setattr__(state, "warnings", chair_warnings(state, positions, mu, unstable))
    return state


def point_warnings(t: Target, opts, p, o: list, no_stable) -> list:
    """``state_of(t, opts, p, o, no_stable).warnings`` without building the result objects (what the
    sentences read of the point, as plain attributes: a sweep writer's flagged points)."""
    from types import SimpleNamespace
    R, ix = t.roles, index(t, opts)
    d = dict(zip(ix.names, o))
    unstable = bool(any(no_stable))
    mask = int(d["flags"]) | (FLAGS["unstable"] if unstable else 0)
    if not mask:
        return []
    castors = tuple(SimpleNamespace(name=c, eigenvalue=d[f"{c}.stability"], stable=d[f"{c}.stability"] < 0,
                                    flags=int(d[f"{c}.flags"]), z_D_N=d[f"{c}.z_D_N"], z_F=d[f"{c}.z_F"],
                                    F_t=d[f"{c}.F_t"], F_n=d[f"{c}.F_n"]) for c in t.castors)
    point = SimpleNamespace(castors=castors, flags=mask, kappa=float(p[R.layout.index("kappa")]), F_P=d["F_P"],
                            M_minus_P=-d["M_prime_P"])
    return chair_warnings(point, t.positions, float(R.chair(p, "mu")), unstable)
