"""The result of one design solve (`OptimisationResult`) and of each scenario at it (`ScenarioResult`),
made from a verified (or failed) `verify.run` by `result`."""
from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np

from . import verify
from .verify import CONSTRAINT_TOL, SOLVER, VERIFY_ATOL, VERIFY_RTOL

_EXPLAIN = {
    "Infeasible_Problem_Detected": "the constraints cannot all be met within the bounds "
                                   "(IPOPT converged to a point of least infeasibility)",
    "Maximum_Iterations_Exceeded": "the iteration limit was reached",
    "Restoration_Failed": "IPOPT could not find its way back to the feasible set",
    "Search_Direction_Becomes_Too_Small": "no progress possible (often an infeasible request)",
    "Invalid_Number_Detected": "the model returned NaN or infinity at an iterate",
}


class OptimisationFailed(RuntimeError):
    """Raised by `OptimisationResult.raise_if_failed` when no start converged."""


@dataclass(frozen=True)
class ScenarioResult:
    """The steady state of one scenario at the optimum (SI units, signs of docs/conventions.md): the chair's
    push force and free moments, and per castor (``castors``: name, delta, z_D, theta_dot, F_t, F_l, F_n,
    T_n, eigenvalue, stable) its state; ``loads`` and ``pose`` in springs mode."""
    surface: str
    curvature: float
    weight: float
    b_P: float               # push location used for this scenario (m)
    M_P: float               # free moment needed when pushing at b_P (N m), from the NLP's variables
    M_P_check: float | None  # the same, re-evaluated by the independent root solve (verify.SOLVER)
    F_P: float
    M_prime_P: float
    M_minus_P: float
    b_P_zero: float | None   # zero-free-moment push location M'_{-P}/F_P (Eq. 22)
    stable: bool             # every castor's steady state stable
    residual: float
    P_f: float               # the load fraction on the castors in this scenario (design/chairs.py)
    castors: tuple = ()
    loads: dict = dataclasses.field(default_factory=dict)
    pose: dict = dataclasses.field(default_factory=dict)

    def _one(self, key):
        return self.castors[0][key] if len(self.castors) == 1 else None

    @property
    def F_t(self) -> float | None:
        """The castor's lateral force (N) on a one-castor chair (the thesis's); None with several castors."""
        return self._one("F_t")

    @property
    def delta(self) -> float | None:
        """The castor's swivel angle (rad) on a one-castor chair; None with several castors."""
        return self._one("delta")

    def as_json(self) -> dict:
        out = {"surface": self.surface, "curvature": self.curvature, "weight": self.weight, "b_P": self.b_P,
               "M_P": self.M_P, "M_P_check": self.M_P_check, "F_P": self.F_P, "M_prime_P": self.M_prime_P,
               "M_minus_P": self.M_minus_P, "b_P_zero": self.b_P_zero, "stable": self.stable,
               "residual": self.residual, "P_f": self.P_f, "castors": [dict(c) for c in self.castors],
               "b_P_chosen": self.b_P, "grade": 0.0, "cross_slope": 0.0}
        if len(self.castors) == 1:
            out |= {"F_t": self.F_t, "delta": self.delta}
        if self.loads:
            out |= {"loads": dict(self.loads), "pose": dict(self.pose)}
        return out


