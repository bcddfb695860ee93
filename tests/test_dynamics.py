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
