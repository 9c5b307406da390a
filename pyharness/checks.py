"""Declared pass/fail checks: a scenario's ``[checks]`` table, validated, evaluated on a run.

Each check is a named criterion over one quantity of the run::

    [checks.no_overturn]                    # a flag that must never be true
    signal = "plant.overturned"
    never = true

    [checks.touchdown_near_target]          # a value at an event of the run
    distance = { of = ["plant.x", "plant.y"], to = [6.0, 5.0] }   # to: numbers, or signals
    at = { signal = "plant.z", below = 0.02, after = 25.0 }       # (the reference's, say)
    max = 0.3

    [checks.roll_steady]                    # a bound at all times in a window
    error = "phi"                           # a [metrics.errors] entry: desired - actual
    from = 19.0                             # a time, or an event
    to = 22.0
    measure = "max_abs"
    max = 0.01

    [checks.altitude_rms]                   # a number of metrics.json
    metric = "errors.z.rms"
    max = 0.01

The quantity is exactly one of ``signal`` (a recorded signal), ``error`` (a
``[metrics.errors]`` entry), ``distance`` (the Euclidean distance of recorded
signals to a point, whose coordinates are numbers or recorded signals: a target the scenario's
reference defines is then written once, in the reference) or ``metric`` (a number of
``metrics.json``: ``errors.NAME.rms``,
``errors.NAME.max_abs``, ``wall_time_s``, ``real_time_factor``, ``fmu_time_s``,
``retries``, ``fmu_time_by_instance_s.INSTANCE``).

The criterion: ``never = true`` / ``ever = true`` for Boolean signals, or limits
``min`` and/or ``max`` on a measure of the quantity in the window: ``"all"``
(the default: every sample), ``"max_abs"``, ``"rms"``, ``"mean"``, ``"min"``,
``"max"``, ``"final"`` (the last sample of the window).  ``at`` (a time,
``"end"`` or an event) takes the value at one instant instead of a window.

An event is ``{ signal = ..., below = x }`` or ``{ signal = ..., above = x }``:
the first recorded time (not before ``after``, default the start) at which the
signal is below (above) the level, plus ``delay`` seconds.  ``variants``
restricts a check to some runs: ``"base"`` is the scenario as declared, other
names are its ``[variants]``.

Outcomes: ``pass``, ``fail`` (also when an event of the check never happens,
or a value is NaN) and ``skipped`` (the run ended before the window or instant:
a shortened or failed run).  :func:`parse_checks` checks the table's structure
when the scenario is loaded; :func:`check_signals` checks the names against
what the run records, before it starts; :func:`evaluate_checks` judges a run.
"""

from __future__ import annotations

import math
import time as wallclock
from dataclasses import asdict, dataclass

import numpy as np
import pandas as pd

from pyharness.errors import InputError

__all__ = [
    "BASE",
    "MEASURES",
    "Check",
    "CheckResult",
    "Event",
    "Window",
    "check_signals",
    "evaluate_checks",
    "format_results",
    "parse_checks",
]

#: the label of the scenario as declared (not a variant) in a check's ``variants``
BASE = "base"
#: what ``measure`` may name: a function of the quantity's samples in the window
MEASURES = ("all", "max_abs", "rms", "mean", "min", "max", "final")
#: the numbers of metrics.json a ``metric`` check may name (besides errors.* and per-instance times)
SCALAR_METRICS = ("wall_time_s", "real_time_factor", "fmu_time_s", "retries")
ERROR_FIELDS = ("rms", "max_abs")
_KEYS = {"description", "signal", "error", "distance", "metric", "from", "to", "at", "measure",
         "min", "max", "never", "ever", "variants"}
_SOURCES = ("signal", "error", "distance", "metric")
_TRUE = 0.5  # a Boolean recorded as 0/1 is true above this


