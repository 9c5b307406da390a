"""SSP 1.0 System Structure Descriptions: read ``.ssd`` files and ``.ssp`` packages, write ``.ssd``.

Only the standard is used, so a description opens in other SSP tools, and one
annotation of the harness's own (``org.hexlow.pyharness`` on ``ssd:DefaultExperiment``:
the step, algorithm and recording interval, which SSP 1.0 has no place for):
``ssd:Component`` elements with ``ssd:Connectors`` (kind, type and unit),
``ssd:Connections`` with an optional ``ssc:LinearTransformation`` (a declared unit conversion),
``ssd:ParameterBindings`` with inline
``ssv:ParameterSet`` values or a ``source`` ``.ssv`` file, ``ssd:Units`` and
``ssd:DefaultExperiment``.
"""

from __future__ import annotations

import math
import shutil
import tempfile
import weakref
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path, PurePosixPath

from sspsystem.errors import SSPError
from sspsystem.system import Component, Connection, Connector, System

__all__ = ["ANNOTATION", "MAX_PACKAGE_BYTES", "NS", "OSP_ANNOTATION", "read_parameter_set", "read_ssd", "read_ssp",
           "read_system", "write_parameter_set", "write_ssd"]

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    "ssm": "http://ssp-standard.org/SSP1/SystemStructureParameterMapping",
}
for _prefix, _uri in NS.items():
    ET.register_namespace(_prefix, _uri)

_TYPES = ("Real", "Integer", "Boolean", "Enumeration", "String")
#: a connector's types: also ssc:Binary (an FMI 3.0 Binary variable)
_CONNECTOR_TYPES = (*_TYPES, "Binary")
#: the most an .ssp package may hold, uncompressed (a zip bomb is refused, not extracted)
MAX_PACKAGE_BYTES = 1 << 30


def _q(prefix: str, tag: str) -> str:
    return f"{{{NS[prefix]}}}{tag}"


def _require(element: ET.Element, attribute: str, where: str) -> str:
    value = element.get(attribute)
    if value is None:
        raise SSPError(f"{where}: <{element.tag.split('}')[-1]}> has no {attribute!r} attribute")
    return value


# -- parameter values (.ssv and inline) --------------------------------------------------


def _parameter_values(parameter_set: ET.Element, where: str) -> dict[str, object]:
    values: dict[str, object] = {}
    parameters = parameter_set.find("ssv:Parameters", NS)
    for p in [] if parameters is None else parameters.findall("ssv:Parameter", NS):
        name = _require(p, "name", where)
        typed = next((c for c in p if c.tag.split("}")[-1] in _TYPES), None)
        if typed is None:
            raise SSPError(f"{where}: parameter {name!r} has no Real, Integer, Boolean, Enumeration "
                             "or String value")
        kind, text = typed.tag.split("}")[-1], _require(typed, "value", f"{where}: parameter {name!r}")
        try:
            if kind == "Real":
                values[name] = float(text)
            elif kind == "Integer":
                values[name] = int(text)
            elif kind in ("Enumeration", "String"):  # an Enumeration by its item's name
                values[name] = text
            else:
                if text not in ("true", "false", "1", "0"):
                    raise ValueError(text)
                values[name] = text in ("true", "1")
        except ValueError:
            raise SSPError(f"{where}: parameter {name!r}: {text!r} is not a {kind}") from None
    return values


def _float(text: str | None, where: str) -> float:
    """``text`` as a finite number; raises :class:`SSPError` naming ``where``."""
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise SSPError(f"{where}: {text!r} is not a number") from None
    if not math.isfinite(value):
        raise SSPError(f"{where}: {text!r} is not a finite number")
    return value


def _inside(base: Path, source: str, confine: Path | None, where: str) -> Path:
    """``source`` resolved against ``base``; inside ``confine`` (a package's directory) when given."""
    path = (base / source).resolve()
    if confine is not None and not path.is_relative_to(confine.resolve()):
        raise SSPError(f"{where}: source {source!r} points outside the package; a package's "
                         "components and parameter sets must be inside it")
    return path


def _root(path: Path, namespace: str, tag: str, what: str) -> ET.Element:
    """The root element of ``path``, which must be ``namespace:tag``."""
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as error:
        raise SSPError(f"{path}: {error}") from None
    if root.tag != _q(namespace, tag):
        raise SSPError(f"{path}: not an SSP {what} (root is {root.tag})")
    return root


