"""The `Target` of a chair (``codegen --chair NAME|FILE.toml``): `chair_target`.

Everything comes from the chair's models (`castor_casadi.model.chair_model`, both caregiver modes, the
Model interface: ``m.layouts`` q, q_dot, lambda, p, reactions and the Functions by name), the chair's
component metadata (the p table's ranges, `chair_ranges`) and the steady state of
`castor_casadi.steady` (its residual, outputs and Newton point; `steady_layouts`). The prefix is
the chair's name (`c_prefix`).
"""
from __future__ import annotations

import dataclasses
import re
import textwrap

import casadi as ca

from . import layout
from .targets import (EOM_EXPORTS, THESIS_PREFIX, Export, Target, default_turn, dependent_checks,
                      projection_exports, tolerances)

CHAIR_EXPORTS = (
    *EOM_EXPORTS,
    Export("reactions", "constraint", "reactions", "(F_t of each castor, F_P, M'_P), Eqs. 54-56"),
    Export("rhs", "constraint", "rhs", "Eq. 51: q_dd and lambda (uniform-motion mode)"),
    Export("free_rhs", "free", "rhs", "Eq. 51 with applied F_P, M_P: q_dd and lambda (free-input mode)"),
    Export("free_reactions", "free", "reactions", "(F_t of each castor, F_P, M'_P) with F_P, M_P applied"),
    Export("initial_guess", "constraint", "initial_guess",
           "the simulation's initial state before projection (chair at rest pose, rolling at v_wc)"),
    *projection_exports((("constraint", "", "uniform-motion mode"), ("free", "free_", "free-input mode"))),
)

#: the chair steady state (castor_casadi.steady, both load modes)
STEADY_EXPORTS = (
    Export("steady_residual", "steady", "residual", "the steady-state equations (layout R) at w"),
    Export("steady_outputs", "steady", "outputs", "steady-state outputs (layout OUT) at a root w"),
    Export("steady_point", "steady", "point", "steady-state outputs by Newton from each castor's start on "
                                             "the given branches (raw, no status: use <prefix>_steady)"),
)

CHAIR_API = """\
 * Embedding API (end of this header): castor_model_id(), the chair's parameter vectors on both floors
 * (CASTOR_P_DEFAULT_HARD, CASTOR_P_DEFAULT_CARPET), parameters by name (castor_p_index, castor_p_set,
 * castor_p_name, castor_p_unit, castor_p_check) and the projections that return a castor_status:
 * castor_project, castor_free_project@STEADY@. Example: example.c. Build: CMakeLists.txt
 * (find_package castor_model, target castor::model), pkg-config castor_model, or the Makefile.
 * Docs: docs/generated_c.md of castor_casadi.
"""

#: prefixes a chair may not take: the thesis C's and CasADi's own
RESERVED_PREFIXES = (THESIS_PREFIX, "casadi")


class CodegenError(ValueError):
    """A chair that cannot be written as C (its name is no usable C prefix)."""


def c_prefix(name: str, source: str = "chair") -> str:
    """The C prefix of a chair name: lower case, runs of other characters than [a-z0-9_] as one "_"."""
    prefix = re.sub(r"[^a-z0-9_]+", "_", name.lower()).strip("_")
    if not re.fullmatch(r"[a-z][a-z0-9_]*", prefix) or prefix in RESERVED_PREFIXES or len(prefix) > 40:
        raise CodegenError(f"{source}: name = {name!r} gives the C prefix {prefix!r}; allowed: a name that starts "
                           f"with a letter, at most 40 characters of letters, digits and '_', not "
                           f"{' or '.join(RESERVED_PREFIXES)}")
    return prefix


def chair_ranges(structure) -> dict:
    """{p entry: its allowed range (lo, hi, lo_open, hi_open)} of a chair structure, from the metadata of
    the component field each entry comes from (the chair's p layout: Parameters fields at chair level,
    Castor / FixedWheel fields and the support's per component; kappa has r_turn's range)."""
    from castor_casadi.chair import Body, Castor, Environment, FixedWheel
    from castor_casadi.chair.chair import FLOOR_ENTRIES
    from castor_casadi.chair.components import SUPPORTS, field_meta
    from castor_casadi.parameters import metadata
    keys = ("lo", "hi", "lo_open", "hi_open")
    support = {cls.kind: cls for cls in SUPPORTS}
    body = {f.name for f in dataclasses.fields(Body)}
    out = {}
    for e in structure.p_layout():
        name, _, attr = e.name.rpartition(".")
        if attr in FLOOR_ENTRIES and not name:      # an inclined floor's grade, cross_slope (not Parameters')
            m = field_meta(Environment, attr)
        elif not name:          # the body's fields, else the Parameters field (floor, use)
            m = field_meta(Body, attr) if attr in body else metadata("r_turn" if attr == "kappa" else attr)
        else:
            cls = support[structure.support_kind(name)]
            if attr in cls.ENTRIES:
                m = field_meta(cls, cls.ENTRIES[attr])
            else:
                m = field_meta(Castor if name in structure.castors else FixedWheel, attr)
        out[e.name] = {k: m[k] for k in keys}
    return out


