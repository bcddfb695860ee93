"""Hands-off stability of a design: what decides it, the criterion the NLP constrains, and the eigenvalue
check the report gives (docs/optimiser.md, "Hands-off stability").

The chair is pushed by a constant force F_P along b1 on the line that needs no free moment and is not
steered (`castor_casadi.stability`, caregiver "free"); its castors have realistic masses (0.5 kg fork,
0.3 kg wheel, `stability.masses`). Its forward speed is neutral. It leaves the straight line by itself
when a real eigenvalue crosses zero, and a real eigenvalue crosses zero where a neighbouring steady motion
exists with the same inputs: a steady turn of small curvature kappa that needs the same free moment as
the straight run. The free chair applies the same force at the same place in both, so that is where

    S = dM'_P/dkappa (kappa = 0) = 0,

M'_P the free moment about the push bar's origin (Eq. 20 at b_P = 0). For S > 0 a turn needs a moment
the constant push does not give: the chair straightens itself, stable; for S < 0 a turn needs less than the
straight run, so a disturbance grows: the chair turns away. In uniform circular motion every inertial force
scales with v^2 and rolling resistance does not depend on v, so exactly

    S(v) = S_0 + S_2 v^2,      S_2 ~ m a_G (the centrifugal force at G, a_G ahead of the axle),

and the critical speed is v_c = sqrt(-S_0 / S_2) where S_0 and S_2 differ in sign. `slope` computes S
exactly (the implicit function theorem on the steady solver's steady residual); the NLP constrains S >= 0 at
both ends of [V, top] (blocks/hands_off.py), which is S >= 0 at every speed between. The criterion leaves
out one coupling: in the neighbouring motion the push and the rolling resistance no longer balance, so the
chair accelerates along b1, and castors with mass off their swivel axes feel that acceleration (a relative
5e-4 of the default design's critical speed); the report therefore also gives the eigenvalues
(`stability.critical_speeds`), which are exact, and the critical speed it states is theirs.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..parameters import ParameterError

#: the speed band of the report (walking speeds), m/s
SPEED_BAND = (0.3, 1.5)
#: speeds of the report's eigenvalue sweep over the band
BAND_POINTS = 13


def with_realistic_masses(chair):
    """The chair with every castor's realistic masses and inertias (`stability.with_castor_masses`)."""
    from ..stability.masses import with_castor_masses
    return with_castor_masses(chair)


def analysable(chair) -> str:
    """'' when the hands-off analysis applies to ``chair``, else why not."""
    if chair.load_mode != "shares":
        return (f"chair {chair.name} is in load mode {chair.load_mode}: the free chair's stability is analysed in "
                "load mode shares only (castor_casadi.stability: its free moment acts about the pitched b3)")
    return ""


def straight_tangent(chair, v: float, swivel: str = "multibody"):
    """(w, z, slope) of the straight run of ``chair`` at speed v: the steady solver's unknowns w (design.steady),
    their derivative z = dw/dkappa and the slope S = dM'_P/dkappa (N m per 1/m), all at kappa = 0."""
    from . import steady
    chair = chair.with_(v_wc=float(v))
    state = steady.solve(chair, 0.0, branch="trailing", swivel=swivel)
    layout = chair.p_layout()
    p = chair.to_vector()
    p[layout.index("kappa")] = 0.0
    w = steady.root(chair, state, swivel, p)
    R_w, R_p, _, _ = (np.asarray(x) for x in steady.derivatives(chair.structure, swivel)(w, p))
    z = -np.linalg.solve(R_w, R_p[:, layout.index("kappa")])
    slope = float(np.asarray(steady.tangent(chair.structure, swivel)(w, p, z)[1]).ravel()[0])
    return w, z, slope


def slope(chair, v: float, swivel: str = "multibody") -> float:
    """S = dM'_P/dkappa at kappa = 0 (N m per 1/m) of the straight run at speed v (exact)."""
    return straight_tangent(chair, v, swivel)[2]


