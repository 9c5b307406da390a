"""FMI 3.0 export (issue 30): small models of ``tests/models/ExporterTests`` as FMI 3.0 FMUs,
checked the way an integrator checks them, against their FMI 2.0 twins.

Each model is exported as FMI 2.0 and as FMI 3.0 from the same model code.  The FMI 3.0 FMU
must pass the FMI 3.0 XSD (fmpy's copy of the standard's schema) and fmpy's validation, run in
fmpy (Model Exchange and Co-Simulation, the latter also with Event Mode and early return) and
in fmusim (``../shared/tools/fmi-importers``; skipped where absent), and give its twin's
trajectories: within 1e-9 relative in Model Exchange, within the run's tolerance in
Co-Simulation.  Clocks (``sample()``) are driven by ``tests/fmi3_clocks.py``; importers that do
not activate them are refused.  The state machine, value references across types, arrays,
enumerations and FMU states are checked on the C API through fmpy's FMI 3.0 wrappers.  The
closed loops of ``exports.toml`` are in ``tests/test_fmi3_library.py`` (slow tier).
"""

from __future__ import annotations

import shutil
import subprocess
import zipfile
from concurrent.futures import ThreadPoolExecutor
from functools import cache
from pathlib import Path

import lxml.etree as ET
import numpy as np
import pytest
import fmpy
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Model, FMU3Slave
from fmpy.validation import validate_fmu

from fmuexport.backend.compiler import LINUX64
from fmuexport.backend.fmu import generate, write_fmu
from fmuexport.errors import ExportError
from fmuexport.export import export_fmu, read_model
from tests.fmi3_clocks import simulate_clocked

ROOT = Path(__file__).resolve().parents[1]
MODELS = ROOT / "tests" / "models" / "ExporterTests"
USER_MODELS = ROOT / "tests" / "models" / "UserModels"
SCHEMA = Path(fmpy.__file__).parent / "schema" / "fmi3"
FMUSIM = ROOT.parent / "shared" / "tools" / "fmi-importers" / "bin" / "fmusim"

#: model -> the variables compared with the twin (scalars in both FMUs)
CASES = {
    "BouncingBall": ["h", "v", "bounces", "tBounce"],
    "ArrayModel": ["x[1]", "x[2]", "x[3]", "y"],
    "Thermostat": ["T", "on", "switches", "switchedOn", "TStart", "hot"],
    "FirstOrder": ["x", "y"],
    "SampledIntegrator": ["y", "hold", "ticks"],
}
CLOCKED = {"SampledIntegrator"}
#: the cases also exported as FMI 2.0 (FirstOrder, as FMI 3.0 only, serves the C API's tests)
TWINS = ["BouncingBall", "ArrayModel", "Thermostat", "SampledIntegrator"]


@pytest.fixture(scope="module")
def fmus(tmp_path_factory) -> dict[tuple[str, int], Path]:
    """(model, FMI version) -> the FMU: every case as FMI 3.0, the twins also as FMI 2.0, from one
    reading of the model (the back end's generate and write_fmu, as export_fmu runs them; one
    FMU by the command line), and an enumeration model; compiled two at a time."""
    from fmuexport.__main__ import main

    out = tmp_path_factory.mktemp("fmi3")
    jobs = [(MODELS, f"ExporterTests.{name}", (2, 3) if name in TWINS else (3,)) for name in CASES]
    jobs.append((USER_MODELS, "UserModels.BooleanEnumParameter", (3,)))
    work = []
    for library, class_name, versions in jobs:
        model = read_model([library], class_name)
        name = class_name.rsplit(".", 1)[-1]
        for version in versions:
            if (name, version) != ("SampledIntegrator", 3):   # that one by the command line, below
                work.append(((name, version), generate(model, name, fmi_version=version),
                             out / f"v{version}" / f"{name}.fmu"))
    # linux64 only, whatever HEXLOW_PLATFORMS asks for: the tests run the x86_64-linux binaries
    with ThreadPoolExecutor(max_workers=2) as pool:   # each compile is a child process
        paths = list(pool.map(lambda job: write_fmu(job[1], job[2], (LINUX64,)), work))
    built = {key: path for (key, _, _), path in zip(work, paths)}
    assert main(["export", str(MODELS), "--class", "ExporterTests.SampledIntegrator", "--out",
                 str(out / "v3"), "--fmi-version", "3", "--platforms", "linux64"]) == 0
    built["SampledIntegrator", 3] = out / "v3" / "SampledIntegrator.fmu"
    return built


