"""Robustness campaigns: every sample of a scenario's ``[sweep]`` with every controller, on dask.distributed.

A campaign directory holds::

    campaign.json          what was swept: scenario, seed, --set overrides, hashes of the files run
    rows/<sample>.<run>.json   one finished task each, written atomically as it finishes
    results.parquet, results.csv   the table: one row per (sample, run), sorted

Tasks are (sample, run) pairs, where a run is the scenario as declared (labelled
with its controller choice) or one of its variants.  Each task runs on a dask
worker and returns a small row (status, error, metrics), never the signals; the
client writes it to ``rows/`` at once.  Restarting the same command skips every
task with a row, and the table is always merged from ``rows/``, so an
interrupted campaign ends with the same table as an uninterrupted one.  A task
that raises, or whose worker dies, is a row with its error, not the end of the
campaign.  Only ``wall_time_s`` differs between two campaigns of the same seed.
"""

from __future__ import annotations

import hashlib
import importlib
import json
import logging
import math
import os
import sys
import time
import uuid
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
import pandas as pd

from pyharness.errors import InputError
from sspsystem.files import write_atomic
from pyharness.sampling import draw_samples
from pyharness.scenario import Scenario

__all__ = ["RESULT_COLUMNS", "TIMING_COLUMNS", "Task", "dask_client", "merge_table", "plan", "run_task",
           "run_task_isolated", "sweep"]

ROWS = "rows"
MANIFEST = "campaign.json"
#: the columns every row has, besides the sampled values and the metrics
RESULT_COLUMNS = ("sample", "run", "controller", "status", "ok", "error")
#: the columns that differ between two campaigns of the same seed
TIMING_COLUMNS = ("wall_time_s",)


@dataclass(frozen=True)
class Task:
    sample: int
    run: str  # the label of the run: the base scenario's controller choice, or a variant name
    variant: str | None  # None: the scenario as declared
    values: dict[str, float]  # the parameters drawn for this sample (groups not drawn are absent)

    @property
    def name(self) -> str:
        return f"{self.sample:06d}.{self.run}"


def runs_of(scenario: Scenario) -> list[tuple[str, str | None]]:
    """``(label, variant)`` of each run a sample gets: the scenario as declared, then its variants."""
    spec = scenario.sweep
    variants = list(scenario.variants) if spec.variants is None else list(spec.variants)
    runs = [(v, v) for v in variants]
    if spec.base:
        label = scenario.controller.choice or "base"
        if label in variants:
            raise InputError(f"{scenario.path}: [sweep]: the scenario as declared is labelled {label!r} "
                             "(its controller), like a variant: rename the variant or set base = false")
        runs.insert(0, (label, None))
    return runs


def plan(scenario: Scenario, samples: pd.DataFrame) -> list[Task]:
    tasks = []
    parameters = scenario.sweep.parameters
    for record in samples.to_dict("records"):
        values = {p: float(record[p]) for p in parameters if not math.isnan(record[p])}
        tasks += [Task(int(record["sample"]), label, variant, values) for label, variant in runs_of(scenario)]
    return tasks


# -- on a worker ------------------------------------------------------------------------


def _metrics_function(reference: str, where: str):
    module, _, name = reference.partition(":")
    try:
        return getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError) as error:
        raise InputError(f"{where}: [sweep].metrics: cannot load {reference!r}: {error}") from None


def run_task(scenario: Scenario, task: Task) -> dict:
    """Run one task and return its row; every failure is caught and written into the row."""
    from pyharness.runner import run_scenario

    began = time.perf_counter()
    row: dict = {"sample": task.sample, "run": task.run}
    try:
        s = scenario if task.variant is None else scenario.variant(task.variant)
        s = replace(s, parameters={**s.parameters, **task.values})
        row["controller"] = s.controller.choice
        result = run_scenario(s)
        row.update(status=result.status, error=result.error or "")
        for name, e in result.metrics.get("errors", {}).items():
            row[f"rms_{name}"], row[f"max_abs_{name}"] = e["rms"], e["max_abs"]
        if scenario.sweep.metrics:
            try:
                row.update(_metrics_function(scenario.sweep.metrics, str(scenario.path))(result, s))
            except Exception:  # noqa: BLE001 - a failed run's few rows may hold no metrics: its error stays
                if result.ok:
                    raise
    except Exception as error:  # noqa: BLE001 - a sample that cannot run is a row, not the campaign's end
        row.update(status="error", error=f"{type(error).__name__}: {error}")
    row["ok"] = row.get("status") == "completed"
    row["wall_time_s"] = time.perf_counter() - began
    return {k: (v.item() if isinstance(v, np.generic) else v) for k, v in row.items()}


_CHILD = """
import pickle, sys
from pyharness.sweep import run_task
scenario, task = pickle.load(sys.stdin.buffer)
row = run_task(scenario, task)
with open(sys.argv[1], "wb") as f:
    pickle.dump(row, f)
"""


