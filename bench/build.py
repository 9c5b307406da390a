"""FMU build times, and the whole path from a clean clone: build, run every scenario, report.

*Per FMU*: each block of exports.toml, and the first ``monolithic`` examples,
exported one at a time into a temporary directory, in this process, with the
three phases of :func:`fmuexport.export.export_fmu` timed apart: the front end
(parse, flatten, causalize: ``read_model``), code generation (``generate``) and
the C compiler plus zip (``write_fmu``).

*Clean clone*: ``modelica/``, ``exports.toml`` and ``scenarios/`` copied into a
temporary directory (what a fresh clone holds besides the code), then, the way
``make`` runs them, with at most two build workers (the target has 2 cores):

1. the build the scenarios need: the block FMUs and the generated systems
   (fmuexport's ``build_all`` and ``build_system``, not the monolithic examples);
2. ``python -m reproduction`` (what ``make report`` runs): every scenario and
   variant run fresh, full length, results written; the claims judged, the
   figures drawn, ``report/index.html`` written;
3. apart, ``python -m fmuexport build --force`` of everything exports.toml
   declares (what ``make fmus`` does on a clean clone), whose time replaces 1.
   in the second total.
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

from bench.common import EXPORTS, ROOT, SCENARIOS, Timer
from fmuexport.build import build_system, read_exports_all

__all__ = ["measure_clean_clone", "measure_per_fmu"]


def _blocks_and_examples():
    paths, declarations, systems = read_exports_all(EXPORTS)
    blocks = [d for d in declarations if ".Examples." not in d.class_name]
    examples = [d for d in declarations if ".Examples." in d.class_name]
    return paths, blocks, examples, systems


def measure_per_fmu(work: Path, monolithic: int = 1, log=print) -> dict:
    from fmuexport.export import generate, write_fmu
    from fmuexport.frontend import read_model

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


def _environment() -> dict:
    """This environment, with the repository's code importable from the clone."""
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), *filter(None, [env.get("PYTHONPATH")])])
    return env


def _report(clone: Path) -> dict:
    """``make report``'s command in the clone: every scenario and variant run fresh, the claims
    judged, the figures and report/index.html written; and each run's own wall time."""
    with Timer() as timer:
        run = subprocess.run([sys.executable, "-m", "reproduction", "--scenarios", "scenarios",
                              "--results", "results", "--out", "report", "--fmus", "fmus"],
                             cwd=clone, capture_output=True, text=True, env=_environment())
    walls = {}
    for metrics in sorted((clone / "results").glob("*/metrics.json")):
        walls[metrics.parent.name] = json.loads(metrics.read_text()).get("wall_time_s")
    simulated = sum(w for w in walls.values() if w)
    return {"wall_s": timer.seconds, "returncode": run.returncode, "stderr": run.stderr[-2000:],
            "stdout_tail": run.stdout[-1500:], "runs": walls, "runs_simulating_s": simulated,
            "outside_simulation_s": timer.seconds - simulated,
            "report_written": (clone / "report" / "index.html").exists()}


def _minimal_build(clone: Path, jobs: int) -> dict:
    """The block FMUs and the systems, in this process (fmuexport's own functions)."""
    from fmuexport.build import build_all

    paths, declarations, systems = read_exports_all(clone / "exports.toml")
    blocks = [d.name for d in declarations if ".Examples." not in d.class_name]
    out = clone / "fmus"
    with Timer() as timer:
        results = build_all(clone / "exports.toml", out, only=blocks, force=True, log=lambda _: None,
                            jobs=jobs)
        fmus = {r.name: r.path for r in results if r.action != "failed"}
        for s in systems:
            results.append(build_system(paths, s, fmus, out))
    return {"wall_s": timer.seconds, "fmus": len(blocks), "systems": len(systems),
            "ok": all(r.action != "failed" for r in results),
            "failed": [f"{r.name}: {r.message}" for r in results if r.action == "failed"]}


def measure_clean_clone(work: Path, jobs: int = 2, full: bool = True, log=print) -> dict:
    jobs = min(jobs, os.cpu_count() or 1)
    result: dict = {"jobs": jobs, "cpus": os.cpu_count()}
    clone = _clone(work / "clone_minimal")
    log("  clean clone: building the blocks and systems the scenarios need")
    result["minimal_build"] = _minimal_build(clone, jobs)
    log(f"  clean clone: built in {result['minimal_build']['wall_s']:.1f} s; python -m reproduction "
        "(every scenario and variant, claims, figures, report)")
    result["report"] = _report(clone)
    result["minimal_total_s"] = result["minimal_build"]["wall_s"] + result["report"]["wall_s"]
    log(f"  clean clone: report in {result['report']['wall_s']:.1f} s")
    if full:
        clone = _clone(work / "clone_full")
        log("  clean clone: make fmus equivalent (every FMU of exports.toml, --force)")
        with Timer() as timer:
            build = subprocess.run([sys.executable, "-m", "fmuexport", "build", "--exports", "exports.toml",
                                    "--out", "fmus", "--force", "--jobs", str(jobs)],
                                   cwd=clone, capture_output=True, text=True, env=_environment())
        result["full_build"] = {"wall_s": timer.seconds, "returncode": build.returncode,
                                "stderr": build.stderr[-2000:]}
        result["full_total_s"] = timer.seconds + result["report"]["wall_s"]
        log(f"  clean clone: make fmus in {timer.seconds:.1f} s")
    return result
