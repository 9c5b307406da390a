"""The master for FMUs we did not write (issue 20) and SSP packages run as they come (issue 18 item 2).

The project's own FMUs (tests/models/HarnessTests, exported here) exercise units, start values,
Integer and Boolean signals, the Gauss-Seidel order of a chain, the experiment's precedence,
packages, validation and Model Exchange.  Our exporter writes no Enumeration or String variable
(the front end refuses Strings, enumerations become Integers) and has no ``terminate()``, so those
parts use the FMI 2.0 Reference FMUs in ../shared/tools/reference-fmus and skip where they are absent.
"""

from __future__ import annotations

import json
import math
import shutil
import zipfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from fmuexport.export import export_fmu
from pyharness.cli import main
from pyharness.errors import BAD_INPUT
from pyharness.runner import prepare, run_scenario
from pyharness.scenario import load_scenario

ROOT = Path(__file__).resolve().parents[1]
MODELS = ROOT / "tests" / "models" / "HarnessTests"
REFERENCE_FMUS = ROOT.parent / "shared" / "tools" / "reference-fmus"
SSD = ('<?xml version="1.0" encoding="UTF-8"?>\n'
       '<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" '
       'xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" '
       'xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" '
       'xmlns:ssm="http://ssp-standard.org/SSP1/SystemStructureParameterMapping" version="1.0" name="T">\n'
       '{experiment}<ssd:System name="T"><ssd:Elements>{elements}</ssd:Elements>'
       '<ssd:Connections>{connections}</ssd:Connections></ssd:System>\n'
       '</ssd:SystemStructureDescription>\n')


def component(name: str, source: str, inner: str = "", **attributes: str) -> str:
    extra = "".join(f' {k}="{v}"' for k, v in attributes.items())
    return f'<ssd:Component name="{name}" source="{source}"{extra}>{inner}</ssd:Component>'


def connection(start: str, end: str, inner: str = "") -> str:
    (a, x), (b, y) = start.split(".", 1), end.split(".", 1)
    return (f'<ssd:Connection startElement="{a}" startConnector="{x}" endElement="{b}" '
            f'endConnector="{y}">{inner}</ssd:Connection>')


def write_ssd(path: Path, elements: list[str], connections: list[str] = (), experiment: str = "") -> Path:
    path.write_text(SSD.format(elements="".join(elements), connections="".join(connections),
                               experiment=experiment))
    return path


def scenario_file(path: Path, system: str, text: str = "") -> Path:
    path.write_text(f'system = "{system}"\n{text}')
    return path


@pytest.fixture(scope="module")
def own(tmp_path_factory) -> Path:
    """HarnessTests.Ball and .Pass as FMUs, in one directory the tests write their systems into."""
    out = tmp_path_factory.mktemp("harness-fmus")
    for name in ("Ball", "Pass"):
        export_fmu([MODELS], f"HarnessTests.{name}", out)
    return out


def frame(out: Path) -> pd.DataFrame:
    return pd.read_csv(out / "results.csv")


def run_json(out: Path) -> dict:
    return json.loads((out / "run.json").read_text())


# -- units by the SSP rule -----------------------------------------------------------------


def test_a_unitless_input_takes_any_unit_with_a_note(own, tmp_path):
    shutil.copytree(own, tmp_path, dirs_exist_ok=True)
    write_ssd(tmp_path / "s.ssd", [component("ball", "Ball.fmu"), component("p", "Pass.fmu")],
              [connection("ball.h", "p.u")])
    toml = scenario_file(tmp_path / "s.toml", "s.ssd", "[run]\nstop_time = 0.5\nstep = 0.01\n")
    assert main(["run", str(toml), "--out", str(tmp_path / "out"), "--quiet"]) == 0
    notes = run_json(tmp_path / "out")["warnings"]
    assert any("ball.h -> p.u joins unit 'm' to a connector without a unit" in n for n in notes)


