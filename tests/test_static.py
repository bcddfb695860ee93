"""Preferred static orientation (Section II-D, Eq. 11) and the start-up energy barrier."""
import math

import numpy as np
import pytest

from castor_casadi.cli import main
from castor_casadi.parameters import Parameters
from castor_casadi.static import potential, preferred_orientation


def eq11(P):
    """Eq. 11: l_pref = -(d3 - (d3.n) n)/|...| (valid for sigma = L_ey = 0)."""
    d3 = np.array([math.sin(P.phi_y) * math.cos(P.phi_x), -math.sin(P.phi_x), math.cos(P.phi_y) * math.cos(P.phi_x)])
    h = d3[:2]
    return -h / np.linalg.norm(h)


@pytest.mark.parametrize("phi_x, phi_y", [(0.1, 0.0), (0.0, 0.1), (0.05, 0.1), (-0.15, -0.07)])
def test_minimum_potential_is_eq11(phi_x, phi_y):
    P = Parameters.table_ii(phi_x=phi_x, phi_y=phi_y)
    s = preferred_orientation(P)
    assert np.allclose(s.l_pref[:2], eq11(P), atol=1e-9)
    assert potential(P, [s.delta_pref])["dV"][0, 0] == pytest.approx(0.0, abs=1e-9)


def test_barrier_is_the_rise_of_potential():
    P = Parameters.table_ii(phi_x=0.1)
    s = preferred_orientation(P, delta_run=0.0)
    V = potential(P, [s.delta_pref, 0.0])["V"].ravel()
    assert s.barrier == pytest.approx(V[1] - V[0], rel=1e-9) and s.barrier > 0
    # Appendix D, A.82: the height of D at delta = 0 and at the preferred delta = pi/2
    h = lambda d: (P.L_df * math.cos(P.phi_x) + P.r_w * math.sqrt(math.cos(P.phi_x) ** 2
                   + math.sin(d) ** 2 * math.sin(P.phi_x) ** 2) - P.L_ex * math.sin(d) * math.sin(P.phi_x))
    assert s.barrier == pytest.approx(P.P_f * P.m_wc * P.g * (h(0.0) - h(math.pi / 2)), rel=1e-12)


def test_appendix_d_height_change():
    P = Parameters.table_ii(phi_x=math.radians(6), L_ex=0.1, a_f1=0.5)
    s = preferred_orientation(P)
    assert s.height_change == pytest.approx(2 * 0.1 * math.sin(math.radians(6)), rel=1e-6)   # A.85: 2.09 cm


def test_upright_castor_has_no_barrier(capsys):
    s = preferred_orientation(Parameters.table_ii())
    assert abs(s.barrier) <= 1e-9 and s.height_change <= 1e-12
    assert main(["static", "--set", "phi_x=0.1"]) == 0
    assert "start-up barrier" in capsys.readouterr().out
