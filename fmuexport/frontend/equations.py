"""Equations, when-clauses, assertions and algorithms of the instance tree, as flat ones.

:class:`Flattener` takes each instance node with its base classes' nodes (each section in
the scope it is written in) and writes: equations element by element (``x = A*y`` as the scalar
equations it stands for; a record equation field by field); ``for``-equations unrolled;
``if``-equations whose conditions are known at translation as the branch they choose (the
parameters read become structural), the others as equations over if-expressions;
``when``-equations as ``ir.When`` clauses; ``assert`` as ``ir.Assert``; ``connect`` collected
for :mod:`~fmuexport.frontend.connections`; algorithm sections through
:mod:`~fmuexport.frontend.algorithms`.
"""

from __future__ import annotations

import itertools
from typing import TYPE_CHECKING

import numpy as np
from modelica import ir
from modelica.ir.flat import FlatVariable

from fmuexport import flat
from fmuexport.frontend import algorithms, expandable
from fmuexport.frontend.errors import DisabledComponent, FrontEndError, at
from fmuexport.frontend.evaluate import EvaluationFailed, NotConstant
from fmuexport.frontend.expand import Env, ir_span
from fmuexport.frontend.scope import Node
from fmuexport.frontend.values import BOOLEAN, InstanceRef, RecordValue, Val, binary, if_expr, is_literal, literal_value
from fmuexport.syntax import ast

if TYPE_CHECKING:
    from fmuexport.frontend.translate import Translator

__all__ = ["Connect", "Flattener", "equal_values"]


class Connect:
    """One ``connect(a, b)`` written in ``scope``: the elements it joins, pairwise."""

    def __init__(self, a: Val, b: Val, scope: Node, span: ast.Span | None) -> None:
        self.a, self.b, self.scope, self.span = a, b, scope, span


def equal_values(lhs: Val, rhs: Val, span: ast.Span | None, what: str = "equation") -> list[tuple[ir.Expr, ir.Expr]]:
    """The scalar pairs ``(l, r)`` of ``lhs = rhs``: element by element, records field by field."""
    if lhs.shape != rhs.shape:
        raise FrontEndError(f"{at(span)}the two sides of the {what} have sizes {list(lhs.shape)} and {list(rhs.shape)}")
    pairs: list[tuple[ir.Expr, ir.Expr]] = []
    for index in np.ndindex(*lhs.shape) if lhs.shape else [()]:
        a, b = lhs.data[index], rhs.data[index]
        if isinstance(a, RecordValue) or isinstance(b, RecordValue):
            if not (isinstance(a, RecordValue) and isinstance(b, RecordValue)):
                raise FrontEndError(f"{at(span)}a record on one side of the {what} only")
            for name, field in a.fields.items():
                if name not in b.fields:
                    raise FrontEndError(f"{at(span)}the record {b.type} has no field {name!r}")
                pairs += equal_values(field, b.fields[name], span, what)
            continue
        if isinstance(a, InstanceRef) or isinstance(b, InstanceRef):
            raise FrontEndError(f"{at(span)}a component that is not a record in an {what} (use connect())")
        pairs.append((a, b))
    return pairs


