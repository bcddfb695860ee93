"""Two goals that no test guarded (issue 24, item 8), each checked where a loosened rule would pass:

- a chair's load shares must sum to 1 within chair.TOLERANCE = 1e-9: shares off by 1e-6 or 5e-4 (inside a
  loosened 1e-3) are refused, in a chair file and by `Chair.with_`; off by 1e-12 they are accepted;
- a mode is stable only when its eigenvalue's real part is negative: the thesis design's free chair at
  0.3 m/s diverges at +0.86 1/s (docs/stability.md; between 0 and 1, where ``Re < 1`` would call it
  stable) and is reported unstable by the library, the sweep and the `stability` command's JSON.
"""
import json

import pytest

from castor_casadi import stability as st
from castor_casadi.chair import TOLERANCE, ChairError, builtin
from castor_casadi.chair.files import from_mapping
from castor_casadi.cli import main
from castor_casadi.stability.modes import Mode

THESIS_DESIGN = {"f1.phi_x": 0.05, "f1.phi_y": 0.1}


def _chair_file(shares) -> dict:
    f1, r1, r2 = shares
    return {"chair": {"name": "shares"}, "load": {"mode": "shares"},
            "castor": [{"name": "f1", "a_f": 0.44, "b_f": 0.0, "load_share": f1}],
            "wheel": [{"name": "r1", "a": 0.0, "b": 0.28, "r": 0.28, "load_share": r1},
                      {"name": "r2", "a": 0.0, "b": -0.28, "r": 0.28, "load_share": r2}]}


@pytest.mark.parametrize("off", [1e-6, -5e-4, 9e-4])
def test_shares_off_by_more_than_1e_9_are_refused(off):
    assert TOLERANCE == 1e-9
    with pytest.raises(ChairError, match=r"allowed: 1 within 1e-09"):
        from_mapping(_chair_file((1 / 3 + off, 1 / 3, 1 / 3)), "shares.toml")
    thesis = builtin("thesis")
    with pytest.raises(ChairError, match=r"allowed: 1 within 1e-09"):
        thesis.with_(**{"f1.share": thesis.castors[0].support.fraction + off})


def test_shares_within_1e_9_are_accepted():
    chair = from_mapping(_chair_file((1 / 3 + 1e-12, 1 / 3, 1 / 3)), "shares.toml")
    assert abs(sum(c.support.fraction for c in (*chair.castors, *chair.wheels)) - 1) < 2e-12


def test_a_mode_with_a_positive_real_part_below_one_is_unstable():
    for re, im, kind in [(0.3, 0.0, "real"), (0.99, 4.0, "oscillatory"), (1e-6, 0.0, "real")]:
        assert Mode(complex(re, im), kind, "yaw", {}).stable is False
        assert Mode(complex(-re, im), kind, "yaw", {}).stable is True
    assert Mode(0j, "neutral", "heading", {}).stable is None


def test_the_thesis_designs_slow_divergence_is_reported_unstable(capsys, tmp_path):
    chair = st.with_castor_masses(builtin("thesis").with_(**THESIS_DESIGN))
    modes, _, _ = st.modes_at(chair, 0.3)
    growing = [m for m in modes if m.kind != "neutral" and m.eigenvalue.real > 0]
    assert len(growing) == 1 and abs(growing[0].eigenvalue.real - 0.855) < 0.01     # +0.86 1/s, docs
    assert growing[0].stable is False
    assert all(m.stable is (m.eigenvalue.real < 0) for m in modes if m.kind != "neutral")
    assert main(["stability", "--set", "f1.phi_x=0.05", "--set", "f1.phi_y=0.1", "--speeds", "0.3:0.3:1",
                 "--trails", "0.05:0.05:1", "--mass-scales", "1:1:1", "--json", "--out", str(tmp_path)]) == 0
    data = json.loads(capsys.readouterr().out)
    text = json.dumps(data)
    assert '"stable": false' in text
    found = [m for m in _modes(data) if m["eigenvalue"][0] > 0 and m["kind"] != "neutral"]
    assert found and all(m["stable"] is False for m in found)


def _modes(data):
    """Every mode object in the command's JSON, wherever it is nested."""
    if isinstance(data, dict):
        if "eigenvalue" in data and "stable" in data:
            yield data
        for v in data.values():
            yield from _modes(v)
    elif isinstance(data, list):
        for v in data:
            yield from _modes(v)