def run_task_isolated(scenario: Scenario, task: Task, grace_s: float = 30.0) -> dict:
    """:func:`run_task` in a child process (``sweep --isolate``): a task whose FMU crashes, aborts
    or exits, or hangs past ``run.timeout_s`` plus ``grace_s``, is a failed row and the worker goes on."""
    import pickle
    import subprocess
    import tempfile

    began = time.perf_counter()
    timeout = None if scenario.run.timeout_s is None else scenario.run.timeout_s + grace_s
    row: dict = {"sample": task.sample, "run": task.run}
    with tempfile.TemporaryDirectory(prefix="pyharness-task-") as work:
        report = Path(work) / "row.pickle"
        try:
            child = subprocess.run([sys.executable, "-c", _CHILD, str(report)],
                                   input=pickle.dumps((scenario, task)), timeout=timeout,
                                   stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                                   env={**os.environ, "TMPDIR": work, "PYTHONPATH": os.pathsep.join(
                                       [str(Path(__file__).resolve().parents[1]), *sys.path])})
        except subprocess.TimeoutExpired:
            row.update(status="failed", error=f"timeout: the run did not end within {timeout:g} s "
                                              "(run.timeout_s and a grace; an FMU hangs?)")
        else:
            if report.exists():
                row = pickle.loads(report.read_bytes())
            else:
                import signal

                code = child.returncode
                death = (f"died of {signal.Signals(-code).name}" if code < 0 else f"exited with status {code}")
                row.update(status="failed", error=f"the run's process {death} (sweep --isolate)")
    if "controller" not in row:
        variant = scenario if task.variant is None else scenario.variant(task.variant)
        row["controller"] = variant.controller.choice
    row["ok"] = row.get("status") == "completed"
    row["wall_time_s"] = time.perf_counter() - began
    return row


# -- the campaign directory -------------------------------------------------------------


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            digest.update(block)
    return digest.hexdigest()


def _files(scenario: Scenario) -> list[Path]:
    from sspsystem.ssp import read_system

    # the scenario and every file it extends: a change of an inherited [sweep] is another campaign
    files = {*(Path(f) for f in scenario.sources or (scenario.path,)), Path(scenario.system)}
    system = read_system(scenario.system)
    try:
        # a package's FMUs are in the package, which is hashed itself
        if system.directory is None:
            files |= {Path(c.source) for c in system.components.values()}
    finally:
        system.close()
    files |= {Path(p) for p in scenario.controller.fmus.values()}
    return sorted(f for f in files if f.is_file())


def manifest(scenario: Scenario, seed: int, overrides: list[str]) -> dict:
    """What makes two campaigns the same one (the sample count does not: sample i is the same in both)."""
    return {"scenario": str(scenario.path), "seed": seed, "overrides": list(overrides),
            "files_sha256": {f.name: _sha256(f) for f in _files(scenario)}}


def _claim_directory(out: Path, wanted: dict) -> None:
    path = out / MANIFEST
    if path.exists():
        held = json.loads(path.read_text())
        for key in ("scenario", "seed", "overrides", "files_sha256"):
            if held.get(key) != wanted[key]:
                raise InputError(f"{out}: holds a campaign with another {key} ({held.get(key)!r}, now "
                                 f"{wanted[key]!r}): choose another --out, or delete it to start again")
        return
    write_atomic(path, lambda p: p.write_text(json.dumps(wanted, indent=2) + "\n"))


def read_rows(out: Path) -> dict[str, dict]:
    rows = {}
    for path in sorted((out / ROWS).glob("*.json")):
        row = json.loads(path.read_text())
        rows[f"{row['sample']:06d}.{row['run']}"] = row
    return rows


def _write_row(out: Path, name: str, row: dict) -> None:
    text = json.dumps({k: (None if isinstance(v, float) and not math.isfinite(v) else v)
                       for k, v in row.items()}, allow_nan=False)
    write_atomic(out / ROWS / f"{name}.json", lambda p: p.write_text(text + "\n"))


def merge_table(scenario: Scenario, samples: pd.DataFrame, rows: dict[str, dict]) -> pd.DataFrame:
    """One row per (sample, run) in sample order, runs in declared order; sampled values first."""
    order = [label for label, _ in runs_of(scenario)]
    records = []
    for sample in samples.to_dict("records"):
        for label in order:
            row = rows.get(f"{int(sample['sample']):06d}.{label}")
            if row is not None:
                records.append({**sample, **row})
    frame = pd.DataFrame.from_records(records)
    leading = ["sample", "run", "controller", *[c for c in samples.columns if c != "sample"],
               "status", "ok", "error"]
    metrics = [c for c in frame.columns if c not in leading and c not in TIMING_COLUMNS]
    frame = frame.reindex(columns=[*leading, *metrics, *TIMING_COLUMNS])
    for column in metrics:  # NaN is null in a row file; flags with gaps (early failures) stay Boolean
        values = frame[column].dropna()
        if len(values) and all(isinstance(v, bool) for v in values):
            frame[column] = frame[column].astype("boolean")
        elif all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
            frame[column] = frame[column].astype("float64")
    frame["ok"] = frame["ok"].astype(bool)
    frame["error"] = frame["error"].fillna("")
    return frame


