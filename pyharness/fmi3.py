"""One FMI 3.0 instance (Co-Simulation, or Model Exchange integrated by the master), as the master drives it.

:class:`FMU3Instance` has the public face of :class:`~pyharness.fmu.FMUInstance` (variables,
bindings, per-step calls, the step, terminate requests, FMU state), so the bus, both algorithms'
Python engine, rollback and the recorder take an FMI 3.0 FMU beside FMI 2.0 ones.  What differs:

*Types.*  Every FMI 3.0 type is mapped onto the bus (one NumPy vector of doubles):
``Float32``/``Float64`` as Real (a Float32 input is rounded to float when set), ``Int8`` ..
``UInt32`` and ``Enumeration`` as Integer (exact in a double), ``Boolean`` as 0/1, and
``Int64``/``UInt64`` *exactly*: their slot holds the integer's 64 bits (not its value as a double,
which loses integers beyond 2^53), and :class:`~pyharness.results.Recorder` writes them as integers.
``String`` and ``Binary`` travel beside the vector (a Binary as hexadecimal text, as the Reference
FMUs' results write it).  A value that does not fit the input it is set to (300 into an Int8) fails
the run, naming the input.

*Arrays.*  An array variable (``<Dimension>``: a fixed ``start``, or the ``valueReference`` of a
structural parameter, whose start value is taken) is one element per bus slot, named
``name[i]`` (``name[i,j]`` for a matrix, 1-based, row-major: FMI 3.0's serialisation order), one
column each in ``results.csv``; :attr:`FMU3Instance.arrays` gives each array's shape and elements
(``run.json`` ``arrays``).  A connection may name the whole array on both sides (same shape, every
element joined in order) or one element; an array input is set whole, the elements no connection
feeds keeping their start values.

*The step.*  ``fmi3DoStep`` reports what FMI 2.0 reported through statuses: ``terminateSimulation``
is a request to end the run (the master ends it completed, as for FMI 2.0's ``fmi2Terminated``);
where the FMU has Event Mode (``hasEventMode``) it is instantiated with ``eventModeUsed`` and an
``eventHandlingNeeded`` is handled at once (``fmi3EnterEventMode``, ``fmi3UpdateDiscreteStates``
until settled, ``fmi3EnterStepMode``); where it may return early and can vary its step, it is
instantiated with ``earlyReturnAllowed``, and an early return at ``lastSuccessfulTime`` is an event
handled there, after which the rest of the macro step is stepped (inputs held).  So every
macro step still ends at t_{n+1}, with the FMU's events at their own times.

*What is refused* (:class:`~pyharness.errors.InputError`, before the run): Scheduled Execution
(see :mod:`pyharness.clocks`), input clocks in Co-Simulation or Model Exchange, a Dimension whose
size cannot be known, and no binary for this platform (the message lists those the FMU has).
"""

from __future__ import annotations

import ctypes
import logging
import math
import os
from collections import deque
from pathlib import Path

import numpy as np
from fmpy import platform_tuple, sharedLibraryExtension
from fmpy.fmi1 import FMICallException

from pyharness import unpacked
from pyharness.errors import FMUCallError, InputError
from pyharness.fmu import FMUInstance, RawCalls, VariableInfo, bound, declared_tolerance

__all__ = ["FMI3_TYPES", "Binding3", "FMU3Instance"]

log = logging.getLogger(__name__)

_OK, _WARNING, _DISCARD, _ERROR = 0, 1, 2, 3

#: per FMI 3.0 type: (its SSP kind, the bus group, the C type of its FMI calls, the NumPy type, range)
FMI3_TYPES: dict[str, tuple] = {
    "Float64": ("Real", "Real", ctypes.c_double, np.float64, None),
    "Float32": ("Real", "Real", ctypes.c_float, np.float32, None),
    "Int8": ("Integer", "Integer", ctypes.c_int8, np.int8, (-2**7, 2**7 - 1)),
    "UInt8": ("Integer", "Integer", ctypes.c_uint8, np.uint8, (0, 2**8 - 1)),
    "Int16": ("Integer", "Integer", ctypes.c_int16, np.int16, (-2**15, 2**15 - 1)),
    "UInt16": ("Integer", "Integer", ctypes.c_uint16, np.uint16, (0, 2**16 - 1)),
    "Int32": ("Integer", "Integer", ctypes.c_int32, np.int32, (-2**31, 2**31 - 1)),
    "UInt32": ("Integer", "Integer", ctypes.c_uint32, np.uint32, (0, 2**32 - 1)),
    "Int64": ("Integer", "Wide", ctypes.c_int64, np.int64, (-2**63, 2**63 - 1)),
    "UInt64": ("Integer", "Wide", ctypes.c_uint64, np.uint64, (0, 2**64 - 1)),
    "Boolean": ("Boolean", "Boolean", ctypes.c_bool, np.bool_, None),
    # an Enumeration is set and got through fmi3SetInt64/fmi3GetInt64; its items are small
    "Enumeration": ("Enumeration", "Integer", ctypes.c_int64, np.int64, (-2**63, 2**63 - 1)),
    "String": ("String", None, ctypes.c_char_p, None, None),
    "Binary": ("Binary", None, None, None, None),
}
#: the FMI function (fmi3Set<name>/fmi3Get<name>) of each type
_CALL = {t: ("Int64" if t == "Enumeration" else t) for t in FMI3_TYPES}
#: fmi3IntervalQualifier
_INTERVAL_CHANGED = 2

_size_t = ctypes.c_size_t
_vp = ctypes.c_void_p
_dp = ctypes.POINTER(ctypes.c_double)
_LOG = ctypes.CFUNCTYPE(None, _vp, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p)
_INTERMEDIATE = ctypes.CFUNCTYPE(None, _vp, ctypes.c_double, ctypes.c_bool, ctypes.c_bool, ctypes.c_bool,
                                 ctypes.c_bool, ctypes.POINTER(ctypes.c_bool), ctypes.POINTER(ctypes.c_double))
