"""Who sits in the chair: the sensitivity of a design's straight line to its occupant (docs/design_report.md,
"Occupant").

The changes (`CHANGES`): the total mass +-20 % (m_wc and the yaw inertia I_B3_G scaled together), the centre of
mass G 5 cm forward and back, 3 cm to the right and left. On each floor the report gives, exactly (root
solves), the zero-moment push position b_P zero = M'_-P / F_P (Eq. 22) and the free moment M_P at the chosen
push position, and their changes; `derivatives` gives the same per unit of each change by the implicit
function theorem (tests compare it with finite differences).

How G moves: in springs mode a_G, b_G are the chair's and the loads follow from the springs. In shares mode
(the thesis's model) G is where the shares put it (Eq. 8 generalised: a_G = sum of share * a, b_G = sum of
share * b over the castors' connections and the wheels' hubs), so a shift of G is a change of the shares:
the least change (least squares) that keeps their sum 1 and puts G at its new place. On a three-wheeler that
change is unique: G 5 cm forward moves 0.05 / a_f of the weight onto the castor.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..chair import Castor

#: (name, kind, delta in SI: a fraction of the mass or metres of G)
CHANGES = (("mass +20 %", "mass", 0.2), ("mass -20 %", "mass", -0.2),
           ("G 5 cm forward", "a_G", 0.05), ("G 5 cm back", "a_G", -0.05),
           ("G 3 cm right", "b_G", 0.03), ("G 3 cm left", "b_G", -0.03))


def _points(chair):
    return [((c.a_f, c.b_f) if isinstance(c, Castor) else (c.a, c.b)) for c in chair.components]


def direction(chair, kind: str) -> dict:
    """p entry -> its change per unit of ``kind`` ("mass": per unit fraction of the mass; "a_G", "b_G": per m
    of G's shift)."""
    if kind == "mass":
        return {"m_wc": chair.body.m_wc, "I_B3_G": chair.body.I_B3_G}
    if chair.load_mode != "shares":
        return {kind: 1.0}
    pts = np.array(_points(chair), float)
    A = np.vstack([np.ones(len(pts)), pts[:, 0], pts[:, 1]])
    rhs = np.array([0.0, 1.0 if kind == "a_G" else 0.0, 1.0 if kind == "b_G" else 0.0])
    ds = np.linalg.pinv(A) @ rhs
    return {f"{c.name}.share": float(d) for c, d in zip(chair.components, ds)}


def changed(chair, kind: str, delta: float):
    """The chair with its occupant changed by ``delta`` of ``kind`` (exactly: the map is linear)."""
    values = chair.values()
    d = direction(chair, kind)
    if kind == "mass":
        return chair.with_(**{k: values[k] * (1 + delta) for k in d})
    return chair.with_(**{k: values[k] + delta * v for k, v in d.items()})


def _straight(chair, surface, b_P, swivel):
    from . import steady
    s = steady.solve(chair.on(surface).with_(b_P=b_P), 0.0, branch="trailing", swivel=swivel)
    return s.b_P, s.M_P, s.F_P, s.M_prime_P


@dataclass(frozen=True)
class OccupantChange:
    name: str
    kind: str
    delta: float
    b_P_zero: dict          # floor -> m
    M_P: dict               # floor -> N m at the chosen b_P
    d_b_P_zero: dict        # floor -> change against the design's own occupant, m
    d_M_P: dict             # floor -> change, N m
    shares: dict            # shares mode: support -> its share after the change

    def as_json(self) -> dict:
        return {"name": self.name, "kind": self.kind, "delta": self.delta, "b_P_zero": self.b_P_zero,
                "M_P": self.M_P, "d_b_P_zero": self.d_b_P_zero, "d_M_P": self.d_M_P, "shares": self.shares}


def sensitivity(chair, surfaces=("hard", "carpet"), swivel: str = "multibody") -> list[OccupantChange]:
    """Every change of `CHANGES` on every floor (module docstring); ``chair`` is the design, its b_P the
    chosen push position."""
    b = chair.body.b_P
    base = {sf: _straight(chair, sf, b, swivel) for sf in surfaces}
    out = []
    for name, kind, delta in CHANGES:
        ch = changed(chair, kind, delta)
        new = {sf: _straight(ch, sf, b, swivel) for sf in surfaces}
        shares = {c.name: c.support.fraction for c in ch.components} if ch.load_mode == "shares" else {}
        out.append(OccupantChange(
            name, kind, delta, {sf: new[sf][0] for sf in surfaces}, {sf: new[sf][1] for sf in surfaces},
            {sf: _diff(new[sf][0], base[sf][0]) for sf in surfaces},
            {sf: new[sf][1] - base[sf][1] for sf in surfaces}, shares))
    return out


def _diff(a, b):
    return None if a is None or b is None else a - b


def derivatives(chair, kind: str, surface: str, swivel: str = "multibody") -> dict:
    """d(b_P zero)/d(change) (m per unit) and dM_P/d(change) at the chosen b_P (N m per unit) on ``surface``,
    exact: the implicit function theorem on the steady residual along `direction`."""
    from .tolerance import gradient
    ch = chair.on(surface)
    d = direction(ch, kind)
    names = list(d)
    g0 = gradient(ch.with_(b_P=0.0), 0.0, names, swivel)         # dM'_P/dp
    g1 = gradient(ch.with_(b_P=1.0), 0.0, names, swivel)         # dM'_P/dp + dF_P/dp
    dM = sum(g0[n] * v for n, v in d.items())
    dF = sum((g1[n] - g0[n]) * v for n, v in d.items())
    _, M_P, F_P, M_prime = _straight(chair, surface, chair.body.b_P, swivel)
    return {"b_P_zero": (-dM * F_P + M_prime * dF) / F_P ** 2 if F_P else math.nan,
            "M_P": dM + chair.body.b_P * dF}


def sentence(changes: list, surfaces) -> str:
    """One sentence: the largest move of the zero-moment push position and of M_P among the changes."""
    def worst(key):
        return max(((abs(getattr(c, key)[sf] or 0.0), c, sf) for c in changes for sf in surfaces),
                   key=lambda t: t[0])
    _, cb, sb = worst("d_b_P_zero")
    _, cm, sm = worst("d_M_P")
    return (f"the zero-moment push position moves most with {cb.name} ({100 * cb.d_b_P_zero[sb]:+.1f} cm on {sb}), "
            f"and M_P at the chosen push position changes most with {cm.name} ({cm.d_M_P[sm]:+.2f} N m on {sm})")
