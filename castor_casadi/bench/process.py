"""Whole-process timings for `castor-casadi bench`: wall time of ``python -m castor_casadi ...`` runs.

Each command runs once to warm the caches (compiled C, serialized Functions, Python's bytecode, the OS's
file cache), then `repeat` more times; the median wall time is reported. The interpreter is this one
(``sys.executable``, not a launcher script such as a pyenv shim, which adds its own start-up) and the
package is this one (its folder first on PYTHONPATH); the commands run in a temporary folder, so their
output files go there.
"""
from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: the folder that holds the castor_casadi package being measured
PACKAGE_ROOT = Path(__file__).resolve().parents[2]


def optimise_quiet_flag() -> str:
    """``--no-report`` where `optimise` has it, else its older spelling ``--no-plot``."""
    from ..commands import optimise
    sub = argparse.ArgumentParser().add_subparsers()
    options = {o for a in optimise.add_parser(sub)._actions for o in a.option_strings}
    return "--no-report" if "--no-report" in options else "--no-plot"


def commands(quick: bool) -> dict:
    """Figure name -> argument list after ``python``."""
    cli = ["-m", "castor_casadi"]
    study = ["study", "sim7", "--coarse"] if quick else ["study", "all"]
    return {"python_pass": ["-c", "pass"],
            "import_casadi": ["-c", "import casadi"],
            "cli_help": [*cli, "--help"],
            "steady_point_process": [*cli, "steady", "--r-turn", "2", "--json"],
            "optimise_process": [*cli, "optimise", "--json", optimise_quiet_flag()],
            "study_all_process": [*cli, *study, "--out", "study"]}


def wall_seconds(args: list, repeat: int, cwd: str, warm_up: bool = True, env: dict | None = None,
                 nlp_compile: str = "now") -> tuple[float, float]:
    """Median wall time and median CPU time (user + system of the process and the children it waited
    for; not inflated by other processes sharing the cores) of `repeat` runs of ``python *args`` after
    one warm-up run (unless not warm_up); ``env``: variables set for the runs; ``nlp_compile``: their
    CASTOR_CASADI_NLP_COMPILE ("now": the warm-up run compiles the design NLP, so the timed runs load it)."""
    env = dict(os.environ, **(env or {}))
    # Python's bytecode cache is part of a warm start (an installed package has its .pyc files): the
    # warm-up run writes it, into the run's folder, also where PYTHONDONTWRITEBYTECODE is set
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    env["PYTHONPYCACHEPREFIX"] = os.path.join(cwd, ".pycache")
    # the warm-up run compiles the design NLP itself, so the timed runs load it (design/nlp_cache.py)
    env["CASTOR_CASADI_NLP_COMPILE"] = nlp_compile
    env["PYTHONPATH"] = os.pathsep.join([str(PACKAGE_ROOT)] + ([env["PYTHONPATH"]] if env.get("PYTHONPATH")
                                                                else []))
    cmd = [sys.executable, *args]
    times, cpus = [], []
    for i in range(repeat + 1 if warm_up else repeat):
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        t0 = time.perf_counter()
        done = subprocess.run(cmd, cwd=cwd, env=env, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                              stderr=subprocess.PIPE, text=True)
        elapsed = time.perf_counter() - t0
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        if done.returncode != 0:
            tail = " ".join(done.stderr.split())[-300:]
            raise RuntimeError(f"bench: `python {' '.join(args)}` exited with {done.returncode}: {tail}")
        if i or not warm_up:
            times.append(elapsed)
            cpus.append(after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime)
    return statistics.median(times), statistics.median(cpus)


def bench_processes(quick: bool, repeat: int) -> dict:
    """Every command of `commands`; quick: one run each without warm-up (a smoke test of the figures)."""
    from .suite import fmt
    repeat = 1 if quick else repeat
    print(f"Whole processes (wall time, median of {repeat} runs" + (", no warm-up: quick)" if quick else
                                                                   " after one warm-up)"))
    r, labels = {}, {}
    with tempfile.TemporaryDirectory(prefix="castor_bench_") as tmp:
        for name, args in commands(quick).items():
            r[name], r[f"{name}_cpu"] = wall_seconds(args, repeat, tmp, warm_up=not quick,
                                                     nlp_compile="never" if quick else "now")
            labels[name] = "python " + " ".join(args)
            print(f"  {labels[name]:<58}{fmt(r[name])}   (CPU {fmt(r[f'{name}_cpu']).strip()})")
    r["commands"] = labels
    print(f"    {'--help / python -c pass':<48}{r['cli_help'] / r['python_pass']:9.2f}x")
    return r


