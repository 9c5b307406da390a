"""Inputs from a file: a CSV table of input values over time, as the Reference FMUs and fmpy lay it out.

    time,Float64_continuous_input,Float64_discrete_input,Int32_input,String_input
    0,3,3,1,"foo"
    1,3,3,1,"foo"
    1,2,2,1,"foo"
    ...

The first column is ``time`` (non-decreasing; a time given twice is a discontinuity: the second
row is the value after it); every other column names an input variable of the system, as
``component.variable`` or, in a system of one component, as the variable's own name.  The
inputs are applied with their variability, as FMI and fmpy do: a *continuous* Real input is
interpolated linearly between rows, a *discrete* one (and every Integer, Boolean, Enumeration
and String) holds a row's value until the next row; before the first row the first value holds,
after the last the last.  At a time within ``math.isclose`` of a row's (fmpy's test) the value
after that row applies.  The master sets the value at each communication point t_n before the
step from t_n (Co-Simulation, as fmpy's loop); a Model Exchange FMU sees its continuous inputs
interpolated inside the step too (:meth:`InputTable.applier`), as in fmpy's CVode.

Everything is checked when the table is read, before the run (:class:`~pyharness.errors.InputError`
naming the file, the line and the column): a column that names no input, an input that a
connection feeds too, a value of the wrong type, times that go back.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from pyharness.errors import InputError

__all__ = ["InputColumn", "InputHook", "InputTable", "read_inputs"]

#: how close a time must be to a row's to count as that row's (math.isclose's default, fmpy's)
_REL = 1e-9
#: the types read as text (a Binary as hexadecimal, as the Reference FMUs write it)
_TEXT = ("String", "Binary")


@dataclass(frozen=True)
class InputColumn:
    """One input of the table: the signal it drives, its FMI type, whether it is interpolated, and
    its values at the table's rows (floats; Strings as text)."""

    signal: str
    type: str
    continuous: bool
    values: np.ndarray | list[str]


