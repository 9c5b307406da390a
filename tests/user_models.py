"""Expected answers of the user-model collection in tests/models/UserModels.

Every entry: the class, the feature it stands for (the issue 14 list), the
variables to check at which times and their exact values (analytic, or scipy at
rtol 1e-12 where there is no closed form), the tolerance (absolute + relative:
``|got - want| <= tol * (1 + |want|)``), and optionally start values to set
before the run (a parameter changed from outside must change the answer).

Nothing here imports the exporter or any front end: this is the reference the
front ends are measured against (tests/measure_frontends.py) and tested
against (tests/test_user_models.py).
"""

from __future__ import annotations

import math
import shutil
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
USER_MODELS = ROOT / "tests" / "models" / "UserModels"

#: smooth models: both RK4 at 1 ms (CS) and CVode (ME) are far more accurate than this
SMOOTH = 1e-5
#: models with events: CS steps of 1 ms without event location may land one step late
EVENT = 3e-3


@dataclass(frozen=True)
class Case:
    model: str  # class name inside UserModels
    feature: str
    expected: dict[str, dict[float, float]]  # variable -> {time: value}
    stop: float = 1.0
    tol: float = SMOOTH
    start_values: dict[str, float] = field(default_factory=dict)
    events: bool = False  # the model needs event handling (when, relations on states, time events)

    @property
    def id(self) -> str:
        if not self.start_values:
            return self.model
        return self.model + "[" + ",".join(f"{k}={v:g}" for k, v in self.start_values.items()) + "]"

    @property
    def class_name(self) -> str:
        return f"UserModels.{self.model}"


def _at(times, f) -> dict[float, float]:
    return {t: float(f(t)) for t in times}


# ---------------------------------------------------------------------------------------------
# answers without a closed form, computed with scipy at tight tolerance (cached: import is cheap)


@cache
def _nonlinear_y(t: float) -> float:
    from scipy.optimize import brentq

    return brentq(lambda y: y + math.exp(y) - (1 + t), -5, 5, xtol=1e-15)


@cache
def _cubic_root(t: float) -> float:
    """The real root of y + y^3 = 1 + t."""
    from scipy.optimize import brentq

    return brentq(lambda y: y + y ** 3 - (1 + t), -5, 5, xtol=1e-15)


@cache
def _pendulum(t: float, phi0: float = 0.5) -> tuple[float, float]:
    import numpy as np
    from scipy.integrate import solve_ivp

    L, g = 1.0, 9.81
    sol = solve_ivp(lambda _, s: [s[1], -g / L * np.sin(s[0])], (0, t), [phi0, 0.0],
                    method="DOP853", rtol=1e-12, atol=1e-14)
    phi = sol.y[0, -1]
    return L * math.sin(phi), -L * math.cos(phi)


def _ball(t: float, h0=1.0, e=0.8, g=9.81) -> tuple[float, float, int]:
    """Height, velocity and bounce count of the bouncing ball (closed form, any number of bounces)."""
    t_hit = math.sqrt(2 * h0 / g)
    if t < t_hit:
        return h0 - g * t * t / 2, -g * t, 0
    v, t0, n = e * g * t_hit, t_hit, 1
    while t > t0 + 2 * v / g:
        t0, v, n = t0 + 2 * v / g, e * v, n + 1
    s = t - t0
    return v * s - g * s * s / 2, v - g * s, n


def _thermostat(t: float) -> tuple[float, bool]:
    T, on, now = 20.0, True, 0.0
    while True:
        dt = (22 - T) if on else (T - 18)
        if now + dt >= t:
            return (T + (t - now)) if on else (T - (t - now)), on
        now += dt
        T, on = (22.0, False) if on else (18.0, True)


def _samples(t: float, Ts=0.25) -> list[float]:
    """The sample instants of sample(0, Ts) up to t (i = 0 included, MLS 16.5.2/3.7.5)."""
    return [i * Ts for i in range(int(math.floor(t / Ts + 1e-9)) + 1)]


def _chain(t: float) -> float:
    # lag1: x1 = 2 (1 - e^-2t); gain 3; lag2: x2' = 3 x1 - x2 -> x2 = 6 - 12 e^-t + 6 e^-2t
    return 6 - 12 * math.exp(-t) + 6 * math.exp(-2 * t) - 2


