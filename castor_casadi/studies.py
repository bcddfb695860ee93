"""The thesis's studies: Table III simulations 1-7, Figures 7-12 and a generated report.

Protocol (Section V): Table II defaults unless a study changes them, sims 2-6 each for phi_x = 0 and
phi_x = 0.1 rad (V-A), both floor surfaces of Table I. For every study and line this module computes

* ``exact``       the exact steady state with the multibody model's physics (`steady_state.sweep`,
                  ``swivel="multibody"``): rolling resistance at the geometric contact point, so the
                  swivel balance is Eq. 23 plus F_l rho (../shared/notes/rolling-resistance-at-a-tilted-
                  castor.md). It equals the settled multibody simulation (tests/test_steady_state.py),
                  so Figs. 8-12 draw it as their lines on dense grids;
* ``eq23``        the exact steady state with the thesis's Eq. 23 (the thesis's '.' markers);
* ``small_angle`` the thesis's small-angle formulas (Eqs. 15, 21, 25; `small_angle`) with delta taken
                  from the exact solution (Section V-C); ``small_angle_A77``: with delta from A.77;
* ``multibody``   (sim 1, Fig. 7) the multibody model integrated from the Table II initial state until
                  |delta_dot| < 0.01 rad/s (V-A), one `Simulator` reused for every run.

`run_study(name, out)` computes, writes CSV files (every plotted series), PNG and SVG figures and
``REPORT.md`` with the headline numbers beside the thesis's. Every number in the report is computed in
the run; only the thesis's values (comparison column) are constants.
"""
from __future__ import annotations

import argparse
import json
import math
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .output import save_figure, write_csv
from .parameters import Parameters, SURFACES as SURFACE_TABLE, unit, write_atomic
from .progress import Progress
from .small_angle import push_force_straight, small_angle_steady_state
from .static import preferred_orientation
from .steady_state import solve_steady, sweep

SURFACES = ("hard", "carpet")
SURFACE_TEXT = {"hard": "hard smooth floor", "carpet": "carpet"}
CANTS = (0.0, 0.1)              # Section V-A: sims 2-6 are run for both
FIGURE_CANT = 0.1               # Section VI-B: Figs. 8b-f and 10-12 are for phi_x = 0.1 rad
STRAIGHT_R_TURN = 1e9           # m; the multibody runs' straight line (Parameters needs a finite r_turn)
B_P_LIMIT = 3.0                 # m; b_P beyond this is not drawn (the asymptotes become gaps)
DELTA_DOT_TOL = 0.01            # rad/s, Section V-A
DEFAULT_OUT = Path("castor_out") / "study"

# --- Table III ------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Study:
    """One row of Table III. ``x`` is the x axis (Variable 1), ``line`` the variable of the lines
    (Variable 2); ``lines``/``lines_coarse`` are the values drawn. ``cants`` are the phi_x values the
    study is run for (empty when phi_x is the line variable)."""
    name: str
    title: str
    x: str
    x_range: tuple
    line: str
    line_range: tuple
    lines: tuple
    lines_coarse: tuple
    cants: tuple = CANTS            # when x is not the curvature, the curvature is Table II's 1/r_turn
    eq37_38: bool = False           # sim 3: L_ey and L_df follow sigma (see `sim3_design`)
    multibody: bool = False         # integrate the multibody model (Fig. 7)
    terms_figure: str = ""          # the thesis's figure with the Eq. 15 / Eq. 21 terms
    fig8_panel: str = ""            # the panel of Fig. 8
    note: str = ""

    @property
    def number(self) -> int:
        return int(self.name[3:])


ANGLES = (-0.2, -0.1, 0.0, 0.1, 0.2)
ANGLES_COARSE = (-0.2, 0.0, 0.2)
TABLE_III = {s.name: s for s in (
    Study("sim1", "cant angle", "kappa", (-1.0, 1.0), "phi_x", (-0.2, 0.2), ANGLES, ANGLES_COARSE, cants=(),
          multibody=True, terms_figure="Fig. 9", fig8_panel="a"),
    Study("sim2", "wheel bank angle", "kappa", (-1.0, 1.0), "sigma", (-0.2, 0.2), ANGLES, ANGLES_COARSE,
          fig8_panel="b"),
    Study("sim3", "wheel bank angle, C fixed relative to F (Eqs. 37, 38)", "kappa", (-1.0, 1.0), "sigma",
          (-0.2, 0.2), ANGLES, ANGLES_COARSE, eq37_38=True, fig8_panel="c",
          note="L_ey = r_w tan(sigma), L_df = L_df0 + r_w - L_ey sin(sigma) - r_w cos(sigma)"),
    Study("sim4", "rake angle", "kappa", (-1.0, 1.0), "phi_y", (-0.2, 0.2), ANGLES, ANGLES_COARSE,
          terms_figure="Fig. 10", fig8_panel="d"),
    Study("sim5", "forward velocity", "kappa", (-1.0, 1.0), "v_wc", (-0.8, 0.8), (-0.8, -0.4, 0.4, 0.8),
          (-0.8, 0.8), terms_figure="Fig. 11", fig8_panel="e",
          note="v_wc = 0 has no steady state (no motion) and is left out"),
    Study("sim6", "fraction of weight on the castor", "kappa", (-1.0, 1.0), "P_f", (0.0, 1.0),
          (0.0, 0.25, 0.5, 0.75, 1.0), (0.0, 0.5, 1.0), terms_figure="Fig. 12", fig8_panel="f",
          note="a_G = a_f1 P_f (Eq. 8)"),
    Study("sim7", "small castor loads", "P_f", (0.0, 0.1), "phi_x", (-0.2, 0.2), ANGLES, ANGLES_COARSE,
          cants=(), note="straight line at the Table II r_turn = 1000 m"),
)}
STUDY_NAMES = tuple(TABLE_III) + ("all",)

SYMBOL = {"kappa": r"1/r_{turn}", "phi_x": r"\phi_x", "phi_y": r"\phi_y", "sigma": r"\sigma",
          "v_wc": r"v_{wc}", "P_f": r"P_f"}
UNIT = {"delta": "rad", "b_P": "m", "t_settle": "s", "delta_dot": "rad/s", "reached_steady": "-",
        "b_P_drawn": "-"}
#: outputs of every method (the Eq. 15 and Eq. 21 terms under the names of steady_state.OUT_NAMES)
OUT_KEYS = ("delta", "F_t", "F_l", "F_n", "F_B1_D", "F_B2_D", "M_B3_D", "F_P", "F_P_inertial", "F_P_castor",
            "F_P_rear_rolling", "M_minus_P", "M_B3_D_term", "b_f1_F_B1_D_term", "a_f1_F_B2_D_term",
            "M_inertial_term", "M_rear_rolling_term", "b_P")
#: the exact solutions also carry the castor-inertia remainders (zero for the massless castor of Table II)
EXACT_KEYS = OUT_KEYS + ("F_P_castor_inertia", "M_castor_inertia_term")
METHOD_TEXT = {
    "exact": "exact steady state, multibody physics (steady_state.sweep swivel='multibody'; equals the "
             "settled multibody simulation)",
    "eq23": "exact steady state with the thesis's Eq. 23 swivel balance (steady_state.sweep swivel='eq23'; "
            "the thesis's '.' markers)",
    "small_angle": "small-angle approximation (Eqs. 15, 21, 25; castor_casadi.small_angle) with delta from "
                   "the exact solution (Section V-C)",
    "small_angle_A77": "small-angle approximation with delta from A.77 as printed",
}
#: the thesis's numbers (comparison column of the report only)
THESIS = {"sa_mb_M": 0.74, "sa_mb_M_pct": 8.0, "sa_mb_F": 0.89, "sa_mb_F_pct": 1.8, "F_P_min": 9.5,
          "F_P_max": 21.01, "cant": 0.05, "bar": 0.61, "dh_cm": 2.09, "pitch_deg": 2.3}


def unit_of(name: str) -> str:
    if name in UNIT:
        return UNIT[name]
    if name.startswith("F_"):
        return "N"
    if name.startswith("M_") or name.endswith("_term"):
        return "N m"
    return unit(name)


def sim3_design(base: Parameters, sigma: float) -> dict:
    """Sim 3 (Eqs. 37, 38, exact form; erratum 25): the lateral trail and stem length for bank angle sigma
    such that the contact point C does not move relative to F laterally, nor relative to D, when sigma
    changes. The wheel centre is L_ey along the banked spin axis s = (0, cos sigma, sin sigma) from F and
    C is r_w from it in the wheel plane along (0, -sin sigma, cos sigma), so C - F has the lateral part
    L_ey cos(sigma) - r_w sin(sigma) = 0 (L_ey = r_w tan(sigma); Eq. 37 to first order) and the height
    L_ey sin(sigma) + r_w cos(sigma); the height of C below D stays L_df0 + r_w when
    L_df = L_df0 + r_w - L_ey sin(sigma) - r_w cos(sigma) (Eq. 38 with erratum 24, to first order).
    ``base.L_df`` is L_df0. Exact for an upright swivel axis at any delta and for a canted one at delta = 0;
    otherwise the lowest point of the banked wheel moves round the rim and C moves by a second-order
    amount (at most 0.4 mm over Table III's angles)."""
    L_ey = base.r_w * math.tan(sigma)
    return {"sigma": sigma, "L_ey": L_ey,
            "L_df": base.L_df + base.r_w - L_ey * math.sin(sigma) - base.r_w * math.cos(sigma)}


