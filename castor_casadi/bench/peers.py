"""Peers of the generated C for the full EoM set, for `castor-casadi bench` (printed figures, not tests).

The full set is (M_bar, C_q, f, C_qq q_dot) at a state (q, qd) for a parameter vector p. Every peer gets
N states in one call (a batch) and two expression graphs of the same quantities:

* ``same_graph``: CasADi's own graph of the model's ``eom_set`` (its SX algorithm), translated instruction
  by instruction into the peer's expressions (`casadi_graph`): the same operations as the generated C,
  up to the peer's own canonical forms;
* ``sympy``: the independent sympy derivation of `reference_sympy` (Lagrange route, exact rolling
  constraint), all entries of the four matrices.

Peers (``<peer>_<graph>``, `label_of`):

* ``lambdify``: ``sympy.lambdify(..., modules="numpy", cse=True)`` called once on N-vectors (numpy
  vectorised over states);
* ``symengine_llvm``: ``symengine.Lambdify(..., backend="llvm", cse=True)`` on an (N, 72) array: LLVM's
  JIT at its default opt_level 3 for this CPU (it contracts a*b+c to FMA; ``symengine_lambda`` when
  symengine was built without LLVM);
* ``pydy_cython_batch``: the C of PyDy's code generator (``pydy.codegen.c_code.CMatrixGenerator``, the C
  that ``CythonMatrixGenerator`` wraps for one state) with a loop over the N states in C around it,
  compiled with the compile cache's flags and called once per batch.

The generated C (the model's fused ``eom_set``) is timed as CasADi's serial map over the N states
(``F.map(N, "serial")``, compiled by `backend.compiled`: the loop in C), called through
``Function.buffer()`` on preallocated arrays: no Python per state, no conversion; each peer, likewise,
gets its input prepared in its own layout outside the timing. As a control, the sympy expressions
translated to CasADi and compiled the same way (``c_of_sympy``) show how much of a difference is the
derivation rather than the code generator.

A peer that cannot run here (package missing, no compiler) is left out with a one-line reason. Every
peer's values are checked against the CasADi VM at the first state before it is timed.
"""
from __future__ import annotations

import ctypes
import functools
import os
import subprocess
import tempfile
import time
from pathlib import Path

import casadi as ca
import numpy as np

from ..compiled import backend
from ..layout import Q as Q_LAYOUT

#: the number of generalized coordinates of the thesis chair (layout.Q)
N_Q = len(Q_LAYOUT)
#: the four matrices of the full set, in the order of `benchmarks.FULL_SET`
MATRICES = ("M_bar", "C_q", "f", "Cqq_qd")
AGREE_TOL = 1e-9
GRAPHS = ("same_graph", "sympy")
#: peers built in --quick (the others take seconds to build: the sympy derivation alone takes 12 s, PyDy's
#: C and the compiled control a few)
QUICK_PEERS = ("lambdify_same_graph", "symengine_llvm_same_graph")


def states(q, qd, p, n: int, seed: int = 20261215) -> np.ndarray:
    """(N_Q + N_Q + n_p, n) distinct states near (q, qd) for the parameter vector p (p itself repeated)."""
    rng = np.random.default_rng(seed)
    X = np.empty((2 * N_Q + len(p), n))
    X[:N_Q] = np.asarray(q)[:, None] + rng.uniform(-0.05, 0.05, (N_Q, n))
    X[N_Q:2 * N_Q] = np.asarray(qd)[:, None] + rng.uniform(-0.05, 0.05, (N_Q, n))
    X[2 * N_Q:] = np.asarray(p)[:, None]
    return X


