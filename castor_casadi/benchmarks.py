"""Benchmarks behind `castor-casadi bench`: how fast the model evaluates (not tests; medians of repeats).

Full set: M_bar, C_q, f and C_qq q_dot at one state, evaluated by (a) generated C compiled through
`backend.compiled`, (b) CasADi's virtual machine and (c) the independent sympy derivation lambdified to
numpy (`reference_sympy.reference_functions`). The C and the VM are timed as one Python call, as a
mapped Function over N states (`Function.map(N)`, divided by N: no Python call per state, but the
numpy-to-CasADi conversion of N states is included), and "in C": N distinct states generated inside one
compiled Function whose outputs are summed, so that only the evaluation itself is timed. lambdify is
four numpy calls.

Optimiser: the default design problem of `optimise.optimise()` (multi-start included).

Steady state: one `steady_state.solve_steady` call, a `steady_state.sweep` over 10,000 curvatures (per
point), and the thesis's method, integrating the multibody model until |delta_dot| < 0.01 rad/s
(`simulation.simulate`) for a handful of curvatures (per point).

All in one process and one run; every figure is the median over --repeat repeats (the machine may be
shared, so single figures are noisy). Timings are printed, never asserted.
"""
from __future__ import annotations

import contextlib
import os
import statistics
import time

import casadi as ca
import numpy as np

from . import backend
from .model import model
from .parameters import Parameters

#: The state at which the full set is evaluated (x_B, y_B, zeta_z, theta, delta, z_D) and its rates.
Q_BENCH = np.array([0.1, -0.2, 0.3, 1.0, 0.4, -0.27])
QD_BENCH = np.array([0.8, 0.05, 0.4, 8.5, 0.3, 0.01])
FULL_SET = ("M_bar", "C_q", "f", "Cqq_qd")


def per_call(fn, repeat: int, min_time: float = 0.02) -> float:
    """Median seconds per call of fn() over `repeat` repeats of a loop that lasts >= min_time."""
    fn()                                    # warm-up (and first-call costs) outside the timing
    loops, elapsed = 1, 0.0
    while True:
        t0 = time.perf_counter()
        for _ in range(loops):
            fn()
        elapsed = time.perf_counter() - t0
        if elapsed >= min_time or loops >= 1 << 20:
            break
        loops *= 2 if elapsed == 0 else max(2, min(10, int(1.5 * min_time / elapsed) + 1))
    times = [elapsed / loops]
    for _ in range(repeat - 1):
        t0 = time.perf_counter()
        for _ in range(loops):
            fn()
        times.append((time.perf_counter() - t0) / loops)
    return statistics.median(times)


def once(fn, repeat: int) -> float:
    """Median seconds of single calls (for calls that take long by themselves)."""
    fn()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def fmt(seconds: float) -> str:
    if seconds < 1e-3:
        return f"{seconds * 1e6:10.3f} us"
    if seconds < 1:
        return f"{seconds * 1e3:10.3f} ms"
    return f"{seconds:10.3f} s "


def full_set_function() -> ca.Function:
    """(q, qd, p) -> (M_bar, C_q, f, Cqq_qd) of the uniform-motion model, one SX Function."""
    m = model("constraint")
    q, qd, p = m.q, m.qd, m.p
    outs = [m["M_bar"](q, p), m["C_q"](q, p), m["f"](q, qd, p), m["Cqq_qd"](q, qd, p)]
    return ca.Function("bench_full_set", [q, qd, p], outs, ["q", "qd", "p"], list(FULL_SET), {"cse": True})


def in_c_function(F: ca.Function, n: int) -> ca.Function:
    """F at n distinct states made inside the Function (q plus a tiny offset per state, so that nothing
    can be hoisted out of the loop), outputs summed: compiled, it times the evaluation alone."""
    q, qd, p = (ca.MX.sym(name, F.size1_in(i)) for i, name in enumerate(("q", "qd", "p")))
    offsets = ca.repmat(ca.DM(np.linspace(0.0, 1e-9, n)).T, q.numel(), 1)
    outs = F.map(n, "serial")(ca.repmat(q, 1, n) + offsets, ca.repmat(qd, 1, n), ca.repmat(p, 1, n))
    return ca.Function(f"{F.name()}_in_c", [q, qd, p], [ca.sum2(o) for o in outs])


def _line(label: str, seconds: float, note: str = "") -> None:
    print(f"  {label:<46}{fmt(seconds)}{('   ' + note) if note else ''}")


