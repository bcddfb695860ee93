"""Writing output files: whole or not at all, never over a link or a device, ``-`` for standard output.

Every file the package writes (CSV, TOML, JSON, REPORT.md, figures) goes through `open_output`:

- a regular file (or a new name) is written to a temporary file in the same folder, named
  ``.NAME.castor-tmp.PID.RANDOM`` (PID: the writer's process id), flushed and fsynced, then renamed over
  the target: a reader sees the old file or the new one, never a part. On an error or Ctrl-C the
  temporary file is removed and the target is left as it was; once a Ctrl-C was requested nothing is
  written (castor_casadi.interrupts).
- a symbolic link is kept: its target gets the new content (the same way, in the target's folder);
- a FIFO or a character or block device (``/dev/stdout``, a named pipe) is opened and written directly;
- ``-`` is standard output;
- a folder is refused (IsADirectoryError naming it).

A run that writes a whole folder of results (``study``) writes it into a staging folder
``.NAME.castor-tmp.PID.RANDOM`` beside it (`staged_folder`) and moves the files into place at the end
in one commit: an interrupted run leaves the old results as they were. Inside a
`castor_casadi.transaction.transaction` (every command of the command line) no file appears in its place
before the end of the command; then all are committed together: every new file or every old one.

Files get the ordinary permissions (0666 less the umask). A temporary file (or staging folder) left by a
run that was killed is removed by a later write into the same folder once its process is gone
(``os.kill(pid, 0)``), never one of a live run. Errors are OSErrors that name the path the user gave,
also those of the writes themselves (a full disk, ``/dev/full``, a file beyond ``ulimit -f``: Python
ignores SIGXFSZ, so the write fails with "File too large"; standard output is named so).
"""
from __future__ import annotations

import contextlib
import errno
import os
import re
import shutil
import stat
import sys
from pathlib import Path

from . import interrupts, transaction
from .transaction import NAME_KEEP, TMP_TAG  # noqa: F401 (NAME_KEEP: io's name for it too)
#: a temporary file of `open_output`: .NAME.castor-tmp.PID.RANDOM
TMP_PATTERN = re.compile(r"^\..*\.castor-tmp\.(\d+)\.[0-9a-f]+$")
STDOUT = "-"
_cleaned: set = set()
_stages: dict = {}                        # staging folder -> the folder it is for (`staged_folder`)


def is_stdout(path) -> bool:
    return isinstance(path, str) and path == STDOUT


def process_alive(pid: int) -> bool:
    """Whether process `pid` exists (a zombie counts as gone: it runs no code; another user's live process,
    or a pid this process may not signal, counts as alive: its files are kept)."""
    if pid <= 0:
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:                          # someone else's live process
        return True
    try:
        with open(f"/proc/{pid}/stat", "rb") as fh:   # Linux: "PID (NAME) STATE ..."
            return fh.read().rpartition(b")")[2].split()[0] != b"Z"
    except (OSError, IndexError):
        return True


def remove_dead_temporaries(folder, pattern: re.Pattern = TMP_PATTERN) -> list[Path]:
    """Remove the temporaries in ``folder`` whose names match ``pattern`` (group 1: the writer's pid) and
    whose writer process is gone (files and folders: a killed compile's build folder too); those of live
    processes, this one included, are kept. Returns the paths removed."""
    removed = []
    try:
        entries = list(os.scandir(folder))
    except OSError:
        return removed
    for entry in entries:
        m = pattern.match(entry.name)
        if not m or int(m.group(1)) == os.getpid() or process_alive(int(m.group(1))):
            continue
        try:
            if entry.is_dir(follow_symlinks=False):
                shutil.rmtree(entry.path)
            else:
                os.unlink(entry.path)
            removed.append(Path(entry.path))
        except OSError:
            pass
    return removed


def make_folder(folder) -> Path:
    """Create ``folder`` and its parents; an existing non-folder on the way is named in the error."""
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except (FileExistsError, NotADirectoryError):
        for p in [folder, *folder.parents]:
            if p.exists() and not p.is_dir():
                raise NotADirectoryError(errno.ENOTDIR, "not a folder (a file is in the way)", str(p)) from None
        raise
    return folder


def check_folder(folder) -> None:
    """Fail before a long run, not after it: the first existing folder on the way to ``folder`` must be
    a folder this process may write into."""
    p = Path(folder).absolute()
    while not p.exists() and p != p.parent:
        p = p.parent
    if not p.is_dir():
        raise NotADirectoryError(errno.ENOTDIR, "not a folder (a file is in the way)", str(p))
    if not os.access(p, os.W_OK | os.X_OK):
        if hasattr(os, "statvfs") and os.statvfs(p).f_flag & os.ST_RDONLY:    # not a permission at all
            raise OSError(errno.EROFS, "Read-only file system (cannot write into this folder)", str(p))
        raise PermissionError(errno.EACCES, "Permission denied (cannot write into this folder)", str(p))


