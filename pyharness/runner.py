"""A scenario in, a run out: load the system, check it, simulate, measure, write.

:func:`prepare` does everything but stepping (it is ``validate``); :func:`simulate`
runs and returns a :class:`~pyharness.results.RunResult` whether the run
completed or failed; :func:`run_scenario` also writes it to disk.
"""

from __future__ import annotations

import fnmatch
import platform
import time as wallclock
from dataclasses import dataclass, replace
from pathlib import Path

import fmpy
import numpy as np

from pyharness import __version__
from pyharness.checks import check_signals
from pyharness.errors import InputError, SimulationError
from pyharness.fmu import FMUInstance
from pyharness.master import Master
from pyharness.ordering import Ordering, order_components
from pyharness.results import Recorder, RunResult, write_run
from pyharness.scenario import Scenario
from pyharness.ssp import read_system
from pyharness.system import System, check_against_fmus

__all__ = ["Prepared", "prepare", "run_scenario", "simulate"]


@dataclass
class Prepared:
    scenario: Scenario
    system: System
    fmus: dict[str, FMUInstance]
    ordering: Ordering
    recorded: list[str]
    parameters: dict[str, dict[str, object]]
    warnings: list[str]

    def close(self) -> None:
        for fmu in self.fmus.values():
            fmu.free()


def _recorded(scenario: Scenario, system: System, fmus: dict[str, FMUInstance]) -> list[str]:
    everything = [f"{name}.{v}" for name, fmu in fmus.items() for v in fmu.variables]
    patterns = scenario.record.signals
    if not patterns:
        chosen = {c.start for c in system.connections}
        chosen |= {f"{name}.{v}" for name, fmu in fmus.items()
                   for v, info in fmu.variables.items() if info.causality == "output"}
        return [s for s in everything if s in chosen]
    result: list[str] = []
    for pattern in patterns:
        matched = [s for s in everything if fnmatch.fnmatchcase(s, pattern)]
        if not matched:
            raise InputError(f"{scenario.path}: record.signals: {pattern!r} matches no variable")
        result += [s for s in matched if s not in result]
    return result


def prepare(scenario: Scenario) -> Prepared:
    """Load and check everything a run needs; raise :class:`InputError` on the first problem."""
    system = read_system(scenario.system)
    slot = scenario.controller
    if slot.choice is not None:
        component = system.component(slot.component, f"{scenario.path}: controller.component")
        if slot.fmus:
            system.components[component.name] = replace(component, source=slot.fmus[slot.choice])
    fmus: dict[str, FMUInstance] = {}
    try:
        for name, component in system.components.items():
            fmus[name] = FMUInstance(component.source, name)
        warnings = check_against_fmus(system, fmus)
        parameters: dict[str, dict[str, object]] = {n: dict(c.parameters)
                                                    for n, c in system.components.items()}
        if slot.choice is not None:
            for key, value in slot.parameters.get(slot.choice, {}).items():
                parameters[slot.component][key] = value
        for key, value in scenario.parameters.items():
            instance, _, variable = key.partition(".")
            if instance not in fmus:
                raise InputError(f"{scenario.path}: parameter {key!r}: no component {instance!r}")
            info = fmus[instance].variable(variable, f"{scenario.path}: parameter {key!r}")
            if info.causality not in ("parameter", "input"):
                raise InputError(f"{scenario.path}: parameter {key!r} is a {info.causality}, "
                                 "not a parameter")
            parameters[instance][variable] = value
        ordering = order_components(system, fmus)
        for c in ordering.delayed:
            warnings.append(f"feedthrough cycle: {c.start} -> {c.end} uses the previous macro step's value")
        for loop in ordering.algebraic_loops:
            warnings.append("algebraic loop through " + " -> ".join(loop))
        recorded = _recorded(scenario, system, fmus)
        check_signals(scenario.checks, scenario.errors, recorded,  # [checks] names, before the run
                      {f"{n}.{v}": i.type for n, f in fmus.items() for v, i in f.variables.items()}, list(fmus))
    except BaseException:
        for fmu in fmus.values():
            fmu.free()
        raise
    return Prepared(scenario, system, fmus, ordering, recorded, parameters, warnings)


def _metrics(scenario: Scenario, result_frame, wall: float, master: Master | None) -> dict:
    metrics: dict = {"wall_time_s": wall}
    t = result_frame["time"].to_numpy()
    if len(t) > 1:
        metrics["real_time_factor"] = (t[-1] - t[0]) / wall if wall > 0 else None
    if master is not None:
        metrics["fmu_time_s"] = master.fmu_seconds
        metrics["fmu_time_by_instance_s"] = dict(master.fmu_seconds_by)
        metrics["retries"] = master.retries
    errors = {}
    for name, spec in scenario.errors.items():
        for column in (spec.desired, spec.actual):
            if column not in result_frame:
                raise InputError(f"{scenario.path}: metrics.errors.{name}: {column!r} is not recorded")
        window = t >= spec.start
        e = (result_frame[spec.desired] - result_frame[spec.actual]).to_numpy()[window]
        errors[name] = {"rms": float(np.sqrt(np.mean(e * e))) if e.size else None,
                        "max_abs": float(np.max(np.abs(e))) if e.size else None,
                        "start": spec.start}
    metrics["errors"] = errors
    return metrics


def simulate(prepared: Prepared, progress=None) -> RunResult:
    scenario, run = prepared.scenario, prepared.scenario.run
    every = round((scenario.record.interval or run.step) / run.step)
    recorder = Recorder(prepared.recorded, run.n_steps // every + 2)
    master = Master(prepared.system, prepared.fmus, prepared.ordering, run, prepared.recorded)
    began = wallclock.perf_counter()
    status, error = "completed", None
    try:
        master.initialize(prepared.parameters, str(scenario.path))
        master.simulate(recorder, every, progress)
    except SimulationError as failure:
        status, error = "failed", failure
    finally:
        master.terminate()
    wall = wallclock.perf_counter() - began
    frame = recorder.frame()
    info = {
        "scenario": {"name": scenario.name, "path": str(scenario.path), "system": str(scenario.system),
                     "run": vars(run), "controller": scenario.controller.choice,
                     "parameters": prepared.parameters},
        "fmus": {name: {"path": str(f.path), "guid": f.guid,
                        "generationTool": f.model_description.generationTool,
                        "modelName": f.model_description.modelName}
                 for name, f in prepared.fmus.items()},
        "order": prepared.ordering.order,
        "warnings": prepared.warnings,
        "harness": {"pyharness": __version__, "fmpy": fmpy.__version__,
                    "python": platform.python_version()},
    }
    result = RunResult(frame=frame, status=status, info=info)
    if error is not None:
        result.error, result.error_time = str(error), error.time
        result.error_instance, result.error_variable = error.instance, error.variable
    result.metrics = _metrics(scenario, frame, wall, master)
    return result


def run_scenario(scenario: Scenario, out: Path | None = None, progress=None) -> RunResult:
    """Prepare, simulate and (if ``out`` is given) write; the FMUs are freed at the end."""
    prepared = prepare(scenario)
    try:
        result = simulate(prepared, progress)
    finally:
        prepared.close()
    if out is not None:
        write_run(result, Path(out))
    return result
