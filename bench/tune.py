"""The tuning's cost: ``pyharness tune`` for each controller at a small budget, extrapolated.

Issue 15 asks that tuning every controller (for both vehicles) at the default budget take under
30 minutes on 2 cores.  A full tuning is ``controllers x budget`` evaluations of ``samples`` runs
of the ``[tune]`` horizon each, so each controller of the registry is tuned here at a small
``budget`` (Case 2's ``[tune]`` samples and horizon, a fresh local cluster as ``make tune`` has),
each evaluation's end timestamped: the time per evaluation is the median gap between consecutive
evaluations (the first one also pays the cluster's start, measured apart).  The full time is
*extrapolated*: the sum over the controllers of ``start + budget x per evaluation`` at the
scenario's default budget; per vehicle, so twice that once there are two vehicles.  The first
evaluations are near the hand-set gains; candidates that crash end early and cost less, so the
extrapolation is of the search's start, not a bound.  Nelder-Mead
evaluates one candidate at a time, so an evaluation runs ``samples`` runs in parallel, at most.

What the shipped gains' tuning took is *measured*: ``tuned/<scenario>/<controller>/tuned.json``
(what ``make tune`` wrote when the gains were shipped) keeps each search's wall time, evaluations
and whether its compass converged (:func:`recorded_tuning`); that is the figure the target judges.
"""

from __future__ import annotations

import statistics
import time
from dataclasses import replace
from pathlib import Path

from bench.common import SCENARIOS
from pyharness.scenario import load_scenario

__all__ = ["measure_tune", "recorded_tuning"]


def _one(scenario, controller: str, budget: int, samples: int, work: Path) -> dict:
    from pyharness.tune import tune

    ends: list[float] = []
    began = time.perf_counter()
    result = tune(scenario, controller, samples, None, budget, work / f"tune-{controller}",
                  log=lambda _: ends.append(time.perf_counter()))
    wall = time.perf_counter() - began
    gaps = [b - a for a, b in zip(ends, ends[1:])]
    per_evaluation = statistics.median(gaps) if gaps else wall
    return {"evaluations": len(ends), "wall_s": wall, "per_evaluation_s": per_evaluation,
            "cluster_start_s": max(0.0, (ends[0] - began) - per_evaluation) if ends else 0.0,
            "horizon_s": result["horizon"]}


def recorded_tuning(root: Path) -> dict | None:
    """The tuning the shipped gains came from (``root/tuned``): per scenario and controller, and the sum."""
    from pyharness.tune import read_result

    runs = {}
    for path in sorted((Path(root) / "tuned").glob("*/*/tuned.json")):
        held = read_result(path.parent, "wall_time_s")
        runs[f"{path.parent.parent.name}/{path.parent.name}"] = {
            k: held.get(k) for k in ("wall_time_s", "evaluations", "budget", "samples", "converged", "cost",
                                     "start_cost")}
    if not runs:
        return None
    return {"runs": runs, "all_s": sum(r["wall_time_s"] for r in runs.values()),
            "vehicles": len({k.split("/")[0] for k in runs})}


def measure_tune(work: Path, budget: int = 3, samples: int | None = None, horizon: float | None = None,
                 log=print) -> dict:
    scenario = load_scenario(SCENARIOS / "case2_landing.toml")
    if horizon is not None:
        scenario = replace(scenario, tune={**scenario.tune, "horizon": horizon})
    default_budget = int(scenario.tune.get("budget", 40))
    samples = samples or int(scenario.tune.get("samples", 4))
    per = {}
    for controller in scenario.controller.fmus:
        m = _one(scenario, controller, budget, samples, work)
        m["extrapolated_s"] = m["cluster_start_s"] + default_budget * m["per_evaluation_s"]
        per[controller] = m
        log(f"  tune {controller}: {m['evaluations']} evaluations of {samples} runs of {m['horizon_s']:g} s in "
            f"{m['wall_s']:.1f} s ({m['per_evaluation_s']:.1f} s each, start {m['cluster_start_s']:.1f} s); at the "
            f"default budget {default_budget}: {m['extrapolated_s'] / 60:.1f} min (extrapolated)")
    full = sum(m["extrapolated_s"] for m in per.values())
    return {"scenario": "case2_landing", "budget": budget, "samples": samples,
            "horizon_s": next(iter(per.values()))["horizon_s"], "default_budget": default_budget,
            "controllers": per, "extrapolated_all_controllers_s": full}
