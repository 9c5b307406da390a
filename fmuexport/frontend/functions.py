"""Functions: their classes as :class:`~fmuexport.flat.Function`, and their calls in the model.

A function class is translated once (:func:`translate_function`): its inputs, outputs and
protected variables with their types, dimensions (``None`` for ``:``) and bindings; its
algorithm; its external declaration with the annotations resolved.  Expressions inside are not
written element by element (sizes may be known only when the function runs): names of the
function's variables stay names (``ir.Ref(("u",))``, ``ir.Subscript``), ``end`` becomes
``size(u, k)``, package constants become their values, calls name functions by their qualified
names.

A call in the model (:func:`call_value`) is written, where the function is a straight line of
scalar assignments, as the expression it computes (so that it can be differentiated and
simplified like any other); an ``external "builtin"`` function as the built-in; otherwise as a
call of the function, one per scalar of its outputs where they are not one scalar.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from modelica import ir

from fmuexport import flat
from fmuexport.frontend import annotations
from fmuexport.frontend.builtins import FUNCTIONS as BUILTIN_FUNCTIONS
from fmuexport.frontend.builtins import OPERATORS
from fmuexport.frontend.errors import FrontEndError, at
from fmuexport.frontend.evaluate import BUILTIN_MATH
from fmuexport.frontend.expand import ir_span
from fmuexport.frontend.instance import Component
from fmuexport.frontend.mods import Binding
from fmuexport.frontend.scope import Node
from fmuexport.frontend.types import Builtin, Enumeration
from fmuexport.frontend.values import (REAL, RecordValue, Val, binary, if_expr, is_literal, scalar, substitute,
                                       unary)
from fmuexport.syntax import ast

if TYPE_CHECKING:
    from fmuexport.frontend.translate import Translator

__all__ = ["call_value", "input_default", "output_values", "translate_function"]

#: Built-ins that functions may call and the back end compiles (besides the math functions).
_FUNCTION_BUILTINS = BUILTIN_FUNCTIONS | {"size", "ndims", "String", "Integer", "noEvent", "smooth", "homotopy",
                                          "assert", "terminate", "pure", "fill", "zeros", "ones"}


class _Function:
    """What the translation of one function class keeps besides the flat function."""

    def __init__(self, node: Node, function: flat.Function, defaults: dict[str, tuple[ast.Expr, Node]]) -> None:
        self.node, self.function, self.defaults = node, function, defaults


def _types(tr: Translator, component: Component, where: str) -> str:
    t = component.type
    if isinstance(t, Enumeration):
        return "Integer"
    if isinstance(t, Builtin):
        if t.name not in ("Real", "Integer", "Boolean", "String"):
            raise FrontEndError(f"{at(component.span)}{where}: the type {t.name} of {component.name} is not supported")
        return t.name
    if t.is_external_object:
        return t.qualified
    raise FrontEndError(f"{at(component.span)}{where}: {component.name} is a {t.restriction} ({t.qualified}); "
                        "records and other classes as function variables are not supported")


def translate_function(tr: Translator, node: Node, span) -> flat.Function:
    """The :class:`~fmuexport.flat.Function` of a function class (translated once)."""
    name = node.qualified
    known = tr.function_nodes.get(name)
    if known is not None:
        return tr.functions[name]
    if node.definition.partial:
        raise FrontEndError(f"{at(span)}the function {name} is partial and cannot be called")
    variables: list[flat.FunctionVariable] = []
    defaults: dict[str, tuple[ast.Expr, Node]] = {}
    local_names: set[str] = set()
    components = []
    for element_name, element in node.table().items():
        if element.is_class:
            continue
        component = Component(tr, node, element)
        components.append(component)
        local_names.add(element_name)
    translator = _Expressions(tr, node, local_names)
    for component in components:
        decl = component.decl
        role = "input" if component.causality == "input" else "output" if component.causality == "output" else "local"
        if role != "local" and decl.visibility == "protected":
            raise FrontEndError(f"{at(decl.span)}{name}: a protected {role} {component.name}")
        type_ = _types(tr, component, name)
        dims: list[ir.Expr | None] = []
        for s in tuple(decl.subscripts) + tuple(decl.type_subscripts):
            dims.append(None if isinstance(s, ast.Colon) else translator.expr(s))
        for td in getattr(component.type, "dims", ()):
            for s in td.subscripts:
                dims.append(None if isinstance(s, ast.Colon) else _Expressions(tr, td.scope, local_names).expr(s))
        binding = None
        b = component.mod.binding
        if isinstance(b, Binding):
            inside = b.scope.definition is node.definition or b.scope is node
            binding = (_Expressions(tr, b.scope, local_names if inside else set())).expr(b.expr)
            if role == "input":
                defaults[component.name] = (b.expr, b.scope)
        variables.append(flat.FunctionVariable(component.name, type_, role, tuple(dims), binding))  # type: ignore[arg-type]
    variables.sort(key=lambda v: {"input": 0, "output": 1, "local": 2}[v.role])
    function = flat.Function(name, tuple(variables), impure=node.definition.purity == "impure",
                             span=ir_span(node.span))
    tr.functions[name] = function
    tr.function_nodes[name] = node
    tr._function_info = getattr(tr, "_function_info", {})
    tr._function_info[name] = _Function(node, function, defaults)
    body: list[flat.Statement] = []
    algorithms = [(scope, a) for scope in _sections(node) for a in (scope.definition.composition.algorithms
                                                                    if scope.definition.composition else ())]
    for scope, algorithm in algorithms:
        if algorithm.initial:
            raise FrontEndError(f"{at(algorithm.span)}{name}: an initial algorithm in a function")
        body += _Expressions(tr, scope, local_names).statements(algorithm.statements)
    external = _external(tr, node, translator, variables)
    if external is not None and body:
        raise FrontEndError(f"{at(node.span)}{name} has both an algorithm and an external declaration")
    for scope in _sections(node):
        if scope.definition.composition is not None and scope.definition.composition.equations:
            raise FrontEndError(f"{at(node.span)}{name}: a function cannot have equations")
    result = flat.Function(name, tuple(variables), tuple(body), external, function.impure,
                           _function_annotations(tr, node), function.span)
    tr.functions[name] = result
    tr._function_info[name] = _Function(node, result, defaults)
    return result


def _sections(node: Node):
    yield node
    for base in node.bases:
        yield from _sections(base)


def _function_annotations(tr: Translator, node: Node) -> dict[str, object]:
    out: dict[str, object] = {}
    found = annotations.entries(node.annotation())
    for key in ("Inline", "LateInline", "smoothOrder"):
        if key in found and found[key] is not None:
            out[key] = annotations.value(found[key].binding)
    derivative = found.get("derivative")
    if derivative is not None and derivative.binding is not None:
        target = node.lookup_type(ast.Name(tuple(str(derivative.binding).split(".")), span=node.span))
        if isinstance(target, Node):
            out["derivative"] = target.qualified
    return out


def _external(tr: Translator, node: Node, translator: _Expressions,
              variables: list[flat.FunctionVariable]) -> flat.External | None:
    composition = node.definition.composition
    decl = composition.external if composition is not None else None
    if decl is None:
        for base in node.bases:
            c = base.definition.composition
            if c is not None and c.external is not None:
                decl = c.external
        if decl is None:
            return None
    language = decl.language or "C"
    if language not in ("C", "builtin"):
        raise FrontEndError(f"{at(decl.span)}{node.qualified}: external \"{language}\" functions are not supported "
                            "(only \"C\" and \"builtin\")")
    if decl.function is None:
        function = node.name
        args = tuple(ir.Ref((v.name,)) for v in variables if v.role == "input")
        outputs = [v for v in variables if v.role == "output"]
        output = None
        if len(outputs) == 1 and not outputs[0].dims:
            output = outputs[0].name
        else:
            args += tuple(ir.Ref((v.name,)) for v in outputs)
    else:
        function = decl.function
        output = str(decl.output) if decl.output is not None else None
        args = tuple(translator.expr(a) for a in decl.args)
    found = annotations.entries(decl.annotation)

    def strings(key: str) -> tuple[str, ...]:
        m = found.get(key)
        if m is None or m.binding is None:
            return ()
        v = annotations.value(m.binding)
        return tuple(x for x in (v if isinstance(v, list) else [v]) if isinstance(x, str))

    def directories(key: str, default: str) -> tuple[str, ...]:
        given = strings(key)
        resolved = tuple(resolve_uri(tr, u, decl.span) for u in given)
        if not given:
            guess = resolve_uri(tr, f"modelica://{node.qualified.split('.')[0]}/Resources/{default}", decl.span,
                                must_exist=False)
            resolved = (guess,) if guess and Path(guess).is_dir() else ()
        return resolved

    return flat.External(language, function, output, args, strings("Include"), strings("Library"),
                         directories("IncludeDirectory", "Include"), directories("LibraryDirectory", "Library"))


def resolve_uri(tr: Translator, uri: str, span, must_exist: bool = True) -> str:
    """``modelica://Package.Sub/path`` as a path of the file system (Modelica 3.6, 13.5)."""
    if uri.startswith("file://"):
        return uri[len("file://"):]
    if not uri.startswith("modelica://"):
        return uri
    rest = uri[len("modelica://"):]
    name, _, path = rest.partition("/")
    parts = name.split(".")
    top = tr.ctx.top(parts[0])
    if top is None or top.entry is None:
        if must_exist:
            raise FrontEndError(f"{at(span)}{uri}: the library {parts[0]} is not loaded")
        return ""
    root = Path(top.entry.file)
    directory = root.parent
    for p in parts[1:]:
        directory = directory / p
    return str(directory / path)


