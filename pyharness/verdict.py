"""A run's verdict for CI: its declared checks, its comparison with a reference, JUnit XML.

:func:`judge_run` is what ``python -m pyharness run`` does after the simulation:
evaluate the scenario's ``[checks]`` (:mod:`pyharness.checks`) and write them to
``checks.json``; with a reference directory, compare ``results.csv`` with
``REFERENCE_DIR/<run>.csv.gz`` (or ``.csv``) (:mod:`pyharness.compare`, into
``compare/``); with a JUnit path, write one test suite for the run
(:mod:`pyharness.junit`): a case ``simulation``, one per check, one per compared
signal.  It prints one line per check and per compared signal, with timing, and
returns the exit code: :data:`~pyharness.errors.EXIT_CHECKS_FAILED` when a check
or a comparison failed, else :data:`~pyharness.errors.EXIT_OK`.

:func:`check_scenarios` is ``python -m pyharness check``, the CI command: every
scenario as declared and in each variant, in parallel, judged, one JUnit file; an ``.fmu``
among them is run with its ``_in.csv`` and compared with its ``_ref.csv`` (:mod:`pyharness.crosscheck`).
"""

from __future__ import annotations

import json
import os
import time
import multiprocessing
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from pyharness.checks import CheckResult, evaluate_checks, format_results
from pyharness.compare import Tolerance, Verdict, compare_files
from pyharness.errors import (BAD_INPUT, EXIT_BAD_INPUT, EXIT_CHECKS_FAILED, EXIT_OK, EXIT_SIMULATION_FAILED,
                              InputError)
from pyharness.junit import Case, Suite, write_junit
from pyharness.results import RunResult
from sspsystem.files import write_atomic
from pyharness.scenario import Scenario, load_scenario

__all__ = ["REFERENCE_SUFFIXES", "check_scenarios", "judge_run", "reference_for", "write_checks"]

#: a run's reference is REFERENCE_DIR/<scenario name>.csv.gz (make references writes those) or .csv
REFERENCE_SUFFIXES = (".csv.gz", ".csv")


def reference_for(directory: Path | str, scenario: Scenario) -> Path | None:
    """The reference of ``scenario`` (name ``case2_landing`` or ``case2_landing.pid``) in
    ``directory``, None if it has none; :class:`InputError` if ``directory`` is not a directory."""
    directory = Path(directory)
    if not directory.is_dir():
        raise InputError(f"--compare {directory}: no such directory (make references writes "
                         "tests/references/scenarios)")
    for suffix in REFERENCE_SUFFIXES:
        path = directory / f"{scenario.name}{suffix}"
        if path.exists():
            return path
    return None


def write_checks(path: Path, scenario: Scenario, variant: str | None, results: list[CheckResult]) -> None:
    """``checks.json``: the run, whether every check passed, each check's outcome."""
    content = {"scenario": scenario.name, "path": str(scenario.path), "variant": variant,
               "passed": all(r.ok for r in results),
               "counts": {s: sum(r.status == s for r in results) for s in ("pass", "fail", "skipped")},
               "checks": [r.as_dict() for r in results]}
    text = json.dumps(content, indent=2, allow_nan=False, default=str) + "\n"
    write_atomic(Path(path), lambda p: p.write_text(text))


def _cases(name: str, result: RunResult, checks: list[CheckResult], verdict: Verdict | None,
           reference_note: str | None) -> list[Case]:
    wall = float(result.metrics.get("wall_time_s") or 0.0)
    cases = [Case(name, "simulation", "pass" if result.ok else "error", wall,
                  "" if result.ok else str(result.error))]
    for r in checks:
        outcome = {"pass": "pass", "fail": "fail", "skipped": "skipped"}[r.status]
        text = f"{r.criterion}\n{r.message}" + (f"\n{r.description}" if r.description else "")
        cases.append(Case(name, r.name, outcome, r.seconds, "" if r.status == "pass" else r.message, text))
    if verdict is not None:
        for s in verdict.signals:
            cases.append(Case(name, f"compare {s.signal}", "pass" if s.passed else "fail", s.seconds,
                              "" if s.passed else s.summary(),
                              f"{s.summary()}\nreference: {verdict.reference}"
                              + (f"\nplot: {s.plot}" if s.plot else "")))
    elif reference_note:
        cases.append(Case(name, "compare", "skipped", 0.0, reference_note))
    return cases


