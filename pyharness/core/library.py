"""The stepping core's library: ``stepper.c`` (macro steps in C) and ``logproxy.c`` (the FMI logger
of every instance), compiled on first use and checked against :mod:`pyharness.core.layout`."""

from __future__ import annotations

import ctypes
from pathlib import Path

from pyharness.core.build import compile_library
from pyharness.core.layout import Plan, check_layout

__all__ = ["load_core", "log_target"]

_SOURCES = tuple(Path(__file__).with_name(n) for n in ("stepper.c", "logproxy.c"))
_loaded: ctypes.CDLL | None = None


def load_core() -> ctypes.CDLL:
    """The compiled core, built on first use (and again when its sources change); raises
    :class:`~pyharness.core.build.CoreUnavailable` without a compiler, or when its structures'
    layout is not :mod:`pyharness.core.layout`'s."""
    global _loaded
    if _loaded is None:
        library = compile_library("stepper", _SOURCES)
        check_layout(library)
        library.hexlow_run.argtypes = [ctypes.POINTER(Plan)]
        library.hexlow_run.restype = ctypes.c_int
        _loaded = library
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
