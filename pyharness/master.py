"""The fixed-step co-simulation master: it schedules macro steps and tells the observers.

The parts, as OSP libcosim splits them:

- the bus (:mod:`pyharness.bus`): every value read from an FMU in one NumPy vector, and each
  component's wiring, built once from the system and the FMUs' public data;
- the algorithm (:mod:`pyharness.algorithm`): Gauss-Seidel or Jacobi, one interface with two
  engines behind it, the Python engine and the compiled core (:mod:`pyharness.core.stepper`),
  bit for bit the same;
- rollback (:mod:`pyharness.rollback`), a wrapper around an algorithm;
- the observers: the recorder (:class:`~pyharness.results.Recorder`) and the Strings' recorder,
  told of the bus after every recorded step.

The master initializes the FMUs, picks the engine, steps the run in chunks (between which the
runner streams rows and looks at its timeout and at signals), turns a failed step into the error
the runner reports, and ends a run that an FMU asks to end.

*An FMU that asks to end the run* (``fmi2Discard`` from ``fmi2DoStep`` with
``fmi2GetBooleanStatus(fmi2Terminated)`` true) ends it as completed, with every
row so far (and the row of that step when the FMU completed it): see
:meth:`Master._end_run`.  It is never retried.
"""

from __future__ import annotations

import logging
import time as wallclock
from collections.abc import Callable

import numpy as np

from pyharness.algorithm import Algorithm, Observers, PythonEngine, Schedule, StepFailed, TerminateRequest
from pyharness.bus import Bus
from pyharness.errors import FMUCallError, RunTerminated
from pyharness.fmu import FMUInstance
from pyharness.inputs import InputTable
from pyharness.ordering import Ordering
from pyharness.results import Recorder, StringRecorder
from pyharness.rollback import Rollback
from pyharness.scenario import STEP_TOLERANCE, Run
from sspsystem.system import System

__all__ = ["Master"]

log = logging.getLogger(__name__)


