"""Integration of the equations of motion (Section IV-D, Eq. 51) with CasADi's CVODES, on any chair.

The state is Y = (q, qd) (Eq. 49). The initial state is projected onto the constraint manifold by
iterated Gauss-Newton (Appendix F.E, A.157 for positions, A.160 for velocities) and re-projected
whenever the constraint violation exceeds ``drift_tol``. The run stops when every castor's
|delta_dot| < ``delta_dot_tol`` (the protocol's steady state, Section V-A: 0.01 rad/s; in load mode
"springs" the chair's heave, pitch, roll and sliders must have settled too) or at ``t_end``.

A design is thesis-shaped `Parameters` (the thesis model, `model.model`, on the legacy p) or a
`castor_casadi.chair.Chair` in either load mode (its chair model, `model.chair_model(chair.structure)`, on
the chair's p; in "springs" mode the chair's heave, pitch and roll and every wheel's slider are integrated
with the rest, and the fixed wheels' loads are their contact multipliers);
the state, the multipliers and the reactions are read by name through the model's layouts
(``m.layouts``, ``m.name(kind, castor)``), so the CSV columns and the per-castor results follow the chair.
The compiled Functions and those layouts come from `simulation_kernels.kernels`, found in the compile
cache by chair structure and options: a warm process builds no symbolic model.
"""
from __future__ import annotations

import functools
import os
from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from . import interrupts
from .layout import LAMBDA, QD, REACTION, SIMULATION, Q
from .parameters import Parameters
from .progress import Progress
from .simulation_kernels import CASTOR_ENTRIES, OUT, kernels, layout

#: load mode "springs": the chair has settled on its springs when the rates of its heave, pitch and roll and
#: of the wheels' sliders are below this (m/s, rad/s). At the ~10 Hz of a 100 kg chair on 100-150 kN/m
#: springs 1e-4 m/s is a heave of about 2 um: spring_castor stops with every load within 1.3 N of its
#: steady state (0.01, the swivel's tolerance, stopped it 38 N off)
SETTLE_TOL = 1e-4


class ProjectionError(RuntimeError):
    """The Gauss-Newton projection onto the constraints did not converge; the message has the residual."""


class SimulationError(RuntimeError):
    """CVODES stopped or the state became non-finite: one line naming the design, the time and what
    diverged (never CasADi's or CVODES's own output)."""


#: what a CVODES return code says about the design
_CVODES = {"RHSFUNC": "the equations of motion gave a non-finite value (a design outside the model: e.g. no "
                      "castor trail, or a singular mass matrix)",
           "TOO_MUCH_WORK": "the state diverged: the design is unstable (the integrator took 100000 steps "
                            "without reaching the next output time)",
           "CONV_FAILURE": "the state diverged: the design is unstable (the integrator's corrector did not "
                           "converge at the smallest step)",
           "ERR_FAILURE": "the state diverged: the design is unstable (the integrator's error test failed at "
                          "the smallest step)",
           "TOO_CLOSE": "the output times are too close together"}


def _failure(design, t: float, Y_last, rows, text: str) -> str:
    """One line for a failed integration: the design, the time, the last swivel rate, CVODES's code."""
    import re
    code = (re.findall(r"CV_[A-Z_]+", text) or ["CVODES failure"])[-1]
    what = next((v for k, v in _CVODES.items() if k in code), "the integration failed")
    if "RHSFUNC" in code and t > 0 and "FIRST" not in code:
        what = ("the state diverged until the equations of motion were no longer finite: the design is "
                "unstable")
    rate = np.max(np.abs(Y_last[rows])) if Y_last.size else float("nan")
    if isinstance(design, Parameters):
        from .steady.checks import design_changes
        name = f"the thesis chair (design: {design_changes(design)})"
    else:
        name = f"chair {design.name}"
    return (f"simulation of {name} stopped at t = {t:.4g} s: {what}; largest settling rate there "
            f"{rate:.3g} (rad/s, m/s); CVODES {code}")