T3 = (0.25, 0.5, 1.0)

CASES: list[Case] = [
    Case("MatrixODE", "matrix equation der(x) = A*x, matrix literal [0, w; -w, 0]",
         {"x[1]": _at((0.5, 1, 2), lambda t: math.cos(2 * t)),
          "x[2]": _at((0.5, 1, 2), lambda t: -math.sin(2 * t))}, stop=2),
    Case("MatrixParameterModifier", "matrix/array parameters of a component modified from outside",
         {"sys.x[1]": _at((0.5, 1, 2), lambda t: math.exp(-t)),
          "sys.x[2]": _at((0.5, 1, 2), lambda t: 3 * math.exp(-2 * t)),
          "y": _at((0.5, 1, 2), lambda t: math.exp(-t) + 3 * math.exp(-2 * t))}, stop=2),
    Case("SlicesAndEnd", "slices A[:, 2], ranges xs[2:3] and end in subscripts",
         {"c[1]": _at(T3, lambda t: 2.0), "c[2]": _at(T3, lambda t: 5.0),
          "z": _at(T3, lambda t: 3 * t), "y": _at(T3, lambda t: 14 + 18 * t)}),
    Case("EndSubscript", "end in subscripts of parameter arrays and of a state vector",
         {"y": _at(T3, lambda t: 9.0), "z": _at(T3, lambda t: 3 * math.exp(-t)),
          "x[1]": _at(T3, lambda t: math.exp(-t))}),
    Case("ArrayReductions", "array built-ins sum fill zeros ones identity transpose diagonal ndims size",
         {"x[2]": _at(T3, lambda t: t), "s1": _at(T3, lambda t: 6.0),
          "s2": _at(T3, lambda t: 6 * t), "s3": _at(T3, lambda t: 35.0)}),
    Case("VectorAlgebra", "array built-ins cross skew outerProduct cat, scalar and element-wise products",
         {"c[1]": _at(T3, lambda t: 3 * t - 2), "c[2]": _at(T3, lambda t: -3.0),
          "d[1]": _at(T3, lambda t: 3 * t - 2), "d[3]": _at(T3, lambda t: 1.0),
          "P[2,3]": _at(T3, lambda t: 3 * t), "q[2]": _at(T3, lambda t: t),
          "q[6]": _at(T3, lambda t: 3.0), "e": _at(T3, lambda t: t + 6), "f[3]": _at(T3, lambda t: 6.0)}),
    Case("ForEquations", "for equations over an array of states",
         {f"x[{i}]": _at(T3, lambda t, i=i: math.exp(-i * t)) for i in range(1, 5)}
         | {"total": _at(T3, lambda t: sum(math.exp(-i * t) for i in range(1, 5)))}),
    Case("ComponentArray", "component arrays lag[3](T = {...}), lag[i].y, lag[end].y",
         {f"y[{i}]": _at((0.5, 1, 2), lambda t, T=T: 1 - math.exp(-t / T))
          for i, T in ((1, 1), (2, 2), (3, 4))}
         | {"ylast": _at((0.5, 1, 2), lambda t: 1 - math.exp(-t / 4))}, stop=2),
    Case("ConnectChain", "connect() of a chain of blocks (RealInput/RealOutput connectors)",
         {"y": _at((0.5, 1, 2), _chain), "lag1.y": _at((0.5, 1, 2), lambda t: 2 * (1 - math.exp(-2 * t)))},
         stop=2),
    Case("FunctionForLoop", "function with a for loop over an unsized array input (Horner)",
         {"y": _at(T3, lambda t: 1 - 2 * t + 3 * t * t)}),
    Case("FunctionWhileBreak", "function with while, break, if and return (Newton sqrt)",
         {"y": _at(T3, lambda t: math.sqrt(1 + t))}),
    Case("FunctionMultipleOutputs", "function with two outputs: (r, phi) = polar(x, y)",
         {"r": _at(T3, lambda t: math.hypot(math.cos(t), 2 * math.sin(t))),
          "phi": _at(T3, lambda t: math.atan2(2 * math.sin(t), math.cos(t)))}),
    Case("FunctionIfReturn", "function with if/elseif and early return, in a derivative",
         {"x": _at((0.25, 0.5, 0.75, 1.0), lambda t: t * t if t <= 0.5 else 0.25 + (t - 0.5))}),
    Case("ArrayFunction", "function with an unsized array input and an array output sized by size()",
         {f"u[{i}]": _at(T3, lambda t, i=i: [1, 2, 2 + t][i - 1] / math.sqrt(5 + (2 + t) ** 2))
          for i in (1, 2, 3)}),
    Case("FunctionConstantSize", "a function's input sized by a protected constant of the function",
         {"y": _at(T3, lambda t: 2 / 3 * (1 + 4 + 3 * t))}),
    Case("AlgorithmSection", "algorithm section in a model with a for loop",
         {"s": _at(T3, lambda t: 15 * t), "x": _at(T3, lambda t: 7.5 * t * t)}),
    Case("ExternalCFunction", "external \"C\" function with an Include annotation",
         {"y": _at(T3, lambda t: 2 * t ** 3 + t)}),
    Case("ExternalCNoInclude", "external \"C\" functions of the C library without an Include annotation",
         {"y": _at(T3, math.sin), "h": _at(T3, lambda t: 5 * t)}),
    Case("StateDerivativeAlias", "a variable both minus a state and its derivative: no alias of its own derivative",
         {"y": _at(T3, lambda t: math.exp(-t)), "w": _at(T3, lambda t: -math.exp(-t))}),
    Case("ExternalDefaultCall", "external \"C\" functions without an explicit call: arrays with their sizes",
         {"s": _at(T3, lambda t: 14 * t), "z[1]": _at(T3, lambda t: 3 * t), "z[2]": _at(T3, lambda t: 3.0)}),
    Case("FunctionAssertLevel", "assert(..., AssertionLevel.warning) in a function: a warning, the run goes on",
         {"y": _at(T3, lambda t: t)}),
    Case("FunctionLoopImplicit", "a function with a for loop in an equation solved for its argument",
         {"y": _at(T3, _cubic_root)}),
    Case("AlgorithmWhile", "a while loop in a model's algorithm section",
         {"r": _at(T3, lambda t: math.sqrt(2 + t)),
          "x": _at(T3, lambda t: 2 / 3 * ((2 + t) ** 1.5 - 2 ** 1.5))}),
    Case("IntegerArraySize", "an Integer parameter fixing array sizes, a for loop and a reduction",
         {"s": _at(T3, lambda t: 10 * t), "w[3]": _at(T3, lambda t: math.exp(-3 * t))}),
    Case("RecordParameter", "record parameter with modifiers, fields in equations",
         {"u": _at(T3, lambda t: 2 * (1 - 0.5 * t) + 0.5 * (t - 0.25 * t * t))}),
    Case("NestedRecord", "nested record parameter vehicle(body(m = 2, x0 = 1), d = 4)",
         {"x": _at(T3, lambda t: math.exp(-2 * t))}),
    Case("RedeclareComponent", "redeclare of a replaceable component (Linear -> Square)",
         {"z": _at(T3, lambda t: 3 * (1 + t) ** 2)}),
    Case("RedeclareClass", "redeclare model G = Square(c = 5) of a replaceable class",
         {"z": _at(T3, lambda t: 20.0)}),
    Case("IntegerParameter", "Integer parameter used as a subscript (default k = 2)",
         {"x": _at(T3, lambda t: math.exp(-2 * t))}),
    # k is structural (it picks an element at translation): setting it from outside must be
    # refused by the FMU and by fmpy; its k = 3 answer comes from a modifier, at translation
    Case("IntegerParameter", "Integer parameter used as a subscript, set to k = 3 from outside",
         {"x": _at(T3, lambda t: math.exp(-3 * t))}, start_values={"k": 3}),
    Case("IntegerParameterModified", "structural Integer parameter modified to k = 3 (extends ...(k = 3))",
         {"x": _at(T3, lambda t: math.exp(-3 * t)), "k": _at(T3, lambda t: 3.0)}),
    Case("BooleanEnumParameter", "Boolean and enumeration parameters choosing the dynamics",
         {"x": _at(T3, lambda t: math.exp(-3 * t)), "y": _at(T3, lambda t: math.exp(-3 * t) + 1)}),
    Case("BooleanEnumParameter", "Boolean parameter set to false from outside",
         {"y": _at(T3, lambda t: math.exp(-3 * t))}, start_values={"useOffset": False}),
    Case("InitialSteadyState", "initial equation der(x) = 0 (steady start)",
         {"x": _at((0.0, 0.5, 1.0), lambda t: t + 1 + math.exp(-t))}),
    Case("HomotopyInitialization", "homotopy(actual, simplified) in an implicit equation with several "
         "solutions: the initialization continues from the simplified one (MLS 3.7.4.4)",
         {"y": _at(T3, lambda t: -15.0), "x": _at(T3, lambda t: -15.0 * t)}),
    Case("FixedFalseParameter", "parameter Real k(fixed = false) from an initial equation",
         {"x": _at(T3, lambda t: 2 * math.exp(-3 * t))}),
    Case("InitialFunctionParameters", "fixed = false parameters from functions returning arrays, a steady start",
         {"x[1]": _at(T3, lambda t: 1 + 1.5 * t - 3 * (1 - math.exp(-0.5 * t))),
          "x[2]": _at(T3, lambda t: 1 + 1.5 * t - 1.5 * (1 - math.exp(-t))),
          "r[2]": _at(T3, lambda t: 1.0), "s": _at(T3, lambda t: 1.5)}),
    Case("InitialImpureOrder", "impure functions in initial equations: once each, in the order of the data",
         {"v": _at(T3, lambda t: 10.0), "id": _at(T3, lambda t: 1.0), "k": _at(T3, lambda t: 1.0),
          "x": _at(T3, lambda t: 10 * t)}),
    Case("LinearLoop", "linear algebraic loop of two unknowns",
         {"a": _at(T3, lambda t: (3 * t + 2) / 5), "b": _at(T3, lambda t: (6 * t - 1) / 5),
          "z": _at(T3, lambda t: (1.5 * t * t + 2 * t) / 5)}),
    Case("NonlinearLoop", "nonlinear implicit equation and a nonlinear 2x2 loop",
         {"y": _at(T3, _nonlinear_y),
          "q": _at(T3, lambda t: (-1 + math.sqrt(1 + 4 * (2 + t))) / 2),
          "p": _at(T3, lambda t: (1 + math.sqrt(1 + 4 * (2 + t))) / 2)}),
    Case("Delay", "delay(u, 0.5, 1.0) of a time signal",
         {"y": _at((0.25, 0.75, 1.0, 2.0), lambda t: math.sin(max(t - 0.5, 0.0)))}, stop=2, tol=1e-4),
    Case("ConstantsAndMath", "Constants.pi / Constants.e and Math.sin / Math.asinh declared locally",
         {"x": _at(T3, lambda t: math.e * (1 - math.cos(math.pi * t))),
          "y": _at(T3, lambda t: math.asinh(math.sin(math.pi * t)))}),
    Case("StateEvent", "state event: der(x) = if x < 1 then 1 else 0.1",
         {"x": _at((0.5, 1.5, 2.0), lambda t: t if t <= 1 else 1 + 0.1 * (t - 1))}, stop=2,
         tol=EVENT, events=True),
    Case("BouncingBall", "when h < 0 then reinit(v, -e*pre(v)); Integer counter",
         {"h": _at((0.3, 0.6, 1.0), lambda t: _ball(t)[0]), "v": _at((0.3, 0.6, 1.0), lambda t: _ball(t)[1]),
          "bounces": _at((0.3, 1.0), lambda t: _ball(t)[2])}, tol=EVENT, events=True),
    Case("Thermostat", "hysteresis with when / elsewhen on a Boolean",
         {"T": _at((1, 5, 8, 11), lambda t: _thermostat(t)[0]),
          "on": _at((1, 5, 8, 11), lambda t: float(_thermostat(t)[1]))}, stop=12, tol=EVENT, events=True),
    Case("SampleTrigger", "a sample() stored in a Boolean and used as a when-condition: every instant counts",
         {"iTick": {0.25: 5.0, 0.5: 10.0, 1.0: 20.0}, "buf[3]": {0.5: 0.14, 1.0: 0.14},
          "buf[10]": {0.25: 0.0, 1.0: 0.49}}, tol=EVENT, events=True),
    Case("SampledIntegrator", "when sample(0, Ts): discrete Real and Integer with pre()",
         {"xd": _at((0.1, 0.6, 1.1), lambda t: sum(0.25 * s for s in _samples(t))),
          "ticks": _at((0.1, 0.6, 1.1), lambda t: len(_samples(t)))}, stop=1.1, tol=EVENT, events=True),
    Case("EdgeAndChange", "edge() and change() of Boolean time relations",
         {"tOn": _at((0.4, 1.0), lambda t: 0.5 if t > 0.5 else -1.0),
          "n": _at((0.2, 0.4, 1.0), lambda t: (t > 0.3) + (t > 0.7))}, tol=EVENT, events=True),
    Case("InitialWhen", "when initial() then x0 = 2 x",
         {"x0": _at((0.5, 1.0), lambda t: 6.0), "x": _at(T3, lambda t: 3 * math.exp(-2 * t))},
         tol=EVENT, events=True),
    Case("TimeIfEquation", "if-equation on time (a time event at 0.5)",
         {"x": _at((0.25, 0.75, 1.0), lambda t: t if t <= 0.5 else 0.5 - 2 * (t - 0.5))},
         tol=EVENT, events=True),
    Case("AdaptorFunctions", "index reduction through derivative annotations (order 2, noDerivative) of functions "
         "inlined after it, as Blocks.Interfaces.Adaptors; a branch an Evaluate=true parameter rules out",
         {"z": _at(T3, lambda t: math.exp(-t / 2)), "q": _at(T3, lambda t: -math.exp(-t / 2)),
          "s": _at(T3, lambda t: math.exp(-t / 2)), "v": _at(T3, lambda t: -0.5 * math.exp(-t / 2)),
          "F": _at(T3, lambda t: 0.75 * math.exp(-t / 2)), "w": _at(T3, lambda t: 0.0)}),
    Case("Pendulum", "index-3 pendulum (index reduction, dummy derivatives: the states (x, vx) for the swing)",
         {"x": _at((0.5, 1.0), lambda t: _pendulum(t)[0]), "y": _at((0.5, 1.0), lambda t: _pendulum(t)[1])},
         tol=1e-4),
    Case("PendulumLargeSwing", "index-3 pendulum at 74 degrees (dynamic state selection: (x, vx), then (y, vy), ...)",
         {"x": _at((0.5, 1.0, 1.5, 2.0), lambda t: _pendulum(t, 1.3)[0]),
          "y": _at((0.5, 1.0, 1.5, 2.0), lambda t: _pendulum(t, 1.3)[1])}, stop=2, tol=1e-4, events=True),
]


