"""A scenario in, a run out: load the system, check it, simulate, measure, write.

:func:`prepare` does everything but stepping (it is ``validate``): besides the
wiring, every parameter value against its FMU variable's type, ``min`` and
``max``, the metrics' signals against the recorded ones, and the recording's
size against the memory available.  :func:`simulate` runs and returns a
:class:`~pyharness.results.RunResult` whether the run completed, failed, timed
out or was interrupted, streaming it to a :class:`~pyharness.results.RunWriter`
as it goes; :func:`run_scenario` also writes it to disk, and turns SIGINT and
SIGTERM into an interrupted run that keeps what it computed.
"""

from __future__ import annotations

import contextlib
import fnmatch
import os
import platform
import signal
import threading
import time as wallclock
from dataclasses import dataclass, field, replace
from pathlib import Path

import fmpy
import numpy as np

from pyharness import __version__
from pyharness.checks import check_signals
from pyharness.errors import (
    EXIT_SIMULATION_FAILED,
    InputError,
    RunInterrupted,
    RunTerminated,
    RunTimeout,
    SimulationError,
)
from pyharness.experiment import resolve_experiment
from pyharness.arrays import check_wide_connections, expand_array_connections, expand_array_pattern
from pyharness.bus import TEXT_TYPES
from pyharness.fmu import FMUInstance
from pyharness.loading import open_fmu
from pyharness.inputs import InputTable, read_inputs
from pyharness.master import Master
from pyharness.ordering import Ordering, order_components
from pyharness.results import Recorder, RunResult, RunWriter, SharedRecording, write_strings
from pyharness.scenario import Scenario
from sspsystem.ssp import read_system
from sspsystem.system import Component, System, check_against_fmus

__all__ = ["Prepared", "load_system", "prepare", "recording_rows", "run_scenario", "simulate"]


@dataclass
class Prepared:
    scenario: Scenario
    system: System
    fmus: dict[str, FMUInstance]
    ordering: Ordering
    recorded: list[str]
    parameters: dict[str, dict[str, object]]
    warnings: list[str]
    #: recorded String signals (strings.csv beside results.csv)
    recorded_strings: list[str] = field(default_factory=list)
    #: every key of the experiment and where it came from (pyharness.experiment)
    experiment: dict = field(default_factory=dict)
    #: the input file's table ([inputs] file, --inputs), None without one
    inputs: InputTable | None = None

    def close(self) -> None:
        temporary = self.system.directory is not None  # an extracted .ssp: its FMU files go too
        for fmu in self.fmus.values():
            fmu.free(reuse=not temporary)
        self.system.close()


def load_system(path: Path) -> System:
    """The system of an ``.ssd``, an ``.ssp``, or an ``.fmu`` alone: a system of one component
    named after the file (``Feedthrough.fmu``: ``Feedthrough``), its experiment the FMU's."""
    path = Path(path)
    if path.suffix != ".fmu":
        return read_system(path)
    if not path.exists():
        raise InputError(f"{path}: no such FMU")
    name = "".join(ch if ch.isalnum() or ch in "_-" else "_" for ch in path.stem) or "fmu"
    return System(name, {name: Component(name, path.resolve())}, [], origin=path)


def _recorded(scenario: Scenario, system: System, fmus: dict[str, FMUInstance]) -> list[str]:
    everything = [f"{name}.{v}" for name, fmu in fmus.items() for v in fmu.variables]
    patterns = scenario.record.signals
    if not patterns:
        chosen = {c.start for c in system.connections}
        chosen |= {f"{name}.{v}" for name, fmu in fmus.items()
                   for v, info in fmu.variables.items() if info.causality == "output"}
        return [s for s in everything if s in chosen]
    result: list[str] = []
    for pattern in patterns:
        matched = expand_array_pattern(pattern, fmus) or [s for s in everything if fnmatch.fnmatchcase(s, pattern)]
        if not matched:
            raise InputError(f"{scenario.path}: record.signals: {pattern!r} matches no variable")
        result += [s for s in matched if s not in result]
    return result