@cache
def _schema(name: str) -> ET.XMLSchema:
    return ET.XMLSchema(ET.parse(str(SCHEMA / name)))


def _xml(fmu: Path, member: str = "modelDescription.xml") -> ET._Element:
    with zipfile.ZipFile(fmu) as z:
        return ET.fromstring(z.read(member))


def _on_grid(result, names, grid):
    """The values at each time of ``grid`` (the last row there: after the events); an event
    located a picosecond after a grid point is not at it."""
    rows = [np.nonzero(np.abs(result["time"] - t) <= 1e-14 * max(1.0, abs(t)))[0][-1] for t in grid]
    return {n: np.asarray(result[n], dtype=float)[rows] for n in names}


# ---------------------------------------------------------------------------------------------
# The FMU as a file


@pytest.mark.parametrize("name", [*CASES, "BooleanEnumParameter"])
def test_model_and_build_descriptions_pass_the_fmi3_schema(fmus, name):
    fmu = fmus[name, 3]
    for member, schema in (("modelDescription.xml", "fmi3ModelDescription.xsd"),
                           ("sources/buildDescription.xml", "fmi3BuildDescription.xsd")):
        xsd = _schema(schema)
        assert xsd.validate(_xml(fmu, member)), (member, str(xsd.error_log))
    assert validate_fmu(str(fmu)) == []
    assert read_model_description(str(fmu)).fmiVersion == "3.0"


def test_the_fmu_holds_binaries_sources_and_the_same_model_code(fmus):
    fmu3, fmu2 = fmus["Thermostat", 3], fmus["Thermostat", 2]
    with zipfile.ZipFile(fmu3) as z3, zipfile.ZipFile(fmu2) as z2:
        names = set(z3.namelist())
        assert {"modelDescription.xml", "binaries/x86_64-linux/Thermostat.so", "documentation/index.html",
                "sources/buildDescription.xml", "sources/fmi3Functions.c", "sources/cosimulation.c",
                "sources/model.c", "sources/fmi3Variables.c", "sources/config.h", "sources/model.h",
                "sources/fmiTypes.h", "sources/fmi3Variables.h"} <= names
        assert not any(n.startswith("binaries/linux64") for n in names)
        assert "sources/fmi2Functions.c" not in names
        # the same model code: model.c byte for byte, config.h but for the token
        assert z3.read("sources/model.c") == z2.read("sources/model.c")
        c3, c2 = (z.read("sources/config.h").decode().splitlines() for z in (z3, z2))
        differ = [(a, b) for a, b in zip(c3, c2) if a != b]
        assert len(c3) == len(c2) and [a.split()[1] for a, _ in differ] == ["INSTANTIATION_TOKEN"]
        for name in ("cosimulation.c", "cosimulation.h", "model.h"):
            assert z3.read(f"sources/{name}") == z2.read(f"sources/{name}")
    assert f'#define INSTANTIATION_TOKEN "{_xml(fmu3).get("instantiationToken")}"' in c3
    build = _xml(fmu3, "sources/buildDescription.xml")
    sources = [f.get("name") for f in build.iter("SourceFile")]
    assert sources == ["fmi3Functions.c", "cosimulation.c", "model.c", "fmi3Variables.c"]
    assert [(d.get("name"), d.get("value")) for d in build.iter("PreprocessorDefinition")] == [("FMI_VERSION", "3")]


