"""Rollback: an algorithm wrapped so that a failed macro step is redone as two half steps.

Before each macro step every FMU's state is saved (one reused FMU state per instance,
``fmi2GetFMUstate``), with the bus and its Strings.  When the step fails (fmi2Discard or fmi2Error,
or a non-finite output) all FMUs are restored (``fmi2SetFMUstate``) and the step is retried as
two half steps, recursively, ``max_retries`` levels deep at most.  An FMU that asks to end the run
is never retried.  It needs every FMU to save its state and to vary its step
(``canGetAndSetFMUstate``, ``canHandleVariableCommunicationStepSize``).
"""

from __future__ import annotations

import numpy as np

from pyharness.algorithm import Algorithm, StepFailed
from pyharness.errors import SimulationError

__all__ = ["Rollback"]


class Rollback(Algorithm):
    """``inner``'s macro step, retried in halves ``max_retries`` levels deep when it fails."""

    def __init__(self, inner: Algorithm, max_retries: int) -> None:
        super().__init__(inner.bus, inner.jacobi)
        self.inner = inner
        self.max_retries = max_retries
        self._saved_bus = np.empty_like(inner.bus.values)
        self._saved_strings: dict[str, str] = {}

    @property
    def fmu_seconds(self) -> float:
        return self.inner.fmu_seconds

    @property
    def fmu_seconds_by(self) -> dict[str, float]:
        return self.inner.fmu_seconds_by

    def _save(self) -> None:
        for port in self.bus.ports:
            port.fmu.save_state()
        np.copyto(self._saved_bus, self.bus.values)
        self._saved_strings = dict(self.bus.strings)

    def _restore(self) -> None:
        for port in self.bus.ports:
            port.fmu.restore_state()
        np.copyto(self.bus.values, self._saved_bus)
        self.bus.strings.clear()
        self.bus.strings.update(self._saved_strings)

    def step(self, time: float, step: float) -> None:
        self._save()
        self._retry(time, step, 0)

    def _retry(self, time: float, step: float, depth: int) -> None:
        try:
            self.inner.step(time, step)
        except (StepFailed, SimulationError) as failure:
            if depth >= self.max_retries:
                raise failure
            self._restore()
            self.retries += 1
            half = step / 2
            self._retry(time, half, depth + 1)
            self._save()
            self._retry(time + half, half, depth + 1)
