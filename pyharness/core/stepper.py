"""The compiled engine: the algorithm of :mod:`pyharness.algorithm` stepped in C (``stepper.c``).

It takes the bus's wiring (:class:`~pyharness.bus.Bus`) and the FMUs' public raw-call table
(:attr:`~pyharness.fmu.FMUInstance.raw_calls`) into a :class:`~pyharness.core.layout.Plan`: per
component the FMI function pointers and instance, value-reference arrays, bus indices and work
buffers, all preallocated NumPy arrays it keeps alive.  ``run`` steps many macro steps per call and
writes the recorder's rows into the recorder's buffers; the recorder is told how many
(:meth:`~pyharness.results.Recorder.commit`).  A failure comes back as the Python engine's
exceptions.  Co-Simulation FMUs and numeric signals only (the master steps the rest in Python).
"""

from __future__ import annotations

import ctypes

import numpy as np

from pyharness.algorithm import Algorithm, Schedule, StepFailed, TerminateRequest
from pyharness.bus import Bus
from pyharness.core.layout import Component, Plan
from pyharness.core.library import load_core
from pyharness.errors import FMUCallError, SimulationError
from pyharness.results import Recorder

__all__ = ["CompiledEngine"]

_TYPES = ("Real", "Integer", "Boolean")
_DISCARD = 2
#: recordEvery for a step that records nothing: (n + 1) % it is never 0
_NEVER = 2 ** 62


def _pointer(array: np.ndarray | None) -> int | None:
    return None if array is None else array.ctypes.data


