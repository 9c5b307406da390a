"""State selection for index-reduced models: which variables the FMU integrates, and when
it changes them (dynamic dummy derivatives).

The front end (``modelica`` 0.0.205, ``modelica.ir.causalize``) reduces the index itself:
Pantelides' algorithm differentiates the constraints (the pendulum's ``x^2 + y^2 = L^2``
twice), and the matching that follows makes the derivatives it does not integrate dummy
derivatives.  Where more than one set of states is admissible it returns each as a
``Mode`` (its states and its own sorted blocks) with a ``pivot``: the product of the
1x1 blocks' ``d residual / d unknown``, which is where that set becomes singular (for
the pendulum ``4y^2`` for the states ``(x, vx)``, ``4x^2`` for ``(y, vy)``).  This module
turns that menu into one model the back end generates code for.

**The set at the start.**  It must have every ``fixed = true`` variable among its states (a
dummy is computed, so its start value could not be honoured), else the export is refused;
of those, the best conditioned at the start values is taken, and if none is usable there
the export is refused.  A set is *unusable* where its pivot is below :data:`SINGULAR`
times another set's.

**Dynamic selection** (where the sets differ only in which of the same equations solve
for which of the same variables, as the pendulum's do): the FMU integrates a state set
``stateSet.s[k]`` whose meaning is given by the Integer ``stateSet.mode`` -- in mode ``i``,
``s[k]`` is the k-th state of set ``i`` -- as OpenModelica's ``$STATESET`` does.  The
equations the sets solve differently, with ``s[k] = (the k-th state of the current set)``,
become one system for the candidates, solved by the loop's Newton method; ``der(s[k])``
is the current set's derivative.  A when-clause switches to set ``j`` where its pivot
becomes :data:`SWITCH` times every other's (a state event: the FMU's indicators), setting
``mode`` and ``reinit(s[k], ...)`` to the new set's values, which are continuous there.
The factor gives a hysteresis (the pendulum switches to ``(y, vy)`` where ``|x| = sqrt(2)|y|``,
back where ``|y| = sqrt(2)|x|``), so no chattering.

**Static selection** (where the sets are not so alike; a torn block among them): the set
at the start is kept for the whole run.

Either way the FMU checks at every evaluation that the current set is usable and stops
with ``fmi2Error`` naming the constraint's file and line and the sets otherwise, never
integrating on through a singular set.  A model with one admissible set (every HexLow
class) is left exactly as the front end returned it.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from modelica import ir
from modelica.ir.evaluate import EvaluationError, evaluate
from modelica.ir.flat import FlatVariable
from modelica.ir.system import Block, Mode
from modelica.lang.unparse import unparse_expr

from fmuexport.errors import ExportError

if TYPE_CHECKING:
    from collections.abc import Mapping

    from modelica.ir.system import System

__all__ = ["MODE", "SINGULAR", "STATE", "SWITCH", "Selection", "select"]

#: A set is singular where its pivot falls below this fraction of another set's.  The
#: pivots of the pendulum's sets are 4y^2 and 4x^2, so 1e-2 is |y| = |x| / 10: where
#: computing y from x^2 + y^2 = L^2 amplifies errors tenfold and Newton's method on that
#: constraint comes close to its other root.
SINGULAR = 1e-2
#: Dynamic selection changes to another set where its pivot is this many times the current's.
SWITCH = 2.0
#: The names of the state set and of the variable that says which set it is.
STATE = "stateSet.s"
MODE = "stateSet.mode"


@dataclass(frozen=True)
class Selection:
    """The system to read (its first mode), and the run-time condition under which the
    states it integrates stay usable."""

    system: System
    guard: ir.Expr | None = None  # true while the set is usable; None: nothing to check
    message: str = ""  # the refusal when ``guard`` fails
    dynamic: bool = False

    @property
    def mode(self) -> Mode:
        return self.system.modes[0]


def _call(name: str, *args: ir.Expr) -> ir.Call:
    return ir.Call(name, tuple(args))


def _ref(name: str) -> ir.Ref:
    return ir.Ref((name,))


def _constraint_span(mode: Mode) -> ir.Span | None:
    """Where the constraint that makes the set singular is written (the differentiated
    copies the front end makes have no span; the original has)."""
    for block in mode.blocks:
        if block.pivot is not None:
            for equation in block.equations:
                if equation.span is not None:
                    return equation.span
    return None


def _where(span: ir.Span | None, fallback: str) -> str:
    return f"{span.file}:{span.line}" if span is not None else fallback


def _states(mode: Mode) -> str:
    return "(" + ", ".join(mode.states) + ")"


def _start_values(variables: Mapping[str, FlatVariable], env: Mapping[str, object]) -> dict[str, object]:
    """``env`` and every variable's start value that is a parameter expression."""
    values = dict(env)
    for name, v in variables.items():
        if name not in values and v.start is not None:
            try:
                values[name] = evaluate(v.start, env)
            except (EvaluationError, ArithmeticError, ValueError, TypeError):
                pass  # a start that is not a parameter expression: not known at export
    return values


