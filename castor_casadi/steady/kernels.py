"""Compiled steady-state kernels: one point, and sweeps as compiled chunk loops.

Every steady state, alone or in a sweep, is the same computation (`equations.Equations.point`: Newton
from each castor's geometric start, the exact multiplier solve, the outputs of the output layout),
compiled to C once per model and `equations.Options` (`function_cache.cached`: found by model version in
a new process, which then builds no symbolic model) and called through ``Function.buffer()``: numpy
arrays are handed to the C as memory, with no conversion to CasADi matrices.

- one point: ``(p, branch) -> outputs``, into a preallocated per-thread array;
- a sweep: only the parameter rows that vary are passed, one array per row. A compiled chunk function
  ``(p_base, branch, v_1[1 x CHUNK], ..., v_r[1 x CHUNK]) -> (one 1 x CHUNK row per output)`` builds each
  point's parameter vector from the base vector inside the C; a CasADi thread map runs chunks in
  parallel on ``threads`` cores (default: the cores this process may use), each writing straight into
  the caller's output rows. The last partial chunk goes through a small padded scratch buffer.
  ``branch`` (one +-1 per castor: wheel behind or ahead of its stem at the start) is the same for
  every point of one call.

The memory a sweep needs beyond its inputs and outputs is a constant (the scratch of one chunk), not a
per-point cost.
"""
from __future__ import annotations

import functools
import hashlib
import os
import threading

import casadi as ca
import numpy as np

from .equations import BODY_POSE, Equations, Options, output_layout

#: points per compiled chunk call, and the most chunks one threaded call hands out
CHUNK = 64
MAX_CHUNKS_PER_CALL = 256


def default_threads() -> int:
    """The number of cores this process may run on (os.sched_getaffinity where the OS has it)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:                      # not on Linux
        return max(1, os.cpu_count() or 1)


def check_threads(threads) -> int:
    if threads is None:
        return default_threads()
    if isinstance(threads, bool) or not isinstance(threads, (int, np.integer)) or threads < 1:
        raise ValueError(f"threads = {threads!r}; allowed: a whole number >= 1 (default: the available "
                         f"cores, here {default_threads()})")
    return int(threads)


@functools.lru_cache(maxsize=None)
def equations(m, opts: Options | None = None) -> Equations:
    """The steady-state equations of chair model ``m`` with ``opts`` (default: `equations.options`)."""
    return Equations(m, opts)


@functools.lru_cache(maxsize=None)
def tag(key, opts: Options) -> str:
    """A short digest of the model (its target key) and the options: the kernels' names."""
    return hashlib.sha256(repr((key, opts)).encode()).hexdigest()[:12]


@functools.lru_cache(maxsize=None)
def out_layout(castors: tuple, wheels: tuple, load_mode: str, terms: bool):
    """The output layout of the kernels of a chair (from the names alone, no symbolic model)."""
    return output_layout(castors, wheels, BODY_POSE if load_mode == "springs" else (), terms)


#: a target of each target key: the kernels need its model, p layout and output layout, which depend on
#: the key alone (never on the values of p)
_TARGETS: dict = {}


def _target(key):
    return _TARGETS[key]


def _equations(key, opts: Options) -> Equations:
    t = _target(key)
    eq = equations(t.model, opts)
    if eq.out_layout.names != t.layout(opts).names:
        raise RuntimeError(f"steady state of {t.name}: the equations' outputs do not follow their layout")
    return eq


def _c_name(name: str) -> str:
    return name.replace(".", "_")


@functools.lru_cache(maxsize=None)
def _point_kernel(key, opts: Options) -> ca.Function:
    from ..compiled.function_cache import cached
    name = f"steady_point_{tag(key, opts)}"

    def build():
        f = _equations(key, opts).point()
        p, b = ca.SX.sym("p", f.size1_in(0)), ca.SX.sym("branch", f.size1_in(1))
        return ca.Function(name, [p, b], [f(p, b)], ["p", "branch"], ["out"], {"cse": True})
    return cached(name, build)


def point_kernel(t, opts: Options) -> ca.Function:
    """Compiled (p, branch) -> outputs (`Target.layout`) of target ``t`` (`target.Target`)."""
    _TARGETS.setdefault(t.key, t)
    return _point_kernel(t.key, opts)