def input_default(tr: Translator, target: Node, name: str) -> tuple[ast.Expr, Node] | None:
    translate_function(tr, target, None)
    return tr._function_info[target.qualified].defaults.get(name)


# ------------------------------------------------------------------------------------------
# expressions inside functions


class _Expressions:
    """AST expressions and statements inside a function, as ``modelica`` IR (not scalarized)."""

    def __init__(self, tr: Translator, scope: Node, local_names: set[str]) -> None:
        self.tr, self.scope, self.locals = tr, scope, set(local_names)
        self._end: list[tuple[ir.Expr, int]] = []

    def expr(self, e: ast.Expr) -> ir.Expr:
        match e:
            case ast.Real(value=v):
                return ir.RealLiteral(v)
            case ast.Integer(value=v):
                return ir.IntLiteral(v)
            case ast.Boolean(value=v):
                return ir.BoolLiteral(v)
            case ast.String(value=v):
                return ir.StringLiteral(v)
            case ast.ComponentRef():
                return self.reference(e)
            case ast.End():
                if not self._end:
                    raise FrontEndError(f"{at(e.span)}'end' outside a subscript")
                base, k = self._end[-1]
                return ir.Call("size", (base, ir.IntLiteral(k)))
            case ast.Colon():
                return ir.Colon()
            case ast.Unary(op=op, operand=o):
                return unary({"+": "+", "-": "-", ".+": "+", ".-": "-", "not": "not"}[op], self.expr(o))
            case ast.Binary(op=op, lhs=lhs, rhs=rhs):
                op = {".+": "+", ".-": "-"}.get(op, op)
                a, b = self.expr(lhs), self.expr(rhs)
                return binary(op, a, b) if op not in (".*", "./", ".^") else ir.Binary(op, a, b)
            case ast.IfExpression(branches=branches, otherwise=otherwise):
                result = self.expr(otherwise)
                for c, v in reversed(branches):
                    result = if_expr(self.expr(c), self.expr(v), result)
                return result
            case ast.Range(start=start, stop=stop, step=step):
                return ir.Range(self.expr(start), self.expr(stop), None if step is None else self.expr(step))
            case ast.ArrayConstructor(elements=elements):
                return ir.Array(tuple(self.expr(x) for x in elements))
            case ast.ArrayComprehension(body=body, iterators=iterators):
                return self.comprehension(body, iterators)
            case ast.Matrix(rows=rows):
                return ir.Matrix(tuple(tuple(self.expr(x) for x in row) for row in rows))
            case ast.Call():
                return self.call(e)
        raise FrontEndError(f"{at(getattr(e, 'span', None))}{self.scope.qualified}: the expression "
                            f"{type(e).__name__} is not supported in a function")

    def comprehension(self, body: ast.Expr, iterators: tuple[ast.Iterator, ...]) -> ir.Expr:
        its = []
        saved = set(self.locals)
        for it in iterators:
            if it.range is None:
                raise FrontEndError(f"{at(it.span)}an iterator without a range")
            its.append((it.name, self.expr(it.range)))
            self.locals.add(it.name)
        try:
            return ir.Comprehension(self.expr(body), tuple(its))
        finally:
            self.locals = saved

    def reference(self, cref: ast.ComponentRef) -> ir.Expr:
        head = cref.parts[0]
        if not cref.fully_qualified and head.name in self.locals:
            if len(cref.parts) > 1:
                raise FrontEndError(f"{at(cref.span)}{self.scope.qualified}: {cref}: record fields in functions are "
                                    "not supported")
            base = ir.Ref((head.name,))
            if not head.subscripts:
                return base
            indices = []
            for k, s in enumerate(head.subscripts, 1):
                self._end.append((base, k))
                try:
                    indices.append(self.expr(s))
                finally:
                    self._end.pop()
            return ir.Subscript(base, tuple(indices))
        # a constant of a package, an enumeration literal: its value
        value = self.tr.expander.expand(cref, self.scope, {})
        return _literal_ir(value, cref.span, str(cref))

    def call(self, e: ast.Call) -> ir.Expr:
        name = ".".join(p.name for p in e.function.parts)
        target = None
        if not (name in OPERATORS and "." not in name):
            target = self.tr.expander.function_target(e.function, self.scope)
        if target is None or isinstance(target, Enumeration):
            if name not in _FUNCTION_BUILTINS and name not in BUILTIN_MATH and name not in OPERATORS:
                raise FrontEndError(f"{at(e.span)}{self.scope.qualified}: function {name} not found")
            if name in ("der", "pre", "edge", "change", "sample", "initial", "terminal", "reinit", "delay",
                        "cardinality", "inStream", "actualStream"):
                raise FrontEndError(f"{at(e.span)}{self.scope.qualified}: {name}() inside a function")
            if e.iterators:
                return ir.Call(name, (self.comprehension(e.args[0], e.iterators),))
            return ir.Call(name, tuple(self.expr(a) for a in e.args),
                           tuple((k, self.expr(v)) for k, v in e.named))
        if target.restriction in ("record", "operator record"):
            raise FrontEndError(f"{at(e.span)}{self.scope.qualified}: the record constructor {target.qualified}() in "
                                "a function is not supported")
        callee = translate_function(self.tr, target, e.span)
        builtin = _builtin_of(callee)
        args = self._arguments(callee, target, e)
        if builtin is not None:
            return ir.Call(builtin, tuple(args))
        return ir.Call(callee.name, tuple(args))

    def _arguments(self, callee: flat.Function, target: Node, e: ast.Call) -> list[ir.Expr]:
        inputs = callee.inputs
        given: dict[str, ir.Expr] = {}
        if len(e.args) > len(inputs):
            raise FrontEndError(f"{at(e.span)}{callee.name} takes {len(inputs)} input(s), {len(e.args)} given")
        for a, v in zip(e.args, inputs):
            if isinstance(a, ast.FunctionArgument):
                raise FrontEndError(f"{at(e.span)}a function as an argument of {callee.name} is not supported")
            given[v.name] = self.expr(a)
        for k, a in e.named:
            if k not in {v.name for v in inputs}:
                raise FrontEndError(f"{at(e.span)}{callee.name} has no input {k!r}")
            given[k] = self.expr(a)
        out = []
        for v in inputs:
            if v.name not in given:
                if v.binding is None:
                    raise FrontEndError(f"{at(e.span)}the input {v.name!r} of {callee.name} is not given and has no "
                                        "default")
                given[v.name] = substitute(v.binding, {n: x for n, x in given.items()})
            out.append(given[v.name])
        return out

    # ---------------------------------------------------------------------------------------
    # statements

    def statements(self, statements: tuple[ast.Statement, ...]) -> list[flat.Statement]:
        out: list[flat.Statement] = []
        for s in statements:
            out.append(self.statement(s))
        return out

    def target(self, e: ast.Expr | None) -> ir.Expr | None:
        if e is None:
            return None
        if not isinstance(e, ast.ComponentRef) or e.fully_qualified or e.parts[0].name not in self.locals:
            raise FrontEndError(f"{at(getattr(e, 'span', None))}{self.scope.qualified}: the target of an assignment "
                                "must be a variable of the function")
        return self.reference(e)

    def statement(self, s: ast.Statement) -> flat.Statement:
        span = ir_span(s.span)
        match s:
            case ast.Assignment(target=ast.OutputList(items=items), value=value):
                return flat.Assign(tuple(self.target(t) for t in items), self.expr(value), span)
            case ast.Assignment(target=target, value=value):
                return flat.Assign((self.target(target),), self.expr(value), span)
            case ast.CallStatement(call=call) if str(call.function) == "terminate":
                return flat.Terminate(self.expr(call.args[0]) if call.args else ir.StringLiteral(""), span)
            case ast.CallStatement(call=call) if str(call.function) == "assert":
                args = [self.expr(a) for a in call.args]
                named = dict((k, self.expr(v)) for k, v in call.named)
                for k, key in enumerate(("condition", "message", "level")):
                    if key in named:
                        while len(args) <= k:
                            args.append(ir.StringLiteral("") if key == "message" else ir.IntLiteral(1))
                        args[k] = named[key]
                return flat.CallStatement(ir.Call("assert", tuple(args)), span)
            case ast.CallStatement(call=call):
                return flat.CallStatement(self.call(call), span)  # type: ignore[arg-type]
            case ast.IfStatement(branches=branches, otherwise=otherwise):
                return flat.If(tuple((self.expr(c), tuple(self.statements(b))) for c, b in branches),
                               tuple(self.statements(otherwise)), span)
            case ast.ForStatement(iterators=iterators, body=body):
                return self._for(list(iterators), body, span)
            case ast.WhileStatement(condition=c, body=body):
                return flat.While(self.expr(c), tuple(self.statements(body)), span)
            case ast.Break():
                return flat.Break(span)
            case ast.Return():
                return flat.Return(span)
            case ast.WhenStatement():
                raise FrontEndError(f"{at(s.span)}{self.scope.qualified}: a when-statement inside a function")
        raise FrontEndError(f"{at(getattr(s, 'span', None))}{self.scope.qualified}: the statement "
                            f"{type(s).__name__} is not supported")

    def _for(self, iterators: list[ast.Iterator], body, span) -> flat.For:
        it = iterators[0]
        if it.range is None:
            raise FrontEndError(f"{at(it.span)}a for-loop without a range")
        saved = set(self.locals)
        range_ = self.expr(it.range)
        self.locals.add(it.name)
        try:
            inner = (self._for(iterators[1:], body, span),) if len(iterators) > 1 else tuple(self.statements(body))
        finally:
            self.locals = saved
        return flat.For(it.name, range_, inner, span)


