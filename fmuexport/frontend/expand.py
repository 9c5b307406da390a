"""Expressions of the model written element by element: :class:`Expander`.

``expand(expr, scope, env)`` gives the :class:`~fmuexport.frontend.values.Val` of an AST
expression written in ``scope`` (a :class:`~fmuexport.frontend.scope.Node`): names resolved
(components of the instance to their flat variables, package constants to their values,
enumeration literals to their numbers), array operations done element by element (``A*x``
is written as the sums it stands for), subscripts taken, calls of built-in functions
expanded and calls of user functions written against their :class:`~fmuexport.flat.Function`
(translated on first use).  ``env`` holds the values of ``for`` and reduction iterators and,
inside a function's default arguments, of the function's inputs.
"""

from __future__ import annotations

import itertools
from typing import TYPE_CHECKING

import numpy as np
from modelica import ir

from fmuexport import flat
from fmuexport.frontend import builtins, overloading
from fmuexport.frontend.errors import DisabledComponent, FrontEndError, MissingElement, at
from fmuexport.frontend.evaluate import EvaluationFailed, NotConstant
from fmuexport.frontend.instance import Component
from fmuexport.frontend.scope import Found, Node
from fmuexport.frontend.types import Builtin, Enumeration
from fmuexport.frontend.values import (BOOLEAN, INTEGER, REAL, STRING, InstanceRef, RecordValue, Val, binary,
                                       from_python, if_expr, is_literal, literal_value, make_array, scalar, unary)
from fmuexport.syntax import ast

if TYPE_CHECKING:
    from fmuexport.frontend.translate import Translator

__all__ = ["Env", "Expander", "ir_span"]

Env = dict  # name -> Val


def ir_span(span: ast.Span | None) -> ir.Span | None:
    return None if span is None else ir.Span(span.file, span.line, span.column)


_ARITHMETIC = {"+", "-", "*", "/", "^", ".+", ".-", ".*", "./", ".^"}
_RELATIONS = {"<", "<=", ">", ">=", "==", "<>"}


def _numeric(t: str) -> bool:
    return t in (REAL, INTEGER)


