"""The compiler's own front end (:mod:`fmuexport.frontend`): look-up, modifications, redeclarations,
inner/outer, arrays, connections, algorithms, functions; each checked on the flat model it makes,
values where the front end computes them (structural parameters, constants, functions run at
translation), and refusals with their file and line.  The MSL's own examples are in
``tests/test_msl_regression.py``."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest
from modelica import ir
from modelica.lang.unparse import unparse_equation

from fmuexport.frontend.errors import FrontEndError
from fmuexport.frontend.interpreter import call_function
from fmuexport.frontend.translate import translate
from fmuexport.loading import Loader

MSL = Path(__file__).resolve().parents[1].parent / "shared" / "msl"


def flat(tmp_path: Path, source: str, name: str = "M", library: bool = False):
    path = tmp_path / "m.mo"
    path.write_text(textwrap.dedent(source))
    return translate(Loader([path], [MSL] if library else [], cache_dir=False), name)


def equations(fc) -> list[str]:
    return [unparse_equation(e)[0] for e in fc.model.equations]


def variable(fc, name: str):
    return fc.model[name]


def value(expr) -> object:
    """A literal's number (an Integer literal bound to a Real is the same value)."""
    return expr.value if isinstance(expr, (ir.RealLiteral, ir.IntLiteral, ir.BoolLiteral)) else expr


def balanced(fc) -> bool:
    m = fc.model
    assigned = {s.target.name for w in m.whens for b in w.branches for s in b.body if isinstance(s, ir.Assign)}
    unknowns = [v for v in m.variables if not v.is_constant and v.causality != "input" and v.name not in assigned]
    return len(unknowns) == len(m.equations)


# ------------------------------------------------------------------------------------------
# look-up, modifications, inheritance


def test_modifiers_outermost_wins_through_extends_and_components(tmp_path):
    fc = flat(tmp_path, """
        package P
          model A parameter Real k = 1; Real y; equation y = k; end A;
          model B extends A(k = 2); end B;
          model M B b1; B b2(k = 3); A a(k = 4); end M;
        end P;""", "P.M")
    assert value(variable(fc, "b1.k").binding) == 2
    assert value(variable(fc, "b2.k").binding) == 3
    assert value(variable(fc, "a.k").binding) == 4
    assert equations(fc) == ["b1.y = b1.k;", "b2.y = b2.k;", "a.y = a.k;"]


def test_binding_expressions_are_resolved_where_they_are_written(tmp_path):
    fc = flat(tmp_path, """
        package P
          constant Real c = 10;
          model A parameter Real k = c; end A;
          model M parameter Real c = 5; A a; A b(k = c); end M;
        end P;""", "P.M")
    assert value(variable(fc, "a.k").binding) == 10  # the package's constant, from A's scope
    assert variable(fc, "b.k").binding == ir.Ref(("c",))       # M's parameter, from M's scope


def test_final_element_cannot_be_modified(tmp_path):
    with pytest.raises(FrontEndError, match=r"m\.mo:\d+: .*final"):
        flat(tmp_path, """
            package P
              model A final parameter Real k = 1; end A;
              model M A a(k = 2); end M;
            end P;""", "P.M")


def test_unknown_class_names_what_is_missing_and_where(tmp_path):
    with pytest.raises(FrontEndError, match=r"m\.mo:3: class 'Nope' not found"):
        flat(tmp_path, """
            model M
              Nope x;
            end M;""")


def test_imports_qualified_renamed_unqualified(tmp_path):
    fc = flat(tmp_path, """
        package P
          package C constant Real a = 1; constant Real b = 2; constant Real d = 3; end C;
          model M
            import P.C.a;
            import D = P.C;
            import P.C.*;
            Real x = a + D.b + d;
          end M;
        end P;""", "P.M")
    assert equations(fc) == ["x = 6;"]


