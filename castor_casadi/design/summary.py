"""`DesignSummary`: everything the design report, the terminal verdict and ``optimise --json`` show.

It is the interface between the design NLP (which fills it from its optimum) and the report
(`castor_casadi.design.tolerance`, `.figures`, `.report`), which only read it. It holds chairs (any chair;
``params``, ``reference`` and ``thesis`` are their thesis `Parameters` for a thesis-shaped chair). SI
units throughout, thesis symbols (docs/conventions.md). `summary_from_parameters` builds one for a fixed
design without the NLP (tests, and the report of a hand-made design), with the scenarios solved by the
exact root solve.

Scenario dicts (``DesignSummary.scenarios``), one per steady motion the design is judged at::

    surface   "hard" | "carpet" (Table I rolling resistance)
    curvature 1/r_turn, 1/m (0: straight line, > 0: right turn)
    P_f       load fraction: the share of the weight on the castors (design/chairs.py), -
    v_wc      forward speed, m/s
    M_P       free moment the caregiver needs at the design's push position b_P, N m
    F_P       push force, N
    b_P_zero  push position that needs no free moment, M'_-P / F_P (Eq. 22), m; None where F_P = 0

Pareto points (``DesignSummary.pareto``): ``{"objectives": {name: value, name: value}, "design": {name:
value}, "chosen": bool}`` with the objectives' names as in `OBJECTIVE_UNITS`.

Active bounds (``DesignSummary.active``): ``{"name", "bound" ("lower" | "upper"), "value", "multiplier",
"reason"}``: ``value`` in the variable's unit, ``multiplier`` the NLP's bound multiplier (objective units
per unit of the variable: what relaxing the bound by one unit would gain), ``reason`` a sentence.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from ..parameters import SURFACES, Parameters, unit
from .chairs import GEOMETRY as GEOMETRY_NAMES
from .chairs import THESIS_CASTOR, THESIS_CHANGES, UPRIGHT, as_chair, display, load_fraction, with_load
from .chairs import reference_of, thesis_of  # noqa: F401 (the report's chairs, as the API gives them)

#: The reference chair's castor: upright, no lateral trail, pushed from behind (b_P = 0).
REFERENCE_CHANGES = UPRIGHT | {"b_P": 0.0}
__all__ = ["DesignSummary", "REFERENCE_CHANGES", "THESIS_CHANGES", "THESIS_CASTOR", "summary_from_parameters"]
#: Default curvature band of the turning effort, 1/m, and the occupant's load range, -.
CURVATURE_BAND = (-1.0, 1.0)
P_F_RANGE = (0.25, 0.45)
#: Geometric parameters a designer builds (and the tolerance analysis varies), with their units.
GEOMETRY = {name: unit(name) for name in ("phi_x", "phi_y", "sigma", "L_ex", "L_ey", "L_df", "b_P")}
#: Units and axis labels of the objectives a Pareto point may carry.
OBJECTIVE_UNITS = GEOMETRY | {"turning_effort": "-", "free_moment": "N m"}   # a front may be over any of GEOMETRY
OBJECTIVE_LABELS = {"turning_effort": "turning effort (RMS M_P / reference chair's)", "b_P": "push position b_P",
                    "free_moment": "free moment M_P"}
#: Points of the curvature band for the turning effort's RMS (odd: includes the straight line).
BAND_POINTS = 41


def unit_of(name: str) -> str:
    """The unit of a design variable by any of its names (``phi_x``, ``f1.phi_x``, ``b_P``; '' if unknown)."""
    kind = name.rpartition(".")[2]
    return GEOMETRY.get(kind, {"dz": "m", "k": "N/m"}.get(kind, ""))


@dataclass(frozen=True)
class DesignSummary:
    """The chosen design and what the report says about it (SI units, thesis symbols)."""

    chair: object
    """The design (a `castor_casadi.chair.Chair`), with ``body.b_P`` the chosen push position (m)."""
    reference_chair: object
    """The reference chair: the same chair with every modified castor upright (phi_x = phi_y = sigma = L_ey =
    0), pushed from behind at b_P = 0."""
    thesis_chair: object
    """The thesis's design on the same chair: phi_x = 0.05 rad, phi_y = 0.1 rad, sigma = 0 with the castor
    of Table II (L_ex, L_ey, L_df) on every modified castor, pushed where its straight line on a hard floor
    needs no free moment."""
    b_P: float
    """The chosen push position, m from the symmetry plane along b2 (positive: right of the chair)."""
    scenarios: list
    """One dict per scenario (module docstring)."""
    turning_effort: dict
    """Surface -> RMS of M_P over the curvature band divided by the reference chair's RMS over the same
    band (dimensionless; 1 turns as hard as the reference)."""
    pareto: list = field(default_factory=list)
    """Pareto points (module docstring); exactly one has ``chosen = True`` when the list is not empty."""
    active: list = field(default_factory=list)
    """Decision variables on a bound (module docstring), each with its multiplier and reason."""
    verdict: str = ""
    """A short verdict in words: what was achieved, where the caregiver pushes, the turning effort
    against the reference, which bounds are active and why."""
    curvature_band: tuple = CURVATURE_BAND
    """(lowest, highest) curvature 1/r_turn of the turning effort, 1/m."""
    P_f_range: tuple = P_F_RANGE
    """(lowest, highest) load fraction P_f the report considers, -."""
    free: tuple = ("phi_x", "phi_y", "sigma", "b_P")
    """Names of the decision variables of the NLP."""
    timings: dict = field(default_factory=dict)
    """Stage name -> wall time in s (e.g. "nlp", "report", "figures")."""
    swivel: str = "multibody"
    """The swivel-moment model of every steady state (design.steady.SWIVEL_MODELS)."""
    modified: tuple = ()
    """The castors the design changes (the report's castor views and tolerances; default: the chair's
    modified castors, design/chairs.py)."""
    answer: dict = field(default_factory=dict)
    """The designer's answer beyond the optimum (design/answer.py; JSON-ready): ``stability``, ``flutter``,
    ``slopes``, ``tolerance_verdict``, ``occupant``, ``bounds``, ``leaves_out`` (those computed)."""
    tolerances: dict | None = None
    """The workshop's tolerance per kind of parameter (SI; None: design.tolerance.TOLERANCES)."""

    def __post_init__(self):
        from .chairs import modified_castors
        for name in ("chair", "reference_chair", "thesis_chair"):
            object.__setattr__(self, name, as_chair(getattr(self, name)))
        if not self.modified:
            object.__setattr__(self, "modified", modified_castors(self.chair))
        if not math.isclose(self.chair.body.b_P, self.b_P, rel_tol=0, abs_tol=1e-15):
            raise ValueError(f"DesignSummary: the chair's b_P = {self.chair.body.b_P!r} m but b_P = {self.b_P!r} m: "
                             "the design must carry the chosen push position")
        chosen = [p for p in self.pareto if p.get("chosen")]
        if self.pareto and len(chosen) != 1:
            raise ValueError(f"DesignSummary: {len(chosen)} Pareto points are marked chosen; allowed: exactly 1")

    # --- the thesis binding ------------------------------------------------------------------------------
    @property
    def params(self) -> Parameters:
        """The design as thesis Parameters (a thesis-shaped chair)."""
        return self.chair.to_parameters()

    @property
    def reference(self) -> Parameters:
        return self.reference_chair.to_parameters()

    @property
    def thesis(self) -> Parameters:
        return self.thesis_chair.to_parameters()

    @property
    def load(self) -> float:
        """The design's own load fraction P_f."""
        return load_fraction(self.chair)

    def scenario_chair(self, scenario: dict, base=None):
        """The chair of one scenario for ``base`` (default: the design): surface, load fraction P_f and
        v_wc; the curvature is passed to the solve separately."""
        base = self.chair if base is None else as_chair(base)
        return with_load(base.on(scenario["surface"]), scenario["P_f"]).with_(v_wc=scenario["v_wc"])

    def scenario_params(self, scenario: dict, base=None) -> Parameters:
        """`scenario_chair` as thesis Parameters (a thesis-shaped chair)."""
        return self.scenario_chair(scenario, base).to_parameters()


