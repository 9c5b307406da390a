"""The compiler's own middle end (fmuexport.middle.pipeline and its passes) on small flat models
built by hand, each checked against an analytic answer.

The structural tests read the causalized ``System`` and evaluate its blocks in Python (assignments
by ``modelica.ir.evaluate``, loops by scipy's root finder on their residuals); the tests that need
events, initialization or state switching build the FMU through ``model_of`` and simulate it in
fmpy.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from fmpy import simulate_fmu
from modelica import ir
from modelica.ir.evaluate import evaluate
from modelica.ir.flat import FlatModel, FlatVariable
from modelica.lang.parse import parse_expression
from scipy.optimize import fsolve

from fmuexport.backend.compiler import LINUX64
from fmuexport.backend.fmu import generate, write_fmu
from fmuexport.errors import ExportError
from fmuexport.flat import FlatClass
from fmuexport.middle.causalization import model_of
from fmuexport.middle.expressions import reads
from fmuexport.middle.pipeline import causalize_class

FILE = "Test.mo"


def equation(text: str, line: int) -> ir.Equal:
    """``lhs = rhs`` (the first `` = `` splits), at Test.mo:line."""
    lhs, rhs = text.split(" = ", 1)
    return ir.Equal(parse_expression(lhs), parse_expression(rhs), ir.Span(FILE, line, 1))


def var(name: str, start: float | None = None, fixed: bool | None = None, **kw) -> FlatVariable:
    value = None if start is None else ir.RealLiteral(float(start))
    if kw.get("base_type") == "Boolean" and start is not None:
        value = ir.BoolLiteral(bool(start))
    if kw.get("base_type") == "Integer" and start is not None:
        value = ir.IntLiteral(int(start))
    return FlatVariable(name=name, start=value, fixed=fixed, **kw)


def par(name: str, value: float, **kw) -> FlatVariable:
    return FlatVariable(name=name, variability="parameter", binding=ir.RealLiteral(float(value)), **kw)


def flat_class(name: str, variables: list[FlatVariable], equations: list[str], initial: tuple[str, ...] = (),
               whens: tuple[ir.When, ...] = (), **kw) -> FlatClass:
    eqs = tuple(equation(t, k + 1) for k, t in enumerate(equations))
    init = tuple(equation(t, 100 + k) for k, t in enumerate(initial))
    model = FlatModel(name, tuple(variables), eqs, whens, (), init)
    return FlatClass(name=name, model=model, where=FILE, **kw)


def values_of(fc: FlatClass) -> dict[str, object]:
    return {v.name: evaluate(v.binding, {}) for v in fc.model.variables if v.is_constant}


def system_of(fc: FlatClass):
    return causalize_class(fc, values_of(fc))


def run_mode(system, env: dict[str, float], mode: int = 0) -> dict[str, float]:
    """Every variable of ``system``'s mode computed from ``env`` (time, states, parameters)."""
    env = dict(env)
    for block in system.modes[mode].blocks:
        if block.assignment is not None:
            env[block.unknowns[0]] = evaluate(block.assignment, env)
            continue

        def residuals(x, block=block):
            local = dict(env, **dict(zip(block.unknowns, map(float, x))))
            for name, value in block.torn:
                local[name] = evaluate(value, local)
            return [evaluate(e.lhs, local) - evaluate(e.rhs, local) for e in block.equations]

        guess = [env.get(u, 1.0) for u in block.unknowns]
        x = fsolve(residuals, guess, xtol=1e-12)
        env.update(zip(block.unknowns, map(float, x)))
        for name, value in block.torn:
            env[name] = evaluate(value, env)
    for name, value in system.aliases.items():
        try:
            env[name] = evaluate(value, env)
        except Exception:  # noqa: BLE001, S112 -- an alias of a derivative the mode does not compute
            continue
    return env


def build(fc: FlatClass, tmp_path, identifier: str):
    model = model_of(fc)
    return model, write_fmu(generate(model, identifier), tmp_path / f"{identifier}.fmu", (LINUX64,))


