"""The steady state of a chair whose castors slip or give (issue 20: a tyre with a finite cornering stiffness
C_alpha, a mount on a lateral spring k_lat): every castor's slip angle and mount slide beside the rigid
castors' outputs.

Route (`target` marks such a chair ``compliant``; `solve.solve` and `sweep.sweep` call `state` per point):
the rigid castors' steady state of ``chair.without_compliances()`` (the compiled kernels, on ``branch``),
then Newton's method on the compliant constraint-mode model's own equations from there
(`castor_casadi.stability.linear`'s operating point: per compliant castor its delta, z_D, theta_dot,
y_D and the relaxing tyre's force such that its contact and rolling rows hold and nothing accelerates). At
the steady state a relaxing tyre's force has relaxed to the slipping tyre's, F_t = -C_alpha sin(alpha), so
sigma_r does not change it. Every output of the rigid result is then the compliant state's: the castors'
angles, forces and points, F_P and M'_P, the axle's lateral force, the flags, and per castor

- ``alpha`` (rad): the slip angle of the velocity of the geometric contact point r_C against the rolling
  direction l (sin(alpha) = v_C . t / |v_C|, docs/conventions.md), 0 for a tyre that does not slip;
- ``y_D`` (m): the mount's slide along b2 (the spring carries k_lat y_D), 0 for a rigid mount;
- ``eigenvalue`` of a compliant castor: the largest real part of the eigenvalues of its own states (swivel,
  mount, tyre) in the chair held on its path (``castor-casadi stability --caregiver constraint``), where the
  rigid castor's first-order d delta_dot / d delta no longer exists; the point is flagged ``unstable`` where
  it is >= 0 (the castor flutters or diverges).

``residual``: the max-norm of the compliant model's constraint rows and of its Eq. 48 rows over m_wc g
with the accelerations of uniform rotation (the rigid residual's definition, on the compliant model).
Load mode "springs", the term split, the small-angle comparison and Eq. 23 are the rigid castors' only
(`check_options`).
"""
from __future__ import annotations

import dataclasses
import functools

import casadi as ca
import numpy as np

from .checks import FLAGS, warning_texts
from . import flags as plausibility
from .equations import CHAIR_RATES, COMPLIANT_KEYS
from .results import chair_warnings
from .roles import Roles

#: the per-castor outputs of `_outputs`, in its rows
_CASTOR_ROWS = ("delta", "z_D", "theta_dot", "F_t", "F_l", "F_n", "z_F", "x_C", "y_C", "z_D_N") + COMPLIANT_KEYS
_CHAIR_ROWS = ("F_P", "M_prime_P", "F_rear_lateral", "residual")
#: what the compliant route does not solve (the rigid castors' options), for `check_options`
REFUSAL = ("castors that slip or give (C_alpha, k_lat) are solved with every castor's multibody swivel row and "
           "without the term split or the small-angle comparison (those are the rigid castors': solve "
           "chair.without_compliances() for them)")


def check_options(name: str, load_mode: str, swivel: tuple, terms: bool) -> None:
    """Refuse what the compliant route does not solve, in one line naming the chair."""
    if load_mode != "shares":
        raise ValueError(f"chair {name}: castors that slip or give (C_alpha, k_lat) in load mode {load_mode!r} "
                         "are not solved (the refinement holds the chair's pose); allowed: load mode 'shares'")
    if terms or any(s != "multibody" for s in swivel):
        raise ValueError(f"chair {name}: {REFUSAL}")


def _linearisation(structure):
    from ..stability.linear import linearisation
    return linearisation(structure, "constraint")