def band(curvature_band=CURVATURE_BAND, n: int = BAND_POINTS) -> np.ndarray:
    """The curvature grid of the turning effort, 1/m."""
    lo, hi = curvature_band
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise ValueError(f"curvature_band = {curvature_band!r}: allowed (lo, hi) with finite lo < hi, 1/m")
    return np.linspace(lo, hi, n)


def moment_curve(design, surface: str, kappa, swivel: str = "multibody") -> np.ndarray:
    """M_P (N m) of a design (a chair or thesis Parameters) at its own push position over curvatures
    ``kappa`` on a surface (exact steady states, stable branch)."""
    from . import steady
    return steady.sweep(as_chair(design).on(surface), kappa=np.asarray(kappa, float), swivel=swivel)["M_P"]


def rms(x) -> float:
    x = np.asarray(x, float)
    return float(np.sqrt(np.mean(x * x)))


def turning_effort(design, reference, surface: str, curvature_band=CURVATURE_BAND, n: int = BAND_POINTS,
                   swivel: str = "multibody") -> float:
    """RMS of M_P over the curvature band divided by the reference chair's RMS over the same band."""
    k = band(curvature_band, n)
    return rms(moment_curve(design, surface, k, swivel)) / rms(moment_curve(reference, surface, k, swivel))


def zero_moment_push(design, surface: str = "hard", kappa: float = 0.0, swivel: str = "multibody") -> float:
    """The push position b_P (m) that needs no free moment, Eq. 22, at one curvature on a surface."""
    from . import steady
    s = steady.solve(as_chair(design).on(surface), kappa, swivel=swivel)
    if s.b_P is None:
        raise ValueError(f"no zero-moment push position: F_P = 0 on {surface} at kappa = {kappa!r} 1/m")
    return s.b_P


