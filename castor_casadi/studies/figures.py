"""The thesis's studies, figures: the matplotlib builders of Figs. 7-12 (and sim. 7's), their styles, and
`FigureQueue`, which renders them in background processes (the jobs name their builder in `FIGURES`).

The layouts are fixed (margins in inches, `_margins`), not matplotlib's constrained layout: that one
draws every figure once more to measure it, which cost about half a second per figure. PNG is the
default format; SVG (and PDF) on request (`FORMATS`)."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..layout import steady_unit
from ..output import save_figure
from ..parameters import surface as surface_of
from ..parameters import surface_names, unit
from ..output import b_P_with_gaps
from .protocol import B_P_LIMIT, FIGURE_CANT, SYMBOL, StudyResult, _Work, line_values


# --- figures ------------------------------------------------------------------------------------------


FORMATS = ("png", "svg", "pdf")


def _figure(**kwargs):
    from matplotlib.figure import Figure
    return Figure(**kwargs)


def _margins(fig, left, right, bottom, top, wspace=None, hspace=None):
    """subplots_adjust with the margins in inches (wspace, hspace: in inches between the axes)."""
    w, h = fig.get_size_inches() if hasattr(fig, "get_size_inches") else _subfigure_size(fig)
    kw = dict(left=left / w, right=1 - right / w, bottom=bottom / h, top=1 - top / h)
    axes = fig.axes
    if axes and wspace is not None:
        n = max(a.get_subplotspec().get_geometry()[1] for a in axes)
        ax_w = (w * (kw["right"] - kw["left"]) - (n - 1) * wspace) / n
        kw["wspace"] = wspace / ax_w
    if axes and hspace is not None:
        n = max(a.get_subplotspec().get_geometry()[0] for a in axes)
        ax_h = (h * (kw["top"] - kw["bottom"]) - (n - 1) * hspace) / n
        kw["hspace"] = hspace / ax_h
    fig.subplots_adjust(**kw)


def _subfigure_size(sub):
    """Size in inches of a SubFigure (its bounding box in figure inches)."""
    bbox = sub.bbox_relative
    w, h = sub.figure.get_size_inches()
    return w * bbox.width, h * bbox.height


def _styles(n: int) -> list:
    """Colour (viridis: monotone in grey), line style and marker per line value (greyscale-safe)."""
    from matplotlib import colormaps
    cmap = colormaps["viridis"]
    dashes = ["-", "--", "-.", ":", (0, (5, 1, 1, 1, 1, 1))]
    markers = ["o", "s", "^", "v", "D", "P"]
    return [{"color": cmap(0.85 * i / max(n - 1, 1)), "linestyle": dashes[i % len(dashes)],
             "marker": markers[i % len(markers)]} for i in range(n)]


def surface_proxies(prefix: str = "") -> list:
    """Legend entries of the floors (parameters.SURFACE_TABLE): each floor's line style and fill, in black."""
    return [dict(color="k", marker="o", label=f"{prefix}{surface_of(s).label}", **surface_of(s).style)
            for s in surface_names()]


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


