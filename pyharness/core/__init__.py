"""The compiled stepping core: n macro steps per call, behind the Python master's API.

``stepper.c`` is compiled once per machine with the system C compiler (the same
one the exporter uses) into a cache directory, and loaded with ctypes.  The
master hands it a plan: per component the FMI function pointers and instance,
value-reference arrays, bus indices and work buffers, all preallocated NumPy
arrays it keeps alive.  It is bit-for-bit the Python path (a test compares them).
"""

from __future__ import annotations

import ctypes
import hashlib
import os
import subprocess
import tempfile
from pathlib import Path

import numpy as np

from pyharness.errors import HarnessError

__all__ = ["CoreUnavailable", "Stepper", "csv_rows", "load_core", "log_target"]

_SOURCES = tuple(Path(__file__).with_name(n) for n in ("stepper.c", "csvrows.c", "logproxy.c"))
_FLAGS = ("-std=c99", "-O2", "-fPIC", "-shared", "-ffp-contract=off", "-D_POSIX_C_SOURCE=199309L",
          "-Wall", "-Wextra", "-Werror")
_TYPES = ("Real", "Integer", "Boolean")


class CoreUnavailable(HarnessError):
    """No C compiler, or the core failed to build; the Python path is used instead."""


class _Component(ctypes.Structure):
    _fields_ = [
        ("instance", ctypes.c_void_p),
        ("setReal", ctypes.c_void_p),
        ("getReal", ctypes.c_void_p),
        ("setInt", ctypes.c_void_p * 3),
        ("getInt", ctypes.c_void_p * 3),
        ("doStep", ctypes.c_void_p),
        ("nIn", ctypes.c_long * 3),
        ("inVR", ctypes.c_void_p * 3),
        ("inSource", ctypes.c_void_p * 3),
        ("inFactor", ctypes.c_void_p),
        ("inOffset", ctypes.c_void_p),
        ("nOut", ctypes.c_long * 3),
        ("outVR", ctypes.c_void_p * 3),
        ("outSlot", ctypes.c_void_p * 3),
        ("realIn", ctypes.c_void_p),
        ("intIn", ctypes.c_void_p * 3),
        ("realOut", ctypes.c_void_p),
        ("intOut", ctypes.c_void_p * 3),
        ("seconds", ctypes.c_double),
    ]


class _Plan(ctypes.Structure):
    _fields_ = [
        ("nComponents", ctypes.c_long),
        ("components", ctypes.POINTER(_Component)),
        ("bus", ctypes.c_void_p),
        ("previous", ctypes.c_void_p),
        ("nBus", ctypes.c_long),
        ("jacobi", ctypes.c_int),
        ("startTime", ctypes.c_double),
        ("step", ctypes.c_double),
        ("firstStep", ctypes.c_long),
        ("lastStep", ctypes.c_long),
        ("recordEvery", ctypes.c_long),
        ("nRecord", ctypes.c_long),
        ("recordSlots", ctypes.c_void_p),
        ("recordTime", ctypes.c_void_p),
        ("recordValues", ctypes.c_void_p),
        ("recordRows", ctypes.c_long),
        ("failedStep", ctypes.c_long),
        ("failedComponent", ctypes.c_long),
        ("failedStatus", ctypes.c_int),
        ("failedCall", ctypes.c_int),
        ("failedSlot", ctypes.c_long),
        ("fmuSeconds", ctypes.c_double),
        ("where", ctypes.c_void_p),
    ]


_loaded: ctypes.CDLL | None = None


def _cache_dir() -> Path:
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "hexlow"


def load_core() -> ctypes.CDLL:
    """The compiled core, built on first use (and again when stepper.c changes)."""
    global _loaded
    if _loaded is not None:
        return _loaded
    source = b"".join(s.read_bytes() for s in _SOURCES)
    digest = hashlib.sha256(source + " ".join(_FLAGS).encode()).hexdigest()[:16]
    library = _cache_dir() / f"stepper-{digest}.so"
    if not library.exists():
        library.parent.mkdir(parents=True, exist_ok=True)
        fd, temporary = tempfile.mkstemp(dir=library.parent, suffix=".so.part")
        os.close(fd)
        cc = os.environ.get("CC", "cc")
        try:
            run = subprocess.run([cc, *_FLAGS, *map(str, _SOURCES), "-o", temporary, "-lm"],
                                 capture_output=True, text=True)
            if run.returncode != 0:
                raise CoreUnavailable(f"{cc} failed on {', '.join(map(str, _SOURCES))}:\n{run.stderr}")
            os.replace(temporary, library)
        except FileNotFoundError:
            raise CoreUnavailable(f"no C compiler {cc!r}") from None
        finally:
            if os.path.exists(temporary):
                os.unlink(temporary)
    _loaded = ctypes.CDLL(str(library))
    _loaded.hexlow_run.argtypes = [ctypes.POINTER(_Plan)]
    _loaded.hexlow_run.restype = ctypes.c_int
    _loaded.hexlow_csv_value_chars.restype = ctypes.c_long
    _loaded.hexlow_csv_rows.argtypes = [ctypes.c_void_p, ctypes.c_long, ctypes.c_long, ctypes.c_char_p,
                                        ctypes.c_char_p]
    _loaded.hexlow_csv_rows.restype = ctypes.c_long
    return _loaded


_LogSink = ctypes.CFUNCTYPE(None, ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p, ctypes.c_char_p)