def test_two_declared_units_need_a_transformation_an_identity_one_will_do(own, tmp_path):
    shutil.copytree(own, tmp_path, dirs_exist_ok=True)
    # the connector of p.u declares km where the FMU declares nothing: the declared unit counts
    unit = ('<ssd:Connectors><ssd:Connector name="u" kind="input"><ssc:Real unit="km"/></ssd:Connector>'
            '</ssd:Connectors>')
    write_ssd(tmp_path / "bad.ssd", [component("ball", "Ball.fmu"), component("p", "Pass.fmu", unit)],
              [connection("ball.h", "p.u")])
    with pytest.raises(BAD_INPUT, match="joins unit 'm' to 'km'; declare a LinearTransformation"):
        prepare(load_scenario(tmp_path / "bad.ssd"))
    identity = '<ssc:LinearTransformation factor="1" offset="0"/>'
    write_ssd(tmp_path / "ok.ssd", [component("ball", "Ball.fmu"), component("p", "Pass.fmu", unit)],
              [connection("ball.h", "p.u", identity)])
    result = run_scenario(load_scenario(tmp_path / "ok.ssd"))
    assert result.ok
    assert np.array_equal(result.frame["p.y"], result.frame["ball.h"])
    kilo = '<ssc:LinearTransformation factor="0.001" offset="0"/>'
    write_ssd(tmp_path / "km.ssd", [component("ball", "Ball.fmu"), component("p", "Pass.fmu", unit)],
              [connection("ball.h", "p.u", kilo)])
    result = run_scenario(load_scenario(tmp_path / "km.ssd"))
    assert np.allclose(result.frame["p.y"], 1e-3 * result.frame["ball.h"], rtol=1e-15, atol=0)


# -- start values, types, order --------------------------------------------------------------


def test_a_state_start_value_is_set_by_set_and_by_a_binding(own, tmp_path):
    shutil.copytree(own, tmp_path, dirs_exist_ok=True)
    write_ssd(tmp_path / "b.ssd", [component("ball", "Ball.fmu")])
    toml = scenario_file(tmp_path / "b.toml", "b.ssd", "[run]\nstop_time = 0.1\nstep = 0.01\n")
    assert main(["run", str(toml), "--out", str(tmp_path / "o"), "--quiet", "--set", "ball.h=2.0"]) == 0
    h = frame(tmp_path / "o")["ball.h"]
    assert h.iloc[0] == 2.0 and h.iloc[-1] == pytest.approx(2.0 - 9.81 * 0.1 ** 2 / 2, abs=1e-9)
    binding = ('<ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>'
               '<ssv:ParameterSet version="1.0" name="p"><ssv:Parameters><ssv:Parameter name="h">'
               '<ssv:Real value="3"/></ssv:Parameter></ssv:Parameters></ssv:ParameterSet>'
               '</ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>')
    write_ssd(tmp_path / "c.ssd", [component("ball", "Ball.fmu", binding)])
    assert run_scenario(load_scenario(tmp_path / "c.ssd")).frame["ball.h"].iloc[0] == 3.0
    # a calculated variable is not settable, and the message says why
    with pytest.raises(BAD_INPUT, match="ball.rising.* initial=.calculated.*FMI 2.0 sets only"):
        prepare(load_scenario(tmp_path / "b.ssd").with_overrides(["ball.rising=true"]))