def test_the_binary_exports_the_fmi3_api_and_nothing_else(fmus, tmp_path):
    unzipped = Path(extract(str(fmus["BouncingBall", 3]), unzipdir=str(tmp_path / "u")))
    binary = unzipped / "binaries" / "x86_64-linux" / "BouncingBall.so"
    symbols = subprocess.run(["nm", "-D", "--defined-only", str(binary)], capture_output=True, text=True,
                             check=True).stdout.split()
    exported = sorted(s for s in symbols if s.startswith("fmi"))
    header = (Path(fmpy.__file__).parent / "c-code" / "fmi3Functions.h").read_text()
    api = sorted({line.split()[2].rstrip(";") for line in header.splitlines() if line.startswith("FMI3_Export")})
    assert exported == api and len(api) == 75   # every function of the FMI 3.0 API
    assert not [s for s in symbols if s.startswith(("hexlow", "model", "fmi2"))]


def test_value_references_types_arrays_and_structure(fmus):
    md = _xml(fmus["ArrayModel", 3])
    variables = list(md.find("ModelVariables"))
    vrs = [int(v.get("valueReference")) for v in variables]
    assert vrs == list(range(len(vrs)))   # unique across types, from 0
    time = variables[0]
    assert (time.tag, time.get("name"), time.get("causality"), time.get("start")) == (
        "Float64", "time", "independent", None)
    by_name = {v.get("name"): v for v in variables}
    # arrays where the model has them; the states and their derivatives stay scalars
    assert [d.get("start") for d in by_name["A"].iter("Dimension")] == ["3", "3"]
    assert by_name["A"].get("start") == "-1 2 0 -2 -1 0 0 0 -3"
    assert [d.get("start") for d in by_name["Ax"].iter("Dimension")] == ["3"]
    assert {"x[1]", "x[2]", "x[3]", "der_x[1]"} <= set(by_name) and "x" not in by_name
    assert by_name["der_x[2]"].get("derivative") == by_name["x[2]"].get("valueReference")
    structure = md.find("ModelStructure")
    md2 = read_model_description(str(fmus["ArrayModel", 2]))
    derivatives = [int(e.get("valueReference")) for e in structure.iter("ContinuousStateDerivative")]
    assert [variables[k].get("name") for k in derivatives] == [d.variable.name for d in md2.derivatives]
    # dependencies in FMI 3.0's knowns: the states and the parameters A, b, u
    assert structure.find("ContinuousStateDerivative").get("dependencies") == " ".join(
        by_name[n].get("valueReference") for n in ("A", "b", "u", "x[1]", "x[2]", "x[3]"))
    assert [e.get("valueReference") for e in structure.iter("Output")] == [by_name["y"].get("valueReference")]


def test_types_enumerations_event_indicators_and_clocks(fmus):
    md = _xml(fmus["BooleanEnumParameter", 3])
    mode = next(v for v in md.find("ModelVariables") if v.get("name") == "mode")
    assert (mode.tag, mode.get("declaredType"), mode.get("start")) == ("Enumeration", "UserModels.Blocks.Mode", "2")
    items = [(i.get("name"), i.get("value")) for i in md.find("TypeDefinitions/EnumerationType").iter("Item")]
    assert items == [("Slow", "1"), ("Fast", "2")]
    thermostat = _xml(fmus["Thermostat", 3])
    tags = {v.get("name"): v.tag for v in thermostat.find("ModelVariables")}
    assert (tags["T"], tags["switches"], tags["on"]) == ("Float64", "Int32", "Boolean")
    indicators = list(thermostat.find("ModelStructure").iter("EventIndicator"))
    assert len(indicators) == read_model_description(str(fmus["Thermostat", 2])).numberOfEventIndicators > 0
    names = {v.get("valueReference"): v for v in thermostat.find("ModelVariables")}
    assert all(names[e.get("valueReference")].get("name").startswith("_eventIndicator[") for e in indicators)
    clocks = [v for v in _xml(fmus["SampledIntegrator", 3]).find("ModelVariables") if v.tag == "Clock"]
    assert [(c.get("causality"), c.get("intervalVariability"), c.get("description")) for c in clocks] == [
        ("input", "fixed", "sample(0.0, T)")]
    co = _xml(fmus["BouncingBall", 3]).find("CoSimulation")
    assert (co.get("hasEventMode"), co.get("mightReturnEarlyFromDoStep")) == ("true", "true")