def judge_run(scenario: Scenario, result: RunResult, out: Path, variant: str | None = None,
              references: Path | None = None, junit: Path | None = None,
              tolerance: Tolerance = Tolerance(), log=print) -> int:
    """Checks (``out/checks.json``), the comparison with ``references`` (``out/compare/``) and
    ``junit`` for a run written to ``out``; the exit code (checks failed: 4)."""
    code, suite = _judge(scenario, result, out, variant, references, tolerance, log)
    if junit is not None:
        write_junit(junit, [suite])
    return code


def _judge(scenario: Scenario, result: RunResult, out: Path, variant: str | None, references: Path | None,
           tolerance: Tolerance, log) -> tuple[int, Suite]:
    out = Path(out)
    checks = evaluate_checks(scenario.checks, result.frame, result.metrics, scenario.errors, variant)
    write_checks(out / "checks.json", scenario, variant, checks)
    for line in format_results(checks):
        log(line)
    verdict, note = None, None
    if references is not None:
        reference = reference_for(references, scenario)
        if reference is None:
            note = f"no reference {scenario.name}.csv.gz in {references} (make references writes it)"
            log(f"compare: skipped: {note}")
        else:
            began = time.perf_counter()
            verdict = compare_files(out / "results.csv", reference, out / "compare", tolerance=tolerance)
            for s in verdict.signals:
                log(f"  {'PASS' if s.passed else 'FAIL':<7} compare {s.signal}: {s.summary()}"
                    f"  ({s.seconds * 1e3:.1f} ms)")
            log(f"compare: {len(verdict.signals) - len(verdict.failed)} passed, {len(verdict.failed)} failed "
                f"against {reference} ({(time.perf_counter() - began):.2f} s) -> {out / 'compare'}")
    properties = {"scenario": str(scenario.path), "variant": variant or "", "results": str(out)}
    suite = Suite(scenario.name, _cases(scenario.name, result, checks, verdict, note), properties)
    failed = any(not r.ok for r in checks) or (verdict is not None and not verdict.passed)
    return (EXIT_CHECKS_FAILED if failed else EXIT_OK), suite


@dataclass
class _RunOutcome:
    name: str
    code: int
    lines: list[str]
    suite: Suite


def _check_fmu(fmu: Path, out: Path, overrides: list[str], tolerance: Tolerance) -> _RunOutcome:
    """An FMU against its cross-check files (:mod:`pyharness.crosscheck`): run, compare, one suite."""
    from pyharness.crosscheck import fmu_check
    from pyharness.runner import run_scenario

    name = fmu.stem
    try:
        check = fmu_check(fmu)
        scenario = check.scenario.with_overrides(overrides)
        result = run_scenario(scenario, out / name)
    except BAD_INPUT as error:
        return _RunOutcome(name, EXIT_BAD_INPUT, [f"{name}: error: {error}"],
                           Suite(name, [Case(name, "simulation", "error", 0.0, str(error))]))
    lines = [f"{name}: {result.status} ({len(result.frame)} rows, {result.metrics['wall_time_s']:.2f} s wall"
             + (f", inputs from {scenario.inputs.name}" if scenario.inputs else "") + f") -> {out / name}"]
    if not result.ok:
        lines.append(f"  error: {result.error}")
    verdict = None
    if len(result.frame) > 1:
        reference = out / name / "reference.csv"  # the reference named as the run's signals
        write_atomic(reference, lambda p: check.reference.to_csv(p, index=False, float_format="%.17g"))
        began = time.perf_counter()
        verdict = compare_files(out / name / "results.csv", reference, out / name / "compare", tolerance=tolerance)
        for s in verdict.signals:
            lines.append(f"  {'PASS' if s.passed else 'FAIL':<7} compare {s.signal}: {s.summary()}")
        lines.append(f"compare: {len(verdict.signals) - len(verdict.failed)} passed, {len(verdict.failed)} failed "
                     f"against {check.reference_path} ({time.perf_counter() - began:.2f} s) -> "
                     f"{out / name / 'compare'}")
    suite = Suite(name, _cases(name, result, [], verdict, None if verdict else "no rows to compare"),
                  {"fmu": str(fmu), "reference": str(check.reference_path), "results": str(out / name)})
    code = (EXIT_SIMULATION_FAILED if not result.ok
            else EXIT_CHECKS_FAILED if verdict is None or not verdict.passed else EXIT_OK)
    return _RunOutcome(name, code, lines, suite)


