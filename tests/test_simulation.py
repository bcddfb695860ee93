"""Multibody simulation: energy conservation without dissipation, constraint drift, the exact rolling
constraint with wheel inertia, and the protocol's stop at |delta_dot| < 0.01 rad/s."""
import numpy as np
import pytest

from castor_casadi.model import model
from castor_casadi.parameters import Parameters
from castor_casadi.simulation import Simulator, simulate

MASSIVE = dict(m_w=1.5, m_f=1.0, I_w_s=0.007, I_w_d=0.0035, I_f1=0.002, I_f2=0.003, I_f3=0.0015)


def free_rolling(**extra):
    return Parameters.table_ii(phi_x=0.1, phi_y=0.05, sigma=0.05, L_ey=0.005, f_rf=0.0, f_rr=0.0,
                               F_P=0.0, M_P=0.0, r_turn=3.0, **MASSIVE, **extra)


@pytest.mark.slow
def test_energy_conserved_in_free_rolling():
    P = free_rolling()
    q0 = np.array([0, 0, 0, 0, 0.4, -P.r_w - P.L_df])          # castor swivelled: it shimmies
    res = simulate(P, caregiver="free", t_end=5.0, dt_out=0.05, stop_at_steady=False, q0=q0,
                   record_energy=True, drift_tol=1e-10)
    E = res.energy
    assert res.t[-1] == pytest.approx(5.0)
    assert np.ptp(res.q[:, 4]) > 0.1                            # the swivel really moved
    assert np.abs(E - E[0]).max() <= 1e-9 * abs(E[0])      # issue: 1e-7; measured 1.6e-10
    assert res.max_violation <= 1e-9


@pytest.mark.slow
def test_exact_rolling_constraint_keeps_material_contact_point_at_rest():
    P = free_rolling()
    q0 = np.array([0, 0, 0, 0, 0.4, -P.r_w - P.L_df])
    m = model("free", "exact")
    res = simulate(P, caregiver="free", t_end=1.0, dt_out=0.02, stop_at_steady=False, q0=q0, drift_tol=1e-10)
    p = P.to_vector()
    v_mat = np.array([m["contact"](q, qd, p)[0].full().ravel() for q, qd in zip(res.q, res.qd)])
    assert np.abs(v_mat).max() <= 1e-9
    # Eq. 40 as printed lets the material point slide along l while the castor swivels
    res_t = simulate(P, caregiver="free", rolling="thesis", t_end=1.0, dt_out=0.02, stop_at_steady=False, q0=q0)
    v_t = np.array([m["contact"](q, qd, p)[0].full().ravel() for q, qd in zip(res_t.q, res_t.qd)])
    assert np.abs(v_t).max() > 1e-3


def test_stops_at_protocol_steady_state():
    P = Parameters.table_ii(phi_x=0.1, r_turn=2.0)
    res = simulate(P, t_end=3.0)
    assert res.reached_steady and abs(res.final["delta_dot"]) < 0.01 and res.t[-1] < 1.0
    assert np.abs(res.qd[:, 0] * np.cos(res.q[:, 2]) + res.qd[:, 1] * np.sin(res.q[:, 2]) - 0.8).max() <= 1e-9


def test_projection_onto_constraints():
    sim = Simulator()
    P = Parameters.table_ii(phi_x=0.1, phi_y=0.1, r_turn=2.0)
    p = P.to_vector()
    q, qd = sim.project([0.1, -0.2, 0.3, 1.0, 0.5, -0.1], np.ones(6), p)
    assert sim.violation(q, qd, p) <= 1e-12


def test_thesis_and_exact_rolling_agree_for_a_massless_wheel():
    P = Parameters.table_ii(phi_x=0.1, phi_y=0.05, r_turn=2.0)
    a = simulate(P, rolling="exact", t_end=0.3, stop_at_steady=False)
    b = simulate(P, rolling="thesis", t_end=0.3, stop_at_steady=False)
    assert np.abs(a.reactions - b.reactions).max() <= 1e-7 * np.abs(a.reactions).max()
