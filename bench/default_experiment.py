"""Each closed-loop FMU in Co-Simulation as another tool opens it: CPU per simulated second.

The FMU alone (fmpy's ``FMU2Slave``, only ``doStep`` timed, CPU time of this process), over
its DefaultExperiment (or the first ``span`` seconds of it), three ways:

* ``adaptive_default``: the adaptive TR-BDF2 at the DefaultExperiment's step (1e-4 s), what
  fmusim or the Compliance Checker get with the FMU's defaults;
* ``adaptive_10ms``: the same integrator with a communication step of 10 ms, a tool that
  chooses a coarser step;
* ``rk4_before``: what the FMUs did before issue 13, fixed-step RK4 at ``internalStepSize`` 1 ms
  with the old DefaultExperiment step of 10 ms (``fixedStepSolver = true``): the cost it had, not a
  usable flight (unstable on the SMC loops: the drift of issue 13).

fmpy's Python call per ``doStep`` is in every figure (about 2 us: 0.64 s of a 32 s Case 2 at
1e-4 s), the same for each.
"""

from __future__ import annotations

import shutil
import tempfile
import time
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

__all__ = ["CLOSED_LOOPS", "measure_default_experiments"]

CLOSED_LOOPS = ["Hover", "HoverDisturbed", "Case1Takeoff", "Case2Landing", "Case2LandingPID",
                "Case2LandingFLC", "Flight60", "Flight60FLC", "MisoperationWithPlanners",
                "MisoperationWithoutPlanners"]

WAYS = {
    "adaptive_default": {"step": None, "parameters": {}},
    "adaptive_10ms": {"step": 0.01, "parameters": {}},
    "rk4_before": {"step": 0.01, "parameters": {"fixedStepSolver": True, "internalStepSize": 1e-3}},
}


def _cpu_per_simulated_second(fmu: Path, step: float, stop: float, parameters: dict) -> dict:
    md = read_model_description(str(fmu))
    directory = extract(str(fmu), unzipdir=tempfile.mkdtemp(prefix="hexlow-bench-de-"))
    slave = FMU2Slave(guid=md.guid, unzipDirectory=directory,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="de")
    vr = {v.name: (v.valueReference, v.type) for v in md.modelVariables}
    steps = max(1, round(stop / step))
    try:
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        for name, value in parameters.items():
            ref, type_ = vr[name]
            (slave.setBoolean if type_ == "Boolean" else slave.setReal)([ref], [value])
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        do_step = slave.doStep
        began = time.process_time()
        for n in range(steps):
            do_step(n * step, step)
        cpu = time.process_time() - began
        slave.terminate()
        slave.freeInstance()
    finally:
        shutil.rmtree(directory, ignore_errors=True)
    return {"cpu_s": cpu, "simulated_s": steps * step, "cpu_per_simulated_s": cpu / (steps * step),
            "steps": steps}


def measure_default_experiments(fmu_dir: Path, span: float | None, log=print) -> dict:
    """For every closed loop and way, the CPU per simulated second; ``span`` None: the whole
    experiment."""
    results = {}
    for name in CLOSED_LOOPS:
        fmu = fmu_dir / f"{name}.fmu"
        experiment = read_model_description(str(fmu)).defaultExperiment
        stop = float(experiment.stopTime) if span is None else min(span, float(experiment.stopTime))
        row = {}
        for way, how in WAYS.items():
            step = how["step"] or float(experiment.stepSize)
            row[way] = _cpu_per_simulated_second(fmu, step, stop, how["parameters"])
        results[name] = row
        log(f"  {name:28s} " + "  ".join(f"{w} {r['cpu_per_simulated_s']:.4f}" for w, r in row.items())
            + "  (CPU s per simulated s)")
    return results