@pytest.mark.parametrize("engine", ["compiled", "python"])
def test_a_chain_steps_every_receiver_after_its_source_sinks_last(own, tmp_path, engine):
    """ball -> p1 -> p2, declared sink first: every Pass sees its source's value of the same step;
    Integer and Boolean signals travel with the Reals."""
    shutil.copytree(own, tmp_path, dirs_exist_ok=True)
    write_ssd(tmp_path / "chain.ssd",
              [component("p2", "Pass.fmu"), component("p1", "Pass.fmu"), component("ball", "Ball.fmu")],
              [connection("ball.h", "p1.u"), connection("ball.bounces", "p1.k"),
               connection("ball.rising", "p1.b"), connection("p1.y", "p2.u"), connection("p1.j", "p2.k"),
               connection("p1.c", "p2.b")])
    toml = scenario_file(tmp_path / "chain.toml", "chain.ssd",
                         f'[run]\nstop_time = 2.0\nstep = 0.01\nengine = "{engine}"\n')
    result = run_scenario(load_scenario(toml))
    assert result.ok and result.info["order"] == ["ball", "p1", "p2"]
    f = result.frame
    for a, b in (("ball.h", "p2.y"), ("ball.bounces", "p2.j"), ("ball.rising", "p2.c")):
        assert np.array_equal(f[a], f[b]), (a, b)
    assert f["ball.bounces"].iloc[-1] >= 2 and set(f["ball.rising"]) == {0.0, 1.0}


# -- the experiment --------------------------------------------------------------------------


def test_the_experiment_comes_from_the_scenario_then_the_system_then_the_fmus(own, tmp_path):
    shutil.copytree(own, tmp_path, dirs_exist_ok=True)
    write_ssd(tmp_path / "fmu.ssd", [component("ball", "Ball.fmu")])
    prepared = prepare(load_scenario(tmp_path / "fmu.ssd"))
    prepared.close()
    run, experiment = prepared.scenario.run, prepared.experiment
    assert (run.stop_time, experiment["stop_time"]["from"]) == (2.0, "FMU ball DefaultExperiment")
    write_ssd(tmp_path / "sys.ssd", [component("ball", "Ball.fmu")],
              experiment='<ssd:DefaultExperiment startTime="0" stopTime="0.5"/>')
    toml = scenario_file(tmp_path / "s.toml", "sys.ssd", "[run]\nstep = 0.05\n")
    assert main(["run", str(toml), "--out", str(tmp_path / "o"), "--quiet"]) == 0
    record = run_json(tmp_path / "o")["experiment"]
    assert record["stop_time"]["value"] == 0.5 and "sys.ssd DefaultExperiment" in record["stop_time"]["from"]
    assert record["step"] == {"value": 0.05, "from": "scenario"}
    assert len(frame(tmp_path / "o")) == 11


def test_a_package_carries_step_and_algorithm_and_runs_as_it_comes(own, tmp_path):
    shutil.copytree(own, tmp_path, dirs_exist_ok=True)
    write_ssd(tmp_path / "p.ssd", [component("ball", "Ball.fmu"), component("p", "Pass.fmu")],
              [connection("ball.h", "p.u")])
    toml = scenario_file(tmp_path / "p.toml", "p.ssd",
                         '[run]\nstop_time = 1.0\nstep = 0.02\nalgorithm = "jacobi"\n[record]\ninterval = 0.04\n')
    assert main(["package", str(toml), "--out", str(tmp_path / "p.ssp")]) == 0
    ssd = zipfile.ZipFile(tmp_path / "p.ssp").read("SystemStructure.ssd").decode()
    assert 'type="org.hexlow.pyharness"' in ssd and 'algorithm="jacobi"' in ssd
    assert main(["run", str(toml), "--out", str(tmp_path / "a"), "--quiet"]) == 0
    assert main(["run", str(tmp_path / "p.ssp"), "--out", str(tmp_path / "b"), "--quiet"]) == 0
    pd.testing.assert_frame_equal(frame(tmp_path / "a"), frame(tmp_path / "b"))
    assert run_json(tmp_path / "b")["experiment"]["algorithm"]["value"] == "jacobi"
    assert main(["validate", str(tmp_path / "p.ssp")]) == 0


