"""``extends``: a scenario that is another one with changes (pyharness/scenario.py).

Tables are merged key by key with the child's values winning, relative paths are resolved from
the file that wrote them, ``name``, ``description`` and ``[checks]`` stay the file's own, a bad
parent is reported under its own name, and a cycle is refused.  And the consistent vehicle's
Case 2 is Case 2 (its campaign and its tuning) but for the keys it gives.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from pyharness.errors import InputError
from pyharness.sampling import draw_samples
from pyharness.scenario import load_scenario
from pyharness.sweep import manifest
from tests.conftest import ROOT

PARENT = """name = "parent"
description = "the parent"
system = "systems/a.ssd"

[run]
stop_time = 4.0
step = 1e-3
algorithm = "jacobi"

[controller]
component = "ctrl"
choice = "a"
fmus = { a = "fmus/A.fmu", b = "fmus/B.fmu" }
variants = "all"

[controller.parameters.a]
k = 1.0
d = 2.0

[parameters]
"plant.m" = 5.0
"plant.g" = 9.81

[record]
signals = ["plant.*"]
interval = 2e-3

[metrics.errors]
z = { desired = "planner.z_d", actual = "plant.z" }

[sweep.disturbance.parameters]
"dist.A" = { uniform = [1.0, 2.0] }

[tune]
samples = 3
budget = 24
seed = 4

[checks.no_overturn]
signal = "plant.overturned"
never = true
"""


def _write(path: Path, text: str) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(text)
    return path


@pytest.fixture
def parent(tmp_path) -> Path:
    return _write(tmp_path / "base" / "parent.toml", PARENT)


def test_the_child_inherits_every_table_and_its_own_keys_win(tmp_path, parent):
    child = _write(tmp_path / "child.toml", """extends = "base/parent.toml"