_SIGNATURES = {
    "fmi3InstantiateCoSimulation": (_vp, [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_char_p, ctypes.c_bool,
                                          ctypes.c_bool, ctypes.c_bool, ctypes.c_bool, _vp, _size_t, _vp,
                                          _LOG, _INTERMEDIATE]),
    "fmi3InstantiateModelExchange": (_vp, [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_char_p, ctypes.c_bool,
                                           ctypes.c_bool, _vp, _LOG]),
    "fmi3FreeInstance": (None, [_vp]),
    "fmi3EnterInitializationMode": (ctypes.c_int, [_vp, ctypes.c_bool, ctypes.c_double, ctypes.c_double,
                                                   ctypes.c_bool, ctypes.c_double]),
    "fmi3ExitInitializationMode": (ctypes.c_int, [_vp]),
    "fmi3EnterEventMode": (ctypes.c_int, [_vp]),
    "fmi3EnterStepMode": (ctypes.c_int, [_vp]),
    "fmi3Terminate": (ctypes.c_int, [_vp]),
    "fmi3UpdateDiscreteStates": (ctypes.c_int, [_vp] + [_vp] * 6),
    "fmi3DoStep": (ctypes.c_int, [_vp, ctypes.c_double, ctypes.c_double, ctypes.c_bool, _vp, _vp, _vp, _vp]),
    "fmi3GetString": (ctypes.c_int, [_vp, _vp, _size_t, _vp, _size_t]),
    "fmi3SetString": (ctypes.c_int, [_vp, _vp, _size_t, _vp, _size_t]),
    "fmi3GetBinary": (ctypes.c_int, [_vp, _vp, _size_t, _vp, _vp, _size_t]),
    "fmi3SetBinary": (ctypes.c_int, [_vp, _vp, _size_t, _vp, _vp, _size_t]),
    "fmi3GetFMUState": (ctypes.c_int, [_vp, _vp]),
    "fmi3SetFMUState": (ctypes.c_int, [_vp, _vp]),
    "fmi3FreeFMUState": (ctypes.c_int, [_vp, _vp]),
    "fmi3GetIntervalDecimal": (ctypes.c_int, [_vp, _vp, _size_t, _vp, _vp]),
    # Model Exchange
    "fmi3EnterContinuousTimeMode": (ctypes.c_int, [_vp]),
    "fmi3CompletedIntegratorStep": (ctypes.c_int, [_vp, ctypes.c_bool, _vp, _vp]),
    "fmi3SetTime": (ctypes.c_int, [_vp, ctypes.c_double]),
    "fmi3SetContinuousStates": (ctypes.c_int, [_vp, _dp, _size_t]),
    "fmi3GetContinuousStates": (ctypes.c_int, [_vp, _dp, _size_t]),
    "fmi3GetContinuousStateDerivatives": (ctypes.c_int, [_vp, _dp, _size_t]),
    "fmi3GetEventIndicators": (ctypes.c_int, [_vp, _dp, _size_t]),
    "fmi3GetNominalsOfContinuousStates": (ctypes.c_int, [_vp, _dp, _size_t]),
}
for _t in {*_CALL.values()} - {"String", "Binary"}:
    _SIGNATURES[f"fmi3Set{_t}"] = (ctypes.c_int, [_vp, _vp, _size_t, _vp, _size_t])
    _SIGNATURES[f"fmi3Get{_t}"] = (ctypes.c_int, [_vp, _vp, _size_t, _vp, _size_t])
#: what each interface cannot go without
_NEEDED = {
    "common": ["fmi3FreeInstance", "fmi3EnterInitializationMode", "fmi3ExitInitializationMode", "fmi3Terminate"],
    "CoSimulation": ["fmi3InstantiateCoSimulation", "fmi3DoStep"],
    "ModelExchange": ["fmi3InstantiateModelExchange", "fmi3EnterContinuousTimeMode", "fmi3EnterEventMode",
                      "fmi3UpdateDiscreteStates", "fmi3CompletedIntegratorStep", "fmi3SetTime",
                      "fmi3SetContinuousStates", "fmi3GetContinuousStates", "fmi3GetContinuousStateDerivatives",
                      "fmi3GetEventIndicators", "fmi3GetNominalsOfContinuousStates"],
}


def _platforms(directory: str) -> list[str]:
    """The platforms an unpacked FMU has binaries for."""
    binaries = Path(directory) / "binaries"
    return sorted(p.name for p in binaries.iterdir() if p.is_dir()) if binaries.is_dir() else []


def _subscripts(shape: tuple[int, ...]) -> list[str]:
    """``[1]``, ``[2]``, ... (``[1,1]``, ``[1,2]``, ... for a matrix): the elements in FMI 3.0's
    (row-major) order, 1-based as Modelica and FMI 2.0's scalarised names write them."""
    return ["[" + ",".join(str(i + 1) for i in index) + "]" for index in np.ndindex(*shape)]


def _starts(variable, size: int, path: Path) -> list[str] | None:
    """A variable's start values, one text per element (an array's start lists them all, or one
    for every element)."""
    text = variable.start
    if text is None:
        return None
    parts = text.split() if variable.type not in ("String", "Binary") else [text]
    if len(parts) == 1:
        return parts * size
    if len(parts) != size:
        raise InputError(f"{path}: variable {variable.name!r}: {len(parts)} start values for {size} elements")
    return parts


class _Calls:
    """The library's FMI 3.0 functions as ctypes prototypes; a missing one is None."""

    def __init__(self, dll: ctypes.CDLL) -> None:
        self.dll = dll
        self.functions: dict[str, object] = {}
        for name, (restype, argtypes) in _SIGNATURES.items():
            try:
                address = ctypes.cast(getattr(dll, name), _vp).value
            except AttributeError:
                self.functions[name] = None
                continue
            self.functions[name] = ctypes.CFUNCTYPE(restype, *argtypes)(address)

    def __getitem__(self, name: str):
        function = self.functions.get(name)
        if function is None:
            raise KeyError(name)
        return function

    def has(self, name: str) -> bool:
        return self.functions.get(name) is not None


