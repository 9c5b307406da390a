"""Calls in function bodies: Modelica's built-in functions and operators (MLS 3.7, 10.3) and
calls of other compiled functions (several outputs, ``$output``/``$element`` selection,
vectorized calls of scalar functions, MLS 12.4.6)."""

from __future__ import annotations

from modelica import ir

from fmuexport.backend.functions.expressions import MATH, TRANSPARENT, Expressions, Signature, iterator_name
from fmuexport.backend.functions.values import (ARRAY_TYPES, C_TYPES, ELEMENT_TYPES, Value, common_type,
                                                is_literal_int, numeric)
from fmuexport.flat import ELEMENT, OUTPUT

__all__ = ["BUILTINS", "call", "user_call"]


def call(ex: Expressions, node: ir.Call, hint: str | None = None) -> Value:
    name = node.name
    if name in TRANSPARENT:
        if node.named or len(node.args) <= TRANSPARENT[name]:
            raise ex.cx.error(f"{name}() with {len(node.args)} argument(s)")
        return ex.value(node.args[TRANSPARENT[name]], hint)
    if node.args and isinstance(node.args[0], ir.Comprehension) and name in _REDUCTIONS:
        if len(node.args) != 1:
            raise ex.cx.error(f"{name}(... for ...) with more arguments")
        return reduction(ex, name, node.args[0])
    signature = ex.cx.signature(name)
    if signature is not None:
        return user_call(ex, node, signature)
    handler = BUILTINS.get(name)
    if handler is None:
        raise ex.cx.refuse(f"the function {name}()")
    if any(k not in _NAMED.get(name, ()) for k, _ in node.named):
        raise ex.cx.error(f"{name}() with the named argument(s) {', '.join(k for k, _ in node.named)}")
    return handler(ex, node, hint)


# -- calls of compiled functions -------------------------------------------------------------


def user_call(ex: Expressions, node: ir.Call, sig: Signature, wanted: tuple[str | None, ...] | None = None):
    """A call of a compiled function.  As an expression (``wanted`` None): the output that
    ``$output`` selects (the first by default), or its scalar ``$element``.  As the right side
    of ``(a, b) := f(x)``: ``wanted`` names the C lvalue of each output's target (None: not
    wanted); then the call is a statement and nothing is returned."""
    named = dict(node.named)
    unknown = set(named) - {OUTPUT, ELEMENT}
    if unknown:
        raise ex.cx.error(f"{sig.name}() with the named argument(s) {', '.join(sorted(unknown))}")
    if len(node.args) != len(sig.inputs):
        raise ex.cx.error(f"{sig.name}() takes {len(sig.inputs)} argument(s), got {len(node.args)}")
    values = []
    for (formal, type_, nd), arg in zip(sig.inputs, node.args):
        v = ex.value(arg, type_ if nd else None)
        values.append((formal, type_, nd, v))
    vectorized = [(f, t, nd, v) for f, t, nd, v in values if nd == 0 and v.is_array]
    if vectorized:
        return _vectorized(ex, node, sig, values, vectorized)
    args = [_argument(ex, sig, formal, type_, nd, v) for formal, type_, nd, v in values]
    ex.out.allocates = True   # the callee's outputs and locals are in the caller's arena scope
    if wanted is not None:
        outs = []
        for k in range(len(sig.outputs)):
            target = wanted[k] if k < len(wanted) else None
            if k == 0 and sig.returns:
                continue
            outs.append(f"&{target}" if target else "NULL")
        text = f"{sig.c_name}({', '.join([ex.rt, *args, *outs])})"
        if sig.returns and wanted and wanted[0]:
            ex.out.line(f"{wanted[0]} = {text};")
        else:
            ex.out.line(f"{'(void)' if sig.returns else ''}{text};")
        return None
    j = named[OUTPUT].value if OUTPUT in named else 1  # type: ignore[union-attr]
    k = named[ELEMENT].value if ELEMENT in named else None  # type: ignore[union-attr]
    if not 1 <= j <= len(sig.outputs):
        raise ex.cx.error(f"output {j} of {sig.name}(), which has {len(sig.outputs)} output(s)")
    _, type_, nd = sig.outputs[j - 1]
    if j == 1 and sig.returns:
        others = ["NULL"] * (len(sig.outputs) - 1)
        value = Value(type_, f"{sig.c_name}({', '.join([ex.rt, *args, *others])})")
    else:
        temp = ex.out.fresh("r")
        ex.out.line(f"{ARRAY_TYPES[type_] if nd else C_TYPES[type_]} {temp};")
        outs = []
        for m in range(len(sig.outputs)):
            if m == 0 and sig.returns:
                continue
            outs.append(f"&{temp}" if m == j - 1 else "NULL")
        ex.out.line(f"{'(void)' if sig.returns else ''}{sig.c_name}({', '.join([ex.rt, *args, *outs])});")
        value = Value(type_, temp, tuple(f"{temp}.dims[{i}]" for i in range(nd)))
    if k is None or (k == 1 and not nd):
        return value
    if not nd:
        raise ex.cx.error(f"element {k} of the scalar output {j} of {sig.name}()")
    return Value(type_, value.data(f"HX_INDEX({ex.rt}, {k}, {value.count()}, 0, "
                                   f"{ex.what(f'element of output {j} of {sig.name}()')})"))


