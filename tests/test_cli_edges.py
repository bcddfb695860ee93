"""The command line at its edges: operating-system errors, bad simulate options, Ctrl-C, killed parents,
provenance in every output, and a --help that imports nothing heavy.

Errors are checked in-process (fast); Ctrl-C, SIGKILL and the traceback flag in real subprocesses."""
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from castor_casadi import provenance
from castor_casadi.cli import main

ROOT = Path(__file__).resolve().parent.parent
CLI = [sys.executable, "-m", "castor_casadi"]


def _one_line_error(capsys, argv, *parts):
    assert main(argv) == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in err, err
    assert lines[0].startswith(f"castor-casadi {argv[0]}: error: ")
    for part in parts:
        assert part in lines[0], (part, lines[0])


def test_operating_system_errors_are_one_line_naming_path_and_reason(tmp_path, capsys):
    missing, folder, a_file = tmp_path / "missing.toml", tmp_path / "folder", tmp_path / "file"
    folder.mkdir()
    a_file.write_text("x")
    _one_line_error(capsys, ["params", "--config", str(missing)], f"{missing}: No such file or directory")
    _one_line_error(capsys, ["params", "--config", str(folder)], f"{folder}: Is a directory")
    _one_line_error(capsys, ["params", "--save", str(folder)], f"{folder}: is a folder")
    _one_line_error(capsys, ["steady", "--curvature", "0,0.5", "--csv", str(a_file / "x.csv")],
                    f"{a_file}: not a folder")
    _one_line_error(capsys, ["simulate", "--t-end", "0.02", "--out", str(a_file)], f"{a_file}: not a folder")
    _one_line_error(capsys, ["optimise", "--out", str(a_file / "opt")], f"{a_file}: not a folder")
    _one_line_error(capsys, ["study", "sim1", "--out", str(a_file)], f"{a_file}: not a folder")
    from castor_casadi.studies import main as script_main             # the scripts in studies/
    assert script_main("sim1", ["--coarse", "--out", str(a_file)]) == 2
    assert capsys.readouterr().err == f"studies/sim1.py: error: {a_file}: not a folder (a file is in the way)\n"
    long_name = tmp_path / ("n" * 300 + ".csv")
    _one_line_error(capsys, ["steady", "--curvature", "0,0.5", "--csv", str(long_name)],
                    f"{long_name}: File name too long")
    binary = tmp_path / "binary.toml"
    binary.write_bytes(b"\xff\xfe\x00")
    _one_line_error(capsys, ["params", "--config", str(binary)], f"{binary}: not a text file")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["binary.toml", "file", "folder"]


def _refuses_new_files(folder) -> bool:
    try:
        os.close(os.open(os.path.join(folder, "castor-probe"), os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600))
    except OSError:
        return os.path.isdir(folder)
    os.unlink(os.path.join(folder, "castor-probe"))
    return False


def test_read_only_folder_is_one_line(tmp_path, capsys):
    if os.geteuid() != 0:
        ro = tmp_path / "ro"
        ro.mkdir()
        ro.chmod(0o500)
    elif _refuses_new_files("/sys"):
        ro = Path("/sys")                        # root may write into any folder, but not into sysfs
    else:
        pytest.skip("root, and no read-only folder to try")
    try:
        _one_line_error(capsys, ["params", "--save", str(ro / "d.toml")], str(ro), "Permission denied")
        _one_line_error(capsys, ["steady", "--curvature", "0,0.5", "--csv", str(ro / "s.csv")],
                        str(ro), "Permission denied")
        _one_line_error(capsys, ["simulate", "--t-end", "0.02", "--out", str(ro / "sim")], str(ro))
    finally:
        if ro != Path("/sys"):
            ro.chmod(0o700)


def test_simulate_options_are_checked_with_their_range(capsys):
    cases = [(["--t-end", "nan"], "--t-end = nan s: allowed a finite number > 0"),
             (["--t-end", "-1"], "--t-end = -1.0 s"),
             (["--dt-out", "inf"], "--dt-out = inf s: allowed a finite number > 0"),
             (["--dt-out", "0"], "--dt-out = 0.0 s"),
             (["--dt-out", "10"], "--dt-out = 10.0 s: allowed (0, t_end] = (0, 5.0] s"),
             (["--delta-dot-tol", "0"], "--delta-dot-tol = 0.0 rad/s: allowed a finite number > 0"),
             (["--t-end", "1e4", "--dt-out", "1e-3"], "1e+07 output rows: allowed at most 1e+06")]
    for extra, text in cases:
        _one_line_error(capsys, ["simulate", *extra], text)


