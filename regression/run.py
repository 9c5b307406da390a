"""The regression run: the selected examples, several at once, their results written as they come.

:class:`Settings` says what to run (typed: an unknown setting is an error); :func:`run` checks
the input (the library, the references, the files it will merge with) before any example starts,
then runs them on ``jobs`` threads, each example's work in child processes
(:mod:`regression.example`), rewrites ``<out>/results.json`` after each one, and at the end (or
when interrupted) the table in ``docs/msl.md``.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path

from regression.errors import EXIT_NOT_ALL_PASSED, EXIT_OK, EXIT_WRONG_ANSWER, RegressionError
from regression.example import Job, run_example
from regression.exporter import Exporter, exporter_interface
from regression.process import resume, stop_all
from regression.references import Example, find_examples, select
from regression.report import load_rows, write_docs
from regression.results import load_results, merge, save_results, warned_wrong
from regression.tube import DEFAULT_TOLERANCE

__all__ = ["ROOT", "Outcome", "Settings", "compiler_commit", "default_library", "exit_code", "run"]

#: the repository: where ``python -m fmuexport`` is run, and ``docs/msl.md`` is
ROOT = Path(__file__).resolve().parents[1]


def default_library() -> Path:
    """``../shared/msl`` beside the repository."""
    return ROOT.parent / "shared" / "msl"


@dataclass(frozen=True)
class Settings:
    """A regression run.  ``library``: the directory holding ``Modelica/``, ``ModelicaServices/``
    and ``Complex.mo``; ``references``: the one holding ``Modelica/<Package>/Examples/``
    (default ``<library>/reference``); ``only``: glob patterns of examples (none: all);
    ``timeout`` [s] per example; ``docs``: the Markdown to keep current (None: none);
    ``keep``: keep each example's FMU and CSVs; ``plots``: a PNG per failing signal (kept)."""

    library: Path = field(default_factory=default_library)
    references: Path | None = None
    out: Path = Path("results/msl")
    only: tuple[str, ...] = ()
    jobs: int = field(default_factory=lambda: os.cpu_count() or 1)
    timeout: float = 120.0
    tolerance: float = DEFAULT_TOLERANCE
    docs: Path | None = ROOT / "docs" / "msl.md"
    keep: bool = False
    plots: bool = False
    exporter: Exporter = field(default_factory=lambda: Exporter(cwd=ROOT))

    def __post_init__(self) -> None:
        if self.jobs < 1:
            raise RegressionError(f"--jobs must be at least 1, got {self.jobs}")
        if not self.timeout > 0:
            raise RegressionError(f"--timeout must be > 0 s, got {self.timeout:g}")
        if not 0 < self.tolerance < 1:
            raise RegressionError(f"the tube's tolerance must be in (0, 1), got {self.tolerance:g}")

    @property
    def reference_dir(self) -> Path:
        return self.references if self.references is not None else self.library / "reference"


@dataclass
class Outcome:
    """What a run measured: the records of this run, and all of ``results.json`` after it."""

    records: dict[str, dict]
    results: dict[str, dict]
    selected: list[Example]
    interrupted: bool = False

    @property
    def exit_code(self) -> int:
        return exit_code(self.records.values())


def exit_code(records) -> int:
    """4 if an example gave a wrong answer, 3 if one with a reference did not pass, else 0."""
    verdicts = [r["verdict"] for r in records]
    if "wrong answer" in verdicts:
        return EXIT_WRONG_ANSWER
    if any(v not in ("pass", "not compared") for v in verdicts):
        return EXIT_NOT_ALL_PASSED
    return EXIT_OK


def compiler_commit(root: Path = ROOT) -> str:
    """The compiler's commit: the last one that changed ``fmuexport/`` or ``requirements.txt`` (its
    front end's pin), ``+dirty`` with uncommitted changes there; ``unknown`` outside git."""
    paths = ["fmuexport", "requirements.txt"]
    try:
        last = subprocess.run(["git", "-C", str(root), "log", "-1", "--format=%h", "--abbrev=10", "--", *paths],
                              capture_output=True, text=True, timeout=30)
        if last.returncode != 0 or not last.stdout.strip():
            return "unknown"
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--", *paths],
                               capture_output=True, text=True, timeout=30)
        return last.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def _check_library(library: Path) -> None:
    if not library.is_dir():
        raise RegressionError(f"{library}: no such directory (the Modelica Standard Library: give --msl DIR, "
                              "the directory that holds Modelica/package.mo)")
    if not (library / "Modelica" / "package.mo").is_file():
        raise RegressionError(f"{library}: no Modelica/package.mo (not the directory of the Modelica "
                              "Standard Library)")


