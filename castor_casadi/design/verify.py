"""Verification of an IPOPT solution, the multi-start driver, the active bounds with their multipliers,
and the naming of conflicting blocks of an infeasible request.

Success is claimed only when it is verified (`check`): IPOPT reports success, the constraint violation
computed here from g, x and their bounds is <= CONSTRAINT_TOL, and the independent root solve of every
scenario at the optimum (`design.steady.solve`: `steady.solve`, trailing branch) converges, puts
every castor on its trailing branch and agrees with the NLP's steady state to VERIFY_ATOL + VERIFY_RTOL
|value| in F_P, M'_P, M_P, every castor's delta (modulo 2 pi), z_D, theta_dot, F_t, F_l, F_n and, in springs
mode, every wheel's F_n and the chair's pose.
"""
from __future__ import annotations

import dataclasses
import math
import re
import time
from dataclasses import dataclass

import numpy as np

from ..parameters import ParameterError
from . import problem as _problem
from .context import Start
from .scenarios import applied_all

SUCCESS_STATUSES = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
#: Largest constraint violation of an accepted optimum, max over g and x of the distance to their bounds,
#: in the units of g (steady residual rows: m, m/s and force / (m_wc g)).
CONSTRAINT_TOL = 1e-9
#: The independent re-evaluation must agree with the NLP's steady state in the chair's outputs and in M_P,
#: and in each castor's (SI units: rad, m, rad/s, N, N m), to VERIFY_ATOL + VERIFY_RTOL |value|.
CHAIR_VERIFY = ("F_P", "M_prime_P")
CASTOR_VERIFY = ("delta", "z_D", "theta_dot", "F_t", "F_l", "F_n")
VERIFY_OUTPUTS = CASTOR_VERIFY + CHAIR_VERIFY
VERIFY_ATOL = 1e-6
VERIFY_RTOL = 1e-8
#: relative distance to a bound below which a variable or an inequality row counts as active
ACTIVE_TOL = 1e-7
#: the solver of the re-evaluation, as messages name it
SOLVER = "steady.solve"


_SCENARIO = re.compile(r"\[s(\d+)\]")


def relabel(name, labels):
    """A row or variable name with its scenario index ``[s3]`` written as the scenario's label."""
    return _SCENARIO.sub(lambda m: f"[{labels[int(m.group(1))]}]", name)


@dataclass(frozen=True)
class Check:
    """The verification of one IPOPT solution (`check`)."""
    ipopt_ok: bool
    violation: float            # max distance of g and x to their bounds (units of g and x)
    worst_constraint: str       # the name of the constraint or variable with that violation
    chair: object | None        # the design at x as a Chair (None when x is not a valid design)
    states: list                # per scenario: `ScenarioCheck`
    verification_error: float | None   # max_s |M_P - M_P_check| (None when a re-evaluation failed)
    reason: str                 # why the solution is not verified ("" when it is)

    @property
    def ok(self) -> bool:
        return self.ipopt_ok and not self.reason


@dataclass(frozen=True)
class ScenarioCheck:
    """One scenario at a solution: its push position, the NLP's outputs (name -> value), M_P, per castor T_n,
    the wheels' loads (springs mode) and the independent re-evaluation (None where it failed)."""
    b: float
    outputs: dict
    M_P: float
    T_n: dict
    loads: dict
    check: object | None = None


def reevaluate(chair, kappa: float, swivel: str):
    """The independent re-evaluation of one scenario: its steady state on the trailing branch (SOLVER)."""
    from . import steady
    return steady.solve(chair, kappa=kappa, branch="trailing", swivel=swivel)


def violation(x, g, num, names):
    """max(lb - v, v - ub, 0) over x and g, and the name where it is largest (NaN counts as infinite)."""
    v = np.concatenate([x, g])
    lo, hi = np.concatenate([num.lbx, num.lbg]), np.concatenate([num.ubx, num.ubg])
    with np.errstate(invalid="ignore"):
        d = np.where(np.isfinite(v), np.maximum(np.maximum(lo - v, v - hi), 0.0), np.inf)
    if not d.size:
        return 0.0, ""
    i = int(np.argmax(d))
    return float(d[i]), (list(names[0]) + list(names[1]))[i]