def models() -> list[str]:
    """The distinct classes of the collection, in table order."""
    return list(dict.fromkeys(c.model for c in CASES))


def check(case: Case, value_at) -> list[str]:
    """The mismatches of ``value_at(variable, time) -> float`` against ``case``; [] when all match."""
    problems = []
    for name, points in case.expected.items():
        for t, want in points.items():
            got = value_at(name, t)
            if got is None or not math.isfinite(got) or abs(got - want) > case.tol * (1 + abs(want)):
                problems.append(f"{name}({t:g}) = {got!r}, expected {want:.10g}")
    return problems


def chain_package(root, n: int):
    """The collection's Blocks and a class ``UserModels.C<n>``, alone in a package."""
    package = root / f"chain{n}" / "UserModels"
    if package.exists():
        return package.parent
    package.mkdir(parents=True)
    shutil.copytree(USER_MODELS / "Blocks", package / "Blocks")
    lines = ["within UserModels;", f"model C{n} \"{n} lags in a chain\"",
             "  Blocks.Constant step(k = 1);"]
    lines += [f"  Blocks.Lag lag{i}(T = 1);" for i in range(1, n + 1)]
    lines += ["  Blocks.RealOutput y;", "equation", "  connect(step.y, lag1.u);"]
    lines += [f"  connect(lag{i}.y, lag{i + 1}.u);" for i in range(1, n)]
    lines += [f"  connect(lag{n}.y, y);", f"end C{n};"]
    (package / f"C{n}.mo").write_text("\n".join(lines) + "\n")
    (package / "package.mo").write_text("package UserModels\nend UserModels;\n")
    (package / "package.order").write_text(f"Blocks\nC{n}\n")
    return package
