"""Issue 15's one-knob check on held-out samples (reproduction.one_knob), for both vehicles.

On two held-out samples the machinery is asserted and a failing criterion is only a warning (one
spin or crash there moves the mean by a third). On the scenarios' [tune] held_out samples (100 on
the consistent vehicle, 12 on Table 1's; docs/campaigns.md) the criterion itself is asserted: no
x0.5 or x2 of one knob lowers the shipped gains' cost by more than 5 %."""

from __future__ import annotations

import math
import warnings

import pytest

from pyharness.errors import InputError
from pyharness.scenario import load_scenario
from pyharness.tune import knobs
from reproduction.one_knob import FACTORS, TOLERANCE, one_knob_check

pytestmark = pytest.mark.slow


@pytest.mark.parametrize("vehicle", ["case2_landing", "case2_landing_consistent"])
def test_one_knob_check_of_every_controller(hexlow_scenarios, vehicle):
    scenario = load_scenario(hexlow_scenarios / f"{vehicle}.toml")
    lines = []
    result = one_knob_check(scenario, samples=2, log=lines.append)
    assert result["seed"] != scenario.tune["seed"]  # held out
    assert list(result["controllers"]) == list(scenario.controller.fmus) and len(lines) == len(scenario.controller.fmus)
    for controller, r in result["controllers"].items():
        expected = [(k.name, f) for k in knobs(scenario, controller) for f in FACTORS]
        assert [(c["knob"], c["factor"]) for c in r["changes"]] == expected
        assert all(math.isfinite(c["cost"]) and c["cost"] > 0 for c in r["changes"]) and r["shipped_cost"] > 0
        assert r["tuned"] == (r["best"]["gain"] <= TOLERANCE)
        if not r["tuned"]:
            warnings.warn(f"{vehicle} {controller}: {r['best']['knob']} x{r['best']['factor']:g} lowers the cost by "
                          f"{100 * r['best']['gain']:.0f} % on 2 held-out samples", stacklevel=1)


@pytest.mark.parametrize("vehicle", ["case2_landing", "case2_landing_consistent"])
def test_the_shipped_gains_meet_the_criterion_on_the_held_out_samples(hexlow_scenarios, vehicle):
    scenario = load_scenario(hexlow_scenarios / f"{vehicle}.toml")
    lines = []
    result = one_knob_check(scenario, log=lines.append)
    assert result["samples"] == scenario.tune["held_out"]
    beaten = [line for line, r in zip(lines, result["controllers"].values()) if not r["tuned"]]
    assert not beaten, "\n".join(beaten)


def test_the_check_refuses_the_tuning_samples(hexlow_scenarios):
    scenario = load_scenario(hexlow_scenarios / "case2_landing.toml")
    with pytest.raises(InputError, match="held-out"):
        one_knob_check(scenario, ["pid"], samples=1, seed=scenario.tune["seed"])