def test_a_package_s_recording_interval_is_kept_when_only_the_step_changes(own, tmp_path, capsys):
    """Issue 29: ``--set run.step`` on a package keeps its recording interval; ``--set
    record.interval`` sets it; an interval the step does not divide is bad input naming both."""
    shutil.copytree(own, tmp_path, dirs_exist_ok=True)
    write_ssd(tmp_path / "p.ssd", [component("ball", "Ball.fmu")])
    toml = scenario_file(tmp_path / "p.toml", "p.ssd",
                         "[run]\nstop_time = 1.0\nstep = 0.02\n[record]\ninterval = 0.04\n")
    assert main(["package", str(toml), "--out", str(tmp_path / "p.ssp")]) == 0
    ssp = str(tmp_path / "p.ssp")
    assert main(["run", ssp, "--out", str(tmp_path / "a"), "--quiet", "--set", "run.step=0.01"]) == 0
    experiment = run_json(tmp_path / "a")["experiment"]
    assert experiment["step"] == {"value": 0.01, "from": "scenario"}
    interval = experiment["record_interval"]
    assert interval["value"] == 0.04 and "DefaultExperiment" in interval["from"]
    assert np.allclose(frame(tmp_path / "a")["time"], np.arange(26) * 0.04, rtol=0, atol=1e-12)
    assert main(["run", ssp, "--out", str(tmp_path / "b"), "--quiet", "--set", "record.interval=0.1"]) == 0
    assert run_json(tmp_path / "b")["experiment"]["record_interval"] == {"value": 0.1, "from": "scenario"}
    assert len(frame(tmp_path / "b")) == 11
    assert main(["run", str(toml), "--out", str(tmp_path / "c"), "--quiet", "--set", "record.signals=[\"ball.h\"]",
                 "--set", "record.interval=0.2"]) == 0
    assert list(frame(tmp_path / "c").columns) == ["time", "ball.h"] and len(frame(tmp_path / "c")) == 6
    capsys.readouterr()
    assert main(["run", ssp, "--out", str(tmp_path / "d"), "--quiet", "--set", "run.step=0.025"]) == 2
    err = capsys.readouterr().err
    assert "record.interval 0.04 is not a whole multiple of run.step 0.025" in err and "DefaultExperiment" in err
    assert main(["run", str(toml), "--out", str(tmp_path / "e"), "--quiet", "--set", "record.interval=0.03"]) == 2
    assert "--set: record.interval 0.03 is not a whole multiple of run.step 0.02" in capsys.readouterr().err
    assert main(["run", str(toml), "--out", str(tmp_path / "e"), "--quiet", "--set", "record.interval=fast"]) == 2
    assert "--set record.interval: expected a number, got 'fast'" in capsys.readouterr().err


def _package(path: Path, ssd: str, files: dict[str, Path | str]) -> Path:
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("SystemStructure.ssd", ssd)
        for name, content in files.items():
            if isinstance(content, Path):
                z.write(content, name)
            else:
                z.writestr(name, content)
    return path


