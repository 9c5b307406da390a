"""The one-knob check of issue 15: does halving or doubling one main gain beat the shipped gains?

    python -m reproduction.one_knob [--scenario scenarios/case2_landing.toml] [--samples N] [--seed S]
                                    [--controllers smc pid ...] [--tuned DIR] [--jobs K] [--out FILE]
                                    [--require]

For every controller of the registry and every knob of its tuning bounds (``controllers.toml``),
the cost of :mod:`pyharness.tune` (what ``tune --evaluate`` prints) is measured on held-out samples
(``--seed``, default the tuning's seed + 1; never the tuning's; ``--samples``, default the
scenario's ``[tune] held_out``) at the shipped values and with that
knob alone x0.5 and x2.  Gains count as tuned when no such one-knob change lowers the cost by more
than :data:`TOLERANCE` (5 %).  Each change's gain also gets a 95 % interval from the paired
per-sample differences (the same held-out samples at both values; Student's t on their mean): a gain whose whole interval is above 5 % is ``significant``, and ``tuned_within_noise`` says
that no change's is.  The cost is heavy-tailed (a spin or a crash costs 100 to 200 against about
10), so one sample can move a 20-sample mean by a third: the literal criterion (``tuned``) and the
sampling error are reported side by side.  ``--tuned DIR`` checks the parameters of ``DIR/<controller>/tuned.json``
(what ``pyharness tune --out DIR/<controller>`` wrote) instead of the shipped ones: a tuning is checked
on held-out samples before its values are shipped.  A change that leaves a knob's bounds is measured
and flagged (``beyond_bounds``): it counts like any other.  This module reports, it does not judge the project: it prints one
line per controller and writes the table as JSON; exit 0 either way (2 on bad input), unless
``--require``: then exit 1 when a controller is not tuned by the 5 % criterion, the refusal to ship
its gains that ``make tune`` applies to a tuning before it is shipped.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

import numpy as np

from pyharness.errors import BAD_INPUT
from pyharness.scenario import Scenario, load_scenario
from pyharness.tune import current_value, evaluate, for_controller, held_out_samples, knobs, read_result
from reproduction.campaign import held_out_seed

__all__ = ["FACTORS", "TOLERANCE", "one_knob_check", "paired_gain_interval"]

FACTORS = (0.5, 2.0)
TOLERANCE = 0.05  # a one-knob change that lowers the cost by more than this: the gains are not tuned


def tuned_values(directory: Path, controller: str) -> dict[str, float]:
    """The parameters ``pyharness tune`` wrote to ``directory/<controller>/tuned.json``."""
    held = read_result(Path(directory) / controller, "parameters")
    return {str(k): float(v) for k, v in held["parameters"].items()}


def paired_gain_interval(shipped: list[float], changed: list[float]) -> tuple[float, float]:
    """95 % interval of a change's gain, 1 - mean(changed)/mean(shipped), from the paired differences
    (Student's t with n - 1 degrees of freedom: at 3 samples its quantile is 4.3, not 1.96)."""
    from scipy.stats import t

    d = np.asarray(shipped, dtype=float) - np.asarray(changed, dtype=float)
    base = float(np.mean(shipped))
    half = float(t.ppf(0.975, d.size - 1)) * float(np.std(d, ddof=1)) / math.sqrt(d.size) if d.size > 1 else math.inf
    return (float(np.mean(d)) - half) / base, (float(np.mean(d)) + half) / base


def one_knob_check(scenario: Scenario, controllers: list[str] | None = None, samples: int | None = None,
                   seed: int | None = None, scheduler: str | None = None, tuned: Path | None = None,
                   log=print) -> dict:
    """Per controller: the shipped (or ``tuned``) cost, each knob's cost at x0.5 and x2, the best
    change and whether the gains are tuned by the issue's criterion."""
    seed = held_out_seed(scenario, seed)
    samples = held_out_samples(scenario) if samples is None else samples
    out = {"scenario": str(scenario.path), "samples": samples, "seed": seed, "tolerance": TOLERANCE,
           "tuned": None if tuned is None else str(tuned), "controllers": {}}
    for controller in controllers or list(scenario.controller.fmus):
        base = [] if tuned is None else [f"{p}={v!r}" for p, v in tuned_values(tuned, controller).items()]
        chosen = for_controller(scenario, controller).with_overrides(base)
        at_shipped = evaluate(scenario, controller, samples, seed, base, scheduler=scheduler)
        shipped = at_shipped["cost"]
        changes = []
        for knob in knobs(scenario, controller):
            value = current_value(chosen, knob)
            for factor in FACTORS:
                sets = base + [f"{p}={value * factor!r}" for p in knob.parameters]
                changed = evaluate(scenario, controller, samples, seed, sets, scheduler=scheduler)
                cost = changed["cost"]
                low, high = paired_gain_interval(at_shipped["per_sample"], changed["per_sample"])
                changes.append({"knob": knob.name, "shipped": value, "factor": factor, "cost": cost,
                                "per_sample": changed["per_sample"],
                                "gain": 1 - cost / shipped, "gain_95": [low, high], "significant": low > TOLERANCE,
                                "beyond_bounds": not knob.low <= value * factor <= knob.high})
        best = max(changes, key=lambda c: c["gain"])
        ok = best["gain"] <= TOLERANCE
        within_noise = not any(c["significant"] for c in changes)
        out["controllers"][controller] = {"shipped_cost": shipped, "per_sample": at_shipped["per_sample"],
                                          "changes": changes, "best": best, "tuned": ok,
                                          "tuned_within_noise": within_noise}
        log(f"{controller}: {'tuned' if tuned else 'shipped'} cost {shipped:.4g}; best one-knob change "
            f"{best['knob']} x{best['factor']:g}{' (beyond its bounds)' if best['beyond_bounds'] else ''} "
            f"cost {best['cost']:.4g} ({100 * best['gain']:+.1f} %, 95 % {100 * best['gain_95'][0]:+.0f} to "
            f"{100 * best['gain_95'][1]:+.0f} %): "
            + ("tuned (no change beats it by more than 5 %)" if ok else
               "not tuned by the 5 % criterion" + (", within the sampling error" if within_noise else "")))
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m reproduction.one_knob", description=__doc__.splitlines()[0])
    parser.add_argument("--scenario", type=Path, default=Path("scenarios/case2_landing.toml"))
    parser.add_argument("--samples", type=int, help="held-out samples (default: [tune] held_out)")
    parser.add_argument("--seed", type=int, help="held-out samples (default: [tune] seed + 1)")
    parser.add_argument("--controllers", nargs="+", help="default: every controller of the registry")
    parser.add_argument("--tuned", type=Path, help="check DIR/<controller>/tuned.json instead of the shipped values")
    parser.add_argument("--jobs", type=int, help="workers of the local dask cluster (default: one per core)")
    parser.add_argument("--scheduler", help="address of a running dask scheduler")
    parser.add_argument("--out", type=Path, help="write the table as JSON")
    parser.add_argument("--require", action="store_true",
                        help="exit 1 when a controller is not tuned by the 5 %% criterion (do not ship its gains)")
    args = parser.parse_args(argv)
    from pyharness.sweep import dask_client

    client = cluster = None
    try:
        scenario = load_scenario(args.scenario)
        scheduler = args.scheduler
        if scheduler is None:  # one local cluster for every evaluation
            client, cluster = dask_client(None, args.jobs)
            scheduler = cluster.scheduler_address
        result = one_knob_check(scenario, args.controllers, args.samples, args.seed, scheduler, args.tuned)
    except BAD_INPUT as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    if args.out:
        args.out.write_text(json.dumps(result, indent=2) + "\n")
    untuned = [c for c, r in result["controllers"].items() if not r["tuned"]]
    print(f"held-out check ({result['samples']} samples, seed {result['seed']}): "
          + (f"NOT TUNED: {', '.join(untuned)} (a one-knob change beats the gains by more than 5 %)" if untuned
             else "every controller tuned (no one-knob change beats its gains by more than 5 %)"))
    return 1 if untuned and args.require else 0


if __name__ == "__main__":
    sys.exit(main())