def _temporary_name(path: Path) -> Path:
    return transaction.temporary_name(path)


def _with_target(exc: OSError, target) -> OSError:
    """The same error, naming the target instead of a temporary file."""
    return type(exc)(exc.errno, exc.strerror, str(target))


@contextlib.contextmanager
def open_output(path, binary: bool = False):
    """A file object for an output file (see the module's docstring); the file is complete when the
    block ends without an exception, and untouched otherwise."""
    interrupts.check()
    mode = "wb" if binary else "w"
    text = {} if binary else {"encoding": "utf-8", "newline": "\n"}
    if is_stdout(path):
        stream = sys.stdout.buffer if binary else sys.stdout
        try:
            yield stream
            stream.flush()
        except OSError as exc:                      # a full disk behind a redirection, say
            if exc.filename is None and not isinstance(exc, BrokenPipeError):
                raise _with_target(exc, "standard output") from None
            raise
        return
    given = Path(path)
    target = Path(os.path.realpath(given)) if given.is_symlink() else given
    try:
        st = os.stat(target)
    except (FileNotFoundError, NotADirectoryError):       # (make_folder names a file in the way)
        st = None
    except OSError as exc:
        raise _with_target(exc, given) from None
    if st is not None and stat.S_ISDIR(st.st_mode):
        raise IsADirectoryError(errno.EISDIR, "is a folder, expected a file name", str(given))
    if st is not None and not stat.S_ISREG(st.st_mode):     # FIFO, device, socket: write through
        try:
            with open(target, mode, **text) as fh:
                yield fh
        except OSError as exc:                      # /dev/full: No space left on device
            if exc.filename is None:
                raise _with_target(exc, given) from None
            raise
        return
    folder = make_folder(target.parent)
    if folder not in _cleaned:
        remove_dead_temporaries(folder)
        _cleaned.add(folder)
    tmp = _temporary_name(target)
    try:
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_CLOEXEC", 0), 0o666)
    except OSError as exc:
        raise _with_target(exc, given) from None
    try:
        with os.fdopen(fd, mode, **text) as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        interrupts.check()
        if transaction.active() and not _in_stage(target):
            transaction.add(tmp, target)            # renamed into place when the transaction commits
        else:
            os.replace(tmp, target)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        if isinstance(exc, OSError) and (exc.filename is None or str(exc.filename) == str(tmp)):
            raise _with_target(exc, given) from None       # a full disk, a file too large: name the file
        raise


@contextlib.contextmanager
def staged_folder(folder):
    """A staging folder for the files of ``folder``; when the block ends without an exception (and no
    Ctrl-C was requested) every file is moved to its place in ``folder`` in one commit (others there are
    kept; inside a transaction, with its other files at its end), else the staging folder is removed
    and ``folder`` is untouched."""
    interrupts.check()
    folder = Path(folder)
    check_folder(folder)
    if folder.exists() and not folder.is_dir():
        raise NotADirectoryError(errno.ENOTDIR, "not a folder (a file is in the way)", str(folder))
    parent = make_folder(folder.absolute().parent)
    remove_dead_temporaries(parent)
    stage = _temporary_name(folder.absolute())
    stage.mkdir()
    _stages[stage.resolve()] = folder.absolute()
    handed_over = False
    try:
        yield stage
        interrupts.check()
        moves = [(path, folder / path.relative_to(stage)) for path in sorted(stage.rglob("*"))
                 if not path.is_dir()]
        if transaction.active():
            for src, dst in moves:
                transaction.add(src, dst)
            transaction.add(stage, None)            # removed when the transaction ends
            handed_over = True
        else:
            transaction.commit(moves)
    finally:
        _stages.pop(stage.resolve(), None)
        if not handed_over:
            shutil.rmtree(stage, ignore_errors=True)


def _in_stage(target: Path) -> bool:
    """Whether ``target`` lies in an open staging folder of `staged_folder` (renamed there at once)."""
    if not _stages:
        return False
    folder = Path(os.path.realpath(target.parent))
    return any(folder == stage or stage in folder.parents for stage in _stages)


def final_folder(folder) -> Path:
    """The folder whose files a staging folder of `staged_folder` holds (else ``folder`` itself)."""
    folder = Path(folder).resolve()
    for stage, final in _stages.items():
        if folder == stage or stage in folder.parents:
            return final / folder.relative_to(stage)
    return folder


def write_text(path, text: str) -> Path | str:
    """Write a whole text file (UTF-8) or nothing; returns the path (``-`` for standard output)."""
    with open_output(path) as fh:
        fh.write(text)
    return path if is_stdout(path) else Path(path)


def write_bytes(path, data: bytes) -> Path | str:
    with open_output(path, binary=True) as fh:
        fh.write(data)
    return path if is_stdout(path) else Path(path)
