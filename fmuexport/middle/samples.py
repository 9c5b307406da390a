"""When-conditions that read a Boolean variable equal to a ``sample(...)``.

``sampleTrigger = sample(startTime, samplePeriod)`` and ``when {sampleTrigger} then ... end
when`` (``Modelica.Blocks.Interfaces.DiscreteBlock``, ``Blocks.Math.RealFFT``): the variable is
true only in the event at one of the sample's instants, false between events.  The generated
code detects a when-condition's rising edge from its value at the previous event, so a
variable that falls back to false without an event would be seen rising only after some
other event in between (a sampled counter would count once).  The condition is therefore
written with the variable's definition in its place (``when {sample(startTime,
samplePeriod)}``), which the back end handles as the sample it is; the variable and its
equation stay.
"""

from __future__ import annotations

from modelica import ir

from fmuexport.middle.expressions import map_expr, reads
from fmuexport.middle.model import expression_nodes
from fmuexport.middle.problem import Problem

__all__ = ["sampled_conditions"]


def _has_sample(node: ir.Expr) -> bool:
    return any(isinstance(n, ir.Call) and n.name == "sample" for n in expression_nodes(node))


def sampled_conditions(p: Problem) -> None:
    """Every when-condition of ``p`` with each Boolean variable defined as an expression of a
    ``sample(...)`` (and of parameters and discrete values) replaced by that expression."""
    definitions: dict[str, ir.Expr] = {}
    for e in p.equations:
        for one, other in ((e.lhs, e.rhs), (e.rhs, e.lhs)):
            if (isinstance(one, ir.Ref) and one.name in p.variables and p.variables[one.name].base_type == "Boolean"
                    and _has_sample(other) and all(n in p.known or n in p.discrete for n in reads(other)
                                                   if n != "time")):
                definitions[one.name] = other
    if not definitions:
        return

    def replace(n: ir.Expr) -> ir.Expr | None:
        if isinstance(n, ir.Ref) and n.name in definitions:
            return definitions[n.name]
        if isinstance(n, ir.Call) and n.name == "pre":
            return n
        return None

    p.whens = tuple(ir.When(tuple(ir.WhenBranch(map_expr(b.condition, replace), b.body) for b in w.branches))
                    for w in p.whens)