def read_parameter_set(path: Path) -> dict[str, object]:
    return _parameter_values(_root(path, "ssv", "ParameterSet", "parameter set"), str(path))


def _parameter_set_element(name: str, values: dict[str, object]) -> ET.Element:
    root = ET.Element(_q("ssv", "ParameterSet"), version="1.0", name=name)
    parameters = ET.SubElement(root, _q("ssv", "Parameters"))
    for key, value in values.items():
        p = ET.SubElement(parameters, _q("ssv", "Parameter"), name=key)
        if isinstance(value, bool):
            ET.SubElement(p, _q("ssv", "Boolean"), value="true" if value else "false")
        elif isinstance(value, int):
            ET.SubElement(p, _q("ssv", "Integer"), value=str(value))
        elif isinstance(value, str):
            ET.SubElement(p, _q("ssv", "String"), value=value)
        else:
            ET.SubElement(p, _q("ssv", "Real"), value=repr(float(value)))
    return root


def write_parameter_set(path: Path, name: str, values: dict[str, object]) -> None:
    root = _parameter_set_element(name, values)
    ET.indent(root, space="  ")
    ET.ElementTree(root).write(path, encoding="utf-8", xml_declaration=True)


def _mapping(binding: ET.Element, base: Path, where: str, confine: Path | None) -> dict[str, tuple]:
    """A ParameterBinding's ``ssd:ParameterMapping`` (inline or a ``.ssm`` source): parameter set
    name -> (component variable name, factor, offset)."""
    mapping = binding.find("ssd:ParameterMapping", NS)
    if mapping is None:
        return {}
    source = mapping.get("source")
    if source is not None:
        element = _root(_inside(base, source, confine, f"{where}: ParameterMapping"), "ssm",
                        "ParameterMapping", "parameter mapping")
    else:
        element = mapping.find("ssm:ParameterMapping", NS)
        if element is None:
            raise SSPError(f"{where}: a ParameterMapping needs a source or an inline ssm:ParameterMapping")
    entries = {}
    for entry in element.findall("ssm:MappingEntry", NS):
        at = f"{where}: MappingEntry {entry.get('source')!r} -> {entry.get('target')!r}"
        factor, offset = 1.0, 0.0
        for transformation in entry:
            kind = transformation.tag.split("}")[-1]
            if kind == "LinearTransformation":
                factor = _float(transformation.get("factor", "1"), f"{at}: LinearTransformation factor")
                offset = _float(transformation.get("offset", "0"), f"{at}: LinearTransformation offset")
            elif kind != "Annotations":
                raise SSPError(f"{at}: a {kind} is not supported (only LinearTransformation)")
        entries[_require(entry, "source", at)] = (_require(entry, "target", at), factor, offset)
    return entries


def _bindings(element: ET.Element, base: Path, where: str, confine: Path | None = None) -> dict[str, object]:
    values: dict[str, object] = {}
    bindings = element.find("ssd:ParameterBindings", NS)
    for binding in [] if bindings is None else bindings.findall("ssd:ParameterBinding", NS):
        prefix = binding.get("prefix", "")
        source = binding.get("source")
        kind = binding.get("type", "application/x-ssp-parameter-set")
        if kind != "application/x-ssp-parameter-set":
            raise SSPError(f"{where}: a ParameterBinding of type {kind!r} is not supported "
                             "(only application/x-ssp-parameter-set)")
        inline = binding.find("ssd:ParameterValues/ssv:ParameterSet", NS)
        if source is not None:
            found = read_parameter_set(_inside(base, source, confine, f"{where}: ParameterBinding"))
        elif inline is not None:
            found = _parameter_values(inline, where)
        else:
            raise SSPError(f"{where}: a ParameterBinding needs a source or inline ParameterValues")
        mapped = _mapping(binding, base, where, confine)
        for name, value in found.items():
            if name in mapped:  # the mapping renames (and may scale) a value of the set
                target, factor, offset = mapped[name]
                if factor != 1.0 or offset != 0.0:
                    if isinstance(value, bool) or not isinstance(value, (int, float)):
                        raise SSPError(f"{where}: MappingEntry {name!r} -> {target!r}: a LinearTransformation "
                                         f"of the non-numeric value {value!r}")
                    value = factor * value + offset
                name = target
            if prefix and not name.startswith(prefix):
                continue
            values[name[len(prefix):]] = value
    return values


# -- reading ---------------------------------------------------------------------------