def _divisions(node: ir.Expr):
    stack = [node]
    while stack:
        n = stack.pop()
        if isinstance(n, ir.Binary) and n.op == "/":
            yield n.rhs
        if isinstance(n, ir.Binary):
            stack += (n.lhs, n.rhs)
        elif isinstance(n, ir.Unary):
            stack.append(n.operand)
        elif isinstance(n, ir.Call):
            stack += n.args
        elif isinstance(n, ir.IfExpr):
            stack += (n.condition, n.then, n.otherwise)


# ---------------------------------------------------------------------------------------------
# alias elimination


def test_an_alias_chain_keeps_the_state_and_computes_every_member_afterwards():
    fc = flat_class("Chain", [var("a"), var("b"), var("c"), var("x", start=2.0, fixed=True), var("y"),
                              par("k", 3.0)],
                    ["a = b", "b = -c", "c = x", "der(x) = -k * x", "y = 2 * a + 1"])
    s = system_of(fc)
    assert s.states == ("x",)
    assert dict(s.aliases) == {"a": ir.Unary("-", ir.Ref(("x",))), "b": ir.Unary("-", ir.Ref(("x",))),
                               "c": ir.Ref(("x",))}
    # y = 2*a + 1 is no alias (a factor and an offset): it stays one assignment, of x, not a copy
    env = run_mode(s, {"time": 0.0, "x": 2.0, "k": 3.0})
    assert env["y"] == pytest.approx(-3.0) and env["a"] == -2.0 and env["der(x)"] == pytest.approx(-6.0)
    assert sum(len(b.unknowns) + len(b.torn) for b in s.blocks) == 2  # der(x) and y


def test_the_representative_is_the_state_with_a_fixed_start_and_takes_the_start_of_its_aliases():
    fc = flat_class("Rep", [var("p.v"), var("v", start=1.5), var("s", start=0.0, fixed=True), par("m", 2.0)],
                    ["p.v = v", "der(s) = v", "m * der(v) = -s"])
    s = system_of(fc)
    assert set(s.states) == {"s", "v"} and "p.v" in s.aliases
    assert s.derivative["s"] == "v"  # der(s) = v: v is the derivative of s
    v = next(x for x in s.variables if x.name == "v")
    assert literal(v.start) == 1.5


def literal(node):
    return evaluate(node, {})


def test_a_variable_equal_to_a_parameter_expression_is_an_alias_and_no_equation():
    fc = flat_class("Const", [var("T"), var("u"), par("T0", 20.0)], ["T = T0 + 273.15", "u = 0", "der(T) = u"])
    with pytest.raises(ExportError):
        system_of(fc)  # T is a state: T = T0 + 273.15 and der(T) = u over-determine it
    fc = flat_class("Const", [var("T"), var("u"), var("w", start=0.0, fixed=True), par("T0", 20.0)],
                    ["T = T0 + 273.15", "u = 0", "der(w) = u + T"])
    s = system_of(fc)
    assert "T" in s.aliases and "u" in s.aliases and s.states == ("w",)
    env = run_mode(s, {"time": 0.0, "w": 0.0, "T0": 20.0})
    assert env["der(w)"] == pytest.approx(293.15)


# ---------------------------------------------------------------------------------------------
# matching, sorting, loops


def resistor_network() -> FlatClass:
    # V -- R1 -- node a -- R2 -- ground, R3 from a to ground, R4 in series with R3's branch
    variables = [var(n) for n in ("i1", "i2", "i3", "va", "vb")] + [par("V", 10.0), par("R1", 1.0), par("R2", 2.0),
                                                                   par("R3", 3.0), par("R4", 4.0)]
    return flat_class("Network", variables, ["V - va = R1 * i1", "va = R2 * i2", "va - vb = R3 * i3",
                                             "vb = R4 * i3", "i1 = i2 + i3"])


