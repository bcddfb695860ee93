"""Compiled design NLPs found by problem structure and model version, without building them again.

Building a design NLP in a new process costs about 0.35 s on the development machine: the blocks' SX
expressions from the symbolic model (0.1 s) and IPOPT's exact Hessian of the Lagrangian that
``casadi.nlpsol`` derives from them (0.23 s; 212,000 instructions for the main job's 18 scenarios). A
whole `castor-casadi optimise --json --no-report` should take 0.4 s. `load` finds a library of the NLP
that an earlier process compiled (`store`) and builds the solver from it (``nlpsol`` from a library,
about 2 ms), with the name tables of the problem from the index entry.

The library holds the NLP's oracle ``nlp`` and every Function ``nlpsol`` derives from it (``nlp_f``,
``nlp_g``, ``nlp_grad``, ``nlp_grad_f``, ``nlp_jac_g``, ``nlp_hess_l``: the code of
``generate_dependencies``), the report Function ``report`` and the objective terms ``terms``. The
generated C evaluates the same operations in the same order as CasADi's virtual machine, so the solver
from the library returns the same iterates and optimum bit for bit (tests/test_nlp_cache.py).

The entry is keyed by the problem's structure (`problem.compile_problem`'s tuple of block keys), the
solver options, and the model version of `castor_casadi.compiled.function_cache` (every source file of the
package, CasADi's version, the compiler), so an entry never describes another problem or an outdated
model. Index and library live in the compile cache and follow its rules (`castor_casadi.compiled.cache`: owner-only
folders, files refused when they may not be trusted, a library loaded only after its SHA-256 record
matches); anything missing, refused or damaged means "build the NLP as without the cache".

Compiling costs time once per structure and model version (COMPILE_FLAGS; about 40 s for the main job's
9.6 MB of C on the development machine). A first run must not pay it: by default (``CASTOR_CASADI_NLP_COMPILE``
unset or ``background``) the run that finds no library solves with the NLP it built, as without the cache,
and hands the C to a detached, low-priority process that compiles it and writes the index entry for the
runs after it (one such process per library at a time: its marker in pending/ records its pid; a run
that finds the marker of a process that is gone removes it and the dead compile's temporaries and may
start a new one; the compiler itself dies with the detached process, `SUPERVISOR`; it writes only into
the compile cache). ``now``
compiles in the run itself (the benchmark's warm-up run uses it, so the timed runs find the library);
``never`` neither compiles nor spawns anything (the test suite's default). With the virtual machine
backend (``CASTOR_CASADI_BACKEND=vm``) or no compiler the cache is not used.
"""
from __future__ import annotations

import hashlib
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import casadi as ca

from ..compiled import backend
from ..compiled.cache import (UnsafeCache, load_verified, private_dir, read_checked, remove_dead_temporaries,
                              verified, write_private)
from ..io import process_alive
from ..compiled.function_cache import model_version

#: the Functions of ``nlpsol``'s library form (the oracle and what nlpsol derives from it)
NLP_FUNCTIONS = ("nlp", "nlp_f", "nlp_g", "nlp_grad", "nlp_grad_f", "nlp_jac_g", "nlp_hess_l")
#: -O1: hess_l 0.34 ms per call against the virtual machine's 0.82 ms; -O0 compiles in 13 s but runs
#: at 0.61 ms; -O2 compiles longer for no gain on this straight-line code
COMPILE_FLAGS = ["-O1", "-fPIC", "-shared", "-std=c99"]
#: the name tables of `problem.Compiled` kept in the index entry
#: CASTOR_CASADI_NLP_COMPILE: how a run that finds no compiled NLP gets one for the runs after it
COMPILE_MODES = ("background", "now", "never")
META = ("x_names", "g_names", "x_block", "g_block", "x_owner", "g_owner", "n_p", "output_names", "term_names")


def usable() -> bool:
    return backend.backend() == "c" and backend.compiler() is not None


def _digest(key: tuple, options: dict) -> str:
    text = repr(key) + "\0" + repr(sorted(options.items())) + "\0" + model_version() + "\0" + " ".join(COMPILE_FLAGS)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def folder() -> Path:
    """The compile cache folder (`backend.cache_dir`) that holds the libraries and, in functions/, the index."""
    return backend.cache_dir().absolute()


def index_path(key: tuple, options: dict) -> Path:
    return folder() / "functions" / f"design_nlp_{_digest(key, options)}.json"


