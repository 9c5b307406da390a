"""The README's main job from a fresh clone: ``make all``, timed, with each of its steps.

The clone is ``git clone`` of the committed tree (nothing of the working copy's ``fmus/``,
``.venv`` or caches), and ``make all`` runs in it as a user runs it: ``make setup`` creates its
own ``.venv`` from ``requirements.txt`` (pip's download cache is the user's, as on any machine
that has installed a package before), builds every FMU, checks them, packages the scenarios and
writes the report with the default campaign.  The target: under 5 minutes of wall time on 2 cores.
The steps of ``make all`` (``all: check ssp report``, after ``setup`` and ``fmus``) are run one after
the other in the clone, each timed; their sum is the main job's time.  Each step's CPU time (user +
system, of every process it started) is recorded too: on a loaded machine the wall time says little,
and CPU time / 2 is what the step needs of 2 idle cores at best.
"""

from __future__ import annotations

import os
import resource
import shutil
import subprocess
from pathlib import Path

from bench.common import ROOT, Timer

__all__ = ["STEPS", "measure_main_job"]

#: what ``make all`` runs, in its order (``all: check ssp report``; check needs fmus, fmus setup)
STEPS = ("setup", "fmus", "check", "ssp", "report")


def measure_main_job(work: Path, log=print) -> dict:
    clone = work / "clone_main_job"
    if clone.exists():
        shutil.rmtree(clone)
    subprocess.run(["git", "clone", "--quiet", str(ROOT), str(clone)], check=True)
    env = {k: v for k, v in os.environ.items() if not k.startswith(("VIRTUAL_ENV", "PYTHONPATH"))}
    env["XDG_CACHE_HOME"] = str(clone / ".cache")
    steps, total, cpu = {}, 0.0, 0.0
    for step in STEPS:
        before = _children_cpu_s()
        with Timer() as timer:
            done = subprocess.run(["make", step], cwd=clone, capture_output=True, text=True, env=env)
        step_cpu = _children_cpu_s() - before
        steps[step] = {"wall_s": timer.seconds, "cpu_s": step_cpu, "returncode": done.returncode}
        total += timer.seconds
        cpu += step_cpu
        log(f"  make {step}: {timer.seconds:.1f} s, CPU {step_cpu:.1f} s"
            + ("" if done.returncode == 0 else f" (FAILED {done.returncode})"))
        if done.returncode != 0:
            steps[step]["stderr"] = done.stderr[-2000:]
            break
    ok = all(s["returncode"] == 0 for s in steps.values()) and len(steps) == len(STEPS)
    return {"wall_s": total, "cpu_s": cpu, "steps": steps, "ok": ok,
            "report_written": (clone / "report" / "index.html").exists(), "cpus": os.cpu_count()}


def _children_cpu_s() -> float:
    """User + system CPU seconds of every finished child process (make waits for its own)."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime
