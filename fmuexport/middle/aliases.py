"""Alias elimination of the simple kind: ``a = b``, ``a = -b``, ``a = constant``.

An equation that says two unknowns are equal (or opposite), or that an unknown has a value
known before anything is solved (a literal or a parameter expression), is dropped with one of
its variables: the variables it joins form a class, every member ``±representative`` (or
``±value``), substituted into every other equation once.  Nothing else is eliminated: an
equation with a variable offset (``T = T_C + 273.15``, ``T_C`` a variable), a factor or a
variable coefficient stays an equation, so no expression is ever copied into another (the
sorting and the solver decide how it is computed, once).

**The representative** of a class is, in this order of preference: a known variable
(parameter, input, when-assigned; two knowns are never joined); a state (a variable whose
derivative the model uses); a variable with ``fixed = true``; a top-level input or output;
one with a start value; the shortest name (the one highest in the instance tree, public
rather than a connector's); the first declared.  It keeps its own start value, or takes the
best member's (the sign applied).  Two classes whose members have different ``fixed = true``
start values are not joined: that equation is left for the initialization to report.

**Derivatives.**  Joining two states joins their derivatives with the same sign (``phi1 =
phi2`` gives ``der(phi1) = der(phi2)``); ``w = der(phi)`` makes ``w`` the derivative of
``phi``.  A derivative is never a constant's alias (``der(x) = 0`` stays the equation that
determines it), nor a state (``x = c``: index reduction differentiates that).

The eliminated variables stay FMU variables: :attr:`Problem.aliases` gives each one's
expression, computed after the equations.
"""

from __future__ import annotations

import dataclasses

from modelica import ir
from modelica.ir.derive import simplify
from modelica.ir.evaluate import evaluate

from fmuexport.middle.expressions import children, reads, substitute
from fmuexport.middle.problem import Problem

__all__ = ["eliminate_aliases"]


def _signed_ref(node: ir.Expr) -> tuple[int, str] | None:
    """``(±1, name)`` for ``x``, ``-x``, ``+x``, ``-(-x)``."""
    sign = 1
    while isinstance(node, ir.Unary) and node.op in "+-":
        if node.op == "-":
            sign = -sign
        node = node.operand
    return (sign, node.name) if isinstance(node, ir.Ref) else None


def _terms(node: ir.Expr, sign: int, out: list) -> bool:
    """The signed terms of a sum of at most a few signed references and other terms."""
    match node:
        case ir.Binary(op="+", lhs=a, rhs=b):
            return _terms(a, sign, out) and _terms(b, sign, out)
        case ir.Binary(op="-", lhs=a, rhs=b):
            return _terms(a, sign, out) and _terms(b, -sign, out)
        case ir.Unary(op="-", operand=a):
            return _terms(a, -sign, out)
        case ir.Unary(op="+", operand=a):
            return _terms(a, sign, out)
    out.append((sign, node))
    return len(out) <= 3


class _Classes:
    """Union-find over variables with a sign: ``x = sign[x] * parent[x]``; a root may be a
    value (``value[root]``: the class is that expression)."""

    def __init__(self) -> None:
        self.parent: dict[str, str] = {}
        self.sign: dict[str, int] = {}
        self.members: dict[str, list[str]] = {}  # root -> every name of its class

    def find(self, x: str) -> tuple[int, str]:
        sign = 1
        path = []
        while x in self.parent:
            path.append(x)
            sign *= self.sign[x]
            x = self.parent[x]
        # path compression
        s = sign
        for y in path:
            ys = self.sign[y]
            self.parent[y], self.sign[y] = x, s
            s *= ys
        return sign, x

    def join(self, a: str, b: str, sign: int) -> None:
        """``a = sign * b``, both roots."""
        self.parent[a], self.sign[a] = b, sign
        self.members.setdefault(b, [b]).extend(self.members.pop(a, [a]))

    def of(self, root: str) -> list[str]:
        return self.members.get(root, [root])