def _argument(ex: Expressions, sig: Signature, formal: str, type_: str, nd: int, v: Value) -> str:
    if v.ndims != nd:
        raise ex.cx.error(f"argument {formal} of {sig.name}() has {v.ndims} dimension(s), expected {nd}")
    if type_ == "Object" or v.type == "Object":
        if type_ != v.type:
            raise ex.cx.error(f"argument {formal} of {sig.name}(): a {v.type} for a {type_}")
        return v.c
    if type_ != v.type:
        if not (type_ == "Real" and v.type == "Integer"):
            raise ex.cx.error(f"argument {formal} of {sig.name}(): a {v.type} for a {type_}")
        v = ex.convert(v, "Real")
    if not nd:
        return v.c
    return f"&{v.c}"


def _vectorized(ex: Expressions, node: ir.Call, sig: Signature, values, vectorized) -> Value:
    """A scalar function applied to each element of array arguments (MLS 12.4.6)."""
    if len(sig.outputs) != 1 or sig.outputs[0][2] != 0 or node.named:
        raise ex.cx.refuse(f"a vectorized call of {sig.name}(), which has not exactly one scalar output")
    shape = vectorized[0][3]
    for _, _, _, v in vectorized[1:]:
        ex.check_dims(v.dims, shape.dims, f"the vectorized arguments of {sig.name}()")
    result = ex.new_array(sig.outputs[0][1], shape.dims)
    args_at = []
    for formal, type_, nd, v in values:
        if nd == 0 and v.is_array:
            args_at.append(lambda k, v=v, type_=type_: v.data(k))
        else:
            text = _argument(ex, sig, formal, type_, nd, v)
            args_at.append(lambda k, text=text: text)
    ex.out.allocates = True
    ex.loop(result.count(), lambda k: ex.out.line(
        f"{result.data(k)} = {sig.c_name}({', '.join([ex.rt, *(a(k) for a in args_at)])});"))
    return result


# -- reductions ------------------------------------------------------------------------------

_REDUCTIONS = {"sum", "product", "min", "max"}


def _accumulate(name: str, type_: str, acc: str, x: str) -> str:
    if name == "sum":
        return f"{acc} += {x};"
    if name == "product":
        return f"{acc} *= {x};"
    if type_ == "Real":
        return f"{acc} = hx{'Min' if name == 'min' else 'Max'}({acc}, {x});"
    if type_ == "Boolean":  # false < true: min is "and", max is "or"
        return f"{acc} = {acc} {'&&' if name == 'min' else '||'} ({x});"
    return f"if ({x} {'<' if name == 'min' else '>'} {acc}) {acc} = {x};"


def _start(ex: Expressions, name: str, type_: str) -> str:
    if name == "sum":
        return "0"
    if name == "product":
        return "1"
    if type_ == "Real":
        return "INFINITY" if name == "min" else "(-INFINITY)"
    if type_ == "Boolean":  # the identities of "and" and "or", as for an empty array
        return "1" if name == "min" else "0"
    return "INT_MAX" if name == "min" else "INT_MIN"


