"""The simulator's Functions of one model variant, found in the compile cache without building the model.

`kernels(structure, caregiver, rolling, method)` is a `function_cache.FunctionSet` named by the chair
structure and the options (`function_cache.model_key`): a warm process loads it (a few milliseconds); the
symbolic model is built, and the set compiled, only when the cache has no entry for this model version.

Functions (Y = (q, q_dot), P = (p, dt): one integrator serves every output interval length dt):
    ode:      CasADi's DAE signature (t, x=Y, z, p=P, u) -> (dt (q_dot, q_dd), ...), the model's own SX of
              Eq. 51 (so CVODES sees the same right-hand side as with the VM); P is not differentiable
    jac_ode:  its Jacobian d ode/d Y (``jac_<name>`` in the same library, where ``casadi.external`` finds it)
    outputs:  (q, qd, p) -> (lambda, reactions, violation, T + V); called with k columns: k states
    project_q_step, project_qd, initial_guess: the model's (A.157, A.160, Table II)
and ``meta``: the layouts of q, q_dot, lambda and the reactions, the castors and their entry names, the
fixed wheels' contact rows and the coordinates whose rates decide the steady state.

The Jacobian is formulated for the compiler rather than by AD through the symbolic solve of Eq. 51: with
A = [[M_bar, C_q^T], [C_q, 0]], b = (f, -C_qq q_dot) and s = (q_dd, lambda) = A^-1 b,
d s/d Y = -A^-1 d(A s - b)/d Y at fixed s, with A^-1 applied by a numerical QR in the C. Same values (to
rounding) as AD, half the operations and a fifth of the compile time. p (parameters and interval length)
is declared not differentiable: CVODES needs d ode/d Y only, so the integrator has no parameter
sensitivities. The symbolic solve is large for a big chair (spring_castor: 67,000 operations); its C
compiles in parallel segments (castor_casadi.compiled.c_rewrite).
"""
from __future__ import annotations

import casadi as ca

from .compiled import function_cache
from .layout import Entry, Layout, Q

#: the per-castor entries a result keeps the names of (q, lambda and reactions: ``m.name(kind, castor)``)
CASTOR_ENTRIES = ("theta", "delta", "z_D", "normal", "longitudinal", "tangent", "F_t")
LAYOUTS = ("q", "q_dot", "lambda", "reactions")
#: the Functions called a few times per output interval or projection, not at every step of CVODES:
#: compiled without optimisation (the same bits; spring_castor's set compiles in a third of the time)
COLD = ("jac_ode", "outputs", "project_q_step", "project_qd", "initial_guess")


def name_of(structure, caregiver: str, rolling: str, method: str) -> str:
    """The set's name (and the prefix of its C symbols): ``sim_<model key>``."""
    return f"sim_{function_cache.model_key(structure, caregiver, rolling, method)}"


def kernels(structure=None, caregiver="constraint", rolling="exact", method="tmt") -> function_cache.FunctionSet:
    """The compiled Functions and the layouts of one model variant (``structure=None``: the thesis model)."""
    name = name_of(structure, caregiver, rolling, method)
    return function_cache.cached_set(name, lambda: build(name, structure, caregiver, rolling, method))


def build(name: str, structure, caregiver: str, rolling: str, method: str) -> function_cache.FunctionSet:
    """The set from the symbolic model (what `kernels` compiles once per model version)."""
    from .model import chair_model, model
    m = model(caregiver, rolling, method) if structure is None else chair_model(structure, caregiver, rolling,
                                                                                 method)
    n_q = m.q.numel()
    Y, p, dt = ca.SX.sym("Y", 2 * n_q), ca.SX.sym("p", m.p.numel()), ca.SX.sym("dt")
    qdd, _ = m["rhs"](Y[:n_q], Y[n_q:], p)
    empty = ca.SX(0, 1)
    ode = ca.Function(f"{name}_ode", [ca.SX.sym("t"), Y, ca.SX.sym("z", 0), ca.vertcat(p, dt), ca.SX.sym("u", 0)],
                      [dt * ca.vertcat(Y[n_q:], qdd), empty, empty, empty], ca.dyn_in(), ca.dyn_out(),
                      {"cse": True, "is_diff_in": [False, True, False, False, False]})
    q, qd = m.q, m.qd
    _, lam = m["rhs"](q, qd, m.p)
    T, V = m["energy"](q, qd, m.p)
    outputs = ca.Function(f"{name}_outputs", [q, qd, m.p], [lam, m["reactions"](q, qd, m.p),
                                                             m["violation"](q, qd, m.p), T + V],
                          ["q", "qd", "p"], list(OUT), {"cse": True})
    functions = {"ode": ode, "jac_ode": _jacobian(m, ode), "outputs": outputs,
                 **{k: function_cache.renamed(m[k], f"{name}_{k}")
                    for k in ("project_q_step", "project_qd", "initial_guess")}}
    names = {c: {k: m.name(k, c) for k in CASTOR_ENTRIES if _has_entry(m, k, c)} for c in m.castors}
    planar = {e.name for e in (Q["x_B"], Q["y_B"], Q["zeta_z"])}
    settling = [e.name for part in m.system.parts if part.name in ("body", "axle")
                for e in part.coordinates if e.name not in planar]
    meta = {"layouts": {k: _layout_data(m.layouts[k]) for k in LAYOUTS}, "castors": list(m.castors),
            "names": names,
            "wheel_rows": {w: f"normal_{w}" for w in getattr(m.binding, "wheels", ())
                           if f"normal_{w}" in m.layouts["lambda"]},
            "settling": [names[c]["delta"] for c in m.castors] + settling}
    return function_cache.FunctionSet(functions, meta, cold=COLD)


