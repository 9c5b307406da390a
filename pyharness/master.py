"""Fixed-step co-simulation masters: Gauss-Seidel and Jacobi, with optional rollback.

Macro step n goes from t_n = t_0 + n h to t_{n+1}; time is always computed so,
never accumulated.  Every value read from an FMU lands in one signal bus (a
NumPy vector); each component's inputs are gathered from it with ``take`` into
that component's preallocated input buffer.  Per macro step and component
that is one ``fmi2SetReal`` (and one per other type in use), one ``fmi2DoStep``
and one ``fmi2GetReal``.

Stepping in Python goes through a plan made once per run (:meth:`Master._plan`):
per component a tuple of bound methods, index arrays, buffers and untyped FMI
calls on ctypes objects, so a macro step looks nothing up and converts nothing.
The compiled core (:mod:`pyharness.core`) steps the same plan in C.

*Gauss-Seidel* steps the components in the order of
:mod:`pyharness.ordering`: a component reads the outputs that components before
it produced at t_{n+1}, and the others' at t_n.  *Jacobi* reads every input
from the bus as it was at t_n, so the order does not matter.

*An FMU that asks to end the run* (``fmi2Discard`` from ``fmi2DoStep`` with
``fmi2GetBooleanStatus(fmi2Terminated)`` true) ends it as completed, with every
row so far (and the row of that step when the FMU completed it): see
:meth:`Master._end_run`.  It is never retried.

*Rollback* (``run.rollback``): before each macro step the master saves every
FMU's state (one reused FMU state per instance); if a step fails (fmi2Discard or
fmi2Error, or a non-finite output), all FMUs are restored and the macro step is
retried as two half steps, recursively, ``run.max_retries`` times at most.
"""

from __future__ import annotations

import ctypes
import logging
import math
import time as wallclock
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from pyharness.errors import FMUCallError, InputError, RunTerminated, SimulationError
from pyharness.fmu import FMUInstance, IOBinding
from pyharness.ordering import Ordering
from pyharness.results import Recorder
from pyharness.scenario import STEP_TOLERANCE, Run
from sspsystem.system import System

__all__ = ["Master"]

log = logging.getLogger(__name__)

_WARNING, _DISCARD = 1, 2


def _finite(values: memoryview) -> bool:
    """True when every value is finite, and sometimes False when all are (then check exactly).

    ``math.fsum`` is exact: its result is NaN or infinite only if a value is, and it
    raises on an infinity of each sign or on an overflow of the sum (the false alarm)."""
    try:
        return math.isfinite(math.fsum(values))
    except (OverflowError, ValueError):
        return False


class _StepFailed(Exception):
    def __init__(self, error: SimulationError) -> None:
        self.error = error


class _Terminate(Exception):
    """Component ``index`` (``name``) of the order returned fmi2Discard from the step ``time`` ..
    ``time + step`` and asks to end the run; it completed up to ``last`` (fmi2LastSuccessfulTime)."""

    def __init__(self, name: str, index: int, time: float, step: float, last: float) -> None:
        self.name, self.index, self.time, self.step, self.last = name, index, time, step, last


@dataclass
class _Port:
    """A component's wiring: where its inputs come from, where its outputs go."""

    fmu: FMUInstance
    inputs: dict[str, IOBinding]
    input_sources: dict[str, np.ndarray]  # per type: bus indices
    input_factor: dict[str, np.ndarray | None]
    input_offset: dict[str, np.ndarray | None]
    outputs: dict[str, IOBinding]
    output_slots: dict[str, np.ndarray]  # per type: bus indices
    #: String inputs, the signals that feed them, String outputs read (connected or recorded)
    strings: tuple[list[str], list[str], list[str]] = ([], [], [])