@dataclass(frozen=True)
class OptimisationResult:
    """The best optimum over all starts, and every start's outcome.

    ``success`` is False when no start converged or none was verified (``message`` says why; ``chair`` is
    then the best design IPOPT reached, or the initial one). ``objective`` is the NLP's objective (the sum
    of its terms, ``problem["objective_terms"]``); ``sum_M_P_sq`` is sum_s weight_s M_P,s^2. ``chair`` is
    the optimum (its b_P the shared push location, or the first scenario's for push="per_scenario"),
    ``design`` its free entries by the names the request gave them; ``params`` the thesis's `Parameters`
    of a thesis-shaped chair. ``checks`` gives the numbers of the verification."""
    success: bool
    status: str
    message: str
    objective: float | None
    sum_M_P_sq: float | None
    chair: object
    design: dict
    b_P: float | list | None
    bar_length: float
    scenarios: list
    starts: list
    active: list
    problem: dict
    wall_time: float
    verification_error: float | None
    preferred_delta: float | dict | None = None
    dz_D: float | dict | None = None
    checks: dict | None = None
    #: the active bounds as dicts: name, bound side, value, IPOPT's multiplier, gain, block, reason
    active_detail: list = dataclasses.field(default_factory=list)

    @property
    def params(self):
        """The optimum as thesis `Parameters` (a thesis-shaped chair; else ChairError)."""
        return self.chair.to_parameters()

    def raise_if_failed(self) -> "OptimisationResult":
        if not self.success:
            raise OptimisationFailed(self.message)
        return self

    def as_json(self) -> dict:
        d = {}
        if len(self.chair.castors) == 1:           # the thesis's keys: the castor's angles
            c = self.chair.castors[0]
            d = {k: self.design.get(k, getattr(c, k)) for k in ("phi_x", "phi_y", "sigma")}
        return d | {"chair": self.chair.name, "design": self.design, "b_P": self.b_P,
                    "bar_length": self.bar_length, "objective": self.objective, "sum_M_P_sq": self.sum_M_P_sq,
                    "status": self.status, "success": self.success, "message": self.message,
                    "scenarios": [s.as_json() for s in self.scenarios],
                    "starts": [s.as_json() for s in self.starts],
                    "active": [a | {"text": t} for a, t in zip(self.active_detail, self.active)],
                    "problem": self.problem, "wall_time": self.wall_time,
                    "verification_error": self.verification_error, "checks": self.checks,
                    "preferred_delta": self.preferred_delta, "dz_D": self.dz_D}


def _castor_rows(state, castors) -> tuple:
    o = state.outputs
    return tuple({"name": c, **{k: o[f"{c}.{k}"] for k in verify.CASTOR_VERIFY}, "T_n": state.T_n[c],
                  "eigenvalue": o[f"{c}.stability"], "stable": bool(o[f"{c}.stability"] < 0)} for c in castors)


def _statics(chair, castors, problem):
    """The preferred orientation and the height change of D of each modified castor (fine grid)."""
    from .chairs import castor_parameters
    from .statics import static_profile
    pref, dz, notes = {}, {}, []
    for c in castors:
        prof = static_profile(castor_parameters(chair, c), max(20 * problem["n_swivel"], 720))
        dz[c] = prof["dz_D"]
        if problem["preferred_sector"] is not None and prof["preferred"] is not None:
            lo, hi = problem["preferred_sector"]
            rel = (prof["preferred"] - lo) % (2 * math.pi)             # counted from lo, in [0, 2 pi)
            inside = rel <= hi - lo + 1e-6 or rel >= 2 * math.pi - 1e-6
            pref[c] = lo + rel if inside or rel - (hi - lo) < 2 * math.pi - rel else lo + rel - 2 * math.pi
            if not inside:
                who = "" if len(castors) == 1 else f" of castor {c}"
                notes.append(f"the preferred orientation{who} (checked on {prof['delta'].size} samples) is "
                             f"{pref[c]:.4f} rad, outside the sector [{lo:g}, {hi:g}] rad: V(delta) has more "
                             "than one minimum; try sector_method='sampled'")
    one = (lambda d: next(iter(d.values())) if d else None) if len(castors) == 1 else (lambda d: d or None)
    return (one(pref) if problem["preferred_sector"] is not None else None,
            one(dz) if (problem["preferred_sector"] is not None or problem["max_dz_D"] is not None) else None,
            "; ".join(notes))


