"""The experiment of a run: its span, step, algorithm and recording interval, and where each came from.

Precedence, key by key (docs/harness.md, "The experiment"):

1. the scenario's ``[run]`` (and ``--set run.*``), ``[record] interval`` (and, for a scenario
   changed in code, any key off its default);
2. the system description's ``ssd:DefaultExperiment`` (``startTime``, ``stopTime``, and the step,
   algorithm and recording interval of the harness's own annotation, which ``package`` writes;
   the recording interval is kept when the step comes from elsewhere, and must be a multiple of it);
3. the FMUs' ``DefaultExperiment`` (``startTime``, ``stopTime``, ``stepSize``): the first
   component in the description's order that declares the key; another that declares a
   different value is a warning;
4. the harness's defaults (0 to 1 s at 1 ms, Gauss-Seidel, a row every step).

The tolerance is the scenario's ``run.tolerance``, else each FMU's own DefaultExperiment
tolerance (:class:`~pyharness.fmu.FMUInstance`), given to its ``fmi2SetupExperiment``.

The result goes into ``run.json`` as ``experiment``: every key's value and its source.
"""

from __future__ import annotations

from dataclasses import fields, replace

from pyharness.errors import InputError
from pyharness.scenario import Record, Run, Scenario, check_span_of, check_validity
from sspsystem.ssp import OSP_ANNOTATION
from sspsystem.system import System

__all__ = ["resolve_experiment"]

_FMU_KEYS = {"start_time": "startTime", "stop_time": "stopTime", "step": "stepSize"}


def _fmu_value(fmus: dict, key: str, where: str, warnings: list[str]) -> tuple[float, str] | None:
    found = []
    for name, fmu in fmus.items():
        experiment = fmu.model_description.defaultExperiment
        text = None if experiment is None else getattr(experiment, _FMU_KEYS[key], None)
        if text is None:
            continue
        try:
            found.append((float(text), name))
        except (TypeError, ValueError):
            raise InputError(f"{fmu.path}: DefaultExperiment {_FMU_KEYS[key]} {text!r} is not a number "
                             f"({where})") from None
    if not found:
        return None
    value, name = found[0]
    others = [f"{n} ({v:g})" for v, n in found[1:] if v != value]
    if others:
        warnings.append(f"experiment: {key} = {value:g} from FMU {name}'s DefaultExperiment; "
                        f"{', '.join(others)} declare{'s' if len(others) == 1 else ''} another")
    return value, f"FMU {name}"


def _tolerance(run: Run) -> dict:
    """The tolerance's record: the scenario's, else each FMU's own (run.json ``fmus.NAME.tolerance``)."""
    if run.tolerance is not None:
        return {"value": run.tolerance, "from": "scenario"}
    return {"value": None, "from": "each FMU's DefaultExperiment (fmus.NAME.tolerance)"}


def resolve_experiment(scenario: Scenario, system: System, fmus: dict) -> tuple[Scenario, dict, list[str]]:
    """``scenario`` with every key of its experiment resolved, the ``experiment`` record of
    run.json, and warnings.  Raises :class:`InputError` when the resolved span and step do not fit
    (naming where each came from)."""
    warnings: list[str] = []
    given = scenario.run_given
    run = scenario.run
    origin = f"system {system.origin}" if system.origin is not None else f"system {system.name}"
    if given is None:  # a scenario made in code gives every key
        record = {f.name: {"value": getattr(run, f.name), "from": "scenario"} for f in fields(Run)
                  if f.name in ("start_time", "stop_time", "step", "algorithm")}
        record["record_interval"] = {"value": scenario.record.interval, "from": "scenario"}
        record["tolerance"] = _tolerance(run)
        return scenario, record, warnings
    where = str(scenario.path)
    defaults = Run()
    # a key set in code (dataclasses.replace) off its default counts as given too
    given = given | {k for k in ("start_time", "stop_time", "step", "algorithm")
                     if getattr(run, k) != getattr(defaults, k)}
    values, record = {}, {}
    from_system = {"start_time": system.start_time, "stop_time": system.stop_time, "step": system.step,
                   "algorithm": system.algorithm}
    for key in ("start_time", "stop_time", "step", "algorithm"):
        if key in given:
            value, source = getattr(run, key), "scenario"
        elif from_system[key] is not None:
            value, source = from_system[key], f"{origin} DefaultExperiment"
        elif key in _FMU_KEYS and (found := _fmu_value(fmus, key, where, warnings)) is not None:
            value, source = found[0], f"{found[1]} DefaultExperiment"
        else:
            value, source = getattr(defaults, key), "default"
        values[key] = value
        record[key] = {"value": value, "from": source}
    # a Jacobi run of a system that says which step a Jacobi master needs (the OSP annotation
    # `package` writes, run.jacobi_step) takes that step, unless the scenario gives one
    if values["algorithm"] == "jacobi" and "step" not in given and system.jacobi_step is not None:
        values["step"] = system.jacobi_step
        record["step"] = {"value": system.jacobi_step, "from": f"{origin} DefaultExperiment ({OSP_ANNOTATION})"}
    interval, source = scenario.record.interval, "scenario"
    # the system's recording interval is kept whatever the step (a step that does not divide it is
    # bad input below, naming both): a finer step records as often as the package says
    if interval is None and system.record_interval is not None:
        interval, source = system.record_interval, f"{origin} DefaultExperiment"
    record["record_interval"] = {"value": interval, "from": source if interval is not None else "default"}
    record["tolerance"] = _tolerance(run)
    resolved = replace(run, **values)
    sources = ", ".join(f"{k} {record[k]['value']!r} from {record[k]['from']}"
                        for k in ("start_time", "stop_time", "step"))
    if resolved.algorithm not in ("gauss-seidel", "jacobi"):
        raise InputError(f"{where}: algorithm {resolved.algorithm!r} ({record['algorithm']['from']}) is not "
                         "gauss-seidel or jacobi")
    if resolved.algorithm == "jacobi" and resolved.jacobi_step is not None and resolved.step > resolved.jacobi_step:
        warnings.append(f"experiment: a Jacobi master at step {resolved.step:g} (from {record['step']['from']}); "
                        f"run.jacobi_step says this system needs {resolved.jacobi_step:g} for the same flight")
    check_span_of(resolved, f"{where}: the experiment ({sources}): run")
    out = replace(scenario, run=resolved, record=Record(scenario.record.signals, interval), run_given=None)
    check_validity(out, f"{where}: the experiment ({sources}, record interval {interval!r} from {source})")
    return out, record, warnings
