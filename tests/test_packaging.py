"""The package is self-contained, licensed, citable and ships whole.

- no file of the package, its docs, studies, generated C or README refers to a path outside the
  repository (``../shared/...``, an absolute path of a machine, a relative path that leaves the tree);
- LICENSE, pyproject's licence/authors/URLs/classifiers and CITATION.cff (CFF 1.2.0; the journal paper as
  the preferred citation and the thesis as a reference, exactly as they are cited) agree;
- casadi: users get a compatible range, CI installs exactly the version that wrote generated/;
- the sdist (``python -m build --sdist --no-isolation``) holds every file of the project: package,
  codegen, tests, docs, generated/ (C, header, example, Makefile, CMake files), studies, LICENSE and
  CITATION.cff, and nothing built (no .so, .o, __pycache__).
"""
from __future__ import annotations

import importlib.metadata
import os
import re
import shutil
import subprocess
import sys
import tarfile
import tomllib
import zipfile
from pathlib import Path

import pytest
import yaml
from packaging.requirements import Requirement

from conftest import GENERATED_CASADI

#: seconds of CPU or more: left out of the fast tier (docs/testing.md)
pytestmark = pytest.mark.heavy

ROOT = Path(__file__).resolve().parents[1]
#: What "the package, its docs and README" are: every file of these, read as text.
SCANNED = ("castor_casadi", "codegen", "docs", "studies", "generated", "examples", "README.md",
           "pyproject.toml", "CITATION.cff", "MANIFEST.in")
SKIP_PARTS = {"__pycache__", "build", ".pytest_cache"}

THESIS = dict(title="The Dynamics of Non-Upright Castor Wheels and Their Application for Pushing "
                    "Wheelchairs from the Side",
              author="Leeuwis", institution="Delft University of Technology (TU Delft)", year=2022)
PAPER = dict(title="A slanted castor wheel enables pushing manual wheelchairs from the side to improve "
                   "social interaction",
             authors=["M. Leeuwis", "J. Sesink", "L. Bennett", "E. Schippers", "M. Vassen", "K. Poggensee",
                      "H. Vallery"],
             journal="PLoS ONE", volume=19, issue=9, start="e0307759", year=2024,
             doi="10.1371/journal.pone.0307759")

OUTSIDE = re.compile(r"shared/(?:notes|seeds)|(?<![\w.~])/(?:work|home|root|tmp|Users|mnt)/")
RELATIVE = re.compile(r"(?:\.\./)+[\w./-]*")


def outside_references(path: Path, text: str) -> list[str]:
    """The references in `text` (the content of `path`) to something outside the repository."""
    found = [m.group(0) for m in OUTSIDE.finditer(text)]
    for m in RELATIVE.finditer(text):
        target = (path.parent / m.group(0).rstrip(".")).resolve()
        if not target.is_relative_to(ROOT) or not target.exists():
            found.append(m.group(0))
    return found


def _scanned_files():
    for name in SCANNED:
        top = ROOT / name
        for path in ([top] if top.is_file() else sorted(top.rglob("*")) if top.is_dir() else []):
            if path.is_file() and not SKIP_PARTS & set(path.relative_to(ROOT).parts):
                try:
                    yield path, path.read_text()
                except UnicodeDecodeError:
                    continue


def test_the_outside_reference_check_finds_them(tmp_path):
    doc = ROOT / "docs" / "x.md"
    assert outside_references(doc, "see `../shared/notes/rolling.md`") == \
        ["shared/notes", "../shared/notes/rolling.md"]
    assert outside_references(doc, "(../../elsewhere.txt)") == ["../../elsewhere.txt"]
    assert outside_references(doc, "from /work/main/README.md") == ["/work/"]
    assert outside_references(doc, "[conventions](conventions.md), [readme](../README.md), ~/.cache/x") == []


def test_nothing_refers_to_a_path_outside_the_repository():
    files = dict(_scanned_files())
    assert ROOT / "README.md" in files and ROOT / "docs" / "physics.md" in files and len(files) > 40
    bad = {str(p.relative_to(ROOT)): refs for p, text in files.items() if (refs := outside_references(p, text))}
    assert not bad, f"references outside the repository: {bad}"


