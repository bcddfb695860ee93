"""Figures of the design report (DESIGN.md), from a `DesignSummary`; docs/design_report.md explains each.

- ``castor_drawing``: every modified castor in front, side and top views (one row each), to scale, from the
  model's kinematics (`bindings.castor_kinematics` as a CasADi Function of (q, p), on the castor's view:
  design/chairs.py) at the chair's straight-line steady swivel angle:
  swivel axis through D with its cant and rake, stem D -> F, fork F -> A, the wheel (its circle projected),
  contact point C, the swivel axis's ground point, mechanical and lateral trail, angles annotated;
- ``moment_curves``: M_P over the curvature band on both floors, design beside the reference chair and the
  thesis design (the steady solver's sweeps);
- ``push_lines``: the zero-moment push position b_P(1/r_turn) (Eq. 22; gaps where F_P = 0) on both floors,
  with the load range's ends;
- ``pareto_front``: the trade-off front of summary.pareto with the chosen design marked;
- ``potential``: the potential energy of every modified castor over a swivel turn (`static`), the preferred
  orientation and the start-up barrier to the straight-line running orientation (load mode shares);
- ``optimum_figure``: the straight-line problems' figure, M_P and the zero-moment push position over the
  curvature for the optimum beside the thesis's recommended design.

Matplotlib's object API (no pyplot state), fixed layouts (no constrained layout), PNG by default, saved
whole with their provenance by `output.save_figure`.
"""
from __future__ import annotations

import functools
import math
from pathlib import Path

import casadi as ca
import numpy as np

from ..layout import Q
from ..bindings import castor_kinematics
from ..output import save_figure
from ..parameters import N_P, P_NAMES, SURFACES, Parameters
from ..parameters import surface as surface_of
from . import steady
from .chairs import as_chair, castor_parameters, modified_castors, with_load
from .summary import DesignSummary, band

#: file stem -> (builder name, caption) in the order of the report
FIGURES = {
    "castor_views": "The modified castors in front, side and top views (to scale, straight-line running "
                    "orientation)",
    "moment_curves": "Free moment M_P over the curvature band: design, reference chair, thesis design",
    "push_lines": "Zero-moment push position b_P(1/r_turn) (Eq. 22)",
    "pareto_front": "Trade-off front with the chosen design",
    "potential": "Potential energy over a swivel turn: preferred orientation and start-up barrier",
}
FORMATS = ("png", "svg", "pdf")
CURVE_POINTS = 81
STYLE = {"design": dict(color="#1b6ca8", lw=2.0), "reference": dict(color="0.35", lw=1.5, ls="--"),
         "thesis": dict(color="#d1495b", lw=1.5, ls="-.")}


def floor_style(name: str) -> dict:
    """How a floor's curve is marked beside the chair's colour and line style: the marker and fill of its
    record (parameters.SURFACE_TABLE), every 8th point."""
    s = surface_of(name)
    return dict(marker=s.marker, ms=s.marker_size, markevery=8, fillstyle=s.fillstyle)


def _figure(w, h):
    from matplotlib.figure import Figure
    return Figure(figsize=(w, h))


def _inches(fig, left, right, bottom, top, wspace=None):
    """subplots_adjust with margins in inches (a fixed layout)."""
    w, h = fig.get_size_inches()
    kw = dict(left=left / w, right=1 - right / w, bottom=bottom / h, top=1 - top / h)
    if wspace is not None:
        kw["wspace"] = wspace
    fig.subplots_adjust(**kw)


# --- the drawing -----------------------------------------------------------------------------------
@functools.lru_cache(maxsize=None)
def _geometry_function() -> ca.Function:
    """(q, p) -> points D, F, A, C, the swivel axis d3 and the fork triad R_NF (N components)."""
    q, qd, p = ca.SX.sym("q", len(Q)), ca.SX.sym("qd", len(Q)), ca.SX.sym("p", N_P)
    k = castor_kinematics(q, qd, {n: p[i] for i, n in enumerate(P_NAMES)})
    return ca.Function("castor_geometry", [q, p], [k.r_D, k.r_F, k.r_A, k.r_C, k.d3, k.R_NF, k.l, k.t],
                       ["q", "p"], ["r_D", "r_F", "r_A", "r_C", "d3", "R_NF", "l", "t"])


