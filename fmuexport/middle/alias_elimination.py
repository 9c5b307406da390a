"""The front end's alias elimination, with the same result in linear rather than quadratic time.

``modelica`` 0.0.205 substitutes away each ``a = ±b + k`` one at a time and, after each one,
re-reads every equation as affine from the first (a symbolic derivative per unknown) and
re-simplifies every equation and every alias found so far, although one substitution touches only
the equations that name its victim.  A closed-loop example has about 130 aliases in 60 equations:
8 000 affine readings and 60 s of the 65 s its export takes.

This pass makes the same choices in the same order -- the first equation, in list order, that
gives a permitted elimination, decided by the front end's own ``_affine``, ``_solo``, ``_pair``
and ``_apply_to`` -- and skips only work whose outcome is known:

* the affine reading of an equation is kept while the equation object is unchanged: it depends
  only on the equation and on which of its names are unknowns, and a name stops being an unknown
  only when it is substituted out of every equation (an equation that held it is a new object);
* an equation or alias that has been simplified once and names none of the substituted variables
  is kept as it is, instead of being substituted (a no-op) and simplified again (idempotent).

``tests/test_alias_elimination.py`` checks the result against the front end's own pass.
Installed by :mod:`fmuexport.legacy.frontend`.
"""

from __future__ import annotations

from modelica import ir
from modelica.ir import causalize as _causalize
from modelica.ir.derive import simplify
from modelica.ir.rewrite import names, substitute

__all__ = ["eliminate_aliases", "install"]

#: the pass it replaces, kept for the test that compares the two
FRONT_END_ELIMINATE_ALIASES = _causalize._eliminate_aliases


class _Settled:
    """Expressions simplified at least once, with the names they read (kept alive, so that an
    ``id`` is never reused while it is a key here)."""

    def __init__(self):
        self._names: dict[int, tuple[object, frozenset[str]]] = {}

    def add(self, node) -> None:
        self._names[id(node)] = (node, frozenset(_names_of(node)))

    def untouched(self, node, victims: set[str]) -> bool:
        """Whether ``node`` is settled and reads none of ``victims``."""
        entry = self._names.get(id(node))
        return entry is not None and entry[0] is node and victims.isdisjoint(entry[1])


def _names_of(node) -> set[str]:
    if isinstance(node, ir.Equal):
        return set(names(node.lhs)) | set(names(node.rhs))
    return set(names(node))


def _eliminate(work, index: int, elimination, settled: _Settled) -> None:
    """The front end's ``_eliminate``, not redoing what a substitution cannot change."""
    mapping = elimination.mapping()
    victims = set(mapping)
    equations = []
    for position, equation in enumerate(work.equations):
        if position == index:
            continue
        if not settled.untouched(equation, victims):
            equation = _causalize._apply_to(equation, mapping)
            settled.add(equation)
        equations.append(equation)
    work.equations = equations
    aliases = {}
    for name, value in work.aliases.items():
        if not settled.untouched(value, victims):
            value = simplify(substitute(value, mapping))
            settled.add(value)
        aliases[name] = value
    work.aliases = aliases
    work.aliases.update(mapping)
    for name in mapping:
        work.forget(name)
        base = work.integral.pop(name, None)
        if base is not None and work.derivative.get(base) == name:
            del work.derivative[base]
        derivative = work.derivative.pop(name, None)
        if derivative is not None:
            work.integral.pop(derivative, None)
    if elimination.derivative_of is not None:
        base, replacement = elimination.derivative_of
        work.derivative[base] = replacement
        work.integral[replacement] = base


def eliminate_aliases(work) -> None:
    """Substitute away every ``a = ±b + k`` the model contains, to a fixed point."""
    settled = _Settled()
    readings: dict[int, tuple[object, object]] = {}   # id(equation) -> (equation, its affine reading)
    while True:
        for index, equation in enumerate(work.equations):
            reading = readings.get(id(equation))
            if reading is None or reading[0] is not equation:
                # _causalize._affine is looked up each time: frontend.py guards it
                reading = (equation, _causalize._affine(work, equation))
                readings[id(equation)] = reading
            affine = reading[1]
            if affine is None:
                continue
            if len(affine.unknowns) == 1:
                found = _causalize._solo(work, affine)
            else:
                found = _causalize._pair(work, affine)
            if found is None:
                continue
            _eliminate(work, index, found, settled)
            break
        else:
            return


def install() -> None:
    _causalize._eliminate_aliases = eliminate_aliases
