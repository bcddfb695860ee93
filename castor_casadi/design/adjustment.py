"""What the workshop can hold: the tolerance verdict of a design and the adjustment a fitter makes after
assembly to null the straight-line free moment (docs/design_report.md, "Tolerance verdict").

The problem the design solves is the upright castor's straight-line free moment when the chair is pushed
from the side: the reference chair (every modified castor upright) pushed at the chosen b_P needs
M_up = M'_P + b_P F_P on each floor, a moment a caregiver must hold all the way. The design makes it zero
at its nominal geometry; a chair built to the workshop's tolerances (default +-0.5 deg on an angle, +-1 mm
on a length: ``--tolerances``) misses it. `verdict` draws ``n`` seeded samples of manufacturing error of
every modified castor's built geometry (uniform within the tolerances, the report's Monte Carlo), solves
each sample's straight line exactly on every floor (one compiled sweep per floor), and sets the central
95 % range of its free moment against |M_up|.

The adjustment: one or two parameters the fitter sets after assembly, chosen per chair from the measured
moment. Each candidate (the push position b_P alone, i.e. where the caregiver's handle sits on the bar;
one angle of a castor made adjustable, e.g. by an eccentric bush in the head tube; b_P and one angle) is
set per sample by least squares over the floors from the exact sensitivities at the design (one candidate
with two parameters nulls both floors to first order). Its 95 % and largest settings are the adjustment
range a fitter must have; the residual after adjustment is solved exactly (M_P is linear in b_P; an
adjusted angle is re-solved with the sample). The recommended adjustment is the simplest candidate whose
95 % residual is within +-TARGET (else the best), in the order b_P, one angle, b_P and one angle.
"""
from __future__ import annotations

import math

import numpy as np

from .chairs import as_chair, display
from .tolerance import DEG, MANUFACTURED, TOLERANCES, kind

#: the free moment (N m) a caregiver does not need to correct: the residual an adjustment must reach
TARGET = 0.5
#: the angles a fitter can make adjustable
ADJUSTABLE = ("phi_x", "phi_y", "sigma")
WORDS = {"b_P": "push position", "phi_x": "cant", "phi_y": "rake", "sigma": "bank"}


