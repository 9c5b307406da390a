"""Array literals and array elements inside components (``ExporterTests.ArrayLiteralInComponent``).

Two silent wrong answers, found when the library's allocation was written as ``Kinv*{U1, U2,
U3, U4}`` and ``diagonal({kT, kT*l, ...})*M``: the flattener left the names inside an array literal
unprefixed, so a component's ``v = M*{u, a}`` read the enclosing model's ``u`` and ``a`` (here 7
and 5: v = {17, 41} instead of {5, 11} at t = 1); and a binding ``y1 = mix.v[1]`` kept as a
subscript of the array named no variable, so it was computed before ``mix.v[1]``, one evaluation
late.
"""

from __future__ import annotations

import pytest
from fmpy import simulate_fmu

from fmuexport.export import export_fmu
from tests.conftest import TEST_MODELS


@pytest.fixture(scope="module")
def fmu(tmp_path_factory):
    return export_fmu([TEST_MODELS], "ExporterTests.ArrayLiteralInComponent", tmp_path_factory.mktemp("literals"))


@pytest.mark.parametrize("fmi_type", ["ModelExchange", "CoSimulation"])
def test_array_literals_in_a_component_name_its_variables(fmu, fmi_type):
    r = simulate_fmu(str(fmu), fmi_type=fmi_type, output=["y1", "y2", "d", "mix.u"])
    u = r["mix.u"]
    assert r["time"][-1] == pytest.approx(1.0) and u[-1] == pytest.approx(1.0)
    assert r["y1"] == pytest.approx(1 * u + 2 * 2, rel=1e-12)  # M*{u, a} with the component's a = 2
    assert r["y2"] == pytest.approx(3 * u + 4 * 2, rel=1e-12)
    assert r["d"][-1] == 10 * 2 * 3  # diagonal({a, 10*a})*M, element (2, 1)
