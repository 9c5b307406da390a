"""fmuexport.middle.alias_elimination gives the front end's own alias elimination, file for file.

Each model is exported twice, once with the front end's pass (quadratic) and once with ours
(linear), and every generated file (model.c, config.h, modelDescription.xml, whose GUID hashes
all of them) must be the same bytes; a model the exporter refuses must be refused with the same
message.  The monolithic closed loops take about a minute each with the front end's pass: one of
them is in the slow tier.
"""

from __future__ import annotations

import time
from pathlib import Path

import pytest
from modelica.ir import causalize

from fmuexport.middle import alias_elimination
from fmuexport.errors import ExportError
from fmuexport.backend.fmu import generate
from fmuexport.export import read_model

ROOT = Path(__file__).resolve().parents[1]
HEXLOW = ROOT / "modelica" / "HexLow"
USER_MODELS = ROOT / "tests" / "models" / "UserModels"


def _user_models() -> list[str]:
    order = (USER_MODELS / "package.order").read_text().split()
    return [f"UserModels.{name}" for name in order if (USER_MODELS / f"{name}.mo").exists()]


def _exported(path: Path, class_name: str, elimination) -> tuple[dict[str, bytes] | None, str | None, float]:
    original = causalize._eliminate_aliases
    causalize._eliminate_aliases = elimination
    start = time.perf_counter()
    try:
        model = read_model([path], class_name)
        return generate(model, class_name.rsplit(".", 1)[-1]).files, None, time.perf_counter() - start
    except ExportError as error:
        return None, str(error), time.perf_counter() - start
    finally:
        causalize._eliminate_aliases = original


def _same_export(path: Path, class_name: str) -> tuple[float, float]:
    front_end = _exported(path, class_name, alias_elimination.FRONT_END_ELIMINATE_ALIASES)
    ours = _exported(path, class_name, alias_elimination.eliminate_aliases)
    assert ours[1] == front_end[1], f"{class_name}: refused differently"
    if front_end[0] is not None:
        differing = sorted(name for name in front_end[0] if front_end[0][name] != ours[0].get(name))
        assert not differing, f"{class_name}: {differing} differ from the front end's alias elimination"
        assert set(ours[0]) == set(front_end[0])
    return front_end[2], ours[2]


def test_installed():
    assert causalize._eliminate_aliases is alias_elimination.eliminate_aliases


@pytest.mark.parametrize("class_name", ["HexLow.Plant.Hexacopter", "HexLow.Planner.CGPlanner",
                                        "HexLow.Controllers.SMC", "HexLow.Controllers.PID"])
def test_library_blocks(class_name):
    _same_export(HEXLOW, class_name)


@pytest.mark.parametrize("class_name", _user_models())
def test_user_models(class_name):
    _same_export(USER_MODELS, class_name)


@pytest.mark.slow
def test_closed_loop_example():
    _same_export(HEXLOW, "HexLow.Examples.Case2Landing")
