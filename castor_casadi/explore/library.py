"""Every number the explorer shows, from the library: this module is the explorer's only door to it.

- `load`: a built-in chair or a chair file (castor_casadi.chair);
- `reference_of`: the reference chair of a design (the same chair, every modified castor upright, pushed
  from behind; castor_casadi.design.chairs, docs/optimiser.md);
- `band_sweep`: the exact steady states over the curvature band (castor_casadi.steady, the compiled
  chunk kernels, branch "any": an unstable point is drawn and flagged, never dropped) and `flag_messages`,
  its plausibility flags as sentences (castor_casadi.steady.checks);
- `castor_views`: each castor's points and wheel rim at its running swivel angle, the design report's
  drawing (castor_casadi.design.figures.castor_geometry, the kinematics of Appendix A);
- `potentials`: the swivel potential over a turn, the preferred orientation and the start-up barrier
  (castor_casadi.static);
- `hands_off`: the free chair's eigenvalues over speed, its critical speeds and its castors' flutter speeds
  (castor_casadi.stability, castor_casadi.stability.linearise.crossings, castor_casadi.stability.flutter), with
  realistic castor masses and, on request, realistic tyres (castor_casadi.stability.tyres);
- `optimise` and `design_report`: the main job (castor_casadi.design) and its DESIGN.md, run in a child
  process by jobs.py.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from .. import stability, static, steady
from ..chair import BUILTINS, Chair, builtin, load_chair
from ..chair.statics import shares_for_centre
from ..design import chairs as design_chairs
from ..design.figures import castor_geometry
from ..stability.linearise import crossings
from ..parameters import SURFACES
from ..stability.flutter import flutter_speeds
from ..stability.tyres import TYRE_KINDS, TYRE_KEYS, with_realistic_tyres
from ..steady.checks import FLAGS

#: the castor tyres of the stability: the chair's own ("rigid" when it has none: rolling without slip),
#: or realistic tyres, mounts and bearing damping of a kind (castor_casadi.stability.tyres)
TYRES = ("chair",) + tuple(TYRE_KINDS)
#: what a flag of steady.checks means on the page, and a word of its sentence (steady.checks.warning_texts)
FLAG_TEXT = {"unstable": ("no stable branch", "unstable"),
             "stem_below_floor": ("castor stem below the floor", "below the floor"),
             "turn_centre_inside": ("turning centre inside the wheelbase", "turning centre"),
             "friction": ("|F_t| > mu F_n: the tyre would slide", "friction"),
             "lift_off": ("a wheel lifts off (F_n <= 0)", "lifts off"),
             "b_P_ill_conditioned": ("b_P ill-conditioned (|F_P| < 1 N)", "ill-conditioned")}

__all__ = ["BUILTINS", "SURFACES", "TYRES", "band_sweep", "castor_views", "design_report", "flag_messages",
           "hands_off", "load", "optimise", "potentials", "reference_of", "shares_for_centre"]


def load(spec) -> Chair:
    """A built-in chair by name, else a chair file (TOML) by path."""
    return builtin(spec) if spec in BUILTINS else load_chair(spec)


@functools.lru_cache(maxsize=64)
def reference_of(chair):
    """The reference chair (design.chairs.reference_of): ``chair`` with every modified castor upright
    (phi_x = phi_y = sigma = L_ey = 0, its own trail and stem) and pushed from behind at b_P = 0."""
    return design_chairs.reference_of(chair)


# --- steady states over the curvature band --------------------------------------------------------------
def band_sweep(chair, kappa) -> dict:
    """The chair's exact steady states at the curvatures ``kappa`` (steady.sweep, branch "any"):
    the sweep's columns (F_P, M_P, b_P, stable, flags, per castor NAME.delta, ...), each point as a state
    by ``.state(i)``."""
    return steady.sweep(chair, kappa=np.asarray(kappa, float), branch="any")


def flag_messages(out) -> list[tuple]:
    """(flag name, sentence) per plausibility flag that any point of a sweep carries: how many points,
    where, and the library's own words at the first of them."""
    kappa, flags = out["kappa"], np.asarray(out["flags"])
    lines = []
    for name, bit in FLAGS.items():
        hit = np.flatnonzero(flags & bit)
        if not hit.size:
            continue
        title, word = FLAG_TEXT[name]
        first = int(hit[0])
        said = [s for s in out.state(first).warnings if word in s] or out.state(first).warnings
        where = (f"1/r = {kappa[first]:+.3g} 1/m" if hit.size == 1 else
                 f"1/r in [{kappa[hit].min():+.3g}, {kappa[hit].max():+.3g}] 1/m")
        lines.append((name, f"{title}: {hit.size} of {kappa.size} curvatures ({where}); at 1/r = {kappa[first]:+.3g} "
                     f"1/m: {'; '.join(said)}"))
    return lines


