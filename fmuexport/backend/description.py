"""Write the FMI 2.0 ``modelDescription.xml`` of a :class:`~fmuexport.middle.model.Model`.

Complete in the way the FMI Reference FMUs are: causality, variability, initial,
description, unit and bounds on every variable, ``UnitDefinitions``,
``LogCategories``, ``DefaultExperiment``, and a ``ModelStructure`` whose
dependencies are read off the sorted equations.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

from modelica.ir.rewrite import names

from fmuexport.backend.codegen import DEFAULT_OPTIONS, CodegenOptions, event_counts
from fmuexport.backend.functions.modelcalls import function_may_terminate
from fmuexport.backend.functions.native import model_native_build
from fmuexport.middle.model import Model, Variable, solved_by
from sspsystem.units import base_units

__all__ = ["LOG_CATEGORIES", "SOURCE_FILES", "dependencies", "display_units", "model_description", "ordered_variables"]

#: In the order fmi2SetDebugLogging and the framework know them.
LOG_CATEGORIES = (
    ("logEvents", "Log events"),
    ("logStatusWarning", "Log messages with status fmi2Warning"),
    ("logStatusError", "Log messages with status fmi2Error"),
    ("logAll", "Log all messages"),
)

#: The C files compiled into the binary, listed so that importers can rebuild it.
SOURCE_FILES = ("fmi2Functions.c", "cosimulation.c", "model.c")

_TYPE_ORDER = {"Real": 0, "Integer": 1, "Boolean": 2}



def display_units(model) -> dict[str, dict[str, float]]:
    """unit -> {display unit: factor} for the display units the model's variables ask for, where
    the two convert by a factor alone (``deg`` for ``rad``: 180/pi): FMI 2.0's DisplayUnit is
    ``factor*value + offset``, and a display unit it cannot be written for (one with an offset,
    ``degC``, or one not understood) is left out, the variable then shown in its unit."""
    out: dict[str, dict[str, float]] = {}
    for v in model.variables:
        if v.type != "Real" or not v.unit or not v.display_unit or v.display_unit == v.unit:
            continue
        unit, display = base_units(v.unit), base_units(v.display_unit)
        if unit is None or display is None or unit[0] != display[0]:
            continue
        out.setdefault(v.unit, {})[v.display_unit] = unit[1] / display[1]
    return out


def ordered_variables(model: Model) -> list[Variable]:
    """ModelVariables order: Reals, then Integers, then Booleans, each by value reference."""
    return sorted(model.variables, key=lambda v: (_TYPE_ORDER[v.type], v.vr))


def _number(value: float) -> str:
    if float(value).is_integer() and abs(value) < 1e15:
        return str(int(value))
    return repr(float(value))


def dependencies(model: Model, at_initialization: bool) -> dict[str, set[str]]:
    """For each computed variable, the knowns it depends on.

    In continuous time the knowns are the states and the inputs.  During
    initialisation they are also the parameters (and the states' exact starts),
    which the calculated parameters and calculated starts depend on.
    """
    states = set(model.states)
    knowns = states | {v.name for v in model.variables if v.causality == "input"}
    if at_initialization:
        knowns |= {v.name for v in model.variables if v.causality == "parameter"}
        knowns -= {v.name for v in model.variables if v.initial == "calculated"}
    deps: dict[str, set[str]] = {}
    code = (model.parameter_code if at_initialization else []) + model.equations
    for a in code:
        found: set[str] = set()
        for n in names(a.expression):
            if n in knowns:
                found.add(n)
            elif n in deps:
                found |= deps[n]
        for target in solved_by(a):
            deps[target] = found
    return deps


def _unknown(parent: ET.Element, index: dict[str, int], name: str, deps: set[str]) -> None:
    element = ET.SubElement(parent, "Unknown", index=str(index[name]))
    element.set("dependencies", " ".join(str(i) for i in sorted(index[d] for d in deps)))


def model_description(model: Model, identifier: str, guid: str, generation_tool: str,
                      options: CodegenOptions = DEFAULT_OPTIONS) -> bytes:
    root = ET.Element(
        "fmiModelDescription",
        fmiVersion="2.0",
        modelName=model.class_name,
        guid=guid,
        description=model.description,
        generationTool=generation_tool,
        variableNamingConvention="structured",
        numberOfEventIndicators=str(event_counts(model, options)["indicators"]),
    )
    # a delay() samples its history at fmi2CompletedIntegratorStep, where the FMU also asks for
    # an event if a relation's indicator has left zero unseen (hexlowRelationsCrossed), and
    # reports a terminate() of a function
    counts = event_counts(model, options)
    needs_steps = counts["delays"] > 0 or counts["indicators"] > 0 or function_may_terminate(model, options)
    for kind, extra in (
        ("ModelExchange", {"completedIntegratorStepNotNeeded": "false" if needs_steps else "true"}),
        ("CoSimulation", {"canHandleVariableCommunicationStepSize": "true"}),
    ):
        element = ET.SubElement(
            root, kind, modelIdentifier=identifier, needsExecutionTool="false",
            canGetAndSetFMUstate="true", canSerializeFMUstate="true",
            providesDirectionalDerivative="false", **extra,
        )
        files = ET.SubElement(element, "SourceFiles")
        native = model_native_build(model, options)   # compiled functions and their libraries
        for name in (*SOURCE_FILES, *(native.source_files if native else ())):
            ET.SubElement(files, "File", name=name)

    units = sorted({v.unit for v in model.variables if v.unit})
    displayed = display_units(model)
    if units:
        definitions = ET.SubElement(root, "UnitDefinitions")
        for unit in units:
            element = ET.SubElement(definitions, "Unit", name=unit)
            base = base_units(unit)
            if base is not None:
                exponents, factor = base
                attributes = {k: str(e) for k, e in exponents.items() if e}
                if factor != 1.0:
                    attributes["factor"] = repr(factor)
                ET.SubElement(element, "BaseUnit", **attributes)
            for name, factor in sorted(displayed.get(unit, {}).items()):
                ET.SubElement(element, "DisplayUnit", name=name, factor=repr(factor))

    categories = ET.SubElement(root, "LogCategories")
    for name, text in LOG_CATEGORIES:
        ET.SubElement(categories, "Category", name=name, description=text)

    exp = model.experiment
    default = {"startTime": _number(exp.start_time), "stopTime": _number(exp.stop_time),
               "tolerance": repr(exp.tolerance)}
    if exp.interval:
        default["stepSize"] = repr(exp.interval)
    ET.SubElement(root, "DefaultExperiment", **default)

    variables = ordered_variables(model)
    index = {v.name: i + 1 for i, v in enumerate(variables)}
    mv = ET.SubElement(root, "ModelVariables")
    for v in variables:
        attributes = {"name": v.fmi_name, "valueReference": str(v.vr)}
        if v.description:
            attributes["description"] = v.description
        if v.causality != "local":
            attributes["causality"] = v.causality
        attributes["variability"] = v.variability
        if v.initial is not None:
            attributes["initial"] = v.initial
        sv = ET.SubElement(mv, "ScalarVariable", **attributes)
        typed: dict[str, str] = {}
        if v.type == "Real" and v.unit:
            typed["unit"] = v.unit
            if v.display_unit in displayed.get(v.unit, {}):
                typed["displayUnit"] = v.display_unit
        if v.type != "Boolean":
            if v.minimum is not None:
                typed["min"] = _number(v.minimum)
            if v.maximum is not None:
                typed["max"] = _number(v.maximum)
        if v.type == "Real" and v.nominal is not None:
            typed["nominal"] = _number(v.nominal)
        if v.start is not None and v.initial != "calculated":
            typed["start"] = ("true" if v.start else "false") if v.type == "Boolean" else _number(v.start)
        if v.derivative_of is not None:
            typed["derivative"] = str(index[v.derivative_of])
        ET.SubElement(sv, v.type, **typed)

    structure = ET.SubElement(root, "ModelStructure")
    running = dependencies(model, at_initialization=False)
    starting = dependencies(model, at_initialization=True)
    by_index = sorted(variables, key=lambda v: index[v.name])
    outputs = [v for v in by_index if v.causality == "output"]
    if outputs:
        element = ET.SubElement(structure, "Outputs")
        for v in outputs:
            _unknown(element, index, v.name, running.get(v.name, {v.name}))
    if model.derivatives:
        element = ET.SubElement(structure, "Derivatives")
        for name in model.derivatives:  # their order is the continuous state vector's (FMI 2.0, 2.2.8)
            _unknown(element, index, name, running.get(name, {name}))
    initial = [
        v for v in by_index
        if (v.causality == "output" and v.initial in ("approx", "calculated"))
        or v.causality == "calculatedParameter"
        or (v.derivative_of is not None and v.initial in ("approx", "calculated"))
        or (v.name in model.states and v.initial in ("approx", "calculated"))
    ]
    if initial:
        element = ET.SubElement(structure, "InitialUnknowns")
        for v in initial:
            deps = starting.get(v.name, {v.name} if v.name in model.states else set())
            _unknown(element, index, v.name, deps)

    ET.indent(root, space="  ")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n"
