"""The castors' preferred static orientations (Section II-D, Eq. 11) and start-up energy barriers, on any
chair in load mode "shares".

With the constant-force spring load share m_wc g at its mount D (Section II-B; the thesis: P_f m_wc g) the
potential energy of a castor is ``V(delta) = -share m_wc g z_D(delta) - m_f g z_F - m_w g z_A`` (z down;
the potentials of the castor's own loads, from its component), where z_D(delta) keeps its contact point
on the ground (Eq. 39). Since z_C is z_D plus terms that depend on delta only, z_D(delta) is exact in
closed form. In shares mode the castors are statically independent: each slider carries its constant
force whatever the others do, so each castor has its own potential, preferred orientation and barrier.
The preferred orientation is the global minimum of V over delta (no small-angle or sigma = L_ey = 0
restriction; Eq. 11 is the special case). The start-up barrier is the energy the caregiver must put in to
swing the castor from there to the running orientation of a steady state: the largest rise of V along
the shorter arc between the two. An upright castor (no cant, rake, bank or lateral offset) has a flat
potential: every orientation is preferred, the barrier is 0 (``flat``).

A design is thesis-shaped `Parameters` (the thesis model on the legacy p) or a `castor_casadi.chair.Chair`
(its chair model on the chair's p).
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import casadi as ca
import numpy as np

from .model import chair_model, model
from .parameters import Parameters

#: a castor's potential is flat (an upright swivel axis) when its range over a full turn is at most this,
#: relative to the largest |V| (rounding of the trigonometry is ~1e-15 of it; a cant of 1e-4 rad is ~1e-5)
FLAT_TOL = 1e-12
#: keys of `castor-casadi static --json` for the thesis chair (the fields of StaticOrientation)
JSON_KEYS = ("delta_pref", "l_pref", "V_pref", "delta_run", "barrier", "height_change")


def model_of(design):
    """The model of a design: the thesis model for Parameters, the chair model of a Chair's structure."""
    if isinstance(design, Parameters):
        return model()
    structure = getattr(design, "structure", None)
    if structure is None:
        raise TypeError(f"static: expected Parameters or a Chair, got {type(design).__name__}")
    if structure.load_mode != "shares":
        raise ValueError(f"chair {design.name}: load mode {structure.load_mode!r}; the static orientation "
                         "per castor needs load mode 'shares' (constant slider loads: the castors are then "
                         "statically independent)")
    return chair_model(structure)


@functools.lru_cache(maxsize=None)
def castor_potentials(m) -> dict:
    """castor -> {"potential": (delta, p) -> (V, dV/ddelta, z_D, l) with that castor's contact constraint
    satisfied exactly (the other castors and the chair at rest at zero), "stationary": Newton on dV = 0,
    "inputs": the indices of the p entries these depend on (the castor's own geometry, masses and load
    share: a castor's statics are independent of the others')}."""
    n_q = m.q.numel()
    q_names, lam = m.layouts["q"], m.layouts["lambda"]
    out = {}
    for castor in m.castors:
        part = m.system[castor]
        V_of = ca.Function("V", [m.q, m.p], [sum(F.potential for F in part.forces if F.potential is not None)])
        l_of = ca.Function("l", [m.q, m.p], [part["l"]])
        delta, p = ca.SX.sym("delta"), m.p
        i_delta, i_z = q_names.index(m.name("delta", castor)), q_names.index(m.name("z_D", castor))
        q_star = ca.vertcat(*[delta if i == i_delta else 0 for i in range(n_q)])
        C_normal = m["C"](q_star, ca.SX.zeros(n_q), p)[lam.index(m.name("normal", castor))]
        z_D = C_normal                     # C_normal = r_C . n = -z_C, and z_C is z_D (= 0 here) + f(delta)
        q = ca.vertcat(*[z_D if i == i_z else q_star[i] for i in range(n_q)])
        V = V_of(q, p)
        fun = ca.Function("potential", [delta, p], [V, ca.jacobian(V, delta), z_D, l_of(q, p)],
                          ["delta", "p"], ["V", "dV", "z_D", "l"])
        dV = ca.Function("dV", [delta, p], [ca.jacobian(V, delta)])
        newton = ca.rootfinder("preferred_newton", "newton", dV, {"abstol": 1e-13})
        used = ca.which_depends(ca.vertcat(V, z_D, ca.vec(l_of(q, p))), p, 1, False)
        out[castor] = {"potential": fun, "stationary": newton, "inputs": tuple(int(i) for i in np.flatnonzero(used))}
    return out


def potential_functions() -> dict:
    """The thesis chair's castor: {"potential", "stationary"} of `castor_potentials`."""
    return castor_potentials(model())["f1"]


def _castor(m, castor):
    if castor is None:
        if len(m.castors) != 1:
            raise ValueError(f"the chair has {len(m.castors)} castors ({', '.join(m.castors)}): name one")
        return m.castors[0]
    if castor not in m.castors:
        raise KeyError(f"castor {castor!r} is not in this chair; castors: {', '.join(m.castors)}")
    return castor


