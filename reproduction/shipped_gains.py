"""The shipped gains are the tuner's output: compare them with what ``pyharness tune`` wrote.

    python -m reproduction.shipped_gains [--tuned DIR] [--scenarios scenarios] [--keep FILE...]

For every scenario that sets up a tuning (``[tune]`` samples or budget, its own or inherited; one per
vehicle: ``case2_landing``, Table 1 as printed; ``case2_landing_consistent``) and every controller of
its registry, the value each tuned knob runs
with (the scenario's, else the system's, else the FMU's default: :func:`pyharness.tune.current_value`)
against the ``knob_values`` of ``DIR/<scenario>/<controller>/tuned.json``.  ``DIR`` is ``tuned/``
(the record of the tuning the shipped gains came from, committed) or ``results/tune`` (what
``make tune`` just computed).  Shipped values are the tuner's rounded to :data:`DIGITS` significant
digits, so they agree within :data:`RTOL`.  Exit 0 when every knob agrees, 1 when one differs (one
line per knob), 2 on bad input.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from pyharness.errors import BAD_INPUT, InputError
from pyharness.scenario import Scenario, load_scenario
from pyharness.tune import RESULT, current_value, for_controller, knobs, read_result

__all__ = ["DIGITS", "RTOL", "compare", "rounded", "tuned_scenarios"]

DIGITS = 4
RTOL = 0.5 * 10.0 ** (1 - DIGITS)  # half a unit of the last digit kept


def rounded(value: float) -> float:
    """``value`` to :data:`DIGITS` significant digits: how a tuned value is written into the library."""
    return float(f"{value:.{DIGITS}g}")


def tuned_scenarios(directory: Path) -> list[Scenario]:
    """The scenarios of ``directory`` that set up a tuning (``[tune]`` samples or budget of their own or
    inherited, not only the registry's bounds every scenario with a controller slot has)."""
    out = [load_scenario(p) for p in sorted(Path(directory).glob("*.toml"))]
    return [s for s in out if {"samples", "budget"} & set(s.tune)]


def compare(scenario: Scenario, tuned: Path) -> list[dict]:
    """One row per controller and knob: the shipped value, the tuned one and whether they agree."""
    rows = []
    for controller in scenario.controller.fmus:
        directory = Path(tuned) / scenario.name / controller
        path = directory / RESULT
        held = read_result(directory, "knob_values")["knob_values"]
        chosen = for_controller(scenario, controller)
        for knob in knobs(scenario, controller):
            if knob.name not in held:
                raise InputError(f"{path}: no value for the knob {knob.name!r} (tuned with other knobs?)")
            shipped, value = current_value(chosen, knob), float(held[knob.name])
            rows.append({"scenario": scenario.name, "controller": controller, "knob": knob.name,
                         "shipped": shipped, "tuned": value,
                         "agree": math.isclose(shipped, value, rel_tol=RTOL)})
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m reproduction.shipped_gains", description=__doc__.splitlines()[0])
    parser.add_argument("--tuned", type=Path, default=Path("tuned"), help="tune --out directories (default tuned/)")
    parser.add_argument("--scenarios", type=Path, default=Path("scenarios"))
    args = parser.parse_args(argv)
    try:
        rows = [r for s in tuned_scenarios(args.scenarios) for r in compare(s, args.tuned)]
    except BAD_INPUT as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    for r in rows:
        mark = "ok" if r["agree"] else f"DIFFERS: ship {rounded(r['tuned']):g}"
        print(f"{r['scenario']} {r['controller']} {r['knob']}: shipped {r['shipped']:g}, tuned {r['tuned']:.6g}  {mark}")
    return 0 if all(r["agree"] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