#: the cold and warm simulation of issue 23 and the compiles whose compiler peak the bench reports: the
#: built-in chairs' simulator and steady kernels and the default design NLP
SIMULATE = ["-m", "castor_casadi", "simulate", "--chair", "spring_castor", "--no-plot", "--out", "sim"]
COMPILES = {"simulate_spring_castor": SIMULATE,
            **{f"steady_{c}": ["-m", "castor_casadi", "steady", "--chair", c, "--json"]
               for c in ("four_wheel", "four_wheel_both", "spring_castor")},
            "optimise_default": ["-m", "castor_casadi", "optimise", "--json", "--no-report"]}


def bench_cold_runs(repeat: int) -> dict:
    """``simulate --chair spring_castor --no-plot`` in a fresh compile cache (cold: the symbolic model is
    built and its kernels compiled), then warm in the same cache (median of `repeat` runs), and the compiles
    of COMPILES in that cache (the design NLP compiled in the run): the largest compiler peak (MB) of each,
    recorded by compile_c (CASTOR_CASADI_COMPILE_LOG). Wall and CPU time (the process and its compilers)."""
    import json
    from .suite import fmt
    print("Cold and warm runs (a fresh compile cache; CPU time includes the compilers)")
    r = {"compile_peak_mb": {}}
    with tempfile.TemporaryDirectory(prefix="castor_cold_") as tmp:
        log = Path(tmp) / "compiles.jsonl"
        # Python's bytecode first (an installed package has it): cold means the compile cache only
        wall_seconds(["-m", "compileall", "-q", str(PACKAGE_ROOT / "castor_casadi")], 1, tmp, warm_up=False)
        extra = {"CASTOR_CASADI_CACHE": str(Path(tmp) / "cache"), "CASTOR_CASADI_COMPILE_LOG": str(log)}
        for name, args in COMPILES.items():
            log.write_text("")
            wall, cpu = wall_seconds(args, 1, tmp, warm_up=False, env=extra)
            builds = [json.loads(line) for line in log.read_text().splitlines() if line]
            r["compile_peak_mb"][name] = max((b["peak_mb"] for b in builds), default=0.0)
            if name == "simulate_spring_castor":
                r["cold_simulate_spring_castor_s"], r["cold_simulate_spring_castor_cpu_s"] = wall, cpu
                # on two idle cores: the process's own CPU (serial) and the compilers' CPU shared by the cores
                compilers = sum(b["cpu_s"] for b in builds)
                r["cold_simulate_spring_castor_2_cores_s"] = cpu - compilers + sum(
                    b["cpu_s"] / max(1, min(2, b["jobs"])) for b in builds)
                r["warm_simulate_spring_castor_s"], r["warm_simulate_spring_castor_cpu_s"] = wall_seconds(
                    args, repeat, tmp, warm_up=False, env=extra)
            print(f"  {'python ' + ' '.join(args):<70}{fmt(wall)}   (CPU {fmt(cpu).strip()}; largest compiler "
                  f"{r['compile_peak_mb'][name]:.0f} MB)")
    print(f"  {'warm: the same simulate, median of ' + str(repeat):<70}{fmt(r['warm_simulate_spring_castor_s'])}"
          f"   (CPU {fmt(r['warm_simulate_spring_castor_cpu_s']).strip()})")
    print(f"  {'cold simulate on two idle cores (CPU: serial part + compilers / 2)':<70}"
          f"{fmt(r['cold_simulate_spring_castor_2_cores_s'])}")
    r["compile_peak_rss_mb"] = max(r["compile_peak_mb"].values())
    return r


#: the six-castor chair of issue 23's warm steady goal (tests/data/six_castor.toml holds the same text):
#: Table II's body and rear wheels, three castors on each side, one modified
SIX_CASTOR_TOML = """\
# A six-castor test chair (issue 23: the steady kernels' warm path on a chair with many castors): Table II's
# body and rear wheels, three castors on each side, one of them modified; shares sum to 1.
[chair]
name = "six_castor"

[load]
mode = "shares"
""" + "".join(f"""
[[castor]]
name = "f{i + 1}"
a_f = {a}
b_f = {b}
{extra}load_share = 0.06
""" for i, (a, b, extra) in enumerate([(0.44, 0.2, "phi_x = 0.05\nphi_y = 0.1\n"), (0.44, -0.2, ""),
                                       (0.34, 0.22, ""), (0.34, -0.22, ""), (0.24, 0.24, ""),
                                       (0.24, -0.24, "")])) + "".join(f"""
[[wheel]]
name = "{n}"
a = 0.0
b = {b}
load_share = 0.32
""" for n, b in (("r1", 0.28), ("r2", -0.28)))

