"""FMI 3.0 FMUs in the harness (issue 30, the import side), against the Reference FMUs' recorded
outputs and fmpy's own FMI 3.0 simulation.

The FMI 3.0 Reference FMUs (../shared/tools/reference-fmus-3.0, skipped where absent): each runs in
Co-Simulation at its ``_out.csv``'s row spacing and lies inside the harness's compare tubes of it
(in fact equals it to the bit); Feedthrough from its ``Feedthrough_in.csv`` gives fmpy's outputs,
Int64/UInt64 extremes exactly; BouncingBall and VanDerPol in Model Exchange agree with fmpy's CVode;
a mixed system (FMI 3.0 Reference FMUs with our FMI 2.0 Pass) equals its all-FMI-2.0 twin; Clocks
(Scheduled Execution) and an FMI 1.0 FMU are refused with a message; FMUs as other tools write them
(binaries for other platforms only, no canHandleVariableCommunicationStepSize, attributes left to
their defaults) run or are refused by name; a package of FMI 3.0 FMUs runs back bit for bit.
"""

from __future__ import annotations

import json
import re
import zipfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from fmpy import simulate_fmu
from fmpy.util import read_csv

from fmuexport.export import export_fmu
from pyharness.cli import main
from pyharness.compare import Tolerance, compare_frames

ROOT = Path(__file__).resolve().parents[1]
REFERENCE3 = ROOT.parent / "shared" / "tools" / "reference-fmus-3.0"
REFERENCE2 = ROOT.parent / "shared" / "tools" / "reference-fmus"
MODELS = ROOT / "tests" / "models" / "HarnessTests"
needs_reference3 = pytest.mark.skipif(not REFERENCE3.is_dir(),
                                      reason=f"the FMI 3.0 Reference FMUs are not in {REFERENCE3}")
needs_both = pytest.mark.skipif(not (REFERENCE3.is_dir() and REFERENCE2.is_dir()),
                                reason=f"the FMI 2.0 and 3.0 Reference FMUs are not in {REFERENCE2}, {REFERENCE3}")
SSD = ('<?xml version="1.0" encoding="UTF-8"?>\n'
       '<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" '
       'xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" version="1.0" name="T">\n'
       '<ssd:System name="T"><ssd:Elements>{elements}</ssd:Elements>'
       '<ssd:Connections>{connections}</ssd:Connections></ssd:System>\n'
       '<ssd:DefaultExperiment startTime="0" stopTime="{stop}"/>'
       '</ssd:SystemStructureDescription>\n')
#: the row spacing of each _out.csv (the default experiment's stepSize, else upstream's)
STEPS = {"BouncingBall": 0.01, "Dahlquist": 0.1, "Feedthrough": 0.1, "Resource": 1.0, "Stair": 0.2,
         "StateSpace": 1.0, "VanDerPol": 0.01}


def write_ssd(path: Path, components: dict[str, str], connections: list[tuple[str, str]], stop: float) -> Path:
    elements = "".join(f'<ssd:Component name="{n}" source="{s}"/>' for n, s in components.items())
    joined = "".join(
        f'<ssd:Connection startElement="{a.split(".", 1)[0]}" startConnector="{a.split(".", 1)[1]}" '
        f'endElement="{b.split(".", 1)[0]}" endConnector="{b.split(".", 1)[1]}"/>' for a, b in connections)
    path.write_text(SSD.format(elements=elements, connections=joined, stop=stop))
    return path


def run(args: list[str], capsys=None) -> int:
    return main(["run", *map(str, args), "--quiet"])


def reference_out(name: str) -> tuple[pd.DataFrame, pd.DataFrame]:
    """A Reference FMU's ``_out.csv`` as the harness names its columns: the numbers (Booleans as
    0/1, an array cell ``"1 2 3"`` as ``y[1]``, ``y[2]``, ``y[3]``) and the texts (String, Binary)."""
    raw = pd.read_csv(REFERENCE3 / f"{name}_out.csv", dtype=str, keep_default_na=False)
    numbers, texts = {"time": raw["time"].astype(float)}, {"time": raw["time"].astype(float)}
    for column in raw.columns[1:]:
        cells = raw[column]
        if column in ("String_output", "Binary_output"):
            texts[f"{name}.{column}"] = cells
        elif cells.str.contains(" ").any():
            parts = cells.str.split(" ", expand=True).astype(float)
            for k in parts.columns:
                numbers[f"{name}.{column}[{k + 1}]"] = parts[k]
        elif cells.isin(["true", "false"]).all():
            numbers[f"{name}.{column}"] = (cells == "true").astype(float)
        else:
            whole = not cells.str.contains(r"[.eE]").any()
            numbers[f"{name}.{column}"] = cells.map(int) if whole else cells.astype(float)
    return pd.DataFrame(numbers), pd.DataFrame(texts)


