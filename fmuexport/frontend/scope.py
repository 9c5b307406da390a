"""Classes as scopes: their elements (declared and inherited), imports, and name look-up.

A :class:`Node` is a class definition in a context: the node that encloses it (look-up goes
there next), the modification applied to it, and -- for a class instantiated as part of the
model -- the instance path its components' names start with.  Its element table
(:meth:`Node.table`) holds what the class declares and what it inherits through ``extends``,
in declaration order, each :class:`Element` with the scope its declaration is written in and
the modification that reaches it from outside; redeclarations (``redeclare`` elements and
modifiers) replace the element they name.  An ``extends`` clause gives a node of its own
(:attr:`Node.bases`) whose elements are the derived node's, so that the base class's own
equations find the redeclared and modified elements while looking further out in the base
class's own enclosing scopes.

Look-up (Modelica 3.6, 5.3): a simple name is sought in the class's elements, then its
imports, then the enclosing classes outward (stopping at an ``encapsulated`` one), then the
top level (the loaded libraries and the predefined types); a composite name ``A.B.C`` looks
``A`` up that way and the rest inside it.  The base class of an ``extends`` clause is sought
without the class's inherited elements (5.6.1).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

from fmuexport.frontend.errors import FrontEndError, at
from fmuexport.frontend.mods import EMPTY, Mod, from_class_modification, from_modification
from fmuexport.frontend.types import BUILTIN_TYPES, PREDEFINED_ENUMERATIONS, Builtin, Enumeration, TypeDims
from fmuexport.syntax import ast

if TYPE_CHECKING:
    from fmuexport.frontend.context import Context
    from fmuexport.loading import ClassEntry

__all__ = ["Element", "Found", "Node", "TypeLike"]

TypeLike = "Node | Builtin | Enumeration"


@dataclass
class Element:
    """A named element of a class: a component or a class definition, with the scope its
    declaration is written in (``scope``), the modification applied to it from outside
    (``mod``), and the loader's entry of a class stored in a file of its own."""

    name: str
    decl: ast.Component | ast.ClassDef
    scope: Node
    mod: Mod = EMPTY
    inherited: bool = False
    entry: ClassEntry | None = None
    constraining: ast.ConstrainingClause | None = None
    kept_dims: tuple | None = None  # a redeclaration without subscripts keeps the original's: (subscripts, scope)
    base_mod: Mod = EMPTY  # a redeclared component keeps the modifiers of the declaration it replaces

    @property
    def is_class(self) -> bool:
        return isinstance(self.decl, ast.ClassDef)

    @property
    def span(self) -> ast.Span | None:
        return self.decl.span

    @property
    def protected(self) -> bool:
        return self.decl.visibility == "protected"


@dataclass
class Found:
    """What a name denotes: an element of ``owner``, a class, a predefined type, an
    enumeration literal (``value``, 1-based, of ``enumeration``)."""

    kind: str  # "element", "class", "builtin", "literal"
    element: Element | None = None
    owner: Node | None = None
    node: object = None
    value: int = 0


