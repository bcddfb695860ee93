"""A private, verified folder of compiled libraries (the store behind `castor_casadi.compiled.backend.compiled`).

Loading a shared library runs its code, so the cache is kept safe the way pip's and Python's own caches
are:

- the cache folder, and every parent folder created for it here, is created owner-only (0700) whatever
  the umask;
- nothing is compiled into or loaded from a folder or a file that is not owned by the current user or is
  group- or world-writable, nor from a file that is not a regular file (a symbolic link, say), nor from a
  cache folder that someone else could replace: every folder above it belongs to the user or root and is
  writable by others only with the sticky bit (as /tmp is). `UnsafeCache` names the path and the reason,
  and the backend then uses the CasADi virtual machine;
- every library ``X.so`` has its SHA-256 (of the library's bytes) in ``X.so.sha256`` (the format of
  ``sha256sum``, so ``sha256sum -c X.so.sha256`` checks it by hand), written when the library is built.
  Both files are written to a temporary file in the cache folder, fsynced and renamed, so a reader sees a
  whole file or none. Before a library is loaded its bytes are read through a descriptor opened without
  following links, checked on that descriptor, hashed and compared with the record, and an ELF library
  must hold every segment its headers name (a truncated library would die of SIGBUS when loaded): a
  library with no record, a different hash, or truncated or garbage bytes is not `verified`.

Two processes that build the same library at once each compile in their own temporary folder and rename
whole files into place; the compiler runs on a relative file name there, so both produce the same bytes,
and each verifies the library before it loads it.
"""
from __future__ import annotations

import hashlib
import os
import re
import stat
import struct
import sys
import tempfile
from pathlib import Path


class UnsafeCache(Exception):
    """The cache folder or a file in it may not be trusted (the message names the path and the reason)."""


def refusal(path: Path, st: os.stat_result, kind: str) -> str | None:
    """Why `path` (its stat `st`; `kind` "folder" or "file") may not be used, or None when it may."""
    if kind == "folder" and not stat.S_ISDIR(st.st_mode):
        return f"{path} is not a folder"
    if kind == "file" and not stat.S_ISREG(st.st_mode):
        return f"{path} is not a regular file"
    uid = os.getuid() if hasattr(os, "getuid") else None
    if uid is not None and st.st_uid != uid:
        return f"{path} is owned by uid {st.st_uid}, not by you (uid {uid})"
    writable = [who for who, bit in (("group", stat.S_IWGRP), ("world", stat.S_IWOTH)) if st.st_mode & bit]
    if writable:
        return f"{path} is {'- and '.join(writable)}-writable (mode {stat.S_IMODE(st.st_mode):04o})"
    return None


def private_dir(root: Path) -> Path:
    """The real path of `root` (`real_folder`: resolved once, every symbolic link on the way owned by
    the user or root), created owner-only (0700, missing parents too) and checked: a folder owned by the
    current user, not group- or world-writable, under folders no one else can replace it in
    (`ancestor_refusal`). Raises `UnsafeCache` otherwise. Use the path it returns, never `root` again:
    a link on the way could point elsewhere by then."""
    root = real_folder(root)
    missing = []
    p = root
    while not os.path.lexists(p) and p != p.parent:
        missing.append(p)
        p = p.parent
    for p in reversed(missing):
        try:
            os.mkdir(p, 0o700)
        except FileExistsError:          # made meanwhile by another process: checked like any other
            continue
        os.chmod(p, 0o700)               # exactly 0700, whatever the umask
    reasons = [refusal(root, os.lstat(root), "folder"), *map(ancestor_refusal, root.parents)]
    reason = next((r for r in reasons if r), None)
    if reason:
        raise UnsafeCache(reason)
    return root


