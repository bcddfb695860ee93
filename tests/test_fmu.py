"""The FMI 2.0 FMU (castor_casadi.fmu, `castor-casadi fmu`): FMPy's validation, and a 5 s push with a
step in M_P through Co-Simulation and Model Exchange (FMPy's CVode) against the package's own
free-input simulation."""
import math
import shutil
import subprocess
import sys
import zipfile
from xml.etree import ElementTree as ET

import numpy as np
import pytest
from fmu_driver import DT, F_P, M_P, ROOT, T_END, build, co_simulation, initialisation_error, model_exchange, slaves

from castor_casadi import parameters
from castor_casadi.implicit import X_NAMES
from castor_casadi.parameters import Parameters

fmpy = pytest.importorskip("fmpy", reason="FMPy is an optional test dependency (pip install fmpy)")
#: seconds of CPU or more: left out of the fast tier (docs/testing.md)
pytestmark = [pytest.mark.heavy, pytest.mark.skipif(shutil.which("gcc") is None and shutil.which("cc") is None,
                                                    reason="building the FMU needs a C compiler")]


@pytest.fixture(scope="module")
def fmu(tmp_path_factory):
    path = build(tmp_path_factory.mktemp("fmu"))
    assert path.name == "castor_wheelchair.fmu"
    return path


@pytest.fixture(scope="module")
def reference():
    """The package's simulation of the same push: F_P = 20 N, M_P steps from 0 to 2 N m at t = 1 s."""
    from fmu_driver import reference as simulate
    t, x, _ = simulate(Parameters.table_ii(), drift_tol=1e-12)
    return t, x


def test_fmpy_validation_passes(fmu):
    from fmpy.validation import validate_fmu
    assert validate_fmu(str(fmu)) == []


def test_model_description_comes_from_the_layout(fmu):
    with zipfile.ZipFile(fmu) as z:
        names = set(z.namelist())
        root = ET.fromstring(z.read("modelDescription.xml"))
    assert {"binaries/linux64/castor_wheelchair.so", "sources/castor_fmi2.c",
            "sources/castor_fmu_model.c"} <= names
    assert root.find("ModelExchange") is not None and root.find("CoSimulation") is not None
    svs = {sv.get("name"): sv for sv in root.iter("ScalarVariable")}
    table = Parameters.table_ii()
    full = dict(zip(parameters.P_NAMES, table.to_vector()))
    for name in parameters.P_NAMES:
        sv = svs[name]
        if name in ("F_P", "M_P"):
            assert sv.get("causality") == "input"
            continue
        assert sv.get("causality") == "parameter"
        assert float(sv.find("Real").get("start")) == full[name]
        unit = parameters.unit(name)
        assert sv.find("Real").get("unit") == (None if unit == "-" else unit)
        assert sv.get("description")
    assert [sv.get("name") for sv in root.iter("ScalarVariable") if sv.find("Real").get("derivative")] == \
        [f"der({n})" for n in X_NAMES]
    outputs = {sv.get("name") for sv in svs.values() if sv.get("causality") == "output"}
    assert outputs == {"x_B", "y_B", "zeta_z", "delta", "F_n", "F_t", "F_long", "F_rear_lateral", "F_l"}
    assert len(root.get("guid")) == len("sha256:") + 64


def _co_simulation(fmu):
    t, x, ends = co_simulation(fmu, X_NAMES, ("F_n", "F_t"))
    return t, x, [ends["F_n"], ends["F_t"]]


def test_co_simulation_matches_the_package_simulation(fmu, reference):
    t, x, forces = _co_simulation(fmu)
    t_ref, x_ref = reference
    assert np.allclose(t, t_ref, rtol=0, atol=1e-12)
    assert x[-1, X_NAMES.index("x_B")] > 2.0                      # it really moved and turned
    assert abs(x[-1, X_NAMES.index("zeta_z")]) > 0.1
    err = np.abs(x - x_ref).max()
    assert err <= 1e-6, f"largest state difference {err:.3e}"
    # the castor carries P_f m_wc g (Eq. 6) up to the dynamics of the swivel
    assert forces[0] == pytest.approx(Parameters.table_ii().P_f * 1000.0, rel=0.05)


def test_model_exchange_with_cvode_matches_the_package_simulation(fmu, reference):
    t, x = model_exchange(fmu, X_NAMES)
    t_ref, x_ref = reference
    assert np.allclose(t, t_ref, rtol=0, atol=1e-9)
    err = np.abs(x - x_ref).max()
    assert err <= 1e-6, f"largest state difference {err:.3e}"


def test_model_exchange_drifts_and_co_simulation_projects(fmu):
    """ME integrates the index-reduced ODE (the constraints drift with the integrator's error); CS
    projects after every step (measured: ME at rtol 1e-6 drifts 5e-7, CS stays at 2e-16)."""
    from castor_casadi.simulation import Simulator
    sim, p = Simulator("free"), Parameters.table_ii(F_P=F_P, M_P=M_P).to_vector()
    signal = np.array([(0.0, F_P, M_P), (T_END, F_P, M_P)], dtype=[("time", float), ("F_P", float), ("M_P", float)])
    res = fmpy.simulate_fmu(str(fmu), fmi_type="ModelExchange", solver="CVode", stop_time=T_END,
                            output_interval=DT, relative_tolerance=1e-6, input=signal, output=list(X_NAMES))
    x = np.column_stack([res[n] for n in X_NAMES])
    drift = max(sim.violation(row[:6], row[6:], p) for row in x)
    assert 1e-9 < drift < 1e-5
    _, x_cs, _ = _co_simulation(fmu)
    assert max(sim.violation(row[:6], row[6:], p) for row in x_cs) <= 1e-12


