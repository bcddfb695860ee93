"""Castor flutter (shimmy): the oscillatory swivel modes of each castor, the speeds where one crosses into
the right half-plane (a Hopf pair: flutter onset, or its recovery at a higher speed) and the stability
chart of flutter onset over speed and the castor's trail or swivel damping (issue 20; docs/stability.md).

A castor's swivel mode is an oscillatory mode whose largest share of the motion is one castor's: its
swivel, its mount's slide or its tyre's force (modes.Mode.dominant "swivel f1", "mount f1", "tyre f1").
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .linearise import crossings
from .sweeps import BRACKET_POINTS, Sweep, modes_at

#: parts of a castor's motion in the mode labels (castor_casadi.stability.linear)
CASTOR_PARTS = ("swivel", "mount", "tyre")
#: the flutter speeds are located to this relative bracket (the issue asks for 1e-6)
FLUTTER_TOL = 1e-9
#: the chart's variables besides the speed: every castor's trail, or every castor's swivel damping
CHART_PARAMETERS = {"L_ex": "m", "c_delta": "N m s/rad"}


def castor_of(mode) -> str | None:
    """The castor an oscillatory mode belongs to (its dominant part is that castor's swivel, mount or
    tyre), else None."""
    if mode.kind != "oscillatory":
        return None
    part, _, castor = mode.dominant.partition(" ")
    return castor if part in CASTOR_PARTS and castor else None


def swivel_modes(modes, castor: str) -> list:
    """The oscillatory swivel modes of ``castor`` among ``modes`` (one per complex pair, Im > 0)."""
    return [m for m in modes if castor_of(m) == castor and m.eigenvalue.imag > 0]


def growth(modes, castor: str) -> float:
    """Largest real part (1/s) of a castor's oscillatory swivel modes, -inf without one."""
    values = [m.eigenvalue.real for m in swivel_modes(modes, castor)]
    return max(values) if values else -math.inf


@dataclass(frozen=True)
class FlutterSpeed:
    """A speed (m/s) where an oscillatory swivel mode of ``castor`` crosses the imaginary axis: "onset"
    (unstable above) or "recovery" (stable above); ``frequency`` (Hz) of the pair there."""
    speed: float
    frequency: float
    castor: str
    direction: str

    def as_json(self) -> dict:
        return {"speed": self.speed, "frequency": self.frequency, "castor": self.castor,
                "direction": self.direction}


def flutter_speeds(chair, speeds, kappa: float = 0.0, caregiver: str = "free", method: str = "tmt",
                   frame: str = "body", known: Sweep | None = None, tol: float = FLUTTER_TOL) -> list:
    """The flutter speeds of every castor in [min, max] of ``speeds``: where the largest real part of its
    oscillatory swivel modes changes sign with the pair present on both sides (a real pair that merges
    into a complex one is not a flutter). Bracketed on ``speeds`` and BRACKET_POINTS even speeds
    (``known``: a speed sweep whose modes are reused), refined by bisection to ``tol`` relative."""
    speeds = np.asarray(speeds, float)
    lo, hi = float(speeds.min()), float(speeds.max())
    if not hi > lo:
        return []
    grid = np.union1d(np.linspace(lo, hi, BRACKET_POINTS), speeds)
    solved = {} if known is None else {float(v): m for v, m in zip(known.values, known.modes)}

    def at(v):
        v = float(v)
        if v not in solved:
            solved[v] = modes_at(chair, v, kappa, caregiver, method, frame)[0]
        return solved[v]
    out = []
    for c in (castor.name for castor in chair.castors):
        def eigenvalues(v, c=c):
            return np.array([m.eigenvalue for m in swivel_modes(at(v), c)] or [-math.inf])
        for x in crossings(eigenvalues, grid, tol=tol):
            a, b = x.speed * (1 - 10 * tol), x.speed * (1 + 10 * tol)
            if not (swivel_modes(at(a), c) and swivel_modes(at(b), c)):
                continue                       # the pair appears or vanishes there: no Hopf crossing
            out.append(FlutterSpeed(x.speed, abs(x.eigenvalue.imag) / (2 * np.pi), c,
                                    "recovery" if x.stabilising else "onset"))
    return sorted(out, key=lambda f: (f.castor, f.speed))


def oscillatory_swivel_modes(sweep: Sweep) -> dict:
    """castor -> per speed of a speed sweep, that castor's oscillatory swivel modes (as_json)."""
    castors = sorted({c for row in sweep.modes for c in map(castor_of, row) if c})
    return {c: [[m.as_json() for m in swivel_modes(row, c)] for row in sweep.modes] for c in castors}


