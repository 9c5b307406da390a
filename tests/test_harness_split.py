"""The master's parts (docs/harness.md, "The master's parts"): the compiled core's structures are
the ctypes ones, both engines behind the one algorithm interface step the same bits, rollback wraps
either, the recorder is an observer, and the master reaches the FMUs through public names only."""

from __future__ import annotations

import ast
import ctypes
from pathlib import Path

import numpy as np
import pytest

from pyharness.algorithm import PythonEngine, Schedule
from pyharness.master import Master
from pyharness.results import Recorder
from pyharness.rollback import Rollback
from pyharness.runner import prepare
from pyharness.scenario import load_scenario
from tests.harness_systems import oscillator, write_scenario

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def core():
    from pyharness.core import CoreUnavailable, load_core

    try:
        return load_core()
    except CoreUnavailable as reason:
        pytest.skip(f"no compiled core: {reason}")


def test_the_c_structures_are_the_ctypes_ones(core):
    from pyharness.core.layout import STRUCTURES, c_layout, python_layout

    for which, structure in enumerate(STRUCTURES):
        assert c_layout(core, which) == python_layout(structure), structure.__name__


def test_a_layout_that_differs_is_refused(core):
    from pyharness.core import CoreUnavailable
    from pyharness.core.layout import Component, Plan, check_layout

    # seconds as a float: same name and place, another size
    moved = type("Plan", (ctypes.Structure,), {"_fields_": [
        (name, ctypes.c_float if name == "fmuSeconds" else kind) for name, kind in Plan._fields_]})
    with pytest.raises(CoreUnavailable, match="fmuSeconds"):
        check_layout(core, (Component, moved))
    # a field missing at the end of the Python side
    short = type("Component", (ctypes.Structure,), {"_fields_": Component._fields_[:-1]})
    with pytest.raises(CoreUnavailable, match="seconds"):
        check_layout(core, (short, Plan))


def _master(tmp_path, osc, algorithm="gauss-seidel", rollback=False):
    scenario = write_scenario(tmp_path / f"{algorithm}.toml", str(osc), stop_time=0.5, step=0.01,
                              extra=f'algorithm = "{algorithm}"\n' + ("rollback = true\n" if rollback else ""))
    prepared = prepare(load_scenario(scenario))
    master = Master(prepared.system, prepared.fmus, prepared.ordering, prepared.scenario.run,
                    prepared.recorded)
    master.initialize(prepared.parameters, "test")
    return prepared, master


@pytest.mark.parametrize("algorithm", ["gauss-seidel", "jacobi"])
def test_both_engines_step_the_same_bits_through_one_interface(tmp_path, test_fmus, core, algorithm):
    from pyharness.core.stepper import CompiledEngine

    osc = oscillator(test_fmus, tmp_path / "sys")
    rows = []
    for engine in (PythonEngine, CompiledEngine, "rollback"):
        prepared, master = _master(tmp_path, osc, algorithm)
        try:
            # the compiled engine's single step, and rollback around it (no step fails here)
            algorithm_ = Rollback(CompiledEngine(master.bus, master.jacobi), 3) if engine == "rollback" \
                else engine(master.bus, master.jacobi)
            recorder = Recorder(prepared.recorded, 51)
            recorder.attach(master.bus.signals)
            schedule = Schedule(0.0, 0.01, 1)
            recorder.observe(0.0, master.bus)
            if engine is PythonEngine:
                algorithm_.run(0, 50, schedule, recorder)
            else:
                for n in range(50):
                    algorithm_.step(n * 0.01, 0.01)
                    recorder.observe((n + 1) * 0.01, master.bus)
            rows.append(recorder.values[: recorder.rows].copy())
            assert algorithm_.fmu_seconds > 0
        finally:
            master.terminate()
            prepared.close()
    assert rows[0].shape == (51, len(prepared.recorded))
    assert np.array_equal(rows[0], rows[1]) and np.array_equal(rows[0], rows[2])


def test_the_recorder_observes_the_bus_by_signal_name():
    class Bus:
        values = np.array([1.0, 2.0, 3.0])

    recorder = Recorder(["c.z", "a.x"], 2)
    recorder.attach(["a.x", "b.y", "c.z"])
    recorder.observe(0.5, Bus())
    assert recorder.rows == 1 and recorder.last_time == 0.5 and list(recorder.values[0]) == [3.0, 1.0]
    with pytest.raises(ValueError, match="d.w"):
        Recorder(["d.w"], 1).attach(["a.x"])


_MASTER_MODULES = ["pyharness/master.py", "pyharness/algorithm.py", "pyharness/rollback.py", "pyharness/bus.py",
                   "pyharness/core/stepper.py", "pyharness/runner.py"]


@pytest.mark.parametrize("module", _MASTER_MODULES)
def test_the_master_uses_no_private_name_of_another_object(module):
    """``x._name`` only on ``self``: the FMUs through :class:`FMUInstance`'s public table, the
    recorder through its methods."""
    tree = ast.parse((ROOT / module).read_text(encoding="utf-8"))
    found = [f"{module}:{node.lineno}: {ast.unparse(node)}" for node in ast.walk(tree)
             if isinstance(node, ast.Attribute) and node.attr.startswith("_") and not node.attr.startswith("__")
             and not (isinstance(node.value, ast.Name) and node.value.id in ("self", "cls"))
             and ast.unparse(node) != "os._exit"]  # the standard library's, by that name
    assert not found, "\n".join(found)


def test_the_master_writes_no_field_of_the_recorder():
    tree = ast.parse((ROOT / "pyharness/master.py").read_text(encoding="utf-8"))
    writes = [ast.unparse(target) for node in ast.walk(tree) if isinstance(node, (ast.Assign, ast.AugAssign))
              for target in (node.targets if isinstance(node, ast.Assign) else [node.target])
              for part in ast.walk(target) if isinstance(part, ast.Name) and part.id == "recorder"]
    assert not writes, writes
