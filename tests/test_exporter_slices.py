"""Slices, ``end`` and component arrays beyond the user-model collection (issue 14).

``SlicesAndEnd`` and ``ComponentArray`` of tests/models/UserModels hold one use of each; these
models hold the others a user writes: a slice of a state vector under ``der``, a reversed range,
a whole matrix ``A[:, :]``, slices in the bindings of a component, ``c.lag[2].y`` of a component
array inside a component, ``each`` and array-valued modifiers on it, connect() between its
elements in a ``for`` loop, and ``lag.y``, the array of one member over the elements.  Each is
exported and run in ME and CS against its closed form.
"""

from __future__ import annotations

import math

import pytest
from fmpy import simulate_fmu
from scipy.integrate import solve_ivp

from fmuexport.export import export_fmu
from fmuexport.export import read_model
from fmuexport.errors import ExportError

PACKAGE = '''package Sl
  connector RealInput = input Real;
  connector RealOutput = output Real;
  block Lag
    parameter Real T = 1;
    RealInput u;
    RealOutput y(start = 0, fixed = true);
  equation
    der(y) = (u - y) / T;
  end Lag;
  model Sub
    parameter Real A[2, 2] = [1, 2; 3, 4];
    Real r[2] = A[1, :];
    Real q = A[2, 2];
  end Sub;
  model Slices "slices of states, parameters and a component's matrix"
    parameter Real xs[4] = {1, 2, 3, 4};
    Real x[3](start = {1, 2, 3}, each fixed = true);
    Real w[3];
    Real tail[2];
    Sub sub(A = [5, 6; 7, 8]);
    Real B[2, 2];
    Real lastr = sub.r[end];
    output Real y;
  equation
    der(x[1]) = -x[1];
    der(x[2:end]) = -2 * x[2:3];
    tail = xs[3:end];
    w = xs[end:-1:2];
    B = sub.A[:, :];
    y = sum(x[2:end]) + sum(sub.r) + B[2, 1];
  end Slices;
  model Chain
    parameter Integer n = 3;
    parameter Real Ts[n] = {1, 2, 4};
    Lag lag[n](T = Ts);
    output Real yend = lag[end].y;
  equation
    lag[1].u = 1;
    for i in 2:n loop
      lag[i].u = lag[i - 1].y;
    end for;
  end Chain;
  model Arrays "a component array inside a component, and one with each"
    Chain c;
    Lag single[2](each T = 0.5);
    output Real y2 = c.lag[2].y;
    output Real s;
  equation
    for k in 1:2 loop
      single[k].u = k;
    end for;
    s = single[1].y + single[end].y;
  end Arrays;
  model Connected "connect() between elements of a component array, in a for loop"
    Lag lag[3](T = {1, 2, 4});
    RealOutput y;
  equation
    lag[1].u = 1;
    for i in 1:2 loop
      connect(lag[i].y, lag[i + 1].u);
    end for;
    connect(lag[end].y, y);
  end Connected;
  model Members "lag.y: the array of the members of a component array"
    Lag lag[3](T = {1, 2, 4});
    Real z[3];
    output Real s = sum(lag.y);
  equation
    for i in 1:3 loop
      lag[i].u = 1;
    end for;
    z = 2 * lag.y;
  end Members;
  model SlicedMember "a slice of a component array's member: refused"
    Lag lag[2];
    Real z[2];
  equation
    lag[1].u = 1;
    lag[2].u = 1;
    z = lag[:].y;
  end SlicedMember;
end Sl;
'''


def _chain(t: float) -> list[float]:
    """The three lags T = 1, 2, 4 in series after a unit step, at time t."""
    def f(_, y):
        return [1 - y[0], (y[0] - y[1]) / 2, (y[1] - y[2]) / 4]
    return list(solve_ivp(f, (0, t), [0, 0, 0], rtol=1e-12, atol=1e-14).y[:, -1])


EXPECTED = {
    "Slices": {"x[2]": 2 * math.exp(-2), "tail[1]": 3, "tail[2]": 4, "w[1]": 4, "w[2]": 3, "w[3]": 2,
               "sub.r[2]": 6, "sub.q": 8, "lastr": 6, "B[2,1]": 7,
               "y": 5 * math.exp(-2) + 5 + 6 + 7},
    "Arrays": {"y2": _chain(1)[1], "c.yend": _chain(1)[2], "c.lag[3].y": _chain(1)[2],
               "s": 3 * (1 - math.exp(-2))},
    "Connected": {"lag[2].y": _chain(1)[1], "y": _chain(1)[2]},
    "Members": {"s": sum(1 - math.exp(-1 / T) for T in (1, 2, 4)), "z[3]": 2 * (1 - math.exp(-1 / 4))},
}


@pytest.fixture(scope="module")
def package(tmp_path_factory):
    path = tmp_path_factory.mktemp("slices") / "Sl.mo"
    path.write_text(PACKAGE)
    return path


@pytest.mark.parametrize("model", sorted(EXPECTED))
def test_exported_model_gives_the_closed_form(package, tmp_path, model):
    fmu = export_fmu([package], f"Sl.{model}", tmp_path)
    expected = EXPECTED[model]
    for fmi_type in ("ModelExchange", "CoSimulation"):
        result = simulate_fmu(str(fmu), fmi_type=fmi_type, stop_time=1.0, relative_tolerance=1e-9,
                              output=list(expected))
        for name, want in expected.items():
            got = float(result[name][-1])
            assert abs(got - want) <= 1e-6 * (1 + abs(want)), (model, fmi_type, name, got, want)


def test_a_slice_of_a_component_arrays_member_is_refused(package):
    with pytest.raises(ExportError, match=r"lag\[\.\.\.\]\.y"):
        read_model([package], "Sl.SlicedMember")
