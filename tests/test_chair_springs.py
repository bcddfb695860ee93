"""Chair models in the "springs" load mode (the chair heaves, pitches and rolls on a spring and damper per
wheel; a contact row per fixed wheel): the layouts, the static rest state (the loads carry the weight;
moment balance about the deformed contacts) and the rigid plate on equal stiff springs (closed form) as the
limit k -> inf. Lagrange = TMT, power balance with springs and dampers and mirror symmetry:
tests/test_chair_invariants.py."""
import dataclasses

import casadi as ca
import numpy as np
import pytest

from castor_casadi.chair import Body, Chair, Spring, builtin
from castor_casadi.model import chair_model

THESIS = builtin("thesis")


def springs_chair(h_G=0.3) -> Chair:
    """The thesis's three-wheeler in springs mode: castor f1 on a 20 kN/m spring with 10 mm preload, the
    rear wheels on 100 kN/m tyres; G at the thesis's a_G, 0.3 m above the ground."""
    castor = dataclasses.replace(THESIS.castors[0], support=Spring(k=2e4, c=100.0, dz=0.01))
    wheels = tuple(dataclasses.replace(w, support=Spring(k=1e5, c=300.0)) for w in THESIS.wheels)
    body = Body(a_G=0.44 / 3, b_G=0.0, h_G=h_G)
    return Chair("three_springs", body, (castor,), wheels, "springs", THESIS.environment, THESIS.use)


CHAIR = springs_chair()
STRUCTURE = CHAIR.structure


def test_springs_layouts():
    """The springs-mode coordinates (heave, pitch, roll after the planar ones; a slider per fixed wheel)
    and the contact rows first (castor, then each fixed wheel). Lagrange = TMT, power balance with dampers
    and mirror symmetry of this chair: tests/test_chair_invariants.py (case three_springs)."""
    m = chair_model(STRUCTURE, "free")
    assert m.layouts["q"].names == ("x_B", "y_B", "zeta_z", "z_B", "zeta_y", "zeta_x", "theta", "delta",
                                    "z_D", "z_H_r1", "z_H_r2")
    assert m.constraint_names[:3] == ("normal", "normal_r1", "normal_r2")


def rest_state(m, v: dict, guess_load=-300.0, locked=False):
    """The rest state (qd = 0, x_B = y_B = zeta_z = theta = delta = 0) of a springs-mode chair with p
    values ``v``: Newton on the vertical coordinates and the contact multipliers (the horizontal rows of
    an upright or straight-ahead chair need no friction). ``locked``: the castors are held at delta = 0 by
    a swivel lock (a moment about d3 between fork and chair, which enters the swivel rows only), so the
    swivel rows are not checked (a canted castor's load turns it). Returns (q, F_n per contact row, p)."""
    names, n_h = m.layouts["q"].names, m.system.n_h
    vertical = [i for i, n in enumerate(names) if n in ("z_B", "zeta_y", "zeta_x") or n.startswith(("z_D", "z_H"))]
    p = m.layouts["p"].pack(v)
    x, lam_n = ca.SX.sym("x", len(vertical)), ca.SX.sym("lam_n", n_h)
    q = ca.SX(m.layouts["q"].pack({n: 0.0 for n in names}))
    for j, i in enumerate(vertical):
        q[i] = x[j]
    zero = ca.SX.zeros(len(names))
    eom = m["f"](q, zero, p) - m["C_q"](q, p)[:n_h, :].T @ lam_n
    residual = ca.vertcat(m["C"](q, zero, p)[:n_h], eom[vertical] / v["m_wc"] / v["g"])
    solve = ca.rootfinder("rest", "newton", ca.Function("r", [ca.vertcat(x, lam_n)], [residual]),
                          {"abstol": 1e-10, "max_iter": 50, "error_on_fail": False})
    guess = [m["initial_guess"](p)[0][i] for i in vertical] + [guess_load] * n_h
    sol = solve(ca.vertcat(*guess)).full().ravel()
    state = ca.DM(m.layouts["q"].pack({n: 0.0 for n in names}))
    for j, i in enumerate(vertical):
        state[i] = sol[j]
    F_n = -sol[len(vertical):]
    rest = m["f"](state, np.zeros(len(names)), p).full().ravel() - m["C_q"](state, p).full()[:n_h].T @ -F_n
    swivel = np.array([n.startswith("delta") for n in names])
    W = v["m_wc"] * v["g"]
    assert np.abs(rest[~swivel]).max() <= 1e-9 * W                   # rest needs no friction
    if not locked:
        assert np.abs(rest[swivel]).max() <= 1e-5 * W * v[m.castors[0] + ".L_ex"]   # stems tilted by the springs
    return state, F_n, p


