"""The C of an FMU: the generated model functions castor_fmu_model.c/.h (by
`castor_casadi.compiled.backend.c_source`, the generator and options of generated/ and of ``codegen --chair``), the
value-reference layout castor_fmu_layout.h and the FMI wrapper castor_fmi2.c (one fixed file of this
package for every FMU: everything model-specific comes from the two generated headers); `sources`.

The model functions have the same names and signatures for every chair, their sizes those of the
chair's layouts:
    castor_fmu_rhs(q, qd, p) -> (q_dd, lambda)          Eq. 51 in the free-input mode
    castor_fmu_outputs(q, qd, p) -> y                    the force outputs (FmuSpec.outputs)
    castor_fmu_project_q_step(q, p) -> (q_next, C_h)     A.157 on the holonomic rows (CASTOR_FMU_NH of them)
    castor_fmu_project_qd(q, qd, p) -> qd                A.160
    castor_fmu_initial_guess(p) -> (q0, qd0)             the simulation's initial values before projection
"""
from __future__ import annotations

import hashlib
from importlib import resources

import casadi as ca

from ..compiled.backend import c_source
from ..parameters import range_text
from .spec import SHARE_TOL, STEP, FmuSpec
from .variables import Variable, bounds, c_number

WRAPPER = "castor_fmi2.c"
MODEL_BASENAME = "castor_fmu_model"
LAYOUT_HEADER = "castor_fmu_layout.h"


def _renamed(f: ca.Function, name: str) -> ca.Function:
    """f's SX algorithm under the C symbol ``name`` with dense outputs (the wrapper copies them whole)."""
    ins = f.sx_in()
    return ca.Function(name, ins, [ca.densify(o) for o in f.call(ins)], f.name_in(), f.name_out(),
                       {"cse": True})


def model_functions(s: FmuSpec) -> list[ca.Function]:
    """The C functions of the FMU (module docstring)."""
    m = s.model
    outputs = ca.Function("outputs", [m.q, m.qd, m.p], [s.output_expr], ["q", "qd", "p"], ["y"])
    return [_renamed(m["rhs"], "castor_fmu_rhs"), _renamed(outputs, "castor_fmu_outputs"),
            _renamed(m["project_q_step"], "castor_fmu_project_q_step"),
            _renamed(m["project_qd"], "castor_fmu_project_qd"),
            _renamed(m["initial_guess"], "castor_fmu_initial_guess")]


def _strings(items) -> str:
    return "{" + ", ".join(f'"{x}"' for x in items) + "}"


def _ints(items) -> str:
    return "{" + ", ".join(str(x) for x in items) + "}"


