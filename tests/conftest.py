import contextlib
import fcntl
import os
import re
import tempfile
import time
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

from castor_casadi.parameters import Parameters

ROOT = Path(__file__).resolve().parents[1]
#: the command-line main job compiles its NLP for later runs in a detached process by default
#: (design/nlp_cache.py); the suite's runs (and the processes they start) neither wait for nor leave one
os.environ.setdefault("CASTOR_CASADI_NLP_COMPILE", "never")
with open(ROOT / "generated" / "castor_model.c") as _fh:
    #: The CasADi version that wrote generated/ (its identity line): the version CI installs and tests.
    GENERATED_CASADI = re.search(r"CasADi (\S+),", _fh.readline()).group(1)
#: For tests that compare exact CasADi output (generated C byte for byte, instruction counts): other
#: CasADi versions in pyproject.toml's range generate other, equally valid, code.
exact_casadi = pytest.mark.skipif(
    ca.__version__ != GENERATED_CASADI,
    reason=f"compares exact CasADi output: generated/ was written by CasADi {GENERATED_CASADI}, "
           f"this is {ca.__version__}")


@pytest.fixture
def rng():
    return np.random.default_rng(20261213)


def random_design(rng, masses=True, **fixed) -> Parameters:
    """A random admissible design (angles within ±0.2 rad), optionally with castor masses and inertias."""
    values = dict(
        phi_x=rng.uniform(-0.2, 0.2), phi_y=rng.uniform(-0.2, 0.2), sigma=rng.uniform(-0.2, 0.2),
        L_ex=rng.uniform(0.03, 0.08), L_ey=rng.uniform(-0.02, 0.02), L_df=rng.uniform(0.1, 0.25),
        r_w=rng.uniform(0.05, 0.12), a_f1=rng.uniform(0.3, 0.6), b_f1=rng.uniform(-0.05, 0.05),
        P_f=rng.uniform(0.1, 0.6), v_wc=rng.choice([-1, 1]) * rng.uniform(0.3, 1.2),
        r_turn=rng.choice([-1, 1]) * rng.uniform(1.0, 20.0), F_P=rng.uniform(-20, 20),
        M_P=rng.uniform(-5, 5), I_B3_G=rng.uniform(2, 10))
    if masses:
        values.update(m_w=rng.uniform(0.2, 2), m_f=rng.uniform(0.2, 2), I_w_s=rng.uniform(1e-3, 1e-2),
                      I_w_d=rng.uniform(5e-4, 5e-3), I_f1=rng.uniform(1e-4, 5e-3),
                      I_f2=rng.uniform(1e-4, 5e-3), I_f3=rng.uniform(1e-4, 5e-3))
    values.update(fixed)
    return Parameters.table_ii(**values)


def pytest_terminal_summary(terminalreporter):
    """The figures the tests measured (their user property "measured", e.g. the explorer's update time),
    in the run's summary: under xdist (the README's test command) a test's own output does not reach the
    terminal, its report's properties do."""
    lines = [value for report in terminalreporter.stats.get("passed", ())
             for name, value in getattr(report, "user_properties", ()) if name == "measured"]
    if lines:
        terminalreporter.section("measured")
        for line in lines:
            terminalreporter.write_line(line)


# --- a measurement with the machine to itself ---------------------------------------------------------------
# Under xdist (the README's test command: a worker per core) a test that measures wall time (the explorer's
# update time) shares the cores with the other workers' tests. `machine_alone()` gives it the machine for
# the seconds it measures: every test call and fixture set-up of every worker holds a shared lock on the
# run's lock file (LOCK); the measurement takes it exclusively, after closing a gate (GATE) that keeps the
# other workers from starting anything new meanwhile (else a worker that runs test after test would hold
# the shared lock for ever). It waits for what is running to end, at most ALONE_WAIT s (then it measures
# beside it, and says so). Without xdist nothing else runs: no lock.
ALONE_WAIT = 120.0
_FDS: dict = {}
_DEPTH = [0]


def _lock_fd(kind: str):
    uid = os.environ.get("PYTEST_XDIST_TESTRUNUID")
    if uid is None:
        return None
    if kind not in _FDS:
        path = os.path.join(tempfile.gettempdir(), f"castor-casadi-tests-{uid}.{kind}")
        _FDS[kind] = os.open(path, os.O_RDWR | os.O_CREAT, 0o600)
    return _FDS[kind]


@contextlib.contextmanager
def _shared():
    lock, gate = _lock_fd("lock"), _lock_fd("gate")
    if lock is None or _DEPTH[0]:                 # no xdist, or already held (a fixture set up by a test)
        yield
        return
    fcntl.flock(gate, fcntl.LOCK_SH)              # not while a measurement holds the gate
    fcntl.flock(gate, fcntl.LOCK_UN)
    fcntl.flock(lock, fcntl.LOCK_SH)
    _DEPTH[0] += 1
    try:
        yield
    finally:
        _DEPTH[0] -= 1
        fcntl.flock(lock, fcntl.LOCK_UN)


@contextlib.contextmanager
def machine_alone():
    """The other workers' tests paused around the block (see above); yields whether it got the machine."""
    lock, gate = _lock_fd("lock"), _lock_fd("gate")
    if lock is None:
        yield True
        return
    fcntl.flock(gate, fcntl.LOCK_EX)
    alone, end = False, time.monotonic() + ALONE_WAIT
    try:
        while not alone and time.monotonic() < end:          # this worker's own shared lock is converted
            try:
                fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
                alone = True
            except BlockingIOError:
                time.sleep(0.05)
        yield alone
    finally:
        fcntl.flock(lock, fcntl.LOCK_SH)                  # back to the test call's shared lock
        fcntl.flock(gate, fcntl.LOCK_UN)


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_call(item):
    with _shared():
        yield


@pytest.hookimpl(hookwrapper=True)
def pytest_fixture_setup(fixturedef, request):
    with _shared():
        yield
