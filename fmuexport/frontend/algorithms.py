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
from fmuexport.frontend.values import Val, if_expr, substitute
from fmuexport.syntax import ast

if TYPE_CHECKING:
    from fmuexport.frontend.equations import Flattener
    from fmuexport.frontend.scope import Node

__all__ = ["flatten_algorithm"]


class _Run:
    """The symbolic state of one algorithm section: each variable assigned, its value now."""

    def __init__(self, fl: Flattener, scope: Node, initial: bool) -> None:
        self.fl, self.scope, self.initial = fl, scope, initial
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
            if a.name not in self.values:
                self.order.append(a.name)
            self.values[a.name] = b
            self.refs[a.name] = a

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
                self.assign(self.fl.ex.expand(target, self.scope, env), self.expand(value, env), s.span)
            case ast.CallStatement(call=call) if str(call.function) == "assert":
                a = self.fl.assertion(call, self.scope, env, s.span)
                self.fl.asserts.append(ir.Assert(substitute(a.condition, self.values), a.message, a.level, a.span))
            case ast.CallStatement(call=call):
                raise FrontEndError(f"{at(s.span)}the call {call.function}() as a statement of a model's algorithm is "
                                    "not supported")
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
            if default is None:
                default = self._unassigned(name, s.span)
            value = results[-1].get(name, default)
            for (condition, _), r in zip(reversed(branches[:-1]), reversed(results[:-1])):
                value = if_expr(condition, r.get(name, default), value)  # type: ignore[arg-type]
            self.values[name] = value

    def _unassigned(self, name: str, span) -> ir.Expr:
        info = self.fl.tr._refs.get(name)
        component = info[0] if info else None
        if component is not None and (component.variability == "discrete" or not component.type.type_name == "Real"):
            return ir.Call("pre", (self.refs[name],))
        raise FrontEndError(f"{at(span)}the continuous variable {name} is not assigned on every path of the algorithm")

    def when(self, s: ast.WhenStatement, env: Env) -> None:
        branches = []
        for condition, body in s.branches:
            c = self.fl.when_condition(condition, self.scope, env, s.span)
            inner = _Run(self.fl, self.scope, False)
            inner.values = {}
            inner.run(body, env)
            statements = [ir.Assign(inner.refs[n], inner.values[n]) for n in inner.order]
            branches.append(ir.WhenBranch(c, tuple(statements)))
        self.fl.whens.append(ir.When(tuple(branches)))


def flatten_algorithm(fl: Flattener, section: ast.Algorithm, scope: Node) -> None:
    """The equations (or initial equations) and when-clauses of one algorithm section."""
    run = _Run(fl, scope, section.initial)
    run.run(section.statements, {})
    out = fl.initial_equations if section.initial else fl.equations
    for name in run.order:
        out.append(ir.Equal(run.refs[name], run.values[name], ir_span(section.span)))
