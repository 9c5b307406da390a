"""Algebraic loops: Newton's method in the FMU, and a clear error where it finds no solution."""

from __future__ import annotations

import pytest
from fmpy import simulate_fmu

from fmuexport.export import export_fmu

NO_SOLUTION = """package Loops
  model NoSolution "x^2 + 1 + time = 0 has no real solution"
    Real x(start = 1);
  equation
    x * x + 1 + time = 0;
  end NoSolution;
  model Cubic "x^3 + x = 2 + time: one real root, from a poor start"
    Real x(start = -10);
  equation
    x ^ 3 + x = 2 + time;
  end Cubic;
end Loops;
"""


@pytest.fixture(scope="module")
def loops(tmp_path_factory):
    root = tmp_path_factory.mktemp("loops")
    (root / "Loops.mo").write_text(NO_SOLUTION)
    return {name: export_fmu([root / "Loops.mo"], f"Loops.{name}", root / "out")
            for name in ("NoSolution", "Cubic")}


def test_a_loop_without_solution_is_an_error_naming_the_loop(loops):
    messages = []
    with pytest.raises(Exception):  # noqa: B017 - fmpy raises a plain Exception for an FMU's error status
        simulate_fmu(str(loops["NoSolution"]), stop_time=1.0,
                     logger=lambda *args: messages.append(args[-1].decode() if isinstance(args[-1], bytes)
                                                          else str(args[-1])),
                     debug_logging=True)
    text = "\n".join(messages)
    assert "the algebraic loop for x" in text and "Newton did not converge" in text, text


@pytest.mark.parametrize("fmi_type", ["ModelExchange", "CoSimulation"])
def test_newton_finds_the_root_from_a_poor_start(loops, fmi_type):
    result = simulate_fmu(str(loops["Cubic"]), fmi_type=fmi_type, stop_time=1.0, output=["x"])
    for t, x in zip(result["time"], result["x"]):
        assert abs(x ** 3 + x - 2 - t) < 1e-10, (t, x)