def test_a_hand_written_package_with_a_nested_system_a_transformation_and_a_parameter_mapping(own, tmp_path):
    """The ball in a subsystem whose connector h feeds p.u through factor 2; a .ssv value named
    `height` mapped onto the ball's h (scaled by 0.5)."""
    sub = ('<ssd:System name="sub"><ssd:Connectors><ssd:Connector name="out" kind="output"/></ssd:Connectors>'
           '<ssd:Elements><ssd:Component name="ball" source="resources/Ball.fmu"/></ssd:Elements>'
           '<ssd:Connections><ssd:Connection startElement="ball" startConnector="h" endConnector="out"/>'
           '</ssd:Connections>'
           '<ssd:ParameterBindings><ssd:ParameterBinding source="resources/p.ssv">'
           '<ssd:ParameterMapping><ssm:ParameterMapping>'
           '<ssm:MappingEntry source="height" target="ball.h"><ssc:LinearTransformation factor="0.5"/>'
           '</ssm:MappingEntry></ssm:ParameterMapping></ssd:ParameterMapping>'
           '</ssd:ParameterBinding></ssd:ParameterBindings></ssd:System>')
    ssd = SSD.format(elements=sub + component("p", "resources/Pass.fmu"),
                     connections=connection("sub.out", "p.u", '<ssc:LinearTransformation factor="2"/>'),
                     experiment='<ssd:DefaultExperiment startTime="0" stopTime="0.2"/>')
    ssv = ('<?xml version="1.0"?><ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/'
           'SystemStructureParameterValues" version="1.0" name="p"><ssv:Parameters>'
           '<ssv:Parameter name="height"><ssv:Real value="4"/></ssv:Parameter></ssv:Parameters></ssv:ParameterSet>')
    package = _package(tmp_path / "hand.ssp", ssd, {"resources/Ball.fmu": own / "Ball.fmu",
                                                     "resources/Pass.fmu": own / "Pass.fmu",
                                                     "resources/p.ssv": ssv})
    assert main(["run", str(package), "--out", str(tmp_path / "o"), "--quiet"]) == 0
    f = frame(tmp_path / "o")
    assert f["sub/ball.h"].iloc[0] == 2.0
    assert np.array_equal(f["p.y"], 2 * f["sub/ball.h"])
    # what is not supported is refused by name
    boolean = SSD.format(elements=component("ball", "resources/Ball.fmu") + component("p", "resources/Pass.fmu"),
                         connections=connection("ball.rising", "p.b", "<ssc:BooleanMappingTransformation/>"),
                         experiment="")
    bad = _package(tmp_path / "bad.ssp", boolean, {"resources/Ball.fmu": own / "Ball.fmu",
                                                   "resources/Pass.fmu": own / "Pass.fmu"})
    assert main(["validate", str(bad)]) == 2
    with pytest.raises(BAD_INPUT, match="BooleanMappingTransformation is not supported"):
        prepare(load_scenario(bad))


# -- validation, Model Exchange ---------------------------------------------------------------


def test_two_fmus_with_one_guid_warn_and_fail_with_strict(own, tmp_path, capsys):
    shutil.copytree(own, tmp_path, dirs_exist_ok=True)
    # a different FMU with the Ball's GUID: its modelDescription renamed
    _edited(own / "Ball.fmu", tmp_path / "Twin.fmu", b'modelName="HarnessTests.Ball"', b'modelName="HarnessTests.Twin"')
    write_ssd(tmp_path / "twins.ssd", [component("a", "Ball.fmu"), component("b", "Twin.fmu")])
    assert main(["validate", str(tmp_path / "twins.ssd")]) == 0
    assert "are different FMUs (HarnessTests.Twin and HarnessTests.Ball) with the same GUID" in capsys.readouterr().out
    assert main(["validate", str(tmp_path / "twins.ssd"), "--strict"]) == 2
    assert "--strict" in capsys.readouterr().err
    # a missing FMU that is not HexLow's is not told to run make fmus
    write_ssd(tmp_path / "gone.ssd", [component("a", "Gone.fmu")])
    with pytest.raises(BAD_INPUT) as error:
        prepare(load_scenario(tmp_path / "gone.ssd"))
    assert "no such FMU" in str(error.value) and "make fmus" not in str(error.value)


def _edited(source: Path, target: Path, old: bytes, new: bytes) -> Path:
    """A copy of the FMU ``source`` whose modelDescription has ``old`` replaced by ``new``."""
    with zipfile.ZipFile(source) as original, zipfile.ZipFile(target, "w") as copy:
        for info in original.infolist():
            data = original.read(info)
            if info.filename == "modelDescription.xml":
                assert old in data
                data = data.replace(old, new)
            copy.writestr(info, data)
    return target