def _from_directory(system: System, directory: Path) -> None:
    """Each component's FMU replaced by the one of the same file name in ``directory`` (the
    FMI 3.0 builds of ``fmus/fmi3/`` for the FMI 2.0 ones a system names)."""
    for name, component in system.components.items():
        source = Path(directory) / component.source.name
        if not source.is_file():
            raise InputError(f"{source}: no such FMU (component {name!r}: {component.source.name} "
                             f"taken from {directory})")
        system.components[name] = replace(component, source=source.resolve())


def prepare(scenario: Scenario, fmu_directory: Path | None = None) -> Prepared:
    """Load and check everything a run needs; raise :class:`InputError` on the first problem.
    ``fmu_directory``: where every component's FMU is taken from, by file name, instead."""
    system = load_system(scenario.system)
    slot = scenario.controller
    fmus: dict[str, FMUInstance] = {}
    try:
        if slot.choice is not None:
            component = system.component(slot.component, f"{scenario.path}: controller.component")
            if slot.fmus:
                system.components[component.name] = replace(component, source=slot.fmus[slot.choice])
        if fmu_directory is not None:
            _from_directory(system, fmu_directory)
        for name, component in system.components.items():
            fmus[name] = open_fmu(component.source, name, component.implementation, scenario.run.tolerance)
        system = expand_array_connections(system, fmus)  # a whole FMI 3.0 array joined element by element
        warnings = _validation(scenario, fmus)
        warnings += check_against_fmus(system, fmus)
        check_wide_connections(system, fmus)
        scenario, experiment, more = resolve_experiment(scenario, system, fmus)
        warnings += more
        inputs = None
        if scenario.inputs is not None:
            inputs = read_inputs(scenario.inputs, fmus, {c.end for c in system.connections})
            warnings = _fed_by_file(warnings, inputs)
            run = scenario.run
            for t in inputs.events_between_steps(run.start_time, run.step, run.stop_time):
                warnings.append(f"{scenario.inputs}: an input changes at t = {t:.16g}, inside a macro step of "
                                f"{run.step:g} s: it is applied at the next communication point")
            for fmu in fmus.values():
                fmu.drive_inputs(inputs)
        parameters: dict[str, dict[str, object]] = {n: dict(c.parameters)
                                                    for n, c in system.components.items()}
        where = str(system.origin or scenario.system)
        for name, values in parameters.items():
            for variable, value in values.items():
                values[variable] = fmus[name].check_value(variable, value,
                                                          f"{where}: parameter binding of {name!r}")
        if slot.choice is not None:
            for key, value in slot.parameters.get(slot.choice, {}).items():
                parameters[slot.component][key] = fmus[slot.component].check_value(
                    key, value, f"{scenario.path}: [controller.parameters.{slot.choice}]")
        for key, value in scenario.parameters.items():
            instance, _, variable = key.partition(".")
            if instance not in fmus:
                raise InputError(f"{scenario.path}: parameter {key!r}: no component {instance!r}")
            info = fmus[instance].variable(variable, f"{scenario.path}: parameter {key!r}")
            if not info.settable:
                raise InputError(f"{scenario.path}: parameter {key!r} is {info.why_not_settable()}; "
                                 "it cannot be set")
            parameters[instance][variable] = fmus[instance].check_value(
                variable, value, f"{scenario.path}: parameter {key!r}")
        if scenario.run.rollback:
            for name, fmu in fmus.items():
                if not fmu.can_get_set_state:
                    warnings.append(f"run.rollback: {name} cannot get and set its state "
                                    "(canGetAndSetFMUstate): the run goes without rollback")
                elif not fmu.can_vary_step:
                    warnings.append(f"run.rollback: {name} cannot change its communication step "
                                    "(canHandleVariableCommunicationStepSize): the run goes without rollback")
        ordering = order_components(system, fmus)
        for c in ordering.delayed:
            warnings.append(f"feedthrough cycle: {c.start} -> {c.end} uses the previous macro step's value")
        for loop in ordering.algebraic_loops:
            warnings.append("algebraic loop through " + " -> ".join(loop))
        recorded = _recorded(scenario, system, fmus)
        recorded_strings = [r for r in recorded if _type_of(fmus, r) in TEXT_TYPES]
        recorded = [r for r in recorded if r not in recorded_strings]
        integrated = [name for name, fmu in fmus.items() if fmu.interface == "ModelExchange"]
        if integrated:
            warnings.append(f"Model Exchange: {', '.join(integrated)} integrated by the master (CVODE, "
                            "rtol " + ", ".join(f"{fmus[n].model_exchange.tolerance:g}" for n in integrated) + ")"
                            + ("; the compiled core steps Co-Simulation FMUs only, so this run steps in "
                               "the Python engine" if scenario.run.engine == "compiled" else ""))
        newer = [name for name, fmu in fmus.items() if fmu.fmi_version != "2.0"]
        if newer and scenario.run.engine == "compiled":
            warnings.append(f"FMI {fmus[newer[0]].fmi_version}: {', '.join(newer)}: the compiled core calls FMI 2.0 "
                            "functions only, so this run steps in the Python engine (the same arithmetic; "
                            "run.json engine says so)")
        if scenario.run.engine == "compiled" and (recorded_strings or any(
                _type_of(fmus, c.start) in TEXT_TYPES for c in system.connections)):
            warnings.append("String signals: the compiled core carries numbers only, so this run "
                            "steps in the Python engine (the same results)")
        warnings += _check_metrics(scenario, recorded)
        _check_memory(scenario, recorded)
        check_signals(scenario.checks, scenario.errors, recorded,  # [checks] names, before the run
                      {f"{n}.{v}": i.type for n, f in fmus.items() for v, i in f.variables.items()}, list(fmus))
    except BaseException:
        for fmu in fmus.values():
            fmu.free(reuse=system.directory is None)  # an extracted .ssp's files go too
        system.close()
        raise
    return Prepared(scenario, system, fmus, ordering, recorded, parameters, warnings, recorded_strings,
                    experiment, inputs)


