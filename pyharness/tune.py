"""One tuning procedure for every controller: a derivative-free search over a scenario's ``[tune]`` table.

Each controller's entry in the registry (``controllers.toml``, :mod:`pyharness.registry`) names the
FMU parameters to tune with their bounds; the scenario gives the rest, and may give a controller's
bounds itself (they replace the registry's)::

    [tune]
    horizon = 20.0        # stop time of the tuning runs [s] (default: the scenario's)
    samples = 4           # default --samples
    budget = 40           # default --budget: evaluations of the cost per controller
    seed = 0              # default --seed: the tuning's samples (claims are judged on another seed)
    held_out = 12         # default --samples of the one-knob check on held-out samples (reproduction.one_knob)
    [tune.start.smc]      # optional: where the search starts (default: the values the scenario runs with)
    k1 = 6.0              # a knob's name as in tuned.json's knob_values
    [tune.smc]            # optional: instead of the registry's [controllers.smc.tune]
    "ctrl.k1[1]" = { bounds = [1.0, 30.0], log = true }
    k1 = { bounds = [1.0, 30.0], log = true, set = ["ctrl.k1[1]", "ctrl.k1[2]"] }   # one value, two parameters

Each evaluation runs the scenario with the candidate values on ``samples`` disturbance samples
of its ``[sweep]`` (seed ``seed``; the same samples for every candidate and every controller) on
dask, and averages one cost (:func:`run_cost`, documented in ``docs/campaigns.md``):

    J = rms(z_e)/0.1 m + (rms(phi_e) + rms(theta_e) + rms(psi_e))/0.02 rad
        + 0.1 * sum over U2, U3, U4 of rms(dU/dt)/(100 N m/s)      (control effort / chattering)
        + 100 if the run failed or the vehicle overturned           (crash penalty)

(the first three terms count up to 100 in each run: a spinning yaw or a divergence is as bad as a
crash, and a crash costs 100 to 200), with the errors of the scenario's ``[metrics.errors]`` (names
z, phi, theta, psi).  The search is scipy's Nelder-Mead on the parameters mapped to [0, 1]
(logarithmically where ``log = true``), from ``[tune.start.<controller>]`` (else the scenario's
values), then a compass search: each knob alone x2 and x0.5 (clipped to its
bounds), a move kept when it lowers the cost, until no such move does (then x sqrt 2); at most
``budget`` evaluations in all, of which Nelder-Mead takes what the compass does not need
(:func:`nelder_mead_share`).  The compass is the issue's acceptance test turned into the search's
last stage: a result it leaves is one no one-knob change of x0.5 or x2 beats on the tuning's own
samples (``converged`` in tuned.json), and ``at_bound`` names the knobs that ended on a bound.
Every evaluation is appended to
``DIR/evaluations.jsonl`` as it ends; a restarted search replays the same deterministic path from
that cache, so an interrupted tuning resumes where it stopped.  ``DIR/tuned.json`` holds the
result: parameters, cost, budget, seed, samples, wall time.
"""

from __future__ import annotations

import json
import math
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from pyharness.errors import InputError
from sspsystem.files import write_atomic
from pyharness.scenario import Scenario

__all__ = ["COMPASS_FACTORS", "Knob", "current_value", "evaluate", "for_controller", "held_out_samples", "knobs",
           "nelder_mead_share", "read_result", "run_cost", "start_value", "tune", "tuning_seed"]

Z_SCALE = 0.1  # [m]
ANGLE_SCALE = 0.02  # [rad]
RATE_SCALE = 100.0  # [N m/s]
EFFORT_WEIGHT = 0.1
CRASH = 100.0
EVALUATIONS = "evaluations.jsonl"
RESULT = "tuned.json"
COMPASS_FACTORS = (2.0, math.sqrt(2.0))  # the one-knob check's factor first, then a finer one