def _number(value: object, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or math.isnan(value):
        raise InputError(f"{where}: expected a number, got {value!r}")
    return float(value)


def _name(value: object, where: str) -> str:
    if not isinstance(value, str) or not value:
        raise InputError(f"{where}: expected a name, got {value!r}")
    return value


@dataclass(frozen=True)
class Event:
    """The first recorded time, not before ``after``, at which ``signal`` is below (or above)
    ``level``, plus ``delay``."""

    signal: str
    level: float
    below: bool
    after: float = -math.inf
    delay: float = 0.0

    def describe(self) -> str:
        text = f"{self.signal} {'<' if self.below else '>'} {self.level:g}"
        if self.after > -math.inf:
            text += f" after {self.after:g} s"
        return text + (f" + {self.delay:g} s" if self.delay else "")

    def time(self, t: np.ndarray, frame: pd.DataFrame) -> float | None:
        x = frame[self.signal].to_numpy(dtype=float)
        hit = (t >= self.after) & ((x < self.level) if self.below else (x > self.level))
        k = np.flatnonzero(hit)
        return float(t[k[0]]) + self.delay if k.size else None


def _event(data: object, where: str) -> Event:
    if not isinstance(data, dict):
        raise InputError(f"{where}: expected a time or an event {{ signal = ..., below|above = ... }}")
    unknown = set(data) - {"signal", "below", "above", "after", "delay"}
    if unknown:
        raise InputError(f"{where}: unknown key {sorted(unknown)[0]!r} in the event "
                         "(allowed: signal, below, above, after, delay)")
    if "signal" not in data:
        raise InputError(f"{where}: an event needs 'signal'")
    if ("below" in data) == ("above" in data):
        raise InputError(f"{where}: an event needs exactly one of 'below' and 'above'")
    below = "below" in data
    return Event(_name(data["signal"], f"{where}.signal"),
                 _number(data["below" if below else "above"], f"{where}.{'below' if below else 'above'}"),
                 below,
                 _number(data.get("after", -math.inf), f"{where}.after"),
                 _number(data.get("delay", 0.0), f"{where}.delay"))


Instant = float | Event  # a time [s] or an event; None in a Window means the run's start or end


@dataclass(frozen=True)
class Window:
    """Where a check looks: ``[start, stop]`` (times or events, None: the run's start or end),
    or one instant ``at`` (a time, an event, or ``"end"``)."""

    start: Instant | None = None
    stop: Instant | None = None
    at: Instant | str | None = None

    def describe(self) -> str:
        def one(x, default):
            return default if x is None else f"{x:g} s" if isinstance(x, float) else x.describe()
        if self.at is not None:
            return "at the end" if self.at == "end" else f"at {one(self.at, '')}"
        if self.start is None and self.stop is None:
            return "over the run"
        return f"from {one(self.start, 'start')} to {one(self.stop, 'end')}"

    def events(self) -> list[Event]:
        return [x for x in (self.start, self.stop, self.at) if isinstance(x, Event)]


def _instant(value: object, where: str, end_allowed: bool = False) -> Instant | str:
    if end_allowed and value == "end":
        return "end"
    if isinstance(value, dict):
        return _event(value, where)
    return _number(value, where)


@dataclass(frozen=True)
class Check:
    """One declared criterion (``[checks.NAME]``); ``where`` names it in messages."""

    name: str
    where: str
    description: str = ""
    signal: str | None = None
    error: str | None = None
    distance: tuple[tuple[str, ...], tuple[float | str, ...]] | None = None  # to: numbers or signals
    metric: str | None = None
    window: Window = Window()
    measure: str = "all"  # one of MEASURES, or "never", "ever", "value" (at), "metric"
    min: float | None = None
    max: float | None = None
    variants: tuple[str, ...] | None = None

    def applies_to(self, variant: str | None) -> bool:
        return self.variants is None or (variant or BASE) in self.variants

    def quantity(self) -> str:
        if self.signal is not None:
            return self.signal
        if self.error is not None:
            return f"error {self.error}"
        if self.distance is not None:
            of, to = self.distance
            return f"|({', '.join(of)}) - ({', '.join(c if isinstance(c, str) else f'{c:g}' for c in to)})|"
        return f"metric {self.metric}"

    def criterion(self) -> str:
        """The check in words: ``max_abs(error phi) <= 0.01 from 19 s to 22 s``."""
        if self.measure in ("never", "ever"):
            return f"{self.quantity()} {self.measure} true {self.window.describe()}"
        if self.measure in ("metric", "all", "value"):
            head = self.quantity()
        else:
            head = f"{self.measure}({self.quantity()})"
        if self.min is not None and self.max is not None:
            limits = f"in [{self.min:g}, {self.max:g}]"
        elif self.min is not None:
            limits = f">= {self.min:g}"
        else:
            limits = f"<= {self.max:g}"
        if self.measure == "all":
            limits += " at all times"
        return f"{head} {limits}" + ("" if self.measure == "metric" else f" {self.window.describe()}")

    def signals(self, errors: dict) -> list[str]:
        """The recorded signals the check reads (``errors``: the scenario's [metrics.errors])."""
        names = [e.signal for e in self.window.events()]
        if self.signal is not None:
            names.append(self.signal)
        if self.error is not None:
            names += [errors[self.error].desired, errors[self.error].actual]
        if self.distance is not None:
            names += list(self.distance[0]) + [c for c in self.distance[1] if isinstance(c, str)]
        return names


def _check(name: str, data: object, where: str, errors: dict, variants: list[str]) -> Check:
    if not isinstance(data, dict):
        raise InputError(f"{where}: expected a table [checks.{name}]")
    unknown = set(data) - _KEYS
    if unknown:
        raise InputError(f"{where}: unknown key {sorted(unknown)[0]!r} (allowed: {', '.join(sorted(_KEYS))})")
    sources = [k for k in _SOURCES if k in data]
    if len(sources) != 1:
        raise InputError(f"{where}: needs exactly one of {', '.join(_SOURCES)}"
                         + (f" (got {', '.join(sources)})" if sources else ""))
    source = sources[0]
    kwargs: dict = {}
    if source == "signal":
        kwargs["signal"] = _name(data["signal"], f"{where}.signal")
    elif source == "error":
        kwargs["error"] = _name(data["error"], f"{where}.error")
        if kwargs["error"] not in errors:
            raise InputError(f"{where}.error: {kwargs['error']!r} is not in [metrics.errors] "
                             f"(declared: {', '.join(errors) or 'none'})")
    elif source == "distance":
        spec = data["distance"]
        if not isinstance(spec, dict) or set(spec) != {"of", "to"}:
            raise InputError(f"{where}.distance: expected {{ of = [signals], to = [numbers or signals] }}")
        of, to = spec["of"], spec["to"]
        if not isinstance(of, list) or not of or not isinstance(to, list) or len(of) != len(to):
            raise InputError(f"{where}.distance: 'of' and 'to' must be lists of the same length")
        kwargs["distance"] = (tuple(_name(s, f"{where}.distance.of") for s in of),
                              tuple(_name(c, f"{where}.distance.to") if isinstance(c, str)
                                    else _number(c, f"{where}.distance.to") for c in to))
    else:
        kwargs["metric"] = _metric(_name(data["metric"], f"{where}.metric"), f"{where}.metric", errors)
    for key in ("min", "max"):
        if key in data:
            kwargs[key] = _number(data[key], f"{where}.{key}")
    for key in ("never", "ever"):
        if key in data and data[key] is not True:
            raise InputError(f"{where}.{key}: only '{key} = true' is meaningful, got {data[key]!r}")
    flags = [k for k in ("never", "ever") if k in data]
    has_limits = "min" in kwargs or "max" in kwargs
    if "min" in kwargs and "max" in kwargs and kwargs["min"] > kwargs["max"]:
        raise InputError(f"{where}: min {kwargs['min']!r} is above max {kwargs['max']!r}")
    if len(flags) > 1 or (flags and has_limits):
        raise InputError(f"{where}: give one criterion: never, ever, or min/max limits")
    if not flags and not has_limits:
        raise InputError(f"{where}: no criterion: give 'never = true', 'ever = true', 'min' or 'max'")
    if flags and source != "signal":
        raise InputError(f"{where}.{flags[0]}: applies to a (Boolean) signal, not to {source}")
    windowed = [k for k in ("from", "to", "at", "measure") if k in data]
    if source == "metric":
        if windowed:
            raise InputError(f"{where}.{windowed[0]}: a metric check has no window (the metric has its own)")
        kwargs["measure"] = "metric"
    elif "at" in data:
        if "from" in data or "to" in data or "measure" in data:
            raise InputError(f"{where}.at: takes one instant; remove from/to/measure")
        if flags:
            raise InputError(f"{where}.at: never/ever look at a window, not an instant")
        kwargs["window"] = Window(at=_instant(data["at"], f"{where}.at", end_allowed=True))
        kwargs["measure"] = "value"
    else:
        start = None if "from" not in data else _instant(data["from"], f"{where}.from")
        stop = None if "to" not in data else _instant(data["to"], f"{where}.to")
        if isinstance(start, float) and isinstance(stop, float) and start >= stop:
            raise InputError(f"{where}: from {start!r} is not before to {stop!r}")
        kwargs["window"] = Window(start, stop)
        if flags:
            kwargs["measure"] = flags[0]
            if "measure" in data:
                raise InputError(f"{where}.measure: not with {flags[0]}")
        else:
            measure = data.get("measure", "all")
            if measure not in MEASURES:
                raise InputError(f"{where}.measure: {measure!r} is not one of {', '.join(MEASURES)}")
            kwargs["measure"] = measure
    if "variants" in data:
        names = data["variants"]
        if not isinstance(names, list) or not names:
            raise InputError(f"{where}.variants: expected a list of names ({BASE!r}: the scenario as declared)")
        for v in names:
            if v != BASE and v not in variants:
                raise InputError(f"{where}.variants: {v!r} is neither {BASE!r} nor a declared variant "
                                 f"(variants: {', '.join(variants) or 'none'})")
        kwargs["variants"] = tuple(names)
    description = data.get("description", "")
    if not isinstance(description, str):
        raise InputError(f"{where}.description: expected a string")
    return Check(name, where, description, **kwargs)


def _metric(path: str, where: str, errors: dict) -> str:
    parts = path.split(".")
    if len(parts) == 1 and path in SCALAR_METRICS:
        return path
    if len(parts) == 3 and parts[0] == "errors":
        if parts[1] not in errors:
            raise InputError(f"{where}: {path!r}: no error {parts[1]!r} in [metrics.errors] "
                             f"(declared: {', '.join(errors) or 'none'})")
        if parts[2] not in ERROR_FIELDS:
            raise InputError(f"{where}: {path!r}: an error has {', '.join(ERROR_FIELDS)}, not {parts[2]!r}")
        return path
    if len(parts) == 2 and parts[0] == "fmu_time_by_instance_s":
        return path  # the instance is checked against the system in check_signals
    raise InputError(f"{where}: unknown metric {path!r} (metrics: {', '.join(SCALAR_METRICS)}, "
                     f"errors.NAME.{{{','.join(ERROR_FIELDS)}}}, fmu_time_by_instance_s.INSTANCE)")


def parse_checks(data: object, where: str, errors: dict, variants: list[str]) -> dict[str, Check]:
    """The ``[checks]`` table as :class:`Check` objects; :class:`InputError` names the field.

    ``errors`` is the scenario's ``[metrics.errors]`` (names an ``error`` or ``metric`` may use),
    ``variants`` its variant names."""
    if not isinstance(data, dict):
        raise InputError(f"{where}: [checks] must be a table of named checks")
    if BASE in variants and any(isinstance(d, dict) and BASE in d.get("variants", []) for d in data.values()):
        raise InputError(f"{where}: a variant is named {BASE!r}, which checks.*.variants uses for the "
                         "scenario as declared: rename the variant")
    return {name: _check(name, spec, f"{where}: checks.{name}", errors, variants) for name, spec in data.items()}


def check_signals(checks: dict[str, Check], errors: dict, recorded: list[str], types: dict[str, str],
                  instances: list[str]) -> None:
    """Before the run: every signal a check reads is recorded (``recorded``); ``never``/``ever``
    read a Boolean (``types``: signal -> FMI type); per-instance times name an instance."""
    known = set(recorded)
    for check in checks.values():
        for signal in check.signals(errors):
            if signal not in known:
                hint = ("it is not recorded: add it to record.signals" if signal in types
                        else "no such variable in the system")
                raise InputError(f"{check.where}: signal {signal!r}: {hint}")
        if check.measure in ("never", "ever") and types.get(check.signal) not in ("Boolean", "Integer"):
            raise InputError(f"{check.where}.{check.measure}: {check.signal!r} is a "
                             f"{types.get(check.signal)}, not a Boolean: use min/max bounds")
        if check.metric and check.metric.startswith("fmu_time_by_instance_s."):
            instance = check.metric.split(".", 1)[1]
            if instance not in instances:
                raise InputError(f"{check.where}.metric: no instance {instance!r} "
                                 f"(instances: {', '.join(instances)})")


@dataclass
class CheckResult:
    """The outcome of one check: ``status`` pass/fail/skipped, the measured ``value`` and the
    ``time`` it refers to (where one does), a one-line ``message``, the evaluation's ``seconds``."""

    name: str
    status: str
    criterion: str
    value: float | None = None
    time: float | None = None
    message: str = ""
    description: str = ""
    seconds: float = 0.0

    @property
    def ok(self) -> bool:
        return self.status != "fail"

    def as_dict(self) -> dict:
        """The fields, JSON-ready (a non-finite value or time becomes None)."""
        return {k: None if isinstance(v, float) and not math.isfinite(v) else v for k, v in asdict(self).items()}


@dataclass
class _Outcome:
    status: str
    value: float | None = None
    time: float | None = None
    message: str = ""


def _limits(check: Check, value: float, what: str, at: float | None = None) -> _Outcome:
    where = "" if at is None else f" at t = {at:.6g} s"
    if math.isnan(value):
        return _Outcome("fail", None, at, f"{what} is NaN{where}")
    if check.min is not None and value < check.min:
        return _Outcome("fail", value, at, f"{what} = {value:.6g}{where}, below min {check.min:g}")
    if check.max is not None and value > check.max:
        return _Outcome("fail", value, at, f"{what} = {value:.6g}{where}, above max {check.max:g}")
    return _Outcome("pass", value, at, f"{what} = {value:.6g}{where}")


def _quantity(check: Check, frame: pd.DataFrame, errors: dict) -> np.ndarray:
    if check.signal is not None:
        return frame[check.signal].to_numpy(dtype=float)
    if check.error is not None:
        spec = errors[check.error]
        return frame[spec.desired].to_numpy(dtype=float) - frame[spec.actual].to_numpy(dtype=float)
    of, to = check.distance
    return np.sqrt(sum((frame[s].to_numpy(dtype=float) - (frame[c].to_numpy(dtype=float) if isinstance(c, str) else c))
                       ** 2 for s, c in zip(of, to)))


def _resolve(x: Instant | None, t: np.ndarray, frame: pd.DataFrame) -> tuple[float | None, str | None]:
    """A window bound as a time; ``(None, reason)`` when an event never happens."""
    if isinstance(x, Event):
        when = x.time(t, frame)
        return (when, None) if when is not None else (None, f"event {x.describe()} never happened")
    return x, None


def _metric_value(metrics: dict, path: str) -> float | None:
    value: object = metrics
    for part in path.split("."):
        if not isinstance(value, dict) or part not in value:
            return None
        value = value[part]
    return None if value is None else float(value)


def _evaluate(check: Check, frame: pd.DataFrame, metrics: dict, errors: dict) -> _Outcome:
    if check.measure == "metric":
        value = _metric_value(metrics, check.metric)
        if value is None:
            return _Outcome("skipped", message=f"metrics.json has no {check.metric} (the window was empty)")
        return _limits(check, value, check.metric)
    t = frame["time"].to_numpy(dtype=float)
    if t.size == 0:
        return _Outcome("skipped", message="the run recorded nothing")
    end = float(t[-1])
    x = _quantity(check, frame, errors)
    what = check.quantity() if check.measure in ("all", "value", "never", "ever") else \
        f"{check.measure}({check.quantity()})"
    w = check.window
    if w.at is not None:
        if w.at == "end":
            return _limits(check, float(x[-1]), what, end)
        when, reason = _resolve(w.at, t, frame)
        if when is None:
            return _Outcome("fail", message=reason)
        if when > end + 1e-12 or when < t[0] - 1e-12:
            return _Outcome("skipped", message=f"not reached: t = {when:.6g} s is outside the run "
                                               f"({t[0]:.6g} to {end:.6g} s)")
        return _limits(check, float(np.interp(when, t, x)), what, when)
    t0, reason = _resolve(w.start, t, frame)
    if reason:
        return _Outcome("fail", message=reason)
    t1, reason = _resolve(w.stop, t, frame)
    if reason:
        return _Outcome("fail", message=reason)
    t0 = -math.inf if t0 is None else t0
    t1 = math.inf if t1 is None else t1
    if t0 > end:
        return _Outcome("skipped", message=f"not reached: the window starts at {t0:.6g} s, "
                                           f"the run ended at {end:.6g} s")
    mask = (t >= t0) & (t <= t1)
    if not mask.any():
        return _Outcome("skipped", message=f"no sample between {t0:.6g} and {t1:.6g} s")
    tw, xw = t[mask], x[mask]
    if check.measure in ("never", "ever"):
        true = np.flatnonzero(xw > _TRUE)
        if check.measure == "never":
            if true.size:
                return _Outcome("fail", 1.0, float(tw[true[0]]),
                                f"{check.signal} is true at t = {tw[true[0]]:.6g} s")
            return _Outcome("pass", 0.0, None, f"{check.signal} never true")
        if true.size:
            return _Outcome("pass", 1.0, float(tw[true[0]]),
                            f"{check.signal} first true at t = {tw[true[0]]:.6g} s")
        return _Outcome("fail", 0.0, None, f"{check.signal} is never true")
    nan = np.flatnonzero(np.isnan(xw))
    if nan.size:
        return _Outcome("fail", None, float(tw[nan[0]]), f"{what} is NaN at t = {tw[nan[0]]:.6g} s")
    if check.measure == "all":
        k_lo, k_hi = int(np.argmin(xw)), int(np.argmax(xw))
        lo = _limits(check, float(xw[k_lo]), what, float(tw[k_lo]))
        hi = _limits(check, float(xw[k_hi]), what, float(tw[k_hi]))
        failed = [o for o in (lo, hi) if o.status == "fail"]
        if failed:  # the sample furthest outside
            decisive = max(failed, key=lambda o: (check.min - o.value) if o is lo else (o.value - check.max))
        elif check.min is None or (check.max is not None and check.max - hi.value <= lo.value - check.min):
            decisive = hi  # the sample nearest a limit
        else:
            decisive = lo
        if decisive.status == "fail":
            outside = (xw < (check.min if check.min is not None else -math.inf)) | \
                      (xw > (check.max if check.max is not None else math.inf))
            k = np.flatnonzero(outside)
            decisive.message += f"; outside from t = {tw[k[0]]:.6g} s, {k.size} samples"
        else:
            decisive.message = f"{what} in [{xw[k_lo]:.6g}, {xw[k_hi]:.6g}]"
        return decisive
    if check.measure == "max_abs":
        k = int(np.argmax(np.abs(xw)))
        return _limits(check, float(abs(xw[k])), what, float(tw[k]))
    if check.measure == "max":
        k = int(np.argmax(xw))
        return _limits(check, float(xw[k]), what, float(tw[k]))
    if check.measure == "min":
        k = int(np.argmin(xw))
        return _limits(check, float(xw[k]), what, float(tw[k]))
    if check.measure == "final":
        return _limits(check, float(xw[-1]), what, float(tw[-1]))
    value = float(np.sqrt(np.mean(xw * xw))) if check.measure == "rms" else float(np.mean(xw))
    outcome = _limits(check, value, what)
    outcome.message += f" over {tw[0]:.6g} to {tw[-1]:.6g} s"
    return outcome


def evaluate_checks(checks: dict[str, Check], frame: pd.DataFrame, metrics: dict, errors: dict,
                    variant: str | None = None) -> list[CheckResult]:
    """Judge a run: its ``frame`` (``time`` and the recorded signals) and ``metrics``, with the
    checks that apply to ``variant`` (None: the scenario as declared).

    Examples
    --------
    >>> import pandas as pd
    >>> checks = parse_checks({"low": {"signal": "a.x", "max": 1.0}}, "s.toml", {}, [])
    >>> frame = pd.DataFrame({"time": [0.0, 1.0], "a.x": [0.5, 2.0]})
    >>> [(r.name, r.status, r.value) for r in evaluate_checks(checks, frame, {}, {})]
    [('low', 'fail', 2.0)]
    """
    results = []
    for check in checks.values():
        if not check.applies_to(variant):
            continue
        began = wallclock.perf_counter()
        outcome = _evaluate(check, frame, metrics, errors)
        results.append(CheckResult(check.name, outcome.status, check.criterion(), outcome.value, outcome.time,
                                   outcome.message, check.description, wallclock.perf_counter() - began))
    return results


def format_results(results: list[CheckResult]) -> list[str]:
    """One line per check (status, name, criterion, measured, evaluation time), then a summary."""
    if not results:
        return ["checks: none declared for this run"]
    width = max(len(r.name) for r in results)
    crit = min(max(len(r.criterion) for r in results), 72)
    lines = [f"  {r.status.upper():<7} {r.name:<{width}}  {r.criterion:<{crit}}  {r.message}"
             f"  ({r.seconds * 1e3:.1f} ms)" for r in results]
    counts = {s: sum(r.status == s for r in results) for s in ("pass", "fail", "skipped")}
    total = sum(r.seconds for r in results)
    lines.append(f"checks: {counts['pass']} passed, {counts['fail']} failed, {counts['skipped']} skipped "
                 f"({total * 1e3:.1f} ms)")
    return lines