class Expander:
    """Writes AST expressions element by element (see the module docstring)."""

    def __init__(self, tr: Translator) -> None:
        self.tr = tr
        self.ctx = tr.ctx
        self._constants: dict[tuple[int, str], Val] = {}
        self._end: list[int] = []

    # ---------------------------------------------------------------------------------------
    # entry

    def expand(self, e: ast.Expr, scope: Node, env: Env | None = None) -> Val:
        env = env if env is not None else {}
        match e:
            case ast.Real(value=v):
                return scalar(ir.RealLiteral(v), REAL)
            case ast.Integer(value=v):
                return scalar(ir.IntLiteral(v), INTEGER)
            case ast.Boolean(value=v):
                return scalar(ir.BoolLiteral(v), BOOLEAN)
            case ast.String(value=v):
                return scalar(ir.StringLiteral(v), STRING)
            case ast.ComponentRef():
                return self.reference(e, scope, env)
            case ast.End():
                if not self._end:
                    raise FrontEndError(f"{at(e.span)}'end' outside a subscript")
                return scalar(ir.IntLiteral(self._end[-1]), INTEGER)
            case ast.Unary(op=op, operand=operand):
                return self.unary(op, self.expand(operand, scope, env), e.span)
            case ast.Binary(op=op, lhs=lhs, rhs=rhs):
                return self.binary(op, self.expand(lhs, scope, env), self.expand(rhs, scope, env), e.span)
            case ast.IfExpression():
                return self.if_expression(e, scope, env)
            case ast.Range():
                return self.range(e, scope, env)
            case ast.ArrayConstructor(elements=elements):
                items = [self.expand(x, scope, env) for x in elements]
                try:
                    return make_array(self._promote(items))
                except ValueError as error:
                    raise FrontEndError(f"{at(e.span)}{error}") from None
            case ast.ArrayComprehension(body=body, iterators=iterators):
                return self.comprehension(body, iterators, scope, env, e.span)
            case ast.Matrix(rows=rows):
                return self.matrix(rows, scope, env, e.span)
            case ast.Call():
                return self.call(e, scope, env)
            case ast.OutputList(items=items) if len(items) == 1 and items[0] is not None:
                return self.expand(items[0], scope, env)
        raise FrontEndError(f"{at(getattr(e, 'span', None))}the expression {type(e).__name__} is not supported here")

    def scalar_expr(self, e: ast.Expr, scope: Node, env: Env | None = None, what: str = "expression") -> ir.Expr:
        v = self.expand(e, scope, env)
        if not v.is_scalar:
            raise FrontEndError(f"{at(getattr(e, 'span', None))}the {what} must be a scalar, not of size "
                                f"{list(v.shape)}")
        return v.item()  # type: ignore[return-value]

    # ---------------------------------------------------------------------------------------
    # names

    def reference(self, cref: ast.ComponentRef, scope: Node, env: Env) -> Val:
        parts = cref.parts
        head = parts[0]
        if not cref.fully_qualified and head.name in env:
            value = self.subscripted(env[head.name], head.subscripts, scope, env, cref.span)
            return self.fields(value, parts[1:], scope, env, cref)
        if not cref.fully_qualified and head.name == "time" and len(parts) == 1:
            return scalar(ir.Ref(("time",)), REAL)
        found = (self.ctx.resolve_global(tuple(p.name for p in parts[:1]), cref.span) if cref.fully_qualified
                 else scope.lookup_simple(head.name))
        if found is None:
            raise FrontEndError(f"{at(cref.span)}{cref}: {head.name!r} not found (looking it up from "
                                f"{scope.qualified})")
        return self.found(found, parts, 0, scope, env, cref)

    def found(self, found: Found, parts: tuple[ast.RefPart, ...], k: int, scope: Node, env: Env,
              cref: ast.ComponentRef) -> Val:
        """The value of ``parts[k:]`` where ``parts[k]`` was looked up as ``found``."""
        part = parts[k]
        if found.kind == "literal":
            enum = found.node
            return self.fields(scalar(ir.IntLiteral(found.value), enum.type_name), parts[k + 1:], scope, env, cref)
        if found.kind == "element" and not found.element.is_class:  # type: ignore[union-attr]
            owner, element = found.owner, found.element
            if owner.path is not None:  # a component of the instance
                component = self.tr.component(owner.root, element.name)
                return self.component_value(component, part.subscripts, parts[k + 1:], scope, env, cref)
            value = self.constant(owner, element, cref)
            value = self.subscripted(value, part.subscripts, scope, env, cref.span)
            return self.fields(value, parts[k + 1:], scope, env, cref)
        # a class: the rest names something inside it
        current = self.ctx.as_class(found, cref.span, str(cref))
        if part.subscripts:
            raise FrontEndError(f"{at(cref.span)}{cref}: the class {part.name} cannot be subscripted")
        if k + 1 >= len(parts):
            raise FrontEndError(f"{at(cref.span)}{cref} is a class, not a value")
        nxt = parts[k + 1]
        if isinstance(current, Enumeration):
            value = current.index(nxt.name)
            if value is None:
                raise FrontEndError(f"{at(cref.span)}{current.qualified} has no literal {nxt.name!r}")
            return self.fields(scalar(ir.IntLiteral(value), current.type_name), parts[k + 2:], scope, env, cref)
        if not isinstance(current, Node):
            raise FrontEndError(f"{at(cref.span)}{cref}: {current.type_name} has no element {nxt.name!r}")
        element = current.find(nxt.name)
        if element is None:
            raise FrontEndError(f"{at(cref.span)}{cref}: {current.qualified} has no element {nxt.name!r}")
        return self.found(Found("element", element, current), parts, k + 1, scope, env, cref)

    def constant(self, owner: Node, element, cref: ast.ComponentRef) -> Val:
        """The value of a constant (or parameter) declared in a class that is not part of the
        instance (``Modelica.Constants.pi``, a package's ``final constant Integer n = 3``)."""
        key = (id(owner), element.name)
        cached = self._constants.get(key)
        if cached is not None:
            return cached
        decl = element.decl
        if decl.variability not in ("constant", "parameter"):
            raise FrontEndError(f"{at(cref.span)}{cref}: {element.name} of {owner.qualified} is not a constant; "
                                "only constants of a class can be used outside its instances")
        component = Component(self.tr, owner, element)
        value = self.tr.component_binding_value(component, cref.span)
        if value is None:
            raise FrontEndError(f"{at(cref.span)}{cref}: the constant {element.name} of {owner.qualified} has no value")
        value = value.map(lambda x: self._folded(x, cref))
        self._constants[key] = value
        return value

    def _folded(self, x: object, cref: ast.ComponentRef) -> object:
        """A constant's element as a literal (its value is computed at translation)."""
        if is_literal(x) or isinstance(x, (RecordValue, InstanceRef)):
            return x
        try:
            return from_python(self.tr.evaluate_ir(x))  # type: ignore[arg-type]
        except (NotConstant, EvaluationFailed, TypeError):
            return x  # a parameter of a package, or a value only the run knows: left as it is

    def component_value(self, component: Component, subscripts: tuple[ast.Expr, ...],
                        rest: tuple[ast.RefPart, ...], scope: Node, env: Env, cref: ast.ComponentRef) -> Val:
        """The value of ``component[subscripts].rest...`` in the instance."""
        if component.decl.outer:  # local references of an `inner outer` one are to the outer too (5.5)
            inner = component.inner
            if inner is not None:
                component = inner  # the inner it stands for, as that inner (no second redirection)
        if not component.enabled:
            raise DisabledComponent(f"{at(cref.span)}{cref}: the conditional component {component.qualified_name} is "
                                "disabled (its condition is false) and cannot be used")
        if component.is_builtin and component.type.type_name == STRING:
            value = self.tr.string_value(component, cref.span)
            return self.subscripted(value, subscripts, scope, env, cref.span)
        if component.is_builtin:
            value = self.tr.variable_refs(component)
            value = self.subscripted(value, subscripts, scope, env, cref.span)
            if rest:
                raise FrontEndError(f"{at(cref.span)}{cref}: {component.qualified_name} is a "
                                    f"{component.type.type_name} and has no element {rest[0].name!r}")
            return value
        t = component.type
        if isinstance(t, Node) and t.is_external_object:
            value = self.tr.external_object_refs(component)
            return self.subscripted(value, subscripts, scope, env, cref.span)
        nodes = np.empty(component.dims, dtype=object)
        for index in component.indices():
            nodes[tuple(i - 1 for i in index)] = component.node(index)
        selected = self.subscripted(Val(nodes, "instance"), subscripts, scope, env, cref.span)
        if not rest:
            return self.instance_value(component, selected)
        head, tail = rest[0], rest[1:]
        parts_values = []
        for node in selected.data.flat:
            element = node.root.table().get(head.name)
            if element is None and node.restriction == "expandable connector":
                raise MissingElement(f"{at(cref.span)}{cref}: the expandable connector {'.'.join(node.path)} has no "
                                     f"element {head.name!r} (only a connect() can add one)", node, head.name)
            if element is None or element.is_class:
                raise FrontEndError(f"{at(cref.span)}{cref}: {node.qualified} has no component {head.name!r}")
            child = self.tr.component(node.root, head.name)
            parts_values.append(self.component_value(child, head.subscripts, tail, scope, env, cref))
        if selected.is_scalar:
            return parts_values[0]
        out = make_array(parts_values)
        out = Val(out.data.reshape(selected.shape + parts_values[0].shape), out.type)
        return out

    def instance_value(self, component: Component, selected: Val) -> Val:
        """A whole component of a class type as a value: a record's fields, else a reference to
        the instance (for ``connect``, ``cardinality``)."""
        t = component.type
        if isinstance(t, Node) and t.restriction in ("record", "operator record"):
            return selected.map(lambda node: self.tr.record_of_instance(node), "record:" + t.class_name)
        return selected.map(lambda node: InstanceRef(node=node), "instance")

    def fields(self, value: Val, rest: tuple[ast.RefPart, ...], scope: Node, env: Env,
               cref: ast.ComponentRef) -> Val:
        """``value.a[i].b``: fields of a record value."""
        for part in rest:
            if not value.type.startswith("record:"):
                raise FrontEndError(f"{at(cref.span)}{cref}: a {value.type} has no element {part.name!r}")
            items = []
            for rv in value.data.flat:
                if part.name not in rv.fields:
                    raise FrontEndError(f"{at(cref.span)}{cref}: the record {rv.type} has no field {part.name!r}")
                items.append(rv.fields[part.name])
            if value.is_scalar:
                value = items[0]
            else:
                stacked = make_array(items)
                value = Val(stacked.data.reshape(value.shape + items[0].shape), stacked.type)
            value = self.subscripted(value, part.subscripts, scope, env, cref.span)
        return value

    # ---------------------------------------------------------------------------------------
    # subscripts

    def subscripted(self, value: Val, subscripts: tuple[ast.Expr, ...], scope: Node, env: Env,
                    span: ast.Span | None) -> Val:
        """``value[subscripts]``: scalars drop their dimension, ranges and ``:`` keep it."""
        if not subscripts:
            return value
        if len(subscripts) > len(value.shape):
            raise FrontEndError(f"{at(span)}{len(subscripts)} subscripts on a value of {len(value.shape)} "
                                "dimension(s)")
        selectors: list[object] = []
        dynamic: list[tuple[int, ir.Expr]] = []  # subscripts known only at run time
        for k, s in enumerate(subscripts):
            size = value.shape[k]
            if isinstance(s, ast.Colon):
                selectors.append(slice(None))
                continue
            self._end.append(size)
            try:
                v = self.expand(s, scope, env)
            finally:
                self._end.pop()
            if v.is_scalar:
                index = self._index_value(v.item())
                if index is None:
                    dynamic.append((k, v.item()))  # type: ignore[arg-type]
                    selectors.append(slice(None))
                    continue
                if not 1 <= index <= size:
                    raise FrontEndError(f"{at(span)}subscript {index} out of range 1:{size}")
                selectors.append(index - 1)
            else:
                indices = []
                for x in v.data.flat:
                    index = self._index_value(x)
                    if index is None:
                        raise FrontEndError(f"{at(span)}an array subscript must be known at translation")
                    if not 1 <= index <= size:
                        raise FrontEndError(f"{at(span)}subscript {index} out of range 1:{size}")
                    indices.append(index - 1)
                selectors.append(indices)
        data = value.data
        # numpy's advanced indexing with several lists would pair them; take one axis at a time
        axis = 0
        for sel in selectors:
            if isinstance(sel, int):
                data = np.take(data, sel, axis=axis)
            elif isinstance(sel, list):
                data = np.take(data, sel, axis=axis)
                axis += 1
            else:
                axis += 1
        result = Val(data if isinstance(data, np.ndarray) and data.shape else _as_scalar(data), value.type)
        for k, index_expr in reversed(dynamic):  # the last first: the axes before it keep their place
            dropped = sum(isinstance(s, int) for s in selectors[:k])
            result = self._dynamic_subscript(result, k - dropped, index_expr)
        return result

    def _index_value(self, x: object) -> int | None:
        if isinstance(x, ir.IntLiteral):
            return x.value
        if isinstance(x, ir.BoolLiteral):  # an array indexed by Boolean: false is 1, true is 2
            return 2 if x.value else 1
        if isinstance(x, ir.RealLiteral) and float(x.value).is_integer():
            return int(x.value)
        if is_literal(x):
            return None
        try:
            value = self.tr.evaluate_ir(x, structural=True)
        except (NotConstant, EvaluationFailed):
            return None
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not float(value).is_integer():
            return None
        return int(value)

    def _dynamic_subscript(self, value: Val, axis: int, index: ir.Expr) -> Val:
        """``a[k]`` with ``k`` known only at run time: ``if k == 1 then a[1] elseif ...``."""
        n = value.shape[axis]
        moved = np.moveaxis(value.data, axis, 0)
        out = np.empty(moved.shape[1:], dtype=object)
        for position in np.ndindex(*moved.shape[1:]) if moved.shape[1:] else [()]:
            expr = moved[(n - 1,) + position]
            for k in range(n - 2, -1, -1):
                expr = if_expr(binary("==", index, ir.IntLiteral(k + 1)), moved[(k,) + position], expr)
            out[position] = expr
        return Val(out, value.type)

    # ---------------------------------------------------------------------------------------
    # operators

    def _promote(self, items: list[Val]) -> list[Val]:
        types = {v.type for v in items}
        if types == {REAL, INTEGER}:
            return [Val(v.data, REAL) for v in items]
        return items

    def unary(self, op: str, v: Val, span: ast.Span | None) -> Val:
        if v.type.startswith("record:"):
            result = overloading.apply(self.tr, {".-": "-", ".+": "+"}.get(op, op), [v], span)
            if result is not None:
                return result
        if op in ("-", ".-"):
            if not _numeric(v.type):
                raise FrontEndError(f"{at(span)}'-' of a {v.type}")
            return v.map(lambda x: unary("-", x))
        if op in ("+", ".+"):
            return v
        if op == "not":
            if v.type != BOOLEAN:
                raise FrontEndError(f"{at(span)}'not' of a {v.type}")
            return v.map(lambda x: unary("not", x))
        raise FrontEndError(f"{at(span)}unknown operator {op!r}")

    def binary(self, op: str, a: Val, b: Val, span: ast.Span | None) -> Val:
        if a.type.startswith("record:") or b.type.startswith("record:"):
            result = overloading.apply(self.tr, {".+": "+", ".-": "-", ".*": "*", "./": "/"}.get(op, op), [a, b],
                                       span)
            if result is not None:
                return result
        if op in ("and", "or"):
            if a.type != BOOLEAN or b.type != BOOLEAN:
                raise FrontEndError(f"{at(span)}'{op}' of a {a.type} and a {b.type}")
            return self._elementwise(op, a, b, BOOLEAN, span)
        if op in _RELATIONS:
            if a.shape or b.shape:
                raise FrontEndError(f"{at(span)}the relation '{op}' of arrays")
            if a.type.startswith("enum:") or b.type.startswith("enum:") or {a.type, b.type} <= {BOOLEAN}:
                pass
            elif a.type == STRING or b.type == STRING:
                x, y = a.item(), b.item()
                if isinstance(x, ir.StringLiteral) and isinstance(y, ir.StringLiteral) and op in ("==", "<>"):
                    return scalar(ir.BoolLiteral((x.value == y.value) == (op == "==")), BOOLEAN)
                raise FrontEndError(f"{at(span)}relations on Strings are supported only between Strings known at "
                                    "translation (== and <>)")
            return scalar(binary(op, a.item(), b.item()), BOOLEAN)
        if not (_numeric(a.type) and _numeric(b.type)):
            if op == "+" and a.type == STRING and b.type == STRING:
                return self._elementwise("+", a, b, STRING, span, strings=True)
            raise FrontEndError(f"{at(span)}'{op}' of a {a.type} and a {b.type}")
        result = REAL if REAL in (a.type, b.type) or op in ("/", "./", "^", ".^") else INTEGER
        if op in (".+", ".-", ".*", "./", ".^"):
            return self._elementwise(op[1:], a, b, result, span)
        if op in ("+", "-"):
            if a.shape != b.shape and a.shape and b.shape:
                raise FrontEndError(f"{at(span)}'{op}' of arrays of sizes {list(a.shape)} and {list(b.shape)}")
            return self._elementwise(op, a, b, result, span)
        if op == "*":
            return self._multiply(a, b, result, span)
        if op == "/":
            if b.shape:
                raise FrontEndError(f"{at(span)}division by an array")
            return self._elementwise("/", a, b, REAL, span)
        if op == "^":
            if a.shape:
                if len(a.shape) == 2 and a.shape[0] == a.shape[1] and b.is_scalar:
                    return self._matrix_power(a, b, span)
                raise FrontEndError(f"{at(span)}'^' of an array")
            return scalar(binary("^", a.item(), b.item()), REAL)
        raise FrontEndError(f"{at(span)}unknown operator {op!r}")

    def _elementwise(self, op: str, a: Val, b: Val, type_: str, span, strings: bool = False) -> Val:
        if a.shape == b.shape:
            out = np.empty(a.shape, dtype=object)
            for index in np.ndindex(*a.shape) if a.shape else [()]:
                out[index] = self._scalar_op(op, a.data[index], b.data[index], strings)
            return Val(out, type_)
        if a.is_scalar:
            return b.map(lambda y: self._scalar_op(op, a.item(), y, strings), type_)
        if b.is_scalar:
            return a.map(lambda x: self._scalar_op(op, x, b.item(), strings), type_)
        raise FrontEndError(f"{at(span)}'{op}' of arrays of sizes {list(a.shape)} and {list(b.shape)}")

    @staticmethod
    def _scalar_op(op: str, x: ir.Expr, y: ir.Expr, strings: bool = False) -> ir.Expr:
        if strings and isinstance(x, ir.StringLiteral) and isinstance(y, ir.StringLiteral):
            return ir.StringLiteral(x.value + y.value)
        return binary(op, x, y)

    def _multiply(self, a: Val, b: Val, type_: str, span) -> Val:
        if a.is_scalar or b.is_scalar:
            return self._elementwise("*", a, b, type_, span)
        A, B = a.data, b.data
        if A.ndim == 1 and B.ndim == 1:
            if A.shape != B.shape:
                raise FrontEndError(f"{at(span)}scalar product of vectors of sizes {A.shape[0]} and {B.shape[0]}")
            return scalar(_sum([binary("*", x, y) for x, y in zip(A, B)]), type_)
        if A.ndim == 2 and B.ndim == 1:
            if A.shape[1] != B.shape[0]:
                raise FrontEndError(f"{at(span)}matrix [{A.shape[0]}, {A.shape[1]}] times vector [{B.shape[0]}]")
            out = np.empty((A.shape[0],), dtype=object)
            for i in range(A.shape[0]):
                out[i] = _sum([binary("*", A[i, j], B[j]) for j in range(A.shape[1])])
            return Val(out, type_)
        if A.ndim == 1 and B.ndim == 2:
            if A.shape[0] != B.shape[0]:
                raise FrontEndError(f"{at(span)}vector [{A.shape[0]}] times matrix [{B.shape[0]}, {B.shape[1]}]")
            out = np.empty((B.shape[1],), dtype=object)
            for j in range(B.shape[1]):
                out[j] = _sum([binary("*", A[i], B[i, j]) for i in range(A.shape[0])])
            return Val(out, type_)
        if A.ndim == 2 and B.ndim == 2:
            if A.shape[1] != B.shape[0]:
                raise FrontEndError(f"{at(span)}matrix [{A.shape[0]}, {A.shape[1]}] times matrix "
                                    f"[{B.shape[0]}, {B.shape[1]}]")
            out = np.empty((A.shape[0], B.shape[1]), dtype=object)
            for i in range(A.shape[0]):
                for j in range(B.shape[1]):
                    out[i, j] = _sum([binary("*", A[i, k], B[k, j]) for k in range(A.shape[1])])
            return Val(out, type_)
        raise FrontEndError(f"{at(span)}'*' of arrays of sizes {list(a.shape)} and {list(b.shape)}")

    def _matrix_power(self, a: Val, b: Val, span) -> Val:
        try:
            n = literal_value(b.item())
        except ValueError:
            n = None
        if not isinstance(n, int) or n < 0:
            raise FrontEndError(f"{at(span)}a matrix power needs a non-negative Integer exponent")
        size = a.shape[0]
        result = builtins.identity_val(size)
        for _ in range(n):
            result = self._multiply(result, a, REAL, span)
        return result

    def if_expression(self, e: ast.IfExpression, scope: Node, env: Env) -> Val:
        # a condition known at translation chooses its branch before the others are looked at:
        # they may name what does not exist there (``if i == 1 then a else b[i - 1]``)
        pending = []
        for condition, value in e.branches:
            c = self.expand(condition, scope, env)
            if c.type != BOOLEAN or not c.is_scalar:
                raise FrontEndError(f"{at(e.span)}the condition of an if-expression must be a Boolean scalar")
            cond = self._evaluated_condition(c.item())
            if is_literal(cond):
                if literal_value(cond):
                    if not pending:
                        return self.expand(value, scope, env)
                    pending.append((None, value))
                    break
                continue
            pending.append((cond, value))
        else:
            pending.append((None, e.otherwise))
        if len(pending) == 1:
            return self.expand(pending[0][1], scope, env)
        result = self.expand(pending[-1][1], scope, env)
        for cond, value in reversed(pending[:-1]):
            then = self.expand(value, scope, env)
            items = self._promote([then, result])
            then, result = items[0], items[1]
            if then.shape != result.shape or then.type != result.type:
                # branches of different sizes: only a condition known at translation can choose
                try:
                    cond = from_python(bool(self.tr.evaluate_ir(cond, structural=True)))  # type: ignore[arg-type]
                except (NotConstant, EvaluationFailed):
                    pass
            if is_literal(cond):
                result = then if literal_value(cond) else result
                continue
            if then.shape != result.shape:
                raise FrontEndError(f"{at(e.span)}the branches of an if-expression have different sizes "
                                    f"{list(then.shape)} and {list(result.shape)}")
            out = np.empty(then.shape, dtype=object)
            for index in np.ndindex(*then.shape) if then.shape else [()]:
                out[index] = _if_element(cond, then.data[index], result.data[index], e.span)  # type: ignore[arg-type]
            result = Val(out, then.type)
        return result

    def _evaluated_condition(self, cond: object) -> object:
        """An if-expression's condition as its value where it reads only parameters declared
        ``annotation(Evaluate = true)`` or already structural (and constants): those are fixed at
        translation (MLS 18.3), and the branch not taken must not count for the structure of the
        equations (an adaptor's ``y1 = if use_pder then der(y) else 0``).  Else as it is."""
        if is_literal(cond) or isinstance(cond, (RecordValue, InstanceRef)):
            return cond
        from fmuexport.frontend.annotations import flag  # noqa: PLC0415

        names = {n.name for n in flat.expression_nodes(cond) if isinstance(n, ir.Ref)}
        if not names:
            return cond
        for name in names:
            info = self.tr._refs.get(name)
            if info is None:
                return cond
            component = info[0]
            if component.variability == "constant" or name in self.ctx.structural:
                continue
            if component.variability != "parameter" or not flag(component.decl.annotation, "Evaluate"):
                return cond
        try:
            return from_python(bool(self.tr.evaluate_ir(cond, structural=True)))  # type: ignore[arg-type]
        except (NotConstant, EvaluationFailed, TypeError):
            return cond

    def range(self, e: ast.Range, scope: Node, env: Env) -> Val:
        start = self.tr.evaluate_structural(e.start, scope, "the start of a range", env)
        stop = self.tr.evaluate_structural(e.stop, scope, "the end of a range", env)
        step = 1 if e.step is None else self.tr.evaluate_structural(e.step, scope, "the step of a range", env)
        values = builtins.range_values(start, step, stop, e.span)
        type_ = INTEGER if all(isinstance(x, int) and not isinstance(x, bool) for x in (start, step, stop)) else REAL
        out = np.empty((len(values),), dtype=object)
        for k, v in enumerate(values):
            out[k] = from_python(v)
        return Val(out, type_)

    def comprehension(self, body: ast.Expr, iterators: tuple[ast.Iterator, ...], scope: Node, env: Env,
                      span) -> Val:
        ranges = [self.iterator_values(it, scope, env) for it in iterators]
        items = []
        shape = tuple(len(r) for r in ranges)
        for combination in itertools.product(*ranges):
            inner = dict(env)
            for it, v in zip(iterators, combination):
                inner[it.name] = v
            items.append(self.expand(body, scope, inner))
        if not items:
            return Val(np.empty(shape, dtype=object), REAL)
        stacked = make_array(self._promote(items))
        return Val(stacked.data.reshape(shape + items[0].shape), stacked.type)

    def iterator_values(self, it: ast.Iterator, scope: Node, env: Env) -> list[Val]:
        """The values the iterator takes, in order."""
        if it.range is None:
            raise FrontEndError(f"{at(it.span)}a 'for {it.name}' without 'in' (the range deduced from its use) "
                                "is not supported")
        enum = self._type_range(it.range, scope)
        if enum is not None:
            return enum
        values = self.expand(it.range, scope, env)
        if len(values.shape) != 1:
            if values.is_scalar and values.type.startswith("enum:"):
                raise FrontEndError(f"{at(it.span)}iterating over an enumeration type is not supported")
            raise FrontEndError(f"{at(it.span)}the range of {it.name} must be a vector")
        result = []
        for x in values.data.flat:
            if not is_literal(x):
                try:
                    x = from_python(self.tr.evaluate_ir(x, structural=True))
                except (NotConstant, EvaluationFailed):
                    raise FrontEndError(f"{at(it.span)}the range of {it.name} must be known at translation") from None
            result.append(scalar(x, values.type))
        return result

    def _type_range(self, e: ast.Expr, scope: Node) -> list[Val] | None:
        """``for e in E`` (an enumeration type) or ``for b in Boolean``: every value of the type."""
        if not isinstance(e, ast.ComponentRef) or any(p.subscripts for p in e.parts):
            return None
        t = self.class_named(e, scope)
        if isinstance(t, Enumeration):
            return [scalar(ir.IntLiteral(k), t.type_name) for k in range(1, len(t.literals) + 1)]
        if isinstance(t, Builtin) and t.name == "Boolean":
            return [scalar(ir.BoolLiteral(False), BOOLEAN), scalar(ir.BoolLiteral(True), BOOLEAN)]
        return None

    def class_named(self, e: ast.ComponentRef, scope: Node):
        """The class a component reference names, where it names one (else None)."""
        try:
            found = (self.ctx.resolve_global((e.parts[0].name,), e.span) if e.fully_qualified
                     else scope.lookup_simple(e.parts[0].name))
            if found is None or found.kind == "literal" or (found.kind == "element" and not found.element.is_class):
                return None
            return scope.lookup_type(ast.Name(tuple(p.name for p in e.parts), e.fully_qualified, e.span))
        except FrontEndError:
            return None

    def matrix(self, rows, scope: Node, env: Env, span) -> Val:
        """``[a, b; c, d]``: each row concatenated along dimension 2, the rows along 1."""
        row_values = []
        for row in rows:
            items = [builtins.promote_to_matrix(self.expand(x, scope, env)) for x in row]
            items = self._promote(items)
            try:
                row_values.append(builtins.concatenate(items, axis=1))
            except ValueError as error:
                raise FrontEndError(f"{at(span)}{error}") from None
        try:
            return builtins.concatenate(self._promote(row_values), axis=0)
        except ValueError as error:
            raise FrontEndError(f"{at(span)}{error}") from None

    # ---------------------------------------------------------------------------------------
    # calls

    def call(self, e: ast.Call, scope: Node, env: Env) -> Val:
        name = e.function
        if len(name.parts) == 2 and name.parts[0].name == "Connections":
            raise FrontEndError(f"{at(e.span)}overdetermined connectors ({name}(), Modelica 3.6, 9.4) are not "
                                "supported")
        simple = name.parts[0].name if len(name.parts) == 1 else None
        if simple in ("der", "initial", "terminal", "pure", "sample", "pre", "edge", "change") or simple in \
                builtins.OPERATORS:
            target = None
        else:
            target = self.function_target(name, scope)
        if target is None:
            if simple is None or (simple not in builtins.OPERATORS and simple not in builtins.FUNCTIONS):
                raise FrontEndError(f"{at(e.span)}function {name} not found (looking it up from {scope.qualified})")
            return builtins.expand_builtin(self, simple, e, scope, env)
        return self.user_call(target, e, scope, env)

    def function_target(self, name: ast.ComponentRef, scope: Node) -> Node | Enumeration | None:
        """The class a call names (a function, a record constructor, an enumeration type), or
        None where the name is no class that look-up finds (a built-in function)."""
        parts = tuple(p.name for p in name.parts)
        if any(p.subscripts for p in name.parts):
            raise FrontEndError(f"{at(name.span)}a subscripted function name {name}")
        if name.fully_qualified:
            if len(parts) == 1 and self.ctx.global_name(parts[0]) is None:
                return None  # .sin(u): the built-in function, past any library's sin
            found: Found | None = self.ctx.resolve_global(parts[:1], name.span)
        else:
            found = scope.lookup_simple(parts[0])
        if found is None:
            return None
        if found.kind == "builtin":
            return found.node if isinstance(found.node, Enumeration) else None
        if found.kind == "element" and not found.element.is_class:  # type: ignore[union-attr]
            if len(parts) == 1:
                return None  # a component named like a built-in function
            component_owner = found.owner
            if component_owner is not None and component_owner.path is not None:
                raise FrontEndError(f"{at(name.span)}calling {name} through a component is not supported")
            return None
        current = self.ctx.as_class(found, name.span, str(name))
        for part in parts[1:]:
            if not isinstance(current, Node):
                raise FrontEndError(f"{at(name.span)}{name}: {current.type_name} has no element {part!r}")
            element = current.find(part)
            if element is None or not element.is_class:
                raise FrontEndError(f"{at(name.span)}function {name} not found: {current.qualified} has no class "
                                    f"{part!r}")
            current = current.class_node(element)
        if isinstance(current, Builtin):
            return None
        return current

    def user_call(self, target: Node | Enumeration, e: ast.Call, scope: Node, env: Env) -> Val:
        if isinstance(target, Enumeration):
            raise FrontEndError(f"{at(e.span)}calling the enumeration type {target.qualified} is not supported")
        if target.restriction == "operator record" and overloading.candidates(target, "'constructor'"):
            if e.named:
                raise FrontEndError(f"{at(e.span)}named arguments of the constructor of {target.qualified}")
            value = overloading.construct(self.tr, target, [self.expand(a, scope, env) for a in e.args], e.span)
            if value is None:
                raise FrontEndError(f"{at(e.span)}no constructor of {target.qualified} takes these arguments")
            return value
        if target.restriction in ("record", "operator record"):
            return self.tr.record_constructor(target, e, scope, env)
        if target.restriction not in ("function", "operator function"):
            raise FrontEndError(f"{at(e.span)}{target.qualified} is a {target.restriction}, not a function")
        function = self.tr.function(target, e.span)
        args = self.arguments(function, target, e, scope, env)
        return self.tr.call_value(function, target, args, e.span)

    def arguments(self, function: flat.Function, target: Node, e: ast.Call, scope: Node, env: Env) -> list[Val]:
        """The values of the function's flat inputs for the call ``e``: the arguments in the order
        of the declared inputs, defaults filled in, a record argument field by field."""
        if e.iterators:
            raise FrontEndError(f"{at(e.span)}a reduction over the user function {function.name} is not supported")
        from fmuexport.frontend.functions import flat_arguments  # noqa: PLC0415 -- the two modules call each other

        self.tr.function(target, e.span)
        declared = self.tr._function_info[function.name].declared_inputs()
        names = [n for n, _ in declared]
        given: dict[str, Val] = {}
        if len(e.args) > len(names):
            raise FrontEndError(f"{at(e.span)}{function.name} takes {len(names)} input(s), {len(e.args)} given")
        for value, name in zip(e.args, names):
            if isinstance(value, ast.FunctionArgument):
                raise FrontEndError(f"{at(e.span)}a function as an argument ({function.name}) is not supported")
            given[name] = self.expand(value, scope, env)
        for key, value in e.named:
            if key not in names:
                raise FrontEndError(f"{at(e.span)}{function.name} has no input {key!r}")
            if key in given:
                raise FrontEndError(f"{at(e.span)}the input {key!r} of {function.name} is given twice")
            given[key] = self.expand(value, scope, env)
        args = []
        for name in names:
            if name not in given:
                default = self.tr.input_default(target, name)
                if default is None:
                    raise FrontEndError(f"{at(e.span)}the input {name!r} of {function.name} is not given "
                                        "and has no default")
                expr, default_scope = default
                given[name] = self.expand(expr, default_scope, dict(given))
            args.append(given[name])
        return flat_arguments(self.tr, function, args, e.span)