def reduction(ex: Expressions, name: str, node: ir.Comprehension) -> Value:
    """``sum(e for i in r, j in s)`` and the like: the body accumulated over every iteration."""
    from fmuexport.backend.functions.expressions import Context

    ranges = ex.iterations(node.iterators)
    scope = dict(ex.cx.variables)
    for it, v in ranges:
        scope[it] = Value(v.type, iterator_name(it))
    body_out = ex.out.child()
    for _ in ranges:
        body_out = body_out.child()
    inner = Expressions(Context(scope, ex.cx.signature, ex.cx.rt, ex.cx.where, ex.cx.objects), body_out)
    body = inner.value(node.body)
    if body.is_array or not numeric(body.type):
        raise ex.cx.refuse(f"{name}(... for ...) of a {body.type}{' array' if body.is_array else ''}")
    acc = ex.out.fresh("acc")
    ex.out.line(f"{C_TYPES[body.type]} {acc} = {_start(ex, name, body.type)};")
    for it, v in ranges:
        j = ex.out.fresh("j")
        ex.out.line(f"for (int {j} = 0; {j} < {v.dims[0]}; {j}++) {{")
        ex.out.indent += 1
        ex.out.line(f"const {ELEMENT_TYPES[v.type]} {iterator_name(it)} = {v.data(j)};")
        ex.out.line(f"(void){iterator_name(it)};")
    ex.out.lines.extend(body_out.lines)
    ex.out.allocates = ex.out.allocates or body_out.allocates
    ex.out.line(_accumulate(name, body.type, acc, body.c))
    for _ in ranges:
        ex.out.indent -= 1
        ex.out.line("}")
    if name in ("min", "max") and body.type == "Integer":
        _nonempty(ex, name, " * ".join(f"({v.dims[0]})" for _, v in ranges))
    return Value(body.type, acc)


def _nonempty(ex: Expressions, name: str, count: str) -> None:
    ex.out.line(f"if (({count}) == 0) hxError({ex.rt}, \"%s\", {ex.what(f'{name}() of an empty Integer array')});")


def _array_reduction(ex: Expressions, name: str, v: Value) -> Value:
    if not (numeric(v.type) or (v.type == "Boolean" and name in ("min", "max"))):
        raise ex.cx.error(f"{name}() of a {v.type} array")
    acc = ex.out.fresh("acc")
    ex.out.line(f"{C_TYPES[v.type]} {acc} = {_start(ex, name, v.type)};")
    ex.loop(v.count(), lambda k: ex.out.line(_accumulate(name, v.type, acc, v.data(k))))
    if name in ("min", "max") and v.type == "Integer":
        _nonempty(ex, name, v.count())
    return Value(v.type, acc)


# -- the built-ins ---------------------------------------------------------------------------


def _args(ex: Expressions, node: ir.Call, *counts: int) -> tuple[ir.Expr, ...]:
    if len(node.args) not in counts:
        expected = " or ".join(map(str, counts))
        raise ex.cx.error(f"{node.name}() takes {expected} argument(s), got {len(node.args)}")
    return node.args


def _math(ex: Expressions, node: ir.Call, hint) -> Value:
    (arg,) = _args(ex, node, 1)
    v = ex.value(arg)
    if not numeric(v.type):
        raise ex.cx.error(f"{node.name}() of a {v.type}")
    return ex.map1(v, "Real", lambda x: f"{MATH[node.name]}({x})")


def _abs(ex: Expressions, node: ir.Call, hint) -> Value:
    (arg,) = _args(ex, node, 1)
    v = ex.value(arg)
    if not numeric(v.type):
        raise ex.cx.error(f"abs() of a {v.type}")
    return ex.map1(v, v.type, (lambda x: f"fabs({x})") if v.type == "Real" else (lambda x: f"hxIabs({x})"))


def _sign(ex: Expressions, node: ir.Call, hint) -> Value:
    (arg,) = _args(ex, node, 1)
    v = ex.value(arg)
    if not numeric(v.type):
        raise ex.cx.error(f"sign() of a {v.type}")
    return ex.map1(v, v.type, lambda x: f"((({x}) > 0) - (({x}) < 0))")


def _two(ex: Expressions, node: ir.Call, what: str) -> tuple[Value, Value, str]:
    a, b = (ex.value(x) for x in _args(ex, node, 2))
    type_ = common_type(a.type, b.type)
    if type_ is None or not numeric(type_):
        raise ex.cx.error(f"{what} of a {a.type} and a {b.type}")
    return a, b, type_


