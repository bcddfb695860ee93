"""The four-wheeled chair study, figures (the studies' style: fixed margins, viridis line colours, floors
solid/dashed with filled/open markers). The builders are registered in figures.FIGURES so that the
background FigureQueue draws them like the Table III figures."""
from __future__ import annotations

import numpy as np

from ..layout import steady_unit
from ..parameters import unit
from ..parameters import surface as surface_of
from ..parameters import surface_names
from .figures import FIGURES, _figure, _legend_proxies, _margins, _styles, surface_proxies
from .four_wheel import CHAIRS, MODIFIED, RC_HEADLINE, SPRING_CHAIR, TURNS, FourWheelResult

CHAIR_LABEL = {"four_wheel": "chair {name} ({castor} modified)", "thesis": "thesis three-wheeler, P_f = 1/3",
               "thesis_same_load": "thesis three-wheeler, P_f = {castor}'s share",
               "springs": f"{SPRING_CHAIR} (springs; {{castor}}'s preload dz swept, its load at the root)"}


def _label(key: str, res: FourWheelResult) -> str:
    return CHAIR_LABEL[key].format(name=res.chair.name, castor=MODIFIED)
PATH_TITLE = {0.0: "straight line"} | {k: f"r_turn = {abs(1 / k):g} m, {'right' if k > 0 else 'left'} turn"
                                       for k in TURNS}


def _chair_styles() -> dict:
    """A style per compared chair, and one for the springs-mode chair (key "springs")."""
    return dict(zip((*CHAIRS, "springs"), _styles(len(CHAIRS) + 1)))