def _at_start(pivot: ir.Expr, values: Mapping[str, object]) -> float | None:
    """``|pivot|`` at the start values, or None where it cannot be evaluated."""
    try:
        value = evaluate(pivot, values)
    except (EvaluationError, ArithmeticError, ValueError, TypeError):
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        return None
    return abs(float(value))


def _better(mode: Mode, others: list[Mode], factor: float) -> ir.Expr:
    """``|pivot of mode| > factor * |pivot of o|`` for every other set ``o``."""
    condition: ir.Expr | None = None
    for other in others:
        term = ir.Binary(">", _call("abs", mode.pivot),
                         ir.Binary("*", ir.RealLiteral(factor), _call("abs", other.pivot)))
        condition = term if condition is None else ir.Binary("and", condition, term)
    assert condition is not None  # several modes
    return condition


def _start_set(system: System, variables: Mapping[str, FlatVariable], env: Mapping[str, object],
               place: str) -> Mode:
    """The set the run starts with (see the module's docstring), or a refusal."""
    modes = system.modes
    candidates = {name for mode in modes for name in mode.states}
    order = {name: k for k, name in enumerate(variables)}
    fixed = sorted((n for n in candidates if variables[n].fixed is True), key=order.__getitem__)
    honouring = [m for m in modes if set(fixed) <= set(m.states)]
    if not honouring:
        sets = ", ".join(_states(m) for m in modes)
        raise ExportError(
            f"{place}: {', '.join(fixed)} are declared fixed = true, but no admissible state "
            f"set has all of them as states (the index-reduced model can integrate {sets}); "
            "take fixed = true off the ones the constraint determines")
    values = _start_values(variables, env)
    pivots = {id(m): _at_start(m.pivot, values) for m in modes}
    if any(p is None for p in pivots.values()):
        return honouring[0]  # not known at export: the front end's order, checked at run time

    def usable(m: Mode) -> bool:
        return all(pivots[id(m)] > SINGULAR * pivots[id(o)] for o in modes if o is not m)

    good = [m for m in honouring if usable(m)]
    if not good:
        shown = "; ".join(f"{_states(m)}: |{unparse_expr(m.pivot)}| = {pivots[id(m)]:.3g}" for m in modes)
        needed = "" if len(honouring) == len(modes) else (
            f" of the sets that keep {', '.join(fixed)} (fixed = true) as states")
        raise ExportError(
            f"{place}: no state selection is usable at the start values{needed}: {shown} "
            f"(a set is singular below {SINGULAR:g} times another's pivot)")
    return max(good, key=lambda m: pivots[id(m)])


def _residuals(blocks: list[Block]) -> list[ir.Equal] | None:
    """The equations of ``blocks`` (their own, not a solved form); None for a torn block."""
    if any(b.torn for b in blocks):
        return None
    return [e for b in blocks for e in b.equations]