def _min_max(ex: Expressions, node: ir.Call, hint) -> Value:
    if len(node.args) == 1:
        return _array_reduction(ex, node.name, ex.array(node.args[0]))
    a, b, type_ = _two(ex, node, f"{node.name}()")
    f = {"Real": "hxMin", "Integer": "hxImin"}[type_] if node.name == "min" else \
        {"Real": "hxMax", "Integer": "hxImax"}[type_]
    return ex.map2(a, b, type_, lambda x, y: f"{f}({x}, {y})", f"the arguments of {node.name}()")


def _sum_product(ex: Expressions, node: ir.Call, hint) -> Value:
    (arg,) = _args(ex, node, 1)
    return _array_reduction(ex, node.name, ex.array(arg))


def _integer_division(ex: Expressions, node: ir.Call, hint) -> Value:
    a, b, type_ = _two(ex, node, f"{node.name}()")
    name = node.name
    if type_ == "Integer":
        what = ex.what(f"{name}()")
        f = {"div": "hxIdiv", "mod": "hxImod", "rem": "hxIrem"}[name]
        return ex.map2(a, b, "Integer", lambda x, y: f"{f}({ex.rt}, {x}, {y}, {what})", f"the arguments of {name}()")
    f = {"div": "hxDiv", "mod": "hxMod", "rem": "fmod"}[name]
    return ex.map2(a, b, "Real", lambda x, y: f"{f}({x}, {y})", f"the arguments of {name}()")


def _atan2(ex: Expressions, node: ir.Call, hint) -> Value:
    a, b, _ = _two(ex, node, "atan2()")
    return ex.map2(a, b, "Real", lambda x, y: f"atan2({x}, {y})", "the arguments of atan2()")


def _integer(ex: Expressions, node: ir.Call, hint) -> Value:
    (arg,) = _args(ex, node, 1)
    v = ex.value(arg)
    if v.type == "Integer":
        return v
    if v.type != "Real":
        raise ex.cx.error(f"integer() of a {v.type}")
    what = ex.what("integer()")
    return ex.map1(v, "Integer", lambda x: f"hxInteger({ex.rt}, {x}, {what})")


def _integer_conversion(ex: Expressions, node: ir.Call, hint) -> Value:
    """``Integer(e)`` of an enumeration (an Integer here already) or a Boolean."""
    (arg,) = _args(ex, node, 1)
    v = ex.value(arg)
    if v.type not in ("Integer", "Boolean"):
        raise ex.cx.error(f"Integer() of a {v.type}")
    return Value("Integer", v.c, v.dims)


def _semi_linear(ex: Expressions, node: ir.Call, hint) -> Value:
    x, a, b = (ex.once(ex.scalar(e)) for e in _args(ex, node, 3))
    return Value("Real", f"(({x.c}) >= 0 ? ({a.c}) * ({x.c}) : ({b.c}) * ({x.c}))")


def _string(ex: Expressions, node: ir.Call, hint) -> Value:
    """``String(r, significantDigits=6, minimumLength=0, leftJustified=true)``,
    ``String(r, format=s)``, ``String(i | b, minimumLength=0, leftJustified=true)`` (the
    arguments positional, in this order, or named)."""
    if not node.args:
        raise ex.cx.error("String() without an argument")
    v = ex.scalar(node.args[0], "the value of String()")
    named = dict(node.named)
    rest = list(node.args[1:])
    ex.out.allocates = True
    if v.type == "String":
        return v
    if v.type == "Real":
        if "format" in named or (rest and _is_string(ex, rest[0])):
            fmt = named.get("format") or rest[0]
            return Value("String", f"hxStringFormat({ex.rt}, {v.c}, {ex.scalar(fmt).c})")
        order = ("significantDigits", "minimumLength", "leftJustified")
        defaults = {"significantDigits": "6", "minimumLength": "0", "leftJustified": "1"}
    elif v.type in ("Integer", "Boolean"):
        order = ("minimumLength", "leftJustified")
        defaults = {"minimumLength": "0", "leftJustified": "1"}
    else:
        raise ex.cx.error(f"String() of a {v.type}")
    if len(rest) > len(order):
        raise ex.cx.error(f"String() of a {v.type} with {len(node.args)} arguments")
    values = dict(defaults)
    for key, arg in zip(order, rest):
        values[key] = ex.scalar(arg).c
    for key, arg in named.items():
        if key not in order:
            raise ex.cx.error(f"String() of a {v.type} with the argument {key}")
        values[key] = ex.scalar(arg).c
    args = ", ".join(values[k] for k in order)
    f = {"Real": "hxStringReal", "Integer": "hxStringInteger", "Boolean": "hxStringBoolean"}[v.type]
    return Value("String", f"{f}({ex.rt}, {v.c}, {args})")


