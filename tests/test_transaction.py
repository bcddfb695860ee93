"""A command's files are committed together (castor_casadi.transaction): every new file or every old one.

- a Ctrl-C inside a slowed commit (``CASTOR_CASADI_COMMIT_DELAY``, real processes: `simulate`, the main
  job of `optimise` with its report and `study`, the issue's cases) lets the commit complete: every file
  is new, none is left as it was, no temporary remains, exit status 130 with one line that says so;
- a Ctrl-C before the commit, an exception or an operating-system error half way leaves every old file
  as it was (in-process, the rename failing at the second file) and no temporary behind.
"""
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from castor_casadi import interrupts, io, transaction

#: seconds of CPU or more: left out of the fast tier (docs/testing.md)
pytestmark = pytest.mark.heavy

ROOT = Path(__file__).resolve().parent.parent
OLD = b"old result\n"


@pytest.fixture(autouse=True)
def _fresh_folders(monkeypatch):
    monkeypatch.setattr(io, "_cleaned", set())


# (command line with {out}, the files it writes into {out}: None, those of a first run)
COMMANDS = [
    ("simulate --t-end 0.05 --out {out}", ["simulation.csv", "simulation.png"]),
    ("optimise --starts 1 --pareto-points 0 --out {out}", None),    # DESIGN.md, optimum.toml, figures, drawings
    ("study sim2 --coarse --workers 0 --out {out}", None),          # REPORT.md, 16 CSVs, a figure, headline.json
]


def _leftovers(folder: Path) -> list:
    return [p.name for p in folder.rglob("*") if transaction.TMP_TAG in p.name]


