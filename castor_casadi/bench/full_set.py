"""`castor-casadi bench`: the full EoM set in generated C against its peers, CPU time on one graph.

The full set (M_bar, C_q, f, Cqq_qd) of the uniform-motion model is evaluated on N states by

* the generated C: CasADi's serial map of the model's fused ``eom_set`` over the N states, compiled by
  `backend.compiled` (the loop over the states in C; the compile cache's build: `backend.cflags` and
  `castor_casadi.compiled.c_rewrite`, which evaluates the map's iterations in SIMD lanes), called once per batch
  through ``buffer()``; and, for reference, CasADi's C as written compiled with the portable flags
  (``-O2 -std=c99``, what generated/ is compiled with), CasADi's own map over the library (one call of the
  library per state), numpy-in calls and single Python calls (generated C, VM);
* the peers of `benchmark_peers` (sympy lambdify, symengine's LLVM Lambdify, PyDy's C in a batch loop),
  each on CasADi's own graph and on the independent sympy derivation.

Every case is timed in the same interleaved rounds (each round times every case once, so the machine's
load hits all alike) in CPU time of this thread (``time.thread_time``: every case runs single-threaded
here; wall time is listed beside it), median of ROUNDS rounds (``--quick``: --repeat), N = 10,000 states.
Ratios are peer / generated C, CPU time.
"""
from __future__ import annotations

import time

import casadi as ca
import numpy as np

from ..compiled import backend
from . import peers as benchmark_peers
from ..layout import Q as Q_LAYOUT
from ..parameters import Parameters

#: the number of generalized coordinates of the thesis chair (layout.Q)
N_Q = len(Q_LAYOUT)
#: the state at which the full set is evaluated (x_B, y_B, zeta_z, theta, delta, z_D) and its rates
Q_BENCH = np.array([0.1, -0.2, 0.3, 1.0, 0.4, -0.27])
QD_BENCH = np.array([0.8, 0.05, 0.4, 8.5, 0.3, 0.01])
#: interleaved rounds of the peer table (medians), at least
ROUNDS = 21
#: the goal: generated C / symengine's LLVM on the same graph, CPU time
GOAL_OVER_SYMENGINE = 0.9


def full_set_function() -> ca.Function:
    """(q, qd, p) -> (M_bar, C_q, f, Cqq_qd) of the uniform-motion model: the model's fused ``eom_set``
    (one SX Function, common subexpressions shared; castor_eom_set in generated/)."""
    from ..model import model
    return model("constraint")["eom_set"]


class Reference:
    """The CasADi VM's full set (flat, column-major) and the benchmark's states, for `benchmark_peers`."""

    def __init__(self, F: ca.Function, p: np.ndarray):
        self.F, self.p = F, p
        self.x0 = np.concatenate([Q_BENCH, QD_BENCH, p])

    def values(self, x):
        outs = self.F(x[:N_Q], x[N_Q:2 * N_Q], x[2 * N_Q:])
        return np.concatenate([o.full().ravel(order="F") for o in outs])

    def states(self, n):
        return benchmark_peers.states(Q_BENCH, QD_BENCH, self.p, n)


def _portable(F: ca.Function, n: int, rows: list):
    """CasADi's C of the serial map as written, compiled with backend.CFLAGS (a temporary library), as a
    `benchmark_peers.Peer`; None without a compiler or when that build fails."""
    import subprocess
    import tempfile
    from pathlib import Path
    if backend.backend() != "c" or backend.compiler() is None:
        return None
    f = F.map(n, "serial")
    with tempfile.TemporaryDirectory() as tmp:
        (Path(tmp) / f"{f.name()}.c").write_text(backend.c_source(f))
        try:
            subprocess.run([*backend.compiler(), *backend.CFLAGS, f"{f.name()}.c", "-o", "portable.so", "-lm"],
                           cwd=tmp, check=True, capture_output=True)
            ext = ca.external(f.name(), str(Path(tmp) / "portable.so"))
        except (OSError, subprocess.CalledProcessError, RuntimeError):
            return None
    return benchmark_peers._buffer_peer("generated_c_portable", lambda _: ext, F, rows)


