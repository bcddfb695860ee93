"""The steady states of every scenario as equality constraints: the chair's steady-state residual
(design/steady.py, the steady solver's equations) with its unknowns w_s as NLP variables, so IPOPT gets CasADi's
exact derivatives; per castor the trailing branch (|delta - delta_c| <= DELTA_MAX, theta_dot >= 0) and the
normal trail T_n >= min_trail; in springs mode every wheel's normal force F_n >= 0 (in shares mode the
loads are prescribed and positive). M_P = M'_P + b_P F_P (Eq. 20) at the context's push position of the
scenario. (Each castor's stability, d delta_dot / d delta
<= 0, is the option block `blocks.stability`.)"""
from __future__ import annotations

import math

import casadi as ca
import numpy as np

from .. import steady
from ..context import CastorStates
from ..problem import Block
from ..scenarios import applied_all

#: Trailing-branch bound on the swivel angle (rad) about delta_c (0 forward, pi in reverse).
DELTA_MAX = 1.3
#: per-scenario numbers of the NLP (rows of the "scenario" parameter), before the load's entries
SCENARIO_ROWS = ("f_rf", "f_rr", "kappa", "v_wc")


def floor_pairs(chair, surfaces, lo: float, hi: float) -> np.ndarray:
    """(f_rf, f_rr, x) rows of a band's two ends on every floor, in the order floors x (lo, hi): the
    scenarios of the blocks that judge straight runs at a band's ends (hands-off speeds, cross-slopes)."""
    rows = []
    for sf in surfaces:
        env = chair.environment.on(sf)
        rows += [[env.f_rf, env.f_rr, lo], [env.f_rf, env.f_rr, hi]]
    return np.array(rows)


def straight_state_bounds(names, n: int) -> tuple:
    """(lo, hi), n x len(names), of n straight runs' unknowns ``names`` (unscaled): every castor on its
    trailing branch (|delta| <= DELTA_MAX, theta_dot >= 0), the rest free."""
    lo, hi = np.full((n, len(names)), -np.inf), np.full((n, len(names)), np.inf)
    for j, name in enumerate(names):
        if name.endswith(".delta"):
            lo[:, j], hi[:, j] = -DELTA_MAX, DELTA_MAX
        elif name.endswith(".theta_dot"):
            lo[:, j] = 0.0
    return lo, hi


def scenario_rows(structure) -> tuple:
    """The p entries a scenario sets: floor, curvature, speed and the occupant's load (design/chairs.py)."""
    from ..chairs import load_entries
    return SCENARIO_ROWS + load_entries(structure)


