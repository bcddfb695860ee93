"""Compiled Functions found by model version, without building the symbolic model again.

A new process that needs one compiled Function (one `castor-casadi steady` point, say) would otherwise
build the symbolic model, derive the Function, generate its C and hash it, only to find the library
that `backend.compiled` made in an earlier run: about 0.1 s of a 0.25 s command. `cached(name, build)`
keeps an index entry per Function and *model version*, where the version is the SHA-256 of every source
file of the package (any change to any module gives a new version, so an entry can never describe an
outdated model), of CasADi's version, and of the compiler command and flags. The entry names the
library; the Function is loaded from it directly (``casadi.external``).

The index lives in the compile cache folder (``functions/`` in `backend.cache_dir`) and follows its
rules (`castor_casadi.compiled.cache`): owner-only folders resolved once, files refused when they may not be
trusted, and the library loaded only after its SHA-256 record matches, through the descriptor it was
hashed on. Anything missing, damaged or refused falls back
to ``build()`` + `backend.compiled` (which rebuilds what is needed), so the cache only ever saves time.
With the virtual machine backend (``CASTOR_CASADI_BACKEND=vm``, no compiler) it is not used.

`cached_set(name, build)` does the same for a `FunctionSet`: several Functions of one model in one
library, with the JSON data that describes them (layouts, entry names), so that a process can use them
without the model (the simulator: `castor_casadi.simulation_kernels`). Its name is known before the model is
built when it is made from `model_key(structure, *options)` (the chair structure's repr and the model
options). Adopting it takes a few lines: name the set ``f"<what>_{model_key(structure, *options)}"``, move
the model-building code into ``build()`` returning ``FunctionSet({short: Function}, meta)``,
and read what was taken from the model (layouts, castors) from ``meta`` (steady kernels: their point and
chunk Functions and ``Equations.out_layout``; the design NLP already finds its library by problem
structure, design/nlp_cache.py).
"""
from __future__ import annotations

import functools
import hashlib
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

import casadi as ca

from . import backend
from .cache import UnsafeCache, load_verified, private_dir, read_checked, write_private

PACKAGE = Path(__file__).resolve().parents[1]


def _sources(folder: str, prefix: tuple = ()) -> list:
    """(path parts relative to the package, file path) of every ``*.py`` below `folder` (the files and
    the order of ``sorted(PACKAGE.rglob("*.py"))``; os.scandir: a third of pathlib's cost at start-up)."""
    found = []
    with os.scandir(folder) as entries:
        for entry in entries:
            parts = (*prefix, entry.name)
            if entry.is_dir() and not entry.is_symlink():
                found += _sources(entry.path, parts)
            elif entry.name.endswith(".py"):
                found.append((parts, entry.path))
    return found


@functools.lru_cache(maxsize=None)
def model_version() -> str:
    """SHA-256 of the package's source files, CasADi's version and the compiler command (hex)."""
    h = hashlib.sha256()
    for parts, path in sorted(_sources(str(PACKAGE))):
        with open(path, "rb") as fh:
            h.update("/".join(parts).encode() + b"\0" + fh.read() + b"\0")
    h.update(f"casadi {ca.__version__}\0{' '.join(backend.compiler() or ())}\0{' '.join(backend.cflags())}"
             .encode())
    return h.hexdigest()


def index_path(name: str) -> Path:
    return backend.cache_dir().absolute() / "functions" / f"{name}_{model_version()[:16]}.json"


_loaded: dict = {}


def cached(name: str, build) -> ca.Function:
    """The compiled Function `name` of this model version: loaded from the library an earlier process
    compiled, or ``backend.compiled(build())`` (and remembered). ``build()`` must return the Function
    named `name` (not yet compiled); the result is the same Function either way."""
    if name in _loaded:
        return _loaded[name]
    f = _load(name) if backend.backend() == "c" and backend.compiler() is not None else None
    if f is None:
        source = build()
        if source.name() != name:
            raise ValueError(f"function_cache.cached({name!r}): build() returned {source.name()!r}")
        f = backend.compiled(source)
        if f is not source:
            _remember(name, source)
    _loaded[name] = f
    return f