class Node:
    """A class definition in a context (see the module docstring)."""

    def __init__(self, ctx: Context, definition: ast.ClassDef, parent: Node | None, *, mod: Mod = EMPTY,
                 entry: ClassEntry | None = None, path: tuple[str, ...] | None = None, root: Node | None = None,
                 prefixes: tuple[str, ...] = (), dims: tuple[TypeDims, ...] = (), alias: str = "") -> None:
        self.ctx = ctx
        self.definition = definition
        self.parent = parent
        self.mod = mod
        self.entry = entry
        self.path = path
        self.root = root if root is not None else self
        self.prefixes = prefixes
        self.dims = dims
        self.alias = alias
        self._table: dict[str, Element] | None = None
        self._declared: dict[str, Element] | None = None
        self._bases: list[Node] = []
        self._building = False
        self._classes: dict[str, object] = {}
        self.components: dict[str, object] = {}  # of an instance root: name -> frontend.instance.Component
        self.external_object = False  # extends ExternalObject (known once the table is built)

    # ---------------------------------------------------------------------------------------
    # identity

    @property
    def name(self) -> str:
        return self.definition.name

    @property
    def qualified(self) -> str:
        """The class's full name (``Modelica.Blocks.Continuous.PID``)."""
        if self.alias:
            return self.alias
        if self.entry is not None:
            return self.entry.qualified_name
        return f"{self.parent.qualified}.{self.name}" if self.parent is not None else self.name

    @property
    def class_name(self) -> str:
        """The full name of the class the definition is, not that of a short class naming it
        (``Modelica.Units.SI.ComplexCurrent`` is ``Complex``): what record values are typed by."""
        if self.entry is not None:
            return self.entry.qualified_name
        return f"{self.parent.class_name}.{self.name}" if self.parent is not None else self.name

    @property
    def restriction(self) -> str:
        return self.definition.restriction

    @property
    def file(self) -> str:
        span = self.definition.span
        if span is not None:
            return span.file
        return self.entry.file if self.entry is not None else ""

    @property
    def span(self) -> ast.Span | None:
        return self.definition.span

    def __repr__(self) -> str:
        return f"<Node {self.qualified}{' @' + '.'.join(self.path) if self.path else ''}>"

    @property
    def type_name(self) -> str:
        return self.qualified

    # ---------------------------------------------------------------------------------------
    # new nodes of the same class

    def with_mod(self, outer: Mod) -> Node:
        """This class with ``outer`` applied over its modification."""
        if not outer:
            return self
        return Node(self.ctx, self.definition, self.parent, mod=outer.merged(self.mod), entry=self.entry,
                    prefixes=self.prefixes, dims=self.dims, alias=self.alias)

    def instantiate(self, path: tuple[str, ...], mod: Mod) -> Node:
        """An instance of this class at ``path`` with ``mod`` over its own modification."""
        return Node(self.ctx, self.definition, self.parent, mod=mod.merged(self.mod), entry=self.entry, path=path,
                    prefixes=self.prefixes, dims=self.dims, alias=self.alias)

    def _base_node(self, base: Node, mod: Mod) -> Node:
        """The node of an ``extends`` clause of this one: the base class, modified, whose
        elements are this node's."""
        return Node(self.ctx, base.definition, base.parent, mod=mod.merged(base.mod), entry=base.entry,
                    path=self.path, root=self.root, alias=base.alias)

    # ---------------------------------------------------------------------------------------
    # elements

    def _composition(self) -> ast.Composition:
        c = self.definition.composition
        return c if c is not None else ast.Composition()

    def declared(self) -> dict[str, Element]:
        """The elements written in this class (no inherited ones), before redeclarations."""
        if self._declared is None:
            declared: dict[str, Element] = {}
            for e in self._composition().elements:
                if isinstance(e, (ast.Component, ast.ClassDef)):
                    if e.name in declared:
                        raise FrontEndError(f"{at(e.span)}'{e.name}' is declared twice in {self.qualified}")
                    declared[e.name] = Element(e.name, e, self, self.mod.get(e.name), constraining=e.constraining)
            self._declared = declared
        return self._declared

    def _redeclared(self, element: Element) -> Element:
        """``element`` as the modification reaching it redeclares it, if it does."""
        r = element.mod.redeclare
        if r is None:
            return element
        if not (element.decl.replaceable or element.decl.redeclare):
            raise FrontEndError(f"{at(r.element.span)}{element.name} is not replaceable (declared at "
                                f"{at(element.span, '')}) and cannot be redeclared")
        outer = Mod(binding=element.mod.binding, sub=element.mod.sub, final=element.mod.final,
                    each=element.mod.each, span=element.mod.span)
        constraining = r.constraining or element.constraining
        if element.constraining is not None:  # the constraining clause's modifiers stay (7.3.2)
            outer = outer.merged(from_class_modification(element.constraining.modification, element.scope))
        kept = None
        old, new = element.decl, r.element
        if isinstance(old, ast.Component) and isinstance(new, ast.Component) and not (new.subscripts or
                                                                                     new.type_subscripts):
            if old.subscripts or old.type_subscripts:
                kept = (tuple(old.subscripts) + tuple(old.type_subscripts), element.scope)
            elif element.kept_dims is not None:
                kept = element.kept_dims
        base = EMPTY
        if isinstance(old, ast.Component) and isinstance(new, ast.Component):
            # the replaced declaration's own modifiers stay, under the redeclaration's (VoltageSource's
            # signalSource(final offset = offset) keeps its offset when SineVoltage redeclares it a Sine)
            base = declared_mod(element).merged(element.base_mod)
        return Element(element.name, r.element, r.scope, outer, element.inherited, constraining=constraining,
                       kept_dims=kept, base_mod=base)

    def table(self) -> dict[str, Element]:
        """Every element of the class by name: declared and inherited, redeclarations applied,
        in declaration order (an inherited element where its ``extends`` clause is)."""
        if self._table is not None:
            return self._table
        if self._building:
            raise FrontEndError(f"{at(self.span)}{self.qualified} extends itself")
        self._building = True
        try:
            declared = self.declared()
            table: dict[str, Element] = {}
            if self.definition.kind == "extends":
                self._class_extends(table)
            for e in self._composition().elements:
                if isinstance(e, ast.Extends) and e.base.parts == ("ExternalObject",):
                    self.external_object = True  # Modelica 3.6, 12.9.7: its constructor and destructor
                elif isinstance(e, ast.Extends):
                    base = self._extends_base(e)
                    node = self._base_node(base, self.mod.merged(from_class_modification(e.modification, self)))
                    self._bases.append(node)
                    for name, inherited in node.table().items():
                        local = declared.get(name)
                        if local is not None and not local.decl.redeclare and not _same_declaration(local, inherited):
                            raise FrontEndError(f"{at(local.span)}'{name}' is declared in {self.qualified} and "
                                                f"inherited from {base.qualified} ({at(inherited.span, '')})")
                        if local is None:
                            table[name] = Element(name, inherited.decl, inherited.scope, inherited.mod, True,
                                                  inherited.entry, inherited.constraining, inherited.kept_dims,
                                                  inherited.base_mod)
                elif isinstance(e, (ast.Component, ast.ClassDef)):
                    table[e.name] = declared[e.name]
            self._table = {name: self._redeclared(e) for name, e in table.items()}
        finally:
            self._building = False
        return self._table

    @property
    def is_external_object(self) -> bool:
        self.table()
        return self.external_object or any(b.is_external_object for b in self._bases)

    @property
    def bases(self) -> list[Node]:
        """The nodes of this class's ``extends`` clauses, in order."""
        self.table()
        return self._bases

    def predefined_base(self) -> Builtin | Enumeration | None:
        """For a type written as a long class that extends a predefined type (``type TypeString
        extends String; annotation(...); end TypeString``), that type with the modifications."""
        if self.restriction != "type" or self.definition.kind != "long":
            return None
        extends = [e for e in self._composition().elements if isinstance(e, ast.Extends)]
        others = [e for e in self._composition().elements if isinstance(e, ast.Component)]
        if len(extends) != 1 or others:
            return None
        found = self.lookup_type(extends[0].base, declared_only=True)
        if isinstance(found, Node):
            return found.predefined_base()
        mod = self.mod.merged(from_class_modification(extends[0].modification, self))
        return found.with_mod(mod)

    def _extends_base(self, e: ast.Extends) -> Node:
        found = self.lookup_type(e.base, declared_only=True)
        if not isinstance(found, Node):
            raise FrontEndError(f"{at(e.span)}extending the predefined type {e.base} is only allowed in a short "
                                "class definition (type T = Real(...)) in this compiler")
        if found is self or found.definition is self.definition and found.parent is self.parent:
            raise FrontEndError(f"{at(e.span)}{self.qualified} extends itself")
        return found

    def _class_extends(self, table: dict[str, Element]) -> None:
        """``redeclare model extends M ... end M``: the inherited class M of the enclosing
        class, extended by this body (Modelica 3.6, 7.3.1)."""
        enclosing = self.parent
        inherited = None
        if enclosing is not None:
            for base in enclosing.bases:
                inherited = base.table().get(self.name)
                if inherited is not None:
                    break
        if inherited is None or not inherited.is_class:
            raise FrontEndError(f"{at(self.span)}'class extends {self.name}': no inherited class {self.name} "
                                f"in {enclosing.qualified if enclosing else 'the top level'}")
        base = inherited.scope.class_node(inherited)
        if not isinstance(base, Node):
            raise FrontEndError(f"{at(self.span)}'class extends {self.name}' of a predefined type is not supported")
        node = self._base_node(base, self.mod.merged(from_class_modification(self.definition.modification, self)))
        self._bases.append(node)
        for name, element in node.table().items():
            table[name] = Element(name, element.decl, element.scope, element.mod, True, element.entry,
                                  element.constraining)

    def find(self, name: str, declared_only: bool = False) -> Element | None:
        """The element ``name`` of this class (only those written in it, with
        ``declared_only``), or a class of a package stored in a directory."""
        # while the table is being built (an extends clause being resolved), only what the class
        # itself declares is seen: its base classes' elements are not there yet (5.6.1)
        element = (self.declared() if declared_only or self._building else self.table()).get(name)
        if element is None and self.entry is not None:
            member = self.entry.member(name)
            if member is not None:
                element = Element(name, member.definition, self, self.mod.get(name), entry=member)
                element = self._redeclared(element)
        return element

    def imports(self) -> list[ast.Import]:
        return [e for e in self._composition().elements if isinstance(e, ast.Import)]

    # ---------------------------------------------------------------------------------------
    # classes

    def class_node(self, element: Element) -> Node | Builtin | Enumeration:
        """The type an element that is a class definition denotes, as declared in this node."""
        if not element.mod and not element.inherited:
            cached = self._classes.get(element.name)
            if cached is not None and getattr(cached, "_element_decl", None) is element.decl:
                return cached
        decl = element.decl
        assert isinstance(decl, ast.ClassDef)
        scope = element.scope
        qualified = f"{scope.qualified}.{decl.name}" if element.entry is None else element.entry.qualified_name
        if decl.kind == "short":
            assert decl.base is not None
            base = scope.lookup_type(decl.base)
            own = from_class_modification(decl.modification, scope)
            mod = element.mod.merged(own)
            dims = (TypeDims(decl.base_subscripts, scope),) if decl.base_subscripts else ()
            if isinstance(base, Node):
                result: Node | Builtin | Enumeration = Node(
                    self.ctx, base.definition, base.parent, mod=mod.merged(base.mod), entry=base.entry,
                    prefixes=tuple(decl.base_prefixes) + base.prefixes, dims=dims + base.dims, alias=qualified)
                result._short = decl  # type: ignore[attr-defined]
            elif isinstance(base, Builtin):
                result = Builtin(base.name, mod.merged(base.mod), tuple(decl.base_prefixes) + base.prefixes,
                                 dims + base.dims, qualified)
            else:
                result = Enumeration(base.qualified, base.literals, base.descriptions, mod.merged(base.mod),
                                     tuple(decl.base_prefixes) + base.prefixes, dims + base.dims)
        elif decl.kind == "enumeration":
            if decl.literals is None:
                raise FrontEndError(f"{at(decl.span)}enumeration(:) ({qualified}) is not supported")
            result = Enumeration(qualified, tuple(lit.name for lit in decl.literals),
                                 tuple(lit.description for lit in decl.literals), element.mod)
        elif decl.kind == "der":
            raise FrontEndError(f"{at(decl.span)}the derivative function {qualified} = der(...) is not supported")
        else:
            result = Node(self.ctx, decl, scope, mod=element.mod, entry=element.entry,
                          alias=qualified if element.entry is None else "")
            predefined = result.predefined_base()
            if predefined is not None:  # type T extends Real(...) ... end T, written as a long class
                result = predefined
        if not element.mod and not element.inherited:
            try:
                result._element_decl = decl  # type: ignore[union-attr]
            except AttributeError:  # a frozen Builtin/Enumeration: cache by name only when it is ours
                pass
            self._classes[element.name] = result
        return result

    # ---------------------------------------------------------------------------------------
    # look-up

    def lookup_simple(self, name: str, declared_only: bool = False) -> Found | None:
        """What the simple name ``name`` denotes seen from this class (see the module docstring)."""
        node: Node | None = self
        first = True
        while node is not None:
            element = node.find(name, declared_only=declared_only and first)
            if element is not None:
                return Found("element", element, node)
            imported = node._imported(name)
            if imported is not None:
                return imported
            if node.definition.encapsulated:
                break
            node, first = node.parent, False
        return self.ctx.global_name(name)

    def _imported(self, name: str) -> Found | None:
        for imp in self.imports():
            parts = imp.name.parts
            if imp.kind == "qualified" and parts[-1] == name:
                return self.ctx.resolve_global(parts, imp.span)
            if imp.kind == "renamed" and imp.alias == name:
                return self.ctx.resolve_global(parts, imp.span)
            if imp.kind == "multiple" and name in imp.names:
                return self.ctx.resolve_global(parts + (name,), imp.span)
            if imp.kind == "unqualified":
                target = self.ctx.as_class(self.ctx.resolve_global(parts, imp.span), imp.span, str(imp.name))
                if isinstance(target, Node):
                    element = target.find(name)
                    if element is not None:
                        return Found("element", element, target)
        return None

    def lookup_type(self, name: ast.Name, declared_only: bool = False) -> Node | Builtin | Enumeration:
        """The class a type specifier names, seen from this class."""
        parts = name.parts
        found = (self.ctx.resolve_global(parts[:1], name.span) if name.fully_qualified
                 else self.lookup_simple(parts[0], declared_only))
        if found is None:
            raise FrontEndError(f"{at(name.span)}class {parts[0]!r} not found (looking up {name} from "
                                f"{self.qualified})")
        current = self.ctx.as_class(found, name.span, str(name))
        for part in parts[1:]:
            if not isinstance(current, Node):
                raise FrontEndError(f"{at(name.span)}{name}: {current.type_name} has no class {part!r}")
            element = current.find(part)
            if element is None or not element.is_class:
                raise FrontEndError(f"{at(name.span)}class {name} not found: {current.qualified} has no class "
                                    f"{part!r}")
            current = current.class_node(element)
        return current

    # ---------------------------------------------------------------------------------------
    # annotations

    def annotation(self) -> ast.Annotation | None:
        d = self.definition
        if d.kind in ("long", "extends") and d.composition is not None:
            return d.composition.annotation
        return d.annotation


def _same_declaration(a: Element, b: Element) -> bool:
    """Two declarations of one name that Modelica merges: the same but for their annotations
    and descriptions (a diagram's placement differs where the same connector is declared again)."""
    def essence(decl):
        if isinstance(decl, (ast.Component, ast.ClassDef)):
            return replace(decl, annotation=None, description="")
        return decl

    return essence(a.decl) == essence(b.decl)


def declared_mod(element: Element) -> Mod:
    """The modification written in ``element``'s own declaration."""
    decl = element.decl
    if isinstance(decl, ast.Component):
        return from_modification(decl.modification, element.scope, final=decl.final, span=decl.span)
    return EMPTY


def builtin_type(name: str) -> Builtin | Enumeration | None:
    if name in BUILTIN_TYPES:
        return Builtin(name)
    return PREDEFINED_ENUMERATIONS.get(name)
