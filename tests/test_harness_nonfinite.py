"""A NaN or an infinity in an output (issue 29): ``run.nonfinite``.

By default a non-finite value that flows into another FMU's input stops the run (exit 3, naming
the signal and the time); one that goes nowhere (an output only recorded, like the unconnected
diagnostic output ``m.Act_Limits[1]`` that ended the third-party ``KnuckleBoomCrane`` at 1.3 s
of 20) is recorded as it is and warned about once.  ``"stop"`` stops on any, ``"warn"`` on none.

HexLow's FMUs refuse to output a NaN (fmi2Error), so the values come from the Reference FMUs
(``../shared``; skipped where absent): ``Dahlquist`` with ``k = -1e100`` (its explicit Euler
step multiplies x by about 1e99, so x is infinite from t = 0.4 on), alone or feeding a
``Feedthrough``.  Which outputs stop the run is also checked on our own FMUs, without values.
"""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from harness_systems import write_scenario
from pyharness.bus import Bus
from pyharness.cli import main
from pyharness.errors import InputError
from pyharness.runner import prepare
from pyharness.scenario import load_scenario
from sspsystem.ssp import write_ssd
from sspsystem.system import Component, Connection, Connector, System

ROOT = Path(__file__).resolve().parents[1]
REFERENCE_FMUS = ROOT.parent / "shared" / "tools" / "reference-fmus"
needs_reference = pytest.mark.skipif(not REFERENCE_FMUS.is_dir(),
                                     reason=f"the FMI 2.0 Reference FMUs are not in {REFERENCE_FMUS}")
SSD = ('<?xml version="1.0" encoding="UTF-8"?>\n'
       '<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" '
       'version="1.0" name="T"><ssd:System name="T"><ssd:Elements>'
       '<ssd:Component name="d" source="Dahlquist.fmu"/>{elements}</ssd:Elements>'
       '<ssd:Connections>{connections}</ssd:Connections></ssd:System></ssd:SystemStructureDescription>\n')
FEEDTHROUGH = '<ssd:Component name="ft" source="Feedthrough.fmu"/>'
INTO_FEEDTHROUGH = ('<ssd:Connection startElement="d" startConnector="x" endElement="ft" '
                    'endConnector="Float64_continuous_input"/>')


@pytest.fixture
def systems(tmp_path) -> Path:
    for fmu in ("Dahlquist.fmu", "Feedthrough.fmu"):
        shutil.copy(REFERENCE_FMUS / fmu, tmp_path)
    (tmp_path / "alone.ssd").write_text(SSD.format(elements="", connections=""))
    (tmp_path / "feeding.ssd").write_text(SSD.format(elements=FEEDTHROUGH, connections=INTO_FEEDTHROUGH))
    return tmp_path


def run(system: Path, out: Path, engine: str, policy: str | None) -> tuple[int, pd.DataFrame, dict]:
    options = ["--set", "d.k=-1e100", "--set", "run.stop_time=2", "--set", f'run.engine="{engine}"']
    if policy is not None:
        options += ["--set", f'run.nonfinite="{policy}"']
    code = main(["run", str(system), "--out", str(out), *options])
    return code, pd.read_csv(out / "results.csv"), json.loads((out / "run.json").read_text())


@needs_reference
@pytest.mark.parametrize("engine", ["compiled", "python"])
def test_an_output_that_goes_nowhere_is_recorded_and_warned_about_once(systems, tmp_path, capsys, engine):
    code, f, info = run(systems / "alone.ssd", tmp_path / "o", engine, None)
    assert code == 0 and info["status"] == "completed"
    assert f["time"].iloc[-1] == 2.0 and len(f) == 21            # to the end, every row
    assert np.isinf(f["d.x"].to_numpy()[4:]).all() and np.isfinite(f["d.x"].to_numpy()[:4]).all()
    assert info["nonfinite"] == {"d.x": 0.4}
    warned = [w for w in info["warnings"] if "d.x is not finite" in w]
    assert warned == ["d.x is not finite at t = 0.4 (the first time; not warned again): it feeds no input "
                      "(run.nonfinite), so the run goes on and records it as it is"]
    assert capsys.readouterr().out.count("d.x is not finite") == 1


@needs_reference
@pytest.mark.parametrize("engine", ["compiled", "python"])
def test_one_that_flows_into_an_input_stops_the_run_naming_it_and_the_time(systems, tmp_path, capsys, engine):
    code, f, info = run(systems / "feeding.ssd", tmp_path / "o", engine, None)
    assert code == 3 and info["status"] == "failed"
    assert "d.x is not finite at t = 0.4 (it feeds an input)" in capsys.readouterr().err
    assert info["error"]["instance"] == "d" and info["error"]["variable"] == "x"
    assert f["time"].iloc[-1] == pytest.approx(0.3)           # every row up to the last good step


@needs_reference
@pytest.mark.parametrize("engine", ["compiled", "python"])
def test_the_policy_stops_on_any_or_on_none(systems, tmp_path, engine):
    code, _, info = run(systems / "alone.ssd", tmp_path / "a", engine, "stop")
    assert code == 3 and info["error"]["message"] == "d.x is not finite at t = 0.4"
    code, f, info = run(systems / "feeding.ssd", tmp_path / "b", engine, "warn")
    assert code == 0 and f["time"].iloc[-1] == 2.0
    # the infinity went on through the Feedthrough, which passes it as it is
    assert info["nonfinite"] == {"d.x": 0.4, "ft.Float64_continuous_output": 0.4}
    assert np.isinf(f["ft.Float64_continuous_output"].to_numpy()[4:]).all()


def test_which_outputs_stop_the_run(test_fmus, tmp_path):
    """a -> g: a.y feeds an input, g.y is only recorded (our own FMUs; no value needed)."""
    g = Component("g", test_fmus["Gain"], {"u": Connector("u", "input", "Real", "1"),
                                           "y": Connector("y", "output", "Real", "1")}, {})
    a = Component("a", test_fmus["Integrator"], {"u": Connector("u", "input", "Real", "1"),
                                                 "y": Connector("y", "output", "Real", "1")}, {})
    write_ssd(System("S", {"a": a, "g": g}, [Connection("a", "y", "g", "u")]), tmp_path / "s.ssd")
    for policy, expected in ((None, {"a": [True], "g": [False]}), ("stop", {"a": [True], "g": [True]}),
                             ("warn", {"a": [False], "g": [False]})):
        extra = "" if policy is None else f'nonfinite = "{policy}"\n'
        prepared = prepare(load_scenario(write_scenario(tmp_path / "o.toml", str(tmp_path / "s.ssd"), extra=extra)))
        try:
            bus = Bus(prepared.system, prepared.fmus, prepared.ordering.order, prepared.recorded, [], policy)
            assert {p.name: p.output_stops.tolist() for p in bus.ports} == expected, policy
        finally:
            prepared.close()


def test_an_unknown_policy_is_bad_input(tmp_path):
    toml = write_scenario(tmp_path / "x.toml", "x.ssd", extra='nonfinite = "ignore"\n')
    with pytest.raises(InputError, match=r"\[run\]\.nonfinite: 'ignore' is not one of 'stop', 'warn'"):
        load_scenario(toml)
