"""Reference results of scenarios, for ``pyharness run --compare`` and ``pyharness compare``.

    python -m pyharness reference SCENARIO... --out DIR [--signals S ...] [--exclude RUN ...]

Every scenario is run as declared and in each of its variants; each run's
reference is ``DIR/<run>.csv.gz`` (``case2_landing.csv.gz``,
``case2_landing.pid.csv.gz``): ``time`` and the listed signals, each decimated
(:func:`pyharness.compare.decimate`) to the rows a piecewise-linear curve needs to
stay within :data:`DECIMATION` of the default tolerance tube's half-height of the
full-resolution run (a cell is empty where a signal has no row), written with 9
significant digits and gzip-compressed with a fixed timestamp (the same run gives
the same bytes).  A rerun of the same FMUs therefore lies within half the tube of
its reference.  Default signals: those the scenario's ``[metrics.errors]`` and
``[checks]`` read.
"""

from __future__ import annotations

import fnmatch
import os
import multiprocessing
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import pandas as pd

from pyharness.compare import Tolerance, decimate, tube_height
from pyharness.errors import InputError
from pyharness.scenario import Scenario, load_scenario

__all__ = ["DECIMATION", "default_signals", "reference_frame", "runs", "write_reference", "write_references"]

#: a reference stays within this fraction of the default tube's half-height of the full run
DECIMATION = 0.5


def default_signals(scenario: Scenario) -> list[str]:
    """The signals the scenario's ``[metrics.errors]`` and ``[checks]`` read, in declaration order."""
    names: list[str] = []
    for e in scenario.errors.values():
        names += [e.desired, e.actual]
    for check in scenario.checks.values():
        names += check.signals(scenario.errors)
    return list(dict.fromkeys(names))


def reference_frame(frame: pd.DataFrame, signals: list[str], fraction: float = DECIMATION,
                    tolerance: Tolerance = Tolerance()) -> pd.DataFrame:
    """``time`` and ``signals`` of ``frame``, each decimated to within ``fraction`` of its tube's
    half-height; rows kept by any signal, NaN where a signal has none."""
    t = frame["time"].to_numpy(dtype=float)
    columns, keep = {}, np.zeros(len(t), dtype=bool)
    for name in signals:
        if name not in frame:
            raise InputError(f"reference: {name!r} is not recorded (record.signals)")
        y = frame[name].to_numpy(dtype=float)
        rows = decimate(t, y, fraction * tube_height(y, tolerance))
        column = np.full(len(t), np.nan)
        column[rows] = y[rows]
        columns[name] = column
        keep[rows] = True
    return pd.DataFrame({"time": t, **columns})[keep].reset_index(drop=True)


def runs(scenario: Scenario) -> list[tuple[str, Scenario, str | None]]:
    """``(run name, scenario, variant)``: the scenario as declared, then each variant."""
    return [(scenario.name, scenario, None)] + [(v.name, v, name) for name in scenario.variants
                                                for v in [scenario.variant(name)]]


def write_reference(scenario: Scenario, out: Path, signals: list[str] | None = None) -> Path:
    """Run ``scenario`` and write ``out/<name>.csv.gz``; :class:`InputError` if the run fails."""
    from pyharness.runner import run_scenario

    result = run_scenario(scenario)
    if not result.ok:
        raise InputError(f"{scenario.name}: the run failed, no reference written: {result.error}")
    frame = reference_frame(result.frame, signals or default_signals(scenario))
    path = Path(out) / f"{scenario.name}.csv.gz"
    path.parent.mkdir(parents=True, exist_ok=True)
    temporary = path.with_name(f".{path.name}.part")
    frame.to_csv(temporary, index=False, float_format="%.9g",
                 compression={"method": "gzip", "mtime": 0, "compresslevel": 9})
    os.replace(temporary, path)
    return path


def _one(args: tuple[Path, str | None, Path, list[str] | None]) -> tuple[str, Path, int]:
    toml, variant, out, signals = args
    scenario = load_scenario(toml)
    if variant:
        scenario = scenario.variant(variant)
    path = write_reference(scenario, out, signals)
    return scenario.name, path, path.stat().st_size


def write_references(tomls: list[Path], out: Path, signals: list[str] | None = None,
                     exclude: list[str] = (), workers: int | None = None, log=print) -> list[Path]:
    """Every run of every scenario in ``tomls`` but those matching ``exclude`` (glob patterns of
    run names), ``workers`` at a time (default: one per core)."""
    jobs = []
    for toml in tomls:
        for name, _, variant in runs(load_scenario(toml)):
            if any(fnmatch.fnmatchcase(name, p) for p in exclude):
                log(f"  excluded {name}")
                continue
            jobs.append((Path(toml), variant, Path(out), signals))
    written = []
    with ProcessPoolExecutor(max_workers=workers or os.cpu_count(),
                             mp_context=multiprocessing.get_context("spawn")) as pool:
        for name, path, size in pool.map(_one, jobs):
            log(f"  {name:<36} {size / 1024:7.1f} KB  {path}")
            written.append(path)
    return written
