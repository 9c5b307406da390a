"""``connect()`` as equations (Modelica 3.6, chapter 9).

Each ``connect(a, b)`` joins the scalar variables of two connectors pairwise (connectors of
classes by the names of their elements, recursively; connectors of a predefined type, such as
``RealInput``, as themselves).  The variables joined, directly or through others, form a
connection set: its potential variables are equal, and the sum of its flow variables is zero,
each counted positive where its connector is inside the class that writes the connect (an
element of a component of it) and negative where it is outside (a connector of that class
itself).  A flow variable that no connect joins from outside its component is zero.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from modelica import ir

from fmuexport.frontend.errors import FrontEndError, at
from fmuexport.frontend.expand import ir_span
from fmuexport.frontend.scope import Node
from fmuexport.frontend.values import InstanceRef, Val, binary

if TYPE_CHECKING:
    from fmuexport.frontend.equations import Connect
    from fmuexport.frontend.translate import Translator

__all__ = ["cardinality", "generate"]


class _Leaf:
    """A scalar of a connector: its flat name, reference, whether it is a flow, and where
    (owner path) its connector belongs."""

    __slots__ = ("name", "ref", "flow", "connector_owner", "relative")

    def __init__(self, name: str, ref: ir.Ref, flow: bool, connector_owner: tuple[str, ...], relative: str) -> None:
        self.name, self.ref, self.flow, self.connector_owner, self.relative = name, ref, flow, connector_owner, relative


def _leaves(tr: Translator, item: object, span) -> list[_Leaf]:
    """The scalars of one connector element, in a fixed order, with names relative to it."""
    if isinstance(item, InstanceRef) and item.node is not None:
        node: Node = item.node  # type: ignore[assignment]
        if node.restriction not in ("connector",) and getattr(node, "component_of", None) is not None:
            raise FrontEndError(f"{at(span)}connect() of {'.'.join(node.path or ())}, a {node.restriction}, not a "
                                "connector")
        owner = _connector_owner(node.component_of.owner)  # type: ignore[attr-defined]
        out: list[_Leaf] = []
        _collect(tr, node, "", owner, out, span)
        return out
    if isinstance(item, ir.Ref):
        info = tr._refs.get(item.name)
        if info is None:
            raise FrontEndError(f"{at(span)}connect() of {item.name}, which is not a connector")
        component, _ = info
        if component.connector_type == "stream":
            raise FrontEndError(f"{at(span)}stream variables ({item.name}) are not supported")
        return [_Leaf(item.name, item, component.connector_type == "flow", _connector_owner(component.owner), "")]
    raise FrontEndError(f"{at(span)}connect() of something that is not a connector")


def _connector_owner(owner: Node) -> tuple[str, ...]:
    """The path of the instance a connector belongs to: for an element of a connector
    (``plug_p.pin[2]``), that of the outermost connector's owner."""
    while owner.restriction in ("connector", "expandable connector") and getattr(owner, "component_of", None):
        owner = owner.component_of.owner  # type: ignore[attr-defined]
    return owner.path or ()


def _collect(tr: Translator, node: Node, prefix: str, owner: tuple[str, ...], out: list[_Leaf], span) -> None:
    for component in tr.components(node):
        if component.connector_type == "stream":
            raise FrontEndError(f"{at(span)}stream variables ({component.qualified_name}) are not supported")
        if component.variability in ("parameter", "constant"):
            continue
        for index in component.indices():
            relative = f"{prefix}{component.name}{_index(index)}"
            if component.is_builtin:
                ref = ir.Ref(component.element_parts(index))
                tr.variable_refs(component)
                out.append(_Leaf(".".join(component.element_parts(index)), ref, component.connector_type == "flow",
                                 owner, relative))
            else:
                _collect(tr, component.node(index), relative + ".", owner, out, span)


def _index(index: tuple[int, ...]) -> str:
    return f"[{', '.join(map(str, index))}]" if index else ""


class _Sets:
    """Union-find over connection-set elements."""

    def __init__(self) -> None:
        self.parent: dict[object, object] = {}
        self.order: list[object] = []

    def add(self, x: object) -> None:
        if x not in self.parent:
            self.parent[x] = x
            self.order.append(x)

    def find(self, x: object) -> object:
        while self.parent[x] is not x and self.parent[x] != x:
            self.parent[x] = self.parent[self.parent[x]]
            x = self.parent[x]
        return x

    def union(self, a: object, b: object) -> None:
        self.add(a)
        self.add(b)
        ra, rb = self.find(a), self.find(b)
        if ra != rb:
            self.parent[rb] = ra

    def groups(self) -> list[list[object]]:
        groups: dict[object, list[object]] = {}
        for x in self.order:
            groups.setdefault(self.find(x), []).append(x)
        return list(groups.values())


