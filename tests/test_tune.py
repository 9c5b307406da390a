"""pyharness tune: the [tune] table, the documented cost, a resumable search, --evaluate."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from pyharness.cli import main
from pyharness.errors import InputError
from pyharness.scenario import load_scenario
from pyharness.tune import CRASH, held_out_samples, knobs, run_cost, tune
from tests.conftest import ROOT

CASE2 = ROOT / "scenarios" / "case2_landing.toml"


def test_every_controller_has_a_tune_table_with_the_same_budget():
    s = load_scenario(CASE2)
    for controller in s.controller.fmus:
        assert knobs(s, controller), controller
    assert {"budget", "samples", "horizon"} <= set(s.tune)


def test_the_one_knob_checks_held_out_samples_come_from_the_scenario():
    s = load_scenario(CASE2)
    assert held_out_samples(s) == s.tune["held_out"] > s.tune["samples"]
    assert held_out_samples(replace(s, tune={})) == 12
    with pytest.raises(InputError, match=r"\[tune\].held_out: expected a positive number"):
        held_out_samples(replace(s, tune={"held_out": 0}))


@pytest.mark.parametrize("spec, message", [
    ({"ctrl.k": {"bounds": [2.0, 1.0]}}, "low < high"),
    ({"ctrl.k": {"bounds": [0.0, 1.0], "log": True}}, "log = true needs bounds above 0"),
    ({"k": {"bounds": [1.0, 2.0]}}, "component.variable"),
    ({"ctrl.k": {"bounds": [1.0, 2.0], "step": 1}}, "expected"),
])
def test_bad_tune_tables_name_the_field(spec, message):
    s = replace(load_scenario(CASE2), tune={"smc": spec})
    with pytest.raises(InputError, match=message) as error:
        knobs(s, "smc")
    assert "[tune.smc]" in str(error.value)


def _result(ok=True, overturned=0.0, rms=0.01):
    t = np.linspace(0.0, 1.0, 101)
    frame = pd.DataFrame({"time": t, "plant.overturned": overturned * np.ones(t.size),
                          "ctrl.U2": np.sin(2 * math.pi * t), "ctrl.U3": 0 * t, "ctrl.U4": 0 * t})
    errors = {a: {"rms": rms, "max_abs": rms} for a in ("z", "phi", "theta", "psi")}
    return SimpleNamespace(ok=ok, frame=frame, metrics={"errors": errors})


def test_cost_is_tracking_effort_and_crash():
    s = load_scenario(CASE2)
    c = run_cost(_result(), s)
    assert c["tracking"] == pytest.approx(0.01 / 0.1 + 3 * 0.01 / 0.02)
    # rms of d/dt sin(2 pi t) is 2 pi/sqrt(2) (the finite differences a little less)
    assert c["effort"] == pytest.approx(2 * math.pi / math.sqrt(2) / 100, rel=2e-3)
    assert c["cost"] == pytest.approx(c["tracking"] + 0.1 * c["effort"]) and not c["crashed"]
    assert run_cost(_result(overturned=1.0), s)["cost"] == pytest.approx(c["cost"] + CRASH)
    assert run_cost(_result(ok=False), s)["crashed"]
    assert run_cost(_result(rms=0.02), s)["cost"] > c["cost"]
    # a spinning yaw (rms 60 rad) is as bad as a crash, no worse; a crash on top of it costs 200
    assert run_cost(_result(rms=60.0), s)["cost"] == CRASH
    assert run_cost(_result(rms=60.0, overturned=1.0), s)["cost"] == 2 * CRASH


def test_tune_writes_tuned_json_and_resumes(hexlow_systems, tmp_path):
    s = load_scenario(CASE2)
    s = replace(s, tune={**s.tune, "horizon": 3.0})
    lines = []
    first = tune(s, "pid", samples=1, seed=0, budget=2, out=tmp_path, workers=0, log=lines.append)
    assert len(lines) == 2 and first["evaluations"] == 2
    held = json.loads((tmp_path / "tuned.json").read_text())
    for key in ("parameters", "cost", "budget", "seed", "samples", "wall_time_s"):
        assert key in held, key
    assert set(held["parameters"]) == {"ctrl.pAtt", "ctrl.pYaw", "ctrl.pz"}
    assert held["cost"] <= held["start_cost"]
    # the same command with a larger budget replays the two evaluations from the cache
    lines.clear()
    again = tune(s, "pid", samples=1, seed=0, budget=3, out=tmp_path, workers=0, log=lines.append)
    assert len(lines) == 1 and again["evaluations"] == 3
    assert len((tmp_path / "evaluations.jsonl").read_text().splitlines()) == 1 + 3
    with pytest.raises(InputError, match="another scenario, controller, seed"):
        tune(s, "pid", samples=1, seed=1, budget=3, out=tmp_path, workers=0, log=lines.append)


def test_evaluate_prints_the_cost_as_json_on_its_last_line(hexlow_systems, capsys):
    args = ["tune", str(CASE2), "--controller", "pid", "--evaluate", "--samples", "1", "--seed", "0",
            "--workers", "0", "--set", "run.stop_time=3.0"]
    assert main(args) == 0
    base = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert main([*args, "--set", "ctrl.pAtt=10"]) == 0
    weak = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert base["cost"] > 0 and weak["cost"] != base["cost"]
    assert main(["tune", str(CASE2), "--controller", "nope", "--evaluate", "--samples", "1"]) == 2


def _knob(name):
    from pyharness.tune import Knob

    return Knob(name, 0.1, 100.0, True)


def test_the_compass_ends_where_no_one_knob_change_of_x2_or_x0_5_helps():
    from pyharness.tune import _compass

    space = [_knob("ctrl.a"), _knob("ctrl.b")]
    optimum = (7.0, 0.3)  # a bowl in log space, away from both bounds

    def bowl(values):
        return sum(math.log(v / o) ** 2 for v, o in zip(values, optimum))

    calls = []

    def cost(u):
        values = [k.from_unit(x) for k, x in zip(space, u)]
        calls.append(values)
        return bowl(values)

    assert _compass(cost, space, [space[0].to_unit(1.0), space[1].to_unit(1.0)])
    best = min(calls, key=bowl)
    for i in range(len(space)):
        for factor in (0.5, 2.0):
            moved = list(best)
            moved[i] = best[i] * factor
            assert bowl(moved) >= bowl(best)


def test_the_compass_stops_when_the_budget_is_spent():
    from pyharness.tune import _compass

    space = [_knob("ctrl.a")]
    left = {"n": 3}

    def cost(u):
        left["n"] -= 1
        return math.inf if left["n"] < 0 else -space[0].from_unit(u[0])  # better and better upward

    assert not _compass(cost, space, [space[0].to_unit(1.0)])


def test_nelder_mead_takes_half_the_budget_and_at_least_a_simplex():
    from pyharness.tune import nelder_mead_share

    assert nelder_mead_share(80, 4) == 40
    assert nelder_mead_share(6, 4) == 5


def test_the_one_knob_checks_paired_interval_holds_the_gain():
    from reproduction.one_knob import paired_gain_interval

    shipped, changed = [10.0, 12.0, 9.0, 30.0], [9.0, 11.5, 9.5, 20.0]
    low, high = paired_gain_interval(shipped, changed)
    gain = 1 - sum(changed) / sum(shipped)
    assert low < gain < high
    assert paired_gain_interval(shipped, shipped) == (0.0, 0.0)


def test_the_search_starts_where_tune_start_says_and_it_is_checked():
    from pyharness.tune import start_value

    s = load_scenario(CASE2)
    pid = {k.name: k for k in knobs(s, "pid")}
    assert start_value(s, "pid", pid["ctrl.pAtt"]) == s.tune["start"]["pid"]["ctrl.pAtt"]
    bad = replace(s, tune={**s.tune, "start": {"pid": {"ctrl.pAt": 30.0}}})
    with pytest.raises(InputError, match=r"\[tune.start\].pid: no knob ctrl.pAt"):
        start_value(bad, "pid", pid["ctrl.pAtt"])
    bad = replace(s, tune={**s.tune, "start": {"pid": {"ctrl.pAtt": 1e4}}})
    with pytest.raises(InputError, match=r"ctrl.pAtt: expected a number in \[2, 200\]"):
        start_value(bad, "pid", pid["ctrl.pAtt"])
