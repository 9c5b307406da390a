"""A Boolean parameter, a record's switch, in the bindings and start values of others.

The exporter once refused ``parameter Real k = if par.flag then ... else ...``: it evaluated the
defaults with the Boolean stored as 0.0, which the front end's evaluator does not take as a
condition ("expected a boolean, got 0.0"). ``ExporterTests.SwitchedDecay`` uses the switch in a
record field's binding, in a plain parameter's binding and in a state's start value.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from numpy.testing import assert_allclose

from fmuexport.export import export_fmu
from tests.conftest import TEST_MODELS


@pytest.fixture(scope="module")
def switched(tmp_path_factory):
    return export_fmu([TEST_MODELS], "ExporterTests.SwitchedDecay", tmp_path_factory.mktemp("switched"))


def test_the_switch_is_a_parameter_and_what_it_selects_is_calculated(switched):
    by_name = {v.name: v for v in read_model_description(str(switched)).modelVariables}
    assert by_name["par.fast"].type == "Boolean" and by_name["par.fast"].causality == "parameter"
    assert by_name["par.rate"].causality == "calculatedParameter"
    assert by_name["gain"].causality == "calculatedParameter"


@pytest.mark.parametrize("fmi_type", ["ModelExchange", "CoSimulation"])
@pytest.mark.parametrize("fast, rate, gain, x0", [(False, 0.5, 1, 1), (True, 2, 10, 2)])
def test_setting_the_switch_changes_what_it_selects(switched, fmi_type, fast, rate, gain, x0):
    r = simulate_fmu(str(switched), fmi_type=fmi_type, output_interval=0.1, start_values={"par.fast": fast},
                     output=["x", "y", "par.rate", "gain"])
    assert r["par.rate"][-1] == rate and r["gain"][-1] == gain
    assert_allclose(r["x"], x0 * np.exp(-rate * r["time"]), rtol=1e-6)
    assert_allclose(r["y"], gain * r["x"], rtol=1e-12)
    assert r["x"][0] == x0 and math.isclose(r["time"][-1], 1.0)
