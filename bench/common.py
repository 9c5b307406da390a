"""What every measurement needs: the paper scenarios, shortened; medians; the machine.

The machine is shared and noisy, so every number the benchmark judges by is a
median of repeated runs, and the comparisons are ratios of runs made one after
the other in the same repetition (harness, then libcosim, then the floor), so
that a slow patch of the machine slows both sides of a ratio alike.
"""

from __future__ import annotations

import os
import platform
import statistics
import time
from dataclasses import dataclass, replace
from pathlib import Path

from fmuexport.build import read_exports_all
from pyharness.scenario import Scenario, load_scenario

__all__ = ["ROOT", "PaperScenario", "Timer", "machine", "median", "paper_scenarios", "ratio",
           "shortened", "spread"]

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"
EXPORTS = ROOT / "exports.toml"
FMUS = ROOT / "fmus"


@dataclass(frozen=True)
class PaperScenario:
    """A scenario file, and the monolithic example FMU its system was generated from."""

    name: str
    scenario: Scenario
    monolithic: Path | None  # fmus/<Example>.fmu, the same closed loop as one FMU


def paper_scenarios(names: list[str] | None = None) -> list[PaperScenario]:
    """``scenarios/*.toml`` (or those ``names``), each with its monolithic example.

    exports.toml says which example each generated system comes from
    (``[[system]] name``/``example``), and which FMU that example is (``[[fmu]]``)."""
    _, declarations, systems = read_exports_all(EXPORTS)
    fmu_of_class = {d.class_name: d.name for d in declarations}
    example_of_system = {s.name: s.example for s in systems}
    result = []
    for path in sorted(SCENARIOS.glob("*.toml")):
        if names and path.stem not in names:
            continue
        scenario = load_scenario(path)
        example = example_of_system.get(Path(scenario.system).stem)
        fmu = FMUS / f"{fmu_of_class[example]}.fmu" if example in fmu_of_class else None
        result.append(PaperScenario(path.stem, scenario, fmu))
    return result


def shortened(scenario: Scenario, span: float, **run) -> Scenario:
    """``scenario`` from its start over ``span`` seconds, at its own step unless ``run`` says
    otherwise (``algorithm="jacobi"``, ``engine="python"``, ...)."""
    return replace(scenario, run=replace(scenario.run, stop_time=scenario.run.start_time + span, **run))


def median(values) -> float | None:
    values = [v for v in values if v is not None]
    return statistics.median(values) if values else None


def spread(values) -> dict:
    """Median, minimum and maximum of repeated measurements."""
    values = [v for v in values if v is not None]
    if not values:
        return {"median": None, "min": None, "max": None, "n": 0}
    return {"median": statistics.median(values), "min": min(values), "max": max(values), "n": len(values)}


def ratio(a: float | None, b: float | None) -> float | None:
    return a / b if a is not None and b else None


class Timer:
    """``with Timer() as t: ...``; ``t.seconds`` afterwards (wall clock)."""

    def __enter__(self) -> Timer:
        self.began = time.perf_counter()
        return self

    def __exit__(self, *exc) -> None:
        self.seconds = time.perf_counter() - self.began


def machine() -> dict:
    """What the numbers were measured on, and how busy it was (load averages)."""
    import fmpy
    import numpy

    info = {
        "cpus": os.cpu_count(),
        "platform": platform.platform(),
        "processor": platform.processor() or platform.machine(),
        "python": platform.python_version(),
        "fmpy": fmpy.__version__,
        "numpy": numpy.__version__,
        "load_average": list(os.getloadavg()),
        "date": time.strftime("%Y-%m-%dT%H:%M:%S%z"),
    }
    try:
        import libcosimpy  # noqa: F401
        from importlib.metadata import version

        info["libcosimpy"] = version("libcosimpy")
    except Exception:  # noqa: BLE001 - libcosim is optional for the bench
        info["libcosimpy"] = None
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                info["processor"] = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return info

