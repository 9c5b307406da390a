"""The results of the regression run: one record per example, its verdict, ``results.json``.

An example's verdict is one of :data:`VERDICTS`; a **wrong answer** (it exported, simulated to
its end, and a compared signal left the tube) is never folded into another: it has its own
verdict, its own count, its own exit code.  The verdict is that of the Model Exchange run; the
Co-Simulation run has its own (``cs_verdict``), reported beside it.

``results.json`` is written atomically after each example and merged by example name with the
one already there, so that an interrupted run or one of ``--only`` keeps what was measured
before; each record says when and with which compiler commit it was measured.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict
from pathlib import Path

from regression.errors import RegressionError
from regression.exporter import Export
from regression.references import Example
from regression.simulate import Simulation
from regression.tube import Comparison
from sspsystem.files import write_atomic

__all__ = ["FORMAT", "VERDICTS", "interface_record", "interface_verdict", "load_results", "merge", "record",
           "save_results", "warned_wrong"]

#: the layout of ``results.json``
FORMAT = 1

#: every verdict, from best to worst as a reader sees them
VERDICTS = (
    "pass",               # exported, simulated to the end, every compared signal in the tube
    "wrong answer",       # exported, simulated to the end, a compared signal outside the tube
    "missing signals",    # exported and simulated; every signal it has in the tube, some it lacks
    "simulation failed",  # exported; the FMU failed, gave a value not finite, ended early, hung or crashed
    "refused",            # the exporter said why it cannot
    "export failed",      # the exporter crashed, hung, or failed otherwise
    "not compared",       # no reference CSV (exported and simulated all the same)
    "reference error",    # the reference CSV cannot be read
)


def interface_verdict(simulation: Simulation | None, comparison: Comparison | None, has_reference: bool) -> str:
    """The verdict of one simulation and its comparison."""
    if simulation is None:
        return "export failed"
    if not simulation.ok:
        return "simulation failed"
    if not has_reference:
        return "not compared"
    if comparison is None:
        return "reference error"
    if comparison.passed:
        return "pass"
    if any(not s.passed and not s.reason.startswith("not in the result") for s in comparison.signals):
        return "wrong answer"
    return "missing signals"


def _finite(value):
    """JSON has no inf or NaN: they become null."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _finite(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_finite(v) for v in value]
    if isinstance(value, Path):
        return str(value)
    return value


def interface_record(simulation: Simulation | None, comparison: Comparison | None, has_reference: bool,
                     reference_problem: str = "") -> dict | None:
    """The record of one interface's simulation and comparison (None: not simulated)."""
    if simulation is None:
        return None
    verdict = interface_verdict(simulation, comparison, has_reference)
    if verdict == "simulation failed":
        summary = simulation.message
    elif verdict == "not compared":
        summary = "no reference CSV"
    elif verdict == "reference error":
        summary = reference_problem
    else:
        summary = comparison.summary()
    worst = comparison.worst if comparison is not None else None
    return {"verdict": verdict, "summary": summary, "status": simulation.status, "message": simulation.message,
            "seconds": simulation.seconds, "end_time": simulation.end_time, "missing": simulation.missing,
            "log": simulation.log, "worst": asdict(worst) if worst else None,
            "signals": {s.signal: asdict(s) for s in comparison.signals} if comparison is not None else {}}


def record(example: Example, export: Export, me: dict | None, cs: dict | None, measured: dict) -> dict:
    """The record of one example."""
    if not export.exported:
        verdict = "refused" if export.status == "refused" else "export failed"
    else:
        verdict = me["verdict"] if me else "simulation failed"
    return _finite({
        "name": example.name, "package": example.package, "compared": example.csv is not None,
        "verdict": verdict, "cs_verdict": cs["verdict"] if cs else None,
        "experiment": asdict(example.experiment), "signals": list(example.signals),
        "export": {"status": export.status, "message": export.message, "where": export.where,
                   "seconds": export.seconds, "command": export.command, "log": export.log,
                   "fmu": export.fmu, "warnings": list(export.warnings)},
        "me": me, "cs": cs, "measured": measured,
    })


def load_results(path: Path) -> dict[str, dict]:
    """The records of a ``results.json`` by example name (none if it does not exist)."""
    if not path.exists():
        return {}
    try:
        data = json.loads(path.read_text())
        if data.get("format") != FORMAT:
            raise RegressionError(f"{path}: format {data.get('format')!r}, this tool writes {FORMAT} "
                                  "(move it away to start afresh)")
        return {r["name"]: r for r in data["examples"]}
    except (ValueError, KeyError, TypeError, AttributeError) as error:
        raise RegressionError(f"{path}: not a results file of python -m regression ({error}); "
                              "move it away to start afresh") from None


def merge(previous: dict[str, dict], new: dict[str, dict], known: set[str] | None = None) -> dict[str, dict]:
    """``previous`` updated with ``new`` by name; with ``known``, only examples of that set kept."""
    merged = {**previous, **new}
    return {k: merged[k] for k in sorted(merged) if known is None or k in known}


def save_results(path: Path, records: dict[str, dict], run: dict) -> None:
    """Write ``results.json`` atomically: ``run`` (the last run's settings) and the records."""
    text = json.dumps({"format": FORMAT, "run": _finite(run), "examples": list(records.values())}, indent=1)
    write_atomic(path, lambda p: p.write_text(text + "\n"))


def warned_wrong(record: dict) -> bool:
    """A wrong answer that the exporter warned of at export (its result may be wrong, it said)."""
    return record["verdict"] == "wrong answer" and bool(record["export"].get("warnings"))
