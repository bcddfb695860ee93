"""Many steady states of one chair in one call: curvatures, speeds and any other parameters per point.

The compiled chunk kernels of `kernels` evaluate every point; branches per castor and the verification
are those of `solve.solve`, vectorised: a first pass with every castor on ``branch``'s first root, then,
for ``branch`` "stable" / "any", one pass per castor over the points where that castor is unstable with
its other root, and a last pass per resulting branch pattern (`run`, which the thesis binding
`castor_casadi.steady.thesis.sweep` shares).
"""
from __future__ import annotations

import numpy as np

from ..mechanics.floor import FLOOR_KEYS
from ..parameters import ParameterError
from .checks import FLAGS
from . import kernels
from .equations import BODY_POSE
from .solve import (RESIDUAL_TOL, NoStableBranchError, SteadyStateError, check_branch, index, no_stable_message,
                    point_warnings, start, state_of)
from .target import check_floor, target

#: per-castor columns of a sweep's result, ``NAME.<column>`` (with ``terms`` also F_B1_D, F_B2_D, M_B3_D and
#: the castor's terms, as in the kernel's layout)
CASTOR_COLUMNS = ("delta", "z_D", "theta_dot", "F_t", "F_l", "F_n", "eigenvalue", "stable", "branch", "z_F",
                  "x_C", "y_C", "flags")


#: a sweep of at most this many points checks every point's parameters, a longer one the points that
#: hold each varied parameter's smallest and largest value
CHECK_ALL_POINTS = 256


def _vary_rows(t, vary, n) -> dict:
    """p rows given per point by name, checked together as the chair checks a change (so that shares
    varied together must still sum to 1): at every point of a short sweep, else at the points holding
    each parameter's extremes."""
    rows, R, values = {}, t.roles, {}
    for name, v in (vary or {}).items():
        if name in ("r_turn", "kappa", "v_wc"):
            raise ValueError(f"sweep: vary {name!r}: give curvatures as kappa= and speeds as v_wc=")
        if name not in R.layout:
            raise ParameterError(f"sweep: vary {name!r}: not a parameter of {t.name}; parameters: "
                                 f"{', '.join(n_ for n_ in R.layout.names if n_ != 'kappa')}")
        v = np.ascontiguousarray(np.broadcast_to(np.asarray(v, float), (n,)))
        if not np.all(np.isfinite(v)):
            raise ParameterError(f"sweep: vary {name!r}: non-finite values; allowed: finite numbers")
        values[name] = v
        rows[R.layout.index(name)] = v
    if values:
        points = (range(n) if n <= CHECK_ALL_POINTS else
                  sorted({int(f(v)) for v in values.values() for f in (np.argmin, np.argmax)}))
        for i in points:
            t.source.with_(**{name: float(v[i]) for name, v in values.items()})   # the chair's own error
    return rows


def points(t, kappa=None, v_wc=None, vary=None, rows=None) -> tuple:
    """(n, base, varying) of a sweep of target ``t``: the number of points, the base parameter vector and
    {p row: per-point values} of the rows that vary (``vary`` by name, checked; ``rows`` by index, taken
    as they are), with ``kappa`` and ``v_wc`` broadcast against them."""
    rows = dict(rows or {})
    sizes = [np.size(x) for x in (kappa, v_wc, *(vary or {}).values(), *rows.values()) if x is not None]
    if 0 in sizes:
        raise ValueError("sweep: an empty kappa or v_wc array (no points to solve)")
    n = max(sizes, default=1)
    varying = rows | _vary_rows(t, vary, n)
    base = t.p.copy()
    R = t.roles
    for name, value in (("kappa", kappa), ("v_wc", v_wc)):
        i = R.layout.index(name)
        if value is not None:
            value = np.asarray(value, float)
            if value.size == 1 and n >= 1:
                base[i] = float(value.reshape(-1)[0])
                varying.pop(i, None)
            else:
                varying[i] = np.ascontiguousarray(np.broadcast_to(value, (n,)), float)
        v = varying.get(i, base[i])
        if not np.all(np.isfinite(v)):
            raise ParameterError(f"{name} = {value!r} is not finite; allowed: finite numbers")
    if np.any(varying.get(R.layout.index("v_wc"), base[R.layout.index("v_wc")]) == 0):
        raise ParameterError("v_wc = 0 m/s: the steady state needs motion (allowed: v_wc != 0)")
    if t.inclined:
        row = lambda k: varying.get(R.layout.index(k), base[R.layout.index(k)])     # noqa: E731
        check_floor(t, row("kappa"), *(row(k) for k in FLOOR_KEYS))
    return n, base, varying