def test_bad_values_are_refused_with_a_message(fmu, capfd):
    from fmpy.fmi1 import FMICallException
    with slaves(fmu) as (_, vr, make):
        slave = make("bad")
        slave.instantiate(loggingOn=True)
        with pytest.raises(FMICallException):
            slave.setReal([vr["F_P"]], [float("nan")])
        assert "F_P = nan is not finite" in capfd.readouterr().out
        with pytest.raises(FMICallException):
            slave.setReal([vr["x_B"]], [1.0])                     # calculated, not settable
        slave.setReal([vr["r_w"]], [0.12])
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        z_D = slave.getReal([vr["z_D"]])[0]
        assert z_D == pytest.approx(-0.12 - 0.175, abs=1e-3)      # the initial state follows r_w
        with pytest.raises(FMICallException):
            slave.setReal([vr["r_w"]], [0.1])                      # fixed after initialisation
        slave.freeInstance()
        assert "r_w = 0 is outside the allowed range (0, inf)" in initialisation_error(make, vr, capfd, {"r_w": 0.0})
        assert "r_c = 0.095 is outside the allowed range [0, r_w) = [0, 0.095)" in \
            initialisation_error(make, vr, capfd, {"r_c": 0.095})   # the crown radius of a torus < r_w
        with pytest.raises(Exception):  # noqa: B017 (FMPy raises a plain Exception on fmi2Instantiate's NULL)
            make("wrong", guid="sha256:" + "0" * 64).instantiate()


def test_every_parameter_is_checked_at_initialisation(fmu, capfd):
    """Each parameter and input with a bound, set just outside its range (the parameters' metadata), is
    refused by fmi2ExitInitializationMode with fmi2Error and one message naming it, its value and the range."""
    from castor_casadi.fmu import fmu_spec
    from castor_casadi.fmu.spec import STEP
    s = fmu_spec()
    checked = 0
    with slaves(fmu) as (md, vr, make):
        names = [v.name for v in md.modelVariables if v.causality in ("parameter", "input")]
        assert set(names) == {q.name for q in s.parameters + s.inputs} | {"integrator_step"}
        for name in names:
            r = s.ranges.get(name) or STEP.range
            for bound, side, opened in ((r["lo"], -1, r["lo_open"]), (r["hi"], 1, r["hi_open"])):
                if not math.isfinite(bound):
                    continue
                bad = bound if opened else bound + side * 1e-3 * max(1.0, abs(bound))
                message = initialisation_error(make, vr, capfd, {name: bad}, name=name)
                assert f"{name} = {bad:g} is outside the allowed range {parameters.range_text(r)}" in message
                checked += 1
    assert checked >= 25


@pytest.mark.parametrize("step", [1e-300, 1e-20, 9.99e-7, 0.0, -1e-3])
def test_integrator_step_below_the_smallest_step_is_refused_at_initialisation(fmu, capfd, step):
    """(long)ceil(h / integrator_step) no longer overflows: 1e-300 ran one RK4 step per communication
    step, 1e-20 hung; every integrator_step below STEP.lo = 1e-6 s is refused at initialisation."""
    with slaves(fmu) as (_, vr, make):
        message = initialisation_error(make, vr, capfd, {"integrator_step": step})
    assert f"integrator_step = {step:g} is outside the allowed range [1e-06, inf)" in message


def test_the_smallest_step_runs_and_a_step_with_too_many_substeps_is_refused(fmu, capfd):
    from fmpy.fmi1 import FMICallException

    from castor_casadi.fmu.spec import STEP
    with slaves(fmu) as (_, vr, make):
        slave = make("fine")
        slave.instantiate(loggingOn=True)
        slave.setReal([vr["integrator_step"]], [STEP.lo])
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        x0 = slave.getReal([vr["x_B"]])[0]
        slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=2e-3)       # 2000 substeps
        assert slave.getReal([vr["x_B"]])[0] == pytest.approx(x0 + 0.8 * 2e-3, rel=1e-3)
        capfd.readouterr()
        with pytest.raises(FMICallException):
            slave.doStep(currentCommunicationPoint=2e-3, communicationStepSize=1.5)    # 1.5e6 substeps
        assert ("fmi2DoStep: communicationStepSize = 1.5 s needs 1.5e+06 RK4 substeps of integrator_step = "
                "1e-06 s; allowed: at most 1e+06") in capfd.readouterr().out
        slave.freeInstance()


@pytest.mark.compiler
def test_sources_compile_strictly(fmu, tmp_path):
    with zipfile.ZipFile(fmu) as z:
        z.extractall(tmp_path)
    src = tmp_path / "sources"
    for name in ("castor_fmi2.c", "castor_fmu_model.c"):
        done = subprocess.run(["gcc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-c",
                               str(src / name), "-o", str(tmp_path / (name + ".o"))], capture_output=True, text=True)
        assert done.returncode == 0, done.stderr


def test_build_is_reproducible(fmu, tmp_path):
    """The same sources give the same FMU, byte for byte (fixed zip time stamps, no temporary paths)."""
    from castor_casadi.fmu import build_fmu
    assert build_fmu(tmp_path).read_bytes() == fmu.read_bytes()


def test_fmu_command_refuses_a_file_as_folder(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    done = subprocess.run([sys.executable, "-m", "castor_casadi", "fmu", "--out", str(blocker / "out")],
                          cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 2
    assert "castor-casadi fmu: error:" in done.stderr and str(blocker) in done.stderr
    assert "Traceback" not in done.stderr
