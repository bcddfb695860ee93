"""Write generated/ (the model as embeddable C99 and its build files) from the package's CasADi Functions,
or the same kit for any chair (``generate(out, chair)``, ``codegen --chair``).

What is written is a `codegen.targets.Target`: the name prefix (``castor`` for the thesis model, the
chair's name for a chair), the exported Functions and the layouts of the model. The generator consumes
the Functions exactly as the model (`castor_casadi.model` and `castor_casadi.steady.thesis` for the
thesis, `castor_casadi.chair_model` for a chair) builds them; each is only renamed with the prefix (the C
symbol is the Function's name, and the internal helpers are prefixed ``<prefix>_model_`` by CasADi after
the file name). The C is produced by `castor_casadi.compiled.backend.c_source`, the same generator and options as
the package's compiled backend. The embedding API (identity, parameter tables, solvers that return a
status) is the hand-written C99 of codegen/templates/castor_api.{h,c}.in, filled with the layouts of
`codegen.layout`; the build files (CMakeLists.txt, the CMake package config, castor_model.pc, Makefile),
example.c and bench.c are copied from codegen/templates/. The templates are written for the prefix
castor; their optional parts are ``#@section NAME`` blocks (`sections`), kept per target.

<prefix>_model.c and <prefix>_model.h start with an identity line (generator, CasADi version, the text
hash <PREFIX>_MODEL_TEXT_SHA256). Nothing in the output depends on time, paths or the machine, so
regeneration is byte-for-byte identical.
"""
from __future__ import annotations

import hashlib
import re
from pathlib import Path

import casadi as ca

from castor_casadi.io import write_text as _write   # the package's one atomic writer

from . import chair_targets, targets
from .targets import Target, prefixed

GENERATOR = "codegen/generate.py"
BASENAME = "castor_model"
TEMPLATES = Path(__file__).with_name("templates")
#: Files copied from codegen/templates/ (build files and the example), after the C and header; the
#: names (and every castor_/CASTOR_ identifier in them) follow the target's prefix (`build_names`).
BUILD_FILES = ("CMakeLists.txt", "castor_modelConfig.cmake.in", "castor_model.pc.in", "Makefile", "example.c",
               "bench.c")
ZERO_DIGEST = "0" * 64
#: The thesis model's exports (codegen.targets.THESIS_EXPORTS), symbol by symbol.
ENTRIES = targets.THESIS_EXPORTS
renamed = targets.renamed


def functions(target: Target | None = None) -> list[ca.Function]:
    target = target or targets.thesis()
    return [renamed(target.function(e), target.symbol(e)) for e in target.exports]