# -- the Reference FMUs against their recorded outputs --------------------------------------------

@needs_reference3
@pytest.mark.parametrize("name", sorted(STEPS))
def test_each_reference_fmu_matches_its_recorded_output_in_cosimulation(name, tmp_path):
    out = tmp_path / "o"
    assert run([REFERENCE3 / f"{name}.fmu", "--out", out, "--set", f"run.step={STEPS[name]}"]) == 0
    numbers, texts = reference_out(name)
    frame = pd.read_csv(out / "results.csv")
    assert len(frame) == len(numbers)
    verdict, _ = compare_frames(frame, numbers, None, Tolerance())
    assert verdict.passed, [s.summary() for s in verdict.failed]
    for column in numbers.columns:  # and in fact to the bit, integers exactly
        assert frame[column].tolist() == numbers[column].tolist(), column
    if len(texts.columns) > 1:
        strings = pd.read_csv(out / "strings.csv", dtype=str, keep_default_na=False)
        for column in texts.columns[1:]:
            assert strings[column].tolist() == texts[column].tolist()
    info = json.loads((out / "run.json").read_text())
    assert info["engine"] == {"requested": "compiled", "used": "python",
                              "reason": f"FMI 3.0 FMUs ({name}): the compiled core calls FMI 2.0 functions only"}
    assert info["fmus"][name]["fmiVersion"] == "3.0"


@needs_reference3
@pytest.mark.parametrize("implementation", ["CoSimulation", "ModelExchange"])
def test_stair_asks_to_end_the_run_and_it_ends_completed_at_9_s(implementation, tmp_path):
    """terminateSimulation from fmi3DoStep (with rollback on: never retried), and from
    fmi3UpdateDiscreteStates in Model Exchange."""
    ssd = tmp_path / "stair.ssd"
    ssd.write_text(SSD.format(elements=f'<ssd:Component name="Stair" source="{REFERENCE3 / "Stair.fmu"}" '
                              f'implementation="{implementation}"/>', connections="", stop=10))
    out = tmp_path / "o"
    assert run([ssd, "--out", out, "--set", "run.step=0.2", "--set", "run.rollback=true"]) == 0
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "completed" and info["terminated"]["time"] == pytest.approx(9.0)
    assert pd.read_csv(out / "results.csv")["Stair.counter"].iloc[-1] == 10


@needs_reference3
def test_bouncing_ball_uses_event_mode_and_early_return_and_handles_its_bounces_where_they_are(tmp_path):
    out = tmp_path / "o"
    assert run([REFERENCE3 / "BouncingBall.fmu", "--out", out, "--set", "run.step=0.01"]) == 0
    info = json.loads((out / "run.json").read_text())
    capabilities = info["fmus"]["BouncingBall"]["capabilities"]
    assert capabilities["eventModeUsed"] and capabilities["earlyReturnAllowed"]
    events = info["cosimulation_events"]["BouncingBall"]
    # the first bounce of a ball dropped from 1 m: sqrt(2 / 9.81) = 0.4515 s, found on the FMU's 1 ms grid
    assert events[0] == pytest.approx((2 / 9.81) ** 0.5, abs=2e-3)
    assert any(abs(t / 0.01 - round(t / 0.01)) > 1e-6 for t in events)  # handled between communication points


# -- fmpy's FMI 3.0 simulation -------------------------------------------------------------------

@needs_reference3
def test_feedthrough_from_its_input_file_gives_fmpy_s_outputs_64_bit_integers_exactly(tmp_path):
    out = tmp_path / "o"
    assert run([REFERENCE3 / "Feedthrough.fmu", "--inputs", REFERENCE3 / "Feedthrough_in.csv", "--out", out,
                "--set", "run.step=0.1"]) == 0
    ours = pd.read_csv(out / "results.csv")
    # fmpy's CSV reader makes every column a float (2^63 - 1 becomes 2^63, which its Int64 input then
    # wraps to -2^63): fmpy gets the same table with the columns' own integer types
    table = read_csv(str(REFERENCE3 / "Feedthrough_in.csv"))
    names = table.dtype.names[1:]
    types = [np.dtype(n.split("_")[0].lower()) for n in names]
    rows = pd.read_csv(REFERENCE3 / "Feedthrough_in.csv", dtype=str)
    exact = np.array([(float(r["time"]), *[int(r[n]) for n in names]) for _, r in rows.iterrows()],
                     dtype=[("time", np.float64), *zip(names, types)])
    theirs = simulate_fmu(str(REFERENCE3 / "Feedthrough.fmu"), output_interval=0.1, input=exact)
    assert len(ours) == len(theirs)
    for name in theirs.dtype.names[1:]:
        if f"Feedthrough.{name}" in ours:
            column = ours[f"Feedthrough.{name}"]
            assert column.tolist() == theirs[name].astype(column.dtype).tolist(), name
    assert ours["Feedthrough.Int64_output"].iloc[-1] == 2**63 - 1
    assert ours["Feedthrough.UInt64_output"].iloc[-1] == 2**64 - 1
    assert ours["Feedthrough.Int64_output"].iloc[0] == -2**63
    # Feedthrough has Event Mode: its discrete inputs' change at t = 1 went through Event Mode
    info = json.loads((out / "run.json").read_text())
    assert info["cosimulation_events"]["Feedthrough"] == [1.0]