def default_scenarios(curvature_band=CURVATURE_BAND, P_f_range=P_F_RANGE, P_f: float = 1 / 3,
                      v_wc: float = 0.8) -> list[dict]:
    """Straight line and both band ends on both floors at the chair's load, and the straight line at both
    ends of the load range on both floors (the keys surface, curvature, P_f, v_wc)."""
    out = [dict(surface=s, curvature=k, P_f=P_f, v_wc=v_wc)
           for s in SURFACES for k in (0.0, *curvature_band)]
    out += [dict(surface=s, curvature=0.0, P_f=pf, v_wc=v_wc) for s in SURFACES for pf in P_f_range]
    return out


def evaluate_scenarios(design, scenarios, swivel: str = "multibody") -> list[dict]:
    """Each scenario (surface, curvature, P_f, v_wc) with M_P, F_P and b_P_zero from the exact root solve."""
    from . import steady
    chair = as_chair(design)
    out = []
    for sc in scenarios:
        s = steady.solve(with_load(chair.on(sc["surface"]), sc["P_f"]).with_(v_wc=sc["v_wc"]), sc["curvature"],
                         swivel=swivel)
        out.append(dict(sc, M_P=s.M_P, F_P=s.F_P, b_P_zero=s.b_P))
    return out


def summary_from_parameters(params, b_P: float | None = None, *, free=("phi_x", "L_ey", "b_P"),
                            curvature_band=CURVATURE_BAND, P_f_range=P_F_RANGE, pareto_points: int = 11,
                            scenarios=None) -> DesignSummary:
    """A DesignSummary for a fixed design (thesis Parameters or a chair), without the NLP (tests; the report
    of a hand-made design).

    ``b_P`` defaults to the straight-line zero-moment push position on a hard floor. The Pareto front is
    the one-parameter family of push positions (b_P from the zero-moment position on carpet to the one on
    hard floor, widened to at least +-0.05 m around the chosen b_P): turning effort against b_P, the chosen
    b_P marked. No NLP ran, so no bound is active."""
    import time
    from .chairs import modified_castors
    t0 = time.perf_counter()
    chair = as_chair(params)
    if b_P is None:
        b_P = zero_moment_push(chair, "hard")
    design = chair.with_(b_P=b_P)
    castors = modified_castors(chair)
    reference, thesis = reference_of(chair, castors), thesis_of(chair, castors)
    P_f = load_fraction(chair)
    scen = evaluate_scenarios(design, default_scenarios(curvature_band, P_f_range, P_f, chair.use.v_wc)
                              if scenarios is None else scenarios)
    effort = {s: turning_effort(design, reference, s, curvature_band) for s in SURFACES}
    carpet = zero_moment_push(chair, "carpet")
    lo, hi = min(carpet, b_P, b_P - 0.05), max(carpet, b_P, b_P + 0.05)
    front = []
    grid = [x for x in np.linspace(lo, hi, pareto_points - 1).tolist() if abs(x - b_P) > 1e-3 * (hi - lo)]
    for x in sorted(grid + [b_P]):
        d = chair.with_(b_P=x)
        values = d.values()
        front.append({"objectives": {"turning_effort": turning_effort(d, reference, "hard", curvature_band),
                                     "b_P": x},
                      "design": {display(chair, f"{c}.{g}"): values[f"{c}.{g}"] for c in castors
                                 for g in GEOMETRY_NAMES} | {"b_P": x}, "chosen": x == b_P})
    straight = [s for s in scen if s["curvature"] == 0 and s["P_f"] == P_f]
    worst = max(abs(s["M_P"]) for s in straight)
    verdict = (f"Fixed castor (no optimisation): pushed at b_P = {b_P:.4f} m, the straight line needs at most "
               f"|M_P| = {worst:.3g} N m on hard floor and carpet at P_f = {P_f:.4g}; turning effort "
               f"{effort['hard']:.3g}x (hard) and {effort['carpet']:.3g}x (carpet) the reference chair's "
               f"over 1/r_turn in [{curvature_band[0]:g}, {curvature_band[1]:g}] 1/m. No bound is active "
               "(no NLP ran).")
    return DesignSummary(chair=design, reference_chair=reference, thesis_chair=thesis, b_P=b_P, scenarios=scen,
                         turning_effort=effort, pareto=front, active=[], verdict=verdict,
                         curvature_band=tuple(curvature_band), P_f_range=tuple(P_f_range), free=tuple(free),
                         timings={"summary": time.perf_counter() - t0}, modified=castors)


def replace(summary: DesignSummary, **changes) -> DesignSummary:
    """A copy with some fields changed (dataclasses.replace, validated); ``params``, ``reference`` and
    ``thesis`` (thesis Parameters) set the chairs they stand for."""
    for name, field_name in (("params", "chair"), ("reference", "reference_chair"), ("thesis", "thesis_chair")):
        if name in changes:
            changes[field_name] = as_chair(changes.pop(name))
    return dataclasses.replace(summary, **changes)