def casadi_graph(F: ca.Function, module):
    """The SX algorithm of F, instruction by instruction, as expressions of ``module`` (sympy or symengine):
    (the input symbols, inputs after each other; the matrices of the outputs, dense, zeros where F's
    outputs are structurally zero)."""
    ins = [[module.Symbol(f"x{i}_{j}") for j in range(F.nnz_in(i))] for i in range(F.n_in())]
    unary = {ca.OP_NEG: lambda a: -a, ca.OP_SQ: lambda a: a * a, ca.OP_SQRT: module.sqrt,
             ca.OP_TWICE: lambda a: 2 * a, ca.OP_SIN: module.sin, ca.OP_COS: module.cos, ca.OP_SIGN: module.sign}
    binary = {ca.OP_ADD: lambda a, b: a + b, ca.OP_SUB: lambda a, b: a - b, ca.OP_MUL: lambda a, b: a * b,
              ca.OP_DIV: lambda a, b: a / b}
    work, outs = {}, [[0] * F.nnz_out(i) for i in range(F.n_out())]
    for k in range(F.n_instructions()):
        op, i, o = F.instruction_id(k), F.instruction_input(k), F.instruction_output(k)
        if op == ca.OP_INPUT:
            work[o[0]] = ins[i[0]][i[1]]
        elif op == ca.OP_OUTPUT:
            outs[o[0]][o[1]] = work[i[0]]
        elif op == ca.OP_CONST:
            work[o[0]] = module.Float(F.instruction_constant(k))
        elif op in unary:
            work[o[0]] = unary[op](work[i[0]])
        elif op in binary:
            work[o[0]] = binary[op](work[i[0]], work[i[1]])
        else:
            raise ValueError(f"casadi_graph: operation {op} of {F.name()} is not translated")
    mats = []
    for j in range(F.n_out()):
        sp_ = F.sparsity_out(j)
        dense = [module.Integer(0)] * sp_.numel()
        for nz, at in enumerate(sp_.find()):
            dense[at] = outs[j][nz]
        mats.append(module.Matrix(sp_.size2(), sp_.size1(), dense).T)      # column-major entries
    return [s for row in ins for s in row], mats


class Peer:
    """One way of evaluating the full set on N states: ``prepare(X)`` puts the (72, N) states into the
    peer's own input layout (outside the timing), ``run(prepared)`` evaluates them (timed), ``values(X)``
    returns the flat column-major full set at the states (72, N) -> (n_values, N) for the check."""

    def __init__(self, label, prepare, run, values):
        self.label, self.prepare, self.run, self.values = label, prepare, run, values


def _graph(name: str, module_name: str):
    """(arguments, matrices) of graph ``name`` for sympy or symengine."""
    import sympy as sp
    if name == "sympy":
        from .reference_sympy import derivation
        d = derivation("constraint")
        args, mats = d.q + d.qd + d.p, [getattr(d, m) for m in MATRICES]
        if module_name == "symengine":
            import symengine as se
            return [se.sympify(a) for a in args], [se.sympify(M) for M in mats]
        return args, mats
    from .full_set import full_set_function
    module = sp if module_name == "sympy" else __import__("symengine")
    return casadi_graph(full_set_function(), module)


def build(n: int, reference, quick: bool = False) -> tuple[dict, dict, dict]:
    """Build and check every peer on both graphs, and prepare its input for n states. ``reference`` has
    ``x0`` (one state, 72 values), ``values(x)`` (the CasADi VM's full set there, flat column-major) and
    ``states(n)`` ((72, n) states). ``quick`` leaves out the builds that take seconds (QUICK_PEERS only, the
    control left out). Returns ({peer: (fn, n)} to time, where fn() evaluates the n states, build seconds
    by peer, one-line reason by peer left out)."""
    timed, builds, skipped = {}, {}, {}
    X = reference.states(n)
    makers = {"lambdify": _lambdify, "symengine_llvm": _symengine, "pydy_cython_batch": _pydy}
    jobs = [(label_of(peer, graph), make, graph) for graph in GRAPHS for peer, make in makers.items()]
    jobs.append(("c_of_sympy", _c_of_sympy, "sympy"))
    for label, make, graph in jobs:
        if quick and label not in QUICK_PEERS:
            skipped[label] = "left out in --quick (its build takes seconds)"
            continue
        t0 = time.process_time()
        try:
            peer = make(label, graph)
        except ImportError as exc:
            skipped[label] = f"not installed ({exc.name or exc}): pip install 'castor_casadi[bench]'"
            continue
        except Exception as exc:                 # a peer that fails to build is reported, not fatal
            skipped[label] = f"build failed: {type(exc).__name__}: {' '.join(str(exc).split())[:160]}"
            continue
        builds[peer.label] = time.process_time() - t0
        got = np.asarray(peer.values(reference.x0[:, None]), float)[:, 0]
        ref = reference.values(reference.x0)
        err = float(np.max(np.abs(got - ref)) / max(1.0, np.abs(ref).max()))
        if not err <= AGREE_TOL:
            skipped[peer.label] = f"disagrees with the CasADi VM: max relative difference {err:.1e}"
            continue
        timed[peer.label] = (functools.partial(peer.run, peer.prepare(X)), n)
    return timed, builds, skipped


