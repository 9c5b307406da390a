"""The library writes ``0.02*pi`` where it means it, and such a parameter stays settable.

``HexLow.Constants`` declares ``pi``, ``D2R`` and ``R2D`` as ``Modelica.Constants`` does. A
parameter bound to an expression of literals and constants (``w_z1 = 0.02*pi``, the examples'
``ref(psi = {0, 0, 2.8*D2R, ...})``) must be exported as a ``parameter`` with its value as start,
not as a ``calculatedParameter`` that an importer cannot set: the FMUs are read against the
flattened library, so a binding of constants that comes out calculated (or with another value)
fails here.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from fmpy import read_model_description
from modelica.ir.evaluate import evaluate
from modelica.ir.rewrite import names

import fmuexport.legacy.frontend  # noqa: F401 -- installs the front-end corrections
from fmuexport.legacy.library import load_files
from modelica.ir.flatten import flatten

LIBRARY = Path(__file__).resolve().parents[1] / "modelica" / "HexLow"
CLASSES = {"Disturbance": "HexLow.Sources.Disturbance", "Hexacopter": "HexLow.Plant.Hexacopter",
           "Reference": "HexLow.Sources.Reference", "FLC": "HexLow.Controllers.FLC",
           "Case2Landing": "HexLow.Examples.Case2Landing", "Flight60": "HexLow.Examples.Flight60"}
#: what the library means, written out: each must be the FMU parameter's start, to the bit
MEANT = {
    ("Disturbance", "w_z1"): 0.02 * math.pi, ("Disturbance", "w_z2"): math.pi,
    ("Disturbance", "w_phi1"): 2.5 * math.pi, ("Disturbance", "w_psi2"): 2 * math.pi,
    ("Hexacopter", "tiltOverturn"): math.pi / 3,
    ("Case2Landing", "ref.psi[3]"): 2.8 * (math.pi / 180), ("Case2Landing", "ref.psi[8]"): 2.8 * (math.pi / 180),
    ("Flight60", "dist.windDirection"): math.pi / 4,
}


def _constant_bindings(class_name: str) -> dict[str, float]:
    """Every parameter of the flattened class bound to an expression that names no variable."""
    program, _ = load_files([LIBRARY])
    out = {}
    for v in flatten(program, class_name).variables:
        if v.variability == "parameter" and v.binding is not None and not any(True for _ in names(v.binding)):
            value = evaluate(v.binding, {})
            if isinstance(value, (int, float)) and not isinstance(value, bool):
                out[v.name] = float(value)
    return out


@pytest.mark.parametrize("fmu", sorted(CLASSES))
def test_parameters_bound_to_constants_are_settable_with_their_value(hexlow_fmus, fmu):
    variables = {v.name: v for v in read_model_description(str(hexlow_fmus[fmu])).modelVariables}
    bound = _constant_bindings(CLASSES[fmu])
    assert bound, f"{fmu}: no parameter bound to constants found: the test reads nothing"
    fmu_name = {n: n.replace(", ", ",") for n in bound}  # the FMU writes M[1,1] for the flat M[1, 1]
    wrong = [f"{n}: {variables[fmu_name[n]].causality}, start {variables[fmu_name[n]].start}, expected {value!r}"
             for n, value in bound.items()
             if variables[fmu_name[n]].causality != "parameter" or float(variables[fmu_name[n]].start) != value]
    assert wrong == []


@pytest.mark.parametrize("fmu, name", sorted(MEANT))
def test_the_library_says_what_it_means(hexlow_fmus, fmu, name):
    v = {v.name: v for v in read_model_description(str(hexlow_fmus[fmu])).modelVariables}[name]
    assert v.causality == "parameter" and float(v.start) == MEANT[fmu, name]