def design(study: Study, base: Parameters, surface: str, cant, value) -> Parameters:
    """The design of one line of a study (Table II = ``base``, the surface of Table I)."""
    changes = {study.line: value}
    if cant is not None:
        changes["phi_x"] = cant
    if study.eq37_38:
        changes.update(sim3_design(base, value))
    return base.on(surface).with_(**changes)


def x_grid(study: Study, coarse: bool) -> np.ndarray:
    n = (21 if coarse else 201) if study.x == "kappa" else (11 if coarse else 101)
    return np.linspace(*study.x_range, n)


def multibody_kappas(coarse: bool) -> np.ndarray:
    return np.linspace(-1.0, 1.0, 3 if coarse else 9)


def line_values(study: Study, coarse: bool) -> tuple:
    return study.lines_coarse if coarse else study.lines


# --- results ------------------------------------------------------------------------------------------


@dataclass
class Block:
    """One method of one study on one surface at one cant: arrays of shape (lines, x points) in ``data``
    (outputs) and ``columns`` (the parameters that vary, for the CSV)."""
    study: Study
    method: str
    surface: str
    cant: float | None
    lines: tuple
    x: np.ndarray
    data: dict
    columns: dict


@dataclass
class StudyResult:
    study: Study
    base: Parameters
    coarse: bool
    blocks: dict = field(default_factory=dict)        # (method, surface, cant) -> Block
    points: dict = field(default_factory=dict)        # surface -> dict of arrays (Fig. 7 points, sim 1)

    def block(self, method, surface, cant=None) -> Block:
        cant = None if not self.study.cants else (FIGURE_CANT if cant is None else cant)
        return self.blocks[(method, surface, cant)]


@contextmanager
def _timed(timings: dict, phase: str):
    t0 = time.perf_counter()
    try:
        yield
    finally:
        timings[phase] = timings.get(phase, 0.0) + time.perf_counter() - t0


class _Work:
    """Progress over a run: ``step(units, note)``."""

    def __init__(self, bar: Progress, total: float):
        self.bar, self.total, self.done = bar, max(total, 1.0), 0.0

    def step(self, units=1.0, note=""):
        self.done += units
        self.bar.update(self.done / self.total, note)


# --- computation --------------------------------------------------------------------------------------


def _flatten_small_angle(sa: dict) -> dict:
    t, m = sa["F_P_terms"], sa["M_minus_P_terms"]
    return {"delta": sa["delta"], "F_t": sa["F_t"], "F_l": sa["F_l"], "F_n": sa["F_n"], "F_B1_D": sa["F_B1_D"],
            "F_B2_D": sa["F_B2_D"], "M_B3_D": sa["M_B3_D"], "F_P": sa["F_P"],
            "F_P_inertial": t["inertial"], "F_P_castor": t["castor"], "F_P_rear_rolling": t["rear_rolling"],
            "M_minus_P": sa["M_minus_P"], "M_B3_D_term": m["M_B3_D"], "b_f1_F_B1_D_term": m["b_f1_F_B1_D"],
            "a_f1_F_B2_D_term": m["a_f1_F_B2_D"], "M_inertial_term": m["inertial"],
            "M_rear_rolling_term": m["rear_rolling"], "b_P": sa["b_P"]}


def small_angle_points(designs, kappa, delta=None) -> dict:
    """The small-angle steady state at points (one design per point, or one for all), as flat arrays."""
    designs = list(designs)
    if all(d is designs[0] for d in designs):
        return _flatten_small_angle(small_angle_steady_state(designs[0], kappa, delta))
    rows = [_flatten_small_angle(small_angle_steady_state(d, k, None if delta is None else dl))
            for d, k, dl in zip(designs, kappa, delta if delta is not None else kappa)]
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def _steady_blocks(study: Study, base: Parameters, coarse: bool, result: StudyResult):
    """Exact (both swivel models) and small-angle steady states of every line, cant and surface: one
    vectorised sweep per swivel model."""
    x, lines = x_grid(study, coarse), line_values(study, coarse)
    combos = [(s, c) for c in (study.cants or (None,)) for s in SURFACES]
    designs, kappa, cols = [], [], {}
    for s, c in combos:
        for v in lines:
            d = design(study, base, s, c, v)
            if study.x == "kappa":
                designs += [d] * x.size
                kappa.append(x)
            else:
                designs += [d.with_(**{study.x: xi}) for xi in x]
                kappa.append(np.full(x.size, base.kappa))
    kappa = np.concatenate(kappa)
    shape = (len(combos), len(lines), x.size)
    names = [study.line] + (["phi_x"] if study.cants else []) + (["L_ey", "L_df"] if study.eq37_38 else [])
    names += [study.x] + (["kappa"] if study.x != "kappa" else [])
    for n in names:
        cols[n] = kappa.reshape(shape) if n == "kappa" else \
            np.array([getattr(d, n) for d in designs]).reshape(shape)
    solved = {"exact": sweep(designs, kappa=kappa, swivel="multibody"),
              "eq23": sweep(designs, kappa=kappa, swivel="eq23")}
    solved["small_angle"] = {}
    solved["small_angle_A77"] = {}
    n_x = x.size
    for i in range(len(combos) * len(lines)):
        sl = slice(i * n_x, (i + 1) * n_x)
        sa = small_angle_points(designs[sl], kappa[sl], solved["exact"]["delta"][sl])
        a77 = small_angle_points(designs[sl], kappa[sl])
        for key in OUT_KEYS:
            solved["small_angle"].setdefault(key, []).append(sa[key])
            solved["small_angle_A77"].setdefault(key, []).append(a77[key])
    for method, out in solved.items():
        keys = EXACT_KEYS if method in ("exact", "eq23") else OUT_KEYS
        arrays = {k: np.asarray(out[k], float).reshape(shape) for k in keys}
        for j, (s, c) in enumerate(combos):
            result.blocks[(method, s, c)] = Block(study, method, s, c, lines, x,
                                                  {k: a[j] for k, a in arrays.items()},
                                                  {k: a[j] for k, a in cols.items()})


def _multibody_points(study: Study, base: Parameters, coarse: bool, result: StudyResult, simulator, work):
    """Sim 1 (Fig. 7): the multibody model settled by the protocol at a modest grid of curvatures, and
    the exact (both swivel models) and small-angle (delta from the simulation) values at the same points."""
    lines, kappas = line_values(study, coarse), multibody_kappas(coarse)
    for s in SURFACES:
        rows = []
        for v in lines:
            for k in kappas:
                P = design(study, base, s, None, v).with_(r_turn=1.0 / k if k != 0 else STRAIGHT_R_TURN)
                f = simulator.run(P, delta_dot_tol=DELTA_DOT_TOL).final
                rows.append((P, f))
                work.step(1, f"multibody {s} {study.line} = {v:+g}, kappa = {k:+.2f} 1/m")
        designs = [P for P, _ in rows]
        kap = np.array([P.kappa for P in designs])
        pts = {study.line: np.array([getattr(P, study.line) for P in designs]), "kappa": kap}
        for key in ("delta", "F_t", "M_minus_P", "F_P", "t", "delta_dot", "reached_steady"):
            pts[f"{key}_multibody"] = np.array([float(f[key]) for _, f in rows])
        for method, swivel in (("exact", "multibody"), ("eq23", "eq23")):
            o = sweep(designs, kappa=kap, swivel=swivel)
            for key in ("delta", "F_t", "M_minus_P", "F_P"):
                pts[f"{key}_{method}"] = o[key]
        for method, delta in (("small_angle", pts["delta_multibody"]), ("small_angle_A77", None)):
            sa = small_angle_points(designs, kap, delta)
            for key in ("delta", "F_t", "M_minus_P", "F_P"):
                pts[f"{key}_{method}"] = sa[key]
        result.points[s] = {k: v.reshape(len(lines), kappas.size) for k, v in pts.items()}
        result.points[s]["designs"] = designs


def compute_study(study: Study, base: Parameters, coarse: bool, work=None, timings=None) -> StudyResult:
    """The steady states of one study (exact with both swivel models, small-angle)."""
    timings = {} if timings is None else timings
    result = StudyResult(study, base, coarse)
    with _timed(timings, "steady state (sweeps, small-angle)"):
        _steady_blocks(study, base, coarse, result)
    if work:
        work.step(3, f"{study.name} steady states")
    return result


def settle_multibody(result: StudyResult, simulator=None, work=None, timings=None) -> StudyResult:
    """Add the multibody runs of a study (sim 1, Fig. 7) to its result."""
    if simulator is None:
        from .simulation import Simulator
        simulator = Simulator()
    with _timed({} if timings is None else timings, "multibody (settled by the protocol)"):
        _multibody_points(result.study, result.base, result.coarse, result, simulator,
                          work or _Work(Progress("", False), 1))
    return result