def _pairs(state: ScenarioCheck, chk, castors, springs):
    """(name, NLP value, re-evaluation's value) of everything compared."""
    o = state.outputs
    out = [(n, o[n], getattr(chk, n)) for n in CHAIR_VERIFY] + [("M_P", state.M_P, chk.M_P)]
    out += [(f"{c}.{k}", o[f"{c}.{k}"], getattr(chk.castor(c), k)) for c in castors for k in CASTOR_VERIFY]
    if springs:
        loads = {wh["name"]: wh["F_n"] for wh in chk.wheels}
        out += [(f"{k}.F_n", v, loads[k]) for k, v in state.loads.items()]
        out += [(k, o[k], chk.pose[k]) for k in chk.pose]
    return out


def _agreement(state, chk, castors, springs):
    """The worst of |NLP - re-evaluation| / (VERIFY_ATOL + VERIFY_RTOL |re-evaluation|): (ratio, name,
    NLP value, re-evaluation's value); a swivel angle is compared modulo 2 pi."""
    worst = (-1.0, "", 0.0, 0.0)
    for name, a, b in _pairs(state, chk, castors, springs):
        a, b = float(a), float(b)
        diff = abs(math.remainder(a - b, 2 * math.pi)) if name.endswith("delta") else abs(a - b)
        ratio = diff / (VERIFY_ATOL + VERIFY_RTOL * abs(b)) if math.isfinite(diff) else math.inf
        if ratio > worst[0]:
            worst = (ratio, name, a, b)
    return worst


def design_at(prob, x):
    """The design entries' values (by the NLP's names) and the push locations at x."""
    names = prob.x_names[prob.xslice["design"]]
    design = {n: float(v) for n, v in zip(names, x[prob.xslice["design"]]) if math.isfinite(v)}
    return design, x[prob.xslice["push"]]


def _entries(req, design):
    back = {v: k for k, v in req.names.items()}
    return {back.get(n, n): v for n, v in design.items()}


def check(prob, num, req, x, g, names, ipopt_ok, verify=True) -> Check:
    """Verify one IPOPT solution: the constraint violation (computed here, not IPOPT's flag), then the
    independent root solve of every scenario at the design found, which must converge, put every castor
    on its trailing branch and agree with the NLP's steady state (VERIFY_ATOL, VERIFY_RTOL)."""
    from . import steady
    viol, worst = violation(x, g, num, names)
    scen = req.scenarios
    if not np.all(np.isfinite(x)):
        return Check(ipopt_ok, viol, worst, None, [], None, "IPOPT returned non-finite values")
    design, push = design_at(prob, x)
    per_scenario = push.size > 1
    b_first = float(push[0]) if push.size else req.chair.body.b_P
    try:
        opt = req.chair.with_(**_entries(req, design), b_P=b_first)
    except ParameterError as exc:
        return Check(ipopt_ok, viol, worst, None, [], None, f"the design found is not valid: {exc}")
    o = prob.outputs(x, num.p)
    fn_names = prob_out_names(prob, req)
    castors = tuple(c.name for c in req.chair.castors)
    springs = req.chair.load_mode == "springs"
    loads = o.get("F_n")
    normal = steady.functions(req.chair.structure, req.swivel).normal if springs else ()
    states, reasons, errs = [], [], []
    if not viol <= CONSTRAINT_TOL:
        reasons.append(f"constraint violation {viol:.2e} > {CONSTRAINT_TOL:g} (at {worst})")
    worst_ratio, other_branch = (-1.0, None, None), []
    chairs = applied_all(scen, opt)
    for s, sc in enumerate(scen):
        b = float(push[s]) if per_scenario else b_first
        chair_s = chairs[s].with_(b_P=b) if per_scenario else chairs[s]
        out = dict(zip(fn_names, map(float, o["O"][:, s])))
        state = ScenarioCheck(b, out, float(o["M_P"][s, 0]),
                              {c: float(o["T_n"][i, s]) for i, c in enumerate(castors)},
                              {k[len("normal_"):] or castors[0]: float(loads[i, s]) for i, k in enumerate(normal)})
        states.append(state)
        if not verify:
            continue
        try:
            chk = reevaluate(chair_s, sc.kappa, req.swivel)
        except Exception as exc:           # any failure of the re-evaluation is a failed verification
            why = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
            reasons.append(f"the re-evaluation by {SOLVER} failed ({sc.label}): {why}")
            errs.append(math.inf)
            continue
        states[-1] = dataclasses.replace(state, check=chk)
        errs.append(abs(float(chk.M_P) - state.M_P))
        leading = [c.name for c in chk.castors if c.branch != "trailing"]
        if leading:
            other_branch.append(f"{sc.label} (castor {', '.join(leading)} leading)")
        agree = _agreement(state, chk, castors, springs)
        if agree[0] > worst_ratio[0]:
            worst_ratio = (agree[0], sc, agree)
    if other_branch:
        reasons.append(f"{SOLVER} does not find the trailing branch in: " + "; ".join(other_branch))
    if worst_ratio[0] > 1:
        ratio, sc, (_, name, a, b) = worst_ratio
        reasons.append(f"the independent re-evaluation by {SOLVER} disagrees: {name}[{sc.label}] = "
                       f"{b:.10g} there, {a:.10g} in the NLP (difference {abs(a - b):.2e} > "
                       f"{VERIFY_ATOL:g} + {VERIFY_RTOL:g} |value|)")
    err = float(max(errs)) if errs and math.isfinite(max(errs)) else None
    return Check(ipopt_ok, viol, worst, opt, states, err, "; ".join(reasons))


