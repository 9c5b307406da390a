"""Write the FMI 3.0 ``modelDescription.xml`` of a model, from its :class:`~.variables.Layout`.

As complete as the FMI 2.0 one (:mod:`fmuexport.backend.description`): causality, variability,
initial, description, unit and bounds on every variable, ``UnitDefinitions`` with display
units, ``TypeDefinitions`` for the enumerations, ``LogCategories``, ``DefaultExperiment``, and a
``ModelStructure`` with ``Output``, ``ContinuousStateDerivative``, ``InitialUnknown`` and
``EventIndicator`` and their dependencies.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

from fmuexport.backend.codegen import DEFAULT_OPTIONS, CodegenOptions, event_counts
from fmuexport.backend.description import LOG_CATEGORIES, display_units
from fmuexport.backend.fmi3.variables import Layout, Variable3
from fmuexport.middle.model import Model
from sspsystem.units import base_units

__all__ = ["has_events", "model_description"]


def _number(value: float) -> str:
    if float(value).is_integer() and abs(value) < 1e15:
        return str(int(value))
    return repr(float(value))


def has_events(model: Model, options: CodegenOptions = DEFAULT_OPTIONS) -> bool:
    """Whether the model has events of its own (relations, when clauses, samples): only then
    can a Co-Simulation step return early."""
    counts = event_counts(model, options)
    return bool(counts["relations"] or counts["when_conditions"] or counts["samples"])


def _units(parent: ET.Element, model: Model, layout: Layout) -> None:
    units = sorted({v.unit for v in layout.variables if v.unit})
    if not units:
        return
    displayed = display_units(model)
    definitions = ET.SubElement(parent, "UnitDefinitions")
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


def _types(parent: ET.Element, layout: Layout) -> None:
    enumerations = {v.enumeration.name: v.enumeration for v in layout.variables if v.enumeration}
    if not enumerations:
        return
    definitions = ET.SubElement(parent, "TypeDefinitions")
    for name in sorted(enumerations):
        element = ET.SubElement(definitions, "EnumerationType", name=name)
        for k, literal in enumerate(enumerations[name].literals):
            ET.SubElement(element, "Item", name=literal, value=str(k + 1))


def _start(v: Variable3) -> str | None:
    values = v.starts
    if values is None:
        return None
    if v.type == "Boolean":
        return " ".join("true" if x else "false" for x in values)
    return " ".join(_number(x) for x in values)


def _variable(parent: ET.Element, v: Variable3, displayed: dict[str, dict[str, float]]) -> None:
    attributes = {"name": v.name, "valueReference": str(v.vr)}
    if v.description:
        attributes["description"] = v.description
    if v.causality != "local":
        attributes["causality"] = v.causality
    attributes["variability"] = v.variability
    if v.initial is not None and v.kind != "time":
        attributes["initial"] = v.initial
    if v.kind == "clock":
        # interval and first tick depend on parameters and the start time: the importer reads
        # them with fmi3GetIntervalDecimal and fmi3GetShiftDecimal in Initialization Mode
        attributes["intervalVariability"] = "fixed"
    if v.enumeration is not None:
        attributes["declaredType"] = v.enumeration.name
    if v.type == "Float64" and v.unit:
        attributes["unit"] = v.unit
        if v.display_unit in displayed.get(v.unit, {}):
            attributes["displayUnit"] = v.display_unit
    if v.type in ("Float64", "Int32", "Enumeration"):
        if v.minimum is not None:
            attributes["min"] = _number(v.minimum)
        if v.maximum is not None:
            attributes["max"] = _number(v.maximum)
    if v.type == "Float64" and v.nominal is not None:
        attributes["nominal"] = _number(v.nominal)
    start = _start(v)
    if start is not None:
        attributes["start"] = start
    if v.derivative is not None:
        attributes["derivative"] = str(v.derivative)
    if v.reinit:
        attributes["reinit"] = "true"
    element = ET.SubElement(parent, v.type, **attributes)
    for n in v.dims:
        ET.SubElement(element, "Dimension", start=str(n))


def _unknown(parent: ET.Element, tag: str, v: Variable3, deps: set[int] | None) -> None:
    element = ET.SubElement(parent, tag, valueReference=str(v.vr))
    if deps is not None:
        element.set("dependencies", " ".join(str(d) for d in sorted(deps)))


def _union(layout: Layout, v: Variable3, table: dict) -> set[int] | None:
    found: set[int] = set()
    for e in v.elements:
        deps = table.get(e.name)
        if deps is None:
            return None
        found |= deps
    return found


def _structure(parent: ET.Element, model: Model, layout: Layout) -> None:
    structure = ET.SubElement(parent, "ModelStructure")
    variables = layout.model_variables
    for v in variables:
        if v.causality == "output":
            _unknown(structure, "Output", v, _union(layout, v, layout.running))
    for name in model.derivatives:  # the order of the continuous state vector, as in FMI 2.0
        v = layout.element_of[name][0]
        _unknown(structure, "ContinuousStateDerivative", v, _union(layout, v, layout.running))
    states = set(model.states)
    for v in variables:
        first = v.elements[0]
        calculated = v.initial in ("approx", "calculated")
        if ((v.causality == "output" and calculated) or v.causality == "calculatedParameter"
                or (first.derivative_of is not None and calculated)
                or (first.name in states and calculated)):
            _unknown(structure, "InitialUnknown", v, _union(layout, v, layout.starting))
    for v in layout.of_kind("indicator"):
        ET.SubElement(structure, "EventIndicator", valueReference=str(v.vr))


def model_description(model: Model, layout: Layout, identifier: str, token: str,
                      generation_tool: str, options: CodegenOptions = DEFAULT_OPTIONS) -> bytes:
    """The FMI 3.0 ``modelDescription.xml`` (``token``: the instantiation token)."""
    root = ET.Element("fmiModelDescription", fmiVersion="3.0", modelName=model.class_name,
                      instantiationToken=token, description=model.description,
                      generationTool=generation_tool, variableNamingConvention="structured")
    common = {"modelIdentifier": identifier, "canGetAndSetFMUState": "true",
              "canSerializeFMUState": "true", "providesDirectionalDerivatives": "false"}
    # a delay() samples its history at fmi3CompletedIntegratorStep
    # (and the clocks check there that no tick was left out)
    needs_steps = event_counts(model, options)["delays"] > 0 or event_counts(model, options)["samples"] > 0
    ET.SubElement(root, "ModelExchange", **common,
                  needsCompletedIntegratorStep="true" if needs_steps else "false")
    ET.SubElement(root, "CoSimulation", **common, canHandleVariableCommunicationStepSize="true",
                  hasEventMode="true",
                  mightReturnEarlyFromDoStep="true" if has_events(model, options) else "false")
    _units(root, model, layout)
    _types(root, layout)
    categories = ET.SubElement(root, "LogCategories")
    for name, text in LOG_CATEGORIES:
        ET.SubElement(categories, "Category", name=name, description=text.replace("fmi2", "fmi3"))
    exp = model.experiment
    default = {"startTime": _number(exp.start_time), "stopTime": _number(exp.stop_time),
               "tolerance": repr(exp.tolerance)}
    if exp.interval:
        default["stepSize"] = repr(exp.interval)
    ET.SubElement(root, "DefaultExperiment", **default)
    displayed = display_units(model)
    variables = ET.SubElement(root, "ModelVariables")
    for v in layout.variables:
        _variable(variables, v, displayed)
    _structure(root, model, layout)
    ET.indent(root, space="  ")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n"