@dataclass(frozen=True)
class Knob:
    name: str  # component.variable, or a label of the parameters in ``targets``
    low: float
    high: float
    log: bool
    targets: tuple[str, ...] = ()  # the parameters set to the knob's value (default: its name)

    @property
    def parameters(self) -> tuple[str, ...]:
        return self.targets or (self.name,)

    def scaled(self, u: float, factor: float) -> float:
        """The unit coordinate of this knob's value at ``u`` times ``factor``, clipped to the bounds."""
        return min(max(self.to_unit(self.from_unit(u) * factor), 0.0), 1.0)

    def to_unit(self, value: float) -> float:
        if self.log:
            return (math.log(value) - math.log(self.low)) / (math.log(self.high) - math.log(self.low))
        return (value - self.low) / (self.high - self.low)

    def from_unit(self, u: float) -> float:
        u = min(max(u, 0.0), 1.0)
        if self.log:
            return math.exp(math.log(self.low) + u * (math.log(self.high) - math.log(self.low)))
        return self.low + u * (self.high - self.low)


def knobs(scenario: Scenario, controller: str) -> list[Knob]:
    """The ``[tune.<controller>]`` table of ``scenario``, checked."""
    where = f"{scenario.path}: [tune.{controller}]"
    table = scenario.tune.get(controller)
    if not isinstance(table, dict) or not table:
        raise InputError(f"{where}: missing or empty: nothing to tune for controller {controller!r}")
    out = []
    for name, spec in table.items():
        at = f"{where}.{name!r}"
        if not isinstance(spec, dict) or set(spec) - {"bounds", "log", "set"} or "bounds" not in spec:
            raise InputError(f"{at}: expected {{ bounds = [low, high], log = true|false, set = [...] }}, "
                             f"got {spec!r}")
        targets = spec.get("set", [])
        if not isinstance(targets, list) or not all(isinstance(t, str) and "." in t for t in targets):
            raise InputError(f"{at}.set: expected a list of component.variable names, got {targets!r}")
        if not targets and "." not in name:
            raise InputError(f"{at}: must be written component.variable (or list its parameters in set)")
        bounds = spec["bounds"]
        if (not isinstance(bounds, list) or len(bounds) != 2
                or not all(isinstance(b, (int, float)) and not isinstance(b, bool) for b in bounds)
                or not bounds[0] < bounds[1]):
            raise InputError(f"{at}.bounds: expected [low, high] with low < high, got {bounds!r}")
        log = spec.get("log", False)
        if not isinstance(log, bool):
            raise InputError(f"{at}.log: expected true or false, got {log!r}")
        if log and bounds[0] <= 0:
            raise InputError(f"{at}: log = true needs bounds above 0, got {bounds!r}")
        out.append(Knob(name, float(bounds[0]), float(bounds[1]), log, tuple(targets)))
    return out


def read_result(directory: Path, *keys: str) -> dict:
    """``directory/tuned.json`` as :func:`tune` wrote it, with ``keys`` required; bad input names the file."""
    path = Path(directory) / RESULT
    try:
        held = json.loads(path.read_text())
        missing = [k for k in keys if k not in held]
    except (OSError, ValueError, TypeError) as error:
        raise InputError(f"{path}: no tuned.json of pyharness tune ({type(error).__name__}: {error}); "
                         "run pyharness tune (make tune)") from None
    if missing:
        raise InputError(f"{path}: not a tuned.json of pyharness tune: no {', '.join(missing)}")
    return held


