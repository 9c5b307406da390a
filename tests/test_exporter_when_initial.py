"""A when-clause that fires at ``initial()`` is, while initializing, an equation like the others:
evaluated in the order of the data dependencies, before the equations that read what it
assigns.  The class of the MSL's tables (``CombiTimeTable``: ``when {time >= pre(nextTimeEvent),
initial()} then nextTimeEventScaled = getNextTimeEvent(tableID, timeScaled)``, read by the
table's value; ``Modelica.Blocks.Examples.Interaction1`` crashed in the table's C code when the
value was read first).  Here a function that refuses a negative argument stands for the table:
read before the clause, ``next`` is still -1."""

from __future__ import annotations


import numpy as np
import pytest
from fmpy import simulate_fmu

from fmuexport.backend.compiler import LINUX64
from tests.exporting import export_text

MODELS = """package WhenInitial
  function checkedSqrt "sqrt that refuses a negative argument, as a table refuses an interval it has not computed"
    input Real x;
    output Real y;
  algorithm
    assert(x >= 0, "checkedSqrt(" + String(x) + "): negative");
    y := sqrt(x);
  end checkedSqrt;

  model NextEvent "A when-clause at initial() sets what the continuous equations read"
    parameter Real period = 2;
    Real scaled = time / period "computed with the continuous equations";
    discrete Real next(start = -1, fixed = true) "the next event; -1 until the clause runs";
    Real y;
  equation
    when {initial(), time >= pre(next)} then
      next = period * (scaled + 1);
    end when;
    y = checkedSqrt(next - time);
  end NextEvent;
end WhenInitial;
"""


@pytest.fixture(scope="module")
def fmu(tmp_path_factory):
    return export_text(tmp_path_factory.mktemp("when_initial"), MODELS, "WhenInitial.NextEvent",
                       platforms=(LINUX64,), frontend="new")


@pytest.mark.parametrize("fmi_type", ["ModelExchange", "CoSimulation"])
def test_a_when_clause_at_initial_is_evaluated_before_its_readers(fmu, fmi_type):
    result = simulate_fmu(str(fmu), fmi_type=fmi_type, stop_time=5.0, output_interval=0.01,
                          output=["y", "next"])
    t = result["time"]
    assert result["next"][0] == 2.0 and result["y"][0] == pytest.approx(np.sqrt(2.0), abs=1e-12)
    # y = sqrt(next - t) with next the end of the current period of 2 s; away from the events
    # (where ME records the left limit too)
    away = np.abs(np.mod(t + 1.0, 2.0) - 1.0) > 1e-6
    assert np.max(np.abs(result["y"][away] - np.sqrt(2.0 - np.mod(t[away], 2.0)))) < 1e-9
    assert result["next"][-1] == 6.0