def load(key: tuple, options: dict, solver_name: str) -> dict | None:
    """The compiled parts of the NLP of `key`: {"solver", "report", "terms", "meta"}, or None."""
    if not usable():
        return None
    try:
        index = index_path(key, options)
        if not index.parent.is_dir():
            return None
        root = private_dir(index.parent.parent)              # real paths, resolved once
        index = private_dir(root / "functions") / index.name
        data = read_checked(index)
        if data is None:
            return None
        entry = json.loads(data)
        if Path(entry["library"]).name != entry["library"] or entry.get("key") != repr(key):
            return None
        return load_verified(root / entry["library"], lambda path: {      # the verified open file itself
            "solver": ca.nlpsol(solver_name, "ipopt", path, options), "report": ca.external("report", path),
            "terms": ca.external("terms", path), "meta": entry["meta"]})
    except (UnsafeCache, OSError, ValueError, KeyError, TypeError, RuntimeError):
        return None


def source(solver: ca.Function, report: ca.Function, terms: ca.Function) -> str:
    """The C of the library: the solver's oracle and derived Functions, the report and the terms."""
    with tempfile.TemporaryDirectory() as tmp:
        cg = ca.CodeGenerator("design_nlp.c", dict(backend.CODEGEN_OPTIONS, with_header=False))
        cg.add(solver.oracle())
        for name in NLP_FUNCTIONS[1:]:
            cg.add(solver.get_function(name))
        cg.add(report)
        cg.add(terms)
        return Path(cg.generate(tmp + os.sep)).read_text()


def compile_mode() -> str:
    """CASTOR_CASADI_NLP_COMPILE (COMPILE_MODES; default "background"); an unknown value is named once."""
    value = os.environ.get("CASTOR_CASADI_NLP_COMPILE", "background").strip().lower() or "background"
    if value not in COMPILE_MODES:
        backend.notice(f"CASTOR_CASADI_NLP_COMPILE = {value!r} is unknown (allowed: {', '.join(COMPILE_MODES)}); "
                       "using background")
        return "background"
    return value


def store(key: tuple, options: dict, prob, mode: str | None = None) -> bool:
    """Have the NLP of `prob` (a `problem.Compiled` built from the blocks) compiled and indexed for the runs
    after this one, as `compile_mode` says (``mode`` overrides it): "now" compiles here and returns True
    when the entry is written; "background" writes the C and hands it to a detached process (True when
    one was started or is still running); "never" does nothing. False when the cache cannot be used (the
    NLP is then simply built again next time)."""
    mode = compile_mode() if mode is None else mode
    if mode == "never" or not usable():
        return False
    try:
        src = source(prob.solver, prob.report, prob.objective_terms)
        command = [*backend.compiler(), *COMPILE_FLAGS]
        digest = hashlib.sha256((src + "\0" + " ".join(command)).encode()).hexdigest()[:16]
        root = private_dir(folder())                         # real paths, resolved once
        target = root / f"design_nlp_{digest}.so"
        index = private_dir(root / "functions") / index_path(key, options).name
        job = {"target": str(target), "index": str(index), "command": command, "entry": {
            "library": target.name, "key": repr(key), "model_version": model_version(),
            "meta": {name: getattr(prob, name) for name in META}
            | {"slices": {k: {n: [s.start, s.stop] for n, s in getattr(prob, k).items()}
                          for k in ("xslice", "gslice", "pslice")}}}}
        if mode == "now":
            return _finish(job, src)
        return _spawn(job, src)
    except (UnsafeCache, OSError, subprocess.CalledProcessError) as exc:
        detail = getattr(exc, "stderr", None) or str(exc)
        backend.notice(f"compiling the design NLP failed ({' '.join(detail.split())[:200]}); it is built "
                       "in every run instead")
        return False


def _finish(job: dict, src: str, supervised: bool = False) -> bool:
    """Compile the library (unless a verified one is there) and write the index entry; ``supervised``:
    the compiler runs under `SUPERVISOR` (it dies with this process)."""
    target = Path(job["target"])
    if not verified(target):
        command = _supervised(job["command"]) if supervised else job["command"]
        backend._build(src, command, "design_nlp", target)       # as backend.compiled builds
    if not verified(target):
        return False
    write_private(Path(job["index"]), (json.dumps(job["entry"]) + "\n").encode())
    return True