def test_enumerations_and_predefined_stateselect(tmp_path):
    fc = flat(tmp_path, """
        type E = enumeration(one, two, three);
        model M
          parameter E e = E.three;
          Integer i = Integer(e);
          Real x(stateSelect = StateSelect.prefer);
        equation
          der(x) = 1;
        end M;""")
    assert variable(fc, "e").binding == ir.IntLiteral(3)
    assert "i = e;" in equations(fc)


# ------------------------------------------------------------------------------------------
# redeclarations, inner/outer, conditional components


def test_redeclare_class_keeps_its_modifier(tmp_path):
    fc = flat(tmp_path, """
        package P
          model Square parameter Real c = 1; Real y; equation y = c * time; end Square;
          model Holder replaceable model G = Square; G g; end Holder;
          model M Holder h(redeclare model G = Square(c = 5)); end M;
        end P;""", "P.M")
    assert variable(fc, "h.g.c").binding == ir.IntLiteral(5)


def test_redeclare_component_and_constraining_modifiers(tmp_path):
    fc = flat(tmp_path, """
        package P
          partial model Base parameter Real k = 1; Real y; end Base;
          model Twice extends Base; equation y = 2 * k; end Twice;
          model Thrice extends Base; equation y = 3 * k; end Thrice;
          model Holder replaceable Twice part constrainedby Base(k = 7); end Holder;
          model M Holder h(redeclare Thrice part); end M;
        end P;""", "P.M")
    assert equations(fc) == ["h.part.y = 3 * h.part.k;"]
    assert variable(fc, "h.part.k").binding == ir.IntLiteral(7)


def test_redeclaring_what_is_not_replaceable_is_refused(tmp_path):
    with pytest.raises(FrontEndError, match="not replaceable"):
        flat(tmp_path, """
            package P
              model A Real y = 1; end A;
              model B Real y = 2; end B;
              model H A a; end H;
              model M H h(redeclare B a); end M;
            end P;""", "P.M")


def test_inner_outer_resolves_to_the_nearest_inner(tmp_path):
    fc = flat(tmp_path, """
        package P
          model World parameter Real g = 9.81; end World;
          model Body outer World world; Real f = world.g; end Body;
          model Sub inner World world(g = 1); Body b; end Sub;
          model M inner World world; Body b; Sub s; end M;
        end P;""", "P.M")
    assert equations(fc) == ["b.f = world.g;", "s.b.f = s.world.g;"]


def test_missing_inner_is_made_with_a_warning(tmp_path):
    fc = flat(tmp_path, """
        package P
          model World parameter Real g = 9.81; end World;
          model Body outer World world; Real f = world.g; end Body;
          model M Body b; end M;
        end P;""", "P.M")
    assert "world.g" in fc.model


def test_conditional_component_and_its_connects_are_removed(tmp_path):
    fc = flat(tmp_path, """
        package P
          connector C Real v; flow Real i; end C;
          model Ground C p; equation p.v = 0; end Ground;
          model R C p; C n; equation p.i + n.i = 0; p.v - n.v = p.i; end R;
          model M
            parameter Boolean use = false;
            R r;
            Ground g1;
            Ground g2 if use;
          equation
            connect(r.n, g1.p);
            connect(r.p, g2.p);
          end M;
        end P;""", "P.M")
    assert "g2.p.v" not in fc.model
    assert "use" in fc.structural
    assert "r.p.i = 0;" in equations(fc)  # its connector left unconnected: no current
    assert balanced(fc)


# ------------------------------------------------------------------------------------------
# arrays


def test_parameter_sized_arrays_and_array_equations(tmp_path):
    fc = flat(tmp_path, """
        model M
          parameter Integer n = 3;
          parameter Real A[n, n] = identity(n) * 2;
          Real x[n](each start = 1, each fixed = true);
        equation
          der(x) = -A * x;
        end M;""")
    assert [v.name for v in fc.model.variables if v.name.startswith("x")] == ["x[1]", "x[2]", "x[3]"]
    assert "n" in fc.structural
    assert equations(fc)[1] == "der(x[2]) = -(A[2, 1] * x[1] + A[2, 2] * x[2] + A[2, 3] * x[3]);"