def _literal_ir(value: Val, span, text: str) -> ir.Expr:
    def one(x: object) -> ir.Expr:
        if isinstance(x, RecordValue):
            raise FrontEndError(f"{at(span)}{text}: a record constant in a function is not supported")
        if not is_literal(x):
            raise FrontEndError(f"{at(span)}{text} is not a constant (only the function's variables and constants "
                                "can be used in a function)")
        return x  # type: ignore[return-value]

    def nest(data: object) -> ir.Expr:
        if not isinstance(data, np.ndarray) or data.ndim == 0:
            return one(data[()] if isinstance(data, np.ndarray) else data)
        return ir.Array(tuple(nest(data[k]) for k in range(data.shape[0])))

    return nest(value.data)


def _builtin_of(function: flat.Function) -> str | None:
    """The built-in an ``external "builtin"`` function is (``Modelica.Math.sin`` is ``sin``)."""
    ext = function.external
    if ext is None or ext.language != "builtin":
        return None
    name = ext.function
    return name if name in BUILTIN_MATH else None


# ------------------------------------------------------------------------------------------
# calls in the model


def _flat_arg(v: Val, span, function: str) -> ir.Expr:
    def nest(data: object) -> ir.Expr:
        if not isinstance(data, np.ndarray) or data.ndim == 0:
            x = data[()] if isinstance(data, np.ndarray) else data
            if isinstance(x, RecordValue):
                raise FrontEndError(f"{at(span)}a record argument of {function}() is not supported")
            return x  # type: ignore[return-value]
        return ir.Array(tuple(nest(data[k]) for k in range(data.shape[0])))

    return nest(v.data)


def _output_shape(tr: Translator, function: flat.Function, variable: flat.FunctionVariable,
                  args: dict[str, Val], span) -> tuple[int, ...]:
    shape = []
    for k, d in enumerate(variable.dims):
        if d is None:
            raise FrontEndError(f"{at(span)}the size of the output {variable.name} of {function.name} is ':' (known only "
                                "when it runs), which is not supported in a call from the model")
        shape.append(_dim_value(tr, d, args, function, span))
    return tuple(shape)


def _dim_value(tr: Translator, d: ir.Expr, args: dict[str, Val], function: flat.Function, span) -> int:
    def go(n: ir.Expr) -> object:
        match n:
            case ir.IntLiteral(value=v) | ir.RealLiteral(value=v) | ir.BoolLiteral(value=v):
                return v
            case ir.Ref(name=name) if name in args:
                v = args[name]
                if not v.is_scalar:
                    raise ValueError(f"{name} is an array")
                return tr.evaluate_ir(v.item(), structural=True)
            case ir.Call(name="size", args=(ir.Ref(name=name), k)) if name in args:
                return args[name].shape[int(go(k)) - 1]
            case ir.Call(name="size", args=(ir.Ref(name=name),)) if name in args:
                return args[name].shape[0]
            case ir.Unary(op="-", operand=o):
                return -go(o)
            case ir.Binary(op=op, lhs=lhs, rhs=rhs):
                a, b = go(lhs), go(rhs)
                return {"+": a + b, "-": a - b, "*": a * b, "/": a / b if b else 0}.get(op, None)
            case ir.Call(name=fn, args=fargs) if fn in ("integer", "div", "max", "min", "mod", "div"):
                return BUILTIN_MATH[fn](*(go(a) for a in fargs))
        raise ValueError(f"{type(n).__name__}")

    try:
        value = go(d)
    except Exception as error:  # noqa: BLE001 -- any failure is "cannot size the output"
        raise FrontEndError(f"{at(span)}the size of an output of {function.name} cannot be determined at "
                            f"translation ({error})") from None
    if isinstance(value, float) and value.is_integer():
        value = int(value)
    if not isinstance(value, int) or isinstance(value, bool):
        raise FrontEndError(f"{at(span)}the size of an output of {function.name} is not an Integer ({value!r})")
    return value


