"""Evaluate CasADi Functions through generated C, compiled once per source hash (``casadi.external``).

`compiled(f)` writes f's C with `c_source` (the generator and options that codegen/ uses for
generated/castor_model.c, so the same code), compiles it with the system C compiler into a per-user cache
keyed by the hash of source and compiler command, and returns the external Function. With
``jacobian=True`` the Function ``jac_<name>`` (``f.jacobian()``) is compiled into the same library, where
``casadi.external`` finds it: integrators and root finders then differentiate through compiled C too.

Without a C compiler, or when compiling fails, `compiled` returns f itself (CasADi's virtual machine)
after a one-line notice, printed once per process. ``CASTOR_CASADI_BACKEND=vm`` forces the virtual
machine (no notice); ``CASTOR_CASADI_BACKEND=c`` (the default) uses compiled C. The cache folder is
``$CASTOR_CASADI_CACHE`` or ``$XDG_CACHE_HOME/castor_casadi`` (default ``~/.cache/castor_casadi``).
"""
from __future__ import annotations

import functools
import hashlib
import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

import casadi as ca

CFLAGS = ["-O2", "-fPIC", "-shared", "-std=c99"]
BACKENDS = ("c", "vm")
#: CodeGenerator options shared with codegen/ (plain C99, no memory objects, casadi_real = double).
CODEGEN_OPTIONS = {"with_mem": False, "casadi_real": "double", "mex": False, "main": False, "cpp": False,
                   "with_export": True, "verbose": False}

_NOTICE = threading.Lock()
_noticed = False
_memo: dict = {}
_memo_lock = threading.Lock()


def notice(message: str) -> None:
    """Print the fallback notice, once per process."""
    global _noticed
    with _NOTICE:
        if not _noticed:
            _noticed = True
            print(f"castor_casadi: {message}", file=sys.stderr)


def backend() -> str:
    """The requested backend: ``CASTOR_CASADI_BACKEND`` ("c", the default, or "vm")."""
    value = os.environ.get("CASTOR_CASADI_BACKEND", "c").strip().lower() or "c"
    if value not in BACKENDS:
        raise ValueError(f"CASTOR_CASADI_BACKEND = {value!r}; allowed: {', '.join(BACKENDS)}")
    return value


def cache_dir() -> Path:
    root = os.environ.get("CASTOR_CASADI_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "castor_casadi")
    return Path(root)


@functools.lru_cache(maxsize=None)
def compiler() -> tuple | None:
    """The C compiler command ($CC, else gcc, else cc) as an argument list, or None."""
    cc = os.environ.get("CC")
    if cc:
        return tuple(shlex.split(cc))
    found = shutil.which("gcc") or shutil.which("cc")
    return (found,) if found else None


def quiet_unused(src: str) -> str:
    """Add ``(void)name;`` for the parameters a generated function does not use, so that the C compiles
    cleanly with -Wall -Wextra -Werror (CasADi's signatures always carry arg, res, iw, w, mem)."""
    lines = src.split("\n")
    out = []
    i = 0
    head = re.compile(r"^(?:static |CASADI_SYMBOL_EXPORT )?[A-Za-z_][\w \*]*?\b(\w+)\(([^()]*)\)\s*\{\s*$")
    while i < len(lines):
        line = lines[i]
        out.append(line)
        m = head.match(line)
        i += 1
        if not m or m.group(2).strip() in ("", "void"):
            continue
        params = [re.findall(r"\w+", p)[-1] for p in m.group(2).split(",")]
        body = []
        j = i
        while j < len(lines) and lines[j] != "}":
            body.append(lines[j])
            j += 1
        text = "\n".join(body)
        unused = [p for p in params if not re.search(rf"\b{re.escape(p)}\b", text)]
        if unused:
            out.append("  " + " ".join(f"(void){p};" for p in unused))
    return "\n".join(out)


def c_source(functions, name: str | None = None, header: bool = False):
    """The C that CasADi generates for one Function or a list of them (file base name ``name``, default
    the first Function's name), with `quiet_unused` applied. Returns the source text, or
    ``(source, header_text)`` when ``header=True``."""
    functions = [functions] if isinstance(functions, ca.Function) else list(functions)
    name = name or functions[0].name()
    with tempfile.TemporaryDirectory() as tmp:
        cg = ca.CodeGenerator(f"{name}.c", dict(CODEGEN_OPTIONS, with_header=header))
        for f in functions:
            cg.add(f)
        path = Path(cg.generate(tmp + os.sep))
        src = quiet_unused(path.read_text())
        if header:
            return src, path.with_suffix(".h").read_text()
        return src


def compiled(f: ca.Function, jacobian=False) -> ca.Function:
    """f evaluated by compiled generated C (cached per user and per process), or f itself with the VM.

    ``jacobian=True`` also compiles ``f.jacobian()`` (named ``jac_<name>``) into the library, so that
    derivatives of the returned Function are compiled C as well; ``jacobian`` may also be a Function
    named ``jac_<name>`` with the signature of ``f.jacobian()`` (a cheaper formulation of the same
    Jacobian). Inputs that f declares not differentiable (``is_diff_in``) stay so."""
    if backend() == "vm":
        return f
    if isinstance(jacobian, ca.Function) and jacobian.name() != f"jac_{f.name()}":
        raise ValueError(f"the Jacobian of {f.name()} must be named jac_{f.name()}, not {jacobian.name()}")
    key = (id(f), id(jacobian) if isinstance(jacobian, ca.Function) else bool(jacobian))
    with _memo_lock:
        hit = _memo.get(key)
    if hit is not None and hit[0] is f and hit[1] is jacobian:
        return hit[2]
    result = _compile(f, jacobian)
    with _memo_lock:
        _memo[key] = (f, jacobian, result)       # keeps f alive, so its id is not reused
    return result


def _compile(f: ca.Function, jacobian) -> ca.Function:
    cc = compiler()
    if cc is None:
        notice("no C compiler found (set CC or install gcc); using the CasADi virtual machine (slower)")
        return f
    if isinstance(jacobian, ca.Function):
        functions = [f, jacobian]
    else:
        functions = [f, f.jacobian()] if jacobian else [f]
    src = c_source(functions, f.name())
    command = [*cc, *CFLAGS]
    digest = hashlib.sha256((src + "\0" + " ".join(command)).encode()).hexdigest()[:16]
    target = cache_dir() / f"{f.name()}_{digest}.so"
    if not target.exists():
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
            with tempfile.TemporaryDirectory(dir=target.parent) as tmp:
                c_file = Path(tmp) / f"{f.name()}.c"
                c_file.write_text(src)
                so = Path(tmp) / target.name
                if sys.stderr.isatty():
                    print(f"castor_casadi: compiling {f.name()} (once per model version, cached in "
                          f"{target.parent})", file=sys.stderr)
                subprocess.run([*command, str(c_file), "-o", str(so), "-lm"], check=True,
                               capture_output=True, text=True)
                os.replace(so, target)
        except (OSError, subprocess.CalledProcessError) as exc:
            detail = getattr(exc, "stderr", None) or str(exc)
            notice(f"compiling generated C failed ({' '.join(detail.split())[:200]}); "
                   "using the CasADi virtual machine (slower)")
            return f
    opts = {}
    diff = [bool(d) for d in f.is_diff_in()]
    if not all(diff):
        opts["is_diff_in"] = diff
    return ca.external(f.name(), str(target), opts)
