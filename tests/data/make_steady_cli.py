"""Write tests/data/steady_cli.json: what `castor-casadi steady` printed and wrote (JSON lines, CSV files,
tables) for thesis designs, the thesis chair and the four-wheeled chair, captured at commit 86dd661,
before the thesis chair's steady state became a binding onto the one solver (castor_casadi.steady) and
commands/steady_chair.py was merged into commands/steady.py. tests/test_steady_cli.py pins today's
output to it: the same keys, columns and comments, numbers to 1e-12.
Run from the repository root: ``python tests/data/make_steady_cli.py tests/data/steady_cli.json``.
"""
import contextlib
import io
import json
import sys
import tempfile
from pathlib import Path

from castor_casadi.cli import main

RUNS = {
    "thesis_point_json": ["steady", "--json"],
    "thesis_turn_json": ["steady", "--set", "phi_x=0.1", "--r-turn", "2", "--json"],
    "thesis_sweep_json": ["steady", "--set", "phi_x=0.1", "--curvature", "-1:1:5", "--json"],
    "thesis_sweep_csv": ["steady", "--set", "phi_x=0.1", "--curvature", "-1:1:5", "--csv", "@"],
    "thesis_point_csv": ["steady", "--set", "phi_x=0.1", "--r-turn", "2", "--csv", "@"],
    "thesis_eq23_json": ["steady", "--set", "phi_x=0.1", "--swivel", "eq23", "--curvature", "0,0.7", "--json"],
    "thesis_any_json": ["steady", "--set", "phi_y=-0.6", "--branch", "any", "--curvature", "0,0.1", "--json"],
    "thesis_table": ["steady", "--set", "phi_x=0.1", "--curvature", "0,0.5,1"],
    "thesis_chair_csv": ["steady", "--chair", "thesis", "--set", "phi_x=0.1", "--curvature", "0,0.5", "--csv", "@"],
    "thesis_chair_json": ["steady", "--chair", "thesis", "--set", "phi_x=0.1", "--r-turn", "2", "--json"],
    "four_wheel_point_json": ["steady", "--chair", "four_wheel", "--set", "f1.phi_x=0.08", "--r-turn", "2", "--json"],
    "four_wheel_sweep_json": ["steady", "--chair", "four_wheel", "--curvature", "0,0.5,10", "--branch", "any",
                              "--json"],
    "four_wheel_sweep_csv": ["steady", "--chair", "four_wheel", "--curvature", "0,0.5,1", "--csv", "@"],
    "four_wheel_point_csv": ["steady", "--chair", "four_wheel", "--r-turn", "2", "--csv", "@"],
    "four_wheel_table": ["steady", "--chair", "four_wheel", "--curvature", "0,0.5"],
}
out = {}
with tempfile.TemporaryDirectory() as tmp:
    for name, args in RUNS.items():
        path = Path(tmp) / f"{name}.csv"
        argv = [str(path) if a == "@" else a for a in args]
        buf, err = io.StringIO(), io.StringIO()
        with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(err):
            status = main(argv)
        assert status == 0, (name, err.getvalue())
        out[name] = {"args": args, "stdout": buf.getvalue().replace(str(path), "@"),
                     "stderr": err.getvalue(), "csv": path.read_text() if path.exists() else None}
json.dump(out, open(sys.argv[1], "w"), indent=1)
