"""Statics of a design over a swivel turn, and the normal trail (design quantities, no scenario).

`static_function` gives z_D(delta), V(delta) and dV/ddelta in static contact (Section II-D);
`normal_trail_function` the moment arm T_n of the lateral contact force about the swivel axis.
"""
from __future__ import annotations

import functools

import casadi as ca
import numpy as np

from ..parameters import P_NAMES, Parameters


def swivel_grid(n: int) -> np.ndarray:
    """The sampled swivel turn: n angles 2 pi j / n (rad)."""
    return 2 * np.pi * np.arange(n) / n


@functools.lru_cache(maxsize=None)
def normal_trail_function() -> ca.Function:
    """(delta, p) -> T_n, the normal trail (m): the moment arm (t x (r_C - r_D)) . d3 of the lateral
    contact force F_t about the swivel axis, positive when the contact point trails the axis. For
    phi_x = sigma = L_ey = 0 at delta = 0 it is L_ex + r_w sin(phi_y). z_D, x_B, y_B cancel in r_C - r_D
    and are set to 0."""
    from ..model import model               # the symbolic model: imported only when a Function is built
    m = model("constraint", "exact", "tmt")
    k = m.kin
    T_n = ca.dot(ca.cross(k.t, k.r_C - k.r_D), k.d3)
    delta = ca.SX.sym("delta")
    f = ca.Function("T_n", [m.q, m.p], [T_n])
    return ca.Function("normal_trail", [delta, m.p], [f(ca.vertcat(0, 0, 0, 0, delta, 0), m.p)],
                       ["delta", "p"], ["T_n"], {"cse": True})


def normal_trail(params: Parameters, delta: float) -> float:
    """The normal trail T_n (m) of a design at swivel angle delta (rad); see `normal_trail_function`."""
    return float(normal_trail_function()(delta, params.to_vector()))


@functools.lru_cache(maxsize=None)
def static_function() -> ca.Function:
    """(delta, p) -> (z_D, V, dV/ddelta) in static contact (Section II-D).

    The contact constraint (Eq. 39) is affine in z_D (z_D moves D, and with it the whole castor,
    vertically), so z_D(delta) = -C(delta, 0) / (dC/dz_D) is exact; V = the model's potential energy
    (-P_f m_wc g z_D for the massless castor of Table II, plus fork and wheel weights) at that z_D."""
    from ..layout import Q
    from ..model import model
    m = model("constraint", "exact", "tmt")
    delta, z, p = ca.SX.sym("delta"), ca.SX.sym("z_D"), ca.SX.sym("p", len(P_NAMES))
    q = ca.vertcat(0, 0, 0, 0, delta, z)
    C = m["C"](q, ca.SX.zeros(len(Q)), p)[0]
    dC = ca.jacobian(C, z)
    if ca.depends_on(dC, z):
        raise RuntimeError("the contact constraint is not affine in z_D; z_D(delta) needs a root solve")
    z_D = -ca.substitute(C, z, 0) / dC
    V = m["energy"](ca.vertcat(0, 0, 0, 0, delta, z_D), ca.SX.zeros(len(Q)), p)[1]
    return ca.Function("static_contact", [delta, p], [z_D, V, ca.jacobian(V, delta)],
                       ["delta", "p"], ["z_D", "V", "dV_ddelta"], {"cse": True})


def static_profile(params: Parameters, n: int = 360) -> dict:
    """z_D(delta) and V(delta) over a swivel turn (n samples), the preferred orientation (the delta of
    least V in [0, 2 pi), refined by a parabola through the best sample and its neighbours; None when V
    is flat: an upright castor has no preferred orientation) and the start-up barrier max V - min V (J)."""
    grid = swivel_grid(n)
    f = static_function().map(n)
    z, V, dV = (np.asarray(a.full()).ravel() for a in f(grid[None, :], params.to_vector()))
    pref = None
    if V.max() - V.min() > 1e-9 * params.m_wc * params.g:
        i = int(np.argmin(V))
        v0, v1, v2 = V[i - 1], V[i], V[(i + 1) % n]
        curv = v0 - 2 * v1 + v2
        step = 0.5 * (v0 - v2) / curv if curv > 0 else 0.0
        pref = float((grid[i] + step * 2 * np.pi / n) % (2 * np.pi))
    return {"delta": grid, "z_D": z, "V": V, "dV": dV, "preferred": pref, "dz_D": float(z.max() - z.min()),
            "barrier": float(V.max() - V.min())}