def castor_geometry(design, delta: float | None = None, swivel: str = "multibody", castor: str | None = None) -> dict:
    """Castor ``castor``'s points (m, in B with yaw 0; z down) of a design (a chair or thesis Parameters;
    default castor: the first modified one) at swivel angle ``delta`` (default: the chair's straight-line
    steady state's) with z_D on the contact manifold: D, F, A, C, the swivel axis's ground point G_axis,
    the wheel rim (3 x 181), the trails (m) along the rolling direction l ("mechanical", C behind G_axis
    positive) and along t ("lateral"), the swivel angle, the height of D above the floor and how far the
    wheel's top rises above D (positive: the wheel reaches above the castor's connection to the frame)."""
    chair = as_chair(design)
    castor = modified_castors(chair)[0] if castor is None else castor
    params = castor_parameters(chair, castor)
    if delta is None:
        state = steady.solve(chair, 0.0, swivel=swivel).castor(castor)
        delta, z_D = state.delta, state.z_D
    else:                                             # another swivel angle: the contact manifold's z_D
        from ..static import potential
        z_D = float(potential(params, [delta])["z_D"][0, 0])
    q = np.zeros(len(Q))
    q[Q.index("delta")], q[Q.index("z_D")] = delta, z_D
    r_D, r_F, r_A, r_C, d3, R_NF, l, t = (np.asarray(x) for x in _geometry_function()(q, params.to_vector()))
    r_D, r_F, r_A, r_C, d3, l, t = (v.ravel() for v in (r_D, r_F, r_A, r_C, d3, l, t))
    ground = r_D + (-r_D[2] / d3[2]) * d3                 # where the swivel axis meets the floor z = 0
    a = np.linspace(0, 2 * math.pi, 181)
    rim = r_A[:, None] + params.r_w * (np.outer(R_NF[:, 0], np.cos(a)) + np.outer(R_NF[:, 2], np.sin(a)))
    return {"D": r_D, "F": r_F, "A": r_A, "C": r_C, "G_axis": ground, "d3": d3, "l": l, "t": t, "rim": rim,
            "mechanical_trail": float(np.dot(ground - r_C, l)), "lateral_trail": float(np.dot(r_C - ground, t)),
            "lateral_mechanical_trail": float(np.dot(r_C - ground, t)),
            "delta": float(delta), "z_D": float(z_D), "height_D": float(-r_D[2]),
            "wheel_top_above_D": float(r_D[2] - rim[2].min()), "castor": castor, "params": params}


_VIEWS = {"front": (1, "b2 (right) [mm]"), "side": (0, "b1 (forward) [mm]")}


def castor_drawing(design, swivel: str = "multibody", castors=None):
    """Front (looking backwards along -b1: b2 to the right), side (b1 to the right) and top (b1 up, b2 to
    the right) views of every castor in ``castors`` (default: the modified ones), one row each, in mm,
    relative to D, to scale."""
    chair = as_chair(design)
    castors = modified_castors(chair) if castors is None else tuple(castors)
    fig = _figure(13.0, 5.0 * len(castors))
    rows = fig.subplots(len(castors), 3, squeeze=False)
    _inches(fig, 0.7, 0.2, 0.6, 0.95, wspace=0.3)
    if len(castors) > 1:
        fig.subplots_adjust(hspace=0.45)
    for axes, castor in zip(rows, castors):
        _castor_row(axes, castor_geometry(chair, swivel=swivel, castor=castor),
                    castor if len(chair.castors) > 1 else "")
    return fig