# ---------------------------------------------------------------------------------------------
# Runs against the FMI 2.0 twin


@pytest.mark.parametrize("name", [n for n in TWINS if n not in CLOCKED])
def test_fmpy_runs_give_the_fmi2_twins_trajectories(fmus, name):
    names = CASES[name]
    md = read_model_description(str(fmus[name, 2]))
    step = float(md.defaultExperiment.stepSize)
    for kind, options in (("ModelExchange", dict(relative_tolerance=1e-8)), ("CoSimulation", {})):
        r2 = simulate_fmu(str(fmus[name, 2]), fmi_type=kind, output=names, output_interval=step, **options)
        r3 = simulate_fmu(str(fmus[name, 3]), fmi_type=kind, output=names, output_interval=step, **options)
        assert len(r3) == len(r2) > 100
        np.testing.assert_array_equal(r3["time"], r2["time"])
        for n in names:   # 1e-9 relative in ME; CS: the same integrator on the same code
            np.testing.assert_allclose(r3[n], r2[n], rtol=1e-9, atol=1e-12, err_msg=f"{kind} {n}")
    # Co-Simulation with Event Mode and early return: at each event fmi3DoStep returns with
    # eventHandlingNeeded and fmpy iterates fmi3UpdateDiscreteStates; the grid's values agree with
    # the twin's within the experiment's tolerance
    tolerance = float(md.defaultExperiment.tolerance)
    r3 = simulate_fmu(str(fmus[name, 3]), fmi_type="CoSimulation", output=names, output_interval=step,
                      use_event_mode=True, early_return_allowed=True)
    b = _on_grid(r3, names, r2["time"])
    for n in names:
        np.testing.assert_allclose(b[n], r2[n], rtol=tolerance, atol=tolerance, err_msg=f"event mode {n}")


@pytest.mark.parametrize("event_mode", [True, False])
def test_early_return_stops_at_each_event(fmus, event_mode):
    """BouncingBall bounces at known times: with early return the steps end there, before the
    event with Event Mode (the importer handles it), after it without (the FMU did)."""
    r = simulate_fmu(str(fmus["BouncingBall", 3]), fmi_type="CoSimulation", output=["h", "bounces"],
                     use_event_mode=event_mode, early_return_allowed=True, output_interval=0.01)
    bounce_rows = np.nonzero(np.diff(r["bounces"]) > 0)[0] + 1
    off_grid = [t for t in r["time"][bounce_rows] if abs(t / 0.01 - round(t / 0.01)) > 1e-6]
    assert len(bounce_rows) >= 3 and len(off_grid) == len(bounce_rows)   # at the bounce, not at 0.01 s
    first = r["time"][bounce_rows[0]]
    assert abs(first - np.sqrt(2 / 9.81)) < 1e-8   # h(t) = 1 - g t^2 / 2 reaches 0
    twin = simulate_fmu(str(fmus["BouncingBall", 2]), fmi_type="CoSimulation", output=["h"], output_interval=0.01)
    np.testing.assert_allclose(_on_grid(r, ["h"], twin["time"])["h"], twin["h"], rtol=1e-8, atol=1e-8)


def _fmusim(fmu: Path, out: Path, *options: str) -> np.ndarray:
    if not FMUSIM.exists():
        pytest.skip(f"fmusim is not here ({FMUSIM}): it comes with ../shared/tools")
    run = subprocess.run([str(FMUSIM), *options, "--output-file", str(out), str(fmu)],
                         capture_output=True, text=True, timeout=120)
    if run.returncode != 0 and "error while loading shared libraries" in run.stderr:
        pytest.skip(f"fmusim cannot run here: {run.stderr.strip()} (../shared/tools/fmi-importers/setup.sh)")
    assert run.returncode == 0, run.stdout + run.stderr
    return np.genfromtxt(out, delimiter=",", names=True, dtype=float)


