"""Manufacturing tolerances of a design: exact sensitivities of the free moment M_P and a Monte-Carlo check.

Sensitivities are exact (no finite differences): at a verified steady state w of every scenario the steady
residual R(w, p) = 0 (design/steady.py: the steady solver's equations) defines w(p), and the implicit function
theorem gives ``dw/dp = -(dR/dw)^-1 dR/dp``; M_P = M'_P(w, p) + b_P F_P(w, p) (Eq. 20) then has
``dM_P/dp = dM_P/dp|_w + dM_P/dw dw/dp``, all partial derivatives by CasADi's automatic differentiation.
The parameters are every modified castor's built geometry and the push position b_P (named as the chair's
user writes them: ``phi_x`` on a one-castor chair, ``f1.phi_x`` else).

`tolerance_table` scales them to what a workshop holds: ±0.5° on an angle and ±1 mm on a length
(`TOLERANCES`), "±0.5° of cant changes M_P by ±x N m". `monte_carlo` checks that the linear estimate holds:
``n`` seeded samples of manufacturing error (uniform within the tolerances, or normal with the tolerance
as 2 sigma) of the built geometry (`MANUFACTURED`: not b_P, which is where the caregiver holds the bar),
solved by one compiled sweep per scenario (`steady.sweep`, ``vary=``), against the linear prediction
of the spread of M_P (its standard deviation, and the 95 % range of the linear map on the same samples).
"""
from __future__ import annotations

import math

import numpy as np

from .chairs import as_chair, display
from .summary import GEOMETRY, DesignSummary

DEG = math.pi / 180
#: Tolerance per kind of geometric parameter in SI units (rad, m), and how the report writes it.
TOLERANCES = {"phi_x": 0.5 * DEG, "phi_y": 0.5 * DEG, "sigma": 0.5 * DEG,
              "L_ex": 1e-3, "L_ey": 1e-3, "L_df": 1e-3, "b_P": 1e-3}
TOLERANCE_TEXT = {name: ("±0.5°" if GEOMETRY[name] == "rad" else "±1 mm") for name in TOLERANCES}
#: Plain words for the parameters (thesis symbols in brackets in the report).
WORDS = {"phi_x": "cant", "phi_y": "rake", "sigma": "bank", "L_ex": "trail", "L_ey": "lateral trail",
         "L_df": "stem length", "b_P": "push position"}
#: The kinds of parameter a workshop builds (the Monte-Carlo samples vary these; b_P is the caregiver's hand).
MANUFACTURED = ("phi_x", "phi_y", "sigma", "L_ex", "L_ey", "L_df")
DISTRIBUTIONS = ("uniform", "normal")
#: The change of M_P (N m) a parameter's error may cause at most: the report gives the tolerance it needs.
TARGET_DM_P = 0.5
#: The linear estimate holds when the Monte-Carlo spread agrees with it within this relative error.
AGREEMENT = 0.10


def kind(entry: str) -> str:
    return entry.rpartition(".")[2]


def parameters(chair, castors, manufactured_only: bool = False) -> list:
    """The (p entry, name) of every parameter of the analysis: each castor's built geometry, then b_P."""
    out = [(f"{c}.{g}", display(chair, f"{c}.{g}")) for c in castors for g in MANUFACTURED]
    return out if manufactured_only else out + [("b_P", "b_P")]


def scenario_label(sc: dict) -> str:
    """``hard, 1/r = +0 1/m, P_f = 0.333`` (for tables and legends)."""
    return f"{sc['surface']}, 1/r = {sc['curvature']:+g} 1/m, P_f = {sc['P_f']:.3g}"


def gradient(design, kappa: float, entries=None, swivel: str = "multibody", castors=None) -> dict:
    """dM_P/dp (N m per SI unit of p) of the steady state (stable branch) of a design (a chair or thesis
    Parameters) at curvature kappa for the named p entries (default: `parameters`), by the implicit function
    theorem on the steady residual (exact); keyed by the names the chair's user writes."""
    from . import steady
    from .chairs import modified_castors
    chair = as_chair(design)
    pairs = parameters(chair, modified_castors(chair) if castors is None else castors) if entries is None else \
        [(chair.entry(e) if e != "b_P" else e, e) for e in entries]
    state = steady.solve(chair, kappa, swivel=swivel)
    layout = chair.p_layout()
    p = chair.to_vector()
    p[layout.index("kappa")] = kappa
    w = steady.root(chair, state, swivel, p)
    R_w, R_p, M_w, M_p = (np.asarray(x) for x in steady.derivatives(chair.structure, swivel)(w, p))
    total = (M_p + M_w @ (-np.linalg.solve(R_w, R_p))).ravel()
    return {name: float(total[layout.index(entry)]) for entry, name in pairs}


def sensitivities(summary: DesignSummary, names=None) -> list[dict]:
    """Per scenario of the summary: its label, M_P (N m) and ``dM_P`` = {parameter: dM_P/dp in N m per
    SI unit (rad or m)} at the design (the parameters of `parameters`, or ``names``)."""
    out = []
    for sc in summary.scenarios:
        chair = summary.scenario_chair(sc)
        g = gradient(chair, sc["curvature"], names, summary.swivel, summary.modified)
        out.append({"scenario": scenario_label(sc), "surface": sc["surface"], "curvature": sc["curvature"],
                    "P_f": sc["P_f"], "v_wc": sc["v_wc"], "M_P": sc["M_P"], "dM_P": g})
    return out