def prob_out_names(prob, req) -> tuple:
    """The names of the NLP's steady outputs (rows of its "O" output)."""
    from .steady import output_names
    return output_names(req.chair.structure)


@dataclass(frozen=True)
class StartOutcome:
    """One start of the multi-start: its initial design, IPOPT's return status and objective."""
    index: int
    initial: dict
    status: str
    success: bool
    objective: float | None
    iterations: int
    time: float
    design: dict | None = None
    verified: bool | None = None    # IPOPT success confirmed by `check` (None: not checked)
    check: str = ""                 # why the checks failed ("" when verified or not checked)

    def as_json(self) -> dict:
        return dataclasses.asdict(self)


@dataclass
class Run:
    """The outcome of `run`: the problem, its numbers, the best solution and its check, every start."""
    prob: object
    num: object
    blocks: list
    x_names: list
    g_names: list
    sol: object | None
    chk: Check | None
    outcomes: list
    build_time: float = 0.0     # building the NLP and its solver (0 when a cached one is reused)
    ipopt_before: tuple = (0.0, 0.0)   # prob.solve_time, solve_cpu when this run began (a job's share: the rise)


def initialise(prob, num, blocks, req, design):
    """x0 of one start from its initial design; a string says why the start cannot be made."""
    start = Start(design)
    for block in sorted(blocks, key=lambda b: b.initial_order):
        why = block.initial(num, req, start)
        if isinstance(why, str):
            return why
    return num.x0.copy()


def run(blocks, req, initial_designs, options, verify=True, cache=False) -> Run:
    """Build (or reuse) the problem of `blocks`, fill the request's numbers, solve from every initial
    design; the best start is the verified one of least objective (then IPOPT-solved, then any).
    cache: the compiled NLP of an earlier process (`problem.compile_problem`)."""
    t0 = time.perf_counter()
    prob = _problem.compile_problem(blocks, options, cache=True) if cache else \
        _problem.compile_problem(blocks, options)
    build_time = time.perf_counter() - t0
    ipopt_before = (prob.solve_time, prob.solve_cpu)
    num = prob.numbers()
    for block in blocks:
        block.numbers(num, req)
    num.check()
    labels = [s.label for s in req.scenarios]
    x_names = [relabel(n, labels) for n in prob.x_names]
    g_names = [relabel(n, labels) for n in prob.g_names]
    outcomes, best = [], None
    for k, init in enumerate(initial_designs):
        ts = time.perf_counter()
        x0 = initialise(prob, num, blocks, req, init)
        shown = {req.names.get(e, e): v for e, v in init.items()}
        if isinstance(x0, str):
            outcomes.append(StartOutcome(k, shown, f"not started: {x0}", False, None, 0, time.perf_counter() - ts))
            continue
        sol = _problem.solve(prob, num, x0)
        ok = sol.status in SUCCESS_STATUSES
        chk = check(prob, num, req, sol.x, sol.g, (x_names, g_names), ok, verify)
        design, _ = design_at(prob, sol.x)
        f = sol.f
        outcomes.append(StartOutcome(k, shown, sol.status, ok, f if math.isfinite(f) else None, sol.iterations,
                                     time.perf_counter() - ts, design, chk.ok if ok else None,
                                     chk.reason if ok else ""))
        key = (chk.ok, ok, -f if math.isfinite(f) else -np.inf)
        if best is None or key > best[0]:
            best = (key, sol, chk)
    sol, chk = (best[1], best[2]) if best else (None, None)
    return Run(prob, num, blocks, x_names, g_names, sol, chk, outcomes, build_time, ipopt_before)


