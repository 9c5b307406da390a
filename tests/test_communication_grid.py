"""The closed-loop FMUs in Co-Simulation are not chaotic in round-off: communication points
computed as ``t + h`` (as the FMU Compliance Checker does) instead of ``t0 + k*h`` change no output
by more than about the integrator's tolerance, relative to the output's range.

With the old fixed-step RK4 (issue 13), moving the points by 3e-12 s turned
MisoperationWithoutPlanners' yaw by 360 degrees and Flight60's roll by 1.25 degrees.  The
adaptive TR-BDF2 integrator's error is of the order of its tolerance (the DefaultExperiment's
1e-6), so two grids agree to that order, not to round-off: the step-size control takes a
different step sequence once an error estimate falls on the other side of its threshold.
Measured at rtol 1e-6 (relative to max(range, 1e-3)), 2026-12-19: at most 6e-7 everywhere except
Flight60 (psi 1.4e-6) and Flight60FLC (phi 4.3e-6; 1.5e-6 at rtol 1e-7: the FLC's clamps are kinks
inside ``noEvent``, crossed without an event); after issue 15's ALCGP (eq 12), Case2Landing
1.6e-6 (psi).  The bound is therefore 5e-6, a few times the tolerance: round-off no longer
decides the flight, the integrator's error control does.
"""

from __future__ import annotations

import shutil

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

OUTPUTS = ("x", "y", "z", "phi", "theta", "psi")
BOUND = 5e-6
#: the ablation without planners overturns at 8.0 s and tumbles, a chaotic motion: compared
#: up to the overturn
STOP = {"MisoperationWithoutPlanners": 7.9}
#: the others are a minute of CPU together: the slow tier
FAST = ["Hover", "Case2Landing", "MisoperationWithoutPlanners"]
SLOW = ["HoverDisturbed", "Case1Takeoff", "Case2LandingPID", "Case2LandingFLC", "Flight60",
        "Flight60FLC", "MisoperationWithPlanners"]


def _simulate(path, accumulate: bool, stop: float | None) -> np.ndarray:
    """The outputs at every communication point of a CS run at the FMU's DefaultExperiment."""
    md = read_model_description(str(path))
    ex = md.defaultExperiment
    h, t0 = float(ex.stepSize), float(ex.startTime or 0.0)
    stop = float(stop if stop is not None else ex.stopTime)
    refs = {v.name: v.valueReference for v in md.modelVariables}
    vrs = [refs[n] for n in OUTPUTS]
    unzipped = extract(str(path))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.coSimulation.modelIdentifier,
                    instanceName="grid")
    try:
        fmu.instantiate()
        fmu.setupExperiment(tolerance=float(ex.tolerance), startTime=t0, stopTime=stop)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        rows = [fmu.getReal(vrs)]
        t = t0
        for k in range(int(round((stop - t0) / h))):
            t_next = t + h if accumulate else t0 + (k + 1) * h
            fmu.doStep(currentCommunicationPoint=t, communicationStepSize=t_next - t)
            t = t_next
            rows.append(fmu.getReal(vrs))
        fmu.terminate()
        fmu.freeInstance()
    finally:
        shutil.rmtree(unzipped, ignore_errors=True)
    return np.array(rows)


def _check(name: str, hexlow_fmus) -> None:
    grid = _simulate(hexlow_fmus[name], False, STOP.get(name))
    drift = _simulate(hexlow_fmus[name], True, STOP.get(name))
    assert grid.shape == drift.shape
    scale = np.maximum(np.ptp(grid, axis=0), 1e-3)
    relative = np.max(np.abs(grid - drift), axis=0) / scale
    bound = BOUND
    worst = dict(zip(OUTPUTS, relative))
    assert max(worst.values()) <= bound, (
        f"{name}: t + h instead of k*h moves outputs by (relative to range) "
        + ", ".join(f"{k} {v:.2g}" for k, v in worst.items()) + f"; bound {bound:g}")


@pytest.mark.parametrize("name", FAST)
def test_communication_grid_does_not_matter(name, hexlow_fmus):
    _check(name, hexlow_fmus)


@pytest.mark.slow
@pytest.mark.parametrize("name", SLOW)
def test_communication_grid_does_not_matter_slow(name, hexlow_fmus):
    _check(name, hexlow_fmus)
