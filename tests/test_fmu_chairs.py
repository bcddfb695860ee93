"""The FMU of any chair (`castor-casadi fmu --chair NAME|FILE.toml`, issue 18 item 3): two chairs, each
built once by the command: four_wheel (two castors, shares mode) and a three-wheeler on springs from a
chair file (springs mode: heave, pitch, roll and the wheels' sliders). FMPy's validation, variables read
off the chair's layouts, a 5 s push with a step in M_P through Co-Simulation and Model Exchange against
the package's simulation of the same chair (to 1e-6), the per-castor force outputs against the
simulation's multipliers, and the checks at initialisation.

The reference simulations run on CasADi's virtual machine (CASTOR_CASADI_BACKEND=vm), as
test_chair_simulation.py's: no compile of the chairs' ODEs in the test run."""
import math
import shutil
import subprocess
import zipfile
from xml.etree import ElementTree as ET

import numpy as np
import pytest
from fmu_driver import build_all, co_simulation, initialisation_error, model_exchange, reference, slaves
from test_chair_simulation import _springs_three_wheeler

from castor_casadi import parameters
from castor_casadi.chair import builtin, load_chair
from castor_casadi.implicit import implicit_model

fmpy = pytest.importorskip("fmpy", reason="FMPy is an optional test dependency (pip install fmpy)")
#: seconds of CPU or more: left out of the fast tier (docs/testing.md)
pytestmark = [pytest.mark.heavy, pytest.mark.skipif(shutil.which("gcc") is None and shutil.which("cc") is None,
                                                    reason="building the FMU needs a C compiler")]

CHAIRS = ("four_wheel", "springs3")


@pytest.fixture(scope="module")
def chairs(tmp_path_factory):
    """{name: (chair, its FMU)}, each built by `castor-casadi fmu --chair` (a built-in; a chair file)."""
    out = tmp_path_factory.mktemp("fmu_chairs")
    springs = out / "springs3.toml"
    _springs_three_wheeler().save_toml(springs)
    four, spring = build_all(out, [("--chair", "four_wheel"), ("--chair", str(springs))])
    built = {"four_wheel": (builtin("four_wheel"), four), "springs3": (load_chair(springs), spring)}
    assert {n: f.name for n, (_, f) in built.items()} == {"four_wheel": "castor_four_wheel.fmu",
                                                          "springs3": "castor_springs3.fmu"}
    return built


