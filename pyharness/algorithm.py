"""Co-simulation algorithms: one interface, with the Python engine behind it here and the compiled
core behind it in :mod:`pyharness.core.stepper`.

As in OSP libcosim, an :class:`Algorithm` steps every component of a :class:`~pyharness.bus.Bus`
over a macro step; the master (:mod:`pyharness.master`) only schedules macro steps and tells the
observers; :class:`~pyharness.rollback.Rollback` wraps an algorithm.  Both algorithms step the
components in the stepping order (:mod:`pyharness.ordering`):

- *Gauss-Seidel*: a component reads the outputs that components before it produced at t_{n+1},
  the others' at t_n;
- *Jacobi*: every input is read from the bus as it was at t_n (:attr:`Bus.previous`), so the
  order does not matter.

Macro step n goes from t_n = t_0 + n h to t_{n+1}; time is always computed so, never accumulated.
Per component and step: one ``fmi2Set<Type>`` per type in use, one ``fmi2DoStep``, one
``fmi2Get<Type>`` per type, the Real outputs checked for NaN and infinity.

The Python engine steps a plan made once (:meth:`PythonEngine._entry`): per component a tuple of
index arrays, buffers and untyped FMI calls on ctypes objects (the FMUs' public
:class:`~pyharness.fmu.RawCalls`), so a macro step looks nothing up and converts nothing.  One
pass (:meth:`PythonEngine._pass`) is the macro step, the exchange of initialization (no
``fmi2DoStep``) and the read of a component that completed its step before asking to end the
run (no inputs set): the outputs are read and checked in one place.
"""

from __future__ import annotations

import ctypes
import math
import time as wallclock
from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from pyharness.bus import Bus, Port
from pyharness.errors import FMUCallError, SimulationError

__all__ = ["Algorithm", "Observer", "Observers", "PythonEngine", "Schedule", "StepFailed", "TerminateRequest"]

_WARNING, _DISCARD = 1, 2


def _finite(values: memoryview) -> bool:
    """True when every value is finite, and sometimes False when all are (then check exactly).

    ``math.fsum`` is exact: its result is NaN or infinite only if a value is, and it
    raises on an infinity of each sign or on an overflow of the sum (the false alarm)."""
    try:
        return math.isfinite(math.fsum(values))
    except (OverflowError, ValueError):
        return False


class StepFailed(Exception):
    """``fmi2DoStep`` returned fmi2Discard or fmi2Error: the step may be retried (rollback)."""

    def __init__(self, error: SimulationError) -> None:
        super().__init__(str(error))
        self.error = error


class TerminateRequest(Exception):
    """Component ``index`` (``name``) of the order returned fmi2Discard from the step ``time`` ..
    ``time + step`` and asks to end the run; it completed up to ``last`` (fmi2LastSuccessfulTime)."""

    def __init__(self, name: str, index: int, time: float, step: float, last: float) -> None:
        super().__init__(f"{name} asks to end the run at t = {time:.16g}")
        self.name, self.index, self.time, self.step, self.last = name, index, time, step, last


@dataclass(frozen=True)
class Schedule:
    """The macro steps of a run: t_n = ``start + n * step``, a row every ``every`` steps."""

    start: float
    step: float
    every: int


class Observer(Protocol):
    """Told of the bus after every ``Schedule.every``-th macro step (and at the start)."""

    def observe(self, time: float, bus: Bus) -> None: ...


class Observers:
    """Several observers as one."""

    def __init__(self, observers: list[Observer]) -> None:
        self.observers = list(observers)

    def observe(self, time: float, bus: Bus) -> None:
        for observer in self.observers:
            observer.observe(time, bus)


