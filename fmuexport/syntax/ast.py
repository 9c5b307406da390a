"""The abstract syntax of Modelica 3.6, as the parser returns it: plain, immutable data.

One node per construct of the grammar (Modelica Language Specification, appendix A), nothing
resolved: names are as written, modifications are not merged, ``extends`` is not followed.
Every node is a frozen, slotted dataclass, so a parsed file is a value that pickles (the parse
cache of :mod:`fmuexport.loading` stores files this way) and compares by content.

Positions: every node that an error message may have to point at carries ``span`` (file, line,
column), excluded from comparison, so that two parses of the same text at different places are
equal.  Annotations are kept as their source text (:class:`Annotation`) and parsed only when a
stage asks for one (``experiment``, ``uses``, ``Library``, ``Evaluate``, ``derivative``...): most
of a library's bytes are graphics and documentation that no compilation reads.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

__all__ = [
    "Algorithm", "Annotation", "Argument", "ArrayComprehension", "ArrayConstructor", "Assignment",
    "Binary", "BinaryOp", "Boolean", "Break", "BreakBinding", "Call", "CallEquation",
    "CallStatement", "ClassDef", "ClassModification", "Colon", "Component", "ComponentRef",
    "Composition", "Connect", "ConstrainingClause", "Element", "ElementModification",
    "ElementRedeclaration", "ElementReplaceable", "End", "EnumLiteral", "Equality", "Equation",
    "EquationSection", "Expr", "Extends", "External", "ForEquation", "ForStatement",
    "FunctionArgument", "IfEquation", "IfExpression", "IfStatement", "Import", "InheritanceBreak",
    "Integer", "Iterator", "Matrix", "Modification", "Name", "OutputList", "Range", "Real",
    "RefPart", "Return", "Span", "Statement", "StoredDefinition", "String", "Unary", "UnaryOp",
    "WhenEquation", "WhenStatement", "WhileStatement",
]


@dataclass(frozen=True, slots=True)
class Span:
    """Where a node was written: the file and its one-based line and column."""

    file: str
    line: int
    column: int

    def __str__(self) -> str:
        return f"{self.file}:{self.line}:{self.column}"


def _span() -> Span | None:
    return field(default=None, compare=False, repr=False)  # type: ignore[return-value]


# --------------------------------------------------------------------------------------------
# Names


@dataclass(frozen=True, slots=True)
class Name:
    """A type specifier or the name of an import or a modification: ``A.B.C``, ``.A.B`` when
    ``fully_qualified`` (the leading dot: look-up starts at the top level)."""

    parts: tuple[str, ...]
    fully_qualified: bool = False
    span: Span | None = _span()

    def __str__(self) -> str:
        return ("." if self.fully_qualified else "") + ".".join(self.parts)


# --------------------------------------------------------------------------------------------
# Expressions

type BinaryOp = Literal["+", "-", "*", "/", "^", ".+", ".-", ".*", "./", ".^",
                        "==", "<>", "<", "<=", ">", ">=", "and", "or"]
type UnaryOp = Literal["+", "-", ".+", ".-", "not"]


@dataclass(frozen=True, slots=True)
class Real:
    """An unsigned real literal; ``text`` as written (``1e-3``), for messages and exact output."""

    value: float
    text: str = field(default="", compare=False)
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Integer:
    """An unsigned integer literal."""

    value: int
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class String:
    """A string literal with its escapes resolved (``\\"``, ``\\n``...); concatenations of
    description strings (``"a" + "b"``) are joined by the parser."""

    value: str
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Boolean:
    value: bool
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class RefPart:
    """One part of a component reference: ``a[1, :]`` is ``RefPart("a", (Integer(1), Colon()))``."""

    name: str
    subscripts: tuple[Expr, ...] = ()


@dataclass(frozen=True, slots=True)
class ComponentRef:
    """``a.b[i].c``, ``.Modelica.Constants.pi`` (``fully_qualified``): subscripts on any part."""

    parts: tuple[RefPart, ...]
    fully_qualified: bool = False
    span: Span | None = _span()

    def __str__(self) -> str:
        return ("." if self.fully_qualified else "") + ".".join(p.name for p in self.parts)


@dataclass(frozen=True, slots=True)
class Colon:
    """The subscript ``:``."""

    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class End:
    """``end`` inside a subscript: the size of the dimension it subscripts."""

    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Unary:
    op: UnaryOp
    operand: Expr
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Binary:
    op: BinaryOp
    lhs: Expr
    rhs: Expr
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class IfExpression:
    """``if c1 then e1 elseif c2 then e2 else e3``: ``branches`` ((c1, e1), (c2, e2))."""

    branches: tuple[tuple[Expr, Expr], ...]
    otherwise: Expr
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Range:
    """``start:stop`` or ``start:step:stop``."""

    start: Expr
    stop: Expr
    step: Expr | None = None
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Iterator:
    """``i in 1:n`` of a ``for`` or a reduction; ``range`` None when omitted (``for i loop``)."""

    name: str
    range: Expr | None = None
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class FunctionArgument:
    """``function F(k = 2)`` passed as an argument (a partial application)."""

    function: Name
    named: tuple[tuple[str, Expr], ...] = ()
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Call:
    """``f(a, b, k = c)``; ``der(x)``, ``initial()``, ``pure(f(x))`` and every built-in operator are
    calls too.  A reduction (``sum(x[i] for i in 1:n)``) has one positional argument and its
    ``iterators``."""

    function: ComponentRef
    args: tuple[Expr, ...] = ()
    named: tuple[tuple[str, Expr], ...] = ()
    iterators: tuple[Iterator, ...] = ()
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class ArrayConstructor:
    """``{a, b, c}``."""

    elements: tuple[Expr, ...]
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class ArrayComprehension:
    """``{f(i) for i in 1:n}``."""

    body: Expr
    iterators: tuple[Iterator, ...]
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Matrix:
    """``[a, b; c, d]``: rows separated by ``;`` (each row a concatenation along dimension 2)."""

    rows: tuple[tuple[Expr, ...], ...]
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class OutputList:
    """``(a, , b)``: the left side of a multiple-output assignment or equation (None for an
    omitted output).  A parenthesized single expression is that expression, not an OutputList."""

    items: tuple[Expr | None, ...]
    span: Span | None = _span()


Expr = (Real | Integer | String | Boolean | ComponentRef | Colon | End | Unary | Binary |
        IfExpression | Range | Call | FunctionArgument | ArrayConstructor | ArrayComprehension |
        Matrix | OutputList)


# --------------------------------------------------------------------------------------------
# Annotations and modifications


@dataclass(frozen=True, slots=True)
class Annotation:
    """``annotation(...)``, kept as the source text between its parentheses; parsed on demand
    by :func:`fmuexport.syntax.parse_annotation` into a :class:`ClassModification`.  ``span`` is
    where the opening parenthesis is, so that positions inside the text can be told exactly."""

    text: str
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class BreakBinding:
    """``= break`` as a modification's value (Modelica 3.6): the inherited binding is removed,
    which is not the same as no binding written (``binding`` None keeps the inherited one)."""

    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Modification:
    """``(args) = expr``, ``(args)``, ``= expr`` or ``:= expr`` (``assign`` True); ``= break``
    is a :class:`BreakBinding` binding."""

    arguments: ClassModification | None = None
    binding: Expr | BreakBinding | None = None
    assign: bool = False
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class ElementModification:
    """``each final a.b(...) = expr "description"``."""

    name: Name
    modification: Modification | None = None
    each: bool = False
    final: bool = False
    description: str = ""
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class ConstrainingClause:
    """``constrainedby T(mod)``.  A description and annotation written after it apply to the whole
    declaration (specification 7.3.2.2): the parser stores them on the element, and leaves
    ``description`` empty."""

    type_name: Name
    modification: ClassModification | None = None
    description: str = ""
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class ElementRedeclaration:
    """``redeclare [each] [final] [replaceable] <short class | component>`` in a modification;
    ``element`` is a :class:`ClassDef` (short) or a :class:`Component` with its prefixes."""

    element: ClassDef | Component
    each: bool = False
    final: bool = False
    replaceable: bool = False
    constraining: ConstrainingClause | None = None
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class ElementReplaceable:
    """``[each] [final] replaceable <short class | component> [constrainedby ...]`` in a
    modification, without ``redeclare``."""

    element: ClassDef | Component
    each: bool = False
    final: bool = False
    constraining: ConstrainingClause | None = None
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class InheritanceBreak:
    """``break x`` or ``break connect(a, b)`` in the modification of an ``extends`` clause
    (Modelica 3.6): the inherited element ``name`` or the inherited ``connect`` equation is not
    inherited.  Exactly one of ``name`` and ``connect`` is set."""

    name: str | None = None
    connect: Connect | None = None
    span: Span | None = _span()


Argument = ElementModification | ElementRedeclaration | ElementReplaceable | InheritanceBreak


@dataclass(frozen=True, slots=True)
class ClassModification:
    """``(arg, arg, ...)``; :class:`InheritanceBreak` arguments only in an ``extends`` clause's."""

    arguments: tuple[Argument, ...] = ()
    span: Span | None = _span()


# --------------------------------------------------------------------------------------------
# Equations and statements


@dataclass(frozen=True, slots=True)
class Equality:
    """``lhs = rhs``; ``lhs`` may be an :class:`OutputList` for ``(a, b) = f(x)``."""

    lhs: Expr
    rhs: Expr
    description: str = ""
    annotation: Annotation | None = None
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Connect:
    a: ComponentRef
    b: ComponentRef
    description: str = ""
    annotation: Annotation | None = None
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class CallEquation:
    """A call standing as an equation: ``assert(...)``, ``terminate(...)``, ``reinit(x, v)``,
    a function without outputs."""

    call: Call
    description: str = ""
    annotation: Annotation | None = None
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class IfEquation:
    branches: tuple[tuple[Expr, tuple[Equation, ...]], ...]
    otherwise: tuple[Equation, ...] = ()
    description: str = ""
    annotation: Annotation | None = None
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class ForEquation:
    iterators: tuple[Iterator, ...]
    body: tuple[Equation, ...]
    description: str = ""
    annotation: Annotation | None = None
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class WhenEquation:
    """``when c1 then ... elsewhen c2 then ... end when``."""

    branches: tuple[tuple[Expr, tuple[Equation, ...]], ...]
    description: str = ""
    annotation: Annotation | None = None
    span: Span | None = _span()


Equation = Equality | Connect | CallEquation | IfEquation | ForEquation | WhenEquation


@dataclass(frozen=True, slots=True)
class Assignment:
    """``target := value``; ``target`` a :class:`ComponentRef` or an :class:`OutputList`."""

    target: Expr
    value: Expr
    description: str = ""
    annotation: Annotation | None = None
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class CallStatement:
    call: Call
    description: str = ""
    annotation: Annotation | None = None
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Break:
    description: str = ""
    annotation: Annotation | None = None
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Return:
    description: str = ""
    annotation: Annotation | None = None
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class IfStatement:
    branches: tuple[tuple[Expr, tuple[Statement, ...]], ...]
    otherwise: tuple[Statement, ...] = ()
    description: str = ""
    annotation: Annotation | None = None
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class ForStatement:
    iterators: tuple[Iterator, ...]
    body: tuple[Statement, ...]
    description: str = ""
    annotation: Annotation | None = None
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class WhileStatement:
    condition: Expr
    body: tuple[Statement, ...]
    description: str = ""
    annotation: Annotation | None = None
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class WhenStatement:
    branches: tuple[tuple[Expr, tuple[Statement, ...]], ...]
    description: str = ""
    annotation: Annotation | None = None
    span: Span | None = _span()


Statement = (Assignment | CallStatement | Break | Return | IfStatement | ForStatement |
             WhileStatement | WhenStatement)


@dataclass(frozen=True, slots=True)
class EquationSection:
    equations: tuple[Equation, ...]
    initial: bool = False
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Algorithm:
    statements: tuple[Statement, ...]
    initial: bool = False
    span: Span | None = _span()


# --------------------------------------------------------------------------------------------
# Elements and classes

type Visibility = Literal["public", "protected"]


@dataclass(frozen=True, slots=True)
class Import:
    """``import A.B.C;`` (``qualified``), ``import D = A.B.C;`` (``renamed``, ``alias`` "D"),
    ``import A.B.*;`` (``unqualified``), ``import A.B.{C, D};`` (``multiple``, ``names``)."""

    kind: Literal["qualified", "renamed", "unqualified", "multiple"]
    name: Name
    alias: str | None = None
    names: tuple[str, ...] = ()
    visibility: Visibility = "public"
    description: str = ""
    annotation: Annotation | None = None
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Extends:
    """``extends T(mod) annotation(...)``."""

    base: Name
    modification: ClassModification | None = None
    annotation: Annotation | None = None
    visibility: Visibility = "public"
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Component:
    """One declared component: a component clause declaring several is split into one
    :class:`Component` per declaration, each with the clause's prefixes and type.

    ``type_subscripts`` are those after the type (``Real[3] x``), ``subscripts`` those after the
    name (``Real x[3]``); the dimensions of ``x`` are ``subscripts + type_subscripts``.
    ``condition`` is the ``if`` of a conditional component."""

    name: str
    type_name: Name
    type_subscripts: tuple[Expr, ...] = ()
    subscripts: tuple[Expr, ...] = ()
    modification: Modification | None = None
    condition: Expr | None = None
    description: str = ""
    annotation: Annotation | None = None
    connector_type: Literal["flow", "stream"] | None = None
    variability: Literal["discrete", "parameter", "constant"] | None = None
    causality: Literal["input", "output"] | None = None
    visibility: Visibility = "public"
    redeclare: bool = False
    final: bool = False
    inner: bool = False
    outer: bool = False
    replaceable: bool = False
    constraining: ConstrainingClause | None = None
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class EnumLiteral:
    name: str
    description: str = ""
    annotation: Annotation | None = None
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class External:
    """``external "C" y = f(a, b) annotation(Library = ..., Include = ...)``: ``language`` None
    when omitted ("C" by the specification), ``function`` None when no call is written (the
    function's own name, its inputs and outputs in order)."""

    language: str | None = None
    output: ComponentRef | None = None
    function: str | None = None
    args: tuple[Expr, ...] = ()
    annotation: Annotation | None = None
    span: Span | None = _span()


@dataclass(frozen=True, slots=True)
class Composition:
    """The body of a long class: its elements (each with its visibility), equation and
    algorithm sections in the order written, the external clause of a function, and the class's
    own ``annotation(...);``."""

    elements: tuple[Element, ...] = ()
    equations: tuple[EquationSection, ...] = ()
    algorithms: tuple[Algorithm, ...] = ()
    external: External | None = None
    annotation: Annotation | None = None


type Restriction = Literal["class", "model", "record", "operator record", "block", "connector",
                           "expandable connector", "type", "package", "function",
                           "operator function", "operator"]


@dataclass(frozen=True, slots=True)
class ClassDef:
    """A class definition, as a top-level class or as an element of another.

    ``kind`` says which form of class specifier it is:
    - ``"long"``: ``class C ... end C;`` -- ``composition``;
    - ``"extends"``: ``class extends C(mod) ... end C;`` (redeclaring an inherited replaceable
      class) -- ``modification`` and ``composition``;
    - ``"short"``: ``type T = input Real[3](unit = "m")`` -- ``base``, ``base_prefixes``
      (``input``/``output``/``flow``/``stream``/``parameter``... as written), ``base_subscripts``,
      ``modification``;
    - ``"enumeration"``: ``type E = enumeration(a, b)`` -- ``literals`` (None for
      ``enumeration(:)``);
    - ``"der"``: ``function df = der(f, x, y)`` -- ``base`` and ``der_variables``.

    The element prefixes (``redeclare``, ``final``, ``inner``, ``outer``, ``replaceable``,
    ``constraining``) and ``visibility`` are those of the element that declares it; a top-level
    class has their defaults (``final`` may be written before a top-level class).

    ``annotation`` is that of a short, enumeration or der class; a long class has its own in
    ``composition.annotation``.  A description or annotation written after ``constrainedby`` is
    stored in these fields, as the specification applies it to the whole declaration."""

    name: str
    restriction: Restriction
    kind: Literal["long", "extends", "short", "enumeration", "der"] = "long"
    description: str = ""
    composition: Composition | None = None
    base: Name | None = None
    base_prefixes: tuple[str, ...] = ()
    base_subscripts: tuple[Expr, ...] = ()
    modification: ClassModification | None = None
    literals: tuple[EnumLiteral, ...] | None = ()
    der_variables: tuple[str, ...] = ()
    annotation: Annotation | None = None
    partial: bool = False
    encapsulated: bool = False
    purity: Literal["pure", "impure"] | None = None
    visibility: Visibility = "public"
    redeclare: bool = False
    final: bool = False
    inner: bool = False
    outer: bool = False
    replaceable: bool = False
    constraining: ConstrainingClause | None = None
    span: Span | None = _span()


Element = Import | Extends | Component | ClassDef


@dataclass(frozen=True, slots=True)
class StoredDefinition:
    """One file: its ``within`` clause (None when absent, ``Name(())`` for a bare ``within;``)
    and its classes."""

    within: Name | None
    classes: tuple[ClassDef, ...]
    file: str = ""