QUANTITY = {k: f"{label} [{steady_unit(k)}]" for k, label in (
    ("F_t", r"lateral castor force $F_t$"), ("M_minus_P", r"moment $M'_{-P}$"), ("F_P", r"push force $F_P$"),
    ("b_P", r"push location $b_P = M'_{-P}/F_P$"))}           # units from castor_casadi.layout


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
    _margins(fig, left=0.75, right=0.15, bottom=1.75, top=0.45, wspace=0.85, hspace=0.12)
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
    fig.legend(handles, labels, loc="lower left", bbox_to_anchor=(0.005, 0.005), ncols=len(lines),
               title="lines: cant angle")
    fig.legend(handles=_legend_proxies([
        dict(color="0.3", lw=1.6, label="multibody model, settled (|dδ/dt| < 0.01 rad/s)"),
        dict(color="k", marker="+", ls="", ms=10, label="exact root solve, multibody physics"),
        dict(color="0.5", marker=".", ls="", ms=8, mec="k", label="exact, Eq. 23 ('.')"),
        dict(color="0.3", marker="x", ls="", ms=6, label="small-angle approx. ('×')")]),
        loc="lower right", bbox_to_anchor=(0.995, 0.005), ncols=2, title="markers")
    fig.suptitle(f"Fig. 7, sim. 1 ({surface_of(surface).description}): multibody model and steady-state solutions; "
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
    _margins(fig, left=0.75, right=1.75, bottom=1.05, top=0.6, wspace=2.45, hspace=0.85)
    for ax in axes[len(studies):]:
        ax.set_visible(False)
    for ax, res in zip(axes, studies):
        st = res.study
        lines = line_values(st, res.coarse)
        styles = _styles(len(lines))
        for k, s in enumerate(surface_names()):
            b = res.block("exact", s, cant)
            sa = res.block("small_angle", s, cant)
            every = max(b.x.size // 8, 1)
            floor = surface_of(s)
            for i, (v, sty) in enumerate(zip(lines, styles)):
                ax.plot(b.x, b.data["F_t"][i], color=sty["color"], marker=sty["marker"], **floor.style,
                        markevery=_markevery(b.x.size, i, len(lines)), ms=4, lw=1.4,
                        label=_value_label(st.line, v) if k == 0 else None)
                ax.plot(b.x[::every], sa.data["F_t"][i, ::every], floor.marker, color=sty["color"],
                        ms=floor.marker_size, mew=1.2)
        cant_text = "" if not st.cants else f", $\\phi_x$ = {cant:g} rad"
        _steady_y_range(ax)
        ax.set_title(f"({st.fig8_panel}) sim. {st.number}: {st.title}{cant_text}", fontsize=10)
        ax.set_xlabel(_axis_label("kappa"))
        ax.set_ylabel(QUANTITY["F_t"])
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), handlelength=2.5)
    small = [dict(color="k", marker=surface_of(s).marker, ls="", ms=surface_of(s).marker_size,
                  label=f"Eq. 25 small angle, {surface_of(s).label}") for s in surface_names()]
    fig.legend(handles=_legend_proxies(surface_proxies("exact, ") + small),
               loc="lower center", bbox_to_anchor=(0.5, 0.005), ncols=2 * len(surface_names()))
    fig.suptitle("Fig. 8: lateral castor force $F_t$ (lines: exact steady state with the multibody physics, "
                 "= settled multibody model)" + ("" if cant == FIGURE_CANT else
                                                 f"; supplement at $\\phi_x$ = {cant:g} rad"))
    return fig


F_P_TERMS = tuple((k, f"{label} [{steady_unit(k)}]") for k, label in (
    ("F_P_inertial", r"$-m_{wc} a_G \dot\zeta_z^2$"), ("F_P_castor", r"$-F_{B1,D}$"),
    ("F_P_rear_rolling", r"$-\sum F_{B1,ri}$"), ("F_P", r"$F_P$ (sum)")))
M_TERMS = tuple((k, f"{label} [{steady_unit(k)}]") for k, label in (
    ("M_B3_D_term", r"$M_{B3,D}$"), ("b_f1_F_B1_D_term", r"$-b_{f1} F_{B1,D}$"),
    ("a_f1_F_B2_D_term", r"$a_{f1} F_{B2,D}$"), ("M_inertial_term", r"$-m_{wc} \dot\zeta_z^2 r_{turn} a_G$"),
    ("M_minus_P", r"$M'_{-P}$ (sum)")))


