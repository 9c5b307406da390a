"""One FMI 2.0 Co-Simulation instance, as the master drives it.

Built on fmpy's ``FMU2Slave`` for loading and the FMI call set, with two
additions the master needs: a bad status becomes a typed
:class:`~pyharness.errors.FMUCallError` naming the instance, the function, the
time and the FMU's last log message; and the per-step calls (one ``fmi2SetReal``
of all inputs, one ``fmi2DoStep``, one ``fmi2GetReal`` of all outputs) go straight
to the library's C functions with value-reference and value arrays allocated
once, so a macro step allocates nothing.  The set/get functions are called
through prototypes without ``argtypes`` on ctypes objects made once (the
instance handle, the arrays, the ``size_t`` count), so a call converts nothing:
about half the cost of a call through fmpy's typed wrappers.
"""

from __future__ import annotations

import ctypes
import itertools
import logging
import math
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from fmpy.fmi1 import FMICallException, calloc, free
from fmpy.fmi2 import (
    FMU2Model,
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.logging import addLoggerProxy

from pyharness import unpacked
from pyharness.errors import FMUCallError, InputError

__all__ = ["CALL_TYPE", "FMUInstance", "IOBinding", "RawCalls", "VariableInfo", "bound", "declared_tolerance",
           "is_ours"]

log = logging.getLogger(__name__)

# without the compiled core: instances by the key fmpy's proxy passes back as componentEnvironment
_by_key: dict[int, FMUInstance] = {}
_keys = itertools.count(1)


@fmi2CallbackLoggerTYPE
def _dispatch(env, instance, status, category, message):
    fmu = _by_key.get(env or 0)
    text = message.decode("utf-8", "replace")
    if fmu is not None:
        fmu.log_message(status, (category or b"").decode("utf-8", "replace"), text)
    else:
        log.warning("%s: %s", (instance or b"?").decode("utf-8", "replace"), text)

_OK, _WARNING, _DISCARD, _PENDING = 0, 1, 2, 5
#: fmi2StatusKind values (fmi2FunctionTypes.h)
_LAST_SUCCESSFUL_TIME, _TERMINATED = 2, 3
_TYPES = ("Real", "Integer", "Boolean")
#: the FMI call (and bus) type of each FMI 2.0 variable type: an Enumeration is set and got as an
#: Integer; a String has no place on the numeric bus (see :attr:`FMUInstance.strings`)
CALL_TYPE = {"Real": "Real", "Integer": "Integer", "Enumeration": "Integer", "Boolean": "Boolean",
             "String": "String"}


def is_ours(path: Path) -> bool:
    """Whether ``path`` is one of the FMUs ``make fmus`` builds (an FMU of exports.toml in fmus/)."""
    exports = Path(__file__).resolve().parents[1] / "exports.toml"
    try:
        import tomllib

        names = {entry.get("name") or str(entry.get("class", "")).rpartition(".")[2]
                 for entry in tomllib.loads(exports.read_text()).get("fmu", []) if isinstance(entry, dict)}
    except (OSError, ValueError):
        return False
    return path.parent.name == "fmus" and path.stem in names


@dataclass(frozen=True)
class VariableInfo:
    name: str
    type: str
    vr: int
    causality: str
    variability: str
    unit: str
    start: str | None
    min: float | None = None
    max: float | None = None
    initial: str | None = None
    #: an Enumeration's items, value -> name (its declared type's)
    items: dict[int, str] | None = None
    declared_type: str | None = None
    #: the FMI type as the modelDescription names it (FMI 3.0: Float32, Int8, ...; FMI 2.0: as ``type``);
    #: ``type`` is its SSP 1.0 kind (Real, Integer, Boolean, Enumeration, String, Binary)
    fmi_type: str | None = None
    #: an element of an FMI 3.0 array variable: (the array's name, its flat index, row-major)
    element: tuple[str, int] | None = None
    #: an FMI 3.0 Int64 or UInt64: its bus slot holds the integer's 64 bits, not a double
    wide: bool = False
    #: the FMI version of the FMU it belongs to (the messages say which standard's rule applies)
    fmi_version: str = "2.0"

    @property
    def settable(self) -> bool:
        """Whether FMI lets the master set it before initialization (where the harness sets
        every value): parameters and inputs, and any variable with ``initial`` exact or approx
        (a state's start value, say), unless constant.  An FMI 3.0 structural parameter is not:
        the harness keeps the shapes of the modelDescription (no Configuration Mode)."""
        if self.variability == "constant" or self.causality in ("independent", "calculatedParameter",
                                                                 "structuralParameter"):
            return False
        return self.causality in ("parameter", "input") or self.initial in ("exact", "approx")

    def why_not_settable(self) -> str:
        initial = f" with initial={self.initial!r}" if self.initial else ""
        if self.causality == "structuralParameter":
            return ("an FMI 3.0 structural parameter: the harness runs the FMU with the array sizes of its "
                    "modelDescription (it does not use Configuration Mode)")
        return (f"a{'n' if self.causality[0] in 'aeiou' else ''} {self.causality} {self.variability} "
                f"variable{initial}: FMI {self.fmi_version} sets only parameters, inputs and variables with initial "
                "\"exact\" or \"approx\" before initialization")


def declared_tolerance(md, path: Path) -> float | None:
    """The ``DefaultExperiment`` tolerance of a model description (None: it declares none)."""
    text = None if md.defaultExperiment is None else md.defaultExperiment.tolerance
    if text is None:
        return None
    try:
        value = float(text)
    except (TypeError, ValueError):
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise InputError(f"{path}: DefaultExperiment tolerance {text!r} is not a positive number")
    return value


def _items(variable) -> dict[int, str] | None:
    if variable.type != "Enumeration" or variable.declaredType is None:
        return None
    return {int(i.value): i.name for i in variable.declaredType.items}


def bound(variable, name: str) -> float | None:
    """The variable's ``min`` or ``max``, or its declared type's, as a number (None: unbounded)."""
    value = getattr(variable, name, None)
    if value is None and variable.declaredType is not None:
        value = getattr(variable.declaredType, name, None)
    try:
        return None if value is None else float(value)
    except (TypeError, ValueError):
        return None


class IOBinding:
    """Preallocated arrays for one group of same-typed variables of one instance.

    ``values`` is a NumPy view of the ctypes buffer the FMI call reads or writes,
    so the master moves data with NumPy and the FMU sees it without a copy.
    """

    def __init__(self, type_: str, variables: list[VariableInfo]) -> None:
        self.type = type_
        self.names = [v.name for v in variables]
        n = len(variables)
        self.vr = (ctypes.c_uint * max(n, 1))(*[v.vr for v in variables])
        ctype = ctypes.c_double if type_ == "Real" else ctypes.c_int
        self.buffer = (ctype * max(n, 1))()
        self.values = np.ctypeslib.as_array(self.buffer)[:n]
        self.n = n
        self.count = ctypes.c_size_t(n)  # the size_t argument, made once


class RawCalls:
    """An instance's per-step FMI functions, called without fmpy in between: the public table a
    master steps through (the Python engine calls them, the compiled core takes their addresses).

    ``typed[name]`` has ``argtypes`` (ordinary Python arguments); ``untyped[name]`` (the
    ``fmi2Set<Type>``/``fmi2Get<Type>`` and ``fmi2DoStep``) passes its ctypes arguments as they
    are: no conversion, so the caller passes exactly ``c_void_p``, arrays, ``c_size_t``,
    ``c_double`` and ``c_int``."""

    def __init__(self) -> None:
        self.typed: dict[str, Callable[..., int]] = {}
        self.untyped: dict[str, Callable[..., int]] = {}
        self.addresses: dict[str, int] = {}

    def add(self, name: str, address: int, argtypes: list, untyped: bool) -> None:
        """The C function ``name`` at ``address``, typed, and untyped too when ``untyped``."""
        self.addresses[name] = address
        self.typed[name] = ctypes.CFUNCTYPE(ctypes.c_int, *argtypes)(address)
        if untyped:
            self.untyped[name] = ctypes.CFUNCTYPE(ctypes.c_int)(address)

    def replace_step(self, step: Callable[[float, float], int]) -> None:
        """``fmi2DoStep`` as ``step(time, step) -> status``, a Python function (a Model Exchange
        FMU's macro step, integrated by the master): it has no address."""
        self.addresses.pop("fmi2DoStep", None)
        self.typed["fmi2DoStep"] = lambda _component, time, h, _flag: step(time, h)
        self.untyped["fmi2DoStep"] = lambda _component, time, h, _flag: step(time.value, h.value)

    def address(self, name: str) -> int:
        """The C function ``name``'s address (for the compiled core)."""
        try:
            return self.addresses[name]
        except KeyError:
            raise KeyError(f"{name} is no C function of this instance") from None


class FMUInstance:
    """An FMI 2.0 FMU loaded and instantiated for Co-Simulation (or Model Exchange, integrated by the
    master) under the name ``instance``; :func:`pyharness.loading.open_fmu` opens any FMI version."""

    fmi_version = "2.0"
    #: the FMI function of the step, as errors name it
    step_name = "fmi2DoStep"
    #: FMI 3.0 only: array variables, Event Mode and early return in Co-Simulation
    arrays: dict[str, dict] = {}
    event_mode = False
    early_return = False

    def __init__(self, path: Path | str, instance: str, implementation: str = "any",
                 tolerance: float | None = None) -> None:
        """``implementation`` (SSP's): ``any`` uses Co-Simulation where the FMU has it, else Model
        Exchange (integrated by the master: :mod:`pyharness.modelexchange`).  ``tolerance`` (the
        run's ``run.tolerance``) goes to ``fmi2SetupExperiment`` with ``toleranceDefined = true``,
        as does the FMU's ``DefaultExperiment`` tolerance where it is None (as fmpy does); with
        neither the FMU keeps its own default (``toleranceDefined = false``).  It is also the
        relative tolerance of a Model Exchange FMU's integration (there 1e-6 without either)."""
        self.path = Path(path)
        self.instance = instance
        if not self.path.exists():
            raise InputError(f"{self.path}: no such FMU (for component {instance!r}"
                             + ("; run make fmus)" if is_ours(self.path) else ")"))
        self._file = unpacked.key(self.path)
        try:
            self.model_description, problems = unpacked.describe(self.path, self._file)
        except Exception as error:  # noqa: BLE001 - any unreadable FMU is bad input
            raise InputError(f"{self.path}: not a readable FMU: {error}") from None
        #: what fmpy's validator finds wrong in the modelDescription (pyharness.runner warns, or
        #: refuses with --strict)
        self.problems: list[str] = problems
        md = self.model_description
        if md.fmiVersion != "2.0":  # pyharness.loading.open_fmu opens the others
            raise InputError(f"{self.path}: FMI {md.fmiVersion}; FMUInstance runs FMI 2.0 "
                             "(pyharness.loading.open_fmu opens FMI 3.0 too)")
        declared = declared_tolerance(md, self.path)
        #: the tolerance given to fmi2SetupExperiment (None: toleranceDefined = false), and where it
        #: came from ("run.tolerance", "DefaultExperiment", or None)
        self.tolerance = tolerance if tolerance is not None else declared
        self.tolerance_source = ("run.tolerance" if tolerance is not None
                                 else "DefaultExperiment" if declared is not None else None)
        if md.coSimulation is None and md.modelExchange is None:
            raise InputError(f"{self.path}: the FMU has neither a CoSimulation nor a ModelExchange interface")
        wanted = {"CoSimulation": md.coSimulation, "ModelExchange": md.modelExchange}.get(implementation, True)
        if wanted is None:
            raise InputError(f"{self.path}: component {instance!r} asks for implementation "
                             f"{implementation!r}, which the FMU does not have")
        me = implementation == "ModelExchange" or md.coSimulation is None
        #: the interface driven: CoSimulation, or ModelExchange integrated by the master
        self.interface = "ModelExchange" if me else "CoSimulation"
        #: the compiled core steps Co-Simulation FMUs only (a Model Exchange one is stepped in Python)
        self.compiled_ok = not me
        self.guid = md.guid
        self.variables: dict[str, VariableInfo] = {
            v.name: VariableInfo(v.name, v.type, v.valueReference, v.causality, v.variability,
                                 v.unit or (v.declaredType.unit if v.declaredType else "") or "",
                                 v.start, bound(v, "min"), bound(v, "max"), v.initial, _items(v),
                                 v.declaredType.name if v.declaredType is not None else None, v.type)
            for v in md.modelVariables
        }
        cs = md.coSimulation
        # rollback of a Model Exchange FMU would need the integrator's state too: not offered
        self.can_get_set_state = False if me else bool(cs.canGetAndSetFMUstate)
        # the master steps at a fixed step; only rollback's half steps change it
        self.can_vary_step = True if me else bool(cs.canHandleVariableCommunicationStepSize)
        # inputs are held over the step (zero-order hold): no input derivatives are set, and
        # outputs' derivatives are not read, whatever the FMU could give
        self.max_output_derivative_order = 0 if me else int(cs.maxOutputDerivativeOrder or 0)
        self._me = None
        self.messages: deque[str] = deque(maxlen=50)
        self._instantiated = False
        self._directory = unpacked.acquire(self.path, self._file)
        try:
            if me:
                self._fmu = FMU2Model(guid=md.guid, unzipDirectory=self._directory,
                                      modelIdentifier=md.modelExchange.modelIdentifier, instanceName=instance)
            else:
                self._fmu = FMU2Slave(guid=md.guid, unzipDirectory=self._directory,
                                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName=instance)
            #: the per-step FMI functions (:class:`RawCalls`)
            self.raw_calls = self._raw_functions()
            if me:
                from pyharness.modelexchange import ModelExchangeStepper

                discrete = any(v.causality == "input" and v.variability != "continuous"
                               for v in md.modelVariables)
                self._me = ModelExchangeStepper(self._fmu, md, self.tolerance, discrete)
                # the master calls fmi2DoStep through these: the integration over the macro step
                self.raw_calls.replace_step(self._me_step)
        except Exception as error:  # noqa: BLE001 - no binary for this platform, a missing symbol
            unpacked.release(self._file, self._directory, reusable=False)
            raise InputError(f"{self.path}: cannot load the FMU's binary (component {instance!r}): "
                             f"{error}") from None
        self._callbacks = self._make_callbacks()
        self._time = 0.0
        self._instantiated = False
        self.handle = ctypes.c_void_p()  # the fmi2Component, as a ctypes object for untyped calls
        self._saved = ctypes.c_void_p()
        self.failed = False  # an FMU that returned fmi2Error is only freed, not terminated

    def drive_inputs(self, table) -> None:
        """An input file's values (a :class:`~pyharness.inputs.InputTable`) inside a Model Exchange
        FMU's macro step as well (a Co-Simulation FMU gets them at communication points only)."""
        if self._me is not None:
            hook = table.applier(self.instance, self.variables, self._fmu)
            if hook is not None:
                self._me.drive(hook)

    @property
    def model_exchange(self):
        """The integrator of a Model Exchange FMU (:class:`~pyharness.modelexchange.ModelExchangeStepper`:
        its ``tolerance`` and ``event_times``), None for a Co-Simulation one."""
        return self._me

    # -- lifecycle -----------------------------------------------------------------

    def log_message(self, status: int, category: str, text: str) -> None:
        """One message the FMU logged: kept for the error it may explain, warnings shown at once."""
        self.messages.append(text)
        # errors reach the user inside the FMUCallError; warnings only here
        log.log(logging.WARNING if status == _WARNING else logging.DEBUG, "%s: %s", self.instance, text)

    def _make_callbacks(self) -> fmi2CallbackFunctions:
        """The FMI callbacks of this instance, whose logger reaches this instance's :meth:`log_message`.

        fmpy's logger proxy (which formats the variadic message) keeps one global
        Python callback, the last one registered: so the proxy used here is the
        compiled core's, whose ``componentEnvironment`` is this instance's own sink.
        Without a C compiler, fmpy's proxy calls one dispatcher that routes by
        ``componentEnvironment``."""
        callbacks = fmi2CallbackFunctions()
        callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        from pyharness.core import CoreUnavailable, log_target

        try:
            proxy, self._log_target = log_target(self.log_message)
            callbacks.logger = ctypes.cast(proxy, fmi2CallbackLoggerTYPE)
            callbacks.componentEnvironment = ctypes.addressof(self._log_target)
        except CoreUnavailable:
            key = next(_keys)
            _by_key[key] = self
            self._log_key = key
            callbacks.logger = _dispatch
            callbacks.componentEnvironment = key
            addLoggerProxy(ctypes.byref(callbacks))
        return callbacks

    def _raw_functions(self) -> RawCalls:
        """Typed prototypes of the per-step functions, and untyped ones of set/get/doStep."""
        dll = self._fmu.dll
        signatures = {
            "fmi2DoStep": [ctypes.c_void_p, ctypes.c_double, ctypes.c_double, ctypes.c_int],
            "fmi2SetReal": [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p],
            "fmi2GetReal": [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p],
            "fmi2SetInteger": [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p],
            "fmi2GetInteger": [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p],
            "fmi2SetBoolean": [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p],
            "fmi2GetBoolean": [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_size_t, ctypes.c_void_p],
            "fmi2GetBooleanStatus": [ctypes.c_void_p, ctypes.c_int, ctypes.c_void_p],
            "fmi2GetRealStatus": [ctypes.c_void_p, ctypes.c_int, ctypes.c_void_p],
            "fmi2GetFMUstate": [ctypes.c_void_p, ctypes.c_void_p],
            "fmi2SetFMUstate": [ctypes.c_void_p, ctypes.c_void_p],
            "fmi2FreeFMUstate": [ctypes.c_void_p, ctypes.c_void_p],
        }
        calls = RawCalls()
        cosimulation_only = ("fmi2DoStep", "fmi2GetBooleanStatus", "fmi2GetRealStatus")
        for name, argtypes in signatures.items():
            if not hasattr(dll, name):
                if name in cosimulation_only and self.interface == "ModelExchange":
                    continue
                if name.endswith("FMUstate") and not self.can_get_set_state:
                    continue
            calls.add(name, ctypes.cast(getattr(dll, name), ctypes.c_void_p).value, argtypes,
                      (name[4:7] in ("Set", "Get") and name[7:] in _TYPES) or name == "fmi2DoStep")
        return calls

    def _call(self, function: str, *args):
        try:
            return getattr(self._fmu, function)(*args)
        except FMICallException as error:
            self.failed = error.status > _DISCARD
            raise FMUCallError(self.instance, error.function, error.status, self._time,
                               list(self.messages)) from None

    def instantiate(self) -> None:
        try:
            self._fmu.instantiate(callbacks=self._callbacks, loggingOn=False)
        except Exception as error:  # noqa: BLE001 - fmpy raises a bare Exception here
            raise FMUCallError(self.instance, "fmi2Instantiate", 3, self._time,
                               [str(error), *self.messages]) from None
        self.handle.value = self._fmu.component
        self._instantiated = True

    def setup_experiment(self, start_time: float, stop_time: float | None = None) -> None:
        """``fmi2SetupExperiment`` with :attr:`tolerance` (``toleranceDefined`` when it is not None)."""
        self._time = start_time
        self._call("setupExperiment", self.tolerance, start_time, stop_time)

    def enter_initialization_mode(self) -> None:
        self._call("enterInitializationMode")

    def exit_initialization_mode(self) -> None:
        self._call("exitInitializationMode")
        if self._me is not None:
            try:
                self._me.initialized(self._time)
            except FMICallException as error:
                self.failed = error.status > _DISCARD
                raise FMUCallError(self.instance, error.function, error.status, self._time,
                                   list(self.messages)) from None

    def terminate(self) -> None:
        self._call("terminate")

    def free(self, reuse: bool = True) -> None:
        """Free the instance; its unpacked files serve the next instance of the same FMU file
        (:mod:`pyharness.unpacked`) unless ``reuse`` is false (the file itself is about to go)."""
        if self._instantiated:
            self.free_saved_state()
            self._fmu.freeInstance()  # and unloads the library
            self._instantiated = False
        elif self._directory is not None:
            self._fmu.freeLibrary()
        if self._directory is not None:
            # the next instance of this file loads its own copy of the library from it
            unpacked.release(self._file, self._directory, reusable=reuse)
            self._directory = None
        _by_key.pop(getattr(self, "_log_key", None), None)

    # -- variables -----------------------------------------------------------------

    def feedthrough(self) -> dict[str, set[str]]:
        """``{output: inputs it depends on}`` from ``ModelStructure/Outputs`` (an output without
        ``dependencies`` depends on every input, as FMI 2.0 says)."""
        md = self.model_description
        inputs = {v.name for v in md.modelVariables if v.causality == "input"}
        result = {v.name: set(inputs) for v in md.modelVariables if v.causality == "output"}
        for unknown in md.outputs:
            if unknown.dependencies is not None:
                result[unknown.variable.name] = {d.name for d in unknown.dependencies if d.name in inputs}
        return result

    def variable(self, name: str, where: str) -> VariableInfo:
        try:
            return self.variables[name]
        except KeyError:
            raise InputError(f"{where}: FMU {self.path.name} (component {self.instance!r}) "
                             f"has no variable {name!r}") from None

    def check_value(self, name: str, value: object, where: str) -> object:
        """``value`` as the variable ``name`` takes it, checked against its type, ``min`` and ``max``.

        A Boolean is not a Real (TOML's ``true`` is no 1.0), a string is not a
        number, a Real must be finite; raises :class:`InputError` naming ``where``."""
        v = self.variable(name, where)
        at = f"{where}: {self.instance}.{name}"
        if v.type == "Boolean":
            if not isinstance(value, bool):
                raise InputError(f"{at} is a Boolean, got {value!r}")
            return value
        if v.type == "String":
            if not isinstance(value, str):
                raise InputError(f"{at} is a String, got {type(value).__name__} {value!r}")
            return value
        if v.type == "Enumeration":
            return self._enumeration_value(v, value, at)
        if v.type not in ("Real", "Integer"):
            raise InputError(f"{at}: {v.type} variables are not supported")
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            shown = f"the Boolean {str(value).lower()}" if isinstance(value, bool) else \
                f"{type(value).__name__} {value!r}"
            raise InputError(f"{at} is a{'n' if v.type == 'Integer' else ''} {v.type}, got {shown}")
        if v.type == "Integer":
            if isinstance(value, float) and not (math.isfinite(value) and value.is_integer()):
                raise InputError(f"{at} is an Integer, got {value!r}")
            value = int(value)
        else:
            value = float(value)
            if not math.isfinite(value):
                raise InputError(f"{at} = {value!r}: a Real parameter must be finite")
        if (v.min is not None and value < v.min) or (v.max is not None and value > v.max):
            low = "-inf" if v.min is None else f"{v.min:g}"
            high = "inf" if v.max is None else f"{v.max:g}"
            raise InputError(f"{at} = {value!r} is outside its range [{low}, {high}] "
                             f"(FMU {self.path.name})")
        return value

    def _enumeration_value(self, v: VariableInfo, value: object, at: str) -> int:
        """An Enumeration's value given as its integer or as an item's name."""
        items = v.items or {}
        if isinstance(value, str):
            by_name = {n: k for k, n in items.items()}
            if value not in by_name:
                raise InputError(f"{at} is an Enumeration {v.declared_type or ''}: {value!r} is none of "
                                 f"its items ({', '.join(map(repr, items.values())) or 'none declared'})")
            return by_name[value]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or int(value) != value:
            raise InputError(f"{at} is an Enumeration, got {value!r} (an item's name or its integer)")
        if items and int(value) not in items:
            raise InputError(f"{at} = {value!r} is none of the values of {v.declared_type or 'its type'} "
                             f"({', '.join(f'{k} {n!r}' for k, n in items.items())})")
        return int(value)

    def set_value(self, name: str, value: object, where: str) -> None:
        """Set one variable by name, converting ``value`` to its type."""
        v = self.variable(name, where)
        try:
            if v.type == "Real":
                self._call("setReal", [v.vr], [float(value)])
            elif v.type in ("Integer", "Enumeration"):
                if isinstance(value, bool) or int(value) != value:
                    raise InputError(f"{where}: {self.instance}.{name} is an {v.type}, got {value!r}")
                self._call("setInteger", [v.vr], [int(value)])
            elif v.type == "String":
                if not isinstance(value, str):
                    raise InputError(f"{where}: {self.instance}.{name} is a String, got {value!r}")
                self._call("setString", [v.vr], [value])
            elif v.type == "Boolean":
                if not isinstance(value, bool):
                    raise InputError(f"{where}: {self.instance}.{name} is a Boolean, got {value!r}")
                self._call("setBoolean", [v.vr], [value])
            else:
                raise InputError(f"{where}: {self.instance}.{name}: {v.type} variables are not supported")
        except (TypeError, ValueError):
            raise InputError(f"{where}: {self.instance}.{name}: {value!r} is not a {v.type}") from None
        except FMUCallError as error:
            raise InputError(f"{where}: {self.instance}.{name} = {value!r} was rejected by the FMU"
                             + (f": {error.log[-1]}" if error.log else "")) from None

    def get_values(self, names: list[str]) -> dict[str, float]:
        out: dict[str, float] = {}
        for name in names:
            v = self.variables[name]
            getter = {"Real": "getReal", "Integer": "getInteger", "Boolean": "getBoolean"}[CALL_TYPE[v.type]]
            out[name] = float(self._call(getter, [v.vr])[0])
        return out

    def binding(self, names: list[str]) -> dict[str, IOBinding]:
        """Preallocated arrays for ``names``, one group per FMI call type (an Enumeration goes with
        the Integers); Strings are not bound here (:meth:`get_strings`, :meth:`set_strings`)."""
        groups = {t: [self.variables[n] for n in names if CALL_TYPE[self.variables[n].type] == t]
                  for t in _TYPES}
        return {t: IOBinding(t, vs) for t, vs in groups.items() if vs}

    def get_strings(self, names: list[str]) -> list[str]:
        """``fmi2GetString`` of ``names`` (String variables), decoded as UTF-8."""
        if not names:
            return []
        values = self._call("getString", [self.variables[n].vr for n in names])
        return [(b or b"").decode("utf-8", "replace") for b in values]

    def set_strings(self, names: list[str], values: list[str]) -> None:
        if names:
            if self._me is not None:  # a String input is discrete: set in Event Mode
                self._me.before_inputs()
            self._call("setString", [self.variables[n].vr for n in names], list(values))

    # -- the per-step calls (no allocation) ----------------------------------------

    def check(self, function: str, status: int, time: float | None = None) -> None:
        """Raises :class:`FMUCallError` (``function`` at ``time``, default the last lifecycle call's,
        with the FMU's log) when ``status`` is worse than fmi2Warning; the instance is then
        :attr:`failed`."""
        if status > _WARNING:
            self.failed = True
            raise FMUCallError(self.instance, function, status, self._time if time is None else time,
                               list(self.messages))

    def calls(self, bindings: dict[str, IOBinding], direction: str) -> list[tuple]:
        """``(function, name, handle, vr, count, buffer)`` per binding: one
        ``fmi2Set<Type>`` (``direction`` "Set") or ``fmi2Get<Type>`` ("Get") each,
        ready to be called as ``function(handle, vr, count, buffer)``."""
        result = []
        for type_, b in bindings.items():
            name = f"fmi2{direction}{type_}"
            function = self.raw_calls.untyped[name]
            if self._me is not None and direction == "Set":
                function = self._me_setter(function)
            result.append((function, name, self.handle, b.vr, b.count, b.buffer))
        return result

    def _me_step(self, time: float, step: float) -> int:
        """A Model Exchange FMU's macro step; a failed FMI call or integration is its status."""
        try:
            return self._me.do_step(time, step)
        except FMICallException as error:
            self.messages.append(f"{error.function} returned status {error.status} during the "
                                 "integration of the macro step")
            return error.status
        except RuntimeError as error:  # CVODE's failure (fmpy.sundials raises RuntimeError)
            self.messages.append(f"the integration failed at t = {self._me.time:.16g}: {error}")
            return 3

    def _me_setter(self, function):
        """A Model Exchange FMU's discrete inputs are set in Event Mode (entered for them)."""
        def set_inputs(handle, vr, count, buffer):
            self._me.before_inputs()
            return function(handle, vr, count, buffer)

        return set_inputs

    def set_inputs(self, bindings: dict[str, IOBinding]) -> None:
        for function, name, handle, vr, count, buffer in self.calls(bindings, "Set"):
            status = function(handle, vr, count, buffer)
            if status > _WARNING:
                self.check(name, status)

    def get_outputs(self, bindings: dict[str, IOBinding]) -> None:
        for function, name, handle, vr, count, buffer in self.calls(bindings, "Get"):
            status = function(handle, vr, count, buffer)
            if status > _WARNING:
                self.check(name, status)

    def terminate_requested(self) -> bool:
        """After an ``fmi2Discard`` from ``fmi2DoStep``: whether the FMU asks to end the run
        (``fmi2GetBooleanStatus(fmi2Terminated)``); an FMU that cannot say does not ask."""
        if self._me is not None:
            return self._me.terminated
        value = ctypes.c_int(0)
        try:
            status = self.raw_calls.typed["fmi2GetBooleanStatus"](self.handle, _TERMINATED, ctypes.byref(value))
        except (KeyError, ctypes.ArgumentError):
            return False
        return status <= _WARNING and bool(value.value)

    def last_successful_time(self, default: float) -> float:
        """``fmi2GetRealStatus(fmi2LastSuccessfulTime)``, or ``default`` where the FMU cannot say."""
        if self._me is not None:
            return self._me.time
        value = ctypes.c_double(default)
        try:
            status = self.raw_calls.typed["fmi2GetRealStatus"](self.handle, _LAST_SUCCESSFUL_TIME, ctypes.byref(value))
        except (KeyError, ctypes.ArgumentError):
            return default
        return value.value if status <= _WARNING and math.isfinite(value.value) else default

    # -- FMU state, for rollback: one state object, reused every macro step ------------

    def save_state(self) -> None:
        """``fmi2GetFMUstate`` into the instance's one saved state (allocated on first use)."""
        status = self.raw_calls.typed["fmi2GetFMUstate"](self.handle, ctypes.byref(self._saved))
        self.check("fmi2GetFMUstate", status)

    def restore_state(self) -> None:
        status = self.raw_calls.typed["fmi2SetFMUstate"](self.handle, self._saved)
        self.check("fmi2SetFMUstate", status)
        # FMI 2.0 (2.1.3): after fmi2Error the FMU goes on only from a state set with
        # fmi2SetFMUstate, so a restored FMU is usable again (and terminated at the end)
        self.failed = False

    def free_saved_state(self) -> None:
        if self._saved:
            self.raw_calls.typed["fmi2FreeFMUstate"](self.handle, ctypes.byref(self._saved))