class CompiledEngine(Algorithm):
    """The plan of ``bus`` and the C function that steps it."""

    def __init__(self, bus: Bus, jacobi: bool) -> None:
        super().__init__(bus, jacobi)
        self.core = load_core()
        self._keep: list[object] = []
        self.order = [port.name for port in bus.ports]
        components = (Component * len(bus.ports))()
        for k, port in enumerate(bus.ports):
            fmu = port.fmu
            calls = fmu.raw_calls
            c = components[k]
            c.instance = fmu.handle.value
            c.setReal = calls.address("fmi2SetReal")
            c.getReal = calls.address("fmi2GetReal")
            c.doStep = calls.address("fmi2DoStep")
            for t, type_ in enumerate(_TYPES):
                if t:
                    c.setInt[t] = calls.address(f"fmi2Set{type_}")
                    c.getInt[t] = calls.address(f"fmi2Get{type_}")
                binding = port.inputs.get(type_)
                if binding is not None:
                    c.nIn[t], c.inVR[t], c.inSource[t], work = self._arrays(binding, port.input_sources[type_], t)
                    if t == 0:
                        c.realIn = _pointer(work)
                        if port.input_factor[type_] is not None:
                            factor = np.ascontiguousarray(port.input_factor[type_], dtype=np.float64)
                            offset = np.ascontiguousarray(port.input_offset[type_], dtype=np.float64)
                            c.inFactor, c.inOffset = _pointer(factor), _pointer(offset)
                            self._keep += [factor, offset]
                    else:
                        c.intIn[t] = _pointer(work)
                binding = port.outputs.get(type_)
                if binding is not None:
                    c.nOut[t], c.outVR[t], c.outSlot[t], work = self._arrays(binding, port.output_slots[type_], t)
                    if t == 0:
                        c.realOut = _pointer(work)
                        stops = np.ascontiguousarray(port.output_stops, dtype=np.int32)
                        c.outStop = _pointer(stops)
                        self._keep.append(stops)
                    else:
                        c.intOut[t] = _pointer(work)
        self._components = components
        plan = Plan()
        plan.nComponents = len(bus.ports)
        plan.components = components
        plan.bus = _pointer(bus.values)
        plan.previous = _pointer(bus.previous)
        plan.nBus = len(bus.values)
        plan.jacobi = 1 if jacobi else 0
        #: per bus slot, the first step that found it not finite where that goes on (-1: none)
        self._first = np.full(len(bus.values), -1, dtype=np.int64)
        plan.firstNonfinite = _pointer(self._first)
        # an input file's slots; its values at each call's steps (_input_rows)
        self._input_slots = np.asarray(bus.input_slots, dtype=np.int64)
        plan.nInputs = len(self._input_slots) if bus.inputs is not None else 0
        plan.inputSlots = _pointer(self._input_slots)
        self._input_table: np.ndarray | None = None
        self.live = np.zeros(3, np.int64)  # {step, component, rows}: the recorder's when it has some
        self.live[:] = (-1, -1, 0)
        plan.where = _pointer(self.live)
        self.plan = plan
        self._recorder: Recorder | None = None

    def _arrays(self, binding, slots, t: int):
        """A binding's value references, the bus slots it reads or writes, and a work buffer of its
        type, as C pointers (the arrays are kept alive with the engine)."""
        vr = np.array(binding.vr[: binding.n], dtype=np.uint32)
        slots = np.asarray(slots, dtype=np.int64)
        work = np.zeros(binding.n, dtype=np.float64 if t == 0 else np.int32)
        self._keep += [vr, slots, work]
        return binding.n, _pointer(vr), _pointer(slots), work

    def _record_into(self, recorder: Recorder) -> None:
        """Rows written straight into ``recorder``'s buffers (its columns' slots on the bus)."""
        if recorder is self._recorder:
            return
        slots = np.asarray(recorder.slots, dtype=np.int64)
        self._keep.append(slots)
        plan = self.plan
        plan.nRecord = len(slots)
        plan.recordSlots = _pointer(slots)
        plan.recordTime = _pointer(recorder.time)
        plan.recordValues = _pointer(recorder.values)
        # {step, component, rows}: in the recorder's shared memory when it has some (isolate.py)
        if recorder.live is not None:
            recorder.live[:] = self.live
            self.live = recorder.live
            plan.where = _pointer(self.live)
        self._recorder = recorder

    @property
    def fmu_seconds(self) -> float:
        return self.plan.fmuSeconds

    @property
    def fmu_seconds_by(self) -> dict[str, float]:
        """Time inside each component's ``fmi2DoStep`` so far, by instance name."""
        return {name: self._components[k].seconds for k, name in enumerate(self.order)}

    def where(self) -> tuple[str, int] | None:
        step, component, _ = (int(v) for v in self.live)
        return None if component < 0 else (self.order[component], step)

    def recorded_rows(self) -> int:
        return int(self.live[2])

    def run(self, first: int, last: int, schedule: Schedule, observer: Recorder) -> None:
        """Steps ``first`` .. ``last - 1`` in C, each row into ``observer`` (a :class:`Recorder`)."""
        if not isinstance(observer, Recorder):
            raise TypeError("the compiled engine records into a Recorder only")
        self._record_into(observer)
        plan = self.plan
        plan.startTime, plan.step, plan.recordEvery = schedule.start, schedule.step, schedule.every
        plan.firstStep, plan.lastStep = first, last
        self._input_rows(schedule.start + np.arange(first, last) * schedule.step)
        plan.recordRows = observer.rows
        self.live[2] = observer.rows
        status = self.core.hexlow_run(ctypes.byref(plan))
        self.live[1] = -1  # between calls, no component is being stepped
        observer.commit(plan.recordRows)
        self._note_nonfinite(schedule.start, schedule.step)
        if status:
            self._raise(status, schedule.start + plan.failedStep * schedule.step, schedule.step)

    def step(self, time: float, step: float) -> None:
        """One macro step from ``time``, recording nothing."""
        plan = self.plan
        plan.startTime, plan.step, plan.recordEvery = time, step, _NEVER
        plan.firstStep, plan.lastStep = 0, 1
        self._input_rows(np.array([time]))
        status = self.core.hexlow_run(ctypes.byref(plan))
        self.live[1] = -1
        self._note_nonfinite(time, step)
        if status:
            self._raise(status, time, step)

    def _input_rows(self, times: np.ndarray) -> None:
        """The input file's values at ``times`` (a call's steps' start times: t_0 + n h, computed as
        the Python engine computes them) as the table the core reads."""
        if self.plan.nInputs:
            self._input_table = np.ascontiguousarray(self.bus.inputs.numbers(times), dtype=np.float64)
            self.plan.inputTable = _pointer(self._input_table)

    def _note_nonfinite(self, start: float, step: float) -> None:
        """The outputs the core found not finite where that goes on, into :attr:`Bus.nonfinite`
        with the time at the end of the step that found each (step n of this call's ``start``)."""
        found = np.flatnonzero(self._first >= 0)
        if found.size:
            for slot in found:
                signal = self.bus.signals[int(slot)]
                self.bus.nonfinite.setdefault(signal, start + (int(self._first[slot]) + 1) * step)
            self._first[found] = -1

    def _raise(self, status: int, time: float, step: float) -> None:
        """The failure the core reports (stepper.c's codes), as the Python engine raises it."""
        plan = self.plan
        index = plan.failedComponent
        port = self.bus.ports[index]
        if status == 2:
            signal = self.bus.signals[plan.failedSlot]
            feeds = "" if self.bus.nonfinite_policy == "stop" else " (it feeds an input)"
            raise SimulationError(f"{signal} is not finite at t = {time + step:.16g}{feeds}",
                                  time, port.name, signal.partition(".")[2])
        fmu = port.fmu
        if plan.failedCall == 1 and plan.failedStatus == _DISCARD and fmu.terminate_requested():
            raise TerminateRequest(port.name, index, time, step, fmu.last_successful_time(time))
        fmu.failed = plan.failedStatus > _DISCARD
        if plan.failedCall == 1:
            raise StepFailed(FMUCallError(port.name, "fmi2DoStep", plan.failedStatus, time, list(fmu.messages)))
        function = ("fmi2Set", "fmi2DoStep", "fmi2Get")[plan.failedCall] + "Real/Integer/Boolean"
        raise FMUCallError(port.name, function, plan.failedStatus, time, list(fmu.messages))