@functools.lru_cache(maxsize=None)
def _chunk_kernel(key, opts: Options, rows: tuple) -> ca.Function:
    from ..compiled.function_cache import cached
    Lp = _target(key).roles.layout
    name = f"steady_chunk_{tag(key, opts)}_{'x'.join(str(i) for i in rows) or 'none'}"

    def build():
        eq = _equations(key, opts)
        f = eq.point()
        base, b = ca.SX.sym("p", len(Lp)), ca.SX.sym("branch", len(eq.castors))
        vs = [ca.SX.sym(_c_name(Lp.names[i])) for i in rows]
        p = ca.vertcat(*[vs[rows.index(i)] if i in rows else base[i] for i in range(len(Lp))])
        out = f(p, b)
        point = ca.Function("point", [base, b, *vs], [out[i] for i in range(out.numel())], {"cse": True})
        chunk = point.map(name, "serial", CHUNK, [0, 1], [])
        args = [ca.MX.sym("p_base", len(Lp)), ca.MX.sym("branch", len(eq.castors))]
        args += [ca.MX.sym(_c_name(Lp.names[i]), 1, CHUNK) for i in rows]
        return ca.Function(name, args, chunk(*args), ["p_base", "branch", *(_c_name(Lp.names[i]) for i in rows)],
                           [_c_name(n) for n in eq.out_layout.names])
    return cached(name, build)


def chunk_kernel(t, opts: Options, rows: tuple) -> ca.Function:
    """Compiled chunk loop over CHUNK points: (p_base, branch, v_row...) -> one 1 x CHUNK row per output."""
    _TARGETS.setdefault(t.key, t)
    return _chunk_kernel(t.key, opts, rows)


@functools.lru_cache(maxsize=64)
def _block(key, opts: Options, rows: tuple, chunks: int, threads: int) -> ca.Function:
    f = _chunk_kernel(key, opts, rows)
    if chunks == 1:
        return f
    if threads > 1:
        return f.map(f"block_{chunks}", "thread", chunks, [0, 1], [], {"max_num_threads": threads})
    return f.map(f"block_{chunks}", "serial", chunks, [0, 1], [])


_local = threading.local()


def solve_point(t, opts: Options, p: np.ndarray, branch) -> list:
    """The outputs of one point (a list of floats) for parameter vector ``p`` and start branches
    ``branch`` (a sequence of +-1, one per castor)."""
    try:
        cache = _local.points
    except AttributeError:
        cache = _local.points = {}
    entry = cache.get((t.key, opts))
    if entry is None:
        buf, run = point_kernel(t, opts).buffer()
        p_in, b_in = np.empty(len(t.roles.layout)), np.empty(len(t.roles.castors))
        out = np.empty(len(t.layout(opts)))
        buf.set_arg(0, memoryview(p_in))
        buf.set_arg(1, memoryview(b_in))
        buf.set_res(0, memoryview(out))
        entry = cache[(t.key, opts)] = (buf, run, p_in, b_in, out)      # buf kept alive with its run
    _, run, p_in, b_in, out = entry
    p_in[:] = p
    for i, sign in enumerate(branch):
        b_in[i] = sign
    run()
    return out.tolist()


def evaluate(t, opts: Options, base: np.ndarray, branch, rows: tuple, values: list, out: np.ndarray,
             threads: int) -> None:
    """All points of one branch pattern: ``values[k]`` holds p row ``rows[k]`` of every point, ``out``
    the outputs x n (C-ordered)."""
    _TARGETS.setdefault(t.key, t)
    run_chunks(lambda chunks: _block(t.key, opts, rows, chunks, threads),
               [base, np.asarray(branch, float)], values, out)


def run_chunks(block, fixed: list, values: list, out: np.ndarray) -> None:
    """Evaluate a chunk kernel over n points: ``block(chunks)`` is the kernel for ``chunks`` chunks of
    CHUNK points (``block(1)`` the chunk kernel), taking the ``fixed`` arrays (the same for every point:
    the base parameter vector, the branches) and then one 1 x CHUNK row per entry of ``values``
    (contiguous float arrays of one length n); its outputs are the rows of ``out`` (C-ordered, n columns)."""
    n = out.shape[1]
    fixed = [np.ascontiguousarray(a, float) for a in fixed]
    nf = len(fixed)
    start = 0
    while n - start >= CHUNK:
        chunks = min((n - start) // CHUNK, MAX_CHUNKS_PER_CALL)
        stop = start + chunks * CHUNK
        buf, run = block(chunks).buffer()
        for k, a in enumerate(fixed):
            buf.set_arg(k, memoryview(a))
        for k, v in enumerate(values):
            buf.set_arg(k + nf, memoryview(v[start:stop]))
        for j in range(out.shape[0]):
            buf.set_res(j, memoryview(out[j, start:stop]))
        run()
        start = stop
    if start < n:                                # the last partial chunk, padded with its last point
        m = n - start
        buf, run = block(1).buffer()
        scratch_in = np.empty((len(values), CHUNK))
        scratch_out = np.empty((out.shape[0], CHUNK))
        for k, a in enumerate(fixed):
            buf.set_arg(k, memoryview(a))
        for k, v in enumerate(values):
            scratch_in[k, :m] = v[start:]
            scratch_in[k, m:] = v[-1]
            buf.set_arg(k + nf, memoryview(scratch_in[k]))
        for j in range(out.shape[0]):
            buf.set_res(j, memoryview(scratch_out[j]))
        run()
        out[:, start:] = scratch_out[:, :m]
