"""Scenarios: ``scenarios/*.toml`` as a typed object that rejects unknown keys.

A scenario names a system description (``.ssd`` or ``.ssp``), parameter values,
the time span, the macro step, the master algorithm, the controller in the
controller slot, the signals to record and the errors to measure::

    name = "case1_takeoff"
    description = "Take-off through the close-to-ground band"
    system = "hexlow.ssd"                   # relative to this file
    extends = "other.toml"                  # optional: start from another scenario (see below)

    [run]
    start_time = 0.0
    stop_time = 20.0
    step = 1e-4                             # macro step [s]
    algorithm = "gauss-seidel"              # or "jacobi"
    jacobi_step = 5e-5                      # optional: the step a Jacobi master needs for the same
                                            # flight (written into the .ssp for OSP libcosim)
    rollback = false                        # retry a failed macro step from saved FMU states
    max_retries = 4                         # each retry halves the step
    engine = "compiled"                     # the C stepping core, or "python" (same results)
    timeout_s = 600.0                       # optional: wall-clock limit of the run (exit 3 past it)
    step_timeout_s = 10.0                   # optional: wall-clock limit of one FMU's step (a hang)
    nonfinite = "warn"                      # optional: a NaN/Inf output never stops the run ("stop":
                                            # any does; default: one that feeds an input does)
    tolerance = 1e-8                        # optional: every FMU's fmi2SetupExperiment tolerance (default:
                                            # its DefaultExperiment's) and the rtol of the master's
                                            # integration of ME FMUs

    [controller]
    component = "controller"                # the slot in the system
    choice = "smc"
    registry = "../controllers.toml"        # the controllers (pyharness.registry), relative to this file
    variants = "all"                        # optional: a variant per other registered controller
                                            # ("all", or a list of labels), named by its label
    # or, without a registry: fmus = { smc = "../fmus/SMC.fmu", pid = "../fmus/PID.fmu" }
    [controller.parameters.pid]             # applied only when that controller is chosen
    "kp_phi" = 1.0

    [parameters]                            # component.variable = value
    "plant.z0" = 0.0

    [inputs]
    file = "inputs.csv"                     # optional: input values over time (pyharness.inputs):
                                            # a time column, one per input; relative to this file

    [record]
    signals = ["plant.*", "planner.z_d"]    # glob patterns; default: every connection and output
    interval = 1e-3                         # record every k-th step (a multiple of the step)

    [metrics.errors]                        # name = desired - actual, measured from `start`
    z = { desired = "planner.z_d", actual = "plant.z", start = 2.0 }

    [variants.planners_off]                 # named variants: run with --variant planners_off
    controller = "pid"                      # optional: another controller choice
    parameters = { "planner.useATCGP" = false }

    [sweep.disturbance.parameters]          # what a robustness campaign draws (pyharness.sampling)
    "dist.A_phi1" = { uniform = [1.5, 8.0] }

    [checks.no_overturn]                    # pass/fail criteria of a run (pyharness.checks)
    signal = "plant.overturned"
    never = true

``extends`` makes a scenario another one with changes, e.g. the same flight and campaign on
another vehicle: the other file's tables are merged with this file's, key by key, and where both
give a key this file's value wins (a table is merged, any other value replaced). A relative path
(``system``, ``controller.registry``, ``controller.fmus``) is resolved from the file that wrote it.
``name`` and ``description`` (what this file is) and ``[checks]`` (limits measured on the runs of
the file that states them) are never inherited. The other file must be a valid scenario itself
(its errors name it); it may extend a third one, but not back (a cycle is an error).
"""

from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass, field, fields, replace
from pathlib import Path

from pyharness.checks import Check, parse_checks
from pyharness.errors import InputError
from pyharness.registry import load_registry, tune_tables
from pyharness.sampling import SweepSpec, parse_sweep

__all__ = ["ControllerSlot", "ErrorMetric", "Record", "Run", "Scenario", "Variant", "check_span_of", "check_validity",
           "load_scenario"]