class Binding3:
    """The bound elements of one bus group (Real, Integer, Boolean, Wide) of an FMI 3.0 instance.

    ``values`` (doubles, a view of ``buffer``) is what the bus moves, one per element in ``names``;
    :meth:`set` and :meth:`get` turn them into the FMI calls of every FMI type in the group (one
    ``fmi3Set<Type>``/``fmi3Get<Type>`` each, of whole variables: an array is set and got whole).
    In the Wide group the doubles are the 64 bits of Int64/UInt64 values; an Integer input fed from
    a Wide output reads those bits (:attr:`source_bits`, set by the bus)."""

    def __init__(self, fmu: FMU3Instance, group: str, names: list[str], direction: str, buffer=None) -> None:
        self.fmu = fmu
        self.type = group
        self.names = list(names)
        self.n = n = len(names)
        self.buffer = (ctypes.c_double * max(n, 1))() if buffer is None else buffer
        self.values = np.ctypeslib.as_array(self.buffer)[:n]
        self.count = _size_t(n)
        self.vr = None
        #: per element: 0 the source slot holds a number, 1 an Int64's bits, 2 a UInt64's bits
        self.source_bits = np.zeros(n, dtype=np.int8)
        self.direction = direction
        infos = [fmu.variables[name] for name in names]
        self.calls = []  # (fmi type, function, vrs, nvr, full array, nValues, positions, element indices)
        for fmi_type in dict.fromkeys(info.fmi_type for info in infos):
            picked = [k for k, info in enumerate(infos) if info.fmi_type == fmi_type]
            arrays = list(dict.fromkeys(fmu.array_of(infos[k]) for k in picked))
            offsets, total = {}, 0
            for array in arrays:
                offsets[array] = total
                total += fmu.size_of(array)
            dtype = FMI3_TYPES[fmi_type][3]
            full = np.zeros(max(total, 1), dtype=dtype)
            for array in arrays:  # unbound elements of an array input keep their start values
                full[offsets[array]:offsets[array] + fmu.size_of(array)] = fmu.start_array(array, dtype)
            vrs = (ctypes.c_uint * len(arrays))(*[fmu.vr_of(a) for a in arrays])
            positions = np.array([offsets[fmu.array_of(infos[k])] + (infos[k].element or ("", 0))[1]
                                  for k in picked], dtype=np.intp)
            name = f"fmi3{direction}{_CALL[fmi_type]}"
            function = fmu.calls3.functions.get(name)
            if function is None:
                raise InputError(f"{fmu.path} (component {fmu.instance!r}): the binary lacks {name}, which "
                                 f"{', '.join(self.names[k] for k in picked)} need")
            self.calls.append((fmi_type, function, vrs, _size_t(len(arrays)), full, _size_t(total),
                               positions, np.array(picked, dtype=np.intp)))
        self.function_name = f"fmi3{direction}" + "/".join(c[0] for c in self.calls)

    # -- the per-step calls ------------------------------------------------------------

    def set(self, *_ignored) -> int:
        """Every FMI type's ``fmi3Set<Type>`` of :attr:`values`; the worst status (a value that does
        not fit its input is fmi3Error, with a message in the FMU's log)."""
        worst = _OK
        values, handle = self.values, self.fmu.handle
        for fmi_type, function, vrs, nvr, full, total, positions, picked in self.calls:
            chosen = values[picked]
            if self.type == "Real":
                full[positions] = chosen
            elif self.type == "Boolean":
                full[positions] = chosen != 0.0
            else:
                exact = self._integers(chosen, self.source_bits[picked], fmi_type)
                if exact is None:
                    return _ERROR
                full[positions] = exact
            status = function(handle, vrs, nvr, full.ctypes.data, total)
            worst = max(worst, status)
        return worst

    def _picked_of(self, fmi_type: str) -> np.ndarray:
        return next(c[7] for c in self.calls if c[0] == fmi_type)

    def _integers(self, chosen: np.ndarray, bits: np.ndarray, fmi_type: str) -> np.ndarray | None:
        """Integer inputs as Python-exact integers, checked against ``fmi_type``'s range."""
        if bits.any():
            exact = [int(v) if b == 0 else int(np.float64(v).view(np.int64 if b == 1 else np.uint64))
                     for v, b in zip(chosen.tolist(), bits.tolist())]
        else:
            exact = [int(v) for v in chosen.tolist()]
        low, high = FMI3_TYPES[fmi_type][4]
        for name, value in zip((self.names[k] for k in self._picked_of(fmi_type)), exact):
            if not low <= value <= high:
                self.fmu.messages.append(f"{name} = {value} is outside the range of {fmi_type} "
                                         f"[{low}, {high}]: the value fed to it does not fit")
                return None
        return np.array(exact, dtype=FMI3_TYPES[fmi_type][3])

    def get(self, *_ignored) -> int:
        """Every FMI type's ``fmi3Get<Type>``, the bound elements into :attr:`values`."""
        worst = _OK
        values, handle = self.values, self.fmu.handle
        for _type, function, vrs, nvr, full, total, positions, picked in self.calls:
            status = function(handle, vrs, nvr, full.ctypes.data, total)
            worst = max(worst, status)
            if status > _WARNING:
                return worst
            if self.type == "Wide":
                values.view(np.int64)[picked] = full[positions].view(np.int64)
            else:
                values[picked] = full[positions]
        return worst


