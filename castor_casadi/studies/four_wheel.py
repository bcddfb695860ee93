"""The four-wheeled chair with one modified castor (issue 10; `castor-casadi study four_wheel`): numbers.

The built-in chair ``four_wheel`` (castor_casadi.chair.builtins): Table II's chair with two castors at
(0.44, +-0.2) m, the right one (f1) modified with the thesis's recommended cant/rake/bank (phi_x = 0.05,
phi_y = 0.1, sigma = 0 rad), the left one (f2) an ordinary upright castor; shares 1/6, 1/6, 1/3, 1/3.
Every steady state is the exact one of `castor_casadi.steady` (multibody physics, any chair), on
every floor of parameters.SURFACE_TABLE (Table I's two). This module computes:

1. ``cants``: the cant phi_x of the modified castor that makes the free moment vanish, M_P at the chair's
   configured push position b_P, and M'_P (the moment of a push at b_P = 0, i.e. M_P with b_P = 0), in a
   straight line and in a turn of r_turn = 2 m either way (`TURNS`), by a root solve on phi_x
   (`zero_moment_cants`, verified: |M_P| <= MOMENT_TOL at every root); the same for the thesis's
   three-wheeler with the same castor (rake, bank, trail) at Table II's P_f = 1/3 and at the modified
   castor's own load (P_f = its share);
2. ``shares``: that cant (M_P, straight line) against the modified castor's share of m_wc g, the other
   castor and the fixed wheels keeping their ratios (`with_castor_share`; the centre of mass follows,
   Eq. 8 generalised), beside the thesis's three-wheeler with P_f = the same share; in springs mode the
   built-in spring_castor chair (the thesis's recommendation: the modified castor f1 on the centre line on
   a spring beside two ordinary castors) with f1's preload dz swept (`DZ_RANGE`), its load following
   from the chair's equilibrium on its springs at the root;
3. ``tyre``: the tyre crown radius r_c of the modified castor from 0 to 15 mm: the zero-moment cant and
   the castor's F_t at the default design, and F_t over the curvature for r_c = 0 and RC_HEADLINE.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..chair import builtin
from ..parameters import Parameters, surface_names
from ..steady.thesis import SteadyStateError
from .. import steady

CHAIR = "four_wheel"
MODIFIED = "f1"                         # the modified castor of the built-in (right, b = +0.2 m)
MOMENT_TOL = 1e-9                       # N m: a zero-moment cant is verified to this
TURNS = (0.5, -0.5)                     # 1/m: r_turn = 2 m, right (towards the caregiver at b_P > 0), left
SHARE_RANGE = (0.05, 0.30)              # the modified castor's share of m_wc g
RC_RANGE = (0.0, 0.015)                 # m, tyre crown radius
RC_HEADLINE = 0.012                     # m: a 24 mm wide tyre
BRACKETS = (0.5, 1.0)                   # rad: the root is looked for in [-b, b], the wider one if need be
CURVATURES = (-1.0, 1.0)                # 1/m: F_t over the curvature (tyre width)
SPRING_CHAIR = "spring_castor"          # springs mode: the built-in with f1 on a spring (preload dz)
DZ_RANGE = (0.010, 0.030)               # m: f1's preload (at 5 mm carpet has no zero-moment cant in +-1 rad)
#: the castor parameters the thesis's three-wheeler takes from the modified castor (its a_f1 too; b_f1 = 0)
CASTOR_GEOMETRY = ("phi_y", "sigma", "L_ex", "L_ey", "L_df", "r_w", "r_c")


def shares_grid(coarse: bool) -> np.ndarray:
    return np.linspace(*SHARE_RANGE, 6 if coarse else 26)


def r_c_grid(coarse: bool) -> np.ndarray:
    return np.array([0.0, 0.006, RC_HEADLINE, 0.015]) if coarse else np.linspace(*RC_RANGE, 16)


def phi_grid(coarse: bool) -> np.ndarray:
    return np.linspace(-0.15, 0.25, 9 if coarse else 81)


def curvature_grid(coarse: bool) -> np.ndarray:
    return np.linspace(*CURVATURES, 11 if coarse else 81)


# --- the chairs -----------------------------------------------------------------------------------------


def phi_name(chair, castor: str = MODIFIED) -> str:
    """The p entry of the castor's cant: ``NAME.phi_x`` on a Chair, ``phi_x`` on thesis Parameters."""
    return "phi_x" if isinstance(chair, Parameters) else f"{castor}.phi_x"