class Flattener:
    """Collects the flat equations of the instances (see the module docstring)."""

    def __init__(self, tr: Translator) -> None:
        self.tr = tr
        self.ex = tr.expander
        self.equations: list[ir.Equal] = []
        self.initial_equations: list[ir.Equal] = []
        self.whens: list[ir.When] = []
        self.asserts: list[ir.Assert] = []
        self.connects: list[Connect] = []
        self.bus_pairs: list = []  # expandable connectors connected to each other
        self.external_objects: list[flat.ExternalObject] = []

    # ---------------------------------------------------------------------------------------
    # instances

    def instance(self, node: Node) -> None:
        """Every equation and algorithm section of ``node`` and its base classes."""
        seen: set[int] = set()
        for scope in _sections(node):
            if id(scope.definition) in seen:
                continue
            seen.add(id(scope.definition))
            composition = scope.definition.composition
            if composition is None:
                continue
            for section in composition.equations:
                target = self.initial_equations if section.initial else self.equations
                for eq in section.equations:
                    self.equation(eq, scope, {}, target, initial=section.initial)
            for section in composition.algorithms:
                algorithms.flatten_algorithm(self, section, scope)

    # ---------------------------------------------------------------------------------------
    # equations

    def equation(self, eq: ast.Equation, scope: Node, env: Env, out: list[ir.Equal], initial: bool = False) -> None:
        match eq:
            case ast.Equality(lhs=ast.OutputList() as lhs, rhs=rhs):
                self.multiple_outputs(lhs, rhs, scope, env, out, eq.span)
            case ast.Equality(lhs=lhs, rhs=rhs):
                left, right = self.ex.expand(lhs, scope, env), self.ex.expand(rhs, scope, env)
                for a, b in equal_values(left, right, eq.span):
                    out.append(ir.Equal(a, b, ir_span(eq.span)))
            case ast.Connect(a=a, b=b):
                if initial:
                    raise FrontEndError(f"{at(eq.span)}connect() in an initial equation section")
                try:
                    ends = expandable.connect_ends(self, a, b, scope, env, eq.span)
                except DisabledComponent:
                    return  # a connect to a disabled conditional component is removed
                if all(isinstance(x, InstanceRef) and expandable.is_expandable(x.node)
                       for v in ends for x in v.data.flat) and ends[0].shape == ends[1].shape:
                    for x, y in zip(ends[0].data.flat, ends[1].data.flat):
                        self.bus_pairs.append((x.node, y.node, scope, eq.span))
                    return
                self.connects.append(Connect(ends[0], ends[1], scope, eq.span))
            case ast.CallEquation(call=call):
                self.call_equation(call, scope, env, eq.span)
            case ast.IfEquation():
                self.if_equation(eq, scope, env, out, initial)
            case ast.ForEquation(iterators=iterators, body=body):
                for inner in self.iterations(iterators, scope, env):
                    for e in body:
                        self.equation(e, scope, inner, out, initial)
            case ast.WhenEquation():
                if initial:
                    raise FrontEndError(f"{at(eq.span)}a when-equation in an initial equation section")
                self.when(eq, scope, env)
            case _:
                raise FrontEndError(f"{at(getattr(eq, 'span', None))}the equation {type(eq).__name__} is not supported")

    def iterations(self, iterators: tuple[ast.Iterator, ...], scope: Node, env: Env):
        """Each combination of the iterators' values, as an environment."""
        ranges = []
        current = dict(env)
        for it in iterators:
            ranges.append((it.name, self.ex.iterator_values(it, scope, current)))
        for combination in itertools.product(*(values for _, values in ranges)):
            inner = dict(env)
            for (name, _), value in zip(ranges, combination):
                inner[name] = value
            yield inner

    def multiple_outputs(self, lhs: ast.OutputList, rhs: ast.Expr, scope: Node, env: Env, out: list, span) -> None:
        """``(a, b) = f(x)``: each target equals its output of the call."""
        if not isinstance(rhs, ast.Call):
            raise FrontEndError(f"{at(span)}the right side of (a, b) = ... must be a function call")
        outputs = self.tr.output_values(rhs, scope, env, len(lhs.items))
        for target, value in zip(lhs.items, outputs):
            if target is None:
                continue
            for a, b in equal_values(self.ex.expand(target, scope, env), value, span):
                out.append(ir.Equal(a, b, ir_span(span)))

    def call_equation(self, call: ast.Call, scope: Node, env: Env, span) -> None:
        name = str(call.function)
        if name.startswith("Connections."):
            raise FrontEndError(f"{at(span)}overdetermined connectors ({name}(), Modelica 3.6, 9.4) are not "
                                "supported")
        if name == "assert":
            self.asserts.append(self.assertion(call, scope, env, span))
            return
        if name in ("terminate", "reinit"):
            raise FrontEndError(f"{at(span)}{name}() outside a when-clause")
        self.check_call(call, scope, env, span)

    def check_call(self, call: ast.Call, scope: Node, env: Env, span) -> None:
        """A call of a function without outputs, for its assertions (``isValidTable(table)``):
        run at translation, its arguments becoming structural; refused where it cannot be."""
        from fmuexport.frontend.interpreter import InterpreterError, call_function

        target = self.ex.function_target(call.function, scope)
        if target is None or not isinstance(target, Node) or target.restriction != "function":
            raise FrontEndError(f"{at(span)}{call.function}() is not a function")
        function = self.tr.function(target, span)
        if function.outputs:
            raise FrontEndError(f"{at(span)}the result of {function.name}() is not used")
        args = self.ex.arguments(function, target, call, scope, env)
        try:
            values = [self.tr.evaluate_ir(a.item(), structural=True) if a.is_scalar else _array_value(self.tr, a)
                      for a in args]
            call_function(function, values, self.tr.functions)
        except InterpreterError as error:
            if "assertion failed" in str(error):
                raise FrontEndError(f"{at(span)}{function.name}(): {error}") from None
            raise FrontEndError(f"{at(span)}the call {function.name}() for its effect is supported only where it can "
                                f"run at translation ({error})") from None
        except (NotConstant, EvaluationFailed) as error:
            raise FrontEndError(f"{at(span)}the call {function.name}() for its effect is supported only where its "
                                f"arguments are known at translation ({error})") from None

    def assertion(self, call: ast.Call, scope: Node, env: Env, span) -> ir.Assert:
        args = dict(zip(("condition", "message", "level"), call.args))
        args.update(call.named)
        if "condition" not in args or "message" not in args:
            raise FrontEndError(f"{at(span)}assert(condition, message) needs both")
        condition = self.ex.expand(args["condition"], scope, env)
        if condition.type != BOOLEAN or not condition.is_scalar:
            raise FrontEndError(f"{at(span)}the condition of assert() must be a Boolean scalar")
        message = self.ex.expand(args["message"], scope, env).item()
        if not isinstance(message, ir.StringLiteral):
            message = ir.StringLiteral("assertion failed")
        level = self.ex.expand(args["level"], scope, env).item() if "level" in args else None
        return ir.Assert(condition.item(), message, level, ir_span(span))  # type: ignore[arg-type]

    def decided(self, condition: ast.Expr, scope: Node, env: Env, span) -> tuple[bool | None, ir.Expr]:
        """The value of a condition where it is known at translation (the parameters it reads
        then become structural), else None, and its flat expression."""
        value = self.ex.expand(condition, scope, env)
        if value.type != BOOLEAN or not value.is_scalar:
            raise FrontEndError(f"{at(span)}a condition must be a Boolean scalar")
        x = value.item()
        if is_literal(x):
            return bool(literal_value(x)), x  # type: ignore[return-value]
        try:
            result = self.tr.evaluate_ir(x, structural=True)  # type: ignore[arg-type]
        except (NotConstant, EvaluationFailed):
            return None, x  # type: ignore[return-value]
        return bool(result), x  # type: ignore[return-value]

    def if_equation(self, eq: ast.IfEquation, scope: Node, env: Env, out: list, initial: bool) -> None:
        branches: list[tuple[ir.Expr | None, tuple]] = []
        for condition, body in eq.branches:
            value, expr = self.decided(condition, scope, env, eq.span)
            if value is False:
                continue
            if value is True:
                branches.append((None, body))
                break
            branches.append((expr, body))
        else:
            branches.append((None, eq.otherwise))
        if len(branches) == 1:
            for e in branches[0][1]:
                self.equation(e, scope, env, out, initial)
            return
        # conditions known only at run time: every branch the same number of equations, each
        # k-th equation of the branches one equation over an if-expression
        flattened: list[tuple[ir.Expr | None, list[ir.Equal]]] = []
        for condition, body in branches:
            equations: list[ir.Equal] = []
            saved = (len(self.connects), len(self.asserts), len(self.whens))
            for e in body:
                self.equation(e, scope, env, equations, initial)
            if len(self.connects) != saved[0]:
                raise FrontEndError(f"{at(eq.span)}connect() inside an if-equation whose condition is not known at "
                                    "translation")
            if len(self.whens) != saved[2]:
                raise FrontEndError(f"{at(eq.span)}a when-equation inside an if-equation whose condition is not known "
                                    "at translation")
            flattened.append((condition, equations))
        counts = {len(eqs) for _, eqs in flattened}
        if len(counts) != 1:
            raise FrontEndError(f"{at(eq.span)}the branches of an if-equation whose conditions are not known at "
                                f"translation have different numbers of equations ({sorted(counts)})")
        for k in range(counts.pop()):
            out.append(_merge([(c, eqs[k]) for c, eqs in flattened], eq.span))

    # ---------------------------------------------------------------------------------------
    # when

    def when(self, eq: ast.WhenEquation, scope: Node, env: Env) -> None:
        condition = eq.branches[0][0]
        if len(eq.branches) == 1 and isinstance(condition, ast.Call) and str(condition.function) == "terminal":
            self.tr.ctx.warn(f"{at(eq.span)}'when terminal()' is not run by the FMU (its equations would hold only "
                             "when the simulation ends)")
            return
        branches = []
        for condition, body in eq.branches:
            c = self.when_condition(condition, scope, env, eq.span)
            statements: list = []
            for e in body:
                self.when_body(e, scope, env, statements)
            branches.append(ir.WhenBranch(c, tuple(statements)))
        self.whens.append(ir.When(tuple(branches)))

    def when_condition(self, condition: ast.Expr, scope: Node, env: Env, span) -> ir.Expr:
        value = self.ex.expand(condition, scope, env)
        if value.type != BOOLEAN:
            raise FrontEndError(f"{at(span)}a when-condition must be Boolean")
        if value.is_scalar:
            return value.item()  # type: ignore[return-value]
        return ir.Array(tuple(value.data.flat))

    def when_body(self, e: ast.Equation, scope: Node, env: Env, statements: list) -> None:
        match e:
            case ast.Equality(lhs=ast.OutputList() as lhs, rhs=rhs):
                if not isinstance(rhs, ast.Call):
                    raise FrontEndError(f"{at(e.span)}the right side of (a, b) = ... must be a function call")
                outputs = self.tr.output_values(rhs, scope, env, len(lhs.items))
                for target, value in zip(lhs.items, outputs):
                    if target is not None:
                        self._assign(self.ex.expand(target, scope, env), value, statements, e.span)
            case ast.Equality(lhs=lhs, rhs=rhs):
                self._assign(self.ex.expand(lhs, scope, env), self.ex.expand(rhs, scope, env), statements, e.span)
            case ast.CallEquation(call=call) if str(call.function) == "reinit":
                if len(call.args) != 2:
                    raise FrontEndError(f"{at(e.span)}reinit(x, expr) takes two arguments")
                target, value = self.ex.expand(call.args[0], scope, env), self.ex.expand(call.args[1], scope, env)
                for a, b in equal_values(target, value, e.span, "reinit"):
                    if not isinstance(a, ir.Ref):
                        raise FrontEndError(f"{at(e.span)}reinit() of something that is not a variable")
                    statements.append(ir.Reinit(a, b))
            case ast.CallEquation(call=call) if str(call.function) == "assert":
                statements.append(self.assertion(call, scope, env, e.span))
            case ast.CallEquation(call=call) if str(call.function) == "terminate":
                message = self.ex.expand(call.args[0], scope, env).item() if call.args else ir.StringLiteral("")
                statements.append(ir.CallStatement((), ir.Call("terminate", (message,)), ir_span(e.span)))
            case ast.IfEquation():
                self._when_if(e, scope, env, statements)
            case ast.ForEquation(iterators=iterators, body=body):
                for inner in self.iterations(iterators, scope, env):
                    for x in body:
                        self.when_body(x, scope, inner, statements)
            case ast.WhenEquation():
                raise FrontEndError(f"{at(e.span)}a when-equation inside a when-equation")
            case _:
                raise FrontEndError(f"{at(getattr(e, 'span', None))}{type(e).__name__} inside a when-equation is not "
                                    "supported")

    def _assign(self, target: Val, value: Val, statements: list, span) -> None:
        for a, b in equal_values(target, value, span, "when-equation"):
            if not isinstance(a, ir.Ref):
                raise FrontEndError(f"{at(span)}the left side of an equation in a when-clause must be a variable")
            statements.append(ir.Assign(a, b))

    def _when_if(self, e: ast.IfEquation, scope: Node, env: Env, statements: list) -> None:
        """An if-equation in a when-clause: each variable it assigns gets an if-expression over
        the branches (keeping its value, ``pre(v)``, where a branch does not assign it)."""
        branches = []
        for condition, body in e.branches:
            value, expr = self.decided(condition, scope, env, e.span)
            if value is False:
                continue
            branches.append((expr if value is None else None, body))
            if value is True:
                break
        else:
            branches.append((None, e.otherwise))
        if branches and branches[0][0] is None:
            for x in branches[0][1]:
                self.when_body(x, scope, env, statements)
            return
        assigned: list[dict[str, ir.Expr]] = []
        order: list[str] = []
        refs: dict[str, ir.Ref] = {}
        for _, body in branches:
            inner: list = []
            for x in body:
                self.when_body(x, scope, env, inner)
            values = {}
            for s in inner:
                if not isinstance(s, ir.Assign):
                    raise FrontEndError(f"{at(e.span)}only equations (no reinit or assert) inside an if-equation of a "
                                        "when-clause are supported")
                values[s.target.name] = s.value
                refs[s.target.name] = s.target
                if s.target.name not in order:
                    order.append(s.target.name)
            assigned.append(values)
        for name in order:
            result: ir.Expr = assigned[-1].get(name, ir.Call("pre", (refs[name],)))
            for (condition, _), values in zip(reversed(branches[:-1]), reversed(assigned[:-1])):
                result = if_expr(condition, values.get(name, ir.Call("pre", (refs[name],))), result)  # type: ignore[arg-type]
            statements.append(ir.Assign(refs[name], result))

    # ---------------------------------------------------------------------------------------
    # results

    def connections(self, equations: list[ir.Equal]) -> None:
        self.equations.extend(equations)

    def binding_equations(self, variables: list[FlatVariable]) -> list[ir.Equal]:
        """``x = expr`` for each variable declared with a binding (``Real y = 2*x``)."""
        out = []
        for v in variables:
            if v.variability in ("parameter", "constant"):
                continue
            info = self.tr._refs.get(v.name)
            if info is None:
                continue
            component, index = info
            b = self.tr.element_binding(component, index)
            if b is not None:
                out.append(ir.Equal(ir.Ref(component.element_parts(index)), b, ir_span(component.span)))
        return out


def _array_value(tr, a: Val):
    return np.array([tr.evaluate_ir(x, structural=True) for x in a.data.flat]).reshape(a.shape)


def _sections(node: Node):
    yield node
    for base in node.bases:
        yield from _sections(base)


def _merge(branches: list[tuple[ir.Expr | None, ir.Equal]], span) -> ir.Equal:
    """The k-th equations of the branches of an if-equation as one: ``lhs = if c then r1 else
    r2`` where the left sides agree, else ``0 = if c then l1 - r1 else l2 - r2``."""
    lhs = branches[0][1].lhs
    if all(eq.lhs == lhs for _, eq in branches):
        result = branches[-1][1].rhs
        for condition, eq in reversed(branches[:-1]):
            result = if_expr(condition, eq.rhs, result)  # type: ignore[arg-type]
        return ir.Equal(lhs, result, ir_span(span))
    result = binary("-", branches[-1][1].lhs, branches[-1][1].rhs)
    for condition, eq in reversed(branches[:-1]):
        result = if_expr(condition, binary("-", eq.lhs, eq.rhs), result)  # type: ignore[arg-type]
    return ir.Equal(ir.IntLiteral(0), result, ir_span(span))
