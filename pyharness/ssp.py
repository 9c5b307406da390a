"""SSP 1.0 System Structure Descriptions: read ``.ssd`` files and ``.ssp`` packages, write ``.ssd``.

Only the standard is used, no tool-specific annotations, so a description opens
in other SSP tools: ``ssd:Component`` elements with ``ssd:Connectors`` (kind,
type and unit), ``ssd:Connections`` with an optional ``ssc:LinearTransformation``
(a declared unit conversion), ``ssd:ParameterBindings`` with inline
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

from pyharness.errors import InputError
from pyharness.system import Component, Connection, Connector, System

__all__ = ["MAX_PACKAGE_BYTES", "NS", "read_parameter_set", "read_ssd", "read_ssp", "read_system", "write_parameter_set",
           "write_ssd"]

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
}
for _prefix, _uri in NS.items():
    ET.register_namespace(_prefix, _uri)

_TYPES = ("Real", "Integer", "Boolean", "Enumeration", "String")
#: the most an .ssp package may hold, uncompressed (a zip bomb is refused, not extracted)
MAX_PACKAGE_BYTES = 1 << 30
_BASE_UNITS = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")


def _q(prefix: str, tag: str) -> str:
    return f"{{{NS[prefix]}}}{tag}"


def _require(element: ET.Element, attribute: str, where: str) -> str:
    value = element.get(attribute)
    if value is None:
        raise InputError(f"{where}: <{element.tag.split('}')[-1]}> has no {attribute!r} attribute")
    return value


# -- parameter values (.ssv and inline) --------------------------------------------------


def _parameter_values(parameter_set: ET.Element, where: str) -> dict[str, object]:
    values: dict[str, object] = {}
    parameters = parameter_set.find("ssv:Parameters", NS)
    for p in [] if parameters is None else parameters.findall("ssv:Parameter", NS):
        name = _require(p, "name", where)
        typed = next((c for c in p if c.tag.split("}")[-1] in _TYPES), None)
        if typed is None:
            raise InputError(f"{where}: parameter {name!r} has no Real, Integer, Boolean, Enumeration "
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
            raise InputError(f"{where}: parameter {name!r}: {text!r} is not a {kind}") from None
    return values


def _float(text: str | None, where: str) -> float:
    """``text`` as a finite number; raises :class:`InputError` naming ``where``."""
    try:
        value = float(text)
    except (TypeError, ValueError):
        raise InputError(f"{where}: {text!r} is not a number") from None
    if not math.isfinite(value):
        raise InputError(f"{where}: {text!r} is not a finite number")
    return value


def _inside(base: Path, source: str, confine: Path | None, where: str) -> Path:
    """``source`` resolved against ``base``; inside ``confine`` (a package's directory) when given."""
    path = (base / source).resolve()
    if confine is not None and not path.is_relative_to(confine.resolve()):
        raise InputError(f"{where}: source {source!r} points outside the package; a package's "
                         "components and parameter sets must be inside it")
    return path


def _root(path: Path, namespace: str, tag: str, what: str) -> ET.Element:
    """The root element of ``path``, which must be ``namespace:tag``."""
    try:
        root = ET.parse(path).getroot()
    except (OSError, ET.ParseError) as error:
        raise InputError(f"{path}: {error}") from None
    if root.tag != _q(namespace, tag):
        raise InputError(f"{path}: not an SSP {what} (root is {root.tag})")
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


def _bindings(element: ET.Element, base: Path, where: str, confine: Path | None = None) -> dict[str, object]:
    values: dict[str, object] = {}
    bindings = element.find("ssd:ParameterBindings", NS)
    for binding in [] if bindings is None else bindings.findall("ssd:ParameterBinding", NS):
        prefix = binding.get("prefix", "")
        source = binding.get("source")
        inline = binding.find("ssd:ParameterValues/ssv:ParameterSet", NS)
        if source is not None:
            found = read_parameter_set(_inside(base, source, confine, f"{where}: ParameterBinding"))
        elif inline is not None:
            found = _parameter_values(inline, where)
        else:
            raise InputError(f"{where}: a ParameterBinding needs a source or inline ParameterValues")
        for name, value in found.items():
            if prefix and not name.startswith(prefix):
                continue
            values[name[len(prefix):]] = value
    return values


# -- reading ---------------------------------------------------------------------------


def read_ssd(path: Path, base: Path | None = None, confine: Path | None = None) -> System:
    """Read ``path``; component sources resolve against ``base`` (default: its directory) and,
    with ``confine`` (a package's directory), must lie inside it."""
    path = Path(path)
    base = path.parent if base is None else base
    where = str(path)
    root = _root(path, "ssd", "SystemStructureDescription", "system structure description")
    system_element = root.find("ssd:System", NS)
    if system_element is None:
        raise InputError(f"{path}: no <ssd:System>")
    components: dict[str, Component] = {}
    elements = system_element.find("ssd:Elements", NS)
    for c in [] if elements is None else elements:
        tag = c.tag.split("}")[-1]
        if tag == "System":
            raise InputError(f"{where}: nested systems are not supported (system {c.get('name')!r})")
        if tag != "Component":
            continue
        name = _require(c, "name", where)
        kind = c.get("type", "application/x-fmu-sharedlibrary")
        if kind != "application/x-fmu-sharedlibrary":
            raise InputError(f"{where}: component {name!r} has type {kind!r}; only FMUs are supported")
        if name in components:
            raise InputError(f"{where}: two components are named {name!r}")
        source = _require(c, "source", f"{where}: component {name!r}")
        connectors: dict[str, Connector] = {}
        holder = c.find("ssd:Connectors", NS)
        for k in [] if holder is None else holder.findall("ssd:Connector", NS):
            cname = _require(k, "name", f"{where}: component {name!r}")
            typed = next((t for t in k if t.tag.split("}")[-1] in _TYPES), None)
            connectors[cname] = Connector(
                name=cname,
                kind=_require(k, "kind", f"{where}: connector {name}.{cname}"),
                type="Real" if typed is None else typed.tag.split("}")[-1],
                unit="" if typed is None else typed.get("unit", ""),
                declared_type=None if typed is None else typed.get("name"),
            )
        components[name] = Component(name, _inside(base, source, confine, f"{where}: component {name!r}"),
                                     connectors, _bindings(c, base, f"{where}: component {name!r}", confine))
    connections: list[Connection] = []
    holder = system_element.find("ssd:Connections", NS)
    for k in [] if holder is None else holder.findall("ssd:Connection", NS):
        linear = k.find("ssc:LinearTransformation", NS)
        at = (f"{where}: connection {k.get('startElement')}.{k.get('startConnector')} -> "
              f"{k.get('endElement')}.{k.get('endConnector')}: LinearTransformation")
        factor = _float(linear.get("factor", "1"), f"{at} factor") if linear is not None else 1.0
        offset = _float(linear.get("offset", "0"), f"{at} offset") if linear is not None else 0.0
        connections.append(Connection(
            _require(k, "startElement", where), _require(k, "startConnector", where),
            _require(k, "endElement", where), _require(k, "endConnector", where), factor, offset,
            transformed=linear is not None))
    # parameters bound at system level are named component.variable
    for key, value in _bindings(system_element, base, f"{where}: system", confine).items():
        head, _, rest = key.partition(".")
        if head not in components or not rest:
            raise InputError(f"{where}: system parameter {key!r} names no component.variable")
        components[head].parameters[rest] = value
    experiment = root.find("ssd:DefaultExperiment", NS)
    units = {}
    for u in root.findall("ssd:Units/ssc:Unit", NS):
        b = u.find("ssc:BaseUnit", NS)
        unit = _require(u, "name", where)
        units[unit] = {k: _float(v, f"{where}: unit {unit!r} BaseUnit {k}")
                       for k, v in (b.attrib if b is not None else {}).items()}

    def experiment_time(key: str) -> float | None:
        if experiment is None or not experiment.get(key):
            return None
        return _float(experiment.get(key), f"{where}: DefaultExperiment {key}")

    return System(
        name=_require(root, "name", where),
        components=components,
        connections=connections,
        origin=path,
        start_time=experiment_time("startTime"),
        stop_time=experiment_time("stopTime"),
        units=units,
    )


def _extract(path: Path, target: Path, limit: int) -> None:
    """Every member of the package ``path`` into ``target``, counting the bytes written: more than
    ``limit`` in all is refused (whatever the headers claim).  Names are sanitised as ``extractall``
    does: no absolute paths, drives or ``..``."""
    written = 0
    try:
        with zipfile.ZipFile(path) as archive:
            if "SystemStructure.ssd" not in archive.namelist():
                raise InputError(f"{path}: the package has no SystemStructure.ssd")
            if sum(i.file_size for i in archive.infolist()) > limit:
                raise InputError(f"{path}: the package holds more than {limit / 2**20:.0f} MiB "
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
                            raise InputError(f"{path}: the package holds more than {limit / 2**20:.0f} MiB "
                                             "uncompressed; refused")
                        sink.write(block)
    except zipfile.BadZipFile as error:
        raise InputError(f"{path}: not an SSP package (not a zip file: {error})") from None
    except OSError as error:
        raise InputError(f"{path}: cannot extract the package: {error}") from None


def read_ssp(path: Path, extract_to: Path | None = None, limit: int = MAX_PACKAGE_BYTES) -> System:
    """Read an ``.ssp`` package: its ``SystemStructure.ssd``, FMUs under ``resources/``.

    Without ``extract_to`` the package goes into a temporary directory that the
    system owns (``system.directory``): :meth:`System.close` removes it, and so
    does the system's garbage collection or the interpreter's exit.  Component
    and parameter-set sources must lie inside the package."""
    path = Path(path)
    owned = extract_to is None
    target = Path(tempfile.mkdtemp(prefix="pyharness-ssp-") if owned else extract_to)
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
        raise InputError(f"{path}: no such system description")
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
    if system.start_time is not None or system.stop_time is not None:
        attributes = {}
        if system.start_time is not None:
            attributes["startTime"] = repr(system.start_time)
        if system.stop_time is not None:
            attributes["stopTime"] = repr(system.stop_time)
        ET.SubElement(root, _q("ssd", "DefaultExperiment"), **attributes)
    ET.indent(root, space="  ")
    ET.ElementTree(root).write(path, encoding="utf-8", xml_declaration=True)


def _relative(target: Path, start: Path) -> str:
    import os

    return Path(os.path.relpath(Path(target).resolve(), Path(start).resolve())).as_posix()