def _fed_by_file(warnings: list[str], inputs: InputTable) -> list[str]:
    """The system check's warnings of unconnected inputs, less the inputs the file feeds."""
    fed = set(inputs.signals)
    out = []
    for w in warnings:
        head, sep, names = w.partition(": inputs not connected, held at their start values: ")
        if sep:
            left = [n for n in names.split(", ") if f"{head}.{n}" not in fed]
            if not left:
                continue
            w = f"{head}{sep}{', '.join(left)}"
        out.append(w)
    return out


def _validation(scenario: Scenario, fmus: dict[str, FMUInstance]) -> list[str]:
    """fmpy's validator on each FMU, and no two different FMUs with one GUID (an importer that
    keys FMUs by GUID mixes them up): warnings, or with ``--strict`` bad input."""
    problems = [f"FMU {fmu.path} (component {name!r}) fails validation: {problem}"
                for name, fmu in fmus.items() for problem in fmu.problems]
    seen: dict[str, tuple[str, tuple]] = {}
    for name, fmu in fmus.items():
        md = fmu.model_description
        # the interface the run drives (an FMU may have Model Exchange only)
        driven = md.modelExchange if fmu.interface == "ModelExchange" else md.coSimulation
        identity = (md.modelName, len(md.modelVariables), driven.modelIdentifier)
        if fmu.guid in seen and seen[fmu.guid][1] != identity:
            problems.append(f"components {seen[fmu.guid][0]!r} and {name!r} are different FMUs "
                            f"({identity[0]} and {seen[fmu.guid][1][0]}) with the same GUID {fmu.guid}")
        seen.setdefault(fmu.guid, (name, identity))
    if problems and scenario.strict:
        raise InputError(f"{scenario.path}: --strict: " + "; ".join(problems))
    return problems