class Master:
    """Runs ``system`` (loaded ``fmus``) over ``run`` in the order ``ordering``."""

    def __init__(self, system: System, fmus: dict[str, FMUInstance], ordering: Ordering, run: Run,
                 recorded: list[str], recorded_strings: list[str] | None = None) -> None:
        self.system = system
        self.fmus = fmus
        self.ordering = ordering
        self.run = run
        self.jacobi = run.algorithm == "jacobi"
        # Strings travel beside the numeric bus, by name: connections and recording (Python engine)
        string_connections = [c for c in system.connections
                              if fmus[c.start_element].variables.get(c.start_connector) is not None
                              and fmus[c.start_element].variables[c.start_connector].type == "String"]
        self.recorded_strings = list(recorded_strings or [])
        self.strings: dict[str, str] = {}
        self.string_rows: list[tuple[float, list[str]]] = []
        self.has_strings = bool(string_connections or self.recorded_strings)
        string_out: dict[str, list[str]] = {name: [] for name in system.components}
        for signal in [c.start for c in string_connections] + self.recorded_strings:
            instance, _, variable = signal.partition(".")
            if variable not in string_out[instance]:
                string_out[instance].append(variable)
        # the bus: every connection's source, and every recorded variable
        needed: dict[str, list[str]] = {name: [] for name in system.components}
        for c in system.connections:
            if c in string_connections:
                continue
            if c.start_connector not in needed[c.start_element]:
                needed[c.start_element].append(c.start_connector)
        for signal in recorded:
            instance, _, variable = signal.partition(".")
            if instance not in needed:
                raise InputError(f"recorded signal {signal!r}: no component {instance!r}")
            fmus[instance].variable(variable, f"recorded signal {signal!r}")
            if variable not in needed[instance]:
                needed[instance].append(variable)
        self.signals = [f"{i}.{v}" for i, names in needed.items() for v in names]
        slot = {s: k for k, s in enumerate(self.signals)}
        self.bus = np.zeros(len(self.signals))
        self.previous = np.zeros(len(self.signals))
        self.recorded_slots = np.array([slot[s] for s in recorded], dtype=np.intp)
        self.recorded = list(recorded)

        self.ports: dict[str, _Port] = {}
        for name in system.components:
            fmu = fmus[name]
            incoming = [c for c in system.connections if c.end_element == name and c not in string_connections]
            inputs = fmu.binding([c.end_connector for c in incoming])
            by_input = {c.end_connector: c for c in incoming}
            sources, factors, offsets = {}, {}, {}
            for t, b in inputs.items():
                cs = [by_input[n] for n in b.names]
                sources[t] = np.array([slot[c.start] for c in cs], dtype=np.intp)
                converts = any(c.converts for c in cs)
                factors[t] = np.array([c.factor for c in cs]) if converts else None
                offsets[t] = np.array([c.offset for c in cs]) if converts else None
            outputs = fmu.binding(needed[name])
            slots = {t: np.array([slot[f"{name}.{n}"] for n in b.names], dtype=np.intp)
                     for t, b in outputs.items()}
            strings_in = [c for c in string_connections if c.end_element == name]
            self.ports[name] = _Port(fmu, inputs, sources, factors, offsets, outputs, slots,
                                     ([c.end_connector for c in strings_in], [c.start for c in strings_in],
                                      string_out[name]))
        self.rollback = run.rollback and all(f.can_get_set_state and f.can_vary_step for f in fmus.values())
        self.retries = 0
        self.fmu_seconds = 0.0
        # time inside each component's fmi2DoStep, by instance (in stepping order)
        self.fmu_seconds_by = {name: 0.0 for name in ordering.order}
        self._steps: list[tuple] | None = None  # the stepping plan, made after instantiation
        self._string_source: dict[str, str] = {}  # Jacobi: the Strings at t_n
        self._saved_strings: dict[str, str] = {}  # rollback: the Strings at t_n
        self.stepper = None  # the compiled core's plan while it steps (its watchdog reads where it is)

    # -- data movement ---------------------------------------------------------------

    def _gather(self, port: _Port, source: np.ndarray) -> None:
        for t, b in port.inputs.items():
            if t == "Real":
                np.take(source, port.input_sources[t], out=b.values)
                if port.input_factor[t] is not None:
                    np.multiply(b.values, port.input_factor[t], out=b.values)
                    np.add(b.values, port.input_offset[t], out=b.values)
            else:
                b.values[:] = source[port.input_sources[t]]

    def _scatter(self, name: str, port: _Port, time: float) -> None:
        for t, b in port.outputs.items():
            self.bus[port.output_slots[t]] = b.values
            if t == "Real" and not np.all(np.isfinite(b.values)):
                bad = b.names[int(np.flatnonzero(~np.isfinite(b.values))[0])]
                raise SimulationError(f"{name}.{bad} is not finite at t = {time:.16g}",
                                      time, name, bad)

    def _exchange(self, source: np.ndarray, time: float) -> None:
        for name in self.ordering.order:
            port = self.ports[name]
            self._gather(port, source)
            port.fmu.set_inputs(port.inputs)
            self._set_strings(port, self.strings)
            port.fmu.get_outputs(port.outputs)
            self._get_strings(name, port)
            self._scatter(name, port, time)

    def _set_strings(self, port: _Port, source: dict[str, str]) -> None:
        names, signals, _ = port.strings
        if names:
            port.fmu.set_strings(names, [source.get(s, "") for s in signals])

    def _get_strings(self, name: str, port: _Port) -> None:
        outputs = port.strings[2]
        if outputs:
            for variable, value in zip(outputs, port.fmu.get_strings(outputs)):
                self.strings[f"{name}.{variable}"] = value

    def record_strings(self, time: float) -> None:
        """A row of the recorded String signals (beside the recorder's numeric row)."""
        if self.recorded_strings:
            self.string_rows.append((time, [self.strings.get(s, "") for s in self.recorded_strings]))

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
        # every output as the FMU starts it, so no input is first set from an empty bus (a 0 that
        # is no value of an Enumeration, say)
        # (a value that is not finite before the inputs are set is left to the exchange below)
        for name in self.ordering.order:
            port = self.ports[name]
            port.fmu.get_outputs(port.outputs)
            self._get_strings(name, port)
            for t, b in port.outputs.items():
                self.bus[port.output_slots[t]] = np.where(np.isfinite(b.values), b.values, 0.0)
        # propagate the initial outputs through the connections until they settle
        for _ in range(len(self.fmus) + 1):
            before = self.bus.copy()
            self._exchange(self.bus, start)
            if np.array_equal(before, self.bus):
                break
        for fmu in self.fmus.values():
            fmu.exit_initialization_mode()
        self._exchange(self.bus, start)

    # -- stepping --------------------------------------------------------------------

    def _plan(self) -> list[tuple]:
        """Per component, in order, everything one macro step needs, bound once.

        The arithmetic is :meth:`_gather` and :meth:`_scatter`'s, call for call."""
        source = self.previous if self.jacobi else self.bus
        steps = []
        for name in self.ordering.order:
            port = self.ports[name]
            fmu = port.fmu
            real = port.inputs.get("Real")
            gather = None
            if real is not None:
                gather = (port.input_sources["Real"], real.values,
                          port.input_factor["Real"], port.input_offset["Real"])
            others = [(port.input_sources[t], b.values) for t, b in port.inputs.items() if t != "Real"]
            real = port.outputs.get("Real")
            check = None
            if real is not None:
                # fsum over a memoryview of the buffer: a fast test that is finite
                # whenever every value is (see _finite)
                check = (port.output_slots["Real"], real.values,
                         memoryview(real.buffer).cast("B").cast("d")[: real.n], real.names)
            scatter = [(port.output_slots[t], b.values) for t, b in port.outputs.items() if t != "Real"]
            strings = port if any(port.strings) else None
            steps.append((name, fmu, gather, others, fmu.calls(port.inputs, "Set"),
                          fmu._untyped["fmi2DoStep"], fmu.handle, fmu.calls(port.outputs, "Get"),
                          check, scatter, strings))
        self._take = source.take
        self._source = source
        # the untyped fmi2DoStep's arguments: set once per call, passed as they are
        self._time_arg, self._step_arg, self._true_arg = ctypes.c_double(), ctypes.c_double(), ctypes.c_int(1)
        return steps

    def _step(self, time: float, step: float, first: int = 0) -> None:
        """One pass over all components from ``time`` to ``time + step`` (from component ``first``
        of the order on: the rest of a step begun elsewhere)."""
        if self._steps is None:
            self._steps = self._plan()
        bus, source, take = self.bus, self._source, self._take
        if self.jacobi and first == 0:
            np.copyto(source, bus)
            if self.has_strings:
                self._string_source = dict(self.strings)
        string_source = self._string_source if self.jacobi else self.strings
        clock = wallclock.perf_counter
        seconds = self.fmu_seconds_by
        time_arg, step_arg, true_arg = self._time_arg, self._step_arg, self._true_arg
        time_arg.value, step_arg.value = time, step
        for name, fmu, gather, others, sets, do_step, component, gets, check, scatter, strings in (
                self._steps if first == 0 else self._steps[first:]):
            if strings is not None:
                self._set_strings(strings, string_source)
            if gather is not None:
                indices, values, factor, offset = gather
                take(indices, None, values, "clip")  # indices are valid: clip only skips buffering
                if factor is not None:
                    np.multiply(values, factor, out=values)
                    np.add(values, offset, out=values)
            for indices, values in others:
                values[:] = source[indices]
            for function, function_name, handle, vr, count, buffer in sets:
                status = function(handle, vr, count, buffer)
                if status > _WARNING:
                    fmu._check(function_name, status)
            fmu._time = time
            began = clock()
            status = do_step(component, time_arg, step_arg, true_arg)
            elapsed = clock() - began
            self.fmu_seconds += elapsed
            seconds[name] += elapsed
            if status > _WARNING:
                if status == _DISCARD:
                    if fmu.terminate_requested():
                        raise _Terminate(name, self.ordering.order.index(name), time, step,
                                         fmu.last_successful_time(time))
                    raise _StepFailed(FMUCallError(name, "fmi2DoStep", status, time, list(fmu.messages)))
                fmu._check("fmi2DoStep", status)
            for function, function_name, handle, vr, count, buffer in gets:
                status = function(handle, vr, count, buffer)
                if status > _WARNING:
                    fmu._check(function_name, status)
            if check is not None:
                slots, values, view, names = check
                bus[slots] = values
                if not _finite(view):
                    bad = np.flatnonzero(~np.isfinite(values))
                    if bad.size:
                        end = time + step
                        bad = names[int(bad[0])]
                        raise SimulationError(f"{name}.{bad} is not finite at t = {end:.16g}",
                                              end, name, bad)
            for slots, values in scatter:
                bus[slots] = values
            if strings is not None:
                self._get_strings(name, strings)

    def _read_outputs(self, index: int, end: float) -> None:
        """Component ``index``'s outputs into the bus, as the end of its step does."""
        name, fmu, _, _, _, _, _, gets, check, scatter, strings = self._steps[index]
        for function, function_name, handle, vr, count, buffer in gets:
            status = function(handle, vr, count, buffer)
            if status > _WARNING:
                fmu._check(function_name, status)
        if check is not None:
            slots, values, _, names = check
            self.bus[slots] = values
            if not np.all(np.isfinite(values)):
                bad = names[int(np.flatnonzero(~np.isfinite(values))[0])]
                raise SimulationError(f"{name}.{bad} is not finite at t = {end:.16g}", end, name, bad)
        for slots, values in scatter:
            self.bus[slots] = values
        if strings is not None:
            self._get_strings(name, strings)

    def _end_run(self, request: _Terminate, recorder: Recorder) -> None:
        """An FMU asked to end the run (fmi2Discard with fmi2Terminated): raises RunTerminated.

        When it completed its step (its last successful time is the step's end, as the FMI
        Reference FMUs' Stair does), the others complete theirs too and the step's row is
        recorded; else the run ends with the rows of the steps before.  Never retried."""
        if self._steps is None:
            self._steps = self._plan()
        end = request.time + request.step
        while abs(request.last - end) <= STEP_TOLERANCE * max(1.0, abs(end)):
            self._read_outputs(request.index, end)
            try:
                self._step(request.time, request.step, request.index + 1)
            except _Terminate as another:  # a later component asks too, in the same step
                request = another
                continue
            except _StepFailed as failure:
                raise failure.error from None
            if recorder.rows == 0 or recorder.time[recorder.rows - 1] < end:
                recorder.record(end, self.bus[self.recorded_slots])
                self.record_strings(end)
            raise RunTerminated(request.name, end)
        at = float(recorder.time[recorder.rows - 1]) if recorder.rows else self.run.start_time
        raise RunTerminated(request.name, at)

    def _save(self) -> None:
        for fmu in self.fmus.values():
            fmu.save_state()
        self._saved_strings = dict(self.strings)

    def _restore(self, bus: np.ndarray) -> None:
        for fmu in self.fmus.values():
            fmu.restore_state()
        np.copyto(self.bus, bus)
        self.strings = dict(self._saved_strings)

    def _step_with_retry(self, time: float, step: float, depth: int, saved_bus: np.ndarray) -> None:
        try:
            self._step(time, step)
        except (_StepFailed, SimulationError) as failure:
            error = failure.error if isinstance(failure, _StepFailed) else failure
            if not self.rollback or depth >= self.run.max_retries:
                raise error from None
            self._restore(saved_bus)
            self.retries += 1
            half = step / 2
            self._step_with_retry(time, half, depth + 1, saved_bus)
            self._save()
            np.copyto(saved_bus, self.bus)
            self._step_with_retry(time + half, half, depth + 1, saved_bus)

    def simulate(self, recorder: Recorder, every: int,
                 progress: Callable[[int, int], None] | None = None) -> None:
        """Step from start to stop; raises :class:`SimulationError` on failure.

        The recorder holds every recorded row up to the last good step either way.
        """
        run = self.run
        n_steps = run.n_steps
        recorder.record(run.start_time, self.bus[self.recorded_slots])
        self.record_strings(run.start_time)
        try:
            # the compiled core carries numbers only: Strings are stepped in Python (same results)
            if (not self.rollback and run.engine == "compiled" and not self.has_strings
                    and all(f.compiled_ok for f in self.fmus.values())):
                stepper = self.stepper = self._stepper(recorder, every)
                if stepper is not None:
                    self._simulate_compiled(stepper, n_steps, progress)
                    return
            self._simulate_python(recorder, every, progress)
        except _Terminate as request:
            self._end_run(request, recorder)

    def _simulate_python(self, recorder: Recorder, every: int,
                         progress: Callable[[int, int], None] | None) -> None:
        run = self.run
        n_steps = run.n_steps
        saved_bus = np.empty_like(self.bus)
        start, step, rollback = run.start_time, run.step, self.rollback
        take, slots = self.bus.take, self.recorded_slots
        strings = bool(self.recorded_strings)
        for n in range(n_steps):
            time = start + n * step
            if rollback:
                self._save()
                np.copyto(saved_bus, self.bus)
                self._step_with_retry(time, step, 0, saved_bus)
            else:
                try:
                    self._step(time, step)
                except _StepFailed as failure:
                    raise failure.error from None
            if (n + 1) % every == 0:
                # recorder.record without the temporary row: the bus straight into the buffer
                row = recorder.rows
                recorder.time[row] = start + (n + 1) * step
                take(slots, None, recorder.values[row], "clip")
                recorder.rows = row + 1
                if strings:
                    self.record_strings(recorder.time[row])
            if progress is not None and (n & 1023) == 0:
                progress(n, n_steps)
        if progress is not None:
            progress(n_steps, n_steps)

    def _stepper(self, recorder: Recorder, every: int):
        from pyharness.core import CoreUnavailable, Stepper

        try:
            return Stepper(self, recorder, every)
        except CoreUnavailable as reason:
            log.warning("compiled core unavailable, stepping in Python: %s", reason)
            return None

    def _simulate_compiled(self, stepper, n_steps: int, progress) -> None:
        # chunks of about a quarter second at most (4096 steps when the FMUs are fast): between
        # chunks the runner streams rows and looks at its timeout and at signals
        chunk, first = 16, 0
        while first < n_steps:
            last = min(first + chunk, n_steps)
            began = wallclock.perf_counter()
            status = stepper.run(first, last)
            elapsed = wallclock.perf_counter() - began
            if elapsed > 0.5:
                chunk = max(16, int(chunk * 0.25 / elapsed))
            elif elapsed < 0.05 and chunk < 4096:
                chunk = min(4096, 2 * chunk)
            first = last
            self.fmu_seconds = stepper.plan.fmuSeconds
            self.fmu_seconds_by = stepper.seconds()
            if status:
                plan = stepper.plan
                name = stepper.order[plan.failedComponent]
                time = self.run.start_time + plan.failedStep * self.run.step
                if status == 2:
                    signal = self.signals[plan.failedSlot]
                    raise SimulationError(f"{signal} is not finite at t = {time + self.run.step:.16g}",
                                          time, name, signal.partition(".")[2])
                fmu = self.ports[name].fmu
                if plan.failedCall == 1 and plan.failedStatus == _DISCARD and fmu.terminate_requested():
                    raise _Terminate(name, plan.failedComponent, time, self.run.step,
                                     fmu.last_successful_time(time))
                fmu.failed = plan.failedStatus > _DISCARD
                function = ("fmi2Set", "fmi2DoStep", "fmi2Get")[plan.failedCall]
                raise FMUCallError(name, function + ("" if plan.failedCall == 1 else "Real/Integer/Boolean"),
                                   plan.failedStatus, time, list(fmu.messages))
            if progress is not None:
                progress(last, n_steps)

    def terminate(self) -> None:
        for fmu in self.fmus.values():
            if fmu.failed:
                continue
            try:
                fmu.terminate()
            except FMUCallError:
                pass  # an FMU in the error state cannot terminate; it is freed all the same
