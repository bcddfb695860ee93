"""Evaluate CasADi Functions through generated C, compiled once per source hash (``casadi.external``).

`compiled(f)` writes f's C (the same generator as codegen/, so the same code as generated/), compiles it
with the system C compiler into a per-user cache keyed by the hash of the source, and returns the
external Function. Without a compiler it returns f itself (CasADi's virtual machine) after a one-line
notice. ``CASTOR_CASADI_BACKEND=vm`` forces the virtual machine.
"""
from __future__ import annotations

import functools
import hashlib
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import casadi as ca

CFLAGS = ["-O2", "-fPIC", "-shared", "-std=c99"]


def cache_dir() -> Path:
    root = os.environ.get("CASTOR_CASADI_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.expanduser("~/.cache"), "castor_casadi")
    return Path(root)


@functools.lru_cache(maxsize=None)
def compiler() -> str | None:
    if os.environ.get("CASTOR_CASADI_BACKEND", "c") == "vm":
        return None
    cc = os.environ.get("CC") or shutil.which("gcc") or shutil.which("cc")
    if cc is None:
        print("castor_casadi: no C compiler found; using the CasADi virtual machine (slower)", file=sys.stderr)
    return cc


def c_source(f: ca.Function) -> str:
    """The C of one Function, as CasADi generates it."""
    with tempfile.TemporaryDirectory() as tmp:
        cg = ca.CodeGenerator(f"{f.name()}.c", {"with_header": False})
        cg.add(f)
        path = cg.generate(tmp + os.sep)
        return Path(path).read_text()


def compiled(f: ca.Function) -> ca.Function:
    """f evaluated by compiled generated C (cached), or f itself without a compiler."""
    cc = compiler()
    if cc is None:
        return f
    src = c_source(f)
    digest = hashlib.sha256((src + " ".join(CFLAGS)).encode()).hexdigest()[:16]
    target = cache_dir() / f"{f.name()}_{digest}.so"
    if not target.exists():
        target.parent.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(dir=target.parent) as tmp:
            c_file = Path(tmp) / f"{f.name()}.c"
            c_file.write_text(src)
            so = Path(tmp) / target.name
            try:
                subprocess.run([cc, *CFLAGS, str(c_file), "-o", str(so), "-lm"], check=True,
                               capture_output=True, text=True)
            except subprocess.CalledProcessError as exc:
                print(f"castor_casadi: compiling {f.name()} failed ({exc.stderr.strip()[:200]}); "
                      "using the CasADi virtual machine", file=sys.stderr)
                return f
            os.replace(so, target)
    return ca.external(f.name(), str(target))