class InputTable:
    """The input file ``path``: its row times and one :class:`InputColumn` per driven input."""

    def __init__(self, path: Path, times: np.ndarray, columns: list[InputColumn]) -> None:
        self.path = path
        self.times = times
        self.columns = columns
        self.numeric = [c for c in columns if c.type not in _TEXT]
        self.strings = [c for c in columns if c.type in _TEXT]
        self._matrix = (np.vstack([np.asarray(c.values, dtype=np.float64) for c in self.numeric])
                        if self.numeric else np.zeros((0, len(times))))
        self._continuous = np.array([c.continuous for c in self.numeric], dtype=bool)

    @property
    def signals(self) -> list[str]:
        return [c.signal for c in self.columns]

    def _rows(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """For each time: the last row at or before it (a row within isclose counts, and of a time
        given twice the later row), and the next row after that (clipped to the table)."""
        times = self.times
        right = np.searchsorted(times, t, side="right")
        # a row just after t, within isclose, counts as at t (t_n = n * h rounds either way)
        ahead = np.minimum(right, len(times) - 1)
        close = (right < len(times)) & (np.abs(times[ahead] - t) <= _REL * np.maximum(np.abs(times[ahead]),
                                                                                           np.abs(t)))
        right = np.where(close, np.searchsorted(times, times[ahead], side="right"), right)
        last = right - 1
        return last, np.minimum(right, len(times) - 1)

    def numbers(self, t: np.ndarray | float) -> np.ndarray:
        """The numeric inputs at the times ``t``: shape (len(t), numeric columns) (or one row)."""
        scalar = np.ndim(t) == 0
        t = np.atleast_1d(np.asarray(t, dtype=np.float64))
        last, following = self._rows(t)
        before = last < 0
        last = np.maximum(last, 0)
        m = self._matrix
        held = m[:, last]
        t0, t1 = self.times[last], self.times[following]
        span = t1 - t0
        with np.errstate(invalid="ignore", divide="ignore"):
            # fmpy's weights: w0 * v0 + w1 * v1, w0 = (t1 - t) / (t1 - t0), w1 = 1 - w0
            w0 = np.where(span > 0, (t1 - t) / np.where(span > 0, span, 1.0), 1.0)
        inside = (span > 0) & ~before & (t > t0)
        with np.errstate(all="ignore"):  # an FMI 3.0 Int64 column holds bits: never interpolated
            interpolated = w0 * held + (1 - w0) * m[:, following]
        out = np.where(self._continuous[:, None] & inside[None, :], interpolated, held)
        out[:, before] = m[:, :1]
        return out[:, 0] if scalar else out.T

    def texts(self, t: float) -> list[str]:
        """The String inputs at time ``t`` (held)."""
        last, _ = self._rows(np.array([t], dtype=np.float64))
        k = max(int(last[0]), 0)
        return [c.values[k] for c in self.strings]

    def events_between_steps(self, start: float, step: float, stop: float) -> list[float]:
        """The times inside the span at which a held input changes (or a continuous one jumps) that
        are no communication point t_0 + n h: the master applies those at the next one."""
        times = self.times
        changes = set()
        for k in range(1, len(times)):
            # bits, not values: an FMI 3.0 Int64 column holds its integers' bits (a NaN as a double)
            if times[k] == times[k - 1] or any(_differ(c.values, k) for c in self.columns if not c.continuous):
                changes.add(float(times[k]))
        off = []
        for t in sorted(changes):
            if start < t < stop:
                n = round((t - start) / step)
                if not math.isclose(start + n * step, t, rel_tol=_REL):
                    off.append(t)
        return off

    def applier(self, instance: str, variables: dict, fmu):
        """For the Model Exchange FMU ``fmu`` (fmpy's ``FMU2Model``) of component ``instance``, with
        its ``variables``: the hook that sets its inputs from this table inside the macro step
        (:class:`InputHook`), or None when the table drives none of them."""
        mine = [(k, c) for k, c in enumerate(self.numeric) if c.signal.partition(".")[0] == instance]
        if not mine:
            return None
        return InputHook(self, fmu, [(k, variables[c.signal.partition(".")[2]]) for k, c in mine])


def _differ(values, k: int) -> bool:
    """Whether row ``k`` of a column differs from row ``k - 1`` (numbers compared by their bits)."""
    if isinstance(values, np.ndarray):
        return values[k:k + 1].view(np.int64)[0] != values[k - 1:k].view(np.int64)[0]
    return values[k] != values[k - 1]


class InputHook:
    """The input file's values for a Model Exchange FMU inside the macro step, as fmpy's Model
    Exchange loop applies them: :meth:`apply` (CVODE's root function, and each step's end) sets
    the continuous inputs at a time; :meth:`event` tells whether a held input changes at a time
    (an input event), and :meth:`apply_held` sets those, in Event Mode."""

    _SETTERS = {"Real": "setReal", "Integer": "setInteger", "Enumeration": "setInteger", "Boolean": "setBoolean"}

    def __init__(self, table: InputTable, fmu, columns: list[tuple[int, object]]) -> None:
        self.table, self.fmu = table, fmu
        self.continuous = [(k, v.vr) for k, v in columns if table.numeric[k].continuous]
        self.held = [(k, v.vr, v.type) for k, v in columns if not table.numeric[k].continuous]
        self._index = np.array([k for k, _ in self.continuous], dtype=np.intp)
        self._vrs = [vr for _, vr in self.continuous]

    def apply(self, time: float) -> None:
        if self.continuous:
            self.fmu.setReal(self._vrs, self.table.numbers(time)[self._index].tolist())

    def _held_values(self, time: float) -> list[float]:
        row = self.table.numbers(time)
        return [float(row[k]) for k, _, _ in self.held]

    def event(self, start: float, end: float) -> bool:
        """Whether a held input's value at ``end`` differs from its value at ``start`` (the one the
        master set at the step's start)."""
        return bool(self.held) and self._held_values(end) != self._held_values(start)

    def apply_held(self, time: float) -> None:
        for (_, vr, kind), value in zip(self.held, self._held_values(time)):
            if kind == "Boolean":
                self.fmu.setBoolean([vr], [value != 0.0])
            elif kind == "Real":
                self.fmu.setReal([vr], [value])
            else:
                self.fmu.setInteger([vr], [int(value)])


def _boolean(text: str) -> float:
    lowered = text.strip().lower()
    if lowered in ("1", "true", "1.0"):
        return 1.0
    if lowered in ("0", "false", "0.0"):
        return 0.0
    raise ValueError(text)


def _convert(text: str, info, where: str) -> float | str:
    """A cell as the input's type takes it (Strings as text, the others as a float)."""
    kind = info.type
    if kind == "Integer" and getattr(info, "fmi_type", None) not in (None, "Integer"):
        return _fmi3_integer(text, info, where)
    try:
        if kind == "String":
            return text
        if kind == "Binary":
            bytes.fromhex(text)
            return text
        if kind == "Boolean":
            return _boolean(text)
        value = float(text)
    except ValueError:
        raise InputError(f"{where}: {text!r} is not a{'n' if kind[0] in 'AEIOU' else ''} {kind}") from None
    if not math.isfinite(value):
        raise InputError(f"{where}: {text!r} is not a finite number")
    if kind in ("Integer", "Enumeration"):
        if not value.is_integer():
            raise InputError(f"{where}: {text!r} is not an {kind} (a whole number)")
        if kind == "Enumeration" and info.items and int(value) not in info.items:
            raise InputError(f"{where}: {int(value)} is none of the values of {info.declared_type or 'its type'} "
                             f"({', '.join(f'{k} {n!r}' for k, n in info.items.items())})")
    return value


def _fmi3_integer(text: str, info, where: str) -> float:
    """An FMI 3.0 integer cell, exactly, within its type's range: an Int64/UInt64 as its 64 bits (the
    bus's representation of them, :data:`pyharness.bus.Bus.kinds`), the others as a float."""
    from pyharness.fmi3 import FMI3_TYPES

    try:
        value = int(text)
    except ValueError:
        try:
            number = float(text)
        except ValueError:
            number = math.nan
        if not (math.isfinite(number) and number.is_integer()):
            raise InputError(f"{where}: {text!r} is not an {info.fmi_type} (a whole number)") from None
        value = int(number)
    low, high = FMI3_TYPES[info.fmi_type][4]
    if not low <= value <= high:
        raise InputError(f"{where}: {value} is outside the range of {info.fmi_type} [{low}, {high}]")
    if info.wide:
        return float(np.array([value], dtype=FMI3_TYPES[info.fmi_type][3]).view(np.float64)[0])
    return float(value)


def _variable(column: str, fmus: dict, where: str) -> tuple[str, object]:
    """The signal ``instance.variable`` a column names, and its variable."""
    instance, _, variable = column.partition(".")
    if instance in fmus and variable in fmus[instance].variables:
        return column, fmus[instance].variables[variable]
    if len(fmus) == 1:
        (only, fmu), = fmus.items()
        if column in fmu.variables:
            return f"{only}.{column}", fmu.variables[column]
    names = ", ".join(sorted(f"{n}.{v}" for n, f in fmus.items() for v, i in f.variables.items()
                             if i.causality == "input")) or "none"
    raise InputError(f"{where}: column {column!r} names no variable of the system (its inputs: {names})")


def read_inputs(path: Path | str, fmus: dict, connected: set[str]) -> InputTable:
    """The input file ``path`` for a system of ``fmus`` (name -> :class:`~pyharness.fmu.FMUInstance`)
    whose connections feed the inputs ``connected`` (``instance.variable``); raises
    :class:`InputError` naming the file, the line and the column of the first problem."""
    path = Path(path)
    try:
        with open(path, newline="", encoding="utf-8") as f:
            rows = list(csv.reader(f))
    except OSError as error:
        raise InputError(f"{path}: cannot read the input file: {error.strerror or error}") from None
    except (UnicodeDecodeError, csv.Error) as error:
        raise InputError(f"{path}: not a CSV text file: {error}") from None
    rows = [r for r in rows if r]  # blank lines
    if not rows:
        raise InputError(f"{path}: empty; an input file has a header 'time,<input>,...' and rows")
    header = [h.strip() for h in rows[0]]
    if header[0] != "time":
        raise InputError(f"{path}: the first column is {header[0]!r}; it must be 'time' (the layout of "
                         "the Reference FMUs' and fmpy's input files)")
    if len(rows) < 2:
        raise InputError(f"{path}: no rows after the header")
    seen: dict[str, str] = {}
    infos = []
    for column in header[1:]:
        where = f"{path}: column {column!r}"
        signal, info = _variable(column, fmus, f"{path}")
        if info.causality != "input":
            raise InputError(f"{where}: {signal} is a{'n' if info.causality[0] in 'aeiou' else ''} "
                             f"{info.causality}, not an input (set parameters with [parameters] or --set)")
        if signal in seen:
            raise InputError(f"{where}: {signal} is also column {seen[signal]!r}")
        if signal in connected:
            raise InputError(f"{where}: {signal} is fed by a connection of the system too; an input is fed once")
        seen[signal] = column
        infos.append((signal, info))
    times = []
    cells: list[list] = [[] for _ in infos]
    for line, row in enumerate(rows[1:], start=2):
        if len(row) != len(header):
            raise InputError(f"{path}: line {line}: {len(row)} fields, the header has {len(header)}")
        try:
            t = float(row[0])
        except ValueError:
            raise InputError(f"{path}: line {line}, column 'time': {row[0]!r} is not a number") from None
        if not math.isfinite(t):
            raise InputError(f"{path}: line {line}, column 'time': {row[0]!r} is not a finite number")
        if times and t < times[-1]:
            raise InputError(f"{path}: line {line}: time {t!r} is before the line above's {times[-1]!r}; "
                             "times must not decrease (a time twice is a discontinuity)")
        times.append(t)
        for k, ((signal, info), text) in enumerate(zip(infos, row[1:])):
            cells[k].append(_convert(text.strip() if info.type not in _TEXT else text, info,
                                     f"{path}: line {line}, column {header[k + 1]!r} ({signal})"))
    columns = [InputColumn(signal, info.type, info.type == "Real" and info.variability == "continuous",
                           cells[k] if info.type in _TEXT else np.array(cells[k], dtype=np.float64))
               for k, (signal, info) in enumerate(infos)]
    return InputTable(path, np.array(times, dtype=np.float64), columns)
