"""Same-run timings of the steady-state layer, for `castor-casadi bench` and docs/performance.md: the
thesis chair's compiled kernel against its sweep and single solve (`steady_timings`), and a chair's
sweep against the thesis chair's (`chair_sweep_timings`). Figures, never tests."""
from __future__ import annotations

import statistics
import time

import numpy as np

from . import kernels


def steady_timings(params=None, n_sweep: int = 10_000, repeat: int = 15, threads=None) -> dict:
    """Medians of ``repeat`` interleaved runs, seconds: the compiled kernel's own cost per point (its
    chunk loop on one thread, "kernel": the kernel that the thesis binding's sweeps and solves run), a
    point of a ``n_sweep``-point curvature sweep by `steady_state.sweep` ("sweep" on ``threads``, default
    all cores; "sweep_1_thread"), one `steady_state.solve_steady` call, their ratios to the kernel (wall
    time; ``*_cpu``: this thread's CPU time, robust on a shared machine), and the sweep's memory per point
    beyond its outputs and beyond everything it returns (tracemalloc peak of numpy's allocations)."""
    import tracemalloc

    from ..parameters import Parameters
    from .thesis import OUT_NAMES, solve_steady, sweep
    from .thesis import kernel_options, target
    params = Parameters.table_ii(phi_x=0.1) if params is None else params
    threads = kernels.check_threads(threads)
    kappa = np.linspace(-1, 1, n_sweep)

    t, opts = target(params), kernel_options("multibody")
    base = t.p.copy()
    rows = (t.roles.layout.index("kappa"),)
    chunks = max(1, n_sweep // kernels.CHUNK)
    chunk = kernels.chunk_kernel(t, opts, rows)
    block = kernels._block(t.key, opts, rows, chunks, 1)
    buf, run = block.buffer()
    k = np.ascontiguousarray(kappa[:chunks * kernels.CHUNK])
    branch = np.ones(len(t.castors))
    outs = np.empty((chunk.n_out(), k.size))
    buf.set_arg(0, memoryview(base))
    buf.set_arg(1, memoryview(branch))
    buf.set_arg(2, memoryview(k))
    for j in range(chunk.n_out()):
        buf.set_res(j, memoryview(outs[j]))
    calls = 1000
    cases = {"kernel": (run, k.size),
             "sweep": (lambda: sweep(params, kappa=kappa, threads=threads), n_sweep),
             "sweep_1_thread": (lambda: sweep(params, kappa=kappa, threads=1), n_sweep),
             "solve_steady": (lambda: [solve_steady(params, 0.5) for _ in range(calls)], calls)}
    wall = {name: [] for name in cases}
    cpu = {name: [] for name in cases}
    for fn, _ in cases.values():
        fn()                                            # warm: compile, caches
    for _ in range(repeat):                             # interleaved: a shared machine's load hits all alike
        for name, (fn, per) in cases.items():
            c0, t0 = time.thread_time(), time.perf_counter()
            fn()
            wall[name].append((time.perf_counter() - t0) / per)
            cpu[name].append((time.thread_time() - c0) / per)
    r = {"n_sweep": n_sweep, "threads": threads, "cores": kernels.default_threads(), "repeat": repeat}
    r.update({name: statistics.median(v) for name, v in wall.items()})
    # CPU time of this thread: not inflated when other processes share the cores (single-thread cases)
    r.update({f"{name}_cpu": statistics.median(v) for name, v in cpu.items() if name != "sweep"})
    r["sweep_over_kernel"] = r["sweep"] / r["kernel"]
    r["sweep_1_thread_over_kernel"] = r["sweep_1_thread"] / r["kernel"]
    r["solve_over_kernel"] = r["solve_steady"] / r["kernel"]
    r["sweep_1_thread_over_kernel_cpu"] = r["sweep_1_thread_cpu"] / r["kernel_cpu"]
    r["solve_over_kernel_cpu"] = r["solve_steady_cpu"] / r["kernel_cpu"]
    tracemalloc.start()
    try:
        out = sweep(params, kappa=kappa, threads=threads)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    outputs = sum(out[name].nbytes for name in OUT_NAMES)
    r["sweep_bytes_per_point_beyond_outputs"] = (peak - outputs) / n_sweep
    returned = {id(v): v for v in out.values()}              # eigenvalue is stability: count once
    r["sweep_bytes_per_point_beyond_all_returned"] = (peak - sum(v.nbytes for v in returned.values())) / n_sweep
    return r


def chair_sweep_timings(params=None, chair: str = "four_wheel", n_sweep: int = 10_000, repeat: int = 7) -> dict:
    """CPU time of this thread per point of a one-thread curvature sweep (kappa from -1 to 1 1/m): the
    built-in ``chair`` by `castor_casadi.steady.sweep` and the thesis chair ``params`` (default Table II
    with phi_x = 0.1 rad) by the thesis binding `steady_state.sweep`; medians of ``repeat`` interleaved
    runs after one warm-up each (compiled kernels, caches), and their ratio."""
    from ..chair import builtin
    from ..parameters import Parameters
    from .thesis import sweep as thesis_sweep
    from .sweep import sweep
    params = Parameters.table_ii(phi_x=0.1) if params is None else params
    target = builtin(chair)
    kappa = np.linspace(-1, 1, n_sweep)
    cases = {"chair": lambda: sweep(target, kappa=kappa, threads=1),
             "thesis": lambda: thesis_sweep(params, kappa=kappa, threads=1)}
    cpu = {name: [] for name in cases}
    for fn in cases.values():
        fn()
    for _ in range(repeat):
        for name, fn in cases.items():
            c0 = time.thread_time()
            fn()
            cpu[name].append((time.thread_time() - c0) / n_sweep)
    chair_s, thesis_s = statistics.median(cpu["chair"]), statistics.median(cpu["thesis"])
    return {"chair": chair, "n_sweep": n_sweep, "repeat": repeat, "chair_sweep_point_s": chair_s,
            "thesis_sweep_point_s": thesis_s, "chair_over_thesis": chair_s / thesis_s}