def nelder_mead_share(budget: int, dimensions: int) -> int:
    """Evaluations left to Nelder-Mead: half the budget (at least one simplex), the compass the rest.
    Measured on Case 2 (budget 40): Nelder-Mead found the basin, the compass most of the gain."""
    return max((budget + 1) // 2, dimensions + 1)


def start_value(scenario: Scenario, controller: str, knob: Knob) -> float:
    """Where the search starts ``knob``: ``[tune.start.<controller>]``, else the value the scenario
    runs with.  A recorded start keeps ``make tune`` reproducible once its output is shipped (the
    search would otherwise start from its own result)."""
    table = scenario.tune.get("start", {})
    where = f"{scenario.path}: [tune.start]"
    if not isinstance(table, dict) or not all(isinstance(v, dict) for v in table.values()):
        raise InputError(f"{where}: expected [tune.start.<controller>] tables of knob = value, got {table!r}")
    chosen = table.get(controller, {})
    unknown = set(chosen) - {k.name for k in knobs(scenario, controller)}
    if unknown:
        raise InputError(f"{where}.{controller}: no knob {', '.join(sorted(unknown))} "
                         f"(the knobs: {', '.join(k.name for k in knobs(scenario, controller))})")
    if knob.name not in chosen:
        return current_value(for_controller(scenario, controller), knob)
    value = chosen[knob.name]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not knob.low <= value <= knob.high:
        raise InputError(f"{where}.{controller}.{knob.name}: expected a number in [{knob.low:g}, {knob.high:g}], "
                         f"got {value!r}")
    return float(value)


def _setting(scenario: Scenario, key: str, default):
    value = scenario.tune.get(key, default)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or value <= 0:
        raise InputError(f"{scenario.path}: [tune].{key}: expected a positive number, got {value!r}")
    return value


def held_out_samples(scenario: Scenario) -> int:
    """``[tune].held_out``: how many held-out samples the one-knob check takes (default 12)."""
    return int(_setting(scenario, "held_out", 12))


def tuning_seed(scenario: Scenario) -> int:
    """``[tune].seed``: the seed of the tuning's samples (default 0).  Claims are judged on samples
    of another seed (held out: :mod:`reproduction.campaign`)."""
    value = scenario.tune.get("seed", 0)
    if isinstance(value, bool) or not isinstance(value, int) or value < 0:
        raise InputError(f"{scenario.path}: [tune].seed: expected a non-negative integer, got {value!r}")
    return value


def for_controller(scenario: Scenario, controller: str) -> Scenario:
    """The scenario with ``controller`` in its slot and the ``[tune]`` horizon as its stop time."""
    if controller not in scenario.controller.fmus:
        where = scenario.controller.registry or f"the [controller] fmus of {scenario.path}"
        raise InputError(f"--controller {controller}: not one of {', '.join(scenario.controller.fmus)} ({where})")
    overrides = [f'controller.choice="{controller}"']
    if "horizon" in scenario.tune:
        overrides.append(f"run.stop_time={float(_setting(scenario, 'horizon', 1.0))!r}")
    return scenario.with_overrides(overrides)


# -- on a worker ------------------------------------------------------------------------


def run_cost(result, scenario: Scenario) -> dict:
    """The cost of one run and its terms (the module's docstring gives the formula)."""
    errors = result.metrics.get("errors", {})
    crashed = not result.ok
    frame = result.frame
    if "plant.overturned" in frame and len(frame):
        crashed |= bool(np.max(frame["plant.overturned"].to_numpy(dtype=float)) > 0)

    def error_rms(name):
        value = errors.get(name, {}).get("rms")
        return 0.0 if value is None or not math.isfinite(value) else float(value)

    tracking = error_rms("z") / Z_SCALE + sum(error_rms(a) for a in ("phi", "theta", "psi")) / ANGLE_SCALE
    effort = 0.0
    slot = scenario.controller.component
    t = frame["time"].to_numpy(dtype=float) if len(frame) > 1 else None
    for u in ("U2", "U3", "U4"):
        column = f"{slot}.{u}"
        if t is not None and column in frame:
            rate = np.diff(frame[column].to_numpy(dtype=float)) / np.diff(t)
            effort += float(np.sqrt(np.mean(rate * rate))) / RATE_SCALE
    # tracking and effort count up to CRASH: a yaw that spins (its error grows by 2 pi a turn) or a
    # run that diverges is as bad as a crash, not 60 times worse, so one sample cannot outweigh the rest
    cost = tracking + EFFORT_WEIGHT * effort
    cost = min(cost, CRASH) if math.isfinite(cost) else CRASH
    return {"cost": cost + (CRASH if crashed else 0.0), "tracking": tracking, "effort": effort,
            "crashed": crashed}


def _task(scenario: Scenario, values: dict) -> dict:
    from pyharness.runner import run_scenario

    try:
        result = run_scenario(replace(scenario, parameters={**scenario.parameters, **values}))
        return run_cost(result, scenario)
    except Exception as error:  # noqa: BLE001 - a candidate that cannot run costs a crash
        return {"cost": CRASH, "tracking": math.nan, "effort": math.nan, "crashed": True,
                "error": f"{type(error).__name__}: {error}"}


# -- the client -------------------------------------------------------------------------


def _samples(scenario: Scenario, samples: int, seed: int) -> list[dict]:
    from pyharness.sampling import draw_samples

    if scenario.sweep is None:
        raise InputError(f"{scenario.path}: no [sweep] table: tuning needs its sampled disturbances")
    table = draw_samples(scenario.sweep, seed, samples)
    return [{p: float(r[p]) for p in scenario.sweep.parameters if not math.isnan(r[p])}
            for r in table.to_dict("records")]


def _mean_cost(client, scenario: Scenario, values: dict, draws: list[dict]) -> dict:
    if client is None:
        rows = [_task(scenario, {**d, **values}) for d in draws]
    else:
        rows = client.gather(client.map(_task, [scenario] * len(draws), [{**d, **values} for d in draws],
                                        pure=False))
    return {"cost": float(np.mean([r["cost"] for r in rows])), "per_sample": [r["cost"] for r in rows],
            "crashes": int(sum(bool(r["crashed"]) for r in rows))}


def current_value(scenario: Scenario, knob: Knob) -> float:
    """The value the scenario would run ``knob`` with (scenario, system, or the FMU's start value)."""
    from pyharness.runner import prepare

    first = knob.parameters[0]
    if first in scenario.parameters:
        return float(scenario.parameters[first])
    slot = scenario.controller
    component, _, variable = first.partition(".")
    chosen = slot.parameters.get(slot.choice, {}) if component == slot.component else {}
    if variable in chosen:  # [controller.parameters.<choice>]: the runner applies it under [parameters]
        return float(chosen[variable])
    prepared = prepare(scenario)
    try:
        values = []
        for name in knob.parameters:
            component, _, variable = name.partition(".")
            if component not in prepared.fmus:
                raise InputError(f"{scenario.path}: [tune] {knob.name!r}: no component {component!r} for {name!r}")
            info = prepared.fmus[component].variable(variable, f"{scenario.path}: [tune] {knob.name!r}")
            if info.causality != "parameter" or info.type != "Real":
                raise InputError(f"{scenario.path}: [tune] {knob.name!r}: {name} is a {info.type} "
                                 f"{info.causality}, not a Real parameter")
            bound = prepared.system.components[component].parameters.get(variable)
            values.append(float(bound if bound is not None else info.start))
        return values[0]
    finally:
        prepared.close()


def evaluate(scenario: Scenario, controller: str, samples: int, seed: int | None, sets: list[str] | None = None,
             scheduler: str | None = None, workers: int | None = None) -> dict:
    """The cost of the scenario's current values (with ``--set`` overrides) for ``controller``."""
    seed = tuning_seed(scenario) if seed is None else seed
    run = for_controller(scenario, controller).with_overrides(list(sets or []))
    draws = _samples(run, samples, seed)
    client, cluster = _connect(scheduler, workers)
    try:
        out = _mean_cost(client, run, {}, draws)
    finally:
        _close(client, cluster)
    return {"scenario": str(scenario.path), "controller": controller, "samples": samples, "seed": seed,
            "set": list(sets or []), **out}


def _connect(scheduler, workers):
    if workers == 0:
        return None, None
    from pyharness.sweep import dask_client

    return dask_client(scheduler, workers)


def _close(client, cluster):
    if client is not None:
        client.close()
    if cluster is not None:
        cluster.close()


def tune(scenario: Scenario, controller: str, samples: int | None, seed: int | None, budget: int | None, out: Path,
         scheduler: str | None = None, workers: int | None = None, log=print) -> dict:
    """Minimize the cost over ``[tune.<controller>]``; resumable from ``out/evaluations.jsonl``."""
    from scipy.optimize import minimize

    out = Path(out)
    seed = tuning_seed(scenario) if seed is None else seed
    run = for_controller(scenario, controller)
    space = knobs(scenario, controller)
    samples = int(samples or _setting(scenario, "samples", 4))
    budget = int(budget or _setting(scenario, "budget", 40))
    if budget < 1 or samples < 1:
        raise InputError("--budget and --samples: expected at least 1")
    draws = _samples(run, samples, seed)
    x0 = np.array([min(max(k.to_unit(start_value(scenario, controller, k)), 0.0), 1.0) for k in space])
    out.mkdir(parents=True, exist_ok=True)
    header = {"scenario": str(scenario.path), "controller": controller, "samples": samples, "seed": seed,
              "knobs": [k.name for k in space], "horizon": run.run.stop_time}
    cache: dict[tuple, dict] = {}
    path = out / EVALUATIONS
    if path.exists():
        lines = path.read_text().splitlines()
        held = json.loads(lines[0]) if lines else {}
        if {k: held.get(k) for k in header} != header:
            raise InputError(f"{out}: holds a tuning of another scenario, controller, seed, samples or knobs "
                             f"({ {k: held.get(k) for k in header} }): choose another --out or delete it")
        for line in lines[1:]:
            row = json.loads(line)
            cache[tuple(row["unit"])] = row
    else:
        path.write_text(json.dumps(header) + "\n")
    began = time.perf_counter()
    client, cluster = _connect(scheduler, workers)
    done = {"n": len(cache)}

    def cost(u: np.ndarray) -> float:
        u = np.clip(u, 0.0, 1.0)
        key = tuple(round(float(x), 12) for x in u)
        if key in cache:
            return cache[key]["cost"]
        if done["n"] >= budget:
            return math.inf  # the budget is spent: the optimizer is stopped below
        values = {p: k.from_unit(x) for k, x in zip(space, key) for p in k.parameters}
        row = {"unit": list(key), "values": values, **_mean_cost(client, run, values, draws)}
        cache[key] = row
        done["n"] += 1
        with open(path, "a") as f:
            f.write(json.dumps(row) + "\n")
        log(f"{controller}: evaluation {done['n']}/{budget}: cost {row['cost']:.4f} "
            + " ".join(f"{n.split('.')[-1]}={v:.4g}" for n, v in values.items()))
        return row["cost"]

    try:
        simplex = np.array([x0] + [np.clip(x0 + 0.25 * (np.eye(len(space))[i] * (1 if x0[i] <= 0.75 else -1)), 0, 1)
                                   for i in range(len(space))])
        minimize(cost, x0, method="Nelder-Mead", bounds=[(0.0, 1.0)] * len(space),
                 options={"maxfev": nelder_mead_share(budget, len(space)), "initial_simplex": simplex,
                          "xatol": 1e-3, "fatol": 1e-4})
        converged = _compass(cost, space, min(cache.values(), key=lambda r: r["cost"])["unit"])
    finally:
        _close(client, cluster)
    best = min(cache.values(), key=lambda r: r["cost"])
    result = {**header, "budget": budget, "evaluations": len(cache), "parameters": best["values"],
              "knob_values": {k.name: k.from_unit(x) for k, x in zip(space, best["unit"])},
              "cost": best["cost"], "per_sample": best["per_sample"], "crashes": best["crashes"],
              "start_cost": cache.get(tuple(round(float(x), 12) for x in x0), {}).get("cost"),
              "converged": converged,
              "at_bound": [k.name for k, x in zip(space, best["unit"]) if x <= 1e-9 or x >= 1 - 1e-9],
              "wall_time_s": time.perf_counter() - began}
    write_atomic(out / RESULT, lambda p: p.write_text(json.dumps(result, indent=2) + "\n"))
    return result


def _compass(cost, space: list[Knob], start) -> bool:
    """Move one knob at a time by each of :data:`COMPASS_FACTORS` (up, then down) while that lowers
    ``cost``; True when no move of the finest factor does, False when the budget ran out first."""
    u = [float(x) for x in start]
    best = cost(np.array(u))
    for factor in COMPASS_FACTORS:
        improved = True
        while improved:
            improved = False
            for i, knob in enumerate(space):
                for f in (factor, 1.0 / factor):
                    trial = list(u)
                    trial[i] = knob.scaled(u[i], f)
                    if trial[i] == u[i]:
                        continue  # on the bound already
                    c = cost(np.array(trial))
                    if math.isinf(c):
                        return False  # the budget is spent
                    if c < best:
                        u, best, improved = trial, c, True
                        break
    return True