def write_table(frame: pd.DataFrame, out: Path) -> None:
    write_atomic(out / "results.parquet", lambda p: frame.to_parquet(p, index=False, engine="pyarrow"))
    write_atomic(out / "results.csv", lambda p: frame.to_csv(p, index=False, float_format="%.17g"))


# -- the client -------------------------------------------------------------------------


def check_sweep(scenario: Scenario) -> None:
    """Before any sample runs: every run of a sample (the scenario, its variants) prepares as it
    would run, every drawn name is a Real parameter of its component whose range holds the
    distribution's bounds, and the metrics function loads."""
    from pyharness.runner import prepare

    if scenario.sweep is None:
        raise InputError(f"{scenario.path}: no [sweep] table: nothing to sample")
    if scenario.sweep.metrics:
        _metrics_function(scenario.sweep.metrics, str(scenario.path))
    for _, variant in runs_of(scenario):
        run = scenario if variant is None else scenario.variant(variant)
        prepared = prepare(run)
        try:
            for group in scenario.sweep.groups:
                for key, distribution in group.parameters.items():
                    instance, _, variable = key.partition(".")
                    where = f"{scenario.path}: [sweep].{group.name}.parameters.{key!r}"
                    if instance not in prepared.fmus:
                        raise InputError(f"{where}: no component {instance!r}")
                    info = prepared.fmus[instance].variable(variable, where)
                    if info.causality != "parameter" or info.type != "Real":
                        raise InputError(f"{where}: is a {info.type} {info.causality}, not a Real parameter")
                    for bound in (min(distribution.values), max(distribution.values)):
                        prepared.fmus[instance].check_value(variable, bound, where)
        finally:
            prepared.close()


def dask_client(scheduler: str | None, workers: int | None):
    """A dask ``Client`` on ``scheduler``, or on a local cluster of ``workers`` (the sweep's and the
    tuner's); returns ``(client, cluster)``, the cluster None for a scheduler given."""
    from dask.distributed import Client, LocalCluster

    # the scheduler of a local cluster runs in this process: its news is not the campaign's
    for name in ("distributed", "distributed.scheduler", "distributed.nanny", "distributed.core",
                 "distributed.http.proxy", "distributed.worker"):
        logging.getLogger(name).setLevel(logging.ERROR)
    if scheduler:
        try:
            return Client(scheduler, timeout="10s"), None
        except (OSError, ValueError) as error:  # refused, unresolvable, timed out, a bad address
            raise InputError(f"--scheduler {scheduler}: cannot reach a dask scheduler there: "
                             f"{type(error).__name__}: {error}") from None
    cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                           dashboard_address=None, silence_logs=logging.ERROR)
    return Client(cluster), cluster


def sweep(scenario: Scenario, samples: int, seed: int, out: Path, scheduler: str | None = None,
          workers: int | None = None, overrides: list[str] | None = None, progress: bool = True,
          log=print, isolate: bool = False) -> pd.DataFrame:
    """Run (or finish) the campaign in ``out`` and return its table (also written there).
    ``isolate``: each task in its own process (:func:`run_task_isolated`)."""
    from dask.distributed import as_completed

    out = Path(out)
    check_sweep(scenario)
    table = draw_samples(scenario.sweep, seed, samples)
    _claim_directory(out, manifest(scenario, seed, overrides or []))
    done = read_rows(out)
    everything = plan(scenario, table)
    tasks = [t for t in everything if t.name not in done]
    total = len(everything)
    if tasks:
        log(f"{scenario.name}: {len(tasks)} of {total} runs to do ({total - len(tasks)} already in {out / ROWS})")
        client, cluster = dask_client(scheduler, workers)
        try:
            _run(client, scenario, tasks, out, total, progress, as_completed,
                 run_task_isolated if isolate else run_task)
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    frame = merge_table(scenario, table, read_rows(out))
    write_table(frame, out)
    return frame


def _run(client, scenario: Scenario, tasks: list[Task], out: Path, total: int, progress: bool,
         as_completed, function=run_task) -> None:
    from tqdm import tqdm

    token = uuid.uuid4().hex[:8]  # keys unique to this client: a shared scheduler may hold others
    by_key = {}
    futures = []
    for task in tasks:
        future = client.submit(function, scenario, task, key=f"hexlow-sweep-{token}-{task.name}", pure=False)
        by_key[future.key] = task
        futures.append(future)
    # into a log (not a terminal) a line every 30 s, not one per run
    bar = tqdm(total=total, initial=total - len(tasks), unit="run", disable=not progress,
               mininterval=0.5 if sys.stderr.isatty() else 30.0)
    try:
        for future in as_completed(futures):
            task = by_key[future.key]
            try:
                row = future.result()
            except Exception as error:  # noqa: BLE001 - a dead worker or a lost task is one failed row
                variant = scenario if task.variant is None else scenario.variant(task.variant)
                row = {"sample": task.sample, "run": task.run, "controller": variant.controller.choice,
                       "status": "error", "ok": False, "error": f"{type(error).__name__}: {error}",
                       "wall_time_s": math.nan}
            _write_row(out, task.name, row)
            future.release()
            bar.update(1)
    finally:
        bar.close()
