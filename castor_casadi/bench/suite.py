"""Benchmarks behind `castor-casadi bench`: how fast the model evaluates (not tests; medians of repeats).

Every figure is the median over --repeat repeats, measured in one process and one run, so that ratios
compare figures taken under the same machine load (the machine may be shared: the load average before
and after is reported with the figures). Timings are printed, never asserted. `run_all` returns them
in the layout of ``castor-casadi bench --json`` (`summary`).

Full set: M_bar, C_q, f and C_qq q_dot, evaluated by (a) generated C compiled through `backend.compiled`,
(b) CasADi's virtual machine, (c) the peers of `benchmark_peers` on the same (sympy) expressions,
vectorised over N states (sympy lambdify on numpy, symengine Lambdify with LLVM, PyDy's Cython). Per
state the generated C is timed as a mapped Function called through ``buffer()`` (vectorised against
vectorised); one Python call per state and numpy-in mapped calls are listed too.
The four_wheel chair's full set in generated C per state: `benchmark_chair` (issue 10's goal, <= 1 us).

Steady state: `steady.timing.steady_timings` (the compiled kernel's own cost per point, a point of a
`steady_state.sweep` over 10,000 curvatures on one thread and on all cores, one `solve_steady` call,
interleaved repeats, wall and CPU time), and the thesis's method, integrating the multibody model until
|delta_dot| < 0.01 rad/s (`simulation.simulate`). sweep_over_kernel uses the one-thread sweep (the same
resources as the kernel); the threaded figure is listed beside it.

Whole processes (`benchmark_process`): ``python -c pass``, ``castor-casadi --help``, one ``steady``
point, ``optimise --json --no-report`` and ``study all``, each after one warm-up run (warm caches).
"""
from __future__ import annotations

import contextlib
import os
import platform
import statistics
import subprocess
import time

import casadi as ca
import numpy as np

from ..compiled import backend
from .full_set import GOAL_OVER_SYMENGINE, bench_full_set
from ..parameters import Parameters

FULL_SET = ("M_bar", "C_q", "f", "Cqq_qd")
#: The goals of issue 13 (figure -> (goal, unit)); `summary` says which are met.
GOALS = {"sweep_over_kernel": (1.25, "x"), "sweep_bytes_per_point": (200.0, "B"),
         "solve_over_kernel": (20.0, "x"), "cli_help_over_python": (3.0, "x"),
         "steady_point_process": (0.15, "s"), "optimise_process": (0.4, "s"),
         "study_all_process": (5.0, "s"), "simulate_to_steady": (5e-3, "s"),
         "chair_over_thesis": (2.0, "x"),
         "four_wheel_eom_set_s": (1e-6, "s (CPU time per state: wall is inflated by a loaded machine)"),
         "warm_simulate_spring_castor_s": (1.0, "s (CPU time of the whole process: wall on an idle core)"),
         "cold_simulate_spring_castor_2_cores_s": (30.0, "s (on two idle cores from CPU times: the process's own "
                                                          "CPU plus the compilers' CPU over the two cores)"),
         "compile_peak_rss_mb": (1500.0, "MB"),
         "warm_steady_six_castor_s": (0.6, "s (CPU time of the whole process: wall on an idle core)"),
         "warm_steady_six_castor_over_thesis_cpu": (3.0, "x (CPU, the thesis chair's same run)"),
         "json_writer_over_solve": (5.0, "x (CPU per point, the sweep on one thread)"),
         "csv_writer_over_solve": (2.0, "x (CPU per point, the sweep on one thread)"),
         "main_job_warm_s": (5.0, "s (wall time of the whole process, median: on an idle machine; a loaded one "
                                  "adds its other jobs, see main_job_warm_2_cores_s among the times)")}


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