def test_springs_rest_state_carries_the_weight():
    """At rest (qd = 0) on the straight-ahead castor: the contact loads sum to the weight (chair, fork,
    wheel) to 1e-12 and their moments about G's vertical balance to 1e-9 N m, with the deformed geometry;
    the castor carries more than its preload."""
    m = chair_model(STRUCTURE, "free")
    v = dict(zip(m.layouts["p"].names, CHAIR.to_vector())) | {"f1.m_w": 1.0, "f1.m_f": 0.8}
    state, F_n, p = rest_state(m, v)
    weight = (v["m_wc"] + v["f1.m_w"] + v["f1.m_f"]) * v["g"]
    assert abs(F_n.sum() - weight) <= 1e-12 * weight
    axle = m.system["axle"]
    contacts = ca.Function("contacts", [m.q, m.p], [ca.horzcat(m.system["f1"]["r_C"], axle["r_C_r1"],
                                                               axle["r_C_r2"]), m.system["body"]["r_G"],
                                                    m.system["f1"]["r_F"], m.system["f1"]["r_A"]])
    r_C, r_G, r_F, r_A = (c.full() for c in contacts(state, p))
    # moments about the vertical through G's ground point, of the loads and of the fork's and wheel's weights
    arm = lambda r: r[:2] - r_G[:2, 0]                                                       # noqa: E731
    moment = sum(F_n[i] * arm(r_C[:, i]) for i in range(3)) - v["g"] * (
        v["f1.m_f"] * arm(r_F[:, 0]) + v["f1.m_w"] * arm(r_A[:, 0]))
    assert np.abs(moment).max() <= 1e-9
    assert F_n[0] > v["f1.k"] * v["f1.dz"] and np.all(F_n > 0)


def four_wheeled_on_springs(k: float, b_G: float = 0.03) -> Chair:
    """Two upright castors at (0.44, +-0.2) m and the rear wheels, all on equal springs k without preload;
    G at (0.44/3, b_G), h_G = 0."""
    castors = tuple(dataclasses.replace(THESIS.castors[0], name=n, b_f=b, support=Spring(k=k))
                    for n, b in (("f1", 0.2), ("f2", -0.2)))
    wheels = tuple(dataclasses.replace(w, support=Spring(k=k)) for w in THESIS.wheels)
    return Chair("four_springs", Body(a_G=0.44 / 3, b_G=b_G, h_G=0.0), castors, wheels, "springs",
                 THESIS.environment, THESIS.use)


def plate_loads(chair) -> np.ndarray:
    """The rigid plate on equal springs (closed form, small motions): the wheels move with the chair but for
    their slides, so at a contact at (a, b) the spring is compressed by u = w - a zeta_y + b zeta_x more and
    carries k u there; the contacts are a castor's L_ex behind its mount (straight ahead) and a fixed wheel's
    below its hub: F = W S (A^T S)^-1 (1, a_G, b_G) with S rows (1, -a, b) and A rows (1, a, b) at the
    contacts (k cancels). (With the castors' contacts on one line a, rows at the mounts in S give the same
    loads: the mounts' rows are the contacts' times an invertible 3 x 3.)"""
    contacts = [(c.a_f - c.L_ex, c.b_f) for c in chair.castors] + [(w.a, w.b) for w in chair.wheels]
    S = np.array([[1.0, -a, b] for a, b in contacts])
    A = np.array([[1.0, a, b] for a, b in contacts])
    W = chair.body.m_wc * chair.environment.g
    return W * S @ np.linalg.solve(A.T @ S, [1.0, chair.body.a_G, chair.body.b_G])


@pytest.mark.heavy
def test_four_wheeled_chair_on_equal_stiff_springs_gives_the_plate_loads():
    """The loads at rest approach the closed-form plate loads like 1/k (the springs' deflection tilts the
    castors' stems and moves the contacts), to 1e-6 relative at k = 1e9 N/m; they sum to m_wc g to 1e-12."""
    errors = {}
    for k in (1e7, 1e8, 1e9):
        chair = four_wheeled_on_springs(k)
        m = chair_model(chair.structure, "free")
        _, F_n, _ = rest_state(m, dict(zip(m.layouts["p"].names, chair.to_vector())))
        plate = plate_loads(chair)
        W = chair.body.m_wc * chair.environment.g
        assert abs(F_n.sum() - W) <= 1e-12 * W
        errors[k] = np.abs(F_n - plate).max() / np.abs(plate).max()
    assert errors[1e9] <= 1e-6
    assert 5 < errors[1e7] / errors[1e8] < 20 and 5 < errors[1e8] / errors[1e9] < 20       # like 1/k