def _load(name: str) -> ca.Function | None:
    try:
        entry, root = _read_entry(name)          # the cache folder's rules hold for loads by index too
        if entry is None or Path(entry["library"]).name != entry["library"]:
            return None
        opts = {"is_diff_in": entry["is_diff_in"]} if not all(entry["is_diff_in"]) else {}
        return load_verified(root / entry["library"], lambda path: ca.external(name, path, opts))
    except (UnsafeCache, OSError, ValueError, KeyError, TypeError, RuntimeError):
        return None                              # build and compile as without the index (compiled() says why)


def _remember(name: str, source: ca.Function) -> None:
    try:
        library = backend.library_path(source)
    except (UnsafeCache, OSError):
        return                                   # the index only saves time; without it we rebuild
    _write_entry(name, {"library": library.name, "is_diff_in": [bool(d) for d in source.is_diff_in()],
                        "model_version": model_version()})


# --- sets of Functions with the data that describes them (the simulator's kernels) -------------------------
# A user of several compiled Functions of one model (the simulator: ODE pieces, outputs, projections) also
# needs what the model says about them (its layouts, castors, entry names) to use them. `cached_set` keeps
# both in one index entry: the Functions in one library (`backend.compiled_set`) and that data as JSON.
# The entry's name is known before the model is built (`model_key`), so a warm process builds nothing.


@dataclass
class FunctionSet:
    """Functions by short name (``functions["ode"]``; compiled, or CasADi's VM without a compiler) and the
    JSON-serialisable data that describes them (``meta``)."""
    functions: dict
    meta: dict = field(default_factory=dict)
    #: short names of the Functions that are rarely called (compiled without optimisation: compile_c.COLD_FLAG)
    cold: tuple = ()

    def __getitem__(self, key: str) -> ca.Function:
        return self.functions[key]

    @property
    def compiled(self) -> bool:
        """Whether the Functions are compiled C (External), not CasADi's virtual machine."""
        return all(f.class_name() == "External" for f in self.functions.values())


def model_key(structure=None, *options) -> str:
    """A short digest of what a symbolic model is built from: its chair structure (a frozen dataclass; None:
    the thesis chair) and its options (caregiver, rolling, method): names of compiled Functions made with
    it are known before the model is built. ``repr`` of the structure lists the load mode, the castors and
    wheels in order and the rigid supports, which fix the model; the model's sources are in
    `model_version`, part of every index entry's name."""
    text = "thesis" if structure is None else repr(structure)
    return hashlib.sha256("\0".join([text, *map(str, options)]).encode()).hexdigest()[:12]


_sets: dict = {}


def renamed(f: ca.Function, name: str) -> ca.Function:
    """``f`` as a Function called ``name`` (a unique C symbol in a set: ``NAME_<short name>``)."""
    ins = [ca.SX.sym(f.name_in(i), f.sparsity_in(i)) for i in range(f.n_in())]
    return ca.Function(name, ins, f.call(ins), f.name_in(), f.name_out(), {"cse": True})


def cached_set(name: str, build) -> FunctionSet:
    """The FunctionSet `name` of this model version: loaded from the index entry and library an earlier
    process wrote, else ``build()`` (a FunctionSet of Functions not yet compiled, with names unique in the
    set, e.g. ``NAME_<short name>``) compiled into one library (huge Functions in pieces, in parallel: compile_c) and
    indexed. With the virtual machine backend or no compiler, ``build()`` itself."""
    usable = backend.backend() == "c" and backend.compiler() is not None
    if (name, usable) in _sets:
        return _sets[name, usable]
    found = _load_set(name) if usable else None
    if found is None:
        built = build()
        hot = [k for k in built.functions if k not in built.cold]
        cold = [k for k in built.functions if k in built.cold]
        compiled = backend.compiled_set([built[k] for k in hot], name, [built[k] for k in cold]) if usable else None
        found = built
        if compiled is not None:
            externals, library = compiled
            found = FunctionSet(dict(zip(hot + cold, externals)), built.meta, built.cold)
            _remember_set(name, built, library)
    _sets[name, usable] = found
    return found