#: the harness's annotation of ssd:DefaultExperiment: the step, algorithm and recording interval
ANNOTATION = "org.hexlow.pyharness"
_HARNESS = "https://hexlow.example.org/SSP/pyharness"
ET.register_namespace("pyharness", _HARNESS)
#: OSP libcosim's annotation of ssd:DefaultExperiment: its fixed-step (Jacobi) algorithm and step,
#: which it reads from a package when it is given no step
OSP_ANNOTATION = "com.opensimulationplatform"
_OSP = "http://opensimulationplatform.com/SSP/OSPAnnotations"
ET.register_namespace("osp", _OSP)
#: what is refused with a message rather than run wrongly
_UNSUPPORTED_ELEMENTS = {"SignalDictionary": "signal dictionaries", "SignalDictionaries": "signal dictionaries"}
_CONNECTION_TRANSFORMATIONS = ("BooleanMappingTransformation", "IntegerMappingTransformation",
                               "EnumerationMappingTransformation")


def _connectors(element: ET.Element, where: str) -> dict[str, Connector]:
    connectors: dict[str, Connector] = {}
    holder = element.find("ssd:Connectors", NS)
    for k in [] if holder is None else holder.findall("ssd:Connector", NS):
        cname = _require(k, "name", where)
        typed = next((t for t in k if t.tag.split("}")[-1] in _CONNECTOR_TYPES), None)
        connectors[cname] = Connector(
            name=cname,
            kind=_require(k, "kind", f"{where}: connector {cname}"),
            type="Real" if typed is None else typed.tag.split("}")[-1],
            unit="" if typed is None else typed.get("unit", ""),
            declared_type=None if typed is None else typed.get("name"),
        )
    return connectors


def _read_system(element: ET.Element, prefix: str, base: Path, confine: Path | None, where: str,
                 components: dict[str, Component], edges: list, system_connectors: set) -> None:
    """Components of ``element`` (and of the systems nested in it, named ``system/component``),
    into ``components``; its connections as edges between (element, connector) nodes, a
    system's own connectors being nodes of that system's path."""
    name_of = f"system {prefix or element.get('name')!r}"
    for tag, what in _UNSUPPORTED_ELEMENTS.items():
        if element.find(f"ssd:{tag}", NS) is not None:
            raise SSPError(f"{where}: {name_of}: {what} are not supported")
    for k in _connectors(element, f"{where}: {name_of}"):
        system_connectors.add((prefix, k))
    elements = element.find("ssd:Elements", NS)
    for c in [] if elements is None else elements:
        tag = c.tag.split("}")[-1]
        if tag not in ("Component", "System"):
            if tag in ("SignalDictionaryReference",):
                raise SSPError(f"{where}: {name_of}: signal dictionary references are not supported")
            continue
        name = _require(c, "name", where)
        if "/" in name or "." in name:
            raise SSPError(f"{where}: element name {name!r}: a name with '/' or '.' is not supported "
                             "(signals are named element.variable)")
        path = f"{prefix}/{name}" if prefix else name
        if path in components or any(p == path for p, _ in system_connectors):
            raise SSPError(f"{where}: two elements are named {path!r}")
        if tag == "System":
            _read_system(c, path, base, confine, where, components, edges, system_connectors)
            for key, value in _bindings(c, base, f"{where}: system {path!r}", confine).items():
                _bind(components, path, key, value, f"{where}: system {path!r}")
            continue
        kind = c.get("type", "application/x-fmu-sharedlibrary")
        if kind != "application/x-fmu-sharedlibrary":
            raise SSPError(f"{where}: component {path!r} has type {kind!r}; only FMUs are supported")
        implementation = c.get("implementation", "any")
        if implementation not in ("any", "CoSimulation", "ModelExchange"):
            raise SSPError(f"{where}: component {path!r}: implementation {implementation!r} is not "
                             "any, CoSimulation or ModelExchange")
        source = _require(c, "source", f"{where}: component {path!r}")
        components[path] = Component(path, _inside(base, source, confine, f"{where}: component {path!r}"),
                                     _connectors(c, f"{where}: component {path!r}"),
                                     _bindings(c, base, f"{where}: component {path!r}", confine),
                                     implementation)
    holder = element.find("ssd:Connections", NS)
    for k in [] if holder is None else holder.findall("ssd:Connection", NS):
        at = (f"{where}: connection {k.get('startElement') or '(system)'}.{k.get('startConnector')} -> "
              f"{k.get('endElement') or '(system)'}.{k.get('endConnector')}")
        factor, offset, transformed = 1.0, 0.0, False
        for transformation in k:
            kind = transformation.tag.split("}")[-1]
            if kind == "LinearTransformation":
                factor = _float(transformation.get("factor", "1"), f"{at}: LinearTransformation factor")
                offset = _float(transformation.get("offset", "0"), f"{at}: LinearTransformation offset")
                transformed = True
            elif kind in _CONNECTION_TRANSFORMATIONS:
                raise SSPError(f"{at}: a {kind} is not supported (only LinearTransformation)")

        def node(element_name: str | None) -> str:
            if not element_name:  # the system's own connector
                return prefix
            return f"{prefix}/{element_name}" if prefix else element_name

        edges.append(((node(k.get("startElement")), _require(k, "startConnector", at)),
                      (node(k.get("endElement")), _require(k, "endConnector", at)),
                      factor, offset, transformed, at))


