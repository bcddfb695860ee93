"""`design(chair, objective=..., **options)`: the one design optimiser, for every chair and objective.

The chair is a built-in name, a chair file, a `Chair` or the thesis's `Parameters` (design/chairs.py); the
objective and every option are rows of the registry (design/registry.py). The problem is assembled from
blocks (design/problem.py; one file per block in design/blocks/): the buildable geometry (the free entries),
the push position, the steady states of every scenario on the steady solver's equations, the objective's blocks
(design/objectives/), then the blocks of the options that are set, in the registry's order. One IPOPT
solve per start (design/verify.py: every optimum verified by the independent root solve), then the
objective's own finish (the main job: the Pareto front, the summary, the verdict).
"""
from __future__ import annotations

import math
import os
import time
from dataclasses import dataclass, field

from ..parameters import ParameterError
from . import free as _free
from .registry import IPOPT_STRAIGHT, MAIN_JOB, REGISTRY

#: whether the design's steady states take a castor's compliances (tyre slip, a sprung mount): not today,
#: such a chair is refused (design/answer.py `leaves_out` reads it)
STEADY_COMPLIANCES = False


@dataclass
class Plan:
    """One request as the builder, the objective and the option blocks see it (SI units)."""
    chair: object                     # the chair the design starts from
    objective: str
    values: dict                      # option name -> value (the request's, else the objective's default)
    given: tuple = ()                 # the options the request set
    source: str = ""                  # how the chair was named (a file), for messages
    entries: tuple = ()               # the free design entries (p entries; b_P excluded)
    names: dict = field(default_factory=dict)   # entry -> the name the request gave it
    push_mode: str = "fixed"          # "fixed", "shared" or "per_scenario"
    modified: tuple = ()              # the castors the per-castor blocks check
    box: dict = field(default_factory=dict)
    reasons: dict = field(default_factory=dict)
    b_lo: float = 0.0
    b_hi: float = 0.65
    limits: dict = field(default_factory=dict)   # limit option -> value, read by the blocks' numbers
    scenarios: list = field(default_factory=list)
    straight: tuple = ()              # indices of the straight-line scenarios at the chair's own load
    groups: tuple = ()                # the turning effort's groups of scenarios (main job)
    M_ref: object = None              # the reference chair's M_P per scenario (main job)
    quad: object = None               # quadrature weight per scenario (main job)
    extra: object = None              # what the objective keeps for its finish (its own dataclass)

    def value(self, name: str):
        return self.values[name]

    @property
    def n_scen(self) -> int:
        return len(self.scenarios)


#: the sections of the designer's answer in the JSON (design/answer.py)
ANSWER_KEYS = ("stability", "tolerance_verdict", "occupant", "bounds", "flutter", "slopes", "leaves_out")


@dataclass
class DesignResult:
    """A design's outcome. ``success`` only when the optimum is verified (design/verify.py); ``result`` is
    the `OptimisationResult` (None when no start could be made); the main job adds the summary (for the
    report), the Pareto front, the turning effort and the verdict."""
    success: bool
    message: str
    verdict: str
    result: object
    summary: object | None = None
    objective: str = MAIN_JOB
    pareto: list = field(default_factory=list)
    active: list = field(default_factory=list)
    conflicts: list = field(default_factory=list)
    turning_effort: dict = field(default_factory=dict)
    turning_effort_nlp: dict = field(default_factory=dict)
    push_vs_P_f: list = field(default_factory=list)
    timings: dict = field(default_factory=dict)
    problem: dict = field(default_factory=dict)
    #: every scenario: the NLP's (root-solve M_P beside the NLP's) and the straight line over the load range
    scenarios: list = field(default_factory=list)

    @property
    def chair(self):
        return None if self.result is None else self.result.chair

    def as_json(self) -> dict:
        out = self.result.as_json() if self.result is not None else {}
        out["success"], out["message"] = self.success, self.message
        out["result_active"] = out.get("active", [])       # every bound at its limit, auxiliary ones too
        out.update(objective_name=self.objective, verdict=self.verdict, turning_effort=self.turning_effort,
                   turning_effort_nlp=self.turning_effort_nlp, pareto=self.pareto, active=self.active,
                   conflicts=self.conflicts, push_vs_P_f=self.push_vs_P_f, timings=self.timings,
                   problem=self.problem)
        if self.scenarios:
            b = self.chair.body.b_P if self.chair is not None else None
            out["scenarios"] = [dict(s, b_P_chosen=s.get("b_P_chosen", b)) for s in self.scenarios]
        if self.result is not None and self.result.b_P is not None and not isinstance(self.result.b_P, list):
            out["b_P_chosen"] = self.result.b_P          # the chosen push position (b_P: the same, kept)
        answer = self.summary.answer if self.summary is not None else {}
        for key in ANSWER_KEYS:
            if key in answer:
                out[key] = answer[key]
        return out


