"""Issue 15's one-knob check on held-out samples (reproduction.one_knob): run for every controller,
reported, not asserted: while the shipped gains are the hand-set ones, some one-knob change beats
them, and the test says which as a warning (the machinery itself is asserted)."""

from __future__ import annotations

import math
import warnings

import pytest

from pyharness.errors import InputError
from pyharness.scenario import load_scenario
from pyharness.tune import knobs
from reproduction.one_knob import FACTORS, TOLERANCE, one_knob_check

pytestmark = pytest.mark.slow


def test_one_knob_check_of_every_controller(hexlow_scenarios):
    scenario = load_scenario(hexlow_scenarios / "case2_landing.toml")
    lines = []
    result = one_knob_check(scenario, samples=1, log=lines.append)
    assert result["seed"] != scenario.tune["seed"]  # held out
    assert list(result["controllers"]) == list(scenario.controller.fmus) and len(lines) == len(scenario.controller.fmus)
    for controller, r in result["controllers"].items():
        expected = [(k.name, f) for k in knobs(scenario, controller) for f in FACTORS]
        assert [(c["knob"], c["factor"]) for c in r["changes"]] == expected
        assert all(math.isfinite(c["cost"]) and c["cost"] > 0 for c in r["changes"]) and r["shipped_cost"] > 0
        assert r["tuned"] == (r["best"]["gain"] <= TOLERANCE)
        if not r["tuned"]:
            warnings.warn(f"{controller}: gains not tuned yet: {r['best']['knob']} x{r['best']['factor']:g} lowers "
                          f"the cost by {100 * r['best']['gain']:.0f} % on held-out samples", stacklevel=1)


def test_the_check_refuses_the_tuning_samples(hexlow_scenarios):
    scenario = load_scenario(hexlow_scenarios / "case2_landing.toml")
    with pytest.raises(InputError, match="held-out"):
        one_knob_check(scenario, ["pid"], samples=1, seed=scenario.tune["seed"])