@needs_reference3
@pytest.mark.parametrize("name, signals, stop", [("BouncingBall", ["h", "v"], 3.0),
                                                 ("VanDerPol", ["x0", "x1"], 20.0)])
def test_model_exchange_through_the_harness_s_integrator_agrees_with_fmpy(name, signals, stop, tmp_path):
    ssd = tmp_path / "me.ssd"
    ssd.write_text(SSD.format(elements=f'<ssd:Component name="m" source="{REFERENCE3 / name}.fmu" '
                              'implementation="ModelExchange"/>', connections="", stop=stop))
    out = tmp_path / "o"
    assert run([ssd, "--out", out, "--set", "run.step=0.01", "--set", "run.tolerance=1e-8"]) == 0
    ours = pd.read_csv(out / "results.csv")
    theirs = simulate_fmu(str(REFERENCE3 / f"{name}.fmu"), fmi_type="ModelExchange", output_interval=0.01,
                          stop_time=stop, record_events=False, relative_tolerance=1e-8)
    assert len(ours) == len(theirs)
    for signal in signals:
        assert np.max(np.abs(ours[f"m.{signal}"].to_numpy() - theirs[signal])) < 1e-5


# -- a mixed system ------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def our_pass(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("fmi2-pass")
    export_fmu([MODELS], "HarnessTests.Pass", out)
    return out / "Pass.fmu"


MIXED = [("ball.h", "pass.u"), ("stair.counter", "pass.k"), ("pass.y", "ft.Float64_continuous_input"),
         ("pass.j", "ft.Int32_input"), ("ft.Boolean_output", "pass.b")]


@needs_both
@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
def test_a_mixed_system_of_fmi_3_plants_and_our_fmi_2_fmu_equals_its_all_fmi_2_twin(our_pass, algorithm, tmp_path):
    """FMI 3.0 BouncingBall, Stair and Feedthrough around our FMI 2.0 Pass, and the same system of
    the FMI 2.0 Reference FMUs: Real/Float64, Integer/Int32 and Boolean joined across versions."""
    frames = {}
    for version, directory in (("3", REFERENCE3), ("2", REFERENCE2)):
        ssd = write_ssd(tmp_path / f"mixed{version}.ssd",
                        {"ball": directory / "BouncingBall.fmu", "stair": directory / "Stair.fmu",
                         "ft": directory / "Feedthrough.fmu", "pass": our_pass}, MIXED, 3.0)
        out = tmp_path / f"o{version}"
        assert run([ssd, "--out", out, "--set", "run.step=0.01", "--set", f'run.algorithm="{algorithm}"',
                    "--set", 'record.signals=["ball.h", "stair.counter", "pass.*", "ft.Float64_continuous_output", '
                    '"ft.Int32_output"]']) == 0
        frames[version] = pd.read_csv(out / "results.csv")
    pd.testing.assert_frame_equal(frames["3"], frames["2"], check_exact=True)
    # Jacobi reads the counter of the step before
    assert frames["3"]["pass.j"].max() == (4 if algorithm == "gauss-seidel" else 3)
    assert frames["3"]["ft.Float64_continuous_output"].iloc[0] == 1.0


# -- what is refused, and FMUs as other tools write them ------------------------------------------

def _edit(source: Path, target: Path, edits: dict[str, str] | None = None, rename: tuple[str, str] | None = None):
    """A copy of the FMU ``source`` with text replaced in its modelDescription.xml, or its members renamed."""
    with zipfile.ZipFile(source) as zin, zipfile.ZipFile(target, "w", zipfile.ZIP_DEFLATED) as zout:
        for item in zin.infolist():
            data = zin.read(item)
            name = item.filename
            if name == "modelDescription.xml" and edits:
                text = data.decode()
                for old, new in edits.items():
                    assert re.search(old, text), old
                    text = re.sub(old, new, text)
                data = text.encode()
            if rename and name.startswith(rename[0]):
                name = rename[1] + name[len(rename[0]):]
            zout.writestr(name, data)
    return target


