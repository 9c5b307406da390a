"""docs/adding-a-controller.md, followed in a temporary copy of the tree: a copy of the PID added in
four files, built, flown in Case 2, in a two-sample campaign and through ``tune --evaluate``."""

from __future__ import annotations

import hashlib
import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from fmuexport.build import build_all
from pyharness.checks import evaluate_checks
from pyharness.runner import run_scenario
from pyharness.scenario import load_scenario
from pyharness.tune import evaluate, knobs
from reproduction.__main__ import controller_names
from reproduction.campaign import run_campaign
from reproduction.run_metrics import case2_landing
from tests.conftest import ROOT

NAME, LABEL = "PIDCopy", "pidcopy"
#: what the walkthrough may touch, at most (issue 17)
MOST_FILES = 4


def _digests(tree: Path) -> dict[str, str]:
    """Every source file of ``tree`` (not the build's output in fmus/) and its SHA-256."""
    return {p.relative_to(tree).as_posix(): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in tree.rglob("*") if p.is_file() and p.relative_to(tree).parts[0] != "fmus"}


def add_controller(tree: Path) -> None:
    """The four steps of docs/adding-a-controller.md, for a copy of the PID."""
    controllers = tree / "modelica" / "HexLow" / "Controllers"
    # 1. the block
    source = (controllers / "PID.mo").read_text()
    assert source.count("block PID ") == 1 and source.count("end PID;") == 1
    (controllers / f"{NAME}.mo").write_text(source.replace("block PID ", f"block {NAME} ")
                                            .replace("end PID;", f"end {NAME};"))
    # 2. its line in the package, before Internal
    order = (controllers / "package.order").read_text().splitlines()
    order.insert(order.index("Internal"), NAME)
    (controllers / "package.order").write_text("\n".join(order) + "\n")
    # 3. its FMU
    with open(tree / "exports.toml", "a") as f:
        f.write(f'\n[[fmu]]\nclass = "HexLow.Controllers.{NAME}"\n')
    # 4. its registry entry and tuning bounds
    with open(tree / "controllers.toml", "a") as f:
        f.write(f'\n[controllers.{LABEL}]\nclass = "HexLow.Controllers.{NAME}"\n'
                'description = "a copy of the PID (tests/test_adding_a_controller.py)"\n'
                f'[controllers.{LABEL}.tune]\n'
                'pAtt = { bounds = [5.0, 200.0], log = true }\n'
                'pz = { bounds = [1.0, 20.0], log = true }\n')


@pytest.fixture(scope="module")
def tree(hexlow_dir, tmp_path_factory) -> Path:
    """A copy of the tree with the controller added and built (the session's FMUs seed the build)."""
    tree = tmp_path_factory.mktemp("added")
    for name in ("modelica", "scenarios"):
        shutil.copytree(ROOT / name, tree / name)
    for name in ("exports.toml", "controllers.toml"):
        shutil.copy2(ROOT / name, tree / name)
    shutil.copytree(hexlow_dir, tree / "fmus")
    before = _digests(tree)
    add_controller(tree)
    after = _digests(tree)
    touched = sorted(k for k in before.keys() | after.keys() if before.get(k) != after.get(k))
    assert len(touched) <= MOST_FILES, touched
    results = build_all(tree / "exports.toml", tree / "fmus", only=[NAME], log=lambda _: None)
    assert [r.action for r in results] == ["built"], [(r.name, r.message) for r in results]
    return tree


def test_the_new_controller_flies_case2(tree, tmp_path):
    scenario = load_scenario(tree / "scenarios" / "case2_landing.toml")
    assert list(scenario.variants) == ["pid", "flc", LABEL]
    assert scenario.controller.fmus[LABEL] == tree / "fmus" / f"{NAME}.fmu"
    copy = run_scenario(scenario.variant(LABEL), tmp_path / LABEL)
    pid = run_scenario(scenario.variant("pid"), tmp_path / "pid")
    assert copy.ok and pid.ok, (copy.error, pid.error)
    # the same equations as the PID: the same flight
    for signal in ("plant.x", "plant.y", "plant.z", "plant.phi", "plant.theta", "plant.psi", "ctrl.U2"):
        np.testing.assert_allclose(copy.frame[signal], pid.frame[signal], rtol=0, atol=1e-12, err_msg=signal)
    row = case2_landing(copy, scenario.variant(LABEL))
    assert row["c8_miss_m"] < 0.75 and not row["c8_overturned"], row
    # the scenario's checks that name no variant apply to it, and pass
    variant = scenario.variant(LABEL)
    results = evaluate_checks(variant.checks, copy.frame, copy.metrics, variant.errors, LABEL)
    assert {r.name: r.status for r in results} == {"no_overturn": "pass", "landed": "pass"}, results


def test_the_new_controller_is_tuned_and_tabulated_like_the_others(tree):
    scenario = load_scenario(tree / "scenarios" / "case2_landing.toml")
    assert [k.name for k in knobs(scenario, LABEL)] == ["ctrl.pAtt", "ctrl.pz"]
    sets = ["run.stop_time=2.0"]
    costs = {c: evaluate(scenario, c, samples=1, seed=1, sets=sets, workers=0)["cost"] for c in ("pid", LABEL)}
    assert costs[LABEL] == pytest.approx(costs["pid"], rel=1e-12) and costs[LABEL] > 0
    assert NAME in controller_names(tree / "scenarios")  # the report's gains table


def test_the_new_controller_flies_in_the_campaign(tree, tmp_path):
    section, figures = run_campaign(tree / "scenarios", tmp_path / "results", tmp_path / "report", 2,
                                    log=lambda _: None, overrides=["run.stop_time=3.0"])
    table = pd.read_parquet(tmp_path / "results" / "campaign_case2_landing" / "results.parquet")
    assert list(dict.fromkeys(table["run"])) == ["smc", "pid", "flc", LABEL]
    assert table["ok"].all(), table.loc[~table["ok"], "error"].tolist()
    assert LABEL.upper() in section and figures[0].exists()