def _jacobian(m, f: ca.Function) -> ca.Function:
    """``jac_<name>`` of the ODE function f (the signature of ``f.jacobian()``; see the module)."""
    n_p, n_c, n_q = m.p.numel(), m.n_c, m.q.numel()
    Y, p, s = ca.SX.sym("Y", 2 * n_q), ca.SX.sym("p", n_p), ca.SX.sym("s", n_q + n_c)
    q, qd = Y[:n_q], Y[n_q:]
    C_q = m["C_q"](q, p)
    A = ca.blockcat([[m["M_bar"](q, p), C_q.T], [C_q, ca.SX.zeros(n_c, n_c)]])
    b = ca.vertcat(m["f"](q, qd, p), -m["Cqq_qd"](q, qd, p))
    Ab = ca.Function(f"{f.name()}_A_b", [Y, p], [A, b], {"cse": True})
    dr = ca.Function(f"{f.name()}_dr", [Y, p, s], [ca.jacobian(A @ s - b, Y)], {"cse": True})
    # the signature of f.jacobian() (inputs, then the nominal outputs; d out_i / d in_j), written out (AD
    # through the symbolic solve only for it took 2 s for spring_castor): only d ode / d x is not zero (the
    # other inputs are not differentiable), on the sparsity of f.jacobian()'s, found by propagation (CVODES'
    # sparse linear algebra follows it: another pattern changes the path at 1e-11)
    in_names = [*f.name_in(), *(f"out_{n}" for n in f.name_out())]
    ins = [ca.MX.sym(f.name_in(i), f.sparsity_in(i)) for i in range(f.n_in())]
    ins += [ca.MX.sym(f"out_{f.name_out(i)}", ca.Sparsity(f.size1_out(i), f.size2_out(i))) for i in range(f.n_out())]
    Ym, pm = ins[f.index_in("x")], ins[f.index_in("p")]
    A_m, b_m = Ab(Ym, pm[:n_p])
    sol = ca.solve(A_m, b_m, "qr")
    dsol = -ca.solve(A_m, ca.densify(dr(Ym, pm[:n_p], sol)), "qr")
    J = pm[n_p] * ca.vertcat(ca.horzcat(ca.MX(n_q, n_q), ca.MX.eye(n_q)), dsol[:n_q, :])
    names, outs = [], []
    for i in range(f.n_out()):
        for j in range(f.n_in()):
            names.append(f"jac_{f.name_out(i)}_{f.name_in(j)}")
            outs.append(ca.project(J, f.sparsity_jac(j, i)) if (f.name_out(i), f.name_in(j)) == ("ode", "x")
                        else ca.MX(f.nnz_out(i), f.nnz_in(j)))
    return ca.Function(f"jac_{f.name()}", ins, outs, in_names, names)


def _has_entry(m, kind: str, castor: str) -> bool:
    """Whether the castor has entry ``kind`` (a castor whose tyre slips has no no-slip row "tangent")."""
    try:
        m.name(kind, castor)
    except KeyError:
        return False
    return True


def _layout_data(layout: Layout) -> dict:
    return {"name": layout.name, "doc": layout.doc,
            "entries": [[e.name, e.unit, e.symbol, e.equation, e.doc] for e in layout]}


def layout(data: dict) -> Layout:
    """A layout of ``meta["layouts"]``."""
    return Layout(data["name"], [Entry(*e) for e in data["entries"]], data["doc"])


#: the outputs of ``outputs``, by name (index into its result list)
OUT = {name: i for i, name in enumerate(("lam", "reactions", "violation", "energy"))}