class Algorithm(ABC):
    """Steps every component of ``bus`` over one macro step, Gauss-Seidel or (``jacobi``) Jacobi."""

    #: time inside fmi2DoStep, in all and by instance (in stepping order)
    fmu_seconds: float
    fmu_seconds_by: dict[str, float]

    def __init__(self, bus: Bus, jacobi: bool) -> None:
        self.bus = bus
        self.jacobi = jacobi
        #: macro steps retried (rollback)
        self.retries = 0

    @abstractmethod
    def step(self, time: float, step: float) -> None:
        """Every component from ``time`` to ``time + step``; raises :class:`StepFailed`,
        :class:`TerminateRequest`, or :class:`~pyharness.errors.SimulationError`."""

    def run(self, first: int, last: int, schedule: Schedule, observer: Observer) -> None:
        """Macro steps ``first`` .. ``last - 1``, the observer told after every ``every``-th."""
        start, h, every, bus = schedule.start, schedule.step, schedule.every, self.bus
        step, observe = self.step, observer.observe
        for n in range(first, last):
            step(start + n * h, h)
            if (n + 1) % every == 0:
                observe(start + (n + 1) * h, bus)

    def where(self) -> tuple[str, int] | None:
        """``(instance, step)`` being stepped now, where the algorithm knows it (the compiled core)."""
        return None

    def recorded_rows(self) -> int | None:
        """The rows recorded so far, read while :meth:`run` is under way, where the algorithm
        counts them itself (the compiled core); None otherwise (the recorder's count is current)."""
        return None