def _inline(function: flat.Function, args: dict[str, ir.Expr]) -> dict[str, ir.Expr] | None:
    """The outputs of a function that is a straight line of scalar assignments (``if`` too), as
    expressions of its arguments; None where it is more than that."""
    if function.external is not None or function.impure:
        return None
    if any(v.dims for v in function.variables):
        return None
    values: dict[str, ir.Expr] = dict(args)
    for v in function.variables:
        if v.role != "input" and v.binding is not None:
            values[v.name] = substitute(v.binding, values)

    def run(statements, env: dict[str, ir.Expr]) -> dict[str, ir.Expr] | None:
        env = dict(env)
        for s in statements:
            if isinstance(s, flat.Assign):
                if len(s.targets) != 1 or not isinstance(s.targets[0], ir.Ref):
                    return None
                if isinstance(s.value, ir.Call) and s.value.name not in BUILTIN_MATH and s.value.name not in (
                        "noEvent", "smooth", "homotopy"):
                    return None
                env[s.targets[0].name] = substitute(s.value, env)
            elif isinstance(s, flat.If):
                results = []
                for _, body in s.branches:
                    r = run(body, env)
                    if r is None:
                        return None
                    results.append(r)
                other = run(s.otherwise, env)
                if other is None:
                    return None
                merged = dict(env)
                for name in set().union(*results, other):
                    if name not in env and not all(name in r for r in results + [other]):
                        return None
                    value = other.get(name, env.get(name))
                    for (condition, _), r in zip(reversed(s.branches), reversed(results)):
                        value = if_expr(substitute(condition, env), r.get(name, env.get(name)), value)
                    merged[name] = value
                env = merged
            else:
                return None
        return env

    if len(function.body) > 8:
        return None
    env = run(function.body, values)
    if env is None:
        return None
    outputs = {}
    for v in function.outputs:
        if v.name not in env:
            return None
        outputs[v.name] = env[v.name]
    own = {v.name for v in function.variables if v.role != "input"}
    if any(isinstance(n, ir.Ref) and n.name in own for n in _refs(outputs.values())):
        return None  # something the straight line left unassigned
    return outputs


