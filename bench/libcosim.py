"""The same system in OSP libcosim: the scenario as an ``.ssp``, at the same macro step.

The scenario is packaged with :func:`pyharness.package.package_scenario` (its
FMUs, connections and parameter values, the same file ``pyharness package``
writes), and run by ``CosimExecution.from_ssp_file`` at the scenario's step,
which libcosim takes in whole nanoseconds.  Only ``simulate_until`` is timed (it
initialises the FMUs on its first call, as the harness's wall time does); loading
the package is reported apart.  libcosim's fixed-step algorithm is Jacobi-like:
every FMU reads its inputs as they were at the start of the macro step.
No observer is attached, so libcosim records nothing while the harness records
its usual signals: the comparison is if anything unfair to the harness.
"""

from __future__ import annotations

import time
from pathlib import Path

from pyharness.package import package_scenario
from pyharness.scenario import Scenario

__all__ = ["available", "package", "run_libcosim"]


def available() -> str | None:
    """None when libcosimpy imports, else why not."""
    try:
        import libcosimpy.CosimExecution  # noqa: F401
    except Exception as error:  # noqa: BLE001
        return f"libcosimpy unavailable: {error}"
    return None


def nanoseconds(step: float) -> int:
    """``step`` in whole nanoseconds; refuses a step that is not one."""
    ns = round(step * 1e9)
    if ns <= 0 or abs(ns * 1e-9 - step) > 1e-6 * step:
        raise ValueError(f"macro step {step!r} s is not a whole number of nanoseconds")
    return ns


def package(scenario: Scenario, directory: Path) -> Path:
    return package_scenario(scenario, Path(directory) / f"{scenario.name}.ssp")


def run_libcosim(ssp: Path, step: float, span: float) -> dict:
    """Load ``ssp`` and simulate ``span`` seconds at ``step``; wall times of both."""
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.ERROR)
    ns = nanoseconds(step)
    began = time.perf_counter()
    execution = CosimExecution.from_ssp_file(ssp_path=str(ssp), step_size=ns)
    loaded = time.perf_counter()
    ok = execution.simulate_until(target_time=round(span / step) * ns)
    done = time.perf_counter()
    n_fmus = execution.num_slaves()
    steps = round(span / step)
    wall = done - loaded
    del execution
    return {"ok": bool(ok), "load_s": loaded - began, "wall_s": wall, "steps": steps,
            "fmus": n_fmus, "us_per_step": wall / steps * 1e6,
            "us_per_fmu_step": wall / (steps * n_fmus) * 1e6 if n_fmus else None}