def with_castor_share(chair, castor: str, share: float):
    """The chair with castor ``castor`` carrying ``share`` of m_wc g and every other castor and fixed wheel
    the rest in the ratios they had (shares mode; the centre of mass follows, Eq. 8 generalised)."""
    own = chair.component(castor).support.fraction
    others = [c for c in chair.components if c.name != castor]
    scale = (1.0 - share) / (1.0 - own)
    return chair.with_(**{f"{castor}.share": share},
                       **{f"{c.name}.share": c.support.fraction * scale for c in others})


def share_columns(chair, castor: str, shares) -> dict:
    """``NAME.share`` -> per-point values of every castor and wheel for the shares of ``castor`` (the
    split of `with_castor_share`), to vary in one sweep."""
    split = [with_castor_share(chair, castor, float(v)) for v in shares]
    return {f"{c.name}.share": np.array([x.component(c.name).support.fraction for x in split])
            for c in chair.components}


def thesis_counterpart(chair, castor: str = MODIFIED, P_f: float | None = None) -> Parameters:
    """The thesis's three-wheeler (Table II) with the castor of ``chair``: its rake, bank, trail, stem,
    wheel and tyre (CASTOR_GEOMETRY), at its a_f (b_f1 = 0, on the centre line), the chair's mass, push
    point and speed, and castor share ``P_f`` (default Table II's 1/3). Its cant is what the study solves."""
    c, body = chair.component(castor), chair.body
    values = {n: getattr(c, n) for n in CASTOR_GEOMETRY} | dict(a_f1=c.a_f, b_f1=0.0, phi_x=c.phi_x)
    values |= dict(m_wc=body.m_wc, a_P=body.a_P, b_P=body.b_P, v_wc=chair.use.v_wc)
    if P_f is not None:
        values["P_f"] = P_f
    return Parameters.table_ii(**values)


def dz_grid(coarse: bool) -> np.ndarray:
    return np.linspace(*DZ_RANGE, 4 if coarse else 11)


# --- the root solve ---------------------------------------------------------------------------------------


def _broadcast(n, kappa, vary):
    return np.broadcast_to(np.asarray(kappa, float), (n,)).copy(), \
        {k: np.broadcast_to(np.asarray(v, float), (n,)).copy() for k, v in (vary or {}).items()}


