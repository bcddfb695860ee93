"""Lagrange (F.C) and TMT (F.D) must give the same equations of motion (Section VI-A)."""
import numpy as np
import pytest

from castor_casadi.model import model
from conftest import random_design

RTOL = 1e-9


def random_state(rng):
    q = np.array([rng.normal(), rng.normal(), rng.uniform(-np.pi, np.pi), rng.uniform(-np.pi, np.pi),
                  rng.uniform(-np.pi, np.pi), rng.uniform(-0.35, -0.2)])
    return q, rng.normal(size=6)


@pytest.mark.parametrize("caregiver", ["constraint", "free"])
@pytest.mark.parametrize("rolling", ["exact", "thesis"])
def test_lagrange_equals_tmt(rng, caregiver, rolling):
    tmt, lag = model(caregiver, rolling, "tmt"), model(caregiver, rolling, "lagrange")
    for masses in (True, False):
        for _ in range(10):
            p = random_design(rng, masses=masses).to_vector()
            q, qd = random_state(rng)
            for name, args in (("M_bar", (q, p)), ("f", (q, qd, p))):
                a, b = tmt[name](*args).full(), lag[name](*args).full()
                assert np.abs(a - b).max() <= RTOL * max(1.0, np.abs(a).max()), name
            (qdd_a, lam_a), (qdd_b, lam_b) = tmt["rhs"](q, qd, p), lag["rhs"](q, qd, p)
            Mq = tmt["M_bar"](q, p).full() @ qdd_a.full()
            Mq_b = lag["M_bar"](q, p).full() @ qdd_b.full()
            assert np.abs(Mq - Mq_b).max() <= RTOL * max(1.0, np.abs(Mq).max())
            assert np.abs(lam_a.full() - lam_b.full()).max() <= RTOL * max(1.0, np.abs(lam_a.full()).max())


def test_equations_of_motion_are_satisfied(rng):
    """rhs solves Eq. 48 itself (M q_dd + C_q^T lam = f, C_q q_dd = -C_qq q_dot)."""
    m = model()
    p = random_design(rng).to_vector()
    q, qd = random_state(rng)
    qdd, lam = (x.full().ravel() for x in m["rhs"](q, qd, p))
    M, Cq = m["M_bar"](q, p).full(), m["C_q"](q, p).full()
    f, cqq = m["f"](q, qd, p).full().ravel(), m["Cqq_qd"](q, qd, p).full().ravel()
    assert np.allclose(M @ qdd + Cq.T @ lam, f, rtol=0, atol=1e-9 * np.abs(f).max())
    assert np.allclose(Cq @ qdd, -cqq, rtol=0, atol=1e-9 * max(1, np.abs(cqq).max()))


@pytest.mark.parametrize("caregiver", ["constraint", "free"])
def test_lagrange_equals_tmt_on_admissible_states(rng, caregiver):
    """The same on states projected onto the constraint manifold (Appendix F.E)."""
    from castor_casadi.simulation import Simulator
    sim = Simulator(caregiver)
    tmt, lag = model(caregiver, "exact", "tmt"), model(caregiver, "exact", "lagrange")
    for _ in range(10):
        p = random_design(rng).to_vector()
        q, qd = sim.project(*random_state(rng), p)
        assert sim.violation(q, qd, p) <= 1e-12
        (qdd_a, lam_a), (qdd_b, lam_b) = tmt["rhs"](q, qd, p), lag["rhs"](q, qd, p)
        for a, b in ((qdd_a.full(), qdd_b.full()), (lam_a.full(), lam_b.full())):
            assert np.abs(a - b).max() <= RTOL * max(1.0, np.abs(a).max())


def test_mirror_symmetry_of_the_simulation():
    """phi_x -> -phi_x with r_turn -> -r_turn flips F_t and M'_P over the whole transient."""
    from castor_casadi.parameters import Parameters
    from castor_casadi.simulation import simulate
    P = Parameters.table_ii(phi_x=0.1, phi_y=0.05, r_turn=2.0)
    a = simulate(P, t_end=0.5, stop_at_steady=False)
    b = simulate(P.with_(phi_x=-0.1, r_turn=-2.0), t_end=0.5, stop_at_steady=False)
    scale = np.abs(a.reactions).max()
    assert np.abs(a.reactions[:, 0] + b.reactions[:, 0]).max() <= 1e-8 * scale     # F_t
    assert np.abs(a.reactions[:, 1] - b.reactions[:, 1]).max() <= 1e-8 * scale     # F_P
    assert np.abs(a.reactions[:, 2] + b.reactions[:, 2]).max() <= 1e-8 * scale     # M'_P
    assert np.abs(a.q[:, 4] + b.q[:, 4]).max() <= 1e-9                             # delta