def generate(tr: Translator, instances: list[Node], connects: list[Connect]) -> list[ir.Equal]:
    """The equations of every connection set, and ``flow = 0`` for every flow variable of a
    connector that no connect joins from outside its component."""
    potentials = _Sets()
    flows = _Sets()
    refs: dict[str, ir.Ref] = {}
    spans: dict[object, object] = {}
    for c in connects:
        a, b = _elements(c.a), _elements(c.b)
        if len(a) != len(b):
            raise FrontEndError(f"{at(c.span)}connect() of {len(a)} and {len(b)} connectors")
        scope_path = c.scope.path or ()
        for x, y in zip(a, b):
            la, lb = _leaves(tr, x, c.span), _leaves(tr, y, c.span)
            if [leaf.relative for leaf in la] != [leaf.relative for leaf in lb]:
                names_a = sorted(leaf.relative for leaf in la)
                names_b = sorted(leaf.relative for leaf in lb)
                if names_a != names_b:
                    raise FrontEndError(f"{at(c.span)}connect() of connectors with different elements "
                                        f"({', '.join(names_a)}) and ({', '.join(names_b)})")
                by_name = {leaf.relative: leaf for leaf in lb}
                lb = [by_name[leaf.relative] for leaf in la]
            for p, q in zip(la, lb):
                if p.flow != q.flow:
                    raise FrontEndError(f"{at(c.span)}connect() joins the flow variable "
                                        f"{p.name if p.flow else q.name} with the potential variable "
                                        f"{q.name if p.flow else p.name}")
                refs[p.name], refs[q.name] = p.ref, q.ref
                if p.flow:
                    ka = (p.name, _side(p, scope_path))
                    kb = (q.name, _side(q, scope_path))
                    flows.union(ka, kb)
                    spans.setdefault(ka, c.span)
                else:
                    potentials.union(p.name, q.name)
                    spans.setdefault(p.name, c.span)
    out: list[ir.Equal] = []
    for group in potentials.groups():
        first = group[0]
        for other in group[1:]:
            out.append(ir.Equal(refs[first], refs[other], ir_span(spans.get(first))))  # type: ignore[arg-type]
    inside_seen: set[str] = set()
    for group in flows.groups():
        total: ir.Expr | None = None
        for name, side in group:  # type: ignore[misc]
            if side == "inside":
                inside_seen.add(name)
            term = refs[name]
            if total is None:
                total = term if side == "inside" else ir.Unary("-", term)
            else:
                total = binary("+" if side == "inside" else "-", total, term)
        out.append(ir.Equal(ir.IntLiteral(0), total, ir_span(spans.get(group[0]))))  # type: ignore[arg-type]
    # every flow variable of every connector: zero unless joined from outside its component
    for node in instances:
        for component in tr.components(node):
            if component.is_builtin or (component.decl.outer and not component.decl.inner):
                continue
            t = component.type
            if not isinstance(t, Node) or t.restriction not in ("connector",):
                continue
            for index in component.indices():
                leaves: list = []
                _collect(tr, component.node(index), "", node.path or (), leaves, component.span)
                for leaf in leaves:
                    if leaf.flow and leaf.name not in inside_seen:
                        out.append(ir.Equal(leaf.ref, ir.IntLiteral(0), ir_span(component.span)))
                        inside_seen.add(leaf.name)
    return out


def _side(leaf: _Leaf, scope_path: tuple[str, ...]) -> str:
    """``outside`` for a connector of the class that writes the connect, else ``inside``."""
    return "outside" if leaf.connector_owner == scope_path else "inside"


def _elements(v: Val) -> list[object]:
    return list(v.data.flat)


def cardinality(tr: Translator, e, scope: Node, env, span) -> int:
    """How many ``connect`` equations of the whole model name the connector ``e`` (Modelica 3.6,
    3.7.4.3; deprecated, but StateGraph checks its ports with it)."""
    value = tr.expander.expand(e, scope, env)
    if not value.is_scalar:
        raise FrontEndError(f"{at(span)}cardinality() of an array of connectors")
    item = value.item()
    name = item.name if isinstance(item, InstanceRef) else getattr(item, "name", None)
    if name is None:
        raise FrontEndError(f"{at(span)}cardinality() of something that is not a connector")
    counts = getattr(tr, "_cardinality", None)
    if counts is None:
        if getattr(tr, "_counting", False):
            raise _Counting(f"{at(span)}cardinality() used to decide which connect() equations exist")
        tr._counting = True  # type: ignore[attr-defined]
        try:
            counts = _census(tr)
        finally:
            tr._counting = False  # type: ignore[attr-defined]
        tr._cardinality = counts  # type: ignore[attr-defined]
    return counts.get(name, 0)


class _Counting(FrontEndError):
    """cardinality() asked for while the connects are being counted."""


def _census(tr: Translator) -> dict[str, int]:
    """Each connector's number of connect equations, over every instance of the model."""
    from fmuexport.frontend.equations import Flattener

    counts: dict[str, int] = {}
    counter = Flattener(tr)
    assert tr.root is not None
    for node in tr._instances(tr.root):
        for scope in _sections(node):
            composition = scope.definition.composition
            if composition is None:
                continue
            for section in composition.equations:
                if not section.initial:
                    _count(counter, section.equations, scope, {}, counts)
    return counts


def _sections(node: Node):
    yield node
    for base in node.bases:
        yield from _sections(base)


def _count(fl, equations, scope: Node, env, counts: dict[str, int]) -> None:
    from fmuexport.syntax import ast

    for eq in equations:
        if isinstance(eq, ast.Connect):
            try:
                ends = fl.ex.expand(eq.a, scope, env), fl.ex.expand(eq.b, scope, env)
            except FrontEndError:
                continue  # a disabled component, an element an expandable connector gains later
            for v in ends:
                for x in v.data.flat:
                    name = x.name if isinstance(x, InstanceRef) else getattr(x, "name", None)
                    if name:
                        counts[name] = counts.get(name, 0) + 1
        elif isinstance(eq, ast.ForEquation):
            for inner in fl.iterations(eq.iterators, scope, env):
                _count(fl, eq.body, scope, inner, counts)
        elif isinstance(eq, ast.IfEquation):
            for condition, body in eq.branches:
                try:
                    value, _ = fl.decided(condition, scope, env, eq.span)
                except _Counting:
                    value = None
                if value is True:
                    _count(fl, body, scope, env, counts)
                    break
                if value is None:
                    break  # connects under a condition known only at run time are refused later
            else:
                _count(fl, eq.otherwise, scope, env, counts)
