"""Figures drawn off the critical path: background processes that draw while the main process computes.

`Workers(n)` spawns ``n`` processes at once and warms each up (matplotlib imported, its fonts loaded: about
0.6 s of CPU that would otherwise come after the numbers), so that by the time a command has its numbers
the workers are ready. ``submit(function, *args)`` runs a module-level function (its arguments pickled:
a design summary is 27 kB) in a worker; `wait` returns the results in submission order. With ``n = 0``,
or when the pool cannot start or breaks (a calling script without an ``if __name__ == "__main__"``
guard), the functions run in this process instead, so the files are the same either way. Workers ignore
Ctrl-C and end with this process (`castor_casadi.interrupts.init_worker`); an error in the block ends
them at once. A context manager. (`castor_casadi.studies.figures.FigureQueue` is `study`'s own queue
with its progress steps.)
"""
from __future__ import annotations

import sys


def default_workers() -> int:
    """2 on two or more cores, else 0 (draw here). The main job's report is about 2.3 s of CPU of figures
    and drawings (the PNG figures 1.25 s, each drawing's SVG 0.45 s and PDF 0.38 s) after the design, whose
    numbers take the main process about 2 s of CPU on one core; each worker's start-up (the interpreter,
    numpy, CasADi, matplotlib and its fonts: about 0.9 s of CPU) runs on the other core meanwhile. Two
    workers draw the report in half the time after the numbers (measured on two idle cores, whole
    process, warm: one worker 4.4-4.55 s, two 3.8-4.0 s); the jobs are submitted longest first."""
    from ..steady.kernels import default_threads
    return 2 if default_threads() > 1 else 0


def warm_up() -> None:
    """Import matplotlib and load its fonts (a worker's first job)."""
    import io

    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.figure import Figure
    fig = Figure(figsize=(1, 1))
    fig.text(0.5, 0.5, r"$F_P$ φ")
    fig.savefig(io.BytesIO(), format="png", dpi=10)


def spawn_pool(n: int, warm_up_job):
    """A pool of ``n`` spawned processes that ignore Ctrl-C and end with this process
    (`castor_casadi.interrupts.init_worker`), every one started now on ``warm_up_job`` (they would start
    on demand), so that they warm up while this process computes. A Ctrl-C or error while they start
    ends them at once and is raised."""
    import multiprocessing
    import os
    from concurrent.futures import ProcessPoolExecutor

    from ..interrupts import children_ignore_sigint, init_worker
    pool = None
    try:
        with children_ignore_sigint():
            pool = ProcessPoolExecutor(n, mp_context=multiprocessing.get_context("spawn"),
                                       initializer=init_worker, initargs=(os.getpid(),))
            for _ in range(n):
                pool.submit(warm_up_job)
    except BaseException:                        # a Ctrl-C delivered as the block ends
        if pool is not None:
            close_pool(pool, kill=True)
        raise
    return pool


def close_pool(pool, kill: bool = False) -> None:
    """Shut a `spawn_pool` down; ``kill``: end its processes at once (an error or Ctrl-C here)."""
    if kill:
        for process in list(getattr(pool, "_processes", {}).values()):
            process.kill()
    pool.shutdown(wait=True, cancel_futures=True)


class Workers:
    """``n`` spawned figure processes (module docstring)."""

    def __init__(self, n: int):
        self.pool, self.jobs = None, []
        if n > 0:
            self.pool = spawn_pool(n, warm_up)

    def __enter__(self):
        return self

    def __exit__(self, exc_type, *exc):
        self.close(kill=exc_type is not None)
        return False

    def close(self, kill: bool = False) -> None:
        if self.pool is not None:
            close_pool(self.pool, kill)
            self.pool = None

    def submit(self, function, *args) -> None:
        future = None
        if self.pool is not None:
            from concurrent.futures.process import BrokenProcessPool
            try:
                future = self.pool.submit(function, *args)
            except BrokenProcessPool:
                self._broken()
        self.jobs.append((function, args, future, None if future is not None else function(*args)))

    def _broken(self) -> None:
        print("castor_casadi: a figure process failed; drawing the figures in this process", file=sys.stderr)
        self.close()

    def wait(self) -> list:
        """The results of every submitted function, in order, once all have run (a worker's exception is
        raised here)."""
        from concurrent.futures.process import BrokenProcessPool
        results = []
        for function, args, future, result in self.jobs:
            if future is not None:
                try:
                    result = future.result()
                except BrokenProcessPool:
                    if self.pool is not None:
                        self._broken()
                    result = function(*args)
            results.append(result)
        self.jobs = []
        return results
