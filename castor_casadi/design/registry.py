"""The design optimiser's one table: its objectives and its options, each option with the blocks it adds.

Every row is data: `Objective` (a name, a help line, the module of its class, its defaults) and `Option` (a
keyword of `design.builder.design`, its help, default, how the command line reads it, the objectives that
take it, the module function that adds its blocks when it is set, and the rule that says when it does not
apply to a chair). `castor-casadi optimise` builds its options from this table (`--objective` choices and
help, each option's group and help); `design.builder.design` refuses an option that the objective does not
take or that does not apply to the chair with one line from it. A new objective is one file (a class with
``default_free``, ``scenarios``, ``blocks`` and ``finish``, see design/objectives/) and one `Objective` row; a
new constraint is one block file (with ``from_plan``) and one `Option` row (docs/optimiser.md, "Adding an
objective or a block").

This module is imported by the command line's parser: it imports nothing heavy (no numpy, no CasADi).
"""
from __future__ import annotations

import importlib
from dataclasses import dataclass, field

MAIN_JOB = "turning_effort"


@dataclass(frozen=True)
class Objective:
    """A registered objective: ``module`` holds its class `Objective` (design/objectives/)."""
    name: str
    help: str
    module: str
    defaults: dict = field(default_factory=dict)     # option name -> this objective's default

    def load(self):
        return importlib.import_module(self.module).Objective()


@dataclass(frozen=True)
class Option:
    """A registered option (module docstring). ``default`` is the library's when the objective's row sets
    none; ``parse`` turns the command line's text into the library's value; ``block``: "module" whose
    ``from_plan(plan)`` returns the blocks it adds when the option is set (not None, not False);
    ``applies``: (chair, value) -> "" or why the option does not apply to that chair."""
    name: str
    help: str
    default: object = None
    parse: object = None             # CLI text -> value (None: the text itself)
    metavar: str | None = None
    choices: tuple | None = None
    flag: str | None = None          # CLI spelling (default --name-with-dashes); "" for library-only options
    kind: str = "value"              # "value", "flag" (store_true) or "append"
    objectives: tuple = ()           # the objectives that take it (() = every objective)
    block: str | None = None
    applies: object = None

    @property
    def cli(self) -> str:
        return ("--" + self.name.replace("_", "-")) if self.flag is None else self.flag

    def takes(self, objective: str) -> bool:
        return not self.objectives or objective in self.objectives


class Registry:
    """The rows (objectives and options, in order: options add their blocks in this order)."""

    def __init__(self, rows):
        self.rows = list(rows)

    def register(self, row) -> None:
        """Add a row (an `Objective` or an `Option`); a name may be registered once."""
        if any(type(r) is type(row) and r.name == row.name for r in self.rows):
            raise ValueError(f"design registry: {type(row).__name__.lower()} {row.name!r} is registered already")
        self.rows.append(row)

    @property
    def objectives(self) -> dict:
        return {r.name: r for r in self.rows if isinstance(r, Objective)}

    @property
    def options(self) -> dict:
        return {r.name: r for r in self.rows if isinstance(r, Option)}

    def objective(self, name: str) -> Objective:
        from ..parameters import ParameterError
        found = self.objectives.get(name)
        if found is None:
            raise ParameterError(f"objective = {name!r}; allowed: {', '.join(self.objectives)}")
        return found

    def default(self, option: str, objective: str):
        row = self.objectives[objective]
        return row.defaults[option] if option in row.defaults else self.options[option].default


# --- command-line readers (text -> value; light: used by the parser) ------------------------------------
def pair(text: str) -> tuple:
    from ..parameters import ParameterError
    lo, sep, hi = str(text).partition(":")
    try:
        if sep:
            return float(lo), float(hi)
    except ValueError:
        pass
    raise ParameterError(f"{text!r}: expected LO:HI (two numbers, SI units)")


def names(text: str) -> tuple:
    return tuple(x.strip() for x in str(text).split(",") if x.strip())


def numbers(text: str) -> tuple:
    from ..limits import parse_curvatures
    return tuple(float(v) for v in parse_curvatures(text, "a list"))


def speed_or_off(text):
    """--stable-from: a speed in m/s, v_wc (the chair's speed) or off."""
    from ..parameters import ParameterError
    if text in ("off", "v_wc"):
        return text
    try:
        return float(text)
    except (TypeError, ValueError):
        raise ParameterError(f"--stable-from {text!r}: allowed: a speed in m/s, v_wc (the chair's speed) or off") \
            from None