def tolerance_table(summary: DesignSummary, sens: list | None = None) -> list[dict]:
    """One row per geometric parameter: its tolerance (SI and as text), the change of M_P it causes at
    every scenario (``dM_P``, N m: |dM_P/dp| x tolerance, in the order of summary.scenarios), the worst
    scenario, a sentence "±0.5° of cant (phi_x) changes M_P by up to ±x N m (at ...)" and ``needed``: the
    tolerance (SI) that keeps this parameter's change of M_P within ±TARGET_DM_P at every scenario (alone,
    linear), with ``needed_text`` in ° or mm (None where M_P does not depend on the parameter)."""
    sens = sensitivities(summary) if sens is None else sens
    tols = of(summary)
    rows = []
    for name in sens[0]["dM_P"]:
        k_ = kind(name)
        tol = tols[k_]
        castor = name.rpartition(".")[0]
        words = WORDS[k_] + (f" of castor {castor}" if castor else "")
        change = [abs(s["dM_P"][name]) * tol for s in sens]
        k = int(np.argmax(change))
        slope = max(abs(s["dM_P"][name]) for s in sens)
        needed = TARGET_DM_P / slope if slope > 0 else None
        scale, unit = (1 / DEG, "°") if GEOMETRY[k_] == "rad" else (1e3, " mm")
        rows.append({"needed": needed, "needed_text": None if needed is None else f"±{needed * scale:.3g}{unit}",
                     "name": name, "words": words, "unit": GEOMETRY[k_], "tolerance": tol,
                     "tolerance_text": text(k_, tols), "dM_P": change, "worst": change[k],
                     "worst_scenario": sens[k]["scenario"],
                     "sentence": f"{text(k_, tols)} of {words} ({name}) changes M_P by up to "
                                 f"±{change[k]:.3g} N m (at {sens[k]['scenario']})"})
    return rows


def of(summary) -> dict:
    """The summary's tolerances (SI) per kind, TOLERANCES where it gives none."""
    return TOLERANCES if getattr(summary, "tolerances", None) is None else summary.tolerances


def text(name: str, tol: dict) -> str:
    """'±0.5°' or '±1 mm' of a kind of parameter."""
    return f"±{tol[name] / DEG:.3g}°" if GEOMETRY[name] == "rad" else f"±{1000 * tol[name]:.3g} mm"


def _samples(n: int, seed: int, distribution: str, entries, tolerances=None) -> np.ndarray:
    """n x len(entries) errors in SI units."""
    rng = np.random.default_rng(seed)
    tol = np.array([(TOLERANCES if tolerances is None else tolerances)[kind(e)] for e in entries])
    if distribution == "uniform":
        return rng.uniform(-1.0, 1.0, (n, tol.size)) * tol
    return rng.normal(0.0, 0.5, (n, tol.size)) * tol              # the tolerance is 2 sigma


def monte_carlo(summary: DesignSummary, n: int = 10_000, seed: int = 20240909, distribution: str = "uniform",
                sens: list | None = None) -> dict:
    """``n`` seeded samples of manufacturing error of every modified castor's MANUFACTURED (uniform within
    TOLERANCES, or normal with the tolerance as 2 sigma), every scenario solved by one compiled sweep; per
    scenario the spread of M_P (N m) against the linear estimate. ``std_linear`` is the analytic standard
    deviation of the linear estimate, ``range95_*`` the width of the central 95 % of the samples (Monte Carlo)
    and of the linear map on the same samples; ``rel_error`` the larger relative difference of the two; ``holds``
    whether every scenario agrees within AGREEMENT."""
    if distribution not in DISTRIBUTIONS:
        raise ValueError(f"distribution = {distribution!r}; allowed: {', '.join(DISTRIBUTIONS)}")
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 100:
        raise ValueError(f"n = {n!r}; allowed: a whole number >= 100 (samples of manufacturing error)")
    from . import steady
    sens = sensitivities(summary) if sens is None else sens
    pairs = parameters(summary.chair, summary.modified, manufactured_only=True)
    tols = of(summary)
    E = _samples(int(n), seed, distribution, [e for e, _ in pairs], tols)
    var = (1 / 3) if distribution == "uniform" else 0.25
    rows = []
    for sc, s in zip(summary.scenarios, sens):
        chair = summary.scenario_chair(sc)
        values = chair.values()
        vary = {e: values[e] + E[:, j] for j, (e, _) in enumerate(pairs)}
        M = steady.sweep(chair, kappa=sc["curvature"], vary=vary, swivel=summary.swivel)["M_P"] - sc["M_P"]
        g = np.array([s["dM_P"][name] for _, name in pairs])
        tol = np.array([tols[kind(e)] for e, _ in pairs])
        linear = E @ g
        std_lin = float(math.sqrt(np.sum((g * tol) ** 2) * var))
        std_mc = float(np.std(M))
        r_mc = float(np.diff(np.quantile(M, [0.025, 0.975]))[0])
        r_lin = float(np.diff(np.quantile(linear, [0.025, 0.975]))[0])
        rel = max(abs(std_mc - std_lin) / std_lin, abs(r_mc - r_lin) / r_lin) if std_lin > 0 else math.inf
        rows.append({"scenario": s["scenario"], "std_linear": std_lin, "std_mc": std_mc, "range95_linear": r_lin,
                     "range95_mc": r_mc, "mean_shift": float(np.mean(M)), "worst_case_linear":
                     float(np.sum(np.abs(g) * tol)), "max_abs_mc": float(np.max(np.abs(M))), "rel_error": rel})
    return {"n": int(n), "seed": seed, "distribution": distribution, "parameters": tuple(nm for _, nm in pairs),
            "tolerances": {nm: tols[kind(e)] for e, nm in pairs}, "scenarios": rows,
            "max_rel_error": max(r["rel_error"] for r in rows),
            "holds": all(r["rel_error"] <= AGREEMENT for r in rows)}