def test_array_type_alias_subscripts_on_any_part_and_end(tmp_path):
    fc = flat(tmp_path, """
        package P
          type Axis = Real[3];
          model Lag Real y; equation y = time; end Lag;
          model M Axis v = {1, 2, 3}; Lag lag[2]; Real z = lag[end].y + v[end]; end M;
        end P;""", "P.M")
    assert "z = lag[2].y + v[3];" in equations(fc)


def test_for_equations_with_connect_inside(tmp_path):
    fc = flat(tmp_path, """
        package P
          connector In = input Real;
          connector Out = output Real;
          block G In u; Out y; equation y = 2 * u; end G;
          model M
            G g[3];
          equation
            g[1].u = time;
            for i in 1:2 loop
              connect(g[i].y, g[i + 1].u);
            end for;
          end M;
        end P;""", "P.M")
    assert "g[1].y = g[2].u;" in equations(fc)
    assert "g[2].y = g[3].u;" in equations(fc)
    assert balanced(fc)


def test_slices_of_arrays_of_components(tmp_path):
    fc = flat(tmp_path, """
        package P
          model Lag Real y; equation y = time; end Lag;
          model M Lag lag[3]; Real s = sum(lag.y); end M;
        end P;""", "P.M")
    assert "s = lag[1].y + lag[2].y + lag[3].y;" in equations(fc)


# ------------------------------------------------------------------------------------------
# connections


def test_connection_sets_sum_flows_with_inside_and_outside_signs(tmp_path):
    fc = flat(tmp_path, """
        package P
          connector Pin Real v; flow Real i; end Pin;
          model TwoPin Pin p; Pin n; equation p.i + n.i = 0; end TwoPin;
          model Wrapper Pin a; TwoPin t; equation connect(a, t.p); end Wrapper;
          model M Wrapper w1; Wrapper w2; TwoPin t; equation connect(w1.a, w2.a); connect(w1.a, t.n); end M;
        end P;""", "P.M")
    eqs = equations(fc)
    assert "0 = -w1.a.i + w1.t.p.i;" in eqs     # inside Wrapper, its own connector is outside
    assert "0 = w1.a.i + w2.a.i + t.n.i;" in eqs  # at the top, all three inside
    assert "w1.a.v = w2.a.v;" in eqs


def test_connect_of_a_flow_with_a_potential_is_refused(tmp_path):
    with pytest.raises(FrontEndError, match="flow variable"):
        flat(tmp_path, """
            package P
              connector A Real v; flow Real i; end A;
              connector B flow Real v; Real i; end B;
              model M A a; B b; equation connect(a, b); end M;
            end P;""", "P.M")


# ------------------------------------------------------------------------------------------
# if, when, algorithms


def test_if_equation_with_a_parameter_condition_is_decided_and_structural(tmp_path):
    fc = flat(tmp_path, """
        model M
          parameter Boolean fast = true;
          Real x(start = 1, fixed = true);
        equation
          if fast then der(x) = -10 * x; else der(x) = -x; end if;
        end M;""")
    assert equations(fc) == ["der(x) = -(10 * x);"]
    assert fc.structural == {"fast"}


def test_if_equation_on_time_becomes_an_if_expression(tmp_path):
    fc = flat(tmp_path, """
        model M
          Real x;
        equation
          if time < 0.5 then x = 1; else x = 2; end if;
        end M;""")
    assert equations(fc) == ["x = if time < 0.5 then 1 else 2;"]


