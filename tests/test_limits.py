"""Bad input is refused up front with one line that names the option or file (issue 24, items 4-6).

Every input the reliability check found unbounded, unchecked, silently accepted or leaking raw CasADi,
numpy or CVODES output ends with exit status 2 and one line ``castor-casadi CMD: error: ...`` naming the
option, parameter or file (one case per input, `BAD`); every option of every command has a check
(`checked.OPTIONS`), NaN is refused by every float option, and every parameter has the model's range
(checked where input enters: files and --set).
"""
import math
import os
import re
import resource
import subprocess
import sys
from pathlib import Path

import pytest

from castor_casadi import limits
from castor_casadi.cli import main
from castor_casadi.commands import HELP, checked
from castor_casadi.parameters import FIELD_NAMES, ParameterError, Parameters, metadata

ROOT = Path(__file__).resolve().parent.parent


def _error_line(capsys, argv) -> str:
    """Run the command line in-process; its exit status must be 2 and stderr one line."""
    try:
        status = main(argv)
    except SystemExit as exc:                      # argparse's refusals
        status = exc.code
    err = capsys.readouterr().err
    assert status == 2, (status, err)
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err and "CasADi" not in err, err
    assert lines[0].startswith(f"castor-casadi {argv[0]}: error: "), lines[0]
    return lines[0]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("inputs")
    paths = {"big_int.toml": "m_wc = 1" + "0" * 400 + "\n",
             "big_int_chair.toml": '[chair]\nname = "x"\nm_wc = 1' + "0" * 400 + "\n",
             "deep.toml": "a = " + "[" * 5000 + "]" * 5000 + "\n",
             "deep_tables.toml": "a = " + "{b = " * 40 + "1" + "}" * 40 + "\n",
             "empty.toml": "",
             "comments.toml": "# nothing but a comment\n\n",
             "too_big.toml": "# " + "x" * (limits.MAX_FILE_BYTES + 10) + "\n"}
    for name, text in paths.items():
        (d / name).write_text(text)
    os.mkfifo(d / "fifo.toml")
    return d