def test_rollback_needs_a_variable_step_and_says_so(own, tmp_path):
    _edited(own / "Ball.fmu", tmp_path / "Fixed.fmu", b'canHandleVariableCommunicationStepSize="true"',
            b'canHandleVariableCommunicationStepSize="false"')
    write_ssd(tmp_path / "f.ssd", [component("ball", "Fixed.fmu")])
    toml = scenario_file(tmp_path / "f.toml", "f.ssd", "[run]\nstop_time = 0.1\nstep = 0.01\nrollback = true\n")
    assert main(["run", str(toml), "--out", str(tmp_path / "o"), "--quiet"]) == 0
    info = run_json(tmp_path / "o")
    assert any("cannot change its communication step" in w and "without rollback" in w for w in info["warnings"])
    assert info["fmus"]["ball"]["capabilities"]["canHandleVariableCommunicationStepSize"] is False


def test_an_asynchronous_step_is_refused_plainly():
    from pyharness.errors import FMUCallError

    message = str(FMUCallError("ft", "fmi2DoStep", 5, 1.5))
    assert "fmi2Pending" in message and "does not wait" in message


def test_a_model_exchange_fmu_is_integrated_with_its_bounces_where_they_belong(own, tmp_path):
    """The Ball as Model Exchange (CVODE in the master): its bounce times are the analytic ones,
    t1 = sqrt(2 h0 / g), t_(k+1) = t_k + 2 e^k v1 / g, to 1e-6 s."""
    shutil.copytree(own, tmp_path, dirs_exist_ok=True)
    write_ssd(tmp_path / "me.ssd", [component("ball", "Ball.fmu", implementation="ModelExchange")])
    toml = scenario_file(tmp_path / "me.toml", "me.ssd", "[run]\nstop_time = 2.0\nstep = 0.01\ntolerance = 1e-10\n")
    assert main(["run", str(toml), "--out", str(tmp_path / "o"), "--quiet"]) == 0
    info = run_json(tmp_path / "o")
    assert info["fmus"]["ball"]["interface"] == "ModelExchange"
    events = info["model_exchange"]["ball"]["event_times"]
    g, e = 9.81, 0.8
    t, v, expected = math.sqrt(2 / g), math.sqrt(2 * g), []
    while t < 2.0:
        expected.append(t)
        v *= e
        t += 2 * v / g
    # the events are the bounces and the apexes (the indicator of `rising = v > 0`)
    assert all(min(abs(a - b) for a in events) < 1e-6 for b in expected), (events, expected)
    f = frame(tmp_path / "o")
    assert f["ball.bounces"].iloc[-1] == len(expected)
    assert f["ball.h"].min() > -1e-6


# -- the FMI 2.0 Reference FMUs (built elsewhere; skipped where absent) -------------------------

needs_reference = pytest.mark.skipif(not REFERENCE_FMUS.is_dir(),
                                     reason=f"the FMI 2.0 Reference FMUs are not in {REFERENCE_FMUS}")


@pytest.fixture
def reference(tmp_path) -> Path:
    for fmu in REFERENCE_FMUS.glob("*.fmu"):
        shutil.copy(fmu, tmp_path)
    return tmp_path


@needs_reference
@pytest.mark.parametrize("engine", ["compiled", "python"])
@pytest.mark.parametrize("implementation", ["CoSimulation", "ModelExchange"])
def test_stair_asks_to_end_the_run_and_it_ends_completed(reference, engine, implementation):
    write_ssd(reference / "stair.ssd", [component("s", "Stair.fmu", implementation=implementation)])
    toml = scenario_file(reference / "stair.toml", "stair.ssd", f'[run]\nengine = "{engine}"\nrollback = true\n')
    assert main(["run", str(toml), "--out", str(reference / "o"), "--quiet"]) == 0
    info, f = run_json(reference / "o"), frame(reference / "o")
    assert info["status"] == "completed"
    assert info["terminated"] == {"by": "s", "time": 9.0, "message": "terminated by s at t = 9"}
    assert f["time"].iloc[-1] == 9.0 and f["s.counter"].iloc[-1] == 10 and len(f) == 46