def _line(done: int, total: int, record: dict) -> str:
    export = record["export"]
    verdict = record["verdict"]
    shown = "WRONG ANSWER" if verdict == "wrong answer" else verdict
    if warned_wrong(record):
        shown = "WRONG (warned)"
    if export["status"] != "exported":
        detail = export["message"] if export["status"] == verdict else f"{export['status']}: {export['message']}"
    else:
        detail = (record["me"] or {}).get("summary", "")
        if record["cs"]:
            cs = record["cs"]["verdict"]
            detail += f" | CS: {'WRONG ANSWER' if cs == 'wrong answer' else cs}"
    seconds = export["seconds"] + sum((record[k] or {}).get("seconds") or 0.0 for k in ("me", "cs"))
    width = len(str(total))
    return f"[{done:{width}}/{total}] {shown:<17} {seconds:6.1f} s  {record['name']}: {detail}"


def run(settings: Settings, progress: Callable[[str], None] = print, verbose: bool = False) -> Outcome:
    """Run the selected examples (see the module's docstring); bad input raises
    :class:`RegressionError` before any example starts."""
    _check_library(settings.library)
    examples = find_examples(settings.reference_dir)
    selected = select(examples, list(settings.only))
    results_path = settings.out / "results.json"
    previous = load_results(results_path)
    if settings.docs is not None:
        load_rows(settings.docs.with_suffix(".json"))
    settings.out.mkdir(parents=True, exist_ok=True)
    resume()
    exporter = settings.exporter
    exporter = Exporter(exporter.command, exporter.cwd, exporter_interface(exporter), exporter.platforms)
    measured = {"date": datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%SZ"), "commit": compiler_commit(),
                "exporter": exporter.interface, "timeout": settings.timeout, "tolerance": settings.tolerance,
                "python": sys.version.split()[0]}
    job = Job(settings.library, exporter, settings.out / "work", settings.timeout, settings.tolerance,
              keep=settings.keep or settings.plots, plots=settings.plots)
    known = {e.name for e in examples}
    run_info = {**measured, "selected": len(selected), "only": list(settings.only), "jobs": settings.jobs,
                "library": str(settings.library), "references": str(settings.reference_dir),
                "exporter_command": list(exporter.command)}
    progress(f"{len(selected)} of {len(examples)} examples, {settings.jobs} at once, at most {settings.timeout:g} s "
             f"each; compiler {measured['commit']} (library given as {exporter.interface})")
    records: dict[str, dict] = {}
    merged = merge(previous, {}, known)
    interrupted = False
    handler = None
    futures: dict = {}
    pool = ThreadPoolExecutor(max_workers=settings.jobs)
    try:
        futures = {pool.submit(run_example, e, job, measured): e for e in selected}
        for future in as_completed(futures):
            record = future.result()
            records[record["name"]] = record
            merged = merge(merged, {record["name"]: record}, known)
            save_results(results_path, merged, run_info)
            progress(_line(len(records), len(selected), record))
            if verbose:
                for key in ("me", "cs"):
                    for one in ((record[key] or {}).get("signals") or {}).values():
                        progress(f"      {key}: {one['signal']}: {'pass' if one['passed'] else 'FAIL'} "
                                 f"{one.get('plot') or ''}".rstrip())
                if record.get("work"):
                    progress(f"      kept in {record['work']}")
                if record["export"]["status"] != "exported" and record["export"]["log"]:
                    progress("      exporter said:\n" + record["export"]["log"].rstrip())
    except KeyboardInterrupt:
        interrupted = True
        if threading.current_thread() is threading.main_thread():  # a second Ctrl-C must not lose the results
            handler = signal.signal(signal.SIGINT, signal.SIG_IGN)
        for future in futures:
            future.cancel()
        stop_all()
        progress(f"interrupted: {len(records)} of {len(selected)} examples done (kept in {results_path})")
    finally:
        pool.shutdown(wait=True, cancel_futures=True)
        save_results(results_path, merged, run_info)
        if settings.docs is not None and records:
            write_docs(settings.docs, records, examples)
        if handler is not None:
            signal.signal(signal.SIGINT, handler)
    return Outcome(records, merged, selected, interrupted)

