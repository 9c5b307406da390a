"""Bad input names the file and key; a failed run keeps its results and says where it failed."""

from __future__ import annotations

import json
import re
import math
import shutil
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from pyharness.errors import InputError
from pyharness.runner import prepare, run_scenario
from pyharness.scenario import load_scenario
from sspsystem.errors import SSPError
from sspsystem.ssp import read_ssd, write_ssd
from sspsystem.system import Component, Connection, System
from tests.conftest import ROOT
from tests.harness_systems import oscillator, write_scenario


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "pyharness", *map(str, args)],
                          capture_output=True, text=True, cwd=ROOT)


@pytest.fixture
def osc(test_fmus, tmp_path):
    return oscillator(test_fmus, tmp_path / "sys")


def _single(test_fmus, tmp_path, model, parameters=None, name="m"):
    target = tmp_path / f"{model}.fmu"
    shutil.copy(test_fmus[model], target)
    system = System("Single", {name: Component(name, target, {}, dict(parameters or {}))}, [])
    write_ssd(system, tmp_path / "single.ssd")
    return tmp_path / "single.ssd"


def test_unknown_scenario_key(tmp_path, osc):
    path = write_scenario(tmp_path / "bad.toml", str(osc), extra="colour = 3\n")
    with pytest.raises(InputError, match=r"bad.toml: \[run\]: unknown key 'colour'"):
        load_scenario(path)
    run = _cli("validate", path)
    assert run.returncode == 2 and "bad.toml" in run.stderr and "colour" in run.stderr


def test_step_must_divide_the_span(tmp_path, osc):
    path = write_scenario(tmp_path / "s.toml", str(osc), stop_time=1.0, step=0.3)
    with pytest.raises(InputError, match=r"s.toml: \[run\].step"):
        load_scenario(path)


def test_unknown_fmu(tmp_path, osc):
    system = read_ssd(osc)
    system.components["a"].source = tmp_path / "Missing.fmu"
    write_ssd(system, osc)
    with pytest.raises(InputError, match=r"Missing.fmu: no such FMU \(for component 'a'"):
        prepare(load_scenario(write_scenario(tmp_path / "u.toml", str(osc))))


def test_unknown_variable_in_connection(tmp_path, osc):
    system = read_ssd(osc)
    system.connections[0] = Connection("a", "yy", "g", "u")
    write_ssd(system, osc)
    with pytest.raises(InputError, match=r"oscillator.ssd: connection a.yy -> g.u: .*no variable 'yy'"):
        prepare(load_scenario(write_scenario(tmp_path / "v.toml", str(osc))))


def test_unknown_parameter(tmp_path, osc):
    path = write_scenario(tmp_path / "p.toml", str(osc), extra='[parameters]\n"a.gain" = 2\n')
    with pytest.raises(InputError, match=r"p.toml: parameter 'a.gain'.*no variable 'gain'"):
        prepare(load_scenario(path))


def test_unit_mismatch_needs_a_declared_conversion(test_fmus, tmp_path):
    ssd = oscillator(test_fmus, tmp_path / "units")
    text = ssd.read_text()
    # declare b's input in another unit: the FMU says "1", so validation must refuse
    system = read_ssd(ssd)
    system.components["b"].connectors["u"].unit = "m"
    write_ssd(system, ssd)
    with pytest.raises(SSPError, match=r"connector b.u has unit 'm'"):
        prepare(load_scenario(write_scenario(tmp_path / "m.toml", str(ssd))))
    ssd.write_text(text)


def test_declared_conversion_is_applied(test_fmus, tmp_path):
    ssd = oscillator(test_fmus, tmp_path / "conv", with_gain=False)
    system = read_ssd(ssd)
    # b' = -(2 a + 0): with the conversion, b.u = 2 a.y, so b = -sqrt(2) sin(sqrt(2) t)
    system.connections[0] = Connection("a", "y", "b", "u", factor=2.0, offset=0.0)
    write_ssd(system, ssd)
    assert read_ssd(ssd).connections[0].factor == 2.0
    result = run_scenario(load_scenario(write_scenario(tmp_path / "c.toml", str(ssd), stop_time=1.0,
                                                       step=0.001)))
    t = result.frame["time"].to_numpy()
    assert np.max(np.abs(result.frame["a.y"] - np.cos(math.sqrt(2) * t))) < 5e-3