def run(t, opts, n, base, varying, branch="stable", threads=None, progress=False, tol=RESIDUAL_TOL,
        chunk=65536) -> tuple:
    """(O, no_stable): the verified kernel outputs (``t.layout(opts)`` x n) of the points of `points`,
    and per point and castor whether it was returned unstable (``branch="any"``). Raises
    SteadyStateError naming the points that are not verified and NoStableBranchError (``branch="stable"``)
    where a castor has no stable root."""
    from ..progress import Progress
    check_branch(branch)
    threads = kernels.check_threads(threads)
    R, castors = t.roles, t.castors
    iv, ik = R.layout.index("v_wc"), R.layout.index("kappa")
    row = lambda i: varying.get(i, base[i])                    # noqa: E731  scalar or per point
    rows = tuple(sorted(varying))
    ix, nc = index(t, opts), len(castors)
    S = np.empty((n, nc))
    S[:] = start(nc, row(iv), branch).reshape(-1, 1) if np.ndim(row(iv)) else start(nc, row(iv), branch)
    O = np.empty((len(ix.layout), n))
    with Progress("steady sweep", enabled=progress) as bar:
        _run(t, opts, base, rows, varying, S, O, threads, lambda done: bar.update(done / n, f"{done}/{n} points"),
             chunk)
    no_stable = np.zeros((n, nc), bool)
    if branch in ("stable", "any"):
        ok = _verified(O, ix, tol)
        flips = np.zeros((n, nc), bool)
        for i, c in enumerate(castors):
            redo = np.flatnonzero(ok & ~(O[ix.stability[i]] < 0))
            if not redo.size:
                continue
            s = S[redo].copy()
            s[:, i] = -s[:, i]
            other = np.empty((len(ix.layout), redo.size))
            _run(t, opts, base, rows, {k: v[redo] for k, v in varying.items()}, s, other, threads, None)
            better = _verified(other, ix, tol) & (other[ix.stability[i]] < 0)
            if branch == "stable" and not better.all():
                _verify(O, ix, tol, n, t, row)
                j = int(np.flatnonzero(~better)[0])
                k = redo[j]
                converged = bool(_verified(other[:, j:j + 1], ix, tol)[0])
                raise NoStableBranchError(*no_stable_message(
                    t, f"{np.count_nonzero(~better)} of {n} steady states{t.of} have no stable branch (first at "
                    f"index {k}, kappa = {_at(row(ik), k)!r} 1/m)", c, float(O[ix.stability[i], k]),
                    float(other[ix.stability[i], j]) if converged else None,
                    None if converged else ("did not converge", f"residual {other[ix.residual, j]:.3e}")))
            flips[redo[better], i] = True
            no_stable[redo[~better], i] = True
        changed = np.flatnonzero(flips.any(axis=1))
        if changed.size:
            S[changed] = np.where(flips[changed], -S[changed], S[changed])
            sub = np.empty((len(ix.layout), changed.size))
            _run(t, opts, base, rows, {k: v[changed] for k, v in varying.items()}, S[changed], sub, threads, None)
            O[:, changed] = sub
    _verify(O, ix, tol, n, t, row)
    return O, no_stable