[run]
step = 2e-3
[controller.parameters.a]
k = 3.0
[parameters]
"plant.m" = 6.0
[record]
signals = ["plant.z"]
[tune]
seed = 7
""")
    s = load_scenario(child)
    assert s.run.stop_time == 4.0 and s.run.step == 2e-3 and s.run.algorithm == "jacobi"
    assert s.controller.choice == "a" and list(s.variants) == ["b"]  # controller.variants = "all"
    assert s.controller.parameters == {"a": {"k": 3.0, "d": 2.0}}  # a table is merged key by key
    assert s.parameters == {"plant.m": 6.0, "plant.g": 9.81}
    assert s.record.signals == ("plant.z",) and s.record.interval == 2e-3  # a list is replaced
    assert list(s.errors) == ["z"] and list(s.sweep.parameters) == ["dist.A"]
    assert (s.tune["samples"], s.tune["budget"], s.tune["seed"]) == (3, 24, 7)
    assert s.sources == (child, parent.resolve())


def test_relative_paths_are_resolved_from_the_file_that_wrote_them(tmp_path, parent):
    s = load_scenario(_write(tmp_path / "elsewhere" / "child.toml", 'extends = "../base/parent.toml"\n'))
    assert s.system == (tmp_path / "base" / "systems" / "a.ssd").resolve()
    assert s.controller.fmus["b"] == (tmp_path / "base" / "fmus" / "B.fmu").resolve()
    own = load_scenario(_write(tmp_path / "elsewhere" / "own.toml",
                               'extends = "../base/parent.toml"\nsystem = "mine.ssd"\n'))
    assert own.system == (tmp_path / "elsewhere" / "mine.ssd").resolve()


def test_name_description_and_checks_are_the_files_own(tmp_path, parent):
    s = load_scenario(_write(tmp_path / "child.toml", 'extends = "base/parent.toml"\n'))
    assert (s.name, s.description, s.checks) == ("child", "", {})
    assert list(load_scenario(parent).checks) == ["no_overturn"]


def test_a_chain_of_three(tmp_path, parent):
    _write(tmp_path / "middle.toml", 'extends = "base/parent.toml"\n[parameters]\n"plant.g" = 1.0\n')
    s = load_scenario(_write(tmp_path / "last.toml", 'extends = "middle.toml"\n[parameters]\n"plant.m" = 2.0\n'))
    assert s.parameters == {"plant.m": 2.0, "plant.g": 1.0}
    assert [p.name for p in s.sources] == ["last.toml", "middle.toml", "parent.toml"]


@pytest.mark.parametrize("text, message", [
    ('extends = 3\n', r"child\.toml: extends: expected a string"),
    ('extends = "missing.toml"\n', r"child\.toml: extends: 'missing\.toml': no such file"),
    ('extends = "base/a.ssd"\n', r"child\.toml: extends: 'base/a\.ssd' is not a scenario"),
    ('extends = "child.toml"\n', r"child\.toml: extends: 'child\.toml' extends this file again \(a cycle"),
    ('extends = "base/parent.toml"\n[run]\nstep = 4e-3\n',
     r"child\.toml: record\.interval 0\.002 is not a whole multiple of run\.step 0\.004"),  # the merged scenario's
    ('extends = "base/parent.toml"\nunknown = 1\n', r"child\.toml: unknown key 'unknown'"),
])
def test_bad_input_names_the_file_and_the_field(tmp_path, parent, text, message):
    with pytest.raises(InputError, match=message):
        load_scenario(_write(tmp_path / "child.toml", text))


def test_a_cycle_through_another_file_is_refused(tmp_path):
    _write(tmp_path / "a.toml", 'extends = "b.toml"\nsystem = "s.ssd"\n')
    _write(tmp_path / "b.toml", 'extends = "a.toml"\nsystem = "s.ssd"\n')
    with pytest.raises(InputError, match=r"b\.toml: extends: 'a\.toml' extends this file again \(a cycle: "
                                         r".*a\.toml -> .*b\.toml -> .*a\.toml\)"):
        load_scenario(tmp_path / "a.toml")


def test_an_error_of_the_parent_names_the_parent(tmp_path, parent):
    parent.write_text(PARENT.replace("step = 1e-3", 'step = "fast"'))
    with pytest.raises(InputError, match=r"parent\.toml: \[run\]\.step: expected a number"):
        load_scenario(_write(tmp_path / "child.toml", 'extends = "base/parent.toml"\n'))


def test_the_consistent_vehicle_flies_case2s_campaign():
    """Case 2 on the consistent vehicle: Case 2's sweep (the same draws, the yaw disturbance's
    amplitudes halved), tuning, errors and span, every registered controller (and its own noise
    variant), its own step, gains and checks."""
    case2 = load_scenario(ROOT / "scenarios" / "case2_landing.toml")
    consistent = load_scenario(ROOT / "scenarios" / "case2_landing_consistent.toml")
    assert consistent.errors == case2.errors and consistent.sweep.parameters == case2.sweep.parameters
    ours, theirs = draw_samples(consistent.sweep, 1, 20), draw_samples(case2.sweep, 1, 20)
    yaw = ["dist.A_psi1", "dist.A_psi2"]
    assert np.allclose(ours[yaw], theirs[yaw] / 2)
    others = [c for c in theirs.columns if c not in yaw]
    pd.testing.assert_frame_equal(ours[others], theirs[others])
    assert {k: consistent.tune[k] for k in ("budget", "seed", "horizon")} == \
        {k: case2.tune[k] for k in ("budget", "seed", "horizon")}
    assert consistent.tune["samples"] == 100  # its own: a run here costs a fifth of a Table 1 run
    assert consistent.system == case2.system and consistent.run.stop_time == case2.run.stop_time
    assert consistent.controller.fmus == case2.controller.fmus
    registered = [c for c in case2.controller.fmus if c != case2.controller.choice]
    assert list(consistent.variants) == [*registered, "noise"]
    assert consistent.run.step == 2e-3 and consistent.parameters["plant.par.consistent"] is True
    assert set(consistent.checks).isdisjoint({"touchdown_near_target", "landed"})  # Case 2's own stay there


def test_a_campaign_of_the_child_records_the_parents_hash():
    """Changing the inherited [sweep] makes another campaign (the directory is refused)."""
    files = manifest(load_scenario(ROOT / "scenarios" / "case2_landing_consistent.toml"), 1, [])["files_sha256"]
    assert {"case2_landing.toml", "case2_landing_consistent.toml"} <= set(files)
