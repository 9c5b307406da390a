"""Running a :class:`~fmuexport.flat.Function` at translation, where a value that fixes structure
is computed by one (``parameter Integer n = nRows(table)``, a check such as
``isValidTable(table)``, a String such as ``substring(VectorGroup, 1, 1)``).

Values are Python numbers, Booleans, strings and numpy arrays; expressions are evaluated with
Modelica's meaning (1-based subscripts, ranges including their end, ``/`` real division).  The
external functions of the MSL's string library that such computations use are run by their
Python equivalents; any other external function, a record, or an unknown construct raises
:class:`InterpreterError`, and the caller treats the value as unknown at translation.
"""

from __future__ import annotations

import math

import numpy as np
from modelica import ir

from fmuexport import flat
from fmuexport.frontend.evaluate import BUILTIN_MATH

__all__ = ["InterpreterError", "call_function"]

_MAX_STEPS = 1_000_000


class InterpreterError(Exception):
    """The function cannot be run at translation."""


class _Break(Exception):
    pass


class _Return(Exception):
    pass


def _substring(s: str, start: int, end: int) -> str:
    return s[start - 1:end]


#: C functions of ModelicaExternalC (ModelicaStrings.c) by what they compute.
_EXTERNAL = {
    "ModelicaStrings_substring": _substring,
    "ModelicaStrings_length": len,
    "ModelicaInternal_fullPathName": lambda name: __import__("os").path.abspath(name),
    "ModelicaStrings_compare": lambda a, b, case_sensitive: (
        1 + (a > b) - (a < b) if case_sensitive else 1 + (a.lower() > b.lower()) - (a.lower() < b.lower())),
}


#: Functions the tool provides at translation, by name (ModelicaServices' resource look-up).
NATIVE: dict[str, object] = {}


def call_function(function: flat.Function, args: list, functions: dict[str, flat.Function],
                  named: dict | None = None) -> object:
    """The first output of ``function(*args)`` (or the one ``$output``/``$element`` select)."""
    native = NATIVE.get(function.name)
    if native is not None:
        return native(*args)  # type: ignore[operator]
    env: dict[str, object] = {}
    inputs = function.inputs
    if len(args) != len(inputs):
        raise InterpreterError(f"{function.name}: {len(args)} arguments for {len(inputs)} inputs")
    for v, a in zip(inputs, args):
        env[v.name] = a
    state = _State(functions)
    if function.external is not None:
        return _external(function, env, state, named)
    for v in function.variables:
        if v.role == "input":
            continue
        if v.binding is not None:
            env[v.name] = state.value(v.binding, env)
        elif v.dims:
            dims = [int(state.value(d, env)) if d is not None else 0 for d in v.dims]
            env[v.name] = np.zeros(dims, dtype=float if v.type == "Real" else (bool if v.type == "Boolean" else int))
        else:
            env[v.name] = 0.0 if v.type == "Real" else (False if v.type == "Boolean" else ("" if v.type == "String"
                                                                                         else 0))
    try:
        state.run(function.body, env, function.name)
    except _Return:
        pass
    return _select(function, env, named)


def _select(function: flat.Function, env: dict, named: dict | None) -> object:
    outputs = function.outputs
    if not outputs:
        return None
    named = named or {}
    j = int(named.get(flat.OUTPUT, 1))
    k = int(named.get(flat.ELEMENT, 1))
    result = env[outputs[j - 1].name]
    if isinstance(result, np.ndarray):
        return result.flat[k - 1].item()
    return result


def _external(function: flat.Function, env: dict, state: _State, named) -> object:
    ext = function.external
    assert ext is not None
    implementation = _EXTERNAL.get(ext.function)
    if ext.language == "builtin" and ext.function in BUILTIN_MATH:
        implementation = BUILTIN_MATH[ext.function]
    if implementation is None:
        raise InterpreterError(f"the external function {ext.function} of {function.name}")
    args = [state.value(a, env) for a in ext.args]
    result = implementation(*args)
    if ext.output is not None:
        env[ext.output] = result
    return _select(function, env, named)


