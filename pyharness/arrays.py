"""FMI 3.0 array variables in a system: connections that name a whole array, made element-wise.

An array variable ``y`` of shape (3,) is, on the bus and in ``results.csv``, its elements
``y[1]``, ``y[2]``, ``y[3]`` (``A[1,1]``, ``A[1,2]``, ... for a matrix: row-major, FMI 3.0's order,
1-based as Modelica and FMI 2.0's scalarised arrays name them).  A connection may name:

- a whole array at both ends, of the same number of elements: element k feeds element k;
- an element, or a scalar, at either end: one element joins one scalar or element (so an FMI 2.0
  controller's ``u[1]`` .. ``u[6]`` feed an FMI 3.0 plant's array input ``u`` element by element).

A whole array joined to a scalar, or two arrays of different sizes, is bad input naming the
connection.  An FMI 3.0 Int64 or UInt64 output travels exactly (its 64 bits), so it may feed only
an Int64 or UInt64 input (a value beyond the input's range then fails the run); a narrower integer
input would need a conversion the connection does not state.
"""

from __future__ import annotations

from dataclasses import replace

from pyharness.errors import InputError
from sspsystem.system import System

__all__ = ["check_wide_connections", "expand_array_connections", "expand_array_pattern"]


def _elements(fmu, name: str) -> list[str] | None:
    """The elements of ``name`` when it is a whole array of ``fmu``, else None."""
    array = getattr(fmu, "arrays", {}).get(name)
    return None if array is None else list(array["elements"])


def expand_array_connections(system: System, fmus: dict) -> System:
    """``system`` with each connection between whole arrays made one per element."""
    where = str(system.origin or system.name)
    connections = []
    for c in system.connections:
        if c.start_element not in fmus or c.end_element not in fmus:
            connections.append(c)  # sspsystem.system.check_against_fmus names the missing component
            continue
        starts = _elements(fmus[c.start_element], c.start_connector)
        ends = _elements(fmus[c.end_element], c.end_connector)
        if starts is None and ends is None:
            connections.append(c)
            continue
        if starts is None or ends is None:
            array, scalar = (c.start, c.end) if ends is None else (c.end, c.start)
            raise InputError(f"{where}: connection {c.start} -> {c.end} joins the array {array} "
                             f"({len(starts or ends)} elements) to {scalar}, which is not one; name an "
                             f"element, {array}[1] ...")
        if len(starts) != len(ends):
            raise InputError(f"{where}: connection {c.start} -> {c.end} joins arrays of {len(starts)} and "
                             f"{len(ends)} elements")
        connections += [replace(c, start_connector=a, end_connector=b) for a, b in zip(starts, ends)]
    return replace(system, connections=connections)


def check_wide_connections(system: System, fmus: dict) -> None:
    """A connection from an FMI 3.0 Int64/UInt64 goes to an Int64/UInt64 input only."""
    where = str(system.origin or system.name)
    for c in system.connections:
        start = fmus[c.start_element].variables.get(c.start_connector)
        end = fmus[c.end_element].variables.get(c.end_connector)
        if start is not None and end is not None and start.wide and not end.wide:
            raise InputError(f"{where}: connection {c.start} -> {c.end} joins an {start.fmi_type} to "
                             f"a{'n' if (end.fmi_type or 'I')[0] in 'AEIOU' else ''} {end.fmi_type or end.type}: "
                             "a 64-bit integer travels exactly and feeds only an Int64 or UInt64 input")


def expand_array_pattern(pattern: str, fmus: dict) -> list[str]:
    """``instance.array`` (a whole array named as a recorded signal) as its elements' signals;
    [] when ``pattern`` names no array."""
    instance, _, name = pattern.partition(".")
    fmu = fmus.get(instance)
    elements = None if fmu is None else _elements(fmu, name)
    return [f"{instance}.{e}" for e in elements] if elements else []