def _check_options(objective: str, given: dict, chair) -> None:
    """Refuse an option that is not registered, that the objective does not take, that is not one of its
    choices, or that does not apply to the chair: one line each, from the registry."""
    options = REGISTRY.options
    for name, value in given.items():
        row = options.get(name)
        if row is None:
            raise ParameterError(f"unknown option {name!r} of the design optimiser; allowed: {', '.join(options)}")
        if not row.takes(objective):
            owners = " or ".join(row.objectives)
            flag = row.cli or name
            own = ", ".join(o.cli or o.name for o in options.values() if o.objectives and o.takes(objective))
            raise ParameterError(f"{flag} belongs to --objective {owners}; --objective {objective} does not take it "
                                 f"(its own options: {own or 'none'})")
        if row.choices is not None and value not in row.choices:
            raise ParameterError(f"{name} = {value!r}; allowed: {', '.join(row.choices)}")
        if row.applies is not None and value is not None and value is not False:
            why = row.applies(chair, value)
            if why:
                raise ParameterError(f"{row.cli or name} = {value!r} does not apply to chair {chair.name}: {why}")


def design(chair=None, *, objective: str = MAIN_JOB, **options):
    """Design the castors of ``chair`` (module docstring) for ``objective``; ``options`` are the registry's
    (design/registry.py; docs/optimiser.md), each refused with one line when the objective does not take it
    or it does not apply to the chair. Returns a `DesignResult`."""
    from .chairs import as_chair, modified_castors
    t0 = time.perf_counter()
    row = REGISTRY.objective(objective)
    source = str(chair) if isinstance(chair, (str, os.PathLike)) else ""
    chair = as_chair(chair)
    _check_options(objective, options, chair)
    values = {name: options[name] if name in options else REGISTRY.default(name, objective)
              for name in REGISTRY.options}
    values["ipopt"] = row.defaults.get("ipopt", IPOPT_STRAIGHT)
    obj = row.load()
    plan = Plan(chair=chair, objective=objective, values=values, given=tuple(options), source=source)
    if chair.use.v_wc == 0:
        raise ParameterError("v_wc = 0 m/s: the steady state needs motion; allowed: v_wc != 0")
    if chair.inclined:                             # the design's floors come with its report (docs/slopes.md)
        raise ParameterError(f"chair {chair.name} stands on an inclined floor (grade, cross_slope): the optimiser "
                             "designs on the level floor; give the floor to steady, simulate or stability "
                             "(docs/slopes.md)")
    if chair.structure.compliant and not STEADY_COMPLIANCES:      # tyres that slip, sprung mounts (issue 20)
        names = ", ".join(name for name, _ in chair.structure.compliant)
        raise ParameterError(f"chair {chair.name}: castor {names} has compliances (a tyre that slips, a sprung mount "
                             "or an offset fork mass): the optimiser's steady states hold every castor to the "
                             "no-slip rows of the steady solver; design the chair without them "
                             "(Chair.without_compliances) and check the compliant one with stability or simulate")
    free = values["free"] if values["free"] is not None else obj.default_free(chair)
    entries, given = _free.resolve(chair, free, source)
    push_free = "b_P" in entries
    plan.entries = tuple(e for e in entries if e != "b_P")
    plan.names = {e: given[e] for e in plan.entries}
    plan.push_mode = obj.push_mode(plan, push_free)
    if not plan.entries and plan.push_mode == "fixed":
        raise ParameterError("nothing to optimise: free names no design variable and b_P is fixed")
    touched = {e.split(".", 1)[0] for e in plan.entries if "." in e}
    plan.modified = tuple(c.name for c in chair.castors if c.name in touched) or modified_castors(chair)
    plan.box, plan.reasons = _free.box(chair, plan.entries, values["bounds"], source, values["bound_rules"])
    min_trail = _free.positive_or_none("min_trail", values["min_trail"], "m")
    if min_trail is None:
        raise ParameterError("min_trail = None; allowed: a positive finite number (m)")
    values["min_trail"] = min_trail
    _free.check_fixed_geometry(chair, plan.entries, min_trail)
    if plan.push_mode != "fixed":
        plan.b_lo, plan.b_hi = _free.push_range(chair, values["bounds"], values["bar_length"], values["clearance"],
                                                values["tyre_width"])
        if not (values["bounds"] and "b_P" in values["bounds"]) and (values["clearance"] or values["tyre_width"]):
            from .bounds import push_lower
            plan.reasons["b_P"] = push_lower(chair, values["clearance"], values["tyre_width"])[1]
    else:
        plan.b_lo, plan.b_hi = _free.wheel_b(chair), float(values["bar_length"])
    reg = values["regularisation"]
    if isinstance(reg, bool) or not isinstance(reg, (int, float)) or not math.isfinite(reg) or reg < 0:
        raise ParameterError(f"regularisation = {reg!r}; allowed: [0, inf)")
    n_swivel = values["n_swivel"]
    if isinstance(n_swivel, bool) or int(n_swivel) != n_swivel or n_swivel < 8:
        raise ParameterError(f"n_swivel = {n_swivel!r}; allowed: an integer >= 8")
    from .steady import check_swivel
    check_swivel(values["swivel"])
    obj.prepare(plan)                                   # the scenarios (and what the objective needs)
    blocks = _blocks(plan, obj)
    t_build = time.perf_counter()
    return _solve(plan, obj, blocks, t0, t_build)


