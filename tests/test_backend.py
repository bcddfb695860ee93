"""The compile cache of `backend.compiled` (`castor_casadi.compiled.cache`) never runs a library it cannot trust.

- the cache folder and the parents it creates are 0700 whatever the umask; each library has a SHA-256
  record that `sha256sum` format holds and that equals the hash of the library's bytes;
- a planted library with the expected name and no or a wrong record is never loaded: its constructor
  would write a marker file, and the marker stays absent; it is rebuilt instead;
- a folder or a file that is group- or world-writable, owned by someone else, or a symbolic link is
  refused with one line naming the path and the reason, and the CasADi VM is used (the planted library,
  with a matching record, still never runs); so is a cache under a folder that someone else owns or may
  write without the sticky bit;
- a truncated or garbage library (SIGBUS on load before) is rebuilt, or the VM used: run in a
  subprocess, so a crash fails the test instead of ending pytest;
- two processes building the same library at once both load a verified library.
"""
from __future__ import annotations

import hashlib
import os
import shutil
import stat
import subprocess
import sys
import textwrap
from pathlib import Path

import casadi as ca
import pytest

from castor_casadi.compiled import backend, cache

ROOT = Path(__file__).resolve().parents[1]
needs_gcc = pytest.mark.skipif(shutil.which("gcc") is None, reason="gcc not found: nothing is compiled")
pytestmark = needs_gcc

#: The Function every test compiles (small, so a build takes some 50 ms); the subprocesses build the same.
SQUARE = textwrap.dedent("""
    import casadi as ca
    x = ca.SX.sym("x")
    f = ca.Function("cache_probe", [x], [x * x + 1])
""")


def probe() -> ca.Function:
    scope: dict = {}
    exec(SQUARE, scope)
    return scope["f"]