@needs_reference3
def test_clocks_scheduled_execution_is_refused_naming_its_clocks(tmp_path, capsys):
    assert main(["run", str(REFERENCE3 / "Clocks.fmu"), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "Scheduled Execution" in err and "inClock2 (input, triggered)" in err and "Traceback" not in err


def test_an_fmi_1_fmu_is_refused_naming_it_and_what_it_lacks(tmp_path, capsys):
    fmu = tmp_path / "Old.fmu"
    with zipfile.ZipFile(fmu, "w") as z:
        z.writestr("modelDescription.xml", '<?xml version="1.0"?><fmiModelDescription fmiVersion="1.0" '
                   'modelName="Old" modelIdentifier="Old" guid="{0}" numberOfContinuousStates="0" '
                   'numberOfEventIndicators="0"><ModelVariables><ScalarVariable name="y" valueReference="0" '
                   'causality="output"><Real/></ScalarVariable></ModelVariables>'
                   '<Implementation><CoSimulation_StandAlone><Capabilities/></CoSimulation_StandAlone>'
                   '</Implementation></fmiModelDescription>')
    assert main(["run", str(fmu), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert f"{fmu} (component 'Old'): an FMI 1.0 Co-Simulation FMU" in err and "fmiGetBooleanStatus" in err


@needs_reference3
def test_binaries_for_other_platforms_only_are_refused_naming_them(tmp_path, capsys):
    fmu = _edit(REFERENCE3 / "Dahlquist.fmu", tmp_path / "Dahlquist.fmu",
                rename=("binaries/x86_64-linux/", "binaries/aarch64-darwin/"))
    assert main(["run", str(fmu), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "no binary for this platform (x86_64-linux" in err and "binaries for aarch64-darwin" in err
    assert "Traceback" not in err


@needs_reference3
def test_an_fmu_without_variable_step_or_optional_attributes_runs_as_the_reference_does(tmp_path):
    """No canHandleVariableCommunicationStepSize (so no early return), and the variables' optional
    causality/variability/initial left to their defaults: BouncingBall still gives its _out.csv."""
    fmu = _edit(REFERENCE3 / "BouncingBall.fmu", tmp_path / "BouncingBall.fmu",
                {r'canHandleVariableCommunicationStepSize="true"': "",
                 r' variability="continuous" initial="calculated"': "",
                 r'(name="v_min" valueReference="7") variability="constant"': r'\1 variability="constant"'})
    out = tmp_path / "o"
    assert run([fmu, "--out", out, "--set", "run.step=0.01"]) == 0
    info = json.loads((out / "run.json").read_text())
    assert not info["fmus"]["BouncingBall"]["capabilities"]["earlyReturnAllowed"]
    numbers, _ = reference_out("BouncingBall")
    verdict, _ = compare_frames(pd.read_csv(out / "results.csv"), numbers, None, Tolerance())
    assert verdict.passed, [s.summary() for s in verdict.failed]


@needs_reference3
def test_state_space_arrays_are_elements_and_its_structural_parameters_are_not_set(tmp_path, capsys):
    out = tmp_path / "o"
    assert run([REFERENCE3 / "StateSpace.fmu", "--out", out, "--set", "run.step=1",
                "--set", "StateSpace.u[2]=5.0"]) == 0
    info = json.loads((out / "run.json").read_text())
    assert info["fmus"]["StateSpace"]["arrays"]["y"] == {
        "shape": [3], "type": "Float64", "columns": ["y[1]", "y[2]", "y[3]"]}
    frame = pd.read_csv(out / "results.csv")
    # y = x + u at t = 0 (x = 0): the element set, the others at their start values 1 and 3
    assert frame.iloc[0][["StateSpace.y[1]", "StateSpace.y[2]", "StateSpace.y[3]"]].tolist() == [1.0, 5.0, 3.0]
    capsys.readouterr()
    assert main(["run", str(REFERENCE3 / "StateSpace.fmu"), "--out", str(tmp_path / "p"),
                 "--set", "StateSpace.m=2"]) == 2
    assert "structural parameter" in capsys.readouterr().err


@needs_reference3
def test_arrays_connect_whole_or_by_element_and_64_bit_integers_only_to_64_bit_inputs(tmp_path, capsys):
    ss, ft = REFERENCE3 / "StateSpace.fmu", REFERENCE3 / "Feedthrough.fmu"
    whole = write_ssd(tmp_path / "w.ssd", {"a": ss, "b": ss}, [("a.y", "b.u")], 2.0)
    assert run([whole, "--out", tmp_path / "w", "--set", "run.step=1"]) == 0
    frame = pd.read_csv(tmp_path / "w" / "results.csv")
    # b.u = a.y at each communication point: b.y = b.x + b.u
    assert frame["b.y[3]"].iloc[0] == frame["a.y[3]"].iloc[0]
    element = write_ssd(tmp_path / "e.ssd", {"a": ss, "f": ft}, [("a.y[2]", "f.Float64_continuous_input")], 2.0)
    assert run([element, "--out", tmp_path / "e", "--set", "run.step=1"]) == 0
    assert pd.read_csv(tmp_path / "e" / "results.csv")["f.Float64_continuous_output"].iloc[0] == 2.0
    capsys.readouterr()
    mismatched = write_ssd(tmp_path / "m.ssd", {"a": ss, "f": ft}, [("a.y", "f.Float64_continuous_input")], 2.0)
    assert main(["run", str(mismatched), "--out", str(tmp_path / "m")]) == 2
    assert "joins the array a.y (3 elements) to f.Float64_continuous_input" in capsys.readouterr().err
    narrow = write_ssd(tmp_path / "n.ssd", {"f": ft, "g": ft}, [("f.Int64_output", "g.Int32_input")], 2.0)
    assert main(["run", str(narrow), "--out", str(tmp_path / "n")]) == 2
    assert "feeds only an Int64 or UInt64 input" in capsys.readouterr().err


@needs_reference3
def test_a_value_out_of_its_fmi_3_type_s_range_is_bad_input_naming_it(tmp_path, capsys):
    table = tmp_path / "in.csv"
    table.write_text("time,Int8_input\n0,128\n")
    assert main(["run", str(REFERENCE3 / "Feedthrough.fmu"), "--inputs", str(table), "--out", str(tmp_path / "o")]) == 2
    assert "128 is outside the range of Int8 [-128, 127]" in capsys.readouterr().err
    assert main(["run", str(REFERENCE3 / "Feedthrough.fmu"), "--out", str(tmp_path / "p"),
                 "--set", "Feedthrough.UInt8_input=-1"]) == 2
    assert "outside the range of UInt8" in capsys.readouterr().err


# -- SSP packages --------------------------------------------------------------------------------

@needs_both
def test_a_package_of_fmi_3_and_fmi_2_fmus_runs_back_bit_for_bit(our_pass, tmp_path):
    ssd = write_ssd(tmp_path / "mixed.ssd", {"ball": REFERENCE3 / "BouncingBall.fmu", "stair": REFERENCE3 / "Stair.fmu",
                                              "ft": REFERENCE3 / "Feedthrough.fmu", "pass": our_pass}, MIXED, 2.0)
    scenario = tmp_path / "mixed.toml"
    scenario.write_text(f'name = "mixed"\nsystem = "{ssd}"\n[run]\nstop_time = 2.0\nstep = 0.01\n')
    assert main(["package", str(scenario), "--out", str(tmp_path / "mixed.ssp")]) == 0
    with zipfile.ZipFile(tmp_path / "mixed.ssp") as z:
        text = z.read("SystemStructure.ssd").decode()
    assert 'connectorName' not in text and "ssc:Integer" in text and "ssc:Boolean" in text
    assert run([scenario, "--out", tmp_path / "a"]) == 0
    assert run([tmp_path / "mixed.ssp", "--out", tmp_path / "b"]) == 0
    pd.testing.assert_frame_equal(pd.read_csv(tmp_path / "a" / "results.csv"),
                                  pd.read_csv(tmp_path / "b" / "results.csv"), check_exact=True)


@needs_reference3
def test_an_isolated_run_of_an_fmi_3_fmu_is_the_run_in_process(tmp_path):
    """--isolate sizes its shared recording from the FMU's own DefaultExperiment (stop 2 s) and
    keeps the 64-bit integers' bits."""
    args = [REFERENCE3 / "Feedthrough.fmu", "--inputs", REFERENCE3 / "Feedthrough_in.csv", "--set", "run.step=0.1"]
    assert run([*args, "--out", tmp_path / "a"]) == 0
    assert run([*args, "--out", tmp_path / "b", "--isolate"]) == 0
    assert (tmp_path / "a" / "results.csv").read_bytes() == (tmp_path / "b" / "results.csv").read_bytes()