class _LogTarget(ctypes.Structure):
    _fields_ = [("sink", _LogSink)]


def log_target(receive) -> tuple[int, ctypes.Structure]:
    """The address of the core's FMI logger (logproxy.c), and the ``componentEnvironment`` that
    makes it call ``receive(status, category, text)``: keep the structure alive while the FMU lives."""
    core = load_core()

    def sink(instance, status, category, message):
        try:
            receive(status, (category or b"").decode("utf-8", "replace"),
                    (message or b"").decode("utf-8", "replace"))
        except Exception:  # noqa: BLE001 - never raise through the FMU's C stack
            pass

    target = _LogTarget(_LogSink(sink))
    return ctypes.cast(core.hexlow_log_proxy, ctypes.c_void_p).value, target


def csv_rows(block: np.ndarray, eol: str) -> bytes:
    """The rows of a 2-D float64 array as CSV lines, each value as ``"%.17g" % value`` writes it
    (csvrows.c), each line ending in ``eol``; raises :class:`CoreUnavailable` without a compiler."""
    core = load_core()
    block = np.ascontiguousarray(block, dtype=np.float64)
    rows, columns = block.shape
    end = eol.encode()
    out = ctypes.create_string_buffer(rows * (columns * core.hexlow_csv_value_chars() + len(end)) + 1)
    n = core.hexlow_csv_rows(block.ctypes.data, rows, columns, end, out)
    return out.raw[:n]


def _pointer(array: np.ndarray | None) -> int | None:
    return None if array is None else array.ctypes.data


def _function(fmu, name: str) -> int:
    return ctypes.cast(fmu._raw[name], ctypes.c_void_p).value


class Stepper:
    """The plan of one master, and ``run(first, last)`` to step it in C."""

    def __init__(self, master, recorder, every: int) -> None:
        self.core = load_core()
        self.master = master
        self._keep: list[object] = []
        order = master.ordering.order
        components = (_Component * len(order))()
        for k, name in enumerate(order):
            port = master.ports[name]
            fmu = port.fmu
            c = components[k]
            c.instance = fmu._component
            c.setReal = _function(fmu, "fmi2SetReal")
            c.getReal = _function(fmu, "fmi2GetReal")
            c.doStep = _function(fmu, "fmi2DoStep")
            for t, type_ in enumerate(_TYPES):
                if t:
                    c.setInt[t] = _function(fmu, f"fmi2Set{type_}")
                    c.getInt[t] = _function(fmu, f"fmi2Get{type_}")
                binding = port.inputs.get(type_)
                if binding is not None:
                    c.nIn[t], c.inVR[t], c.inSource[t], work = self._plan(binding, port.input_sources[type_], t)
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
                    c.nOut[t], c.outVR[t], c.outSlot[t], work = self._plan(binding, port.output_slots[type_], t)
                    if t == 0:
                        c.realOut = _pointer(work)
                    else:
                        c.intOut[t] = _pointer(work)
        self._components = components
        self._record_slots = np.asarray(master.recorded_slots, dtype=np.int64)
        run = master.run
        plan = _Plan()
        plan.nComponents = len(order)
        plan.components = components
        plan.bus = _pointer(master.bus)
        plan.previous = _pointer(master.previous)
        plan.nBus = len(master.bus)
        plan.jacobi = 1 if master.jacobi else 0
        plan.startTime = run.start_time
        plan.step = run.step
        plan.recordEvery = every
        plan.nRecord = len(self._record_slots)
        plan.recordSlots = _pointer(self._record_slots)
        plan.recordTime = _pointer(recorder.time)
        plan.recordValues = _pointer(recorder.values)
        # {step, component, rows}: in the recorder's shared memory when it has some (isolate.py)
        self.live = recorder.live if getattr(recorder, "live", None) is not None else np.zeros(3, np.int64)
        self.live[:] = (-1, -1, recorder.rows)
        plan.where = _pointer(self.live)
        self.plan = plan
        self.recorder = recorder
        self.order = order

    def _plan(self, binding, slots, t: int):
        """A binding's value references, the master's slots it reads or writes, and a work
        buffer of its type, as C pointers (the arrays are kept alive with the stepper)."""
        vr = np.array(binding.vr[: binding.n], dtype=np.uint32)
        slots = np.asarray(slots, dtype=np.int64)
        work = np.zeros(binding.n, dtype=np.float64 if t == 0 else np.int32)
        self._keep += [vr, slots, work]
        return binding.n, _pointer(vr), _pointer(slots), work

    def seconds(self) -> dict[str, float]:
        """Time inside each component's ``fmi2DoStep`` so far, by instance name."""
        return {name: self._components[k].seconds for k, name in enumerate(self.order)}

    def where(self) -> tuple[str, int] | None:
        """``(instance, step)`` being stepped now (or last), read while ``run`` is under way."""
        step, component, _ = (int(v) for v in self.live)
        return None if component < 0 else (self.order[component], step)

    def run(self, first: int, last: int) -> int:
        """Steps ``first`` .. ``last - 1``; 0 on success (see stepper.c for the codes)."""
        self.plan.firstStep, self.plan.lastStep = first, last
        self.plan.recordRows = self.recorder.rows
        status = self.core.hexlow_run(ctypes.byref(self.plan))
        self.live[1] = -1  # between calls, no component is being stepped
        self.recorder.rows = self.plan.recordRows
        return status
