"""The reproduction's runs in worker processes are the runs made one after the other: the same
frames and metrics, in the plan's order, every run handed to ``on_run`` once."""

from __future__ import annotations

import numpy as np

from reproduction.runs import MACRO_STEPS, plan_runs, run_all
from tests.conftest import ROOT, absolute_paths


def _short_scenarios(tmp_path, fmus):
    """hover_disturbed (two variants' worth of runs and the macro-step study), 0.2 s long, with
    the paths to the session's FMUs made absolute so that it runs from tmp_path."""
    text = (ROOT / "scenarios" / "hover_disturbed.toml").read_text()
    text = absolute_paths(text, fmus).replace("stop_time = 12.0", "stop_time = 0.2")
    directory = tmp_path / "scenarios"
    directory.mkdir()
    (directory / "hover_disturbed.toml").write_text(text)
    return directory


def test_parallel_runs_are_the_sequential_runs(hexlow_dir, tmp_path):
    scenarios = _short_scenarios(tmp_path, hexlow_dir)
    keys = [key for key, _ in plan_runs(scenarios)]
    assert len(keys) == 2 + len(MACRO_STEPS)
    ended = []
    one = run_all(scenarios, tmp_path / "one", log=lambda _: None, jobs=1)
    two = run_all(scenarios, tmp_path / "two", log=lambda _: None, jobs=2, on_run=lambda r: ended.append(r.key))
    assert list(one) == list(two) == keys
    assert sorted(ended) == sorted(keys)
    for key in keys:
        assert one[key].ok and two[key].ok, (one[key].error, two[key].error)
        assert list(one[key].frame.columns) == list(two[key].frame.columns)
        assert np.array_equal(one[key].frame.to_numpy(), two[key].frame.to_numpy())
        assert one[key].metrics["errors"] == two[key].metrics["errors"]
        assert (tmp_path / "one" / key / "results.csv").read_bytes() == \
            (tmp_path / "two" / key / "results.csv").read_bytes()
