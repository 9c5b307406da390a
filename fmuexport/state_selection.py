"""State selection for index-reduced models: one dummy-derivative set for the whole run.

The front end (``modelica`` 0.0.205, ``modelica.ir.causalize``) reduces the index itself:
Pantelides' algorithm differentiates the constraints (the pendulum's ``x^2 + y^2 = L^2``
twice), and the matching that follows makes the derivatives it does not integrate dummy
derivatives.  Where more than one set of states is admissible it returns each as a
``Mode`` (its states and its own sorted blocks) with a ``pivot``: the product of the
1x1 blocks' ``d residual / d unknown``, which is where that set becomes singular (for
the pendulum ``4y^2`` for the states ``(x, vx)``, ``4x^2`` for ``(y, vy)``).

The back end does not switch between the sets during a run (dynamic state selection:
the FMU's state vector would change its meaning at an event).  It keeps one set, chosen
here at export, and refuses rather than answers wrongly where that set stops being
usable:

* the set must have every ``fixed = true`` variable among its states (a dummy is
  computed, so its start value could not be honoured), else the export is refused;
* of those, the one best conditioned at the start values is chosen; if none is usable
  there, the export is refused ("no static choice exists");
* at run time the chosen set is usable while its pivot is above :data:`SINGULAR` times
  every other set's pivot; below, the FMU stops with ``fmi2Error`` naming the
  constraint's file and line and both sets (an assertion the framework checks at every
  evaluation).  For the pendulum that is ``|y| < |x| / 10``, 84 degrees from the vertical,
  where the set ``(y, vy)`` would be needed.

A model with one admissible set (every HexLow class) is left exactly as the front end
returned it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from modelica import ir
from modelica.ir.evaluate import EvaluationError, evaluate
from modelica.lang.unparse import unparse_expr

from fmuexport.errors import ExportError

if TYPE_CHECKING:
    from collections.abc import Mapping

    from modelica.ir.flat import FlatVariable
    from modelica.ir.system import Mode, System

__all__ = ["SINGULAR", "Selection", "select"]

#: A set is singular where its pivot falls below this fraction of another set's.  The
#: pivots of the pendulum's sets are 4y^2 and 4x^2, so 1e-2 is |y| = |x| / 10: where
#: computing y from x^2 + y^2 = L^2 amplifies errors tenfold and Newton's method on that
#: constraint comes close to its other root.
SINGULAR = 1e-2


@dataclass(frozen=True)
class Selection:
    """The chosen set and the run-time condition under which it stays usable."""

    mode: Mode
    guard: ir.Expr | None = None  # true while the set is usable; None: nothing to check
    message: str = ""  # the refusal when ``guard`` fails


def _call(name: str, *args: ir.Expr) -> ir.Call:
    return ir.Call(name, tuple(args))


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
            except EvaluationError:
                pass  # a start that is not a parameter expression: not known at export
    return values


def _at_start(pivot: ir.Expr, values: Mapping[str, object]) -> float | None:
    """``|pivot|`` at the start values, or None where it cannot be evaluated."""
    try:
        value = evaluate(pivot, values)
    except (EvaluationError, ZeroDivisionError, ValueError, OverflowError, TypeError):
        return None
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        return None
    return abs(float(value))


def select(system: System, variables: Mapping[str, FlatVariable], env: Mapping[str, object],
           where: str) -> Selection:
    """The state set to integrate, of ``system.modes``; refused with an :class:`ExportError`
    where no set can be kept for the run.  ``variables``: every flat variable by name;
    ``env``: the parameter values (Booleans as bools)."""
    modes = system.modes
    if len(modes) == 1:
        return Selection(modes[0])
    span = _constraint_span(modes[0])
    place = _where(span, where)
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
        chosen = honouring[0]  # not known at export: the front end's order, guarded at run time
    else:
        def usable(m: Mode) -> bool:
            return all(pivots[id(m)] > SINGULAR * pivots[id(o)] for o in modes if o is not m)

        good = [m for m in honouring if usable(m)]
        if not good:
            shown = "; ".join(f"{_states(m)}: |{unparse_expr(m.pivot)}| = {pivots[id(m)]:.3g}"
                              for m in modes)
            needed = "" if len(honouring) == len(modes) else (
                f" of the sets that keep {', '.join(fixed)} (fixed = true) as states")
            raise ExportError(
                f"{place}: no static state selection is usable at the start values{needed}: {shown} "
                f"(a set is singular below {SINGULAR:g} times another's pivot); the exporter keeps "
                "one set for the whole run (dynamic state selection is not supported)")
        chosen = max(good, key=lambda m: pivots[id(m)])
    others = [m for m in modes if m is not chosen]
    guard: ir.Expr | None = None
    for other in others:
        term = ir.Binary(">", _call("abs", chosen.pivot),
                         ir.Binary("*", ir.RealLiteral(SINGULAR), _call("abs", other.pivot)))
        guard = term if guard is None else ir.Binary("and", guard, term)
    message = (
        f"{place}: the states {_states(chosen)} chosen at export become singular: "
        f"|{unparse_expr(chosen.pivot)}| fell below {SINGULAR:g} * "
        + " and ".join(f"|{unparse_expr(o.pivot)}| (the states {_states(o)})" for o in others)
        + "; this trajectory needs dynamic state selection, which the exporter does not support")
    return Selection(chosen, guard, message)