@dataclass(frozen=True)
class Criterion:
    """S(v) = S_0 + S_2 v^2 of one chair on one floor, and the speed where it changes sign (None: none)."""
    S_0: float
    S_2: float

    def at(self, v: float) -> float:
        return self.S_0 + self.S_2 * v * v

    @property
    def critical_speed(self) -> float | None:
        r = -self.S_0 / self.S_2 if self.S_2 != 0 else -1.0
        return math.sqrt(r) if r > 0 else None

    def stable_at(self, v: float) -> bool:
        return self.at(v) > 0

    def as_json(self) -> dict:
        return {"S_0": self.S_0, "S_2": self.S_2, "critical_speed": self.critical_speed}


def criterion(chair, swivel: str = "multibody", speeds=(0.5, 1.0)) -> Criterion:
    """The criterion of ``chair`` (on its own floor) from S at two speeds (exact: S is affine in v^2)."""
    a, b = (float(v) for v in speeds)
    Sa, Sb = slope(chair, a, swivel), slope(chair, b, swivel)
    S_2 = (Sb - Sa) / (b * b - a * a)
    return Criterion(Sa - S_2 * a * a, S_2)


def check_stable_from(plan, value):
    """The speed V (m/s) from which the design must be hands-off stable, or None (off); sets the plan's
    limits (``stable_from``, ``hands_off_speeds``: the constraint's two speeds) or its note."""
    band = check_band(plan.value("speeds"))
    plan.limits["speed_band"] = band
    given = "stable_from" in plan.given
    if value in (None, False, "off"):
        return None
    why = analysable(plan.chair)
    if why:
        if given:
            raise ParameterError(f"--stable-from {value} does not apply: {why}")
        plan.limits["hands_off_note"] = why
        return None
    V = plan.chair.use.v_wc if value == "v_wc" else value
    if isinstance(V, bool) or not isinstance(V, (int, float)) or not math.isfinite(V) or V <= 0:
        raise ParameterError(f"stable_from = {value!r} m/s; allowed: a speed > 0, 'v_wc' (the chair's speed) or 'off'")
    if V >= band[1]:
        raise ParameterError(f"stable_from = {V:g} m/s is not below the speed band's top {band[1]:g} m/s (--speeds); "
                             "allowed: 0 < stable_from < the band's top, or 'off'")
    from .blocks.hands_off import SPEED_MARGIN
    plan.limits["stable_from"] = float(V)
    plan.limits["hands_off_speeds"] = (float(V) * (1 - SPEED_MARGIN), float(band[1]))
    return float(V)


def check_band(band) -> tuple:
    lo, hi = (float(x) for x in band)
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
        raise ParameterError(f"speeds = ({lo!r}, {hi!r}) m/s (--speeds LO:HI); allowed: 0 < LO < HI")
    return lo, hi


# --- the eigenvalue check -----------------------------------------------------------------------------
@dataclass(frozen=True)
class FloorStability:
    """The hands-off stability of one chair on one floor over the speed band (realistic castor masses):
    the critical speeds (eigenvalues), the largest real part at the design speed (growth rate, 1/s) and the
    criterion."""
    surface: str
    critical_speeds: tuple          # stability.CriticalSpeed
    growth_rate: float              # largest real part of the non-neutral eigenvalues at v_design, 1/s
    v_design: float
    criterion: Criterion
    speeds: np.ndarray              # the band's speeds of the sweep
    growth: np.ndarray              # growth rate at each

    @property
    def e_folding_time(self) -> float:
        """1 / |growth rate| (s): the time a disturbance takes to grow (unstable) or decay (stable) by e."""
        return math.inf if self.growth_rate == 0 else 1.0 / abs(self.growth_rate)

    @property
    def stable_from(self) -> float | None:
        """The lowest speed of the band from which the chair is stable up to the band's top (None: not
        stable at the top)."""
        if self.growth[-1] >= 0:
            return None
        lo = float(self.speeds[0])
        for c in self.critical_speeds:
            if c.stabilising:
                lo = max(lo, c.speed)
            else:
                return None if c.speed >= self.speeds[-1] else math.nan
        return lo

    def as_json(self) -> dict:
        return {"surface": self.surface, "critical_speeds": [c.as_json() for c in self.critical_speeds],
                "growth_rate": self.growth_rate, "e_folding_time": self.e_folding_time, "v_design": self.v_design,
                "stable_from": self.stable_from, "criterion": self.criterion.as_json(),
                "speeds": self.speeds.tolist(), "growth": self.growth.tolist()}