def interleaved(cases: dict, repeat: int, min_time: float = 0.02) -> tuple[dict, dict]:
    """Median seconds per unit of each case, ``cases = {name: (fn, units per call)}``, measured in
    interleaved rounds (each round times every case once, so a shared machine's load hits all alike):
    returns ({name: wall}, {name: CPU time of this thread}). Each case runs in a loop of >= min_time."""
    loops = {}
    for name, (fn, _) in cases.items():
        fn()                                            # warm-up outside the timing
        n, t0 = 1, time.perf_counter()
        fn()
        elapsed = time.perf_counter() - t0
        while elapsed * n < min_time and n < 1 << 20:
            n *= 2
        loops[name] = n
    wall, cpu = {name: [] for name in cases}, {name: [] for name in cases}
    for _ in range(repeat):
        for name, (fn, per) in cases.items():
            c0, t0 = time.thread_time(), time.perf_counter()
            for _ in range(loops[name]):
                fn()
            wall[name].append((time.perf_counter() - t0) / (loops[name] * per))
            cpu[name].append((time.thread_time() - c0) / (loops[name] * per))
    return ({k: statistics.median(v) for k, v in wall.items()}, {k: statistics.median(v) for k, v in cpu.items()})


def once(fn, repeat: int, cpu: bool = False):
    """Median seconds of single calls (for calls that take long by themselves); with ``cpu`` also the
    median CPU time of this thread (not inflated when other processes share the cores): (wall, cpu)."""
    fn()
    times, cpus = [], []
    for _ in range(repeat):
        c0, t0 = time.thread_time(), time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
        cpus.append(time.thread_time() - c0)
    return (statistics.median(times), statistics.median(cpus)) if cpu else statistics.median(times)


def fmt(seconds: float) -> str:
    if seconds < 1e-3:
        return f"{seconds * 1e6:10.3f} us"
    if seconds < 1:
        return f"{seconds * 1e3:10.3f} ms"
    return f"{seconds:10.3f} s "


def _line(label: str, seconds: float, note: str = "") -> None:
    print(f"  {label:<50}{fmt(seconds)}{('   ' + note) if note else ''}")


def _ratio(label: str, value: float) -> None:
    print(f"    {label:<48}{value:9.2f}x")


def machine() -> dict:
    """Cores, CPU model, compiler and flags, versions and the load average (the machine may be shared)."""
    cpu = platform.processor() or platform.machine()
    with contextlib.suppress(OSError):
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    cc = backend.compiler()
    version = None
    if cc:
        with contextlib.suppress(OSError, subprocess.SubprocessError):
            version = subprocess.run([*cc, "--version"], capture_output=True, text=True,
                                     timeout=10).stdout.splitlines()[0]
    usable = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    return {"cores": os.cpu_count(), "usable_cores": usable, "cpu_model": cpu,
            "compiler": " ".join(cc) if cc else None, "compiler_version": version,
            "cflags": " ".join(backend.cflags()), "backend": backend.backend(), "casadi": ca.__version__,
            "python": platform.python_version(), "numpy": np.__version__,
            "load_average": list(os.getloadavg()) if hasattr(os, "getloadavg") else None}