#: `optimise --out DIR` run through this probe: the CPU of the process itself and of its figure worker
_MAIN_JOB_PROBE = """
import resource, sys
from castor_casadi.cli import main
status = main(sys.argv[1:])
s, c = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
print("CPU", s.ru_utime + s.ru_stime, c.ru_utime + c.ru_stime, file=sys.stderr)
sys.exit(status)
"""


def bench_warm_runs(repeat: int, main_job: bool = True) -> dict:
    """Issue 23 items 1 and 4, warm (after one warm-up run), medians of `repeat` runs, wall and CPU:
    `steady` over 10^4 curvatures of the six-castor chair and of the thesis chair (the table, the
    default output) in alternating runs, and the main job ``optimise --out DIR`` with its report (the
    process and its figure worker), with its time on two idle cores from CPU times: the longer of the
    main process's own CPU and half of all the CPU (process + worker); not with ``main_job`` False
    (--quick: on a cold cache its warm-up run would compile the design NLP, a minute of CPU)."""
    from .suite import fmt
    print(f"Warm whole processes (issue 23; medians of {repeat} runs after one warm-up)")
    r = {}
    with tempfile.TemporaryDirectory(prefix="castor_warm_") as tmp:
        Path(tmp, "six_castor.toml").write_text(SIX_CASTOR_TOML)
        runs = {"six_castor": ["-m", "castor_casadi", "steady", "--chair", "six_castor.toml", "--curvature",
                               "0:1:10000"],
                "thesis": ["-m", "castor_casadi", "steady", "--curvature", "0:1:10000"]}
        found = {k: ([], []) for k in runs}
        for args in runs.values():
            wall_seconds(args, 1, tmp, warm_up=False)              # warm-up (compiles on a cold cache)
        for _ in range(repeat):                                    # alternating: a load hits both alike
            for k, args in runs.items():
                w, c = wall_seconds(args, 1, tmp, warm_up=False)
                found[k][0].append(w)
                found[k][1].append(c)
        for k in runs:
            r[f"warm_steady_{k}_s"] = statistics.median(found[k][0])
            r[f"warm_steady_{k}_cpu_s"] = statistics.median(found[k][1])
            print(f"  {'python ' + ' '.join(runs[k]):<78}{fmt(r[f'warm_steady_{k}_s'])}   "
                  f"(CPU {fmt(r[f'warm_steady_{k}_cpu_s']).strip()})")
        r["warm_steady_six_castor_over_thesis_cpu"] = r["warm_steady_six_castor_cpu_s"] / r["warm_steady_thesis_cpu_s"]
        print(f"    {'six castors / thesis chair (CPU)':<74}{r['warm_steady_six_castor_over_thesis_cpu']:9.2f}x")
        if not main_job:
            return r
        args = ["-c", _MAIN_JOB_PROBE, "optimise", "--out", "main_job"]
        walls, main_cpu, worker_cpu = [], [], []
        env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(PACKAGE_ROOT)] + (
            [os.environ["PYTHONPATH"]] if os.environ.get("PYTHONPATH") else [])),
            CASTOR_CASADI_NLP_COMPILE="now", PYTHONPYCACHEPREFIX=os.path.join(tmp, ".pycache"))
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        for i in range(repeat + 1):
            t0 = time.perf_counter()
            done = subprocess.run([sys.executable, *args], cwd=tmp, env=env, stdin=subprocess.DEVNULL,
                                  stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
            elapsed = time.perf_counter() - t0
            if done.returncode != 0:
                raise RuntimeError(f"bench: the main job exited with {done.returncode}: "
                                   f"{' '.join(done.stderr.split())[-300:]}")
            if i:
                own, children = map(float, done.stderr.splitlines()[-1].split()[1:3])
                walls.append(elapsed)
                main_cpu.append(own)
                worker_cpu.append(children)
        r["main_job_warm_s"] = statistics.median(walls)
        r["main_job_warm_main_cpu_s"] = statistics.median(main_cpu)
        r["main_job_warm_worker_cpu_s"] = statistics.median(worker_cpu)
        r["main_job_warm_cpu_s"] = statistics.median([a + b for a, b in zip(main_cpu, worker_cpu)])
        r["main_job_warm_2_cores_s"] = statistics.median([max(a, (a + b) / 2) for a, b in zip(main_cpu, worker_cpu)])
    print(f"  {'python -m castor_casadi optimise --out main_job (the main job, its report)':<78}"
          f"{fmt(r['main_job_warm_s'])}   (CPU {fmt(r['main_job_warm_main_cpu_s']).strip()} + figure worker "
          f"{fmt(r['main_job_warm_worker_cpu_s']).strip()})")
    print(f"    {'on two idle cores (from CPU: max(main, all / 2))':<74}{fmt(r['main_job_warm_2_cores_s'])}")
    return r