def bench_full_set(params: Parameters, repeat: int, n_map: int, peers: bool, quick: bool = False) -> dict:
    """The generated C and its peers per state on n_map states (see the module's docstring)."""
    from .suite import _line, _ratio, fmt, interleaved
    rounds = repeat if quick else max(ROUNDS, repeat)
    print(f"Full set (M_bar, C_q, f, Cqq_qd), CPU time of this thread, medians of {rounds} interleaved rounds, "
          f"N = {n_map} states")
    p = params.to_vector()
    rows = [N_Q, N_Q, len(p)]
    F = full_set_function()
    t0 = time.process_time()
    Fc = backend.compiled(F)
    loop = benchmark_peers.c_loop_peer("generated_c_loop", F, rows)
    ref = Reference(F, p)
    X = ref.states(n_map)
    looped = loop.values(X)
    setup = time.process_time() - t0
    kind = "generated C" if Fc is not F else "CasADi VM (no compiled C available)"
    print(f"  (compiled backend: {kind}, {' '.join(backend.cflags())}; compile or cache load {setup:.1f} s CPU)")
    Q, QD, P = X[:N_Q], X[N_Q:2 * N_Q], X[2 * N_Q:]
    c = benchmark_peers.c_peer("generated_c", Fc, rows)
    want = ref.values(ref.x0)
    r = {"rounds": rounds, "n_states": n_map,
         "c_vs_vm": float(np.max(np.abs(c.values(ref.x0[:, None])[:, 0] - want)) / max(1.0, np.abs(want).max())),
         "c_loop_vs_map": float(np.max(np.abs(looped - c.values(X))))}   # the same C: bit for bit
    Fmap_c = Fc.map(n_map)
    cases = {"c_loop": (loop.prepare(X), n_map), "c_buffer": (c.prepare(X), n_map),
             "c_map_numpy": (lambda: Fmap_c(Q, QD, P), n_map),
             "c_call": (lambda: Fc(Q_BENCH, QD_BENCH, p), 1), "vm_call": (lambda: F(Q_BENCH, QD_BENCH, p), 1)}
    portable = None if quick else _portable(F, n_map, rows)
    if portable is not None:
        r["c_portable_vs_loop"] = float(np.max(np.abs(portable.values(X) - looped)))
        cases["c_loop_portable"] = (portable.prepare(X), n_map)
    r["peer_build"], r["peers_left_out"] = {}, {}
    if peers:
        timed, r["peer_build"], r["peers_left_out"] = benchmark_peers.build(n_map, ref, quick)
        cases.update({f"peer:{name}": case for name, case in timed.items()})
    wall, cpu = interleaved(cases, rounds)
    r.update({k: v for k, v in wall.items() if not k.startswith("peer:")})
    r.update({f"{k}_cpu": v for k, v in cpu.items() if not k.startswith("peer:")})
    r["peers"], r["peers_cpu"] = {}, {}
    _line("generated C, the loop over states in C (per state)", r["c_loop_cpu"], f"(wall {fmt(r['c_loop']).strip()})")
    if "c_loop_portable" in r:
        _line(f"the same C as CasADi wrote it, {' '.join(backend.CFLAGS[:1] + backend.CFLAGS[-1:])}",
              r["c_loop_portable_cpu"], f"(wall {fmt(r['c_loop_portable']).strip()}; differs from the cache's "
                                        f"build by {r['c_portable_vs_loop']:.1e})")
    _line("generated C, CasADi's map of the library (per state)", r["c_buffer_cpu"])
    _line("generated C, mapped from numpy (per state)", r["c_map_numpy_cpu"])
    _line("generated C, one Python call", r["c_call_cpu"])
    _line("CasADi VM, one Python call", r["vm_call_cpu"])
    for key in [k for k in cases if k.startswith("peer:")]:
        name = key[5:]
        note = f"(wall {fmt(wall[key]).strip()}; build {r['peer_build'][name]:.1f} s CPU)"
        if name == "c_of_sympy":
            r["c_of_sympy"], r["c_of_sympy_cpu"] = wall[key], cpu[key]
            _line("control: the sympy expressions as CasADi C", cpu[key], note)
        else:
            r["peers"][name], r["peers_cpu"][name] = wall[key], cpu[key]
            _line(f"peer {name} (per state)", cpu[key], note)
    for name, why in r["peers_left_out"].items():
        print(f"  peer {name} left out: {why}")
    print("  ratios (peer / generated C loop, per state, CPU time):")
    for name, t in r["peers_cpu"].items():
        _ratio(name, t / r["c_loop_cpu"])
    if "c_loop_portable" in r:
        _ratio("the portable build / the cache's build", r["c_loop_portable_cpu"] / r["c_loop_cpu"])
    _ratio("CasADi VM / C, one Python call", r["vm_call_cpu"] / r["c_call_cpu"])
    print(f"  agreement: max relative |C - VM| = {r['c_vs_vm']:.1e}, |C loop - C map| = {r['c_loop_vs_map']:.1e}; "
          f"every peer checked to {benchmark_peers.AGREE_TOL:.0e} before timing")
    return r