ALGORITHMS = ("gauss-seidel", "jacobi")
ENGINES = ("compiled", "python")
#: ``run.nonfinite``: what a NaN or infinite output does (pyharness.bus)
NONFINITE = ("stop", "warn")
#: how far a communication point may be from the FMUs' own time: the framework's tolerance (relative
#: to max(1, |t|)) in fmi2DoStep
STEP_TOLERANCE = 1e-9
#: macro steps in a run, at most: beyond 2^53, start + n * step no longer tells n from n + 1
MAX_STEPS = float(2**53)


def _check_keys(data: dict, allowed: set[str], where: str) -> None:
    unknown = set(data) - allowed
    if unknown:
        raise InputError(f"{where}: unknown key {sorted(unknown)[0]!r} "
                         f"(allowed: {', '.join(sorted(allowed))})")


def _table(data: dict, key: str, where: str) -> dict:
    """``data[key]`` (default: empty), which must be a TOML table."""
    value = data.get(key, {})
    if not isinstance(value, dict):
        raise InputError(f"{where}: {key!r} must be a table, got {type(value).__name__} {value!r}")
    return value


def _string(value: object, where: str) -> str:
    if not isinstance(value, str):
        raise InputError(f"{where}: expected a string, got {value!r}")
    return value


def _value(value: object, where: str) -> object:
    """A parameter value as TOML gives it: a number, a Boolean or a string (the FMU's type decides)."""
    if isinstance(value, (bool, int, float, str)):
        return value
    raise InputError(f"{where}: expected a number, a Boolean or a string, got {type(value).__name__} "
                     f"{value!r}")


def _parameters(data: object, where: str) -> dict[str, object]:
    if not isinstance(data, dict):
        raise InputError(f"{where}: must be a table of component.variable = value, got {data!r}")
    return {key: _value(value, f"{where}: {key!r}") for key, value in data.items()}