# --- headline numbers ---------------------------------------------------------------------------------


def _bracket_root(f, lo, hi, tol=1e-13, max_iter=200):
    """A root of a continuous scalar f in [lo, hi] with a sign change (Illinois false position)."""
    f_lo, f_hi = f(lo), f(hi)
    if f_lo == 0 or f_hi == 0:
        return lo if f_lo == 0 else hi
    if np.sign(f_lo) == np.sign(f_hi):
        raise ValueError(f"no sign change in [{lo}, {hi}]: f = {f_lo:.3g}, {f_hi:.3g}")
    side, x_old = 0, math.inf
    for _ in range(max_iter):
        x = (lo * f_hi - hi * f_lo) / (f_hi - f_lo)
        fx = f(x)
        if fx == 0 or abs(x - x_old) < tol:
            return x
        if np.sign(fx) == np.sign(f_hi):
            hi, f_hi = x, fx
            if side == -1:
                f_lo /= 2
            side = -1
        else:
            lo, f_lo = x, fx
            if side == +1:
                f_hi /= 2
            side = +1
        x_old = x
    raise ValueError(f"root solve did not converge in [{lo}, {hi}]")


def straight_push_location(base: Parameters, phi_x: float, surface: str, model: str = "multibody") -> float:
    """b_P = M'_{-P}/F_P (Eq. 22) in a straight line (kappa = 0) for cant phi_x: ``model`` is the
    multibody physics or Eq. 23 (exact root solve, `solve_steady`) or ``small_angle``."""
    P = base.on(surface).with_(phi_x=phi_x)
    if model == "small_angle":
        return float(small_angle_steady_state(P, 0.0)["b_P"])
    return solve_steady(P, 0.0, swivel=model).b_P


def smallest_straight_cant(base: Parameters, model: str = "multibody", bracket=(0.0, 0.2)) -> dict:
    """The smallest cant phi_x >= 0 for which a caregiver can push straight (kappa = 0) on both surfaces
    without a free moment from a bar point b_P >= b_r1 (Section VII-C): the root of
    min over surfaces of b_P(phi_x) - b_r1, and the bar length this needs (the hard floor's b_P there)."""
    def g(phi):
        return min(straight_push_location(base, phi, s, model) for s in SURFACES) - base.b_r1
    phi = _bracket_root(g, *bracket, tol=1e-13)
    b = {s: straight_push_location(base, phi, s, model) for s in SURFACES}
    return {"phi_x": phi, "b_P_hard": b["hard"], "b_P_carpet": b["carpet"],
            "limiting": min(b, key=b.get), "residual": g(phi)}


def appendix_d(base: Parameters) -> dict:
    """Appendix D's example (A.85, A.86): phi_x = 6 degrees, L_ex = 0.1 m, a_f1 = 0.5 m."""
    P = base.with_(phi_x=math.radians(6.0), L_ex=0.1, a_f1=0.5)
    dh = preferred_orientation(P).height_change
    return {"height_change": dh, "pitch_deg": math.degrees(math.atan(dh / P.a_f1)),
            "A85": 2 * P.L_ex * math.sin(P.phi_x)}


def _max_diff(a, b):
    """max |a - b|, where, and the difference relative to |b| there (percent)."""
    d = np.abs(np.asarray(a) - np.asarray(b))
    i = np.unravel_index(int(np.argmax(d)), d.shape)
    ref = np.abs(np.asarray(b)[i])
    return {"value": float(d[i]), "pct": float(100 * d[i] / ref) if ref > 0 else math.inf, "index": i,
            "reference": float(np.asarray(b)[i])}


def headline(results: dict, base: Parameters, coarse: bool) -> dict:
    """Every number of the report's headline table, computed from this run's results."""
    h = {"coarse": coarse}
    sim1 = results.get("sim1")
    if sim1 is not None and sim1.points:
        h["sim1"] = {}
        for s, pts in sim1.points.items():
            line, kap = pts["phi_x"], pts["kappa"]
            entry = {}
            for ref in ("multibody", "eq23"):
                for sa in ("small_angle", "small_angle_A77"):
                    for q in ("M_minus_P", "F_P"):
                        d = _max_diff(pts[f"{q}_{sa}"], pts[f"{q}_{ref}"])
                        d["phi_x"], d["kappa"] = float(line[d["index"]]), float(kap[d["index"]])
                        del d["index"]
                        entry[f"{sa}-{ref}:{q}"] = d
            entry["exact-settled"] = {q: float(np.max(np.abs(pts[f"{q}_exact"] - pts[f"{q}_multibody"])))
                                      for q in ("delta", "F_t", "M_minus_P", "F_P")}
            entry["all_reached_steady"] = bool(np.all(pts["reached_steady_multibody"] > 0))
            entry["max_t_settle"] = float(np.max(pts["t_multibody"]))
            h["sim1"][s] = entry
    # the range of F_P: straight line (kappa = 0) at the Table II use variables, and every point
    straight, every = {s: [] for s in SURFACES}, []
    for res in results.values():
        for (method, s, c), b in res.blocks.items():
            if method != "exact":
                continue
            every.append(b.data["F_P"].ravel())
            if res.study.x != "kappa":
                continue
            j = np.flatnonzero(b.x == 0.0)
            for i, v in enumerate(b.lines):
                d = design(res.study, base, s, c, v)
                if j.size and d.v_wc == base.v_wc and d.P_f == base.P_f:
                    straight[s].append(float(b.data["F_P"][i, j[0]]))
    if straight["hard"] and straight["carpet"]:
        h["F_P_straight"] = {s: (min(v), max(v)) for s, v in straight.items()}
        h["F_P_straight"]["min"] = min(min(v) for v in straight.values())
        h["F_P_straight"]["max"] = max(max(v) for v in straight.values())
    if every:
        allv = np.concatenate(every)
        h["F_P_all"] = (float(allv.min()), float(allv.max()))
    h["eq16"] = {s: float(push_force_straight(base.on(s))) for s in SURFACES}
    h["eq16_printed"] = {s: float(base.m_wc * base.g * (base.P_f * SURFACE_TABLE[s]["f_rr"]
                                                         + base.P_r * SURFACE_TABLE[s]["f_rf"]))
                         for s in SURFACES}
    h["cant"] = {m: smallest_straight_cant(base, m) for m in ("multibody", "eq23", "small_angle")}
    h["appendix_d"] = appendix_d(base)
    return h


# --- figures ------------------------------------------------------------------------------------------


def _figure(**kwargs):
    from matplotlib.figure import Figure
    return Figure(layout="constrained", **kwargs)


def _styles(n: int) -> list:
    """Colour (viridis: monotone in grey), line style and marker per line value (greyscale-safe)."""
    from matplotlib import colormaps
    cmap = colormaps["viridis"]
    dashes = ["-", "--", "-.", ":", (0, (5, 1, 1, 1, 1, 1))]
    markers = ["o", "s", "^", "v", "D", "P"]
    return [{"color": cmap(0.85 * i / max(n - 1, 1)), "linestyle": dashes[i % len(dashes)],
             "marker": markers[i % len(markers)]} for i in range(n)]


SURFACE_STYLE = {"hard": {"linestyle": "-", "fillstyle": "full"},
                 "carpet": {"linestyle": "--", "fillstyle": "none"}}


#: plain-text symbols for legends (mathtext is slow to lay out, and legends have many distinct labels)
TEXT_SYMBOL = {"phi_x": "φx", "phi_y": "φy", "sigma": "σ", "v_wc": "v_wc", "P_f": "P_f", "kappa": "1/r_turn"}


def _value_label(name: str, value: float) -> str:
    u = unit(name)
    return f"{TEXT_SYMBOL[name]} = {value:g}" + ("" if u == "-" else f" {u}")


def _axis_label(name: str) -> str:
    if name == "kappa":
        return r"curvature $1/r_{turn}$ [1/m] (> 0: right turn)"
    u = unit(name)
    return f"${SYMBOL[name]}$ [{u}]"


QUANTITY = {"F_t": r"lateral castor force $F_t$ [N]", "M_minus_P": r"moment $M'_{-P}$ [N m]",
            "F_P": r"push force $F_P$ [N]", "b_P": r"push location $b_P = M'_{-P}/F_P$ [m]"}


def b_P_with_gaps(x, b_P, F_P, limit=B_P_LIMIT):
    """x and b_P for plotting with the asymptotes of Eq. 22 as gaps: points with |b_P| > limit are
    masked and a NaN is inserted wherever F_P changes sign between neighbours (no vertical lines)."""
    x = np.asarray(x, float)
    y = np.where(np.abs(b_P) <= limit, b_P, np.nan)
    cross = np.flatnonzero(np.sign(F_P[:-1]) != np.sign(F_P[1:])) + 1
    return np.insert(x, cross, np.nan), np.insert(y, cross, np.nan)