# (id, command line (a function of the inputs folder), what the one line must contain)
BAD = [
    # item 4: unbounded or unchecked input
    ("toml-400-digit-integer-config", lambda d: ["params", "--config", str(d / "big_int.toml")],
     ["big_int.toml", "401 digits"]),
    ("toml-400-digit-integer-chair", lambda d: ["steady", "--chair", str(d / "big_int_chair.toml")],
     ["big_int_chair.toml", "401 digits"]),
    ("config-dev-zero", lambda d: ["steady", "--config", "/dev/zero"], ["/dev/zero", "character device"]),
    ("chair-dev-zero", lambda d: ["steady", "--chair", "/dev/zero"], ["/dev/zero", "character device"]),
    ("config-fifo", lambda d: ["steady", "--config", str(d / "fifo.toml")], ["fifo.toml", "FIFO"]),
    ("chair-fifo", lambda d: ["simulate", "--chair", str(d / "fifo.toml")], ["fifo.toml", "FIFO"]),
    ("config-too-big", lambda d: ["params", "--config", str(d / "too_big.toml")],
     ["too_big.toml", "at most 4194304 bytes"]),
    ("curvatures-1e8-points", lambda d: ["optimise", "--objective", "free_moment", "--curvatures=0:1:100000000"],
     ["--curvatures", "100000000 points", "500"]),
    ("band-points-100001", lambda d: ["optimise", "--band-points", "100001"], ["--band-points = 100001", "2 to 500"]),
    ("starts-1000000", lambda d: ["optimise", "--starts", "1000000"], ["--starts = 1000000", "1 to 1000"]),
    ("spring-k-1e-300", lambda d: ["simulate", "--chair", "spring_castor", "--set", "f1.k=1e-300"],
     ["f1.k = 1e-300 N/m", "[1, 1e+10]"]),
    ("r-turn-1e-320-simulate", lambda d: ["simulate", "--set", "r_turn=1e-320"], ["r_turn = 1e-320 m", ">= 0.001 m"]),
    ("m-wc-1e308-simulate", lambda d: ["simulate", "--set", "m_wc=1e308"], ["m_wc = 1e+308 kg", "100000"]),
    ("min-trail-nan", lambda d: ["optimise", "--min-trail", "nan"], ["--min-trail = nan m", "[0, 1] m"]),
    ("curvature-1e308-steady", lambda d: ["steady", "--curvature=1e308:-1e308:3"], ["--curvature", "1e+308", "1000"]),
    ("degenerate-design-simulate", lambda d: ["simulate", "--set", "L_ex=0", "--out", str(d / "sim")],
     ["L_ex=0.0", "CVODES CV_FIRST_RHSFUNC_ERR", "non-finite"]),
    # item 5: messages that did not name the path or parameter
    ("disk-full", lambda d: ["steady", "--curvature", "0,0.5", "--csv", "/dev/full"], ["/dev/full: No space left"]),
    ("deeply-nested-toml", lambda d: ["params", "--config", str(d / "deep.toml")], ["deep.toml", "nested too deep"]),
    ("nested-tables-toml", lambda d: ["params", "--config", str(d / "deep_tables.toml")],
     ["deep_tables.toml", "at most 16"]),
    ("surfaces-empty", lambda d: ["optimise", "--surfaces", ""], ["--surfaces ''", "empty"]),
    ("spring-k-1e308-steady", lambda d: ["steady", "--chair", "spring_castor", "--set", "f1.k=1e308"],
     ["f1.k = 1e+308 N/m"]),
    ("r-turn-1e-320-optimise", lambda d: ["optimise", "--set", "r_turn=1e-320"], ["r_turn = 1e-320 m"]),
    # item 6: silently accepted
    ("max-iter-negative", lambda d: ["optimise", "--max-iter", "-5"], ["--max-iter = -5", "1 to 100000"]),
    ("free-empty", lambda d: ["optimise", "--free", ""], ["--free ''", "empty"]),
    ("free-only-commas", lambda d: ["optimise", "--free", ",,"], ["--free ',,'", "empty"]),
    ("set-arabic-indic-digit", lambda d: ["steady", "--set", "phi_x=\u0661"], ["--set", "not a number", "ASCII"]),
    ("int-option-arabic-indic-digit", lambda d: ["optimise", "--band-points", "\u0669"], ["--band-points", "ASCII"]),
    ("float-option-arabic-indic-digit", lambda d: ["simulate", "--t-end", "\u0661"], ["--t-end", "ASCII"]),
    ("chair-empty-file", lambda d: ["steady", "--chair", str(d / "empty.toml")], ["empty.toml", "is empty"]),
    ("config-empty-file", lambda d: ["steady", "--config", str(d / "empty.toml")], ["empty.toml", "is empty"]),
    ("chair-only-comments", lambda d: ["steady", "--chair", str(d / "comments.toml")],
     ["comments.toml", "only comments"]),
    ("chair-dev-null", lambda d: ["steady", "--chair", "/dev/null"], ["/dev/null", "character device"]),
    ("config-dev-null", lambda d: ["optimise", "--config", "/dev/null"], ["/dev/null", "character device"]),
    ("reference-fifo", lambda d: ["optimise", "--reference", str(d / "fifo.toml")], ["fifo.toml", "FIFO"]),
    ("preferred-sector-reversed", lambda d: ["optimise", "--preferred-sector", "1:-1"],
     ["--preferred-sector '1:-1'", "LO < HI"]),
]


@pytest.mark.parametrize("case,argv,parts", BAD, ids=[c for c, _, _ in BAD])
def test_bad_input_is_one_line_naming_the_option_or_file(capsys, files, case, argv, parts):
    line = _error_line(capsys, argv(files))
    for part in parts:
        assert part in line, (part, line)