def tolerances(angle: float = 0.5 * DEG, length: float = 1e-3) -> dict:
    """The tolerance of each kind of parameter (SI): ``angle`` (rad) and ``length`` (m)."""
    for name, v in (("angle", angle), ("length", length)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ValueError(f"tolerance of {name} = {v!r}; allowed: a positive finite number (SI)")
    return {k: (angle if k in ("phi_x", "phi_y", "sigma") else length) for k in TOLERANCES}


def _samples(n, seed, tol, entries):
    rng = np.random.default_rng(seed)
    t = np.array([tol[kind(e)] for e in entries])
    return rng.uniform(-1.0, 1.0, (n, t.size)) * t


def _sweep(chair, surface, vary, swivel):
    from . import steady
    out = steady.sweep(chair.on(surface), kappa=0.0, vary=vary, swivel=swivel, branch="trailing")
    return np.asarray(out["M_prime_P"], float), np.asarray(out["F_P"], float)


def verdict(design, reference, modified, surfaces=("hard", "carpet"), tol=None, n: int = 10_000,
            seed: int = 20240909, swivel: str = "multibody") -> dict:
    """The tolerance verdict (module docstring) of ``design`` (its b_P the chosen push position) against the
    upright ``reference`` chair: JSON-ready, keys ``range_95``, ``spread_95`` (floor -> the width of the
    central 95 % of M_P, and the larger of its ends' magnitudes, N m), ``upright_straight_moment`` (floor ->
    M_up, N m), ``exceeds`` (floor -> spread > |M_up|), ``adjustment`` (the recommended candidate) and
    ``candidates``."""
    from . import steady
    design, reference = as_chair(design), as_chair(reference)
    tol = dict(TOLERANCES if tol is None else tol)
    b = design.body.b_P
    vary, M, F, sens = samples(design, modified, surfaces, tol, n, seed, swivel)
    upright, rng95, spread = {}, {}, {}
    for sf in surfaces:
        upright[sf] = float(steady.solve(reference.with_(b_P=b).on(sf), 0.0, branch="trailing", swivel=swivel).M_P)
        q = np.quantile(M[sf], [0.025, 0.975])
        rng95[sf], spread[sf] = float(q[1] - q[0]), float(max(abs(q[0]), abs(q[1])))
    rows = [candidate(c, design, sens, M, F, surfaces) for c in _candidates(design, modified)]
    chosen = next((r for r in rows if r["residual_95_linear"] <= TARGET),
                  min(rows, key=lambda r: r["residual_95_linear"]))
    _exact(chosen, design, surfaces, vary, M, F, swivel)
    return {"tolerances": {"angle": tol["phi_x"], "length": tol["L_ex"]}, "n": int(n), "seed": seed,
            "range_95": rng95, "spread_95": spread, "upright_straight_moment": upright,
            "exceeds": {sf: spread[sf] > abs(upright[sf]) for sf in surfaces},
            "adjustment": {k: v for k, v in chosen.items() if not k.startswith("_")},
            "candidates": [{k: v for k, v in r.items() if not k.startswith("_")} for r in rows], "target": TARGET}


def samples(design, modified, surfaces, tol, n: int = 10_000, seed: int = 20240909, swivel: str = "multibody"):
    """(vary: the samples' geometry {p entry: values}, M: floor -> each sample's straight-line M_P at the
    chosen b_P, F: floor -> its F_P, sens: floor -> dM_P/dp at the design, exact)."""
    from .tolerance import gradient
    b = design.body.b_P
    entries = [f"{c}.{g}" for c in modified for g in MANUFACTURED]
    E = _samples(int(n), seed, tol, entries)
    values = design.values()
    vary = {e: values[e] + E[:, j] for j, e in enumerate(entries)}
    M, F, sens = {}, {}, {}
    for sf in surfaces:
        Mp, Fp = _sweep(design, sf, vary, swivel)
        M[sf], F[sf] = Mp + b * Fp, Fp
        sens[sf] = gradient(design.on(sf), 0.0, None, swivel, modified)
    return vary, M, F, sens


def _candidates(design, modified) -> list:
    angles = [f"{c}.{a}" for c in modified for a in ADJUSTABLE]
    return [("b_P",)] + [(a,) for a in angles] + [("b_P", a) for a in angles]


def _name(design, entry):
    return "b_P" if entry == "b_P" else display(design, entry)


def candidate(cand, design, sens, M, F, surfaces) -> dict:
    """The least-squares setting of ``cand`` per sample (linear: the sensitivities at the design; b_P's is
    each sample's own F_P, exact) and the residual (exact for b_P alone)."""
    n = next(iter(M.values())).size
    names = [_name(design, e) for e in cand]
    Mm = np.stack([M[sf] for sf in surfaces], axis=1)                          # n x floors
    S = np.stack([np.stack([F[sf] if e == "b_P" else np.full(n, sens[sf][_name(design, e)]) for e in cand], axis=1)
                  for sf in surfaces], axis=1)                                 # n x floors x params
    a = -np.einsum("npf,nf->np", np.linalg.pinv(S), Mm)                      # n x params (least squares)
    resid = Mm + np.einsum("nfp,np->nf", S, a)
    q = np.quantile(np.abs(resid), 0.95, axis=0)
    out = {"parameters": names, "words": [WORDS[kind(e)] for e in cand],
           "range_95": {nm: float(np.quantile(np.abs(a[:, j]), 0.95)) for j, nm in enumerate(names)},
           "range_max": {nm: float(np.max(np.abs(a[:, j]))) for j, nm in enumerate(names)},
           "units": {nm: ("m" if e == "b_P" else "rad") for nm, e in zip(names, cand)},
           "residual_95_linear": float(q.max()), "_a": a, "_cand": cand}
    if cand == ("b_P",):
        out |= {"residual_95": {sf: float(q[k]) for k, sf in enumerate(surfaces)},
                "residual_max": {sf: float(np.max(np.abs(resid[:, k]))) for k, sf in enumerate(surfaces)},
                "exact": True}
    return out


def _exact(row, design, surfaces, vary, M, F, swivel) -> None:
    """The residual of ``row``'s adjustment solved exactly: each sample with its adjusted angle re-solved."""
    cand, a = row["_cand"], row["_a"]
    if row.get("exact"):
        return
    values = design.values()
    b = design.body.b_P
    v = dict(vary)
    db = np.zeros(a.shape[0])
    for j, e in enumerate(cand):
        if e == "b_P":
            db = a[:, j]
        else:
            v[e] = v.get(e, values[e]) + a[:, j]
    res95, resmax = {}, {}
    for sf in surfaces:
        Mp, Fp = _sweep(design, sf, v, swivel)
        r = Mp + (b + db) * Fp
        res95[sf], resmax[sf] = float(np.quantile(np.abs(r), 0.95)), float(np.max(np.abs(r)))
    row |= {"residual_95": res95, "residual_max": resmax, "exact": True}


def adjustment_text(adj: dict) -> str:
    """'the push position b_P within +-4.2 mm (95 %; +-5.1 mm for every sample) and the cant ...'."""
    parts = []
    for nm, w in zip(adj["parameters"], adj["words"]):
        unit = adj["units"][nm]
        k, u = (1e3, "mm") if unit == "m" else (1 / DEG, "deg")
        parts.append(f"the {w} {nm} within ±{k * adj['range_95'][nm]:.1f} {u} (95 % of the chairs; "
                     f"±{k * adj['range_max'][nm]:.1f} {u} for all)")
    return " and ".join(parts)
