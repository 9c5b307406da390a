"""Write the cross-check references of every FMU: ``<Name>_ref.csv``, ``<Name>_ref.opt``, ``<Name>_in.csv``.

    .venv/bin/python -m tests.make_references [--out tests/references] [--only NAME ...]
    make references          # the same, then copies them next to the FMUs in fmus/

Layout of the FMI cross-check rules (github.com/modelica/fmi-cross-check):

- ``<Name>_ref.opt``: ``StartTime``, ``StopTime``, ``StepSize`` (the communication step of a
  Co-Simulation run) and ``RelTol`` (unused by the fixed-step FMUs, written for the layout);
- ``<Name>_in.csv``: for an FMU with inputs, ``time`` and one column per input, interpolated
  linearly between rows (fmpy's ``simulate_fmu`` does exactly that);
- ``<Name>_ref.csv``: ``time`` and the listed signals: every output of a block, the plant's
  position and attitude and the controller's commands of a closed-loop example (those have no
  outputs).

Each reference spans its whole experiment: a closed-loop example its DefaultExperiment
(StartTime to StopTime), a block the scenario whose inputs drive it (INPUT_SOURCES: the take-off
of case 1, 20 s, where the plant leaves the ground, the planner passes the close-to-ground band
and the vehicle flies to its waypoints); the inputs are sampled every 10 ms.  They are written at
RelTol 1e-8, two orders below the FMUs' default, so that they are a reference for a run at the
default tolerance too (the Co-Simulation solver is error-controlled).  They are fresh runs of the
FMUs as built; regenerate them when the library changes on purpose (tests/test_references.py
says when they no longer match).
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
from fmpy import read_model_description, simulate_fmu
from fmpy.util import read_csv, write_csv

ROOT = Path(__file__).resolve().parents[1]
REFERENCES = ROOT / "tests" / "references"

__all__ = ["INPUT_SOURCES", "REFERENCES", "experiment", "real_inputs", "reference_signals", "run_reference",
           "write_references"]

#: reported every 10 ms; the FMUs' error-controlled solver at RelTol 1e-8 inside each step
STEP, REL_TOL = 1e-2, 1e-8
INPUT_INTERVAL = 0.01
#: the scenario whose span a block's reference covers (its inputs' source, INPUT_SOURCES)
BLOCK_SCENARIO = "case1_takeoff"
#: FMU with inputs -> (scenario, controller choice, component) whose inputs drive it
INPUT_SOURCES = {
    "Hexacopter": ("case1_takeoff", "smc", "plant"),
    "CGPlanner": ("case1_takeoff", "smc", "planner"),
    "SMC": ("case1_takeoff", "smc", "ctrl"),
    "PID": ("case1_takeoff", "pid", "ctrl"),
    "FLC": ("case1_takeoff", "flc", "ctrl"),
}
#: what the reference of a closed-loop example (no outputs) lists
EXAMPLE_SIGNALS = ("plant.x", "plant.y", "plant.z", "plant.phi", "plant.theta", "plant.psi",
                   "ctrl.U1", "ctrl.U2", "ctrl.U3", "ctrl.U4")


def write_options(path: Path, options: dict[str, float]) -> None:
    """``_ref.opt`` as fmpy.util.read_ref_opt_file (and the cross-check tools) read it."""
    path.write_text("".join(f"{key}, {options[key]!r}\n" for key in ("StartTime", "StopTime", "StepSize", "RelTol")))


def reference_signals(fmu: Path) -> list[str]:
    md = read_model_description(str(fmu))
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    if outputs:
        return outputs
    names = {v.name for v in md.modelVariables}
    return [s for s in EXAMPLE_SIGNALS if s in names]


def real_inputs(fmu: Path) -> list[str]:
    md = read_model_description(str(fmu))
    return [v.name for v in md.modelVariables if v.causality == "input" and v.type == "Real"]


def run_reference(fmu: Path, options: dict[str, float], inputs: np.ndarray | None,
                  signals: list[str]) -> np.ndarray:
    """A fresh Co-Simulation run as the cross-check rules prescribe: fmpy, the .opt settings,
    the input file; Booleans as 0/1 (the cross-check CSV is numeric)."""
    result = simulate_fmu(str(fmu), validate=False, fmi_type="CoSimulation",
                          start_time=options["StartTime"], stop_time=options["StopTime"],
                          output_interval=options["StepSize"], relative_tolerance=options["RelTol"],
                          input=inputs, output=signals)
    numeric = np.zeros(len(result), dtype=[(n, np.float64) for n in result.dtype.names])
    for n in result.dtype.names:
        numeric[n] = result[n]
    return numeric


def _scenario(name: str):
    from pyharness.scenario import load_scenario

    return load_scenario(ROOT / "scenarios" / f"{name}.toml")


def experiment(name: str, fmu: Path) -> tuple[float, float]:
    """(start, stop) of the reference: a closed-loop example's DefaultExperiment (the examples
    carry an ``experiment`` annotation with an Interval; the blocks carry none, their
    DefaultExperiment is the exporter's 0-1 s), else the span of the scenario that drives the block."""
    default = read_model_description(str(fmu)).defaultExperiment
    if default is not None and default.stepSize is not None:
        return float(default.startTime or 0.0), float(default.stopTime)
    run = _scenario(INPUT_SOURCES.get(name, (BLOCK_SCENARIO,))[0]).run
    return run.start_time, run.stop_time