def test_a_file_beyond_ulimit_f_is_named(tmp_path):
    """``ulimit -f``: Python ignores SIGXFSZ, so the write fails with EFBIG; the one line names the file."""
    out = tmp_path / "big.csv"

    def limit():
        resource.setrlimit(resource.RLIMIT_FSIZE, (2048, 2048))
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    command = [sys.executable, "-m", "castor_casadi", "steady", "--curvature", "-1:1:200", "--csv"]
    # first without the limit: on a cold compile cache the sweep's kernel is compiled there (under the limit
    # the linker would fail on its library and say so, before the file's own error)
    warm = tmp_path / "warm.csv"
    first = subprocess.run(command + [str(warm)], cwd=ROOT, env=env, capture_output=True, text=True, timeout=300)
    assert first.returncode == 0, first.stderr
    done = subprocess.run(command + [str(out)], cwd=ROOT, env=env, capture_output=True, text=True, timeout=300,
                          preexec_fn=limit)
    assert done.returncode == 2 and done.stderr == f"castor-casadi steady: error: {out}: File too large\n"
    assert list(tmp_path.iterdir()) == [warm]                # no partial file, no temporary


def test_a_full_standard_output_is_named(tmp_path):
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    with open("/dev/full", "w") as full:
        done = subprocess.run([sys.executable, "-m", "castor_casadi", "steady", "--curvature", "-1:1:3000", "--json"],
                              cwd=ROOT, env=env, stdout=full, stderr=subprocess.PIPE, text=True, timeout=300)
    assert done.returncode == 2
    assert done.stderr == "castor-casadi steady: error: standard output (/dev/full): No space left on device\n"


# --- every option and every parameter has its check -----------------------------------------------------------
NUMERIC = [(c, o) for (c, o), s in checked.OPTIONS.items() if isinstance(s, (checked.Real, checked.Count))]


@pytest.mark.parametrize("command", list(HELP))
def test_every_numeric_option_has_a_range(command):
    """A float or int option without a Real or Count in OPTIONS (nor its command's own check) fails here:
    a new option must state its range."""
    import argparse

    sub = argparse.ArgumentParser()
    module = __import__(f"castor_casadi.commands.{command}", fromlist=["add_parser"])
    raw = module.add_parser(sub.add_subparsers())
    options = set()
    for a in raw._actions:
        options.update(a.option_strings)
        if not a.option_strings or a.type not in (float, int):
            continue
        option = max(a.option_strings, key=len)
        s = checked.spec(command, option)
        assert (command, option) in checked.OWN_CHECK or \
            isinstance(s, checked.Real if a.type is float else checked.Count), (command, option)
    stale = [o for c, o in [*checked.OPTIONS, *checked.OWN_CHECK] if c == command and o not in options]
    assert stale == [], f"checks of options {command} does not have"


@pytest.mark.parametrize("command,option", NUMERIC, ids=[f"{c}{o}" for c, o in NUMERIC])
def test_nan_infinity_and_non_ascii_are_refused_by_every_numeric_option(capsys, command, option):
    s = checked.spec(command, option)
    bad = ["nan", "inf", "-inf", "1e400"] if isinstance(s, checked.Real) else ["-1000000000", "1.5", "\u0663"]
    positional = {"study": ["sim1"]}.get(command, [])
    for text in bad:
        line = _error_line(capsys, [command, *positional, f"{option}={text}"])
        assert option in line, line


MODEL_RANGED = [n for n in FIELD_NAMES if n == "r_turn" or metadata(n)["unit"] in limits.MODEL_LIMITS]