def _dynamic(system: System, start: Mode, variables: Mapping[str, FlatVariable],
             place: str) -> tuple[System, ir.Expr, str] | None:
    """The system with the state set ``stateSet.s`` switched by ``stateSet.mode``, its
    guard and message; None where the sets are not alike enough (see the docstring)."""
    modes = list(system.modes)
    if any(name.startswith("stateSet.") for name in variables):
        return None
    common = [b for b in start.blocks if all(b in m.blocks for m in modes)]
    kept = [s for s in start.states if all(s in m.states for m in modes)]
    sets = [[s for s in m.states if s not in kept] for m in modes]
    differing = [[b for b in m.blocks if b not in common] for m in modes]
    unknowns = [set(sets[i]) | {n for b in differing[i] for n in b.solved} for i in range(len(modes))]
    equations = [_residuals(d) for d in differing]
    if (any(e is None for e in equations) or any(u != unknowns[0] for u in unknowns)
            or any(sorted(map(repr, e)) != sorted(map(repr, equations[0])) for e in equations)
            or len({len(s) for s in sets}) != 1):
        return None
    order = {name: k for k, name in enumerate(variables)}
    current = modes.index(start)
    mode = _ref(MODE)
    n = len(sets[0])
    state = [f"{STATE}[{k + 1}]" for k in range(n)]
    derivative = [f"stateSet.der_s[{k + 1}]" for k in range(n)]

    def by_mode(choices: list[ir.Expr]) -> ir.Expr:
        """``if mode == 0 then choices[0] elseif ... else choices[-1]``."""
        expression = choices[-1]
        for i in range(len(choices) - 2, -1, -1):
            expression = ir.IfExpr(ir.Binary("==", mode, ir.IntLiteral(i)), choices[i], expression)
        return expression

    def same(attribute: str, k: int) -> str:
        values = {getattr(variables[s[k]], attribute) for s in sets}
        return values.pop() if len(values) == 1 else ""

    added = [FlatVariable(name=MODE, base_type="Integer", variability="discrete", start=ir.IntLiteral(current),
                          comment="which state set stateSet.s is: " + ", ".join(
                              f"{i} = {_states(m)}" for i, m in enumerate(modes)))]
    for k in range(n):
        chosen = variables[sets[current][k]]
        added.append(FlatVariable(
            name=state[k], start=chosen.start, fixed=chosen.fixed, unit=same("unit", k),
            comment=" or ".join(s[k] for s in sets) + ", as stateSet.mode says (dynamic state selection)"))
        added.append(FlatVariable(name=derivative[k], unit="", comment=f"derivative of {state[k]}"))
    selection = [ir.Equal(by_mode([_ref(s[k]) for s in sets]), _ref(state[k])) for k in range(n)]
    solve = Block(tuple(sorted(unknowns[0], key=order.__getitem__)), (*equations[0], *selection))
    rates = [by_mode([_ref(m.derivative[sets[i][k]]) for i, m in enumerate(modes)]) for k in range(n)]
    blocks = (*common, solve, *(Block((derivative[k],), (ir.Equal(_ref(derivative[k]), rates[k]),), rates[k],
                                      ir.RealLiteral(1.0)) for k in range(n)))
    switch = ir.When(tuple(
        ir.WhenBranch(_better(m, [o for o in modes if o is not m], SWITCH),
                      (ir.Assign(mode, ir.IntLiteral(i)),
                       *(ir.Reinit(_ref(state[k]), _ref(sets[i][k])) for k in range(n))))
        for i, m in enumerate(modes)))
    guard: ir.Expr | None = None
    for i, m in enumerate(modes):
        term = ir.Binary("or", ir.Binary("<>", mode, ir.IntLiteral(i)),
                         _better(m, [o for o in modes if o is not m], SINGULAR))
        guard = term if guard is None else ir.Binary("and", guard, term)
    one = Mode(states=(*kept, *state),
               derivative={**{s: start.derivative[s] for s in kept}, **dict(zip(state, derivative))},
               blocks=blocks)
    dynamic = dataclasses.replace(system, variables=(*system.variables, *added), modes=(one,),
                                  whens=(*system.whens, switch))
    message = (
        f"{place}: every state set is singular here (the set is changed where another's pivot is "
        f"{SWITCH:g} times the current's, and singular below {SINGULAR:g} times): "
        + ", ".join(f"{_states(m)}: |{unparse_expr(m.pivot)}|" for m in modes))
    return dynamic, guard, message


def select(system: System, variables: Mapping[str, FlatVariable], env: Mapping[str, object],
           where: str) -> Selection:
    """The states to integrate, of ``system.modes``; refused with an :class:`ExportError`
    where no set is usable at the start.  ``variables``: every flat variable by name;
    ``env``: the parameter values (Booleans as bools)."""
    modes = system.modes
    if len(modes) == 1:
        return Selection(system)
    place = _where(_constraint_span(modes[0]), where)
    start = _start_set(system, variables, env, place)
    dynamic = _dynamic(system, start, variables, place)
    if dynamic is not None:
        return Selection(*dynamic, dynamic=True)
    others = [m for m in modes if m is not start]
    message = (
        f"{place}: the states {_states(start)} chosen at export become singular: "
        f"|{unparse_expr(start.pivot)}| fell below {SINGULAR:g} * "
        + " and ".join(f"|{unparse_expr(o.pivot)}| (the states {_states(o)})" for o in others)
        + "; this trajectory needs dynamic state selection, which the exporter does not support "
        "for these sets (they differ in a torn block or in their equations)")
    static = dataclasses.replace(system, modes=(start, *others))
    return Selection(static, _better(start, others, SINGULAR), message)
