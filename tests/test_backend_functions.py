"""Modelica functions compiled to C by the back end (fmuexport.backend.functions), on flat classes
built by hand (tests/flat_builders.py), run in fmpy (Model Exchange and Co-Simulation) and
compared with answers computed here independently (numpy, closed form)."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from fmpy import simulate_fmu

from fmuexport.errors import ExportError
from tests.fmu_calls import cs_instance, me_instance, remove
from tests.flat_builders import (arr, assign, break_, build_fmu, call, call_statement, equal, flat_class, for_,
                                 function, gen, if_, if_expr, integer, mat, parameter, real, return_, rng, size,
                                 string, terminate, unknown, v, variable, while_)

A = np.array([[1.0, 2.0, 3.0], [4.0, 5.0, -6.0]])
X0 = np.array([1.0, -2.0])   # x = {1, -2, time}


def _x(t):
    return np.array([*X0, t])


# -- one function with many array outputs -------------------------------------------------------

def _kitchen():
    """A function of A[:, :] and x[:] whose outputs exercise the array built-ins and statements."""
    a, x = v("A"), v("x")
    n, m = size(a, 1), size(a, 2)
    w, b, s, k = v("w"), v("B"), v("s"), v("k")
    outputs = [
        ("y1", (n,), lambda A, x: A @ x, assign(v("y1"), a * x)),
        ("y2", (m, n), lambda A, x: A.T, assign(v("y2"), call("transpose", a))),
        ("y3", (size(x, 1),), lambda A, x: x * x + 2 * x - x / 2,
         assign(v("y3"), x.ew(".*", x) + 2 * x - x / 2)),
        ("y4", (3,), lambda A, x: np.cross(x, [0.5, 1, 2]),
         assign(v("y4"), call("cross", x, arr(0.5, 1, 2)))),
        ("y5", (3, 3), lambda A, x: np.array([[0, -x[2], x[1]], [x[2], 0, -x[0]], [-x[1], x[0], 0]]),
         assign(v("y5"), call("skew", x))),
        ("y6", (3, 3), lambda A, x: np.outer(x, x), assign(v("y6"), call("outerProduct", x, x))),
        ("y7", (8,), lambda A, x: [x.sum(), x.prod(), x.min(), x.max(), (x ** 2).sum(), np.abs(x).max(), 2, 3],
         assign(v("y7"), arr(call("sum", x), call("product", x), call("min", x), call("max", x),
                             call("sum", gen(x[v("i")] ** 2, ("i", rng(1, size(x, 1))))),
                             call("max", gen(call("abs", x[v("i")]), ("i", rng(1, 3)))),
                             call("ndims", a), size(a, 2)))),
        ("y8", (5,), lambda A, x: np.linspace(0, 1, 5), assign(v("y8"), call("linspace", 0, 1, 5))),
        ("y9", (2, 5), lambda A, x: np.hstack([A, [[7], [8]], np.zeros((2, 1))]),
         assign(v("y9"), mat([a, mat([7], [8]), call("zeros", 2, 1)]))),
        ("y10", (4,), lambda A, x: np.concatenate([x[1:3], [10, 20]]),
         assign(v("y10"), call("cat", 1, x[rng(2, 3)], arr(10, 20)))),
        ("y11", (3, 3), lambda A, x: np.eye(3) + np.diag(x),
         assign(v("y11"), call("identity", 3) + call("diagonal", x))),
        ("y12", (2, 3), lambda A, x: np.full((2, 3), 0.5),
         assign(v("y12"), call("fill", 1.5, 2, 3) - call("ones", 2, 3))),
        ("y13", (4,), lambda A, x: np.concatenate([[x[-1]], x]),
         [assign(w, call("zeros", 4)), assign(w[rng(2, 4)], x), assign(w[1], w[v("end")]), assign(v("y13"), w)]),
        ("y14", (2, 3), lambda A, x: np.array([A[0][[2, 1, 2]], [9, 9, 9]]),
         [assign(b, a), assign(b[2, slice(None)], arr(9, 9, 9)), assign(b[slice(None), 1], b[slice(None), 3]),
          assign(v("y14"), b)]),
        ("y15", (11,), lambda A, x: [3, 2, -1, -3, -3.0, -2.0, -2, 3, -1, 5, 2],
         assign(v("y15"), arr(call("div", 7, 2), call("mod", -7, 3), call("rem", -7, 3), call("integer", -2.5),
                              call("floor", -2.5), call("ceil", -2.5), call("mod", 7, -3), call("abs", -3),
                              call("sign", -2), call("max", 2, 5), call("min", 2, 5)))),
        ("y16", (3,), lambda A, x: x if x[2] > 0.5 else -x, assign(v("y16"), if_expr(v("x")[3] > 0.5, x, -x))),
        ("y17", (4,), lambda A, x: [x.sum(), 1 + 4 + 9 + 16, 3, 2 * x.sum()],
         [assign(s, 0.0), for_("e", x, assign(s, s + v("e"))),
          assign(v("y17"), arr(s, call("sum", gen(v("i") * v("i"), ("i", rng(1, 4)))), call("size", rng(1, 6, 2), 1),
                               call("scalar", call("sum", call("matrix", 2 * x)))))]),
        ("y18", (2, 2), lambda A, x: np.linalg.matrix_power(A @ A.T, 2),
         assign(v("y18"), (a * call("transpose", a)) ** 2)),
        ("y19", (2,), lambda A, x: x @ A.T, assign(v("y19"), x * call("transpose", a))),
        ("y20", (5,), lambda A, x: np.arange(0, 1.0001, 0.25), assign(v("y20"), rng(0.0, 1.0, 0.25))),
        ("y21", (3,), lambda A, x: [1, 0, 4], [assign(k, 0), while_(k < 10, assign(k, k + 1),
                                                                     if_((k.eq(4), break_()))),
                                                 assign(v("y21"), arr(1, call("integer", 0.5), k))]),
        ("y22", (3,), lambda A, x: np.sin(x) + np.abs(x) * np.sign(x) + np.exp(-x ** 2),
         assign(v("y22"), call("sin", x) + call("abs", x).ew(".*", call("sign", x)) + call("exp", -(x.ew(".^", 2))))),
        ("y23", (3,), lambda A, x: np.array([x.sum(), *x[1:]]),
         [assign(v("z"), call("vector", mat([call("sum", x)], [x[2]], [x[3]]))), assign(v("y23"), v("z"))]),
        ("y24", (3,), lambda A, x: np.cumsum(x), [assign(v("c"), x[rng(1, 1)]),
                                                  for_("i", rng(2, 3), assign(v("c"), call("cat", 1, v("c"), arr(
                                                      v("c")[v("i") - 1] + x[v("i")])))),
                                                  assign(v("y24"), v("c"))]),
        ("y25", (2,), lambda A, x: [2 * x.sum() + 1, 3], [assign(v("y25"), arr(v("bound"), size(v("u"), 1)))]),
        ("y26", (3, 2), lambda A, x: [[i - j for i in (1, 2)] for j in (1, 2, 3)],   # the last iterator first
         assign(v("y26"), gen(v("i") - v("j"), ("i", rng(1, 2)), ("j", rng(1, 3))))),
        ("y27", (3,), lambda A, x: [7.0, 7.0, 7.0], assign(v("y27"), gen(7.0, ("unused", rng(1, 3))))),
    ]
    variables_out = [real(name, *dims) for name, dims, _, _ in outputs]
    body = []
    for *_, statements in outputs:
        body += statements if isinstance(statements, list) else [statements]
    # locals: sized by their declaration, by their binding (u[:] = {...}), by each assignment (c[:])
    fn = function("F.kitchen", inputs=[real("A", None, None), real("x", None)], outputs=variables_out,
                  locals=[real("w", 4), real("B", 2, 3), real("s"), integer("k"), real("z", None),
                          real("c", None), real("bound", binding=2 * call("sum", x) + 1),
                          real("u", None, binding=arr(1, 2, 3))], body=body, line=10)
    return fn, [(name, np.shape(expected(A, _x(0.0))), expected) for name, _, expected, _ in outputs]


def _elements(dims):
    shape = [d for d in dims]
    return list(itertools.product(*[range(1, d + 1) for d in shape]))


@pytest.fixture(scope="module")
def kitchen_fmu(tmp_path_factory):
    fn, outputs = _kitchen()
    variables = [parameter(f"A[{i}, {j}]", A[i - 1, j - 1]) for i in (1, 2) for j in (1, 2, 3)]
    equations = []
    args = (arr(*[arr(*[v(f"A[{i}, {j}]") for j in (1, 2, 3)]) for i in (1, 2)]),
            arr(X0[0], X0[1], v("time")))
    for j, (name, dims, _) in enumerate(outputs, start=1):
        for k, index in enumerate(_elements(dims), start=1):
            scalar = f"{name}[{', '.join(map(str, index))}]"
            variables.append(unknown(scalar))
            equations.append(equal(v(scalar), call("F.kitchen", *args, **{"$output": j, "$element": k})))
    fmu = build_fmu(flat_class("Kitchen", variables, equations, [fn]), tmp_path_factory.mktemp("kitchen"))
    return fmu, outputs


@pytest.mark.parametrize("fmi_type", ["ModelExchange", "CoSimulation"])
def test_array_builtins_and_statements_agree_with_numpy(kitchen_fmu, fmi_type):
    fmu, outputs = kitchen_fmu
    result = simulate_fmu(str(fmu), fmi_type=fmi_type, stop_time=1.0, output_interval=0.25)
    for row in result:
        t = row["time"]
        for name, dims, expected in outputs:
            want = np.asarray(expected(A, _x(t)), dtype=float).reshape(dims)
            got = np.array([row[f"{name}[{','.join(map(str, index))}]"] for index in _elements(dims)]).reshape(dims)
            np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12, err_msg=f"{name} at t = {t}")


# -- scalar functions: several outputs, loops, early exits, recursion, strings, errors ---------

def _scalar_functions():
    x, y, n, s = v("x"), v("y"), v("n"), v("s")
    newton = function("F.newtonSqrt", [real("x")], [real("y")], [real("d")], line=20, body=[
        assign(y, if_expr(x > 1, x, 1.0)),
        while_(True, assign(v("d"), (y * y - x) / (2 * y)), assign(y, y - v("d")),
               if_((call("abs", v("d")) < 1e-15 * y, break_())))])
    sat = function("F.sat", [real("x"), real("lo"), real("hi")], [real("y")], line=30, body=[
        assign(y, v("lo")), if_((x < v("lo"), return_())),
        assign(y, v("hi")), if_((x > v("hi"), return_())),
        assign(y, x)])
    stats = function("F.stats", [real("x", None)], [real("mean"), real("std")], line=40, body=[
        assign(v("mean"), call("sum", x) / size(x, 1)),
        assign(v("std"), call("sqrt", call("sum", gen((x[v("i")] - v("mean")) ** 2, ("i", rng(1, size(x, 1)))))
                         / (size(x, 1) - 1)))])
    spread = function("F.spread", [real("x", None)], [real("y")], [real("m"), real("sd")], line=50, body=[
        assign((v("m"), v("sd")), call("F.stats", x)), assign(y, v("m") + 2 * v("sd"))])
    fact = function("F.fact", [integer("n")], [integer("f")], line=60, body=[
        if_((n <= 1, assign(v("f"), 1)), otherwise=[assign(v("f"), n * call("F.fact", n - 1))])])
    get = function("F.get", [real("x", None), integer("i")], [real("y")], line=70, body=[assign(y, x[v("i")])])
    check = function("F.check", [real("x")], [real("y")], line=80, body=[
        call_statement("assert", x < 2, "x = " + call("String", x, 3) + " is not below 2"),
        # level 2: AssertionLevel.warning, enumeration(error, warning)'s second literal
        call_statement("assert", x < 1.5, "x = " + call("String", x) + " exceeds 1.5", 2),
        assign(y, 2 * x)])
    idiv = function("F.idiv", [integer("a"), integer("b")], [integer("q")], line=90,
                    body=[assign(v("q"), call("div", v("a"), v("b")))])
    label = function("F.labelLength", [real("x")], [integer("n")], [string("s")], line=100, body=[
        assign(s, "x=" + call("String", x, 6, 0, True)),
        assign(s, s + "|" + call("String", 42, 5, False)),
        assign(n, 0),
        for_("c", rng(1, 40), if_((call("F.charAt", s, v("c")).eq(0), break_())), assign(n, n + 1))])
    # a String's length by an external C function of Include code (strlen), as a check of both
    char_at = function("F.charAt", [string("s"), integer("i")], [integer("c")], line=110,
                       external=_external("hx_test_char_at", "c", (v("s"), v("i")),
                                          '#include <string.h>\nstatic int hx_test_char_at(const char *s, int i) '
                                          '{ return i <= (int)strlen(s) ? (unsigned char)s[i - 1] : 0; }'))
    quit_ = function("F.stopAt", [real("t")], [real("y")], line=120, body=[
        if_((v("t") >= 0.5, terminate("t reached 0.5"))), assign(y, v("t"))])
    return [newton, sat, stats, spread, fact, get, check, idiv, label, char_at, quit_]


def _external(name, output, args, include="", libraries=(), include_dirs=(), library_dirs=()):
    from fmuexport import flat
    return flat.External("C", name, output, tuple(a.node for a in args), (include,) if include else (),
                         tuple(libraries), tuple(include_dirs), tuple(library_dirs))


@pytest.fixture(scope="module")
def scalar_fmu(tmp_path_factory):
    t = v("time")
    variables = [parameter("i", 2, "Integer"), parameter("b", 3, "Integer"), parameter("stop", 0, "Integer"),
                 parameter("c", 0.5)]
    outputs = {
        "sqrt": call("F.newtonSqrt", 2 + t),
        "sat": call("F.sat", 3 * t - 1, -0.5, 0.5),
        "mean": call("F.stats", arr(1.0, 2.0, t), **{"$output": 1}),
        "std": call("F.stats", arr(1.0, 2.0, t), **{"$output": 2}),
        "spread": call("F.spread", arr(1.0, 2.0, t)),
        "get": call("F.get", arr(10.0, 20.0, 30.0), v("i")),
        "check": call("F.check", v("c") * (1 + t)),
        "stopped": call("F.stopAt", if_expr(v("stop") > 0, t, 0.0)),
    }
    integers = {"fact": call("F.fact", 5), "quotient": call("F.idiv", 7, v("b")), "length": call("F.labelLength", t)}
    variables += [unknown(n) for n in outputs] + [unknown(n, "Integer") for n in integers]
    equations = [equal(v(n), e) for n, e in {**outputs, **integers}.items()]
    fc = flat_class("Scalars", variables, equations, _scalar_functions())
    return build_fmu(fc, tmp_path_factory.mktemp("scalars"))


def _expected(t, c=0.5, i=2, b=3):
    data = np.array([1.0, 2.0, t])
    return {"sqrt": np.sqrt(2 + t), "sat": min(max(3 * t - 1, -0.5), 0.5), "mean": data.mean(),
            "std": data.std(ddof=1), "spread": data.mean() + 2 * data.std(ddof=1), "get": [10.0, 20.0, 30.0][i - 1],
            "check": 2 * c * (1 + t), "fact": 120, "quotient": 7 // b,
            "length": len(f"x={t:.6g}" + "|" + "   42")}


@pytest.mark.parametrize("fmi_type", ["ModelExchange", "CoSimulation"])
def test_scalar_functions_several_outputs_loops_and_recursion(scalar_fmu, fmi_type):
    result = simulate_fmu(str(scalar_fmu), fmi_type=fmi_type, stop_time=0.4, output_interval=0.1,
                          start_values={"c": 0.4})
    for row in result:
        for name, want in _expected(row["time"], c=0.4).items():
            assert row[name] == pytest.approx(want, rel=1e-13, abs=1e-14), (name, row["time"])


def _run_to(fmu, kind, t_end, start=None, step=0.1):
    """An instance (ME: Euler steps of the framework's own evaluation; CS: doStep) run to t_end,
    or until a call fails; returns (instance, the FMI status error or None)."""
    from fmpy.fmi1 import FMICallException
    fmu_ = me_instance(fmu) if kind == "me" else cs_instance(fmu)
    try:
        fmu_.setupExperiment(startTime=0.0)
        for name, value in (start or {}).items():
            vr = fmu_.vr[name]
            variable = next(x for x in fmu_.model_description.modelVariables if x.name == name)
            (fmu_.setInteger if variable.type == "Integer" else fmu_.setReal)([vr], [value])
        fmu_.enterInitializationMode()
        fmu_.exitInitializationMode()
        t = 0.0
        if kind == "me":
            fmu_.enterContinuousTimeMode()
        while t < t_end - 1e-12:
            if kind == "me":
                t += step
                fmu_.setTime(t)
                fmu_.getReal([x.valueReference for x in fmu_.model_description.modelVariables
                              if x.type == "Real" and x.causality == "output"])
            else:
                fmu_.doStep(t, step)
                t += step
        return fmu_, None
    except FMICallException as error:
        return fmu_, error


@pytest.mark.parametrize("kind", ["me", "cs"])
def test_subscript_out_of_range_is_an_error_naming_function_variable_and_index(scalar_fmu, kind):
    fmu, error = _run_to(scalar_fmu, kind, 0.1, start={"i": 4})
    try:
        assert error is not None and "status 3 (error)" in str(error)
        text = "\n".join(fmu.messages)
        assert "function F.get (Funcs.mo:70): x[...]: subscript 4 is out of range 1..3" in text, text
    finally:
        remove(fmu)


@pytest.mark.parametrize("kind", ["me", "cs"])
def test_assert_in_a_function_is_an_error_with_its_message_and_the_value(scalar_fmu, kind):
    # c * (1 + t) reaches 1.5 at t = 0.5 (warnings from there) and 2 at t = 1 (the error)
    fmu, error = _run_to(scalar_fmu, kind, 1.5, start={"c": 1.0}, step=0.25)
    try:
        text = "\n".join(fmu.messages)
        assert error is not None, text
        assert "failed: x = 1.25 exceeds 1.5" not in text   # x < 1.5 holds
        for x in ("1.5", "1.75"):   # x < 1.5 fails at the warning level: logged, and the call goes on
            assert f"function F.check (Funcs.mo:80): assertion (warning level) failed: x = {x} exceeds 1.5" in text
        assert "function F.check (Funcs.mo:80): assertion failed: x = 2 is not below 2" in text, text
        # the instance stays in its Error state (values readable, no step taken)
        with pytest.raises(Exception, match="status 3"):
            fmu.setTime(1.25) if kind == "me" else fmu.doStep(1.0, 0.25)
    finally:
        remove(fmu)


def test_integer_division_by_zero_is_an_error_not_a_crash(scalar_fmu):
    fmu, error = _run_to(scalar_fmu, "cs", 0.1, start={"b": 0})
    try:
        assert error is not None
        assert "function F.idiv (Funcs.mo:90): div(): division by zero" in "\n".join(fmu.messages)
    finally:
        remove(fmu)


def test_terminate_in_a_function_stops_the_simulation(scalar_fmu):
    cs = simulate_fmu(str(scalar_fmu), fmi_type="CoSimulation", stop_time=1.0, output_interval=0.1,
                      start_values={"stop": 1})
    assert cs["time"][-1] == pytest.approx(0.5, abs=1e-9)
    me = simulate_fmu(str(scalar_fmu), fmi_type="ModelExchange", stop_time=1.0, output_interval=0.1,
                      start_values={"stop": 1})
    assert me["time"][-1] <= 0.5 + 0.1 + 1e-9


# -- sizes that differ, and what is refused ------------------------------------------------------

def test_a_size_mismatch_is_an_error_naming_the_function_and_the_sizes(tmp_path):
    # sizes only the run knows: ones(n) + ones(2), and an input declared a[2] given 3 elements
    grow = function("F.grow", [integer("n")], [real("y")], line=130,
                    body=[assign(v("y"), call("sum", call("ones", v("n")) + call("ones", 2)))])
    pair = function("F.pair", [real("a", 2)], [real("s")], line=140, body=[assign(v("s"), call("sum", v("a")))])
    fc = flat_class("Mismatch", [parameter("n", 2, "Integer"), parameter("three", 0, "Integer"), unknown("y"),
                                 unknown("s")],
                    [equal(v("y"), call("F.grow", v("n"))),
                     equal(v("s"), if_expr(v("three") > 0, call("F.pair", arr(1.0, 2.0, 3.0)),
                                           call("F.pair", arr(1.0, 2.0))))], [grow, pair])
    fmu = build_fmu(fc, tmp_path)
    result = simulate_fmu(str(fmu), stop_time=0.1)
    assert result["y"][-1] == 4.0 and result["s"][-1] == 3.0
    for start, message in (({"n": 3}, "function F.grow (Funcs.mo:130): the operands of +: size 3 of dimension 1 "
                                      "differs from 2"),
                           ({"three": 1}, "function F.pair (Funcs.mo:140): input a: size 3 of dimension 1 "
                                          "differs from 2")):
        slave, error = _run_to(fmu, "cs", 0.1, start=start)
        try:
            assert error is not None
            assert message in slave.messages, slave.messages
        finally:
            remove(slave)


def test_elementwise_sizes_known_when_compiling_are_checked_then(tmp_path):
    add = function("F.bad", [], [real("y", 2)], line=150, body=[assign(v("y"), arr(1.0, 2.0) + arr(1.0, 2.0, 3.0))])
    fc = flat_class("Bad", [unknown("y")], [equal(v("y"), call("F.bad", **{"$element": 1}))], [add])
    with pytest.raises(ExportError, match=r"function F\.bad \(Funcs\.mo:150\): the operands of \+: size 2 of "
                                          r"dimension 1 differs from 3"):
        build_fmu(fc, tmp_path)


def _external_builtin(name, output, args):
    from fmuexport import flat
    return flat.External("builtin", name, output, tuple(a.node for a in args))


def _refused(fn, call_):
    fc = flat_class("Refused", [unknown("y")], [equal(v("y"), call_)], [fn])
    from fmuexport.backend.fmu import generate
    from fmuexport.middle.causalization import model_of
    with pytest.raises(ExportError) as error:
        generate(model_of(fc), "Refused")
    return str(error.value)


@pytest.mark.parametrize("fn, call_, message", [
    (function("F.rec", [variable("c", "Complex")], [real("y")], line=200, body=[assign(v("y"), 1.0)]),
     call("F.rec", 1.0), "function F.rec (Funcs.mo:200): input c of type Complex (a record, or a class that is "
                         "no external object) is not supported by the exporter"),
    (function("F.name", [real("x")], [real("y")], line=210, body=[assign(v("y"), call("getInstanceName"))]),
     call("F.name", 1.0), "function F.name (Funcs.mo:210): the function getInstanceName() is not supported"),
    (function("F.cube", [real("x", None, None, None)], [real("y")], line=220,
              body=[assign(v("y"), call("sum", call("transpose", v("x"))))]),
     call("F.cube", arr(arr(arr(1.0)))), "function F.cube (Funcs.mo:220): transpose() of an array of 3 dimension(s) "
                                         "is not supported by the exporter"),
    (function("F.libm", [real("x")], [real("y")], line=230,
              external=_external_builtin("besselJ", "y", (v("x"),))),
     call("F.libm", 1.0), 'function F.libm (Funcs.mo:230): external "builtin" function besselJ() (not a C99 libm '
                         'function) is not supported'),
    (function("F.assignInput", [real("x")], [real("y")], line=240, body=[assign(v("x"), 1.0), assign(v("y"), 1.0)]),
     call("F.assignInput", 1.0), "function F.assignInput (Funcs.mo:240): an assignment to the input x"),
    (function("F.vec", [real("x", None)], [real("y")], line=250, body=[assign(v("y"), call("sum", v("x")))]),
     call("F.vec", v("time")), "argument x of F.vec() must be an array {...} of 1 dimension(s)"),
    (function("F.text", [string("s")], [real("y")], line=260, body=[assign(v("y"), 1.0)]),
     call("F.text", v("time")), "argument s of F.text(): a String that is not a literal"),
], ids=["record", "builtin", "3-D transpose", "not libm", "input assigned", "array argument", "String argument"])
def test_what_is_not_supported_is_refused_naming_construct_function_and_line(fn, call_, message):
    text = _refused(fn, call_)
    assert message in text, text



def test_the_arena_is_reused_and_every_allocation_given_back(tmp_path):
    """Temporaries of loops that break early, strings in slots: after the first steps no step
    asks the environment for memory, and freeing the instance gives every allocation back."""
    from tests.counting_allocator import counted_slave

    s, k, w = v("s"), v("k"), v("w")
    churn = function("F.churn", [integer("n"), real("t")], [real("s")], [integer("k"), real("w", None),
                                                                       string("label")], line=300, body=[
        assign(s, 0.0),
        for_("i", rng(1, v("n")),
             assign(k, 0),
             while_(True, assign(w, call("fill", 1.0, 100) * v("i") * v("t")), assign(k, k + 1),
                    assign(v("label"), v("label") + "."), if_((k > 3, break_()))),
             assign(s, s + call("sum", w)))])
    fc = flat_class("Churn", [unknown("y")], [equal(v("y"), call("F.churn", 5, v("time")))], [churn])
    fmu = build_fmu(fc, tmp_path)
    slave, live, made = counted_slave(fmu)
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    for j in range(10):
        slave.doStep(0.1 * j, 0.1)
    assert slave.getReal([0])[0] == pytest.approx(100 * 15 * 1.0, rel=1e-12)   # sum over i of 100 i t, t = 1
    counts = []
    for window in (range(10, 35), range(35, 60)):
        before = made[0]
        for j in window:
            slave.doStep(0.1 * j, 0.1)
        counts.append(made[0] - before)
    # per step only the String's slot, once per evaluation (two per step here): no arena growth
    assert counts[0] == counts[1] <= 2 * 25, counts
    slave.freeInstance()
    assert not live, f"{len(live)} allocations not freed"


def test_modelica_math_vectors_interpolate_as_written_in_the_msl(tmp_path):
    """Modelica.Math.Vectors.interpolate (MSL 4.1.0, Math/package.mo:497) in its flat form: while
    loops whose condition reads x[i] only while i < nx, a local and an output bound."""
    x, y, xi, i, nx = v("x"), v("y"), v("xi"), v("i"), v("nx")
    interpolate = function(
        "Modelica.Math.Vectors.interpolate", line=497,
        inputs=[real("x", None), real("y", size(x, 1)), real("xi"), integer("iLast", binding=1)],
        outputs=[real("yi"), integer("iNew", binding=1)],
        locals=[integer("i"), integer("nx", binding=size(x, 1)), real("x1"), real("x2"), real("y1"), real("y2")],
        body=[call_statement("assert", nx > 0, "The table vectors must have at least 1 entry."),
              if_((nx.eq(1), assign(v("yi"), y[1])), otherwise=[
                  assign(i, call("min", call("max", v("iLast"), 1), nx - 1)),
                  if_((xi >= x[i], while_((i < nx).and_(xi >= x[i]), assign(i, i + 1)), assign(i, i - 1)),
                      otherwise=[while_((i > 1).and_(xi < x[i]), assign(i, i - 1))]),
                  assign(v("x1"), x[i]), assign(v("x2"), x[i + 1]), assign(v("y1"), y[i]), assign(v("y2"), y[i + 1]),
                  call_statement("assert", v("x2") > v("x1"), "Abscissa table vector values must be increasing"),
                  assign(v("yi"), v("y1") + (v("y2") - v("y1")) * (xi - v("x1")) / (v("x2") - v("x1"))),
                  assign(v("iNew"), i)])])
    xs, ys = [0.0, 1.0, 2.5, 4.0], [1.0, -1.0, 2.0, 0.0]
    t = v("time")
    fc = flat_class("Interpolate", [unknown("yi"), unknown("iNew", "Integer")],
                    [equal(v("yi"), call("Modelica.Math.Vectors.interpolate", arr(*xs), arr(*ys), 4 * t, 2,
                                         **{"$output": 1})),
                     equal(v("iNew"), call("Modelica.Math.Vectors.interpolate", arr(*xs), arr(*ys), 4 * t, 2,
                                           **{"$output": 2}))], [interpolate])
    fmu = build_fmu(fc, tmp_path)
    for fmi_type in ("ModelExchange", "CoSimulation"):
        result = simulate_fmu(str(fmu), fmi_type=fmi_type, stop_time=0.99, output_interval=0.03)
        for row in result:
            u = 4 * row["time"]
            assert row["yi"] == pytest.approx(np.interp(u, xs, ys), rel=1e-14, abs=1e-14), u
            assert row["iNew"] == np.searchsorted(xs, u, side="right")