def _draw(ax, x, y, style, surface, **kw):
    n = np.size(x)
    return ax.plot(x, y, color=style["color"], marker=style["marker"], **surface_of(surface).style,
                   markevery=max(n // 8, 1), ms=4, lw=1.3, **kw)


def figure_fw_moment(res: FourWheelResult):
    """M_P at the configured b_P (top) and M'_P (bottom) against the modified castor's cant, straight and
    in both turns, every compared chair on both floors; the zero-moment cants marked."""
    styles = _chair_styles()
    kappas = (0.0,) + TURNS
    fig = _figure(figsize=(15, 8.8))
    axes = fig.subplots(2, len(kappas), sharex=True)
    _margins(fig, left=0.8, right=0.15, bottom=1.45, top=0.6, wspace=0.75, hspace=0.5)
    for row, (key, label) in enumerate((("M_P", f"free moment $M_P$ at $b_P$ = {res.chair.body.b_P:g} m"),
                                        ("M_prime_P", "free moment $M'_P$ ($b_P$ = 0)"))):
        for col, k in enumerate(kappas):
            ax = axes[row, col]
            for chair in CHAIRS:
                style = styles[chair]
                for s in surface_names():
                    c = res.curves[(chair, s)]
                    sel = c["kappa"] == k
                    _draw(ax, c["phi_x"][sel], c[key][sel], style, s)
                    r = res.cants[(chair, s)]
                    i = np.flatnonzero((r["kappa"] == k) & ((r["b_P_push"] != 0) == (key == "M_P")))[0]
                    ax.plot(r["phi_x"][i], 0.0, "*", color=style["color"], mec="k", ms=11, zorder=5)
            ax.axhline(0.0, color="k", lw=0.8)
            ax.set_title(f"({'abcdef'[row * len(kappas) + col]}) {PATH_TITLE[k]}", fontsize=10)
            ax.set_ylabel(f"{label} [{steady_unit('M_P')}]", fontsize=9)
            if row:
                ax.set_xlabel(f"cant $\\phi_x$ of the modified castor [{unit('phi_x')}]")
            ax.grid(True, alpha=0.3)
    fig.legend(handles=_legend_proxies([dict(color=st["color"], marker=st["marker"], label=_label(c, res))
                                        for c, st in styles.items() if c in CHAIRS]),
               loc="lower left", bbox_to_anchor=(0.005, 0.005), ncols=1, fontsize=9)
    fig.legend(handles=_legend_proxies(surface_proxies() + [
        dict(color="0.5", marker="*", mec="k", ms=11, ls="", label="zero-moment cant (root solve)")]),
        loc="lower right", bbox_to_anchor=(0.995, 0.005), ncols=1, fontsize=9)
    fig.suptitle(f"Chair {res.chair.name}: the free moment against the modified castor's cant (exact steady "
                 "state, multibody physics)")
    return fig


def figure_fw_shares(res: FourWheelResult):
    """The zero-moment cant (M_P, straight line) and F_t at it against the modified castor's share."""
    styles = _chair_styles()
    fig = _figure(figsize=(12, 5.6))
    axes = fig.subplots(1, 2)
    _margins(fig, left=0.8, right=0.15, bottom=1.3, top=0.6, wspace=0.9)
    default = res.chair.component(MODIFIED).support.fraction
    for ax, key, label in ((axes[0], "phi_x", f"zero-moment cant $\\phi_x$ [{unit('phi_x')}]"),
                           (axes[1], f"{MODIFIED}.F_t", f"$F_t$ of the modified castor there [{steady_unit('F_t')}]")):
        for chair in ("four_wheel", "thesis_same_load", "springs"):
            for s in surface_names():
                r = res.springs[s] if chair == "springs" else res.shares[(chair, s)]
                _draw(ax, r["share"], r[key], styles[chair], s)
        ax.axvline(default, color="0.4", lw=1.0, ls=":")
        ax.set_xlabel("share of $m_{wc} g$ on the modified castor [-]")
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    axes[0].set_title("(a) cant for $M_P$ = 0, straight line", fontsize=10)
    axes[1].set_title("(b) lateral castor force at that cant", fontsize=10)
    fig.legend(handles=_legend_proxies(
        [dict(color=styles[c]["color"], marker=styles[c]["marker"], label=_label(c, res))
         for c in ("four_wheel", "thesis_same_load", "springs")] + surface_proxies()
        + [dict(color="0.4", ls=":", label=f"chair {res.chair.name}: share {default:.4g}")]),
        loc="lower center", bbox_to_anchor=(0.5, 0.005), ncols=3, fontsize=9)
    fig.suptitle("Load sharing: the others keep their ratios, the centre of mass follows (Eq. 8 generalised)")
    return fig


def figure_fw_tyre(res: FourWheelResult):
    """Tyre width: zero-moment cant and F_t at the default design against r_c; the relative change of
    F_t by RC_HEADLINE over the curvature."""
    style = _chair_styles()["four_wheel"]
    fig = _figure(figsize=(15, 5.4))
    axes = fig.subplots(1, 3)
    _margins(fig, left=0.8, right=0.15, bottom=1.2, top=0.6, wspace=0.9)
    for s in surface_names():
        t = res.tyre[s]
        _draw(axes[0], 1000 * t["r_c"], 1000 * (t["phi_x"] - t["phi_x"][t["r_c"] == 0.0][0]), style, s)
        _draw(axes[1], 1000 * t["r_c"], t["F_t"], style, s)
        c = res.tyre_curvature[s]
        _draw(axes[2], c["kappa"], 100 * (c["F_t_wide"] - c["F_t_0"]) / np.abs(c["F_t_0"]), style, s)
    phi = res.chair.component(MODIFIED).phi_x
    for ax, title, ylabel, xlabel in (
            (axes[0], "(a) cant for $M_P$ = 0, straight line: change from the flat disc",
             f"zero-moment cant $\\phi_x$ − $\\phi_x(r_c = 0)$ [m{unit('phi_x')}]",
             "tyre crown radius $r_c$ [mm]"),
            (axes[1], f"(b) $F_t$ at $\\phi_x$ = {phi:g} rad, straight line", f"$F_t$ [{steady_unit('F_t')}]",
             "tyre crown radius $r_c$ [mm]"),
            (axes[2], f"(c) $F_t$ change, $r_c$ = {1000 * RC_HEADLINE:g} mm vs flat disc",
             "relative change of $F_t$ [%]", r"curvature $1/r_{turn}$ [1/m] (> 0: right turn)")):
        ax.set_title(title, fontsize=10)
        ax.set_ylabel(ylabel)
        ax.set_xlabel(xlabel)
        ax.grid(True, alpha=0.3)
    fig.legend(handles=_legend_proxies(surface_proxies()), loc="lower center", bbox_to_anchor=(0.5, 0.005),
               ncols=2)
    fig.suptitle("Tyre width (torus of crown radius $r_c$, $r_w$ the outer radius): the modified castor of "
                 f"chair {res.chair.name}")
    return fig


FIGURES.update(figure_fw_moment=figure_fw_moment, figure_fw_shares=figure_fw_shares,
               figure_fw_tyre=figure_fw_tyre)

__all__ = ["figure_fw_moment", "figure_fw_shares", "figure_fw_tyre"]
