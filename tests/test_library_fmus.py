"""The library's closed-loop criteria, on the exported monolithic FMUs.

Each example FMU runs in Co-Simulation with its internal RK4 at 1e-4 s (the step the
SMC's fast poles need, docs/paper-notes.md); the checks are those of the library
issue: the undisturbed take-off and hover settles to 1 cm and 0.1 deg, and under the
default disturbances the SMC holds roll and pitch within 2 deg in steady hover.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

BLOCKS = ["Hexacopter", "CGPlanner", "SMC", "PID", "FLC", "Reference", "Disturbance"]


def _run(path, stop, outputs):
    return simulate_fmu(str(path), stop_time=stop, output_interval=0.01,
                        start_values={"internalStepSize": 1e-4, "fixedStepSolver": True}, output=outputs)


@pytest.mark.parametrize("name", BLOCKS)
def test_block_fmus_validate(hexlow_fmus, name):
    assert validate_fmu(str(hexlow_fmus[name])) == []


def test_hover_settles(hexlow_fmus):
    r = _run(hexlow_fmus["Hover"], 15.0, ["plant.z", "planner.z_d", "plant.phi", "plant.theta"])
    steady = r["time"] > 10.0
    assert np.max(np.abs(r["planner.z_d"][steady] - r["plant.z"][steady])) < 0.01
    assert abs(r["plant.z"][-1] - 5.0) < 0.01
    assert np.max(np.abs(np.degrees(r["plant.phi"][steady]))) < 0.1
    assert np.max(np.abs(np.degrees(r["plant.theta"][steady]))) < 0.1


def test_disturbed_hover_within_2_degrees(hexlow_fmus):
    r = _run(hexlow_fmus["HoverDisturbed"], 12.0, ["plant.phi", "plant.theta", "plant.overturned"])
    steady = r["time"] > 8.0
    assert np.max(np.abs(np.degrees(r["plant.phi"][steady]))) < 2.0
    assert np.max(np.abs(np.degrees(r["plant.theta"][steady]))) < 2.0
    assert not np.any(r["plant.overturned"])


def test_misoperation_enters_after_the_planners(hexlow_fmus):
    # the misoperation is added after ATCGP: the planners cannot zero it (the ablation is not decided
    # by construction); with them on ALCGP answers the attitude error by raising z_d
    names = ["plant.phi", "planner.z_d", "plant.tipHeight"]
    on = _run(hexlow_fmus["MisoperationWithPlanners"], 14.0, names)
    off = _run(hexlow_fmus["MisoperationWithoutPlanners"], 14.0, names)
    for r in (on, off):
        assert np.max(np.abs(r["plant.phi"])) > math.radians(30)
    assert np.max(on["planner.z_d"]) > 0.5 + 2.0 and np.max(off["planner.z_d"]) == pytest.approx(0.5)
