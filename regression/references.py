"""The Modelica Association's reference results: which examples, their settings, their curves.

A reference directory holds, per example, ``Modelica/<Package>/Examples/<Model>/`` (the class
``Modelica.<Package>.Examples.<Model>``, nested packages such as ``Blocks/Examples/Noise/``
included) with

* ``creation.txt``: how the reference was made; its ``StartTime``, ``StopTime``, ``Interval`` and
  ``Tolerance`` lines (``Key=value // comment`` or ``Key = value    // comment``) are the run's
  settings (:func:`read_creation`);
* ``comparisonSignals.txt``: ``time`` and the compared signals, one a line;
* ``<Model>.csv``: ``time`` (or ``Time``) and the compared signals on an equidistant grid, with
  two rows at an event (absent for a few examples: those are found but not compared).

:func:`find_examples` reads the small files of every example (a malformed one is a
:class:`~regression.errors.RegressionError` naming it); :func:`read_reference` reads a CSV.
"""

from __future__ import annotations

import difflib
import fnmatch
import math
import re
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from regression.errors import RegressionError

__all__ = ["Example", "Experiment", "find_examples", "read_creation", "read_reference", "read_signals",
           "select"]

_KEYS = ("StartTime", "StopTime", "Interval", "Tolerance")
_SETTING = re.compile(r"^\s*(StartTime|StopTime|Interval|Tolerance)\s*=\s*(?P<value>[^/\s]*)\s*(//.*)?$")
_MODEL_NAME = re.compile(r'^\s*modelName\s*=\s*"?(?P<name>[^"\s]+)"?\s*$')


@dataclass(frozen=True)
class Experiment:
    """The settings of a reference run: start and stop time [s], output interval [s], relative
    tolerance."""

    start_time: float
    stop_time: float
    interval: float
    tolerance: float

    @property
    def points(self) -> int:
        """The number of points of the equidistant output grid, both ends included."""
        return int(round((self.stop_time - self.start_time) / self.interval)) + 1


@dataclass(frozen=True)
class Example:
    """One example with a reference: its class, package, directory, settings and compared signals;
    ``csv`` is None where the reference has no result file (the example is then not compared)."""

    name: str  # Modelica.Blocks.Examples.PID_Controller
    package: str  # Blocks, Mechanics.Rotational, ...
    directory: Path
    experiment: Experiment
    signals: tuple[str, ...]
    csv: Path | None

    @property
    def short_name(self) -> str:
        """The name below the package's ``Examples``: ``PID_Controller``, ``Noise.ActuatorWithNoise``."""
        head = f"Modelica.{self.package}.Examples."
        return self.name[len(head):] if self.name.startswith(head) else self.name


def read_creation(path: Path) -> Experiment:
    """The run's settings from a ``creation.txt``: each of StartTime, StopTime, Interval and
    Tolerance once, a finite number (a ``// comment`` after it allowed), StopTime after StartTime,
    Interval and Tolerance positive.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> p = pathlib.Path(tempfile.mkdtemp()) / "creation.txt"
    >>> _ = p.write_text("StartTime=0\\nStopTime=4 // from model\\nInterval = 0.0008\\nTolerance=1e-06 // default\\n")
    >>> read_creation(p)
    Experiment(start_time=0.0, stop_time=4.0, interval=0.0008, tolerance=1e-06)
    """
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except FileNotFoundError:
        raise RegressionError(f"{path}: no such file") from None
    except OSError as error:
        raise RegressionError(f"{path}: cannot be read ({error.strerror})") from None
    values: dict[str, float] = {}
    for number, line in enumerate(text.splitlines(), 1):
        match = _SETTING.match(line)
        if not match:
            continue
        key, literal = match.group(1), match.group("value")
        try:
            value = float(literal)
        except ValueError:
            raise RegressionError(f"{path}:{number}: {key}: {literal!r} is not a number") from None
        if not math.isfinite(value):
            raise RegressionError(f"{path}:{number}: {key}: {literal!r} is not a finite number")
        if key in values:
            raise RegressionError(f"{path}:{number}: {key} is given twice")
        values[key] = value
    missing = [k for k in _KEYS if k not in values]
    if missing:
        raise RegressionError(f"{path}: no {', '.join(missing)} line (expected 'Key=value', "
                              "an optional '// comment' after it)")
    experiment = Experiment(values["StartTime"], values["StopTime"], values["Interval"], values["Tolerance"])
    if experiment.stop_time <= experiment.start_time:
        raise RegressionError(f"{path}: StopTime {experiment.stop_time:g} is not after StartTime "
                              f"{experiment.start_time:g}")
    if experiment.interval <= 0 or experiment.tolerance <= 0:
        raise RegressionError(f"{path}: Interval and Tolerance must be > 0, got {experiment.interval:g} "
                              f"and {experiment.tolerance:g}")
    return experiment


def _model_name(path: Path) -> str | None:
    for line in path.read_text(encoding="utf-8", errors="replace").splitlines():
        match = _MODEL_NAME.match(line)
        if match:
            return match.group("name")
    return None