def test_when_equation_with_reinit_and_pre(tmp_path):
    fc = flat(tmp_path, """
        model M
          Real h(start = 1, fixed = true); Real v; Integer n(start = 0);
        equation
          der(h) = v; der(v) = -9.81;
          when h < 0 then reinit(v, -0.8 * pre(v)); n = pre(n) + 1; end when;
        end M;""")
    (when,) = fc.model.whens
    body = when.branches[0].body
    assert isinstance(body[0], ir.Reinit) and body[0].target == ir.Ref(("v",))
    assert isinstance(body[1], ir.Assign) and body[1].target == ir.Ref(("n",))


def test_algorithm_runs_symbolically(tmp_path):
    fc = flat(tmp_path, """
        model M
          parameter Integer n = 3;
          Real s; Real y;
        algorithm
          s := 0;
          for k in 1:n loop s := s + k * time; end for;
          if time > 1 then y := s; else y := -s; end if;
        end M;""")
    assert equations(fc) == ["s = time + 2 * time + 3 * time;",
                             "y = if time > 1 then time + 2 * time + 3 * time else -(time + 2 * time + 3 * time);"]


def test_algorithm_with_a_while_loop_becomes_a_function(tmp_path):
    fc = flat(tmp_path, """
        model M
          parameter Real a = 2;
          Real r;
        algorithm
          r := 1;
          while abs(r * r - a) > 1e-12 loop r := (r + a / r) / 2; end while;
        end M;""")
    (function,) = fc.functions.values()
    assert [v.name for v in function.inputs] == ["a"]
    assert call_function(function, [2.0], fc.functions) == pytest.approx(2 ** 0.5, abs=1e-12)
    assert equations(fc) == [f"r = {function.name}(a, $output = 1, $element = 1);"]


# ------------------------------------------------------------------------------------------
# functions


def test_straight_line_function_is_inlined_and_a_loop_is_called(tmp_path):
    fc = flat(tmp_path, """
        package P
          function sq input Real u; output Real y; algorithm y := u * u; end sq;
          function poly input Real a[:]; input Real x; output Real y;
          algorithm y := 0; for k in size(a, 1):-1:1 loop y := y * x + a[k]; end for; end poly;
          model M Real y1 = sq(time); Real y2 = poly({1, 2, 3}, time); end M;
        end P;""", "P.M")
    assert equations(fc) == ["y1 = time * time;", "y2 = P.poly({1, 2, 3}, time);"]
    assert call_function(fc.functions["P.poly"], [__import__("numpy").array([1.0, 2.0, 3.0]), 2.0],
                         fc.functions) == 17.0


def test_an_if_expression_on_evaluate_true_parameters_is_decided_at_translation(tmp_path):
    # Blocks.Interfaces.Adaptors: y1 = if use_pder then der(y) else 0 -- the der(y) not taken must
    # not make y a state candidate for index reduction; a parameter without Evaluate stays tunable
    fc = flat(tmp_path, """
        model M
          parameter Boolean b = false annotation(Evaluate = true);
          parameter Boolean c = false;
          Real y = time; Real y1 = if b then der(y) else 0; Real y2 = if c then 1 else 2;
        end M;""")
    assert "y1 = 0;" in equations(fc) or "y1 = 0.0;" in equations(fc)
    assert any(e.startswith("y2 = if c") for e in equations(fc))
    assert "b" in fc.structural and "c" not in fc.structural


def test_a_protected_constant_of_a_function_is_its_value_in_the_sizes_of_its_inputs(tmp_path):
    # as Modelica.Electrical.Machines.SpacePhasors.Functions.activePower: input Real v[m], m a
    # protected constant declared after it; the C function checks the input's size against m
    fc = flat(tmp_path, """
        package P
          function f input Real v[m]; output Real y; protected constant Integer m = 3;
            constant Real w[m] = {1, 2, 3};
          algorithm y := 0; for k in 1:m loop y := y + w[k] * v[k]; end for; end f;
          model M Real y = f({1, 2, time}); end M;
        end P;""", "P.M")
    function = fc.functions["P.f"]
    assert function.inputs[0].dims == (ir.IntLiteral(3),)
    assert "m" not in [v.name for v in function.variables]
    assert call_function(function, [__import__("numpy").array([1.0, 2.0, 3.0])], fc.functions) == 14.0