def result(r, req, problem, t0) -> OptimisationResult:
    """The `OptimisationResult` of a verified (or failed) `verify.run`."""
    sol, chk, prob = r.sol, r.chk, r.prob
    scen = req.scenarios
    x, f, status = sol.x, sol.f, sol.status
    finite = bool(np.all(np.isfinite(x)))            # IPOPT may stop at NaN (Invalid_Number_Detected)
    design, push = verify.design_at(prob, x) if finite else ({}, np.zeros(0))
    push_mode = problem["push"]
    b_first = float(push[0]) if push.size else req.chair.body.b_P
    opt = chk.chair if chk.chair is not None else req.chair
    f = f if math.isfinite(f) else None
    castors = tuple(c.name for c in req.chair.castors)
    from .chairs import load_fraction
    nominal = load_fraction(opt)
    results = []
    for sc, state in zip(scen, chk.states):
        o, ref = state.outputs, state.check
        Fp = float(o["F_P"])
        results.append(ScenarioResult(
            surface=sc.surface, curvature=sc.kappa, weight=sc.weight, b_P=state.b, M_P=state.M_P,
            M_P_check=None if ref is None else float(ref.M_P), F_P=Fp, M_prime_P=o["M_prime_P"],
            M_minus_P=-o["M_prime_P"], b_P_zero=-o["M_prime_P"] / Fp if Fp != 0 else None,
            stable=all(o[f"{c}.stability"] < 0 for c in castors), residual=o["residual"],
            P_f=nominal if sc.P_f is None else sc.P_f, castors=_castor_rows(state, castors),
            loads=dict(state.loads), pose={k: o[k] for k in ("z_B", "zeta_y", "zeta_x") if k in o}))
    detail = verify.active_set(r, req) if finite else []
    active = [_active_text(a) for a in detail]
    sum_sq = float(sum(s.weight * s.M_P ** 2 for s in results)) if results else None
    outcomes = r.outcomes
    n_ok = sum(o.success for o in outcomes)
    n_verified = sum(bool(o.verified) for o in outcomes)
    ok, viol = chk.ok, chk.violation
    pref = dz = None
    sector_note = ""
    if finite and (problem["preferred_sector"] is not None or problem["max_dz_D"] is not None):
        pref, dz, sector_note = _statics(opt, req.modified, problem)
    if ok and not sector_note:
        message = (f"IPOPT {status} in {n_ok} of {len(outcomes)} starts ({n_verified} verified); best "
                   f"objective {f:.6g}; constraint violation {viol:.1e} <= {CONSTRAINT_TOL:g}; {SOLVER} "
                   f"agrees to {chk.verification_error:.1e} N m in M_P")
        unstable = [s.surface + f", kappa={s.curvature:g}" for s in results if not s.stable]
        if unstable:
            message += "; trailing branch not stable in: " + "; ".join(unstable)
    elif ok:
        ok = False
        message = f"optimisation FAILED: IPOPT {status}, but {sector_note}"
    elif chk.ipopt_ok:
        others = f" (no other of the {n_ok} starts IPOPT solved passed either)" if n_ok > 1 else ""
        message = f"optimisation FAILED: IPOPT {status}, but {chk.reason}{others}"
    else:
        statuses = sorted({o.status for o in outcomes})
        why = "; ".join(f"{s}: {_EXPLAIN.get(s, 'IPOPT stopped without converging')}" for s in statuses)
        message = (f"optimisation FAILED: none of {len(outcomes)} starts converged ({why}). The design "
                   f"reported is where IPOPT stopped (residual (constraint violation) {viol:.3e} at "
                   f"{chk.worst_constraint}); it is not an optimum")
    b_out = (None if push_mode == "fixed" or not finite else b_first if push_mode == "shared"
             else [float(v) for v in push])
    L = float(x[prob.xslice["L_bar"]][0]) if "L_bar" in prob.xslice and finite else problem["bar_length"]
    checks = {"ipopt_success": chk.ipopt_ok, "constraint_violation": viol if math.isfinite(viol) else None,
              "constraint_violation_at": chk.worst_constraint, "constraint_tol": CONSTRAINT_TOL,
              "verification_error": chk.verification_error, "verify_atol": VERIFY_ATOL,
              "verify_rtol": VERIFY_RTOL, "verified": chk.ok, "reason": chk.reason, "solver": SOLVER}
    return OptimisationResult(
        success=ok, status=status, message=message, objective=f, sum_M_P_sq=sum_sq, chair=opt, design=design,
        b_P=b_out, bar_length=L, scenarios=results, starts=outcomes, active=active, problem=problem,
        wall_time=time.perf_counter() - t0, verification_error=chk.verification_error, preferred_delta=pref,
        dz_D=dz, checks=checks, active_detail=detail)


def _active_text(a: dict) -> str:
    """The one-line form of an active bound (`verify.active_set` entry)."""
    if a["kind"] == "variable" and a["reason"].startswith("branch constraint"):
        return f"{a['name']} at its {a['bound']} bound (branch constraint)"
    if a["kind"] == "variable":
        return f"{a['name']} = {a['limit']:g} ({a['bound']} bound)"
    return a["name"] + " (active)"