def _blocks(plan, obj) -> list:
    """Geometry, push position, steady states, the objective's blocks, then those of the options set."""
    import importlib
    from .blocks.geometry import Geometry
    from .blocks.push import Push
    from .blocks.steady_states import SteadyStates
    structure = plan.chair.structure
    blocks = [Geometry(structure, plan.entries, [plan.names[e] for e in plan.entries]),
              Push(plan.push_mode, plan.n_scen), SteadyStates(structure, plan.n_scen, plan.value("swivel"))]
    blocks += obj.blocks(plan)
    for option in REGISTRY.options.values():
        value = plan.values[option.name]
        if option.block and value is not None and value is not False:
            blocks += importlib.import_module(option.block).from_plan(plan, value)
    return blocks


def _solve(plan, obj, blocks, t0, t_build):
    from . import verify
    from .request import Request
    from .result import result
    values = plan.values
    req = Request(chair=plan.chair, scenarios=plan.scenarios, swivel=values["swivel"], box=plan.box,
                  reasons=plan.reasons, names=plan.names, b_lo=plan.b_lo, bar=plan.b_hi,
                  b_wheel=_free.wheel_b(plan.chair),
                  min_trail=values["min_trail"], regularisation=float(values["regularisation"]), limits=plan.limits,
                  sector=plan.limits.get("preferred_sector"), M_ref=plan.M_ref, quad=plan.quad,
                  zero_moment_start=obj.zero_moment_start, modified=plan.modified)
    starts = _free.initial_designs(plan.chair, plan.entries, plan.names, plan.box, values["starts"], values["seed"])
    options = dict(values["ipopt"])
    if values["max_iter"] is not None:
        m = values["max_iter"]
        if isinstance(m, bool) or not isinstance(m, int) or m < 1:
            raise ParameterError(f"max_iter = {m!r}; allowed: an integer >= 1")
        options["ipopt.max_iter"] = m
    r = verify.run(blocks, req, starts, options, cache=values["nlp_cache"])
    t_solve = time.perf_counter()
    problem = _problem_record(plan, obj, blocks, r, req)
    if r.sol is None:
        msg = "design FAILED: no start could be initialised: " + "; ".join(o.status for o in r.outcomes)
        from .result import OptimisationResult
        res = OptimisationResult(False, "not started", msg, None, None, plan.chair, {}, None, plan.b_hi, [],
                                 r.outcomes, [], problem, time.perf_counter() - t0, None)
        return DesignResult(False, msg, msg, res, objective=plan.objective, timings={"nlp": t_solve - t0},
                            problem=problem)
    res = result(r, req, problem, t0)
    timings = {"setup": t_build - t0, "build": r.build_time, "nlp": t_solve - t_build - r.build_time}
    problem["objective_terms"] = r.prob.terms(r.sol.x, r.num.p) if res.objective is not None else {}
    if not res.success:
        conflict, involved = [], []
        if not r.chk.ipopt_ok:
            conflict = verify.conflicts(r, req, r.sol.x)
            if not conflict:
                involved = verify.infeasible_point_blocks(r)
        why = (f"; the blocks that conflict (relaxing any one of them makes the request solvable): "
               f"{', '.join(conflict)}" if conflict else
               f"; no single block's relaxation makes it solvable; at IPOPT's point of least infeasibility "
               f"these blocks conflict: {', '.join(involved)}" if involved else "")
        msg = (f"design FAILED (unattainable request): {res.message}{why}" if not r.chk.ipopt_ok else res.message)
        missing = getattr(obj, "missing", None)
        if missing is not None and not r.chk.ipopt_ok:
            msg += missing(plan, conflict or involved)
        timings["conflicts"] = time.perf_counter() - t_solve
        return DesignResult(False, msg, msg, res, objective=plan.objective, conflicts=conflict or involved,
                            timings=timings, problem=problem)
    extra = obj.finish(plan, r, req, res, timings)
    timings["ipopt"] = r.prob.solve_time - r.ipopt_before[0]      # the IPOPT solves of this job alone
    timings["ipopt_cpu"] = r.prob.solve_cpu - r.ipopt_before[1]   # the same in CPU time
    if extra.summary is not None:
        from .summary import replace
        extra.summary = replace(extra.summary, timings=dict(timings))
    return DesignResult(True, res.message, extra.verdict, res, extra.summary, plan.objective, extra.pareto,
                        extra.active, [], extra.turning_effort, extra.turning_effort_nlp, extra.push_vs_P_f,
                        timings, problem, extra.scenarios)


