"""SSP packages: written by the harness, run by the harness and by OSP libcosim, in agreement.

libcosim's fixed-step algorithm steps every FMU from the outputs of the previous
step, which is the harness's Jacobi master.  Its time is integer nanoseconds; with a
step that is a whole number of nanoseconds both compute the same arithmetic, and the
trajectories agree to 1e-12.
"""

from __future__ import annotations

import zipfile
from dataclasses import replace

import numpy as np
import pytest

from pyharness.package import package_scenario
from pyharness.runner import prepare, run_scenario
from pyharness.scenario import load_scenario
from sspsystem.ssp import read_ssp
from tests.harness_systems import oscillator, write_scenario
from tests.libcosim_run import run_ssp_in_libcosim


@pytest.fixture
def packaged(test_fmus, tmp_path):
    ssd = oscillator(test_fmus, tmp_path / "sys")
    # a step that is a whole number of nanoseconds, libcosim's time unit
    scenario = load_scenario(write_scenario(tmp_path / "osc.toml", str(ssd), stop_time=6.25, step=0.00625,
                                            extra='algorithm = "jacobi"\n[parameters]\n"b.k" = 1.0\n'))
    return scenario, package_scenario(scenario, tmp_path / "osc.ssp")


def test_package_layout(packaged):
    _, path = packaged
    names = set(zipfile.ZipFile(path).namelist())
    assert {"SystemStructure.ssd", "resources/Integrator.fmu", "resources/Gain.fmu",
            "resources/a.ssv", "resources/g.ssv", "resources/b.ssv"} <= names
    system = read_ssp(path)
    assert system.components["a"].parameters == {"y0": 1.0}
    assert system.components["b"].connectors["u"].unit == "1"
    assert system.start_time == 0.0 and system.stop_time == 6.25


def test_harness_runs_the_package_as_the_description(packaged):
    scenario, path = packaged
    direct = run_scenario(scenario).frame
    from_package = run_scenario(replace(scenario, system=path)).frame
    assert np.array_equal(direct.to_numpy(), from_package.to_numpy())


def test_libcosim_agrees_with_the_jacobi_master(packaged):
    scenario, path = packaged
    ours = run_scenario(replace(scenario, system=path)).frame
    theirs = run_ssp_in_libcosim(path, scenario.run.step, scenario.run.stop_time, ["a.y", "b.y", "g.y"])
    rows = np.rint(np.array(theirs["time"]) / scenario.run.step).astype(int)
    assert len(rows) > 900 and rows[-1] >= 999
    for signal in ("a.y", "b.y", "g.y"):
        assert np.allclose(theirs[signal], ours[signal].to_numpy()[rows], rtol=0, atol=1e-12), signal


def test_the_package_carries_the_jacobi_step(test_fmus, tmp_path):
    """``run.jacobi_step`` goes into the package as OSP's fixed-step annotation; a Jacobi run of
    the package takes it, and a Jacobi run at a larger step is warned about."""
    ssd = oscillator(test_fmus, tmp_path / "sys")
    scenario = load_scenario(write_scenario(tmp_path / "osc.toml", str(ssd), stop_time=6.25, step=0.00625,
                                            extra="jacobi_step = 0.003125\n"))
    path = package_scenario(scenario, tmp_path / "osc.ssp")
    ssd_text = zipfile.ZipFile(path).read("SystemStructure.ssd").decode()
    assert 'type="com.opensimulationplatform"' in ssd_text and 'baseStepSize="0.003125"' in ssd_text
    system = read_ssp(path)
    assert (system.step, system.algorithm, system.jacobi_step) == (0.00625, "gauss-seidel", 0.003125)

    # the package's own experiment, but a Jacobi master
    toml = tmp_path / "from_package.toml"
    toml.write_text(f'name = "from_package"\nsystem = "{path}"\n[run]\nalgorithm = "jacobi"\n')
    from_package = load_scenario(toml)
    prepared = prepare(from_package)
    try:
        assert prepared.experiment["step"] == {
            "value": 0.003125, "from": f"system {path} DefaultExperiment (com.opensimulationplatform)"}
    finally:
        prepared.close()
    result = run_scenario(from_package)
    assert result.ok, result.error
    assert len(result.frame) == 2001

    coarse = replace(scenario, run=replace(scenario.run, algorithm="jacobi"))
    prepared = prepare(coarse)
    prepared.close()
    assert any("run.jacobi_step" in w for w in prepared.warnings), prepared.warnings
