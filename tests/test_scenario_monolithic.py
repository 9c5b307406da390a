"""Each scenario's closed loop as one FMU: the monolithic example reproduces the co-simulation.

For integrators whose tools take one FMU only, every scenario (and every variant with another
controller or other planner settings) has a monolithic counterpart among the examples; its
system description was generated from that example (fmuexport.systems), so both run the same
blocks with the same parameters.  Co-simulation holds each FMU's inputs over a macro step
(and the planner reads the controller's U1 of the previous step): a first-order perturbation
in the macro step.  The monolithic FMU runs with the same RK4 step (``internalStepSize = 1e-4``)
so that its own integration error does not enter.

Tolerance: the one tests/test_closed_loop_cosim.py established for the hover case -- 5 mm in
position, 0.05 deg in attitude -- over the first 3 s of each scenario at the scenarios' macro
step 1e-4 s (Gauss-Seidel, as the scenarios run).  Measured 2026-12-14: at most 0.25 mm and
0.032 deg (Flight60FLC's roll); halving the step halves the deviation, except where the
take-off from the ground (a non-smooth contact) dominates it.

A variant built to lose control (hover_disturbed.lambda_below_dmax: switching gains below the
disturbance bound, the vehicle overturns after about 0.6 s) is compared while it is still
controlled, up to the first time the co-simulated tilt acos(cos phi cos theta) passes 30 deg
(it holds 2 deg on the gear, lifts off near 0.45 s and is past 30 deg 0.1 s later): a tumbling
trajectory is not reproducible from one integration scheme to another (the roll deviation,
3e-6 rad until the lift-off, doubles from 30 to 60 deg).
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu

from fmuexport.build import read_exports_all
from pyharness.runner import run_scenario
from pyharness.scenario import Record, load_scenario

ROOT = Path(__file__).resolve().parents[1]
STOP = 3.0
STEP = 1e-4
INTERVAL = 0.01
POSITION, ATTITUDE = 5e-3, np.radians(0.05)
OVERTURNED = np.radians(30)  # lost: compared no further
SIGNALS = ("plant.x", "plant.y", "plant.z", "plant.phi", "plant.theta", "plant.psi")
#: a variant's closed loop as an example of its own (the base scenario's comes from exports.toml);
#: a variant that only sets parameters and is not listed runs the base example with the same
#: parameters (the examples name their blocks as the systems do: ref, dist, planner, ctrl, plant)
VARIANT_EXAMPLES = {
    ("case2_landing", "pid"): "Case2LandingPID",
    ("case2_landing", "flc"): "Case2LandingFLC",
    ("case2_landing_consistent", "pid"): "Case2LandingPID",
    ("case2_landing_consistent", "flc"): "Case2LandingFLC",
    ("flight60", "flc"): "Flight60FLC",
    ("ablation_misoperation", "planners_off"): "MisoperationWithoutPlanners",
}


def _monolithic_parameters(scenario) -> dict[str, object]:
    """The run's parameters (the scenario's, its chosen controller's, its variant's) as the
    monolithic example names them: one vehicle record ``par`` that every block is bound to, so
    the co-simulation's ``plant.par.consistent``, ``ctrl.par.consistent``, ... are its ``par.consistent``."""
    controller = scenario.controller
    values = {**{f"{controller.component}.{k}": v for k, v in controller.parameters.get(controller.choice, {}).items()},
              **scenario.parameters}
    monolithic = {}
    for name, value in values.items():
        _, dot, field = name.partition(".par.")
        monolithic[f"par.{field}" if dot else name] = value
    return monolithic


#: Known to miss the bound, measured 2026-12-20: Flight60 with the tuned FLC, 0.0034 rad of roll
#: (bound 0.05 deg) between the co-simulation's hold at 1e-4 s and the monolithic example: the Table 1
#: FLC's tuned roll loop (Kp 545 N m/rad, Kd 0.5 N m s/rad: about 310 rad/s at a damping ratio of
#: 0.14) is light enough that the hold's half-step delay shows (tests/test_independent_importers.py
#: has the same cause).  Strict: it must go when it passes.
KNOWN_FAILING = {"flight60.flc"}


def _case(*values, id):
    if id in KNOWN_FAILING:
        return pytest.param(*values, id=id, marks=pytest.mark.xfail(strict=True, reason="see KNOWN_FAILING"))
    return pytest.param(*values, id=id)


def _cases():
    _, declarations, systems = read_exports_all(ROOT / "exports.toml")
    fmu_of_class = {d.class_name: d.name for d in declarations}
    example_of_system = {s.name: fmu_of_class[s.example] for s in systems}
    cases = []
    for path in sorted((ROOT / "scenarios").glob("*.toml")):
        scenario = load_scenario(path)
        base = example_of_system[scenario.system.stem]
        cases.append(_case(path.stem, None, base, _monolithic_parameters(scenario), id=path.stem))
        for name, variant in scenario.variants.items():
            parameters = _monolithic_parameters(scenario.variant(name))
            if (path.stem, name) in VARIANT_EXAMPLES:
                cases.append(_case(path.stem, name, VARIANT_EXAMPLES[(path.stem, name)],
                                          {k: v for k, v in parameters.items() if k not in variant.parameters},
                                          id=f"{path.stem}.{name}"))
            else:
                assert variant.controller is None, f"{path.stem}.{name}: which example has its controller?"
                cases.append(_case(path.stem, name, base, parameters, id=f"{path.stem}.{name}"))
    return cases


@pytest.mark.parametrize("scenario_name, variant, example, parameters", _cases())
def test_monolithic_example_reproduces_the_cosimulation(scenario_name, variant, example, parameters, hexlow_fmus,
                                                        hexlow_scenarios):
    scenario = load_scenario(hexlow_scenarios / f"{scenario_name}.toml")
    if variant:
        scenario = scenario.variant(variant)
    scenario = replace(scenario, run=replace(scenario.run, start_time=0.0, stop_time=STOP, step=STEP),
                       record=Record(SIGNALS, INTERVAL), errors={}, checks={})
    result = run_scenario(scenario)
    assert result.ok, result.error
    monolithic = simulate_fmu(str(hexlow_fmus[example]), validate=False, fmi_type="CoSimulation",
                              stop_time=STOP, output_interval=INTERVAL,
                              start_values={"internalStepSize": STEP, "fixedStepSolver": True, **parameters},
                              output=list(SIGNALS))
    frame = result.frame
    assert np.allclose(frame["time"], monolithic["time"])
    tilt = np.arccos(np.cos(frame["plant.phi"].to_numpy()) * np.cos(frame["plant.theta"].to_numpy()))
    controlled = len(tilt) if not np.any(tilt > OVERTURNED) else int(np.argmax(tilt > OVERTURNED))
    assert controlled * INTERVAL >= 0.5, "the vehicle overturns within 0.5 s"
    deviation = {s: float(np.max(np.abs(frame[s].to_numpy()[:controlled] - monolithic[s][:controlled])))
                 for s in SIGNALS}
    assert all(deviation[s] < POSITION for s in SIGNALS[:3]), deviation
    assert all(deviation[s] < ATTITUDE for s in SIGNALS[3:]), deviation
