"""The small-angle steady state (Section III) approaches the exact root solve as the angles go to zero:
the error shrinks at least quadratically (halving every angle divides it by >= 4, within 10 %)."""
import numpy as np
import pytest

from castor_casadi.parameters import Parameters
from castor_casadi.steady.small_angle import small_angle_steady_state
from castor_casadi.steady.thesis import sweep

KAPPA = np.linspace(-1, 1, 9)
SCALES = (1, 0.5, 0.25, 0.125, 0.0625)


def errors(surface, swivel, **fixed):
    out = []
    for s in SCALES:
        P = Parameters.table_ii(surface, phi_x=0.2 * s, phi_y=0.1 * s, sigma=0.1 * s, **fixed)
        exact = sweep(P, kappa=KAPPA, swivel=swivel)
        approx = small_angle_steady_state(P, KAPPA, delta=exact["delta"])
        out.append([np.abs(np.asarray(approx[n], float) - exact[n]).max() for n in ("F_t", "F_P", "M_minus_P")])
    return np.array(out)


@pytest.mark.parametrize("surface", ["hard", "carpet"])
def test_small_angle_error_is_second_order_against_eq23(surface):
    e = errors(surface, "eq23")
    assert np.all(e[:-1] / e[1:] >= 3.6), e[:-1] / e[1:]


def test_small_angle_error_is_second_order_against_multibody_without_rolling_resistance():
    e = errors("hard", "multibody", f_rf=0.0)
    assert np.all(e[:-1] / e[1:] >= 3.6)


def test_rolling_resistance_couple_is_first_order():
    """With rolling resistance the multibody swivel moment has the extra F_l rho term (docs/physics.md), which is
    first order in the angles: the small-angle error against the multibody physics only halves."""
    e = errors("carpet", "multibody")
    ratios = e[-3:-1, 0] / e[-2:, 0]
    assert np.all((1.8 <= ratios) & (ratios <= 2.2)), ratios
