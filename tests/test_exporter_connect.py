"""connect() diagrams: the generated C grows linearly with the size of the diagram (issue 14).

A chain ``Constant -> Lag -> Lag -> ... -> Lag`` of N first-order blocks wired with connect()
(the blocks and connectors of tests/models/UserModels/Blocks).  The front end turns each
connection into aliases; substituted without care they can multiply (issue 14 measured a
28 MB model.c for a 4-block diagram).  Here the size of model.c per block must stay the same
from N = 5 to N = 50, and the chain must give the analytic answer: with T = 1 and a unit step,
the N-th lag is the Erlang distribution function 1 - e^-t sum_{k<N} t^k / k!.  How long the
front end takes for the chain is measured by `make bench` (bench/front_end.py).
"""

from __future__ import annotations

import math

import pytest
from fmpy import simulate_fmu

from fmuexport.backend.codegen import generate_model
from fmuexport.export import export_fmu
from fmuexport.export import read_model
from tests.user_models import chain_package


@pytest.fixture(scope="module")
def sizes(tmp_path_factory):
    root = tmp_path_factory.mktemp("chains")
    out = {}
    for n in (5, 10, 25, 50):
        model = read_model([chain_package(root, n)], f"UserModels.C{n}")
        out[n] = len(generate_model(model).encode())
    return out


def test_generated_code_grows_linearly_with_the_chain(sizes):
    per_block_small = (sizes[10] - sizes[5]) / 5
    per_block_large = (sizes[50] - sizes[25]) / 25
    assert per_block_large > 0
    # the same few lines per block whatever the length of the chain
    # (measured: 720 bytes from N = 25 to 50, 706 from 5 to 10)
    assert per_block_large <= 1.2 * per_block_small, sizes
    assert sizes[50] < 50 * 2 * per_block_small + 20_000, sizes


def test_a_chain_gives_the_erlang_answer(tmp_path):
    n = 10
    fmu = export_fmu([chain_package(tmp_path, n)], f"UserModels.C{n}", tmp_path / "out")
    for fmi_type in ("ModelExchange", "CoSimulation"):
        result = simulate_fmu(str(fmu), fmi_type=fmi_type, stop_time=10.0, output_interval=0.5,
                              relative_tolerance=1e-8, output=["y"])
        for t, y in zip(result["time"], result["y"]):
            want = 1 - math.exp(-t) * sum(t ** k / math.factorial(k) for k in range(n))
            assert abs(y - want) <= 1e-5 * (1 + abs(want)), (fmi_type, t, y, want)


# --- the editor's form: short-class causal connectors with icons and placements, one output to
# --- several inputs, final derived parameters, display units (issue 18, item 3)

EDITOR_PACKAGE = '''package Ed "connect() as a graphical editor writes it"
  connector RealInput = input Real "'input Real' as connector"
    annotation(defaultComponentName="u", Icon(coordinateSystem(preserveAspectRatio=true,
      extent={{-100,-100},{100,100}}), graphics={Polygon(points={{-100,100},{100,0},{-100,-100},{-100,100}},
      lineColor={0,0,127}, fillColor={0,0,127}, fillPattern=FillPattern.Solid)}));
  connector RealOutput = output Real "'output Real' as connector"
    annotation(defaultComponentName="y", Icon(graphics={Polygon(points={{-100,100},{100,0},{-100,-100},{-100,100}},
      lineColor={0,0,127}, fillColor={255,255,255}, fillPattern=FillPattern.Solid)}));
  block Source "y = a*time"
    parameter Real a(unit="rad/s") = 1 "Slope";
    final parameter Real twoA(unit="rad/s") = 2*a "Derived";
    RealOutput y(unit="rad", displayUnit="deg") "Angle"
      annotation(Placement(transformation(origin={110,0}, extent={{-10,-10},{10,10}})));
  equation
    y = a*time;
    annotation(Icon(graphics={Rectangle(extent={{-100,100},{100,-100}}, lineColor={0,0,127})}));
  end Source;
  block Gain "y = k*u"
    parameter Real k = 2 "Gain";
    RealInput u(unit="rad", displayUnit="deg", start=0) "Input"
      annotation(Placement(transformation(origin={-110,0}, extent={{-10,-10},{10,10}})));
    RealOutput y(unit="rad") "Output"
      annotation(Placement(transformation(origin={110,0}, extent={{-10,-10},{10,10}})));
  equation
    y = k*u;
  end Gain;
  model Loop "one output to two inputs, then a chain"
    Source src annotation(Placement(transformation(extent={{-80,-10},{-60,10}})));
    Gain g1(k=3) annotation(Placement(transformation(extent={{-20,10},{0,30}})));
    Gain g2 annotation(Placement(transformation(extent={{-20,-30},{0,-10}})));
    Gain g3 annotation(Placement(transformation(extent={{20,10},{40,30}})));
    output Real y3 = g3.y;
  equation
    connect(src.y, g1.u) annotation(Line(points={{-59,0},{-40,0},{-40,20},{-22,20}}, color={0,0,127}));
    connect(src.y, g2.u) annotation(Line(points={{-59,0},{-40,0},{-40,-20},{-22,-20}}, color={0,0,127}));
    connect(g1.y, g3.u) annotation(Line(points={{1,20},{18,20}}, color={0,0,127}));
    annotation(experiment(StopTime=1), Diagram(coordinateSystem(extent={{-100,-100},{100,100}})));
  end Loop;
  model ModifiesFinal "a modifier on a final parameter"
    Source src(twoA=5);
    output Real y = src.y;
  end ModifiesFinal;
  record Data "a record with a final field"
    parameter Real a = 1;
    final parameter Real b = 2*a;
  end Data;
  block UsesData
    parameter Data d;
    output Real y = d.b*time;
  end UsesData;
  model BindsRecord "a whole record bound: no modifier of its final field"
    parameter Data d(a=4);
    UsesData user(d=d);
    output Real y = user.y;
  end BindsRecord;
end Ed;
'''