def test_structural_parameter_computed_by_a_function(tmp_path):
    fc = flat(tmp_path, """
        package P
          function count input Real t[:]; output Integer n; algorithm n := 0;
            for v in t loop if v > 0 then n := n + 1; end if; end for; end count;
          model M parameter Real t[4] = {1, -1, 2, 3}; Real x[count(t)] = fill(time, count(t)); end M;
        end P;""", "P.M")
    assert [v.name for v in fc.model.variables if v.name.startswith("x")] == ["x[1]", "x[2]", "x[3]"]


def test_function_outputs_of_array_size_select_elements(tmp_path):
    fc = flat(tmp_path, """
        package P
          function twice input Real u[:]; output Real y[size(u, 1)];
          algorithm for i in 1:size(u, 1) loop y[i] := 2 * u[i]; end for; end twice;
          model M Real y[2] = twice({time, 1}); end M;
        end P;""", "P.M")
    assert equations(fc)[1] == "y[2] = P.twice({time, 1}, $output = 1, $element = 2);"


def test_record_constructor_and_record_equations(tmp_path):
    fc = flat(tmp_path, """
        package P
          record R Real a; Real b = 2; end R;
          record Q Real a; Real b; end Q;
          model M parameter R r = R(a = 1); Q s; equation s = Q(a = time, b = r.b); end M;
        end P;""", "P.M")
    assert value(variable(fc, "r.a").binding) == 1
    assert value(variable(fc, "r.b").binding) == 2  # the field's default, in the constructor
    assert equations(fc) == ["s.a = time;", "s.b = r.b;"]


# ------------------------------------------------------------------------------------------
# the MSL


@pytest.mark.skipif(not MSL.is_dir(), reason="../shared/msl (the Modelica Standard Library) is not here")
@pytest.mark.parametrize("example", [
    "Modelica.Blocks.Examples.PID_Controller",
    "Modelica.Electrical.Analog.Examples.CauerLowPassAnalog",
    "Modelica.Mechanics.Rotational.Examples.CoupledClutches",
    "Modelica.Mechanics.Translational.Examples.Friction",
    "Modelica.Thermal.HeatTransfer.Examples.Motor",
    "Modelica.Blocks.Examples.Noise.UniformNoise",
])
def test_msl_examples_flatten_to_balanced_models(example):
    fc = translate(Loader([], [MSL]), example)
    assert balanced(fc)
    assert len(fc.files) < 80  # only what the example needs is loaded


def test_expandable_connectors_grow_by_their_connections(tmp_path):
    fc = flat(tmp_path, """
        package P
          connector Out = output Real;
          connector In = input Real;
          expandable connector Bus Real declaredButUnused; end Bus;
          block Src Out y; equation y = time; end Src;
          block Sink In u; Out y; equation y = 2 * u; end Sink;
          model Part Bus bus; Src s; equation connect(s.y, bus.fromPart); end Part;
          model M Bus bus; Part part; Sink sink;
          equation
            connect(part.bus, bus);
            connect(bus.fromPart, sink.u);
          end M;
        end P;""", "P.M")
    names = [v.name for v in fc.model.variables]
    assert "bus.fromPart" in names and "part.bus.fromPart" in names
    assert "bus.declaredButUnused" not in names
    assert balanced(fc)


@pytest.mark.skipif(not MSL.is_dir(), reason="../shared/msl (the Modelica Standard Library) is not here")
def test_external_object_of_a_table_is_made_by_its_constructor():
    fc = translate(Loader([], [MSL]), "Modelica.Blocks.Examples.SlewRateLimiter")
    assert fc.external_objects == ()
    fc = translate(Loader([], [MSL]), "Modelica.Mechanics.Translational.Examples.Friction")
    (table,) = fc.external_objects
    assert table.name == "supportFriction.tableID" and table.type == "Modelica.Blocks.Types.ExternalCombiTable1D"
    for o in fc.external_objects:
        assert o.constructor.name.endswith("constructor") and o.destructor.endswith("destructor")
        assert o.constructor.name in fc.functions and o.destructor in fc.functions