def figure_terms(res: StudyResult, cant: float = FIGURE_CANT):
    """Figs. 9-12: (a) F_P split into the terms of Eq. 15, (b) M'_{-P} into those of Eq. 21 (the first
    floor, the hard one), (c) F_P and (d) b_P on every floor; lines = exact steady state (multibody
    physics)."""
    st = res.study
    lines = line_values(st, res.coarse)
    styles = _styles(len(lines))
    first = surface_of(surface_names()[0])
    hard = res.block("exact", first.name, cant)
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
        _margins(sub, left=0.8, right=0.1, bottom=0.5, top=0.75, hspace=0.15)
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
        sub.suptitle(f"({tag}) {what} split into the terms of Eq. {eq}, {first.label} (bottom: the sum)",
                     fontsize=11)
    for sub, key in ((sc, "F_P"), (sd, "b_P")):
        ax = sub.subplots()
        _margins(sub, left=0.8, right=0.1, bottom=0.95, top=0.55)
        for s in surface_names():
            b = res.block("exact", s, cant)
            for i in range(len(lines)):
                x, y = b.x, b.data[key][i]
                if key == "b_P":
                    x, y = b_P_with_gaps(x, y, b.data["F_P"][i])
                draw(ax, x, y, i, **surface_of(s).style)
        specs = surface_proxies()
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
        sub.suptitle("(c) push force $F_P$, every floor" if key == "F_P" else
                     "(d) push location $b_P$ without free moment (Eq. 22), every floor", fontsize=11)
    handles, labels = sa.axes[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", bbox_to_anchor=(0.5, 0.003), ncols=len(lines))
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
    _margins(fig, left=0.75, right=0.15, bottom=1.2, top=0.5, wspace=0.85, hspace=0.75)
    for ax, key in zip(axes, ("F_t", "M_minus_P", "F_P", "b_P")):
        for k, s in enumerate(surface_names()):
            b = res.block("exact", s)
            for i, v in enumerate(lines):
                x, y = b.x, b.data[key][i]
                if key == "b_P":
                    x, y = b_P_with_gaps(x, y, b.data["F_P"][i])
                ax.plot(x, y, color=styles[i]["color"], marker=styles[i]["marker"], **surface_of(s).style,
                        markevery=_markevery(x.size, i, len(lines)), ms=4, lw=1.3,
                        label=_value_label(st.line, v) if k == 0 else None)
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
    fig.legend(handles, labels, loc="lower left", bbox_to_anchor=(0.005, 0.005), ncols=len(lines))
    fig.legend(handles=_legend_proxies(surface_proxies() + [
        dict(color="red", label=f"$b_{{r1}}$ = {res.base.b_r1:g} m")]), loc="lower right",
        bbox_to_anchor=(0.995, 0.005), ncols=len(surface_names()) + 1)
    fig.suptitle(f"Sim. 7: small castor loads, straight line (r_turn = {res.base.r_turn:g} m, Table II); "
                 f"lines: exact steady state, multibody physics")
    return fig


#: figure builders by name (the worker process looks them up here)
FIGURES = {"figure7": figure7, "figure8": figure8, "figure_terms": figure_terms, "figure_sim7": figure_sim7}
#: modules of this package that add builders to FIGURES when imported (loaded when a name is missing)
BUILDER_MODULES = ("four_wheel_figures",)


def builder(name: str):
    """The figure builder ``name`` (FIGURES, or a module of BUILDER_MODULES registers it)."""
    if name not in FIGURES:
        import importlib
        for module in BUILDER_MODULES:
            importlib.import_module(f"{__package__}.{module}")
    return FIGURES[name]


def render_figure(name: str, args: tuple, out, fig_name: str, formats=("png",)) -> str:
    """Build one figure and write it in each of ``formats`` (of FORMATS; atomic writes)."""
    bad = [f for f in formats if f not in FORMATS]
    if bad or not formats:
        raise ValueError(f"figure formats {', '.join(bad) or '(none)'}; allowed: {', '.join(FORMATS)}")
    fig = builder(name)(*args)
    for ext in formats:
        extra = {"pil_kwargs": {"compress_level": 3}} if ext == "png" else {}   # zlib 6 costs 0.05 s more
        save_figure(fig, Path(out) / "figures" / f"{fig_name}.{ext}", dpi=100, **extra)
    return fig_name


def default_workers() -> int:
    """Figure processes by default: 2 (measured best for `study all` on two idle cores: the main process
    computes while two workers share the nine figures), 1 on a single core."""
    from ..steady.kernels import default_threads
    return min(2, default_threads())


def _warm_up() -> None:
    """Import matplotlib and load its fonts in a fresh worker while the numbers are being computed."""
    import io
    fig = _figure(figsize=(1, 1))
    fig.text(0.5, 0.5, r"$F_P$ φ")
    fig.savefig(io.BytesIO(), format="png", dpi=10)


class FigureQueue:
    """Renders figures in ``workers`` background processes (spawned, and warmed up at once: matplotlib
    imported while the numbers are computed) while the main process goes on (the multibody runs), or at
    once in the main process when ``workers`` is 0. If the pool breaks (e.g. a calling script without an
    ``if __name__ == "__main__"`` guard), the figures are drawn here instead. ``formats``: file formats
    of every figure (of FORMATS). A context manager."""

    def __init__(self, out, workers: int, work: _Work, formats=("png",)):
        self.out, self.work, self.jobs, self.pool = Path(out), work, [], None
        self.formats = tuple(formats)
        if workers > 0:
            from ..design.figure_workers import spawn_pool
            self.pool = spawn_pool(workers, _warm_up)        # workers ignore Ctrl-C, die with this process

    def __enter__(self):
        return self

    def __exit__(self, exc_type, *exc):
        self._close(kill=exc_type is not None)
        return False

    def _close(self, kill: bool = False):
        """Shut the pool down; ``kill``: end the workers at once (an error or Ctrl-C in this process)."""
        if self.pool is not None:
            from ..design.figure_workers import close_pool
            close_pool(self.pool, kill)
            self.pool = None

    def _render_here(self, job):
        _render_job(job, self.out, self.formats)
        self.work.step(1, f"figure {job[2]}")

    def submit(self, builder: str, args: tuple, fig_name: str, caption: str):
        job, future = (builder, args, fig_name), None
        if self.pool is not None:
            from concurrent.futures.process import BrokenProcessPool
            try:
                future = self.pool.submit(_render_job, job, self.out, self.formats)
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


def _render_job(job, out, formats=("png",)):
    return render_figure(job[0], job[1], out, job[2], formats)