def steady_layouts(m, eq) -> dict:
    """The layouts of the chair steady state of model m (`castor_casadi.steady` Equations eq), in
    the order of eq.w and eq.residual: the unknowns (per castor delta, z_D, theta_dot; the free positions
    eq.free, springs mode; the multipliers), the residual rows (per castor its contact and rolling rows;
    the other holonomic rows, the fixed wheels' contacts in springs mode; Eq. 48 row by row divided by
    m_wc g), the outputs and the castors."""
    from castor_casadi.steady.equations import CASTOR_ROWS, CASTOR_UNKNOWNS
    from castor_casadi.layout import Entry, Layout
    Lq, Lqd, Ll = m.layouts["q"], m.layouts["q_dot"], m.layouts["lambda"]
    of = {"delta": Lq, "z_D": Lq, "theta_dot": Lqd}
    w = [of[k].entries[Lq.index(m.name(k.removesuffix("_dot"), c))] for c in eq.castors for k in CASTOR_UNKNOWNS]
    w += [Lq[name] for name in eq.free]
    w += [Entry("lambda_" + e.name, e.unit, e.symbol, e.equation, e.doc) for e in Ll]
    unit = {"normal": "m", "longitudinal": "m/s", "tangent": "m/s"}
    own = [m.name(k, c) for c in eq.castors for k in CASTOR_ROWS]
    rows = [Entry(n, unit[n.split("_")[0]], "", Ll[n].equation, f"{n} row") for n in own]
    rows += [Entry(Ll.names[i], "m", "", Ll.entries[i].equation, f"{Ll.names[i]} row (holonomic)")
             for i in eq.holonomic if Ll.names[i] not in own]
    rows += [Entry("eom_" + e.name, "-" if e.unit == "m" else "m", "", "Eq. 48",
                   f"Eq. 48 row {e.name} divided by m_wc g") for e in Lq]
    out = {"castors": Layout("castors", [Entry(c, "-", "", "", f"castor {c}") for c in eq.castors], "the castors"),
           "w": Layout("w", w, "chair steady unknowns"), "residual": Layout("residual", rows, "chair steady residuals"),
           "out": eq.out_layout}
    if (len(out["w"]), len(out["residual"])) != (eq.w.numel(), eq.residual.numel()):
        raise RuntimeError("the chair steady state's unknowns or residual rows do not follow steady_layouts")
    return out