# --- header text ----------------------------------------------------------------------------------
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
    for f, doc in funs:
        sz = sizes[f.name()]
        lines.append(f" *   {f.name()}: {_signature(f)}")
        lines.append(f" *       {doc}; sz_arg {sz['ARG']}, sz_res {sz['RES']}, sz_iw {sz['IW']}, "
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
 *
"""


def _identity(digest: str) -> str:
    return f"/* {GENERATOR}: CasADi {ca.__version__}, text sha256 {digest} */\n"


SECTION = re.compile(r"^#@section (!?)([\w|]+)\n(.*?)^#@end\n", re.M | re.S)


def sections(text: str, keep) -> str:
    """Template text with its optional parts resolved: a block ``#@section NAME`` (up to ``#@section
    ...`` or ``#@end``, each a line of its own) stays when NAME is in keep, ``#@section A|B`` when A or B
    is, ``#@section !A|B`` when neither is."""
    def resolve(m):
        parts = re.split(r"^#@section (!?)([\w|]+)\n", "#@section " + m.group(1) + m.group(2) + "\n" + m.group(3),
                         flags=re.M)
        out = []
        for neg, names, body in zip(parts[1::3], parts[2::3], parts[3::3]):
            if any(n in keep for n in names.split("|")) != bool(neg):
                out.append(body)
        return "".join(out)
    text = SECTION.sub(resolve, text)
    if "#@" in text:
        raise ValueError("unbalanced #@section / #@end in a template")
    return text


def fill(template: str, keep=(), prefix: str = targets.THESIS_PREFIX, **values) -> str:
    """The template text of codegen/templates/ with its sections resolved (`sections`), each @KEY@
    replaced (every key must occur) and its identifiers renamed for prefix (`targets.prefixed`)."""
    text = sections((TEMPLATES / template).read_text(), set(keep))
    for key, value in values.items():
        if f"@{key}@" not in text:
            raise KeyError(f"{template} has no placeholder @{key}@")
        text = text.replace(f"@{key}@", str(value))
    return prefixed(text, prefix)


def text_digest(c_text: str, h_text: str) -> str:
    """<PREFIX>_MODEL_TEXT_SHA256 of written texts: SHA-256 of <prefix>_model.c and <prefix>_model.h, each
    without its first (identity) line, with the hash itself written as 64 zeros."""
    c_body, h_body = c_text.split("\n", 1)[1], h_text.split("\n", 1)[1]
    digest = re.search(r'[A-Z0-9_]+_MODEL_TEXT_SHA256 "([0-9a-f]{64})"', h_body).group(1)
    return hashlib.sha256((c_body + h_body.replace(digest, ZERO_DIGEST)).encode()).hexdigest()


def render(target: Target | None = None) -> tuple[str, str]:
    """The texts of <prefix>_model.c and <prefix>_model.h (default: the thesis's castor_model)."""
    from castor_casadi.compiled.backend import c_source
    target = target or targets.thesis()
    funs = functions(target)
    body, casadi_header = c_source(funs, target.basename, header=True)
    work = _work_sizes(casadi_header)
    if set(work) != {f.name() for f in funs}:
        raise RuntimeError("the generated header does not give the work sizes of every function")
    P = target.prefix.upper()
    sizes = [f"#define {P}_SZ_{kind}_MAX {max(w[kind] for w in work.values())}"
             for kind in ("ARG", "RES", "IW", "W")]
    values = target.api_values()
    keep, name = target.sections, target.prefix
    api_h = fill("castor_api.h.in", keep, name, DIGEST=ZERO_DIGEST,
                 **{k: values[k] for k in ("CASADI_VERSION", "VERSION", "INITIALISERS", "R_TURN", "KAPPA",
                                           "STEADY_TOL", "PROJECT_TOL", "PROJECT_MAX_ITER") if k in values})
    api_c = fill("castor_api.c.in", keep, name, P_TABLE=values["P_TABLE"], DEPENDENT_CHECKS=values["DEPENDENT_CHECKS"])
    c_body = "\n".join([f'#include "{target.basename}.h"', "", body.rstrip("\n"), "", api_c.rstrip("\n"), ""])
    head = [
        f"#ifndef {P}_MODEL_H",
        f"#define {P}_MODEL_H",
        "",
        *target.summary,
        " *",
        " * Functions (inputs) -> (outputs); [n] a dense column, [n x m, k nz] a sparse matrix:",
        *_function_table(zip(funs, (e.doc.replace("<prefix>", name) for e in target.exports)), work),
        " *",
        prefixed(CONVENTION, name).rstrip("\n"),
        prefixed(target.api_summary, name).rstrip("\n"),
        " */",
        "",
        *target.layout_lines(),
        "/* Largest work sizes over all functions */",
        *sizes,
        "",
        casadi_header.rstrip("\n"),
        "",
        api_h.rstrip("\n"),
        "",
        f"#endif /* {P}_MODEL_H */",
        "",
    ]
    h_body = "\n".join(head)
    digest = hashlib.sha256((c_body + h_body).encode()).hexdigest()
    if h_body.count(ZERO_DIGEST) != 1 or ZERO_DIGEST in c_body:
        raise RuntimeError("the hash placeholder must occur exactly once, in the header")
    return _identity(digest) + c_body, _identity(digest) + h_body.replace(ZERO_DIGEST, digest)


def build_names(prefix: str = targets.THESIS_PREFIX) -> dict:
    """{template name: written name} of the build files and the example (castor_model* -> <prefix>_model*)."""
    return {name: prefixed(name, prefix) for name in BUILD_FILES}


def build_files(target: Target | None = None) -> dict:
    """{file name: text} of the build files and the example (codegen/templates/)."""
    from castor_casadi import __version__
    target = target or targets.thesis()
    source = {"example.c": target.example, "bench.c": target.bench}
    return {written: fill(source.get(name, name), target.sections, target.prefix,
                          **({"VERSION": __version__} if name == "CMakeLists.txt" else {}))
            for name, written in build_names(target.prefix).items()}


#: where a chair's C goes without an out_dir (generated/ holds the thesis model's C only)
CHAIR_OUT = "castor_out/{prefix}_model"


def generate(out_dir=None, chair=None) -> list[Path]:
    """Write <prefix>_model.c, <prefix>_model.h and the build files into out_dir (created if needed);
    returns the paths. Without chair: the thesis model (castor_model; default out_dir generated/);
    chair: a `castor_casadi.chair.Chair` (or a built-in name or chair file, `load_chair`) as <chair
    name>_model (default out_dir CHAIR_OUT). Files whose text is already right are left untouched."""
    target = targets.thesis() if chair is None else chair_targets.chair_target(chair)
    out = Path(out_dir if out_dir is not None else "generated" if chair is None else
               CHAIR_OUT.format(prefix=target.prefix))
    c_text, h_text = render(target)
    texts = {f"{target.basename}.c": c_text, f"{target.basename}.h": h_text, **build_files(target)}
    paths = []
    for name, text in texts.items():
        path = out / name
        if not (path.exists() and path.read_text() == text):
            _write(path, text)
        paths.append(path)
    return paths