def _is_string(ex: Expressions, node: ir.Expr) -> bool:
    return isinstance(node, ir.StringLiteral) or (isinstance(node, ir.Ref) and
                                                   ex.cx.variables.get(node.name, Value("", "")).type == "String")


def _size(ex: Expressions, node: ir.Call, hint) -> Value:
    args = _args(ex, node, 1, 2)
    a = ex.array(args[0])
    if len(args) == 1:
        result = ex.new_array("Integer", [str(a.ndims)])
        for i, d in enumerate(a.dims):
            ex.out.line(f"{result.data(str(i))} = {d};")
        return result
    if isinstance(args[1], ir.IntLiteral):
        k = args[1].value
        if not 1 <= k <= a.ndims:
            raise ex.cx.error(f"size(A, {k}) of an array with {a.ndims} dimension(s)")
        return Value("Integer", a.dims[k - 1])
    k = ex.once(ex.scalar(args[1]))
    dims = ex.out.fresh("d")
    ex.out.line(f"const int {dims}[] = {{{', '.join(a.dims)}}};")
    return Value("Integer", f"{dims}[HX_INDEX({ex.rt}, {k.c}, {a.ndims}, 0, {ex.what('size(A, k)')})]")


def _ndims(ex: Expressions, node: ir.Call, hint) -> Value:
    (arg,) = _args(ex, node, 1)
    return Value("Integer", str(ex.value(arg).ndims))


def _sizes(ex: Expressions, args: tuple[ir.Expr, ...], what: str) -> list[str]:
    return [ex.integer(a, f"a size of {what}") for a in args]


def _filled(ex: Expressions, type_: str, dims: list[str], value: str) -> Value:
    result = ex.new_array(type_, dims)
    ex.loop(result.count(), lambda k: ex.out.line(f"{result.data(k)} = {value};"))
    return result


def _zeros_ones(ex: Expressions, node: ir.Call, hint) -> Value:
    if not node.args:
        raise ex.cx.error(f"{node.name}() without sizes")
    type_ = "Real" if hint == "Real" else "Integer"   # Integer arrays (MLS 10.3.3), Real where wanted
    one = "1" if node.name == "ones" else "0"
    return _filled(ex, type_, _sizes(ex, node.args, f"{node.name}()"), one)


def _fill(ex: Expressions, node: ir.Call, hint) -> Value:
    if len(node.args) < 2:
        raise ex.cx.error("fill() without sizes")
    v = ex.once(ex.value(node.args[0], hint))
    dims = _sizes(ex, node.args[1:], "fill()")
    if v.type not in ARRAY_TYPES:
        raise ex.cx.refuse(f"fill() of a {v.type}")
    if not v.is_array:
        return _filled(ex, v.type, dims, v.c)
    result = ex.new_array(v.type, [*dims, *v.dims])
    n = v.count()
    ex.loop(" * ".join(f"({d})" for d in dims), lambda k: ex.out.line(
        f"memcpy({result.c}.data + {k} * ({n}), {v.c}.data, sizeof({ELEMENT_TYPES[v.type]}) * (size_t)({n}));"))
    return result


def _identity(ex: Expressions, node: ir.Call, hint) -> Value:
    (arg,) = _args(ex, node, 1)
    n = ex.once(Value("Integer", ex.integer(arg, "the size of identity()"))).c
    type_ = "Real" if hint == "Real" else "Integer"
    result = _filled(ex, type_, [n, n], "0")
    ex.loop(n, lambda k: ex.out.line(f"{result.data(f'{k} * ({n}) + {k}')} = 1;"))
    return result