@dataclass
class SimulationResult:
    """Time history at the output times; rows of q, qd, lam, reactions are time points, their columns the
    entries of ``layouts["q"]``, ``["q_dot"]``, ``["lambda"]``, ``["reactions"]`` (per castor: F_t of
    every castor (Eq. 54), then F_P, M'_P (Eqs. 55, 56)). ``castors`` and ``names`` (castor -> kind ->
    entry name, e.g. ``names["f2"]["delta"] == "delta_f2"``) say which columns belong to which castor;
    the defaults are the thesis chair's."""
    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    lam: np.ndarray
    reactions: np.ndarray
    constraint_names: tuple
    caregiver: str
    reached_steady: bool
    projections: int
    max_violation: float
    energy: np.ndarray = field(default=None)
    layouts: dict = field(default=None)
    castors: tuple = ("f1",)
    names: dict = field(default=None)
    chair: str = "thesis"
    wheels: dict = field(default_factory=dict)     # fixed wheel -> its contact multiplier (springs mode)

    def __post_init__(self):
        if self.layouts is None:                  # the thesis chair's layouts (layout.Q, QD, LAMBDA, REACTION)
            self.layouts = {"q": Q, "q_dot": QD, "lambda": LAMBDA[self.caregiver], "reactions": REACTION}
        if self.names is None:
            self.names = {c: {k: k for k in CASTOR_ENTRIES} for c in self.castors}

    def column(self, kind: str, name: str) -> np.ndarray:
        """The time history of entry ``name`` of ``kind`` ("q", "q_dot", "lambda" or "reactions")."""
        data = {"q": self.q, "q_dot": self.qd, "lambda": self.lam, "reactions": self.reactions}[kind]
        return data[:, self.layouts[kind].index(name)]

    def castor(self, castor: str, kind: str) -> np.ndarray:
        """The time history of castor ``castor``'s ``kind``: a coordinate (theta, delta, z_D), its rate
        (delta_dot, ...), a multiplier (normal, longitudinal, tangent), F_t or F_n (= -lambda_normal)."""
        if castor not in self.names:
            raise KeyError(f"castor {castor!r}; castors: {', '.join(self.castors)}")
        names = self.names[castor]
        if kind == "F_n":
            return -self.column("lambda", names["normal"])
        if kind.endswith("_dot") and kind[:-4] in names:
            return self.column("q_dot", names[kind[:-4]] + "_dot")
        if kind not in names:
            raise KeyError(f"castor quantity {kind!r}; allowed: {', '.join(CASTOR_ENTRIES)}, F_n, *_dot")
        for key in ("q", "lambda", "reactions"):
            if names[kind] in self.layouts[key]:
                return self.column(key, names[kind])
        raise KeyError(f"castor {castor}: {names[kind]!r} is in none of the layouts")

    @property
    def final(self) -> dict:
        """Final values of the quantities the thesis reports: chair-level F_P, M'_P, M'_-P and, per castor
        (``castors``: name, delta, z_D, delta_dot, F_t, F_n), the castor's; a chair with one castor has
        its delta, z_D, delta_dot, F_t at the top level too."""
        F_P = float(self.column("reactions", "F_P")[-1])
        M_prime_P = float(self.column("reactions", "M_prime_P")[-1])
        castors = [{"name": c, **{k: float(self.castor(c, k)[-1])
                                  for k in ("delta", "z_D", "delta_dot", "F_t", "F_n")}} for c in self.castors]
        out = {"t": self.t[-1]}
        if len(castors) == 1:
            out |= {k: castors[0][k] for k in ("delta", "z_D", "delta_dot", "F_t")}
        out |= {"F_P": F_P, "M_prime_P": M_prime_P, "M_minus_P": -M_prime_P,
                "reached_steady": self.reached_steady, "castors": castors}
        if self.wheels:
            out["wheels"] = [{"name": w, "F_n": float(self.wheel(w)[-1])} for w in self.wheels]
        return out

    def wheel(self, wheel: str) -> np.ndarray:
        """The time history of fixed wheel ``wheel``'s normal force F_n = -lambda_normal_NAME (load mode
        "springs"; in shares mode a fixed wheel carries its constant share and has no contact row)."""
        if wheel not in self.wheels:
            raise KeyError(f"fixed wheel {wheel!r} has no contact row here; wheels with one: "
                           f"{', '.join(self.wheels) or 'none (load mode shares)'}")
        return -self.column("lambda", self.wheels[wheel])

    def columns(self) -> tuple[list, np.ndarray]:
        """CSV header (name [unit]) and data, the columns from the layouts."""
        lay = self.layouts
        head = [f"t [{SIMULATION.unit('t')}]"] + lay["q"].header() + lay["q_dot"].header()
        head += lay["lambda"].header("lambda_{name} [{unit}]") + lay["reactions"].header()
        if self.energy is not None:
            head += [f"E [{SIMULATION.unit('E')}]"]
        data = [self.t[:, None], self.q, self.qd, self.lam, self.reactions]
        if self.energy is not None:
            data.append(self.energy[:, None])
        return head, np.hstack(data)


