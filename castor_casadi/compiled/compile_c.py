"""Compiling generated C for the compile cache: huge functions in pieces, the pieces in parallel, visibly.

`build` rewrites CasADi's C for the local build (`castor_casadi.compiled.c_rewrite`: NULL checks once, huge
functions in segments of their own translation units, serial maps in SIMD lanes), compiles the
translation units in parallel (at most one compiler per usable core; a segment at SEGMENT_FLAG) into
objects, links them in a private temporary folder on relative file names (so every build gives the same
bytes) and returns the library's bytes. While it runs, a terminal shows a progress bar with an estimate
(castor_casadi.progress); a log (stderr not a terminal) gets a line at the start, every LOG_EVERY
seconds and at the end, for builds estimated to take LOG_ABOVE seconds or more. Ctrl-C (or any error)
ends the compilers at once. `last_peak_mb` is the largest compiler's peak memory of the last build
(`castor-casadi bench`); with ``CASTOR_CASADI_COMPILE_LOG`` set to a file, each build appends a JSON line
to it (name, pieces, compilers at once, seconds, the compilers' CPU time, the largest compiler's peak memory):
how the bench measures the compiles of
other processes.
"""
from __future__ import annotations

import os
import re
import sys
import time
from pathlib import Path

#: the optimisation level of a segment (c_rewrite): on straight-line arithmetic -O1 runs as fast as -O2
#: (measured: docs/performance.md) and compiles in half the time
SEGMENT_FLAG = "-O1"
#: the optimisation level of Functions a set marks as rarely called (`function_cache.FunctionSet.cold`: the
#: simulator's Jacobian, outputs and projections): the same bits, compiled about six times faster than at
#: -O1, running about three times slower
COLD_FLAG = "-O0"
#: statements per segment at COLD_FLAG (-O0 is linear in the size of a function: 40,000 statements, 0.06 ms
#: each and 260 MB of compiler memory; segments of 4,000 would take 0.1 ms each)
COLD_SEGMENT = 40000
#: a log gets lines for builds estimated to take at least this long (s), every LOG_EVERY seconds
LOG_ABOVE = 2.0
LOG_EVERY = 10.0
#: estimated compile seconds per statement (per C line of a function body) by optimisation level, measured
#: on the development machine; only the progress bar's estimate uses it
SECONDS_PER_LINE = {"-O0": 5e-5, "-O1": 1.2e-4, "-O2": 3e-4, "-O3": 3.5e-4}

#: peak memory (MB) of the largest compiler process of the last `build` in this process (None: none yet)
last_peak_mb: float | None = None


def jobs() -> int:
    """Compilers run at once: the usable cores."""
    return max(1, len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1)


def _flag(command: list) -> str:
    return next((a for a in reversed(command) if re.fullmatch(r"-O[0-3sgz]?", a)), "-O0")


def _estimate(src: str, flag: str) -> float:
    return 0.05 + src.count("\n") * SECONDS_PER_LINE.get(flag, SECONDS_PER_LINE["-O2"])


def build(src: str, command: list, name: str, folder: Path, library: str, cache_label: str = "",
          lanes: bool = False, n_cc: int = 1, cold: tuple = ()) -> bytes:
    """The bytes of the library ``library`` built from the C ``src`` (base name ``name``) by ``command``
    (the compiler, its first ``n_cc`` words, e.g. ``ccache gcc``, and its flags, ``-shared`` among them), in
    the private folder ``folder``: the units of
    `c_rewrite.rewrite` (``lanes``: GCC's vector extension) compiled to objects in parallel, then linked;
    ``cold``: a (base name, C) of Functions that are rarely called, compiled at COLD_FLAG into the same
    library. Raises OSError or subprocess.CalledProcessError (with the compiler's messages) when a compiler
    fails."""
    import resource
    import subprocess
    global last_peak_mb
    from .c_rewrite import rewrite
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    cc, compile_flags = command[:n_cc], [a for a in command[n_cc:] if a != "-shared"]
    at = lambda level: [a for a in compile_flags if not re.fullmatch(r"-O[0-3sgz]?", a)] + [level]  # noqa: E731
    main, segments = rewrite(name, src, lanes)
    units = [(name, main, compile_flags), *((n, s, at(SEGMENT_FLAG)) for n, s in segments)]
    if cold:
        main, segments = rewrite(cold[0], cold[1], lanes, COLD_SEGMENT)
        units += [(cold[0], main, at(COLD_FLAG)), *((n, s, at(COLD_FLAG)) for n, s in segments)]
    for unit, text, _ in units:
        (folder / f"{unit}.c").write_text(text)
    estimates = {unit: _estimate(text, _flag(flags)) for unit, text, flags in units}
    total = sum(estimates.values())
    n_jobs = min(jobs(), len(units))
    report = _Report(name, total / n_jobs, sum(len(t) for _, t, _ in units), len(units), n_jobs, cache_label)
    pending = sorted(units, key=lambda u: -estimates[u[0]])          # the longest first
    running: dict = {}
    peak, took = 0.0, {}
    try:
        while pending or running:
            while pending and len(running) < n_jobs:
                unit, _, flags = pending.pop(0)
                log = open(folder / f"{unit}.log", "w+")
                proc = subprocess.Popen([*cc, *flags, "-c", f"{unit}.c", "-o", f"{unit}.o"], cwd=folder,
                                        stdin=subprocess.DEVNULL, stdout=log, stderr=log, start_new_session=True)
                running[unit] = (proc, log, time.monotonic())
            for unit, (proc, log, started) in list(running.items()):
                peak = max(peak, _tree_peak_mb(proc.pid))
                if proc.poll() is None:
                    continue
                del running[unit]
                log.seek(0)
                messages = log.read()
                log.close()
                if proc.returncode != 0:
                    raise subprocess.CalledProcessError(proc.returncode, proc.args, stderr=messages)
                took[unit] = time.monotonic() - started
            report.update(_left(estimates, pending, running, took, n_jobs))
            if running:
                time.sleep(0.05)
        objects = [f"{unit}.o" for unit, _, _ in sorted(units)]
        subprocess.run([*cc, "-shared", *objects, "-o", library, "-lm"], cwd=folder, check=True,
                       capture_output=True, text=True)
        report.finished = True
    finally:
        for proc, log, _ in running.values():                      # an error or Ctrl-C: end them now
            try:
                os.killpg(proc.pid, 9)
                os.waitpid(proc.pid, 0)
                proc.returncode = -9
            except OSError:
                pass
            log.close()
        report.close(peak)
    last_peak_mb = peak
    after = resource.getrusage(resource.RUSAGE_CHILDREN)         # the compilers (waited for) and the linker
    cpu = after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime
    _record({"name": name, "pieces": len(units), "bytes": sum(len(t) for _, t, _ in units), "jobs": n_jobs,
             "seconds": round(time.monotonic() - report.t0, 3), "cpu_s": round(cpu, 3), "peak_mb": round(peak, 1)})
    return (folder / library).read_bytes()