class SteadyStates(Block):
    """The steady states (module docstring); the context's W, outputs, M_P, F_P and per-castor states."""
    name = "steady states"
    initial_order = -1

    def __init__(self, structure, n_scen: int, swivel: str = "multibody"):
        self.structure, self.n, self.swivel = structure, n_scen, swivel

    @property
    def key(self):
        return ("SteadyStates", self.structure, self.n, self.swivel)

    def build(self, b, ctx):
        fn = steady.functions(self.structure, self.swivel)
        rows = scenario_rows(self.structure)
        S, nw = self.n, len(fn.w_names)
        scen = b.par("scenario", len(rows) * S).reshape((len(rows), S))
        w_scale = b.par("w_scale", nw)
        xi = b.var("w", [f"{w}[s{s}]" for s in range(S) for w in fn.w_names]).reshape((nw, S))
        ctx.states = {c: CastorStates(c) for c in fn.castors}
        res, trail, loads = [], [], []
        for s in range(S):
            p = ctx.p_of({name: scen[k, s] for k, name in enumerate(rows)})
            if s == 0 and ca.depends_on(fn.residual(ca.SX.sym("w", nw), p), ctx.base[ctx.index("b_P")]):
                raise RuntimeError("design: the steady residual depends on b_P; M_P cannot use the push block's")
            w = xi[:, s] * w_scale
            o = fn.outputs(w, p)
            T_n = fn.T_n(w, p)
            ctx.W.append(w)
            ctx.outputs.append(o)
            res.append(fn.residual(w, p))
            F_P = o[fn.index("F_P")]
            ctx.F_P.append(F_P)
            ctx.M_P.append(o[fn.index("M_prime_P")] + ctx.b_of(s) * F_P)              # Eq. 20
            for i, c in enumerate(fn.castors):
                st = ctx.states[c]
                st.delta.append(w[3 * i])
                st.F_t.append(o[fn.index(f"{c}.F_t")])
                st.F_n.append(o[fn.index(f"{c}.F_n")])
                st.T_n.append(T_n[i])
                st.eigenvalue.append(o[fn.index(f"{c}.stability")])
            trail.append(T_n)
            if fn.normal:
                loads.append(fn.F_n(w[fn.n_x + len(fn.free):]))
        ctx.n_scen = S
        one = len(fn.castors) == 1
        tag = (lambda c: "") if one else (lambda c: f"({c})")
        b.con("steady", res, [f"{r}[s{s}]" for s in range(S) for r in fn.r_names])
        b.con("trail", trail, [f"T_n{tag(c)}[s{s}] >= min_trail" for s in range(S) for c in fn.castors])
        if fn.normal:
            castor = fn.castors[0]
            b.con("loads", loads, [f"F_n({k[len('normal_'):] or castor})[s{s}] >= 0" for s in range(S)
                                   for k in fn.normal])
        b.output("W", ca.horzcat(*ctx.W))
        b.output("O", ca.horzcat(*ctx.outputs))
        b.output("M_P", ca.vertcat(*ctx.M_P))
        b.output("T_n", ca.horzcat(*trail))
        if fn.normal:
            b.output("F_n", ca.horzcat(*loads))

    def numbers(self, num, req):
        from ..chairs import load_values
        chair = req.chair
        rows = scenario_rows(self.structure)
        data = []
        for sc in req.scenarios:
            env = chair.environment.on(sc.surface)
            load = load_values(chair, sc.P_f)
            values = {"f_rf": env.f_rf, "f_rr": env.f_rr, "kappa": sc.kappa,
                      "v_wc": chair.use.v_wc if sc.v_wc is None else sc.v_wc} | load
            data.append([values[r] for r in rows])
        num.par("scenario", np.array(data).ravel())            # scenario by scenario (column-major)
        names = [n[:-len("[s0]")] for n in num.prob.x_names[num.prob.xslice["w"]][:self._nw(num)]]
        scale = steady.scale(chair, names)
        num.par("w_scale", scale)
        S = len(req.scenarios)
        lo, hi = np.full((S, len(scale)), -np.inf), np.full((S, len(scale)), np.inf)
        for s, sc in enumerate(req.scenarios):
            v = chair.use.v_wc if sc.v_wc is None else sc.v_wc
            dc = 0.0 if v > 0 else math.pi                       # trailing: wheel behind its stem
            for k, name in enumerate(names):
                if name.endswith(".delta"):
                    lo[s, k], hi[s, k] = dc - DELTA_MAX, dc + DELTA_MAX
                elif name.endswith(".theta_dot"):
                    lo[s, k] = 0.0                               # theta_dot >= 0: trailing
        num.x("w", (lo / scale).ravel(), (hi / scale).ravel())
        num.g("trail", req.min_trail, np.inf)
        if "loads" in num.prob.gslice:
            num.g("loads", 0.0, np.inf)

    def _nw(self, num) -> int:
        sl = num.prob.xslice["w"]
        return (sl.stop - sl.start) // self.n

    def initial(self, num, req, start):
        """w_s of each scenario from the solved steady state (trailing branch) at the start's design (in
        springs mode completed by the sliders and the multipliers, polished by Newton on the residual)."""
        from ..steady import root, solve
        try:
            chair = req.chair.with_(**start.design)
        except ValueError as exc:
            return f"the initial design is not a valid chair: {exc}"
        W, states = [], []
        scale = num.p[num.prob.pslice["w_scale"]]
        i_kappa = chair.p_layout().index("kappa")
        vectors = {}
        for sc, applied in zip(req.scenarios, applied_all(req.scenarios, chair)):
            try:
                st = solve(applied, kappa=sc.kappa, branch="trailing", swivel=self.swivel)
            except RuntimeError as exc:
                return f"steady state at the initial design did not converge ({sc.label}): {exc}"
            if any(c.branch != "trailing" for c in st.castors):
                return f"steady state at the initial design is not on the trailing branch ({sc.label})"
            p = vectors.get(id(applied))
            if p is None:
                p = vectors[id(applied)] = applied.to_vector()
            p = p.copy()
            p[i_kappa] = sc.kappa
            w = root(applied, st, self.swivel, p)
            if not np.all(np.isfinite(w)):
                return f"steady state at the initial design: the start of w does not converge ({sc.label})"
            W.append(w)
            states.append(st)
        start.states = states
        start.F_P = np.array([st.F_P for st in states])
        start.M_prime_P = np.array([st.M_prime_P for st in states])
        num.x("w", x0=np.concatenate([w / scale for w in W]))
        return None

    def reason(self, name, side, req):
        if name.startswith("F_n"):
            return "a wheel cannot pull on the floor: every normal force F_n >= 0"
        if name.startswith("T_n"):
            return (f"branch constraint (least normal trail min_trail = {req.min_trail:g} m: the castor must "
                    "trail its swivel axis)")
        return "branch constraint (keeps every castor on its trailing branch)"
