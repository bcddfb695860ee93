"""Write generated/castor_model.c and generated/castor_model.h from the package's CasADi Functions.

The generator consumes the Functions exactly as `castor_casadi.model` and `castor_casadi.steady_state`
build them; each is only renamed with the ``castor_`` prefix (the C symbol is the Function's name, and the
internal helpers are prefixed ``castor_model_`` by CasADi after the file name). The C is produced by
`castor_casadi.backend.c_source`, the same generator and options as the package's compiled backend.

Both files start with an identity line (generator, CasADi version, sha256 of the C body). Nothing in
them depends on time, paths or the machine, so regeneration is byte-for-byte identical.
"""
from __future__ import annotations

import hashlib
import os
import re
import tempfile
import textwrap
from dataclasses import dataclass
from pathlib import Path

import casadi as ca

GENERATOR = "codegen/generate.py"
BASENAME = "castor_model"


@dataclass(frozen=True)
class Entry:
    """One generated C function: its symbol, where it comes from and what it computes."""
    symbol: str
    source: str          # "constraint", "free" (model Functions) or "steady" (steady_functions())
    name: str            # the Function's name in the package
    doc: str


ENTRIES = (
    Entry("castor_M_bar", "constraint", "M_bar", "generalized mass matrix M_bar (Eq. 48)"),
    Entry("castor_C_q", "constraint", "C_q", "constraint Jacobian C_q (A.118), uniform-motion mode"),
    Entry("castor_f", "constraint", "f", "generalized forces incl. convective terms f (Eq. 48)"),
    Entry("castor_Cqq_qd", "constraint", "Cqq_qd", "convective constraint term C_qq q_dot (A.121)"),
    Entry("castor_C", "constraint", "C", "constraint residuals (holonomic; nonholonomic), Eqs. 39-44"),
    Entry("castor_reactions", "constraint", "reactions", "(F_t, F_P, M'_P), Eqs. 54-56"),
    Entry("castor_rhs", "constraint", "rhs", "Eq. 51: q_dd and lambda (uniform-motion mode)"),
    Entry("castor_free_rhs", "free", "rhs", "Eq. 51 with applied F_P, M_P: q_dd and lambda (4 multipliers)"),
    Entry("castor_free_reactions", "free", "reactions", "(F_t, F_P, M'_P) with F_P, M_P applied"),
    Entry("castor_steady_residual", "steady", "steady_residual", "the nine steady-state equations (R_NAMES)"),
    Entry("castor_steady_jacobian", "steady", "steady_jacobian", "d residual / d w (9x9, sparse)"),
    Entry("castor_steady_outputs", "steady", "steady_outputs", "steady-state outputs (OUT_NAMES) at a root w"),
    Entry("castor_steady_solve_behind", "steady", "steady_solve_behind",
          "steady root w, Newton from the wheel-behind-the-stem start"),
    Entry("castor_steady_solve_ahead", "steady", "steady_solve_ahead",
          "steady root w, Newton from the wheel-ahead-of-the-stem start"),
    Entry("castor_steady_point_behind", "steady", "steady_point_behind", "solve_behind + outputs"),
    Entry("castor_steady_point_ahead", "steady", "steady_point_ahead", "solve_ahead + outputs"),
)


def source_function(entry: Entry) -> ca.Function:
    from castor_casadi.model import model
    from castor_casadi.steady_state import steady_functions
    if entry.source == "steady":
        return steady_functions()[entry.name]
    return model(entry.source)[entry.name]


def renamed(f: ca.Function, name: str) -> ca.Function:
    """The same SX algorithm under another name (the C symbol), with the same input/output names."""
    ins = f.sx_in()
    return ca.Function(name, ins, f.call(ins), f.name_in(), f.name_out(), {"cse": True})


def functions() -> list[ca.Function]:
    return [renamed(source_function(e), e.symbol) for e in ENTRIES]


# --- header text ----------------------------------------------------------------------------------
def _macro(name: str) -> str:
    return re.sub(r"[^A-Z0-9]+", "_", name.upper()).strip("_")


def _comment(text: str) -> list[str]:
    lines = textwrap.wrap(text, 96)
    return [f"/* {lines[0]}"] + [f" * {line}" for line in lines[1:]] + [" */"] if len(lines) > 1 else \
        [f"/* {text} */"]