def _castor_row(axes, g, castor):
    """One castor's front, side and top views into a row of three axes (``castor``: its name in the title,
    or "" on a one-castor chair)."""
    params = g["params"]
    D = g["D"]
    P = {k: 1000 * (g[k] - D) for k in ("D", "F", "A", "C", "G_axis")}        # mm relative to D
    rim = 1000 * (g["rim"] - D[:, None])
    floor = -1000 * g["D"][2]                    # the floor's height below D in mm (z down: positive)
    angle = {"front": ("cant φx", params.phi_x), "side": ("rake φy", params.phi_y)}
    for ax, (view, (h, label)) in zip(axes[:2], _VIEWS.items()):
        H = lambda v: v[h]                           # noqa: E731, B023  horizontal coordinate (used in this loop pass)
        V = lambda v: -v[2]                          # noqa: E731  height above D (z down)
        span = np.concatenate([H(rim), [H(P["D"]), H(P["G_axis"])]])
        lo, hi = span.min() - 40, span.max() + 40
        ax.plot([lo, hi], [-floor, -floor], color="0.4", lw=1.0)
        ax.fill_between([lo, hi], -floor - 12, -floor, color="0.88", lw=0)
        _angle_arc(ax, (H(P["D"]), V(P["D"])), (H(P["G_axis"]), V(P["G_axis"])), angle[view][0].split()[1])
        ax.plot(H(rim), V(rim), color="k", lw=1.2)
        ax.plot([H(P["D"]), H(P["G_axis"])], [V(P["D"]), V(P["G_axis"])], color="#1b6ca8", lw=0.9, ls="-.")
        ax.plot([H(P["D"]), H(P["F"])], [V(P["D"]), V(P["F"])], color="#1b6ca8", lw=3.0, solid_capstyle="round")
        ax.plot([H(P["F"]), H(P["A"])], [V(P["F"]), V(P["A"])], color="0.25", lw=2.2, solid_capstyle="round")
        ax.plot([H(P["D"]), H(P["D"])], [V(P["D"]), -floor], color="0.6", lw=0.7, ls=":")
        for name, mk in (("D", "o"), ("F", "o"), ("A", "+"), ("C", "v"), ("G_axis", "x")):
            ax.plot(H(P[name]), V(P[name]), mk, color="#d1495b" if name == "C" else "k", ms=6)
            ax.annotate("axis on floor" if name == "G_axis" else name, (H(P[name]), V(P[name])),
                        textcoords="offset points", xytext=(6, 6 if name != "C" else -14), fontsize=9)
        word, value = angle[view]
        lines = [f"{word} = {value:+.4f} rad ({math.degrees(value):+.2f}°)"]
        if view == "front":
            lines.append(f"bank σ = {params.sigma:+.4f} rad ({math.degrees(params.sigma):+.2f}°)")
        ax.set_xlabel(label)
        ax.set_title(f"{view} view\n" + ", ".join(lines), fontsize=10)
    top = axes[2]
    X, Y = (lambda v: v[1]), (lambda v: v[0])                         # noqa: E731  b2 right, b1 up
    top.plot(X(rim), Y(rim), color="k", lw=1.2)
    top.plot([X(P["D"]), X(P["F"])], [Y(P["D"]), Y(P["F"])], color="#1b6ca8", lw=3.0, solid_capstyle="round")
    top.plot([X(P["F"]), X(P["A"])], [Y(P["F"]), Y(P["A"])], color="0.25", lw=2.2, solid_capstyle="round")
    for name, mk in (("D", "o"), ("C", "v"), ("G_axis", "x")):
        top.plot(X(P[name]), Y(P[name]), mk, color="#d1495b" if name == "C" else "k", ms=6)
    # trails: from the axis's floor point along l (mechanical) then along t (lateral) to C
    l = g["l"]
    corner = P["G_axis"] - 1000 * g["mechanical_trail"] * l
    for a, b, text, offset, ha in (
            (P["G_axis"], corner, f"mechanical\ntrail {1000 * g['mechanical_trail']:.1f} mm", (-6, 0), "right"),
            (corner, P["C"], f"lateral mechanical trail {1000 * g['lateral_trail']:+.1f} mm", (0, -16), "center")):
        top.annotate("", (X(b), Y(b)), (X(a), Y(a)), arrowprops=dict(arrowstyle="<->", color="#d1495b", lw=1.0))
        top.annotate(text, ((X(a) + X(b)) / 2, (Y(a) + Y(b)) / 2), textcoords="offset points", xytext=offset,
                     ha=ha, va="center", fontsize=9, color="#d1495b")
    for name in ("D", "C"):
        top.annotate(name, (X(P[name]), Y(P[name])), textcoords="offset points", xytext=(6, 6), fontsize=9)

    top.set_xlabel("b2 (right) [mm]")
    top.set_ylabel("b1 (forward) [mm]")
    top.set_title(f"top view\nswivel angle δ = {g['delta']:+.4f} rad ({math.degrees(g['delta']):+.2f}°, "
                  "straight line)", fontsize=10)
    axes[0].set_ylabel("height above D [mm]")
    for ax in axes:
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, alpha=0.25)
    axes[1].text(0.5, 1.16, f"{'Castor ' + castor + ' ' if castor else 'Castor '}to scale (r_w = "
                 f"{1000 * params.r_w:.0f} mm, L_df = {1000 * params.L_df:.1f} mm, L_ex = {1000 * params.L_ex:.1f} "
                 f"mm, L_ey = {1000 * params.L_ey:.1f} mm), relative to D", transform=axes[1].transAxes,
                 ha="center", va="bottom", fontsize=11)


