"""The runs the reproduction needs, all declared in ``scenarios/*.toml``.

Every scenario runs as declared and once per variant in its ``[variants]``.  The
study of tracking error against macro step reruns ``hover_disturbed`` at the steps
of :data:`MACRO_STEPS`, the only run parameters that live here.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from pyharness.runner import run_scenario
from pyharness.scenario import Scenario, load_scenario

__all__ = ["MACRO_STEPS", "Run", "run_all"]

#: Macro steps of the study of tracking error against step size (on hover_disturbed).
MACRO_STEPS = (1e-3, 5e-4, 2.5e-4, 1e-4, 5e-5)
STEP_STUDY = "hover_disturbed"


@dataclass
class Run:
    key: str  # "case2_landing" or "case2_landing.pid"
    scenario: Scenario
    frame: pd.DataFrame
    metrics: dict
    ok: bool
    error: str | None


def _scenarios(directory: Path) -> list[Scenario]:
    return [load_scenario(p) for p in sorted(directory.glob("*.toml"))]


def run_all(scenarios: Path, out: Path, only: list[str] | None = None, log=print) -> dict[str, Run]:
    """Run every scenario and variant (and the macro-step study) into ``out/<key>/``."""
    runs: dict[str, Run] = {}
    plan: list[tuple[str, Scenario]] = []
    for scenario in _scenarios(scenarios):
        plan.append((scenario.name, scenario))
        plan += [(f"{scenario.name}.{v}", scenario.variant(v)) for v in scenario.variants]
        if scenario.name == STEP_STUDY:
            plan += [(f"{scenario.name}.h{h:g}", scenario.with_overrides([f"run.step={h!r}"]))
                     for h in MACRO_STEPS]
    for key, scenario in plan:
        if only and key.split(".")[0] not in only:
            continue
        result = run_scenario(scenario, out / key)
        log(f"{result.status:>9}  {key:<34} {result.metrics['wall_time_s']:6.1f} s")
        runs[key] = Run(key, scenario, result.frame, result.metrics, result.ok, result.error)
    return runs
