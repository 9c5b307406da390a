"""The working form of a flat model that the passes of the middle transform in turn.

:func:`problem_of` reads a :class:`~fmuexport.flat.FlatClass`: ``der(x)`` becomes a variable of
its own, ``der(x)`` (the FMI name of a derivative), recorded in :attr:`Problem.derivative`;
what is known before any equation is solved -- parameters, constants, inputs, the variables
when-clauses assign (discrete, known between events), ``time`` -- is :attr:`Problem.known`.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from modelica import ir
from modelica.ir.flat import FlatVariable

from fmuexport.errors import ExportError
from fmuexport.flat import FlatClass
from fmuexport.middle.expressions import der_argument, map_expr

__all__ = ["STATE_SELECT", "Problem", "problem_of", "where"]

#: ``StateSelect`` by its literal, as the front end records it (see :attr:`FlatClass.state_select`).
STATE_SELECT = ("never", "avoid", "default", "prefer", "always")


def where(span: ir.Span | None, fallback: str) -> str:
    """``file:line`` of ``span``, else ``fallback``."""
    return f"{span.file}:{span.line}" if span is not None else fallback


@dataclass
class Problem:
    """The equations and variables of a model in the middle (see the module docstring).

    ``derivative`` maps a variable to the variable that is its time derivative (``der(x)``,
    or after alias elimination a variable the model names, ``inertia.w``); ``integral`` is its
    inverse.  ``aliases`` are the eliminated variables and their expressions (over the
    variables kept)."""

    name: str
    where: str
    variables: dict[str, FlatVariable]
    equations: list[ir.Equal]
    known: set[str]
    parameters: set[str]
    discrete: set[str]  # Integer, Boolean, and the Reals when-clauses assign: piecewise constant
    derivative: dict[str, str] = field(default_factory=dict)
    aliases: dict[str, ir.Expr] = field(default_factory=dict)
    state_select: Mapping[str, str] = field(default_factory=dict)
    functions: Mapping[str, object] = field(default_factory=dict)
    values: Mapping[str, object] = field(default_factory=dict)  # parameter values, Booleans as bools
    whens: tuple[ir.When, ...] = ()
    initial_equations: list[ir.Equal] = field(default_factory=list)
    asserts: tuple[ir.Assert, ...] = ()

    @property
    def integral(self) -> dict[str, str]:
        return {d: x for x, d in self.derivative.items()}

    def refuse(self, what: str, span: ir.Span | None = None) -> ExportError:
        return ExportError(f"{where(span, self.where)}: {what}")

    def derivative_of(self, name: str, span: ir.Span | None = None) -> str:
        """The variable holding ``der(name)``, declared where it does not exist yet."""
        found = self.derivative.get(name)
        if found is not None:
            return found
        if name in self.known - self.discrete - self.parameters and name != "time":
            raise self.refuse(f"der({name}) is needed, but {name} is an input: its derivative is not known", span)
        d = f"der({name})"
        v = self.variables[name]
        self.variables[d] = FlatVariable(name=d, unit="", comment=f"der({name})"
                                         + (f": {v.comment}" if v.comment else ""))
        self.derivative[name] = d
        return d

    def name_derivatives(self, node: ir.Expr, span: ir.Span | None = None) -> ir.Expr:
        """``node`` with every ``der(x)`` replaced by the variable holding it (0 for a
        parameter's)."""

        def replace(n: ir.Expr) -> ir.Expr | None:
            x = der_argument(n)
            if x is None:
                if isinstance(n, ir.Call) and n.name == "der":
                    raise self.refuse("der() of an expression that is not a variable", span)
                return None
            if x in self.parameters or x in self.discrete:
                return ir.RealLiteral(0.0)
            return ir.Ref((self.derivative_of(x, span),))

        return map_expr(node, replace)

    def unknowns(self) -> list[str]:
        """Every variable an equation must determine (states included), in declaration order."""
        return [n for n in self.variables if n not in self.known and n not in self.aliases]


def _when_assigned(whens) -> set[str]:
    out = set()
    for when in whens:
        for branch in when.branches:
            for statement in branch.body:
                if isinstance(statement, ir.Assign) and isinstance(statement.target, ir.Ref):
                    out.add(statement.target.name)
    return out


def problem_of(flat_class: FlatClass, values: Mapping[str, object]) -> Problem:
    """The :class:`Problem` of ``flat_class``; ``values``: its parameters' values."""
    flat = flat_class.model
    variables = {v.name: v for v in flat.variables}
    parameters = {v.name for v in flat.variables if v.is_constant}
    assigned = _when_assigned(flat.whens)
    discrete = {v.name for v in flat.variables if v.base_type != "Real" or v.variability == "discrete"} | assigned
    known = parameters | assigned | {v.name for v in flat.variables if v.causality == "input"} | {"time"}
    p = Problem(flat_class.name, flat_class.where or flat_class.name, variables, [], known, parameters,
                discrete - parameters, state_select=dict(getattr(flat_class, "state_select", {}) or {}),
                functions=flat_class.functions, values=values)
    for e in flat.equations:
        p.equations.append(ir.Equal(p.name_derivatives(e.lhs, e.span), p.name_derivatives(e.rhs, e.span), e.span))
    p.initial_equations = [ir.Equal(p.name_derivatives(e.lhs, e.span), p.name_derivatives(e.rhs, e.span), e.span)
                           for e in flat.initial_equations]
    p.whens = flat.whens
    p.asserts = flat.asserts
    return p