# --- the castors drawn to scale --------------------------------------------------------------------------
@dataclass(frozen=True)
class CastorView:
    """One castor at swivel angle ``delta`` with the chair level, in mm from its connection D (B axes:
    b1 forward, b2 right, b3 down): its points (D, F, A, C, the swivel axis's floor point G_axis), the
    wheel's rim (3 x n), the floor's depth below D, the mechanical and lateral trails (mm; C behind the
    axis's floor point along the rolling direction l, and along t) and the mount (a_f, b_f) in m."""
    name: str
    delta: float
    points: dict
    rim: np.ndarray
    floor: float
    mechanical_trail: float
    lateral_trail: float
    mount: tuple


def castor_views(chair, deltas: dict) -> list[CastorView]:
    """Every castor of ``chair`` at its swivel angle ``deltas[name]`` (rad): the design report's drawing
    (design.figures.castor_geometry, the castor's kinematics of Appendix A), relative to D in mm."""
    out = []
    for c in chair.castors:
        g = castor_geometry(chair, delta=deltas[c.name], castor=c.name)
        points = {k: 1000 * (g[k] - g["D"]) for k in ("D", "F", "A", "C", "G_axis")}
        out.append(CastorView(c.name, float(g["delta"]), points, 1000 * (g["rim"][:, ::2] - g["D"][:, None]),
                              1000 * g["height_D"], 1000 * g["mechanical_trail"], 1000 * g["lateral_trail"],
                              (c.a_f, c.b_f)))
    return out


# --- statics of a swivel turn ------------------------------------------------------------------------------
def potentials(chair, deltas: dict, n: int = 181) -> dict:
    """castor -> `potential` at its running angle ``deltas[name]``. Shares mode only (static.model_of says
    why otherwise)."""
    return {c.name: potential(chair, c.name, deltas[c.name], n) for c in chair.castors}


def potential(chair, castor: str, delta_run: float, n: int = 181) -> dict:
    """{"delta" (rad, a full turn on ``n`` points), "V" (J, relative to the preferred orientation's),
    "orientation" (static.StaticOrientation: preferred angle, barrier to ``delta_run``)} of one castor."""
    grid = np.linspace(-math.pi, math.pi, n)
    s = static.preferred_orientation(chair, delta_run=delta_run, castor=castor)
    V = static.potential(chair, grid, castor)["V"].ravel() - s.V_pref
    return {"delta": grid, "V": V, "orientation": s}


def potential_key(chair, castor: str) -> tuple:
    """What a castor's `potential` depends on besides its running angle: the chair's structure and the
    values of static.potential_inputs (its own geometry, masses and load share). Equal keys, equal
    potentials: a move of one castor leaves the others' keys as they were."""
    p = np.asarray(chair.to_vector(), float)
    return chair.structure, castor, p[list(static.potential_inputs(chair, castor))].tobytes()


