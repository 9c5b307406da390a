"""The run's tolerance reaches every FMU (issue 29): ``run.tolerance`` (``--set run.tolerance=``)
goes to ``fmi2SetupExperiment`` with ``toleranceDefined = true``, the FMU's DefaultExperiment
tolerance where the scenario gives none (as fmpy does), and run.json says which.

The FMU is HexLow's ``Hover`` closed loop in Co-Simulation: its own integrator (adaptive TR-BDF2)
is error-controlled at the tolerance it is given, so the tolerance shows in its outputs.  The
second implementation is fmpy's Co-Simulation loop, which passes ``relative_tolerance`` (else the
DefaultExperiment's) to ``fmi2SetupExperiment`` too: at each tolerance the harness's run is fmpy's
(up to the last bits of the communication step, which fmpy computes as a difference of two
points), and the two tolerances give runs further apart than that by orders of magnitude.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from fmpy import simulate_fmu

from pyharness.cli import main

SIGNALS = ("x", "z", "phi", "theta")


def ssd(path: Path, fmu: Path) -> Path:
    path.write_text(
        '<?xml version="1.0" encoding="UTF-8"?>\n'
        '<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" '
        f'version="1.0" name="One"><ssd:System name="One"><ssd:Elements><ssd:Component name="hover" '
        f'source="{fmu}"/></ssd:Elements></ssd:System></ssd:SystemStructureDescription>\n')
    return path


@pytest.fixture(scope="module")
def runs(hexlow_fmus, tmp_path_factory):
    """The harness's and fmpy's runs of Hover (0.5 s, communication every 1 ms) at the
    DefaultExperiment's tolerance and at 1e-8."""
    fmu, out = hexlow_fmus["Hover"], tmp_path_factory.mktemp("tolerance")
    system = ssd(out / "hover.ssd", fmu)
    result = {}
    for tolerance in (None, 1e-8):
        where = out / str(tolerance)
        options = [] if tolerance is None else ["--set", f"run.tolerance={tolerance!r}"]
        assert main(["run", str(system), "--out", str(where), "--quiet", "--set", "run.stop_time=0.5",
                     "--set", "run.step=1e-3", *options]) == 0
        theirs = simulate_fmu(str(fmu), fmi_type="CoSimulation", stop_time=0.5, output_interval=1e-3,
                              relative_tolerance=tolerance, output=list(SIGNALS))
        result[tolerance] = (pd.read_csv(where / "results.csv"), json.loads((where / "run.json").read_text()),
                             theirs)
    return result


def test_the_tolerance_given_and_its_source_are_in_run_json(runs):
    _, default, _ = runs[None]
    _, tight, _ = runs[1e-8]
    assert default["fmus"]["hover"]["tolerance"] == {"value": 1e-6, "from": "DefaultExperiment"}
    assert tight["fmus"]["hover"]["tolerance"] == {"value": 1e-8, "from": "run.tolerance"}
    assert tight["experiment"]["tolerance"] == {"value": 1e-8, "from": "scenario"}
    assert default["experiment"]["tolerance"]["value"] is None


def test_a_cosimulation_fmu_integrates_at_the_run_s_tolerance_as_fmpy_passes_it(runs):
    apart = {}
    for tolerance, (ours, _, theirs) in runs.items():
        assert len(ours) == len(theirs) == 501
        for s in SIGNALS:
            scale = max(1e-3, float(np.max(np.abs(theirs[s]))))
            assert np.max(np.abs(ours[f"hover.{s}"].to_numpy() - theirs[s])) <= 1e-11 * scale, (tolerance, s)
    for s in SIGNALS:
        a, b = runs[None][0][f"hover.{s}"].to_numpy(), runs[1e-8][0][f"hover.{s}"].to_numpy()
        apart[s] = float(np.max(np.abs(a - b)))
    # the FMU's integrator did take 1e-8: its run moved by far more than the agreement above
    assert apart["z"] > 1e-9, apart
