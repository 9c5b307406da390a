"""``python -m bench``: measure, write ``bench/results.json``, print the table and the targets.

    python -m bench [--quick] [--span S] [--repeats N] [--only SCENARIO ...]
                    [--skip trivial default-experiment closed-loop isolation build clean make-fmus main-job
                            memory sweep tune front-end]
                    [--monolithic N] [--out FILE]

(``--scenarios NAME ...`` and ``--skip a,b`` are the old spellings of ``--only`` and ``--skip a b``:
accepted with a note until the next release; ``--scenarios`` is a directory in the other CLIs.)

``--quick`` is a smoke run (short spans, one repetition, no clean clone, no
monolithic build, a 60 000-step memory run): the numbers are not the
benchmark's.  Exit code 0 whether or not the targets are met (they are
reported); 1 if a measurement itself failed.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

from bench.common import ROOT, machine, paper_scenarios
from bench.targets import judge, table
from pyharness.cli import DeprecatedAlias

__all__ = ["main"]

SECTIONS = ("trivial", "default-experiment", "closed-loop", "isolation", "build", "clean", "make-fmus", "main-job",
            "memory", "sweep", "tune", "front-end")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m bench", description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a smoke run, not the benchmark")
    parser.add_argument("--span", type=float, help="seconds of each scenario (default 2)")
    parser.add_argument("--repeats", type=int, help="repetitions (default 5)")
    parser.add_argument("--only", nargs="+", metavar="SCENARIO", help="only these scenarios (names)")
    parser.add_argument("--scenarios", dest="only", nargs="+", action=DeprecatedAlias, instead="--only")
    parser.add_argument("--skip", nargs="+", default=[], metavar="SECTION",
                        help=f"sections to leave out: {', '.join(SECTIONS)}")
    parser.add_argument("--monolithic", type=int, help="monolithic examples whose build is timed (default 1)")
    parser.add_argument("--memory-steps", type=int, help="steps of the memory run (default 600000)")
    parser.add_argument("--out", type=Path, default=ROOT / "bench" / "results.json")
    args = parser.parse_args(argv)
    if any("," in s for s in args.skip):
        print("note: --skip a,b is deprecated, write --skip a b (the old spelling goes in the next release)",
              file=sys.stderr)
    skip = {s.strip() for item in args.skip for s in item.split(",") if s.strip()}
    unknown = skip - set(SECTIONS)
    if unknown:
        parser.error(f"--skip: unknown section {sorted(unknown)[0]!r} (sections: {', '.join(SECTIONS)})")
    quick = args.quick
    span = args.span or (0.2 if quick else 2.0)
    repeats = args.repeats or (1 if quick else 5)
    monolithic = args.monolithic if args.monolithic is not None else (0 if quick else 1)
    memory_steps = args.memory_steps or (60_000 if quick else 600_000)
    if quick:
        skip.update({"clean", "main-job"})

    def log(text: str) -> None:
        print(text, file=sys.stderr, flush=True)

    results: dict = {"machine": machine(),
                     "settings": {"span_s": span, "repeats": repeats, "quick": quick, "skipped": sorted(skip),
                                  "memory_steps": memory_steps}}
    failures = []
    began = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="hexlow-bench-") as directory:
        work = Path(directory)
        if "trivial" not in skip:
            from bench.trivial import measure_trivial

            log("trivial system")
            results["trivial"] = _guard(failures, "trivial", lambda: measure_trivial(work, repeats, log=log))
        if "default-experiment" not in skip:
            from bench.default_experiment import measure_default_experiments

            log("closed-loop FMUs in CS at their DefaultExperiment (issue 13)")
            results["default_experiment"] = _guard(failures, "default experiment", lambda: measure_default_experiments(
                ROOT / "fmus", 2.0 if quick else None, log=log))
        if "closed-loop" not in skip:
            from bench.closed_loop import measure_scenario

            results["scenarios"] = {}
            for paper in paper_scenarios(args.only):
                log(f"scenario {paper.name}")
                r = _guard(failures, paper.name, lambda p=paper: measure_scenario(p, span, repeats, work, log=log))
                if r is not None:
                    results["scenarios"][paper.name] = r
        if "isolation" not in skip:
            from bench.isolation import measure_isolation

            log("a run in its own process (--isolate) against one in process")
            results["isolation"] = _guard(failures, "isolation", lambda: measure_isolation(
                work, min(repeats, 3), spans=(2.0,) if quick else (None, 2.0), log=log))
        if "build" not in skip:
            from bench.build import measure_per_fmu

            log("build time per FMU")
            results["build"] = _guard(failures, "build", lambda: measure_per_fmu(work, monolithic, log=log))
        if "clean" not in skip:
            from bench.build import measure_clean_clone

            log("clean clone: make report (build, run every scenario, report), then make fmus apart")
            results["clean_clone"] = _guard(failures, "clean clone", lambda: measure_clean_clone(
                work, full="make-fmus" not in skip, log=log))
        if "front-end" not in skip:
            from bench.front_end import measure_front_end

            log("the front end: the MSL parsed, then read from the parse cache; a connect() chain")
            results["front_end"] = _guard(failures, "front end", lambda: measure_front_end(
                work, repeats=1 if quick else 3, log=log))
        if "main-job" not in skip:
            from bench.main_job import measure_main_job

            log("the main job from a fresh clone: make all")
            results["main_job"] = _guard(failures, "main job", lambda: measure_main_job(work, log=log))
        if "memory" not in skip:
            from bench.memory import measure_memory

            log("memory")
            results["memory"] = _guard(failures, "memory",
                                       lambda: measure_memory(work, steps=memory_steps, log=log))
        if "sweep" not in skip:
            from bench.sweep import measure_sweep

            log("campaign on 1 and 2 local dask workers")
            results["sweep"] = _guard(failures, "sweep", lambda: measure_sweep(
                work, samples=2 if quick else 4, span=0.5 if quick else 8.0, repeats=min(repeats, 3), log=log))
        if "tune" not in skip:
            from bench.tune import measure_tune, recorded_tuning

            results["tune_recorded"] = recorded_tuning(ROOT)

            log("pyharness tune: each controller at a small budget, extrapolated to the default budget")
            results["tune"] = _guard(failures, "tune", lambda: measure_tune(
                work, budget=2 if quick else 3, samples=1 if quick else None, horizon=0.5 if quick else None,
                log=log))
    results = {k: v for k, v in results.items() if v is not None}
    results["machine"]["load_average_at_end"] = list(__import__("os").getloadavg())
    results["bench_wall_s"] = time.perf_counter() - began
    results["targets"] = judge(results)
    results["failures"] = failures
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(results, indent=2) + "\n")
    print(table(results))
    print(f"\nwritten: {args.out}  ({results['bench_wall_s']:.0f} s)")
    for f in failures:
        print(f"measurement failed: {f}", file=sys.stderr)
    return 1 if failures else 0


def _guard(failures: list[str], what: str, measure):
    try:
        return measure()
    except Exception as error:  # noqa: BLE001 - one failed measurement must not lose the others
        import traceback

        failures.append(f"{what}: {type(error).__name__}: {error}")
        traceback.print_exc()
        return None
