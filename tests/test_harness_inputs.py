"""Inputs from a file (issue 29): ``--inputs FILE.csv`` and ``[inputs] file``, the layout of the
Reference FMUs' ``<Name>_in.csv`` and of fmpy (a ``time`` column, one column per input).

The second implementation is fmpy: its interpolation (``fmpy.simulation.Input.interpolate``) at
any time, and its Co-Simulation and Model Exchange runs of the same FMU with the same file.  The
Reference FMUs' Feedthrough with ``Feedthrough_in.csv`` is the issue's case (``../shared``,
skipped where absent); fmpy's CSV reader refuses the file's String column, so fmpy gets the same
table without it, and the harness's String output is checked against the file's text.  The
exporter's ``Gain`` runs without ``../shared``.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from fmpy import simulate_fmu
from fmpy.simulation import Input
from fmpy.util import read_csv

from pyharness.cli import main
from pyharness.errors import InputError
from pyharness.inputs import read_inputs

ROOT = Path(__file__).resolve().parents[1]
REFERENCE_FMUS = ROOT.parent / "shared" / "tools" / "reference-fmus"
needs_reference = pytest.mark.skipif(not REFERENCE_FMUS.is_dir(),
                                     reason=f"the FMI 2.0 Reference FMUs are not in {REFERENCE_FMUS}")
NUMERIC = ("Float64_continuous", "Float64_discrete", "Int32")


def ssd(path: Path, fmu: str, name: str = "ft", implementation: str = "any", extra: str = "") -> Path:
    path.write_text(
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" '
        'version="1.0" name="T"><ssd:System name="T"><ssd:Elements>'
        f'<ssd:Component name="{name}" source="{fmu}" implementation="{implementation}"/>{extra}'
        '</ssd:Elements></ssd:System></ssd:SystemStructureDescription>\n')
    return path


def run(system: Path, out: Path, *options: str) -> tuple[int, pd.DataFrame, dict]:
    code = main(["run", str(system), "--out", str(out), "--quiet", *options])
    frame = pd.read_csv(out / "results.csv") if (out / "results.csv").exists() else None
    info = json.loads((out / "run.json").read_text()) if (out / "run.json").exists() else None
    return code, frame, info


@pytest.fixture
def feedthrough(tmp_path) -> Path:
    shutil.copy(REFERENCE_FMUS / "Feedthrough.fmu", tmp_path)
    shutil.copy(REFERENCE_FMUS / "Feedthrough_in.csv", tmp_path)
    text = (REFERENCE_FMUS / "Feedthrough_in.csv").read_text().splitlines()
    (tmp_path / "numeric_in.csv").write_text("\n".join(",".join(line.split(",")[:4]) for line in text) + "\n")
    return tmp_path


@needs_reference
@pytest.mark.parametrize("interface", ["CoSimulation", "ModelExchange"])
@pytest.mark.parametrize("table, engine", [("Feedthrough_in.csv", "compiled"), ("numeric_in.csv", "compiled"),
                                           ("numeric_in.csv", "python")])
def test_feedthrough_from_its_input_file_gives_fmpy_s_outputs(feedthrough, interface, table, engine):
    system = ssd(feedthrough / "ft.ssd", "Feedthrough.fmu", implementation=interface)
    code, ours, info = run(system, feedthrough / "o", "--inputs", str(feedthrough / table),
                           "--set", "run.stop_time=4", "--set", "run.step=0.01", "--set", f'run.engine="{engine}"')
    assert code == 0 and info["inputs"]["signals"][:3] == [f"ft.{n}_input" for n in NUMERIC]
    theirs = simulate_fmu(str(feedthrough / "Feedthrough.fmu"), fmi_type=interface, stop_time=4.0,
                          output_interval=0.01, input=read_csv(str(feedthrough / "numeric_in.csv")),
                          record_events=False)
    assert len(ours) == len(theirs) == 401
    # Co-Simulation bit for bit; Model Exchange interpolates at the step's end t_n + h, which fmpy
    # computes as t_0 + (n + 1) h: the same to the last bit of the time
    atol = 0.0 if interface == "CoSimulation" else 1e-12
    for name in NUMERIC:
        a, b = ours[f"ft.{name}_output"].to_numpy(), theirs[f"{name}_output"]
        assert np.max(np.abs(a - b)) <= atol, name
    if table == "Feedthrough_in.csv":   # the String column, which fmpy cannot read: held, one step late in CS
        strings = pd.read_csv(feedthrough / "o" / "strings.csv")
        changed = strings["time"][strings["ft.String_output"] == "bar"].iloc[0]
        assert changed == pytest.approx(2.01)
        assert set(strings["ft.String_output"]) == {"foo", "bar"}


@needs_reference
def test_the_interpolation_is_fmpy_s_at_any_time(feedthrough):
    from pyharness.fmu import FMUInstance

    fmu = FMUInstance(feedthrough / "Feedthrough.fmu", "ft")
    try:
        table = read_inputs(feedthrough / "numeric_in.csv", {"ft": fmu}, set())
    finally:
        fmu.free()
    signals = read_csv(str(feedthrough / "numeric_in.csv"))
    t = signals["time"]
    times = np.concatenate([np.linspace(-0.5, 4.5, 1001), t, t + 1e-12, t - 1e-12, [0.1 * 10, 0.1 * 3 * 10]])
    ours = table.numbers(times)
    for k, name in enumerate(f"{n}_input" for n in NUMERIC):
        discrete = name != "Float64_continuous_input"
        for j, time in enumerate(times):
            value, _ = Input.interpolate(time, t, signals[name][None, :], discrete=discrete, after_event=True)
            assert ours[j, k] == pytest.approx(float(value[0]), rel=0, abs=1e-9), (name, time)


def test_our_gain_from_a_file_as_fmpy_runs_it(test_fmus, tmp_path):
    """Without ../shared: the exporter's Gain (y = k u) from a file, against fmpy's Co-Simulation."""
    shutil.copy(test_fmus["Gain"], tmp_path / "Gain.fmu")
    (tmp_path / "u.csv").write_text("time,u\n0,0\n0.5,1\n0.5,-2\n1.2,3\n")
    toml = tmp_path / "g.toml"
    toml.write_text('system = "Gain.fmu"\n[run]\nstop_time = 1.5\nstep = 0.05\n[inputs]\nfile = "u.csv"\n'
                    '[parameters]\n"Gain.k" = 2.0\n')
    code, ours, info = run(toml, tmp_path / "o")
    assert code == 0 and info["inputs"]["signals"] == ["Gain.u"]
    theirs = simulate_fmu(str(tmp_path / "Gain.fmu"), fmi_type="CoSimulation", stop_time=1.5, output_interval=0.05,
                          input=read_csv(str(tmp_path / "u.csv")), start_values={"k": 2.0})
    assert len(ours) == len(theirs) == 31
    assert np.allclose(ours["Gain.y"].to_numpy(), theirs["y"], rtol=0, atol=1e-12)
    assert not any("inputs not connected" in w for w in info["warnings"])


@pytest.mark.parametrize("text, message", [
    ("t,u\n0,1\n", r"u\.csv: the first column is 't'; it must be 'time'"),
    ("time,v\n0,1\n", r"u\.csv: column 'v' names no variable of the system \(its inputs: Gain\.u\)"),
    ("time,k\n0,1\n", r"u\.csv: column 'k': Gain\.k is a parameter, not an input"),
    ("time,y\n0,1\n", r"u\.csv: column 'y': Gain\.y is an output, not an input"),
    ("time,u\n0,1\n1,high\n", r"u\.csv: line 3, column 'u' \(Gain\.u\): 'high' is not a Real"),
    ("time,u\n0,1\n1,nan\n", r"u\.csv: line 3, column 'u' \(Gain\.u\): 'nan' is not a finite number"),
    ("time,u\n1,1\n0.5,2\n", r"u\.csv: line 3: time 0\.5 is before the line above's 1\.0"),
    ("time,u\n0,1,2\n", r"u\.csv: line 2: 3 fields, the header has 2"),
    ("time,u,Gain.u\n0,1,2\n", r"u\.csv: column 'Gain\.u': Gain\.u is also column 'u'"),
    ("time,u\n", r"u\.csv: no rows after the header"),
])
def test_a_bad_input_file_is_bad_input_naming_the_file_line_and_column(test_fmus, tmp_path, capsys, text, message):
    shutil.copy(test_fmus["Gain"], tmp_path / "Gain.fmu")
    (tmp_path / "u.csv").write_text(text)
    code, _, _ = run(tmp_path / "Gain.fmu", tmp_path / "o", "--inputs", str(tmp_path / "u.csv"))
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err
    import re
    assert re.search(message, err), err


def test_an_input_a_connection_feeds_cannot_come_from_the_file_too(test_fmus, tmp_path):
    for name in ("Gain", "Integrator"):
        shutil.copy(test_fmus[name], tmp_path / f"{name}.fmu")
    (tmp_path / "s.ssd").write_text(
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" '
        'version="1.0" name="T"><ssd:System name="T"><ssd:Elements>'
        '<ssd:Component name="a" source="Integrator.fmu"/><ssd:Component name="g" source="Gain.fmu"/>'
        '</ssd:Elements><ssd:Connections><ssd:Connection startElement="a" startConnector="y" endElement="g" '
        'endConnector="u"/></ssd:Connections></ssd:System></ssd:SystemStructureDescription>\n')
    (tmp_path / "u.csv").write_text("time,g.u,a.u\n0,1,1\n")
    toml = tmp_path / "s.toml"
    toml.write_text('system = "s.ssd"\n[inputs]\nfile = "u.csv"\n')
    from pyharness.runner import prepare
    from pyharness.scenario import load_scenario

    with pytest.raises(InputError, match=r"column 'g\.u': g\.u is fed by a connection of the system too"):
        prepare(load_scenario(toml))
    toml.write_text('system = "s.ssd"\n[inputs]\nfiles = "u.csv"\n')
    with pytest.raises(InputError, match=r"\[inputs\]: unknown key 'files'"):
        load_scenario(toml)


# -- pyharness check FMU.fmu: an FMU against its _in.csv and _ref.csv ----------------------------


@pytest.fixture
def planner(hexlow_dir, tmp_path) -> Path:
    """CGPlanner.fmu with its cross-check files (fmpy's run with the input file: make references)."""
    for name in ("CGPlanner.fmu", "CGPlanner_in.csv", "CGPlanner_ref.csv", "CGPlanner_ref.opt"):
        shutil.copy(hexlow_dir / name, tmp_path / name)
    return tmp_path / "CGPlanner.fmu"


def test_check_runs_an_fmu_from_its_input_file_against_its_reference(planner, tmp_path, capsys):
    junit = tmp_path / "junit.xml"
    assert main(["check", str(planner), "--out", str(tmp_path / "ci"), "--junit", str(junit)]) == 0
    out = capsys.readouterr().out
    assert "CGPlanner: completed (2001 rows" in out and "inputs from CGPlanner_in.csv" in out
    verdict = json.loads((tmp_path / "ci" / "CGPlanner" / "compare" / "compare.json").read_text())
    assert verdict["verdict"] == "pass" and len(verdict["signals"]) == 16
    # the reference is fmpy's run with the same file, options and tolerance: far inside the tube
    worst = max(s["max_difference"] / s["tube_height"] for s in verdict["signals"].values())
    assert worst < 1e-6, worst
    assert 'testsuite name="CGPlanner"' in junit.read_text()


def test_check_fails_an_fmu_off_its_reference_and_refuses_missing_files(planner, tmp_path, capsys):
    reference = planner.with_name("CGPlanner_ref.csv")
    frame = pd.read_csv(reference)
    frame["z_d"] *= 1.02
    frame.to_csv(reference, index=False)
    assert main(["check", str(planner), "--out", str(tmp_path / "ci")]) == 4
    assert "FAIL    compare CGPlanner.z_d" in capsys.readouterr().out
    planner.with_name("CGPlanner_ref.opt").write_text("StartTime, 0.0\nStopTime, soon\n")
    assert main(["check", str(planner), "--out", str(tmp_path / "ci")]) == 2
    assert "CGPlanner_ref.opt: line 2: StopTime 'soon' is not a number" in capsys.readouterr().err
    reference.unlink()
    assert main(["check", str(planner), "--out", str(tmp_path / "ci")]) == 2
    assert "no CGPlanner_ref.csv beside it" in capsys.readouterr().err
