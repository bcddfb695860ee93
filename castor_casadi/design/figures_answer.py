"""The figures of the answer's sections (design/answer.py): the growth rate of the hands-off modes over the
speed band (design against reference) and the trade-off front turning effort against the lowest
hands-off-stable speed, with the chosen design marked. Matplotlib's object API, fixed layouts."""
from __future__ import annotations

import numpy as np

from ..parameters import surface as surface_of
from .figures import STYLE, _figure, _inches

FIGURES = {"hands_off": "Hands-off stability: the largest real part of the free chair's eigenvalues over speed "
                        "(realistic castor masses)",
           "stability_front": "Trade-off front: turning effort against the lowest hands-off-stable speed"}


def hands_off(summary):
    st = summary.answer.get("stability", {})
    fig = _figure(8.0, 4.8)
    ax = fig.subplots()
    _inches(fig, 0.9, 0.2, 0.8, 0.5)
    if "floors" not in st:
        ax.text(0.5, 0.5, "hands-off stability not analysed: " + st.get("note", ""), ha="center", va="center",
                transform=ax.transAxes, fontsize=9, wrap=True)
        ax.set_axis_off()
        return fig
    for who, floors in (("design", st["floors"]), ("reference", st["reference"]["floors"])):
        for sf, fs in floors.items():
            style = dict(STYLE[who])
            style["ls"] = surface_of(sf).linestyle if who == "design" else ":"
            ax.plot(fs["speeds"], fs["growth"], label=f"{who}, {sf}", **style)
            for c in fs["critical_speeds"]:
                ax.plot(c["speed"], 0.0, "o", color=style["color"], ms=6)
    ax.axhline(0, color="k", lw=0.8)
    v = summary.chair.use.v_wc
    ax.axvline(v, color="0.5", lw=0.8, ls="--", label=f"design speed {v:g} m/s")
    req = st.get("stable_from", {}).get("requested")
    if req is not None:
        ax.axvspan(req, st["speeds"][1], color="#1b6ca8", alpha=0.07, label=f"required stable from {req:g} m/s")
    ax.set_xlabel("speed v_wc [m/s]")
    ax.set_ylabel("largest real part [1/s] (> 0: the chair turns away)")
    ax.set_title("Free chair pushed by a constant force, not steered")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return fig


def stability_front(summary):
    st = summary.answer.get("stability", {})
    pts = [p for p in st.get("front", []) if p["objectives"]["stable_from"] is not None]
    fig = _figure(6.8, 4.8)
    ax = fig.subplots()
    _inches(fig, 0.9, 0.2, 0.8, 0.5)
    if not pts:
        ax.text(0.5, 0.5, "no trade-off front was computed" + (f": {st['note']}" if st.get("note") else ""),
                ha="center", va="center", transform=ax.transAxes, fontsize=9)
        ax.set_axis_off()
        return fig
    x = np.array([p["objectives"]["stable_from"] for p in pts])
    y = np.array([p["objectives"]["turning_effort"] for p in pts])
    order = np.argsort(x)
    ax.plot(x[order], y[order], "o-", color=STYLE["design"]["color"], ms=4, lw=1.2, label=f"front ({len(pts)} designs)")
    for p in pts:
        if p.get("unconstrained"):
            ax.plot(p["objectives"]["stable_from"], p["objectives"]["turning_effort"], "s", color="0.3", ms=8,
                    fillstyle="none", label="without the stability constraint")
        if p["chosen"]:
            ax.plot(p["objectives"]["stable_from"], p["objectives"]["turning_effort"], "*", color="#d1495b", ms=16,
                    label="chosen design")
    ax.set_xlabel("lowest hands-off-stable speed [m/s] (eigenvalues, both floors)")
    ax.set_ylabel("turning effort (RMS M_P / reference chair's) [-]")
    ax.set_title("Low turning effort against hands-off stability")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    return fig


BUILDERS = {"hands_off": hands_off, "stability_front": stability_front}