def _pyproject():
    return tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]


def test_licence_authors_urls_and_classifiers():
    project = _pyproject()
    assert (ROOT / "LICENSE").read_text().startswith("MIT License\n\nCopyright (c) ")
    assert project["license"] == "MIT" and project["license-files"] == ["LICENSE"]
    assert project["authors"] and all(a.get("name") for a in project["authors"])
    assert f"https://doi.org/{PAPER['doi']}" in project["urls"].values()
    assert "Programming Language :: Python :: 3.11" in project["classifiers"]
    assert not any(c.startswith("License ::") for c in project["classifiers"])   # the SPDX field says it


def test_citation_cff_cites_the_software_the_paper_and_the_thesis():
    cff = yaml.safe_load((ROOT / "CITATION.cff").read_text())
    project = _pyproject()
    assert cff["cff-version"] == "1.2.0" and cff["type"] == "software"
    assert cff["message"] and cff["title"].startswith("castor_casadi") and cff["authors"]
    assert cff["version"] == project["version"] and cff["license"] == project["license"]
    paper = cff["preferred-citation"]
    assert paper["type"] == "article" and paper["title"] == PAPER["title"]
    assert [f"{a['given-names']} {a['family-names']}" for a in paper["authors"]] == PAPER["authors"]
    assert {k: paper[k] for k in ("journal", "volume", "issue", "start", "year", "doi")} == \
        {k: PAPER[k] for k in ("journal", "volume", "issue", "start", "year", "doi")}
    thesis, = [r for r in cff["references"] if r["type"] == "thesis"]
    assert thesis["title"] == THESIS["title"] and thesis["thesis-type"] == "MSc thesis"
    assert [(a["given-names"], a["family-names"]) for a in thesis["authors"]] == [("M.", THESIS["author"])]
    assert thesis["institution"]["name"] == THESIS["institution"] and thesis["year"] == THESIS["year"]


def test_casadi_is_a_range_for_users_and_pinned_in_ci():
    casadi, = [Requirement(r) for r in _pyproject()["dependencies"] if Requirement(r).name == "casadi"]
    constraints = ROOT / ".ci" / "constraints.txt"
    if not constraints.exists():
        pytest.skip("no .ci/ here (not a checkout or an sdist of one)")
    pins = [Requirement(line) for line in constraints.read_text().splitlines()
            if line.strip() and not line.startswith("#")]
    pin, = [r for r in pins if r.name == "casadi"]
    pinned = re.fullmatch(r"==(\S+)", str(pin.specifier)).group(1)
    assert pinned == GENERATED_CASADI, "CI must test the CasADi version that wrote generated/"
    assert casadi.specifier.contains(pinned) and len(casadi.specifier) == 2      # a range, not a pin
    assert not casadi.specifier.contains("3.6.7") and casadi.specifier.contains("3.7.2")
    run = (ROOT / ".ci" / "run").read_text()
    readme_command = 'pip install ".[test]" && python -m pytest -q -n auto'
    readme = (ROOT / "README.md").read_text()
    assert readme_command in readme and readme_command in run
    assert 'python -m pytest -q -n auto -m "not heavy"' in readme          # the fast tier, a line of its own
    assert run.index('export PIP_CONSTRAINT="$PWD/.ci/constraints.txt"') < run.index(readme_command)


def _expected_files() -> set[str]:
    """Every file the sdist must ship: the tracked files of a checkout (else the files on disk)."""
    if shutil.which("git") and (ROOT / ".git").exists():
        listed = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True)
        files = set(listed.stdout.split())
    else:
        files = {str(p.relative_to(ROOT)) for p in ROOT.rglob("*") if p.is_file()}
    drop = re.compile(r"(^|/)(__pycache__|\.git|\.pytest_cache|\.hypothesis|[^/]*\.egg-info|castor_out)(/|$)"
                      r"|\.(so|o|a|pyc)$|^\.gitignore$|^generated/build/|^PKG-INFO$|^setup\.cfg$")
    return {f for f in files if not drop.search(f)}


