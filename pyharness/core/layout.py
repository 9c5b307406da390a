"""The compiled core's plan as ctypes structures: the one description of ``Component`` and ``Plan``
that Python writes and ``stepper.c`` reads.

``stepper.c`` declares the same structures in C and exports their layout (every field's name,
offset and size, and each structure's size, from ``offsetof``/``sizeof``) through
``hexlow_layout``; :func:`check_layout` compares it with these on every load, so a field added,
moved or retyped on one side only is refused (:class:`~pyharness.core.build.CoreUnavailable`)
before any plan is handed over, never read as another field.
"""

from __future__ import annotations

import ctypes

from pyharness.core.build import CoreUnavailable

__all__ = ["N_TYPES", "STRUCTURES", "Component", "Plan", "c_layout", "check_layout", "python_layout"]

#: Real, Integer, Boolean: the per-type arrays' length
N_TYPES = 3


class Component(ctypes.Structure):
    """One component's part of a macro step (per type arrays: [Real], [Integer], [Boolean])."""

    _fields_ = [
        ("instance", ctypes.c_void_p),
        ("setReal", ctypes.c_void_p),
        ("getReal", ctypes.c_void_p),
        ("setInt", ctypes.c_void_p * N_TYPES),
        ("getInt", ctypes.c_void_p * N_TYPES),
        ("doStep", ctypes.c_void_p),
        ("nIn", ctypes.c_long * N_TYPES),
        ("inVR", ctypes.c_void_p * N_TYPES),
        ("inSource", ctypes.c_void_p * N_TYPES),
        ("inFactor", ctypes.c_void_p),
        ("inOffset", ctypes.c_void_p),
        ("nOut", ctypes.c_long * N_TYPES),
        ("outVR", ctypes.c_void_p * N_TYPES),
        ("outSlot", ctypes.c_void_p * N_TYPES),
        ("realIn", ctypes.c_void_p),
        ("intIn", ctypes.c_void_p * N_TYPES),
        ("realOut", ctypes.c_void_p),
        ("intOut", ctypes.c_void_p * N_TYPES),
        ("outStop", ctypes.c_void_p),
        ("seconds", ctypes.c_double),
    ]


class Plan(ctypes.Structure):
    """A run's macro steps: the components, the bus, the recording, and where a failure happened."""

    _fields_ = [
        ("nComponents", ctypes.c_long),
        ("components", ctypes.POINTER(Component)),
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
        ("firstNonfinite", ctypes.c_void_p),
        ("nInputs", ctypes.c_long),
        ("inputSlots", ctypes.c_void_p),
        ("inputTable", ctypes.c_void_p),
        ("where", ctypes.c_void_p),
    ]


#: the structures, in the order of ``hexlow_layout``'s first argument
STRUCTURES = (Component, Plan)


class _Field(ctypes.Structure):
    _fields_ = [("name", ctypes.c_char_p), ("offset", ctypes.c_long), ("size", ctypes.c_long)]


def python_layout(structure: type[ctypes.Structure]) -> tuple[int, list[tuple[str, int, int]]]:
    """``(size, [(field, offset, size), ...])`` of a ctypes structure."""
    return ctypes.sizeof(structure), [(name, getattr(structure, name).offset, getattr(structure, name).size)
                                      for name, _ in structure._fields_]


def c_layout(library: ctypes.CDLL, which: int) -> tuple[int, list[tuple[str, int, int]]]:
    """The same, of structure ``which`` as the compiled ``stepper.c`` lays it out."""
    fields = ctypes.POINTER(_Field)()
    size = ctypes.c_long()
    count = library.hexlow_layout(which, ctypes.byref(fields), ctypes.byref(size))
    return size.value, [(fields[k].name.decode(), fields[k].offset, fields[k].size) for k in range(count)]


def check_layout(library: ctypes.CDLL, structures: tuple[type[ctypes.Structure], ...] = STRUCTURES) -> None:
    """Raises :class:`CoreUnavailable` naming the first field where the C and ctypes layouts differ."""
    library.hexlow_layout.argtypes = [ctypes.c_int, ctypes.POINTER(ctypes.POINTER(_Field)),
                                      ctypes.POINTER(ctypes.c_long)]
    library.hexlow_layout.restype = ctypes.c_long
    for which, structure in enumerate(structures):
        size, fields = python_layout(structure)
        c_size, c_fields = c_layout(library, which)
        for ours, theirs in zip(fields + [None] * len(c_fields), c_fields + [None] * len(fields)):
            if ours != theirs:
                raise CoreUnavailable(f"stepper.c's {structure.__name__} differs from pyharness/core/layout.py's: "
                                      f"field (name, offset, size) {theirs} in C, {ours} in Python")
            if ours is None:
                break
        if size != c_size:
            raise CoreUnavailable(f"stepper.c's {structure.__name__} is {c_size} bytes, "
                                  f"pyharness/core/layout.py's {size}")