def read_signals(path: Path) -> tuple[str, ...]:
    """The compared signals of a ``comparisonSignals.txt``, ``time`` left out."""
    try:
        lines = path.read_text(encoding="utf-8", errors="replace").splitlines()
    except FileNotFoundError:
        raise RegressionError(f"{path}: no such file") from None
    signals = tuple(s for s in (line.strip() for line in lines) if s and s.lower() != "time")
    if not signals:
        raise RegressionError(f"{path}: no signal besides time")
    if len(set(signals)) != len(signals):
        twice = sorted({s for s in signals if signals.count(s) > 1})
        raise RegressionError(f"{path}: {', '.join(twice)} listed twice")
    return signals


def _example(references: Path, directory: Path) -> Example:
    parts = directory.relative_to(references).parts
    if references.name == "Modelica" and (not parts or parts[0] != "Modelica"):
        parts = ("Modelica", *parts)
    name = ".".join(parts)
    package = ".".join(parts[1:parts.index("Examples")]) if "Examples" in parts[1:] else ".".join(parts[1:-1])
    creation = directory / "creation.txt"
    experiment = read_creation(creation)
    declared = _model_name(creation)
    if declared is not None and declared != name:
        raise RegressionError(f"{creation}: modelName is {declared!r}, but the directory is that of {name}")
    signals = read_signals(directory / "comparisonSignals.txt")
    csv = directory / f"{parts[-1]}.csv"
    return Example(name, package or parts[0], directory, experiment, signals, csv if csv.is_file() else None)


def find_examples(references: Path) -> list[Example]:
    """Every example under ``references`` (a directory holding ``Modelica/...``, or ``Modelica/``
    itself): each directory with a ``creation.txt``, sorted by name."""
    references = Path(references)
    if not references.is_dir():
        raise RegressionError(f"{references}: no such directory (the reference results: "
                              "give --references DIR, the directory that holds Modelica/<Package>/Examples/)")
    examples = [_example(references, p.parent) for p in sorted(references.rglob("creation.txt"))]
    if not examples:
        raise RegressionError(f"{references}: no example (no */creation.txt below it)")
    return sorted(examples, key=lambda e: e.name)


def _matches(example: Example, pattern: str) -> bool:
    if fnmatch.fnmatchcase(example.name, pattern):
        return True
    if not pattern.startswith("Modelica.") and fnmatch.fnmatchcase(example.name, f"Modelica.{pattern}"):
        return True
    return "." not in pattern and fnmatch.fnmatchcase(example.name.rsplit(".", 1)[-1], pattern)


def select(examples: list[Example], patterns: list[str] | None) -> list[Example]:
    """The examples that match any of ``patterns`` (globs on the class name, with or without the
    leading ``Modelica.``; without a dot, on its last name); all of them for no pattern.  A pattern
    that matches none is an error that names it and the nearest names."""
    if not patterns:
        return list(examples)
    chosen: dict[str, Example] = {}
    for pattern in patterns:
        matched = [e for e in examples if _matches(e, pattern)]
        if not matched:
            names = [e.name for e in examples]
            near = difflib.get_close_matches(pattern, names, n=3, cutoff=0.5) or difflib.get_close_matches(
                pattern, [n.rsplit(".", 1)[-1] for n in names], n=3, cutoff=0.5)
            hint = f" (did you mean {', '.join(near)}?)" if near else ""
            raise RegressionError(f"--only {pattern}: no such example among the {len(examples)} "
                                  f"with a reference{hint}")
        chosen.update((e.name, e) for e in matched)
    return [e for e in examples if e.name in chosen]


def read_reference(example: Example) -> pd.DataFrame:
    """The reference curves of ``example``: a ``time`` column (the CSV's first, headed ``time``,
    ``Time`` or ``t``) and each compared signal as floats."""
    path = example.csv
    if path is None:
        raise RegressionError(f"{example.directory}: no {example.directory.name}.csv (nothing to compare with)")
    try:
        frame = pd.read_csv(path, dtype=float)
    except FileNotFoundError:
        raise RegressionError(f"{path}: no such file") from None
    except (OSError, ValueError, pd.errors.ParserError) as error:
        raise RegressionError(f"{path}: not a CSV of numbers ({str(error).splitlines()[0]})") from None
    first = str(frame.columns[0]) if len(frame.columns) else ""
    if first.lower() not in ("time", "t"):
        raise RegressionError(f"{path}: the first column is {first!r}, not time")
    frame = frame.rename(columns={first: "time"})
    t = frame["time"].to_numpy()
    if len(t) < 2 or not (pd.Series(t).diff().dropna() >= 0).all() or not pd.Series(t).notna().all():
        raise RegressionError(f"{path}: time must hold at least two numbers, none decreasing")
    missing = [s for s in example.signals if s not in frame]
    if missing:
        raise RegressionError(f"{path}: no column {', '.join(missing)} (listed in comparisonSignals.txt)")
    return frame[["time", *example.signals]]