def model_target(prefix: str, summary: str, models: dict, castors, vectors, ranges: dict, steady=None) -> Target:
    """The Target of a model with the Model interface of CHAIRS.md (``m.layouts`` q, q_dot, lambda, p and
    Functions by name): ``models`` {"constraint": m, "free": m}; ``castors`` the castor names (the p
    entries ``NAME.r_c``, ``NAME.r_w`` checked against each other); ``vectors`` the initialisers
    (suffix, description, values in m.layouts["p"]); ``ranges`` {p entry: lo, hi, lo_open, hi_open};
    ``steady``: the chair steady state's Equations of m (castor_casadi.steady), or None."""
    from castor_casadi.model import max_abs
    m, mf = models["constraint"], models["free"]
    lay, P = m.layouts, prefix.upper()
    if mf.layouts["lambda"].names != lay["lambda"].names[:len(mf.layouts["lambda"])]:
        raise RuntimeError("the free-input mode's multipliers must be the first ones of the uniform-motion mode")

    def source(model):
        def get(name):
            f = model[name]
            if name == "project_q_step" and f.sparsity_out(1).numel() != 1:
                # the C projection iterates on one number: max |C_h| over the holonomic rows (NaN kept)
                ins = f.sx_in()
                q_next, C_h = f.call(ins)
                f = ca.Function(name, ins, [q_next, max_abs(C_h)], f.name_in(), [f.name_out(0), "C_h"])
            return f
        return get

    def layout_lines():
        out = layout.defines(P, "P", lay["p"], "Parameter vector p of the chair (its p layout: the chair-level "
                             "entries, then each castor's NAME.*, then each fixed wheel's; r_turn entered as "
                             "kappa = 1/r_turn; '.' becomes '_' in the macros)")
        out += layout.defines(P, "Q", lay["q"], "Generalized coordinates q of the chair model; q_dot and q_dd use "
                              "the same layout, in units per second and per second squared")
        out += layout.defines(P, "LAMBDA", lay["lambda"], f"Multipliers lambda of the uniform-motion mode "
                              f"({prefix}_rhs); the free-input mode ({prefix}_free_rhs) has the first "
                              f"{P}_FREE_N_LAMBDA of them. Constraint force on the system -C_q^T lambda")
        out += [f"#define {P}_FREE_N_LAMBDA {len(mf.layouts['lambda'])}", ""]
        out += layout.defines(P, "REACTION", lay["reactions"], f"Output of {prefix}_reactions / "
                              f"{prefix}_free_reactions (the chair model's reactions layout)")
        if steady is not None:
            s = steady_layouts(m, steady)
            out += layout.defines(P, "CASTOR", s["castors"], f"The castors, in the order of branch[] of "
                                  f"{prefix}_steady")
            out += layout.defines(P, "W", s["w"], "Steady-state unknowns w (castor_casadi.steady): per "
                                  "castor delta, z_D, theta_dot, then the free positions (springs mode: heave, "
                                  "pitch, roll, the wheels' sliders), then the multipliers lambda")
            out += layout.defines(P, "R", s["residual"], "Steady-state residuals (castor_casadi.steady): "
                                  "per castor its contact and rolling rows, the other holonomic rows (springs "
                                  "mode: the fixed wheels' contacts), then Eq. 48 row by row divided by m_wc g")
            out += layout.defines(P, "OUT", s["out"], f"Steady-state outputs (castor_casadi.steady's "
                                  f"output layout; per castor NAME.*). OUT_RESIDUAL is the max-norm of the "
                                  f"scaled residual (NaN kept); {prefix}_steady_point reports no failure: use "
                                  f"{prefix}_steady, which returns a status")
        return out

    def api_values():
        from castor_casadi import __version__
        return {"CASADI_VERSION": ca.__version__, "VERSION": __version__,
                "INITIALISERS": "\n".join(layout.initialisers(P, [(s, d, lay["p"], v) for s, d, v in vectors])),
                **default_turn(lay["p"], vectors[0][2]), **tolerances(steady=False),
                "P_TABLE": layout.p_table([(e, ranges[e.name]) for e in lay["p"]]),
                "DEPENDENT_CHECKS": dependent_checks(prefix, [f"{c}." for c in castors]),
                **({"STEADY_TOL": tolerances(steady=True)["STEADY_TOL"]} if steady is not None else {})}

    sources = {"constraint": source(m), "free": source(mf)}
    exports = CHAIR_EXPORTS
    if steady is not None:
        exports += STEADY_EXPORTS
        fs = {name: ca.Function(f"steady_{name}", [steady.w, steady.p], [expr], ["w", "p"], [out], {"cse": True})
              for name, expr, out in (("residual", steady.residual, "residual"), ("outputs", steady.outputs, "out"))}
        point = steady.point()
        p, b = ca.SX.sym("p", point.size1_in(0)), ca.SX.sym("branch", point.size1_in(1))
        fs["point"] = ca.Function("steady_point", [p, b], [point(p, b)], ["p", "branch"], ["out"], {"cse": True})
        sources["steady"] = fs.__getitem__

    head = textwrap.wrap(f"{prefix}_model: {summary}", 97)
    return Target(prefix=prefix, summary=[f"/* {head[0]}"] + [f" * {x}" for x in head[1:]],
                  exports=exports, sources=sources, layout_lines=layout_lines, api_values=api_values,
                  api_summary=CHAIR_API.replace("@STEADY@", " and castor_steady" if steady is not None else
                                                ""),
                  sections=frozenset({"free", "chair_steady"} if steady is not None else {"free"}))


def chair_target(chair) -> Target:
    """The Target of a chair (a `castor_casadi.chair.Chair`, or a built-in name or chair file for
    `load_chair`): prefix its name (`c_prefix`), the chair models of both caregiver modes, the chair's
    parameter vector on both floors as initialisers."""
    from castor_casadi.chair import Chair, load_chair
    from castor_casadi.model import chair_model
    from castor_casadi.parameters import SURFACES
    chair = chair if isinstance(chair, Chair) else load_chair(chair)
    prefix = c_prefix(chair.name, f"chair {chair.name!r}")
    models = {mode: chair_model(chair.structure, caregiver=mode) for mode in ("constraint", "free")}
    p_layout = models["constraint"].layouts["p"]
    vectors = []
    for surface in SURFACES:
        on = chair.on(surface)
        vectors.append((f"DEFAULT_{surface.upper()}", f"chair {chair.name} on the {surface} floor (Table I)",
                        on.to_vector()))
        if on.p_layout().names != p_layout.names:
            raise RuntimeError(f"chair {chair.name}: its p vector does not follow the model's p layout")
    castors = [c.name for c in chair.castors]
    summary = (f"the chair {chair.name!r} with {len(castors)} castor{'s' if len(castors) > 1 else ''} "
               f"({', '.join(castors)}) and fixed wheels {', '.join(w.name for w in chair.wheels)}, load mode "
               f"{chair.load_mode} (Eqs. 48 and 51, assembled from the chair's components by "
               f"castor_casadi.chair_model), generated from the castor_casadi CasADi model. Every function "
               f"takes the parameter vector p (layout {prefix.upper()}_P_* below: the chair's p layout, "
               f"'.' in a name written '_' in its macro; docs/chairs.md and docs/conventions.md).")
    from castor_casadi.steady.kernels import equations
    # the steady-state kernel is the rigid castors' (castor_casadi.steady); a chair whose castors slip or give
    # (issue 20) gets the model functions only
    rigid = all(c.compliance.rigid for c in chair.castors)
    steady = equations(models["constraint"]) if rigid else None
    return model_target(prefix, summary, models, castors, vectors, chair_ranges(chair.structure), steady)
