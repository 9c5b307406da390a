"""The runs the reproduction needs, all declared in ``scenarios/*.toml``.

Every scenario runs as declared and once per variant in its ``[variants]``.  The
study of tracking error against macro step reruns ``hover_disturbed`` at the steps
of :data:`MACRO_STEPS`, the only run parameters that live here.

The runs are independent, so they run ``jobs`` at a time in worker processes
(one per core by default), longest first so that no long run starts last.  Each
run is deterministic whichever process makes it; the returned runs and the log
lines keep the plan's order (the log once every run is in).
"""

from __future__ import annotations

import multiprocessing
import os
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

import pandas as pd

from pyharness.core import CoreUnavailable, load_core
from pyharness.runner import run_scenario
from pyharness.scenario import Scenario, load_scenario

__all__ = ["MACRO_STEPS", "Run", "controller_run", "plan_runs", "run_all"]

#: Macro steps of the study of tracking error against step size (on hover_disturbed).
MACRO_STEPS = (1e-3, 5e-4, 2.5e-4, 1e-4, 5e-5)
STEP_STUDY = "hover_disturbed"


@dataclass
class Run:
    key: str  # "case2_landing" or "case2_landing.pid"
    scenario: Scenario
    frame: pd.DataFrame
    metrics: dict
    ok: bool
    error: str | None
    #: what has been measured on the run (reproduction.run_metrics.metrics_of), computed once
    cache: dict = field(default_factory=dict, repr=False, compare=False)


def controller_run(runs: dict[str, Run], scenario: str, controller: str) -> Run:
    """The run of ``scenario`` with ``controller`` (a registry label) in its slot: the scenario as
    declared if that is its choice, else its variant of that name (``controller.variants``)."""
    base = runs[scenario]
    if base.scenario.controller.choice == controller:
        return base
    return runs[f"{scenario}.{controller}"]


def _scenarios(directory: Path) -> list[Scenario]:
    return [load_scenario(p) for p in sorted(directory.glob("*.toml"))]


def plan_runs(scenarios: Path, only: list[str] | None = None) -> list[tuple[str, Scenario]]:
    """Every run's key and scenario, in the report's order."""
    plan: list[tuple[str, Scenario]] = []
    for scenario in _scenarios(scenarios):
        plan.append((scenario.name, scenario))
        plan += [(f"{scenario.name}.{v}", scenario.variant(v)) for v in scenario.variants]
        if scenario.name == STEP_STUDY:
            plan += [(f"{scenario.name}.h{h:g}", scenario.with_overrides([f"run.step={h!r}"]))
                     for h in MACRO_STEPS]
    return [(key, s) for key, s in plan if not only or key.split(".")[0] in only]


def _run(key: str, scenario: Scenario, out: Path) -> Run:
    result = run_scenario(scenario, out / key)
    return Run(key, scenario, result.frame, result.metrics, result.ok, result.error)


def run_all(scenarios: Path, out: Path, only: list[str] | None = None, log=print,
            jobs: int | None = None, on_run: Callable[[Run], None] | None = None) -> dict[str, Run]:
    """Run every scenario and variant (and the macro-step study) into ``out/<key>/``,
    ``jobs`` at a time (default: one per core; 1 runs them in this process).

    ``on_run(run)`` is called in this process as each run ends, in the order they end."""
    plan = plan_runs(scenarios, only)
    workers = max(1, min(jobs or os.cpu_count() or 1, len(plan)))

    def logged(run: Run) -> Run:
        log(f"{'completed' if run.ok else 'failed':>9}  {run.key:<34} {run.metrics['wall_time_s']:6.1f} s")
        return run

    def ended(run: Run) -> Run:
        if on_run is not None:
            on_run(run)
        return run

    if workers == 1:
        return {key: logged(ended(_run(key, scenario, out))) for key, scenario in plan}
    try:
        load_core()  # compiled here once, not by every worker at the same time
    except CoreUnavailable:
        pass  # the runs fall back to the Python engine
    # macro steps approximate a run's cost
    longest_first = sorted(plan, key=lambda p: p[1].run.n_steps, reverse=True)
    # spawn, not fork: the caller may have threads
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"))
    try:
        futures = {pool.submit(_run, key, scenario, out): key for key, scenario in longest_first}
        runs = {futures[f]: ended(f.result()) for f in as_completed(futures)}
        return {key: logged(runs[key]) for key, _ in plan}
    finally:  # after bad input in one run, the others that have not started are not started
        pool.shutdown(cancel_futures=True)