def _bind(components: dict[str, Component], prefix: str, key: str, value: object, where: str) -> None:
    """A value bound at a system (``prefix``): ``component.variable``, relative to that system."""
    head, _, rest = key.partition(".")
    path = f"{prefix}/{head}" if prefix else head
    if path not in components or not rest:
        raise SSPError(f"{where}: system parameter {key!r} names no component.variable")
    components[path].parameters[rest] = value


def _flatten(components: dict[str, Component], edges: list, system_connectors: set) -> list[Connection]:
    """Connections from component to component, through the connectors of (nested) systems, with
    their linear transformations composed (end = factor * start + offset, applied in turn)."""
    out: dict[tuple, list] = {}
    for start, end, factor, offset, transformed, at in edges:
        for node in (start, end):
            if node[0] not in components and node not in system_connectors:
                raise SSPError(f"{at}: no element or system connector {node[0] or '(system)'}.{node[1]}")
        out.setdefault(start, []).append((end, factor, offset, transformed, at))
    connections = []
    for start in [n for n in out if n[0] in components]:
        stack = [(end, f, o, t, [start]) for end, f, o, t, _ in out[start]]
        while stack:
            node, factor, offset, transformed, seen = stack.pop()
            if node[0] in components:
                connections.append(Connection(start[0], start[1], node[0], node[1], factor, offset, transformed))
                continue
            if node in seen:
                continue
            for end, f, o, t, _ in out.get(node, []):
                stack.append((end, factor * f, offset * f + o, transformed or t, [*seen, node]))
    return connections


def _experiment(root: ET.Element, where: str) -> dict[str, object]:
    experiment = root.find("ssd:DefaultExperiment", NS)
    values: dict[str, object] = {}
    if experiment is None:
        return values
    for key, attribute in (("start_time", "startTime"), ("stop_time", "stopTime")):
        if experiment.get(attribute):
            values[key] = _float(experiment.get(attribute), f"{where}: DefaultExperiment {attribute}")
    # ssd:Annotations, as OMSimulator writes and libcosim reads them (libcosim finds no algorithm
    # under ssc:Annotations, what this writer wrote until 2026-12-19: still read)
    found = experiment.findall("ssd:Annotations/ssc:Annotation", NS) + experiment.findall(
        "ssc:Annotations/ssc:Annotation", NS)
    for annotation in found:
        if annotation.get("type") == OSP_ANNOTATION:
            fixed = annotation.find(f"{{{_OSP}}}Algorithm/{{{_OSP}}}FixedStepAlgorithm")
            if fixed is not None and fixed.get("baseStepSize"):
                values["jacobi_step"] = _float(fixed.get("baseStepSize"),
                                               f"{where}: DefaultExperiment annotation {OSP_ANNOTATION} baseStepSize")
            continue
        if annotation.get("type") != ANNOTATION:
            continue
        harness = annotation.find(f"{{{_HARNESS}}}Experiment")
        if harness is None:
            continue
        at = f"{where}: DefaultExperiment annotation {ANNOTATION}"
        if harness.get("stepSize"):
            values["step"] = _float(harness.get("stepSize"), f"{at} stepSize")
        if harness.get("recordInterval"):
            values["record_interval"] = _float(harness.get("recordInterval"), f"{at} recordInterval")
        if harness.get("algorithm"):
            values["algorithm"] = harness.get("algorithm")
    return values