def _diagonal(ex: Expressions, node: ir.Call, hint) -> Value:
    (arg,) = _args(ex, node, 1)
    v = ex.array(arg)
    if v.ndims != 1:
        raise ex.cx.error("diagonal() of an array that is not a vector")
    n = v.dims[0]
    result = _filled(ex, v.type, [n, n], "0")
    ex.loop(n, lambda k: ex.out.line(f"{result.data(f'{k} * ({n}) + {k}')} = {v.data(k)};"))
    return result


def _linspace(ex: Expressions, node: ir.Call, hint) -> Value:
    a, b, n = _args(ex, node, 3)
    x1, x2 = ex.once(Value("Real", ex.real(a))), ex.once(Value("Real", ex.real(b)))
    count = ex.once(Value("Integer", ex.integer(n, "the size of linspace()"))).c
    ex.out.line(f"if ({count} < 2) hxError({ex.rt}, \"%s: n = %d, must be at least 2\", "
                f"{ex.what('linspace(x1, x2, n)')}, {count});")
    result = ex.new_array("Real", [count])
    ex.loop(count, lambda k: ex.out.line(
        f"{result.data(k)} = {x1.c} + ({x2.c} - {x1.c}) * (double){k} / (double)({count} - 1);"))
    return result


def _cat(ex: Expressions, node: ir.Call, hint) -> Value:
    if len(node.args) < 2 or not isinstance(node.args[0], ir.IntLiteral):
        raise ex.cx.refuse("cat() whose dimension is not an Integer literal")
    parts = [ex.array(a, hint) for a in node.args[1:]]
    return parts[0] if len(parts) == 1 else ex.concatenate(node.args[0].value, parts)


def _transpose(ex: Expressions, node: ir.Call, hint) -> Value:
    (arg,) = _args(ex, node, 1)
    v = ex.array(arg)
    if v.ndims != 2:
        raise ex.cx.refuse(f"transpose() of an array of {v.ndims} dimension(s)")
    rows, cols = v.dims
    result = ex.new_array(v.type, [cols, rows])
    i, j = ex.out.fresh("i"), ex.out.fresh("j")
    ex.out.line(f"for (int {i} = 0; {i} < {rows}; {i}++) for (int {j} = 0; {j} < {cols}; {j}++) "
                f"{result.data(f'{j} * ({rows}) + {i}')} = {v.data(f'{i} * ({cols}) + {j}')};")
    return result


def _symmetric(ex: Expressions, node: ir.Call, hint) -> Value:
    (arg,) = _args(ex, node, 1)
    v = ex.array(arg)
    if v.ndims != 2:
        raise ex.cx.error("symmetric() of an array that is not a matrix")
    ex.check_dims(v.dims[:1], v.dims[1:], "the sizes of symmetric()")
    n = v.dims[0]
    result = ex.new_array(v.type, [n, n])
    i, j = ex.out.fresh("i"), ex.out.fresh("j")
    ex.out.line(f"for (int {i} = 0; {i} < {n}; {i}++) for (int {j} = 0; {j} < {n}; {j}++) "
                f"{result.data(f'{i} * ({n}) + {j}')} = {i} <= {j} ? {v.data(f'{i} * ({n}) + {j}')} : "
                f"{v.data(f'{j} * ({n}) + {i}')};")
    return result


def _vectors(ex: Expressions, node: ir.Call, size: str | None = None) -> tuple[Value, Value, str]:
    a, b = (ex.array(x) for x in _args(ex, node, 2))
    type_ = common_type(a.type, b.type)
    if type_ is None or not numeric(type_) or a.ndims != 1 or b.ndims != 1:
        raise ex.cx.error(f"{node.name}() of arguments that are not numeric vectors")
    if size is not None:
        ex.check_dims(a.dims, (size,), f"the first argument of {node.name}()")
        ex.check_dims(b.dims, (size,), f"the second argument of {node.name}()")
    return ex.convert(a, type_), ex.convert(b, type_), type_


def _cross(ex: Expressions, node: ir.Call, hint) -> Value:
    a, b, type_ = _vectors(ex, node, "3")
    result = ex.new_array(type_, ["3"])
    for i, (p, q) in enumerate(((1, 2), (2, 0), (0, 1))):
        ex.out.line(f"{result.data(str(i))} = {a.data(str(p))} * {b.data(str(q))} - "
                    f"{a.data(str(q))} * {b.data(str(p))};")
    return result


