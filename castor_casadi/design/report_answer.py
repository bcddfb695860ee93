"""DESIGN.md's sections of the designer's answer (design/answer.py; docs/design_report.md): names, hands-off
stability and its trade-off front, floors that are not flat, flutter, every bound with its rule, the
tolerance verdict and the adjustment, the occupant, the build sheet and what the model leaves out. Each
function returns the section's Markdown lines from the summary's ``answer`` (JSON-ready numbers)."""
from __future__ import annotations

import math

from .tolerance import DEG

NAMES = ("**Names.** The **trail** L_ex and the **lateral trail** L_ey are the fork's offsets of the axle from the "
         "swivel axis (behind it and to the right, in the fork's frame); the **mechanical trail** and the **lateral "
         "mechanical trail** are ground distances from where the swivel axis meets the floor to the tyre's contact "
         "point, along the rolling direction and across it. The **chosen push position** b_P (JSON `b_P_chosen`, "
         "and `b_P` as before) is where the caregiver holds the bar; the **zero-moment push position** "
         "`b_P_zero` = M'_-P / F_P (Eq. 22) is where a scenario would need no free moment. M_P is the free moment "
         "at the chosen push position, M'_P the one about the bar's origin (b_P = 0).")


def _table(header, rows) -> list:
    out = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    return out + ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]


def _v(x, fmt=".4g", unit=""):
    return "-" if x is None or (isinstance(x, float) and not math.isfinite(x)) else f"{x:{fmt}}{unit}"


def stability(a: dict, v_wc: float) -> list:
    st = a.get("stability")
    if not st:
        return []
    L = ["## Hands-off stability", ""]
    if "floors" not in st:
        return L + [f"Not analysed: {st.get('note', '')}.", ""]
    L += ["The chair with realistic castor masses (0.5 kg fork, 0.3 kg wheel) pushed by a constant force on the line "
          "that needs no free moment and not steered (`castor-casadi stability`, free caregiver): the critical "
          "speeds where a real eigenvalue crosses zero (the chair turns away below a stabilising one), the "
          f"largest real part at the design speed {v_wc:g} m/s and its e-folding time (1/|growth|: how fast a "
          "disturbance grows or decays). The criterion S(v) = dM'_P/dkappa at the straight line = S_0 + S_2 v^2 "
          "(docs/optimiser.md, \"Hands-off stability\") predicts the crossing at sqrt(-S_0/S_2).", ""]
    rows = []
    for who, floors in (("design", st["floors"]), ("reference", st["reference"]["floors"])):
        for sf, fs in floors.items():
            crit = ", ".join(f"{c['speed']:.4f} ({'stable above' if c['stabilising'] else 'unstable above'})"
                             for c in fs["critical_speeds"]) or "none"
            cr = fs["criterion"]
            rows.append((who, sf, crit, _v(fs["growth_rate"]), _v(fs["e_folding_time"], ".3g"),
                         _v(fs["stable_from"]), _v(cr["S_0"]), _v(cr["S_2"]), _v(cr["critical_speed"])))
    L += _table(["chair", "floor", "critical speeds [m/s]", f"growth at {v_wc:g} m/s [1/s]", "e-folding time [s]",
                 "stable from [m/s]", "S_0 [N m^2]", "S_2 [N m^2 s^2/m^2]", "criterion's speed [m/s]"], rows)
    sf = st["stable_from"]
    L += [""]
    if sf["requested"] is not None:
        L += [f"Requested (`--stable-from {sf['requested']:g}`): hands-off stable from {sf['requested']:g} m/s to "
              f"{st['speeds'][1]:g} m/s on every floor, a constraint of the NLP evaluated {100 * sf['margin']:g} % "
              f"below it: **{'it holds' if sf['holds'] else 'it does NOT hold'}** (stable from "
              f"{_v(sf['lowest_stable_speed'])} m/s).", ""]
        free, cost = st.get("unconstrained"), st.get("cost")
        if free and cost:
            L += ["What it costs, against the same problem without the constraint:", ""]
            L += _table(["floor", "turning effort", "without the constraint", "RMS M_P over the band [N m]",
                         "without the constraint [N m]"],
                        [(k, _v(cost["turning_effort"][k]["design"]), _v(cost["turning_effort"][k]["unconstrained"]),
                          _v(cost["rms_M_P"][k]["design"]), _v(cost["rms_M_P"][k]["unconstrained"]))
                         for k in cost["turning_effort"]])
            L += ["", f"Without the constraint the design is stable only from {_v(free['lowest_stable_speed'])} m/s.",
                  ""]
    else:
        L += ["Not constrained (`--stable-from off`).", ""]
    front = st.get("front") or []
    if front:
        L += ["### Trade-off: turning effort against hands-off stability", "",
              "Each design is the least turning effort with zero straight-line free moment on every floor and "
              "hands-off stability required from the speed in the first column (the epsilon constraint; "
              "continuation from the chosen design); its lowest stable speed is the eigenvalues'.", ""]
        L += _table(["required from [m/s]", "lowest stable speed [m/s]", "turning effort", "per floor", "design"],
                    [(_v(p["requested"]) if not p.get("unconstrained") else "none",
                      _v(p["objectives"]["stable_from"]), _v(p["objectives"]["turning_effort"]),
                      ", ".join(f"{k} {x:.3g}" for k, x in p["turning_effort_per_floor"].items()),
                      ("**chosen** " if p["chosen"] else "")
                      + ", ".join(f"{k} = {x:.4g}" for k, x in p["design"].items())) for p in front])
        L += [""]
    return L


