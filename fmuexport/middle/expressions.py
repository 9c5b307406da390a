"""What the passes of the middle ask of a flat expression: which variables it reads, where,
and how to rewrite it.

Three readings of "the variables an expression reads", because the passes need three:

* :func:`reads` -- every variable whose current value the expression needs (``pre(x)`` is not
  ``x``: it is the value before the event, known in the current pass); what sorting obeys.
* :func:`solvable_in` -- the variables the expression could be solved for: the ones it reads
  outside a relation, an if-condition, a Boolean operator or a piecewise-constant function
  (their value moves the result only by jumps, at events); what matching may pair an equation
  with.
* :func:`relations` -- the relations that generate events (outside ``noEvent``/``smooth``).

Flat expressions are scalar: a variable is an ``ir.Ref`` whose name is the scalar's
(``x[2].y``); arrays only appear as the arguments of user functions (``ir.Array``).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping

from modelica import ir

__all__ = ["EVENT_FREE", "PIECEWISE", "RELATIONS", "children", "der_argument", "is_event_free", "is_relation",
           "map_expr", "reads", "relations", "solvable_in", "substitute"]

#: The relations Modelica freezes in continuous time (outside noEvent) and the equalities
#: of discrete values.
RELATIONS = frozenset({"<", "<=", ">", ">="})
_COMPARISONS = RELATIONS | {"==", "<>"}
#: Functions whose value is constant between events: their argument does not determine them.
PIECEWISE = frozenset({"sign", "floor", "ceil", "integer", "div", "edge", "change", "sample", "initial",
                       "terminal", "pre"})
#: Calls inside which relations generate no events (``smooth`` but ``smooth(0, ...)``: see
#: :func:`is_event_free`).
EVENT_FREE = frozenset({"noEvent", "smooth"})


def is_event_free(node: ir.Expr) -> bool:
    """``noEvent(e)``, or ``smooth(p, e)`` with p >= 1: a tool may leave the relations in ``e``
    without events (MLS 3.7.4.2).  ``smooth(0, e)`` generates them: e is only continuous, its
    derivative jumps where a branch changes, and a loop through it can have several solutions
    (a limiter with positive feedback, MSL's ``strict = false``), of which an event picks the one
    the model moves to; without events an integrator's trial point can jump to another."""
    if not isinstance(node, ir.Call) or node.name not in EVENT_FREE:
        return False
    return node.name == "noEvent" or not (node.args and isinstance(node.args[0], ir.IntLiteral)
                                          and node.args[0].value == 0)


def children(node: ir.Expr) -> tuple[ir.Expr, ...]:
    """The direct subexpressions of ``node``."""
    match node:
        case ir.Binary(lhs=lhs, rhs=rhs):
            return (lhs, rhs)
        case ir.Unary(operand=o):
            return (o,)
        case ir.IfExpr(condition=c, then=t, otherwise=o):
            return (c, t, o)
        case ir.Call(args=args):
            return tuple(args)
        case ir.Array(elements=elements):
            return tuple(elements)
    return ()


def is_relation(node: ir.Expr) -> bool:
    return isinstance(node, ir.Binary) and node.op in RELATIONS


def reads(node: ir.Expr) -> Iterator[str]:
    """Every variable ``node`` needs the current value of (``pre(x)`` does not count), with
    repeats; ``time`` included."""
    stack = [node]
    while stack:
        n = stack.pop()
        if isinstance(n, ir.Ref):
            yield n.name
        elif isinstance(n, ir.Call) and n.name == "pre":
            continue
        else:
            stack.extend(children(n))


def solvable_in(node: ir.Expr) -> set[str]:
    """The variables ``node`` reads in a position it could be solved for (see the module
    docstring)."""
    out: set[str] = set()
    stack = [node]
    while stack:
        n = stack.pop()
        match n:
            case ir.Ref(name=name):
                out.add(name)
            case ir.Binary(op=op) if op in _COMPARISONS or op in ("and", "or"):
                pass
            case ir.Unary(op="not"):
                pass
            case ir.IfExpr(then=t, otherwise=o):
                stack += (t, o)
            case ir.Call(name=name) if name in PIECEWISE or name.rsplit(".", 1)[-1] in PIECEWISE:
                pass
            case _:
                stack.extend(children(n))
    return out


def relations(node: ir.Expr) -> Iterator[ir.Binary]:
    """The event-generating relations in ``node``, outermost first."""
    stack = [node]
    while stack:
        n = stack.pop()
        if is_event_free(n) or (isinstance(n, ir.Call) and n.name == "pre"):
            continue
        if is_relation(n):
            yield n  # type: ignore[misc]
        stack.extend(reversed(children(n)))


def map_expr(node: ir.Expr, f: Callable[[ir.Expr], ir.Expr | None]) -> ir.Expr:
    """``node`` rebuilt bottom-up, each subexpression replaced by ``f(sub)`` where that is not
    None (``f`` sees the original subexpression, before its children are rebuilt)."""
    replaced = f(node)
    if replaced is not None:
        return replaced
    match node:
        case ir.Binary(op=op, lhs=lhs, rhs=rhs):
            a, b = map_expr(lhs, f), map_expr(rhs, f)
            return node if a is lhs and b is rhs else ir.Binary(op, a, b)
        case ir.Unary(op=op, operand=o):
            a = map_expr(o, f)
            return node if a is o else ir.Unary(op, a)
        case ir.IfExpr(condition=c, then=t, otherwise=o):
            a, b, e = map_expr(c, f), map_expr(t, f), map_expr(o, f)
            return node if a is c and b is t and e is o else ir.IfExpr(a, b, e)
        case ir.Call(name=name, args=args, named=named):
            new = tuple(map_expr(x, f) for x in args)
            return node if all(x is y for x, y in zip(new, args)) else ir.Call(name, new, named)
        case ir.Array(elements=elements):
            new = tuple(map_expr(x, f) for x in elements)
            return node if all(x is y for x, y in zip(new, elements)) else ir.Array(new)
    return node


def substitute(node: ir.Expr, mapping: Mapping[str, ir.Expr]) -> ir.Expr:
    """Every variable named in ``mapping`` replaced by its expression (also inside ``pre``:
    ``pre`` of an alias is ``pre`` of its representative, written as ``pre`` of the variable
    where the replacement is ``±variable``, else of the expression's variables)."""
    if not mapping:
        return node

    def replace(n: ir.Expr) -> ir.Expr | None:
        if isinstance(n, ir.Ref):
            return mapping.get(n.name)
        if isinstance(n, ir.Call) and n.name == "pre" and len(n.args) == 1 and isinstance(n.args[0], ir.Ref):
            value = mapping.get(n.args[0].name)
            if value is None:
                return n
            return map_expr(value, lambda m: ir.Call("pre", (m,)) if isinstance(m, ir.Ref) and m.name != "time"
                            else None)
        return None

    return map_expr(node, replace)


def der_argument(node: ir.Expr) -> str | None:
    """``x`` for ``der(x)``, else None."""
    if isinstance(node, ir.Call) and node.name == "der" and len(node.args) == 1 and isinstance(node.args[0], ir.Ref):
        return node.args[0].name
    return None
