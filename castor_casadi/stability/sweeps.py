"""Eigenvalues of the free chair over speed, castor trail and castor mass, and the critical speeds."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .linearise import crossings
from .linear import linearisation
from .masses import with_castor_masses
from .modes import classify, growth

#: the x variables a sweep may run over besides the speed: "L_ex" (every castor's trail, m),
#: "castor_mass" (scale of the realistic castor masses and inertias, castor_casadi.stability.masses)
PARAMETERS = {"v_wc": "m/s", "L_ex": "m", "castor_mass": "-"}
#: grid the critical speeds are bracketed on (at least), over the range of the speeds
BRACKET_POINTS = 41


@dataclass(frozen=True)
class Sweep:
    """Eigenvalues over one variable ``x`` (``PARAMETERS``): ``values``, ``modes`` (a tuple of
    modes.Mode per value, sorted by descending real part), ``states`` (the minimal state), the speed
    and curvature of the runs (speed None for a speed sweep), ``b_P`` (the push line of each point)."""
    chair: str
    x: str
    values: np.ndarray
    modes: tuple
    states: tuple
    kappa: float
    speed: float | None
    b_P: np.ndarray
    F_P: np.ndarray
    caregiver: str

    @property
    def unit(self) -> str:
        return PARAMETERS[self.x]

    @property
    def eigenvalues(self) -> np.ndarray:
        return np.array([[m.eigenvalue for m in row] for row in self.modes])

    @property
    def growth(self) -> np.ndarray:
        """Largest real part of the non-neutral eigenvalues at each value, 1/s."""
        return np.array([growth(row) for row in self.modes])

    def oscillatory(self) -> np.ndarray:
        """The values where an oscillatory mode exists."""
        return self.values[[any(m.kind == "oscillatory" for m in row) for row in self.modes]]


def _chair_at(chair, x: str, value: float):
    if x == "L_ex":
        return chair.with_(**{f"{c.name}.L_ex": value for c in chair.castors})
    if x == "castor_mass":
        return with_castor_masses(chair, value)
    return chair


def modes_at(chair, v_wc: float, kappa: float = 0.0, caregiver: str = "free", method: str = "tmt",
             frame: str = "body", branch: str = "trailing"):
    """(modes, LinearModel, OperatingPoint) of ``chair`` at one speed and curvature."""
    lin = linearisation(chair.structure, caregiver, method, frame)
    lm, op = lin.at(chair, v_wc, kappa, branch)
    return classify(lm.A, lm.states, lin.labels, v_wc, lin.neutral(kappa, op), lin.scales(chair)), lm, op


def sweep(chair, x: str, values, v_wc: float | None = None, kappa: float = 0.0, caregiver: str = "free",
          method: str = "tmt", frame: str = "body", branch: str = "trailing") -> Sweep:
    """Modes of ``chair`` (a built-in name, a chair file, a Chair or thesis Parameters) at each of
    ``values`` of ``x`` ("v_wc": the speeds; "L_ex", "castor_mass": at speed ``v_wc``)."""
    from ..chair import as_chair
    chair = as_chair(chair)
    if x not in PARAMETERS:
        raise ValueError(f"sweep over {x!r}; allowed: {', '.join(PARAMETERS)}")
    values = np.asarray(values, float).ravel()
    if not values.size or not np.all(np.isfinite(values)):
        raise ValueError(f"sweep over {x}: {values.size} values, allowed: at least one, all finite")
    if x != "v_wc" and v_wc is None:
        raise ValueError(f"sweep over {x}: give the speed v_wc of the runs")
    rows, states, b_P, F_P = [], None, [], []
    for value in values:
        ch = _chair_at(chair, x, float(value))
        v = float(value) if x == "v_wc" else float(v_wc)
        modes, lm, op = modes_at(ch, v, kappa, caregiver, method, frame, branch)
        rows.append(modes)
        states = lm.states
        b_P.append(op.b_P)
        F_P.append(op.F_P)
    return Sweep(chair=chair.name, x=x, values=values, modes=tuple(rows), states=states, kappa=kappa,
                 speed=None if x == "v_wc" else float(v_wc), b_P=np.array(b_P), F_P=np.array(F_P),
                 caregiver=caregiver)


@dataclass(frozen=True)
class CriticalSpeed:
    """A speed (m/s) where the largest real part of the non-neutral eigenvalues changes sign;
    ``stabilising``: stable above it; ``mode``: the mode that crosses, as it is just on the unstable side
    (CRITICAL_OFFSET relative; at the crossing itself it meets the neutral forward speed's zero)."""
    speed: float
    stabilising: bool
    mode: object

    @property
    def oscillatory(self) -> bool:
        return self.mode.kind == "oscillatory"

    def as_json(self) -> dict:
        return {"speed": self.speed, "stabilising": self.stabilising, "kind": self.mode.kind,
                "dominant": self.mode.dominant, "frequency": self.mode.frequency}


#: relative distance from a critical speed at which its crossing mode is classified
CRITICAL_OFFSET = 1e-4


def critical_speeds(chair, speeds, kappa: float = 0.0, caregiver: str = "free", method: str = "tmt",
                    frame: str = "body", branch: str = "trailing", known: Sweep | None = None,
                    decimals: int | None = None) -> list[CriticalSpeed]:
    """The speeds in [min, max] of ``speeds`` where the largest real part of the non-neutral
    eigenvalues changes sign (castor_casadi.stability.linearise.crossings: bracketed on at least BRACKET_POINTS
    speeds, refined by bisection to 1e-10 relative). ``known``: a speed sweep of the same chair with the
    same settings (`sweep`), whose modes are used at its speeds instead of solving them again (the same
    numbers). ``decimals``: refine only until the bracket's ends agree when rounded to this many decimals
    (m/s) and the bracket is below CRITICAL_OFFSET / 2 relative (so the printed speed and the side its
    mode is classified on are those of the full refinement); None: to 1e-10 relative."""
    from ..chair import as_chair
    chair = as_chair(chair)
    speeds = np.asarray(speeds, float)
    lo, hi = float(speeds.min()), float(speeds.max())
    if not hi > lo:
        return []
    grid = np.union1d(np.linspace(lo, hi, BRACKET_POINTS), speeds)
    solved = {}
    if known is not None:
        if known.x != "v_wc" or known.kappa != kappa or known.caregiver != caregiver:
            raise ValueError(f"critical speeds: the known sweep runs over {known.x} at kappa = {known.kappa:g} "
                             f"with the {known.caregiver} caregiver; allowed: a speed sweep (v_wc) at kappa = "
                             f"{kappa:g} with the {caregiver} caregiver")
        solved = {float(v): modes for v, modes in zip(known.values, known.modes)}

    def at(v):
        v = float(v)
        return solved[v] if v in solved else modes_at(chair, v, kappa, caregiver, method, frame, branch)[0]

    def eigenvalues(v):
        return np.array([m.eigenvalue for m in at(v) if m.kind != "neutral"] or [-math.inf])
    done = None
    if decimals is not None:
        def done(a, b):
            return b - a < 0.5 * CRITICAL_OFFSET * a and f"{a:.{decimals}f}" == f"{b:.{decimals}f}"
    out = []
    for c in crossings(eigenvalues, grid, tol=1e-10, done=done):
        side = c.speed * (1 - CRITICAL_OFFSET if c.stabilising else 1 + CRITICAL_OFFSET)
        mode = max((m for m in at(side) if m.kind != "neutral"), key=lambda m: m.eigenvalue.real)
        out.append(CriticalSpeed(c.speed, c.stabilising, mode))
    return out
