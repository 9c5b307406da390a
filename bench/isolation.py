"""The cost of running a scenario in its own process (``run --isolate``, issue 16).

``python -m pyharness run SCENARIO --out D`` and the same with ``--isolate`` are timed one
after the other in each repetition, as whole commands (the interpreter's start and the
import of the harness are in both), on Case 2 over its whole 32 s and over its first 2 s
(where the fixed cost of the child, one more interpreter and one more load of the FMUs,
weighs most).  The ratio isolated / in-process is taken per repetition, then the median.
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

from bench.common import ROOT, median, spread

__all__ = ["measure_isolation"]

SCENARIO = ROOT / "scenarios" / "case2_landing.toml"


def _wall(arguments: list[str]) -> float:
    began = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "pyharness", "run", *arguments], cwd=ROOT,
                          capture_output=True, text=True)
    wall = time.perf_counter() - began
    # 4: the scenario's [checks] failed, as they must on a shortened landing; the run itself completed
    if done.returncode not in (0, 4):
        raise RuntimeError(f"pyharness run {' '.join(arguments)} exited {done.returncode}: {done.stderr[-500:]}")
    return wall


def measure_isolation(work: Path, repeats: int, spans=(None, 2.0), log=print) -> dict:
    result = {}
    for span in spans:
        label = "whole" if span is None else f"{span:g}s"
        extra = [] if span is None else ["--set", f"run.stop_time={span!r}"]
        plain, isolated, ratios = [], [], []
        for k in range(repeats):
            a = _wall([str(SCENARIO), "--out", str(work / f"isolation-{label}-{k}-a"), "--quiet", *extra])
            b = _wall([str(SCENARIO), "--out", str(work / f"isolation-{label}-{k}-b"), "--quiet", "--isolate",
                       *extra])
            plain.append(a)
            isolated.append(b)
            ratios.append(b / a)
        result[label] = {"in_process_s": spread(plain), "isolated_s": spread(isolated),
                         "ratio_median": median(ratios)}
        log(f"  case2_landing {label}: in process {median(plain):.2f} s, isolated {median(isolated):.2f} s "
            f"({median(ratios):.2f}x)")
    return result