def _variable(fmus: dict[str, FMUInstance], signal_: str):
    instance, _, variable = signal_.partition(".")
    return fmus[instance].variables[variable]


def _type_of(fmus: dict[str, FMUInstance], signal_: str) -> str:
    instance, _, variable = signal_.partition(".")
    return fmus[instance].variables[variable].type


def _check_metrics(scenario: Scenario, recorded: list[str]) -> list[str]:
    """Each error's signals are recorded; a window that starts at or after the stop is a warning."""
    warnings = []
    for name, spec in scenario.errors.items():
        for key in ("desired", "actual"):
            signal_ = getattr(spec, key)
            if signal_ not in recorded:
                raise InputError(f"{scenario.path}: metrics.errors.{name}.{key}: {signal_!r} is not a "
                                 "recorded signal (record.signals, or every connection and output)")
        if spec.start >= scenario.run.stop_time:
            warnings.append(f"metrics.errors.{name}: its window starts at t = {spec.start:g}, not before "
                            f"stop_time = {scenario.run.stop_time:g}: not measured")
    return warnings


def _available_memory() -> int | None:
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    try:
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def recording_rows(scenario: Scenario) -> tuple[int, int]:
    """``(every, rows)``: a row is recorded every ``every`` macro steps, ``rows`` at most."""
    run = scenario.run
    every = max(1, round((scenario.record.interval or run.step) / run.step))
    return every, run.n_steps // every + 2


def _check_memory(scenario: Scenario, recorded: list[str]) -> None:
    _, rows = recording_rows(scenario)
    needed = rows * (len(recorded) + 1) * 8
    available = _available_memory()
    if available is not None and needed > 0.8 * available:
        raise InputError(f"{scenario.path}: recording {rows} rows x {len(recorded)} signals needs "
                         f"{needed / 2**30:.3g} GiB, more than the {available / 2**30:.3g} GiB of memory "
                         "available: shorten [run], or set record.interval or record.signals")


def _metrics(scenario: Scenario, result_frame, wall: float, master: Master | None) -> dict:
    metrics: dict = {"wall_time_s": wall}
    t = result_frame["time"].to_numpy()
    if len(t) > 1:
        metrics["real_time_factor"] = (t[-1] - t[0]) / wall if wall > 0 else None
    if master is not None:
        metrics["fmu_time_s"] = master.fmu_seconds
        metrics["fmu_time_by_instance_s"] = dict(master.fmu_seconds_by)
        metrics["retries"] = master.retries
    errors = {}
    for name, spec in scenario.errors.items():
        for column in (spec.desired, spec.actual):
            if column not in result_frame:
                raise InputError(f"{scenario.path}: metrics.errors.{name}: {column!r} is not recorded")
        window = t >= spec.start
        e = (result_frame[spec.desired] - result_frame[spec.actual]).to_numpy()[window]
        errors[name] = {"rms": float(np.sqrt(np.mean(e * e))) if e.size else None,
                        "max_abs": float(np.max(np.abs(e))) if e.size else None,
                        "start": spec.start}
    metrics["errors"] = errors
    return metrics


class _Watch:
    """Called by the master between chunks of steps: streams the rows, and ends the run when it is
    past its timeout or a stop was requested (SIGINT, SIGTERM)."""

    def __init__(self, progress, recorder: Recorder, writer: RunWriter | None, timeout_s: float | None,
                 stop, run) -> None:
        self.progress, self.recorder, self.writer, self.stop = progress, recorder, writer, stop
        self.deadline = None if timeout_s is None else wallclock.monotonic() + timeout_s
        self.timeout_s, self.run = timeout_s, run

    def now(self) -> float:
        """The simulated time of the last recorded row."""
        rows = self.recorder.rows
        return float(self.recorder.time[rows - 1]) if rows else self.run.start_time

    def __call__(self, done: int, total: int) -> None:
        if self.progress is not None:
            self.progress(done, total)
        if self.writer is not None:
            try:
                self.writer.rows(self.recorder)
            except OSError as error:
                raise SimulationError(f"{self.writer.out / 'results.csv'}: cannot write: "
                                      f"{error.strerror or error}", self.now()) from None
        self.check()

    def check(self) -> None:
        signum = None if self.stop is None else self.stop()
        if signum:
            raise RunInterrupted(signum, self.now())
        if self.deadline is not None and wallclock.monotonic() > self.deadline:
            t = self.now()
            raise RunTimeout(f"timeout: the run took longer than {self.timeout_s:g} s of wall time "
                             f"(run.timeout_s or --timeout); stopped at t = {t:.16g}", t)


