"""A parameter bound to an expression of literals and constants is a settable parameter.

``parameter Real w = 0.02*pi`` (``pi`` a ``Modelica.Constants``-style constant) was exported as a
calculatedParameter, which an importer cannot set: the library wrote the decimals instead. The
flattener puts the constants' values into the binding, so a binding that names no variable is
folded into the parameter's start value (``ExporterTests.ConstantBindings``); a binding that
names another parameter stays calculated.
"""

from __future__ import annotations

import math

import pytest
from fmpy import read_model_description, simulate_fmu

from fmuexport.export import export_fmu
from tests.conftest import TEST_MODELS

FOLDED = {"w": 0.02 * math.pi, "third": 1 / 3, "half": math.sqrt(3) / 2, "heading": 2.8 * math.pi / 180,
          "c[1]": -1.0, "c[2]": -2 / 3, "c[3]": 2 * math.pi}


@pytest.fixture(scope="module")
def fmu(tmp_path_factory):
    return export_fmu([TEST_MODELS], "ExporterTests.ConstantBindings", tmp_path_factory.mktemp("constants"))


def test_constant_bindings_are_settable_parameters_with_their_value_as_start(fmu):
    by_name = {v.name: v for v in read_model_description(str(fmu)).modelVariables}
    for name, value in FOLDED.items():
        v = by_name[name]
        assert (v.causality, v.variability, v.initial) == ("parameter", "fixed", "exact"), name
        assert float(v.start) == value, name  # the same double as Python's arithmetic
    assert by_name["twice"].causality == "calculatedParameter"


@pytest.mark.parametrize("fmi_type", ["ModelExchange", "CoSimulation"])
def test_a_folded_parameter_set_from_outside_takes_effect(fmu, fmi_type):
    def y(w, t):
        return (math.sin(w * t) + FOLDED["third"] + FOLDED["half"] + FOLDED["heading"] + FOLDED["c[2]"]
                + FOLDED["c[3]"] + 2 * w)

    default = simulate_fmu(str(fmu), fmi_type=fmi_type, output=["y", "twice"])
    changed = simulate_fmu(str(fmu), fmi_type=fmi_type, start_values={"w": 1.5}, output=["y", "twice"])
    assert default["y"][-1] == pytest.approx(y(FOLDED["w"], 1.0), rel=1e-9)
    assert changed["y"][-1] == pytest.approx(y(1.5, 1.0), rel=1e-9)
    assert changed["twice"][-1] == 3.0


def test_constants_in_the_modifiers_of_an_extends_clause(tmp_path):
    """``extends Base(c = {1, 2.8*D2R, 3})``, ``D2R`` imported: the front end resolved constants in
    a component's own modifiers only; this binding was refused ("bound to non-parameter 'D2R'")."""
    fmu = export_fmu([TEST_MODELS], "ExporterTests.ConstantModifier", tmp_path)
    by_name = {v.name: v for v in read_model_description(str(fmu)).modelVariables}
    expected = {"w": 0.5 * math.pi, "c[1]": 1.0, "c[2]": 2.8 * (math.pi / 180), "c[3]": 3.0}
    assert {n: (by_name[n].causality, float(by_name[n].start)) for n in expected} == {
        n: ("parameter", value) for n, value in expected.items()}
    result = simulate_fmu(str(fmu), output=["y"])
    y = (math.sin(expected["w"]) + FOLDED["third"] + FOLDED["half"] + FOLDED["heading"] + expected["c[2]"]
         + expected["c[3]"] + 2 * expected["w"])
    assert result["y"][-1] == pytest.approx(y, rel=1e-9)
