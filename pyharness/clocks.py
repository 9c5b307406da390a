"""FMI 3.0 clocks: what the harness does with an FMU that has them.

The harness is a fixed-step master of Co-Simulation and Model Exchange FMUs.  An FMU whose only
interface is Scheduled Execution (the Reference FMU ``Clocks``: input clocks ``inClock1`` periodic,
``inClock2`` triggered, ``inClock3`` countdown, output clock ``outClock``) is refused before the run,
with a message naming its clocks; so is a Co-Simulation or Model Exchange FMU with input clocks.
Why (docs/harness.md, "FMI 3.0"): a triggered input clock's ticks come from the importer, and
nothing in the FMU or in an SSP 1.0 system says when (the Reference FMUs' own scheduler example
hard-codes ``inClock2`` at 0, 1, 8 and 9 s); no independent importer here runs Scheduled
Execution to check a result against (fmpy 0.3.32's ``simulate_fmu`` refuses it, the Reference FMUs
keep no ``Clocks_out.csv``); and a result only the harness itself reproduces is not a result.
"""

from __future__ import annotations

from pyharness.errors import InputError

__all__ = ["clock_summary", "refuse_scheduled_execution"]


def clock_summary(model_description) -> list[str]:
    """``name (causality, intervalVariability)`` of each Clock variable."""
    return [f"{v.name} ({v.causality}, {v.intervalVariability or 'no intervalVariability'})"
            for v in model_description.modelVariables if v.type == "Clock"]


def refuse_scheduled_execution(model_description, where: str) -> None:
    """Raises :class:`InputError`: a Scheduled Execution FMU (one without Co-Simulation and Model
    Exchange) is not run."""
    clocks = clock_summary(model_description)
    raise InputError(
        f"{where}: an FMI 3.0 Scheduled Execution FMU (no CoSimulation or ModelExchange interface; clocks: "
        f"{', '.join(clocks) or 'none'}). The harness does not run Scheduled Execution: its fixed-step master "
        "steps Co-Simulation and Model Exchange FMUs, a triggered input clock's ticks would have to come "
        "from a schedule no SSP 1.0 system states, and no independent importer here checks such a run "
        "(docs/harness.md, 'FMI 3.0')")