class _Watchdog:
    """The hard end of a run whose main thread is stuck in an FMU call (a hung FMU never comes back
    to the soft check between chunks): past the run's ``timeout_s`` plus a grace, or when one
    FMU's ``fmi2DoStep`` has not returned for ``step_timeout_s``, it writes the rows recorded so far
    and ``run.json`` (failed, naming the instance and the time where the compiled core knows
    them), and ends the process with exit 3.  Only for the CLI's run, whose process is the run's
    own.  The step limit follows the compiled core's live position (instance, step); with the
    Python engine, and in initialization, it counts from the last recorded row."""

    POLL_S = 0.05

    def __init__(self, master: Master, recorder: Recorder, writer: RunWriter, timeout_s: float | None,
                 step_timeout_s: float | None = None) -> None:
        self.master, self.recorder, self.writer = master, recorder, writer
        self.timeout_s, self.step_timeout_s = timeout_s, step_timeout_s
        self.grace = None if timeout_s is None else max(2.0, 0.1 * timeout_s)
        self.deadline = None if timeout_s is None else wallclock.monotonic() + timeout_s + self.grace
        self.done = threading.Event()
        self.thread = threading.Thread(target=self._watch, name="pyharness-watchdog", daemon=True)

    def start(self) -> None:
        self.thread.start()

    def cancel(self) -> None:
        self.done.set()

    def _position(self):
        where = self.master.where()
        return where if where is not None else ("rows", self.recorder.rows)

    def _watch(self) -> None:
        position, since = self._position(), wallclock.monotonic()
        while not self.done.wait(self.POLL_S):
            now = wallclock.monotonic()
            if self.deadline is not None and now > self.deadline:
                return self._expire(None)
            if self.step_timeout_s is not None:
                current = self._position()
                if current != position:
                    position, since = current, now
                elif now - since > self.step_timeout_s:
                    return self._expire(self.step_timeout_s)

    def _expire(self, step_limit: float | None) -> None:
        import sys

        if self.done.is_set():
            return
        run = self.master.run
        where = self.master.where()
        instance = None
        try:
            rows = self.master.rows_recorded()
            if rows is not None:
                self.recorder.commit(max(self.recorder.rows, rows))
            limit = (f"its limit of {step_limit:g} s for one step (run.step_timeout_s)" if step_limit is not None
                     else f"{self.grace:g} s past the run's limit of {self.timeout_s:g} s")
            if where is not None:
                instance, step = where
                t = run.start_time + step * run.step
                message = f"timeout: {instance} did not return from fmi2DoStep at t = {t:.16g}, {limit} (it hangs?)"
            else:
                t = float(self.recorder.time[self.recorder.rows - 1]) if self.recorder.rows else run.start_time
                message = f"timeout: the run did not come back from the FMUs, {limit} (one hangs?), after t = {t:.16g}"
            self.writer.rows(self.recorder, force=True)
            self.writer.abandon(message, t, instance)
            print(f"error: {message}\nresults up to the last written row in {self.writer.out}; the process "
                  "is ended", file=sys.stderr, flush=True)
        finally:
            os._exit(EXIT_SIMULATION_FAILED)


def _info(prepared: Prepared) -> dict:
    scenario, run = prepared.scenario, prepared.scenario.run
    return {
        "scenario": {"name": scenario.name, "path": str(scenario.path), "system": str(scenario.system),
                     "run": vars(run), "controller": scenario.controller.choice,
                     "parameters": prepared.parameters},
        "fmus": {name: {"path": str(f.path), "guid": f.guid,
                        "generationTool": f.model_description.generationTool,
                        "modelName": f.model_description.modelName,
                        "fmiVersion": f.fmi_version,
                        "interface": f.interface,
                        # what fmi2SetupExperiment got (None: toleranceDefined = false) and from where
                        "tolerance": {"value": f.tolerance, "from": f.tolerance_source},
                        "capabilities": {
                            "canGetAndSetFMUstate": f.can_get_set_state,
                            "canHandleVariableCommunicationStepSize": f.can_vary_step,
                            # not used: inputs are held over the macro step (zero-order hold)
                            "maxOutputDerivativeOrder": f.max_output_derivative_order,
                            # FMI 3.0 Co-Simulation: what fmi3InstantiateCoSimulation was given
                            **({"eventModeUsed": f.event_mode, "earlyReturnAllowed": f.early_return}
                               if f.fmi_version != "2.0" else {})},
                        **({"arrays": {a: {"shape": d["shape"], "type": d["type"], "columns": d["elements"]}
                                       for a, d in f.arrays.items()}} if f.arrays else {})}
                 for name, f in prepared.fmus.items()},
        "experiment": prepared.experiment,
        "inputs": None if prepared.inputs is None else {"file": str(prepared.inputs.path),
                                                        "signals": prepared.inputs.signals},
        "order": prepared.ordering.order,
        "warnings": prepared.warnings,
        # recorded Enumerations are written as their integers: here are their items' names
        "enumerations": {r: {"type": info.declared_type, "items": {str(k): n for k, n in info.items.items()}}
                         for r in prepared.recorded
                         if (info := _variable(prepared.fmus, r)).type == "Enumeration" and info.items},
        "harness": {"pyharness": __version__, "fmpy": fmpy.__version__,
                    "python": platform.python_version()},
    }


def simulate(prepared: Prepared, progress=None, writer: RunWriter | None = None, stop=None,
             hard_timeout: bool = False, shared: Path | None = None) -> RunResult:
    """Run ``prepared``; ``writer`` receives the rows as they are recorded, ``stop()`` returns a
    signal number when the run should end (checked between chunks of steps).  ``hard_timeout``:
    a run stuck in an FMU call past ``run.timeout_s`` ends the process (see :class:`_Watchdog`).
    ``shared``: record into that file, for the parent process of an isolated run (:mod:`pyharness.isolate`)."""
    scenario, run = prepared.scenario, prepared.scenario.run
    every, rows = recording_rows(scenario)
    if shared is None:
        recorder = Recorder(prepared.recorded, rows)
    else:
        recorder = SharedRecording(shared, rows, len(prepared.recorded)).recorder(prepared.recorded)
    master = Master(prepared.system, prepared.fmus, prepared.ordering, run, prepared.recorded,
                    prepared.recorded_strings, prepared.inputs)
    watch = _Watch(progress, recorder, writer, run.timeout_s, stop, run)
    info = _info(prepared)
    if prepared.recorded_strings:
        info["strings"] = {"file": "strings.csv", "signals": prepared.recorded_strings}
    if writer is not None:
        writer.start(info)
    watchdog = None
    if hard_timeout and writer is not None and (run.timeout_s is not None or run.step_timeout_s is not None):
        watchdog = _Watchdog(master, recorder, writer, run.timeout_s, run.step_timeout_s)
        watchdog.start()
    began = wallclock.perf_counter()
    status, error, keyboard, rejected = "completed", None, False, None
    try:
        try:
            master.initialize(prepared.parameters, str(scenario.path))
            watch.check()
            try:
                master.simulate(recorder, every, watch)
            except RunTerminated as request:  # an FMU asked to end the run: it is complete
                info["terminated"] = {"by": request.instance, "time": request.time,
                                      "message": str(request)}
        except KeyboardInterrupt:  # no handler of ours (or a second signal): written, then raised again
            keyboard = True
            raise RunInterrupted(signal.SIGINT, watch.now()) from None
        except InputError as bad:  # a value the FMU refused when it was set: written, then raised again
            rejected = bad
            raise SimulationError(str(bad), run.start_time) from None
    except SimulationError as failure:
        status, error = "failed", failure
    except RunInterrupted as interruption:
        status, error = "interrupted", interruption
    finally:
        if watchdog is not None:
            watchdog.cancel()
        master.terminate()
    wall = wallclock.perf_counter() - began
    frame = recorder.frame()
    result = RunResult(frame=frame, status=status, info=info)
    if isinstance(error, RunInterrupted):
        result.error, result.error_time = str(error), error.time
        result.signal = error.signum
    elif error is not None:
        result.error, result.error_time = str(error), error.time
        result.error_instance, result.error_variable = error.instance, error.variable
    info["engine"] = master.engine
    integrated = {name: {"rtol": fmu.model_exchange.tolerance, "event_times": fmu.model_exchange.event_times}
                  for name, fmu in prepared.fmus.items() if fmu.model_exchange is not None}
    events = {name: fmu.event_times for name, fmu in prepared.fmus.items() if getattr(fmu, "event_times", None)}
    if events:  # FMI 3.0 Co-Simulation: the events handled in Event Mode (and early returns)
        info["cosimulation_events"] = events
    if integrated:
        info["model_exchange"] = integrated
    if master.bus.nonfinite:  # non-finite values that did not stop the run: warned once each
        info["warnings"] = [*info["warnings"], *master.warnings]
        info["nonfinite"] = dict(master.bus.nonfinite)
    result.metrics = _metrics(scenario, frame, wall, master)
    result.strings = master.string_rows
    if writer is not None:
        if prepared.recorded_strings:
            write_strings(writer.out / "strings.csv", prepared.recorded_strings, master.string_rows)
        writer.finish(result, recorder)
    if keyboard:
        raise KeyboardInterrupt
    if rejected is not None:
        raise rejected
    return result


@contextlib.contextmanager
def _stop_on_signals():
    """SIGINT and SIGTERM ask the run to stop (between chunks of steps) instead of killing it; a
    second signal of either kind ends it at once, unless the run has already seen the first and is
    ending: then its results are being written, and a KeyboardInterrupt there would leave run.json
    saying "running" (so, probably, an isolated child in one CI run: its parent killed, its stderr
    "stopped: interrupted by SIGINT", the KeyboardInterrupt path, and its run.json left "running").
    Yields ``stop()``: the signal received, or 0."""
    if threading.current_thread() is not threading.main_thread():
        yield None
        return
    received = []
    seen = []

    def handler(signum, frame):
        if received and not seen:
            raise KeyboardInterrupt
        received.append(signum)

    def stop() -> int:
        if received:
            seen.append(True)
            return received[0]
        return 0

    previous = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield stop
    finally:
        for s, h in previous.items():
            signal.signal(s, h)


def run_scenario(scenario: Scenario, out: Path | None = None, progress=None,
                 hard_timeout: bool = False, shared: Path | None = None,
                 handle_signals: bool = False) -> RunResult:
    """Prepare, simulate and (if ``out`` is given) write as the run goes; the FMUs are freed at the end.

    ``out`` is checked before the run; an earlier run's files in it are removed when the run
    starts.  A KeyboardInterrupt writes what was computed (status ``interrupted``) and is raised
    again.  The CLI's options: ``handle_signals``, SIGINT and SIGTERM end the run cleanly and it
    returns with status ``interrupted`` (``result.signal``); ``hard_timeout``, a run stuck in an FMU
    past its timeout ends the process."""
    prepared = prepare(scenario)
    try:
        writer = None if out is None else RunWriter(Path(out), prepared.recorded)
        with (_stop_on_signals() if handle_signals else contextlib.nullcontext()) as stop:
            result = simulate(prepared, progress, writer, stop, hard_timeout, shared)
    finally:
        prepared.close()
    return result