def tolerances(text) -> str:
    """--tolerances ANGLE:LENGTH: SI numbers (rad, m) or with a unit (deg, rad; mm, m), e.g. 0.5deg:1mm."""
    from ..parameters import ParameterError
    parts = str(text).split(":")
    out = []
    units = ({"deg": 3.141592653589793 / 180, "rad": 1.0, "": 1.0}, {"mm": 1e-3, "m": 1.0, "": 1.0})
    try:
        if len(parts) == 2:
            for part, table in zip(parts, units):
                part = part.strip()
                unit = next(u for u in sorted(table, key=len, reverse=True) if part.endswith(u))
                value = float(part[:len(part) - len(unit)]) * table[unit]
                if not value > 0 or value == float("inf"):
                    raise ValueError
                out.append(value)
            return out[0], out[1]
    except ValueError:
        pass
    raise ParameterError(f"--tolerances {text!r}: expected ANGLE:LENGTH, two positive numbers in SI (rad:m) or with "
                         "units, e.g. 0.5deg:1mm")


def reference(text):
    """--reference: upright, thesis or a chair file (loaded as a chair; a design file is the thesis-shaped one)."""
    from ..parameters import ParameterError
    if text in ("upright", "thesis") or not isinstance(text, str):
        return text
    if not text.endswith(".toml"):
        raise ParameterError(f"--reference {text!r}: allowed: upright, thesis or a chair file FILE.toml")
    from ..chair import load_chair
    return load_chair(text)


def bounds(items) -> dict:
    """--bound NAME=LO:HI (repeated) -> {NAME: (LO, HI)}."""
    from ..limits import split_assignment
    out = {}
    for item in items:
        name, rng = split_assignment(item, "--bound", "NAME=LO:HI", "phi_x=-0.1:0.1")
        out[name] = pair(rng)
    return out


# --- rules of options that do not apply to every chair ---------------------------------------------------
def _shares_only(what: str):
    def rule(chair, value):
        if chair.load_mode == "shares":
            return ""
        return (f"{what} needs each castor's constant load share (load mode shares); chair {chair.name} is in "
                f"{chair.load_mode} mode")
    return rule


def _swivel_rule(chair, value):
    if value == "multibody" or chair.thesis_shape_problem() == "":
        return ""
    return (f"the thesis's Eq. 23 swivel balance is a design option for thesis-shaped chairs only "
            f"({chair.thesis_shape_problem()})")


TE, FM, SB = MAIN_JOB, "free_moment", "shortest_bar"
IPOPT_MAIN = {"ipopt.print_level": 0, "print_time": False, "ipopt.sb": "yes", "ipopt.tol": 1e-10,
              "ipopt.constr_viol_tol": 1e-12, "ipopt.max_iter": 300, "ipopt.bound_relax_factor": 0.0,
              "ipopt.mu_strategy": "adaptive"}
IPOPT_STRAIGHT = IPOPT_MAIN | {"ipopt.max_iter": 200}
_DESIGN = "castor_casadi.design.objectives."
_BLOCKS = "castor_casadi.design.blocks."