@functools.lru_cache(maxsize=None)
def _outputs(structure) -> ca.Function:
    """(q, qd, p) -> (the castors' _CASTOR_ROWS x castors, the chair's _CHAIR_ROWS) of the constraint-mode
    model of ``structure`` at a steady state."""
    m = _linearisation(structure).model
    q, qd, p = m.q, m.qd, m.p
    Lq, Ll, R = m.layouts["q"], m.layouts["lambda"], Roles.of(m)
    lam = {n: m.lam[i] for i, n in enumerate(Ll.names)}
    reactions = dict(zip(m.layouts["reactions"].names, ca.vertsplit(m.reaction_expr)))
    qdd = ca.SX.zeros(q.numel())                   # uniform rotation: the chair's; nothing else accelerates
    ix, iy, iz = (Lq.index(n) for n in CHAIR_RATES)
    qdd[ix], qdd[iy] = -qd[iz] * qd[iy], qd[iz] * qd[ix]
    weight = R.chair(p, "m_wc") * R.chair(p, "g")
    eom = (m.M_bar @ qdd + m.C_q.T @ m.lam - m.f) / weight
    C = ca.vertcat(m.C_h, m.C_nh)
    residual = ca.fmax(ca.mmax(ca.fabs(C)), ca.mmax(ca.fabs(eom)))
    r_C, r_D, r_F, _ = m["castor_points"](q, p)
    castors = []
    for i, c in enumerate(m.castors):
        part = m.system[c]
        delta = q[Lq.index(m.name("delta", c))]
        y_D = f"y_D{m.binding.suffix(c)}"
        rows = {"delta": ca.atan2(ca.sin(delta), ca.cos(delta)), "z_D": q[Lq.index(m.name("z_D", c))],
                "theta_dot": qd[Lq.index(m.name("theta", c))], "F_t": reactions[m.name("F_t", c)],
                "F_l": m.F_l[i] - lam[m.name("longitudinal", c)], "F_n": -lam[m.name("normal", c)],
                "z_F": r_F[2, i], "x_C": r_C[0, i], "y_C": r_C[1, i], "z_D_N": r_D[2, i],
                "alpha": part.outputs.get("alpha", 0), "y_D": q[Lq.index(y_D)] if y_D in Lq else 0}
        castors.append(ca.vertcat(*(rows[k] for k in _CASTOR_ROWS)))
    chair = ca.vertcat(reactions["F_P"], reactions["M_prime_P"], -lam["B_tangent"], residual)
    return ca.Function("steady_compliant_outputs", [q, qd, p], [ca.horzcat(*castors), chair], {"cse": True})


@functools.lru_cache(maxsize=None)
def _flags(castors: tuple, positions: tuple) -> ca.Function:
    """(per castor z_D_N, z_F, F_n, F_t, x_C, y_C; kappa, mu, F_P) -> (each castor's flags, the chair's): the
    plausibility flags of the kernels (flags.py) at a compliant state."""
    x = ca.SX.sym("x", 6, len(castors))
    kappa, mu, F_P = (ca.SX.sym(n) for n in ("kappa", "mu", "F_P"))
    out = plausibility.outputs({c: tuple(x[k, i] for k in range(6)) for i, c in enumerate(castors)},
                               list(positions), kappa, mu, F_P)
    return ca.Function("steady_compliant_flags", [x, kappa, mu, F_P],
                       [ca.vertcat(*(out[f"{c}.flags"] for c in castors)), out["flags"]])


def _growth(lm, labels: dict, castor: str) -> float:
    """The largest real part (1/s) of the eigenvalues of ``castor``'s own states in linear model ``lm``."""
    own = [i for i, s in enumerate(lm.states) if labels.get(s, "").partition(" ")[2] == castor]
    return float(np.linalg.eigvals(lm.A[np.ix_(own, own)]).real.max())