def sweep(chair, kappa=None, v_wc=None, branch="stable", vary=None, threads=None, progress=False,
          tol=RESIDUAL_TOL, chunk=65536, swivel="multibody", terms: bool = False,
          small_angle: bool = False) -> "SweepResult":
    """Steady states of ``chair`` (a built-in name, a chair file, a Chair or thesis Parameters) at every
    point of ``kappa`` / ``v_wc`` / ``vary`` (broadcast against each other; ``vary``: {p entry name:
    per-point values}, e.g. ``{"f1.phi_x": ...}``). Returns a dict of arrays: chair-level F_P, M_prime_P,
    M_minus_P, b_P (NaN where F_P = 0), M_P, F_rear_lateral, stable, eigenvalue (the largest castor
    eigenvalue), residual, kappa, v_wc, flags; per castor ``NAME.<col>`` for CASTOR_COLUMNS; with
    ``terms`` the term columns of the kernel's layout (`terms.py`); on an inclined floor grade and
    cross_slope (``vary`` over them solves on the inclined floor's model, also through 0; straight runs
    only); with ``small_angle`` the columns of
    `compare.small_angle_columns`. ``swivel`` as in `solve.solve`. Raises SteadyStateError naming the points
    that are not verified and NoStableBranchError (``branch="stable"``) where a castor has no stable root.
    ``chunk``: points per compiled call (and per progress step). A chair whose castors slip or give (C_alpha,
    k_lat; `compliant`): every column the compliant state's, with ``NAME.alpha`` and ``NAME.y_D`` per castor,
    each point refined from the rigid castors' (about 3 ms of CPU per point)."""
    check_branch(branch)
    t = target(chair, inclined=any(name in FLOOR_KEYS for name in (vary or {})))
    opts = t.options(swivel, terms or small_angle)
    n, base, varying = points(t, kappa, v_wc, vary)
    O, no_stable = run(t, opts, n, base, varying, branch, threads, progress, tol, chunk)
    row = lambda i: varying.get(i, base[i])                    # noqa: E731
    out = SweepResult(columns(t, opts, O, n, row, no_stable), (t, opts, O, base, varying, no_stable))
    if t.compliant:                              # castors that slip or give: each point from its rigid state
        from . import compliant
        out._states = compliant.sweep_states(t, out, varying)
        out.update(compliant.columns(t, out._states))
    if small_angle:
        from .compare import small_angle_columns
        out.update(small_angle_columns(t, out, row))
    return out


class SweepResult(dict):
    """The columns of a sweep (a dict of arrays) and each point as a `ChairSteadyState` (`state`)."""

    def __init__(self, columns, context):
        super().__init__(columns)
        self._context = context

    @property
    def target(self):
        return self._context[0]

    #: the points' states where they are not the kernels' outputs (a chair whose castors slip or give)
    _states = None

    def state(self, i: int):
        """Point i as the `solve` result (its warnings included)."""
        if self._states is not None:
            return self._states[i]
        t, opts, O, base, varying, no_stable = self._context
        p = base.copy()
        for r, v in varying.items():
            p[r] = v[i]
        return state_of(t, opts, p, O[:, i], no_stable[i])

    def warnings(self, indices) -> list:
        """The warnings of the points ``indices`` (each as ``state(i).warnings``; their outputs gathered at
        once, no result objects built: a writer's flagged points)."""
        indices = np.asarray(indices, np.intp)
        if self._states is not None:
            return [self._states[int(i)].warnings for i in indices]
        t, opts, O, base, varying, no_stable = self._context
        outputs, unstable = O[:, indices].T.tolist(), no_stable[indices].tolist()
        rows = {r: v[indices].tolist() for r, v in varying.items()}
        found = []
        for j in range(indices.size):
            p = base.copy()
            for r, v in rows.items():
                p[r] = v[j]
            found.append(point_warnings(t, opts, p, outputs[j], unstable[j]))
        return found


def _at(value, k) -> float:
    return float(value if np.ndim(value) == 0 else value[k])


def _run(t, opts, base, rows, varying, S, O, threads, report, chunk=65536):
    """Fill O (outputs x n points) from the compiled kernels, one branch pattern (row of S) at a time,
    ``chunk`` points per call (``report(done)`` after each: progress, and a prompt Ctrl-C)."""
    n = O.shape[1]
    if np.all(S == S[:1]):                                     # one pattern (the common case)
        groups = [(S[0], None)]
    else:
        patterns, inverse = np.unique(S, axis=0, return_inverse=True)
        inverse = np.asarray(inverse).reshape(-1)
        groups = [(pattern, np.flatnonzero(inverse == g)) for g, pattern in enumerate(patterns)]
    done = 0
    for pattern, sel in groups:
        size = n if sel is None else sel.size
        for begin in range(0, size, chunk):
            stop = min(size, begin + chunk)
            if sel is None:
                kernels.evaluate(t, opts, base, pattern, rows, [varying[i][begin:stop] for i in rows],
                                 O[:, begin:stop], threads)
            else:
                part = sel[begin:stop]
                tmp = np.empty((O.shape[0], part.size))
                kernels.evaluate(t, opts, base, pattern, rows,
                                 [np.ascontiguousarray(varying[i][part]) for i in rows], tmp, threads)
                O[:, part] = tmp
            done += stop - begin
            if report:
                report(done)