# --- hands-off stability -------------------------------------------------------------------------------------
@functools.lru_cache(maxsize=64)
def stability_chair(chair, tyres: str = "chair") -> tuple:
    """(the chair the stability is computed on, what it has): its own castor masses when any castor has
    one, else realistic ones (castor_casadi.stability.masses); its own tyres (``tyres`` "chair") or
    realistic ones of a kind (castor_casadi.stability.tyres)."""
    if tyres not in TYRES:
        raise ValueError(f"tyres {tyres!r}; allowed: {', '.join(TYRES)}")
    ch = stability.masses.own_or_realistic_masses(chair)
    text = ("the chair's own castor masses" if ch is chair else
            "realistic castor masses (0.5 kg fork, 0.3 kg wheel)")
    if tyres != "chair":
        return with_realistic_tyres(ch, tyres), f"{text}, realistic {tyres} tyres and mounts"
    compliant = any(getattr(c, k, None) not in (None, 0.0, math.inf) for c in chair.castors for k in TYRE_KEYS
                    if k != "c_delta")
    return ch, text + (", the chair's own tyres and mounts" if compliant else ", rigid tyres")


@dataclass(frozen=True)
class HandsOff:
    """The free chair pushed with no free moment (castor_casadi.stability, caregiver "free"): the largest
    real part of its non-neutral eigenvalues (``growth``, 1/s) at each of ``speeds`` (m/s), and the speeds
    where it crosses zero (``critical``: (speed, stabilising) pairs): bisected to 1e-4 relative
    (``refined``), else interpolated linearly between the two speeds of the grid that bracket it;
    ``flutter`` (refined only): stability.flutter.FlutterSpeed of every castor (a castor's oscillatory
    swivel mode crossing), for a chair whose castors have tyres that slip or sprung mounts."""
    speeds: np.ndarray
    growth: np.ndarray
    critical: tuple
    masses: str
    refined: bool
    flutter: tuple = ()


def hands_off(chair, speeds, refine: bool = True, tyres: str = "chair", tol: float = 1e-4) -> HandsOff:
    """`HandsOff` of ``chair`` over ``speeds`` (sorted)."""
    ch, masses = stability_chair(chair, tyres)
    speeds = np.asarray(speeds, float)
    sw = stability.sweep(ch, "v_wc", speeds)
    growth = sw.growth
    if not refine:
        up = np.flatnonzero(np.sign(growth[:-1]) != np.sign(growth[1:]))
        critical = tuple((float(speeds[i] - growth[i] * (speeds[i + 1] - speeds[i]) / (growth[i + 1] - growth[i])),
                          bool(growth[i] > 0)) for i in up if np.isfinite(growth[i:i + 2]).all())
        return HandsOff(speeds, growth, critical, masses, False)
    known = {float(v): [m.eigenvalue for m in row if m.kind != "neutral"] for v, row in zip(speeds, sw.modes)}

    def eigenvalues(v):
        v = float(v)
        if v not in known:
            known[v] = [m.eigenvalue for m in stability.modes_at(ch, v)[0] if m.kind != "neutral"]
        return np.array(known[v] or [-math.inf])
    found = crossings(eigenvalues, speeds, tol=tol)
    flutter = ()
    if ch.structure.compliant:
        flutter = tuple(flutter_speeds(ch, speeds, known=sw, tol=tol))
    return HandsOff(speeds, growth, tuple((c.speed, c.stabilising) for c in found), masses, True, flutter)


# --- the main job and its report (run in a child process by jobs.py) ------------------------------------------
def optimise(chair) -> dict:
    """The main job from ``chair``'s values as the start (castor_casadi.design.main_job.design, one start:
    the chair as it is; the default Pareto front): {"success", "verdict", "message", "chair" (the
    optimum, or None), "summary" (design.summary.DesignSummary, for its report), "json" (the result's
    JSON object)}."""
    from ..design.main_job import design
    res = design(chair, starts=1)
    return {"success": res.success, "verdict": res.verdict, "message": res.message,
            "chair": res.chair if res.success else None, "summary": res.summary, "json": res.as_json()}


def design_report(chair, summary, folder) -> list:
    """DESIGN.md, its figures and design.toml of ``summary`` (an optimum's) or, None, of ``chair`` as it is
    (design.summary.summary_from_parameters: the fixed castor at the chair's own push position), into
    ``folder`` (design.report.write_design_report)."""
    from ..design.report import write_design_report
    from ..design.summary import summary_from_parameters
    if summary is None:
        summary = summary_from_parameters(chair, chair.body.b_P)
    return write_design_report(summary, folder)