@pytest.mark.parametrize("name", ["BouncingBall", "Thermostat"])
def test_fmusim_runs_give_the_fmi2_twins_results(fmus, name, tmp_path):
    for options in (("--interface-type", "me", "--solver", "cvode"), ("--interface-type", "cs")):
        a = _fmusim(fmus[name, 2], tmp_path / "2.csv", *options)
        b = _fmusim(fmus[name, 3], tmp_path / "3.csv", *options)
        assert a.dtype.names == b.dtype.names and len(a) == len(b) > 10
        for n in a.dtype.names:
            np.testing.assert_allclose(b[n], a[n], rtol=1e-9, atol=1e-12, err_msg=f"{options} {n}")
    # with Event Mode and early return, the rows on the output grid
    b = _fmusim(fmus[name, 3], tmp_path / "3e.csv", "--interface-type", "cs", "--event-mode-used",
                "--early-return-allowed")
    assert len(b) >= len(a) and abs(b["time"][-1] - a["time"][-1]) < 1e-12


# ---------------------------------------------------------------------------------------------
# Clocks


@pytest.mark.parametrize("kind", ["ModelExchange", "CoSimulation"])
def test_clocks_driven_by_their_ticks_give_the_sampled_twins_results(fmus, kind, tmp_path):
    names = CASES["SampledIntegrator"]
    r3 = simulate_clocked(fmus["SampledIntegrator", 3], kind, 1.0, 0.01, names, tmp_path)
    r2 = simulate_fmu(str(fmus["SampledIntegrator", 2]), fmi_type=kind, output=names, output_interval=0.01)
    a = _on_grid(r2, names, [k * 0.01 for k in range(101)])
    for n in names:
        np.testing.assert_array_equal(r3[n], a[n], err_msg=n)
    assert r3["ticks"][-1] == 11   # the ticks at 0, 0.1, ..., 1


@pytest.mark.parametrize("options, message", [
    (dict(fmi_type="ModelExchange"), "was not activated"),
    (dict(fmi_type="CoSimulation"), "requires eventModeUsed"),
    (dict(fmi_type="CoSimulation", use_event_mode=True), "was not activated in this Event Mode"),
])
def test_an_importer_that_ignores_clocks_is_refused_not_answered_wrongly(fmus, options, message, capfd):
    # fmpy raises FMICallException, or Exception for a refused instantiation or CVode's failure
    with pytest.raises(Exception, match="failed with status 3|Failed to instantiate|CVode error"):
        simulate_fmu(str(fmus["SampledIntegrator", 3]), **options)
    assert message in capfd.readouterr().out


def test_the_new_front_end_gives_enumerations_their_fmi3_type(tmp_path):
    from fmuexport.backend.fmi3.variables import layout
    from fmuexport.export import read_model

    model = read_model([USER_MODELS], "UserModels.BooleanEnumParameter", frontend="new")
    mode = next(v for v in model.variables if v.name == "mode")
    assert (mode.enumeration.name, mode.enumeration.literals) == ("UserModels.Blocks.Mode", ("Slow", "Fast"))
    assert next(v for v in layout(model).variables if v.name == "mode").type == "Enumeration"


def test_sample_outside_a_when_condition_is_refused_for_fmi3(tmp_path):
    model = tmp_path / "SampleValue.mo"
    model.write_text("model SampleValue\n  Boolean b;\n  Real x(start = 0, fixed = true);\n"
                     "equation\n  b = sample(0, 0.1);\n  der(x) = if b then 1 else 0;\n"
                     "end SampleValue;\n")
    with pytest.raises(ExportError, match=r"sample\(\) in an equation: the FMI 3.0 export makes each"):
        export_fmu([model], "SampleValue", tmp_path, fmi_version=3)


# ---------------------------------------------------------------------------------------------
# The C API through fmpy's FMI 3.0 wrappers