def real_folder(root: Path) -> Path:
    """`root` made absolute and resolved, link by link (at most 40), the part that does not exist yet
    kept as given. A symbolic link on the way that belongs to someone other than the user or root is
    refused (`UnsafeCache`): its owner decides where the cache is, and could point it elsewhere later."""
    uid = os.getuid() if hasattr(os, "getuid") else None
    full = Path(os.getcwd(), root)                   # not normalised: "x/.." is resolved as the system does
    todo, done = list(full.parts[1:]), Path(full.anchor)
    links = 0
    while todo:
        part = todo.pop(0)
        candidate = done / part
        try:
            st = os.lstat(candidate)
        except (FileNotFoundError, NotADirectoryError):
            return candidate.joinpath(*todo)
        if not stat.S_ISLNK(st.st_mode):
            done = candidate if part not in ("..", ".") else Path(os.path.normpath(candidate))
            continue
        if uid is not None and st.st_uid not in (uid, 0):
            raise UnsafeCache(f"{candidate} is a symbolic link owned by uid {st.st_uid}, not by you (uid {uid}) or "
                              "root")
        links += 1
        if links > 40:
            raise UnsafeCache(f"{root}: too many levels of symbolic links")
        target = Path(os.readlink(candidate))
        if target.is_absolute():
            done, todo = Path(target.anchor), [*target.parts[1:], *todo]
        else:
            todo = [*target.parts, *todo]
    return done


def ancestor_refusal(path: Path) -> str | None:
    """Why a folder above the cache lets someone else replace the cache folder (rename it away and put
    another in its place), or None: it must belong to the current user or root, and be writable by
    others only with the sticky bit (as /tmp is)."""
    st = os.stat(path)
    uid = os.getuid() if hasattr(os, "getuid") else None
    if uid is not None and st.st_uid not in (uid, 0):
        return f"{path} (above the cache) is owned by uid {st.st_uid}, not by you (uid {uid}) or root"
    if st.st_mode & (stat.S_IWGRP | stat.S_IWOTH) and not st.st_mode & stat.S_ISVTX:
        return f"{path} (above the cache) is writable by others without the sticky bit " \
               f"(mode {stat.S_IMODE(st.st_mode):04o})"
    return None


def read_checked(path: Path) -> bytes | None:
    """The bytes of a cache file, None if there is none, `UnsafeCache` if it may not be trusted.
    Opened without following symbolic links and checked on the open descriptor, so no race."""
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0))
    except FileNotFoundError:
        return None
    except OSError as exc:               # ELOOP: a symbolic link; EACCES: someone else's file
        raise UnsafeCache(refusal(path, os.lstat(path), "file") or f"{path}: {exc.strerror}") from None
    with os.fdopen(fd, "rb") as fh:
        reason = refusal(path, os.fstat(fh.fileno()), "file")
        if reason:
            raise UnsafeCache(reason)
        return fh.read()


def write_private(path: Path, data: bytes) -> None:
    """Write a cache file whole or not at all: a temporary file (0600) ``.tmp-PID-NAME.RANDOM`` in the
    same (private) folder, fsynced, then renamed over `path`. Unlike `castor_casadi.io.write_text` for
    user outputs, a link at `path` is replaced, never written through, and the file stays owner-only.
    The first write into a folder in a process removes the temporaries of processes that are gone
    (`remove_dead_temporaries`)."""
    if path.parent not in _swept:
        _swept.add(path.parent)
        remove_dead_temporaries(path.parent)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".tmp-{os.getpid()}-{path.name}.")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


#: the temporaries of a process in the cache folder: a file being written (`write_private`), a build
#: folder (`castor_casadi.compiled.backend`'s compile) and a load folder (`load_verified`), named after its pid
TEMPORARY = re.compile(r"^\.(?:tmp|build|load)-(\d+)-")
_swept: set = set()


def remove_dead_temporaries(folder: Path) -> list:
    """Remove the cache's temporaries (TEMPORARY) in `folder` whose process is gone, e.g. a killed
    compile's 14 MB build folder (`io.remove_dead_temporaries`). Returns the paths removed."""
    from ..io import remove_dead_temporaries as remove        # not at import: a steady point needs no io
    return remove(folder, TEMPORARY)


