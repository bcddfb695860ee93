"""`--no-plot` on every command that draws (issue 23 item 4): the numbers and CSV files without figures,
and without importing matplotlib."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from castor_casadi.cli import build_parser

ROOT = Path(__file__).resolve().parents[1]
#: the commands that draw a figure (each has --no-plot)
DRAWING = ("simulate", "optimise", "stability", "bicycle", "study")

_PROBE = """
import sys
from castor_casadi.cli import main
status = main(sys.argv[1:])
print("MATPLOTLIB" if "matplotlib" in sys.modules else "NO-MATPLOTLIB", status)
"""


@pytest.mark.parametrize("command", DRAWING)
def test_every_drawing_command_takes_no_plot(command):
    argv = [command, "all"] if command == "study" else [command]
    assert build_parser(command).parse_args([*argv, "--no-plot"]).no_plot is True


@pytest.mark.heavy                                  # whole commands in subprocesses
@pytest.mark.parametrize("args, files", [
    (["bicycle", "--speeds", "0:10:11"], ["bicycle.csv"]),
    (["stability", "--speeds", "0.5:1.5:3", "--trails", "0.03:0.06:2", "--mass-scales", "0.5:1:2"],
     ["stability.csv", "stability_L_ex.csv", "stability_castor_mass.csv"]),
], ids=["bicycle", "stability"])
def test_no_plot_writes_the_csv_files_only(tmp_path, args, files):
    out = tmp_path / "out"
    done = subprocess.run([sys.executable, "-c", _PROBE, *args, "--no-plot", "--out", str(out)], cwd=ROOT,
                          capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines()[-1] == "NO-MATPLOTLIB 0"
    assert sorted(p.name for p in out.iterdir()) == sorted(files)
    with_plot = subprocess.run([sys.executable, "-m", "castor_casadi", *args, "--json", "--out", str(tmp_path / "p")],
                               cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert with_plot.returncode == 0, with_plot.stderr
    assert any(Path(f).suffix == ".png" for f in json.loads(with_plot.stdout)["files"])