def active_set(r: Run, req, tol=ACTIVE_TOL) -> list:
    """Variables and inequality rows at a bound at the best solution: name, bound side, value, IPOPT's
    multiplier (lam_x / lam_g) and the objective's gain per unit of relaxing the bound (|multiplier|, in
    objective units per unit of the variable or row), the block and its reason."""
    sol, num, prob = r.sol, r.num, r.prob
    out = []

    def near(v, b):
        return np.isfinite(b) and abs(v - b) <= tol * (1 + abs(b))

    rows = (("variable", sol.x, num.lbx, num.ubx, r.x_names, prob.x_block, sol.lam_x),
            ("constraint", sol.g, num.lbg, num.ubg, r.g_names, prob.g_block, sol.lam_g))
    for kind, values, lower, upper, names, owner, multipliers in rows:
        for i, (v, lo, hi, name) in enumerate(zip(values, lower, upper, names)):
            if lo == hi:
                continue
            side = "lower" if near(v, lo) else "upper" if near(v, hi) else None
            if side:
                block = r.blocks[owner[i]]
                lam = float(multipliers[i])
                out.append({"name": name, "kind": kind, "bound": side, "value": float(v),
                            "limit": float(lo if side == "lower" else hi), "multiplier": lam,
                            "gain": abs(lam), "block": block.name, "reason": block.reason(name, side, req)})
    return out


def conflicts(r: Run, req, x0) -> list:
    """The blocks of an infeasible request that conflict: each relaxable block (the push position's
    physical bounds among them) is switched off in turn; the names of those whose relaxation makes the
    problem solvable (IPOPT success), each with the least violation of the rest."""
    names = []
    for k, block in enumerate(r.blocks):
        if not block.relaxable:
            continue
        num = r.num.copy()
        block.relax(num, k)
        sol = _problem.solve(r.prob, num, x0)
        if sol.status in SUCCESS_STATUSES:
            names.append(block.name)
    return names


def infeasible_point_blocks(r: Run, tol=CONSTRAINT_TOL) -> list:
    """The blocks involved at IPOPT's point of least infeasibility: those whose constraint rows are
    violated there (by more than tol), and those whose variable bounds hold with a non-zero multiplier."""
    sol, num, prob = r.sol, r.num, r.prob
    names = []
    with np.errstate(invalid="ignore"):
        dg = np.maximum(np.maximum(num.lbg - sol.g, sol.g - num.ubg), 0.0)
    for i in np.flatnonzero(dg > tol):
        names.append(r.blocks[prob.g_block[i]].name)
    for i, (v, lo, hi) in enumerate(zip(sol.x, num.lbx, num.ubx)):
        at = (np.isfinite(lo) and abs(v - lo) <= ACTIVE_TOL * (1 + abs(lo))) or \
             (np.isfinite(hi) and abs(v - hi) <= ACTIVE_TOL * (1 + abs(hi)))
        if at and lo != hi and abs(sol.lam_x[i]) > 1e-9:
            names.append(r.blocks[prob.x_block[i]].name)
    return list(dict.fromkeys(names))