class _Instance:
    """An FMI 3.0 instance with its log kept (``messages``)."""

    def __init__(self, fmu: Path, kind: str, work: Path, **instantiate):
        self.md = read_model_description(str(fmu))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        unzipped = extract(str(fmu), unzipdir=str(work))
        element = self.md.coSimulation if kind == "CoSimulation" else self.md.modelExchange
        cls = FMU3Slave if kind == "CoSimulation" else FMU3Model
        self.fmu = cls(guid=self.md.guid, unzipDirectory=unzipped, modelIdentifier=element.modelIdentifier,
                       instanceName="test")
        self.messages: list[str] = []

        def log(environment, status, category, message):
            self.messages.append(message.decode())

        self.fmu.instantiate(logMessage=log, **instantiate)

    def fails(self, call, *args) -> str:
        """The call returns fmi3Error; its log message."""
        before = len(self.messages)
        with pytest.raises(FMICallException) as raised:
            call(*args)
        assert raised.value.status == 3
        return " ".join(self.messages[before:])


def test_illegal_call_sequences_and_bad_arguments_are_errors_with_a_message(fmus, tmp_path):
    cs = _Instance(fmus["FirstOrder", 3], "CoSimulation", tmp_path / "cs")
    f = cs.fmu
    assert "illegal call sequence: called in state Instantiated" in cs.fails(f.doStep, 0.0, 0.1)
    assert "not available for a CoSimulation instance" in cs.fails(f.fmi3EnterContinuousTimeMode, f.component)
    f.enterInitializationMode(startTime=0.0, stopTime=1.0)
    f.exitInitializationMode()
    assert "eventModeUsed = fmi3False" in cs.fails(f.enterEventMode)
    assert "called in state StepMode" in cs.fails(f.updateDiscreteStates)
    assert "value reference 99 is out of range" in cs.fails(f.getFloat64, [99])
    assert "is a Float64 variable, not Int32" in cs.fails(f.getInt32, [cs.vr["x"]])
    assert "nValues = 2, but the 1 value reference(s) have 1 value(s)" in cs.fails(f.getFloat64, [cs.vr["x"]], 2)
    y, u, T = cs.vr["y"], cs.vr["u"], cs.vr["T"]
    assert f"cannot set y (value reference {y}, causality output" in cs.fails(f.setFloat64, [y], [1.0])
    assert f"cannot set T (value reference {T}, causality parameter, variability fixed) in state StepMode" in cs.fails(
        f.setFloat64, [T], [1.0])
    assert "cannot set time (value reference 0): it is the independent variable" in cs.fails(
        f.setFloat64, [0], [1.0])
    assert f"u (value reference {u}) = inf is not finite" in cs.fails(f.setFloat64, [u], [float("inf")])
    assert "communicationStepSize = -0.1 must be positive" in cs.fails(f.doStep, 0.0, -0.1)
    assert "currentCommunicationPoint = 0.5 differs from the FMU's time t = 0" in cs.fails(f.doStep, 0.5, 0.1)
    assert "goes beyond stopTime = 1" in cs.fails(f.doStep, 0.0, 2.0)
    assert "providesDirectionalDerivatives is false" in cs.fails(
        f.getDirectionalDerivative, [cs.vr["y"]], [cs.vr["u"]], [1.0])
    f.doStep(0.0, 0.1)   # a refused call changed nothing
    assert f.getFloat64([0])[0] == pytest.approx(0.1, abs=1e-15)
    f.terminate()
    f.freeInstance()
    # a CS instance with Event Mode must handle the event its step returned at
    ball = _Instance(fmus["BouncingBall", 3], "CoSimulation", tmp_path / "ball", eventModeUsed=True,
                     earlyReturnAllowed=True)
    b = ball.fmu
    b.enterInitializationMode(startTime=0.0, stopTime=3.0)
    b.exitInitializationMode()
    assert "not converged" not in " ".join(ball.messages)
    while b.updateDiscreteStates()[0]:
        pass
    b.enterStepMode()
    event, terminate, early, reached = b.doStep(0.0, 1.0)
    assert event and early and reached == pytest.approx(np.sqrt(2 / 9.81), abs=1e-9)
    assert "(eventHandlingNeeded = fmi3True) was not handled" in ball.fails(b.doStep, reached, 0.1)
    b.freeInstance()
    # Model Exchange: leaving Event Mode before the event iteration converged
    me = _Instance(fmus["Thermostat", 3], "ModelExchange", tmp_path / "me")
    me.fmu.enterInitializationMode(startTime=0.0)
    me.fmu.exitInitializationMode()
    assert "the event iteration at t = 0 has not converged" in me.fails(me.fmu.enterContinuousTimeMode)
    me.fmu.freeInstance()


