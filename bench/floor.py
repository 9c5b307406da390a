"""The compute floor: the monolithic example FMU (the whole closed loop in one FMU) alone.

``fmus/<Example>.fmu`` holds the same blocks with the same parameters as the
scenario's system, wired inside one model, so it does the same arithmetic per
step with no co-simulation at all.  Stepped with fmpy's ``FMU2Slave`` at the
scenario's macro step (``internalStepSize`` set to the step, so one RK4 step per
``fmi2DoStep`` as in each block FMU), only ``doStep`` in the timed loop: this is
what the closed loop costs when nothing is exchanged.  The same FMU as a
one-component system in the harness (compiled core) gives the time inside its
``fmi2DoStep`` without fmpy's per-call Python, the floor proper.
"""

from __future__ import annotations

import shutil
import tempfile
import time
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from bench.harness import run_harness
from pyharness.scenario import Record, Run, Scenario
from sspsystem.ssp import write_ssd
from sspsystem.system import Component, System

__all__ = ["floor_core", "floor_fmpy"]


def floor_fmpy(fmu: Path, step: float, span: float, start: float = 0.0) -> dict:
    """Wall time of ``span / step`` calls of ``FMU2Slave.doStep`` at ``step``."""
    md = read_model_description(str(fmu))
    directory = extract(str(fmu), unzipdir=tempfile.mkdtemp(prefix="hexlow-bench-floor-"))
    slave = FMU2Slave(guid=md.guid, unzipDirectory=directory,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="floor")
    steps = round(span / step)
    try:
        slave.instantiate()
        vr = {v.name: v.valueReference for v in md.modelVariables}
        slave.setupExperiment(startTime=start)
        if "internalStepSize" in vr:
            slave.setReal([vr["internalStepSize"]], [step])
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        do_step = slave.doStep
        began = time.perf_counter()
        for n in range(steps):
            do_step(start + n * step, step)
        wall = time.perf_counter() - began
        slave.terminate()
        slave.freeInstance()
    finally:
        shutil.rmtree(directory, ignore_errors=True)
    return {"wall_s": wall, "steps": steps, "us_per_step": wall / steps * 1e6}


def floor_core(fmu: Path, step: float, span: float, record_interval: float | None,
               directory: Path) -> dict:
    """The monolithic FMU as a one-component system in the harness: wall and doStep time."""
    ssd = Path(directory) / f"floor_{fmu.stem}.ssd"
    if not ssd.exists():
        write_ssd(System(f"floor_{fmu.stem}", {"m": Component("m", fmu.resolve(), {},
                                                              {"internalStepSize": step})}, []), ssd)
    scenario = Scenario(name=f"floor_{fmu.stem}", path=None, system=ssd,
                        run=Run(start_time=0.0, stop_time=span, step=step),
                        record=Record(interval=record_interval))
    return run_harness(scenario)