def test_nan_mid_run_keeps_results_and_names_the_failure(test_fmus, tmp_path):
    ssd = _single(test_fmus, tmp_path, "NanModel", name="nan")
    scenario = write_scenario(tmp_path / "n.toml", str(ssd), stop_time=2.0, step=0.01,
                              extra='[record]\nsignals = ["nan.*"]\n')
    out = tmp_path / "out"
    run = _cli("run", scenario, "--out", out, "--quiet")
    assert run.returncode == 3
    # the step that leaves x = 1 (the adaptive integrator lands on t = 1 exactly, where y = 0)
    assert re.search(r"nan: fmi2DoStep returned fmi2Error at t = (0.99\d*|1): .*y = -?nan is not finite",
                     run.stderr), run.stderr
    assert "illegal call sequence" not in run.stderr
    frame = pd.read_csv(out / "results.csv")
    assert 0.95 <= frame["time"].iloc[-1] <= 1.0 and np.all(np.isfinite(frame["nan.y"]))
    info = json.loads((out / "run.json").read_text())
    assert info["status"] == "failed" and info["error"]["instance"] == "nan"
    assert 0.95 <= info["error"]["time"] <= 1.0


def test_failed_step_without_rollback(test_fmus, tmp_path):
    ssd = _single(test_fmus, tmp_path, "StiffDecay", {"internalStepSize": 1.0, "fixedStepSolver": True})
    result = run_scenario(load_scenario(write_scenario(tmp_path / "r.toml", str(ssd), stop_time=1.0,
                                                       step=0.1)))
    assert not result.ok and result.error_time == 0.0 and result.error_instance == "m"


def test_rollback_retries_with_smaller_steps(test_fmus, tmp_path):
    ssd = _single(test_fmus, tmp_path, "StiffDecay", {"internalStepSize": 1.0, "fixedStepSolver": True})
    scenario = write_scenario(tmp_path / "r.toml", str(ssd), stop_time=1.0, step=0.1,
                              extra="rollback = true\n")
    result = run_scenario(load_scenario(scenario))
    assert result.ok, result.error
    assert result.metrics["retries"] >= 10  # every macro step needed halving
    t = result.frame["time"].to_numpy()
    assert np.max(np.abs(result.frame["m.y"] - np.exp(-15 * t))) < 0.05


def test_a_rolled_back_fmu_is_terminated(test_fmus, tmp_path, monkeypatch):
    # the failed steps set FMUInstance.failed; the restored state clears it, so the run ends
    # with fmi2Terminate before fmi2FreeInstance, as for an FMU that never failed
    from pyharness.fmu import FMUInstance

    terminated, failed_seen = [], []
    terminate, restore = FMUInstance.terminate, FMUInstance.restore_state

    def recording_terminate(self):
        terminated.append(self.instance)
        return terminate(self)

    def recording_restore(self):
        failed_seen.append(self.failed)
        return restore(self)

    monkeypatch.setattr(FMUInstance, "terminate", recording_terminate)
    monkeypatch.setattr(FMUInstance, "restore_state", recording_restore)
    ssd = _single(test_fmus, tmp_path, "StiffDecay", {"internalStepSize": 1.0, "fixedStepSolver": True})
    scenario = write_scenario(tmp_path / "r.toml", str(ssd), stop_time=1.0, step=0.1,
                              extra="rollback = true\n")
    result = run_scenario(load_scenario(scenario))
    assert result.ok and result.metrics["retries"] >= 10, result.error
    assert any(failed_seen), "no failed step was rolled back"
    assert terminated == ["m"]
