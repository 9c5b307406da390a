"""Running a :class:`~fmuexport.flat.Function` at translation, where a value that fixes structure
is computed by one (``parameter Integer n = size(table, 1)`` is not, ``n = nRows(table)`` is).

Values are Python numbers, Booleans, strings and numpy arrays.  What the interpreter cannot run
(external functions, record values) raises :class:`InterpreterError`, and the caller treats the
value as unknown at translation.
"""

from __future__ import annotations

import numpy as np
from modelica import ir

from fmuexport import flat
from fmuexport.frontend.evaluate import BUILTIN_MATH, EvaluationFailed, NotConstant, evaluate

__all__ = ["InterpreterError", "call_function"]

_MAX_STEPS = 1_000_000


class InterpreterError(Exception):
    """The function cannot be run at translation."""


class _Break(Exception):
    pass


class _Return(Exception):
    pass


def call_function(function: flat.Function, args: list, functions: dict[str, flat.Function],
                  named: dict | None = None) -> object:
    """The first output of ``function(*args)`` (or the selected one, with ``$output``/``$element``)."""
    if function.external is not None:
        raise InterpreterError(f"{function.name} is external")
    env: dict[str, object] = {}
    inputs = function.inputs
    if len(args) != len(inputs):
        raise InterpreterError(f"{function.name}: {len(args)} arguments for {len(inputs)} inputs")
    for v, a in zip(inputs, args):
        env[v.name] = a
    steps = [0]

    def value(node: ir.Expr) -> object:
        return _eval(node, env, functions)

    for v in function.variables:
        if v.role == "input":
            continue
        if v.binding is not None:
            env[v.name] = value(v.binding)
        elif v.dims:
            dims = [int(value(d)) if d is not None else 0 for d in v.dims]
            env[v.name] = np.zeros(dims, dtype=float if v.type == "Real" else int)
        else:
            env[v.name] = 0.0 if v.type == "Real" else (False if v.type == "Boolean" else 0)

    def run(statements) -> None:
        for s in statements:
            steps[0] += 1
            if steps[0] > _MAX_STEPS:
                raise InterpreterError(f"{function.name} runs too long to be evaluated at translation")
            if isinstance(s, flat.Assign):
                result = value(s.value)
                targets = s.targets
                if len(targets) == 1:
                    _store(targets[0], result, env, functions)
                else:
                    if not isinstance(result, tuple):
                        raise InterpreterError("a multiple assignment from a single value")
                    for t, r in zip(targets, result):
                        if t is not None:
                            _store(t, r, env, functions)
            elif isinstance(s, flat.If):
                for condition, body in s.branches:
                    if value(condition):
                        run(body)
                        break
                else:
                    run(s.otherwise)
            elif isinstance(s, flat.For):
                r = value(s.range)
                for x in (r if isinstance(r, (list, np.ndarray)) else [r]):
                    env[s.index] = x.item() if isinstance(x, np.generic) else x
                    try:
                        run(s.body)
                    except _Break:
                        break
            elif isinstance(s, flat.While):
                while value(s.condition):
                    steps[0] += 1
                    if steps[0] > _MAX_STEPS:
                        raise InterpreterError(f"{function.name} runs too long to be evaluated at translation")
                    try:
                        run(s.body)
                    except _Break:
                        break
            elif isinstance(s, flat.Break):
                raise _Break()
            elif isinstance(s, flat.Return):
                raise _Return()
            elif isinstance(s, flat.CallStatement):
                if s.call.name == "assert":
                    if not value(s.call.args[0]):
                        raise InterpreterError(f"assertion failed in {function.name}")
                else:
                    raise InterpreterError(f"the call {s.call.name}() for its effect")
            else:
                raise InterpreterError(f"{type(s).__name__} at translation")

    try:
        run(function.body)
    except _Return:
        pass
    outputs = function.outputs
    if not outputs:
        raise InterpreterError(f"{function.name} has no output")
    named = named or {}
    j = named.get(flat.OUTPUT, 1)
    k = named.get(flat.ELEMENT, 1)
    result = env[outputs[int(j) - 1].name]
    if isinstance(result, np.ndarray):
        return result.flat[int(k) - 1].item()
    return result


def _store(target: ir.Expr, result: object, env: dict, functions) -> None:
    if isinstance(target, ir.Ref):
        env[target.name] = np.array(result) if isinstance(result, list) else result
        return
    if isinstance(target, ir.Subscript):
        base = env.get(target.base.name)
        if not isinstance(base, np.ndarray):
            raise InterpreterError(f"subscripted assignment to {target.base.name}, not an array")
        index = tuple(_index(i, env, functions, base.shape[k]) for k, i in enumerate(target.indices))
        base[index] = result
        return
    raise InterpreterError("an assignment target")


def _index(i: ir.Expr, env, functions, size: int):
    if isinstance(i, ir.Colon):
        return slice(None)
    v = _eval(i, env, functions)
    if isinstance(v, np.ndarray):
        return [int(x) - 1 for x in v]
    return int(v) - 1


def _eval(node: ir.Expr, env: dict, functions: dict[str, flat.Function]) -> object:
    match node:
        case ir.Ref(name=name) if name in env:
            return env[name]
        case ir.Subscript(base=base, indices=indices):
            array = _eval(base, env, functions)
            if not isinstance(array, np.ndarray):
                raise InterpreterError(f"{base.name} is not an array")
            index = tuple(_index(i, env, functions, array.shape[k]) for k, i in enumerate(indices))
            result = array[index]
            return result.item() if isinstance(result, np.generic) else result
        case ir.Range(start=start, stop=stop, step=step):
            a, b = _eval(start, env, functions), _eval(stop, env, functions)
            s = 1 if step is None else _eval(step, env, functions)
            if all(isinstance(x, int) for x in (a, b, s)):
                return np.arange(a, b + (1 if s > 0 else -1), s)
            n = int(np.floor((b - a) / s + 1e-10)) + 1
            return np.array([a + k * s for k in range(max(n, 0))])
        case ir.Array(elements=elements):
            return np.array([_eval(e, env, functions) for e in elements])
        case ir.Call(name="size", args=args):
            array = _eval(args[0], env, functions)
            shape = np.shape(array)
            return int(shape[int(_eval(args[1], env, functions)) - 1]) if len(args) > 1 else np.array(shape)
        case ir.Call(name="sum", args=(a,)):
            return np.sum(_eval(a, env, functions)).item()
        case ir.Call(name=("zeros" | "ones") as name, args=args):
            dims = [int(_eval(a, env, functions)) for a in args]
            return (np.zeros if name == "zeros" else np.ones)(dims)
        case ir.Call(name="fill", args=args):
            return np.full([int(_eval(a, env, functions)) for a in args[1:]], _eval(args[0], env, functions))
        case ir.Call(name=name, args=args) if name in functions:
            values = [_eval(a, env, functions) for a in args]
            return call_function(functions[name], values, functions, dict((k, v.value) for k, v in node.named))

    def lookup(name: str) -> object:
        if name in env:
            return env[name]
        raise NotConstant(name)

    try:
        return evaluate(node, lookup, lambda name, args, named=None: call_function(functions[name], args, functions,
                                                                                     named)
                        if name in functions else _missing(name))
    except (NotConstant, EvaluationFailed) as error:
        raise InterpreterError(str(error)) from None


def _missing(name: str) -> object:
    if name in BUILTIN_MATH:
        raise InterpreterError(name)
    raise InterpreterError(f"the function {name} at translation")
