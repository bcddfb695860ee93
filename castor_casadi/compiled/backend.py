"""Evaluate CasADi Functions through generated C, compiled once per source hash (``casadi.external``).

`compiled(f)` writes f's C with `c_source` (the generator and options that codegen/ uses for
generated/castor_model.c, so the same code), compiles it with the system C compiler into a per-user cache
keyed by the hash of source and compiler command, and returns the external Function. With
``jacobian=True`` the Function ``jac_<name>`` (``f.jacobian()``) is compiled into the same library, where
``casadi.external`` finds it: integrators and root finders then differentiate through compiled C too.

Without a C compiler, or when compiling fails, `compiled` returns f itself (CasADi's virtual machine)
after a one-line notice (each distinct notice once per process). ``CASTOR_CASADI_BACKEND=vm`` forces
the virtual machine (no notice); ``CASTOR_CASADI_BACKEND=c`` (the default) uses compiled C. The cache
folder is ``$CASTOR_CASADI_CACHE`` or ``$XDG_CACHE_HOME/castor_casadi`` (default ``~/.cache/castor_casadi``).

The cache folder and its files are checked before use (its path resolved once, every link on the way the
user's or root's) and every library is verified by its SHA-256 and loaded through the descriptor it was
hashed on (`castor_casadi.compiled.cache`); a folder or file that may not be trusted is refused (one line, then the
virtual machine), a damaged library is rebuilt.
"""
from __future__ import annotations

import functools
import hashlib
import os
import re
import shlex
import shutil
import sys
import tempfile
import threading
from pathlib import Path

import casadi as ca

from .cache import UnsafeCache, hash_record, load_verified, private_dir, record_path, write_private

#: the portable flags (any C99 compiler); GCC and Clang get `cflags`
CFLAGS = ["-O2", "-fPIC", "-shared", "-std=c99"]
#: GCC and Clang: optimised for this CPU (the libraries stay in this machine's cache; FMA contraction off,
#: so that the compiled C computes the bits of CasADi's virtual machine)
NATIVE_CFLAGS = ["-O3", "-march=native", "-ffp-contract=off", "-fPIC", "-shared", "-std=c99"]
BACKENDS = ("c", "vm")
VM_FALLBACK = "using the CasADi virtual machine (slower)"
#: CodeGenerator options shared with codegen/ (plain C99, no memory objects, casadi_real = double).
CODEGEN_OPTIONS = {"with_mem": False, "casadi_real": "double", "mex": False, "main": False, "cpp": False,
                   "with_export": True, "verbose": False}

_NOTICE = threading.Lock()
_noticed: set = set()
_memo: dict = {}
_memo_lock = threading.Lock()


def notice(message: str) -> None:
    """Print a one-line notice on stderr, each distinct message once per process."""
    with _NOTICE:
        if message not in _noticed:
            _noticed.add(message)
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


@functools.lru_cache(maxsize=None)
def native() -> bool:
    """Whether the compiler is GCC or Clang (by the name of the file it resolves to): the cache's libraries
    are then built for this CPU (NATIVE_CFLAGS) and serial maps in SIMD lanes (castor_casadi.compiled.c_rewrite)."""
    cc = compiler()
    name = os.path.basename(os.path.realpath(shutil.which(cc[0]) or cc[0])) if cc else ""
    return bool(re.search(r"(^|[-_])(gcc|clang)([-_.\d]|$)", name))


@functools.lru_cache(maxsize=None)
def cflags() -> list:
    """The flags of the compile cache's libraries: NATIVE_CFLAGS with ``-DCASTOR_CPU=<digest of this CPU's
    model and features>`` (so that a cache shared by several machines keeps one library per CPU) for GCC
    and Clang, else CFLAGS."""
    if not native():
        return list(CFLAGS)
    cpu = os.uname().machine if hasattr(os, "uname") else sys.platform     # not platform.processor(): a process
    try:
        with open("/proc/cpuinfo") as fh:
            cpu += "".join(line for line in fh if line.startswith(("model name", "flags")))[:4096]
    except OSError:
        pass
    return [*NATIVE_CFLAGS, f"-DCASTOR_CPU={hashlib.sha256(cpu.encode()).hexdigest()[:12]}"]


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


def library_path(f: ca.Function, jacobian=False) -> Path:
    """Where `compiled` keeps the library of f (the cache folder is not created)."""
    return _plan(f, jacobian)[2]


def _plan(f: ca.Function, jacobian):
    """(C source, compiler command, cache path) of the library for f (and its Jacobian)."""
    if isinstance(jacobian, ca.Function):
        functions = [f, jacobian]
    else:
        functions = [f, f.jacobian()] if jacobian else [f]
    src = c_source(functions, f.name())
    command = [*(compiler() or ("cc",)), *cflags()]
    digest = hashlib.sha256((src + "\0" + " ".join(command)).encode()).hexdigest()[:16]
    return src, command, cache_dir().absolute() / f"{f.name()}_{digest}.so"


