"""Floor surfaces are records (parameters.Surface) in one registry (parameters.SURFACE_TABLE): Table I's two
floors, and a surface added there is in every --surface choice, every chair and design, and every
figure's legend."""
import json
from types import SimpleNamespace

import numpy as np
import pytest

from castor_casadi import parameters
from castor_casadi.chair import builtin
from castor_casadi.cli import main
from castor_casadi.parameters import SURFACES, Parameters, Surface, surface, surface_names

LINOLEUM = Surface("linoleum", 0.012, 0.004, "linoleum", "linoleum floor", ":", "full", "1", 7.0,
                   "a floor made up for the test")


def test_table_i_floors_are_the_registry():
    assert surface_names() == ("hard", "carpet")
    assert surface("carpet").coefficients == {"f_rf": 0.035, "f_rr": 0.015} and surface("hard").source == "Table I"
    assert dict(SURFACES) == {"hard": {"f_rf": 0.02, "f_rr": 0.005}, "carpet": {"f_rf": 0.035, "f_rr": 0.015}}
    with pytest.raises(parameters.ParameterError, match=r"surface = 'ice' is unknown; allowed: hard, carpet"):
        Parameters.table_ii("ice")


@pytest.fixture
def linoleum(monkeypatch):
    monkeypatch.setitem(parameters.SURFACE_TABLE, "linoleum", LINOLEUM)
    return LINOLEUM


def test_a_new_surface_is_one_record(linoleum, capsys):
    """The one record makes --surface linoleum a choice of every command, a floor of Parameters and of
    every chair, and a key of the coefficient view (design/ reads it)."""
    with pytest.raises(SystemExit):
        main(["steady", "--help"])
    assert "linoleum" in capsys.readouterr().out
    assert main(["steady", "--surface", "linoleum", "--json"]) == 0
    point = json.loads(capsys.readouterr().out)
    P = Parameters.table_ii("linoleum")
    assert (P.f_rf, P.f_rr) == (0.012, 0.004)
    assert point["F_P"] == pytest.approx(P.m_wc * P.g * (P.P_f * P.f_rf + P.P_r * P.f_rr), rel=1e-12)   # Eq. 16
    assert builtin("four_wheel").on("linoleum").environment.f_rf == 0.012
    assert SURFACES["linoleum"] == {"f_rf": 0.012, "f_rr": 0.004} and list(SURFACES)[-1] == "linoleum"


def _fake_sim7():
    """A sim. 7 result with made-up numbers on every registered floor (what figure_sim7 reads)."""
    from castor_casadi.studies import TABLE_III
    st = TABLE_III["sim7"]
    x = np.linspace(0.1, 0.9, 5)
    rows = len(st.lines_coarse)

    def block(method, s, cant=None):
        data = {k: np.outer(np.arange(1, rows + 1), x + len(s)) for k in ("F_t", "M_minus_P", "F_P", "b_P")}
        return SimpleNamespace(x=x, data=data)
    return SimpleNamespace(study=st, coarse=True, block=block, base=Parameters())


def test_a_new_surface_is_in_the_figures(linoleum):
    """figure_sim7 draws every registered floor in its line style and names it in the legend."""
    from castor_casadi.studies.figures import figure_sim7
    fig = figure_sim7(_fake_sim7())
    texts = [t.get_text() for legend in fig.legends for t in legend.get_texts()]
    assert {"hard floor", "carpet", "linoleum"} <= set(texts)
    styles = {line.get_linestyle() for ax in fig.axes for line in ax.get_lines()}
    assert ":" in styles and "--" in styles and "-" in styles
