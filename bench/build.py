"""FMU build times, and the whole path from a clean clone: build, run every scenario, report.

*Per FMU*: each block of exports.toml, and the first ``monolithic`` examples,
exported one at a time into a temporary directory, in this process, with the
three phases of :func:`fmuexport.export.export_fmu` timed apart: the front end
(parse, flatten, causalize: ``read_model``), code generation (``generate``) and
the C compiler plus zip (``write_fmu``).

*Clean clone*: ``modelica/``, ``exports.toml`` and ``scenarios/`` copied into a
temporary directory (what a fresh clone holds besides the code), then the two
commands ``make report`` runs there, each as its own process, with at most two
workers (the target has 2 cores):

1. ``python -m fmuexport build --systems-only`` (``make blocks``): the block FMUs
   and the generated systems the scenarios run, not the monolithic examples;
2. ``python -m reproduction`` (``make report`` without ``--sweep-samples``): every
   scenario and variant run fresh, full length, results written; the claims
   judged, the figures drawn, ``report/index.html`` written.  The robustness
   campaign that ``make report`` adds is hundreds of runs, not a paper scenario:
   ``bench/sweep.py`` times it apart.

Each is timed by the wall clock and by the CPU time of its process tree (user +
system, the compiler and the workers included): on a shared machine the wall
time depends on the other load, the CPU time much less.  Apart, and not part of
the target, ``python -m fmuexport build --force`` of everything exports.toml
declares (``make fmus``, which ``make all`` needs for ``make check``): the
monolithic examples' front end dominates it.
"""

from __future__ import annotations

import json
import os
import resource
import shutil
import subprocess
import sys
from pathlib import Path

from bench.common import EXPORTS, ROOT, SCENARIOS, Timer
from fmuexport.build import read_exports_all, system_blocks

__all__ = ["measure_clean_clone", "measure_per_fmu"]


def _blocks_and_examples():
    paths, declarations, systems = read_exports_all(EXPORTS)
    blocks = [d for d in declarations if ".Examples." not in d.class_name]
    examples = [d for d in declarations if ".Examples." in d.class_name]
    return paths, blocks, examples, systems


def measure_per_fmu(work: Path, monolithic: int = 1, log=print) -> dict:
    from fmuexport.backend.fmu import generate, write_fmu
    from fmuexport.export import read_model

    paths, blocks, examples, _ = _blocks_and_examples()
    chosen = blocks + examples[:monolithic]
    out = work / "per_fmu"
    result = {}
    for d in chosen:
        try:
            with Timer() as front:
                model = read_model(paths, d.class_name)
            with Timer() as code:
                generated = generate(model, d.name)
            with Timer() as compiled:
                write_fmu(generated, out / f"{d.name}.fmu")
        except Exception as error:  # noqa: BLE001 - a model being edited may not build
            result[d.name] = {"class": d.class_name, "error": f"{type(error).__name__}: {error}"}
            log(f"  build {d.name}: failed: {error}")
            continue
        total = front.seconds + code.seconds + compiled.seconds
        result[d.name] = {"class": d.class_name, "kind": "monolithic" if d in examples else "block",
                          "total_s": total, "front_end_s": front.seconds, "codegen_s": code.seconds,
                          "compile_zip_s": compiled.seconds,
                          "model_c_bytes": len(generated.files["sources/model.c"])}
        log(f"  build {d.name}: {total:.1f} s")
    skipped = [d.name for d in examples[monolithic:]]
    return {"fmus": result, "monolithic_not_measured": skipped,
            "note": "sequential, one process; make fmus builds them in parallel (one per core)"}


def _clone(directory: Path) -> Path:
    directory.mkdir(parents=True)
    shutil.copytree(ROOT / "modelica", directory / "modelica")
    shutil.copytree(SCENARIOS, directory / "scenarios")
    shutil.copy(EXPORTS, directory / "exports.toml")
    return directory


