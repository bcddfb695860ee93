"""The page's numbers beside the figures: the straight line on every floor, each castor's geometry and
statics, the hands-off stability (HTML; the figures' titles stay fixed while the page runs)."""
from __future__ import annotations

import html
import math

STYLE = ("<style>.readout-table td, .readout-table th {padding: 1px 8px; text-align: right} "
         ".readout-table {font-size: 12px; border-collapse: collapse} .readout-line {font-size: 12px}</style>")


def _table(header, rows) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td>{c}</td>" for c in row) + "</tr>" for row in rows)
    return f"<table class='readout-table'><tr>{head}</tr>{body}</table>"


def straight_lines(pic) -> str:
    """F_P, M_P, M'_P and the zero-moment push position in a straight line, per floor; each castor's
    swivel angle and forces there."""
    names = [c.name for c in pic.chair.castors]
    header = ["straight line", "F_P [N]", f"M_P at b_P = {pic.chair.body.b_P:.3f} m [N m]", "M'_P [N m]",
              "zero-moment b_P [m]"] + [f"{c}: δ [°], F_t [N], F_n [N]" for c in names]
    rows = []
    for surface, s in pic.straight.items():
        if s is None:
            rows.append([surface, "no steady state"] + [""] * (3 + len(names)))
            continue
        rows.append([surface, f"{s.F_P:.4f}", f"{s.M_P:+.4f}", f"{s.M_prime_P:+.4f}",
                     "∞" if s.b_P is None else f"{s.b_P:.4f}"]
                    + [f"{math.degrees(c.delta):+.2f}, {c.F_t:+.3f}, {c.F_n:.1f}" + ("" if c.stable else " (unstable)")
                       for c in s.castors])
    return _table(header, rows)


def castors(pic) -> str:
    rows = []
    for v in pic.views:
        c = pic.chair.component(v.name)
        pot = (pic.potentials or {}).get(v.name)
        o = pot["orientation"] if pot else None
        statics = ("flat (upright axis)" if o.flat else f"barrier {o.barrier:.4g} J, preferred "
                   f"{math.degrees(o.delta_pref):+.1f}°") if o else "not shown (see the messages)"
        angles = ", ".join(f"{math.degrees(getattr(c, k)):+.2f}" for k in ("phi_x", "phi_y", "sigma"))
        rows.append([v.name, angles,
                     f"{1000 * c.L_ex:.1f}, {1000 * c.L_ey:+.1f}, {1000 * c.L_df:.1f}",
                     f"{math.degrees(v.delta):+.2f}", f"{v.mechanical_trail:.1f}, {v.lateral_trail:+.1f}", statics])
    return _table(["castor", "cant, rake, bank [°]", "trail, lateral, stem [mm]", "running δ [°]",
                   "mechanical, lateral trail [mm]", "swivel potential"], rows)


def hands_off(hands_off: dict, growth_now, v) -> str:
    h = hands_off.get("design")
    if h is None:
        return "<div class='readout-line'>hands-off stability: not analysed (see the messages)</div>"
    approx = "" if h.refined else "≈ "
    crit = ", ".join(f"{approx}{speed:.3f} m/s ({'stable above' if up else 'unstable above'})"
                     for speed, up in h.critical) or "none"
    now = "" if growth_now is None else f"growth rate {growth_now:+.3g} 1/s at v_wc = {v:g} m/s; "
    ref = hands_off.get("reference")
    ref_crit = "" if ref is None else (", reference chair: " + (", ".join(
        f"{approx}{speed:.3f} m/s" for speed, _ in ref.critical) or "none"))
    how = ("critical speeds bisected to 1e-4" if h.refined else
           f"{h.speeds.size} speeds while you move, refined once the controls rest")
    if h.flutter:
        crit += "; flutter: " + ", ".join(f"castor {f.castor} {f.direction} at {f.speed:.3f} m/s ({f.frequency:.2f} Hz)"
                                           for f in h.flutter)
    elif h.refined and "tyres" in h.masses and "rigid" not in h.masses:
        crit += "; no flutter speed in the band"
    return (f"<div class='readout-line'>hands-off ({html.escape(h.masses)}): {now}critical speeds in "
            f"{h.speeds[0]:g}-{h.speeds[-1]:g} m/s: {crit}{ref_crit} ({how})</div>")


def readout(pic, stability=None) -> str:
    """The whole readout; ``stability``: (hands_off, growth_now) of the settled stage, else the picture's."""
    ho, g = stability if stability is not None else (pic.hands_off, pic.growth_now)
    return STYLE + straight_lines(pic) + castors(pic) + hands_off(ho, g, pic.chair.use.v_wc)