def _refs(nodes):
    from fmuexport.middle.model import expression_nodes  # noqa: PLC0415 -- a walker over the IR, no model

    for n in nodes:
        for m in expression_nodes(n):
            if isinstance(m, ir.Ref):
                yield m


def output_values(tr: Translator, function: flat.Function, target: Node, args: list[Val], span,
                  count: int | None = None) -> list[Val]:
    """The value of each output of the call ``function(args)`` (the first ``count`` of them)."""
    outputs = function.outputs
    count = len(outputs) if count is None else count
    if count > len(outputs):
        raise FrontEndError(f"{at(span)}{function.name} has {len(outputs)} output(s), {count} wanted")
    by_name = {v.name: a for v, a in zip(function.inputs, args)}
    builtin = _builtin_of(function)
    flat_args = tuple(_flat_arg(a, span, function.name) for a in args)
    if builtin is not None and all(a.is_scalar for a in args):
        return [scalar(ir.Call(builtin, flat_args), REAL)]
    scalar_args = all(a.is_scalar for a in args)
    if scalar_args:
        inlined = _inline(function, {v.name: x for v, x in zip(function.inputs, flat_args)})
        if inlined is not None:
            return [scalar(inlined[v.name], _value_type(v)) for v in outputs[:count]]
    values = []
    for j, variable in enumerate(outputs[:count], 1):
        shape = _output_shape(tr, function, variable, by_name, span)
        data = np.empty(shape, dtype=object)
        for k, index in enumerate(np.ndindex(*shape) if shape else [()], 1):
            if j == 1 and not shape:
                data[index] = ir.Call(function.name, flat_args)
            else:
                data[index] = ir.Call(function.name, flat_args,
                                      ((flat.OUTPUT, ir.IntLiteral(j)), (flat.ELEMENT, ir.IntLiteral(k))))
        values.append(Val(data, _value_type(variable)))
    return values


def _value_type(v: flat.FunctionVariable) -> str:
    if v.type in ("Real", "Integer", "Boolean", "String"):
        return v.type
    return "extobj:" + v.type


def call_value(tr: Translator, function: flat.Function, target: Node, args: list[Val], span) -> Val:
    """The value of a call of ``function`` in an expression: its first output."""
    if not function.outputs:
        raise FrontEndError(f"{at(span)}{function.name} has no output and cannot be used in an expression")
    return output_values(tr, function, target, args, span, 1)[0]