def test_a_resistor_network_is_solved_right_with_every_assignment_safe():
    s = system_of(resistor_network())
    env = run_mode(s, {"time": 0.0, "V": 10.0, "R1": 1.0, "R2": 2.0, "R3": 3.0, "R4": 4.0})
    r = 1.0 + 1.0 / (1.0 / 2.0 + 1.0 / 7.0)
    assert env["i1"] == pytest.approx(10.0 / r, rel=1e-12)
    assert env["va"] == pytest.approx(10.0 - 10.0 / r, rel=1e-12)
    assert env["i3"] == pytest.approx(env["va"] / 7.0, rel=1e-12)
    for block in s.blocks:
        for expression in [block.assignment] + [x for _, x in block.torn]:
            for denominator in _divisions(expression) if expression is not None else ():
                assert set(reads(denominator)) <= {"R1", "R2", "R3", "R4"}


def heated_resistor() -> FlatClass:
    variables = [var("v"), var("i", start=0.0), var("R_actual"), var("LossPower"), var("T"), var("Q"),
                 par("R", 100.0), par("alpha", 0.001), par("T_ref", 293.15), par("T0", 293.15), par("G", 50.0),
                 par("V", 220.0), par("f", 1.0)]
    return flat_class("HeatedResistor", variables,
                      ["v = V * sin(6.283185307179586 * f * time)", "R_actual = R * (1 + alpha * (T - T_ref))",
                       "v = R_actual * i", "LossPower = v * i", "Q = G * (T - T0)", "Q = LossPower"])


def heated_current(v: float) -> float:
    # v = R (1 + alpha (T0 + v i / G - T_ref)) i, with T0 = T_ref: R alpha v / G i^2 + R i - v = 0
    a, b = 100.0 * 0.001 * v / 50.0, 100.0
    return v / b if a == 0 else (-b + math.sqrt(b * b + 4 * a * v)) / (2 * a)