def _if_element(condition: ir.Expr, a: object, b: object, span) -> object:
    """``if condition then a else b`` of one element: a record field by field."""
    if isinstance(a, RecordValue) or isinstance(b, RecordValue):
        if not (isinstance(a, RecordValue) and isinstance(b, RecordValue)) or a.fields.keys() != b.fields.keys():
            raise FrontEndError(f"{at(span)}the branches of an if-expression are records of different types")
        fields = {}
        for name, va in a.fields.items():
            vb = b.fields[name]
            if va.shape != vb.shape:
                raise FrontEndError(f"{at(span)}the field {name} has different sizes in the two branches")
            out = np.empty(va.shape, dtype=object)
            for index in np.ndindex(*va.shape) if va.shape else [()]:
                out[index] = _if_element(condition, va.data[index], vb.data[index], span)
            fields[name] = Val(out, va.type)
        return RecordValue(a.type, fields)
    return if_expr(condition, a, b)  # type: ignore[arg-type]


def _as_scalar(x: object) -> np.ndarray:
    data = np.empty((), dtype=object)
    data[()] = x[()] if isinstance(x, np.ndarray) else x
    return data


def _sum(terms: list[ir.Expr]) -> ir.Expr:
    if not terms:
        return ir.IntLiteral(0)
    total = terms[0]
    for t in terms[1:]:
        total = binary("+", total, t)
    return total
