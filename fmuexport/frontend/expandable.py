"""Expandable connectors (Modelica 3.6, 9.1.3): buses whose elements the connections make.

``connect(sine.y, bus.realSignal1)`` adds ``realSignal1`` to the expandable connector ``bus``
where it does not declare it, of the type of what it is connected to (:func:`connect_ends`).
Expandable connectors connected to each other end up with the union of their elements, and each
element is connected to its namesake (:func:`resolve`, after every instance's equations, so that
the additions of every connect are known).  An element an expandable connector declares but no
connection uses is not there: it is removed, as the specification has only the elements that
are connected exist.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from fmuexport.frontend.errors import FrontEndError, MissingElement, at
from fmuexport.frontend.scope import Element, Node
from fmuexport.frontend.values import InstanceRef, Val
from fmuexport.syntax import ast

if TYPE_CHECKING:
    from fmuexport.frontend.equations import Flattener
    from fmuexport.frontend.expand import Env
    from fmuexport.frontend.translate import Translator

__all__ = ["connect_ends", "is_expandable", "resolve"]


def is_expandable(node: object) -> bool:
    return isinstance(node, Node) and node.restriction == "expandable connector"


def _expand(fl: Flattener, e: ast.ComponentRef, scope: Node, env: Env) -> tuple[Val | None, MissingElement | None]:
    try:
        return fl.ex.expand(e, scope, env), None
    except MissingElement as missing:
        return None, missing


def connect_ends(fl: Flattener, a: ast.ComponentRef, b: ast.ComponentRef, scope: Node, env: Env,
                 span) -> tuple[Val, Val]:
    """The two ends of ``connect(a, b)``, an element one of them names on an expandable connector
    added to it first, of the other end's type."""
    va, ma = _expand(fl, a, scope, env)
    vb, mb = _expand(fl, b, scope, env)
    if ma is not None and mb is not None:
        raise FrontEndError(f"{at(span)}connect() of two elements that their expandable connectors do not have "
                            f"({ma.name!r}, {mb.name!r}): the type of neither is known")
    if ma is not None:
        _add(fl.tr, ma.node, ma.name, vb, span)  # type: ignore[arg-type]
        va = fl.ex.expand(a, scope, env)
    if mb is not None:
        _add(fl.tr, mb.node, mb.name, va, span)  # type: ignore[arg-type]
        vb = fl.ex.expand(b, scope, env)
    return va, vb  # type: ignore[return-value]


def _add(tr: Translator, node: Node, name: str, other: Val, span) -> None:
    """``name`` added to the expandable connector ``node``, declared as ``other`` is."""
    first = other.data.flat[0] if other.data.size else None
    if isinstance(first, InstanceRef) and first.node is not None:
        component = first.node.component_of  # type: ignore[attr-defined]
    elif first is not None and getattr(first, "name", None) in tr._refs:
        component = tr._refs[first.name][0]  # type: ignore[union-attr]
    else:
        raise FrontEndError(f"{at(span)}connect() adds {name!r} to the expandable connector "
                            f"{'.'.join(node.path or ())}, but what it is connected to is not a connector")
    dims = tuple(ast.Integer(n) for n in other.shape)
    decl = ast.Component(name=name, type_name=component.decl.type_name, subscripts=dims, span=span)
    element = Element(name, decl, component.scope)
    element.causal = False  # its direction is the connection's, not that of the type it is copied from
    node.root.table()[name] = element
    added = getattr(node.root, "added", set())
    added.add(name)
    node.root.added = added  # type: ignore[attr-defined]


def resolve(tr: Translator, fl: Flattener) -> None:
    """The elements of the expandable connectors: those connections add and those they use
    (declared ones no connection uses are removed), the same in expandable connectors connected
    to each other, where each element is connected to its namesake."""
    from fmuexport.frontend.equations import Connect

    used = _endpoint_names(fl.connects) | {".".join(n.path or ()) for a, b, _, _ in fl.bus_pairs for n in (a, b)}
    nodes: dict[int, Node] = {}
    for a, b, _, _ in fl.bus_pairs:
        for n in (a, b):
            while n is not None:
                if is_expandable(n):
                    nodes[id(n.root)] = n.root
                n = getattr(n, "up", None)
    for name in used:
        info = tr._refs.get(name)
        node = info[0].owner if info is not None else None
        while node is not None:
            if is_expandable(node):
                nodes[id(node.root)] = node.root
            node = getattr(node, "up", None)
    for c in fl.connects:
        for v in (c.a, c.b):
            for x in v.data.flat:
                node = x.node if isinstance(x, InstanceRef) else None
                while node is not None:
                    if is_expandable(node):
                        nodes[id(node.root)] = node.root
                    node = getattr(node, "up", None)
    present: dict[int, set[str]] = {}
    for key, node in nodes.items():
        prefix = ".".join(node.path or ())
        present[key] = set(getattr(node, "added", set())) | {
            name for name, element in node.table().items()
            if not element.is_class and _uses(used, f"{prefix}.{name}" if prefix else name)}
    pairs = list(fl.bus_pairs)
    seen = {(id(a.root), id(b.root)) for a, b, _, _ in pairs}
    changed = True
    while changed:
        changed = False
        for a, b, scope, span in list(pairs):
            for x, y in ((a.root, b.root), (b.root, a.root)):
                present.setdefault(id(x), set())
                present.setdefault(id(y), set())
                for name in present[id(x)] - present[id(y)]:
                    if name not in y.table():
                        element = x.table()[name]
                        copy = Element(name, element.decl, element.scope)
                        copy.causal = getattr(element, "causal", True)
                        y.table()[name] = copy
                    present[id(y)].add(name)
                    changed = True
            for name in present[id(a.root)] & present[id(b.root)]:
                ca, cb = tr.component(a.root, name), tr.component(b.root, name)
                if ca.is_builtin or not (is_expandable(ca.type) and is_expandable(cb.type)):
                    continue
                for index in ca.indices():
                    na, nb = ca.node(index).root, cb.node(index).root
                    if (id(na), id(nb)) not in seen:
                        seen.add((id(na), id(nb)))
                        pairs.append((na, nb, scope, span))
                        for n in (na, nb):
                            present.setdefault(id(n), set(getattr(n, "added", set())))
                        changed = True
    for key, node in list(nodes.items()) + [(id(a.root), a.root) for a, _, _, _ in pairs] + \
            [(id(b.root), b.root) for _, b, _, _ in pairs]:
        table = node.table()
        for name, element in list(table.items()):
            if not element.is_class and name not in present.get(key, set()):
                del table[name]  # declared, but no connection uses it: not there
                node.components.pop(name, None)
    for a, b, scope, span in pairs:
        for name in sorted(present[id(a.root)] & present[id(b.root)]):
            ca, cb = tr.component(a.root, name), tr.component(b.root, name)
            if not ca.is_builtin and is_expandable(ca.type):
                continue  # a pair of its own
            ref = ast.ComponentRef((ast.RefPart(name),), span=span)
            va = fl.ex.component_value(ca, (), (), scope, {}, ref)
            vb = fl.ex.component_value(cb, (), (), scope, {}, ref)
            fl.connects.append(Connect(va, vb, scope, span))


def _uses(used: set[str], path: str) -> bool:
    return any(x == path or x.startswith(path + ".") or x.startswith(path + "[") for x in used)


def _endpoint_names(connects) -> set[str]:
    out = set()
    for c in connects:
        for v in (c.a, c.b):
            for x in v.data.flat:
                n = x.name if isinstance(x, InstanceRef) else getattr(x, "name", None)
                if n:
                    out.add(n)
    return out