def bench_steady(params: Parameters, repeat: int, n_sweep: int, r_turns) -> dict:
    """`steady.timing.steady_timings` (the compiled kernel's own cost per point, a point of a sweep on one
    thread and on every core, one solve_steady call, the sweep's memory; interleaved repeats, wall and
    CPU time) and `simulation.simulate` to the protocol's steady state for each of r_turns."""
    from ..simulation import simulate
    from ..steady.timing import steady_timings
    print(f"Steady state, medians of {repeat} repeats (interleaved)")
    t = steady_timings(params, n_sweep=n_sweep, repeat=repeat)
    r = {"n_sweep": n_sweep, "threads": t["threads"], "kernel": t["kernel"], "kernel_cpu": t["kernel_cpu"],
         "sweep": t["sweep_1_thread"], "sweep_cpu": t["sweep_1_thread_cpu"], "sweep_threads": t["sweep"],
         "single": t["solve_steady"], "single_cpu": t["solve_steady_cpu"],
         "sweep_bytes_per_point": t["sweep_bytes_per_point_beyond_outputs"]}
    sims, sims_cpu, steps = [], [], []
    for r_turn in r_turns:
        design = params.with_(r_turn=r_turn)
        wall, cpu = once(lambda: simulate(design, delta_dot_tol=0.01), repeat, cpu=True)  # noqa: B023 (called at once, in the loop)
        sims.append(wall)
        sims_cpu.append(cpu)
        res = simulate(design, delta_dot_tol=0.01)
        steps.append((r_turn, res.t[-1], res.reached_steady, res.max_violation))
    r["simulate"], r["simulate_cpu"] = sims[0], sims_cpu[0]      # r_turns[0] = 2 m, the figure
    r["simulate_all"] = {str(rt): t for (rt, *_), t in zip(steps, sims)}
    r["simulate_max_violation"] = max(s[3] for s in steps)
    _line("compiled kernel, its chunk loop on one thread (per point)", r["kernel"],
          f"(CPU {fmt(r['kernel_cpu']).strip()})")
    _line(f"sweep over {n_sweep} curvatures, one thread (per point)", r["sweep"],
          f"(CPU {fmt(r['sweep_cpu']).strip()}; {r['sweep_bytes_per_point']:.0f} B/point beyond the outputs)")
    _line(f"sweep over {n_sweep} curvatures, {r['threads']} threads (per point)", r["sweep_threads"])
    _line("solve_steady, one call", r["single"], f"(CPU {fmt(r['single_cpu']).strip()})")
    for (r_turn, t_end, ok, viol), t, c in zip(steps, sims, sims_cpu):
        _line(f"simulate to |delta_dot| < 0.01 rad/s, r_turn = {r_turn:g} m", t,
              f"(CPU {fmt(c).strip()}; steady at t = {t_end:.2f} s{'' if ok else ', NOT reached'}; "
              f"max drift {viol:.1e})")
    print("  ratios (wall; CPU time in brackets):")
    _ratio("sweep point (one thread) / kernel point", r["sweep"] / r["kernel"])
    print(f"    {'':<48}({r['sweep_cpu'] / r['kernel_cpu']:.2f}x)")
    _ratio("solve_steady / kernel point", r["single"] / r["kernel"])
    print(f"    {'':<48}({r['single_cpu'] / r['kernel_cpu']:.2f}x)")
    _ratio("integrate (r_turn = 2 m) / solve_steady", r["simulate"] / r["single"])
    return r


def bench_chair_steady(params: Parameters, repeat: int, n_sweep: int) -> dict:
    """A steady point of the built-in four_wheel chair in a one-thread sweep against the thesis chair's
    (`steady.timing.chair_sweep_timings`, CPU time, same run)."""
    from ..steady.timing import chair_sweep_timings
    r = chair_sweep_timings(params, n_sweep=n_sweep, repeat=repeat)
    print(f"Steady state of a chair, sweep over {n_sweep} curvatures on one thread (CPU per point)")
    _line("four_wheel chair (steady.sweep)", r["chair_sweep_point_s"])
    _line("thesis chair (steady_state.sweep, the thesis binding)", r["thesis_sweep_point_s"])
    _ratio("four_wheel / thesis", r["chair_over_thesis"])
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
    from ..simulation import Simulator
    print(f"Simulation integrator (CVODES, Simulator.run to |delta_dot| < 0.01 rad/s), medians of {repeat} "
          "repeats")
    r = {}
    for name in ("c", "vm"):
        t0 = time.perf_counter()
        with _backend(name):
            sim = Simulator()
        build = time.perf_counter() - t0
        r[name] = once(lambda: sim.run(params, delta_dot_tol=0.01), repeat)  # noqa: B023 (called at once, in the loop)
        label = "ODE + Jacobian in generated C" if sim.backend == "c" else "ODE + Jacobian in the CasADi VM"
        _line(label, r[name], f"(Simulator build {build:.1f} s)")
    _ratio("VM / C", r["vm"] / r["c"])
    return r