@pytest.mark.parametrize("name", MODEL_RANGED)
def test_every_parameter_has_the_models_range(name):
    """Beyond the model's range of its unit (limits.MODEL_LIMITS) a parameter is refused where input
    enters (`limits.check_model`), naming it; the Table II value is inside."""
    m = metadata(name)
    limits.check_model(Parameters(**{name: getattr(Parameters(), name)}))
    if name == "r_turn":
        bad = [1e-320, -1e-4]
    else:
        smallest, largest = limits.MODEL_LIMITS[m["unit"]]
        bad = [v for v in (1e308, 10 * largest, -10 * largest) if v > m["lo"] or (v == m["lo"] and not m["lo_open"])]
        if m["lo"] == 0 and m["lo_open"]:
            bad.append(smallest / 10)
        bad = [v for v in bad if v < m["hi"]]
    for value in bad:                      # (r_c: refused by r_c < r_w first; either check names it)
        with pytest.raises(ParameterError, match=rf"^{name} = .*outside the (model's|allowed) range"):
            limits.check_model(Parameters(**{name: value}))


def test_the_built_in_chairs_lie_within_the_models_range():
    from castor_casadi.chair import BUILTINS, builtin
    for name in BUILTINS:
        assert limits.check_model(builtin(name)) == builtin(name)
    with pytest.raises(ParameterError, match=r"^f2\.c = 1000000000\.0 N s/m is outside the model's range"):
        limits.check_model(builtin("spring_castor").with_(**{"f2.c": 1e9}))


def test_an_integer_beyond_a_double_from_the_library_is_one_line():
    with pytest.raises(ParameterError, match="m_wc = an integer of 401 digits"):
        Parameters(m_wc=10 ** 400)
    assert math.isfinite(Parameters(m_wc=100).m_wc)


# --- numeric failures: one line naming the design and what diverged --------------------------------------------
def test_a_simulation_that_diverges_says_the_design_is_unstable(monkeypatch):
    """A CVODES failure inside the run (here the integrator runs out of steps, as it does when the state
    grows without bound) is one line: the design, the time, what diverged, CVODES's code; no CasADi text."""
    from castor_casadi import simulation
    sim = simulation._simulator("constraint", "exact")
    monkeypatch.setattr(sim, "_opts", dict(sim._opts, max_num_steps=3))
    monkeypatch.setattr(sim, "_grids", {})
    with pytest.raises(simulation.SimulationError) as info:
        sim.run(Parameters(phi_x=0.1), t_end=1.0)
    text = str(info.value)
    assert "\n" not in text and "CasADi" not in text and "cvodes_interface" not in text, text
    assert text.startswith("simulation of the thesis chair (design: phi_x=0.1) stopped at t = ")
    assert "the design is unstable" in text and text.endswith("CVODES CV_TOO_MUCH_WORK")


def test_casadis_multi_line_errors_reach_the_user_as_one_line():
    """The command line's safety net for a CasADi error no library check caught: one line, its last."""
    from castor_casadi.cli import one_line
    raw = ("Error in Function::call for 'castor_design' [IpoptInterface] at .../casadi/core/function.cpp:1655:\n"
           "Error in Function::call for 'castor_design' [IpoptInterface] at .../casadi/core/function.cpp:514:\n"
           ".../casadi/core/nlpsol.cpp:747: Assertion \"lb <= ub\" failed:\nIll-posed problem detected: LBG[162] = nan")
    assert one_line(raw) == "CasADi's castor_design [IpoptInterface] failed: Ill-posed problem detected: LBG[162] = nan"
    assert one_line("one line") == "one line"


@pytest.mark.parametrize("command,option", NUMERIC, ids=[f"{c}{o}" for c, o in NUMERIC])
def test_every_ranged_option_is_checked_when_the_command_line_is_parsed(command, option):
    """The range is applied by the parser itself, also to options whose command parses the value later
    (the design registry's rows have no argparse type): an out-of-range value is a refusal before anything
    runs, never a value the library builds a problem of."""
    from castor_casadi.cli import build_parser
    s = checked.spec(command, option)
    text = "nan" if isinstance(s, checked.Real) else "-1000000000"
    positional = {"study": ["sim1"]}.get(command, [])
    args = build_parser(command).parse_args([command, *positional, f"{option}={text}"])
    with pytest.raises(ParameterError, match=re.escape(option)):
        checked.raise_refused(args)