class _State:
    def __init__(self, functions: dict[str, flat.Function]) -> None:
        self.functions = functions
        self.steps = 0

    def tick(self, where: str) -> None:
        self.steps += 1
        if self.steps > _MAX_STEPS:
            raise InterpreterError(f"{where} runs too long to be evaluated at translation")

    # ---------------------------------------------------------------------------------------
    # statements

    def run(self, statements, env: dict, where: str) -> None:
        for s in statements:
            self.tick(where)
            if isinstance(s, flat.Assign):
                result = self.value(s.value, env, len(s.targets) if len(s.targets) > 1 else 0)
                if len(s.targets) == 1:
                    self.store(s.targets[0], result, env)
                else:
                    for t, r in zip(s.targets, result):  # type: ignore[arg-type]
                        if t is not None:
                            self.store(t, r, env)
            elif isinstance(s, flat.If):
                for condition, body in s.branches:
                    if self.value(condition, env):
                        self.run(body, env, where)
                        break
                else:
                    self.run(s.otherwise, env, where)
            elif isinstance(s, flat.For):
                values = self.value(s.range, env)
                for x in np.atleast_1d(values):
                    env[s.index] = x.item() if isinstance(x, np.generic) else x
                    try:
                        self.run(s.body, env, where)
                    except _Break:
                        break
            elif isinstance(s, flat.While):
                while self.value(s.condition, env):
                    self.tick(where)
                    try:
                        self.run(s.body, env, where)
                    except _Break:
                        break
            elif isinstance(s, flat.Break):
                raise _Break()
            elif isinstance(s, flat.Return):
                raise _Return()
            elif isinstance(s, flat.CallStatement):
                call = s.call
                if call.name == "assert":
                    if not self.value(call.args[0], env):
                        message = self.value(call.args[1], env) if len(call.args) > 1 else ""
                        raise InterpreterError(f"assertion failed: {message}")
                elif call.name in self.functions:
                    call_function(self.functions[call.name], [self.value(a, env) for a in call.args], self.functions)
                else:
                    raise InterpreterError(f"the call {call.name}() for its effect")
            elif isinstance(s, flat.Terminate):
                raise InterpreterError("terminate() at translation")
            else:
                raise InterpreterError(f"{type(s).__name__} at translation")

    def store(self, target: ir.Expr, result: object, env: dict) -> None:
        if isinstance(result, list):
            result = np.array(result)
        if isinstance(target, ir.Ref):
            env[target.name] = result.copy() if isinstance(result, np.ndarray) else result
            return
        if isinstance(target, ir.Subscript):
            base = env.get(target.base.name)
            if not isinstance(base, np.ndarray):
                raise InterpreterError(f"a subscripted assignment to {target.base.name}, not an array")
            index = tuple(self.index(i, env, base.shape[k]) for k, i in enumerate(target.indices))
            try:
                base[index] = result
            except (IndexError, ValueError) as error:
                raise InterpreterError(f"{target.base.name}: {error}") from None
            return
        raise InterpreterError("an assignment target")

    def index(self, i: ir.Expr, env: dict, size: int):
        if isinstance(i, ir.Colon):
            return slice(None)
        v = self.value(i, env)
        if isinstance(v, np.ndarray):
            return [int(x) - 1 for x in v.flat]
        k = int(v)
        if not 1 <= k <= size:
            raise InterpreterError(f"subscript {k} out of range 1:{size}")
        return k - 1

    # ---------------------------------------------------------------------------------------
    # expressions

    def value(self, node: ir.Expr, env: dict, outputs: int = 0) -> object:  # noqa: C901 -- one case per node
        go = lambda n: self.value(n, env)  # noqa: E731
        match node:
            case ir.RealLiteral(value=v) | ir.IntLiteral(value=v) | ir.BoolLiteral(value=v) | ir.StringLiteral(value=v):
                return v
            case ir.Ref(name=name):
                if name not in env:
                    raise InterpreterError(f"{name} has no value")
                return env[name]
            case ir.Subscript(base=base, indices=indices):
                array = go(base)
                if not isinstance(array, np.ndarray):
                    raise InterpreterError(f"{base.name} is not an array")
                index = tuple(self.index(i, env, array.shape[k]) for k, i in enumerate(indices))
                result = array[index]
                return result.item() if isinstance(result, np.generic) else result
            case ir.Unary(op="-", operand=o):
                return -go(o)
            case ir.Unary(op="+", operand=o):
                return go(o)
            case ir.Unary(op="not", operand=o):
                return not go(o)
            case ir.Binary(op="and", lhs=lhs, rhs=rhs):
                return bool(go(lhs)) and bool(go(rhs))
            case ir.Binary(op="or", lhs=lhs, rhs=rhs):
                return bool(go(lhs)) or bool(go(rhs))
            case ir.Binary(op=op, lhs=lhs, rhs=rhs):
                return _binary(op, go(lhs), go(rhs))
            case ir.IfExpr(condition=c, then=t, otherwise=o):
                return go(t) if go(c) else go(o)
            case ir.Range(start=start, stop=stop, step=step):
                a, b = go(start), go(stop)
                s = 1 if step is None else go(step)
                if all(isinstance(x, (int, np.integer)) and not isinstance(x, bool) for x in (a, b, s)):
                    return np.arange(a, b + (1 if s > 0 else -1), s)
                n = int(math.floor((b - a) / s + 1e-10)) + 1
                return np.array([a + k * s for k in range(max(n, 0))], dtype=float)
            case ir.Array(elements=elements):
                return np.array([go(e) for e in elements])
            case ir.Matrix(rows=rows):
                return np.vstack([np.hstack([np.atleast_2d(go(e)) for e in row]) for row in rows])
            case ir.Call():
                return self.call(node, env, outputs)
        raise InterpreterError(f"cannot evaluate {type(node).__name__}")

    def call(self, node: ir.Call, env: dict, outputs: int) -> object:
        name, args = node.name, node.args
        if name in self.functions:
            function = self.functions[name]
            values = [self.value(a, env) for a in args]
            if outputs:
                result_env = _run_for_outputs(function, values, self.functions)
                return tuple(result_env[v.name] for v in function.outputs[:outputs])
            return call_function(function, values, self.functions, dict((k, v.value) for k, v in node.named))
        values = [self.value(a, env) for a in args]
        if name in ("noEvent", "smooth", "homotopy", "pure"):
            return values[1] if name == "smooth" else values[0]
        if name == "size":
            shape = np.shape(values[0])
            return int(shape[int(values[1]) - 1]) if len(values) > 1 else np.array(shape)
        if name == "ndims":
            return np.ndim(values[0])
        if name in ("zeros", "ones"):
            return (np.zeros if name == "zeros" else np.ones)([int(v) for v in values])
        if name == "fill":
            return np.full([int(v) for v in values[1:]], values[0])
        if name == "sum":
            return np.sum(values[0]).item()
        if name == "product":
            return np.prod(values[0]).item()
        if name in ("min", "max") and len(values) == 1:
            return (np.min if name == "min" else np.max)(values[0]).item()
        if name == "abs" and isinstance(values[0], np.ndarray):
            return np.abs(values[0])
        if name == "String":
            v = values[0]
            if isinstance(v, bool):
                return "true" if v else "false"
            return f"{v:.6g}" if isinstance(v, float) else str(v)
        if name == "Integer":
            return int(values[0])
        if name == "identity":
            return np.eye(int(values[0]))
        if name == "transpose":
            return np.transpose(values[0])
        if name == "vector":
            return np.ravel(values[0])
        if name == "scalar":
            return np.ravel(values[0])[0].item()
        if name == "cat":
            return np.concatenate([np.asarray(v) for v in values[1:]], axis=int(values[0]) - 1)
        if name == "linspace":
            return np.linspace(values[0], values[1], int(values[2]))
        if name in BUILTIN_MATH:
            try:
                if any(isinstance(v, np.ndarray) for v in values):
                    return np.vectorize(BUILTIN_MATH[name])(*values)
                return BUILTIN_MATH[name](*values)
            except (ValueError, OverflowError, ZeroDivisionError, TypeError) as error:
                raise InterpreterError(f"{name}: {error}") from None
        raise InterpreterError(f"the function {name} at translation")


