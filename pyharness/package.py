"""SSP 1.0 packages: a scenario as one ``.ssp`` file that other SSP tools open.

The package holds ``SystemStructure.ssd`` (components, connectors with units,
connections, parameter bindings that reference ``.ssv`` files), one
``resources/<component>.ssv`` parameter set per component with everything the
scenario sets, the FMUs under ``resources/``, ``ssd:Units`` with SI base units,
and ``ssd:DefaultExperiment`` with the scenario's span, and in the harness's
annotation (``org.hexlow.pyharness``) its step, algorithm and recording interval,
which ``python -m pyharness run X.ssp`` reads back.
"""

from __future__ import annotations

import tempfile
import zipfile
from pathlib import Path

from sspsystem.units import base_units
from pyharness.errors import InputError
from pyharness.fmu import FMUInstance
from sspsystem.files import write_atomic
from pyharness.runner import prepare
from pyharness.scenario import Scenario
from sspsystem.ssp import write_parameter_set, write_ssd
from sspsystem.system import Connector, System

__all__ = ["PARAMETER_SET", "package_scenario"]

#: the name of every component's parameter set (``ssv:ParameterSet name``): one name, so that the
#: tools that apply a package's values set by set name apply them all (OSP libcosim's default
#: takes each component's first set; ecos applies the sets of the one name it is given)
PARAMETER_SET = "initialValues"


def package_scenario(scenario: Scenario, path: Path, fmu_directory: Path | None = None) -> Path:
    """Write ``scenario`` (with its controller choice and parameters) as ``path`` (.ssp);
    ``fmu_directory``: where its FMUs are taken from, by file name (``fmus/fmi3``: a package of
    the FMI 3.0 FMUs, ``make ssp3``)."""
    prepared = prepare(scenario, fmu_directory)
    try:
        system = prepared.system
        fmus: dict[str, FMUInstance] = prepared.fmus
        # connectors of every connected variable, typed and with the FMU's unit
        for c in system.connections:
            for instance, name in ((c.start_element, c.start_connector), (c.end_element, c.end_connector)):
                v = fmus[instance].variables[name]
                system.components[instance].connectors.setdefault(
                    name, Connector(name, v.causality, v.type, v.unit,
                                    v.declared_type if v.type == "Enumeration" else None))
        units = {}
        for component in system.components.values():
            for k in component.connectors.values():
                if k.unit and (parsed := base_units(k.unit)) is not None:
                    units[k.unit] = parsed
        sources = {}
        resources: dict[str, Path] = {}
        for component in system.components.values():
            resources.setdefault(component.source.name, component.source)
        run = prepared.scenario.run  # the resolved experiment
        packaged = System(system.name, dict(system.components), system.connections,
                          start_time=run.start_time, stop_time=run.stop_time, step=run.step,
                          algorithm=run.algorithm, record_interval=prepared.scenario.record.interval,
                          jacobi_step=run.jacobi_step if run.jacobi_step is not None else run.step)
        with tempfile.TemporaryDirectory(prefix="pyharness-ssp-") as work:
            root = Path(work)
            (root / "resources").mkdir()
            for name, values in prepared.parameters.items():
                if values:
                    write_parameter_set(root / "resources" / f"{name}.ssv", PARAMETER_SET, values)
                    sources[name] = f"resources/{name}.ssv"
            write_ssd(packaged, root / "SystemStructure.ssd",
                      source_of=lambda c: f"resources/{c.source.name}",
                      parameter_sources=sources, units=units)

            def archive(temporary: Path) -> None:
                with zipfile.ZipFile(temporary, "w", zipfile.ZIP_DEFLATED) as zipped:
                    zipped.write(root / "SystemStructure.ssd", "SystemStructure.ssd")
                    for ssv in sorted((root / "resources").glob("*.ssv")):
                        zipped.write(ssv, f"resources/{ssv.name}")
                    for name, source in sorted(resources.items()):
                        if not source.exists():
                            raise InputError(f"{source}: no such FMU")
                        zipped.write(source, f"resources/{name}")

            write_atomic(path, archive)
    finally:
        prepared.close()
    return path