def test_dash_is_standard_output_and_outputs_carry_provenance(tmp_path, capsys):
    assert main(["params", "--set", "phi_x=0.07", "--save", "-"]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"# written by {provenance.summary()}\n# command: castor-casadi params --set")
    path = tmp_path / "d.toml"
    path.write_text(out)
    from castor_casadi.parameters import Parameters
    assert Parameters.from_toml(path).phi_x == 0.07
    assert main(["steady", "--curvature", "0,0.5", "--csv", "-"]) == 0
    rows = capsys.readouterr().out.splitlines()
    assert rows[0] == f"# written by {provenance.summary()}" and "wrote" not in rows[-1]
    assert main(["steady", "--curvature", "0,0.5", "--json"]) == 0
    points = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    here = provenance.info()                   # outside the command: the same but for the command line
    assert len(points) == 2 and all(p["provenance"] == here | {"command": p["provenance"]["command"]} for p in points)
    assert points[0]["provenance"]["command"] == "castor-casadi steady --curvature 0,0.5 --json"


def test_command_line_is_recorded_for_the_running_command_only(tmp_path, capsys):
    """cli.main's argv holds while its command runs; a study run in-process afterwards records the
    calling script (sys.argv), not the last command line."""
    outside = provenance.command_line()
    assert "castor-casadi" not in outside     # pytest's own command line
    assert main(["params", "--set", "phi_x=0.07", "--save", "-"]) == 0
    assert "# command: castor-casadi params --set phi_x=0.07 --save -\n" in capsys.readouterr().out
    assert provenance.command_line() == outside
    from castor_casadi import studies
    studies.run_study("sim2", out=tmp_path / "s", coarse=True, figures=False)
    report = (tmp_path / "s" / "REPORT.md").read_text()
    command = [line for line in report.splitlines() if line.startswith("- command")]
    assert len(command) == 1 and "castor-casadi" not in command[0], command
    with provenance.command(["castor-casadi", "x"]):
        with provenance.command(["castor-casadi", "y"]):
            assert provenance.command_line() == "castor-casadi y"
        assert provenance.command_line() == "castor-casadi x"
    assert provenance.command_line() == outside


def _run(args, **kw):
    return subprocess.run(CLI + args, cwd=ROOT, capture_output=True, text=True, timeout=120, **kw)


def test_traceback_flag_and_version():
    folder = str(ROOT / "tests")
    plain = _run(["params", "--config", folder])
    full = _run(["--traceback", "params", "--config", folder])
    assert plain.returncode == 2 and plain.stderr == f"castor-casadi params: error: {folder}: Is a directory\n"
    assert full.returncode == 1 and "Traceback (most recent call last)" in full.stderr
    assert "IsADirectoryError" in full.stderr
    version = _run(["--version"])
    assert version.returncode == 0
    info = provenance.info()
    for value in (info["castor_casadi"], info["model_sha256"], info["casadi"]):
        assert value in version.stdout


def test_help_imports_neither_numpy_nor_casadi_nor_matplotlib():
    code = ("import runpy, sys\nsys.argv = ['castor-casadi', '--help']\ntry:\n"
            "    runpy.run_module('castor_casadi', run_name='__main__')\nexcept SystemExit:\n    pass\n"
            "print('HEAVY', sorted(m for m in ('numpy', 'casadi', 'matplotlib') if m in sys.modules))")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=60)
    assert "optimise" in r.stdout and "HEAVY []" in r.stdout, r.stdout + r.stderr


# --- Ctrl-C and killed parents (real processes) ---------------------------------------------------------


def _descendants(pid):
    psutil = pytest.importorskip("psutil")
    try:
        return psutil.Process(pid).children(recursive=True)
    except psutil.NoSuchProcess:
        return []


def _gone(procs, timeout=2.0):
    """Whether every process ended (zombies count as ended: they run no code) within ``timeout`` s."""
    import psutil
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        alive = []
        for p in procs:
            try:
                if p.status() != psutil.STATUS_ZOMBIE:
                    alive.append(p)
            except psutil.NoSuchProcess:
                pass
        if not alive:
            return True
        time.sleep(0.05)
    return False


def _start(args, pipe=subprocess.PIPE):
    return subprocess.Popen(CLI + args, cwd=ROOT, stdout=pipe, stderr=pipe, text=True)


def _maps(pid) -> str:
    """The shared objects mapped into a process (Linux /proc), '' once it is gone."""
    try:
        return Path(f"/proc/{pid}/maps").read_text()
    except OSError:
        return ""


def _loaded(library):
    return lambda p, out: library in _maps(p.pid)


def _output_began(p, out) -> bool:
    """Bytes wait in the child's stdout pipe, which the test does not read."""
    import array
    import fcntl
    import termios
    n = array.array("i", [0])
    fcntl.ioctl(p.stdout.fileno(), termios.FIONREAD, n)
    return n[0] > 0