def bench_optimiser(repeat: int, scenario_counts=(), quick: bool = False) -> dict:
    """The default problem of `optimise.optimise()` (phi_x, phi_y, sigma and one b_P, both surfaces),
    and the cost per call against the number of scenarios (curvatures x both surfaces); ``quick``: the
    main job's NLP is not compiled (`bench_main_job`)."""
    from ..design.optimise import optimise
    print(f"Optimiser (default problem, multi-start included), medians of {repeat} repeats")
    t0 = time.perf_counter()
    res = optimise()
    first = time.perf_counter() - t0
    r = {"first": first, "solve": once(optimise, repeat), "starts": len(res.starts), "status": res.status}
    _line("first call (builds the NLP)", r["first"])
    _line(f"one call ({r['starts']} starts)", r["solve"], f"({r['status']})")
    r.update(bench_main_job(repeat, compile_nlp=not quick))
    r["scenarios"] = {}
    for k in scenario_counts:
        curvatures = tuple(np.linspace(-0.5, 0.5, k)) if k > 1 else (0.0,)
        t = once(lambda: optimise(curvatures=curvatures), max(1, repeat // 2))  # noqa: B023 (called at once, in the loop)
        r["scenarios"][str(2 * k)] = t
        _line(f"one call, {2 * k} scenarios ({k} curvatures x 2 surfaces)", t)
    return r


def bench_main_job(repeat: int, compile_nlp: bool = True) -> dict:
    """The designer's main job as `castor-casadi optimise` runs it (`design(nlp_cache=True)`: the NLP
    compiled once per structure and model version), in this process: the whole job and IPOPT's own
    share (the 15 solves: 3 starts, the far end of the push range and 11 Pareto points), which no
    faster Python around them can remove. Without ``compile_nlp`` (--quick) a missing library is not
    compiled (a minute of CPU whenever the model version is new): the NLP is built in every call."""
    from ..design import problem
    from ..design.main_job import design
    def timed():
        t0, c0 = time.perf_counter(), time.thread_time()
        res = design(nlp_cache=True)
        return (time.perf_counter() - t0, time.thread_time() - c0, res.timings["ipopt"],
                res.timings["ipopt_cpu"])
    mode = os.environ.get("CASTOR_CASADI_NLP_COMPILE")
    os.environ["CASTOR_CASADI_NLP_COMPILE"] = "now" if compile_nlp else "never"   # here, not detached
    try:
        r = {"main_job_first": timed()[0]}
    finally:
        if mode is None:
            os.environ.pop("CASTOR_CASADI_NLP_COMPILE")
        else:
            os.environ["CASTOR_CASADI_NLP_COMPILE"] = mode
    problem._CACHE.clear()                   # as in a new process: the NLP loaded from the compile cache
    os.environ["CASTOR_CASADI_NLP_COMPILE"] = "never"
    try:
        r["main_job_load"] = timed()[0]
        runs = [timed() for _ in range(max(1, repeat))]
    finally:
        if mode is None:
            os.environ.pop("CASTOR_CASADI_NLP_COMPILE")
        else:
            os.environ["CASTOR_CASADI_NLP_COMPILE"] = mode
    for k, name in enumerate(("main_job", "main_job_cpu", "main_job_ipopt", "main_job_ipopt_cpu")):
        r[name] = statistics.median(x[k] for x in runs)
    _line("main job, first call in this process (loads or compiles the NLP)", r["main_job_first"])
    _line("main job, NLP loaded from the compile cache", r["main_job_load"])
    _line("main job, NLP in memory", r["main_job"], f"(CPU {fmt(r['main_job_cpu']).strip()}; of which IPOPT "
          f"{fmt(r['main_job_ipopt']).strip()}, CPU {fmt(r['main_job_ipopt_cpu']).strip()})")
    return r


def bench_sweep_scaling(params: Parameters, sizes) -> dict:
    """Seconds per point of `steady_state.sweep` against the number of points (one run each)."""
    from ..steady.thesis import sweep
    print("Sweep cost against size (one run each)")
    r = {}
    for n in sizes:
        kappa = np.linspace(-1, 1, n)
        t0 = time.perf_counter()
        sweep(params, kappa=kappa)
        r[str(n)] = (time.perf_counter() - t0) / n
        _line(f"sweep over {n} curvatures (per point)", r[str(n)])
    return r


def bench_writers(repeat: int, n: int) -> dict:
    """Issue 23 item 3: the streaming writers of a sweep of the thesis chair over ``n`` curvatures against
    the sweep itself, CPU time (thread time) per point in interleaved rounds (medians): the sweep on one
    thread, its JSON lines and its CSV written to /dev/null (every byte formatted; `formatter`: compiled C
    where a compiler is) and the printed table; the largest memory the writers take beyond the sweep's
    outputs (tracemalloc: their chunk, not the sweep)."""
    import tracemalloc

    from .. import steady
    from ..compiled import formatter
    from ..output import write_csv
    from ..provenance import info
    from ..steady.table import CHUNK_ROWS, json_template, presentation
    t = steady.target(Parameters())
    kappa = np.linspace(-1.0, 1.0, n)
    steady.sweep(t, kappa=kappa[:1000], threads=1)            # kernels loaded
    out = steady.sweep(t, kappa=kappa, threads=1)
    view = presentation(t)

    def json_lines(sink):
        formatter.write(sink, json_template(out, info()), n, CHUNK_ROWS)

    def table(sink):
        formatter.write(sink, view.row_template(out), n, CHUNK_ROWS)
    rounds = {"solve": [], "json": [], "csv": [], "table": []}
    with open(os.devnull, "w", encoding="utf-8") as sink:
        for _ in range(repeat):
            for name, run in (("solve", lambda: steady.sweep(t, kappa=kappa, threads=1)),
                              ("json", lambda: json_lines(sink)), ("table", lambda: table(sink)),
                              ("csv", lambda: write_csv(os.devnull, *view.csv(out, "stable", "multibody")))):
                c0 = time.thread_time()
                run()
                rounds[name].append((time.thread_time() - c0) / n)
        peaks = {}
        for name, run in (("json", lambda: json_lines(sink)),
                          ("csv", lambda: write_csv(os.devnull, *view.csv(out, "stable", "multibody")))):
            tracemalloc.start()
            run()
            peaks[name] = tracemalloc.get_traced_memory()[1]
            tracemalloc.stop()
    per = {k: statistics.median(v) for k, v in rounds.items()}
    ratios = {f"{k}_writer_over_solve": statistics.median([a / b for a, b in zip(rounds[k], rounds["solve"])])
              for k in ("json", "csv", "table")}
    print(f"Streaming writers (issue 23), thesis chair, {n} points, CPU per point, medians of {repeat} "
          f"interleaved rounds ({'compiled' if formatter.compiled() else 'Python'} formatter)")
    for k in rounds:
        print(f"  {k:<8}{fmt(per[k])}" + ("" if k == "solve" else f"   {ratios[f'{k}_writer_over_solve']:.2f}x the "
                                          f"sweep; peak memory {peaks.get(k, 0) / 1e6:.1f} MB" if k in peaks else
                                          f"   {ratios[f'{k}_writer_over_solve']:.2f}x the sweep"))
    return {"per_point_cpu": per, **ratios, "points": n, "compiled": formatter.compiled(),
            "peak_bytes": peaks, "peak_bytes_per_point": {k: v / n for k, v in peaks.items()}}


def run_all(quick: bool = False, repeat: int | None = None, peers: bool = True,
            processes: bool = True) -> dict:
    """Every benchmark, printed; returns the figures (`summary` turns them into the JSON layout)."""
    from . import chair as benchmark_chair, process as benchmark_process
    repeat = repeat if repeat is not None else (3 if quick else 7)
    if repeat < 1:
        raise ValueError(f"--repeat = {repeat}; allowed: a positive integer")
    n_map = 1000 if quick else 10000
    n_sweep = 1000 if quick else 10000
    r_turns = (2.0, -5.0) if quick else (2.0, 1.0, 5.0, -3.0, 20.0)
    params = Parameters.table_ii(phi_x=0.1, r_turn=2)
    info = machine()
    print(f"castor-casadi bench: CasADi {ca.__version__}, backend {backend.backend()}, "
          f"Table II chair with phi_x = 0.1 rad, r_turn = 2 m{' (quick)' if quick else ''}")
    print(f"  machine: {info['cores']} cores ({info['usable_cores']} usable), {info['cpu_model']}; "
          f"{info['compiler_version'] or 'no C compiler'}, {info['cflags']}; "
          f"load average {info['load_average'][0]:.2f}" if info["load_average"] else "")
    print()
    out = {"quick": quick, "repeat": repeat, "machine": info}
    out["full_set"] = bench_full_set(params, repeat, n_map, peers, quick)
    print()
    out["chair_eom_set"] = benchmark_chair.bench_chair_eom_set(repeat, n_map)     # issue 10: four_wheel
    print()
    out["relaxing_tyres"] = benchmark_chair.bench_relaxing_tyres(repeat, n_map)  # issue 20: <= 1.5 x rigid
    print()
    out["steady"] = bench_steady(params, repeat, n_sweep, r_turns)
    print()
    out["chair_steady"] = bench_chair_steady(params, repeat, n_sweep)
    print()
    out["writers"] = bench_writers(repeat, 10_000 if quick else 100_000)
    print()
    if not quick:
        out["integrator"] = bench_integrator(params, repeat)
        print()
        out["sweep_scaling"] = bench_sweep_scaling(params, (1000, 10000, 100000, 1000000))
        print()
    out["optimiser"] = bench_optimiser(repeat, () if quick else (1, 2, 4, 8), quick)
    print()
    if processes:
        out["processes"] = benchmark_process.bench_processes(quick, max(1, min(repeat, 5)))
        print()
        out["warm"] = benchmark_process.bench_warm_runs(1 if quick else max(1, min(repeat, 5)), main_job=not quick)
        print()
        if not quick:
            out["cold"] = benchmark_process.bench_cold_runs(max(1, min(repeat, 5)))
            print()
    out["machine"]["load_average_after"] = list(os.getloadavg()) if hasattr(os, "getloadavg") else None
    print(f"load average before {info['load_average'][0]:.2f}, after "
          f"{out['machine']['load_average_after'][0]:.2f} (1 min; above 1 the figures may be inflated)"
          if info["load_average"] else "")
    return out


def summary(r: dict) -> dict:
    """The figures of issue 13 with their ratios and goals (the layout of ``bench --json``)."""
    fs, st = r["full_set"], r["steady"]
    out = {"quick": r["quick"], "repeat": r["repeat"], "machine": r["machine"],
           "sweep_over_kernel": st["sweep"] / st["kernel"],
           "solve_over_kernel": st["single"] / st["kernel"],
           "integrate_over_solve": st["simulate"] / st["single"],
           "sweep_over_kernel_cpu": st["sweep_cpu"] / st["kernel_cpu"],
           "solve_over_kernel_cpu": st["single_cpu"] / st["kernel_cpu"],
           "sweep_threads": st["threads"],
           "peers": {name: t / fs["c_loop"] for name, t in fs["peers"].items()},
           "peers_cpu": {name: t / fs["c_loop_cpu"] for name, t in fs["peers_cpu"].items()},
           "peers_left_out": fs["peers_left_out"]}
    out["agreement"] = {"full_set_c_loop_vs_map": fs["c_loop_vs_map"], "full_set_c_vs_vm": fs["c_vs_vm"]}
    if "c_loop_portable" in fs:             # CasADi's C as written, portable flags (what generated/ gets)
        out["portable_c_over_cache_c_cpu"] = fs["c_loop_portable_cpu"] / fs["c_loop_cpu"]
        out["agreement"]["full_set_c_portable_vs_cache"] = fs["c_portable_vs_loop"]
    out["peer_rounds"] = fs["rounds"]
    times = {"kernel_per_point_cpu": st["kernel_cpu"], "sweep_per_point_cpu": st["sweep_cpu"],
             "solve_steady_cpu": st["single_cpu"], "simulate_to_steady_cpu": st["simulate_cpu"],
             "sweep_per_point_all_threads": st["sweep_threads"],
             "full_set_c_per_state": fs["c_loop"], "full_set_c_numpy_map_per_state": fs["c_map_numpy"],
             "full_set_c_one_call": fs["c_call"], "full_set_vm_one_call": fs["vm_call"],
             "peer_per_state": dict(fs["peers"]), "full_set_c_per_state_cpu": fs["c_loop_cpu"],
             "full_set_c_map_of_library_per_state": fs["c_buffer"],
             **({"full_set_c_portable_per_state_cpu": fs["c_loop_portable_cpu"]} if "c_loop_portable" in fs else {}),
             "kernel_per_point": st["kernel"], "sweep_per_point": st["sweep"], "sweep_points": st["n_sweep"],
             "solve_steady": st["single"], "simulate_to_steady": st["simulate"],
             "simulate_to_steady_by_r_turn": st["simulate_all"],
             "optimise_in_process": r["optimiser"]["solve"],
             "optimise_main_job_in_process": r["optimiser"]["main_job"],
             "optimise_main_job_ipopt": r["optimiser"]["main_job_ipopt"],
             "optimise_main_job_in_process_cpu": r["optimiser"]["main_job_cpu"],
             "optimise_main_job_ipopt_cpu": r["optimiser"]["main_job_ipopt_cpu"],
             "optimise_main_job_nlp_loaded": r["optimiser"]["main_job_load"]}
    if "c_of_sympy" in fs:
        times["full_set_c_of_sympy_per_state"] = fs["c_of_sympy"]
    ch = r["chair_eom_set"]
    times[f"{ch['chair']}_eom_set_s"], times[f"{ch['chair']}_eom_set_s_cpu"] = ch["per_state"], ch["per_state_cpu"]
    out["agreement"][f"{ch['chair']}_eom_set_c_vs_vm"] = ch["c_vs_vm"]
    if "relaxing_tyres" in r:
        rt = r["relaxing_tyres"]
        times |= {f"{rt['chair']}_{k}_tyres_eom_set_s_cpu": rt[k]["per_state_cpu"] for k in ("rigid", "relaxing")}
        out["relaxing_over_rigid_tyres_cpu"] = rt["ratio_cpu"]
    figures = {"sweep_over_kernel": out["sweep_over_kernel"], "solve_over_kernel": out["solve_over_kernel"],
               "sweep_bytes_per_point": st["sweep_bytes_per_point"],
               "simulate_to_steady": st["simulate"], f"{ch['chair']}_eom_set_s": ch["per_state_cpu"]}
    if "processes" in r:
        pr = r["processes"]
        out["cli_help_over_python"] = pr["cli_help"] / pr["python_pass"]
        out["cli_help_over_python_cpu"] = pr["cli_help_cpu"] / pr["python_pass_cpu"]
        times.update({k: v for k, v in pr.items() if k != "commands"})
        # the bound of optimise_process: a process that imports CasADi (and numpy) plus IPOPT's own solves
        times["optimise_process_bound"] = pr["import_casadi"] + r["optimiser"]["main_job_ipopt"]
        times["optimise_process_bound_cpu"] = pr["import_casadi_cpu"] + r["optimiser"]["main_job_ipopt_cpu"]
        out["process_commands"] = pr["commands"]
        figures.update(cli_help_over_python=out["cli_help_over_python"],
                       steady_point_process=pr["steady_point_process"],
                       optimise_process=pr["optimise_process"], study_all_process=pr["study_all_process"])
    if "cold" in r:                         # issue 23 (not in --quick: a cold run compiles for a minute)
        cold = r["cold"]
        for key in ("warm_simulate_spring_castor_s", "cold_simulate_spring_castor_s", "compile_peak_rss_mb",
                    "cold_simulate_spring_castor_2_cores_s"):
            out[key] = cold[key]
        times.update({k: cold[k] for k in ("warm_simulate_spring_castor_cpu_s", "cold_simulate_spring_castor_cpu_s")})
        figures.update(warm_simulate_spring_castor_s=cold["warm_simulate_spring_castor_cpu_s"],
                       cold_simulate_spring_castor_2_cores_s=cold["cold_simulate_spring_castor_2_cores_s"],
                       compile_peak_rss_mb=cold["compile_peak_rss_mb"])
        out["compile_peak_mb_by_run"] = cold["compile_peak_mb"]
    if "warm" in r:                         # issue 23 items 1 and 4: whole processes, warm
        warm = r["warm"]
        out.update({k: warm[k] for k in ("warm_steady_six_castor_s", "main_job_warm_s") if k in warm})
        out["warm_steady_six_castor_over_thesis_cpu"] = warm["warm_steady_six_castor_over_thesis_cpu"]
        times.update({k: v for k, v in warm.items() if k not in out})
        figures.update(warm_steady_six_castor_s=warm["warm_steady_six_castor_cpu_s"],
                       warm_steady_six_castor_over_thesis_cpu=warm["warm_steady_six_castor_over_thesis_cpu"])
        if "main_job_warm_s" in warm:
            figures["main_job_warm_s"] = warm["main_job_warm_s"]
    wr = r["writers"]                        # issue 23 item 3
    out["json_writer_over_solve"] = figures["json_writer_over_solve"] = wr["json_writer_over_solve"]
    out["csv_writer_over_solve"] = figures["csv_writer_over_solve"] = wr["csv_writer_over_solve"]
    out["table_writer_over_solve"] = wr["table_writer_over_solve"]
    out["writers"] = {k: wr[k] for k in ("points", "compiled", "per_point_cpu", "peak_bytes", "peak_bytes_per_point")}
    if "sweep_scaling" in r:
        out["sweep_scaling_per_point"] = r["sweep_scaling"]
    if r["optimiser"]["scenarios"]:
        out["optimise_by_scenarios"] = r["optimiser"]["scenarios"]
    out["chair_sweep_point_s"] = r["chair_steady"]["chair_sweep_point_s"]
    out["chair_over_thesis"] = figures["chair_over_thesis"] = r["chair_steady"]["chair_over_thesis"]
    out["times"] = times
    out["sweep_bytes_per_point"] = st["sweep_bytes_per_point"]
    out["goals"] = {name: {"value": figures[name], "goal": goal, "unit": unit, "met": figures[name] <= goal}
                    for name, (goal, unit) in GOALS.items() if name in figures}
    if r["quick"]:
        out["goals_note"] = ("--quick: one repeat, 1,000 points, `study sim7 --coarse` for study_all_process, no "
                             "cold runs (warm/cold simulate, compile peaks), no warm main job (main_job_warm_s), "
                             "the writers over 10,000 points, only the quick peers; "
                             "a smoke test of the figures, not a measurement of the goals")
    symengine = fs["peers_cpu"].get("symengine_llvm_same_graph")
    if symengine:                           # issue 23: the generated C <= 0.9 x symengine's LLVM, one graph, CPU
        out["goals"]["c_over_symengine_llvm_same_graph"] = {
            "value": fs["c_loop_cpu"] / symengine, "goal": GOAL_OVER_SYMENGINE, "unit": "x (CPU time, same graph)",
            "met": fs["c_loop_cpu"] / symengine <= GOAL_OVER_SYMENGINE}
    out["goals"]["peers_slower_than_c"] = {"value": min(out["peers_cpu"].values(), default=float("nan")),
                                           "goal": 1.0, "unit": "x (smallest peer/C ratio, > goal)",
                                           "met": bool(out["peers_cpu"]) and min(out["peers_cpu"].values()) > 1.0}
    return out