@pytest.fixture
def cache_dir(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv("CASTOR_CASADI_CACHE", str(folder))
    monkeypatch.setenv("CASTOR_CASADI_BACKEND", "c")
    monkeypatch.setattr(backend, "_noticed", set())
    monkeypatch.setattr(backend, "_memo", {})
    return folder


def _sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _record(library: Path) -> None:
    """Write a matching SHA-256 record for `library` (what a forger who can write the folder would do)."""
    cache.record_path(library).write_bytes(cache.hash_record(library.read_bytes(), library.name))


def _plant(library: Path, marker: Path) -> None:
    """A shared library at `library` whose constructor writes `marker` when it is loaded."""
    src = library.parent / "planted.c"
    src.write_text(textwrap.dedent(f"""
        #include <stdio.h>
        __attribute__((constructor)) static void planted(void) {{
          FILE *fh = fopen("{marker}", "w");
          if (fh) {{ fputs("the planted library ran\\n", fh); fclose(fh); }}
        }}
    """))
    subprocess.run(["gcc", "-shared", "-fPIC", str(src), "-o", str(library)], check=True)
    src.unlink()


def _run(cache_folder: Path, code: str = "") -> subprocess.CompletedProcess:
    """`backend.compiled(probe)` in a fresh interpreter; prints the class and f(3)."""
    script = SQUARE + textwrap.dedent(f"""
        from castor_casadi.compiled import backend
        {code}
        g = backend.compiled(f)
        print(g.class_name(), float(g(3)))
    """)
    env = dict(os.environ, CASTOR_CASADI_CACHE=str(cache_folder), CASTOR_CASADI_BACKEND="c",
               PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    return subprocess.run([sys.executable, "-c", script], cwd=ROOT, env=env, capture_output=True,
                          text=True, timeout=120)


def test_folders_are_private_whatever_the_umask_and_the_record_matches(cache_dir, monkeypatch):
    nested = cache_dir / "a" / "b"
    monkeypatch.setenv("CASTOR_CASADI_CACHE", str(nested))
    old = os.umask(0)
    try:
        g = backend.compiled(probe())
    finally:
        os.umask(old)
    assert g.class_name() == "External" and float(g(3)) == 10.0
    for folder in (cache_dir, cache_dir / "a", nested):
        assert stat.S_IMODE(folder.stat().st_mode) == 0o700, folder
    library = backend.library_path(probe())
    assert library.parent == nested
    assert sorted(p.name for p in nested.iterdir()) == [library.name, library.name + ".sha256"]
    assert cache.record_path(library).read_text() == f"{_sha256(library)}  {library.name}\n"
    for path in (library, cache.record_path(library)):
        assert stat.S_IMODE(path.stat().st_mode) & 0o077 == 0, path


@pytest.mark.parametrize("record", ["none", "wrong"])
def test_a_planted_library_without_its_record_never_runs(cache_dir, tmp_path, capsys, record):
    f = probe()
    library = backend.library_path(f)
    cache.private_dir(library.parent)
    marker = tmp_path / "planted-ran"
    _plant(library, marker)
    planted = _sha256(library)
    if record == "wrong":
        cache.record_path(library).write_text(f"{'0' * 64}  {library.name}\n")
    g = backend.compiled(f)
    assert not marker.exists(), "the planted library was loaded"
    assert g.class_name() == "External" and float(g(3)) == 10.0
    assert _sha256(library) != planted and cache.verified(library)
    err = capsys.readouterr().err
    if record == "none":                 # as after an upgrade from a version without records: silent
        assert err == ""
    else:
        assert err == (f"castor_casadi: {library} does not match its SHA-256 record (truncated, damaged or "
                       "replaced); rebuilding it\n")


@pytest.mark.parametrize("mode, reason", [(0o770, "group-writable"), (0o702, "world-writable"),
                                          (0o777, "group- and world-writable")])
def test_a_writable_folder_is_refused(cache_dir, tmp_path, capsys, mode, reason):
    f = probe()
    library = backend.library_path(f)
    cache.private_dir(cache_dir)
    marker = tmp_path / "planted-ran"
    _plant(library, marker)
    _record(library)                     # even a matching record does not make the folder trusted
    os.chmod(cache_dir, mode)
    assert backend.compiled(f) is f
    assert not marker.exists()
    err = capsys.readouterr().err.strip()
    assert err == (f"castor_casadi: refusing the compile cache: {cache_dir} is {reason} "
                   f"(mode {mode:04o}); using the CasADi virtual machine (slower)")


def test_a_folder_of_another_user_is_refused(cache_dir, tmp_path, capsys, monkeypatch):
    f = probe()
    library = backend.library_path(f)
    cache.private_dir(cache_dir)
    marker = tmp_path / "planted-ran"
    _plant(library, marker)
    _record(library)
    owner = cache_dir.stat().st_uid
    monkeypatch.setattr(os, "getuid", lambda: owner + 1)     # we are someone else now
    assert backend.compiled(f) is f
    assert not marker.exists()
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert f"{cache_dir} is owned by uid {owner}, not by you (uid {owner + 1})" in err


@pytest.mark.parametrize("mode, refused", [(0o777, True), (0o1777, False), (0o755, False)])
def test_a_folder_above_the_cache_that_others_can_write_is_refused(cache_dir, tmp_path, capsys, mode, refused):
    """Someone who can write a folder above the cache could rename the cache away and put theirs in its
    place; with the sticky bit (as /tmp has) they cannot."""
    f = probe()
    above = cache_dir.parent
    os.chmod(above, mode)
    try:
        g = backend.compiled(f)
    finally:
        os.chmod(above, 0o700)
    err = capsys.readouterr().err
    if refused:
        assert g is f and err == (f"castor_casadi: refusing the compile cache: {above} (above the cache) is "
                                  f"writable by others without the sticky bit (mode {mode:04o}); using the "
                                  "CasADi virtual machine (slower)\n")
    else:
        assert g.class_name() == "External" and err == ""


@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() != 0, reason="giving a folder away needs root")
def test_a_folder_above_the_cache_owned_by_another_user_is_refused(cache_dir, capsys):
    f = probe()
    os.chown(cache_dir.parent, 4242, -1)
    assert backend.compiled(f) is f
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{cache_dir.parent} (above the cache) is owned by uid 4242" in err


@pytest.mark.parametrize("problem", ["group-writable", "symlink", "foreign"])
def test_an_untrusted_library_file_is_refused(cache_dir, tmp_path, capsys, problem):
    f = probe()
    library = backend.library_path(f)
    cache.private_dir(cache_dir)
    marker = tmp_path / "planted-ran"
    if problem == "symlink":
        _plant(tmp_path / "elsewhere.so", marker)
        library.symlink_to(tmp_path / "elsewhere.so")
    else:
        _plant(library, marker)
    _record(library)
    if problem == "group-writable":
        os.chmod(library, 0o664)
        reason = "is group-writable (mode 0664)"
    elif problem == "symlink":
        reason = "is not a regular file"
    else:
        if os.geteuid() != 0:
            pytest.skip("giving a file to another user needs root")
        os.chown(library, 4242, -1)
        reason = f"is owned by uid 4242, not by you (uid {os.getuid()})"
    assert backend.compiled(f) is f
    assert not marker.exists()
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"refusing the compile cache: {library} {reason}" in err, err


def test_a_truncated_library_is_rebuilt_in_a_fresh_process(cache_dir):
    first = _run(cache_dir)
    assert first.returncode == 0 and first.stdout.split() == ["External", "10.0"], first.stderr
    library = next(cache_dir.glob("cache_probe_*.so"))
    whole = library.read_bytes()
    library.write_bytes(whole[: len(whole) // 3])           # the record still names the whole library
    again = _run(cache_dir)
    assert again.returncode == 0, f"exit {again.returncode}: {again.stderr}"
    assert again.stdout.split() == ["External", "10.0"]
    assert again.stderr.count("\n") == 1 and "does not match its SHA-256 record" in again.stderr
    assert library.read_bytes() == whole and cache.verified(library)


@pytest.mark.heavy
@pytest.mark.parametrize("damage", ["truncated", "garbage", "other library"])
def test_damage_with_a_forged_record_does_not_crash(cache_dir, tmp_path, damage):
    """A record that matches damaged bytes (forged: a build never writes one): a truncated ELF file is
    caught by its headers and garbage by its missing ELF header, both rebuilt; a whole library without
    the Function fails to load and the VM is used."""
    assert _run(cache_dir).returncode == 0
    library = next(cache_dir.glob("cache_probe_*.so"))
    whole = library.read_bytes()
    if damage == "truncated":
        library.write_bytes(whole[:4096])
    elif damage == "garbage":
        library.write_bytes(os.urandom(len(whole)))
    else:
        (tmp_path / "other.c").write_text("int other(void) { return 0; }\n")
        subprocess.run(["gcc", "-shared", "-fPIC", str(tmp_path / "other.c"), "-o", str(library)], check=True)
    _record(library)
    res = _run(cache_dir)
    assert res.returncode == 0, f"exit {res.returncode}: {res.stderr}"
    assert res.stderr.count("\n") == 1, res.stderr
    if damage == "other library":
        assert res.stdout.split() == ["SXFunction", "10.0"]
        assert f"loading {library} failed" in res.stderr and "virtual machine" in res.stderr
    else:
        assert res.stdout.split() == ["External", "10.0"] and "rebuilding" in res.stderr
        assert library.read_bytes() == whole


def test_two_processes_building_at_once(cache_dir, tmp_path):
    """Both wait, imported, for one signal, then build the same library into an empty cache."""
    go = tmp_path / "go"
    env = dict(os.environ, CASTOR_CASADI_CACHE=str(cache_dir), CASTOR_CASADI_BACKEND="c",
               PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    script = SQUARE + textwrap.dedent(f"""
        import os, time
        from castor_casadi.compiled import backend
        print("ready", flush=True)
        while not os.path.exists({str(go)!r}):
            time.sleep(0.002)
        g = backend.compiled(f)
        print(g.class_name(), float(g(3)))
    """)
    procs = [subprocess.Popen([sys.executable, "-c", script], cwd=ROOT, env=env, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for _ in range(2)]
    try:
        assert [p.stdout.readline() for p in procs] == ["ready\n"] * 2
        go.write_text("")
        outs = [p.communicate(timeout=120) for p in procs]
    finally:
        for p in procs:
            if p.poll() is None:
                p.kill()
                p.wait()
    for p, (out, err) in zip(procs, outs):
        assert p.returncode == 0 and out.split() == ["External", "10.0"] and err == "", err
    library = next(cache_dir.glob("cache_probe_*.so"))
    assert cache.verified(library)
    assert sorted(p.name for p in cache_dir.iterdir()) == [library.name, library.name + ".sha256"]


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path, monkeypatch):
    target = tmp_path / "x.so"
    target.write_bytes(b"old")

    def fail(*args):
        raise OSError(28, "No space left on device")
    monkeypatch.setattr(os, "replace", fail)
    with pytest.raises(OSError, match="No space"):
        cache.write_private(target, b"new")
    assert target.read_bytes() == b"old" and [p.name for p in tmp_path.iterdir()] == ["x.so"]


def test_elf_check_accepts_whole_libraries_and_rejects_cut_ones(cache_dir):
    g = backend.compiled(probe())
    assert g.class_name() == "External"
    data = backend.library_path(probe()).read_bytes()
    assert cache.elf_complete(data)
    assert not any(cache.elf_complete(data[:n]) for n in (0, 16, 63, 64, 1000, len(data) // 2, len(data) - 1))


# --- issue 24: the path resolved once, links of others refused, the verified descriptor loaded ---------------
@pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() != 0, reason="giving a link away needs root")
def test_a_cache_reached_through_another_users_link_is_refused_and_the_command_uses_the_vm(tmp_path):
    """CASTOR_CASADI_CACHE through a symbolic link owned by another user (uid 65534, made by root with
    lchown): its owner could point it elsewhere between a check and a load. Refused with one line; the
    command still succeeds, with the virtual machine, and nothing is written through the link."""
    real = tmp_path / "real"
    real.mkdir(mode=0o700)
    link = tmp_path / "link"
    link.symlink_to(real)
    os.lchown(link, 65534, 65534)
    env = dict(os.environ, CASTOR_CASADI_CACHE=str(link / "cache"), CASTOR_CASADI_BACKEND="c",
               PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")]))
    done = subprocess.run([sys.executable, "-m", "castor_casadi", "steady", "--set", "phi_x=0.1", "--json"], cwd=ROOT,
                          env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert done.stderr == (f"castor_casadi: refusing the compile cache: {link} is a symbolic link owned by uid 65534, "
                           "not by you (uid 0) or root; using the CasADi virtual machine (slower)\n")
    import json
    assert json.loads(done.stdout)["residual"] < 1e-9
    assert list(real.iterdir()) == []


def test_the_cache_path_is_resolved_once_and_own_links_are_followed(cache_dir, tmp_path, monkeypatch):
    """A link of the user's own (or root's) on the way is followed once: the library is built and loaded
    in the real folder, so a link changed afterwards cannot redirect a load."""
    real = tmp_path / "elsewhere"
    real.mkdir(mode=0o700)
    link = tmp_path / "mine"
    link.symlink_to(real)
    monkeypatch.setenv("CASTOR_CASADI_CACHE", str(link))
    assert cache.private_dir(link) == real
    g = backend.compiled(probe())
    assert g.class_name() == "External" and float(g(3)) == 10.0
    assert sorted(p.name for p in real.iterdir()) == sorted([backend.library_path(probe()).name,
                                                             backend.library_path(probe()).name + ".sha256"])


def test_the_library_loaded_is_the_open_file_that_was_hashed(cache_dir, tmp_path, monkeypatch):
    """`load_verified` hands the loader a path to the descriptor it hashed (Linux: a link to
    /proc/self/fd/N in a private folder), never the library's own path: replacing the library between the
    check and the load changes nothing (the planted library's constructor never runs)."""
    f = probe()
    assert backend.compiled(f).class_name() == "External"
    library = backend.library_path(f)
    marker = tmp_path / "planted-ran"
    planted = tmp_path / "planted.so"
    _plant(planted, marker)
    seen = []

    def load(path):                                   # the swap happens after the check, before the load
        os.replace(planted, library)
        seen.append((path, os.path.realpath(path)))
        return ca.external(f.name(), path)
    g = cache.load_verified(library, load)
    assert g is not None and float(g(3)) == 10.0 and not marker.exists()
    path, real_path = seen[0]
    assert Path(path).parent != library.parent and Path(path).parent.parent == library.parent
    if os.path.isdir("/proc/self/fd"):
        assert real_path.startswith(str(library)) or "(deleted)" in real_path
    assert not Path(path).parent.exists()             # the private load folder is gone again
    assert cache.load_verified(library, load) is None  # now the planted bytes: no matching record