def _recorded_inputs(name: str, fmu: Path, start: float, stop: float) -> np.ndarray:
    from pyharness.runner import run_scenario
    from pyharness.scenario import Record

    if name not in INPUT_SOURCES:
        raise SystemExit(f"{name} has inputs but no entry in INPUT_SOURCES ({__file__})")
    scenario_name, choice, component = INPUT_SOURCES[name]
    scenario = _scenario(scenario_name)
    inputs = real_inputs(fmu)
    patterns = tuple(f"{component}.{n}".replace("[", "[[]") for n in inputs)
    scenario = replace(scenario, run=replace(scenario.run, start_time=start, stop_time=stop),
                       controller=replace(scenario.controller, choice=choice),
                       record=Record(patterns, INPUT_INTERVAL), errors={}, checks={})
    result = run_scenario(scenario)
    if not result.ok:
        raise SystemExit(f"{scenario_name} ({choice}) failed: {result.error}")
    frame = result.frame
    table = np.zeros(len(frame), dtype=[("time", np.float64)] + [(n, np.float64) for n in inputs])
    table["time"] = frame["time"].to_numpy()
    for n in inputs:
        table[n] = frame[f"{component}.{n}"].to_numpy()
    return table


def write_references(name: str, fmu: Path, out: Path) -> list[Path]:
    out.mkdir(parents=True, exist_ok=True)
    start, stop = experiment(name, fmu)
    options = {"StartTime": start, "StopTime": stop, "StepSize": STEP, "RelTol": REL_TOL}
    written = [out / f"{name}_ref.opt", out / f"{name}_ref.csv"]
    write_options(written[0], options)
    inputs = None
    if real_inputs(fmu):
        written.append(out / f"{name}_in.csv")
        write_csv(written[-1], _recorded_inputs(name, fmu, start, stop))
        inputs = read_csv(written[-1])   # run from the file as written, as a fresh run will
    else:
        (out / f"{name}_in.csv").unlink(missing_ok=True)
    result = run_reference(fmu, options, inputs, reference_signals(fmu))
    write_csv(written[1], result)
    return written


def main(argv: list[str] | None = None) -> int:
    from fmuexport.build import read_exports_all

    parser = argparse.ArgumentParser(prog="python -m tests.make_references", description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=REFERENCES)
    parser.add_argument("--fmus", type=Path, default=ROOT / "fmus")
    parser.add_argument("--only", nargs="*", help="only these FMU names")
    args = parser.parse_args(argv)
    _, declarations, _ = read_exports_all(ROOT / "exports.toml")
    for d in declarations:
        if args.only and d.name not in args.only:
            continue
        fmu = args.fmus / f"{d.name}.fmu"
        if not fmu.exists():
            print(f"error: {fmu}: no such FMU (run make fmus)", file=sys.stderr)
            return 2
        for path in write_references(d.name, fmu, args.out):
            print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