def analyse(chair, surface: str, band=SPEED_BAND, v_design: float | None = None, swivel: str = "multibody",
            n: int = BAND_POINTS) -> FloorStability:
    """`FloorStability` of ``chair`` (its castors given realistic masses here) on ``surface``."""
    from ..stability import sweeps
    from ..stability.modes import growth
    ch = with_realistic_masses(chair).on(surface)
    v_design = chair.use.v_wc if v_design is None else float(v_design)
    speeds = np.round(np.linspace(band[0], band[1], n), 12)
    if band[0] <= v_design <= band[1]:
        i = int(np.argmin(np.abs(speeds - v_design)))
        if abs(speeds[i] - v_design) < 1e-9:
            speeds[i] = v_design
        else:
            speeds = np.sort(np.append(speeds, v_design))
    sw = sweeps.sweep(ch, "v_wc", speeds)
    crit = tuple(_critical(ch, sw))
    g = np.array([growth(row) for row in sw.modes])
    at = float(g[int(np.argmin(np.abs(speeds - v_design)))]) if band[0] <= v_design <= band[1] else float(
        growth(sweeps.modes_at(ch, v_design)[0]))
    return FloorStability(surface, crit, at, v_design, criterion(ch, swivel), speeds, g)


def _critical(chair, sw, tol: float = 1e-5):
    """The critical speeds of a speed sweep: bracketed on its own speeds, refined by bisection to ``tol``
    relative (stability.CriticalSpeed, its mode classified just on the unstable side)."""
    from ..stability.linearise import crossings
    from ..stability import sweeps
    known = {float(v): m for v, m in zip(sw.values, sw.modes)}

    def modes(v):
        v = float(v)
        if v not in known:
            known[v] = sweeps.modes_at(chair, v)[0]
        return known[v]

    def eig(v):
        return np.array([m.eigenvalue for m in modes(v) if m.kind != "neutral"] or [-math.inf])
    out = []
    for c in crossings(eig, sw.values, tol=tol):
        side = c.speed * (1 - sweeps.CRITICAL_OFFSET if c.stabilising else 1 + sweeps.CRITICAL_OFFSET)
        mode = max((m for m in modes(side) if m.kind != "neutral"), key=lambda m: m.eigenvalue.real)
        out.append(sweeps.CriticalSpeed(c.speed, c.stabilising, mode))
    return out


def criterion_speed(chair, surfaces, band=SPEED_BAND, swivel: str = "multibody") -> float | None:
    """The lowest speed of the band from which the criterion says ``chair`` (realistic castor masses) is
    hands-off stable on every floor up to the band's top (None: not at the top); no eigenvalues."""
    worst = band[0]
    for sf in surfaces:
        crit = criterion(with_realistic_masses(chair).on(sf), swivel)
        if not crit.stable_at(band[1]):
            return None
        vc = crit.critical_speed
        if vc is not None and vc > band[0]:
            worst = max(worst, vc)
    return worst


def lowest_stable_speed(chair, surfaces, band=SPEED_BAND, swivel: str = "multibody") -> float | None:
    """The lowest speed of the band from which ``chair`` is hands-off stable on every floor: the criterion's
    critical speed refined by the eigenvalues (a bracket of +-2 % around it); the band's bottom when the
    criterion has no crossing there and the chair is stable; None when it is not stable at the band's top."""
    from ..stability.linearise import crossings
    from ..stability import sweeps
    from ..stability.modes import growth
    worst = band[0]
    for sf in surfaces:
        ch = with_realistic_masses(chair).on(sf)
        crit = criterion(ch, swivel)
        if not crit.stable_at(band[1]):
            return None
        vc = crit.critical_speed
        if vc is None or vc <= band[0]:
            continue

        def eig(v, ch=ch):
            return np.array([m.eigenvalue for m in sweeps.modes_at(ch, float(v))[0] if m.kind != "neutral"])
        lo, hi = max(band[0], 0.98 * vc), min(band[1], 1.02 * vc)
        found = [c.speed for c in crossings(eig, np.linspace(lo, hi, 3), tol=1e-4) if c.stabilising]
        if not found and growth(sweeps.modes_at(ch, lo)[0]) > 0:
            found = [hi]
        worst = max([worst] + found)
    return worst