def _structure_of(design):
    """The chair structure of a design (None: thesis-shaped Parameters on the thesis model)."""
    if isinstance(design, Parameters):
        return None
    structure = getattr(design, "structure", None)
    if structure is None:
        raise TypeError(f"simulate: expected Parameters or a Chair, got {type(design).__name__}")
    return structure


class Simulator:
    """Integrator and projections for one model variant of one chair structure (``structure=None``: the
    thesis model); reusable across parameter sets (designs of that structure). Its Functions come from
    `simulation_kernels.kernels`: loaded from the compile cache by structure and options without building
    the symbolic model (``m``, built on first use)."""

    def __init__(self, caregiver="constraint", rolling="exact", method="tmt", rtol=1e-10, atol=1e-12,
                 structure=None):
        self.structure, self.caregiver, self._options = structure, caregiver, (caregiver, rolling, method)
        k = self.kernels = kernels(structure, caregiver, rolling, method)
        meta = k.meta
        self.layouts = {name: layout(data) for name, data in meta["layouts"].items()}
        self.constraint_names = self.layouts["lambda"].names
        self.n_q = n_q = len(self.layouts["q"])
        self.castors = tuple(meta["castors"])
        #: castor -> kind -> entry name in the layouts (``names["f2"]["delta"] == "delta_f2"``)
        self.names = meta["names"]
        #: fixed wheel -> its contact multiplier (load mode "springs": ``normal_NAME``; in shares mode a fixed
        #: wheel has no contact row, its load is its constant share)
        self.wheel_rows = meta["wheel_rows"]
        #: the coordinates whose rates decide the steady state: every castor's delta and, in load mode
        #: "springs", the chair's heave, pitch and roll and the fixed wheels' sliders (the coordinates of the
        #: body and the axle beyond the planar x_B, y_B, zeta_z): the chair must have settled on its springs
        self.settling = tuple(meta["settling"])
        #: rows of their rates in the state Y = (q, qd)
        self._delta_dot = np.array([n_q + self.layouts["q"].index(n) for n in self.settling])
        #: "c": CVODES evaluates the ODE and its Jacobian (d/dY) in compiled generated C; "vm": in
        #: CasADi's virtual machine (no compiler, or CASTOR_CASADI_BACKEND=vm)
        self.backend = "c" if k.compiled else "vm"
        self._dae = k["ode"]
        # CVODES's and CasADi's own messages stay quiet: a failure is one SimulationError line (`_failure`)
        self._opts = {"reltol": rtol, "abstol": atol, "max_num_steps": 100000, "disable_internal_warnings": True,
                      "show_eval_warnings": False}
        #: one output interval (scaled time [0, 1], interval length the last parameter)
        self.integrator = ca.integrator("castor_ode", "cvodes", self._dae, 0.0, 1.0, self._opts)
        self._grids: dict = {}
        #: (q, qd, p) -> (lambda, reactions, violation, energy T + V) at one state; called with k columns it
        #: evaluates k states in one call
        self._outputs = k["outputs"]

    @functools.cached_property
    def m(self):
        """The symbolic model of this simulator's variant (built on first use)."""
        from .model import chair_model, model
        return model(*self._options) if self.structure is None else chair_model(self.structure, *self._options)

    def _p(self, design) -> np.ndarray:
        """The parameter vector of a design, refused unless it is of this simulator's chair structure."""
        structure = _structure_of(design)
        if structure != self.structure:
            have = "the thesis model" if self.structure is None else f"chair structure {self.structure}"
            got = "thesis Parameters" if structure is None else f"a chair of structure {structure}"
            raise ValueError(f"this Simulator integrates {have}; got {got} (build Simulator(structure=...) "
                             "for it, or call simulate())")
        return np.asarray(design.to_vector(), float)

    def _grid_integrator(self, grid: tuple) -> ca.Function:
        """CVODES over consecutive output intervals in one call (outputs at the scaled times `grid`):
        the integrator keeps its step size from one output time to the next instead of restarting."""
        integrator = self._grids.get(grid)
        if integrator is None:
            if len(self._grids) >= 64:                # many different t_end/dt_out: keep the memory bounded
                self._grids.clear()
            integrator = ca.integrator("castor_ode_grid", "cvodes", self._dae, 0.0, list(grid), self._opts)
            self._grids[grid] = integrator
        return integrator

    # --- Appendix F.E --------------------------------------------------------------------------
    def violation(self, q, qd, p) -> float:
        """max(|C_h|, |d C_h/dt|, |C_nh|) at one state (the ``outputs`` of `simulation_kernels`)."""
        return float(self._outputs(q, qd, p)[OUT["violation"]])

    def project(self, q, qd, p, tol=1e-13, max_iter=50):
        """A.157 iterated on the holonomic constraints, then A.160 on the velocities."""
        q = np.array(q, float)
        for _ in range(max_iter):
            q_next, c = self.kernels["project_q_step"](q, p)
            residual = float(np.max(np.abs(c.full()))) if c.numel() else 0.0
            if residual <= tol:
                break
            q = q_next.full().ravel()
        else:
            raise ProjectionError(f"position projection did not converge: max |C_h| = {residual:.3e} m "
                                  f"(holonomic constraints {', '.join(self.constraint_names[:c.numel()])})")
        return q, self.kernels["project_qd"](q, np.array(qd, float), p).full().ravel()

    def initial_state(self, params, q0=None, qd0=None):
        """Table II initial values: everything zero but each castor's z_D = -r_w - L_df; velocities from the
        constraints (in the free-input mode the initial velocity guess is v_wc forward and v_wc/r_turn
        yaw). ``params``: Parameters (thesis model) or a Chair of this simulator's structure."""
        p = self._p(params)
        q_guess, qd_guess = (v.full().ravel() for v in self.kernels["initial_guess"](p))
        q = q_guess if q0 is None else np.array(q0, float)
        qd = qd_guess if qd0 is None else np.array(qd0, float)
        return self.project(q, qd, p)

    # --- Section IV-D ---------------------------------------------------------------------------
    def run(self, params, t_end=5.0, dt_out=0.01, delta_dot_tol=0.01, stop_at_steady=True,
            drift_tol=1e-9, q0=None, qd0=None, record_energy=False, progress=False,
            settle_tol=SETTLE_TOL) -> SimulationResult:
        """Integrate from the projected initial state to t_end (or the protocol's steady state: every
        castor's |delta_dot| < delta_dot_tol; in load mode "springs" also the rates of the chair's heave,
        pitch, roll and of the fixed wheels' sliders below settle_tol, in m/s and rad/s: `settling`), with
        outputs every dt_out. The integrator runs over chunks
        of output intervals in one call (16, then doubling up to 256); the outputs of a chunk
        (multipliers, reactions, constraint violation, energy) are evaluated in one call. The first output
        whose violation exceeds drift_tol is projected (A.157, A.160) and the integration restarts there;
        the run stops at the first steady output. ``params``: as `initial_state`."""
        p = self._p(params)
        n_q = self.n_q
        q, qd = self.initial_state(params, q0, qd0)
        n_steps = int(np.ceil(t_end / dt_out - 1e-9))
        rows = self._delta_dot
        n_c = len(self.castors)
        tol = np.array([delta_dot_tol] * n_c + [settle_tol] * (len(rows) - n_c))[:, None]
        Ys, outs, ts = [np.concatenate([q, qd])[:, None]], [self._outputs(q, qd, p)], [np.zeros(1)]
        projections, max_violation, reached, done, chunk = 0, 0.0, False, 0, 16
        with Progress("simulate", enabled=progress) as bar:
            while done < n_steps and not reached:
                k = min(chunk, n_steps - done)
                chunk = min(2 * chunk, 256)
                t_k = np.minimum((done + np.arange(1, k + 1)) * dt_out, t_end)
                grid = tuple((t_k - done * dt_out) / dt_out)
                try:
                    with interrupts.deferred():   # CVODES would report a Ctrl-C as CV_RHSFUNC_FAIL
                        Y = self._grid_integrator(grid)(x0=Ys[-1][:, -1], p=np.concatenate([p, [dt_out]]))["xf"]
                except RuntimeError as exc:
                    raise SimulationError(_failure(params, ts[-1][-1], Ys[-1][:, -1], rows, str(exc))) from None
                Y = Y.full()
                if not np.all(np.isfinite(Y)):
                    raise SimulationError(_failure(params, ts[-1][-1], Ys[-1][:, -1], rows,
                                                   "a non-finite state CV_RHSFUNC"))
                out = self._outputs(Y[:n_q], Y[n_q:], p)
                violation = out[OUT["violation"]].full().ravel()
                drifted = np.flatnonzero(violation > drift_tol)
                steady = np.flatnonzero(np.all(np.abs(Y[rows]) < tol, axis=0)) if stop_at_steady else []
                end = min(drifted[0] if len(drifted) else k, steady[0] if len(steady) else k, k - 1)
                max_violation = max(max_violation, float(violation[:end + 1].max()))
                if len(drifted) and drifted[0] == end:            # project the first drifted output
                    q, qd = self.project(Y[:n_q, end], Y[n_q:, end], p)
                    projections += 1
                    Y = Y[:, :end + 1].copy()
                    Y[:, end] = np.concatenate([q, qd])
                    out = [ca.horzcat(o[:, :end], e) for o, e in zip(out, self._outputs(q, qd, p))]
                    reached = stop_at_steady and bool(np.all(np.abs(Y[rows, end]) < tol[:, 0]))
                else:
                    Y, out = Y[:, :end + 1], [o[:, :end + 1] for o in out]
                    reached = len(steady) > 0 and steady[0] == end
                Ys.append(Y)
                outs.append(out)
                ts.append(t_k[:end + 1])
                done += end + 1
                bar.update(done / n_steps, f"t = {ts[-1][-1]:.2f} s, max |delta_dot| = "
                                           f"{np.abs(Y[rows[:n_c], -1]).max():.2e} rad/s")
        Y = np.hstack(Ys).T
        col = {name: np.hstack([o[i].full() for o in outs]).T for name, i in OUT.items()}
        return self._result(np.concatenate(ts), Y[:, :n_q], Y[:, n_q:], col["lam"], col["reactions"],
                            bool(reached), projections, max_violation,
                            col["energy"].ravel() if record_energy else None, _chair_name(params))

    def _result(self, t, q, qd, lam, reactions, reached, projections, max_violation, energy, chair):
        return SimulationResult(t=t, q=q, qd=qd, lam=lam, reactions=reactions,
                                constraint_names=self.constraint_names, caregiver=self.caregiver,
                                reached_steady=reached, projections=projections, max_violation=max_violation,
                                energy=energy, layouts=dict(self.layouts),
                                castors=self.castors, names=self.names, chair=chair, wheels=self.wheel_rows)


