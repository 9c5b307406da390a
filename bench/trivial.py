"""Per-step cost of the master itself, on a system that computes almost nothing.

Two one-state integrator FMUs (``tests/models/ExporterTests/Integrator.mo``) in
feedback, a' = b and b' = -a, at a 1 ms macro step: the issue's "trivial
2-state FMU" as a system.  Per FMU and macro step, measured in the same run:

* a plain fmpy loop: ``FMU2Slave.setReal``, ``doStep``, ``getReal`` per FMU, in
  Python, values kept in a dict (what a hand-written master costs);
* the harness, Python engine and compiled core (Gauss-Seidel, recording every
  connection and output at every step);
* OSP libcosim on the same system as an ``.ssp``.
"""

from __future__ import annotations

import shutil
import tempfile
import time
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from bench.common import Timer, median, ratio, spread
from bench.harness import run_harness
from bench.libcosim import available as libcosim_available
from bench.libcosim import package, run_libcosim
from pyharness.scenario import Run, Scenario
from sspsystem.ssp import write_ssd
from sspsystem.system import Component, Connection, Connector, System

__all__ = ["measure_trivial"]

STEP = 1e-3
WIRES = [("a", "y", "b", "u"), ("b", "y", "a", "u")]
PARAMETERS = {"a": {"y0": 1.0}, "b": {"k": -1.0}}


def _system(integrator: Path, directory: Path) -> Path:
    io = {"u": Connector("u", "input", "Real", "1"), "y": Connector("y", "output", "Real", "1")}
    components = {n: Component(n, integrator, dict(io), dict(PARAMETERS[n])) for n in ("a", "b")}
    path = directory / "trivial.ssd"
    write_ssd(System("Trivial", components, [Connection(*w) for w in WIRES]), path)
    return path


def plain_fmpy(integrator: Path, steps: int) -> float:
    """Wall time of the plain fmpy loop over ``steps`` macro steps (Gauss-Seidel a, b)."""
    md = read_model_description(str(integrator))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    directory = extract(str(integrator), unzipdir=tempfile.mkdtemp(prefix="hexlow-bench-triv-"))
    slaves = {}
    try:
        for name in ("a", "b"):
            s = FMU2Slave(guid=md.guid, unzipDirectory=directory,
                          modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
            s.instantiate()
            s.setupExperiment(startTime=0.0)
            for key, value in PARAMETERS[name].items():
                s.setReal([vr[key]], [value])
            s.enterInitializationMode()
            s.exitInitializationMode()
            slaves[name] = s
        value = {n: slaves[n].getReal([vr["y"]])[0] for n in slaves}
        u, y = [vr["u"]], [vr["y"]]
        a, b = slaves["a"], slaves["b"]
        began = time.perf_counter()
        for n in range(steps):
            t = n * STEP
            a.setReal(u, [value["b"]])
            a.doStep(t, STEP)
            value["a"] = a.getReal(y)[0]
            b.setReal(u, [value["a"]])
            b.doStep(t, STEP)
            value["b"] = b.getReal(y)[0]
        wall = time.perf_counter() - began
        for s in slaves.values():
            s.terminate()
            s.freeInstance()
    finally:
        shutil.rmtree(directory, ignore_errors=True)
    return wall


def measure_trivial(work: Path, repeats: int, span: float = 10.0, log=print) -> dict:
    from fmuexport.export import export_fmu

    from bench.common import ROOT

    with Timer() as built:
        integrator = export_fmu([ROOT / "tests" / "models" / "ExporterTests"], "ExporterTests.Integrator",
                                work / "trivial")
    ssd = _system(integrator, work / "trivial")
    steps = round(span / STEP)
    runs: dict[str, list] = {"plain_fmpy": [], "python": [], "compiled": [], "libcosim": []}
    ssp = None
    why_no_libcosim = libcosim_available()
    for r in range(repeats):
        runs["plain_fmpy"].append(plain_fmpy(integrator, steps))
        for engine in ("python", "compiled"):
            scenario = Scenario(name="trivial", path=None, system=ssd,
                                run=Run(stop_time=span, step=STEP, engine=engine))
            runs[engine].append(run_harness(scenario)["wall_s"])
        if why_no_libcosim is None:
            if ssp is None:
                ssp = package(Scenario(name="trivial", path=None, system=ssd,
                                       run=Run(stop_time=span, step=STEP)), work / "trivial")
            runs["libcosim"].append(run_libcosim(ssp, STEP, span)["wall_s"])
        log(f"  trivial: repeat {r + 1}/{repeats}")
    per = {k: [w / (steps * 2) * 1e6 for w in v] for k, v in runs.items()}
    result = {
        "system": "two Integrator FMUs in feedback (2 states), 1 ms macro step",
        "steps": steps, "fmus": 2, "integrator_build_s": built.seconds,
        "us_per_fmu_step": {k: spread(v) for k, v in per.items()},
        "speedup_vs_libcosim": {k: ratio(median(per["libcosim"]), median(per[k]))
                                for k in ("plain_fmpy", "python", "compiled")},
        "libcosim": why_no_libcosim or "ok",
    }
    return result