def _check_one(job: tuple) -> _RunOutcome:
    from pyharness.runner import run_scenario

    toml, variant, out, references, overrides, tolerance = job
    if Path(toml).suffix == ".fmu":
        return _check_fmu(Path(toml), Path(out), overrides, tolerance)
    lines: list[str] = []
    name = f"{Path(toml).stem}" + (f".{variant}" if variant else "")
    try:
        scenario = load_scenario(toml)
        if variant:
            scenario = scenario.variant(variant)
        scenario = scenario.with_overrides(overrides)
        name = scenario.name
        result = run_scenario(scenario, Path(out) / scenario.name)
    except BAD_INPUT as error:
        return _RunOutcome(name, EXIT_BAD_INPUT, [f"{name}: error: {error}"],
                        Suite(name, [Case(name, "simulation", "error", 0.0, str(error))]))
    lines.append(f"{scenario.name}: {result.status} ({len(result.frame)} rows, "
                 f"{result.metrics['wall_time_s']:.2f} s wall) -> {Path(out) / scenario.name}")
    if not result.ok:
        lines.append(f"  error: {result.error}")
    code, suite = _judge(scenario, result, Path(out) / scenario.name, variant, references, tolerance, lines.append)
    return _RunOutcome(scenario.name, EXIT_SIMULATION_FAILED if not result.ok else code, lines, suite)


class _InProcess:
    """The pool of one worker: this process."""

    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        return None

    @staticmethod
    def map(function, jobs):
        return map(function, jobs)


def _pool(workers: int):
    """``workers`` processes, started by spawn (the harness's threads make fork unsafe), or this one."""
    if workers <= 1:
        return _InProcess()
    return ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"))


def check_scenarios(tomls: list[Path], out: Path, references: Path | None = None, junit: Path | None = None,
                    overrides: list[str] = (), tolerance: Tolerance = Tolerance(), workers: int | None = None,
                    log=print) -> int:
    """Run every scenario of ``tomls`` as declared and in each variant into ``out/<run>/``, judge
    each (:func:`judge_run`), write one JUnit file with a suite per run.  The exit code is the
    worst: bad input 2, a failed run 3, a failed check or comparison 4, else 0."""
    from pyharness.runner import prepare

    jobs = []
    for toml in tomls:
        if Path(toml).suffix == ".fmu":  # an FMU with its cross-check files
            from pyharness.crosscheck import fmu_check

            prepare(fmu_check(toml).scenario.with_overrides(list(overrides))).close()
            jobs.append((Path(toml), None, Path(out), None, list(overrides), tolerance))
            continue
        scenario = load_scenario(toml)
        if references is not None:
            reference_for(references, scenario)
        for variant in [None, *scenario.variants]:
            # bad input (a declaration, a signal a check reads) stops everything before any run
            prepare((scenario.variant(variant) if variant else scenario).with_overrides(list(overrides))).close()
            jobs.append((Path(toml), variant, Path(out), references, list(overrides), tolerance))
    began = time.perf_counter()
    outcomes: list[_RunOutcome] = []
    workers = min(len(jobs), workers or os.cpu_count() or 1)
    with _pool(workers) as pool:
        for outcome in pool.map(_check_one, jobs):
            for line in outcome.lines:
                log(line)
            outcomes.append(outcome)
    if junit is not None:
        write_junit(junit, [o.suite for o in outcomes])
    codes = [o.code for o in outcomes]
    worst = next((c for c in (EXIT_BAD_INPUT, EXIT_SIMULATION_FAILED, EXIT_CHECKS_FAILED) if c in codes), EXIT_OK)
    bad = [o.name for o in outcomes if o.code != EXIT_OK]
    log(f"{len(outcomes)} runs in {time.perf_counter() - began:.1f} s: "
        + (f"{len(bad)} not passed: {', '.join(bad)}" if bad else "all passed")
        + (f" -> {junit}" if junit is not None else ""))
    return worst