def _chair_name(design) -> str:
    return "thesis" if isinstance(design, Parameters) else design.name


def simulate(params, caregiver="constraint", rolling="exact", **kwargs) -> SimulationResult:
    """Integrate Eq. 51 for one design: thesis-shaped Parameters, a Chair, or a built-in chair's name or a
    chair file (see `Simulator.run` for the options)."""
    if isinstance(params, (str, os.PathLike)):
        from .chair import as_design
        params = as_design(params)
    return _simulator(caregiver, rolling, _structure_of(params)).run(params, **kwargs)


_SIMULATORS: dict = {}


def _simulator(caregiver, rolling, structure=None) -> Simulator:
    from .compiled.backend import backend
    key = (caregiver, rolling, structure, backend())
    if key not in _SIMULATORS:
        _SIMULATORS[key] = Simulator(caregiver, rolling, structure=structure)
    return _SIMULATORS[key]


def simulate_piecewise(params, segments, caregiver="free", rolling="exact", dt_out=0.01,
                       **kwargs) -> SimulationResult:
    """Piecewise-constant applied inputs: ``segments`` is a sequence of (duration in s, parameter changes),
    e.g. ``[(1.0, {"F_P": 20.0}), (4.0, {"F_P": 20.0, "M_P": 2.0})]`` (the free-input mode's F_P, M_P).
    The state carries over from one segment to the next; the output has every segment end and every
    dt_out within a segment (at a boundary, the row of the segment that starts there). ``params``:
    Parameters or a Chair (changes by its names, e.g. ``f1.phi_x``). Other options as `Simulator.run`
    (without the steady-state stop)."""
    sim = _simulator(caregiver, rolling, _structure_of(params))
    runs, q0, qd0 = [], kwargs.pop("q0", None), kwargs.pop("qd0", None)
    for i, (duration, changes) in enumerate(segments):
        if not (np.isfinite(duration) and duration > 0):
            raise ValueError(f"segment {i}: duration = {duration!r} s must be positive and finite")
        r = sim.run(params.with_(**changes), t_end=duration, dt_out=min(dt_out, duration),
                    stop_at_steady=False, q0=q0, qd0=qd0, **kwargs)
        q0, qd0 = r.q[-1], r.qd[-1]
        runs.append(r)
    starts = np.cumsum([0.0] + [d for d, _ in segments])
    last = len(runs) - 1
    keep = [slice(None) if i == last else slice(None, -1) for i in range(len(runs))]

    def cat(name):
        return None if getattr(runs[0], name) is None else np.concatenate(
            [getattr(r, name)[k] for r, k in zip(runs, keep)])
    return sim._result(np.concatenate([r.t[k] + t0 for r, k, t0 in zip(runs, keep, starts)]), cat("q"),
                       cat("qd"), cat("lam"), cat("reactions"), False, sum(r.projections for r in runs),
                       max(r.max_violation for r in runs), cat("energy"), runs[0].chair)