def floors(a: dict) -> list:
    runs = a.get("slopes") or []
    if not runs:
        return []
    L = ["## Floors that are not flat", "",
         "The straight line at the design speed on the accessibility rules' floors (castor_casadi.steady.floors: a "
         "2 % cross-slope falling either way, a 1:12 ramp up) on each surface: the design pushed at the chosen "
         "b_P, the reference chair pushed from behind (b_P = 0). M_P is what the caregiver holds; b_P zero where "
         "they would need none.", ""]
    L += _table(["surface", "floor", "grade [rad]", "cross-slope [rad]", "F_P [N]", "M_P design [N m]",
                 "b_P zero design [m]", "M_P reference [N m]", "b_P zero reference [m]"],
                [(r["surface"], r["floor"], f"{r['grade']:.5f}", f"{r['cross_slope']:.5f}", f"{r['F_P']:.4g}",
                  f"{r['M_P']:+.4g}", _v(r["b_P_zero"]), f"{r['reference_M_P']:+.4g}", _v(r["reference_b_P_zero"]))
                 for r in runs])
    notes = sorted({r["note"] for r in runs if r["note"]})
    return L + [""] + [f"**Note**: {n}." for n in notes] + ([""] if notes else [])


def flutter(a: dict) -> list:
    f = a.get("flutter")
    if not f:
        return []
    if "note" in f:
        return ["## Flutter", "", f"Not analysed: {f['note']}.", ""]
    L = ["## Flutter", "",
         "Each castor with realistic masses, a solid tyre that slips and relaxes and a sprung stem mount "
         "(`castor-casadi stability --tyres realistic --caregiver constraint`: the chair held on its path, as on "
         f"a test rig; docs/stability.md), over 0.1-{f['target']:g} m/s:", ""]
    rows = []
    for who in ("design", "reference"):
        d = f[who]
        speeds = ", ".join(f"{x['speed']:.4f} m/s {x['direction']} ({x['frequency']:.3g} Hz)"
                           for x in d["flutter_speeds"]) or "none"
        rows.append((who, speeds, "< 0.1 (at the range's start)" if d.get("flutters_at_lowest") else _v(d["onset"]),
                     _v(d["c_delta_for_target"], ".3g") if who == "design" else "-"))
    L += _table(["castor", "flutter speeds", "onset [m/s]", f"c_delta for no flutter up to {f['target']:g} m/s "
                 "[N m s/rad]"], rows)
    return L + ["", f"The bearing's own damping is {f['c_delta']:g} N m s/rad (stability/tyres.py).", ""]


def bounds(a: dict) -> list:
    rows = a.get("bounds") or []
    if not rows:
        return []
    L = ["## Bounds and their reasons", "", "Every bound of the problem, derived from the chair (design/bounds.py; "
         "`--bound NAME=LO:HI` overrides any of them):", ""]
    return L + _table(["variable", "side", "value", "reason"],
                      [(b["name"], b["side"], f"{b['value']:.6g}", b["reason"]) for b in rows]) + [""]


