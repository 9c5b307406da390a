"""Algorithm sections of models, as equations and when-clauses (Modelica 3.6, 11.1).

An algorithm section computes the variables it assigns from the others; run symbolically, it
is one equation per variable assigned, ``v = <what the statements leave in v>``: an assignment
replaces the variable's value, a later statement reading it reads that value, an ``if``
statement leaves if-expressions, a ``for`` loop whose range is known at translation is
unrolled.  ``when``-statements become when-clauses (their statements run in order at the
event), ``assert`` an assertion.  A variable that a path through the section leaves unassigned
keeps ``pre(v)`` (discrete variables: their value before the event, as the specification
initializes them); a continuous one must be assigned on every path.  ``while`` loops and
``break``/``return`` in a model's algorithm are refused.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from modelica import ir

from fmuexport.frontend.errors import FrontEndError, at
from fmuexport.frontend.expand import Env, ir_span
from fmuexport.frontend.values import Val, binary, if_expr, substitute
from fmuexport.syntax import ast

if TYPE_CHECKING:
    from fmuexport.frontend.equations import Flattener
    from fmuexport.frontend.scope import Node

__all__ = ["flatten_algorithm", "reference_names"]


class _Run:
    """The symbolic state of one algorithm section: each variable assigned, its value now."""

    def __init__(self, fl: Flattener, scope: Node, initial: bool, in_when: bool = False) -> None:
        self.fl, self.scope, self.initial, self.in_when = fl, scope, initial, in_when
        self.values: dict[str, ir.Expr] = {}
        self.refs: dict[str, ir.Ref] = {}
        self.order: list[str] = []

    def read(self, v: Val) -> Val:
        return v.map(lambda x: substitute(x, self.values))

    def expand(self, e: ast.Expr, env: Env) -> Val:
        return self.read(self.fl.ex.expand(e, self.scope, env))

    def assign(self, target: Val, value: Val, span) -> None:
        from fmuexport.frontend.equations import equal_values

        for a, b in equal_values(target, value, span, "assignment"):
            if not isinstance(a, ir.Ref):
                raise FrontEndError(f"{at(span)}the target of an assignment must be a variable")
            if a.name not in self.refs:
                self.order.append(a.name)
            self.values[a.name] = b
            self.refs[a.name] = a

    def assign_dynamic(self, target: ast.Expr, value: ast.Expr, env: Env, span) -> bool:
        """``buf[k] := u`` with ``k`` known only at run time: each element ``buf[i]`` becomes
        ``if k == i then u else <its value so far>``.  False where the target's subscripts are
        all known at translation (an ordinary assignment)."""
        if not isinstance(target, ast.ComponentRef) or not target.parts[-1].subscripts:
            return False
        last = target.parts[-1]
        if len(last.subscripts) != 1 or isinstance(last.subscripts[0], ast.Colon):
            return False
        index = self.expand(last.subscripts[0], env)
        if not index.is_scalar or self.fl.ex._index_value(index.item()) is not None:
            return False
        base_ref = ast.ComponentRef(target.parts[:-1] + (ast.RefPart(last.name),), target.fully_qualified, target.span)
        base = self.fl.ex.expand(base_ref, self.scope, env)
        if len(base.shape) != 1:
            raise FrontEndError(f"{at(span)}a subscript known only at run time on an array of "
                                f"{len(base.shape)} dimensions")
        v = self.expand(value, env)
        if not v.is_scalar:
            raise FrontEndError(f"{at(span)}an array assigned to an element chosen at run time")
        k = index.item()
        for i, element in enumerate(base.data.flat, 1):
            if not isinstance(element, ir.Ref):
                raise FrontEndError(f"{at(span)}the target of an assignment must be a variable")
            current = self.values.get(element.name, ir.Call("pre", (element,)))
            if element.name not in self.refs:
                self.order.append(element.name)
            self.values[element.name] = if_expr(binary("==", k, ir.IntLiteral(i)), v.item(), current)
            self.refs[element.name] = element
        return True

    def run(self, statements: tuple[ast.Statement, ...], env: Env) -> None:
        for s in statements:
            self.statement(s, env)

    def statement(self, s: ast.Statement, env: Env) -> None:
        match s:
            case ast.Assignment(target=ast.OutputList(items=items), value=value):
                if not isinstance(value, ast.Call):
                    raise FrontEndError(f"{at(s.span)}the right side of (a, b) := ... must be a function call")
                outputs = self.fl.tr.output_values(value, self.scope, env, len(items))
                for target, out in zip(items, outputs):
                    if target is not None:
                        self.assign(self.fl.ex.expand(target, self.scope, env), self.read(out), s.span)
            case ast.Assignment(target=target, value=value):
                if not self.assign_dynamic(target, value, env, s.span):
                    self.assign(self.fl.ex.expand(target, self.scope, env), self.expand(value, env), s.span)
            case ast.CallStatement(call=call) if str(call.function) == "assert":
                a = self.fl.assertion(call, self.scope, env, s.span)
                self.fl.asserts.append(ir.Assert(substitute(a.condition, self.values), a.message, a.level, a.span))
            case ast.CallStatement(call=call):
                self.fl.check_call(call, self.scope, env, s.span)
            case ast.IfStatement():
                self.if_statement(s, env)
            case ast.ForStatement(iterators=iterators, body=body):
                for inner in self.fl.iterations(iterators, self.scope, env):
                    self.run(body, inner)
            case ast.WhenStatement():
                if self.initial:
                    raise FrontEndError(f"{at(s.span)}a when-statement in an initial algorithm")
                self.when(s, env)
            case ast.WhileStatement():
                raise FrontEndError(f"{at(s.span)}a while-loop in a model's algorithm section is not supported (put it "
                                    "in a function)")
            case ast.Break() | ast.Return():
                raise FrontEndError(f"{at(s.span)}break/return in a model's algorithm section is not supported")
            case _:
                raise FrontEndError(f"{at(getattr(s, 'span', None))}the statement {type(s).__name__} is not supported")

    def if_statement(self, s: ast.IfStatement, env: Env) -> None:
        branches = []
        for condition, body in s.branches:
            value, expr = self.fl.decided(condition, self.scope, env, s.span)
            if value is False:
                continue
            if value is True:
                branches.append((None, body))
                break
            branches.append((substitute(expr, self.values), body))
        else:
            branches.append((None, s.otherwise))
        if len(branches) == 1:
            self.run(branches[0][1], env)
            return
        before = dict(self.values)
        results = []
        for _, body in branches:
            self.values = dict(before)
            self.run(body, env)
            results.append(self.values)
        self.values = dict(before)
        assigned = [n for n in self.order if any(n in r for r in results)]
        for name in assigned:
            default = before.get(name)
            if default is None and not all(name in r for r in results):
                default = self._unassigned(name, s.span)
            if all(r.get(name, default) is before.get(name) for r in results) and before.get(name) is not None:
                continue  # no branch changed it
            value = results[-1].get(name, default)
            for (condition, _), r in zip(reversed(branches[:-1]), reversed(results[:-1])):
                value = if_expr(condition, r.get(name, default), value)  # type: ignore[arg-type]
            self.values[name] = value

    def _unassigned(self, name: str, span) -> ir.Expr:
        info = self.fl.tr._refs.get(name)
        component = info[0] if info else None
        if self.in_when or component is not None and (component.variability == "discrete"
                                                      or component.type.type_name != "Real"):
            return ir.Call("pre", (self.refs[name],))
        raise FrontEndError(f"{at(span)}the continuous variable {name} is not assigned on every path of the algorithm")

    def when(self, s: ast.WhenStatement, env: Env) -> None:
        if _at_terminal(s):
            self.fl.tr.ctx.warn(f"{at(s.span)}'when terminal()' is not run by the FMU (its statements would run "
                                "only when the simulation ends)")
            # what it assigns stays discrete, at its start value, as it is until the end
            targets: list[ir.Ref] = []
            for target in _assigned(s.branches[0][1]):
                for element in self.fl.ex.expand(target, self.scope, env).data.flat:
                    if isinstance(element, ir.Ref):
                        targets.append(element)
            statements = tuple(ir.Assign(t, ir.Call("pre", (t,))) for t in targets)
            self.fl.whens.append(ir.When((ir.WhenBranch(ir.BoolLiteral(False), statements),)))
            return
        branches = []
        for condition, body in s.branches:
            c = self.fl.when_condition(condition, self.scope, env, s.span)
            inner = _Run(self.fl, self.scope, False, in_when=True)
            inner.values = {}
            inner.run(body, env)
            statements = [ir.Assign(inner.refs[n], inner.values[n]) for n in inner.order]
            branches.append(ir.WhenBranch(c, tuple(statements)))
        self.fl.whens.append(ir.When(tuple(branches)))


def flatten_algorithm(fl: Flattener, section: ast.Algorithm, scope: Node) -> None:
    """The equations (or initial equations) and when-clauses of one algorithm section."""
    if _needs_function(section.statements):
        _as_function(fl, section, scope)
        return
    run = _Run(fl, scope, section.initial)
    run.run(section.statements, {})
    out = fl.initial_equations if section.initial else fl.equations
    for name in run.order:
        out.append(ir.Equal(run.refs[name], run.values[name], ir_span(section.span)))


def _at_terminal(s: ast.WhenStatement) -> bool:
    condition = s.branches[0][0]
    return (len(s.branches) == 1 and isinstance(condition, ast.Call) and len(condition.function.parts) == 1
            and condition.function.parts[0].name == "terminal")


def _assigned(statements) -> list[ast.Expr]:
    """The targets the statements assign, on any path (syntactically)."""
    out: list[ast.Expr] = []
    for s in statements:
        match s:
            case ast.Assignment(target=ast.OutputList(items=items)):
                out += [t for t in items if t is not None]
            case ast.Assignment(target=target):
                out.append(target)
            case ast.IfStatement(branches=branches, otherwise=otherwise):
                for _, body in branches:
                    out += _assigned(body)
                out += _assigned(otherwise)
            case ast.ForStatement(body=body) | ast.WhileStatement(body=body):
                out += _assigned(body)
    return out


def _needs_function(statements) -> bool:
    """Whether a section has what symbolic execution cannot follow: a ``while`` loop, ``break``,
    ``return`` (outside when-statements, which it has none of then)."""
    found = False
    for s in statements:
        match s:
            case ast.WhileStatement() | ast.Break() | ast.Return():
                found = True
            case ast.IfStatement(branches=branches, otherwise=otherwise):
                found = found or any(_needs_function(b) for _, b in branches) or _needs_function(otherwise)
            case ast.ForStatement(body=body):
                found = found or _needs_function(body)
            case ast.WhenStatement():
                return False
    return found


def reference_names(node, out: list[str]) -> None:
    """The first parts of the component references in an AST subtree, in order."""
    if isinstance(node, ast.ComponentRef):
        if not node.fully_qualified and node.parts[0].name not in out:
            out.append(node.parts[0].name)
        for part in node.parts:
            for sub in part.subscripts:
                reference_names(sub, out)
        return
    if isinstance(node, (tuple, list)):
        for x in node:
            reference_names(x, out)
        return
    fields = getattr(node, "__dataclass_fields__", None)
    if fields:
        for name in fields:
            if name != "span":
                reference_names(getattr(node, name), out)


def _as_function(fl: Flattener, section: ast.Algorithm, scope: Node) -> None:
    """An algorithm section with loops that only running it can follow, as a function of the
    instance's variables it reads, computing those it assigns: one equation per element
    assigned, each a call of the function (Modelica 3.6, 11.1.2: the section is one unit that
    computes the variables it assigns from the others)."""
    from fmuexport import flat
    from fmuexport.frontend.functions import function_of_algorithm

    names: list[str] = []
    reference_names(section.statements, names)
    assigned: list[str] = []
    for target in _assigned(section.statements):
        if isinstance(target, ast.ComponentRef) and target.parts[0].name not in assigned:
            assigned.append(target.parts[0].name)
    tr = fl.tr
    components = {}
    for name in names:
        element = scope.root.table().get(name)
        if element is not None and not element.is_class:
            components[name] = tr.component(scope.root, name)
    for name in assigned:
        if name not in components:
            raise FrontEndError(f"{at(section.span)}the algorithm assigns {name}, which is not a component of "
                                f"{scope.qualified}")
    reads_time = "time" in names and scope.lookup_simple("time") is None
    function, arguments = function_of_algorithm(tr, scope, section, components, assigned, reads_time)
    args = []
    for argument in arguments:
        value = fl.ex.expand(argument, scope, {})
        if isinstance(argument, ast.ComponentRef) and argument.parts[0].name in assigned:
            value = _before(tr, value, section)  # read before it is assigned: its value before the section runs
        args.append(value)
    flat_args = tuple(_nested(a) for a in args)
    out = fl.initial_equations if section.initial else fl.equations
    for j, name in enumerate(assigned, 1):
        target = fl.ex.expand(ast.ComponentRef((ast.RefPart(name),)), scope, {})
        for k, element in enumerate(target.data.flat, 1):
            selector = ((flat.OUTPUT, ir.IntLiteral(j)), (flat.ELEMENT, ir.IntLiteral(k)))
            call = ir.Call(function.name, flat_args, selector)
            out.append(ir.Equal(element, call, ir_span(section.span)))


def _before(tr, value: Val, section: ast.Algorithm) -> Val:
    """What a variable assigned in an algorithm holds when the section starts: ``pre(v)`` for a
    discrete-time one, the start value for a continuous one (Modelica 3.6, 11.1.2)."""
    def one(x: ir.Expr) -> ir.Expr:
        component, index = tr._refs[x.name]
        if component.type.type_name != "Real" or component.variability == "discrete":
            return ir.Call("pre", (x,))
        start = tr.attribute(component, index, "start")
        return start if start is not None else ir.RealLiteral(0.0)

    return value.map(one)


def _nested(v: Val) -> ir.Expr:
    def nest(data):
        import numpy as np

        if not isinstance(data, np.ndarray) or data.ndim == 0:
            return data[()] if isinstance(data, np.ndarray) else data
        return ir.Array(tuple(nest(data[k]) for k in range(data.shape[0])))

    return nest(v.data)
