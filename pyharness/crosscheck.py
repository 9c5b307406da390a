"""An FMU with its cross-check files, as ``pyharness check FMU.fmu`` runs it.

The FMI cross-check layout (the Reference FMUs', ``make references``'): next to ``<Name>.fmu``,
``<Name>_ref.csv`` (``time`` and the outputs; required), ``<Name>_in.csv`` (the inputs, optional:
:mod:`pyharness.inputs`) and ``<Name>_ref.opt`` (optional lines ``StartTime, 0.0``, ``StopTime``,
``StepSize``, ``RelTol``: the experiment; what it leaves out comes from the FMU's
DefaultExperiment).  :func:`fmu_check` makes the run a scenario (the FMU as a system of one
component, every step recorded) and the reference a table named as the run's signals
(``<Name>.<output>``), which :mod:`pyharness.verdict` compares with tolerance tubes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from pyharness.compare import read_table
from pyharness.errors import InputError
from pyharness.runner import load_system
from pyharness.scenario import Record, Run, Scenario

__all__ = ["FMUCheck", "fmu_check", "read_options"]

#: the keys of a ``_ref.opt`` file and the [run] keys they give
OPTIONS = {"StartTime": "start_time", "StopTime": "stop_time", "StepSize": "step", "RelTol": "tolerance"}


@dataclass(frozen=True)
class FMUCheck:
    """The run of an FMU's cross-check (its scenario) and the reference it is compared with."""

    scenario: Scenario
    reference: pd.DataFrame
    reference_path: Path


def read_options(path: Path) -> dict[str, float]:
    """A ``_ref.opt`` file as [run] keys: ``{"start_time": 0.0, "stop_time": 20.0, ...}``."""
    values: dict[str, float] = {}
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as error:
        raise InputError(f"{path}: cannot read the options: {error}") from None
    for number, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        key, sep, text = (part.strip() for part in line.partition(","))
        if not sep or key not in OPTIONS:
            raise InputError(f"{path}: line {number}: expected 'Key, value' with Key one of "
                             f"{', '.join(OPTIONS)}, got {line!r}")
        try:
            value = float(text)
        except ValueError:
            value = math.nan
        if not math.isfinite(value):
            raise InputError(f"{path}: line {number}: {key} {text!r} is not a number")
        values[OPTIONS[key]] = value
    return values


def fmu_check(fmu: Path | str) -> FMUCheck:
    """The cross-check of ``fmu``: its scenario and its reference; :class:`InputError` when the FMU
    or its ``_ref.csv`` is missing or a file is wrong."""
    fmu = Path(fmu)
    if not fmu.is_file():
        raise InputError(f"{fmu}: no such FMU")
    stem = fmu.with_suffix("")
    reference_path = Path(f"{stem}_ref.csv")
    if not reference_path.is_file():
        raise InputError(f"{fmu}: no {reference_path.name} beside it (the cross-check layout: "
                         f"{stem.name}_ref.csv, and optionally {stem.name}_in.csv and {stem.name}_ref.opt)")
    options_path, inputs_path = Path(f"{stem}_ref.opt"), Path(f"{stem}_in.csv")
    options = read_options(options_path) if options_path.is_file() else {}
    tolerance = options.pop("tolerance", None)
    run = Run(**{**{k: getattr(Run(), k) for k in ("start_time", "stop_time", "step")}, **options},
              tolerance=tolerance)
    component = next(iter(load_system(fmu).components))
    scenario = Scenario(name=stem.name, path=fmu, system=fmu.resolve(), run=run, record=Record(),
                        run_given=frozenset(options), inputs=inputs_path.resolve() if inputs_path.is_file() else None)
    reference = read_table(reference_path)
    renamed = {c: f"{component}.{c}" for c in reference.columns if c != "time"}
    return FMUCheck(scenario, reference.rename(columns=renamed), reference_path)