def record_path(library: Path) -> Path:
    """The SHA-256 record of a library: ``X.so.sha256`` next to ``X.so``."""
    return library.with_name(library.name + ".sha256")


def hash_record(data: bytes, name: str) -> bytes:
    """The record's content for library bytes `data` named `name` (``sha256sum`` format)."""
    return f"{hashlib.sha256(data).hexdigest()}  {name}\n".encode()


def elf_complete(data: bytes) -> bool:
    """False for ELF data cut short: its program headers, section headers and every segment must lie
    within the data. True for a whole ELF file, and for non-ELF data off Linux (Mach-O, PE: unchecked)."""
    if data[:4] != b"\x7fELF":
        return not sys.platform.startswith("linux")
    if len(data) < 64 or data[4] not in (1, 2) or data[5] not in (1, 2):
        return False
    order = "<" if data[5] == 1 else ">"
    wide = data[4] == 2                          # ELF64 (else ELF32)
    phoff, shoff = struct.unpack_from(order + ("QQ" if wide else "II"), data, 32 if wide else 28)
    phentsize, phnum, shentsize, shnum = struct.unpack_from(order + "HHHH", data, 54 if wide else 42)
    n = len(data)
    if phoff + phnum * phentsize > n or shoff + shnum * shentsize > n:
        return False
    word, at_offset, at_size = ("Q", 8, 32) if wide else ("I", 4, 16)     # p_offset, p_filesz
    for at in range(phoff, phoff + phnum * phentsize, phentsize):
        offset, = struct.unpack_from(order + word, data, at + at_offset)
        size, = struct.unpack_from(order + word, data, at + at_size)
        if offset + size > n:
            return False
    return True


def verified(library: Path) -> bool:
    """True when `library` and its record exist, agree and the library is whole; False when either is
    missing or they disagree (truncated, garbage or planted bytes). `UnsafeCache` for untrusted files."""
    recorded = read_checked(record_path(library))
    if recorded is None:
        return False
    data = read_checked(library)
    return data is not None and recorded == hash_record(data, library.name) and elf_complete(data)


def load_verified(library: Path, load):
    """``load(path)`` of `library` once it is verified, or None when it is not (no record, a different
    hash, truncated): the library is opened once, without following links, checked on that descriptor,
    read and hashed through it, and loaded through it too: ``path`` is a link in a new private folder
    beside the library to ``/proc/self/fd/N`` of that descriptor (Linux), or else a private copy of the
    bytes that were hashed. No path that could change between the check and the load is ever loaded.
    `UnsafeCache` when the file may not be trusted. The folder is removed after ``load`` returns (the
    loaded library stays mapped)."""
    try:
        fd = os.open(library, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        return None
    except OSError as exc:               # ELOOP: a symbolic link; EACCES: someone else's file
        raise UnsafeCache(refusal(library, os.lstat(library), "file") or f"{library}: {exc.strerror}") from None
    try:
        reason = refusal(library, os.fstat(fd), "file")
        if reason:
            raise UnsafeCache(reason)
        chunks = []
        while chunk := os.read(fd, 1 << 20):
            chunks.append(chunk)
        data = b"".join(chunks)
        recorded = read_checked(record_path(library))
        if recorded is None or recorded != hash_record(data, library.name) or not elf_complete(data):
            return None
        folder = Path(tempfile.mkdtemp(prefix=f".load-{os.getpid()}-", dir=library.parent))
        try:
            path = folder / library.name
            if os.path.exists(f"/proc/self/fd/{fd}"):                   # Linux: the open file itself
                os.symlink(f"/proc/self/fd/{fd}", path)
            else:
                with open(os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600), "wb") as fh:
                    fh.write(data)
            return load(str(path))
        finally:
            import shutil
            shutil.rmtree(folder, ignore_errors=True)
    finally:
        os.close(fd)