def _problem_record(plan, obj, blocks, r, req) -> dict:
    """The request as the JSON's ``problem`` (and the result's)."""
    import dataclasses
    v = plan.values
    out = {"chair": plan.chair.name, "free": [plan.names[e] for e in plan.entries]
           + (["b_P"] if plan.push_mode != "fixed" else []), "entries": list(plan.entries),
           "objective": obj.title(plan), "objective_name": plan.objective, "push": plan.push_mode,
           "bar_length": plan.b_hi, "b_P_range": [plan.b_lo, plan.b_hi],
           "bounds": {plan.names[e]: list(plan.box[e]) for e in plan.entries},
           "regularisation": float(v["regularisation"]), "scenarios": [dataclasses.asdict(s) for s in plan.scenarios],
           "limits": dict(plan.limits), "max_F_t": plan.limits.get("max_F_t"), "max_F_P": plan.limits.get("max_F_P"),
           "preferred_sector": list(plan.limits["preferred_sector"]) if "preferred_sector" in plan.limits else None,
           "sector_method": v["sector_method"] if "preferred_sector" in plan.limits else None,
           "max_dz_D": plan.limits.get("max_dz_D"), "wheel_clearance": plan.limits.get("wheel_clearance"),
           "n_swivel": int(v["n_swivel"]), "swivel": v["swivel"], "min_trail": v["min_trail"],
           "modified": list(plan.modified), "x_names": r.x_names, "g_names": r.g_names,
           "blocks": [b.name for b in blocks]}
    return out | obj.problem(plan)


@dataclass
class Finish:
    """What an objective's ``finish`` adds to the result (the main job's report and front)."""
    verdict: str = ""
    summary: object = None
    pareto: list = field(default_factory=list)
    active: list = field(default_factory=list)
    turning_effort: dict = field(default_factory=dict)
    turning_effort_nlp: dict = field(default_factory=dict)
    push_vs_P_f: list = field(default_factory=list)
    scenarios: list = field(default_factory=list)
