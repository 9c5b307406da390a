"""Co-simulation of the closed loop against the monolithic example of the same case.

The system description is generated from the monolithic example (fmuexport.systems),
so both run the same blocks with the same parameters. They differ in one way: in
co-simulation each FMU's inputs are held over a macro step h (and the planner reads
the controller's U1 of the previous step, the one delayed connection of the loop),
which is a first-order perturbation in h. The monolithic FMU is run with an internal
RK4 step of 2.5e-5 s, below every macro step compared, so its own integration error
does not enter.

Tolerance: at h = 1e-4 s (the scenarios' step) the altitude agrees to 5 mm and roll/pitch
to 0.05 deg over the first 8 s of the hover case (measured: 9e-6 m); the bound leaves
room for the disturbed cases, where the hold error is larger.
"""

from __future__ import annotations

import numpy as np
import pytest
from fmpy import simulate_fmu

from pyharness.runner import run_scenario
from pyharness.scenario import load_scenario

STOP = 8.0


def _scenario(tmp_path, ssd, step):
    path = tmp_path / f"hover_{step:g}.toml"
    path.write_text(
        f'name = "hover"\nsystem = "{ssd}"\n[run]\nstop_time = {STOP}\nstep = {step!r}\n'
        '[record]\nsignals = ["plant.z", "plant.phi", "plant.theta", "plant.psi"]\ninterval = 0.01\n'
    )
    return load_scenario(path)


@pytest.fixture(scope="module")
def monolithic(hexlow_fmus):
    result = simulate_fmu(str(hexlow_fmus["Hover"]), stop_time=STOP, output_interval=0.01,
                          start_values={"internalStepSize": 2.5e-5, "fixedStepSolver": True},
                          output=["plant.z", "plant.phi", "plant.theta", "plant.psi"])
    return result


def _deviation(tmp_path, hexlow_systems, monolithic, step):
    result = run_scenario(_scenario(tmp_path, hexlow_systems["hover"], step))
    assert result.ok, result.error
    frame = result.frame
    assert np.allclose(frame["time"], monolithic["time"])
    return {name: float(np.max(np.abs(frame[f"plant.{name}"].to_numpy() - monolithic[f"plant.{name}"])))
            for name in ("z", "phi", "theta", "psi")}


def test_cosimulation_matches_monolithic(tmp_path, hexlow_systems, monolithic):
    d = _deviation(tmp_path, hexlow_systems, monolithic, 1e-4)
    assert d["z"] < 5e-3, d
    assert max(d["phi"], d["theta"]) < np.radians(0.05), d


def test_deviation_falls_with_the_macro_step(tmp_path, hexlow_systems, monolithic):
    # Measured: 4e-3, 9e-6, 5e-7 m at 2e-4, 1e-4, 5e-5 s.  The high-gain SMC amplifies the
    # hold error near its stability limit (h > 2e-4 s diverges), so the observed order
    # exceeds one there; below 5e-5 s the difference stops at ~5e-7 m.  The test asserts
    # at least first order (halving h at least halves the deviation) over that range.
    deviations = [_deviation(tmp_path, hexlow_systems, monolithic, h)["z"] for h in (2e-4, 1e-4, 5e-5)]
    ratios = [deviations[k] / deviations[k + 1] for k in range(2)]
    assert all(q >= 2.0 for q in ratios), (deviations, ratios)