def zero_moment_cants(chair, kappa=0.0, vary=None, castor: str = MODIFIED, tol: float = MOMENT_TOL) -> dict:
    """The cant phi_x of ``castor`` at which the free moment M_P (at the b_P of each point: the chair's,
    or given in ``vary``; b_P = 0 gives M'_P) vanishes, at every point of ``kappa`` / ``vary`` (arrays,
    broadcast; ``vary`` as in steady.sweep). Illinois false position on all points at once, each
    evaluation an exact steady state (steady.sweep, every castor trailing); the root is bracketed in
    [-b, b] for b in BRACKETS. Verified: the steady states at the roots are re-solved and
    |M_P| <= ``tol`` at every point, else SteadyStateError naming the point and its |M_P|.
    Returns the sweep's columns at the roots, plus ``phi_x`` (rad) and ``iterations``."""
    name = phi_name(chair, castor)
    n = max([np.size(kappa)] + [np.size(v) for v in (vary or {}).values()])
    kappa, vary = _broadcast(n, kappa, vary)

    def M_P(phi, idx):
        v = {k: a[idx] for k, a in vary.items()} | {name: phi}
        return steady.sweep(chair, kappa=kappa[idx], vary=v, branch="trailing")

    everywhere = np.arange(n)
    lo, hi = np.full(n, -BRACKETS[0]), np.full(n, BRACKETS[0])
    f_lo, f_hi = M_P(lo, everywhere)["M_P"], M_P(hi, everywhere)["M_P"]
    for b in BRACKETS[1:]:
        wide = np.flatnonzero(np.sign(f_lo) == np.sign(f_hi))
        if wide.size:
            lo[wide], hi[wide] = -b, b
            f_lo[wide], f_hi[wide] = M_P(lo[wide], wide)["M_P"], M_P(hi[wide], wide)["M_P"]
    none = np.flatnonzero(np.sign(f_lo) == np.sign(f_hi))
    if none.size:
        i = none[0]
        raise SteadyStateError(f"zero-moment cant of {getattr(chair, 'name', 'thesis')}: M_P has no sign change "
                               f"for {name} in [{lo[i]:g}, {hi[i]:g}] rad at point {i} (kappa = {kappa[i]:g} "
                               f"1/m{_point_text(vary, i)}): M_P = {f_lo[i]:.4g}, {f_hi[i]:.4g} N m")
    x = np.where(f_lo == 0, lo, hi)
    active = np.flatnonzero((f_lo != 0) & (f_hi != 0))
    side, x_old, iterations = np.zeros(n, int), np.full(n, np.inf), np.zeros(n, int)
    for _ in range(200):
        if not active.size:
            break
        a = active
        x[a] = (lo[a] * f_hi[a] - hi[a] * f_lo[a]) / (f_hi[a] - f_lo[a])
        fx = M_P(x[a], a)["M_P"]
        iterations[a] += 1
        upper = np.sign(fx) == np.sign(f_hi[a])
        for sel, move, keep, s in ((upper, (hi, f_hi), f_lo, -1), (~upper, (lo, f_lo), f_hi, +1)):
            j = a[sel]
            move[0][j], move[1][j] = x[j], fx[sel]
            keep[j[side[j] == s]] /= 2                     # Illinois: halve the stale end's value
            side[j] = s
        done = (np.abs(fx) < 0.01 * tol) | (np.abs(x[a] - x_old[a]) < 1e-15)
        x_old[a] = x[a]
        active = a[~done]
    out = M_P(x, everywhere)
    bad = np.flatnonzero(~(np.abs(out["M_P"]) <= tol))
    if bad.size:
        i = bad[np.argmax(np.abs(out["M_P"][bad]))]
        raise SteadyStateError(f"zero-moment cant of {getattr(chair, 'name', 'thesis')} not verified at "
                               f"{bad.size} of {n} points: at point {i} (kappa = {kappa[i]:g} 1/m"
                               f"{_point_text(vary, i)}) {name} = {x[i]:.6g} rad leaves |M_P| = "
                               f"{abs(out['M_P'][i]):.3e} N m > {tol:.0e} N m")
    return dict(out) | {"phi_x": x.copy(), "iterations": iterations}


def _point_text(vary, i) -> str:
    return "".join(f", {k} = {v[i]:g}" for k, v in vary.items())


# --- the study -------------------------------------------------------------------------------------------


@dataclass
class FourWheelResult:
    """The numbers of `compute`: every entry a dict of arrays (floors as keys where they differ)."""
    chair: object
    coarse: bool
    cants: dict = field(default_factory=dict)        # (chair key, surface) -> roots at path_points (b_P_push)
    curves: dict = field(default_factory=dict)       # (chair key, surface) -> M_P, M'_P over phi_x
    shares: dict = field(default_factory=dict)       # (chair key, surface) -> roots over the shares
    tyre: dict = field(default_factory=dict)         # surface -> roots and F_t over r_c
    tyre_curvature: dict = field(default_factory=dict)   # surface -> F_t over kappa, r_c = 0 and RC_HEADLINE
    springs: dict = field(default_factory=dict)      # surface -> roots over f1.dz of SPRING_CHAIR


#: the chairs compared: key -> what it is (the report's and CSV's words)
CHAIRS = {"four_wheel": "four-wheeled chair (built-in four_wheel), modified castor f1",
          "thesis": "thesis three-wheeler (Table II, P_f = 1/3) with the same castor",
          "thesis_same_load": "thesis three-wheeler with the same castor at the same castor load "
                              "(P_f = the modified castor's share)"}


def path_points(chair) -> tuple[np.ndarray, np.ndarray]:
    """(kappa, b_P) of the cants' points: straight line and TURNS, each at the chair's b_P (M_P) and at
    b_P = 0 (M'_P)."""
    kappas = np.array((0.0,) + TURNS)
    b_P = chair.body.b_P
    return np.repeat(kappas, 2), np.tile([b_P, 0.0], kappas.size)


def compared_chairs(chair, castor: str = MODIFIED) -> dict:
    """key of CHAIRS -> the chair (or thesis Parameters)."""
    share = chair.component(castor).support.fraction
    return {"four_wheel": chair, "thesis": thesis_counterpart(chair, castor),
            "thesis_same_load": thesis_counterpart(chair, castor, P_f=share)}