def test_arrays_and_enumerations_are_got_and_set_as_fmi3_types(fmus, tmp_path):
    cs = _Instance(fmus["ArrayModel", 3], "CoSimulation", tmp_path / "a")
    f, A = cs.fmu, cs.vr["A"]
    assert f.getFloat64([A], 9) == [-1.0, 2.0, 0.0, -2.0, -1.0, 0.0, 0.0, 0.0, -3.0]
    f.setFloat64([A], [-2.0, 0.0, 0.0, 0.0, -2.0, 0.0, 0.0, 0.0, -2.0])   # row-major
    f.enterInitializationMode(startTime=0.0, stopTime=1.0)
    f.exitInitializationMode()
    f.doStep(0.0, 1.0)
    x = f.getFloat64([cs.vr["x[1]"], cs.vr["x[2]"], cs.vr["x[3]"]])
    # x' = -2 x + b u with b = (0, 1, 1), u = 0.5, x(0) = 1: x1 = e^-2, x2 = x3 = e^-2 + (1 - e^-2)/4
    decay = np.exp(-2.0)
    np.testing.assert_allclose(x, [decay, decay + (1 - decay) / 4, decay + (1 - decay) / 4], rtol=1e-5)
    assert len(f.getFloat64([cs.vr["Ax"], cs.vr["y"]], 4)) == 4
    f.freeInstance()
    enum = _Instance(fmus["BooleanEnumParameter", 3], "CoSimulation", tmp_path / "e")
    g, mode = enum.fmu, enum.vr["mode"]
    assert g.getInt64([mode]) == [2]
    assert "is an Enumeration variable, not Int32 (an Enumeration is got and set as Int64)" in enum.fails(
        g.getInt32, [mode])
    assert f"mode (value reference {mode}) = 3 is outside [1, 2]" in enum.fails(g.setInt64, [mode], [3])
    g.setInt64([mode], [1])   # Slow: der(x) = -x
    g.enterInitializationMode(tolerance=1e-10, startTime=0.0, stopTime=1.0)
    g.exitInitializationMode()
    g.doStep(0.0, 1.0)
    assert g.getFloat64([enum.vr["x"]])[0] == pytest.approx(np.exp(-1), rel=1e-5)
    g.freeInstance()


def test_fmu_states_and_reset_reproduce_the_run(fmus, tmp_path):
    cs = _Instance(fmus["BouncingBall", 3], "CoSimulation", tmp_path / "s")
    f, h = cs.fmu, cs.vr["h"]
    f.enterInitializationMode(startTime=0.0, stopTime=3.0)
    f.exitInitializationMode()
    f.doStep(0.0, 0.3)
    state = f.getFMUState()
    serialized = f.serializeFMUState(state)
    for k in range(10):
        f.doStep(0.3 + 0.1 * k, 0.1)
    after = f.getFloat64([h, cs.vr["v"]]) + f.getInt32([cs.vr["bounces"]])
    f.setFMUState(state)
    for k in range(10):
        f.doStep(0.3 + 0.1 * k, 0.1)
    assert f.getFloat64([h, cs.vr["v"]]) + f.getInt32([cs.vr["bounces"]]) == after
    restored = f.deserializeFMUState(serialized)
    f.setFMUState(restored)
    assert f.getFloat64([0])[0] == 0.3
    for k in range(10):
        f.doStep(0.3 + 0.1 * k, 0.1)
    assert f.getFloat64([h, cs.vr["v"]]) + f.getInt32([cs.vr["bounces"]]) == after
    assert after[2] == 2   # bounces at 0.4515 s and 1.174 s
    f.freeFMUState(state)
    f.freeFMUState(restored)
    f.reset()
    assert f.getFloat64([h]) == [1.0]   # start values, readable in Instantiated
    f.freeInstance()