def _read_entry(name: str) -> tuple:
    """(the index entry ``name`` an earlier process wrote, the cache folder's real path) under the folder's
    rules (private_dir: UnsafeCache is raised for a folder others could change), or (None, None)."""
    index = index_path(name)
    if not index.parent.is_dir():
        return None, None
    root = private_dir(index.parent.parent)
    data = read_checked(private_dir(root / index.parent.name) / index.name)
    return (None, None) if data is None else (json.loads(data), root)


def _write_entry(name: str, entry: dict) -> None:
    """Write the index entry ``name`` (owner-only, whole); a refused or failing write is skipped: the index
    only saves time, without it the next process rebuilds."""
    try:
        index = index_path(name)
        root = private_dir(index.parent.parent)
        write_private(private_dir(root / index.parent.name) / index.name, (json.dumps(entry) + "\n").encode())
    except (UnsafeCache, OSError):
        pass


def _load_set(name: str) -> FunctionSet | None:
    try:
        entry, root = _read_entry(name)
        if entry is None:
            return None
        library = root / entry["library"]
        if Path(entry["library"]).name != entry["library"] or entry.get("set") != name:
            return None

        def load(path):                          # through the verified open file itself (cache.load_verified)
            return {short: ca.external(c_name, path, {} if all(diff) else {"is_diff_in": diff})
                    for short, (c_name, diff) in entry["functions"].items()}
        functions = load_verified(library, load)
        if functions is None:
            return None
        return FunctionSet(functions, entry["meta"], tuple(entry.get("cold", ())))
    except (UnsafeCache, OSError, ValueError, KeyError, TypeError, RuntimeError):
        return None                              # build and compile as without the index


def _remember_set(name: str, built: FunctionSet, library: Path) -> None:
    _write_entry(name, {"set": name, "library": library.name, "model_version": model_version(), "meta": built.meta,
                        "cold": list(built.cold),
                        "functions": {k: [f.name(), [bool(d) for d in f.is_diff_in()]]
                                      for k, f in built.functions.items()}})


# --- sets kept as CasADi's serialised expression graphs, not compiled --------------------------------------
# Functions called a few hundred times a run (the linearisations of castor_casadi.stability.linear: a call
# costs 60-190 µs in CasADi's virtual machine, 60-80 µs compiled) gain little from C and would cost seconds of
# compiling per chair structure on a cold cache (the test suite meets 23 structures); what a warm process
# must not do is build the symbolic model. `serialized_set` keeps such a set in the index as the Functions'
# serialisation (`Function.serialize`, the expression graph; `Function.deserialize` takes 12 ms for the
# thesis chair's linearisation and 0.1 s for spring_castor's, against 0.3 s and 3.4 s to build them from
# the model), with its data, under the rules of the cache folder.

_graphs: dict = {}


def serialized_set(name: str, build) -> FunctionSet:
    """The FunctionSet `name` of this model version, its Functions in CasADi's virtual machine: loaded from
    the serialised graphs an earlier process wrote, else ``build()`` (and written for the next process).
    Anything missing, damaged or refused: ``build()``, as without the cache."""
    if name not in _graphs:
        found = _load_graphs(name)
        if found is None:
            found = build()
            _remember_graphs(name, found)
        _graphs[name] = found
    return _graphs[name]


def _graph_index(name: str) -> Path:
    return index_path(f"{name}_graphs")


def _load_graphs(name: str) -> FunctionSet | None:
    try:
        entry, _ = _read_entry(f"{name}_graphs")
        if entry is None or entry.get("set") != name or entry.get("model_version") != model_version():
            return None
        return FunctionSet({k: ca.Function.deserialize(text) for k, text in entry["graphs"].items()}, entry["meta"])
    except (UnsafeCache, OSError, ValueError, KeyError, TypeError, RuntimeError):
        return None                              # build as without the index


def _remember_graphs(name: str, built: FunctionSet) -> None:
    _write_entry(f"{name}_graphs", {"set": name, "model_version": model_version(), "meta": built.meta,
                                    "graphs": {k: f.serialize() for k, f in built.functions.items()}})