def _layout_header(s: FmuSpec, vars_: list[Variable]) -> str:
    vr = {v.name: v.vr for v in vars_}
    m = s.model
    checked = [*s.inputs, *s.parameters]
    ranges = [s.ranges[q.name] for q in checked] + [STEP.range]
    check_vr = [vr[q.name] for q in checked] + [vr[STEP.name]]
    lines = [
        f"/* castor_fmu_layout.h: value references of the {s.identifier} FMU (castor_casadi.fmu). */",
        "#ifndef CASTOR_FMU_LAYOUT_H",
        "#define CASTOR_FMU_LAYOUT_H",
        f'#define CASTOR_FMU_MODEL_IDENTIFIER "{s.identifier}"',
        f"#define CASTOR_FMU_N_REAL {len(vars_)}",
        f"#define CASTOR_FMU_NQ {m.q.numel()}",
        f"#define CASTOR_FMU_NX {len(s.states)}",
        f"#define CASTOR_FMU_NLAMBDA {m.n_c}",
        f"#define CASTOR_FMU_NH {m.system.n_h}",
        f"#define CASTOR_FMU_VR_X {vr[s.states[0].name]}",
        f"#define CASTOR_FMU_VR_DER {vr['der(' + s.states[0].name + ')']}",
        f"#define CASTOR_FMU_VR_U {vr[s.inputs[0].name]}",
        f"#define CASTOR_FMU_NU {len(s.inputs)}",
        f"#define CASTOR_FMU_VR_Y {vr[s.outputs[0].name]}",
        f"#define CASTOR_FMU_NY {len(s.outputs)}",
        f"#define CASTOR_FMU_VR_PAR {vr[s.parameters[0].name]}",
        f"#define CASTOR_FMU_VR_STEP {vr[STEP.name]}",
        f"#define CASTOR_FMU_NP {len(s.p_names)}",
        "/* value reference of each entry of the model's parameter vector p (the model's p layout) */",
        f"#define CASTOR_FMU_P_VR {_ints(vr[n] for n in s.p_names)}",
        "/* checked at initialisation: the inputs, parameters and integrator_step (value references), each",
        " * finite and in its allowed range (the parameters' metadata): lo, hi, flags (1 lo bounded, 2 lo",
        " * open, 4 hi bounded, 8 hi open), and the range's text for messages */",
        f"#define CASTOR_FMU_N_CHECK {len(check_vr)}",
        f"#define CASTOR_FMU_CHECK_VR {_ints(check_vr)}",
        "#define CASTOR_FMU_CHECK_BOUNDS {" + ", ".join(bounds(r) for r in ranges) + "}",
        f"#define CASTOR_FMU_CHECK_RANGE {_strings(range_text(r) for r in ranges)}",
        "/* the ranges that depend on another parameter: each castor's tyre crown radius, 0 <= r_c < r_w",
        " * (value references of r_c, r_w), and the load shares that sum to 1 (shares mode) */",
        f"#define CASTOR_FMU_N_CROWN {len(s.crown)}",
        "#define CASTOR_FMU_CROWN {" + ", ".join(f"{{{vr[a]}, {vr[b]}}}" for a, b in s.crown) + "}",
        f"#define CASTOR_FMU_N_SHARE {len(s.shares)}",
        *([f"#define CASTOR_FMU_SHARE_VR {_ints(vr[n] for n in s.shares)}"] if s.shares else []),
        f"#define CASTOR_FMU_SHARE_TOL {c_number(SHARE_TOL)}",
        "/* Co-Simulation: the smallest allowed integrator_step (s) and the most RK4 substeps per step */",
        f"#define CASTOR_FMU_STEP_MIN {c_number(STEP.lo)}",
        f"#define CASTOR_FMU_MAX_SUBSTEPS {c_number(STEP.max_substeps)}",
        "/* start values by value reference (0 for the calculated variables) */",
        "#define CASTOR_FMU_START {" + ", ".join(c_number(v.start or 0.0) for v in vars_) + "}",
        "/* names by value reference, for messages */",
        f"#define CASTOR_FMU_NAMES {_strings(v.name for v in vars_)}",
        "#endif",
        "",
    ]
    return "\n".join(lines)


def _wrapper_source() -> str:
    return resources.files(__package__).joinpath(WRAPPER).read_text()


def sources(s: FmuSpec, vars_: list[Variable]) -> tuple[str, dict[str, str]]:
    """(GUID, {file name: text} of sources/). The GUID is the sha256 of the sources (generated model C
    and header, wrapper, layout with the start values): it changes with the model, the wrapper, the
    parameters' start values and the CasADi version that generated the C."""
    model_c, model_h = c_source(model_functions(s), MODEL_BASENAME, header=True)
    files = {f"{MODEL_BASENAME}.c": model_c, f"{MODEL_BASENAME}.h": model_h, WRAPPER: _wrapper_source(),
             LAYOUT_HEADER: _layout_header(s, vars_)}
    guid = "sha256:" + hashlib.sha256("\0".join(files[n] for n in sorted(files)).encode()).hexdigest()
    files[LAYOUT_HEADER] = files[LAYOUT_HEADER].replace("#endif", f'#define CASTOR_FMU_GUID "{guid}"\n#endif')
    return guid, files