@pytest.mark.parametrize("command,names", COMMANDS, ids=[c.split()[0] for c, _ in COMMANDS])
def test_ctrl_c_inside_a_slowed_commit_completes_it(tmp_path, command, names):
    out = tmp_path / "out"
    env = dict(os.environ, CASTOR_CASADI_COMMIT_DELAY="0.3", CASTOR_CASADI_NLP_COMPILE="never",
               PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    if names is None:                               # the files of a first, whole run
        subprocess.run([sys.executable, "-m", "castor_casadi", *command.format(out=out).split()], cwd=ROOT,
                       env=dict(env, CASTOR_CASADI_COMMIT_DELAY="0"), check=True, capture_output=True)
        names = sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file())
        assert ("REPORT.md" in names or "DESIGN.md" in names) and len(names) > 10
        env["CASTOR_CASADI_COMMIT_DELAY"] = "0.1"
    for name in names:
        (out / name).parent.mkdir(parents=True, exist_ok=True)
        (out / name).write_bytes(OLD)
    p = subprocess.Popen([sys.executable, "-m", "castor_casadi", *command.format(out=out).split()], cwd=ROOT,
                         env=env, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 240
        while all((out / n).read_bytes() == OLD for n in names):         # the commit's first rename
            assert p.poll() is None, f"ended before its commit: {p.communicate()[1]}"
            assert time.monotonic() < deadline, "no commit in 240 s"
            time.sleep(0.005)
        new = sum((out / n).read_bytes() != OLD for n in names)
        p.send_signal(signal.SIGINT)                # 0.3 s before the next rename: inside the commit
        _, err = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
            p.communicate()
    assert new < len(names)                         # the interrupt did fall inside the commit
    name = command.split()[0]
    assert p.returncode == 130, err
    assert err == f"castor-casadi {name}: interrupted (after its files were written: all of them are new)\n"
    assert [n for n in names if (out / n).read_bytes() == OLD] == []
    assert sorted(p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()) == sorted(names)
    assert _leftovers(tmp_path) == []


def _write_three(out: Path, fail_at: int | None = None, monkeypatch=None):
    """optimum.toml directly, and a report (two files) through a staging folder, in one transaction."""
    if fail_at is not None:
        calls = []
        real = os.replace

        def replace(src, dst):                        # the commit's renames: into out, from elsewhere
            if out in Path(dst).parents and transaction.TMP_TAG in str(src):
                calls.append(dst)
                if len(calls) == fail_at:
                    raise OSError(30, "Read-only file system", str(dst))
            return real(src, dst)
        monkeypatch.setattr(transaction.os, "replace", replace)
    with transaction.transaction():
        with io.staged_folder(out) as stage:
            io.write_text(stage / "DESIGN.md", "new report\n")
            io.write_text(stage / "figures" / "f.png", "new figure\n")
        io.write_text(out / "optimum.toml", "new optimum\n")
        assert (out / "optimum.toml").read_bytes() == OLD          # nothing in place before the end


def _old_folder(tmp_path) -> Path:
    out = tmp_path / "out"
    (out / "figures").mkdir(parents=True)
    for name in ("DESIGN.md", "figures/f.png", "optimum.toml", "keep.txt"):
        (out / name).write_bytes(OLD)
    return out


def _contents(out: Path) -> dict:
    return {p.relative_to(out).as_posix(): p.read_bytes() for p in sorted(out.rglob("*")) if p.is_file()}


def test_a_transaction_commits_every_file_at_its_end(tmp_path):
    out = _old_folder(tmp_path)
    _write_three(out)
    assert _contents(out) == {"DESIGN.md": b"new report\n", "figures/f.png": b"new figure\n",
                              "keep.txt": OLD, "optimum.toml": b"new optimum\n"}
    assert _leftovers(tmp_path) == []


@pytest.mark.parametrize("fail_at", [1, 2, 3])
def test_an_os_error_half_way_puts_every_old_file_back(tmp_path, monkeypatch, fail_at):
    out = _old_folder(tmp_path)
    (tmp_path / "new_place").mkdir()
    before = _contents(out)
    with pytest.raises(OSError) as info:
        _write_three(out, fail_at, monkeypatch)
    assert info.value.filename is not None and Path(info.value.filename).parent in (out, out / "figures")
    assert _contents(out) == before and _leftovers(tmp_path) == []


def test_new_files_and_folders_are_removed_again_on_a_failed_commit(tmp_path, monkeypatch):
    out = tmp_path / "fresh"
    out.mkdir()
    (out / "optimum.toml").write_bytes(OLD)
    with pytest.raises(OSError):
        _write_three(out, 3, monkeypatch)
    assert _contents(out) == {"optimum.toml": OLD} and not (out / "figures").exists()
    assert _leftovers(tmp_path) == []


def test_an_exception_or_interrupt_inside_commits_nothing(tmp_path, monkeypatch):
    out = _old_folder(tmp_path)
    before = _contents(out)
    with pytest.raises(RuntimeError):
        with transaction.transaction():
            io.write_text(out / "optimum.toml", "new\n")
            raise RuntimeError("failed after writing")
    assert _contents(out) == before and _leftovers(tmp_path) == []
    with pytest.raises(KeyboardInterrupt):
        with transaction.transaction():
            io.write_text(out / "optimum.toml", "new\n")
            monkeypatch.setattr(interrupts, "_requested", True)      # a Ctrl-C before the commit
    assert _contents(out) == before and _leftovers(tmp_path) == []


def test_a_sigint_inside_a_commit_is_raised_after_it(tmp_path, monkeypatch):
    """Outside the command line too (the default SIGINT handler): the commit completes first."""
    # Python's own handler, whatever this process inherited (a shell's background job starts with SIGINT ignored)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        _sigint_inside_a_commit(tmp_path, monkeypatch)
    finally:
        signal.signal(signal.SIGINT, previous)


def _sigint_inside_a_commit(tmp_path, monkeypatch):
    out = _old_folder(tmp_path)
    real = os.replace

    def replace(src, dst):
        if Path(dst) == out / "DESIGN.md":              # the commit's first rename
            os.kill(os.getpid(), signal.SIGINT)       # handled by the commit's shield, raised at its end
        return real(src, dst)
    monkeypatch.setattr(transaction.os, "replace", replace)
    with pytest.raises(interrupts.CommittedInterrupt):
        _write_three(out)
    assert _contents(out)["optimum.toml"] == b"new optimum\n" and _contents(out)["DESIGN.md"] == b"new report\n"
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler and not interrupts.requested()