def read_ssd(path: Path, base: Path | None = None, confine: Path | None = None) -> System:
    """Read ``path``; component sources resolve against ``base`` (default: its directory) and,
    with ``confine`` (a package's directory), must lie inside it.  Nested systems are flattened:
    their components are named ``system/component``, connections through the systems' connectors
    join the components at their ends."""
    path = Path(path)
    base = path.parent if base is None else base
    where = str(path)
    root = _root(path, "ssd", "SystemStructureDescription", "system structure description")
    system_element = root.find("ssd:System", NS)
    if system_element is None:
        raise SSPError(f"{path}: no <ssd:System>")
    components: dict[str, Component] = {}
    edges: list = []
    system_connectors: set = set()
    _read_system(system_element, "", base, confine, where, components, edges, system_connectors)
    connections = _flatten(components, edges, system_connectors)
    # parameters bound at system level are named component.variable
    for key, value in _bindings(system_element, base, f"{where}: system", confine).items():
        _bind(components, "", key, value, f"{where}: system")
    units = {}
    for u in root.findall("ssd:Units/ssc:Unit", NS):
        b = u.find("ssc:BaseUnit", NS)
        unit = _require(u, "name", where)
        units[unit] = {k: _float(v, f"{where}: unit {unit!r} BaseUnit {k}")
                       for k, v in (b.attrib if b is not None else {}).items()}
    return System(
        name=_require(root, "name", where),
        components=components,
        connections=connections,
        origin=path,
        units=units,
        **_experiment(root, where),
    )


def _extract(path: Path, target: Path, limit: int) -> None:
    """Every member of the package ``path`` into ``target``, counting the bytes written: more than
    ``limit`` in all is refused (whatever the headers claim).  Names are sanitised as ``extractall``
    does: no absolute paths, drives or ``..``."""
    written = 0
    try:
        with zipfile.ZipFile(path) as archive:
            if "SystemStructure.ssd" not in archive.namelist():
                raise SSPError(f"{path}: the package has no SystemStructure.ssd")
            if sum(i.file_size for i in archive.infolist()) > limit:
                raise SSPError(f"{path}: the package holds more than {limit / 2**20:.0f} MiB "
                                 "uncompressed; refused")
            for info in archive.infolist():
                parts = [p for p in PurePosixPath(info.filename.replace("\\", "/")).parts
                         if p not in ("/", ".", "..") and not p.endswith(":")]
                if not parts:
                    continue
                out = target.joinpath(*parts)
                if info.is_dir():
                    out.mkdir(parents=True, exist_ok=True)
                    continue
                out.parent.mkdir(parents=True, exist_ok=True)
                with archive.open(info) as source, open(out, "wb") as sink:
                    while block := source.read(1 << 20):
                        written += len(block)
                        if written > limit:
                            raise SSPError(f"{path}: the package holds more than {limit / 2**20:.0f} MiB "
                                             "uncompressed; refused")
                        sink.write(block)
    except zipfile.BadZipFile as error:
        raise SSPError(f"{path}: not an SSP package (not a zip file: {error})") from None
    except OSError as error:
        raise SSPError(f"{path}: cannot extract the package: {error}") from None


def read_ssp(path: Path, extract_to: Path | None = None, limit: int = MAX_PACKAGE_BYTES) -> System:
    """Read an ``.ssp`` package: its ``SystemStructure.ssd``, FMUs under ``resources/``.

    Without ``extract_to`` the package goes into a temporary directory that the
    system owns (``system.directory``): :meth:`System.close` removes it, and so
    does the system's garbage collection or the interpreter's exit.  Component
    and parameter-set sources must lie inside the package."""
    path = Path(path)
    owned = extract_to is None
    target = Path(tempfile.mkdtemp(prefix="sspsystem-") if owned else extract_to)
    try:
        _extract(path, target, limit)
        system = read_ssd(target / "SystemStructure.ssd", confine=target)
    except BaseException:
        if owned:
            shutil.rmtree(target, ignore_errors=True)
        raise
    system.origin = path
    if owned:
        system.directory = target
        weakref.finalize(system, shutil.rmtree, str(target), True)
    return system


def read_system(path: Path) -> System:
    path = Path(path)
    if not path.exists():
        raise SSPError(f"{path}: no such system description")
    return read_ssp(path) if path.suffix == ".ssp" else read_ssd(path)


# -- writing ---------------------------------------------------------------------------