def _build(tmp_path, kind: str) -> Path:
    """``python -m build --KIND --no-isolation`` of a copy of the project (so that the build leaves no
    egg-info in the checkout); skips where the build tools are missing or too old."""
    pytest.importorskip("build", reason=f"the {kind} test needs the build package (pip install '.[test]')")
    requires = tomllib.loads((ROOT / "pyproject.toml").read_text())["build-system"]["requires"]
    for req in map(Requirement, requires):   # --no-isolation builds with what is installed
        have = importlib.metadata.version(req.name)
        if not req.specifier.contains(have):
            pytest.skip(f"the {kind} is built without isolation and needs {req}, this has {have} "
                        "(pip install '.[test]')")
    src = tmp_path / "src"
    shutil.copytree(ROOT, src, symlinks=True, ignore=shutil.ignore_patterns(
        ".git", "*.egg-info", ".pytest_cache", ".hypothesis", "castor_out"))
    res = subprocess.run([sys.executable, "-m", "build", f"--{kind}", "--no-isolation", "--outdir",
                          str(tmp_path)], cwd=src, capture_output=True, text=True, timeout=180)
    assert res.returncode == 0, res.stderr[-2000:]
    built, = tmp_path.glob("castor_casadi-*.tar.gz" if kind == "sdist" else "castor_casadi-*.whl")
    return built


@pytest.mark.packaging
def test_an_installed_package_records_the_model_hash(tmp_path):
    """The wheel carries generated/castor_model.h (as castor_casadi/castor_model.h, setup.py), so the
    provenance of an installed package, with no generated/ beside it, names the model hash too."""
    wheel = _build(tmp_path, "wheel")
    site = tmp_path / "site"
    with zipfile.ZipFile(wheel) as whl:
        assert whl.read("castor_casadi/castor_model.h") == (ROOT / "generated" / "castor_model.h").read_bytes()
        whl.extractall(site)
    assert not (site / "generated").exists()
    probe = "from castor_casadi import provenance as p; print(p.__file__); print(p.info()['model_sha256'])"
    done = subprocess.run([sys.executable, "-c", probe], cwd=tmp_path, capture_output=True, text=True,
                          env={**os.environ, "PYTHONPATH": str(site)}, timeout=60)
    assert done.returncode == 0, done.stderr
    where, sha = done.stdout.split()
    assert Path(where).is_relative_to(site)
    header = (ROOT / "generated" / "castor_model.h").read_text()
    assert re.fullmatch(r"[0-9a-f]{64}", sha) and f'CASTOR_MODEL_TEXT_SHA256 "{sha}"' in header


@pytest.mark.packaging
def test_sdist_ships_the_whole_project(tmp_path):
    sdist = _build(tmp_path, "sdist")
    with tarfile.open(sdist) as tar:
        members = tar.getmembers()
        pkg_info = next(m for m in members if m.name.count("/") == 1 and m.name.endswith("/PKG-INFO"))
        metadata = tar.extractfile(pkg_info).read().decode()
    top = members[0].name.split("/")[0]
    shipped = {m.name.split("/", 1)[1] for m in members if "/" in m.name and m.isfile()}
    missing = _expected_files() - shipped
    assert not missing, f"not in the sdist: {sorted(missing)}"
    for required in ("LICENSE", "CITATION.cff", "README.md", "pyproject.toml", "docs/physics.md",
                     "generated/castor_model.c", "generated/castor_model.h", "generated/example.c",
                     "generated/Makefile", "tests/test_packaging.py", "studies/sim1.py", "codegen/generate.py"):
        assert required in shipped, required
    built = [n for n in shipped if re.search(r"__pycache__|\.(so|o|a|pyc)$|^generated/build/", n)]
    assert not built, built
    assert top == "castor_casadi-" + _pyproject()["version"]
    assert "License-Expression: MIT" in metadata and "License-File: LICENSE" in metadata
    assert re.search(r"^Requires-Dist: casadi<3\.9,>=3\.7$", metadata, re.M), metadata


def test_the_readme_library_example_runs(capsys):
    """README.md's Python blocks run as written (the library API they show exists and works)."""
    import re
    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), flags=re.S)
    assert blocks
    for block in blocks:
        exec(compile(block, "README.md", "exec"), {})
    printed = capsys.readouterr().out.splitlines()
    assert len(printed) == 2 and "f1" in printed[1] and "f2" in printed[1]