def _defines(group: str, names, doc: str) -> list[str]:
    lines = [*_comment(doc), f"#define CASTOR_N_{group} {len(names)}"]
    seen = set()
    for i, n in enumerate(names):
        macro = f"CASTOR_{group}_{_macro(n)}"
        if macro in seen:
            raise ValueError(f"two names of {group} map to the macro {macro}")
        seen.add(macro)
        lines.append(f"#define {macro} {i}  /* {n} */")
    return lines + [""]


def _layouts() -> list[str]:
    from castor_casadi.constraints import CONSTRAINT_NAMES
    from castor_casadi.kinematics import Q_NAMES
    from castor_casadi.parameters import P_NAMES, unit
    from castor_casadi.steady_state import OUT_NAMES, R_NAMES, W_NAMES
    out = _defines("P", P_NAMES, "Parameter vector p (castor_casadi.parameters.P_NAMES; Table II fields with "
                   "r_turn replaced by kappa = 1/r_turn). Units: " +
                   ", ".join(f"{n} [{unit(n)}]" for n in P_NAMES))
    out += _defines("Q", Q_NAMES, "Generalized coordinates q (Eq. 2); q_dot and q_dd use the same layout. "
                    "Units: x_B, y_B, z_D [m]; zeta_z, theta, delta [rad]")
    out += _defines("LAMBDA", CONSTRAINT_NAMES["constraint"],
                    "Multipliers lambda (Eq. 48) of the uniform-motion mode (castor_rhs); the free-input "
                    "mode (castor_free_rhs) has the first CASTOR_FREE_N_LAMBDA of them. Constraint force "
                    "on the system -C_q^T lambda: F_t = -lambda_tangent, F_n = -lambda_normal, "
                    "F_P = -lambda_fixed_velocity, M'_P = -lambda_fixed_rotation (Eqs. 54-56)")
    out += [f"#define CASTOR_FREE_N_LAMBDA {len(CONSTRAINT_NAMES['free'])}", ""]
    out += _defines("REACTION", ("F_t", "F_P", "M_prime_P"),
                    "Output of castor_reactions / castor_free_reactions: F_t [N], F_P [N], M'_P [N m]")
    out += _defines("W", W_NAMES, "Steady-state unknowns w (castor_casadi.steady_state.W_NAMES): delta [rad], "
                    "z_D [m], theta_dot [rad/s], lambda [SI] of the uniform-motion mode")
    out += _defines("R", R_NAMES, "Steady-state residuals (steady_state.R_NAMES; Eq. 48 rows divided by "
                    "m_wc g)")
    out += _defines("OUT", OUT_NAMES, "Steady-state outputs (steady_state.OUT_NAMES; units and signs in "
                    "docs/conventions.md). OUT_RESIDUAL is the max-norm of the scaled residual: check it, the "
                    "Newton solve itself reports no failure")
    return out


def _signature(f: ca.Function) -> str:
    def io(names, sp):
        parts = []
        for n, s in zip(names, sp):
            dense = s.nnz() == s.numel()
            shape = f"{s.size1()}" if s.size2() == 1 else f"{s.size1()}x{s.size2()}"
            parts.append(f"{n}[{shape}{'' if dense else f', {s.nnz()} nz'}]")
        return ", ".join(parts)
    return (f"({io(f.name_in(), [f.sparsity_in(i) for i in range(f.n_in())])}) -> "
            f"({io(f.name_out(), [f.sparsity_out(i) for i in range(f.n_out())])})")


def _work_sizes(casadi_header: str) -> dict:
    """{symbol: {"ARG": n, "RES": n, "IW": n, "W": n}} from the generated <symbol>_SZ_* macros (the C
    keeps SX intermediates in local variables, so its sz_w is not the virtual machine's)."""
    sizes: dict = {}
    for sym, kind, n in re.findall(r"^#define (\w+)_SZ_(ARG|RES|IW|W) (\d+)$", casadi_header, re.M):
        sizes.setdefault(sym, {})[kind] = int(n)
    return sizes


def _function_table(funs, sizes) -> list[str]:
    lines = []
    for e, f in zip(ENTRIES, funs):
        sz = sizes[e.symbol]
        lines.append(f" *   {e.symbol}: {_signature(f)}")
        lines.append(f" *       {e.doc}; sz_arg {sz['ARG']}, sz_res {sz['RES']}, sz_iw {sz['IW']}, "
                     f"sz_w {sz['W']}")
    return lines


