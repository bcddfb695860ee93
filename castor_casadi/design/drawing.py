"""The build sheet (docs/design_report.md, "Build sheet"): the geometry a workshop builds to, in mm and
degrees with one decimal place, and a dimensioned drawing of each modified castor (front, side and top
views, lengths in mm, angles in degrees) as SVG and PDF.

Names (docs/optimiser.md, "Names"): the **trail** L_ex and the **lateral trail** L_ey are the fork's offsets
of the axle from the swivel axis (behind it and to the right, in the fork's own frame); the **mechanical
trail** and the **lateral mechanical trail** are ground distances: from the point where the swivel axis
meets the floor to the tyre's contact point, along the wheel's rolling direction and across it (what the
castor's moments act through).
"""
from __future__ import annotations

import math
from pathlib import Path

from .chairs import as_chair

DRAWING_FORMATS = ("svg", "pdf")


def build_rows(chair, castor: str, swivel: str = "multibody") -> list:
    """(quantity, value as the workshop reads it, symbol) of one castor: angles in degrees and lengths in mm
    with one decimal place."""
    from .figures import castor_geometry
    c = as_chair(chair).component(castor)
    g = castor_geometry(chair, swivel=swivel, castor=castor)
    deg = (lambda x: f"{math.degrees(x):+.1f}°")                                   # noqa: E731
    mm = (lambda x: f"{1000 * x:.1f} mm")                                         # noqa: E731
    return [("cant (swivel axis tilted across the chair, seen from the front)", deg(c.phi_x), "phi_x"),
            ("rake (swivel axis tilted along the chair, seen from the side)", deg(c.phi_y), "phi_y"),
            ("bank (wheel plane tilted on the fork)", deg(c.sigma), "sigma"),
            ("stem length, D to the fork crown F along the swivel axis", mm(c.L_df), "L_df"),
            ("trail (fork offset of the axle behind the swivel axis)", mm(c.L_ex), "L_ex"),
            ("lateral trail (fork offset of the axle to the right of the swivel axis)", f"{1000 * c.L_ey:+.1f} mm",
             "L_ey"),
            ("wheel diameter", mm(2 * c.r_w), "2 r_w"),
            ("connection D on the chair: forward of the axle, to the right of the centre", f"{mm(c.a_f)}, "
             f"{1000 * c.b_f:+.1f} mm", "a_f, b_f"),
            ("height of D above the floor (straight line)", mm(g["height_D"]), "-z_D"),
            ("mechanical trail (ground distance, along the rolling direction)", mm(g["mechanical_trail"]), ""),
            ("lateral mechanical trail (ground distance, across it)", f"{1000 * g['lateral_trail']:+.1f} mm", ""),
            ("swivel angle running straight", deg(g["delta"]), "delta")]


def drawing(chair, castor: str, swivel: str = "multibody", b_P: float | None = None):
    """The dimensioned drawing of one castor: the report's three views (design/figures.py) with the build
    dimensions (mm, degrees, one decimal) as a title block."""
    from .figures import _castor_row, _figure, _inches, castor_geometry
    chair = as_chair(chair)
    fig = _figure(13.0, 7.2)
    axes = fig.subplots(1, 3)
    _inches(fig, 0.7, 0.2, 2.3, 0.95, wspace=0.3)
    g = castor_geometry(chair, swivel=swivel, castor=castor)
    _castor_row(axes, g, castor if len(chair.castors) > 1 else "")
    D, F = 1000 * g["D"], 1000 * g["F"]
    for ax, h in ((axes[0], 1), (axes[1], 0)):                  # the stem length along the axis
        ax.annotate("", (F[h] - D[h], -(F[2] - D[2])), (0.0, 0.0),
                    arrowprops=dict(arrowstyle="<->", color="#1b6ca8", lw=0.9, shrinkA=0, shrinkB=0))
        ax.annotate(f"L_df {1000 * g['params'].L_df:.1f}", ((F[h] - D[h]) / 2, -(F[2] - D[2]) / 2),
                    textcoords="offset points", xytext=(8, 0), fontsize=9, color="#1b6ca8")
        floor = -1000 * g["D"][2]
        x = ax.get_xlim()[0] + 15
        ax.annotate("", (x, -floor), (x, 0.0), arrowprops=dict(arrowstyle="<->", color="0.3", lw=0.8))
        ax.annotate(f"D above floor {floor:.1f}", (x, -floor / 2), textcoords="offset points", xytext=(4, 0),
                    fontsize=8, color="0.3", rotation=90, va="center")
    rows = build_rows(chair, castor, swivel)
    lines = [f"{sym or '-':>8}  {value:>18}   {what}" for what, value, sym in rows]
    if b_P is not None:
        lines.append(f"{'b_P':>8}  {1000 * b_P:>15.1f} mm   push position: the caregiver's handle, right of the centre")
    fig.text(0.02, 0.02, "Build dimensions (mm, degrees)\n" + "\n".join(lines), family="monospace", fontsize=7.5,
             va="bottom", ha="left")
    return fig


def draw_castor(summary, name: str, out_dir, formats=DRAWING_FORMATS) -> list[Path]:
    """``castor_NAME.svg`` and ``.pdf`` (``formats``) of castor ``name`` into ``out_dir`` (created; a figure
    worker's job)."""
    from ..io import make_folder
    from ..output import save_figure
    out = make_folder(out_dir)
    fig = drawing(summary.chair, name, summary.swivel, summary.b_P)
    return [Path(save_figure(fig, Path(out) / f"castor_{name}.{fmt}")) for fmt in formats]


def write_drawings(summary, out_dir, workers=None) -> list[Path]:
    """``castor_NAME.svg`` and ``.pdf`` of every modified castor into ``out_dir`` (created); with
    ``workers`` (`castor_casadi.design.figure_workers.Workers`) only submitted, as `figures.write_figures`."""
    if workers is None:
        return [path for c in summary.modified for path in draw_castor(summary, c, out_dir)]
    for c in summary.modified:                 # one job per file: writing each takes longer than drawing
        for fmt in DRAWING_FORMATS:
            workers.submit(draw_castor, summary, c, out_dir, (fmt,))
    return [Path(out_dir) / f"castor_{c}.{fmt}" for c in summary.modified for fmt in DRAWING_FORMATS]