class FMU3Instance:
    """An FMI 3.0 FMU loaded for Co-Simulation (or Model Exchange) under the name ``instance``."""

    fmi_version = "3.0"
    step_name = "fmi3DoStep"

    def __init__(self, path: Path | str, instance: str, implementation: str = "any",
                 tolerance: float | None = None) -> None:
        """As :class:`~pyharness.fmu.FMUInstance`: ``implementation`` is SSP's (``any`` takes
        Co-Simulation where the FMU has it), ``tolerance`` goes to ``fmi3EnterInitializationMode``
        (else the DefaultExperiment's)."""
        self.path = Path(path)
        self.instance = instance
        self._file = unpacked.key(self.path)
        self.model_description, self.problems = unpacked.describe(self.path, self._file)
        md = self.model_description
        declared = declared_tolerance(md, self.path)
        self.tolerance = tolerance if tolerance is not None else declared
        self.tolerance_source = ("run.tolerance" if tolerance is not None
                                 else "DefaultExperiment" if declared is not None else None)
        where = f"{self.path} (component {instance!r})"
        if md.coSimulation is None and md.modelExchange is None:
            if md.scheduledExecution is not None:
                from pyharness.clocks import refuse_scheduled_execution

                refuse_scheduled_execution(md, where)
            raise InputError(f"{where}: the FMU has neither a CoSimulation nor a ModelExchange interface")
        wanted = {"CoSimulation": md.coSimulation, "ModelExchange": md.modelExchange}.get(implementation, True)
        if wanted is None:
            raise InputError(f"{where}: asks for implementation {implementation!r}, which the FMU does not have")
        me = implementation == "ModelExchange" or md.coSimulation is None
        self.interface = "ModelExchange" if me else "CoSimulation"
        self.compiled_ok = False  # the compiled core steps FMI 2.0 only (docs/harness.md)
        self.guid = md.guid
        clocks = [v.name for v in md.modelVariables if v.type == "Clock" and v.causality == "input"]
        if clocks:
            raise InputError(f"{where}: input clocks {', '.join(clocks)}: the harness does not activate clocks "
                             f"in {self.interface} (Scheduled Execution neither: docs/harness.md, 'FMI 3.0')")
        self.variables: dict[str, VariableInfo] = {}
        #: array name -> {"shape", "elements", "vr", "type"} (run.json ``arrays``)
        self.arrays: dict[str, dict] = {}
        self._scalars: dict[str, VariableInfo] = {}  # whole variables (arrays too), by name
        #: the values set by name (set_value), per whole variable: an array is set whole
        self._pending: dict[str, Binding3] = {}
        self._by_vr: dict[int, object] = {}
        self._read_variables(md, where)
        cs = md.coSimulation
        self.can_get_set_state = False if me else bool(cs.canGetAndSetFMUstate)
        self.can_vary_step = True if me else bool(cs.canHandleVariableCommunicationStepSize)
        self.max_output_derivative_order = 0 if me else int(cs.maxOutputDerivativeOrder or 0)
        #: FMI 3.0 Co-Simulation: Event Mode where the FMU has it, early return where it may return
        #: early and can vary its step (the rest of the macro step is stepped after the event)
        self.event_mode = not me and bool(cs.hasEventMode)
        self.early_return = not me and bool(cs.mightReturnEarlyFromDoStep) and self.can_vary_step
        self.messages: deque[str] = deque(maxlen=50)
        self.failed = False
        self._instantiated = False
        self._me = None
        self._time = 0.0
        self._stop: float | None = None
        self._terminated = False
        self._stepping = False  # after fmi3ExitInitializationMode
        self._now = 0.0  # the communication point reached (the end of the last step)
        self._last = 0.0
        #: the times of the events handled in Co-Simulation (eventHandlingNeeded, early returns)
        self.event_times: list[float] = []
        self.handle = _vp()
        self._saved = _vp()
        self._directory = unpacked.acquire(self.path, self._file)
        identifier = (md.modelExchange if me else md.coSimulation).modelIdentifier
        library = Path(self._directory) / "binaries" / platform_tuple / (identifier + sharedLibraryExtension)
        try:
            if not library.is_file():
                others = [p for p in _platforms(self._directory) if p != platform_tuple]
                raise InputError(f"{where}: no binary for this platform ({platform_tuple}: no "
                                 f"binaries/{platform_tuple}/{library.name}); the FMU has binaries for "
                                 f"{', '.join(others) or 'no platform'}"
                                 + (" (and source code: build it for this platform)"
                                    if (Path(self._directory) / "sources").is_dir() else ""))
            here = os.getcwd()
            os.chdir(library.parent)  # as fmpy does: a library may load its dependencies from there
            try:
                self._dll = ctypes.CDLL(str(library))
            finally:
                os.chdir(here)
            self.calls3 = _Calls(self._dll)
            missing = [n for n in _NEEDED["common"] + _NEEDED[self.interface] if not self.calls3.has(n)]
            if missing:
                raise InputError(f"{where}: the binary lacks {', '.join(missing)}, which {self.interface} needs")
            if not self.calls3.has("fmi3GetFMUState"):
                self.can_get_set_state = False
            self.raw_calls = RawCalls()
            self.raw_calls.replace_step(self._step)
            if me:
                from pyharness.modelexchange import ModelExchangeStepper

                discrete = any(v.causality == "input" and v.variability != "continuous"
                               for v in self.variables.values())
                self._me = ModelExchangeStepper(_ModelExchangeCalls(self), md, self.tolerance, discrete)
        except InputError:
            unpacked.release(self._file, self._directory, reusable=False)
            self._directory = None
            raise
        except OSError as error:
            unpacked.release(self._file, self._directory, reusable=False)
            self._directory = None
            raise InputError(f"{where}: cannot load the FMU's binary: {error}") from None
        self._logger = _LOG(self._log)
        self._intermediate = _INTERMEDIATE()  # no intermediate update callback: a NULL pointer
        self._flags = (ctypes.c_bool * 3)()  # eventHandlingNeeded, terminateSimulation, earlyReturn
        self._last_time = ctypes.c_double()
        self._update = (ctypes.c_bool * 5)()
        self._next_event = ctypes.c_double()

    # -- the model description ---------------------------------------------------------

    def _read_variables(self, md, where: str) -> None:
        """Every variable but clocks; arrays as their elements (``name[i]``)."""
        by_vr = {v.valueReference: v for v in md.modelVariables if v.alias is None}
        for v in md.modelVariables:
            if v.type == "Clock" or v.type not in FMI3_TYPES:
                continue
            shape = []
            for d in v.dimensions:
                if d.start is not None:
                    shape.append(int(d.start))
                    continue
                size_variable = by_vr.get(d.valueReference)
                if size_variable is None or size_variable.start is None:
                    raise InputError(f"{where}: variable {v.name!r} has a <Dimension valueReference="
                                     f"\"{d.valueReference}\"> with no such variable or no start value")
                try:
                    shape.append(int(size_variable.start))
                except ValueError:
                    raise InputError(f"{where}: variable {v.name!r}: its dimension {size_variable.name!r} has "
                                     f"start {size_variable.start!r}, not a whole number") from None
            shape = tuple(shape)
            kind, group, _, _, _ = FMI3_TYPES[v.type]
            unit = v.unit or (v.declaredType.unit if v.declaredType else "") or ""
            items = ({int(i.value): i.name for i in v.declaredType.items}
                     if v.type == "Enumeration" and v.declaredType is not None else None)
            low, high = bound(v, "min"), bound(v, "max")
            common = dict(unit=unit, min=low, max=high, initial=v.initial, items=items,
                          declared_type=v.declaredType.name if v.declaredType is not None else None,
                          fmi_type=v.type, wide=group == "Wide", fmi_version="3.0")
            variability = v.variability or "continuous"
            whole = VariableInfo(v.name, kind, v.valueReference, v.causality, variability, start=v.start, **common)
            self._scalars[v.name] = whole
            self._by_vr.setdefault(v.valueReference, v)
            if not shape:
                self.variables[v.name] = whole
                continue
            size = int(np.prod(shape))
            starts = _starts(v, size, self.path) or [None] * size
            names = [v.name + s for s in _subscripts(shape)]
            for k, name in enumerate(names):
                self.variables[name] = VariableInfo(name, kind, v.valueReference, v.causality, variability,
                                                    start=starts[k], element=(v.name, k), **common)
            self.arrays[v.name] = {"shape": list(shape), "elements": names, "type": v.type}

    def array_of(self, info: VariableInfo) -> str:
        return info.element[0] if info.element else info.name

    def size_of(self, name: str) -> int:
        return int(np.prod(self.arrays[name]["shape"])) if name in self.arrays else 1

    def vr_of(self, name: str) -> int:
        return self._scalars[name].vr

    def start_array(self, name: str, dtype) -> np.ndarray:
        """The start values of a variable (every element), as ``dtype`` (0 where none is given)."""
        info = self._scalars[name]
        size = self.size_of(name)
        variable = self._by_vr.get(info.vr)
        texts = _starts(variable, size, self.path) if variable is not None and variable.name == name else None
        texts = texts or ([info.start] * size if info.start is not None and size == 1 else None)
        if not texts:
            return np.zeros(size, dtype=dtype)
        if dtype == np.bool_:
            return np.array([t.strip().lower() in ("true", "1") for t in texts], dtype=dtype)
        if np.issubdtype(dtype, np.integer):
            return np.array([int(t) for t in texts], dtype=dtype)
        return np.array([float(t) for t in texts], dtype=dtype)

    def variable(self, name: str, where: str) -> VariableInfo:
        """A variable by name: an element ``y[2]``, a scalar, or a whole array ``y`` (its element
        type, causality and unit)."""
        info = self.variables.get(name) or self._scalars.get(name)
        if info is None:
            raise InputError(f"{where}: FMU {self.path.name} (component {self.instance!r}) has no variable {name!r}")
        return info

    def feedthrough(self) -> dict[str, set[str]]:
        """``{output element: input elements it depends on}``, from ``ModelStructure/Output``."""
        md = self.model_description
        elements = {name: self.arrays[name]["elements"] if name in self.arrays else [name] for name in self._scalars}
        inputs = {n for n, v in self.variables.items() if v.causality == "input"}
        result = {n: set(inputs) for n, v in self.variables.items() if v.causality == "output"}
        for unknown in md.outputs:
            if unknown.dependencies is None:
                continue
            depends = {e for d in unknown.dependencies for e in elements.get(d.name, []) if e in inputs}
            for element in elements.get(unknown.variable.name, []):
                result[element] = depends
        return result

    # -- values ------------------------------------------------------------------------

    def check_value(self, name: str, value: object, where: str) -> object:
        """As :meth:`FMUInstance.check_value <pyharness.fmu.FMUInstance.check_value>`, with the
        range of the FMI 3.0 integer type (an Int8 takes -128 .. 127)."""
        v = self.variable(name, where)
        if v.type == "Binary":
            if not isinstance(value, str):
                raise InputError(f"{where}: {self.instance}.{name} is a Binary, given as hexadecimal text; "
                                 f"got {value!r}")
            try:
                bytes.fromhex(value)
            except ValueError:
                raise InputError(f"{where}: {self.instance}.{name} is a Binary: {value!r} is not hexadecimal") from None
            return value
        checked = FMUInstance.check_value(self, name, value, where)
        limits = FMI3_TYPES[v.fmi_type][4] if v.type == "Integer" else None
        if limits is not None and not limits[0] <= checked <= limits[1]:
            raise InputError(f"{where}: {self.instance}.{name} = {checked!r} is outside the range of "
                             f"{v.fmi_type} [{limits[0]}, {limits[1]}]")
        if v.fmi_type == "Float32" and math.isfinite(checked) and abs(checked) > float(np.finfo(np.float32).max):
            raise InputError(f"{where}: {self.instance}.{name} = {checked!r} does not fit a Float32")
        return checked

    def set_value(self, name: str, value: object, where: str) -> None:
        """Set one variable (an element of an array: the whole array, its other elements as set
        before or from their start values)."""
        v = self.variable(name, where)
        array = self.array_of(v)
        if v.element is None and array in self.arrays:
            shape = tuple(self.arrays[array]["shape"])
            raise InputError(f"{where}: {self.instance}.{name} is an array of shape {shape}: "
                             f"set its elements, {self.arrays[array]['elements'][0]} ...")
        if v.type in ("String", "Binary"):
            self._set_texts([name], [value])
            return
        binding = self._pending.get(array)
        if binding is None:
            binding = self._pending[array] = Binding3(self, FMI3_TYPES[v.fmi_type][1], self._elements(array), "Set")
            dtype = FMI3_TYPES[v.fmi_type][3]
            start = self.start_array(array, dtype)
            if v.wide:  # the elements' bits, as a Wide input fed from Wide outputs holds them
                binding.values.view(np.int64)[:] = start.view(np.int64)
                binding.source_bits[:] = 1 if v.fmi_type == "Int64" else 2
            else:
                binding.values[:] = start
        k = binding.names.index(name)
        if v.wide:
            binding.values.view(np.int64)[k] = np.array([int(value)], dtype=FMI3_TYPES[v.fmi_type][3]).view(np.int64)[0]
            binding.source_bits[k] = 1 if v.fmi_type == "Int64" else 2
        else:
            binding.values[k] = float(value)
        status = binding.set()
        if status > _WARNING:
            raise InputError(f"{where}: {self.instance}.{name} = {value!r} was rejected by the FMU"
                             + (f": {self.messages[-1]}" if self.messages else ""))

    def _elements(self, array: str) -> list[str]:
        return self.arrays[array]["elements"] if array in self.arrays else [array]


    def binding(self, names: list[str]) -> dict[str, Binding3]:
        """The bound elements ``names``, one :class:`Binding3` per bus group; Strings and Binaries are
        bound apart (:meth:`get_strings`, :meth:`set_strings`)."""
        return self._bindings(names, "Get")

    def _bindings(self, names: list[str], direction: str) -> dict[str, Binding3]:
        groups: dict[str, list[str]] = {}
        for name in names:
            group = FMI3_TYPES[self.variables[name].fmi_type][1]
            if group is not None:
                groups.setdefault(group, []).append(name)
        return {g: _Both(self, g, ns) for g, ns in groups.items()}

    def calls(self, bindings: dict, direction: str) -> list[tuple]:
        """``(function, name, handle, vr, count, buffer)`` per binding, as the engines call them."""
        result = []
        for binding in bindings.values():
            side = binding.side(direction)
            function = side.set if direction == "Set" else side.get
            if self._me is not None and direction == "Set":
                function = self._me_setter(function)
            elif self.event_mode and direction == "Set":
                discrete = np.array([self.variables[n].variability != "continuous" for n in side.names])
                if discrete.any():
                    function = self._event_setter(function, side, discrete)
            result.append((function, side.function_name, self.handle, None, None, None))
        return result

    def _event_setter(self, function, side: Binding3, discrete: np.ndarray):
        """An Event-Mode FMU's discrete inputs: a change after initialization is set in Event Mode
        (``fmi3EnterEventMode``, the set, ``fmi3UpdateDiscreteStates``, ``fmi3EnterStepMode``), as
        FMI 3.0 asks of an importer that uses Event Mode; a continuous one in Step Mode."""
        last = np.full(int(discrete.sum()), np.nan)

        def set_inputs(*args):
            now = side.values[discrete]
            if not self._stepping or now.view(np.int64).tolist() == last.view(np.int64).tolist():
                last[:] = now
                return function(*args)
            last[:] = now
            try:
                self._call("fmi3EnterEventMode")
                status = function(*args)
                if status > _WARNING:
                    return status
                if not self.event_times or self.event_times[-1] != self._now:
                    self.event_times.append(self._now)
                if self._update_discrete_states():
                    self._terminated, self._last = True, self._now
                self._call("fmi3EnterStepMode")
            except FMUCallError as error:
                return error.status
            return status

        return set_inputs

    def _me_setter(self, function):
        def set_inputs(*args):
            self._me.before_inputs()
            return function(*args)

        return set_inputs

    def set_inputs(self, bindings: dict) -> None:
        for function, name, handle, vr, count, buffer in self.calls(bindings, "Set"):
            status = function(handle, vr, count, buffer)
            if status > _WARNING:
                self.check(name, status)

    def get_outputs(self, bindings: dict) -> None:
        for function, name, handle, vr, count, buffer in self.calls(bindings, "Get"):
            status = function(handle, vr, count, buffer)
            if status > _WARNING:
                self.check(name, status)

    def get_values(self, names: list[str]) -> dict[str, float]:
        out: dict[str, float] = {}
        for group in self._bindings(names, "Get").values():
            self.get_outputs({group.type: group})
            for name, value in zip(group.names, group.get_side.values.tolist()):
                out[name] = value
        return out

    def get_strings(self, names: list[str]) -> list[str]:
        """The String (as UTF-8 text) and Binary (as hexadecimal text) variables ``names``."""
        out = []
        for name in names:
            v = self.variables[name]
            vrs = (ctypes.c_uint * 1)(v.vr)
            if v.type == "String":
                value = (ctypes.c_char_p * 1)()
                status = self.calls3["fmi3GetString"](self.handle, vrs, 1, value, 1)
                self.check("fmi3GetString", status)
                out.append((value[0] or b"").decode("utf-8", "replace"))
            else:
                sizes = (_size_t * 1)()
                value = (_vp * 1)()
                status = self.calls3["fmi3GetBinary"](self.handle, vrs, 1, sizes, value, 1)
                self.check("fmi3GetBinary", status)
                out.append(ctypes.string_at(value[0], sizes[0]).hex() if value[0] else "")
        return out

    def set_strings(self, names: list[str], values: list[str]) -> None:
        if names:
            if self._me is not None:
                self._me.before_inputs()
            self._set_texts(names, values)

    def _set_texts(self, names: list[str], values: list[str]) -> None:
        for name, text in zip(names, values):
            v = self.variables.get(name) or self._scalars[name]
            vrs = (ctypes.c_uint * 1)(v.vr)
            if v.type == "String":
                status = self.calls3["fmi3SetString"](self.handle, vrs, 1,
                                                      (ctypes.c_char_p * 1)(str(text).encode("utf-8")), 1)
                self.check("fmi3SetString", status)
            else:
                data = bytes.fromhex(text) if text else b""
                buffer = ctypes.create_string_buffer(data, max(len(data), 1))
                status = self.calls3["fmi3SetBinary"](self.handle, vrs, 1, (_size_t * 1)(len(data)),
                                                      (_vp * 1)(ctypes.addressof(buffer)), 1)
                self.check("fmi3SetBinary", status)

    # -- lifecycle ---------------------------------------------------------------------

    def _log(self, env, status, category, message) -> None:
        text = (message or b"").decode("utf-8", "replace")
        self.messages.append(text)
        log.log(logging.WARNING if status == _WARNING else logging.DEBUG, "%s: %s", self.instance, text)

    def log_message(self, status: int, category: str, text: str) -> None:
        self.messages.append(text)

    def check(self, function: str, status: int, time: float | None = None) -> None:
        if status > _WARNING:
            self.failed = True
            raise FMUCallError(self.instance, function, status, self._time if time is None else time,
                               list(self.messages))

    def _call(self, name: str, *args) -> None:
        status = self.calls3[name](self.handle, *args)
        if status > _WARNING:
            self.failed = status > _DISCARD
            raise FMUCallError(self.instance, name, status, self._time, list(self.messages))

    def instantiate(self) -> None:
        # FMI 3.0: a native path with a trailing separator (FMI 2.0 took a URI)
        resources = os.path.join(self._directory, "resources") + os.path.sep
        md = self.model_description
        name, token = self.instance.encode("utf-8"), (md.guid or "").encode("utf-8")
        if self.interface == "CoSimulation":
            handle = self.calls3["fmi3InstantiateCoSimulation"](
                name, token, resources.encode("utf-8"), False, False, self.event_mode, self.early_return,
                None, 0, None, self._logger, self._intermediate)
        else:
            handle = self.calls3["fmi3InstantiateModelExchange"](
                name, token, resources.encode("utf-8"), False, False, None, self._logger)
        if not handle:
            raise FMUCallError(self.instance, f"fmi3Instantiate{self.interface}", _ERROR, self._time,
                               ["the FMU returned no instance", *self.messages])
        self.handle.value = handle
        self._instantiated = True

    def setup_experiment(self, start_time: float, stop_time: float | None = None) -> None:
        """FMI 3.0 has no fmi2SetupExperiment: the span goes to ``fmi3EnterInitializationMode``."""
        self._time, self._stop, self._now = start_time, stop_time, start_time

    def enter_initialization_mode(self) -> None:
        tolerance = self.tolerance
        self._call("fmi3EnterInitializationMode", tolerance is not None, tolerance or 0.0, self._time,
                   self._stop is not None, self._stop if self._stop is not None else 0.0)

    def exit_initialization_mode(self) -> None:
        self._call("fmi3ExitInitializationMode")
        if self._me is not None:
            try:
                self._me.initialized(self._time)
            except FMICallException as error:
                self.failed = error.status > _DISCARD
                raise FMUCallError(self.instance, error.function, error.status, self._time,
                                   list(self.messages)) from None
        elif self.event_mode:  # Event Mode after initialization (eventModeUsed): settle, then step
            if self._update_discrete_states():
                self._terminated, self._last = True, self._time
            self._call("fmi3EnterStepMode")
        self._stepping = True

    def _update_discrete_states(self) -> bool:
        """``fmi3UpdateDiscreteStates`` until the discrete states settle; True: the FMU asks to end the run."""
        u = self._update
        for _ in range(1000):
            status = self.calls3["fmi3UpdateDiscreteStates"](
                self.handle, ctypes.byref(u, 0), ctypes.byref(u, 1), ctypes.byref(u, 2), ctypes.byref(u, 3),
                ctypes.byref(u, 4), ctypes.byref(self._next_event))
            self.check("fmi3UpdateDiscreteStates", status)
            if u[1]:
                return True
            if not u[0]:
                return False
        raise FMUCallError(self.instance, "fmi3UpdateDiscreteStates", _ERROR, self._time,
                           ["the discrete states did not settle in 1000 iterations", *self.messages])

    def terminate(self) -> None:
        self._call("fmi3Terminate")

    def free(self, reuse: bool = True) -> None:
        if self._instantiated:
            self.free_saved_state()
            self.calls3["fmi3FreeInstance"](self.handle)
            self._instantiated = False
        if self._directory is not None:
            self._dll = None
            unpacked.release(self._file, self._directory, reusable=reuse)
            self._directory = None

    def drive_inputs(self, table) -> None:
        if self._me is not None:
            hook = table.applier(self.instance, self.variables, _ModelExchangeCalls(self))
            if hook is not None:
                self._me.drive(hook)

    @property
    def model_exchange(self):
        return self._me

    # -- the step ----------------------------------------------------------------------

    def _step(self, time: float, step: float) -> int:
        """One macro step, through the FMU's events: fmi3OK, fmi3Discard when the FMU asks to end the
        run (:meth:`terminate_requested`), or the failing status."""
        self._time = time
        if self._terminated:  # asked at initialization (Event Mode), or before
            return _DISCARD
        if self._me is not None:
            try:
                return self._me.do_step(time, step)
            except FMICallException as error:
                self.messages.append(f"{error.function} returned status {error.status} during the "
                                     "integration of the macro step")
                return error.status
            except RuntimeError as error:
                self.messages.append(f"the integration failed at t = {self._me.time:.16g}: {error}")
                return _ERROR
        end = time + step
        flags, last = self._flags, self._last_time
        current = time
        do_step = self.calls3["fmi3DoStep"]
        for _ in range(100000):
            status = do_step(self.handle, current, end - current, True, ctypes.byref(flags, 0),
                             ctypes.byref(flags, 1), ctypes.byref(flags, 2), ctypes.byref(last))
            if status > _WARNING:
                return status
            reached = last.value if flags[2] else end
            if flags[1]:  # terminateSimulation: at lastSuccessfulTime, where the FMU says one within the step
                t = last.value
                self._terminated, self._last = True, t if math.isfinite(t) and current <= t <= end else end
                return _DISCARD
            if flags[0] and self.event_mode:  # eventHandlingNeeded
                self.event_times.append(reached)
                try:
                    self._call("fmi3EnterEventMode")
                    if self._update_discrete_states():
                        self._terminated, self._last = True, reached
                        return _DISCARD
                    self._call("fmi3EnterStepMode")
                except FMUCallError as error:
                    return error.status
            if not flags[2] or reached >= end or math.isclose(reached, end, rel_tol=1e-12, abs_tol=0.0):
                self._now = end
                return _OK
            if reached <= current:
                self.messages.append(f"fmi3DoStep returned early at lastSuccessfulTime = {reached:.16g}, "
                                     f"not after the step's start {current:.16g}")
                return _ERROR
            current = reached
        self.messages.append("fmi3DoStep returned early 100000 times in one macro step")
        return _ERROR

    def terminate_requested(self) -> bool:
        if self._me is not None:
            return self._me.terminated
        return self._terminated

    def last_successful_time(self, default: float) -> float:
        if self._me is not None:
            return self._me.time
        return self._last if self._terminated else default

    # -- FMU state, for rollback -------------------------------------------------------

    def save_state(self) -> None:
        status = self.calls3["fmi3GetFMUState"](self.handle, ctypes.byref(self._saved))
        self.check("fmi3GetFMUState", status)

    def restore_state(self) -> None:
        status = self.calls3["fmi3SetFMUState"](self.handle, self._saved)
        self.check("fmi3SetFMUState", status)
        self.failed = False

    def free_saved_state(self) -> None:
        if self._saved and self.calls3.has("fmi3FreeFMUState"):
            self.calls3["fmi3FreeFMUState"](self.handle, ctypes.byref(self._saved))