def _number(value: object, where: str, positive: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InputError(f"{where}: expected a number, got {value!r}")
    if positive and value <= 0:
        raise InputError(f"{where}: must be > 0, got {value!r}")
    return float(value)


@dataclass(frozen=True)
class Run:
    start_time: float = 0.0
    stop_time: float = 1.0
    step: float = 1e-3
    algorithm: str = "gauss-seidel"
    rollback: bool = False
    max_retries: int = 4
    engine: str = "compiled"
    timeout_s: float | None = None  # wall-clock limit of the run; None: none
    step_timeout_s: float | None = None  # wall-clock limit of one FMU's fmi2DoStep; None: none
    #: the relative tolerance given to every FMU's fmi2SetupExperiment (toleranceDefined = true), and
    #: of the master's integration of Model Exchange FMUs (None: each FMU's DefaultExperiment's)
    tolerance: float | None = None
    #: a Real output that is NaN or infinite: "stop" ends the run (exit 3), "warn" records it as it
    #: is and warns once per signal; None (the default): "stop" for an output that feeds an input,
    #: "warn" for one that goes nowhere
    nonfinite: str | None = None
    #: the macro step at which a Jacobi master (every FMU from the previous step's values, OSP
    #: libcosim's fixed-step algorithm) flies as the scenario's algorithm does at ``step``; written
    #: into the .ssp as libcosim's default step (None: ``step``)
    jacobi_step: float | None = None

    @property
    def n_steps(self) -> int:
        """Macro steps from start to stop; the span must be a whole number of steps."""
        return round((self.stop_time - self.start_time) / self.step)


@dataclass(frozen=True)
class ControllerSlot:
    component: str = "controller"
    choice: str | None = None
    fmus: dict[str, Path] = field(default_factory=dict)
    parameters: dict[str, dict[str, object]] = field(default_factory=dict)
    registry: Path | None = None  # the controllers.toml the fmus come from (None: listed in the scenario)


@dataclass(frozen=True)
class Record:
    signals: tuple[str, ...] = ()
    interval: float | None = None


@dataclass(frozen=True)
class ErrorMetric:
    desired: str
    actual: str
    start: float = 0.0


@dataclass(frozen=True)
class Variant:
    controller: str | None = None
    parameters: dict[str, object] = field(default_factory=dict)


@dataclass(frozen=True)
class Scenario:
    name: str
    path: Path | None
    system: Path
    description: str = ""
    run: Run = Run()
    controller: ControllerSlot = ControllerSlot()
    parameters: dict[str, object] = field(default_factory=dict)
    record: Record = Record()
    errors: dict[str, ErrorMetric] = field(default_factory=dict)
    variants: dict[str, Variant] = field(default_factory=dict)
    sweep: SweepSpec | None = None
    checks: dict[str, Check] = field(default_factory=dict)  # [checks]: pyharness.checks
    #: the [run] keys the scenario (or --set) gives; the others come from the system's or the FMUs'
    #: DefaultExperiment (pyharness.experiment).  None: every key is given
    run_given: frozenset[str] | None = None
    #: --strict: an FMU that fmpy's validator faults, or two FMUs with one GUID, are errors
    strict: bool = False
    tune: dict = field(default_factory=dict)  # [tune]: read and checked by pyharness.tune
    #: the files the scenario was read from: its own, then those it extends (``extends``)
    sources: tuple[Path, ...] = ()
    #: [inputs] file (or --inputs): a CSV of input values over time (pyharness.inputs); None: none
    inputs: Path | None = None

    def variant(self, name: str) -> Scenario:
        """This scenario with the variant ``name`` applied (its controller and parameters)."""
        if name not in self.variants:
            raise InputError(f"{self.path}: no variant {name!r} (variants: {', '.join(self.variants) or 'none'})")
        v = self.variants[name]
        parameters = {**self.parameters, **v.parameters}
        controller = self.controller if v.controller is None else replace(self.controller, choice=v.controller)
        scenario = replace(self, name=f"{self.name}.{name}", parameters=parameters, controller=controller)
        _validate(scenario, f"{self.path}: variants.{name}")
        return scenario

    def with_overrides(self, assignments: list[str]) -> Scenario:
        """Apply ``--set dotted.key=value``: ``run.step=1e-4``, ``controller.choice=pid``,
        ``record.interval=1e-3``, ``record.signals=["plant.*"]``, or ``plant.m=6`` for a parameter
        (any key not starting with a scenario table)."""
        scenario = self
        for assignment in assignments:
            key, sep, text = assignment.partition("=")
            if not sep or not key:
                raise InputError(f"--set {assignment!r}: expected dotted.key=value")
            value = _literal(text)
            head, _, rest = key.partition(".")
            if head == "run" and rest:
                names = {f.name for f in fields(Run)}
                if rest not in names:
                    raise InputError(f"--set {key}: unknown key {rest!r} in [run]")
                data = {f.name: getattr(scenario.run, f.name) for f in fields(Run)}
                data[rest] = value
                given = None if scenario.run_given is None else scenario.run_given | {rest}
                scenario = replace(scenario, run=_run(data, "--set run", check_span=_spans(given)),
                                   run_given=given)
            elif head == "run":
                raise InputError(f"--set {key}: set one key of [run], e.g. run.stop_time=5")
            elif head == "controller" and rest == "choice":
                scenario = replace(scenario, controller=replace(scenario.controller, choice=str(value)))
            elif head == "record" and rest in ("interval", "signals"):
                scenario = replace(scenario, record=_record_override(scenario.record, rest, value, key))
            elif head in ("record", "metrics", "controller", "system", "name", "sweep"):
                raise InputError(f"--set {key}: this key cannot be overridden")
            else:
                parameters = dict(scenario.parameters)
                parameters[key.removeprefix("parameters.")] = _value(value, f"--set {key}")
                scenario = replace(scenario, parameters=parameters)
        _validate(scenario, "--set")
        return scenario


def _record_override(record: Record, key: str, value: object, where: str) -> Record:
    """``record`` with ``--set record.interval=`` (a number of seconds) or ``record.signals=``
    (a TOML list of glob patterns) applied."""
    if key == "interval":
        return replace(record, interval=_number(value, f"--set {where}", positive=True))
    if not isinstance(value, list) or not all(isinstance(s, str) for s in value):
        raise InputError(f"--set {where}: expected a list of glob patterns, e.g. "
                         f"'{where}=[\"plant.*\"]', got {value!r}")
    return replace(record, signals=tuple(value))


def _literal(text: str) -> object:
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except tomllib.TOMLDecodeError:
        return text


def _run(data: dict, where: str, check_span: bool = True) -> Run:
    """``data`` as a :class:`Run`, checked; ``check_span=False`` leaves the span and step to be
    checked once the experiment is resolved (a key the scenario does not give is not known yet)."""
    _check_keys(data, {f.name for f in fields(Run)}, where)
    run = Run(
        start_time=_number(data.get("start_time", 0.0), f"{where}.start_time"),
        stop_time=_number(data.get("stop_time", 1.0), f"{where}.stop_time"),
        step=_number(data.get("step", 1e-3), f"{where}.step", positive=True),
        algorithm=data.get("algorithm", "gauss-seidel"),
        rollback=data.get("rollback", False),
        max_retries=data.get("max_retries", 4),
        engine=data.get("engine", "compiled"),
        timeout_s=None if data.get("timeout_s") is None
        else _number(data["timeout_s"], f"{where}.timeout_s", positive=True),
        step_timeout_s=None if data.get("step_timeout_s") is None
        else _number(data["step_timeout_s"], f"{where}.step_timeout_s", positive=True),
        tolerance=None if data.get("tolerance") is None
        else _number(data["tolerance"], f"{where}.tolerance", positive=True),
        jacobi_step=None if data.get("jacobi_step") is None
        else _number(data["jacobi_step"], f"{where}.jacobi_step", positive=True),
        nonfinite=data.get("nonfinite"),
    )
    if run.nonfinite is not None and run.nonfinite not in NONFINITE:
        raise InputError(f"{where}.nonfinite: {run.nonfinite!r} is not one of {', '.join(map(repr, NONFINITE))} "
                         "(leave it out for the default: stop where the value feeds an input, else warn)")
    if not isinstance(run.engine, str) or run.engine not in ENGINES:
        raise InputError(f"{where}.engine: {run.engine!r} is not one of {', '.join(ENGINES)}")
    if not isinstance(run.algorithm, str) or run.algorithm not in ALGORITHMS:
        raise InputError(f"{where}.algorithm: {run.algorithm!r} is not one of {', '.join(ALGORITHMS)}")
    if not isinstance(run.rollback, bool):
        raise InputError(f"{where}.rollback: expected true or false")
    if isinstance(run.max_retries, bool) or not isinstance(run.max_retries, int) or run.max_retries < 0:
        raise InputError(f"{where}.max_retries: expected a non-negative integer")
    if check_span:
        check_span_of(run, where)
    return run


def check_span_of(run: Run, where: str) -> None:
    """The span and step of ``run``: a whole number of steps, at most 2^53, above time's resolution."""
    if run.stop_time <= run.start_time:
        raise InputError(f"{where}.stop_time: must be after start_time")
    span = (run.stop_time - run.start_time) / run.step
    if span > MAX_STEPS:
        raise InputError(f"{where}.step: {run.step!r} makes {span:.3g} macro steps of the span "
                         f"{run.start_time!r}..{run.stop_time!r}, more than {MAX_STEPS:.3g} (2^53, where "
                         "start + n * step stops resolving n)")
    if run.start_time + run.step == run.start_time or run.stop_time - run.step == run.stop_time:
        raise InputError(f"{where}.step: {run.step!r} is below the resolution of time at "
                         f"{max(abs(run.start_time), abs(run.stop_time))!r}")
    end = run.start_time + run.n_steps * run.step
    if abs(end - run.stop_time) > STEP_TOLERANCE * max(1.0, abs(run.stop_time)):
        raise InputError(f"{where}.step: {run.step!r} does not divide the span "
                         f"{run.start_time!r}..{run.stop_time!r} into whole steps: {run.n_steps} steps end "
                         f"at {end!r}, {end - run.stop_time:.3g} from stop_time (the FMUs allow "
                         f"{STEP_TOLERANCE:g} relative)")


def _spans(given: frozenset[str] | None) -> bool:
    """Whether the scenario gives its span and step (else they are checked once resolved)."""
    return given is None or {"stop_time", "step"} <= given


def check_validity(scenario: Scenario, where: str) -> None:
    """The scenario's checks that read its run (after its experiment is resolved)."""
    _validate(scenario, where)


def _validate(scenario: Scenario, where: str) -> None:
    slot = scenario.controller
    if slot.choice is not None and slot.fmus and slot.choice not in slot.fmus:
        raise InputError(f"{where}: controller.choice {slot.choice!r} is not one of "
                         f"{', '.join(slot.fmus)}")
    if scenario.record.interval is not None and (scenario.run_given is None or "step" in scenario.run_given):
        interval, step = scenario.record.interval, scenario.run.step
        ratio = interval / step
        if ratio < 1 - 1e-9 or abs(ratio - round(ratio)) > 1e-6:
            raise InputError(f"{where}: record.interval {interval!r} is not a whole multiple of run.step "
                             f"{step!r} ({ratio:.6g} steps); give a multiple of the step, e.g. --set "
                             f"record.interval={max(1, round(ratio)) * step!r}")


def _controller_variants(controller: dict, fmus: dict[str, Path], where: str) -> dict[str, Variant]:
    """``controller.variants``: a variant per named controller (``"all"``: every one but the
    choice), named by its label, in the order of ``fmus``."""
    wanted = controller.get("variants", [])
    choice = controller.get("choice")
    if wanted == "all":
        wanted = [label for label in fmus if label != choice]
    if not isinstance(wanted, list) or not all(isinstance(v, str) for v in wanted):
        raise InputError(f"{where}: controller.variants: expected \"all\" or a list of controller labels, "
                         f"got {wanted!r}")
    for label in wanted:
        if label not in fmus:
            raise InputError(f"{where}: controller.variants: {label!r} is not one of {', '.join(fmus)}")
        if label == choice:
            raise InputError(f"{where}: controller.variants: {label!r} is the scenario's own choice")
    return {label: Variant(label) for label in wanted}


def _toml(path: Path, raw: bytes) -> dict:
    try:
        return tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError as error:
        line = raw[: error.start].count(b"\n") + 1
        raise InputError(f"{path}: not UTF-8 text (byte {raw[error.start]:#04x} on line {line}); "
                         "a scenario is a UTF-8 TOML file") from None
    except tomllib.TOMLDecodeError as error:
        raise InputError(f"{path}: {error}") from None


#: what a scenario that ``extends`` another never inherits: what the file itself is, and the limits
#: measured on the runs of the file that states them
NOT_INHERITED = ("name", "description", "checks")


def _absolute_paths(data: dict, base: Path) -> dict:
    """``data`` with its relative paths (system, controller.registry, controller.fmus) resolved
    from ``base``, the directory of the file that wrote them."""
    data = dict(data)
    if isinstance(data.get("system"), str):
        data["system"] = str((base / data["system"]).resolve())
    if isinstance(data.get("inputs"), dict) and isinstance(data["inputs"].get("file"), str):
        data["inputs"] = {**data["inputs"], "file": str((base / data["inputs"]["file"]).resolve())}
    controller = data.get("controller")
    if isinstance(controller, dict):
        controller = data["controller"] = dict(controller)
        if isinstance(controller.get("registry"), str):
            controller["registry"] = str((base / controller["registry"]).resolve())
        if isinstance(controller.get("fmus"), dict):
            controller["fmus"] = {k: str((base / v).resolve()) if isinstance(v, str) else v
                                  for k, v in controller["fmus"].items()}
    return data


def _merged(parent: dict, child: dict) -> dict:
    """``child`` over ``parent``: tables merged key by key, any other value of the child's replaces."""
    out = dict(parent)
    for key, value in child.items():
        out[key] = _merged(out[key], value) if isinstance(value, dict) and isinstance(out.get(key), dict) else value
    return out


def _extended(data: dict, path: Path, chain: tuple[Path, ...]) -> tuple[dict, tuple[Path, ...]]:
    """``data`` (of ``path``) over the scenario it ``extends`` (itself loaded and checked first, so
    that its errors name it), and the files read, this one first."""
    if "extends" not in data:
        return data, (path,)
    where = f"{path}: extends"
    name = _string(data["extends"], where)
    parent = (path.parent / name).resolve()
    if parent.suffix != ".toml":
        raise InputError(f"{where}: {name!r} is not a scenario (.toml) file")
    if parent in chain:
        cycle = " -> ".join(str(p) for p in (*chain, parent))
        raise InputError(f"{where}: {name!r} extends this file again (a cycle: {cycle})")
    if not parent.is_file():
        raise InputError(f"{where}: {name!r}: no such file ({parent})")
    inherited, sources = _read(parent, parent.read_bytes(), (*chain, parent))
    _scenario(parent, inherited, sources)  # the parent is a scenario of its own: its errors name it
    inherited = {k: v for k, v in _absolute_paths(inherited, parent.parent).items() if k not in NOT_INHERITED}
    child = {k: v for k, v in data.items() if k != "extends"}
    return _merged(inherited, child), (path, *sources)


def _read(path: Path, raw: bytes, chain: tuple[Path, ...]) -> tuple[dict, tuple[Path, ...]]:
    """The scenario's table (merged over what it extends) and the files read, this one first."""
    data = _toml(path, raw)
    _check_keys(data, {"name", "description", "system", "run", "controller", "parameters",
                       "record", "metrics", "variants", "sweep", "checks", "tune", "extends", "inputs"}, str(path))
    return _extended(data, path, chain)


def load_scenario(path: Path | str) -> Scenario:
    path = Path(path)
    try:
        raw = path.read_bytes()
    except OSError as error:
        raise InputError(f"{path}: {error.strerror}") from None
    if raw.startswith(b"PK\x03\x04") or path.suffix in (".ssp", ".ssd", ".fmu"):
        # a system description, an SSP package or an FMU runs as it comes: its DefaultExperiment
        # (and the FMUs') gives the span and step, every connection and output is recorded
        return Scenario(name=path.stem, path=path, system=path.resolve(), run_given=frozenset())
    return _scenario(path, *_read(path, raw, (path.resolve(),)))


def _scenario(path: Path, data: dict, sources: tuple[Path, ...]) -> Scenario:
    """The scenario of ``path`` from its table ``data`` (with what it extends merged in), checked."""
    where = str(path)
    if "system" not in data:
        raise InputError(f"{where}: missing key 'system' (the .ssd or .ssp to run)")
    base = path.parent
    for key in ("name", "description", "system"):
        if key in data:
            _string(data[key], f"{where}: {key}")
    controller = _table(data, "controller", where)
    _check_keys(controller, {"component", "choice", "fmus", "parameters", "registry", "variants"},
                f"{where}: [controller]")
    for key in ("component", "choice", "registry"):
        if key in controller:
            _string(controller[key], f"{where}: controller.{key}")
    registry = None
    if "registry" in controller:
        if "fmus" in controller:
            raise InputError(f"{where}: [controller]: give registry or fmus, not both")
        registry = (base / controller["registry"]).resolve()
        entries = load_registry(registry)
        fmus = {label: c.fmu for label, c in entries.items()}
    else:
        fmus = {k: (base / _string(v, f"{where}: controller.fmus.{k}")).resolve()
                for k, v in _table(controller, "fmus", f"{where}: [controller]").items()}
    per_choice = {choice: _parameters(values, f"{where}: [controller.parameters.{choice}]")
                  for choice, values in _table(controller, "parameters", f"{where}: [controller]").items()}
    for choice in per_choice:
        if fmus and choice not in fmus:
            raise InputError(f"{where}: [controller.parameters.{choice}] names no controller in "
                             "controller.fmus")
    record = _table(data, "record", where)
    _check_keys(record, {"signals", "interval"}, f"{where}: [record]")
    signals = record.get("signals", [])
    if not isinstance(signals, list) or not all(isinstance(s, str) for s in signals):
        raise InputError(f"{where}: record.signals must be a list of strings")
    metrics = _table(data, "metrics", where)
    _check_keys(metrics, {"errors"}, f"{where}: [metrics]")
    errors = {}
    for name, spec in _table(metrics, "errors", f"{where}: [metrics]").items():
        at = f"{where}: metrics.errors.{name}"
        if not isinstance(spec, dict):
            raise InputError(f"{at}: expected a table {{ desired = ..., actual = ... }}, got {spec!r}")
        _check_keys(spec, {"desired", "actual", "start"}, at)
        if "desired" not in spec or "actual" not in spec:
            raise InputError(f"{where}: metrics.errors.{name} needs 'desired' and 'actual'")
        errors[name] = ErrorMetric(_string(spec["desired"], f"{at}.desired"),
                                   _string(spec["actual"], f"{at}.actual"),
                                   _number(spec.get("start", 0.0), f"{where}: metrics.errors.{name}.start"))
    variants = _controller_variants(controller, fmus, where)
    for name, spec in _table(data, "variants", where).items():
        if name in variants:
            raise InputError(f"{where}: variants.{name}: also the variant of the registered controller "
                             f"{name!r} (controller.variants): rename it")
        at = f"{where}: variants.{name}"
        if not isinstance(spec, dict):
            raise InputError(f"{at}: expected a table (controller, parameters), got {spec!r}")
        _check_keys(spec, {"controller", "parameters"}, at)
        choice = spec.get("controller")
        if choice is not None:
            _string(choice, f"{at}.controller")
            if fmus and choice not in fmus:
                raise InputError(f"{at}.controller: {choice!r} is not one of {', '.join(fmus)}")
        variants[name] = Variant(choice, _parameters(spec.get("parameters", {}), f"{at}.parameters"))
    parameters = _parameters(data.get("parameters", {}), f"{where}: [parameters]")
    for key in [*parameters, *(k for v in variants.values() for k in v.parameters)]:
        if "." not in key:
            raise InputError(f"{where}: parameter {key!r} must be written component.variable")
    inputs = _table(data, "inputs", where)
    _check_keys(inputs, {"file"}, f"{where}: [inputs]")
    if inputs and "file" not in inputs:
        raise InputError(f"{where}: [inputs] needs 'file' (a CSV: time, then one column per input)")
    input_file = None if "file" not in inputs else (base / _string(inputs["file"], f"{where}: inputs.file")).resolve()
    run_table = _table(data, "run", where)
    tune = _table(data, "tune", where)
    if registry is not None:  # the registry's bounds, unless the scenario gives its own [tune.<label>]
        component = controller.get("component", "controller")
        tune = {**tune_tables(entries, component), **tune}
    scenario = Scenario(
        run_given=frozenset(run_table),
        name=data.get("name", path.stem),
        path=path,
        system=(base / data["system"]).resolve(),
        description=data.get("description", ""),
        run=_run(run_table, f"{where}: [run]", check_span=_spans(frozenset(run_table))),
        controller=ControllerSlot(controller.get("component", "controller"), controller.get("choice"),
                                  fmus, per_choice, registry),
        parameters=parameters,
        record=Record(tuple(signals),
                      None if "interval" not in record
                      else _number(record["interval"], f"{where}: record.interval", positive=True)),
        errors=errors,
        variants=variants,
        sweep=None if "sweep" not in data else parse_sweep(data["sweep"], where, list(variants)),
        checks=parse_checks(data.get("checks", {}), where, errors, list(variants)),
        tune=tune,
        sources=sources,
        inputs=input_file,
    )
    _validate(scenario, where)
    return scenario