def _run_for_outputs(function: flat.Function, args: list, functions) -> dict:
    """Every variable after running ``function`` (for multiple-output assignments)."""
    env: dict[str, object] = dict(zip((v.name for v in function.inputs), args))
    state = _State(functions)
    if function.external is not None:
        _external(function, env, state, None)
        return env
    for v in function.variables:
        if v.role == "input":
            continue
        if v.binding is not None:
            env[v.name] = state.value(v.binding, env)
        elif v.dims:
            env[v.name] = np.zeros([int(state.value(d, env)) if d is not None else 0 for d in v.dims])
        else:
            env[v.name] = 0.0 if v.type == "Real" else (False if v.type == "Boolean" else 0)
    try:
        state.run(function.body, env, function.name)
    except _Return:
        pass
    return env


def _binary(op: str, a: object, b: object) -> object:
    try:
        if op == "+":
            return a + b  # type: ignore[operator]
        if op == "-":
            return a - b  # type: ignore[operator]
        if op == "*":
            if isinstance(a, np.ndarray) and isinstance(b, np.ndarray):
                return a @ b if not (a.ndim == 1 and b.ndim == 1) else float(a @ b)
            return a * b  # type: ignore[operator]
        if op == ".*":
            return np.multiply(a, b)
        if op in ("/", "./"):
            return np.divide(a, b) if isinstance(a, np.ndarray) or isinstance(b, np.ndarray) else a / b  # type: ignore[operator]
        if op in ("^", ".^"):
            return np.power(a, b) if isinstance(a, np.ndarray) else float(a) ** b  # type: ignore[arg-type]
        comparisons = {"==": lambda x, y: x == y, "<>": lambda x, y: x != y, "<": lambda x, y: x < y,
                       "<=": lambda x, y: x <= y, ">": lambda x, y: x > y, ">=": lambda x, y: x >= y}
        if op in comparisons:
            return bool(comparisons[op](a, b))
    except ZeroDivisionError:
        raise InterpreterError("division by zero") from None
    except (TypeError, ValueError) as error:
        raise InterpreterError(str(error)) from None
    raise InterpreterError(f"the operator {op}")