def _environment(clone: Path) -> dict:
    """This environment, with the repository's code importable from the clone, and caches (the
    compiled stepping core, matplotlib's fonts) empty as on a fresh machine."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), *filter(None, [env.get("PYTHONPATH")])])
    env["XDG_CACHE_HOME"] = str(clone / ".cache")
    env.pop("MPLCONFIGDIR", None)
    return env


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def _command(clone: Path, *args: str) -> tuple[subprocess.CompletedProcess, float, float]:
    """``python args`` in the clone: the process, its wall time and its tree's CPU time."""
    cpu = _children_cpu()
    with Timer() as timer:
        run = subprocess.run([sys.executable, *args], cwd=clone, capture_output=True, text=True,
                             env=_environment(clone))
    return run, timer.seconds, _children_cpu() - cpu


def _report(clone: Path, jobs: int) -> dict:
    """``make report``'s command in the clone: every scenario and variant run fresh, the claims
    judged, the figures and report/index.html written; and each run's own wall time."""
    run, wall, cpu = _command(clone, "-m", "reproduction", "--scenarios", "scenarios", "--results", "results",
                              "--out", "report", "--fmus", "fmus", "--jobs", str(jobs))
    walls = {}
    for metrics in sorted((clone / "results").glob("*/metrics.json")):
        walls[metrics.parent.name] = json.loads(metrics.read_text()).get("wall_time_s")
    simulated = sum(w for w in walls.values() if w)
    return {"wall_s": wall, "cpu_s": cpu, "returncode": run.returncode, "stderr": run.stderr[-2000:],
            "stdout_tail": run.stdout[-1500:], "runs": walls, "runs_simulating_s": simulated,
            "jobs": jobs, "report_written": (clone / "report" / "index.html").exists()}


def _minimal_build(clone: Path, jobs: int) -> dict:
    """``make blocks``'s command in the clone: the block FMUs and the systems."""
    _, declarations, systems = read_exports_all(clone / "exports.toml")
    run, wall, cpu = _command(clone, "-m", "fmuexport", "build", "--exports", "exports.toml", "--out", "fmus",
                              "--systems-only", "--jobs", str(jobs))
    built = sorted(p.name for p in (clone / "fmus").glob("*.fmu"))
    return {"wall_s": wall, "cpu_s": cpu, "returncode": run.returncode, "ok": run.returncode == 0,
            "fmus": len(system_blocks(declarations, systems)), "systems": len(systems), "built": built,
            "stderr": run.stderr[-2000:], "stdout_tail": run.stdout[-1500:]}


def measure_clean_clone(work: Path, jobs: int = 2, full: bool = True, log=print) -> dict:
    jobs = min(jobs, os.cpu_count() or 1)
    result: dict = {"jobs": jobs, "cpus": os.cpu_count()}
    clone = _clone(work / "clone_minimal")
    log("  clean clone: building the blocks and systems the scenarios need")
    result["minimal_build"] = _minimal_build(clone, jobs)
    log(f"  clean clone: built in {result['minimal_build']['wall_s']:.1f} s; python -m reproduction "
        "(every scenario and variant, claims, figures, report)")
    result["report"] = _report(clone, jobs)
    result["minimal_total_s"] = result["minimal_build"]["wall_s"] + result["report"]["wall_s"]
    result["minimal_total_cpu_s"] = result["minimal_build"]["cpu_s"] + result["report"]["cpu_s"]
    log(f"  clean clone: report in {result['report']['wall_s']:.1f} s")
    if full:
        clone = _clone(work / "clone_full")
        log("  clean clone: make fmus equivalent (every FMU of exports.toml, --force)")
        build, wall, cpu = _command(clone, "-m", "fmuexport", "build", "--exports", "exports.toml", "--out", "fmus",
                                    "--force", "--jobs", str(jobs))
        result["full_build"] = {"wall_s": wall, "cpu_s": cpu, "returncode": build.returncode,
                                "stderr": build.stderr[-2000:]}
        log(f"  clean clone: make fmus in {wall:.1f} s")
    return result