def bench_full_set(params: Parameters, repeat: int, n_map: int, use_sympy: bool) -> dict:
    print(f"Full set (M_bar, C_q, f, Cqq_qd) at one state, medians of {repeat} repeats")
    p = params.to_vector()
    F = full_set_function()
    t0 = time.perf_counter()
    Fc = backend.compiled(F)
    Fmap = F.map(n_map)
    Fmap_c = backend.compiled(Fmap)
    Fin = in_c_function(F, n_map)
    Fin_c = backend.compiled(Fin)
    setup = time.perf_counter() - t0
    kind = "generated C" if Fc is not F else "CasADi VM (no compiled C available)"
    print(f"  (compiled backend: {kind}; compile or cache load {setup:.1f} s; mapped over N = {n_map})")
    Q = np.tile(Q_BENCH[:, None], n_map)
    QD = np.tile(QD_BENCH[:, None], n_map)
    P = np.tile(p[:, None], n_map)
    r = {}
    r["c_in_c"] = per_call(lambda: Fin_c(Q_BENCH, QD_BENCH, p), repeat) / n_map
    r["vm_in_c"] = per_call(lambda: Fin(Q_BENCH, QD_BENCH, p), repeat) / n_map
    r["c_map"] = per_call(lambda: Fmap_c(Q, QD, P), repeat) / n_map
    r["c_call"] = per_call(lambda: Fc(Q_BENCH, QD_BENCH, p), repeat)
    dm = [ca.DM(Q_BENCH), ca.DM(QD_BENCH), ca.DM(p)]
    r["c_call_dm"] = per_call(lambda: Fc(*dm), repeat)
    r["vm_map"] = per_call(lambda: Fmap(Q, QD, P), repeat) / n_map
    r["vm_call"] = per_call(lambda: F(Q_BENCH, QD_BENCH, p), repeat)
    r["vm_call_dm"] = per_call(lambda: F(*dm), repeat)
    _line("generated C, in C (per state)", r["c_in_c"])
    _line("generated C, mapped (per state)", r["c_map"])
    _line("generated C, one Python call (numpy in)", r["c_call"])
    _line("generated C, one Python call (DM in)", r["c_call_dm"])
    _line("CasADi VM, in the VM (per state)", r["vm_in_c"])
    _line("CasADi VM, mapped (per state)", r["vm_map"])
    _line("CasADi VM, one Python call (numpy in)", r["vm_call"])
    _line("CasADi VM, one Python call (DM in)", r["vm_call_dm"])
    ref = _reference() if use_sympy else None
    if ref is None:
        print("  sympy lambdify numpy                          skipped" if not use_sympy else
              "  sympy lambdify numpy                          not available")
    else:
        funs, build = ref
        args = {"M_bar": (Q_BENCH, p), "C_q": (Q_BENCH, p), "f": (Q_BENCH, QD_BENCH, p),
                "Cqq_qd": (Q_BENCH, QD_BENCH, p)}

        def lamb():
            return [funs[name](*args[name]) for name in FULL_SET]

        r["sympy_call"] = per_call(lamb, repeat)
        _line("sympy lambdify numpy (four calls)", r["sympy_call"], f"(build {build:.1f} s)")
        vm = [x.full() for x in F(Q_BENCH, QD_BENCH, p)]
        diff = max(float(np.max(np.abs(np.asarray(a, float).reshape(b.shape) - b)) / max(1.0, np.abs(b).max()))
                   for a, b in zip(lamb(), vm))
        r["sympy_vs_vm"] = diff
    c = [x.full() for x in Fc(Q_BENCH, QD_BENCH, p)]
    vm = [x.full() for x in F(Q_BENCH, QD_BENCH, p)]
    r["c_vs_vm"] = max(float(np.max(np.abs(a - b)) / max(1.0, np.abs(b).max())) for a, b in zip(c, vm))
    print("  ratios (slower / faster):")
    print(f"    VM / C, in C per state           {r['vm_in_c'] / r['c_in_c']:9.1f}")
    print(f"    VM / C, mapped per state         {r['vm_map'] / r['c_map']:9.1f}")
    print(f"    VM / C, one Python call (numpy)  {r['vm_call'] / r['c_call']:9.1f}")
    print(f"    VM / C, one Python call (DM)     {r['vm_call_dm'] / r['c_call_dm']:9.1f}")
    if "sympy_call" in r:
        print(f"    lambdify / C, in C per state     {r['sympy_call'] / r['c_in_c']:9.1f}")
        print(f"    lambdify / C, mapped per state   {r['sympy_call'] / r['c_map']:9.1f}")
        print(f"    lambdify / C, one Python call    {r['sympy_call'] / r['c_call']:9.1f}")
        print(f"    lambdify / VM, one Python call   {r['sympy_call'] / r['vm_call']:9.1f}")
    agree = f"  agreement: max relative |C - VM| = {r['c_vs_vm']:.1e}"
    if "sympy_vs_vm" in r:
        agree += f", |lambdify - VM| = {r['sympy_vs_vm']:.1e}"
    print(agree)
    return r


def _reference():
    try:
        from .reference_sympy import reference_functions
    except ImportError as exc:                  # written by another engineer; optional here
        print(f"  (castor_casadi.reference_sympy not importable: {exc})")
        return None
    t0 = time.perf_counter()
    funs = reference_functions("constraint")
    return funs, time.perf_counter() - t0