def test_records_as_function_inputs_and_outputs_are_passed_field_by_field(tmp_path):
    fc = flat(tmp_path, """
        package P
          record R Real a; Real b = 2; end R;
          function f input R r; input Real x; output R s; algorithm s := R(a = r.a * x, b = r.b + x); end f;
          function g input R r; output Real y;
          algorithm y := 0; for k in 1:2 loop y := y + k * r.a; end for; y := y + r.b; end g;
          model M parameter R p(a = 1); R q = f(p, time); Real y = g(q); end M;
        end P;""", "P.M")
    assert sorted(equations(fc)) == ["q.a = p.a * time;", "q.b = p.b + time;", "y = P.g(q.a, q.b);"]
    assert [v.name for v in fc.functions["P.g"].inputs] == ["r.a", "r.b"]
    assert call_function(fc.functions["P.g"], [1.5, 2.0], fc.functions) == 1.5 * 3 + 2.0


def test_inner_outer_is_an_inner_below_and_the_outer_for_itself(tmp_path):
    # the specification's example (Modelica 3.6, 5.5): the inner isEnabled of SubSystem is bound
    # to the outer isEnabled of the system
    fc = flat(tmp_path, """
        package P
          model ConditionalIntegrator outer Boolean isEnabled; Real x(start = 1); equation
            der(x) = if isEnabled then -x else 0; end ConditionalIntegrator;
          model SubSystem Boolean enableMe = time <= 1;
            inner outer Boolean isEnabled = isEnabled and enableMe;
            ConditionalIntegrator c1; ConditionalIntegrator c2; end SubSystem;
          model M inner Boolean isEnabled = time >= 0.5; SubSystem s; end M;
        end P;""", "P.M")
    eqs = equations(fc)
    assert "s.isEnabled = isEnabled and s.enableMe;" in eqs
    assert "der(s.c1.x) = if s.isEnabled then -s.c1.x else 0;" in eqs
    assert balanced(fc)


@pytest.mark.skipif(not MSL.is_dir(), reason="../shared/msl (Complex) is not here")
def test_operator_records_overload_arithmetic_through_their_functions(tmp_path):
    fc = flat(tmp_path, """
        model M
          Complex a = Complex(1, 2);
          Complex b(re = time, im = 0);
          Complex c = a * b + 2;
        end M;""", library=True)
    assert sorted(equations(fc))[:2] == ["a.im = 2;", "a.re = 1;"]
    assert "c.re = a.re * b.re - a.im * b.im + 2;" in equations(fc)  # 2 made Complex(2) by the constructor
    assert "c.im = a.re * b.im + a.im * b.re;" in equations(fc)


def test_redeclared_component_keeps_the_replaced_declarations_modifiers(tmp_path):
    # the pattern of the MSL's sources (VoltageSource's signalSource(final offset = offset), which
    # SineVoltage redeclares a Sine): the redeclaration's modifiers over the original's
    fc = flat(tmp_path, """
        package P
          partial block Source parameter Real offset = 0; output Real y; end Source;
          block Sine extends Source; parameter Real amplitude = 1;
            equation y = offset + amplitude * sin(time); end Sine;
          partial model VSource parameter Real offset = 0;
            replaceable Source signalSource(final offset = offset); end VSource;
          model SineV parameter Real V = 1;
            extends VSource(redeclare Sine signalSource(amplitude = V)); end SineV;
          model M SineV s(V = 2, offset = 3); end M;
        end P;""", "P.M")
    assert variable(fc, "s.signalSource.offset").binding == ir.Ref(("s", "offset"))
    assert variable(fc, "s.signalSource.amplitude").binding == ir.Ref(("s", "V"))
