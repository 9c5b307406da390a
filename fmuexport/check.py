"""Check built FMUs the way an importer would: validate, then simulate in ME and CS.

``python -m fmuexport check fmus/*.fmu`` is the main job's last step.  For each
FMU: fmpy's validation must report no problem, and a run of its default
experiment in Model Exchange (fmpy's CVode, reporting 5000 points: a variable-step
solver's output interval is only where it reports) and in Co-Simulation (the FMU's
own solver, communicating at the experiment's stepSize as an importer's default)
must end at the stop time with finite outputs.  Each FMU is checked in its own
process (:func:`check_fmu_isolated`): one that crashes, aborts or hangs is a
failed check, and the others are still checked.
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

__all__ = ["CHECK_TIMEOUT_S", "CheckResult", "check_fmu", "check_fmu_isolated", "check_fmus"]

#: how long the check of one FMU may take before it counts as hung
CHECK_TIMEOUT_S = 600.0


@dataclass
class CheckResult:
    path: Path
    problems: list[str] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not self.problems


def check_fmu(path: Path) -> CheckResult:
    result = CheckResult(path)
    result.problems += [f"validation: {p}" for p in validate_fmu(str(path))]
    if result.problems:
        return result
    md = read_model_description(str(path))
    experiment = md.defaultExperiment
    stop = float(experiment.stopTime) if experiment and experiment.stopTime else 1.0
    # CS: the communication step an importer takes, the experiment's stepSize, else 500 intervals;
    # ME: CVode chooses its own steps, the interval is only where it reports (1e-4 s, fmpy's own
    # default, would make fmpy's Python loop, not the FMU, the cost of the check). Not coarser than
    # stop/5000: CVode takes at most 500 steps between two reports (its mxstep), too few over
    # stop/500 = 0.12 s for the tuned Table 1 FLC's fast, lightly damped roll (Flight60FLC stopped
    # at 2.47 s; at 12 ms it runs in 0.9 s)
    step = float(experiment.stepSize) if experiment and experiment.stepSize else stop / 500
    for kind, interval in (("ModelExchange", max(step, stop / 5000)), ("CoSimulation", step)):
        try:
            out = simulate_fmu(str(path), fmi_type=kind, stop_time=stop, output_interval=interval)
        except Exception as error:  # noqa: BLE001 - any failure of the run is the finding
            result.problems.append(f"{kind}: {type(error).__name__}: {error}")
            continue
        if abs(out["time"][-1] - stop) > 1e-9 * max(1.0, stop):
            result.problems.append(f"{kind}: ended at t = {out['time'][-1]:.16g}, not {stop:.16g}")
        for name in out.dtype.names[1:]:
            values = np.asarray(out[name], dtype=float)
            if not np.all(np.isfinite(values)):
                result.problems.append(f"{kind}: {name} is not finite")
    return result


_CHILD = """
import json, sys
from fmuexport.check import check_fmu
result = check_fmu(sys.argv[1])
with open(sys.argv[2], "w") as f:
    json.dump(result.problems, f)
"""


def check_fmu_isolated(path: Path, timeout_s: float = CHECK_TIMEOUT_S) -> CheckResult:
    """:func:`check_fmu` in a child process: a crash, abort, ``exit()`` or hang of the FMU is a
    problem of this FMU's check, not the end of the checker."""
    result = CheckResult(Path(path))
    with tempfile.TemporaryDirectory(prefix="fmuexport-check-") as work:
        report = Path(work) / "problems.json"
        try:
            child = subprocess.run([sys.executable, "-c", _CHILD, str(path), str(report)],
                                   timeout=timeout_s, stdout=subprocess.DEVNULL)
        except subprocess.TimeoutExpired:
            result.problems.append(f"the check did not finish within {timeout_s:g} s (the FMU hangs?)")
            return result
        if child.returncode < 0:
            try:
                name = signal.Signals(-child.returncode).name
            except ValueError:
                name = f"signal {-child.returncode}"
            result.problems.append(f"the check's process died of {name} (the FMU crashed)")
        elif not report.exists():
            result.problems.append(f"the check's process exited with status {child.returncode} "
                                   "before reporting (the FMU called exit()?)")
        else:
            result.problems += json.loads(report.read_text())
    return result


def check_fmus(paths, jobs: int | None = None):
    """:func:`check_fmu_isolated` of each of ``paths``, ``jobs`` at a time (default: one per core),
    yielded in the order of ``paths`` as each becomes available."""
    from concurrent.futures import ThreadPoolExecutor

    # each check is a child process: threads only wait for them
    with ThreadPoolExecutor(max_workers=max(1, jobs or os.cpu_count() or 1)) as pool:
        for future in [pool.submit(check_fmu_isolated, Path(p)) for p in paths]:
            yield future.result()