REGISTRY = Registry([
    # --- objectives -------------------------------------------------------------------------------------
    Objective(TE, "the main job: zero straight-line free moment on every floor at one push position beside the "
                  "chair and the least turning effort against the reference chair (DESIGN.md)",
              _DESIGN + "turning_effort",
              {"clearance": 0.07, "tyre_width": 0.025, "wheel_clearance": 0.01, "stable_from": "v_wc",
               "ipopt": IPOPT_MAIN}),
    Objective(FM, "the least sum of M_P^2 over the scenarios (--curvatures x --surfaces), optionally with "
                  "M_P = 0 in every straight line (--zero-straight)",
              _DESIGN + "free_moment",
              {"starts": 6, "regularisation": 1e-4, "ipopt": IPOPT_STRAIGHT}),
    Objective(SB, "the shortest bar: M_P = 0 in every scenario at a push position b_P <= L_bar (the thesis's "
                  "Section VII-C question)",
              _DESIGN + "shortest_bar",
              {"bar_length": 1.0, "starts": 6, "ipopt": IPOPT_STRAIGHT}),
    # --- options of every objective ---------------------------------------------------------------------
    Option("free", "decision variables, comma separated: any castor's NAME.phi_x, phi_y, sigma, L_ex, L_ey, "
                   "L_df (plain names on a one-castor chair, e.g. phi_x), a spring castor's NAME.dz, NAME.k, and "
                   "b_P (the push position); default: every modified castor's geometry and b_P (main job), its "
                   "cant, rake and bank and b_P (free_moment, shortest_bar)", parse=names, metavar="NAMES"),
    Option("bounds", "bounds of a decision variable (SI), e.g. --bound L_ey=-0.03:0.03 or --bound b_P=0.3:0.5 "
                     "(default: the buildable table of docs/optimiser.md)", parse=bounds, flag="--bound",
           metavar="NAME=LO:HI", kind="append"),
    Option("bound_rules", "chair: bounds derived from the chair (design/bounds.py, the default); fixed: the one "
                          "table of docs/optimiser.md before them (today's main job)", "chair",
           choices=("chair", "fixed")),
    Option("surfaces", "floor surfaces (default hard,carpet)", ("hard", "carpet"), parse=names),
    Option("bar_length", "push-bar length in m from the symmetry plane: upper bound of b_P (default 0.65; for "
                         "shortest_bar the upper bound of the bar, default 1.0)", 0.65, parse=float, metavar="M"),
    Option("min_trail", "least normal trail (moment arm of F_t about the swivel axis) of every castor in every "
                        "scenario, m (default 0.001)", 1e-3, parse=float, metavar="M"),
    Option("starts", "number of starts of the multi-start (default 3; 6 for free_moment and shortest_bar)", 3,
           parse=int),
    Option("seed", "seed of the multi-start's designs", 6, flag=""),
    Option("swivel", "swivel-moment model: multibody (default) or the thesis's Eq. 23 (thesis-shaped chairs)",
           "multibody", choices=("multibody", "eq23"), applies=_swivel_rule),
    Option("max_iter", "IPOPT's iteration limit (default 300 for the main job, 200 else)", parse=int, metavar="N"),
    Option("n_swivel", "sampled swivel angles of the swivel-turn blocks", 36, flag=""),
    Option("nlp_cache", "use the NLP compiled by an earlier process (design/nlp_cache.py)", False, flag=""),
    # --- the main job's ----------------------------------------------------------------------------------
    Option("turning", "minimise (default): the least turning effort; match: least squares on the reference "
                      "chair's M_P curve", "minimise", choices=("minimise", "match"), objectives=(TE,)),
    Option("reference", "the chair the turning effort is compared with: upright (default: the same chair with "
                        "every modified castor upright, pushed from behind at b_P = 0), thesis, or a chair file",
           "upright", parse=reference, metavar="upright|thesis|FILE.toml", objectives=(TE,)),
    Option("curvature_band", "curvature band 1/r_turn of the turning effort, 1/m (default -1:1; write "
                             "--curvature-band=-1:1)", (-1.0, 1.0), parse=pair, metavar="LO:HI", objectives=(TE,)),
    Option("n_band", "collocation curvatures of the band in the NLP (odd, default 9)", 9, parse=int,
           flag="--band-points", objectives=(TE,)),
    Option("P_f_range", "load fractions on the castors reported (and used by --robust): the share of the weight "
                        "the castors carry (the thesis's P_f), default 0.25:0.45", (0.25, 0.45), parse=pair,
           flag="--P-f-range", metavar="LO:HI", objectives=(TE,)),
    Option("n_P_f", "load fractions of the range", 5, flag="", objectives=(TE,)),
    Option("robust", "none (default): zero straight-line free moment at the chair's load; worst: the least "
                     "worst-case |M_P| over the load range; sum: the least sum of M_P^2 over it", "none",
           choices=("none", "worst", "sum"), objectives=(TE,)),
    Option("robust_speeds", "speeds v_wc (m/s) of the robust scenario set (with --robust worst or sum)",
           parse=numbers, metavar="V1,V2,...", objectives=(TE,)),
    Option("speeds", "the speed band of the hands-off stability (walking speeds), m/s (default 0.3:1.5)",
           (0.3, 1.5), parse=pair, metavar="LO:HI", objectives=(TE,)),
    Option("stability_points", "designs of the trade-off front turning effort vs the lowest hands-off-stable "
                               "speed (default 10; with --no-report 0, unless given)", 10, parse=int,
           objectives=(TE,)),
    Option("clearance", "the caregiver stands beside the chair: b_P >= b_r1 + clearance, b_r1 the outermost fixed "
                        "wheel's b (default 0.07 m)", 0.0, parse=float, metavar="M", objectives=(TE,)),
    Option("tyre_width", "width of the outermost fixed wheel's tyre, m: the caregiver stands outside it, b_P >= b + "
                         "half of it + --clearance (default 0.025 m, a 24 x 1 in tyre)", 0.0, parse=float, metavar="M",
           objectives=(TE,)),
    Option("tolerances", "the workshop's tolerances ANGLE:LENGTH of the tolerance verdict, SI or with units, "
                         "e.g. 0.5deg:1mm (the default) or 0.0044:0.0005", (0.5 * 3.141592653589793 / 180, 1e-3),
           parse=tolerances,
           metavar="ANGLE:LENGTH", objectives=(TE,)),
    Option("flutter", "the report's flutter line (realistic tyres and mounts; --no-report leaves it out)", True,
           flag="", objectives=(TE,)),
    Option("pareto_points", "points of the Pareto front turning effort vs push position (default 12; with "
                            "--no-report 0: the optimum alone, no front, unless given)", 12, parse=int,
           objectives=(TE,)),
    Option("pareto_over", "the front's other objective: the push position b_P (default) or a free design "
                          "variable, e.g. L_ey", "b_P", metavar="NAME", objectives=(TE,)),
    # --- the straight-line problems' ---------------------------------------------------------------------
    Option("curvatures", "curvatures 1/r_turn in 1/m: a list K1,K2,... or START:STOP:N (default 0); write a "
                         "negative start with '=', e.g. --curvatures=-0.5:0.5:5", (0.0,), parse=numbers,
           objectives=(FM, SB)),
    Option("scenarios", "scenarios (Scenario objects or (surface, kappa, weight) tuples) instead of the "
                        "product of surfaces and curvatures", flag="", objectives=(FM, SB)),
    Option("push", "one push location for all scenarios (default) or one per scenario", "shared",
           choices=("shared", "per_scenario"), objectives=(FM, SB)),
    Option("regularisation", "weight of sum(angle^2) in the objective (N^2 m^2/rad^2, default 1e-4 for "
                             "free_moment)", 0.0, parse=float, objectives=(FM, SB)),
    # --- options that add blocks (in this order) ---------------------------------------------------------
    Option("zero_straight", "require M_P = 0 in every straight-line scenario (else least squares only)", False,
           kind="flag", objectives=(FM,), block=_BLOCKS + "free_moment"),
    Option("castor_stability", "require every castor's steady state stable in every scenario (its eigenvalue "
                               "d delta_dot/d delta <= 0; the result reports unstable scenarios either way)", False,
           kind="flag", block=_BLOCKS + "stability"),
    Option("stable_from", "hands-off stable at every speed from V (m/s) to the top of --speeds on every floor, "
                          "with realistic castor masses (a constraint of the NLP; default v_wc, the chair's "
                          "speed; off: no constraint)", "off", parse=speed_or_off, metavar="V|v_wc|off",
           objectives=(TE,), block=_BLOCKS + "hands_off"),
    Option("cross_slopes", "the worst straight-line free moment over a cross-slope band LO:HI (rad, e.g. "
                           "-0.02:0.02, a pavement's 2 %) becomes part of the objective, relative to the reference "
                           "chair's", parse=pair, metavar="LO:HI", objectives=(TE,), block=_BLOCKS + "cross_slopes"),
    Option("turning_cap", "turning effort at most X times the reference chair's on every floor", parse=float,
           metavar="X", objectives=(TE,), block=_BLOCKS + "turning_effort"),
    Option("max_F_t", "limit |F_t| of every castor in every scenario (N)", parse=float, flag="--max-F-t",
           metavar="N", block=_BLOCKS + "max_F_t"),
    Option("max_F_P", "limit F_P in every scenario (N)", parse=float, flag="--max-F-P", metavar="N",
           block=_BLOCKS + "max_F_P"),
    Option("preferred_sector", "the static preferred swivel angle of every modified castor must lie in [LO, HI] "
                               "rad, e.g. -1.5708:1.5708 (not pointing backwards)", parse=pair, metavar="LO:HI",
           block=_BLOCKS + "sector", applies=_shares_only("the preferred static orientation")),
    Option("sector_method", "slope: V falls into the sector at both edges (default); sampled: a stationary "
                            "point in the sector that is the minimum over a sampled swivel turn", "slope",
           choices=("slope", "sampled")),
    Option("max_dz_D", "limit the height change of D of every modified castor over a swivel turn (m)", parse=float,
           flag="--max-dz-D", metavar="M", block=_BLOCKS + "dz_D"),
    Option("max_barrier", "limit the start-up barrier (potential-energy rise over a swivel turn) of every "
                          "modified castor, J", parse=float, metavar="J", block=_BLOCKS + "barrier",
           applies=_shares_only("the start-up barrier")),
    Option("wheel_clearance", "the wheel's top of every modified castor stays at least M below its connection D "
                              "over a whole swivel turn (default 0.01 m for the main job, none else; negative: "
                              "it may rise that far above D)", parse=float, metavar="M",
           block=_BLOCKS + "clearance"),
])


def objective_help() -> str:
    return "; ".join(f"{name}{' (default)' if name == MAIN_JOB else ''}: {row.help}"
                     for name, row in REGISTRY.objectives.items())
