"""Peak memory of a long run that records every signal at every step.

The hover system (``fmus/hover.ssd``) at its 1e-4 s step for 600 000 steps
(60 s), recording at every step every signal the harness records by default
(every connection and every output), as ``python -m pyharness run`` in a child
process, results written.  The child's peak resident set size comes from
``os.wait4`` (``ru_maxrss``), so nothing else this process started counts.

The recorder preallocates ``(steps + 2) x signals`` doubles; recording every
*variable* (``record.signals = ["*"]``, parameters and internals too) is sized
here from the FMUs but not run.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

from bench.common import FMUS, ROOT

__all__ = ["measure_memory"]

GIB = 1024 ** 3


def _signal_counts(ssd: Path) -> tuple[int, int]:
    from pyharness.runner import prepare
    from pyharness.scenario import Record, Scenario

    counts = []
    for record in (Record(), Record(signals=("*",))):
        prepared = prepare(Scenario(name="count", path=None, system=ssd, record=record))
        try:
            counts.append(len(prepared.recorded))
        finally:
            prepared.close()
    return counts[0], counts[1]


def measure_memory(work: Path, steps: int = 600_000, step: float = 1e-4, log=print) -> dict:
    ssd = FMUS / "hover.ssd"
    if not ssd.exists():
        return {"skipped": f"{ssd} missing (run make fmus)"}
    default_signals, all_variables = _signal_counts(ssd)
    toml = work / "memory.toml"
    toml.write_text(f'name = "memory"\nsystem = "{ssd}"\n'
                    f"[run]\nstop_time = {steps * step!r}\nstep = {step!r}\n")
    out = work / "memory_run"
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), *filter(None, [env.get("PYTHONPATH")])])
    log(f"  memory: {steps} steps of hover.ssd, {default_signals} signals at every step")
    began = time.perf_counter()
    process = subprocess.Popen([sys.executable, "-m", "pyharness", "run", str(toml), "--out", str(out),
                                "--quiet"], cwd=ROOT, env=env, stdout=subprocess.DEVNULL,
                               stderr=subprocess.PIPE, text=True)
    stderr = process.stderr.read()  # the child exits only after its stderr is drained
    _, status, usage = os.wait4(process.pid, 0)
    elapsed = time.perf_counter() - began
    process.returncode = os.waitstatus_to_exitcode(status)
    peak = usage.ru_maxrss * 1024  # kilobytes on Linux
    metrics = json.loads((out / "metrics.json").read_text()) if (out / "metrics.json").exists() else {}
    csv = out / "results.csv"
    rows = steps + 1
    result = {
        "system": "hover.ssd", "steps": steps, "step_s": step, "recorded_signals": default_signals,
        "returncode": process.returncode, "stderr": stderr[-2000:],
        "peak_rss_bytes": peak, "peak_rss_gib": peak / GIB,
        "recorder_bytes": (steps + 2) * (default_signals + 1) * 8,
        "process_wall_s": elapsed, "simulate_wall_s": metrics.get("wall_time_s"),
        "results_csv_bytes": csv.stat().st_size if csv.exists() else None,
        "rows": rows,
        "all_variables": all_variables,
        "all_variables_recorder_gib": (steps + 2) * (all_variables + 1) * 8 / GIB,
    }
    if metrics.get("wall_time_s") is not None:
        # loading, the DataFrame and the CSV: everything but the simulation
        result["outside_simulation_s"] = elapsed - metrics["wall_time_s"]
    for p in out.glob("*"):
        p.unlink()
    return result