def _verified(O, ix, tol) -> np.ndarray:
    """Per point (column of O): every output finite and the residual at most tol. (A sum of finite
    outputs is finite: they are forces, moments, lengths and rates far below the overflow.)"""
    with np.errstate(invalid="ignore", over="ignore"):
        return (O[ix.residual] <= tol) & np.isfinite(O.sum(axis=0))


def _verify(O, ix, tol, n, t, row):
    bad = np.flatnonzero(~_verified(O, ix, tol))
    if bad.size:
        i = bad[0]
        residual = O[ix.residual][bad]
        delta = np.all([np.isfinite(O[ix[f"{c}.delta"]][bad]) for c in t.castors], axis=0)
        residual = np.where(delta, residual, np.nan)          # a diverged point's residual: NaN
        worst = np.where(np.isfinite(residual), residual, np.inf).max()
        iv, ik = (t.roles.layout.index(k) for k in ("v_wc", "kappa"))
        raise SteadyStateError(f"{bad.size} of {n} steady states{t.of} did not converge (first at index "
                               f"{i}, kappa = {_at(row(ik), i)!r} 1/m, v_wc = {_at(row(iv), i)!r} m/s, design: "
                               f"{t.design}); largest residual {worst:.3e} > {tol:.1e}")


def columns(t, opts, O, n, row, no_stable) -> dict:
    """The columns of a sweep's kernel outputs O (views of its rows where they are outputs)."""
    R, castors = t.roles, t.castors
    d = {name: O[i] for i, name in enumerate(t.layout(opts).names)}
    out = {k: d[k] for k in ("F_P", "M_prime_P", "F_rear_lateral", "residual")}
    out["M_minus_P"] = -d["M_prime_P"]
    F_P = d["F_P"]
    with np.errstate(divide="ignore", invalid="ignore"):
        out["b_P"] = np.where(F_P != 0, out["M_minus_P"] / np.where(F_P != 0, F_P, 1), np.nan)
    out["M_P"] = d["M_prime_P"] + row(R.layout.index("b_P")) * F_P
    out["kappa"] = np.broadcast_to(row(R.layout.index("kappa")), (n,)).astype(float)
    out["v_wc"] = np.broadcast_to(row(R.layout.index("v_wc")), (n,)).astype(float)
    out |= {k: np.broadcast_to(row(R.layout.index(k)), (n,)).astype(float) for k in FLOOR_KEYS if k in R.layout}
    for c in castors:
        for k in ("delta", "z_D", "theta_dot", "F_t", "F_l", "F_n", "z_F", "x_C", "y_C"):
            out[f"{c}.{k}"] = d[f"{c}.{k}"]
        out[f"{c}.eigenvalue"] = d[f"{c}.stability"]
        out[f"{c}.stable"] = d[f"{c}.stability"] < 0
        out[f"{c}.branch"] = np.where(d[f"{c}.trailing"] > 0, "trailing", "leading")
        out[f"{c}.flags"] = d[f"{c}.flags"].astype(np.uint8)
    for w in R.wheels:
        out[f"{w}.F_n"] = d[f"{w}.F_n"]
    out |= {k: d[k] for k in BODY_POSE if k in d}
    if opts.terms:
        from .terms import CHAIR_ENTRIES, CASTOR_ENTRIES
        out |= {e.name: d[e.name] for e in CHAIR_ENTRIES}
        out |= {f"{c}.{e.name}": d[f"{c}.{e.name}"] for c in castors for e in CASTOR_ENTRIES}
    out["eigenvalue"] = (d[f"{castors[0]}.stability"] if len(castors) == 1 else
                         np.max([d[f"{c}.stability"] for c in castors], axis=0))
    out["stable"] = out["eigenvalue"] < 0
    out["flags"] = d["flags"].astype(np.uint8) | np.where(no_stable.any(axis=1), FLAGS["unstable"], 0).astype(np.uint8)
    return out
