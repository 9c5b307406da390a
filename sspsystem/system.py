"""The co-simulation system: components (FMUs), their connectors, connections, parameters.

This is the in-memory form of an SSP System Structure Description; :mod:`sspsystem.ssp`
reads and writes it.  :func:`check_against_fmus` is the ``validate`` of the CLI:
every connector exists in its FMU with the declared kind, type and unit, every
input is fed at most once, and units follow SSP 1.0: a connection to or from a
unitless connector joins anything (noted), two different declared units need a
declared ``LinearTransformation`` (an identity one included).
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass, field
from pathlib import Path

from sspsystem.errors import SSPError

__all__ = ["Component", "Connection", "Connector", "System", "check_against_fmus"]


@dataclass
class Connector:
    name: str
    kind: str  # input, output, parameter, calculatedParameter
    type: str = "Real"  # Real, Integer, Boolean, Enumeration, String or Binary (ssc:<type>)
    unit: str = ""
    declared_type: str | None = None  # an Enumeration's type name (ssc:Enumeration name=)


@dataclass
class Component:
    name: str
    source: Path  # the FMU, resolved against the description's directory
    connectors: dict[str, Connector] = field(default_factory=dict)
    parameters: dict[str, object] = field(default_factory=dict)
    #: SSP's ``implementation``: any, CoSimulation or ModelExchange (the interface to use)
    implementation: str = "any"


@dataclass(frozen=True)
class Connection:
    start_element: str
    start_connector: str
    end_element: str
    end_connector: str
    factor: float = 1.0  # a declared linear conversion: end = factor * start + offset
    offset: float = 0.0
    #: the connection carries an ``ssc:LinearTransformation`` (an identity one included): the
    #: description's word that its units are meant, whatever they are
    transformed: bool = False

    @property
    def start(self) -> str:
        return f"{self.start_element}.{self.start_connector}"

    @property
    def end(self) -> str:
        return f"{self.end_element}.{self.end_connector}"

    @property
    def converts(self) -> bool:
        return self.factor != 1.0 or self.offset != 0.0

    @property
    def declares_transformation(self) -> bool:
        return self.transformed or self.converts


@dataclass
class System:
    name: str
    components: dict[str, Component]
    connections: list[Connection]
    origin: Path | None = None  # the .ssd or .ssp it was read from
    start_time: float | None = None
    stop_time: float | None = None
    #: the harness's DefaultExperiment annotation (what ``package`` writes): step, algorithm and
    #: the recording interval of the run the package was made from
    step: float | None = None
    algorithm: str | None = None
    record_interval: float | None = None
    #: the step for a fixed-step Jacobi tool (OSP libcosim's annotation of the DefaultExperiment)
    jacobi_step: float | None = None
    units: dict[str, dict[str, float]] = field(default_factory=dict)
    #: a temporary directory the system's files live in (an extracted .ssp): removed by close()
    directory: Path | None = None

    def close(self) -> None:
        """Remove the temporary directory of an extracted package (its FMUs are loaded by then)."""
        if self.directory is not None:
            shutil.rmtree(self.directory, ignore_errors=True)
            self.directory = None

    def component(self, name: str, where: str) -> Component:
        try:
            return self.components[name]
        except KeyError:
            raise SSPError(f"{where}: no component {name!r} in system {self.name!r} "
                             f"(components: {', '.join(self.components)})") from None


def check_against_fmus(system: System, fmus: dict[str, object]) -> list[str]:
    """Check wiring, types and units against the loaded FMUs; raise on the first error.

    Returns warnings (things that are legal but worth saying).
    """
    where = str(system.origin or system.name)
    warnings: list[str] = []
    for component in system.components.values():
        fmu = fmus[component.name]
        for connector in component.connectors.values():
            v = fmu.variable(connector.name, f"{where}: component {component.name!r}")
            expected = {"input": {"input"}, "output": {"output"},
                        "parameter": {"parameter"}, "calculatedParameter": {"calculatedParameter"}}
            if v.causality not in expected.get(connector.kind, {connector.kind}):
                raise SSPError(f"{where}: connector {component.name}.{connector.name} is declared "
                                 f"{connector.kind!r} but the FMU's variable is {v.causality!r}")
            if v.type != connector.type:
                raise SSPError(f"{where}: connector {component.name}.{connector.name} is declared "
                                 f"{connector.type} but the FMU's variable is {v.type}")
            if (connector.type == "Enumeration" and connector.declared_type and v.declared_type
                    and connector.declared_type != v.declared_type):
                raise SSPError(f"{where}: connector {component.name}.{connector.name} is declared of "
                                 f"enumeration {connector.declared_type!r} but the FMU's variable is of "
                                 f"{v.declared_type!r}")
            if connector.unit and v.unit and connector.unit != v.unit:
                raise SSPError(f"{where}: connector {component.name}.{connector.name} has unit "
                                 f"{connector.unit!r} but the FMU's variable has {v.unit!r}")
    fed: dict[str, str] = {}
    for c in system.connections:
        start = system.component(c.start_element, f"{where}: connection {c.start} -> {c.end}")
        end = system.component(c.end_element, f"{where}: connection {c.start} -> {c.end}")
        a = fmus[start.name].variable(c.start_connector, f"{where}: connection {c.start} -> {c.end}")
        b = fmus[end.name].variable(c.end_connector, f"{where}: connection {c.start} -> {c.end}")
        if a.causality not in ("output", "calculatedParameter", "parameter"):
            raise SSPError(f"{where}: connection {c.start} -> {c.end} starts at a {a.causality}, "
                             "not an output")
        if b.causality != "input":
            raise SSPError(f"{where}: connection {c.start} -> {c.end} ends at a {b.causality}, "
                             "not an input")
        if a.type != b.type:
            raise SSPError(f"{where}: connection {c.start} -> {c.end} joins {a.type} to {b.type}")
        if a.type == "Enumeration" and a.items and b.items and a.items != b.items:
            warnings.append(f"connection {c.start} -> {c.end} joins enumeration {a.declared_type!r} to "
                            f"{b.declared_type!r}, whose items differ: the integer passes as it is")
        # the unit of a connector: the FMU's, or the description's where the FMU declares none
        unit_a = a.unit or getattr(start.connectors.get(c.start_connector), "unit", "")
        unit_b = b.unit or getattr(end.connectors.get(c.end_connector), "unit", "")
        if unit_a and unit_b and unit_a != unit_b and not c.declares_transformation:
            raise SSPError(f"{where}: connection {c.start} -> {c.end} joins unit {unit_a!r} to "
                             f"{unit_b!r}; declare a LinearTransformation to convert (factor=\"1\" "
                             "if the values are meant as they are)")
        if a.type == "Real" and bool(unit_a) != bool(unit_b) and not c.declares_transformation:
            # SSP 1.0: a connector without a unit takes whatever it is given
            warnings.append(f"connection {c.start} -> {c.end} joins unit {unit_a or unit_b!r} to a "
                            "connector without a unit: the values pass unconverted")
        if c.converts and a.type != "Real":
            raise SSPError(f"{where}: connection {c.start} -> {c.end}: only Real signals convert")
        if c.end in fed:
            raise SSPError(f"{where}: input {c.end} is fed twice ({fed[c.end]} and {c.start})")
        fed[c.end] = c.start
    for component in system.components.values():
        fmu = fmus[component.name]
        for name in component.parameters:
            v = fmu.variable(name, f"{where}: parameter binding of {component.name!r}")
            if not v.settable:
                raise SSPError(f"{where}: parameter binding {component.name}.{name}: it is "
                                 f"{v.why_not_settable()}; it cannot be set")
        unfed = [n for n, v in fmu.variables.items()
                 if v.causality == "input" and f"{component.name}.{n}" not in fed]
        if unfed:
            warnings.append(f"{component.name}: inputs not connected, held at their start values: "
                            + ", ".join(unfed))
    return warnings