#: a marker without a pid older than this (s): its compile never started (it writes its pid at once)
STARTUP_SECONDS = 60
#: runs the compiler in its own process group and kills that group (the compiler and its cc1, as, ld)
#: when its parent, the detached compile, dies (Linux: PR_SET_PDEATHSIG delivers SIGTERM)
SUPERVISOR = """
import ctypes, os, signal, subprocess, sys
if os.getsid(0) != os.getpid():          # a session leader (compile_c starts it so) leads its group already
    os.setpgid(0, 0)
signal.signal(signal.SIGTERM, lambda *_: os.killpg(0, signal.SIGKILL))
ctypes.CDLL(None).prctl(1, signal.SIGTERM)
if os.getppid() != int(sys.argv[1]):
    os.killpg(0, signal.SIGKILL)
sys.exit(subprocess.call(sys.argv[2:]))
"""


def _supervised(command: list) -> list:
    if not sys.platform.startswith("linux"):
        return list(command)
    return [sys.executable, "-I", "-c", SUPERVISOR, str(os.getpid()), *command]


def pending_state(marker: Path) -> str | None:
    """"running" while the compile of a pending marker lives (its recorded pid is a live compile; a
    marker without one is given STARTUP_SECONDS), "dead" when its process is gone, None without one."""
    data = read_checked(marker)
    if data is None:
        return None
    try:
        pid = json.loads(data).get("pid")
    except (ValueError, AttributeError):
        pid = None
    if isinstance(pid, int):
        return "running" if _is_compile(pid) else "dead"
    try:
        young = time.time() - marker.stat().st_mtime < STARTUP_SECONDS
    except FileNotFoundError:
        return None
    return "running" if young else "dead"


def _is_compile(pid: int) -> bool:
    """Process `pid` is alive and (where /proc tells) a background compile, not a reused pid."""
    if not process_alive(pid):
        return False
    try:
        with open(f"/proc/{pid}/cmdline", "rb") as fh:
            return b"castor_casadi.design.nlp_cache" in fh.read()
    except OSError:
        return True


def _clear(marker: Path) -> None:
    """Remove a dead compile's marker, its C and its temporaries (build folders, half-written files)."""
    for path in (marker.with_suffix(".c"), marker):
        try:
            path.unlink()
        except OSError:
            pass
    for where in (marker.parent, marker.parent.parent):
        remove_dead_temporaries(where)


def _spawn(job: dict, src: str) -> bool:
    """Write the job (C and a description) into the cache's pending/ folder and start the detached compile
    (`python -m castor_casadi.design.nlp_cache JOB`), unless one for this library is still running; the
    marker of one whose process died is removed with its temporaries first."""
    pending = private_dir(folder() / "pending")
    stem = Path(job["target"]).stem
    marker = pending / f"{stem}.json"
    state = pending_state(marker)
    if state == "running":
        return True                                   # another run's compile is under way
    if state == "dead":
        _clear(marker)
    write_private(pending / f"{stem}.c", src.encode())
    write_private(marker, json.dumps(job).encode())
    root = str(Path(__file__).resolve().parents[2])
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([root] + ([os.environ["PYTHONPATH"]]
                                                                if os.environ.get("PYTHONPATH") else [])))
    devnull = os.open(os.devnull, os.O_RDWR)
    try:                     # no Popen object: nothing here waits for it (an orphan, adopted by init)
        os.posix_spawn(sys.executable, [sys.executable, "-m", "castor_casadi.design.nlp_cache", str(marker)], env,
                       file_actions=[(os.POSIX_SPAWN_DUP2, devnull, fd) for fd in (0, 1, 2)], setsid=True)
    finally:
        os.close(devnull)
    return True


def _run_pending(marker: Path) -> int:
    """The detached process: record its pid in the marker, compile the pending job `marker` describes
    (the compiler supervised: it dies with this process), index it, remove the job."""
    import signal
    signal.signal(signal.SIGINT, signal.SIG_IGN)      # a Ctrl-C meant for the run that started it
    os.nice(19)                                       # behind everything the user runs
    source_file = marker.with_suffix(".c")
    try:
        job = json.loads(read_checked(marker))
        write_private(marker, json.dumps(job | {"pid": os.getpid()}).encode())
        ok = _finish(job, read_checked(source_file).decode(), supervised=True)
    except (UnsafeCache, OSError, ValueError, TypeError, KeyError, subprocess.CalledProcessError):
        ok = False
    finally:
        for path in (source_file, marker):
            try:
                path.unlink()
            except OSError:
                pass
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(_run_pending(Path(sys.argv[1])))
