"""`castor-casadi bench`: the full EoM set of a chair model in generated C, per state (issue 10's speed
goal: the four_wheel chair's full set at most 1 us per state).

The chair model's ``eom_set`` Function (M_bar, C_q, f, C_qq q_dot in one call, as `<chair>_eom_set` of
``codegen --chair``) is compiled by `backend.compiled` (the generator and options of the generated C) with
the loop over the states in C (`benchmark_peers.map_in_c`), as the thesis's ``full_set_c_per_state``,
and timed on N distinct states near the chair's projected initial state; the compiled values are checked
against the CasADi VM first.
"""
from __future__ import annotations

import numpy as np

from ..compiled import backend
from . import peers as benchmark_peers

CHAIR = "four_wheel"
GOAL = 1e-6          # s per state


def _states(m, p, n: int, seed: int = 20261215):
    """(q, qd) columns: n distinct states near the chair's projected initial state (as benchmark_peers)."""
    q0, qd0 = (np.asarray(v).ravel() for v in m["initial_guess"](p))
    q0 = np.asarray(m["project_q_step"](q0, p)[0]).ravel()
    rng = np.random.default_rng(seed)
    Q = q0[:, None] + rng.uniform(-0.05, 0.05, (q0.size, n))
    QD = qd0[:, None] + rng.uniform(-0.05, 0.05, (qd0.size, n))
    return Q, QD


def bench_chair_eom_set(repeat: int, n_map: int, name: str = CHAIR) -> dict:
    """Seconds per state of a built-in chair's full EoM set in compiled generated C (`bench_eom_set`)."""
    from ..chair import load_chair
    from ..model import chair_model
    chair = load_chair(name)
    return {"chair": name, **bench_eom_set(chair_model(chair.structure), chair.to_vector(), repeat, n_map, name)}


def bench_eom_set(m, p, repeat: int, n_map: int, label: str) -> dict:
    """Seconds per state of model m's full EoM set (``eom_set``) in compiled generated C with the loop over
    n_map states in C (wall and CPU, interleaved repeats), and its largest deviation from the CasADi VM
    relative to the largest value."""
    from .suite import _line, interleaved
    F = m["eom_set"]
    Q, QD = _states(m, p, n_map)
    X = np.vstack([Q, QD, np.repeat(p[:, None], n_map, axis=1)])
    kind = "generated C" if backend.backend() != "vm" else "CasADi VM"
    peer = benchmark_peers.c_loop_peer(f"{label}_eom_set", F, [Q.shape[0], QD.shape[0], p.size])
    got = peer.values(X)
    # the VM's values in the peer's order: each output dense (column-major) per state, states as columns
    want = np.vstack([o.full().reshape(F.size1_out(i), F.size2_out(i), n_map, order="F").reshape(-1, n_map, order="F")
                      for i, o in enumerate(F.map(n_map)(Q, QD, X[2 * Q.shape[0]:]))])
    deviation = float(np.max(np.abs(got - want)) / max(1.0, np.abs(want).max()))
    wall, cpu = interleaved({"c_loop": (peer.prepare(X), n_map)}, repeat)
    _line(f"{label}: full EoM set in {kind}, the loop over states in C (per state)", wall["c_loop"],
          f"(CPU {cpu['c_loop'] * 1e6:.3f} us; goal <= {GOAL * 1e6:g} us; max relative |C - VM| {deviation:.1e})")
    return {"per_state": wall["c_loop"], "per_state_cpu": cpu["c_loop"], "c_vs_vm": deviation,
            "n_q": int(Q.shape[0]), "n_lambda": int(F.sparsity_out(1).size1()), "n_p": int(p.size)}


#: issue 20's cost goal: the EoM set of a chair with relaxing tyres on every castor at most this many times
#: the rigid-tyre chair's (the same chair with castor masses, in the same run)
TYRE_GOAL = 1.5


def bench_relaxing_tyres(repeat: int, n_map: int, name: str = CHAIR) -> dict:
    """CPU seconds per state of the EoM set of ``name`` with realistic castor masses (rigid tyres) and of
    the same chair with relaxing tyres on every castor (stability.tyres' solid tyre: C_alpha, sigma_r),
    measured alike, and their ratio (goal <= TYRE_GOAL)."""
    from ..chair import load_chair
    from ..model import chair_model
    from ..stability import with_castor_masses
    from ..stability.tyres import castor_compliances
    rigid = with_castor_masses(load_chair(name))
    loads = rigid.rest_loads()
    tyres = rigid.with_(**{f"{c.name}.{k}": v for c in rigid.castors for k, v in castor_compliances(
        c, loads[c.name] + (c.m_f + c.m_w) * rigid.environment.g).items() if k in ("C_alpha", "sigma_r")})
    out = {}
    for label, chair in (("rigid", rigid), ("relaxing", tyres)):
        out[label] = bench_eom_set(chair_model(chair.structure), chair.to_vector(), repeat, n_map,
                                   f"{name}_{label}_tyres")
    ratio = out["relaxing"]["per_state_cpu"] / out["rigid"]["per_state_cpu"]
    print(f"  relaxing tyres over rigid tyres, CPU per state: {ratio:.3f} (goal <= {TYRE_GOAL:g})")
    return {"chair": name, "rigid": out["rigid"], "relaxing": out["relaxing"], "ratio_cpu": ratio}