def write_ssd(system: System, path: Path, source_of=None, parameter_sources: dict[str, str] | None = None,
              units: dict[str, tuple[dict[str, int], float]] | None = None) -> None:
    """Write ``system`` as an SSD at ``path``.

    ``source_of(component)`` gives the ``source`` URI to write (default: relative to
    ``path``'s directory).  ``parameter_sources`` maps a component to an ``.ssv``
    file to reference instead of inline values.  ``units`` adds ``ssd:Units``.
    """
    path = Path(path)
    root = ET.Element(_q("ssd", "SystemStructureDescription"), version="1.0", name=system.name,
                      generationTool="HexLow pyharness")
    system_element = ET.SubElement(root, _q("ssd", "System"), name=system.name)
    elements = ET.SubElement(system_element, _q("ssd", "Elements"))
    for c in system.components.values():
        source = source_of(c) if source_of else _relative(c.source, path.parent)
        e = ET.SubElement(elements, _q("ssd", "Component"), name=c.name,
                          type="application/x-fmu-sharedlibrary", source=source)
        if c.connectors:
            holder = ET.SubElement(e, _q("ssd", "Connectors"))
            for k in c.connectors.values():
                ke = ET.SubElement(holder, _q("ssd", "Connector"), name=k.name, kind=k.kind)
                attributes = {"unit": k.unit} if k.unit and k.type == "Real" else {}
                if k.type == "Enumeration" and k.declared_type:
                    attributes["name"] = k.declared_type
                ET.SubElement(ke, _q("ssc", k.type), **attributes)
        if c.parameters or (parameter_sources and c.name in parameter_sources):
            bindings = ET.SubElement(e, _q("ssd", "ParameterBindings"))
            if parameter_sources and c.name in parameter_sources:
                ET.SubElement(bindings, _q("ssd", "ParameterBinding"), source=parameter_sources[c.name])
            else:
                binding = ET.SubElement(bindings, _q("ssd", "ParameterBinding"))
                values = ET.SubElement(binding, _q("ssd", "ParameterValues"))
                values.append(_parameter_set_element(c.name, c.parameters))
    if system.connections:
        holder = ET.SubElement(system_element, _q("ssd", "Connections"))
        for k in system.connections:
            ke = ET.SubElement(holder, _q("ssd", "Connection"), startElement=k.start_element,
                               startConnector=k.start_connector, endElement=k.end_element,
                               endConnector=k.end_connector)
            if k.declares_transformation:
                ET.SubElement(ke, _q("ssc", "LinearTransformation"), factor=repr(k.factor),
                              offset=repr(k.offset))
    if units:
        holder = ET.SubElement(root, _q("ssd", "Units"))
        for name, (exponents, factor) in sorted(units.items()):
            u = ET.SubElement(holder, _q("ssc", "Unit"), name=name)
            attributes = {k: str(v) for k, v in exponents.items() if v}
            if factor != 1.0:
                attributes["factor"] = repr(factor)
            ET.SubElement(u, _q("ssc", "BaseUnit"), **attributes)
    harness = {key: value for key, value in (("stepSize", system.step), ("algorithm", system.algorithm),
                                             ("recordInterval", system.record_interval)) if value is not None}
    if system.start_time is not None or system.stop_time is not None or harness or system.jacobi_step:
        attributes = {}
        if system.start_time is not None:
            attributes["startTime"] = repr(system.start_time)
        if system.stop_time is not None:
            attributes["stopTime"] = repr(system.stop_time)
        experiment = ET.SubElement(root, _q("ssd", "DefaultExperiment"), **attributes)
        annotations = ET.SubElement(experiment, _q("ssd", "Annotations")) if harness or system.jacobi_step else None
        if harness:
            # SSP 1.0 has no step or algorithm: the harness's own annotation, which other tools skip
            annotation = ET.SubElement(annotations, _q("ssc", "Annotation"), type=ANNOTATION)
            ET.SubElement(annotation, f"{{{_HARNESS}}}Experiment",
                          **{k: v if isinstance(v, str) else repr(float(v)) for k, v in harness.items()})
        if system.jacobi_step:
            # libcosim's fixed-step algorithm is a Jacobi master: the step at which it flies right
            annotation = ET.SubElement(annotations, _q("ssc", "Annotation"), type=OSP_ANNOTATION)
            algorithm = ET.SubElement(annotation, f"{{{_OSP}}}Algorithm")
            ET.SubElement(algorithm, f"{{{_OSP}}}FixedStepAlgorithm", baseStepSize=repr(float(system.jacobi_step)))
    ET.indent(root, space="  ")
    ET.ElementTree(root).write(path, encoding="utf-8", xml_declaration=True)


def _relative(target: Path, start: Path) -> str:
    import os

    return Path(os.path.relpath(Path(target).resolve(), Path(start).resolve())).as_posix()