def check_chair(chair):
    """The chair of the study: a Chair in load mode "shares" with a castor MODIFIED (the modified one, as
    in every built-in); else ChairError naming the chair and what is allowed."""
    from ..chair import Chair, ChairError
    if not isinstance(chair, Chair):
        raise TypeError(f"study four_wheel: expected a Chair, got {type(chair).__name__}")
    if chair.load_mode != "shares":
        raise ChairError(f"study four_wheel: chair {chair.name} is in load mode {chair.load_mode!r}; allowed: "
                         f"'shares' (the study's springs part is the built-in {SPRING_CHAIR}'s preload sweep)")
    names = [c.name for c in chair.castors]
    if MODIFIED not in names:
        raise ChairError(f"study four_wheel: chair {chair.name} has no castor {MODIFIED!r} (castors: "
                         f"{', '.join(names)}); allowed: a chair whose modified castor is named {MODIFIED}")
    return chair


def describe(chair) -> str:
    """The chair in words: its castors (mount, cant, rake, bank, share), fixed wheels and shares."""
    def castor(c):
        return (f"{c.name} at ({c.a_f:g}, {c.b_f:+g}) m (φx = {c.phi_x:g}, φy = {c.phi_y:g}, σ = {c.sigma:g} rad, "
                f"share {c.support.fraction:.4g})")
    wheels = ", ".join(f"{w.name} at ({w.a:g}, {w.b:+g}) m (share {w.support.fraction:.4g})" for w in chair.wheels)
    return (f"chair `{chair.name}`: castor{'s' if len(chair.castors) > 1 else ''} "
            f"{', '.join(castor(c) for c in chair.castors)}; fixed wheels {wheels}; the modified castor is "
            f"{MODIFIED}")


def compute(chair=None, coarse: bool = False, work=None, timings=None) -> FourWheelResult:
    """Every number of the study (module docstring) on ``chair`` (default the built-in four_wheel; any
    chair in shares mode whose castor MODIFIED is the modified one, `check_chair`)."""
    from .protocol import _timed
    chair = check_chair(builtin(CHAIR) if chair is None else chair)
    timings = {} if timings is None else timings
    res = FourWheelResult(chair, coarse)
    step = (lambda units, note: work.step(units, note)) if work else (lambda units, note: None)
    chairs = compared_chairs(chair)
    with _timed(timings, "zero-moment cants (root solves)"):
        kappa, b_P = path_points(chair)
        for key, ch in chairs.items():
            for s in surface_names():
                res.cants[(key, s)] = zero_moment_cants(ch.on(s), kappa, {"b_P": b_P}) | {"b_P_push": b_P}
                phi = phi_grid(coarse)
                k = np.repeat(np.array((0.0,) + TURNS), phi.size)
                curve = steady.sweep(ch.on(s), kappa=k, vary={phi_name(ch): np.tile(phi, 1 + len(TURNS))},
                                           branch="trailing")
                res.curves[(key, s)] = {"phi_x": np.tile(phi, 1 + len(TURNS)), "kappa": k} | dict(curve)
    step(1, "zero-moment cants")
    with _timed(timings, "load sharing (root solves)"):
        shares = shares_grid(coarse)
        split = share_columns(chair, MODIFIED, shares)
        for s in surface_names():
            res.shares[("four_wheel", s)] = zero_moment_cants(chair.on(s), vary=split) | {"share": shares}
            P = thesis_counterpart(chair).on(s)
            res.shares[("thesis_same_load", s)] = zero_moment_cants(P, vary={"P_f": shares}) | {"share": shares}
        spring = builtin(SPRING_CHAIR)
        weight = spring.body.m_wc * spring.environment.g
        for s in surface_names():
            dz = dz_grid(coarse)
            r = zero_moment_cants(spring.on(s), vary={f"{MODIFIED}.dz": dz})
            res.springs[s] = dict(r) | {"dz": dz, "share": r[f"{MODIFIED}.F_n"] / weight}
    step(1, "load sharing")
    with _timed(timings, "tyre width (root solves, sweeps)"):
        r_c, kap = r_c_grid(coarse), curvature_grid(coarse)
        name = f"{MODIFIED}.r_c"
        for s in surface_names():
            ch = chair.on(s)
            roots = zero_moment_cants(ch, vary={name: r_c})
            default = steady.sweep(ch, kappa=0.0, vary={name: r_c}, branch="trailing")
            res.tyre[s] = {"r_c": r_c, "phi_x": roots["phi_x"], "M_P": roots["M_P"],
                           "F_t_root": roots[f"{MODIFIED}.F_t"], "F_t": default[f"{MODIFIED}.F_t"],
                           "F_P": default["F_P"], "M_P_default": default["M_P"]}
            both = steady.sweep(ch, kappa=np.tile(kap, 2), vary={name: np.repeat([0.0, RC_HEADLINE], kap.size)},
                                      branch="trailing")
            res.tyre_curvature[s] = {"kappa": kap, "F_t_0": both[f"{MODIFIED}.F_t"][:kap.size],
                                     "F_t_wide": both[f"{MODIFIED}.F_t"][kap.size:]}
    step(1, "tyre width")
    return res