def _staged_file(p, out) -> bool:
    """A result file is in the staging folder (.out.castor-tmp.PID.RANDOM) of ``out``."""
    from castor_casadi.io import TMP_TAG
    try:
        return any(f.is_file() for s in out.parent.glob(f".{out.name}{TMP_TAG}*") for f in s.rglob("*"))
    except OSError:                               # the staging folder went away while listed
        return False


# (command line with {out}, the phase the SIGINT falls in, what proves the process is in it). The test waits
# for the proof, then interrupts; each command runs far longer than it takes to reach its phase (a 10^4 s
# simulation with 10^6 output rows, 1000 IPOPT starts, a full study), and the steady sweep cannot finish
# at all: its 400 000 JSON lines (about 200 MB) do not fit the pipe the test leaves unread, so the process
# is blocked writing them. No sleep decides where the interrupt lands.
INTERRUPTS = [
    ("simulate --no-stop --t-end 1e4 --out {out}", "start-up",   # CasADi mapped: the command's imports
     _loaded("libcasadi.so")),                                 # run, inside cli.main's interrupt guard
    ("simulate --no-stop --t-end 1e4 --out {out}", "integrating", _loaded("libcasadi_integrator_cvodes")),
    ("steady --curvature -1:1:400000 --json", "writing", _output_began),
    ("optimise --starts 1000 --out {out}", "solving", _loaded("libipopt")),
    ("study all --workers 1 --out {out}", "staged", _staged_file),   # the staged files are removed
]


@pytest.mark.heavy
@pytest.mark.parametrize("command,phase,reached", INTERRUPTS, ids=[f"{c.split()[0]}@{ph}" for c, ph, _ in INTERRUPTS])
def test_ctrl_c_exits_130_with_one_line_and_writes_nothing(tmp_path, command, phase, reached):
    if not Path("/proc/self/maps").exists():
        pytest.skip("the phase probes read /proc/PID/maps (Linux)")
    out = tmp_path / "out"
    p = _start(command.format(out=out).split())
    try:
        deadline = time.monotonic() + 180
        while not reached(p, out):
            assert p.poll() is None, f"the command ended before its {phase} phase: {p.communicate()[1]}"
            assert time.monotonic() < deadline, f"{phase} phase not reached in 180 s"
            time.sleep(0.005)
        assert p.poll() is None, "the command ended before the interrupt"
        children = _descendants(p.pid)
        p.send_signal(signal.SIGINT)
        t0 = time.monotonic()
        _, err = p.communicate(timeout=30)        # reads stdout too: a blocked writer gets to exit
    finally:
        if p.poll() is None:
            p.kill()
            p.communicate()
    name = command.split()[0]
    assert p.returncode == 130 and err == f"castor-casadi {name}: interrupted\n", err
    assert time.monotonic() - t0 < 5.0
    written = [q for q in tmp_path.rglob("*") if q.is_file()]     # the staging folder beside out included
    assert written == []
    assert _gone(children)


def test_figure_workers_ignore_a_ctrl_c_while_they_start(tmp_path, capfd):
    """A Ctrl-C at the terminal reaches the whole process group, the figure workers too, also while a
    worker still starts (imports, before init_worker): it must neither die nor print a traceback."""
    from castor_casadi.progress import Progress
    from castor_casadi.studies.figures import FigureQueue
    from castor_casadi.studies.protocol import _Work
    before = signal.getsignal(signal.SIGINT)
    queue = FigureQueue(tmp_path, 1, _Work(Progress("", False), 1))
    try:
        pid, = queue.pool._processes
        for _ in range(25):                      # over the worker's start-up
            os.kill(pid, signal.SIGINT)
            time.sleep(0.02)
        assert queue.pool.submit(os.getpid).result(timeout=120) == pid
    finally:
        queue._close(kill=True)
    assert "KeyboardInterrupt" not in capfd.readouterr().err
    assert signal.getsignal(signal.SIGINT) is before        # this process handles Ctrl-C as before


def test_figure_workers_die_with_a_killed_parent(tmp_path):
    p = _start(["study", "all", "--coarse", "--workers", "1", "--out", str(tmp_path)], subprocess.DEVNULL)
    workers, deadline = [], time.monotonic() + 60
    while not workers and time.monotonic() < deadline and p.poll() is None:
        time.sleep(0.2)
        workers = [c for c in _descendants(p.pid) if "spawn_main" in " ".join(c.cmdline())]
    assert workers, "no figure worker started"
    p.kill()
    p.wait()
    try:
        assert _gone(workers, timeout=2.0)
    finally:                                      # never leave a stray worker behind a failed test
        for w in workers:
            if w.is_running():
                w.kill()
