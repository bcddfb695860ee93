"""Bounds that are physical for the chair at hand: each derived from the chair, with the rule printed as its
reason (docs/optimiser.md, "Buildable geometry"); ``--bound NAME=LO:HI`` overrides any of them.

Per castor (its wheel radius r_w and the chair's own castor: trail L_ex0, lateral trail L_ey0, stem L_df0):

* cant phi_x and rake phi_y: |angle| <= 0.2 rad (11.5 deg): a castor housing (head tube) welded or clamped at
  up to that angle from the vertical; beyond it the head tube's bearing carries the chair's load at a slant
  and the fork's swing leaves the frame's envelope (the thesis's own search range, Section VII);
* bank sigma: |sigma| <= 0.2 rad: an axle set at that angle in the fork (a cranked leg or an angled axle
  plate); beyond it the tyre runs on its shoulder;
* trail L_ex in [0.1 r_w, r_w]: a shorter fork offset leaves the castor barely trailing (its swivel mode
  -v/L_ex slows and its flutter speed falls with it, docs/stability.md); a longer one swings the wheel
  outside a circle of radius 2 r_w about the stem, the room a castor housing of this wheel size has;
* lateral trail |L_ey| <= r_w / 2: an offset fork (one-legged or cranked) can put the wheel's plane half its
  radius beside the stem axis before the leg must reach round the tyre;
* stem L_df in [L_df0 - 0.02 m, L_df0 + 0.02 m]: the stem sets the height of the castor's connection D above
  the floor (r_w + L_df for an upright castor), which the chair's frame fixes at its own castor's; 20 mm is
  what a spacer or a shorter head tube takes up (more tilts the seat by more than 20 mm over the wheelbase);

each range widened to contain the chair's own value (the chair's castor fits its chair). The push position:
the caregiver stands outside the outermost fixed wheel, b_P >= b + its tyre's half width + a clearance
(default 0.07 m, the caregiver's hip beside the tyre), up to the bar's end. The wheel's clearance under
the frame over a swivel turn is its own block (blocks/clearance.py).
"""
from __future__ import annotations

import math

ANGLE_LIMIT = 0.2          # rad
TRAIL_MIN, TRAIL_MAX = 0.1, 1.0          # x r_w
LATERAL_MAX = 0.5                        # x r_w
STEM_RANGE = 0.02                        # m about the chair's own stem
#: the width of the outermost fixed wheel's tyre (m) when the request gives none: a 24 x 1 in (25-540)
#: manual wheelchair tyre
TYRE_WIDTH = 0.025
RULES = {
    "phi_x": "cant: a castor housing (head tube) welded or clamped at up to 0.2 rad (11.5 deg) from the vertical "
             "across the chair; beyond it the head tube's bearing carries the load at a slant and the fork's swing "
             "leaves the frame's envelope",
    "phi_y": "rake: a castor housing (head tube) welded or clamped at up to 0.2 rad (11.5 deg) from the vertical "
             "along the chair; beyond it the head tube's bearing carries the load at a slant and the fork's swing "
             "leaves the frame's envelope",
    "sigma": "bank: an axle set at up to 0.2 rad (11.5 deg) in the fork (a cranked leg or an angled axle plate); "
             "beyond it the tyre runs on its shoulder",
    "L_ex": "trail: from a tenth of the wheel radius (shorter, the castor barely trails and its flutter speed "
            "falls) to the wheel radius (longer, the wheel swings outside a circle of 2 r_w about the stem, the "
            "room a castor housing of this wheel size has)",
    "L_ey": "lateral trail: up to half the wheel radius beside the stem axis, what an offset (one-legged or "
            "cranked) fork reaches before its leg must reach round the tyre",
    "L_df": "stem length: it sets the height of the castor's connection D above the floor, which the chair's frame "
            "fixes at its own castor's; within 20 mm of the chair's own stem (a spacer or a shorter head tube)",
}


def castor_bounds(chair, name: str) -> dict:
    """param -> (lo, hi, reason) of castor ``name``'s buildable geometry (module docstring), each range
    containing the chair's own value; the reason names the numbers."""
    c = chair.component(name)
    r = c.r_w
    rules = {
        "phi_x": (-ANGLE_LIMIT, ANGLE_LIMIT, ""),
        "phi_y": (-ANGLE_LIMIT, ANGLE_LIMIT, ""),
        "sigma": (-ANGLE_LIMIT, ANGLE_LIMIT, ""),
        "L_ex": (TRAIL_MIN * r, TRAIL_MAX * r, f"r_w = {1000 * r:.1f} mm"),
        "L_ey": (-LATERAL_MAX * r, LATERAL_MAX * r, f"r_w = {1000 * r:.1f} mm"),
        "L_df": (max(c.L_df - STEM_RANGE, 0.005), c.L_df + STEM_RANGE,
                 f"its stem L_df0 = {1000 * c.L_df:.1f} mm, D {1000 * (r + c.L_df):.0f} mm above the floor when "
                 f"upright; 20 mm over its wheelbase {abs(c.a_f - _axle(chair)):.3g} m tilts the seat by "
                 f"{math.degrees(math.atan2(STEM_RANGE, max(abs(c.a_f - _axle(chair)), 1e-3))):.1f} deg"),
    }
    out = {}
    for param, (lo, hi, numbers) in rules.items():
        own = getattr(c, param)
        lo2, hi2 = (min(lo, own), max(hi, own)) if param != "L_ex" or own > 0 else (lo, hi)   # a trail stays > 0
        unit = "rad" if param in ("phi_x", "phi_y", "sigma") else "m"
        widened = f"; widened to the chair's own {own:g} {unit}" if (lo2, hi2) != (lo, hi) else ""
        text = (f"{RULES[param]} ({', '.join(x for x in (numbers, f'{lo2:.4g} .. {hi2:.4g} {unit}') if x)}{widened}; "
                "physical limit)")
        out[param] = (float(lo2), float(hi2), text)
    return out


def _axle(chair) -> float:
    return chair.wheels[0].a if chair.wheels else 0.0


def outermost_wheel(chair):
    """The fixed wheel farthest to the right (largest b): the caregiver stands outside it."""
    return max(chair.wheels, key=lambda w: w.b)


def push_lower(chair, clearance: float, tyre_width: float) -> tuple:
    """(the least push position b_P, m, and its reason): outside the outermost fixed wheel's tyre."""
    w = outermost_wheel(chair)
    lo = w.b + 0.5 * tyre_width + clearance
    return lo, (f"the caregiver stands beside the chair, outside its outermost wheel {w.name}: b_P >= b + tyre half "
                f"width + clearance = {w.b:.4g} + {0.5 * tyre_width:.4g} + {clearance:.4g} = {lo:.4g} m (--tyre-width, "
                "--clearance)")
