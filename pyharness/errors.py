"""Exceptions of the harness, and the exit codes the CLI maps them to.

Bad input (a file, key, FMU, variable or connection that is wrong) is told apart
from a simulation that started and failed: CI pipelines act differently on them.
"""

from __future__ import annotations

from sspsystem.errors import SSPError

__all__ = [
    "BAD_INPUT",
    "EXIT_BAD_INPUT",
    "EXIT_CHECKS_FAILED",
    "EXIT_OK",
    "EXIT_SIMULATION_FAILED",
    "FMUCallError",
    "HarnessError",
    "InputError",
    "RunInterrupted",
    "RunTerminated",
    "RunTimeout",
    "SimulationError",
    "exit_code_of_signal",
]

EXIT_OK = 0
EXIT_BAD_INPUT = 2
EXIT_SIMULATION_FAILED = 3
#: the run completed and a declared check (or the comparison with a reference) failed
EXIT_CHECKS_FAILED = 4


def exit_code_of_signal(signum: int) -> int:
    """The shell's exit code of a run ended by signal ``signum``: 130 for SIGINT, 143 for SIGTERM."""
    return 128 + signum


class HarnessError(Exception):
    """Base class of the harness's errors."""


class InputError(HarnessError):
    """A scenario, system description, FMU or connection that is wrong; names the file and key."""


#: bad input, what exits 2: the harness's own and the system model's (a wrong .ssd, .ssp, unit
#: or connection, :class:`sspsystem.errors.SSPError`)
BAD_INPUT = (InputError, SSPError)


class SimulationError(HarnessError):
    """A run that started and failed: names the time, the instance and, where known, the variable.

    ``time`` is the time of the failed step's start; results up to the last good
    step are kept by the runner.
    """

    def __init__(self, message: str, time: float, instance: str | None = None,
                 variable: str | None = None) -> None:
        super().__init__(message)
        self.time = time
        self.instance = instance
        self.variable = variable


class RunTimeout(SimulationError):
    """A run that went on longer than its ``run.timeout_s`` (or ``--timeout``) of wall time."""


class RunTerminated(HarnessError):
    """An FMU asked to end the run (``fmi2Discard`` with ``fmi2Terminated``): the run is complete.

    ``time`` is the time of the last row recorded, the end of the last macro step every
    component completed."""

    def __init__(self, instance: str, time: float) -> None:
        super().__init__(f"terminated by {instance} at t = {time:.16g}")
        self.instance = instance
        self.time = time


class RunInterrupted(HarnessError):
    """A run ended by SIGINT or SIGTERM (``signum``) at simulated time ``time``; what it computed is kept."""

    def __init__(self, signum: int, time: float) -> None:
        import signal

        super().__init__(f"interrupted by {signal.Signals(signum).name} at t = {time:.16g}")
        self.signum = signum
        self.time = time


class FMUCallError(SimulationError):
    """An FMI call that returned fmi2Discard, fmi2Error or fmi2Fatal."""

    STATUS = ("fmi2OK", "fmi2Warning", "fmi2Discard", "fmi2Error", "fmi2Fatal", "fmi2Pending")

    def __init__(self, instance: str, function: str, status: int, time: float,
                 log: list[str] | None = None) -> None:
        self.function = function
        self.status = status
        self.log = log or []
        name = self.STATUS[status] if 0 <= status < len(self.STATUS) else f"status {status}"
        if function.startswith("fmi3"):
            name = name.replace("fmi2", "fmi3")
        detail = f": {self.log[-1]}" if self.log else ""
        if status == 5:  # fmi2Pending: an asynchronous fmi2DoStep, which FMI 2.0 lets an FMU choose
            detail += " (an asynchronous step; the harness steps FMUs synchronously and does not wait)"
        super().__init__(f"{instance}: {function} returned {name} at t = {time:.16g}{detail}",
                         time, instance)