CONVENTION = """\
 * Calling convention (CasADi's, every function <name> above):
 *   int <name>(const casadi_real** arg, casadi_real** res, casadi_int* iw, casadi_real* w, int mem);
 *   arg[i] points to input i (dense inputs: all elements, in order), res[j] to a buffer for the
 *   NONZEROS of output j, or is 0 to skip that output; a null arg[i] means all zeros.
 *   The arg and res ARRAYS must have sz_arg and sz_res entries (the function uses the entries beyond
 *   n_in / n_out as scratch), iw and w must have sz_iw and sz_w elements: query them with
 *   <name>_work(&sz_arg, &sz_res, &sz_iw, &sz_w), or use the compile-time <name>_SZ_ARG, _SZ_RES,
 *   _SZ_IW, _SZ_W below (CASTOR_SZ_*_MAX cover every function). Pass mem = 0. Returns 0 on success.
 *   Outputs are column-compressed: <name>_sparsity_out(j) returns {nrow, ncol, colind[0..ncol],
 *   row[0..nnz-1]} (colind[0] = 0): the nonzeros of column c are res[j][colind[c] .. colind[c+1]-1],
 *   in rows row[colind[c] ..]. A dense output has the short form {nrow, ncol, 1} and is column-major.
 *   <name>_n_in(), _n_out(), _name_in(i), _name_out(i), _sparsity_in(i) describe the signature.
 *
 * Properties: plain C99 (needs only <math.h>); casadi_real is double (do not redefine it),
 * casadi_int is long long int; no dynamic memory, no mutable file-scope state (the only static
 * data are const tables): every function is reentrant and thread-safe when each thread passes its own
 * iw and w (and its own arg/res arrays). <name>_checkout/_release/_incref/_decref are no-ops.
 * Example: generated/example.c; build: make -C generated; docs: docs/generated_c.md.
"""


def _identity(digest: str) -> str:
    return f"/* {GENERATOR}: CasADi {ca.__version__}, model sha256 {digest} */\n"


def render() -> tuple[str, str]:
    """The texts of castor_model.c and castor_model.h."""
    from castor_casadi.backend import c_source
    funs = functions()
    body, casadi_header = c_source(funs, BASENAME, header=True)
    digest = hashlib.sha256(body.encode()).hexdigest()
    c_text = _identity(digest) + body
    if not c_text.endswith("\n"):
        c_text += "\n"
    work = _work_sizes(casadi_header)
    if set(work) != {e.symbol for e in ENTRIES}:
        raise RuntimeError("the generated header does not give the work sizes of every function")
    sizes = [f"#define CASTOR_SZ_{kind}_MAX {max(w[kind] for w in work.values())}"
             for kind in ("ARG", "RES", "IW", "W")]
    head = [
        _identity(digest).rstrip("\n"),
        "#ifndef CASTOR_MODEL_H",
        "#define CASTOR_MODEL_H",
        "",
        "/* castor_model: a wheelchair with one non-upright castor wheel (Eqs. 48, 51, 54-56 and the exact",
        " * steady state), generated from the castor_casadi CasADi model. Every function takes the parameter",
        " * vector p (layout CASTOR_P_* below, as castor_casadi.parameters.P_NAMES and docs/conventions.md).",
        " *",
        " * Functions (inputs) -> (outputs); [n] a dense column, [n x m, k nz] a sparse matrix:",
        *_function_table(funs, work),
        " *",
        CONVENTION.rstrip("\n"),
        " */",
        "",
        f'#define CASTOR_MODEL_SHA256 "{digest}"',
        f'#define CASTOR_CASADI_VERSION "{ca.__version__}"',
        "",
        *_layouts(),
        "/* Largest work sizes over all functions */",
        *sizes,
        "",
        casadi_header.rstrip("\n"),
        "",
        "#endif /* CASTOR_MODEL_H */",
        "",
    ]
    return c_text, "\n".join(head)


def generate(out_dir="generated") -> list[Path]:
    """Write castor_model.c and castor_model.h into out_dir (created if needed); returns the paths."""
    out = Path(out_dir)
    c_text, h_text = render()
    paths = [out / f"{BASENAME}.c", out / f"{BASENAME}.h"]
    for path, text in zip(paths, (c_text, h_text)):
        if not (path.exists() and path.read_text() == text):
            _write(path, text)
    return paths


def _write(path: Path, text: str) -> None:
    """Whole file or nothing (temporary file in the same folder, then rename), mode 0644."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "w", newline="\n") as fh:
            fh.write(text)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