def label_of(peer: str, graph: str) -> str:
    """``<peer>_<graph>``; PyDy's on CasADi's graph is plain ``pydy_cython_batch``."""
    return peer if (peer, graph) == ("pydy_cython_batch", "same_graph") else f"{peer}_{graph}"


def _flat(mats) -> list:
    """The entries of the matrices, column-major (as CasADi stores dense)."""
    return [M[i, j] for M in mats for j in range(M.shape[1]) for i in range(M.shape[0])]


def _lambdify(label: str, graph: str) -> Peer:
    import sympy as sp
    args, mats = _graph(graph, "sympy")
    exprs = _flat(mats)
    fn = sp.lambdify(args, exprs, modules="numpy", cse=True)

    def values(X):
        out = np.empty((len(exprs), X.shape[1]))
        for i, v in enumerate(fn(*X)):             # constants come back as scalars: broadcast
            out[i] = v
        return out
    return Peer(label, lambda X: list(X), lambda rows: fn(*rows), values)


def _symengine(label: str, graph: str) -> Peer:
    import symengine as se
    args, mats = _graph(graph, "symengine")
    exprs = _flat(mats)
    try:
        fn = se.Lambdify(args, exprs, backend="llvm", cse=True)
    except (TypeError, ValueError, RuntimeError):       # symengine built without LLVM
        fn, label = se.Lambdify(args, exprs, cse=True), label.replace("symengine_llvm", "symengine_lambda")
    return Peer(label, lambda X: np.ascontiguousarray(X.T), fn, lambda X: fn(np.ascontiguousarray(X.T)).T)


_BATCH = """#include "{prefix}.h"
void {prefix}_batch(long n, double* in0, double* in1, double* in2, {outs}) {{
  long k;
  for (k = 0; k < n; ++k)
    evaluate(in0 + k * {n0}, in1 + k * {n1}, in2 + k * {n2}, {calls});
}}
"""


def _pydy(label: str, graph: str) -> Peer:
    from pydy.codegen.c_code import CMatrixGenerator
    if backend.compiler() is None:
        raise RuntimeError("no C compiler for PyDy's C")
    args, mats = _graph(graph, "sympy")
    groups = [args[:N_Q], args[N_Q:2 * N_Q], args[2 * N_Q:]]
    prefix = f"castor_pydy_{graph}_{os.getpid()}"
    header, source = CMatrixGenerator(groups, mats).doprint(prefix=prefix)
    sizes = [M.shape[0] * M.shape[1] for M in mats]
    batch = _BATCH.format(prefix=prefix, n0=len(groups[0]), n1=len(groups[1]), n2=len(groups[2]),
                          outs=", ".join(f"double* out{i}" for i in range(len(mats))),
                          calls=", ".join(f"out{i} + k * {m}" for i, m in enumerate(sizes)))
    with tempfile.TemporaryDirectory() as tmp:
        for name, text in ((f"{prefix}.h", header), (f"{prefix}.c", source), ("batch.c", batch)):
            (Path(tmp) / name).write_text(text)
        flags = [a for a in backend.cflags() if a not in ("-std=c99",)]      # PyDy's C declares in loops
        subprocess.run([*backend.compiler(), *flags, f"{prefix}.c", "batch.c", "-o", "pydy.so", "-lm"], cwd=tmp,
                       check=True, capture_output=True, text=True)
        lib = ctypes.CDLL(str(Path(tmp) / "pydy.so"))        # loaded: the file may go
    fn = getattr(lib, f"{prefix}_batch")
    fn.restype = None
    pointer = ctypes.c_void_p

    def prepare(X):
        n = X.shape[1]
        ins = [np.ascontiguousarray(X[a:b].T) for a, b in ((0, N_Q), (N_Q, 2 * N_Q), (2 * N_Q, X.shape[0]))]
        outs = [np.empty((n, m)) for m in sizes]
        call = [ctypes.c_long(n), *(pointer(a.ctypes.data) for a in ins + outs)]
        return ins, outs, call

    def run(prepared):
        fn(*prepared[2])

    def values(X):
        _, outs, call = prepare(X)
        fn(*call)                                   # row-major matrices per state -> column-major
        return np.vstack([o.reshape(X.shape[1], *M.shape).transpose(2, 1, 0).reshape(-1, X.shape[1])
                          for o, M in zip(outs, mats)])
    return Peer(label, prepare, run, values)


