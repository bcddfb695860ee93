"""What a generated C package is made of: a `Target` (the name prefix, the exported Functions, the
layouts of the header and the API sections), for the thesis model (`thesis`, generated/) and for any chair
(`chair_target`, ``codegen --chair``).

Every Target is derived from a model's own objects: its Functions by name and its layouts
(``m.layouts`` of a chair model; castor_casadi.layout and parameters.P_LAYOUT for the thesis), with the
prefix as the only name: symbols ``<prefix>_<function>``, macros ``<PREFIX>_<VECTOR>_<ENTRY>``, files
``<prefix>_model.{c,h}``. The chair Targets are built in `codegen.chair_targets`. The templates of codegen/templates/
are written for the prefix ``castor``;
`prefixed` renames their identifiers for another prefix (the identity for the thesis).
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from typing import Callable

import casadi as ca

from . import layout

THESIS_PREFIX = "castor"
#: identifiers of the templates and the hand-written header text (castor_*, CASTOR_*, castor::, and the
#: library names libcastor_*, -lcastor_*), but not the package name castor_casadi
_IDENT = re.compile(r"(?:(?<![A-Za-z0-9_])|(?<=lib)|(?<=-l))(castor|CASTOR)(?=_|::)(?!_casadi\b)")


def prefixed(text: str, prefix: str) -> str:
    """text with every castor_/CASTOR_/castor:: identifier renamed to prefix (upper case for CASTOR_)."""
    if prefix == THESIS_PREFIX:
        return text
    return _IDENT.sub(lambda m: prefix if m.group(1) == "castor" else prefix.upper(), text)


@dataclass(frozen=True)
class Export:
    """One generated C function: the symbol's suffix (``<prefix>_<suffix>``), the Function and its doc."""
    suffix: str
    source: str          # which of the target's Function sources: "constraint", "free", "steady"
    name: str            # the Function's name there
    doc: str


@dataclass
class Target:
    """A generated package: prefix, exported Functions, header layouts, API sections and values."""
    prefix: str
    summary: list                         # the header's opening comment lines ("/* ...", " * ...")
    exports: tuple
    sources: dict                         # source name -> callable(name) -> ca.Function
    layout_lines: Callable[[], list]
    api_values: Callable[[], dict]        # placeholders of castor_api.{h,c}.in besides DIGEST, VERSION
    api_summary: str                      # the header's "Embedding API" paragraph (prefix castor)
    sections: frozenset = frozenset()     # template sections kept ("thesis", "steady", "free")
    example: str = "example.c"            # template names of the example and the timing program
    bench: str = "bench.c"
    notes: list = field(default_factory=list)

    @property
    def basename(self) -> str:
        return f"{self.prefix}_model"

    def symbol(self, e: Export) -> str:
        return f"{self.prefix}_{e.suffix}"

    def function(self, e: Export) -> ca.Function:
        return self.sources[e.source](e.name)


def projection_exports(modes) -> tuple:
    """The projection of <prefix>_project / _free_project (Simulator.project): the model's Functions."""
    return tuple(Export(f"{prefix}{name}", mode, name, f"{doc} ({what})")
                 for mode, prefix, what in modes
                 for name, doc in (("project_q_step", "one Gauss-Newton step on the holonomic constraint (A.157)"),
                                   ("project_qd", "least-norm velocity correction onto the constraints (A.160), "
                                                  "applied twice"),
                                   ("violation", "max(|C_normal|, |C_q,normal qd|, max |C_nonholonomic|)")))


EOM_EXPORTS = (
    Export("M_bar", "constraint", "M_bar", "generalized mass matrix M_bar (Eq. 48)"),
    Export("C_q", "constraint", "C_q", "constraint Jacobian C_q (A.118), uniform-motion mode"),
    Export("f", "constraint", "f", "generalized forces incl. convective terms f (Eq. 48)"),
    Export("Cqq_qd", "constraint", "Cqq_qd", "convective constraint term C_qq q_dot (A.121)"),
    Export("eom_set", "constraint", "eom_set",
           "the full EoM set M_bar, C_q, f, C_qq q_dot in one call (common subexpressions shared)"),
    Export("C", "constraint", "C", "constraint residuals (holonomic; nonholonomic), Eqs. 39-44"),
)

