"""The harness on a scenario: wall time, time inside the FMUs, the master's own time.

A run is :func:`pyharness.runner.run_scenario` without an output directory: load
and check, instantiate and initialise, step, terminate.  ``wall`` is the runner's
``wall_time_s`` (initialisation, stepping, termination; not loading the FMUs),
``fmu`` its ``fmu_time_s`` (inside ``fmi2DoStep``, clocked around each call).
What is left is the master's: gathering and scattering values, the
``fmi2Set``/``fmi2Get`` calls, recording, and the clock itself.
"""

from __future__ import annotations

from pyharness.runner import prepare, simulate
from pyharness.scenario import Scenario

__all__ = ["run_harness"]


def run_harness(scenario: Scenario) -> dict:
    """One run; the numbers per run, per FMU and per macro step."""
    prepared = prepare(scenario)
    try:
        n_fmus = len(prepared.fmus)
        result = simulate(prepared)
    finally:
        prepared.close()
    m = result.metrics
    steps = scenario.run.n_steps
    wall, fmu = m["wall_time_s"], m.get("fmu_time_s", 0.0)
    span = scenario.run.stop_time - scenario.run.start_time
    return {
        "ok": result.ok,
        "error": result.error,
        "steps": steps,
        "fmus": n_fmus,
        "wall_s": wall,
        "fmu_s": fmu,
        "real_time_factor": span / wall if wall > 0 else None,
        "us_per_step": wall / steps * 1e6,
        "fmu_us_per_step": fmu / steps * 1e6,
        "overhead_us_per_fmu_step": (wall - fmu) / (steps * n_fmus) * 1e6,
        "fmu_us_per_step_by_instance": {k: v / steps * 1e6
                                        for k, v in m.get("fmu_time_by_instance_s", {}).items()},
    }
