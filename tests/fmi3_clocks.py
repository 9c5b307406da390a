"""A small FMI 3.0 importer that drives input clocks, for the tests of clocked FMI 3.0 FMUs.

fmpy's ``simulate_fmu`` and fmusim (0.0.39) do not activate time-based clocks in Model Exchange
or Co-Simulation, so the FMI 3.0 FMU of a model with ``sample()`` refuses to run in them; this
one does what FMI 3.0 asks of an importer (2.2.9): it reads each clock's interval and first
tick (``fmi3GetIntervalDecimal``, ``fmi3GetShiftDecimal``) in Initialization Mode, stops at
every tick and activates the clocks due there (``fmi3SetClock`` in Event Mode), then iterates
``fmi3UpdateDiscreteStates``.  Co-Simulation with Event Mode and early return; Model Exchange
for models without continuous states (no integrator here: the tests' clocked models have none).
"""

from __future__ import annotations

import math
import shutil
from ctypes import c_int
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi3 import FMU3Model, FMU3Slave, fmi3Float64, fmi3ValueReference

__all__ = ["simulate_clocked"]


def _ticks(fmu, clocks: list[int], start: float, stop: float) -> list[tuple[float, list[int]]]:
    n = len(clocks)
    vrs = (fmi3ValueReference * n)(*clocks)
    intervals, shifts, qualifiers = (fmi3Float64 * n)(), (fmi3Float64 * n)(), (c_int * n)()
    fmu.getIntervalDecimal(vrs, intervals, qualifiers)
    fmu.getShiftDecimal(vrs, shifts)
    ticks: dict[float, list[int]] = {}
    for vr, interval, shift in zip(clocks, intervals, shifts):
        for k in range(int(math.floor((stop - start - shift) / interval + 1e-9)) + 1):
            t = start + shift + k * interval
            key = next((s for s in ticks if abs(s - t) <= 1e-12 * max(1.0, abs(t))), t)
            ticks.setdefault(key, []).append(vr)
    return sorted(ticks.items())


def _event(fmu, due: list[int]) -> None:
    """Event Mode: the due clocks activated, the event iteration to its end."""
    if due:
        fmu.setClock(due, [True] * len(due))
    while True:
        need_update, terminate, *_ = fmu.updateDiscreteStates()
        if terminate:
            raise RuntimeError("the FMU asked to terminate")
        if not need_update:
            return


def simulate_clocked(path: Path | str, fmi_type: str, stop_time: float, output_interval: float,
                     names: list[str], work: Path) -> dict[str, np.ndarray]:
    """Run the FMU from 0 to ``stop_time``; the values of ``names`` (scalars) at each output
    point, after the events there."""
    md = read_model_description(str(path))
    by_name = {v.name: v for v in md.modelVariables}
    clocks = [v.valueReference for v in md.modelVariables if v.type == "Clock"]
    unzipped = extract(str(path), unzipdir=str(work / "unzipped"))
    kind = md.coSimulation if fmi_type == "CoSimulation" else md.modelExchange
    args = dict(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=kind.modelIdentifier,
                instanceName="clocked")
    fmu = FMU3Slave(**args) if fmi_type == "CoSimulation" else FMU3Model(**args)
    if fmi_type == "CoSimulation":
        fmu.instantiate(eventModeUsed=True, earlyReturnAllowed=True)
    else:
        fmu.instantiate()
        if md.numberOfContinuousStates:
            raise NotImplementedError("this importer has no integrator: Model Exchange for models "
                                      "without continuous states only")
    grid = [k * output_interval for k in range(int(round(stop_time / output_interval)) + 1)]
    rows: dict[str, list[float]] = {n: [] for n in names}

    def record():
        for n in names:
            v = by_name[n]
            get = {"Float64": fmu.getFloat64, "Int32": fmu.getInt32, "Boolean": fmu.getBoolean,
                   "Enumeration": fmu.getInt64}[v.type]
            rows[n].append(float(get([v.valueReference])[0]))

    try:
        fmu.enterInitializationMode(startTime=0.0, stopTime=stop_time)
        ticks = _ticks(fmu, clocks, 0.0, stop_time) if clocks else []
        fmu.exitInitializationMode()
        due_now = [vrs for t, vrs in ticks if abs(t) <= 1e-12]
        _event(fmu, due_now[0] if due_now else [])
        (fmu.enterStepMode if fmi_type == "CoSimulation" else fmu.enterContinuousTimeMode)()
        points = list(grid)
        tick_at: dict[float, list[int]] = {}
        for t, vrs in ticks:   # a tick on an output point is that point
            point = next((g for g in grid if abs(g - t) <= 1e-12 * max(1.0, abs(t))), t)
            tick_at[point] = vrs
            if point not in points:
                points.append(point)
        points.sort()
        time = 0.0
        record()
        for target in points[1:]:
            while time < target - 1e-12:
                if fmi_type == "CoSimulation":
                    event, terminate, early, reached = fmu.doStep(time, target - time)
                    time = reached if early else target
                    if terminate:
                        raise RuntimeError("the FMU asked to terminate")
                else:
                    fmu.setTime(target)
                    time, event = target, False
                due = tick_at.get(target, []) if abs(time - target) <= 1e-12 else []
                if due and time != target:   # the tick's own time, as the FMU computed it
                    time = target
                if event or due:
                    fmu.enterEventMode()
                    _event(fmu, due)
                    (fmu.enterStepMode if fmi_type == "CoSimulation" else fmu.enterContinuousTimeMode)()
            if target in grid:
                record()
        fmu.terminate()
    finally:
        fmu.freeInstance()
        shutil.rmtree(unzipped, ignore_errors=True)
    return {n: np.array(v) for n, v in rows.items()}