# --- headline numbers ------------------------------------------------------------------------------------


def _root_entry(r: dict, i: int) -> dict:
    return {"phi_x": float(r["phi_x"][i]), "residual_M_P": float(r["M_P"][i]), "F_t": float(r[f"{MODIFIED}.F_t"][i]),
            "F_P": float(r["F_P"][i]), "stable": bool(r["stable"][i])}


def headline(res: FourWheelResult) -> dict:
    """The study's headline numbers (all from ``res``)."""
    chair = res.chair
    kappa, b_P = path_points(chair)
    h = {"coarse": res.coarse, "chair": chair.name, "b_P": chair.body.b_P, "turn_r": 1 / TURNS[0],
         "modified_share": chair.component(MODIFIED).support.fraction, "cants": {}}
    for (key, s), r in res.cants.items():
        entry = h["cants"].setdefault(key, {}).setdefault(s, {})
        for i, (k, b) in enumerate(zip(kappa, b_P)):
            path = "straight" if k == 0 else f"turn_{'right' if k > 0 else 'left'}"
            entry.setdefault(path, {})["M_P" if b != 0 else "M_prime_P"] = _root_entry(r, i) | {"kappa": float(k)}
    every = [*res.cants.values(), *res.shares.values(), *res.tyre.values(), *res.springs.values()]
    h["max_residual_M_P"] = max(float(np.max(np.abs(r["M_P"]))) for r in every)
    h["shares"] = {}
    for (key, s), r in res.shares.items():
        h["shares"].setdefault(key, {})[s] = {"share": [float(v) for v in r["share"]],
                                              "phi_x": [float(v) for v in r["phi_x"]],
                                              "phi_x_times_share": [float(v) for v in r["phi_x"] * r["share"]]}
    h["springs"] = {"chair": SPRING_CHAIR} | {
        s: {k: [float(v) for v in r[k]] for k in ("dz", "phi_x", "share")}
        | {"F_t": [float(v) for v in r[f"{MODIFIED}.F_t"]], "max_residual_M_P": float(np.max(np.abs(r["M_P"])))}
        for s, r in res.springs.items()}
    h["tyre"] = {}
    for s, t in res.tyre.items():
        i0 = int(np.flatnonzero(t["r_c"] == 0.0)[0])
        iw = int(np.flatnonzero(t["r_c"] == RC_HEADLINE)[0])
        F0, Fw = float(t["F_t"][i0]), float(t["F_t"][iw])
        c = res.tyre_curvature[s]
        rel = (c["F_t_wide"] - c["F_t_0"]) / np.abs(c["F_t_0"])
        j = int(np.argmax(np.abs(rel)))
        h["tyre"][s] = {"r_c": RC_HEADLINE, "F_t_flat": F0, "F_t_wide": Fw, "dF_t": Fw - F0,
                        "dF_t_pct": 100 * (Fw - F0) / abs(F0),
                        "phi_x_flat": float(t["phi_x"][i0]), "phi_x_wide": float(t["phi_x"][iw]),
                        "dF_t_pct_max_curvature": float(100 * rel[j]), "at_kappa": float(c["kappa"][j])}
    return h


def straight_cant(h: dict, key: str, surface: str, moment: str = "M_P") -> float:
    return h["cants"][key][surface]["straight"][moment]["phi_x"]


__all__ = ["CHAIR", "CHAIRS", "FourWheelResult", "MODIFIED", "MOMENT_TOL", "RC_HEADLINE", "TURNS", "compute",
           "headline", "thesis_counterpart", "with_castor_share", "zero_moment_cants"]