class _Both:
    """A group's elements bound both ways: the bus sets an input binding and gets an output one
    through the same object (``binding()`` does not say which it is for)."""

    def __init__(self, fmu: FMU3Instance, group: str, names: list[str]) -> None:
        self.fmu, self.type, self.names = fmu, group, list(names)
        self._sides: dict[str, Binding3] = {}
        self.n = len(names)
        self.buffer = (ctypes.c_double * max(self.n, 1))()
        self.values = np.ctypeslib.as_array(self.buffer)[: self.n]
        self.count, self.vr = _size_t(self.n), None
        self._bits = np.zeros(self.n, dtype=np.int8)

    def side(self, direction: str) -> Binding3:
        """The calls of one direction, made when first asked for (both share :attr:`values`)."""
        side = self._sides.get(direction)
        if side is None:
            side = self._sides[direction] = Binding3(self.fmu, self.type, self.names, direction, self.buffer)
            side.source_bits = self._bits
        return side

    @property
    def get_side(self) -> Binding3:
        return self.side("Get")

    @property
    def source_bits(self) -> np.ndarray:
        return self._bits


class _ModelExchangeCalls:
    """What :class:`~pyharness.modelexchange.ModelExchangeStepper` (and an input file's hook) calls,
    as fmpy's ``FMU2Model`` names them, on an FMI 3.0 Model Exchange instance; a bad status raises
    fmpy's ``FMICallException``."""

    def __init__(self, fmu: FMU3Instance) -> None:
        self.fmu = fmu
        self.calls = fmu.calls3
        self._u = (ctypes.c_bool * 5)()
        self._next = ctypes.c_double()
        self._b = (ctypes.c_bool * 2)()

    def _check(self, name: str, status: int) -> None:
        if status > _WARNING:
            raise FMICallException(function=name, status=status)

    def _simple(self, name: str, *args) -> None:
        self._check(name, self.calls[name](self.fmu.handle, *args))

    def newDiscreteStates(self):
        u = self._u
        self._check("fmi3UpdateDiscreteStates", self.calls["fmi3UpdateDiscreteStates"](
            self.fmu.handle, ctypes.byref(u, 0), ctypes.byref(u, 1), ctypes.byref(u, 2), ctypes.byref(u, 3),
            ctypes.byref(u, 4), ctypes.byref(self._next)))
        return bool(u[0]), bool(u[1]), bool(u[2]), bool(u[3]), bool(u[4]), self._next.value

    def enterContinuousTimeMode(self) -> None:
        self._simple("fmi3EnterContinuousTimeMode")

    def enterEventMode(self) -> None:
        self._simple("fmi3EnterEventMode")

    def setTime(self, time: float) -> None:
        self._simple("fmi3SetTime", time)

    def completedIntegratorStep(self):
        b = self._b
        self._simple("fmi3CompletedIntegratorStep", True, ctypes.byref(b, 0), ctypes.byref(b, 1))
        return bool(b[0]), bool(b[1])

    def getContinuousStates(self, x, n) -> None:
        self._simple("fmi3GetContinuousStates", x, n)

    def setContinuousStates(self, x, n) -> None:
        self._simple("fmi3SetContinuousStates", x, n)

    def getDerivatives(self, dx, n) -> None:
        self._simple("fmi3GetContinuousStateDerivatives", dx, n)

    def getEventIndicators(self, z, n) -> None:
        self._simple("fmi3GetEventIndicators", z, n)

    def getNominalsOfContinuousStates(self, nominals, n) -> None:
        self._simple("fmi3GetNominalsOfContinuousStates", nominals, n)

    # an input file's hook (pyharness.inputs.InputHook) sets scalar inputs by value reference
    def _set(self, vrs, values, kind: str) -> None:
        for vr, value in zip(vrs, values):
            name = next(n for n, v in self.fmu.variables.items() if v.vr == vr and v.causality == "input")
            self.fmu.set_value(name, bool(value) if kind == "Boolean" else value, "input file")

    def setReal(self, vrs, values) -> None:
        self._set(vrs, values, "Real")

    def setInteger(self, vrs, values) -> None:
        self._set(vrs, [int(v) for v in values], "Integer")

    def setBoolean(self, vrs, values) -> None:
        self._set(vrs, values, "Boolean")


# the enumeration check of FMI 2.0's instance, which check_value uses
FMU3Instance._enumeration_value = FMUInstance._enumeration_value