@pytest.fixture(scope="module")
def editor_package(tmp_path_factory):
    root = tmp_path_factory.mktemp("editor") / "Ed"
    root.mkdir()
    (root / "package.mo").write_text(EDITOR_PACKAGE)
    return root


def test_short_class_connectors_give_a_system_with_every_connection(editor_package, tmp_path):
    """connect() of one output to two inputs is flattened into a chain input = input; the system
    of the example still has both connections, each from the output."""
    from fmuexport.systems import example_system

    fmus = {n: export_fmu([editor_package], f"Ed.{n}", tmp_path / "fmus") for n in ("Source", "Gain")}
    system = example_system([editor_package], "Ed.Loop", fmus, "loop")
    assert {(c.start_element, c.start_connector, c.end_element, c.end_connector) for c in system.connections} == {
        ("src", "y", "g1", "u"), ("src", "y", "g2", "u"), ("g1", "y", "g3", "u")}
    assert system.components["g1"].parameters == {"k": 3.0, "fixedStepSolver": True}


def test_a_diagram_exports_with_connector_names_units_and_display_units(editor_package, tmp_path):
    import xml.etree.ElementTree as ET
    import zipfile

    fmu = export_fmu([editor_package], "Ed.Loop", tmp_path)
    root = ET.fromstring(zipfile.ZipFile(fmu).read("modelDescription.xml"))
    typed = {sv.get("name"): next(iter(sv)) for sv in root.iter("ScalarVariable")}
    assert {"src.y", "g1.u", "g2.u", "g3.u", "g1.y", "y3"} <= set(typed)
    assert typed["src.y"].get("unit") == "rad" and typed["src.y"].get("displayUnit") == "deg"
    assert typed["g1.y"].get("displayUnit") is None  # none declared
    rad = next(u for u in root.iter("Unit") if u.get("name") == "rad")
    (deg,) = rad.findall("DisplayUnit")
    assert deg.get("name") == "deg" and float(deg.get("factor")) == pytest.approx(180 / math.pi, rel=1e-15)
    result = simulate_fmu(str(fmu), stop_time=1.0, output=["y3"])
    assert result["y3"][-1] == pytest.approx(6.0 * result["time"][-1])  # 2*3*t


def test_a_modifier_on_a_final_parameter_is_refused(editor_package):
    from fmuexport.errors import ExportError

    with pytest.raises(ExportError, match=r"src\.twoA is final and cannot be modified"):
        read_model([editor_package], "Ed.ModifiesFinal")


def test_binding_a_whole_record_does_not_modify_its_final_field(editor_package):
    model = read_model([editor_package], "Ed.BindsRecord")
    assert model.parameter_values["user.d.b"] == pytest.approx(8.0)
