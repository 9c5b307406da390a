"""What a robustness campaign samples: a scenario's ``[sweep]`` table, and the sample table.

A ``[sweep]`` table declares groups of parameters drawn together; each group is
drawn in a share ``probability`` of the samples, and where it is not, its
parameters keep the scenario's values (so a misoperation or wind group that is
not drawn leaves the nominal scenario)::

    [sweep]
    metrics = "reproduction.run_metrics:case2_landing"   # optional: claim metrics of one run
    variants = ["pid", "flc"]                             # default: every declared variant
    base = true                                           # also the scenario as declared

    [sweep.disturbance]
    probability = 1.0
    [sweep.disturbance.parameters]
    "dist.A_phi1" = { uniform = [1.5, 8.0] }
    "dist.w_phi1" = { log_uniform = [0.0628, 7.854] }
    "dist.misRise" = { choice = [0.1, 0.2] }

Sample ``i`` of seed ``s`` is drawn from its own generator, seeded with
``(s, i)``: it does not depend on how many samples there are or on the order in
which they run, so a campaign can be extended or resumed.  Every group and every
parameter consumes one uniform number whether or not it is used, and values are
computed from ``Generator.random()`` alone (whose stream NumPy keeps stable),
so adding a group at the end changes no earlier column.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from pyharness.errors import InputError

__all__ = ["DISTRIBUTIONS", "Distribution", "Group", "SweepSpec", "draw_samples", "parse_sweep"]

DISTRIBUTIONS = ("uniform", "log_uniform", "choice")
RESERVED = {"metrics", "variants", "base"}


@dataclass(frozen=True)
class Distribution:
    kind: str  # one of DISTRIBUTIONS
    values: tuple[float, ...]  # (low, high), or the choices

    def value(self, u: float) -> float:
        """The value at the uniform number ``u`` in [0, 1)."""
        if self.kind == "uniform":
            low, high = self.values
            return low + (high - low) * u
        if self.kind == "log_uniform":
            low, high = self.values
            return math.exp(math.log(low) + (math.log(high) - math.log(low)) * u)
        return self.values[min(int(u * len(self.values)), len(self.values) - 1)]


@dataclass(frozen=True)
class Group:
    name: str
    probability: float
    parameters: dict[str, Distribution]  # component.variable -> distribution, in declared order


@dataclass(frozen=True)
class SweepSpec:
    groups: tuple[Group, ...]
    variants: tuple[str, ...] | None = None  # None: every variant the scenario declares
    base: bool = True
    metrics: str | None = None  # "module:function", called on each finished run

    @property
    def parameters(self) -> list[str]:
        return [p for g in self.groups for p in g.parameters]


def _keys(data: dict, allowed: set[str], where: str) -> None:
    unknown = set(data) - allowed
    if unknown:
        raise InputError(f"{where}: unknown key {sorted(unknown)[0]!r} (allowed: {', '.join(sorted(allowed))})")


def _finite(value: object, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InputError(f"{where}: expected a finite number, got {value!r}")
    return float(value)


def _distribution(spec: object, where: str) -> Distribution:
    if not isinstance(spec, dict) or len(spec) != 1:
        raise InputError(f"{where}: expected one of {{ uniform = [low, high] }}, "
                         "{ log_uniform = [low, high] }, { choice = [a, b, ...] }")
    (kind, values), = spec.items()
    _keys(spec, set(DISTRIBUTIONS), where)
    if not isinstance(values, list) or not values:
        raise InputError(f"{where}.{kind}: expected a list of numbers")
    numbers = tuple(_finite(v, f"{where}.{kind}") for v in values)
    if kind in ("uniform", "log_uniform"):
        if len(numbers) != 2 or not numbers[0] < numbers[1]:
            raise InputError(f"{where}.{kind}: expected [low, high] with low < high, got {values!r}")
        if kind == "log_uniform" and numbers[0] <= 0:
            raise InputError(f"{where}.log_uniform: low must be > 0, got {values[0]!r}")
    return Distribution(kind, numbers)


def parse_sweep(data: object, where: str, variants: list[str]) -> SweepSpec:
    """The ``[sweep]`` table of a scenario with ``variants``; ``where`` names the file."""
    where = f"{where}: [sweep]"
    if not isinstance(data, dict):
        raise InputError(f"{where}: expected a table")
    groups = []
    seen: dict[str, str] = {}
    for name, table in data.items():
        if name in RESERVED:
            continue
        at = f"{where}.{name}"
        if not isinstance(table, dict):
            raise InputError(f"{at}: expected a group table with 'parameters' (or one of "
                             f"{', '.join(sorted(RESERVED))})")
        _keys(table, {"probability", "parameters"}, at)
        probability = _finite(table.get("probability", 1.0), f"{at}.probability")
        if not 0.0 <= probability <= 1.0:
            raise InputError(f"{at}.probability: must be within [0, 1], got {probability!r}")
        parameters = table.get("parameters")
        if not isinstance(parameters, dict) or not parameters:
            raise InputError(f"{at}: missing table 'parameters' (component.variable = distribution)")
        drawn = {}
        for key, spec in parameters.items():
            if "." not in key:
                raise InputError(f"{at}.parameters: {key!r} must be written component.variable")
            if key in seen:
                raise InputError(f"{at}.parameters: {key!r} is already drawn in group {seen[key]!r}")
            seen[key] = name
            drawn[key] = _distribution(spec, f'{at}.parameters."{key}"')
        groups.append(Group(name, probability, drawn))
    if not groups:
        raise InputError(f"{where}: no group of parameters to draw")
    chosen = data.get("variants")
    if chosen is not None:
        if not isinstance(chosen, list) or not all(isinstance(v, str) for v in chosen):
            raise InputError(f"{where}.variants: expected a list of variant names")
        for v in chosen:
            if v not in variants:
                raise InputError(f"{where}.variants: no variant {v!r} (variants: {', '.join(variants) or 'none'})")
        chosen = tuple(chosen)
    base = data.get("base", True)
    if not isinstance(base, bool):
        raise InputError(f"{where}.base: expected true or false")
    metrics = data.get("metrics")
    if metrics is not None and (not isinstance(metrics, str) or metrics.count(":") != 1):
        raise InputError(f"{where}.metrics: expected 'module:function', got {metrics!r}")
    if not base and not (variants if chosen is None else chosen):
        raise InputError(f"{where}: base = false and no variants: nothing to run")
    return SweepSpec(tuple(groups), chosen, base, metrics)


def draw_sample(spec: SweepSpec, seed: int, index: int) -> dict[str, float | bool]:
    """Sample ``index``: a flag per group (drawn or not) and each parameter's value (NaN: not drawn)."""
    rng = np.random.default_rng([seed, index])
    row: dict[str, float | bool] = {}
    values: dict[str, float] = {}
    for group in spec.groups:
        included = bool(rng.random() < group.probability)
        row[group.name] = included
        for key, distribution in group.parameters.items():
            u = float(rng.random())
            values[key] = distribution.value(u) if included else math.nan
    return {**row, **values}


def draw_samples(spec: SweepSpec, seed: int, n: int) -> pd.DataFrame:
    """The sample table: column ``sample``, a flag per group, one column per parameter."""
    if not isinstance(seed, int) or seed < 0:
        raise InputError(f"--seed: expected a non-negative integer, got {seed!r}")
    if n < 1:
        raise InputError(f"--samples: expected at least 1, got {n!r}")
    rows = [{"sample": i, **draw_sample(spec, seed, i)} for i in range(n)]
    return pd.DataFrame(rows)
