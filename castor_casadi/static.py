"""The castor's preferred static orientation (Section II-D, Eq. 11) and the start-up energy barrier.

With the constant-force spring load P_f m_wc g at D (Section II-B) the potential energy of the castor is
``V(delta) = -P_f m_wc g z_D(delta) - m_f g z_F - m_w g z_A`` (z down), where z_D(delta) keeps the contact
point on the ground (Eq. 39). Since z_C is z_D plus terms that depend on delta only, z_D(delta) is exact in
closed form. The preferred orientation is the global minimum of V over delta (no small-angle or
sigma = L_ey = 0 restriction; Eq. 11 is the special case). The start-up barrier is the energy the caregiver
must put in to swing the castor from there to the running orientation of a steady state: the largest rise
of V along the shorter arc between the two.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from .model import model
from .parameters import Parameters


@functools.lru_cache(maxsize=None)
def potential_functions() -> dict:
    """V: (delta, p) -> (V, dV/ddelta, z_D, l) with the contact constraint satisfied exactly."""
    m = model()
    delta, p = ca.SX.sym("delta"), m.p
    q_star = ca.vertcat(0, 0, 0, 0, delta, 0)
    z_C = -m["C"](q_star, ca.SX.zeros(6), p)[0]               # C_normal = r_C . n = -z_C
    z_D = -z_C                                                 # z_C is z_D (= 0 here) + f(delta)
    q = ca.vertcat(0, 0, 0, 0, delta, z_D)
    _, V = m["energy"](q, ca.SX.zeros(6), p)
    l = ca.Function("l", [m.q, m.p], [m.kin.l])(q, p)
    fun = ca.Function("potential", [delta, p], [V, ca.jacobian(V, delta), z_D, l],
                      ["delta", "p"], ["V", "dV", "z_D", "l"])
    dV = ca.Function("dV", [delta, p], [ca.jacobian(V, delta)])
    newton = ca.rootfinder("preferred_newton", "newton", dV, {"abstol": 1e-13})
    return {"potential": fun, "stationary": newton}


@dataclass(frozen=True)
class StaticOrientation:
    delta_pref: float            # rad, minimum of V
    l_pref: tuple                # rolling direction l at delta_pref, B components
    V_pref: float                # J
    delta_run: float             # rad, running orientation used for the barrier
    barrier: float               # J, energy to swing from delta_pref to delta_run
    height_change: float         # m, max - min of the height of D over a full swivel turn


def potential(params: Parameters, delta):
    f = potential_functions()["potential"]
    d = np.atleast_1d(np.asarray(delta, float))
    out = f.map(d.size)(d[None, :], params.to_vector())
    return {k: v.full() for k, v in zip(("V", "dV", "z_D", "l"), out)}


def preferred_orientation(params: Parameters, delta_run: float = 0.0, samples: int = 721) -> StaticOrientation:
    """Global minimum of V(delta) (sampled, then Newton on dV/ddelta = 0) and the barrier to delta_run."""
    grid = np.linspace(-math.pi, math.pi, samples)
    pot = potential(params, grid)
    V = pot["V"].ravel()
    i = int(np.argmin(V))
    p = params.to_vector()
    try:
        d = float(potential_functions()["stationary"](grid[i], p))
    except RuntimeError:
        d = grid[i]
    if not abs(d - grid[i]) <= 2 * (grid[1] - grid[0]):
        d = grid[i]                                # flat potential (upright axis): keep the sample
    d = (d + math.pi) % (2 * math.pi) - math.pi
    here = potential(params, [d])
    V_pref = float(here["V"][0, 0])
    arc = (delta_run - d + math.pi) % (2 * math.pi) - math.pi
    path = d + np.linspace(0.0, arc, 401)
    barrier = float(np.max(potential(params, path)["V"]) - V_pref)
    z_D = pot["z_D"].ravel()
    return StaticOrientation(delta_pref=d, l_pref=tuple(here["l"][:, 0]), V_pref=V_pref, delta_run=delta_run,
                             barrier=max(barrier, 0.0), height_change=float(z_D.max() - z_D.min()))