def _record(entry: dict) -> None:
    """Append ``entry`` to the file CASTOR_CASADI_COMPILE_LOG names (if set)."""
    path = os.environ.get("CASTOR_CASADI_COMPILE_LOG")
    if path:
        import json
        with open(path, "a") as fh:
            fh.write(json.dumps(entry) + "\n")


def _tree_peak_mb(pid: int) -> float:
    """The largest peak resident memory (VmHWM, MB) of process `pid` and its children (the compiler
    driver, cc1, as), read from /proc while they run; 0 where there is no /proc. (The rusage of a child
    would not do: a process forked from this one starts with this process's peak as its own.)"""
    peak, todo = 0.0, [str(pid)]
    while todo:
        p = todo.pop()
        try:
            with open(f"/proc/{p}/status") as fh:
                hwm = next((line for line in fh if line.startswith("VmHWM:")), "VmHWM: 0 kB")
            peak = max(peak, int(hwm.split()[1]) / 1024)
            with open(f"/proc/{p}/task/{p}/children") as fh:
                todo += fh.read().split()
        except (OSError, ValueError):
            continue
    return peak


def _left(estimates: dict, pending: list, running: dict, took: dict, n_jobs: int) -> float:
    """Seconds left: the estimates of the units not done, scaled by how much longer than estimated the
    units done took, spread over the compilers (a unit running past its estimate: a quarter of its time
    so far)."""
    now = time.monotonic()
    scale = sum(took.values()) / sum(estimates[u] for u in took) if took else 1.0
    work = sum(estimates[u] * scale for u, _, _ in pending)
    work += sum(max(estimates[u] * scale - (now - t0), 0.25 * (now - t0)) for u, (_, _, t0) in running.items())
    return work / n_jobs


class _Report:
    """The progress of one build: a bar on a terminal; lines at the start, every LOG_EVERY s and at the end
    in a log (builds estimated at LOG_ABOVE s or more); the same first and last line on a terminal."""

    def __init__(self, name, estimate, size, n_units, n_jobs, cache_label):
        from ..progress import Progress
        self.name, self.t0, self.stream = name, time.monotonic(), sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", None) and self.stream.isatty())
        self.lines = self.tty or estimate >= LOG_ABOVE
        self.next_line, self.fraction, self.finished = self.t0 + LOG_EVERY, 0.0, False
        if self.lines:
            pieces = f"{n_units} pieces on {n_jobs} cores, " if n_units > 1 else ""
            where = f" (once per model version, cached in {cache_label})" if cache_label else ""
            amount = f"{size / 1e6:.1f} MB" if size >= 1e5 else f"{size / 1e3:.0f} kB"
            self._say(f"compiling {name}: {amount} of C, {pieces}about {_seconds(estimate)}{where}")
        self.bar = Progress(f"compiling {name}", enabled=self.tty, delay=0.5)

    def _say(self, text):
        print(f"castor_casadi: {text}", file=self.stream, flush=True)

    def update(self, left: float) -> None:
        """Show the progress with an estimate of the seconds left."""
        now = time.monotonic()
        elapsed = now - self.t0
        self.fraction = max(self.fraction, min(elapsed / (elapsed + left) if left > 0 else 1.0, 0.99))
        self.bar.update(self.fraction)
        if self.lines and not self.tty and now >= self.next_line:
            self._say(f"compiling {self.name}: {int(100 * self.fraction)}% after {_seconds(elapsed)}, "
                      f"about {_seconds(left)} left")
            self.next_line += LOG_EVERY

    def close(self, peak_mb: float) -> None:
        self.bar.__exit__(None, None, None)
        if self.lines:
            state = "compiled" if self.finished else "stopped compiling"
            self._say(f"{state} {self.name} in {time.monotonic() - self.t0:.1f} s (largest compiler "
                      f"{peak_mb:.0f} MB)")


def _seconds(s: float) -> str:
    return f"{s:.0f} s" if s >= 10 else f"{s:.1f} s"