# --- the thesis model: generated/castor_model.{c,h} ---------------------------------------------------------
THESIS_EXPORTS = (
    *EOM_EXPORTS,
    Export("reactions", "constraint", "reactions", "(F_t, F_P, M'_P), Eqs. 54-56"),
    Export("rhs", "constraint", "rhs", "Eq. 51: q_dd and lambda (uniform-motion mode)"),
    Export("free_rhs", "free", "rhs", "Eq. 51 with applied F_P, M_P: q_dd and lambda (4 multipliers)"),
    Export("free_reactions", "free", "reactions", "(F_t, F_P, M'_P) with F_P, M_P applied"),
    *projection_exports((("constraint", "", "uniform-motion mode"), ("free", "free_", "free-input mode"))),
    Export("steady_residual", "steady", "steady_residual", "the nine steady-state equations (R_NAMES)"),
    Export("steady_jacobian", "steady", "steady_jacobian", "d residual / d w (9x9, sparse)"),
    Export("steady_outputs", "steady", "steady_outputs", "steady-state outputs (OUT_NAMES) at a root w"),
    Export("steady_solve_behind", "steady", "steady_solve_behind",
           "steady root w, Newton from the wheel-behind-the-stem start"),
    Export("steady_solve_ahead", "steady", "steady_solve_ahead",
           "steady root w, Newton from the wheel-ahead-of-the-stem start"),
    Export("steady_point_behind", "steady", "steady_point_behind", "solve_behind + outputs"),
    Export("steady_point_ahead", "steady", "steady_point_ahead", "solve_ahead + outputs"),
)

THESIS_API = """\
 * Embedding API (end of this header): castor_model_id(), parameter vectors of the built-in designs
 * (CASTOR_P_DEFAULT_HARD, ...), parameters by name (castor_p_index, castor_p_set, castor_p_name,
 * castor_p_unit, castor_p_check) and the solvers that return a castor_status: castor_steady,
 * castor_project, castor_free_project. Example: example.c. Build: CMakeLists.txt (find_package
 * castor_model, target castor::model), pkg-config castor_model, or the Makefile.
 * Docs: docs/generated_c.md of castor_casadi.
"""


def tolerances(steady: bool) -> dict:
    """The solvers' tolerances, from the Python code they mirror."""
    import inspect
    from castor_casadi.simulation import Simulator
    project = inspect.signature(Simulator.project).parameters
    out = {"PROJECT_TOL": repr(project["tol"].default), "PROJECT_MAX_ITER": int(project["max_iter"].default)}
    if steady:
        from castor_casadi.steady.thesis import RESIDUAL_TOL
        out["STEADY_TOL"] = repr(RESIDUAL_TOL)
    return out


def dependent_checks(prefix: str, castors) -> str:
    """The ranges of castor_p_check that depend on another parameter: each castor's r_c < r_w."""
    P = prefix.upper()
    return "\n".join(f"  if (!(p[{P}_P_{layout.macro(c + 'r_c')}] < p[{P}_P_{layout.macro(c + 'r_w')}])) "
                     f"return {P}_P_{layout.macro(c + 'r_c')};" for c in castors)


def default_turn(p_layout, vector) -> dict:
    kappa = float(vector[p_layout.index("kappa")])
    return {"R_TURN": f"{1 / kappa:g}" if kappa else "inf", "KAPPA": f"{kappa:g}"}


def thesis() -> Target:
    """generated/: the thesis model (castor_casadi.model, legacy p = parameters.P_LAYOUT), prefix castor."""
    from castor_casadi.model import model
    from castor_casadi.parameters import P_LAYOUT, Parameters

    def api_values():
        from castor_casadi import __version__
        return {"CASADI_VERSION": ca.__version__, "VERSION": __version__,
                "INITIALISERS": "\n".join(layout.initialisers()),
                **default_turn(P_LAYOUT, Parameters().to_vector()), **tolerances(steady=True),
                "P_TABLE": layout.p_table(), "DEPENDENT_CHECKS": dependent_checks(THESIS_PREFIX, [""])}

    def steady(name):
        from castor_casadi.steady.thesis import steady_functions
        return steady_functions()[name]

    return Target(
        prefix=THESIS_PREFIX,
        summary=["/* castor_model: a wheelchair with one non-upright castor wheel (Eqs. 48, 51, 54-56 and the exact",
                 " * steady state), generated from the castor_casadi CasADi model. Every function takes the parameter",
                 " * vector p (layout CASTOR_P_* below, as castor_casadi.parameters.P_NAMES and docs/conventions.md)."],
        exports=THESIS_EXPORTS,
        sources={"constraint": lambda n: model("constraint")[n], "free": lambda n: model("free")[n],
                 "steady": steady},
        layout_lines=layout.layouts, api_values=api_values, api_summary=THESIS_API,
        sections=frozenset({"thesis", "steady", "free"}))


def renamed(f: ca.Function, name: str) -> ca.Function:
    """The same SX algorithm under another name (the C symbol), with the same input/output names."""
    ins = f.sx_in()
    return ca.Function(name, ins, f.call(ins), f.name_in(), f.name_out(), {"cse": True})
