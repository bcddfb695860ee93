"""The explorer's heavy work off the page: the main job and DESIGN.md, each in a child process.

A child process (a fresh interpreter on the server's module path, no state shared with the server) can
be cancelled at any moment, also inside IPOPT's C code, which a thread cannot; its standard output and
error go to the null device, it ignores Ctrl-C (the server ends it) and dies with the server
(castor_casadi.interrupts.init_worker). The job (kind, chair, summary) goes to its standard input as a
pickle; it answers on a pipe with pickled frames: ("stage", text)..., then ("done", result) or
("error", one line). `Job.poll` reads them without waiting.

- "optimise": library.optimise from the chair's values (the result dict: verdict, the optimum's chair);
- "report": library.design_report into a temporary folder, returned as the bytes of DESIGN.zip
  (DESIGN.md, its figures and design.toml).
"""
from __future__ import annotations

import io
import os
import pickle
import struct
import subprocess
import sys
import tempfile
import time
import zipfile
from pathlib import Path

from ..interrupts import children_ignore_sigint

TITLES = {"optimise": "optimise", "report": "DESIGN.md"}
_RUNNING: set = set()
_HEADER = struct.Struct("<Q")


def _send(fd: int, message) -> None:
    data = pickle.dumps(message)
    os.write(fd, _HEADER.pack(len(data)))
    view = memoryview(data)
    while view:
        view = view[os.write(fd, view):]


def child_main(parent: int, fd: int) -> None:
    """The child process: read the job from standard input, answer on file descriptor ``fd``."""
    from ..interrupts import init_worker
    init_worker(parent)
    kind, chair, summary = pickle.load(sys.stdin.buffer)
    null = os.open(os.devnull, os.O_WRONLY)
    os.dup2(null, 1)
    os.dup2(null, 2)
    try:
        from . import library
        if kind == "optimise":
            _send(fd, ("stage", "solving the NLP (IPOPT), verifying by root solves"))
            result = library.optimise(chair)
        else:
            _send(fd, ("stage", "re-evaluation, tolerances, Monte Carlo, figures"))
            with tempfile.TemporaryDirectory() as folder:
                top = Path(folder) / "design"
                paths = library.design_report(chair, summary, top)
                buffer = io.BytesIO()
                with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as z:
                    for p in paths:
                        z.write(p, p.relative_to(top).as_posix())
                result = buffer.getvalue()
        _send(fd, ("done", result))
    except Exception as exc:                   # noqa: BLE001 (one line to the page)
        text = str(exc) if isinstance(exc, (ValueError, RuntimeError)) else f"{type(exc).__name__}: {exc}"
        _send(fd, ("error", text.strip() or type(exc).__name__))


class Job:
    """A child process running ``kind`` on ``chair`` (and, for "report", an optimum's summary)."""

    def __init__(self, kind, chair, summary=None):
        if kind not in TITLES:
            raise ValueError(f"job {kind!r}; allowed: {', '.join(TITLES)}")
        self.kind, self.started, self.stage = kind, time.monotonic(), "starting"
        read, write = os.pipe()
        env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in sys.path if p))
        code = f"from castor_casadi.explore.jobs import child_main; child_main({os.getpid()}, {write})"
        with children_ignore_sigint():
            self._process = subprocess.Popen([sys.executable, "-c", code], stdin=subprocess.PIPE,
                                             stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                             pass_fds=(write,), env=env)
        os.close(write)
        os.set_blocking(read, False)
        self._read, self._buffer = read, b""
        try:
            self._process.stdin.write(pickle.dumps((kind, chair, summary)))
            self._process.stdin.close()
        except BrokenPipeError:
            pass
        _RUNNING.add(self)

    @property
    def elapsed(self) -> float:
        return time.monotonic() - self.started

    def _frames(self):
        while True:
            try:
                chunk = os.read(self._read, 1 << 20)
            except BlockingIOError:
                break
            if not chunk:
                break
            self._buffer += chunk
        while len(self._buffer) >= _HEADER.size:
            (n,) = _HEADER.unpack_from(self._buffer)
            if len(self._buffer) < _HEADER.size + n:
                break
            yield pickle.loads(self._buffer[_HEADER.size:_HEADER.size + n])
            self._buffer = self._buffer[_HEADER.size + n:]

    def poll(self):
        """None while running, else ("done", result) or ("error", text)."""
        ended = self._process.poll() is not None
        for kind, value in self._frames():
            if kind == "stage":
                self.stage = value
            else:
                self._end()
                return kind, value
        if ended:
            self._end()
            return "error", (f"the {TITLES[self.kind]} process ended without a result (exit status "
                             f"{self._process.returncode})")
        return None

    def cancel(self) -> None:
        if self._process.poll() is None:
            self._process.terminate()
            try:
                self._process.wait(2.0)
            except subprocess.TimeoutExpired:
                self._process.kill()
                self._process.wait()
        self._end()

    def _end(self):
        if self in _RUNNING:
            _RUNNING.discard(self)
            os.close(self._read)


def start(kind, chair, summary=None) -> Job:
    return Job(kind, chair, summary)


def stop_all() -> None:
    """Cancel every job still running (the server is stopping)."""
    for job in list(_RUNNING):
        job.cancel()