class _Eliminator:
    def __init__(self, p: Problem) -> None:
        self.p = p
        self.classes = _Classes()
        self.value: dict[str, ir.Expr] = {}  # root -> the known expression the class equals
        self.order = {n: k for k, n in enumerate(p.variables)}
        self.integral = p.integral

    # -- what may be joined

    def eliminable(self, name: str) -> bool:
        v = self.p.variables.get(name)
        return v is not None and name not in self.p.known and v.variability != "constant"

    def _type(self, name: str) -> str:
        return self.p.variables[name].base_type if name in self.p.variables else "Real"

    def _members(self, root: str) -> list[str]:
        return self.classes.of(root)

    def _fixed_start(self, name: str) -> float | None:
        v = self.p.variables.get(name)
        if v is None or v.fixed is not True or v.start is None:
            return None
        try:
            value = evaluate(v.start, self.p.values)
        except Exception:  # noqa: BLE001 -- a start the defaults do not give: no conflict decided here
            return None
        return float(value) if isinstance(value, (int, float)) else None

    def _conflict(self, ra: str, rb: str, sign: int) -> bool:
        """Whether joining the classes of ``ra`` and ``rb`` (``ra = sign * rb``) would merge
        different fixed start values."""
        def starts(root):
            out = []
            for m in self._members(root):
                s, _ = self.classes.find(m)
                x = self._fixed_start(m)
                if x is not None:
                    out.append(s * x)  # the root's value implied by m's start
            return out
        a, b = starts(ra), [sign * x for x in starts(rb)]
        return any(abs(x - y) > 1e-12 * (1 + abs(x)) for x in a for y in b)

    def _rank(self, name: str) -> tuple:
        v = self.p.variables[name]
        state = name in self.p.derivative
        select = ("never", "avoid", "default", "prefer", "always").index(self.p.state_select.get(name, "default"))
        top_level = v.causality in ("input", "output") and "." not in name
        return (name in self.p.known, state, select, v.fixed is True, top_level, v.start is not None,
                not name.startswith("der("), -name.count("."), -len(name), -self.order.get(name, 0))

    def union(self, a: str, b: str, sign: int) -> bool:
        """``a = sign * b``; False where it is not permitted (the equation then stays)."""
        if self._type(a) != self._type(b) or (sign < 0 and self._type(a) == "Boolean"):
            return False
        sa, ra = self.classes.find(a)
        sb, rb = self.classes.find(b)
        if ra == rb:
            return False  # redundant or contradictory: left to the structural analysis
        # ra = sa*a = sa*sign*b = sa*sign*sb*rb
        s = sa * sign * sb
        known_a, known_b = ra in self.p.known or ra in self.value, rb in self.p.known or rb in self.value
        if known_a and known_b:
            return False
        if self._conflict(ra, rb, s):
            return False
        a_der, b_der = ra in self.integral, rb in self.integral
        if (a_der or b_der) and (known_a or known_b):
            return False  # a derivative is not a known's alias: its equation determines it
        if (ra in self.p.derivative) != (rb in self.p.derivative) and (known_a or known_b):
            return False
        states_a = {self.classes.find(self.integral[m])[1] for m in self._members(ra) if m in self.integral}
        states_b = {self.classes.find(self.integral[m])[1] for m in self._members(rb) if m in self.integral}
        if states_a and states_b and not states_a & states_b:
            return False  # der(x) = u, der(y) = -u: the derivatives of two states stay apart
        if rb in states_a or ra in states_b:
            return False  # w = -y, der(y) = w: a state is never an alias of its own derivative
        if ra in self.p.derivative and rb in self.p.derivative:
            # two states: their derivatives must be joinable with the same sign
            da, db = self.p.derivative[ra], self.p.derivative[rb]
            sda, rda = self.classes.find(da)
            sdb, rdb = self.classes.find(db)
            if rda != rdb and (rda in self.p.known or rdb in self.p.known):
                return False
        keep_b = known_b or (not known_a and self._rank(rb) >= self._rank(ra))
        if keep_b:
            self.classes.join(ra, rb, s)
        else:
            self.classes.join(rb, ra, s)
        if ra in self.p.derivative and rb in self.p.derivative:
            self.union(self.p.derivative[ra], self.p.derivative[rb], s)
        return True

    def constant(self, a: str, sign: int, value: ir.Expr) -> bool:
        """``a = sign * value``, value known before any equation is solved."""
        s, r = self.classes.find(a)
        if r in self.p.known or r in self.value or r in self.p.derivative or r in self.integral:
            return False
        if any(m in self.p.derivative or m in self.integral for m in self._members(r)):
            return False
        self.value[r] = simplify(ir.Unary("-", value)) if s * sign < 0 else value
        return True

    # -- reading equations

    def known_value(self, node: ir.Expr) -> bool:
        names = set(reads(node))
        return all(n in self.p.parameters for n in names) and not any(
            isinstance(n, ir.Call) for n in _calls(node))

    def alias(self, e: ir.Equal) -> bool:
        """Join what ``e`` says is an alias; False where it says something else."""
        terms: list = []
        if not (_terms(e.lhs, 1, terms) and _terms(e.rhs, -1, terms)):
            return False
        refs, rest = [], []
        for sign, node in terms:
            if isinstance(node, (ir.RealLiteral, ir.IntLiteral)) and node.value == 0:
                continue
            if isinstance(node, ir.Ref) and self.eliminable(node.name):
                refs.append((sign, node.name))
            else:
                rest.append((sign, node))
        if len(refs) == 1 and not rest and self._type(refs[0][1]) == "Real":
            return self.constant(refs[0][1], 1, ir.RealLiteral(0.0))
        if len(refs) == 2 and not rest:
            (s1, a), (s2, b) = refs
            return a != b and self.union(a, b, -s1 * s2)
        if len(refs) == 1 and len(rest) == 1:
            (s1, a), (s2, x) = refs[0], rest[0]
            if isinstance(x, ir.Ref) and x.name in self.p.known and x.name != "time":
                return self.union(a, x.name, -s1 * s2) if x.name in self.p.variables else False
        if len(refs) == 1 and rest and self._type(refs[0][1]) == "Real" and all(
                self.known_value(x) for _, x in rest):
            # s1 a + sum(s x) = 0: a = -s1 * sum(s x), known before any equation is solved
            (s1, a) = refs[0]
            total: ir.Expr | None = None
            for s, x in rest:
                term = x if s * -s1 > 0 else ir.Unary("-", x)
                total = term if total is None else ir.Binary("+", total, term)
            return self.constant(a, 1, simplify(total))
        return False

    def _roots(self) -> dict[str, list[tuple[int, str]]]:
        """Each class root with its members (sign relative to the root), the root first."""
        members: dict[str, list[tuple[int, str]]] = {}
        for name in list(self.classes.parent):
            sign, root = self.classes.find(name)
            members.setdefault(root, [(1, root)]).append((sign, name))
        return members

    def _reroot(self) -> None:
        """Make each kept state's derivative ``+representative``: a class holding it takes as
        representative its best member of the same sign."""
        classes = self._roots()
        kept = {x for x in self.p.derivative if self.classes.find(x)[1] == x}
        for root, members in classes.items():
            if root in self.value:
                continue
            needed = {sign for sign, m in members if m in self.integral and self.integral[m] in kept}
            if not needed or needed == {1}:
                continue
            if len(needed) > 1:
                raise self.p.refuse(f"alias elimination: the derivatives of two states are opposite aliases "
                                    f"({', '.join(m for _, m in members)})")
            sign = needed.pop()
            new = max((m for s, m in members if s == sign), key=self._rank)
            # m = s_m * root and root = sign * new, so m = s_m * sign * new
            for s_m, m in members:
                if m != new:
                    self.classes.parent[m], self.classes.sign[m] = new, s_m * sign
            del self.classes.parent[new]
            del self.classes.sign[new]
            self.classes.members[new] = self.classes.members.pop(root, [m for _, m in members])

    def run(self) -> None:
        kept = []
        for e in self.p.equations:
            if not self.alias(e):
                kept.append(e)
        self._reroot()
        mapping: dict[str, ir.Expr] = {}
        for name in list(self.classes.parent):
            sign, root = self.classes.find(name)
            target = self.value.get(root, ir.Ref((root,)))
            mapping[name] = target if sign > 0 else simplify(ir.Unary("-", target))
        for root, value in self.value.items():
            mapping[root] = value
        self._transfer_starts(mapping)
        self._derivatives(mapping)
        self.p.equations = [ir.Equal(substitute(e.lhs, mapping), substitute(e.rhs, mapping), e.span) for e in kept]
        self.p.initial_equations = [ir.Equal(substitute(e.lhs, mapping), substitute(e.rhs, mapping), e.span)
                                    for e in self.p.initial_equations]
        self.p.aliases.update(mapping)

    def _transfer_starts(self, mapping: dict[str, ir.Expr]) -> None:
        """A representative without a start value takes the best member's (sign applied)."""
        best: dict[str, tuple] = {}
        for name, target in mapping.items():
            ref = _signed_ref(target)
            if ref is None:
                continue
            sign, root = ref
            v = self.p.variables[name]
            if v.start is None:
                continue
            rank = (v.fixed is True, -name.count("."))
            if root not in best or rank > best[root][0]:
                best[root] = (rank, sign, v)
        select = dict(self.p.state_select)
        for name, target in mapping.items():  # the representative takes the strongest stateSelect
            ref = _signed_ref(target)
            if ref is not None and name in select:
                order = ("never", "avoid", "default", "prefer", "always")
                if order.index(select[name]) > order.index(select.get(ref[1], "default")):
                    select[ref[1]] = select[name]
        self.p.state_select = select
        for root, (_, sign, v) in best.items():
            r = self.p.variables.get(root)
            if r is None or root in self.p.known:
                continue
            changes = {}
            if r.start is None:
                changes["start"] = v.start if sign > 0 else ir.Unary("-", v.start)
            if r.fixed is None and v.fixed is not None:
                changes["fixed"] = v.fixed
            if changes:
                self.p.variables[root] = dataclasses.replace(r, **changes)

    def _derivatives(self, mapping: dict[str, ir.Expr]) -> None:
        """Where a state's derivative was eliminated, its representative is the derivative;
        eliminated states have none of their own."""
        for x, d in list(self.p.derivative.items()):
            if x in mapping:
                del self.p.derivative[x]
                continue
            target = mapping.get(d)
            if target is None:
                continue
            ref = _signed_ref(target)
            assert ref is not None and ref[0] > 0, f"the derivative of {x} became {target!r}"
            self.p.derivative[x] = ref[1]


def _calls(node: ir.Expr):
    stack = [node]
    while stack:
        n = stack.pop()
        if isinstance(n, ir.Call):
            yield n
        stack.extend(children(n))


def eliminate_aliases(p: Problem) -> None:
    """Eliminate the simple aliases of ``p`` in place (see the module docstring)."""
    _Eliminator(p).run()