def test_source_fmus_link_into_one_binary_with_fmi3_function_prefix(fmus, tmp_path):
    """FMI3_FUNCTION_PREFIX prefixes every external name (the FMI 3.0 API's, the framework's and
    the model's), so that two source FMUs build into one executable."""
    objects = []
    for prefix, name in (("A_", "FirstOrder"), ("B_", "ArrayModel")):
        src = Path(extract(str(fmus[name, 3]), unzipdir=str(tmp_path / name))) / "sources"
        for c in ("fmi3Functions.c", "cosimulation.c", "model.c", "fmi3Variables.c"):
            obj = tmp_path / f"{prefix}{c}.o"
            subprocess.run(["cc", "-std=c99", "-c", "-Wall", "-Wextra", "-Werror", "-DFMI_VERSION=3",
                            f"-DFMI3_FUNCTION_PREFIX={prefix}", f"-I{Path(fmpy.__file__).parent / 'c-code'}",
                            f"-I{src}", str(src / c), "-o", str(obj)], check=True)
            objects.append(str(obj))
    driver = tmp_path / "driver.c"
    driver.write_text('#include <stdio.h>\nconst char *A_fmi3GetVersion(void);\nconst char *B_fmi3GetVersion(void);\n'
                      'int main(void) { printf("%s %s\\n", A_fmi3GetVersion(), B_fmi3GetVersion()); return 0; }\n')
    link = subprocess.run(["cc", str(driver), *objects, "-lm", "-o", str(tmp_path / "both")],
                          capture_output=True, text=True)
    assert link.returncode == 0, link.stderr   # a shared external name would be a duplicate symbol
    assert subprocess.run([str(tmp_path / "both")], capture_output=True, text=True).stdout == "3.0 3.0\n"


@pytest.mark.slow   # cmake: about 5 s
def test_fmpy_rebuilds_the_binary_from_the_build_description(fmus, tmp_path):
    """``fmpy.build.build_platform_binary`` (``python -m fmpy compile``) reads
    ``sources/buildDescription.xml`` (the C files, ``FMI_VERSION=3``) and builds with cmake; the
    rebuilt FMU runs as the exported one."""
    if shutil.which("cmake") is None:
        pytest.skip("cmake is not installed (fmpy's builder needs it)")
    from fmpy.build import build_platform_binary

    unzipped = Path(extract(str(fmus["BouncingBall", 3]), unzipdir=str(tmp_path / "u")))
    shutil.rmtree(unzipped / "binaries")
    (tmp_path / "build").mkdir()
    build_platform_binary(unzipped, build_dir=tmp_path / "build")
    assert (unzipped / "binaries" / "x86_64-linux" / "BouncingBall.so").is_file()
    rebuilt = Path(shutil.make_archive(str(tmp_path / "rebuilt"), "zip", unzipped)).rename(tmp_path / "r.fmu")
    a = simulate_fmu(str(fmus["BouncingBall", 3]), fmi_type="CoSimulation", output=["h", "v"])
    b = simulate_fmu(str(rebuilt), fmi_type="CoSimulation", output=["h", "v"])
    np.testing.assert_allclose(b["h"], a["h"], rtol=1e-12, atol=1e-12)


def test_command_line_exports_fmi3(fmus, tmp_path, capsys):
    """The fixture exported SampledIntegrator with ``export --fmi-version 3``; omc writes FMI 2.0
    only."""
    from fmuexport.__main__ import main

    assert read_model_description(str(fmus["SampledIntegrator", 3])).fmiVersion == "3.0"
    assert main(["build", "--exporter", "omc", "--fmi-version", "3", "--out", str(tmp_path)]) == 2
    assert "--exporter omc builds FMI 2.0 FMUs only" in capsys.readouterr().err
