"""The controller registry (controllers.toml, pyharness.registry): what the scenarios, the tuner and
the reproduction derive from it, and bad input named by file and field."""

from __future__ import annotations

import pytest

from pyharness.errors import InputError
from pyharness.registry import load_registry
from pyharness.scenario import load_scenario
from pyharness.tune import knobs
from tests.conftest import ROOT

REGISTRY = ROOT / "controllers.toml"


def test_every_scenario_takes_its_controllers_from_the_registry():
    registry = load_registry(REGISTRY)
    assert list(registry) == ["smc", "pid", "flc"]
    assert [c.name for c in registry.values()] == ["SMC", "PID", "FLC"]
    for toml in sorted((ROOT / "scenarios").glob("*.toml")):
        scenario = load_scenario(toml)
        assert scenario.controller.registry == REGISTRY, toml
        assert scenario.controller.fmus == {k: c.fmu for k, c in registry.items()}, toml
        assert "fmus = {" not in toml.read_text(), f"{toml} lists controllers itself"
    case2 = load_scenario(ROOT / "scenarios" / "case2_landing.toml")
    assert [v for v in case2.variants] == ["pid", "flc"]  # variants = "all": every other controller
    assert all(case2.variants[v].controller == v for v in case2.variants)
    assert list(load_scenario(ROOT / "scenarios" / "flight60.toml").variants) == ["flc"]


def test_the_tuning_bounds_come_from_the_registry_with_the_slot_prefixed():
    scenario = load_scenario(ROOT / "scenarios" / "case2_landing.toml")
    pid = knobs(scenario, "pid")
    assert [k.name for k in pid] == ["ctrl.pAtt", "ctrl.pYaw", "ctrl.pz"]
    k1 = knobs(scenario, "smc")[0]
    assert k1.name == "k1" and k1.targets == ("ctrl.k1[1]", "ctrl.k1[2]", "ctrl.k1[3]")
    assert {"horizon", "samples", "budget", "seed"} <= set(scenario.tune)


def _scenario(tmp_path, controller: str, registry: str | None = None, extra: str = "") -> object:
    (tmp_path / "controllers.toml").write_text(registry if registry is not None else
                                               '[controllers.a]\nclass = "Lib.A"\n[controllers.b]\nclass = "Lib.B"\n')
    path = tmp_path / "s.toml"
    path.write_text(f'system = "x.ssd"\n[controller]\n{controller}\n{extra}')
    return load_scenario(path)


def test_a_scenario_with_the_registry(tmp_path):
    s = _scenario(tmp_path, 'registry = "controllers.toml"\nchoice = "a"\nvariants = "all"')
    assert s.controller.fmus == {"a": tmp_path / "fmus" / "A.fmu", "b": tmp_path / "fmus" / "B.fmu"}
    assert list(s.variants) == ["b"] and s.variant("b").controller.choice == "b"


@pytest.mark.parametrize("controller, registry, extra, message", [
    ('registry = "controllers.toml"\nfmus = { a = "a.fmu" }', None, "", "registry or fmus, not both"),
    ('registry = "nope.toml"', None, "", "nope.toml: No such file"),
    ('registry = "controllers.toml"\nvariants = ["c"]', None, "", "controller.variants: 'c' is not one of a, b"),
    ('registry = "controllers.toml"\nchoice = "a"\nvariants = ["a"]', None, "", "the scenario's own choice"),
    ('registry = "controllers.toml"\nvariants = 3', None, "", "expected \"all\" or a list"),
    ('registry = "controllers.toml"\nchoice = "a"\nvariants = "all"', None, "[variants.b]\n", "rename it"),
    ('registry = "controllers.toml"', "[controllers.a]\nklass = 'Lib.A'\n", "", "unknown key 'klass'"),
    ('registry = "controllers.toml"', "[controllers.a]\nclass = 'A'\n", "", r"\[controllers.a\].class"),
    ('registry = "controllers.toml"', "[controller.a]\nclass = 'Lib.A'\n", "", "unknown key 'controller'"),
    ('registry = "controllers.toml"', "", "", "no \\[controllers.<label>\\] entry"),
    ('registry = "controllers.toml"', "[controllers.a]\nclass = 'Lib.A'\n[controllers.a.tune]\n"
     "'ctrl.k' = { bounds = [1.0, 2.0] }\n", "", "name the FMU's own variables"),
    ('registry = "controllers.toml"', "[controllers.start]\nclass = 'Lib.A'\n", "",
     r"\[controllers.start\]: the label 'start' is a setting of a scenario's \[tune\] table"),
])
def test_bad_registries_and_slots_name_the_file_and_field(tmp_path, controller, registry, extra, message):
    with pytest.raises(InputError, match=message):
        _scenario(tmp_path, controller, registry, extra)
