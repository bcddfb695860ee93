"""A progress display for runs that take more than a couple of seconds (stderr, one line)."""
from __future__ import annotations

import sys
import time


class Progress:
    """``with Progress("simulate") as bar: bar.update(fraction, note)``; silent for the first
    ``delay`` seconds, and when ``enabled`` is False."""

    def __init__(self, label: str, enabled: bool = True, delay: float = 2.0, stream=None):
        self.label, self.enabled, self.delay = label, enabled, delay
        self.stream = stream or sys.stderr
        self.start = time.perf_counter()
        self.shown = False
        self._last = 0.0

    def update(self, fraction: float, note: str = "") -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        if now - self.start < self.delay or now - self._last < 0.2:
            return
        self._last = now
        fraction = min(max(fraction, 0.0), 1.0)
        bar = "#" * int(30 * fraction)
        self.stream.write(f"\r{self.label} [{bar:<30}] {100 * fraction:5.1f}% {note}  ")
        self.stream.flush()
        self.shown = True

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        if self.shown:
            self.stream.write(f"\r{self.label} done in {time.perf_counter() - self.start:.1f} s"
                              + " " * 40 + "\n")
            self.stream.flush()
        return False