def tolerance_verdict(a: dict) -> list:
    tv = a.get("tolerance_verdict")
    if not tv:
        return []
    from .answer import tolerance_line
    ang, lng = tv["tolerances"]["angle"] / DEG, 1e3 * tv["tolerances"]["length"]
    L = ["## Tolerance verdict", "", tolerance_line(tv), "",
         f"{tv['n']} samples (seed {tv['seed']}) of manufacturing error, uniform within ±{ang:.3g}° and "
         f"±{lng:.3g} mm on every modified castor's geometry, each straight line solved exactly:", ""]
    L += _table(["floor", "95 % range of M_P [N m]", "95 % spread ± [N m]", "upright castor pushed at b_P [N m]",
                 "spread larger?"],
                [(sf, f"{tv['range_95'][sf]:.4g}", f"{tv['spread_95'][sf]:.4g}",
                  f"{tv['upright_straight_moment'][sf]:+.4g}", "yes" if tv["exceeds"][sf] else "no")
                 for sf in tv["range_95"]])
    L += ["", f"Adjustments after assembly (each set per chair by least squares over the floors; residual: the "
          f"95 % of |M_P| left, linear; the recommended one solved exactly; target ±{tv['target']:g} N m):", ""]
    rows = []
    for c in tv["candidates"]:
        rng = ", ".join(f"{nm} ±{(1e3 * c['range_95'][nm]) if c['units'][nm] == 'm' else c['range_95'][nm] / DEG:.1f}"
                        f"{' mm' if c['units'][nm] == 'm' else '°'}" for nm in c["parameters"])
        chosen = c["parameters"] == tv["adjustment"]["parameters"]
        rows.append((("**" if chosen else "") + " + ".join(c["parameters"]) + ("** (recommended)" if chosen else ""),
                     rng, f"{c['residual_95_linear']:.3g}"))
    L += _table(["adjust", "range for 95 % of the chairs", "residual 95 % [N m]"], rows)
    adj = tv["adjustment"]
    L += ["", "Recommended, solved exactly: residual " + ", ".join(
        f"{adj['residual_95'][sf]:.3g} N m (95 %), {adj['residual_max'][sf]:.3g} N m (largest) on {sf}"
        for sf in adj["residual_95"]) + ".", ""]
    return L


def occupant(a: dict) -> list:
    rows = a.get("occupant") or []
    if not rows:
        return []
    floors = list(rows[0]["b_P_zero"])
    L = ["## Who sits in the chair", "",
         "The zero-moment push position and M_P at the chosen push position when the occupant changes (exact root "
         "solves; shares chairs: G moves by the least change of the shares, design/occupant.py):", ""]
    L += _table(["change"] + [f"b_P zero {sf} [m] (change)" for sf in floors] + [f"M_P {sf} [N m] (change)"
                                                                              for sf in floors] + ["shares"],
                [(r["name"], *[f"{_v(r['b_P_zero'][sf])} ({_v(r['d_b_P_zero'][sf], '+.3g')})" for sf in floors],
                  *[f"{r['M_P'][sf]:+.3g} ({r['d_M_P'][sf]:+.3g})" for sf in floors],
                  ", ".join(f"{k} {x:.3f}" for k, x in r["shares"].items()) or "-") for r in rows])
    return L + ["", a.get("occupant_sentence", "").capitalize() + ".", ""]


def build_sheet(summary, drawing_paths, folder) -> list:
    from .drawing import build_rows
    L = ["## Build sheet", "", "What the workshop builds to (angles in degrees, lengths in mm, one decimal place; "
         "tolerances and the post-assembly adjustment in the tolerance verdict):", ""]
    many = len(summary.chair.castors) > 1
    for c in summary.modified:
        if many:
            L += [f"Castor {c}:", ""]
        L += _table(["quantity", "value", "symbol"], build_rows(summary.chair, c, summary.swivel))
        L += [""]
    L += [f"Push position b_P (the caregiver's handle): {1000 * summary.b_P:.1f} mm right of the chair's centre.", ""]
    if drawing_paths:
        L += ["Dimensioned drawings: " + ", ".join(f"[{p.name}]({p.relative_to(folder).as_posix()})"
                                                    for p in drawing_paths) + ".", ""]
    return L


def leaves_out(a: dict) -> list:
    lines = a.get("leaves_out") or []
    if not lines:
        return []
    text = "; ".join(lines)                      # its first letter capitalised, the names as they are
    return ["## What the model leaves out", "", text[:1].upper() + text[1:] + ".", ""]