def _angle_arc(ax, apex, end, symbol, radius=70.0):
    """An arc from the downward vertical to the line apex -> end (the axis's inclination in a view)."""
    from matplotlib.patches import Arc
    a = math.degrees(math.atan2(end[1] - apex[1], end[0] - apex[0]))
    lo, hi = sorted((-90.0, a))
    ax.add_patch(Arc(apex, 2 * radius, 2 * radius, theta1=lo, theta2=hi, color="#1b6ca8", lw=1.0))
    mid = math.radians((lo + hi) / 2)
    ax.annotate(symbol, (apex[0] + 1.15 * radius * math.cos(mid), apex[1] + 1.15 * radius * math.sin(mid)),
                ha="center", va="center", fontsize=10, color="#1b6ca8")


# --- curves over the curvature band --------------------------------------------------------------
def curves(summary: DesignSummary, n: int = CURVE_POINTS) -> dict:
    """(chair, surface) -> sweep result over the curvature band for the design, reference and thesis
    (branch "any": an unstable point is drawn and marked, never dropped)."""
    k = band(summary.curvature_band, n)
    chairs = {"design": summary.chair, "reference": summary.reference_chair, "thesis": summary.thesis_chair}
    return {(c, s): steady.sweep(p.on(s), kappa=k, branch="any", swivel=summary.swivel) for c, p in chairs.items()
            for s in SURFACES}


def moment_curves(summary: DesignSummary, data: dict | None = None):
    data = curves(summary) if data is None else data
    fig = _figure(11.0, 4.6)
    axes = fig.subplots(1, 2, sharey=True)
    _inches(fig, 0.8, 0.2, 0.8, 0.5, wspace=0.08)
    label = {"design": f"design (b_P = {summary.b_P:.3f} m)", "reference": "reference: upright, from behind",
             "thesis": f"thesis φx = 0.05, φy = 0.1, Table II castor (b_P = {summary.thesis_chair.body.b_P:.3f} m)"}
    for ax, surface in zip(axes, SURFACES):
        for chair in ("reference", "thesis", "design"):
            o = data[(chair, surface)]
            ax.plot(o["kappa"], o["M_P"], label=label[chair], **STYLE[chair])
            bad = ~o["stable"]
            if bad.any():
                ax.plot(o["kappa"][bad], o["M_P"][bad], "x", color="k", ms=5)
        ax.axhline(0, color="k", lw=0.7)
        effort = summary.turning_effort.get(surface, math.nan)
        ax.set_title(f"{surface_of(surface).label} (turning effort {effort:.2f}x the reference)")
        ax.set_xlabel("curvature 1/r_turn [1/m] (> 0: right turn)")
        ax.grid(True, alpha=0.3)
    axes[0].set_ylabel("free moment M_P [N m]")
    axes[0].legend(loc="best", fontsize=8)
    return fig