class PythonEngine(Algorithm):
    """The algorithm in Python, over a plan of the bus made once."""

    def __init__(self, bus: Bus, jacobi: bool) -> None:
        super().__init__(bus, jacobi)
        self.fmu_seconds_by = {port.name: 0.0 for port in bus.ports}
        self._entries = [self._entry(k, port) for k, port in enumerate(bus.ports)]
        self._string_source: dict[str, str] = {}  # Jacobi: the Strings at t_n
        # the untyped fmi2DoStep's arguments: set once per pass, passed as they are
        self._time_arg, self._step_arg, self._true_arg = ctypes.c_double(), ctypes.c_double(), ctypes.c_int(1)

    @staticmethod
    def _entry(index: int, port: Port) -> tuple:
        """Everything one component's part of a pass needs, bound once."""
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
            # fsum over a memoryview of the buffer: a fast test that is finite whenever every value is
            check = (port.output_slots["Real"], real.values,
                     memoryview(real.buffer).cast("B").cast("d")[: real.n], real.names, port.output_stops)
        scatter = [(port.output_slots[t], b.values) for t, b in port.outputs.items() if t != "Real"]
        strings = port if port.has_strings else None
        return (index, port.name, fmu, gather, others, fmu.calls(port.inputs, "Set"),
                fmu.raw_calls.untyped["fmi2DoStep"], fmu.handle, fmu.calls(port.outputs, "Get"),
                check, scatter, strings)

    @property
    def fmu_seconds(self) -> float:
        return sum(self.fmu_seconds_by.values())

    # -- the one pass ----------------------------------------------------------------

    def _pass(self, entries: list[tuple], time: float, step: float, source: np.ndarray,
              strings_from: dict[str, str], setting: bool, stepping: bool) -> None:
        """``entries``' components, in order: inputs gathered from ``source`` and set (``setting``),
        ``fmi2DoStep`` from ``time`` to ``time + step`` (``stepping``), outputs read into the bus and
        the Real ones checked at ``time + step``."""
        bus = self.bus.values
        take = source.take
        clock = wallclock.perf_counter
        seconds = self.fmu_seconds_by
        if stepping:
            self._time_arg.value, self._step_arg.value = time, step
        time_arg, step_arg, true_arg = self._time_arg, self._step_arg, self._true_arg
        for index, name, fmu, gather, others, sets, do_step, component, gets, check, scatter, strings in entries:
            if setting:
                if strings is not None and strings.string_inputs:
                    fmu.set_strings(strings.string_inputs, [strings_from.get(s, "") for s in strings.string_sources])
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
                        fmu.check(function_name, status, time)
            if stepping:
                began = clock()
                status = do_step(component, time_arg, step_arg, true_arg)
                seconds[name] += clock() - began
                if status > _WARNING:
                    if status == _DISCARD:
                        if fmu.terminate_requested():
                            raise TerminateRequest(name, index, time, step, fmu.last_successful_time(time))
                        raise StepFailed(FMUCallError(name, fmu.step_name, status, time, list(fmu.messages)))
                    fmu.check(fmu.step_name, status, time)
            for function, function_name, handle, vr, count, buffer in gets:
                status = function(handle, vr, count, buffer)
                if status > _WARNING:
                    fmu.check(function_name, status, time)
            if check is not None:
                slots, values, view, names, stops = check
                bus[slots] = values
                if not _finite(view):
                    self._nonfinite(name, values, names, stops, time + step)
            for slots, values in scatter:
                bus[slots] = values
            if strings is not None and strings.string_outputs:
                for variable, value in zip(strings.string_outputs, fmu.get_strings(strings.string_outputs)):
                    self.bus.strings[f"{name}.{variable}"] = value

    def _nonfinite(self, name: str, values: np.ndarray, names: list[str], stops: np.ndarray, end: float) -> None:
        """Component ``name``'s Real outputs ``values`` at ``end`` hold a NaN or an infinity: the
        first that stops the run (:attr:`Port.output_stops`) raises; the others are noted in
        :attr:`Bus.nonfinite` the first time."""
        bad = np.flatnonzero(~np.isfinite(values))
        stopping = bad[stops[bad]]
        if stopping.size:
            variable = names[int(stopping[0])]
            raise SimulationError(f"{name}.{variable} is not finite at t = {end:.16g}"
                                  + ("" if self.bus.nonfinite_policy == "stop" else " (it feeds an input)"),
                                  end, name, variable)
        for k in bad:
            self.bus.nonfinite.setdefault(f"{name}.{names[int(k)]}", end)

    # -- what the master asks of it ----------------------------------------------------

    def initial_outputs(self) -> None:
        """Every output as the FMUs start them, into the bus, so no input is first set from an empty
        bus (a 0 that is no value of an Enumeration, say); a value that is not finite before the
        inputs are set is 0 here and left to the exchange that follows."""
        bus = self.bus
        for port in bus.ports:
            port.fmu.get_outputs(port.outputs)
            if port.string_outputs:
                for variable, value in zip(port.string_outputs, port.fmu.get_strings(port.string_outputs)):
                    bus.strings[f"{port.name}.{variable}"] = value
            for t, b in port.outputs.items():
                # a Wide group (FMI 3.0 Int64/UInt64) holds integers' bits, which no test of finiteness
                # applies to
                bus.values[port.output_slots[t]] = (np.where(np.isfinite(b.values), b.values, 0.0)
                                                    if t == "Real" else b.values)

    def exchange(self, time: float) -> None:
        """One pass without ``fmi2DoStep`` (initialization): each component's inputs from the bus as
        the components before it left it, its outputs read and checked at ``time``."""
        self._pass(self._entries, time, 0.0, self.bus.values, self.bus.strings, True, False)

    def run(self, first: int, last: int, schedule: Schedule, observer: Observer) -> None:
        # the base's loop with step() inlined: one call per macro step
        start, h, every, bus = schedule.start, schedule.step, schedule.every, self.bus
        entries, pass_, observe, jacobi = self._entries, self._pass, observer.observe, self.jacobi
        values, previous = bus.values, bus.previous
        source, strings_from = (previous, self._string_source) if jacobi else (values, bus.strings)
        apply_inputs = bus.apply_inputs if bus.inputs is not None else None
        for n in range(first, last):
            if apply_inputs is not None:  # an input file's values at t_n, before the step from it
                apply_inputs(start + n * h)
            if jacobi:
                np.copyto(previous, values)
                if bus.has_strings:
                    strings_from = self._string_source = dict(bus.strings)
            pass_(entries, start + n * h, h, source, strings_from, True, True)
            if (n + 1) % every == 0:
                observe(start + (n + 1) * h, bus)

    def step(self, time: float, step: float, first: int = 0) -> None:
        """One pass from ``time`` to ``time + step`` (from component ``first`` of the order on: the
        rest of a step begun elsewhere)."""
        bus = self.bus
        if first == 0:
            bus.apply_inputs(time)
        if self.jacobi:
            if first == 0:
                np.copyto(bus.previous, bus.values)
                if bus.has_strings:
                    self._string_source = dict(bus.strings)
            self._pass(self._entries[first:] if first else self._entries, time, step, bus.previous,
                       self._string_source, True, True)
        else:
            self._pass(self._entries[first:] if first else self._entries, time, step, bus.values,
                       bus.strings, True, True)

    def complete(self, index: int, time: float, step: float) -> None:
        """The rest of a step whose component ``index`` completed it and asked to end the run: its
        outputs read (no input set: it is done), then the components after it stepped."""
        self._pass(self._entries[index:index + 1], time, step, self.bus.values, self.bus.strings, False, False)
        self.step(time, step, index + 1)
