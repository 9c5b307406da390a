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

With the tuned Table 1 gains (stiffer loops) three slow cases exceed it at the FMU's own 1e-6,
measured 2026-12-20: Case1Takeoff phi 1.5e-5 (9.8e-6 rad of a 0.66 rad range), Case2LandingFLC
psi 9.3e-6 and Flight60 theta 1.7e-5. That is still the error control's doing, not round-off's,
when the difference shrinks with the tolerance (Case1Takeoff: 4.0e-7 at 1e-7); chaos would not.
So a case above the bound passes only if at a tenth of the tolerance it is within the bound and
at least 3 times smaller.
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
# Case2Landing (57 s on 2 cores) is in the slow tier for .ci/run's budget: Hover and the
# misoperation run keep a plant with a controller and one with planners in the default tier
FAST = ["Hover", "MisoperationWithoutPlanners"]
SLOW = ["HoverDisturbed", "Case1Takeoff", "Case2Landing", "Case2LandingPID", "Case2LandingFLC", "Flight60",
        "Flight60FLC", "MisoperationWithPlanners"]


def _simulate(path, accumulate: bool, stop: float | None, tolerance: float | None = None) -> np.ndarray:
    """The outputs at every communication point of a CS run at the FMU's DefaultExperiment
    (and its tolerance, unless ``tolerance`` is given)."""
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
        fmu.setupExperiment(tolerance=float(tolerance or ex.tolerance), startTime=t0, stopTime=stop)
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


def _moved(path, stop: float | None, tolerance: float | None = None) -> dict[str, float]:
    """Per output, how far t + h instead of k*h moves it, relative to its range."""
    grid = _simulate(path, False, stop, tolerance)
    drift = _simulate(path, True, stop, tolerance)
    assert grid.shape == drift.shape
    scale = np.maximum(np.ptp(grid, axis=0), 1e-3)
    return dict(zip(OUTPUTS, np.max(np.abs(grid - drift), axis=0) / scale))


def _shown(moved: dict[str, float]) -> str:
    return ", ".join(f"{k} {v:.2g}" for k, v in moved.items())


def _check(name: str, hexlow_fmus) -> None:
    path, stop = hexlow_fmus[name], STOP.get(name)
    worst = _moved(path, stop)
    if max(worst.values()) <= BOUND:
        return
    tolerance = float(read_model_description(str(path)).defaultExperiment.tolerance) / 10
    tighter = _moved(path, stop, tolerance)
    assert max(tighter.values()) <= BOUND and max(tighter.values()) * 3 <= max(worst.values()), (
        f"{name}: t + h instead of k*h moves outputs by (relative to range) {_shown(worst)} at the FMU's "
        f"tolerance and {_shown(tighter)} at {tolerance:g}; bound {BOUND:g}, and 3 times smaller at the tighter "
        "tolerance where above it")


@pytest.mark.parametrize("name", FAST)
def test_communication_grid_does_not_matter(name, hexlow_fmus):
    _check(name, hexlow_fmus)


@pytest.mark.slow
@pytest.mark.parametrize("name", SLOW)
def test_communication_grid_does_not_matter_slow(name, hexlow_fmus):
    _check(name, hexlow_fmus)