def _compiler_words(command: list) -> int:
    """How many leading words of `command` run the compiler: those up to and including `compiler()`'s
    (``ccache gcc``; a wrapper before it, as the design NLP's supervised background compile has), else 1."""
    cc = list(compiler() or ())
    for i in range(len(command) - len(cc) + 1 if cc else 0):
        if command[i:i + len(cc)] == cc:
            return i + len(cc)
    return 1


def _build(src: str, command: list, name: str, target: Path, cold: tuple = ()) -> None:
    """Compile `src` in a private temporary folder next to `target` (`compile_c.build`: huge functions in
    segments, the pieces in parallel, on relative file names, so that every build gives the same bytes),
    then write the library and its SHA-256 record into place."""
    from .compile_c import build
    with tempfile.TemporaryDirectory(dir=target.parent, prefix=f".build-{os.getpid()}-") as tmp:
        data = build(src, command, name, Path(tmp), target.name, str(target.parent), lanes=native(),
                     n_cc=_compiler_words(command), cold=cold)
    write_private(target, data)
    write_private(record_path(target), hash_record(data, target.name))


def _compile(f: ca.Function, jacobian) -> ca.Function:
    import subprocess                            # only a build runs the compiler (not a cache hit)
    if compiler() is None:
        notice(f"no C compiler found (set CC or install gcc); {VM_FALLBACK}")
        return f
    src, command, target = _plan(f, jacobian)
    opts = {}
    diff = [bool(d) for d in f.is_diff_in()]
    if not all(diff):
        opts["is_diff_in"] = diff
    load = lambda path: ca.external(f.name(), path, opts)       # noqa: E731
    try:
        target = private_dir(target.parent) / target.name       # the real path, resolved once
        loaded = load_verified(target, load)                      # the verified open file itself
        if loaded is None:
            if os.path.lexists(record_path(target)):     # no record: never built here, or before records
                notice(f"{target} does not match its SHA-256 record (truncated, damaged or replaced); "
                       "rebuilding it")
            _build(src, command, f.name(), target)
            loaded = load_verified(target, load)
            if loaded is None:
                notice(f"{target} does not match its SHA-256 record after rebuilding; {VM_FALLBACK}")
                return f
        return loaded
    except UnsafeCache as exc:
        notice(f"refusing the compile cache: {exc}; {VM_FALLBACK}")
        return f
    except RuntimeError as exc:                      # casadi.external could not load it
        notice(f"loading {target} failed ({' '.join(str(exc).split())[:200]}); {VM_FALLBACK}")
        return f
    except (OSError, subprocess.CalledProcessError) as exc:
        detail = getattr(exc, "stderr", None) or str(exc)
        notice(f"compiling generated C failed ({' '.join(detail.split())[:200]}); {VM_FALLBACK}")
        return f


def compiled_set(functions: list, name: str, cold: list = ()):
    """Every Function of `functions` and `cold` compiled into one library ``NAME_<digest>.so`` of the cache
    (as `compiled` compiles one; huge Functions in pieces, in parallel; `cold`, rarely called, at
    `compile_c.COLD_FLAG`): (the External Functions, those of `cold` after them; the library's path), or None
    after a one-line notice when it cannot be (no compiler, a refused cache, a failed build: use the
    Functions themselves, CasADi's virtual machine)."""
    import subprocess
    if backend() == "vm":
        return None
    if compiler() is None:
        notice(f"no C compiler found (set CC or install gcc); {VM_FALLBACK}")
        return None
    src = c_source(functions, name)
    cold_src = (f"{name}_cold", c_source(cold, f"{name}_cold")) if cold else ()
    command = [*compiler(), *cflags()]
    digest = hashlib.sha256("\0".join([src, *cold_src, " ".join(command)]).encode()).hexdigest()[:16]
    target = cache_dir().absolute() / f"{name}_{digest}.so"

    def load(path):
        return [ca.external(f.name(), path, {} if all(f.is_diff_in()) else
                            {"is_diff_in": [bool(d) for d in f.is_diff_in()]}) for f in [*functions, *cold]]
    try:
        target = private_dir(target.parent) / target.name       # the real path, resolved once
        loaded = load_verified(target, load)                      # the verified open file itself
        if loaded is None:
            if os.path.lexists(record_path(target)):
                notice(f"{target} does not match its SHA-256 record (truncated, damaged or replaced); "
                       "rebuilding it")
            _build(src, command, name, target, cold_src)
            loaded = load_verified(target, load)
            if loaded is None:
                notice(f"{target} does not match its SHA-256 record after rebuilding; {VM_FALLBACK}")
                return None
        return loaded, target
    except UnsafeCache as exc:
        notice(f"refusing the compile cache: {exc}; {VM_FALLBACK}")
    except (OSError, subprocess.CalledProcessError) as exc:
        detail = getattr(exc, "stderr", None) or str(exc)
        notice(f"compiling generated C failed ({' '.join(detail.split())[:200]}); {VM_FALLBACK}")
    except RuntimeError as exc:
        notice(f"loading {target} failed ({' '.join(str(exc).split())[:200]}); {VM_FALLBACK}")
    return None