def _skew(ex: Expressions, node: ir.Call, hint) -> Value:
    (arg,) = _args(ex, node, 1)
    v = ex.array(arg)
    if v.ndims != 1:
        raise ex.cx.error("skew() of an array that is not a vector")
    ex.check_dims(v.dims, ("3",), "the argument of skew()")
    result = ex.new_array(v.type, ["3", "3"])
    x = [v.data(str(i)) for i in range(3)]
    entries = ["0", f"-{x[2]}", x[1], x[2], "0", f"-{x[0]}", f"-{x[1]}", x[0], "0"]
    for k, e in enumerate(entries):
        ex.out.line(f"{result.data(str(k))} = {e};")
    return result


def _outer_product(ex: Expressions, node: ir.Call, hint) -> Value:
    a, b, type_ = _vectors(ex, node)
    n, m = a.dims[0], b.dims[0]
    result = ex.new_array(type_, [n, m])
    i, j = ex.out.fresh("i"), ex.out.fresh("j")
    ex.out.line(f"for (int {i} = 0; {i} < {n}; {i}++) for (int {j} = 0; {j} < {m}; {j}++) "
                f"{result.data(f'{i} * ({m}) + {j}')} = {a.data(i)} * {b.data(j)};")
    return result


def _reshaped(ex: Expressions, v: Value, dims: list[str]) -> Value:
    """The same elements with other sizes (a descriptor copy)."""
    name = ex.out.fresh("a")
    ex.out.line(f"{ARRAY_TYPES[v.type]} {name} = {v.c};")
    for i, d in enumerate(dims):
        ex.out.line(f"{name}.dims[{i}] = {d};")
    return Value(v.type, name, tuple(d if is_literal_int(d) else f"{name}.dims[{i}]" for i, d in enumerate(dims)))


def _vector(ex: Expressions, node: ir.Call, hint) -> Value:
    (arg,) = _args(ex, node, 1)
    v = ex.value(arg, hint)
    if not v.is_array:
        return ex.array_constructor((arg,), hint)
    if v.ndims > 1:   # at most one dimension larger than 1 (MLS 10.3.5)
        larger = " + ".join(f"(({d}) > 1)" for d in v.dims)
        ex.out.line(f"if (({larger}) > 1) hxError({ex.rt}, \"%s\", "
                    f"{ex.what('vector(A): A has more than one dimension of a size above 1')});")
    return _reshaped(ex, v, [v.count()])


def _matrix(ex: Expressions, node: ir.Call, hint) -> Value:
    (arg,) = _args(ex, node, 1)
    v = ex.value(arg, hint)
    if v.ndims <= 2:
        return ex.promote(v, 2)
    for d in v.dims[2:]:
        ex.out.line(f"if (({d}) != 1) hxError({ex.rt}, \"%s\", "
                    f"{ex.what('matrix(A): a dimension of A after the second has a size other than 1')});")
    return _reshaped(ex, v, list(v.dims[:2]))


def _scalar(ex: Expressions, node: ir.Call, hint) -> Value:
    (arg,) = _args(ex, node, 1)
    v = ex.value(arg)
    if not v.is_array:
        return v
    ex.out.line(f"if (({v.count()}) != 1) hxError({ex.rt}, \"%s\", "
                f"{ex.what('scalar(A): A has not exactly one element')});")
    return Value(v.type, v.data("0"))


BUILTINS = {
    **dict.fromkeys(MATH, _math), "abs": _abs, "sign": _sign, "min": _min_max, "max": _min_max,
    "sum": _sum_product, "product": _sum_product, "div": _integer_division, "mod": _integer_division,
    "rem": _integer_division, "atan2": _atan2, "integer": _integer, "Integer": _integer_conversion,
    "semiLinear": _semi_linear, "String": _string, "size": _size, "ndims": _ndims, "zeros": _zeros_ones,
    "ones": _zeros_ones, "fill": _fill, "identity": _identity, "diagonal": _diagonal, "linspace": _linspace,
    "cat": _cat, "transpose": _transpose, "symmetric": _symmetric, "cross": _cross, "skew": _skew,
    "outerProduct": _outer_product, "vector": _vector, "matrix": _matrix, "scalar": _scalar,
}

#: the named arguments a built-in takes
_NAMED = {"String": ("significantDigits", "minimumLength", "leftJustified", "format")}