@needs_reference
def test_feedthrough_enumerations_and_strings_are_recorded_and_carried(reference):
    from fmpy import simulate_fmu

    connectors = ('<ssd:Connectors><ssd:Connector name="Enumeration_input" kind="input">'
                  '<ssc:Enumeration name="Option"/></ssd:Connector><ssd:Connector name="String_output" '
                  'kind="output"><ssc:String/></ssd:Connector></ssd:Connectors>')
    write_ssd(reference / "ft.ssd",
              [component("vdp", "VanDerPol.fmu"), component("stair", "Stair.fmu"),
               component("ft", "Feedthrough.fmu", connectors), component("ft2", "Feedthrough.fmu")],
              [connection("vdp.x0", "ft.Float64_continuous_input"), connection("stair.counter", "ft.Int32_input"),
               connection("ft.Int32_output", "ft2.Int32_input"),
               connection("ft.Float64_continuous_output", "ft2.Float64_continuous_input"),
               connection("ft.Enumeration_output", "ft2.Enumeration_input"),
               connection("ft.String_output", "ft2.String_input")])
    toml = scenario_file(reference / "ft.toml", "ft.ssd",
                         '[run]\nstop_time = 10.0\nstep = 0.2\n[parameters]\n"ft.Enumeration_input" = "Option 2"\n'
                         '"ft.String_input" = "hello"\n')
    assert main(["run", str(toml), "--out", str(reference / "o"), "--quiet"]) == 0
    f, info = frame(reference / "o"), run_json(reference / "o")
    assert set(f["ft.Enumeration_output"]) == {2} and set(f["ft2.Enumeration_output"]) == {2}
    assert info["enumerations"]["ft.Enumeration_output"]["items"] == {"1": "Option 1", "2": "Option 2"}
    strings = pd.read_csv(reference / "o" / "strings.csv")
    assert set(strings["ft.String_output"]) == {"hello"} and set(strings["ft2.String_output"]) == {"hello"}
    assert np.array_equal(f["ft2.Float64_continuous_output"], f["vdp.x0"])  # sinks see the same step
    assert np.array_equal(f["ft2.Int32_output"], f["stair.counter"])
    assert info["terminated"]["by"] == "stair" and f["time"].iloc[-1] == 9.0 and f["ft2.Int32_output"].iloc[-1] == 10
    assert len(strings) == len(f)
    assert any("fails validation" in w for w in info["warnings"])
    alone = simulate_fmu(str(reference / "Feedthrough.fmu"), stop_time=1.0, output_interval=0.01)
    assert set(alone["Enumeration_output"]) == {1}


@needs_reference
def test_list_names_the_items_of_enumerations(reference, capsys):
    assert main(["list", "--fmus", str(reference), "--scenarios", str(reference)]) == 0
    out = capsys.readouterr().out
    assert "enumeration Option: 1 = 'Option 1', 2 = 'Option 2' (Enumeration_input, Enumeration_output)" in out


@needs_reference
def test_bouncing_ball_initial_height_by_set_equals_fmpy(reference):
    from fmpy import simulate_fmu

    write_ssd(reference / "bb.ssd", [component("bb", "BouncingBall.fmu")])
    assert main(["run", str(reference / "bb.ssd"), "--out", str(reference / "o"), "--quiet",
                 "--set", "bb.h=2.0"]) == 0
    ours = frame(reference / "o")
    theirs = simulate_fmu(str(reference / "BouncingBall.fmu"), start_values={"h": 2.0}, output_interval=1e-2)
    assert len(ours) == len(theirs) and ours["bb.h"].iloc[0] == 2.0
    assert np.array_equal(ours["bb.h"].to_numpy(), theirs["h"])


# -- our own packages, run as they come ---------------------------------------------------------