@dataclass(frozen=True)
class StaticOrientation:
    delta_pref: float            # rad, minimum of V
    l_pref: tuple                # rolling direction l at delta_pref, B components
    V_pref: float                # J
    delta_run: float             # rad, running orientation used for the barrier
    barrier: float               # J, energy to swing from delta_pref to delta_run
    height_change: float         # m, max - min of the height of D over a full swivel turn
    flat: bool = False           # V is flat over the turn (FLAT_TOL): every orientation is preferred
    castor: str = "f1"           # the castor's name

    def as_json(self) -> dict:
        """The thesis keys (JSON_KEYS)."""
        return {k: getattr(self, k) for k in JSON_KEYS}


def potential_inputs(params, castor: str | None = None) -> tuple:
    """The indices of the entries of ``params.to_vector()`` a castor's potential and preferred orientation
    depend on (`castor_potentials`): equal there, equal results."""
    m = model_of(params)
    return castor_potentials(m)[_castor(m, castor)]["inputs"]


def potential(params, delta, castor: str | None = None) -> dict:
    """V, dV/ddelta, z_D and l of a castor (default: the only one) at the swivel angles ``delta``."""
    m = model_of(params)
    f = castor_potentials(m)[_castor(m, castor)]["potential"]
    d = np.atleast_1d(np.asarray(delta, float))
    out = f.map(d.size)(d[None, :], np.asarray(params.to_vector(), float))
    return {k: v.full() for k, v in zip(("V", "dV", "z_D", "l"), out)}


def preferred_orientation(params, delta_run: float = 0.0, samples: int = 721,
                          castor: str | None = None) -> StaticOrientation:
    """Global minimum of a castor's V(delta) (sampled, then Newton on dV/ddelta = 0) and the barrier to
    delta_run. ``castor``: its name (default: the only castor)."""
    m = model_of(params)
    castor = _castor(m, castor)
    grid = np.linspace(-math.pi, math.pi, samples)
    pot = potential(params, grid, castor)
    V = pot["V"].ravel()
    i = int(np.argmin(V))
    p = np.asarray(params.to_vector(), float)
    flat = bool(np.ptp(V) <= FLAT_TOL * max(1.0, float(np.max(np.abs(V)))))
    try:
        d = float(castor_potentials(m)[castor]["stationary"](grid[i], p))
    except RuntimeError:
        d = grid[i]
    if flat or not abs(d - grid[i]) <= 2 * (grid[1] - grid[0]):
        d = grid[i]                                # flat potential (upright axis): keep the sample
    d = (d + math.pi) % (2 * math.pi) - math.pi
    here = potential(params, [d], castor)
    V_pref = float(here["V"][0, 0])
    arc = (delta_run - d + math.pi) % (2 * math.pi) - math.pi
    path = d + np.linspace(0.0, arc, 401)
    barrier = float(np.max(potential(params, path, castor)["V"]) - V_pref)
    z_D = pot["z_D"].ravel()
    return StaticOrientation(delta_pref=d, l_pref=tuple(here["l"][:, 0]), V_pref=V_pref, delta_run=delta_run,
                             barrier=max(barrier, 0.0), height_change=float(z_D.max() - z_D.min()), flat=flat,
                             castor=castor)


@dataclass(frozen=True)
class Statics:
    """Every castor's `StaticOrientation` of a design (thesis Parameters or a Chair), with the running
    orientations of its steady state at ``curvature`` (1/m)."""
    design: object
    curvature: float
    castors: tuple

    def as_json(self) -> dict:
        """Thesis Parameters: the thesis keys (JSON_KEYS). A chair: ``chair`` and ``castors`` (one object
        per castor: name, JSON_KEYS, flat), with the thesis keys at the top level for one castor."""
        if isinstance(self.design, Parameters):
            return self.castors[0].as_json()
        castors = [{"name": s.castor, **s.as_json(), "flat": s.flat} for s in self.castors]
        top = self.castors[0].as_json() if len(self.castors) == 1 else {}
        return top | {"chair": self.design.name, "castors": castors}


def statics(design, curvature: float = 0.0) -> Statics:
    """`preferred_orientations` of every castor of ``design`` (a built-in name, a chair file, a Chair or
    thesis Parameters), each castor's running orientation its swivel angle in the exact steady state at
    ``curvature`` (castor_casadi.steady). A chair in load mode "springs" is refused before anything is
    solved."""
    from .chair import as_design
    from .steady import solve
    design = as_design(design)
    model_of(design)
    state = solve(design, kappa=curvature)
    return Statics(design, curvature, tuple(preferred_orientations(design, {c.name: c.delta for c in state.castors})))


def preferred_orientations(params, delta_run=None, samples: int = 721) -> list[StaticOrientation]:
    """`preferred_orientation` of every castor of a design, in the chair's order. ``delta_run``: castor
    name -> running orientation (default 0 for each)."""
    m = model_of(params)
    runs = {} if delta_run is None else dict(delta_run)
    unknown = set(runs) - set(m.castors)
    if unknown:
        raise KeyError(f"delta_run for {', '.join(sorted(unknown))}: not castors of this chair "
                       f"({', '.join(m.castors)})")
    return [preferred_orientation(params, runs.get(c, 0.0), samples, c) for c in m.castors]
