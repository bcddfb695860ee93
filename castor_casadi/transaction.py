"""Output files committed together: every new file of a run, or every old one (issue 24).

A run that writes several files (a study's REPORT.md, CSVs and figures; optimise's DESIGN.md,
design.toml, figures and optimum.toml) must never leave some of them new and the others old. Inside a
`transaction()` (every command of the command line runs in one, `castor_casadi.cli.guarded`) the writers
of `castor_casadi.io` leave each finished file as its temporary ``.NAME.castor-tmp.PID.RANDOM`` beside its
target and `add` the rename; a staging folder (`io.staged_folder`) adds the moves of its files. When the
block ends without an exception, `commit` renames them all into place:

- a Ctrl-C during the commit is deferred (`interrupts.shielded`): the commit completes, then the
  interrupt is raised as `interrupts.CommittedInterrupt` (the command line's exit status 130, saying
  the files were written); a Ctrl-C before it commits nothing;
- before the first rename every old file is kept as a hard link ``.NAME.castor-tmp.PID.RANDOM``; an
  operating-system error half way (a folder made read-only meanwhile, a name in the way) renames the
  old files back, removes the new ones and the folders the commit made, and names the file;
- on an exception or a Ctrl-C inside the block, the temporaries and staging folders are removed and
  nothing in place changes.

What a commit cannot undo: a SIGKILL or power loss between two renames of one commit (the window is the
renames alone, microseconds per file). ``CASTOR_CASADI_COMMIT_DELAY`` (seconds before each rename, read
only here) slows the commit down, for the tests that interrupt inside it.

Kept free of heavy imports: the command line opens a transaction for every command, also a steady point
that writes no file (tests/test_startup.py).
"""
from __future__ import annotations

import contextlib
import os
import stat
from pathlib import Path

from . import interrupts

TMP_TAG = ".castor-tmp."
#: characters of the target's name kept in its temporary file's name (the rest must fit in 255 bytes)
NAME_KEEP = 120
_pending: list | None = None              # (source, target or None for a staging folder to remove)


def active() -> bool:
    """Whether a `transaction` is open: finished files are then `add`-ed, not renamed at once."""
    return _pending is not None


def add(source, target) -> None:
    """Rename ``source`` to ``target`` when the open transaction commits (``target`` None: remove the
    staging folder ``source`` when the transaction ends)."""
    _pending.append((source, target))


def temporary_name(path: Path) -> Path:
    """``.NAME.castor-tmp.PID.RANDOM`` beside ``path`` (NAME cut to NAME_KEEP characters)."""
    return path.with_name(f".{path.name[:NAME_KEEP]}{TMP_TAG}{os.getpid()}.{os.urandom(4).hex()}")


@contextlib.contextmanager
def transaction():
    """Every file written inside the block stays a temporary until the block ends without an exception;
    then all are renamed into place in one `commit`; otherwise none is and the temporaries are removed.
    A transaction inside another is part of it."""
    global _pending
    if _pending is not None:
        yield
        return
    _pending = pending = []
    try:
        yield
        _pending = None
        commit([(src, dst) for src, dst in pending if dst is not None])
    finally:
        _pending = None
        for src, dst in pending:
            if dst is None:
                import shutil
                shutil.rmtree(src, ignore_errors=True)
            else:
                with contextlib.suppress(OSError):
                    os.unlink(src)                  # never committed (a committed one is gone already)


def commit(moves) -> None:
    """Rename every (source, target) of ``moves`` into place: all of them, or none on an error (the
    targets already replaced get their old file back). A Ctrl-C during the commit is raised when it is
    complete (`interrupts.CommittedInterrupt`); one requested before it commits nothing."""
    interrupts.check()
    moves = [(Path(src), Path(dst)) for src, dst in moves]
    if not moves:
        return
    delay = _delay()
    with interrupts.shielded():
        backups, done, made = {}, [], []
        try:
            for _, dst in moves:
                made += _make_folders(dst.parent)
            for _, dst in moves:
                if dst not in backups:
                    backups[dst] = _backup(dst)
            for src, dst in moves:
                if delay:
                    import time
                    time.sleep(delay)
                try:
                    os.replace(src, dst)
                except OSError as exc:
                    raise type(exc)(exc.errno, exc.strerror, str(dst)) from None
                done.append(dst)
        except BaseException:
            _roll_back(done, backups, made)
            raise
        finally:
            for backup in backups.values():
                if backup is not None:
                    with contextlib.suppress(OSError):
                        os.unlink(backup)


def _roll_back(done: list, backups: dict, made: list) -> None:
    for dst in dict.fromkeys(reversed(done)):
        with contextlib.suppress(OSError):
            if backups.get(dst) is not None:
                os.replace(backups.pop(dst), dst)
            else:
                os.unlink(dst)
    for folder in reversed(made):
        with contextlib.suppress(OSError):
            os.rmdir(folder)


def _delay() -> float:
    try:
        return max(0.0, float(os.environ.get("CASTOR_CASADI_COMMIT_DELAY", "0")))
    except ValueError:
        return 0.0


def _make_folders(folder: Path) -> list:
    """Create ``folder`` and its missing parents; the folders made, outermost first."""
    missing = []
    p = folder
    while not os.path.lexists(p) and p != p.parent:
        missing.append(p)
        p = p.parent
    made = []
    for p in reversed(missing):
        try:
            os.mkdir(p)
        except FileExistsError:
            continue
        made.append(p)
    if not os.path.isdir(folder):
        raise NotADirectoryError(20, "not a folder (a file is in the way)", str(folder))
    return made


def _backup(path: Path) -> Path | None:
    """A hard link to the old regular file at ``path``: None when there is none, or when the file system
    has no hard links (that one file then cannot be put back)."""
    try:
        if not stat.S_ISREG(os.lstat(path).st_mode):
            return None
    except OSError:
        return None
    backup = temporary_name(path)
    try:
        os.link(path, backup)
    except OSError:
        return None
    return backup