def bench_steady(params: Parameters, repeat: int, n_sweep: int, r_turns) -> dict:
    from .simulation import simulate
    from .steady_state import solve_steady, sweep
    print(f"Steady state, medians of {repeat} repeats")
    kappa = np.linspace(-1, 1, n_sweep)
    r = {}
    r["single"] = per_call(lambda: solve_steady(params), repeat)
    r["sweep"] = once(lambda: sweep(params, kappa=kappa), repeat) / n_sweep
    sims = []
    steps = []
    for r_turn in r_turns:
        design = params.with_(r_turn=r_turn)
        sims.append(once(lambda: simulate(design, delta_dot_tol=0.01), max(1, repeat // 2)))
        res = simulate(design, delta_dot_tol=0.01)
        steps.append((r_turn, res.t[-1], res.reached_steady))
    r["simulate"] = statistics.median(sims)
    _line("solve_steady, one call (per point)", r["single"])
    _line(f"sweep over {n_sweep} curvatures (per point)", r["sweep"])
    _line("integrate to |delta_dot| < 0.01 rad/s (per point)", r["simulate"],
          f"(simulate, {len(r_turns)} curvatures)")
    for (r_turn, t_end, ok), t in zip(steps, sims):
        print(f"    r_turn = {r_turn:6g} m: {fmt(t).strip()}, steady at t = {t_end:.2f} s"
              + ("" if ok else " (NOT reached)"))
    print("  ratios (slower / faster):")
    print(f"    integrate / sweep per point      {r['simulate'] / r['sweep']:9.0f}")
    print(f"    integrate / one solve_steady     {r['simulate'] / r['single']:9.1f}")
    print(f"    one solve_steady / sweep point   {r['single'] / r['sweep']:9.1f}")
    return r


@contextlib.contextmanager
def _backend(name: str):
    """CASTOR_CASADI_BACKEND = name while building a Simulator."""
    old = os.environ.get("CASTOR_CASADI_BACKEND")
    os.environ["CASTOR_CASADI_BACKEND"] = name
    try:
        yield
    finally:
        if old is None:
            del os.environ["CASTOR_CASADI_BACKEND"]
        else:
            os.environ["CASTOR_CASADI_BACKEND"] = old


def bench_integrator(params: Parameters, repeat: int) -> dict:
    """Simulator.run to steady state with CVODES on compiled C (ODE and Jacobian) and on the VM."""
    from .simulation import Simulator
    print(f"Simulation integrator (CVODES, Simulator.run to |delta_dot| < 0.01 rad/s), medians of {repeat} "
          "repeats")
    r = {}
    for name in ("c", "vm"):
        t0 = time.perf_counter()
        with _backend(name):
            sim = Simulator()
        build = time.perf_counter() - t0
        r[name] = once(lambda: sim.run(params, delta_dot_tol=0.01), repeat)
        label = "ODE + Jacobian in generated C" if sim.backend == "c" else "ODE + Jacobian in the CasADi VM"
        _line(label, r[name], f"(Simulator build {build:.1f} s)")
    print(f"  ratio VM / C                       {r['vm'] / r['c']:9.1f}")
    return r


def bench_optimiser(repeat: int) -> dict:
    """The default problem of `optimise.optimise()`: phi_x, phi_y, sigma and one b_P, both surfaces."""
    from .optimise import optimise
    print(f"Optimiser (default problem, multi-start included), medians of {repeat} repeats")
    t0 = time.perf_counter()
    res = optimise()
    first = time.perf_counter() - t0
    r = {"first": first, "solve": once(optimise, repeat), "starts": len(res.starts), "status": res.status}
    _line("first call (builds the NLP)", r["first"])
    _line(f"one call ({r['starts']} starts)", r["solve"], f"({r['status']})")
    return r


def run_all(quick: bool = False, repeat: int | None = None, use_sympy: bool = True) -> dict:
    """Every benchmark, printed; returns the figures."""
    repeat = repeat if repeat is not None else (3 if quick else 7)
    if repeat < 1:
        raise ValueError(f"--repeat = {repeat}; allowed: a positive integer")
    n_map = 1000 if quick else 10000
    n_sweep = 1000 if quick else 10000
    r_turns = (2.0, -5.0) if quick else (1.0, 2.0, 5.0, -3.0, 20.0)
    params = Parameters.table_ii(phi_x=0.1, r_turn=2)
    print(f"castor-casadi bench: CasADi {ca.__version__}, backend {backend.backend()}, "
          f"Table II chair with phi_x = 0.1 rad, r_turn = 2 m{' (quick)' if quick else ''}")
    print()
    out = {"full_set": bench_full_set(params, repeat, n_map, use_sympy)}
    print()
    out["steady"] = bench_steady(params, repeat, n_sweep, r_turns)
    print()
    out["integrator"] = bench_integrator(params, repeat)
    print()
    out["optimiser"] = bench_optimiser(repeat)
    return out