def test_the_heated_resistor_tears_on_the_current_and_never_divides_by_a_variable():
    s = system_of(heated_resistor())
    (loop,) = [b for b in s.blocks if b.assignment is None]
    assert loop.unknowns == ("i",)  # not LossPower: i = LossPower / v would be singular where v = 0
    for _, value in loop.torn:
        for denominator in _divisions(value):
            assert set(reads(denominator)) <= {"G", "R", "alpha", "T_ref", "T0"}
    parameters = values_of(heated_resistor())
    for t in (0.0, 0.1, 0.25, 0.5, 0.7):  # through v = 0 at t = 0 and 0.5
        env = run_mode(s, {"time": t, **parameters})
        assert env["i"] == pytest.approx(heated_current(env["v"]), rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("fmi_type", ["ModelExchange", "CoSimulation"])
def test_the_heated_resistor_fmu_goes_through_zero_current(tmp_path, fmi_type):
    _, fmu = build(heated_resistor(), tmp_path, "HeatedResistor")
    result = simulate_fmu(str(fmu), fmi_type=fmi_type, stop_time=2.0, output_interval=0.01, output=["v", "i", "T"])
    for v, i in zip(result["v"], result["i"]):
        assert i == pytest.approx(heated_current(float(v)), rel=1e-8, abs=1e-10)


def test_a_structurally_singular_model_is_refused_naming_its_equations():
    fc = flat_class("Singular", [var("x"), var("y")], ["x = 1 + time", "x = 2 * time", "y = x"])
    with pytest.raises(ExportError) as error:
        system_of(fc)
    text = str(error.value)
    assert "structurally singular" in text and "Test.mo:1" in text and "Test.mo:2" in text


def test_an_underdetermined_model_names_the_variable_no_equation_determines():
    fc = flat_class("Under", [var("x"), var("y"), var("z")], ["x = time", "y = x + z"])
    with pytest.raises(ExportError, match="no equation determines z|determines nothing|y, z|z"):
        system_of(fc)


# ---------------------------------------------------------------------------------------------
# index reduction


def geared_inertias() -> FlatClass:
    variables = [var("phi1", start=0.0, fixed=True), var("w1", start=0.0, fixed=True), var("phi2"), var("w2"),
                 var("ta"), var("tb"), par("J1", 2.0), par("J2", 3.0), par("r", 4.0)]
    return flat_class("Gear", variables, ["w1 = der(phi1)", "w2 = der(phi2)", "J1 * der(w1) = 1 - ta",
                                          "J2 * der(w2) = tb", "phi1 = r * phi2", "tb = r * ta"])


def test_two_inertias_joined_by_an_ideal_gear_are_reduced_to_one_degree_of_freedom():
    s = system_of(geared_inertias())
    assert s.index > 1 and len(s.states) == 2
    assert set(s.states) == {"phi1", "w1"}  # the fixed ones stay states
    env = run_mode(s, {"time": 0.0, "phi1": 0.4, "w1": 0.8, "J1": 2.0, "J2": 3.0, "r": 4.0})
    a2 = 1.0 / (2.0 * 4.0 + 3.0 / 4.0)
    assert env["der(w1)"] == pytest.approx(4.0 * a2, rel=1e-12)
    assert env["phi2"] == pytest.approx(0.1) and env["w2"] == pytest.approx(0.2)


def test_state_select_prefer_chooses_the_states():
    fc = geared_inertias()
    plain = [v if v.name not in ("phi1", "w1") else FlatVariable(v.name) for v in fc.model.variables]
    fc = flat_class("Gear", plain, [f"{e.lhs} = {e.rhs}" for e in ()] or [
        "w1 = der(phi1)", "w2 = der(phi2)", "J1 * der(w1) = 1 - ta", "J2 * der(w2) = tb", "phi1 = r * phi2",
        "tb = r * ta"], state_select={"phi2": "prefer", "w2": "prefer"})
    assert set(system_of(fc).states) == {"phi2", "w2"}
    fc = flat_class("Gear", plain, ["w1 = der(phi1)", "w2 = der(phi2)", "J1 * der(w1) = 1 - ta",
                                    "J2 * der(w2) = tb", "phi1 = r * phi2", "tb = r * ta"],
                    state_select={"phi2": "avoid", "w2": "avoid"})
    assert set(system_of(fc).states) == {"phi1", "w1"}


def pendulum() -> FlatClass:
    variables = [var("x", start=math.sin(0.5)), var("y", start=-math.cos(0.5)), var("vx", start=0.0),
                 var("vy", start=0.0), var("F"), par("L", 1.0), par("g", 9.81), par("m", 1.0)]
    return flat_class("Pendulum", variables, ["der(x) = vx", "der(y) = vy", "m * der(vx) = -x * F / L",
                                              "m * der(vy) = -y * F / L - m * g", "x ^ 2 + y ^ 2 = L ^ 2"])


def test_the_pendulum_has_two_state_sets_each_consistent():
    s = system_of(pendulum())
    assert s.index == 3 and {m.states for m in s.modes} == {("x", "vx"), ("y", "vy")}
    x, vx = math.sin(0.5), 0.3
    mode = [m.states for m in s.modes].index(("x", "vx"))
    env = run_mode(s, {"time": 0.0, "x": x, "vx": vx, "L": 1.0, "g": 9.81, "m": 1.0, "y": -1.0, "vy": 0.0}, mode)
    y = -math.sqrt(1 - x * x)
    assert env["y"] == pytest.approx(y, rel=1e-10) and env["vy"] == pytest.approx(-x * vx / y, rel=1e-9)
    # tension: F = m (v^2 + g (-y)) / L for a pendulum of length 1
    assert env["F"] == pytest.approx(vx ** 2 + env["vy"] ** 2 - 9.81 * y, rel=1e-8)


def test_the_pendulum_fmu_switches_states_and_keeps_its_constraint_and_energy(tmp_path):
    fc = flat_class("Pendulum", [*pendulum().model.variables], [
        "der(x) = vx", "der(y) = vy", "m * der(vx) = -x * F / L", "m * der(vy) = -y * F / L - m * g",
        "x ^ 2 + y ^ 2 = L ^ 2"])
    fc.model.variables  # noqa: B018 -- the same model as above
    variables = [v if v.name not in ("x", "vx") else FlatVariable(v.name, start=v.start, fixed=True)
                 for v in fc.model.variables]
    variables = [FlatVariable("x", start=ir.RealLiteral(math.sin(1.3)), fixed=True)
                 if v.name == "x" else v for v in variables]
    fc = flat_class("Pendulum", variables, ["der(x) = vx", "der(y) = vy", "m * der(vx) = -x * F / L",
                                            "m * der(vy) = -y * F / L - m * g", "x ^ 2 + y ^ 2 = L ^ 2"])
    model, fmu = build(fc, tmp_path, "Pendulum")
    assert "stateSet.mode" in model.by_name
    result = simulate_fmu(str(fmu), stop_time=3.0, output_interval=0.01, relative_tolerance=1e-8,
                          output=["x", "y", "vx", "vy", "stateSet.mode"])
    x, y, vx, vy = (np.asarray(result[n]) for n in ("x", "y", "vx", "vy"))
    assert np.max(abs(x ** 2 + y ** 2 - 1)) < 1e-6
    energy = 0.5 * (vx ** 2 + vy ** 2) + 9.81 * y
    assert np.max(abs(energy - energy[0])) < 1e-4
    assert len(set(result["stateSet.mode"])) == 2  # it swings through both sets


def test_index_reduction_of_a_function_without_derivative_is_refused_naming_it():
    fc = flat_class("F", [var("x"), var("y"), var("u")], ["der(x) = u", "der(y) = -u", "x = f(y)"],
                    functions={"f": None})
    with pytest.raises(ExportError, match="f, which has no derivative"):
        system_of(fc)


# ---------------------------------------------------------------------------------------------
# discrete variables, events, initialization


def friction_block() -> FlatClass:
    """A mass pushed by F = k*time on a floor with Coulomb friction (MSL PartialFriction's logic):
    stuck while |F| <= F_s, then sliding against F_c."""
    variables = [var("s", 0.0, True), var("v", 0.0, True), var("a"), var("f"), var("sa"), var("F"),
                 var("startForward", False, True, base_type="Boolean", variability="discrete"),
                 var("startBackward", False, True, base_type="Boolean", variability="discrete"),
                 var("locked", False, None, base_type="Boolean", variability="discrete"),
                 var("mode", 0, True, base_type="Integer", variability="discrete"),
                 par("m", 2.0), par("k", 3.0), par("F_s", 6.0), par("F_c", 4.0), par("v_small", 1e10)]
    return flat_class("Friction", variables, [
        "der(s) = v", "der(v) = a", "m * a = F - f", "F = k * time",
        "startForward = pre(mode) == 0 and sa > F_s or pre(mode) == -1 and v > v_small or initial() and v > 0",
        "startBackward = pre(mode) == 0 and sa < -F_s or pre(mode) == 1 and v < -v_small or initial() and v < 0",
        "locked = not (pre(mode) == 1 or startForward or pre(mode) == -1 or startBackward)",
        "a = if locked then 0 elseif startForward then sa - F_s elseif startBackward then sa + F_s "
        "elseif pre(mode) == 1 then sa - F_s else sa + F_s",
        "f = if locked then sa elseif startForward then F_c elseif startBackward then -F_c "
        "elseif pre(mode) == 1 then F_c else -F_c",
        "mode = if (pre(mode) == 1 or startForward) and v > 0 then 1 "
        "elseif (pre(mode) == -1 or startBackward) and v < 0 then -1 else 0"])


def test_the_friction_element_is_a_mixed_block_whose_continuous_part_reads_the_previous_pass():
    s = system_of(friction_block())
    (loop,) = [b for b in s.blocks if b.assignment is None]
    assert set(loop.solved) == {"a", "f", "sa"}
    texts = [repr(e) for e in loop.equations] + [repr(x) for _, x in loop.torn]
    assert any("Call(name='pre', args=(Ref(parts=('locked',))" in t for t in texts)
    order = [b.unknowns[0] if b.assignment is not None else "loop" for b in s.blocks]
    assert order.index("loop") < order.index("startForward") < order.index("locked")


@pytest.mark.parametrize("fmi_type", ["ModelExchange", "CoSimulation"])
def test_the_friction_element_sticks_then_slides_as_the_closed_form_says(tmp_path, fmi_type):
    _, fmu = build(friction_block(), tmp_path, "Friction")
    result = simulate_fmu(str(fmu), fmi_type=fmi_type, stop_time=5.0, output_interval=0.05, relative_tolerance=1e-8,
                          output=["v", "s", "mode", "locked", "f"])
    t_s = 6.0 / 3.0  # F = k t reaches F_s
    for t, v, mode, f in zip(result["time"], result["v"], result["mode"], result["f"]):
        if t < t_s - 1e-6:
            assert v == pytest.approx(0.0, abs=1e-9) and mode == 0 and f == pytest.approx(3.0 * t, rel=1e-9)
        elif t > t_s + 0.05:
            expected = (3.0 / 2.0 * (t * t - t_s * t_s) - 4.0 * (t - t_s)) / 2.0
            tolerance = 2e-3 if fmi_type == "CoSimulation" else 1e-5
            assert v == pytest.approx(expected, rel=tolerance, abs=tolerance) and mode == 1 and f == 4.0


def diode_circuit() -> FlatClass:
    variables = [var("vs"), var("i"), var("u"), var("s", start=0.0), par("R", 10.0), par("Ron", 1.0),
                 par("Goff", 0.01)]
    return flat_class("Diode", variables, ["vs = sin(6.283185307179586 * time)", "vs = R * i + u",
                                           "u = s * (if s < 0 then 1 else Ron)", "i = s * (if s < 0 then Goff else 1)"])


def diode_current(vs: float) -> float:
    return vs / 11.0 if vs >= 0 else 0.01 * vs / (1 + 10 * 0.01)


@pytest.mark.parametrize("fmi_type", ["ModelExchange", "CoSimulation"])
def test_a_mixed_boolean_and_continuous_loop_converges_at_each_switch(tmp_path, fmi_type):
    s = system_of(diode_circuit())
    assert any(v.name.startswith("$relation") for v in s.variables)  # s < 0 frozen in the loop
    _, fmu = build(diode_circuit(), tmp_path, "Diode")
    result = simulate_fmu(str(fmu), fmi_type=fmi_type, stop_time=2.0, output_interval=0.01, output=["vs", "i"])
    for vs, i in zip(result["vs"], result["i"]):
        assert i == pytest.approx(diode_current(float(vs)), rel=1e-9, abs=1e-9)


def test_initialization_from_initial_equations_and_a_fixed_false_parameter(tmp_path):
    variables = [var("x"), var("y", start=0.0, fixed=True), par("u", 2.0),
                 FlatVariable("p", variability="parameter", fixed=False, start=ir.RealLiteral(1.0)),
                 par("tau", 0.5)]
    fc = flat_class("Init", variables, ["tau * der(x) = u - x", "der(y) = p"],
                    initial=("der(x) = 0", "p = 3 * u"))
    _, fmu = build(fc, tmp_path, "Init")
    result = simulate_fmu(str(fmu), stop_time=1.0, output_interval=0.1, output=["x", "y", "p"])
    assert np.allclose(result["x"], 2.0, rtol=1e-9)  # steady state from the start
    assert np.allclose(result["p"], 6.0, rtol=1e-9)
    assert np.allclose(result["y"], 6.0 * result["time"], rtol=1e-7, atol=1e-9)


def test_terminate_in_a_when_clause_ends_the_simulation_at_its_event(tmp_path):
    stop = ir.CallStatement((), ir.Call("terminate", (ir.StringLiteral("x reached 1.5"),)))
    when = ir.When((ir.WhenBranch(parse_expression("x > 1.5"), (stop,)),))
    fc = flat_class("Stop", [var("x", start=0.0, fixed=True)], ["der(x) = 1"], whens=(when,))
    _, fmu = build(fc, tmp_path, "Stop")
    for fmi_type in ("ModelExchange", "CoSimulation"):
        result = simulate_fmu(str(fmu), fmi_type=fmi_type, stop_time=5.0, output_interval=0.1, output=["x"])
        assert result["time"][-1] == pytest.approx(1.5, abs=0.11)


def test_index_reduction_differentiates_a_function_through_its_derivative_annotation():
    from fmuexport.flat import Function, FunctionVariable
    f = Function("f", (FunctionVariable("u", "Real", "input"), FunctionVariable("y", "Real", "output")),
                 annotations={"derivative": "f_der"})
    fc = flat_class("F", [var("x"), var("y", start=1.0, fixed=True), var("u")],
                    ["der(x) = u", "der(y) = -u", "x = f(y)"], functions={"f": f})
    s = system_of(fc)
    assert s.index == 2 and s.states == ("y",)
    calls = [n for b in s.blocks for e in b.equations for n in (e.lhs, e.rhs)] + [
        x for b in s.blocks for x in ([b.assignment] if b.assignment is not None else [])]
    assert any("f_der" in repr(c) and "der(y)" in repr(c) for c in calls)


# ---------------------------------------------------------------------------------------------
# the initialization system, causalized (fmuexport.middle.initialization)

def _impure(name: str, n_inputs: int = 1):
    from fmuexport.flat import Function, FunctionVariable
    inputs = tuple(FunctionVariable(f"u{k}", "Real", "input") for k in range(n_inputs))
    return Function(name, (*inputs, FunctionVariable("y", "Real", "output")), impure=True)


def _free(name: str, base_type: str = "Real") -> FlatVariable:
    return FlatVariable(name, variability="parameter", fixed=False, base_type=base_type)


def test_initial_equations_explicit_in_their_unknowns_are_assignments_in_dependency_order():
    variables = [var("x"), par("u", 2.0), par("tau", 0.5), _free("p"), _free("q")]
    fc = flat_class("Init", variables, ["tau * der(x) = q * u - x"],
                    initial=("q = p + 1", "der(x) = 0", "p = 3 * u"))
    blocks = model_of(fc).initial.blocks
    assert [(b.unknowns, b.assignment is not None) for b in blocks] == [
        (("p",), True), (("q",), True), (("x",), False)]  # only der(x) = 0 is iterated, once p, q are known
    assert blocks[2].evaluate and not blocks[0].evaluate


def test_the_fixed_false_parameters_are_assigned_and_the_steady_state_iterated_in_the_fmu(tmp_path):
    variables = [var("x"), par("u", 2.0), _free("p"), _free("q")]
    fc = flat_class("InitChain", variables, ["der(x) = p * (u - x)"],
                    initial=("der(x) = 0", "q = 2 * p", "p = q - 3"))  # a true loop: p = 3, q = 6
    model, fmu = build(fc, tmp_path, "InitChain")
    assert [set(b.unknowns) for b in model.initial.blocks] == [{"p", "q"}, {"x"}]
    result = simulate_fmu(str(fmu), stop_time=1.0, output_interval=0.1, output=["x", "p", "q"])
    assert np.allclose(result["p"], 3.0) and np.allclose(result["q"], 6.0)
    assert np.allclose(result["x"], 2.0, rtol=1e-9)


def test_an_impure_call_is_assigned_once_after_what_it_reads():
    variables = [var("x", start=0.0, fixed=True), par("seed", 5.0), _free("id", "Integer"), _free("v")]
    fc = flat_class("Impure", variables, ["der(x) = v"], initial=("v = draw(id)", "id = start(seed)"),
                    functions={"start": _impure("start"), "draw": _impure("draw")})
    blocks = model_of(fc).initial.blocks
    assert [b.unknowns for b in blocks] == [("id",), ("v",)]
    assert blocks[0].impure == ("start",) and blocks[0].cache == ("seed",)
    assert blocks[1].impure == ("draw",) and blocks[1].cache == ("id",)


def test_a_function_calling_an_impure_function_is_impure():
    from fmuexport.flat import CallStatement, Function, FunctionVariable
    from fmuexport.middle.initialization import impure_functions
    store = _impure("store")
    init = Function("init", (FunctionVariable("seed", "Real", "input"), FunctionVariable("id", "Real", "output")),
                    body=(CallStatement(ir.Call("store", (ir.Ref(("seed",)),))),))
    pure = Function("pure", (FunctionVariable("a", "Real", "input"), FunctionVariable("b", "Real", "output")))
    assert impure_functions({"store": store, "init": init, "pure": pure}) == {"store", "init"}


def test_an_impure_call_in_an_initial_loop_is_refused_naming_it():
    variables = [var("x", start=0.0, fixed=True), _free("a"), _free("b")]
    fc = flat_class("ImpureLoop", variables, ["der(x) = a"], initial=("a = draw(b)", "b = 2 * a - 1"),
                    functions={"draw": _impure("draw")})
    with pytest.raises(ExportError, match=r"Test.mo:10[01]: .*impure function draw in an algebraic loop of the "
                                          r"initialization system \(for a, b\)"):
        model_of(fc)


def test_an_integer_unknown_of_an_implicit_initial_equation_is_refused():
    fc = flat_class("IntImplicit", [var("x", start=0.0, fixed=True), _free("n", "Integer")], ["der(x) = n"],
                    initial=("2 * n = 4",))
    with pytest.raises(ExportError, match="Test.mo:100: the Integer n is determined by an equation implicit"):
        model_of(fc)


def test_a_structurally_singular_initialization_is_refused_at_export():
    fc = flat_class("InitSingular", [var("x", start=0.0, fixed=True), par("u", 1.0), _free("p"), _free("q")],
                    ["der(x) = p + q"], initial=("p = 2 * u", "p + 1 = 3 * u"))
    with pytest.raises(ExportError, match="the initialization system is structurally singular.*determines q"):
        model_of(fc)


def test_a_when_clause_comes_after_the_one_assigning_what_it_reads():
    sample = parse_expression("sample(0, 0.1)")
    reads_raw = ir.When((ir.WhenBranch(sample, (ir.Assign(ir.Ref(("r",)), parse_expression("2 * raw")),)),))
    draws = ir.When((ir.WhenBranch(sample, (ir.Assign(ir.Ref(("raw",)), parse_expression("pre(raw) + 1")),)),))
    fc = flat_class("WhenOrder", [var("x", start=0.0, fixed=True), var("r", 0.0, variability="discrete"),
                                  var("raw", 0.0, variability="discrete")],
                    ["der(x) = r"], whens=(reads_raw, draws))
    s = system_of(fc)
    assert [w.branches[0].body[0].target.name for w in s.whens] == ["raw", "r"]
def test_index_reduction_through_adaptor_functions_with_order_2_derivatives_inlined_after_it():
    # Modelica.Blocks.Interfaces.Adaptors: s = state2({y, dy, ddy}, time), derivative(noDerivative = u)
    # = state2der1, whose derivative(order = 2) = state2der2; each InlineAfterIndexReduction.  The
    # array argument must not be differentiated, the order-2 call take (u, dummy, dummy_der,
    # dummy_der2), and matching must not pair s = state2(...) with dy, which it does not read
    # (tests/models/UserModels/AdaptorFunctions.mo; simulated in tests/test_user_models.py)
    from pathlib import Path

    from fmuexport.frontend.translate import translate
    from fmuexport.loading import Loader

    users = Path(__file__).resolve().parent / "models" / "UserModels"
    fc = translate(Loader([users], [], cache_dir=False), "UserModels.AdaptorFunctions")
    assert fc.functions["UserModels.AdaptorFunctions.state2der1"].annotations["derivative"][0]["order"] == 2
    model = model_of(fc)
    assert sorted(model.states) == ["y"]
    text = " ".join(repr(a.expression) for a in model.equations)
    assert "AdaptorFunctions.state" not in text  # all written out after index reduction
    assert "use_der" not in text  # the branch the Evaluate = true parameter rules out is gone