@dataclass(frozen=True)
class Chart:
    """The growth rate (1/s) of the castors' oscillatory swivel modes over ``x`` (CHART_PARAMETERS, every
    castor alike) and speed: ``growth[i, j]`` at values[i], speeds[j] (-inf: no oscillatory swivel
    mode); its zero contour is the flutter boundary."""
    chair: str
    x: str
    values: np.ndarray
    speeds: np.ndarray
    growth: np.ndarray
    caregiver: str

    def onset(self) -> np.ndarray:
        """The lowest swept speed at which each value flutters (nan: none)."""
        out = np.full(self.values.size, np.nan)
        for i, row in enumerate(self.growth):
            hit = np.flatnonzero(row > 0)
            if hit.size:
                out[i] = self.speeds[hit[0]]
        return out


def chart(chair, x: str, values, speeds, kappa: float = 0.0, caregiver: str = "constraint",
          method: str = "tmt") -> Chart:
    """The flutter chart of ``chair`` over every castor's ``x`` and the speeds."""
    if x not in CHART_PARAMETERS:
        raise ValueError(f"flutter chart over {x!r}; allowed: {', '.join(CHART_PARAMETERS)}")
    values, speeds = np.asarray(values, float), np.asarray(speeds, float)
    grid = np.full((values.size, speeds.size), -math.inf)
    for i, value in enumerate(values):
        ch = chair.with_(**{f"{c.name}.{x}": float(value) for c in chair.castors})
        for j, v in enumerate(speeds):
            modes = modes_at(ch, float(v), kappa, caregiver, method)[0]
            grid[i, j] = max(growth(modes, c.name) for c in ch.castors)
    return Chart(chair.name, x, values, speeds, grid, caregiver)


def damping_for(chair, speed: float = 3.0, kappa: float = 0.0, caregiver: str = "constraint",
                method: str = "tmt", c_max: float = 10.0, tol: float = 1e-2):
    """The least swivel damping c_delta (N m s/rad, every castor alike, from the chair's own) for which no
    castor flutters at any speed up to ``speed`` (the castors' oscillatory swivel modes all decay on
    BRACKET_POINTS speeds from 5 % of it up to it): bisection to ``tol`` relative (two digits, a designer's);
    None when even ``c_max`` does not do it. The design report's flutter line (issue 19)."""
    speeds = np.linspace(0.05 * speed, speed, BRACKET_POINTS)

    def fine(c):
        ch = chair.with_(**{f"{k.name}.c_delta": c for k in chair.castors})
        return not flutter_band(ch, speeds, kappa, caregiver, method)
    c0 = max(k.c_delta for k in chair.castors)
    if fine(c0):
        return c0
    lo, hi = c0, max(2 * c0, 1e-3)                  # bracketed by doubling (most checks fail fast)
    while not fine(hi):
        if hi >= c_max:
            return None
        lo, hi = hi, min(2 * hi, c_max)
    while hi - lo > tol * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if fine(mid) else (mid, hi)
    return hi


def flutter_band(chair, speeds, kappa=0.0, caregiver="constraint", method="tmt") -> list:
    """Whether a castor flutters (an oscillatory swivel mode grows) at one of ``speeds``: [the first such
    speed, from the fastest down] or []."""
    for v in sorted(map(float, speeds), reverse=True):
        if max(growth(modes_at(chair, v, kappa, caregiver, method)[0], c.name) for c in chair.castors) > 0:
            return [v]
    return []


def design_flutter(chair, speeds=(0.1, 3.0), kappa: float = 0.0, caregiver: str = "constraint",
                   method: str = "tmt", target: float = 3.0) -> dict:
    """A design's flutter numbers (issue 19's design report line): the flutter speeds over ``speeds``
    (min, max) and the swivel damping c_delta that keeps every castor from fluttering up to ``target``."""
    grid = np.linspace(float(min(speeds)), float(max(speeds)), BRACKET_POINTS)
    found = flutter_speeds(chair, grid, kappa, caregiver, method)
    onset = [f for f in found if f.direction == "onset"]
    return {"flutter_speeds": [f.as_json() for f in found],
            "onset": onset[0].speed if onset else None,
            "c_delta_for_target": damping_for(chair, target, kappa, caregiver, method), "target": target}