def _markevery(n: int, i: int = 0, lines: int = 1):
    """About ten markers per line, shifted from line to line so that coinciding lines stay visible."""
    every = max(n // 10, 1)
    return (i * every // max(lines, 1), every)


def _steady_y_range(ax):
    """A quantity that is constant up to round-off (e.g. F_t = 0 for an upright swivel axis) gets a y range
    of +-1 around its value instead of one that magnifies the round-off."""
    ys = [np.asarray(l.get_ydata(), float) for l in ax.get_lines()]
    y = np.concatenate([v[np.isfinite(v)] for v in ys]) if ys else np.array([])
    if y.size and np.ptp(y) < 1e-9 * max(1.0, float(np.max(np.abs(y)))):
        mid = float(np.round(np.mean(y), 9)) + 0.0
        ax.set_ylim(mid - 1.0, mid + 1.0)


def _set_b_P_limits(ax, b_r1: float):
    """y range of a b_P plot: the drawn data and b_r1, within +-B_P_LIMIT."""
    ys = [np.asarray(l.get_ydata(), float) for l in ax.get_lines()]
    y = np.concatenate([v[np.isfinite(v)] for v in ys] + [np.array([b_r1, 0.0])])
    lo, hi = max(y.min(), -B_P_LIMIT), min(y.max(), B_P_LIMIT)
    pad = 0.05 * (hi - lo)
    ax.set_ylim(lo - pad, hi + pad)


def _legend_proxies(specs):
    from matplotlib.lines import Line2D
    return [Line2D([], [], **spec) for spec in specs]


def figure7(res: StudyResult, surface: str):
    """Fig. 7: sim 1, F_t, M'_{-P}, F_P against 1/r_turn, a line per cant: the multibody model settled by
    the protocol (lines), the exact root solve with the same physics ('+'), Eq. 23 exact ('.'), the
    small-angle approximation with delta from the simulation ('x'); below, each one's difference from
    the settled multibody model, which makes the Eq. 23 offset visible."""
    pts, study = res.points[surface], res.study
    lines = line_values(study, res.coarse)
    styles = _styles(len(lines))
    fig = _figure(figsize=(14, 8.6))
    axes = fig.subplots(2, 3, sharex=True, height_ratios=[1.5, 1])
    for col, (q, tag) in enumerate(zip(("F_t", "M_minus_P", "F_P"), "abc")):
        top, bottom = axes[0, col], axes[1, col]
        for i, (v, st) in enumerate(zip(lines, styles)):
            k, mb = pts["kappa"][i], pts[f"{q}_multibody"][i]
            top.plot(k, mb, color=st["color"], linestyle=st["linestyle"], lw=1.6, label=_value_label("phi_x", v))
            top.plot(k, pts[f"{q}_exact"][i], "+", color="k", ms=10, mew=1.0)
            top.plot(k, pts[f"{q}_eq23"][i], ".", color=st["color"], ms=7, mec="k", mew=0.4)
            top.plot(k, pts[f"{q}_small_angle"][i], "x", color=st["color"], ms=6, mew=1.3)
            bottom.plot(k, pts[f"{q}_exact"][i] - mb, "+", color="k", ms=9, mew=1.0)
            bottom.plot(k, pts[f"{q}_eq23"][i] - mb, marker=".", color=st["color"], linestyle=st["linestyle"],
                        lw=0.9, ms=8, mec="k", mew=0.4)
            bottom.plot(k, pts[f"{q}_small_angle"][i] - mb, marker="x", color=st["color"],
                        linestyle=st["linestyle"], lw=0.6, alpha=0.8, ms=6, mew=1.3)
        top.set_ylabel(QUANTITY[q])
        top.set_title(f"({tag}) {QUANTITY[q].split(' [')[0]}")
        u = QUANTITY[q].split("[")[1].rstrip("]")
        bottom.set_ylabel(f"difference from multibody [{u}]")
        bottom.axhline(0.0, color="k", lw=0.8)
        bottom.set_xlabel(_axis_label("kappa"))
        for ax in (top, bottom):
            ax.grid(True, alpha=0.3)
    handles, labels = axes[0, 0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower left", ncols=len(lines), title="lines: cant angle")
    fig.legend(handles=_legend_proxies([
        dict(color="0.3", lw=1.6, label="multibody model, settled (|dδ/dt| < 0.01 rad/s)"),
        dict(color="k", marker="+", ls="", ms=10, label="exact root solve, multibody physics"),
        dict(color="0.5", marker=".", ls="", ms=8, mec="k", label="exact, Eq. 23 ('.')"),
        dict(color="0.3", marker="x", ls="", ms=6, label="small-angle approx. ('×')")]),
        loc="outside lower right", ncols=2, title="markers")
    fig.suptitle(f"Fig. 7, sim. 1 ({SURFACE_TEXT[surface]}): multibody model and steady-state solutions; "
                 f"bottom: difference from the settled multibody model")
    return fig


def figure8(results: dict, cant: float):
    """Fig. 8: F_t against 1/r_turn for sims 1-6 (those in ``results``), both surfaces; lines = exact
    steady state (multibody physics), markers = Eq. 25 (small angle, delta from the exact solution)."""
    studies = [r for r in results.values() if r.study.fig8_panel]
    ncols = min(3, len(studies))
    nrows = math.ceil(len(studies) / ncols)
    fig = _figure(figsize=(6.0 * ncols + 0.5, 4.3 * nrows + 1.0))
    axes = np.atleast_1d(fig.subplots(nrows, ncols, squeeze=False)).ravel()
    for ax in axes[len(studies):]:
        ax.set_visible(False)
    for ax, res in zip(axes, studies):
        st = res.study
        lines = line_values(st, res.coarse)
        styles = _styles(len(lines))
        for s in SURFACES:
            b = res.block("exact", s, cant)
            sa = res.block("small_angle", s, cant)
            every = max(b.x.size // 8, 1)
            for i, (v, sty) in enumerate(zip(lines, styles)):
                ax.plot(b.x, b.data["F_t"][i], color=sty["color"], linestyle=SURFACE_STYLE[s]["linestyle"],
                        marker=sty["marker"], fillstyle=SURFACE_STYLE[s]["fillstyle"],
                        markevery=_markevery(b.x.size, i, len(lines)), ms=4, lw=1.4,
                        label=_value_label(st.line, v) if s == "hard" else None)
                ax.plot(b.x[::every], sa.data["F_t"][i, ::every], "x" if s == "hard" else "+",
                        color=sty["color"], ms=6 if s == "hard" else 8, mew=1.2)
        cant_text = "" if not st.cants else f", $\\phi_x$ = {cant:g} rad"
        _steady_y_range(ax)
        ax.set_title(f"({st.fig8_panel}) sim. {st.number}: {st.title}{cant_text}", fontsize=10)
        ax.set_xlabel(_axis_label("kappa"))
        ax.set_ylabel(QUANTITY["F_t"])
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), handlelength=2.5)
    fig.legend(handles=_legend_proxies([
        dict(color="k", ls="-", marker="o", label="exact, hard floor"),
        dict(color="k", ls="--", marker="o", fillstyle="none", label="exact, carpet"),
        dict(color="k", marker="x", ls="", label="Eq. 25 small angle, hard floor"),
        dict(color="k", marker="+", ls="", ms=8, label="Eq. 25 small angle, carpet")]),
        loc="outside lower center", ncols=4)
    fig.suptitle("Fig. 8: lateral castor force $F_t$ (lines: exact steady state with the multibody physics, "
                 "= settled multibody model)" + ("" if cant == FIGURE_CANT else
                                                 f"; supplement at $\\phi_x$ = {cant:g} rad"))
    return fig


F_P_TERMS = (("F_P_inertial", r"$-m_{wc} a_G \dot\zeta_z^2$ [N]"), ("F_P_castor", r"$-F_{B1,D}$ [N]"),
             ("F_P_rear_rolling", r"$-\sum F_{B1,ri}$ [N]"), ("F_P", r"$F_P$ (sum) [N]"))
M_TERMS = (("M_B3_D_term", r"$M_{B3,D}$ [N m]"), ("b_f1_F_B1_D_term", r"$-b_{f1} F_{B1,D}$ [N m]"),
           ("a_f1_F_B2_D_term", r"$a_{f1} F_{B2,D}$ [N m]"),
           ("M_inertial_term", r"$-m_{wc} \dot\zeta_z^2 r_{turn} a_G$ [N m]"),
           ("M_minus_P", r"$M'_{-P}$ (sum) [N m]"))


def figure_terms(res: StudyResult, cant: float = FIGURE_CANT):
    """Figs. 9-12: (a) F_P split into the terms of Eq. 15, (b) M'_{-P} into those of Eq. 21 (hard floor),
    (c) F_P and (d) b_P on both surfaces; lines = exact steady state (multibody physics)."""
    st = res.study
    lines = line_values(st, res.coarse)
    styles = _styles(len(lines))
    hard = res.block("exact", "hard", cant)
    fig = _figure(figsize=(13, 14.5))
    top, bottom = fig.subfigures(2, 1, height_ratios=[1.75, 1])
    sa, sb = top.subfigures(1, 2)
    sc, sd = bottom.subfigures(1, 2)

    def draw(ax, x, y, i, **kw):
        sty = styles[i]
        return ax.plot(x, y, color=sty["color"], linestyle=kw.pop("linestyle", sty["linestyle"]),
                       marker=sty["marker"], markevery=_markevery(x.size, i, len(lines)), ms=4, lw=1.3, **kw)

    for sub, terms, tag, eq in ((sa, F_P_TERMS, "a", "15"), (sb, M_TERMS, "b", "21")):
        axes = sub.subplots(len(terms), 1, sharex=True)
        for ax, (key, label) in zip(axes, terms):
            for i, v in enumerate(lines):
                draw(ax, hard.x, hard.data[key][i], i, label=_value_label(st.line, v))
            ax.set_ylabel(label, fontsize=9)
            ax.grid(True, alpha=0.3)
            _steady_y_range(ax)
            if key == "b_f1_F_B1_D_term" and not np.any(hard.data[key]):
                ax.text(0.5, 0.8, "zero: $b_{f1}$ = 0 (erratum 13)", transform=ax.transAxes, ha="center",
                        fontsize=9, color="0.25", bbox=dict(fc="white", ec="0.7"))
        axes[-1].set_xlabel(_axis_label("kappa"))
        what = "$F_P$" if tag == "a" else "$M'_{-P}$"
        sub.suptitle(f"({tag}) {what} split into the terms of Eq. {eq}, hard floor (bottom: the sum)",
                     fontsize=11)
    for sub, key, tag in ((sc, "F_P", "c"), (sd, "b_P", "d")):
        ax = sub.subplots()
        for s in SURFACES:
            b = res.block("exact", s, cant)
            for i in range(len(lines)):
                x, y = b.x, b.data[key][i]
                if key == "b_P":
                    x, y = b_P_with_gaps(x, y, b.data["F_P"][i])
                draw(ax, x, y, i, linestyle=SURFACE_STYLE[s]["linestyle"],
                     fillstyle=SURFACE_STYLE[s]["fillstyle"])
        specs = [dict(color="k", ls="-", marker="o", label="hard floor"),
                 dict(color="k", ls="--", marker="o", fillstyle="none", label="carpet")]
        if key == "b_P":
            ax.axhline(res.base.b_r1, color="red", lw=1.5)
            _set_b_P_limits(ax, res.base.b_r1)
            specs.append(dict(color="red", label=f"$b_{{r1}}$ = {res.base.b_r1:g} m (smallest push location)"))
        if key != "b_P":
            _steady_y_range(ax)
        ax.legend(handles=_legend_proxies(specs), fontsize=9, loc="best")
        ax.set_xlabel(_axis_label("kappa"))
        ax.set_ylabel(QUANTITY[key])
        ax.grid(True, alpha=0.3)
        sub.suptitle("(c) push force $F_P$, both surfaces" if key == "F_P" else
                     "(d) push location $b_P$ without free moment (Eq. 22), both surfaces", fontsize=11)
    handles, labels = sa.axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower center", ncols=len(lines))
    cant_text = "" if not st.cants else f", $\\phi_x$ = {cant:g} rad"
    fig.suptitle(f"{st.terms_figure or 'Supplement'}, sim. {st.number}: {st.title}{cant_text} "
                 f"(lines: exact steady state, multibody physics)", fontsize=13)
    return fig


def figure_sim7(res: StudyResult):
    """Sim. 7 (no thesis figure): F_t, M'_{-P}, F_P, b_P against P_f in a straight line, a line per cant."""
    st = res.study
    lines = line_values(st, res.coarse)
    styles = _styles(len(lines))
    fig = _figure(figsize=(12, 9))
    axes = fig.subplots(2, 2).ravel()
    for ax, key in zip(axes, ("F_t", "M_minus_P", "F_P", "b_P")):
        for s in SURFACES:
            b = res.block("exact", s)
            for i, v in enumerate(lines):
                x, y = b.x, b.data[key][i]
                if key == "b_P":
                    x, y = b_P_with_gaps(x, y, b.data["F_P"][i])
                ax.plot(x, y, color=styles[i]["color"], linestyle=SURFACE_STYLE[s]["linestyle"],
                        marker=styles[i]["marker"], fillstyle=SURFACE_STYLE[s]["fillstyle"],
                        markevery=_markevery(x.size, i, len(lines)), ms=4, lw=1.3, label=_value_label(st.line, v) if s == "hard" else None)
        if key == "b_P":
            ax.axhline(res.base.b_r1, color="red", lw=1.5)
            _set_b_P_limits(ax, res.base.b_r1)
        else:
            _steady_y_range(ax)
        ax.set_xlabel(_axis_label("P_f"))
        ax.set_title(f"({'abcd'[list(QUANTITY).index(key)]}) {QUANTITY[key].split(' [')[0]}")
        ax.set_ylabel(QUANTITY[key])
        ax.grid(True, alpha=0.3)
    handles, labels = axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside lower left", ncols=len(lines))
    fig.legend(handles=_legend_proxies([
        dict(color="k", ls="-", marker="o", label="hard floor"),
        dict(color="k", ls="--", marker="o", fillstyle="none", label="carpet"),
        dict(color="red", label=f"$b_{{r1}}$ = {res.base.b_r1:g} m")]), loc="outside lower right", ncols=3)
    fig.suptitle(f"Sim. 7: small castor loads, straight line (r_turn = {res.base.r_turn:g} m, Table II); "
                 f"lines: exact steady state, multibody physics")
    return fig


#: figure builders by name (the worker process looks them up here)
FIGURES = {"figure7": figure7, "figure8": figure8, "figure_terms": figure_terms, "figure_sim7": figure_sim7}


def render_figure(builder: str, args: tuple, out, fig_name: str) -> str:
    """Build one figure and write it as PNG and SVG (atomic): constrained layout once, then fixed."""
    fig = FIGURES[builder](*args)
    fig.draw_without_rendering()
    fig.set_layout_engine(None)
    for ext in ("png", "svg"):
        save_figure(fig, Path(out) / "figures" / f"{fig_name}.{ext}", dpi=100)
    return fig_name


class FigureQueue:
    """Renders figures in ``workers`` background processes (spawned) while the main process goes on
    (the multibody runs), or at once in the main process when ``workers`` is 0. If the pool breaks (e.g.
    a calling script without an ``if __name__ == "__main__"`` guard), the figures are drawn here
    instead. A context manager."""

    def __init__(self, out, workers: int, work: _Work):
        self.out, self.work, self.jobs, self.pool = Path(out), work, [], None
        if workers > 0:
            import multiprocessing
            from concurrent.futures import ProcessPoolExecutor
            self.pool = ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"))

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self._close()
        return False

    def _close(self):
        if self.pool is not None:
            self.pool.shutdown(cancel_futures=True)
            self.pool = None

    def _render_here(self, job):
        _render_job(job, self.out)
        self.work.step(1, f"figure {job[2]}")

    def submit(self, builder: str, args: tuple, fig_name: str, caption: str):
        job, future = (builder, args, fig_name), None
        if self.pool is not None:
            from concurrent.futures.process import BrokenProcessPool
            try:
                future = self.pool.submit(_render_job, job, self.out)
            except BrokenProcessPool:
                self._broken()
        if future is None:
            self._render_here(job)
        self.jobs.append((job, caption, future))

    def _broken(self):
        import sys
        print("castor_casadi.studies: the figure process failed; drawing the figures in this process",
              file=sys.stderr)
        self._close()

    def wait(self) -> list:
        """(name, caption) of every figure, in submission order, once all are written."""
        from concurrent.futures.process import BrokenProcessPool
        for job, _, future in self.jobs:
            if future is None:
                continue
            try:
                future.result()
                self.work.step(1, f"figure {job[2]}")
            except BrokenProcessPool:
                if self.pool is not None:
                    self._broken()
                self._render_here(job)
        return [(job[2], caption) for job, caption, _ in self.jobs]


def _render_job(job, out):
    return render_figure(job[0], job[1], out, job[2])


# --- CSV ----------------------------------------------------------------------------------------------


def _fixed_parameter_comments(params: Parameters, varied) -> list:
    varied = set(varied) | ({"r_turn"} if "kappa" in varied else set())
    return ["fixed parameters (Table II, Table I surface; SI units):"] + [
        f"  {n} = {v!r} {unit(n)}" for n, v in params.as_dict().items() if n not in varied]


def _study_comment(st: Study) -> str:
    return (f"study {st.name} (thesis Table III): {st.title}; x axis {st.x} in [{st.x_range[0]:g}, "
            f"{st.x_range[1]:g}] {unit(st.x)}, lines {st.line} in [{st.line_range[0]:g}, {st.line_range[1]:g}] "
            f"{unit(st.line)}" + (f"; {st.note}" if st.note else ""))


def write_block_csv(path, block: Block, base: Parameters) -> Path:
    """One method of one study on one surface (all lines; all cants in separate files): long format."""
    st = block.study
    names = list(block.columns)
    keys = EXACT_KEYS if block.method in ("exact", "eq23") else OUT_KEYS
    head = [f"{n} [{unit(n)}]" for n in names] + [f"{k} [{unit_of(k)}]" for k in keys] + ["b_P_drawn [-]"]
    drawn = (np.abs(block.data["b_P"]) <= B_P_LIMIT).astype(float)
    data = np.column_stack([block.columns[n].ravel() for n in names] + [block.data[k].ravel() for k in keys]
                           + [drawn.ravel()])
    comments = [_study_comment(st), f"method: {METHOD_TEXT[block.method]}",
                f"surface: {SURFACE_TEXT[block.surface]} (Table I)"]
    if block.cant is not None:
        comments.append(f"cant phi_x = {block.cant:g} rad (Section V-A)")
    comments += ["signs and frames: docs/conventions.md; terms of Eq. 15 (F_P_*) and Eq. 21 (*_term) sum to "
                 "F_P and M_minus_P",
                 f"b_P_drawn = 1 where |b_P| <= {B_P_LIMIT:g} m (drawn in the figures; asymptotes where F_P = 0)"]
    comments += _fixed_parameter_comments(base.on(block.surface), names)
    return write_csv(path, head, data, comments)


FIG7_KEYS = ("delta", "F_t", "M_minus_P", "F_P")
FIG7_METHODS = ("multibody", "exact", "eq23", "small_angle", "small_angle_A77")


def write_points_csv(path, res: StudyResult, surface: str) -> Path:
    """Fig. 7's points: the settled multibody model and the steady-state solutions at the same points."""
    pts, st = res.points[surface], res.study
    cols = [(st.line, unit(st.line), pts[st.line]), ("kappa", "1/m", pts["kappa"]),
            ("t_settle", "s", pts["t_multibody"]), ("delta_dot_multibody", "rad/s", pts["delta_dot_multibody"]),
            ("reached_steady", "-", pts["reached_steady_multibody"])]
    cols += [(f"{k}_{m}", unit_of(k), pts[f"{k}_{m}"]) for m in FIG7_METHODS for k in FIG7_KEYS]
    comments = [_study_comment(st), f"surface: {SURFACE_TEXT[surface]} (Table I)",
                "multibody: integrated from the Table II initial state until |delta_dot| < "
                f"{DELTA_DOT_TOL} rad/s (Section V-A); straight line run at r_turn = {STRAIGHT_R_TURN:g} m",
                *[f"{m}: {METHOD_TEXT[m]}" for m in FIG7_METHODS if m in METHOD_TEXT]]
    comments += _fixed_parameter_comments(res.base.on(surface), [st.line, "kappa"])
    return write_csv(path, [f"{n} [{u}]" for n, u, _ in cols], np.column_stack([c.ravel() for *_, c in cols]),
                     comments)


# --- report -------------------------------------------------------------------------------------------


def _f(x, digits=3):
    return f"{x:.{digits}f}"


def _headline_rows(h: dict, base: Parameters) -> list:
    """(quantity, ours, thesis, difference, why) rows of the report, all numbers from ``h``."""
    rows = []
    if "sim1" in h:
        for q, name, u, tk in (("M_minus_P", "M'_{-P}", "N·m", "M"), ("F_P", "F_P", "N", "F")):
            for s in SURFACES:
                e = h["sim1"][s]
                for ref, ref_text in (("multibody", "settled multibody model"), ("eq23", "Eq. 23 exact")):
                    d = e[f"small_angle-{ref}:{q}"]
                    a = e[f"small_angle_A77-{ref}:{q}"]
                    th = THESIS[f"sa_mb_{tk}"]
                    ours = (f"{_f(d['value'])} {u} ({d['pct']:.1f} % of {_f(d['reference'], 2)} at "
                            f"φx = {d['phi_x']:g}, κ = {d['kappa']:+.2f}); with A.77 δ: {_f(a['value'])}")
                    diff = f"{d['value'] - th:+.3f} {u}" if ref == "multibody" and s == "hard" else "—"
                    rows.append((f"sim 1: max abs(small-angle − {ref_text}) of {name}, {SURFACE_TEXT[s]}",
                                 ours, f"{th} {u} ({THESIS[f'sa_mb_{tk}_pct']} %)" if ref == "multibody" else
                                 "—", diff, "A" if ref == "multibody" else "B"))
        for s in SURFACES:
            e = h["sim1"][s]["exact-settled"]
            rows.append((f"sim 1: max abs(exact root solve − settled multibody), {SURFACE_TEXT[s]}",
                         f"F_t {e['F_t']:.2e} N, M'_{{-P}} {e['M_minus_P']:.2e} N·m, F_P {e['F_P']:.2e} N, "
                         f"δ {e['delta']:.1e} rad", "(not given)", "—", "C"))
    if "F_P_straight" in h:
        r = h["F_P_straight"]
        rows.append(("range of F_P, straight line, Table II use variables (all designs of the run)",
                     f"{_f(r['min'], 2)} N to {_f(r['max'], 2)} N (ratio {r['max'] / r['min']:.2f}); Eq. 16: "
                     f"{_f(h['eq16']['hard'], 2)} and {_f(h['eq16']['carpet'], 2)} N",
                     f"{THESIS['F_P_min']} N to {THESIS['F_P_max']} N (ratio "
                     f"{THESIS['F_P_max'] / THESIS['F_P_min']:.2f})",
                     f"{r['min'] - THESIS['F_P_min']:+.2f} N, {r['max'] - THESIS['F_P_max']:+.2f} N", "D"))
    if "F_P_all" in h:
        lo, hi = h["F_P_all"]
        rows.append(("range of F_P over every steady state of the run (all curvatures, speeds, loads)",
                     f"{_f(lo, 2)} N to {_f(hi, 2)} N", "—", "—", "D"))
    for m, text in (("multibody", "multibody physics"), ("eq23", "Eq. 23 exact"),
                    ("small_angle", "small-angle")):
        c = h["cant"][m]
        rows.append((f"smallest cant for a straight push without free moment on both floors "
                     f"(b_P ≥ b_r1 = {base.b_r1:g} m), {text}",
                     f"φx = {c['phi_x']:.4f} rad; bar length (hard-floor b_P) {c['b_P_hard']:.3f} m; "
                     f"{c['limiting']} limits", f"{THESIS['cant']} rad; {THESIS['bar']} m",
                     f"{c['phi_x'] - THESIS['cant']:+.4f} rad; {c['b_P_hard'] - THESIS['bar']:+.3f} m", "E"))
    d = h["appendix_d"]
    rows.append(("Appendix D: height change of D over a swivel turn (φx = 6°, L_ex = 0.1 m, a_f1 = 0.5 m)",
                 f"{100 * d['height_change']:.3f} cm (A.85: {100 * d['A85']:.3f} cm)", f"{THESIS['dh_cm']} cm",
                 f"{100 * d['height_change'] - THESIS['dh_cm']:+.3f} cm", "F"))
    rows.append(("Appendix D: pitch arctan(Δh / a_f1)", f"{d['pitch_deg']:.3f}°", f"{THESIS['pitch_deg']}°",
                 f"{d['pitch_deg'] - THESIS['pitch_deg']:+.3f}°", "F"))
    return rows


def _explanations(h: dict, base: Parameters) -> dict:
    """The 'why' notes of the headline table; the numbers in them come from ``h``."""
    notes = {}
    if "sim1" in h:
        hm, cm = h["sim1"]["hard"], h["sim1"]["carpet"]
        notes["A"] = (
            "Small-angle against the multibody model. The difference has two parts: the small-angle error "
            "proper (terms of second order in φx, largest at |φx| = 0.2 rad in sharp turns; row B isolates it) "
            "and the rolling-resistance couple F_l ρ that the multibody model contains and Eq. 23/Eq. 25 "
            "leave out (rolling resistance acts at the geometric contact point, A.122: "
            "`../shared/notes/rolling-resistance-at-a-tilted-castor.md`). The couple scales with f_rf, so "
            f"the carpet difference in M'_{{-P}} ({_f(cm['small_angle-multibody:M_minus_P']['value'])} N·m) is "
            f"larger than the hard floor's ({_f(hm['small_angle-multibody:M_minus_P']['value'])} N·m). The "
            "thesis gives neither its grid nor the base of its percentages; ours are relative to the multibody "
            "value at the point of the largest difference (for M'_{-P} this reproduces the thesis's 8 %). "
            "δ for the small-angle formulas is the settled simulation's (Section V-C); the A.77 δ variant "
            "is shown for comparison.")
        def cmp(q):
            return hm[f"small_angle-eq23:{q}"]["value"], hm[f"small_angle-multibody:{q}"]["value"]
        (bm, am), (bf, af) = cmp("M_minus_P"), cmp("F_P")
        notes["B"] = (
            "Small-angle against the exact solution with the same swivel balance (Eq. 23): the small-angle "
            f"error alone. On the hard floor it is {bm:.3f} N·m in M'_{{-P}} against {am:.3f} N·m to the "
            f"multibody model, and {bf:.3f} N in F_P against {af:.3f} N: the couple of note A "
            + ("adds to" if am > bm else "partly offsets") + " the small-angle error in M'_{-P} and "
            + ("adds to" if af > bf else "partly offsets") + " it in F_P. The thesis's 0.89 N in F_P lies "
            f"between our value with the simulation's δ ({af:.3f} N) and with A.77's δ "
            f"({hm['small_angle_A77-multibody:F_P']['value']:.3f} N; A.77 is linear in κ and loses accuracy "
            "in sharp turns, where F_B1,D = F_l cos δ − F_t sin δ is sensitive to δ); the thesis does not "
            "say which δ or grid it used.")
        e = hm["exact-settled"]
        notes["C"] = (
            "The multibody runs stop at the protocol's |δ̇| < 0.01 rad/s (Section V-A), before the castor has "
            "fully settled, so the stopped state differs from the exact steady state by this much (largest "
            f"in F_P, {e['F_P']:.3f} N). Run to rest (tests/test_steady_state.py, |δ̇| < 1e-11 rad/s) the two "
            "agree to 1e-6 relative." + (
                f" Measured here at the worst point, settled to |δ̇| < {h['settle_check']['tol']:g} rad/s: "
                f"abs(F_P difference) = {h['settle_check']['F_P']:.1e} N, abs(M'_{{-P}} difference) = "
                f"{h['settle_check']['M_minus_P']:.1e} N·m." if "settle_check" in h else ""))
    if "F_P_straight" in h:
        hard, carpet = SURFACE_TABLE["hard"], SURFACE_TABLE["carpet"]
        mg = base.m_wc * base.g
        P_f_fit = (THESIS["F_P_min"] / mg - hard["f_rr"]) / (hard["f_rf"] - hard["f_rr"])
        carpet_fit = mg * (P_f_fit * carpet["f_rf"] + (1 - P_f_fit) * carpet["f_rr"])
        notes["D"] = (
            "In a straight line F_P is Eq. 16 with P_f and P_r in their places (erratum 4), "
            f"m_wc g (P_f f_rf + P_r f_rr) = {_f(h['eq16']['hard'], 2)} N (hard) and "
            f"{_f(h['eq16']['carpet'], 2)} N (carpet), independent of the castor geometry (the exact solutions "
            "agree to the last digit shown). Eq. 16 as printed (swapped) would give "
            f"{_f(h['eq16_printed']['hard'], 2)} N and {_f(h['eq16_printed']['carpet'], 2)} N, so the swap does "
            "not explain the thesis's numbers either. They are reproduced by the corrected Eq. 16 with "
            f"P_f = {P_f_fit:.3f} instead of Table II's {base.P_f:.4f}: the hard floor's 9.5 N needs that "
            f"P_f, and the carpet then gives {_f(carpet_fit, 2)} N (thesis 21.01 N). We take this as a "
            "different weight distribution in the thesis's run (our inference; the thesis does not say).")
    c, ca, cs = h["cant"]["multibody"], h["cant"]["eq23"], h["cant"]["small_angle"]
    notes["E"] = (
        "Root solve on φx of min over the two floors of b_P(φx) − b_r1 at κ = 0 (carpet limits: its F_P is "
        "larger while M'_{-P} hardly changes); the bar length is the hard floor's b_P at that cant. The "
        f"small-angle formulas give φx = {cs['phi_x']:.4f} rad and {cs['b_P_hard']:.3f} m, which is the "
        "thesis's result (it rounds the cant to 0.05 rad; Section VII-C prints 0.5 rad, erratum 14). With the "
        f"multibody physics the cant is {c['phi_x']:.4f} rad and the bar {c['b_P_hard']:.3f} m: the rolling-"
        "resistance couple (note A) reduces F_t, and so M'_{-P}, more on carpet than on the hard floor. "
        f"Eq. 23 exact: {ca['phi_x']:.4f} rad, {ca['b_P_hard']:.3f} m.")
    d = h["appendix_d"]
    notes["F"] = (
        "Δh from `static.preferred_orientation(...).height_change` (exact potential-energy geometry, "
        "Table II otherwise), equal to A.85's 2 L_ex sin φx. The pitch is the arc tangent of rise over run, "
        f"{d['pitch_deg']:.2f}°, which the thesis prints as tan(...) = 2.3° (erratum 17: 2.39° rounds to 2.4°).")
    return notes


def _figure_caption(kind: str, res=None, cant=None) -> str:
    lines_text = ("Lines: the exact steady state with the multibody physics (steady_state.sweep, "
                  "swivel='multibody'), which equals the multibody model settled by the protocol (measured "
                  "over sim. 1 in the table above); dense grid.")
    if kind == "fig7":
        return ("Sim. 1: F_t, M'_{-P}, F_P against 1/r_turn, a line per cant φx. Lines: the multibody model "
                "integrated until |δ̇| < 0.01 rad/s (Section V-A); '+': the exact root solve of the same "
                "physics; '.': exact steady state with Eq. 23 (the thesis's '.'); '×': the small-angle "
                "formulas (Eqs. 15, 21, 25) with δ from the simulation (the thesis's '×'). The '.' markers sit "
                "off the lines because Eq. 23 leaves out the rolling-resistance couple F_l ρ.")
    if kind == "fig8":
        extra = "" if cant == FIGURE_CANT else " Supplement: the same at φx = 0 (Section V-A)."
        return ("F_t against 1/r_turn for sims. 1-6 (sims. 2-6 at φx = %g rad), hard floor solid, carpet "
                "dashed. %s Markers: Eq. 25 (small angle) with δ from the exact solution, which the thesis "
                "plots; it depends on the floor only through L_ey − r_w σ (sim. 2), while the multibody "
                "physics also through the rolling-resistance couple. Sim. 5: for v_wc < 0 the castor trails "
                "at δ ≈ π, so t and F_t point the other way; |v_wc| does not change F_t, so the lines of "
                "equal |v_wc| coincide.%s" % (cant, lines_text, extra))
    if kind == "terms":
        st = res.study
        return (f"Sim. {st.number} ({st.title}): (a) F_P split into the terms of Eq. 15 and (b) M'_{{-P}} into "
                "those of Eq. 21, hard floor (the b_f1 F_B1,D term is zero because b_f1 = 0, erratum 13); (c) "
                "F_P and (d) b_P = M'_{-P}/F_P on both floors, the red line at b_r1, the asymptotes where F_P "
                f"changes sign left as gaps (|b_P| > {B_P_LIMIT:g} m not drawn). {lines_text}")
    return (f"Sim. 7: F_t, M'_{{-P}}, F_P and b_P against P_f in a straight line, a line per cant, both floors. "
            f"{lines_text}")


def _figure_order(name: str):
    digits = "".join(c for c in name[3:].split("_")[0] if c.isdigit())
    return (int(digits) if digits else 99, name)


def write_report(path, name, h, base, timings, figures, csvs, results, coarse, compiled=0) -> Path:
    rows = _headline_rows(h, base)
    notes = _explanations(h, base)
    md = [f"# Table III studies: `castor-casadi study {name}`" + (" (coarse grid)" if coarse else ""), "",
          "Generated by `castor_casadi.studies.run_study`; every number below is computed in this run "
          "(only the *thesis* column is quoted). Units SI; signs and frames as in docs/conventions.md. "
          "Protocol: Table II defaults, sims. 2-6 for φx = 0 and 0.1 rad, both floors of Table I, the "
          "multibody model settled until |δ̇| < 0.01 rad/s.", "", "## Headline numbers", "",
          "| quantity | ours | thesis | ours − thesis | why |", "|---|---|---|---|---|"]
    md += [f"| {q} | {o} | {t} | {d} | {w} |" for q, o, t, d, w in rows]
    md += ["", "Why:", ""] + [f"- **{k}.** {v}" for k, v in notes.items()]
    md += ["", "## Studies (Table III as run)", "",
           "| sim | x axis | range | lines | values drawn | φx runs | note |", "|---|---|---|---|---|---|---|"]
    for res in results.values():
        st = res.study
        md.append(f"| {st.number} | {st.x} [{unit(st.x)}] | {st.x_range[0]:g} to {st.x_range[1]:g} "
                  f"({x_grid(st, coarse).size} points) | {st.line} [{unit(st.line)}] | "
                  f"{', '.join(f'{v:g}' for v in line_values(st, coarse))} | "
                  f"{', '.join(f'{c:g}' for c in st.cants) if st.cants else '(lines)'} | {st.note} |")
    if "sim1" in results:
        md.append(f"\nMultibody runs (sim. 1): {multibody_kappas(coarse).size} curvatures per line, "
                  f"both floors; all reached the protocol's steady state: "
                  f"{all(h['sim1'][s]['all_reached_steady'] for s in SURFACES)}, latest at "
                  f"t = {max(h['sim1'][s]['max_t_settle'] for s in SURFACES):.2f} s.")
    md += ["", "## Wall times (this run)", "", "| phase | s |", "|---|---|"]
    md += [f"| {k} | {v:.2f} |" for k, v in timings.items()]
    if compiled:
        md.append(f"\n{compiled} CasADi functions were compiled to C in this run (the first run after a model "
                  "change does this; later runs load them from the cache, and the steady-state phase takes "
                  "about 2 s).")
    md += ["", "## Figures", ""]
    for fig_name, caption in sorted(figures, key=lambda f: _figure_order(f[0])):
        md += [f"![{fig_name}](figures/{fig_name}.png)", "", f"*{fig_name}* ({fig_name}.svg): {caption}", ""]
    md += ["## CSV files", "", "Every plotted series, with comment lines naming the study, the method, the "
           "fixed parameters and units, and a header naming the columns with units:", ""]
    md += [f"- `{Path(c).relative_to(Path(path).parent)}`" for c in csvs]
    write_atomic(path, "\n".join(md) + "\n")
    return Path(path)


# --- the run ------------------------------------------------------------------------------------------


def _settle_check(res: StudyResult, simulator, tol=1e-8) -> dict:
    """Re-run the worst point of sim. 1 (largest abs(exact − settled) in F_P, hard floor) to rest."""
    pts = res.points["hard"]
    i = np.unravel_index(int(np.argmax(np.abs(pts["F_P_exact"] - pts["F_P_multibody"]))), pts["kappa"].shape)
    P = pts["designs"][i[0] * pts["kappa"].shape[1] + i[1]]
    f = simulator.run(P, t_end=10.0, dt_out=0.05, delta_dot_tol=tol).final
    s = solve_steady(P)
    return {"tol": tol, "F_P": abs(f["F_P"] - s.F_P), "M_minus_P": abs(f["M_minus_P"] - s.M_minus_P),
            "reached": bool(f["reached_steady"])}


def _figure_jobs(results: dict, multibody: bool, coarse: bool) -> list:
    """(builder, args, name, caption) of the figures of a run: those of the steady states, or Fig. 7.
    The coarse grid leaves out the supplements (Fig. 7 on carpet, Fig. 8 at phi_x = 0)."""
    jobs = []
    if multibody:
        for res in results.values():
            for s in res.points:
                if coarse and s != "hard":
                    continue
                jobs.append(("figure7", (res, s), f"fig7_{res.study.name}_{s}", _figure_caption("fig7") + (
                    "" if s == "hard" else " Supplement: the thesis shows the hard floor only.")))
        return jobs
    fig8 = {n: r for n, r in results.items() if r.study.fig8_panel}
    if fig8:
        jobs.append(("figure8", (fig8, FIGURE_CANT), "fig8_F_t", _figure_caption("fig8", cant=FIGURE_CANT)))
        if any(r.study.cants for r in fig8.values()) and not coarse:
            jobs.append(("figure8", (fig8, 0.0), "fig8_F_t_phi_x_0", _figure_caption("fig8", cant=0.0)))
    for res in results.values():
        if res.study.terms_figure:
            number = res.study.terms_figure.split()[-1]
            jobs.append(("figure_terms", (res,), f"fig{number}_{res.study.name}", _figure_caption("terms", res)))
    if "sim7" in results:
        jobs.append(("figure_sim7", (results["sim7"],), "figS_sim7", _figure_caption("sim7")))
    return jobs


def run_study(name: str = "all", out=DEFAULT_OUT, coarse: bool = False, base: Parameters | None = None,
              progress: bool = False, workers: int = 1, figures: bool = True) -> dict:
    """Run one study of Table III (``"sim1"`` ... ``"sim7"``) or ``"all"``: CSV files, PNG and SVG figures
    and REPORT.md in ``out``. ``base`` replaces Table II (the surfaces of Table I are applied on top).
    The figures of the steady states are drawn in ``workers`` background processes while the multibody
    runs go on (0: everything in this process); ``figures=False`` writes none (numbers only).
    Returns {"report", "figures", "csv", "headline", "timings"}."""
    if name not in STUDY_NAMES:
        raise ValueError(f"study {name!r} is unknown; allowed: {', '.join(STUDY_NAMES)}")
    base = Parameters.table_ii() if base is None else base
    out = Path(out)
    studies = [TABLE_III[n] for n in (list(TABLE_III) if name == "all" else [name])]
    t_start = time.perf_counter()
    compiled_before = _compiled_files()
    timings, results, csvs = {}, {}, []
    n_mb = sum(len(line_values(s, coarse)) * multibody_kappas(coarse).size * len(SURFACES)
               for s in studies if s.multibody)
    # a background process pays off while the multibody runs go on, or when there are several
    workers = workers if figures and (n_mb or workers > 1) else 0
    fig_phase = "figures (PNG + SVG)" if workers == 0 else \
        f"figures (PNG + SVG) in {workers} background process(es), first job to last file, overlapping"
    with Progress(f"study {name}", enabled=progress) as bar:
        work = _Work(bar, n_mb + 4 * len(studies) + 12)
        with FigureQueue(out, workers, work) as queue:
            def submit(jobs):
                if not figures:
                    return
                with _timed(timings if workers == 0 else {}, fig_phase):
                    for job in jobs:
                        queue.submit(*job)

            for st in studies:
                results[st.name] = compute_study(st, base, coarse, work, timings)
            t_figures = time.perf_counter()
            submit(_figure_jobs(results, multibody=False, coarse=coarse))
            if n_mb:
                from .simulation import Simulator
                simulator = Simulator()
                for res in results.values():
                    if res.study.multibody:
                        settle_multibody(res, simulator, work, timings)
            with _timed(timings, "headline numbers (root solves, Appendix D)"):
                h = headline(results, base, coarse)
            if "sim1" in results and not coarse:
                with _timed(timings, "multibody (settled by the protocol)"):
                    h["settle_check"] = _settle_check(results["sim1"], simulator)
            work.step(1, "headline numbers")
            with _timed(timings, "CSV files"):
                for res in results.values():
                    d = out / "csv" / res.study.name
                    for (method, s, c), b in res.blocks.items():
                        tag = "" if c is None else f"_phi_x_{c:g}"
                        csvs.append(write_block_csv(d / f"{method}_{s}{tag}.csv", b, base))
                    for s in res.points:
                        csvs.append(write_points_csv(d / f"fig7_points_{s}.csv", res, s))
            submit(_figure_jobs(results, multibody=True, coarse=coarse))
            drawn = queue.wait()
            if workers:
                timings[fig_phase] = time.perf_counter() - t_figures
        timings["total (wall)"] = time.perf_counter() - t_start
        compiled = len(_compiled_files() - compiled_before)
        report = write_report(out / "REPORT.md", name, h, base, timings, drawn, csvs, results, coarse, compiled)
        write_atomic(out / "headline.json", json.dumps(_jsonable(h), indent=1) + "\n")
        work.step(1, "report")
    return {"report": report, "figures": [out / "figures" / f"{n}.png" for n, _ in drawn], "csv": csvs,
            "headline": h, "timings": timings}


def _compiled_files() -> set:
    from .backend import cache_dir
    d = cache_dir()
    return set(d.glob("*.so")) if d.is_dir() else set()


def _jsonable(x):
    if isinstance(x, dict):
        return {str(k): _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, (bool, str)) or x is None:
        return x
    if isinstance(x, (np.integer, int)):
        return int(x)
    x = float(x)
    return x if math.isfinite(x) else None


def summary_lines(r: dict) -> list:
    """A few lines for the terminal: where the report is and the headline numbers."""
    h, lines = r["headline"], [f"wrote {r['report']} ({len(r['figures'])} figures, {len(r['csv'])} CSV files) "
                                f"in {r['timings']['total (wall)']:.1f} s"]
    for s in h.get("sim1", {}):
        e = h["sim1"][s]
        lines.append(f"sim 1, {SURFACE_TEXT[s]}: max abs(small-angle - multibody) M'_-P "
                     f"{e['small_angle-multibody:M_minus_P']['value']:.3f} N m, F_P "
                     f"{e['small_angle-multibody:F_P']['value']:.3f} N (thesis {THESIS['sa_mb_M']} N m, "
                     f"{THESIS['sa_mb_F']} N)")
    c = h["cant"]["multibody"]
    lines.append(f"smallest cant for a straight push on both floors: phi_x = {c['phi_x']:.4f} rad, bar "
                 f"{c['b_P_hard']:.3f} m (thesis {THESIS['cant']} rad, {THESIS['bar']} m)")
    return lines


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """--out, --coarse, --workers (shared by `castor-casadi study` and the scripts in studies/)."""
    parser.add_argument("--out", default=str(DEFAULT_OUT),
                        help="output folder (default castor_out/study in the current directory)")
    parser.add_argument("--coarse", action="store_true", help="reduced grids (a quick check)")
    parser.add_argument("--workers", type=int, default=1,
                        help="background processes that draw the figures (default 1; 0: none)")


def run_from_args(name: str, args) -> int:
    if args.workers < 0:
        raise ValueError(f"--workers = {args.workers}: allowed 0 or more")
    r = run_study(name, out=args.out, coarse=args.coarse, progress=True, workers=args.workers)
    print("\n".join(summary_lines(r)))
    return 0


def main(name: str, argv=None) -> int:
    """Entry point of the scripts in studies/ (``--out DIR``, ``--coarse``, ``--workers N``)."""
    parser = argparse.ArgumentParser(description=f"Table III study {name} (castor_casadi.studies)")
    add_arguments(parser)
    return run_from_args(name, parser.parse_args(argv))
