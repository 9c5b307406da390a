"""One example end to end: export, simulate in Model Exchange and in Co-Simulation, compare.

Everything of one example happens in its own directory (the FMU, ``me.csv``, ``cs.csv``, and
with plots a PNG per failing signal in ``plots/``), removed afterwards unless kept.  The time
limit is the example's: the export and both simulations share it.
"""

from __future__ import annotations

import shutil
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from regression.errors import RegressionError
from regression.exporter import Export, Exporter, export_example
from regression.plot import file_name, plot_signal
from regression.references import Example, read_reference
from regression.results import interface_record, record
from regression.simulate import Simulation, simulate
from regression.tube import DEFAULT_TOLERANCE, compare

__all__ = ["Job", "run_example"]


@dataclass(frozen=True)
class Job:
    """What one example needs besides itself: the library, the exporter, where to work, the time
    limit [s], the tube's relative tolerance, whether to keep the files and plot failing signals."""

    library: Path
    exporter: Exporter
    work: Path
    timeout: float
    tolerance: float = DEFAULT_TOLERANCE
    keep: bool = False
    plots: bool = False
    python: str = sys.executable


def _compare(example: Example, simulation: Simulation, job: Job, work: Path) -> dict:
    if not simulation.ok or example.csv is None:
        return interface_record(simulation, None, example.csv is not None)
    try:
        reference = read_reference(example)
        result = pd.read_csv(simulation.csv, dtype=float)
    except RegressionError as error:
        return interface_record(simulation, None, True, str(error))
    except (OSError, ValueError) as error:
        simulation.status, simulation.message = "failed", f"{simulation.csv}: unreadable result ({error})"
        return interface_record(simulation, None, True)
    arrays: dict[str, dict] | None = {} if job.plots else None
    comparison = compare(result, reference, example.signals, job.tolerance, arrays)
    entry = interface_record(simulation, comparison, True)
    if job.plots:
        for failed in comparison.failed:
            data = arrays.get(failed.signal)
            if data and len(data["t"]):
                path = work / "plots" / file_name(simulation.interface, failed.signal)
                plot_signal(path, f"{example.name} ({simulation.interface.upper()})", failed, data)
                entry["signals"][failed.signal]["plot"] = str(path)
    return entry


def run_example(example: Example, job: Job, measured: dict) -> dict:
    """Export, simulate and compare ``example``; its record (:func:`regression.results.record`)."""
    work = (job.work / example.name).resolve()
    if work.exists():
        shutil.rmtree(work)
    deadline = time.monotonic() + job.timeout
    export: Export = export_example(job.exporter, job.library.resolve(), example.name, work, job.timeout)
    entries: dict[str, dict | None] = {"me": None, "cs": None}
    if export.exported:
        for interface in ("me", "cs"):
            left = deadline - time.monotonic()
            if left <= 0:
                simulation = Simulation(interface, "timeout", f"the example's {job.timeout:g} s were spent before it")
            else:
                simulation = simulate(export.fmu, interface, example.experiment, example.signals, work, left,
                                      job.python)
            entries[interface] = _compare(example, simulation, job, work)
    result = record(example, export, entries["me"], entries["cs"], measured)
    if job.keep:
        result["work"] = str(work)
    else:
        shutil.rmtree(work, ignore_errors=True)
        result["export"]["fmu"] = None
    return result
