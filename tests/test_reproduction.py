"""The reproduction's claims are computed from runs made in the same invocation.

A claim's measured value must follow the simulation: changing a scenario parameter
(the altitude of the reference's second waypoint, reached in the same 3.4 s) moves the
measured time of the 2 m crossing of Case 1 (claim C2), and the ATCGP check (C1) holds
on the fresh run.
"""

from __future__ import annotations

import pytest

from pyharness.runner import run_scenario
from pyharness.scenario import load_scenario
from reproduction.claims import c1, c2
from reproduction.runs import Run


def _case1(scenarios, overrides):
    scenario = load_scenario(scenarios / "case1_takeoff.toml").with_overrides(
        ["run.stop_time=3.0", *overrides])
    result = run_scenario(scenario)
    assert result.ok, result.error
    return {"case1_takeoff": Run("case1_takeoff", scenario, result.frame, result.metrics, True, None)}


def test_claims_follow_a_changed_scenario(hexlow_scenarios):
    base = _case1(hexlow_scenarios, [])
    slower = _case1(hexlow_scenarios, ["ref.z[2]=3.0"])  # climbing to 3 m, 2 m is two thirds of the way
    assert c1(base).passed and c1(slower).passed
    t_base, t_slow = c2(base).value, c2(slower).value
    assert t_base == pytest.approx(1.5, abs=0.3)
    assert t_slow > t_base + 0.2