def _c_of_sympy(label: str, graph: str) -> Peer:
    """The sympy expressions translated to CasADi SX and compiled like the model (a control, not a peer)."""
    import sympy as sp
    if backend.backend() == "vm" or backend.compiler() is None:
        raise RuntimeError("no compiled C backend")
    args, mats = _graph("sympy", "sympy")
    sgn = sp.Function("casadi_sign")
    funcs = {"sin": ca.sin, "cos": ca.cos, "sqrt": ca.sqrt, "casadi_sign": ca.sign}
    lam = sp.lambdify(args, [e.replace(sp.sign, sgn) for e in _flat(mats)], modules=[funcs], cse=True)
    x = ca.SX.sym("x", len(args))
    F = ca.Function("bench_full_set_sympy", [x], [ca.vertcat(*[ca.SX(e) for e in lam(*ca.vertsplit(x))])],
                    {"cse": True})
    return c_loop_peer("c_of_sympy", F, [len(args)])


def c_peer(label: str, F: ca.Function, rows: list) -> Peer:
    """A compiled Function of inputs with ``rows`` values each (stacked in X), mapped over the N states
    by CasADi (one call of the library per state) and called through ``buffer()`` on preallocated
    column-major arrays: only the evaluation is timed."""
    return _buffer_peer(label, lambda n: F.map(n), F, rows)


def map_in_c(F: ca.Function, n: int) -> ca.Function:
    """F over n states as one compiled Function: CasADi's serial map, whose generated C is a loop in C
    around F's generated code (inputs and outputs stacked column by column, one state after the other)."""
    return backend.compiled(F.map(n, "serial"))


def c_loop_peer(label: str, F: ca.Function, rows: list) -> Peer:
    """Like `c_peer`, with the loop over the N states in the generated C (`map_in_c`, compiled once per N)."""
    return _buffer_peer(label, lambda n: map_in_c(F, n), F, rows)


def _buffer_peer(label: str, mapped, F: ca.Function, rows: list) -> Peer:
    splits = np.cumsum(rows)[:-1]
    cache = {}

    def buffers(n):
        if n not in cache:
            Fm = mapped(n)
            buf, trigger = Fm.buffer()
            ins = [np.empty(Fm.sparsity_in(i).nnz()) for i in range(Fm.n_in())]
            outs = [np.empty(Fm.sparsity_out(i).nnz()) for i in range(Fm.n_out())]
            for i, a in enumerate(ins):
                buf.set_arg(i, memoryview(a))
            for i, a in enumerate(outs):
                buf.set_res(i, memoryview(a))
            cache[n] = (buf, trigger, ins, outs)
        return cache[n]

    def prepare(X):
        buf, trigger, ins, outs = buffers(X.shape[1])
        for a, part in zip(ins, np.split(X, splits, axis=0)):
            a[:] = part.ravel(order="F")

        def fire():
            trigger()
        fire.buffers = cache[X.shape[1]]            # the buffer must outlive the Peer
        return fire

    def values(X):
        n = X.shape[1]
        prepare(X)()
        cols = []
        for i in range(F.n_out()):
            sp_ = F.sparsity_out(i)
            dense = np.zeros((sp_.numel(), n))
            dense[np.array(sp_.find(), int)] = buffers(n)[3][i].reshape(n, -1).T
            cols.append(dense)
        return np.vstack(cols)
    return Peer(label, prepare, lambda trigger: trigger(), values)
