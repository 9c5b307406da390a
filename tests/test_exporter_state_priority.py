"""Which variables become states when a constraint leaves a choice: ``stateSelect`` weighed over
the whole set of constraints (the cheapest dummy-derivative matching, not the first one found),
an integrated derivative (a mass's ``v = der(s)``) a candidate of its own, and each state's
``nominal`` handed to the importer's integrator.

The model is an MSL-like chain: a mass whose flange is offset from its centre, and a spring
whose relative position ``s_rel`` (``stateSelect = prefer``) is the flange's. A greedy choice
makes ``s_rel`` the dummy; the right one keeps ``s_rel`` and the mass's velocity ``v`` as states,
or ``s_rel`` and ``v_rel`` where that is preferred too (as Dymola chooses, which the MSL's
references record). The answer is the harmonic oscillator's: ``s_rel = A cos(w t)``.
"""

from __future__ import annotations

import ctypes
import math

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi2 import FMU2Model
from fmpy import extract

from fmuexport.export import export_fmu
from fmuexport.middle.matching import cheapest

MODELS = """package Priorities
  model PreferRelative "A mass on a spring whose relative position is preferred as a state"
    parameter Real m = 1;
    parameter Real c = 100;
    parameter Real L = 0.2 "the mass's length: its flange is L/2 from its centre";
    Real s(start = 0.5, fixed = true) "the mass's centre";
    Real v(start = 0, fixed = true);
    Real flange "the flange between mass and spring";
    Real s_rel(stateSelect = StateSelect.prefer, nominal = 1e-3) "the spring's stretch";
    Real v_rel(stateSelect = StateSelect.prefer);
  equation
    v = der(s);
    m * der(v) = -c * s_rel;
    flange = s - L / 2;
    s_rel = flange + L / 2;
    v_rel = der(s_rel);
  end PreferRelative;
  model PreferPosition "The same, with only the relative position preferred"
    extends PreferRelative(v_rel(stateSelect = StateSelect.default));
  end PreferPosition;
end Priorities;
"""


@pytest.fixture(scope="module")
def library(tmp_path_factory):
    out = tmp_path_factory.mktemp("priorities")
    (out / "Priorities.mo").write_text(MODELS)
    return out


@pytest.fixture(scope="module")
def prefer_relative(library):
    return export_fmu([library / "Priorities.mo"], "Priorities.PreferRelative", library, platforms=None,
                      frontend="new")


def _states(fmu) -> list[str]:
    md = read_model_description(str(fmu))
    return sorted(d.variable.derivative.name for d in md.derivatives)


def test_the_preferred_relative_position_and_velocity_are_the_states(prefer_relative):
    # v_rel = der(s_rel) has no derivative of its own: one is declared, and the constraint
    # differentiated once more, so that it can be the state Dymola makes it
    assert _states(prefer_relative) == ["s_rel", "v_rel"]


def test_the_preferred_relative_position_stays_a_state_beside_the_velocity(library):
    fmu = export_fmu([library / "Priorities.mo"], "Priorities.PreferPosition", library, platforms=None,
                     frontend="new")
    assert _states(fmu) == ["s_rel", "v"]


def test_the_oscillation_is_the_harmonic_one(prefer_relative):
    w = math.sqrt(100.0)
    for fmi_type in ("ModelExchange", "CoSimulation"):
        result = simulate_fmu(str(prefer_relative), fmi_type=fmi_type, stop_time=2.0, output_interval=0.01,
                              relative_tolerance=1e-8, output=["s_rel", "s"])
        exact = 0.5 * np.cos(w * result["time"])
        assert np.max(np.abs(result["s_rel"] - exact)) < 1e-4, fmi_type
        assert np.max(np.abs(result["s"] - exact)) < 1e-4, fmi_type


def test_a_state_nominal_reaches_the_importer(prefer_relative):
    md = read_model_description(str(prefer_relative))
    by_name = {v.name: v for v in md.modelVariables}
    assert float(by_name["s_rel"].nominal) == pytest.approx(1e-3)
    unzipped = extract(str(prefer_relative))
    fmu = FMU2Model(guid=md.guid, unzipDirectory=unzipped, modelIdentifier=md.modelExchange.modelIdentifier,
                    instanceName="nominals")
    fmu.instantiate()
    fmu.setupExperiment()
    fmu.enterInitializationMode()
    fmu.exitInitializationMode()
    values = (ctypes.c_double * len(md.derivatives))()
    fmu.getNominalsOfContinuousStates(values, len(md.derivatives))
    nominals = dict(zip((d.variable.derivative.name for d in md.derivatives), values))
    fmu.terminate()
    fmu.freeInstance()
    assert nominals == {"s_rel": pytest.approx(1e-3), "v_rel": 1.0}


def test_the_cheapest_matching_is_not_the_first_found():
    # one at a time and cheapest first, 0 -> a, 1 -> c and 2 -> b cost 36; 0 -> b, 1 -> a,
    # 2 -> c cost 34
    assert cheapest([{"a": 3, "b": 30}, {"a": 3, "c": 3}, {"c": 1, "b": 30}]) == ["b", "a", "c"]
    assert cheapest([{"a": 3, "b": 30}, {"a": 3}]) == ["b", "a"]
    assert cheapest([{"a": 1}, {"a": 1}]) is None