def test_case2_package_flies_case2_as_the_scenario_does(hexlow_ssps, tmp_path):
    """`python -m pyharness run fmus/case2_landing.ssp` (issue 18): the package's step, algorithm and
    recording interval give the scenario's run, bit for bit."""
    assert main(["run", str(hexlow_ssps["case2_landing"]), "--out", str(tmp_path / "ssp"), "--quiet"]) == 0
    assert main(["run", str(ROOT / "scenarios" / "case2_landing.toml"), "--out", str(tmp_path / "toml"),
                 "--quiet"]) == 0
    ssp, toml = frame(tmp_path / "ssp"), frame(tmp_path / "toml")
    assert ssp["time"].iloc[-1] == 32.0 and len(ssp) == 32001
    pd.testing.assert_frame_equal(ssp[toml.columns], toml)
    experiment = run_json(tmp_path / "ssp")["experiment"]
    assert {k: experiment[k]["value"] for k in ("step", "algorithm", "record_interval")} == \
        {"step": 1e-4, "algorithm": "gauss-seidel", "record_interval": 1e-3}


def test_our_package_of_a_unitless_chain_runs_in_libcosim_alike(own, tmp_path):
    """The .ssp of ball -> p1 (unitless) -> p2 (identity transformation) runs in OSP libcosim, a
    Jacobi master, as in ours under Jacobi (to rounding: libcosim counts time in nanoseconds)."""
    pytest.importorskip("libcosimpy", reason="OSP libcosim (libcosimpy) is not installed")
    from libcosim_run import run_ssp_in_libcosim

    shutil.copytree(own, tmp_path, dirs_exist_ok=True)
    write_ssd(tmp_path / "c.ssd", [component("ball", "Ball.fmu"), component("p1", "Pass.fmu"),
                                   component("p2", "Pass.fmu")],
              [connection("ball.h", "p1.u"),
               connection("p1.y", "p2.u", '<ssc:LinearTransformation factor="1" offset="0"/>')])
    toml = scenario_file(tmp_path / "c.toml", "c.ssd", '[run]\nstop_time = 2.0\nstep = 0.01\nalgorithm = "jacobi"\n')
    assert main(["package", str(toml), "--out", str(tmp_path / "c.ssp")]) == 0
    assert main(["run", str(tmp_path / "c.ssp"), "--out", str(tmp_path / "o"), "--quiet"]) == 0
    ours = frame(tmp_path / "o")
    theirs = run_ssp_in_libcosim(tmp_path / "c.ssp", 0.01, 2.0, ["ball.h", "p1.y", "p2.y"])
    for signal in ("ball.h", "p1.y", "p2.y"):
        a = np.array(theirs[signal])
        assert np.allclose(a, ours[signal].to_numpy()[: len(a)], rtol=0, atol=1e-13), signal


@needs_reference
@pytest.mark.parametrize("interface", ["CoSimulation", "ModelExchange"])
def test_van_der_pol_as_fmpy_runs_it(reference, interface):
    """Its DefaultExperiment (0-20 s at 1e-2) alone; Co-Simulation bit for bit as fmpy, Model Exchange
    as fmpy's CVode at the same tolerance (to 1e-9)."""
    from fmpy import simulate_fmu

    write_ssd(reference / "v.ssd", [component("v", "VanDerPol.fmu", implementation=interface)])
    assert main(["run", str(reference / "v.ssd"), "--out", str(reference / "o"), "--quiet",
                 "--set", "run.tolerance=1e-10"]) == 0
    ours = frame(reference / "o")
    theirs = simulate_fmu(str(reference / "VanDerPol.fmu"), fmi_type=interface, relative_tolerance=1e-10,
                          output_interval=0.01)
    assert len(ours) == len(theirs) == 2001
    if interface == "CoSimulation":
        assert np.array_equal(ours["v.x0"].to_numpy(), theirs["x0"])
    else:
        assert np.max(np.abs(ours["v.x0"].to_numpy() - theirs["x0"])) < 1e-9
