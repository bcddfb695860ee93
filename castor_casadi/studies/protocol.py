"""The thesis's studies, protocol and numbers: Table III simulations 1-7 as data, the designs and grids,
the steady-state, small-angle and multibody blocks of every study, and the headline numbers.

Protocol (Section V): Table II defaults unless a study changes them, sims 2-6 each for phi_x = 0 and
phi_x = 0.1 rad (V-A), both floor surfaces of Table I. For every study and line this module computes

* ``exact``       the exact steady state with the multibody model's physics (`steady_state.sweep`,
                  ``swivel="multibody"``): rolling resistance at the geometric contact point, so the
                  swivel balance is Eq. 23 plus F_l rho (docs/physics.md, section 1).
                  It equals the settled multibody simulation (tests/test_steady_state.py),
                  so Figs. 8-12 draw it as their lines on dense grids;
* ``eq23``        the exact steady state with the thesis's Eq. 23 (the thesis's '.' markers);
* ``small_angle`` the thesis's small-angle formulas (Eqs. 15, 21, 25; `small_angle`) with delta taken
                  from the exact solution (Section V-C); ``small_angle_A77``: with delta from A.77;
* ``multibody``   (sim 1, Fig. 7) the multibody model integrated from the Table II initial state until
                  |delta_dot| < 0.01 rad/s (V-A), one `Simulator` reused for every run. At its points the
                  small-angle formulas are evaluated twice: ``small_angle`` with the settled simulation's
                  delta (Section V-C, the thesis's 'x'), ``small_angle_root`` with the exact root's delta
                  (the delta of ``exact`` and ``eq23``, which is kinematic and the same for both), so that
                  small_angle_root - eq23 is the small-angle error alone.
"""
from __future__ import annotations

import math
import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..layout import OUT, QD, STEADY_DERIVED
from ..parameters import Parameters, surface as surface_of, surface_names, unit
from ..progress import Progress
from ..steady.small_angle import push_force_straight, small_angle_steady_state
from ..output import B_P_LIMIT  # noqa: F401 (m; b_P beyond it is not drawn: the asymptotes are gaps)
from ..static import preferred_orientation
from ..steady.thesis import solve_steady, sweep

CANTS = (0.0, 0.1)              # Section V-A: sims 2-6 are run for both
FIGURE_CANT = 0.1               # Section VI-B: Figs. 8b-f and 10-12 are for phi_x = 0.1 rad
STRAIGHT_R_TURN = 1e9           # m; the multibody runs' straight line (Parameters needs a finite r_turn)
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
#: studies beyond Table III (not in "all": castor_casadi.studies.four_wheel, docs/studies.md)
EXTRA_STUDIES = ("four_wheel",)
STUDY_NAMES = tuple(TABLE_III) + EXTRA_STUDIES + ("all",)

SYMBOL = {"kappa": r"1/r_{turn}", "phi_x": r"\phi_x", "phi_y": r"\phi_y", "sigma": r"\sigma",
          "v_wc": r"v_{wc}", "P_f": r"P_f"}
#: units of the studies' own quantities (every other unit is a layout's: castor_casadi.layout, p)
UNIT = {"t_settle": "s", "reached_steady": "-", "b_P_drawn": "-"}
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
    "small_angle": "small-angle approximation (Eqs. 15, 21, 25; castor_casadi.steady.small_angle) with delta from "
                   "the exact solution (Section V-C)",
    "small_angle_A77": "small-angle approximation with delta from A.77 as printed",
}
#: the thesis's numbers (comparison column of the report only)
THESIS = {"sa_mb_M": 0.74, "sa_mb_M_pct": 8.0, "sa_mb_F": 0.89, "sa_mb_F_pct": 1.8, "F_P_min": 9.5,
          "F_P_max": 21.01, "cant": 0.05, "bar": 0.61, "dh_cm": 2.09, "pitch_deg": 2.3}