def push_lines(summary: DesignSummary, data: dict | None = None):
    from ..output import b_P_with_gaps
    data = curves(summary) if data is None else data
    k = band(summary.curvature_band, CURVE_POINTS)
    fig = _figure(8.0, 5.0)
    ax = fig.subplots()
    _inches(fig, 0.8, 0.2, 0.8, 0.5)
    for chair in ("thesis", "design"):
        for surface in SURFACES:
            o = data[(chair, surface)]
            x, y = b_P_with_gaps(o["kappa"], o["b_P"], o["F_P"])
            ax.plot(x, y, label=f"{chair}, {surface_of(surface).label}", **(STYLE[chair] | floor_style(surface)))
    from .free import wheel_b
    for P_f in summary.P_f_range:                       # how the zero-moment position moves with the load
        o = steady.sweep(with_load(summary.chair.on("hard"), P_f), kappa=k, branch="any", swivel=summary.swivel)
        x, y = b_P_with_gaps(o["kappa"], o["b_P"], o["F_P"])
        ax.plot(x, y, color=STYLE["design"]["color"], lw=0.8, ls=":", label=f"design, hard, P_f = {P_f:g}")
    ax.axhline(summary.b_P, color="k", lw=0.9, ls="--", label=f"chosen push position {summary.b_P:.3f} m")
    b_r1 = wheel_b(summary.chair)
    ax.axhline(b_r1, color="0.5", lw=0.8, label=f"rear wheel b_r1 = {b_r1:g} m")
    ax.axhline(0, color="k", lw=0.5)
    ys = np.concatenate([np.asarray(l.get_ydata(), float) for l in ax.get_lines()])
    ys = ys[np.isfinite(ys)]
    lo, hi = np.quantile(ys, [0.02, 0.98]) if ys.size else (-1.0, 1.0)
    ax.set_ylim(min(lo, 0.0) - 0.1, max(hi, summary.b_P) + 0.1)
    ax.set_xlabel("curvature 1/r_turn [1/m] (> 0: right turn)")
    ax.set_ylabel("zero-moment push position b_P = M'_-P / F_P [m]")
    ax.set_title("Where to hold the bar for no free moment (gaps: F_P = 0)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return fig


def pareto_front(summary: DesignSummary):
    fig = _figure(6.5, 4.8)
    ax = fig.subplots()
    _inches(fig, 0.9, 0.2, 0.8, 0.5)
    if not summary.pareto:
        ax.text(0.5, 0.5, "no trade-off front was computed", ha="center", va="center", transform=ax.transAxes)
        ax.set_axis_off()
        return fig
    names = list(summary.pareto[0]["objectives"])
    x = np.array([p["objectives"][names[0]] for p in summary.pareto])
    y = np.array([p["objectives"][names[1]] for p in summary.pareto])
    order = np.argsort(x)
    ax.plot(x[order], y[order], "o-", color=STYLE["design"]["color"], ms=4, lw=1.2, label="front")
    chosen = next(p for p in summary.pareto if p["chosen"])
    ax.plot(chosen["objectives"][names[0]], chosen["objectives"][names[1]], "*", color="#d1495b", ms=16,
            label="chosen design")
    from .summary import OBJECTIVE_LABELS, OBJECTIVE_UNITS
    label = [OBJECTIVE_LABELS.get(n, n) for n in names]
    ax.set_xlabel(f"{label[0]} [{OBJECTIVE_UNITS.get(names[0], '-')}]")
    ax.set_ylabel(f"{label[1]} [{OBJECTIVE_UNITS.get(names[1], '-')}]")
    ax.set_title(f"Trade-off front ({len(summary.pareto)} points)")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return fig


def potential_data(params: Parameters, n: int = 361, swivel: str = "multibody", delta_run: float | None = None) -> dict:
    """V(delta) - V_pref over a swivel turn (J) of a castor on its thesis Parameters (a castor view), the
    preferred orientation and the barrier to the running orientation ``delta_run`` (default: its own
    straight-line steady state's; `static.preferred_orientation`)."""
    from ..static import potential, preferred_orientation
    run = steady.solve(as_chair(params), 0.0, swivel=swivel).castors[0].delta if delta_run is None else delta_run
    s = preferred_orientation(params, delta_run=run)
    delta = np.linspace(-math.pi, math.pi, n)
    V = potential(params, delta)["V"].ravel() - s.V_pref
    return {"delta": delta, "V": V, "orientation": s}


def potential_figure(summary: DesignSummary):
    fig = _figure(8.0, 4.6)
    ax = fig.subplots()
    _inches(fig, 0.8, 0.2, 0.8, 0.5)
    if summary.chair.load_mode != "shares":
        ax.text(0.5, 0.5, f"load mode {summary.chair.load_mode}: a castor's load is not constant, so it has no "
                "potential of its own\n(the preferred orientation needs load mode shares)", ha="center",
                va="center", transform=ax.transAxes, fontsize=9)
        ax.set_axis_off()
        return fig
    many = len(summary.chair.castors) > 1
    for chair_name, chair in (("thesis", summary.thesis_chair), ("design", summary.chair)):
        state = steady.solve(chair, 0.0, swivel=summary.swivel)
        for k, c in enumerate(summary.modified):
            d = potential_data(castor_parameters(chair, c), swivel=summary.swivel, delta_run=state.castor(c).delta)
            s = d["orientation"]
            label = f"{chair_name}{' ' + c if many else ''}: barrier {s.barrier:.3g} J"
            style = dict(STYLE[chair_name], alpha=1.0 if k == 0 else 0.6)
            ax.plot(np.degrees(d["delta"]), d["V"], label=label, **style)
            ax.plot(math.degrees(s.delta_pref), 0.0, "v", color=STYLE[chair_name]["color"], ms=9)
            V_run = float(np.interp(s.delta_run, d["delta"], d["V"]))
            ax.plot(math.degrees(s.delta_run), V_run, "o", color=STYLE[chair_name]["color"], ms=6)
            if chair_name == "design" and k == 0:
                ax.annotate(f"preferred δ = {math.degrees(s.delta_pref):.1f}°", (math.degrees(s.delta_pref), 0.0),
                            textcoords="offset points", xytext=(8, -14), fontsize=9)
                ax.annotate(f"running δ (straight) = {math.degrees(s.delta_run):.1f}°",
                            (math.degrees(s.delta_run), V_run), textcoords="offset points", xytext=(8, 8), fontsize=9)
    ax.set_xlabel("swivel angle δ [°] (0: wheel behind the stem)")
    ax.set_ylabel("potential energy V - V_pref [J]")
    ax.set_title("Swivel turn: preferred orientation (▼) and start-up barrier to the running orientation (●)")
    ax.set_xlim(-180, 180)
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return fig


def figure_stems(summary: DesignSummary) -> list:
    """The report's figures (file stems) in the order of FIGURES, the answer's after them."""
    from . import figures_answer
    return list(FIGURES) + (list(figures_answer.FIGURES) if summary.answer else [])


def draw(summary: DesignSummary, stems, out_dir, fmt: str = "png", dpi: int = 100) -> dict:
    """The figures ``stems`` of the report into ``out_dir`` (created): stem -> Path (a figure worker's job:
    `write_figures`)."""
    from ..io import make_folder
    from . import figures_answer
    out = make_folder(out_dir)
    data = curves(summary) if {"moment_curves", "push_lines"} & set(stems) else None
    builders = {"castor_views": lambda: castor_drawing(summary.chair, summary.swivel, summary.modified),
                "moment_curves": lambda: moment_curves(summary, data),
                "push_lines": lambda: push_lines(summary, data),
                "pareto_front": lambda: pareto_front(summary),
                "potential": lambda: potential_figure(summary)}
    builders |= {k: (lambda f=f: f(summary)) for k, f in figures_answer.BUILDERS.items()}
    extra = {"pil_kwargs": {"compress_level": 3}} if fmt == "png" else {}
    return {stem: Path(save_figure(builders[stem](), Path(out) / f"{stem}.{fmt}", dpi=dpi, **extra))
            for stem in stems}


#: figures drawn together by one worker (they share their curves)
_TOGETHER = (("moment_curves", "push_lines"),)


def write_figures(summary: DesignSummary, out_dir, fmt: str = "png", dpi: int = 100, workers=None) -> dict:
    """All figures of the report into ``out_dir``: stem -> Path, in the order of `figure_stems`. With
    ``workers`` (`castor_casadi.design.figure_workers.Workers`) they are only submitted: the files exist once
    ``workers.wait()`` returns."""
    if fmt not in FORMATS:
        raise ValueError(f"fmt = {fmt!r}; allowed: {', '.join(FORMATS)}")
    stems = figure_stems(summary)
    if workers is None:
        return draw(summary, stems, out_dir, fmt, dpi)
    jobs = [[s for s in group if s in stems] for group in _TOGETHER]          # the longest job first
    jobs += [[s] for s in stems if not any(s in group for group in _TOGETHER)]
    for job in jobs:
        if job:
            workers.submit(draw, summary, job, out_dir, fmt, dpi)
    return {stem: Path(out_dir) / f"{stem}.{fmt}" for stem in stems}


def caption(stem: str) -> str:
    """The caption of a figure of the report (FIGURES and the answer's)."""
    from .figures_answer import FIGURES as ANSWER
    return FIGURES.get(stem) or ANSWER[stem]


# --- the straight-line problems' figure -----------------------------------------------------------------
PLOT_CURVATURES = np.linspace(-1.0, 1.0, 401)
GREEK = {"phi_x": r"$\phi_x$", "phi_y": r"$\phi_y$", "sigma": r"$\sigma$"}


def _push_for(res, surface):
    """The optimum's push location on a surface (its straight-line scenario for per-scenario push)."""
    cands = [s for s in res.scenarios if s.surface == surface]
    if not cands:
        return res.chair.body.b_P
    return min(cands, key=lambda s: abs(s.curvature)).b_P


def _curves(chair, b_P, swivel):
    out = steady.sweep(chair, kappa=PLOT_CURVATURES, branch="trailing", swivel=swivel)
    F_P = out["F_P"]
    b = np.array(out["b_P"], float)
    cross = np.flatnonzero(np.sign(F_P[1:]) != np.sign(F_P[:-1]))      # F_P = 0 between i and i+1
    b[cross] = np.nan                                                  # asymptote: a gap, not a jump
    b[cross + 1] = np.nan
    return out["M_prime_P"] + b_P * F_P, b


def optimum_figure(res):
    """M_P and b_P against 1/r_turn for an `OptimisationResult`: the optimum beside the thesis's recommended
    design (design/chairs.py THESIS_CHANGES on every modified castor of the starting chair)."""
    from .chairs import THESIS_CHANGES
    from .free import wheel_b
    chair = res.chair
    castors = res.problem.get("modified") or modified_castors(chair)
    thesis = chair.with_(**{f"{c}.{k}": v for c in castors for k, v in THESIS_CHANGES.items()})
    swivel = res.problem["swivel"]
    columns = [(chair, "optimum", lambda sf: _push_for(res, sf)), (thesis, "thesis design", None)]
    fig = _figure(11, 7.5)
    axes = fig.subplots(2, 2, sharex=True, sharey="row")
    _inches(fig, 0.9, 0.2, 0.7, 0.9, wspace=0.06)
    b_r1 = wheel_b(chair)
    for col, (ch, name, push) in enumerate(columns):
        ax_m, ax_b = axes[0, col], axes[1, col]
        for sf in SURFACES:
            c = ch.on(sf)
            try:
                b_P = steady.solve(c, 0.0, branch="trailing", swivel=swivel).b_P if push is None else push(sf)
                M_P, b = _curves(c, b_P, swivel)
            except RuntimeError as exc:
                ax_m.text(0.02, 0.9, f"{sf}: {exc}"[:80], transform=ax_m.transAxes, fontsize=7)
                continue
            ax_m.plot(PLOT_CURVATURES, M_P, color=surface_of(sf).colour, ls=surface_of(sf).linestyle,
                      label=f"{sf}, pushed at $b_P$ = {b_P:.3f} m")
            ax_b.plot(PLOT_CURVATURES, b, color=surface_of(sf).colour, ls=surface_of(sf).linestyle,
                      label=surface_of(sf).label)
        ax_b.axhline(b_r1, color="red", lw=1.2, label=f"$b_{{r1}}$ = {b_r1:g} m")
        if col == 0 and res.problem["push"] != "fixed":
            ax_b.axhline(res.bar_length, color="grey", ls="--", lw=1, label=f"bar length {res.bar_length:.3f} m")
        ax_m.axhline(0, color="k", lw=0.6)
        ax_m.axvline(0, color="k", lw=0.4, ls=":")
        ax_b.axvline(0, color="k", lw=0.4, ls=":")
        vals = "; ".join(", ".join(f"{sym} = {getattr(ch.component(cn), k):.4g}" for k, sym in GREEK.items())
                         + " rad" + (f", $L_{{ey}}$ = {ch.component(cn).L_ey:.4g} m" if ch.component(cn).L_ey else "")
                         for cn in castors)
        ax_m.set_title(f"{name}: {vals}", fontsize=10)
        ax_m.legend(fontsize=8, loc="upper left")
        ax_b.legend(fontsize=8, loc="lower left")
        ax_b.set_xlabel("inverse turn radius $1/r_{turn}$ [1/m] (positive: right turn)")
        for ax in (ax_m, ax_b):
            ax.grid(True, alpha=0.3)
    axes[0, 0].set_ylabel("free moment $M_P$ [N m]")
    axes[1, 0].set_ylabel("push location $b_P = M'_{-P}/F_P$ [m]\n(no free moment, Eq. 22)")
    axes[1, 0].set_ylim(-1.0, 2.0)
    fig.suptitle("Top: free moment $M_P$ at the chosen push location.  Bottom: the push location that needs "
                 "no free moment\n(gaps where $F_P$ = 0).  Trailing castors, $v_{wc}$ = "
                 f"{chair.use.v_wc:g} m/s; the thesis design is pushed where $M_P$ = 0 in a straight line",
                 fontsize=10.5)
    return fig