def state(t, rigid, chair=None):
    """The compliant steady state of target ``t`` (``t.source``, or ``chair`` where a sweep varies its
    parameters) from the rigid castors' verified state ``rigid`` (steady.ChairSteadyState) at its kappa and
    v_wc; a ChairSteadyState with every output the compliant state's (see the module docstring)."""
    from ..stability.linearise import LinearisationError
    from .solve import SteadyStateError
    chair = t.source if chair is None else chair
    lin = _linearisation(chair.structure)
    try:
        op = lin.operating_point(chair, rigid.v_wc, rigid.kappa, rigid=rigid)
        lm = lin.linearisation.at(op.q0, op.qd0, op.p)
    except LinearisationError as exc:
        raise SteadyStateError(f"steady state of {t.name} with its castors' compliances (kappa = {rigid.kappa!r} "
                               f"1/m, v_wc = {rigid.v_wc!r} m/s): {exc}") from None
    per, whole = (np.asarray(v, float) for v in _outputs(chair.structure)(op.q0, op.qd0, op.p))
    chair_values = dict(zip(_CHAIR_ROWS, whole.ravel().tolist()))
    castors = []
    for i, c in enumerate(rigid.castors):
        e = dict(zip(_CASTOR_ROWS, per[:, i].tolist()))
        if not lin.compliances[c.name].rigid:
            e["eigenvalue"] = _growth(lm, lin.labels, c.name)
        eig = e.get("eigenvalue", c.eigenvalue)
        L_ex = chair.component(c.name).L_ex
        castors.append(dataclasses.replace(c, **e, stable=eig < 0,
                                           branch="trailing" if e["theta_dot"] * L_ex > 0 else "leading"))
    Lp = lin.model.layouts["p"]
    mu, b_P = float(op.p[Lp.index("mu")]), float(op.p[Lp.index("b_P")])
    x = np.array([[k.z_D_N, k.z_F, k.F_n, k.F_t, k.x_C, k.y_C] for k in castors]).T
    own, mask = (np.asarray(v, float).ravel() for v in _flags(t.castors, tuple(t.positions.values()))(
        x, rigid.kappa, mu, chair_values["F_P"]))
    castors = [dataclasses.replace(k, flags=int(f)) for k, f in zip(castors, own)]
    rigid_unstable = bool(rigid.flags & FLAGS["unstable"])
    mask = int(mask[0])
    F_P, M_prime_P = chair_values["F_P"], chair_values["M_prime_P"]
    out = dataclasses.replace(
        rigid, F_P=F_P, M_prime_P=M_prime_P, M_minus_P=-M_prime_P, b_P=-M_prime_P / F_P if F_P != 0 else None,
        M_P=M_prime_P + b_P * F_P, F_rear_lateral=chair_values["F_rear_lateral"], residual=chair_values["residual"],
        castors=tuple(castors), stable=all(k.stable for k in castors),
        eigenvalue=max(k.eigenvalue for k in castors),
        wheels=tuple({"name": k.name, "kind": "castor", "F_n": k.F_n, "F_lateral": k.F_t} for k in castors)
        + tuple(w | {"F_lateral_axle_sum": chair_values["F_rear_lateral"]} for w in rigid.wheels
                if w["kind"] == "fixed"), flags=mask, warnings=[])
    warnings = chair_warnings(out, t.positions, mu, False)
    for k in castors:
        if lin.compliances[k.name].rigid:
            if rigid_unstable and not k.stable:      # branch "any": a rigid castor without a stable root
                mask |= FLAGS["unstable"]
                warnings += [f"castor {k.name}: {line}" for line in
                             warning_texts(FLAGS["unstable"], {"stability": k.eigenvalue}, 0.0, 0.0, mu)]
        elif not k.stable:
            mask |= FLAGS["unstable"]
            warnings.append(f"castor {k.name}: unstable with its compliances: the largest real part of its swivel, "
                            f"tyre and mount eigenvalues is {k.eigenvalue:+.4g} 1/s >= 0 (the chair held on its "
                            "path; castor-casadi stability --caregiver constraint)")
    return dataclasses.replace(out, flags=mask, warnings=warnings)


def sweep_states(t, rigid, varying: dict) -> list:
    """The compliant states of every point of a sweep of target ``t`` from its rigid castors' sweep
    ``rigid`` (sweep.SweepResult); ``varying``: {p row: per-point values} (besides kappa and v_wc, the
    chair's parameters per point, set on ``t.source``). One Newton refinement per point."""
    names = t.roles.layout.names
    other = {names[r]: v for r, v in varying.items() if names[r] not in ("kappa", "v_wc")}
    return [state(t, rigid.state(i), t.source.with_(**{k: float(v[i]) for k, v in other.items()}) if other
                  else None) for i in range(rigid["F_P"].size)]


def columns(t, states: list) -> dict:
    """The columns of a sweep (sweep.columns, plus ``NAME.alpha`` and ``NAME.y_D`` per castor) that the
    compliant states change."""
    col = lambda get, dtype=float: np.array([get(s) for s in states], dtype)     # noqa: E731
    out = {k: col(lambda s, k=k: getattr(s, k)) for k in ("F_P", "M_prime_P", "M_minus_P", "M_P", "F_rear_lateral",
                                                         "residual", "eigenvalue")}
    out["b_P"] = col(lambda s: np.nan if s.b_P is None else s.b_P)
    out["stable"] = out["eigenvalue"] < 0
    out["flags"] = col(lambda s: s.flags, np.uint8)
    for i, c in enumerate(t.castors):
        for k in ("delta", "z_D", "theta_dot", "F_t", "F_l", "F_n", "z_F", "x_C", "y_C", "eigenvalue",
                  *COMPLIANT_KEYS):
            out[f"{c}.{k}"] = col(lambda s, k=k, i=i: getattr(s.castors[i], k))
        out[f"{c}.stable"] = out[f"{c}.eigenvalue"] < 0
        out[f"{c}.branch"] = np.array([s.castors[i].branch for s in states])
        out[f"{c}.flags"] = col(lambda s, i=i: s.castors[i].flags, np.uint8)
    return out
