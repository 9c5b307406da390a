"""The paper scenarios, short spans at their own macro step, in the same run as libcosim.

Each repetition runs, one after the other on the same scenario span:

* the harness, compiled core, Gauss-Seidel (the scenario as written) and Jacobi
  (libcosim's scheme, so the like-for-like comparison);
* the harness, Python engine, Gauss-Seidel (the fallback without a C compiler);
* libcosim on the scenario's ``.ssp`` at the same step;
* the monolithic example FMU alone, with fmpy (``floor_fmpy``) and as a
  one-component system in the harness (``floor_core``).

Ratios are taken within a repetition (the runs seconds apart), then the median
over repetitions.
"""

from __future__ import annotations

from pathlib import Path

from bench.common import PaperScenario, median, ratio, shortened, spread
from bench.floor import floor_core, floor_fmpy
from bench.harness import run_harness
from bench.libcosim import available as libcosim_available
from bench.libcosim import package, run_libcosim

__all__ = ["measure_scenario"]

HARNESS_RUNS = {
    "compiled_gauss_seidel": {"engine": "compiled", "algorithm": "gauss-seidel"},
    "compiled_jacobi": {"engine": "compiled", "algorithm": "jacobi"},
    "python_gauss_seidel": {"engine": "python", "algorithm": "gauss-seidel"},
}


def measure_scenario(paper: PaperScenario, span: float, repeats: int, work: Path, log=print,
                     python_engine: bool = True) -> dict:
    base = paper.scenario
    step = base.run.step
    runs = {k: v for k, v in HARNESS_RUNS.items() if python_engine or v["engine"] != "python"}
    why_no_libcosim = libcosim_available()
    ssp = None
    if why_no_libcosim is None:
        ssp = package(shortened(base, span), work)
    samples: dict[str, list[dict]] = {k: [] for k in [*runs, "libcosim", "floor_fmpy", "floor_core"]}
    for r in range(repeats):
        for key, settings in runs.items():
            samples[key].append(run_harness(shortened(base, span, **settings)))
        if ssp is not None:
            samples["libcosim"].append(run_libcosim(ssp, step, span))
        if paper.monolithic is not None and paper.monolithic.exists():
            samples["floor_fmpy"].append(floor_fmpy(paper.monolithic, step, span))
            samples["floor_core"].append(floor_core(paper.monolithic, step, span,
                                                    base.record.interval, work))
        log(f"  {paper.name}: repeat {r + 1}/{repeats}")

    def per_repeat(f) -> dict:
        return spread([f(k) for k in range(repeats)])

    def wall(key: str, k: int) -> float | None:
        s = samples[key]
        return s[k]["wall_s"] if k < len(s) else None

    harness = {}
    for key in runs:
        s = samples[key]
        harness[key] = {
            "ok": all(x["ok"] for x in s),
            "wall_s": spread([x["wall_s"] for x in s]),
            "real_time_factor": spread([x["real_time_factor"] for x in s]),
            "us_per_step": spread([x["us_per_step"] for x in s]),
            "fmu_us_per_step": spread([x["fmu_us_per_step"] for x in s]),
            "overhead_us_per_fmu_step": spread([x["overhead_us_per_fmu_step"] for x in s]),
            "fmu_us_per_step_by_instance": {
                name: median([x["fmu_us_per_step_by_instance"][name] for x in s])
                for name in s[0]["fmu_us_per_step_by_instance"]},
            "speedup_vs_libcosim": per_repeat(lambda k, key=key: ratio(wall("libcosim", k), wall(key, k))),
            "wall_vs_floor_fmpy": per_repeat(lambda k, key=key: ratio(wall(key, k), wall("floor_fmpy", k))),
            "wall_vs_floor_core": per_repeat(lambda k, key=key: ratio(wall(key, k), wall("floor_core", k))),
        }
    first = samples[next(iter(runs))][0]
    result = {
        "span_s": span, "step_s": step, "steps": first["steps"], "fmus": first["fmus"],
        "algorithm_as_written": base.run.algorithm,
        "record_interval_s": base.record.interval,
        "harness": harness,
        "libcosim": ({"wall_s": spread([x["wall_s"] for x in samples["libcosim"]]),
                      "load_s": spread([x["load_s"] for x in samples["libcosim"]]),
                      "us_per_step": spread([x["us_per_step"] for x in samples["libcosim"]]),
                      "ok": all(x["ok"] for x in samples["libcosim"])}
                     if samples["libcosim"] else {"skipped": why_no_libcosim}),
        "floor": ({"fmu": paper.monolithic.name,
                   "fmpy_wall_s": spread([x["wall_s"] for x in samples["floor_fmpy"]]),
                   "fmpy_us_per_step": spread([x["us_per_step"] for x in samples["floor_fmpy"]]),
                   "core_wall_s": spread([x["wall_s"] for x in samples["floor_core"]]),
                   "core_fmu_us_per_step": spread([x["fmu_us_per_step"] for x in samples["floor_core"]])}
                  if samples["floor_fmpy"] else {"skipped": "no monolithic example FMU"}),
        # the closed loop's doStep time against the monolithic FMU's: the cost of splitting it up
        "split_fmu_time_vs_monolithic": ratio(
            median([x["fmu_us_per_step"] for x in samples[next(iter(runs))]]),
            median([x["fmu_us_per_step"] for x in samples["floor_core"]])) if samples["floor_core"] else None,
    }
    return result