@pytest.fixture(scope="module")
def references(chairs):
    """The package's simulation of the push on each chair (VM), once per chair."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("CASTOR_CASADI_BACKEND", "vm")
        return {name: reference(chair) for name, (chair, _) in chairs.items()}


def _states(chair):
    return implicit_model(chair=chair).x_names


def _description(fmu):
    with zipfile.ZipFile(fmu) as z:
        return ET.fromstring(z.read("modelDescription.xml")), set(z.namelist())


@pytest.mark.parametrize("name", CHAIRS)
def test_fmpy_validation_passes(chairs, name):
    from fmpy.validation import validate_fmu
    assert validate_fmu(str(chairs[name][1])) == []


@pytest.mark.parametrize("name", CHAIRS)
def test_variables_come_from_the_chairs_layouts(chairs, name):
    chair, fmu = chairs[name]
    root, files = _description(fmu)
    ident = f"castor_{name}"
    assert {f"binaries/linux64/{ident}.so", "sources/castor_fmi2.c", "sources/castor_fmu_model.c",
            "sources/castor_fmu_layout.h"} <= files
    assert root.get("modelName") == ident and root.find("CoSimulation").get("modelIdentifier") == ident
    assert root.find("ModelExchange").get("modelIdentifier") == ident
    assert chair.name in root.get("description") and chair.load_mode in root.get("description")
    svs = list(root.iter("ScalarVariable"))
    by_name = {sv.get("name"): sv for sv in svs}
    assert [int(sv.get("valueReference")) for sv in svs] == list(range(len(svs)))
    # states: the chair's q and q_dot, each with its derivative
    states = _states(chair)
    lay = chair.p_layout()
    assert [sv.get("name") for sv in svs[:len(states)]] == list(states)
    assert [sv.get("name") for sv in svs if sv.find("Real").get("derivative")] == [f"der({n})" for n in states]
    # parameters: the chair's p layout (NAME.PARAM) without the inputs, starting at the chair's values
    params = [sv for sv in svs if sv.get("causality") == "parameter"]
    assert [sv.get("name") for sv in params] == [n for n in lay.names if n not in ("F_P", "M_P")] + ["integrator_step"]
    values = dict(zip(lay.names, chair.to_vector()))
    for sv in params[:-1]:
        real = sv.find("Real")
        assert float(real.get("start")) == values[sv.get("name")]
        unit = lay[sv.get("name")].unit
        assert real.get("unit") == (None if unit == "-" else unit)
        assert "; allowed " in sv.get("description")
    assert [sv.get("name") for sv in svs if sv.get("causality") == "input"] == ["F_P", "M_P"]
    # outputs: the body's coordinates, every castor's swivel angle, its forces; springs: each wheel's load
    castors = [c.name for c in chair.castors]
    expected = {"x_B", "y_B", "zeta_z", "F_rear_lateral"} | {f"{c}.{f}" for c in castors
                                                            for f in ("F_n", "F_t", "F_long", "F_l")}
    expected |= {n for n in states if n.startswith("delta") and not n.endswith("_dot")}
    if chair.load_mode == "springs":
        expected |= {"z_B", "zeta_y", "zeta_x"} | {f"{w.name}.F_n" for w in chair.wheels}
    assert {n for n, sv in by_name.items() if sv.get("causality") == "output"} == expected
    forces = [n for n in expected if n.startswith("F_") or ".F_" in n]          # one per multiplier, and F_l
    assert len(forces) == len(implicit_model(chair=chair).z_names) + len(castors)


@pytest.mark.parametrize("name", CHAIRS)
def test_co_simulation_matches_the_chairs_simulation(chairs, references, name):
    """A 5 s push (F_P = 20 N, M_P from 0 to 2 N m at 1 s) through FMPy's FMU2Slave equals the package's
    simulation of the same chair to 1e-6 in every state (measured 1.3e-9 four_wheel, 9.9e-9 springs3), and
    the force outputs at the end are its multipliers (-lambda) and rolling resistances."""
    chair, fmu = chairs[name]
    t_ref, x_ref, res = references[name]
    states = _states(chair)
    m = implicit_model(chair=chair)
    forces = [n[len("lambda_"):] for n in m.z_names]
    named = {f: _output_name(chair, f) for f in forces}
    t, x, ends = co_simulation(fmu, states, tuple(named.values()) + tuple(f"{c.name}.F_l" for c in chair.castors))
    assert np.allclose(t, t_ref, rtol=0, atol=1e-12)
    assert x[-1, states.index("x_B")] > 2.0 and abs(x[-1, states.index("zeta_z")]) > 0.1   # it moved and turned
    err = np.abs(x - x_ref).max()
    assert err <= 1e-6, f"largest state difference {err:.3e}"
    for row, out in named.items():
        assert ends[out] == pytest.approx(-res.column("lambda", row)[-1], rel=1e-6, abs=1e-6), out
    from castor_casadi.model import chair_model
    F_l = chair_model(chair.structure, "free")["rolling_resistance"](
        res.q[-1], res.qd[-1], chair.with_(F_P=20.0, M_P=2.0).to_vector()).full().ravel()
    for c, value in zip(chair.castors, F_l):
        assert ends[f"{c.name}.F_l"] == pytest.approx(value, rel=1e-6, abs=1e-9)
    if chair.load_mode == "shares":
        assert all(ends[f"{c.name}.F_n"] == pytest.approx(c.support.fraction * 1000.0, rel=1e-9)
                   for c in chair.castors)          # a castor carries its share of m_wc g (Eq. 6)


def _output_name(chair, row: str) -> str:
    """The FMU output of a multiplier row of the chair's free-input mode (normal_f2 -> f2.F_n)."""
    kinds = {"normal": "F_n", "tangent": "F_t", "longitudinal": "F_long"}
    if row == "B_tangent":
        return "F_rear_lateral"
    kind, _, owner = row.partition("_")
    return f"{owner or chair.castors[0].name}.{kinds[kind]}"


@pytest.mark.parametrize("name", CHAIRS)
def test_model_exchange_with_cvode_matches_the_chairs_simulation(chairs, references, name):
    chair, fmu = chairs[name]
    t_ref, x_ref, _ = references[name]
    t, x = model_exchange(fmu, _states(chair))
    assert np.allclose(t, t_ref, rtol=0, atol=1e-9)
    err = np.abs(x - x_ref).max()
    assert err <= 1e-6, f"largest state difference {err:.3e}"


def test_every_parameter_of_a_chair_is_checked_at_initialisation(chairs, capfd):
    """four_wheel: each parameter with a bound (its component's metadata), set just outside its range, each
    castor's r_c >= r_w, load shares that do not sum to 1, an integrator_step below 1e-6 s: each refused
    by fmi2ExitInitializationMode with fmi2Error and a message naming it, its value and the range."""
    from castor_casadi.fmu import fmu_spec
    chair, fmu = chairs["four_wheel"]
    s = fmu_spec(chair)
    checked = 0
    with slaves(fmu) as (_, vr, make):
        for q in s.parameters:
            r = s.ranges[q.name]
            for bound, side, opened in ((r["lo"], -1, r["lo_open"]), (r["hi"], 1, r["hi_open"])):
                if not math.isfinite(bound):
                    continue
                bad = bound if opened else bound + side * 1e-3 * max(1.0, abs(bound))
                message = initialisation_error(make, vr, capfd, {q.name: bad}, name=q.name)
                assert f"{q.name} = {bad:g} is outside the allowed range {parameters.range_text(r)}" in message
                checked += 1
        assert checked >= 40
        assert "f2.r_c = 0.095 is outside the allowed range [0, f2.r_w) = [0, 0.095)" in \
            initialisation_error(make, vr, capfd, {"f2.r_c": 0.095})
        assert "the load shares (f1.share ... r2.share) sum to 1.03333333333; allowed: 1 within 1e-09" in \
            initialisation_error(make, vr, capfd, {"f1.share": 0.2})
        assert "integrator_step = 1e-20 is outside the allowed range [1e-06, inf)" in \
            initialisation_error(make, vr, capfd, {"integrator_step": 1e-20})
        # moving load between castors keeps the sum: accepted, and the castors' loads follow
        slave = make("moved")
        slave.instantiate()
        slave.setReal([vr["f1.share"], vr["f2.share"]], [0.25, 1 / 12])
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        assert slave.getReal([vr["f1.F_n"], vr["f2.F_n"]]) == pytest.approx([250.0, 1000 / 12], rel=1e-12)
        slave.freeInstance()


