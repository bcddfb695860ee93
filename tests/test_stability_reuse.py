"""The REPORT section's shortcuts in castor_casadi.stability.critical_speeds (issue 13, `study all`): a
speed sweep's modes reused give the same crossings bit for bit; a bisection stopped at the printed decimals
gives the printed speed of the full refinement, within CRITICAL_OFFSET / 4 of it, with the same mode."""
import numpy as np
import pytest

from castor_casadi import stability as st
from castor_casadi.chair import builtin
from castor_casadi.studies.stability_report import CRITICAL_DECIMALS, SPEED_RANGE

SPEEDS = np.linspace(*SPEED_RANGE, 30)                       # the report's sweep


def _key(c):
    return c.speed, c.stabilising, c.mode.kind, c.mode.dominant, c.mode.eigenvalue


def test_known_sweep_and_printed_decimals_keep_the_critical_speed():
    chair = st.with_castor_masses(builtin("thesis").with_(phi_y=0.1))          # the rake's crossing
    full = st.critical_speeds(chair, SPEEDS)
    s = st.sweep(chair, "v_wc", SPEEDS)
    assert [_key(c) for c in st.critical_speeds(chair, SPEEDS, known=s)] == [_key(c) for c in full]
    fast = st.critical_speeds(chair, SPEEDS, known=s, decimals=CRITICAL_DECIMALS)
    assert len(full) == len(fast) == 1
    (a,), (b,) = full, fast
    assert f"{a.speed:.{CRITICAL_DECIMALS}f}" == f"{b.speed:.{CRITICAL_DECIMALS}f}" == "0.523"
    assert abs(a.speed - b.speed) <= 0.25 * st.sweeps.CRITICAL_OFFSET * a.speed and a.speed != b.speed
    assert (a.stabilising, a.mode.kind, a.mode.dominant) == (b.stabilising, b.mode.kind, b.mode.dominant)
    assert b.mode.eigenvalue.real > 0                         # classified on the unstable side, as a's


def test_known_sweep_must_be_a_speed_sweep_with_the_same_settings():
    chair = st.with_castor_masses(builtin("thesis"))
    s = st.sweep(chair, "castor_mass", [1.0], v_wc=0.8)
    with pytest.raises(ValueError, match="known sweep runs over castor_mass"):
        st.critical_speeds(chair, SPEEDS, known=s)