class Master:
    """Runs ``system`` (loaded ``fmus``) over ``run`` in the order ``ordering``."""

    def __init__(self, system: System, fmus: dict[str, FMUInstance], ordering: Ordering, run: Run,
                 recorded: list[str], recorded_strings: list[str] | None = None,
                 inputs: InputTable | None = None) -> None:
        self.system = system
        self.fmus = fmus
        self.ordering = ordering
        self.run = run
        self.jacobi = run.algorithm == "jacobi"
        self.bus = Bus(system, fmus, ordering.order, recorded, recorded_strings, run.nonfinite, inputs)
        #: one warning per signal that was not finite where that did not stop the run
        self.warnings: list[str] = []
        self.strings = StringRecorder(self.bus.recorded_strings)
        self.rollback = run.rollback and all(f.can_get_set_state and f.can_vary_step for f in fmus.values())
        #: the Python engine: initialization, the end of a run an FMU asks to end, and the fallback
        self.python = PythonEngine(self.bus, self.jacobi)
        #: the algorithm stepping the run (:meth:`simulate` picks it)
        self.algorithm: Algorithm = Rollback(self.python, run.max_retries) if self.rollback else self.python
        #: the engine asked for and used, and why another was used (run.json ``engine``)
        self.engine = {"requested": run.engine, "used": "python", "reason": None}

    # -- what the runner reads -------------------------------------------------------

    @property
    def retries(self) -> int:
        return self.algorithm.retries

    @property
    def fmu_seconds(self) -> float:
        return self.algorithm.fmu_seconds

    @property
    def fmu_seconds_by(self) -> dict[str, float]:
        return self.algorithm.fmu_seconds_by

    @property
    def string_rows(self) -> list[tuple[float, list[str]]]:
        """The recorded String signals' rows."""
        return self.strings.rows

    def where(self) -> tuple[str, int] | None:
        """``(instance, step)`` being stepped now, where the engine knows it (the compiled core)."""
        return self.algorithm.where()

    def rows_recorded(self) -> int | None:
        """The rows the engine has recorded, read while it steps (None: the recorder's count is current)."""
        return self.algorithm.recorded_rows()

    # -- initialisation --------------------------------------------------------------

    def initialize(self, parameters: dict[str, dict[str, object]], where: str) -> None:
        """Instantiate, set parameters, and find consistent initial outputs."""
        start, stop = self.run.start_time, self.run.stop_time
        for name, fmu in self.fmus.items():
            fmu.instantiate()
            fmu.setup_experiment(start, stop)
            for variable, value in parameters.get(name, {}).items():
                fmu.set_value(variable, value, where)
        for fmu in self.fmus.values():
            fmu.enter_initialization_mode()
        self.bus.apply_inputs(start)  # an input file's values at the start feed the exchange below
        self.python.initial_outputs()
        # propagate the initial outputs through the connections until they settle
        values = self.bus.values
        for _ in range(len(self.fmus) + 1):
            before = values.copy()
            self.python.exchange(start)
            if np.array_equal(before.view(np.int64), values.view(np.int64)):  # bits: a Wide slot holds an integer
                break
        for fmu in self.fmus.values():
            fmu.exit_initialization_mode()
        self.python.exchange(start)
        self._warn_nonfinite()

    def _warn_nonfinite(self) -> None:
        """A warning (in :attr:`warnings`, which run.json and the CLI show), once, for each signal
        newly in :attr:`Bus.nonfinite`."""
        for signal, time in list(self.bus.nonfinite.items())[len(self.warnings):]:
            why = 'run.nonfinite = "warn"' if self.run.nonfinite == "warn" else "it feeds no input (run.nonfinite)"
            self.warnings.append(f"{signal} is not finite at t = {time:.16g} (the first time; not warned again): "
                                 f"{why}, so the run goes on and records it as it is")

    # -- stepping --------------------------------------------------------------------

    def _compiled(self) -> Algorithm | None:
        """The compiled engine, where it can step this run (numbers only, Co-Simulation FMUs, no
        rollback); None otherwise or without a compiler (then a warning)."""
        if self.run.engine != "compiled":
            return None
        newer = [n for n, f in self.fmus.items() if f.fmi_version != "2.0"]
        integrated = [n for n, f in self.fmus.items() if f.interface == "ModelExchange"]
        reason = (f"FMI {self.fmus[newer[0]].fmi_version} FMUs ({', '.join(newer)}): the compiled core calls "
                  "FMI 2.0 functions only" if newer
                  else "rollback" if self.rollback else "String signals" if self.bus.has_strings
                  else f"Model Exchange FMUs ({', '.join(integrated)}): integrated by the master in Python"
                  if integrated else None)
        if reason is None and not all(f.compiled_ok for f in self.fmus.values()):
            reason = "an FMU the compiled core cannot step"
        if reason is not None:
            self.engine["reason"] = reason
            return None
        from pyharness.core import CoreUnavailable
        from pyharness.core.stepper import CompiledEngine

        try:
            engine = CompiledEngine(self.bus, self.jacobi)
        except CoreUnavailable as unavailable:
            log.warning("compiled core unavailable, stepping in Python: %s", unavailable)
            self.engine["reason"] = f"the compiled core is unavailable: {unavailable}"
            return None
        self.engine["used"] = "compiled"
        return engine

    def simulate(self, recorder: Recorder, every: int,
                 progress: Callable[[int, int], None] | None = None) -> None:
        """Step from start to stop; raises :class:`SimulationError` on failure.

        The recorder holds every recorded row up to the last good step either way.
        """
        run = self.run
        recorder.attach(self.bus.signals, self.bus.kinds)
        observer = Observers([recorder, self.strings]) if self.strings.signals else recorder
        schedule = Schedule(run.start_time, run.step, every)
        observer.observe(run.start_time, self.bus)
        self.algorithm = self._compiled() or self.algorithm
        try:
            self._steps(schedule, observer, progress)
        except StepFailed as failure:
            raise failure.error from None
        except TerminateRequest as request:
            self._end_run(request, recorder, observer)
        finally:
            self._warn_nonfinite()

    def _steps(self, schedule: Schedule, observer, progress) -> None:
        """All macro steps, in chunks of about a quarter second at most (4096 steps when the FMUs
        are fast), ``progress`` called after each."""
        n_steps, algorithm = self.run.n_steps, self.algorithm
        chunk, first = 16, 0
        while first < n_steps:
            last = min(first + chunk, n_steps)
            began = wallclock.perf_counter()
            try:
                algorithm.run(first, last, schedule, observer)
            finally:
                self._warn_nonfinite()
            elapsed = wallclock.perf_counter() - began
            if elapsed > 0.5:
                chunk = max(16, int(chunk * 0.25 / elapsed))
            elif elapsed < 0.05 and chunk < 4096:
                chunk = min(4096, 2 * chunk)
            first = last
            if progress is not None:
                progress(last, n_steps)

    def _end_run(self, request: TerminateRequest, recorder: Recorder, observer) -> None:
        """An FMU asked to end the run (fmi2Discard with fmi2Terminated): raises RunTerminated.

        When it completed its step (its last successful time is the step's end, as the FMI
        Reference FMUs' Stair does), the others complete theirs too and the step's row is
        recorded; else the run ends with the rows of the steps before.  Never retried."""
        end = request.time + request.step
        while abs(request.last - end) <= STEP_TOLERANCE * max(1.0, abs(end)):
            try:
                self.python.complete(request.index, request.time, request.step)
            except TerminateRequest as another:  # a later component asks too, in the same step
                request = another
                continue
            except StepFailed as failure:
                raise failure.error from None
            if recorder.last_time is None or recorder.last_time < end:
                observer.observe(end, self.bus)
            raise RunTerminated(request.name, end)
        at = recorder.last_time
        raise RunTerminated(request.name, self.run.start_time if at is None else at)

    def terminate(self) -> None:
        for fmu in self.fmus.values():
            if fmu.failed:
                continue
            try:
                fmu.terminate()
            except FMUCallError:
                pass  # an FMU in the error state cannot terminate; it is freed all the same
