"""The command line is a thin layer over the library; these run it in-process."""
import json

import numpy as np
import pytest

from castor_casadi.cli import main
from castor_casadi.parameters import Parameters
from castor_casadi.steady.thesis import solve_steady


def test_simulate_reaches_steady_state_and_prints_reactions(tmp_path, capsys):
    assert main(["simulate", "--set", "phi_x=0.1", "--set", "r_turn=2", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "steady state reached" in out
    for key in ("F_t = ", "F_P = ", "M'_P = "):
        assert key in out
    rows = [l for l in (tmp_path / "simulation.csv").read_text().splitlines() if not l.startswith("#")]
    header, data = rows[0], np.array([[float(x) for x in r.split(",")] for r in rows[1:]])
    assert header.split(",")[0] == "t [s]" and "lambda_tangent [N]" in header and "F_t [N]" in header
    s = solve_steady(Parameters.table_ii(phi_x=0.1, r_turn=2.0))
    F_t = data[-1, header.split(",").index("F_t [N]")]
    assert F_t == pytest.approx(s.F_t, rel=1e-3)        # the protocol stops at |delta_dot| < 0.01 rad/s
    assert (tmp_path / "simulation.png").stat().st_size > 10_000


def test_steady_json_keys(capsys):
    assert main(["steady", "--set", "phi_x=0.1", "--curvature", "-1:1:3", "--json"]) == 0
    lines = capsys.readouterr().out.strip().splitlines()
    assert len(lines) == 3
    keys = ["delta", "z_D", "F_t", "F_l", "F_n", "F_P", "M_prime_P", "M_minus_P", "b_P", "M_P",
            "F_rear_lateral", "branch", "stable", "eigenvalue", "residual", "castors", "wheels", "warnings",
            "provenance"]
    points = [json.loads(l) for l in lines]
    assert all(list(p) == keys for p in points)
    assert points[2]["castors"] == [{k: points[2][k] for k in ("delta", "z_D", "F_t", "F_l", "F_n", "stable",
                                                               "eigenvalue", "branch")} | {"name": "f1"}]
    assert [w["name"] for w in points[2]["wheels"]] == ["f1", "r1", "r2"]
    s = solve_steady(Parameters.table_ii(phi_x=0.1), 1.0)
    assert points[2]["F_t"] == pytest.approx(s.F_t, rel=1e-12) and points[2]["branch"] == "trailing"


def test_steady_csv_and_r_turn(tmp_path, capsys):
    path = tmp_path / "s.csv"
    assert main(["steady", "--surface", "carpet", "--r-turn", "-2", "--csv", str(path)]) == 0
    text = path.read_text()
    assert "kappa [1/m]" in text and "f_rf = 0.035" in text


def test_bad_input_gives_named_error(capsys):
    assert main(["steady", "--set", "P_f=2"]) == 2
    assert "P_f = 2.0 - is outside the allowed range [0, 1]" in capsys.readouterr().err
    assert main(["steady", "--set", "v_wc=0", "--curvature", "0"]) == 2
    assert "v_wc = 0" in capsys.readouterr().err
    assert main(["steady", "--set", "phi_x"]) == 2
    assert "expected NAME=VALUE" in capsys.readouterr().err


def test_params_lists_layout_and_saves(tmp_path, capsys):
    path = tmp_path / "d.toml"
    assert main(["params", "--set", "phi_x=0.05", "--save", str(path)]) == 0
    assert "kappa" in capsys.readouterr().out
    assert Parameters.from_toml(path).phi_x == 0.05
    assert main(["steady", "--config", str(path), "--curvature", "0", "--json"]) == 0