@pytest.mark.compiler
@pytest.mark.parametrize("name", CHAIRS)
def test_the_wrapper_compiles_strictly_for_every_chair(chairs, tmp_path, name):
    """castor_fmi2.c, the one wrapper, with each chair's layout header (shares mode has a load-share check,
    springs mode none): plain C99 under -Wall -Wextra -Werror -pedantic."""
    with zipfile.ZipFile(chairs[name][1]) as z:
        z.extractall(tmp_path)
    done = subprocess.run(["gcc", "-std=c99", "-Wall", "-Wextra", "-Werror", "-pedantic", "-c",
                           str(tmp_path / "sources" / "castor_fmi2.c"), "-o", str(tmp_path / "w.o")],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


def test_the_thesis_chair_as_a_chair_and_as_the_thesis_fmu():
    """`fmu --chair thesis` is a chair's FMU (castor_thesis: the chair's p layout, f1.phi_x, per-castor
    outputs f1.F_n); `fmu` alone stays the thesis FMU castor_wheelchair on the legacy p (phi_x, F_n)."""
    from castor_casadi.fmu import fmu_spec, variables
    chair = {v.name: v for v in variables("thesis")}
    legacy = {v.name: v for v in variables()}
    assert fmu_spec("thesis").identifier == "castor_thesis" and fmu_spec().identifier == "castor_wheelchair"
    assert {"f1.phi_x", "f1.F_n", "f1.F_l", "delta", "r1.share"} <= set(chair) and "phi_x" not in chair
    assert {"phi_x", "F_n", "F_l", "delta", "P_f"} <= set(legacy) and "f1.phi_x" not in legacy
    assert chair["f1.phi_x"].start == legacy["phi_x"].start and chair["f1.share"].start == legacy["P_f"].start
    assert len(chair) == len(legacy) + 7     # r1/r2 a, b, r, share and f1.c_delta beside the legacy a_f1, ...


def test_the_fmu_command_refuses_a_bad_chair_in_one_line(tmp_path, capsys):
    import dataclasses

    from castor_casadi.cli import main
    clash = tmp_path / "clash.toml"                    # its FMU would be named as the thesis FMU
    dataclasses.replace(builtin("four_wheel"), name="wheelchair").save_toml(clash)
    out = tmp_path / "out"
    for args, text in ((["--chair", "no_such_chair"], "no_such_chair"),
                       (["--chair", "four_wheel", "--set", "f1.r_w=0"], "f1.r_w = 0"),
                       (["--chair", "four_wheel", "--config", "x.toml"], "give one"),
                       (["--chair", str(clash)], "gives the FMU identifier castor_wheelchair")):
        assert main(["fmu", *args, "--out", str(out)]) == 2, args
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and err.startswith("castor-casadi fmu: error:") and text in err, err
        assert not out.exists()


def test_the_command_gives_the_start_values_of_set_and_surface(monkeypatch, tmp_path, capsys):
    """`fmu --chair NAME --surface S --set NAME.PARAM=V` builds the FMU of that chair on that floor with that
    value (the design handed to build_fmu; its variables start there); without --chair the thesis FMU's."""
    import castor_casadi.fmu
    from castor_casadi.cli import main
    from castor_casadi.fmu import variables
    from castor_casadi.parameters import Parameters
    seen = []
    monkeypatch.setattr(castor_casadi.fmu, "build_fmu", lambda out, design: seen.append(design) or tmp_path / "x")
    assert main(["fmu", "--chair", "four_wheel", "--surface", "carpet", "--set", "f2.phi_x=0.03",
                 "--out", str(tmp_path)]) == 0
    assert main(["fmu", "--set", "phi_x=0.1", "--out", str(tmp_path)]) == 0
    assert capsys.readouterr().out == f"wrote {tmp_path / 'x'}\n" * 2
    chair, thesis = seen
    assert chair == builtin("four_wheel").on("carpet").with_(**{"f2.phi_x": 0.03})
    assert thesis == Parameters().with_(phi_x=0.1)
    start = {v.name: v.start for v in variables(chair)}
    assert start["f2.phi_x"] == 0.03 and start["f_rf"] == parameters.SURFACES["carpet"]["f_rf"]
    assert start["f1.phi_x"] == builtin("four_wheel").castors[0].phi_x
