"""Ctrl-C that ends a run cleanly, and background processes that end with their parent.

CasADi catches a ``KeyboardInterrupt`` raised inside its callbacks and integrators (CVODES then reports
``CV_RHSFUNC_FAIL`` and prints two lines), and IPOPT returns normally after one. `handling()` therefore
records every SIGINT in a flag; it raises ``KeyboardInterrupt`` at once except inside a `deferred()`
block (a CasADi solver or integrator call), after which `check()` raises it. The command line turns it
into exit status 130 and the writers (castor_casadi.io) refuse to write once it was requested.

`init_worker` is the initializer of worker processes (the figure pool of ``study``): workers ignore
SIGINT (only the parent reports it) and die with their parent, also when the parent is killed with
SIGKILL (Linux: ``PR_SET_PDEATHSIG``; everywhere: a thread that watches the parent's pid).
"""
from __future__ import annotations

import contextlib
import os
import signal
import sys
import threading

_requested = False
_deferring = 0


class CommittedInterrupt(KeyboardInterrupt):
    """A Ctrl-C that arrived while files were committed (`shielded`): the commit completed first, so the
    new files are all in place."""


def requested() -> bool:
    """Whether a SIGINT arrived during the current `handling()` block."""
    return _requested


def check() -> None:
    """Raise ``KeyboardInterrupt`` if a SIGINT was requested (call after CasADi returns)."""
    if _requested:
        raise KeyboardInterrupt


def _on_sigint(signum, frame):
    global _requested
    _requested = True
    if not _deferring:
        raise KeyboardInterrupt


@contextlib.contextmanager
def deferred():
    """A CasADi call that must not see a ``KeyboardInterrupt``: a SIGINT during the block is raised
    when it ends (solver and integrator calls are short: a step, one IPOPT solve)."""
    global _deferring
    _deferring += 1
    try:
        yield
    finally:
        _deferring -= 1
    check()


@contextlib.contextmanager
def shielded():
    """A short critical section (the commit of output files, castor_casadi.io.commit): a SIGINT during
    the block is recorded and raised as `CommittedInterrupt` when it ends, also outside `handling()`
    (the main thread then records SIGINT for the block's duration)."""
    global _deferring, _requested
    before = _requested
    previous = None
    if threading.current_thread() is threading.main_thread() and signal.getsignal(signal.SIGINT) is not _on_sigint:
        previous = signal.signal(signal.SIGINT, _on_sigint)
    _deferring += 1
    try:
        yield
    finally:
        _deferring -= 1
        if previous is not None:
            signal.signal(signal.SIGINT, previous)
    if _requested and not before:
        if previous is not None:
            _requested = False                  # outside handling(): the flag was ours for the block
        raise CommittedInterrupt


@contextlib.contextmanager
def handling():
    """Record SIGINT in the flag of `requested` while the block runs (the main thread only)."""
    global _requested
    _requested = False
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, _on_sigint)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        _requested = False


@contextlib.contextmanager
def children_ignore_sigint():
    """Start background processes inside this block: they begin with SIGINT ignored (SIG_IGN is kept
    through fork and exec, and a Python that starts with SIGINT ignored leaves it so), so a Ctrl-C at
    the terminal, which reaches the whole process group, cannot interrupt a worker while it still
    imports, before `init_worker` runs (that printed a traceback per worker). Keep the block to the
    spawning itself: a SIGINT to this process during it (milliseconds per process) is ignored too.
    The signal mask would not do: multiprocessing's spawn starts its children with none."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


def init_worker(parent_pid: int) -> None:
    """Initializer of a background worker process: ignore SIGINT, end with the parent."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if sys.platform.startswith("linux"):
        try:
            import ctypes
            libc = ctypes.CDLL(None, use_errno=True)
            PR_SET_PDEATHSIG = 1
            libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0)
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent_pid:            # the parent died before the line above
        os._exit(1)
    threading.Thread(target=_watch_parent, args=(parent_pid,), daemon=True, name="parent-watch").start()


def _watch_parent(parent_pid: int, interval: float = 0.5) -> None:
    import time
    while True:
        time.sleep(interval)
        if os.getppid() != parent_pid:
            os._exit(1)