def unit_of(name: str) -> str:
    if name in UNIT:
        return UNIT[name]
    for lay in (OUT, STEADY_DERIVED, QD):
        if name in lay:
            return lay.unit(name)
    return unit(name)                   # a parameter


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
    combos = [(s, c) for c in (study.cants or (None,)) for s in surface_names()]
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
    the exact (both swivel models) and small-angle values at the same points: ``small_angle`` with delta
    from the simulation, ``small_angle_root`` with delta from the exact root, ``small_angle_A77`` with
    A.77's delta."""
    lines, kappas = line_values(study, coarse), multibody_kappas(coarse)
    for s in surface_names():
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
        for method, delta in (("small_angle", pts["delta_multibody"]), ("small_angle_root", pts["delta_exact"]),
                              ("small_angle_A77", None)):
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
        from ..simulation import Simulator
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
        return min(straight_push_location(base, phi, s, model) for s in surface_names()) - base.b_r1
    phi = _bracket_root(g, *bracket, tol=1e-13)
    b = {s: straight_push_location(base, phi, s, model) for s in surface_names()}
    return {"phi_x": phi, "b_P_hard": b["hard"], "b_P_carpet": b["carpet"],
            "limiting": min(b, key=b.get), "residual": g(phi)}


def eq37_floor_dependence(base: Parameters, cant: float, sigmas=ANGLES) -> dict:
    """The thesis's Eq. 37 design rule on trial: sim 3's design (L_ey = r_w tan(sigma), L_df by Eq. 38,
    `sim3_design`) at cant phi_x in a straight line (kappa = 0). For each sigma, Delta F_t = F_t(carpet)
    - F_t(hard) (N) with the multibody physics, with Eq. 23 (both exact root solves) and with the
    small-angle Eq. 25. Eq. 37 is meant to make Delta F_t zero."""
    out = {"phi_x": cant, "sigma": [float(v) for v in sigmas], "multibody": [], "eq23": [], "small_angle": []}
    for sigma in sigmas:
        P = {s: base.on(s).with_(phi_x=cant, **sim3_design(base, sigma)) for s in surface_names()}
        for swivel in ("multibody", "eq23"):
            F = {s: solve_steady(P[s], 0.0, swivel=swivel).F_t for s in surface_names()}
            out[swivel].append(F["carpet"] - F["hard"])
        F = {s: float(small_angle_steady_state(P[s], 0.0)["F_t"]) for s in surface_names()}
        out["small_angle"].append(F["carpet"] - F["hard"])
    return out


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
                for sa in ("small_angle", "small_angle_root", "small_angle_A77"):
                    for q in ("M_minus_P", "F_P"):
                        d = _max_diff(pts[f"{q}_{sa}"], pts[f"{q}_{ref}"])
                        d["phi_x"], d["kappa"] = float(line[d["index"]]), float(kap[d["index"]])
                        del d["index"]
                        entry[f"{sa}-{ref}:{q}"] = d
            entry["exact-settled"] = {q: float(np.max(np.abs(pts[f"{q}_exact"] - pts[f"{q}_multibody"])))
                                      for q in ("delta", "F_t", "M_minus_P", "F_P")}
            entry["delta_eq23-exact"] = float(np.max(np.abs(pts["delta_eq23"] - pts["delta_exact"])))
            entry["all_reached_steady"] = bool(np.all(pts["reached_steady_multibody"] > 0))
            entry["max_t_settle"] = float(np.max(pts["t_multibody"]))
            h["sim1"][s] = entry
    # the range of F_P: straight line (kappa = 0) at the Table II use variables, and every point
    straight, every = {s: [] for s in surface_names()}, []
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
    h["eq16"] = {s: float(push_force_straight(base.on(s))) for s in surface_names()}
    h["eq16_printed"] = {s: float(base.m_wc * base.g * (base.P_f * surface_of(s).f_rr
                                                         + base.P_r * surface_of(s).f_rf))
                         for s in surface_names()}
    h["cant"] = {m: smallest_straight_cant(base, m) for m in ("multibody", "eq23", "small_angle")}
    h["eq37"] = {f"{c:g}": eq37_floor_dependence(base, c) for c in CANTS}
    h["appendix_d"] = appendix_d(base)
    return h
