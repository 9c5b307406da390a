"""Modelica text of any node of :mod:`.ast`: what the parser reads back into an equal node.

``parse(unparse(x)) == x`` for every file; the text is laid out one element, equation or
statement a line, and parenthesized only where the grammar needs it (``a - (b - c)``,
``(-a) * b``, ``(a ^ b) ^ c``).  A component clause that declared several components comes back
as one clause each; annotations come back as their source text.
"""

from __future__ import annotations

from dataclasses import replace

from fmuexport.syntax import ast

__all__ = ["unparse"]

_INDENT = "  "

# how tightly each expression binds: an operand that binds less tightly than its place asks for
# is parenthesized
_IF, _RANGE, _OR, _AND, _NOT, _RELATION, _ADDITIVE, _MULTIPLICATIVE, _POWER, _PRIMARY = range(10)
_BINARY = {"or": _OR, "and": _AND, "<": _RELATION, "<=": _RELATION, ">": _RELATION, ">=": _RELATION,
           "==": _RELATION, "<>": _RELATION, "+": _ADDITIVE, "-": _ADDITIVE, ".+": _ADDITIVE,
           ".-": _ADDITIVE, "*": _MULTIPLICATIVE, "/": _MULTIPLICATIVE, ".*": _MULTIPLICATIVE,
           "./": _MULTIPLICATIVE, "^": _POWER, ".^": _POWER}


def unparse(node) -> str:
    """The Modelica text of ``node``: a file, a class, an element, an equation, an expression..."""
    if isinstance(node, ast.StoredDefinition):
        return _stored_definition(node)
    if isinstance(node, ast.ClassDef):
        return _class(node, "")
    if isinstance(node, _ELEMENTS):
        return _element(node, "")
    if isinstance(node, _EQUATIONS):
        return _equation(node, "")
    if isinstance(node, _STATEMENTS):
        return _statement(node, "")
    handler = _OTHERS.get(type(node))
    if handler is not None:
        return handler(node)
    return _expression(node, _IF)


# ------------------------------------------------------------------------------------------------
# Expressions


def _string(value: str) -> str:
    return '"' + value.replace("\\", "\\\\").replace('"', '\\"') + '"'


def _expression(e, needed: int) -> str:
    """``e`` as an operand where an expression of precedence ``needed`` or tighter is asked for."""
    text, precedence = _expression_text(e)
    return f"({text})" if precedence < needed else text


def _expression_text(e) -> tuple[str, int]:
    kind = type(e)
    if kind is ast.ComponentRef:
        return _reference(e), _PRIMARY
    if kind is ast.Integer:
        return str(e.value), _PRIMARY
    if kind is ast.Real:
        return e.text or repr(e.value), _PRIMARY
    if kind is ast.Binary:
        precedence = _BINARY[e.op]
        if precedence == _RELATION or precedence == _POWER:  # not associative
            lhs, rhs = _expression(e.lhs, precedence + 1), _expression(e.rhs, precedence + 1)
        else:
            lhs, rhs = _expression(e.lhs, precedence), _expression(e.rhs, precedence + 1)
        if e.op == "^":  # ".^" keeps its spaces: "2.^x" would read as "2." "^" "x"
            return f"{lhs}^{rhs}", precedence
        return f"{lhs} {e.op} {rhs}", precedence
    if kind is ast.Unary:
        if e.op == "not":
            return "not " + _expression(e.operand, _RELATION), _NOT
        # a sign applies to the first term of an arithmetic expression
        return e.op + _expression(e.operand, _MULTIPLICATIVE), _ADDITIVE
    if kind is ast.Call:
        return _call(e), _PRIMARY
    if kind is ast.String:
        return _string(e.value), _PRIMARY
    if kind is ast.Boolean:
        return ("true" if e.value else "false"), _PRIMARY
    if kind is ast.IfExpression:
        text = " elseif ".join(f"{_expression(c, _IF)} then {_expression(v, _IF)}" for c, v in e.branches)
        return f"if {text} else {_expression(e.otherwise, _IF)}", _IF
    if kind is ast.Range:
        parts = [e.start] + ([e.step] if e.step is not None else []) + [e.stop]
        return ":".join(_expression(p, _OR) for p in parts), _RANGE
    if kind is ast.ArrayConstructor:
        return "{" + ", ".join(_expression(x, _IF) for x in e.elements) + "}", _PRIMARY
    if kind is ast.ArrayComprehension:
        return "{" + _expression(e.body, _IF) + " for " + _iterators(e.iterators) + "}", _PRIMARY
    if kind is ast.Matrix:
        return "[" + "; ".join(", ".join(_expression(x, _IF) for x in row) for row in e.rows) + "]", _PRIMARY
    if kind is ast.OutputList:
        return "(" + ", ".join("" if x is None else _expression(x, _IF) for x in e.items) + ")", _PRIMARY
    if kind is ast.End:
        return "end", _PRIMARY
    if kind is ast.Colon:
        return ":", _PRIMARY
    if kind is ast.FunctionArgument:
        return f"function {e.function}({_named(e.named)})", _PRIMARY
    if kind is ast.BreakBinding:
        return "break", _PRIMARY
    raise TypeError(f"not a node of fmuexport.syntax.ast: {e!r}")


def _reference(ref: ast.ComponentRef) -> str:
    text = ".".join(p.name + (_subscripts(p.subscripts) if p.subscripts else "") for p in ref.parts)
    return "." + text if ref.fully_qualified else text


def _subscripts(subscripts) -> str:
    return "[" + ", ".join(_expression(s, _IF) for s in subscripts) + "]"


def _named(named) -> str:
    return ", ".join(f"{name} = {_expression(value, _IF)}" for name, value in named)


def _iterators(iterators) -> str:
    return ", ".join(_iterator(it) for it in iterators)


def _iterator(it: ast.Iterator) -> str:
    return it.name if it.range is None else f"{it.name} in {_expression(it.range, _IF)}"


def _call(call: ast.Call) -> str:
    function = _reference(call.function)
    if call.iterators:
        return f"{function}({_expression(call.args[0], _IF)} for {_iterators(call.iterators)})"
    args = [_expression(a, _IF) for a in call.args]
    if call.named:
        args.append(_named(call.named))
    return f"{function}({', '.join(args)})"


# ------------------------------------------------------------------------------------------------
# Modifications


def _description(description: str, annotation: ast.Annotation | None) -> str:
    text = " " + _string(description) if description else ""
    return text + " " + _annotation(annotation) if annotation is not None else text


def _annotation(annotation: ast.Annotation) -> str:
    return f"annotation({annotation.text})"


def _modification(m: ast.Modification) -> str:
    text = _class_modification(m.arguments) if m.arguments is not None else ""
    if m.binding is not None:
        text += (" := " if m.assign else " = ") + _expression(m.binding, _IF)
    return text


def _class_modification(m: ast.ClassModification) -> str:
    return "(" + ", ".join(_argument(a) for a in m.arguments) + ")"


def _argument(a) -> str:
    kind = type(a)
    if kind is ast.ElementModification:
        text = _flags(each=a.each, final=a.final) + str(a.name)
        if a.modification is not None:
            text += _modification(a.modification)
        return text + (" " + _string(a.description) if a.description else "")
    if kind is ast.InheritanceBreak:
        if a.connect is not None:
            return f"break connect({_reference(a.connect.a)}, {_reference(a.connect.b)})"
        return f"break {a.name}"
    text = "redeclare " if kind is ast.ElementRedeclaration else ""
    text += _flags(each=a.each, final=a.final)
    if kind is ast.ElementReplaceable or a.replaceable:
        text += "replaceable "
    element = a.element
    text += _short_class(element) if isinstance(element, ast.ClassDef) else _component_body(element)
    if a.constraining is not None:
        text += " " + _constraining(a.constraining)
    return text


def _flags(**flags: bool) -> str:
    return "".join(f"{name} " for name, on in flags.items() if on)


def _constraining(c: ast.ConstrainingClause) -> str:
    text = f"constrainedby {c.type_name}"
    if c.modification is not None:
        text += _class_modification(c.modification)
    return text + (" " + _string(c.description) if c.description else "")


def _connect(a: ast.ComponentRef, b: ast.ComponentRef) -> str:
    return f"connect({_reference(a)}, {_reference(b)})"


# ------------------------------------------------------------------------------------------------
# Equations and statements


def _block(items, indent: str, render) -> str:
    inner = indent + _INDENT
    return "".join(f"{render(x, inner)};\n" for x in items)


def _equation(e, indent: str) -> str:
    kind = type(e)
    if kind is ast.Equality:
        text = f"{indent}{_expression(e.lhs, _RANGE)} = {_expression(e.rhs, _IF)}"
    elif kind is ast.Connect:
        text = indent + _connect(e.a, e.b)
    elif kind is ast.CallEquation:
        text = indent + _call(e.call)
    elif kind is ast.IfEquation:
        text = _branches(e.branches, e.otherwise, "if", "elseif", "then", indent, _equation)
    elif kind is ast.ForEquation:
        text = (f"{indent}for {_iterators(e.iterators)} loop\n{_block(e.body, indent, _equation)}"
                f"{indent}end for")
    elif kind is ast.WhenEquation:
        text = _branches(e.branches, (), "when", "elsewhen", "then", indent, _equation)
    else:
        raise TypeError(f"not an equation: {e!r}")
    return text + _description(e.description, e.annotation)


def _branches(branches, otherwise, first: str, then_word: str, then: str, indent: str, render) -> str:
    text = ""
    for n, (condition, body) in enumerate(branches):
        keyword = first if n == 0 else then_word
        text += f"{indent}{keyword} {_expression(condition, _IF)} {then}\n"
        text += _block(body, indent, render)
    if otherwise:
        text += f"{indent}else\n{_block(otherwise, indent, render)}"
    return text + f"{indent}end {first}"


def _statement(s, indent: str) -> str:
    kind = type(s)
    if kind is ast.Assignment:
        text = f"{indent}{_expression(s.target, _PRIMARY)} := {_expression(s.value, _IF)}"
    elif kind is ast.CallStatement:
        text = indent + _call(s.call)
    elif kind is ast.Break:
        text = indent + "break"
    elif kind is ast.Return:
        text = indent + "return"
    elif kind is ast.IfStatement:
        text = _branches(s.branches, s.otherwise, "if", "elseif", "then", indent, _statement)
    elif kind is ast.ForStatement:
        text = (f"{indent}for {_iterators(s.iterators)} loop\n{_block(s.body, indent, _statement)}"
                f"{indent}end for")
    elif kind is ast.WhileStatement:
        text = (f"{indent}while {_expression(s.condition, _IF)} loop\n{_block(s.body, indent, _statement)}"
                f"{indent}end while")
    elif kind is ast.WhenStatement:
        text = _branches(s.branches, (), "when", "elsewhen", "then", indent, _statement)
    else:
        raise TypeError(f"not a statement: {s!r}")
    return text + _description(s.description, s.annotation)


# ------------------------------------------------------------------------------------------------
# Elements and classes


def _element_prefixes(e) -> str:
    return _flags(redeclare=e.redeclare, final=e.final, inner=e.inner, outer=e.outer, replaceable=e.replaceable)


def _element(e, indent: str) -> str:
    kind = type(e)
    if kind is ast.Component:
        if e.constraining is None:
            return indent + _element_prefixes(e) + _component_body(e)
        # the declaration's description after the constraining clause, where the specification
        # recommends it
        return (indent + _element_prefixes(e) + _component_body(e, described=False) + " "
                + _constraining(e.constraining) + _description(e.description, e.annotation))
    if kind is ast.ClassDef:
        return _class(e, indent)
    if kind is ast.Import:
        if e.kind == "renamed":
            text = f"import {e.alias} = {e.name}"
        elif e.kind == "unqualified":
            text = f"import {e.name}.*"
        elif e.kind == "multiple":
            text = f"import {e.name}.{{{', '.join(e.names)}}}"
        else:
            text = f"import {e.name}"
        return indent + text + _description(e.description, e.annotation)
    if kind is ast.Extends:
        text = f"{indent}extends {e.base}"
        if e.modification is not None:
            text += _class_modification(e.modification)
        return text + (" " + _annotation(e.annotation) if e.annotation is not None else "")
    raise TypeError(f"not an element: {e!r}")


def _component_body(c: ast.Component, described: bool = True) -> str:
    """A component's type prefix, type and declaration, without the element prefixes."""
    text = " ".join(p for p in (c.connector_type, c.variability, c.causality) if p)
    text = (text + " " if text else "") + str(c.type_name)
    if c.type_subscripts:
        text += _subscripts(c.type_subscripts)
    text += " " + c.name
    if c.subscripts:
        text += _subscripts(c.subscripts)
    if c.modification is not None:
        text += _modification(c.modification)
    if c.condition is not None:
        text += " if " + _expression(c.condition, _IF)
    return text + _description(c.description, c.annotation) if described else text


def _class_header(c: ast.ClassDef) -> str:
    text = _flags(encapsulated=c.encapsulated, partial=c.partial)
    if c.purity:
        text += c.purity + " "
    return text + c.restriction


def _short_class(c: ast.ClassDef, described: bool = True) -> str:
    """A short, enumeration or der class from its restriction on (no element prefixes)."""
    text = f"{_class_header(c)} {c.name} = "
    if c.kind == "enumeration":
        if c.literals is None:
            text += "enumeration(:)"
        else:
            text += "enumeration(" + ", ".join(_literal(literal) for literal in c.literals) + ")"
    elif c.kind == "der":
        text += f"der({c.base}, {', '.join(c.der_variables)})"
    else:
        text += "".join(p + " " for p in c.base_prefixes) + str(c.base)
        if c.base_subscripts:
            text += _subscripts(c.base_subscripts)
        if c.modification is not None:
            text += _class_modification(c.modification)
    return text + _description(c.description, c.annotation) if described else text


def _literal(literal: ast.EnumLiteral) -> str:
    return literal.name + _description(literal.description, literal.annotation)


def _class(c: ast.ClassDef, indent: str) -> str:
    prefixes = indent + _element_prefixes(c)
    if c.kind in ("short", "enumeration", "der"):
        if c.constraining is None:
            return prefixes + _short_class(c)
        return (prefixes + _short_class(c, described=False) + " " + _constraining(c.constraining)
                + _description(c.description, c.annotation))
    head = f"{_class_header(c)} extends {c.name}" if c.kind == "extends" else f"{_class_header(c)} {c.name}"
    if c.kind == "extends" and c.modification is not None:
        head += _class_modification(c.modification)
    if c.description:
        head += " " + _string(c.description)
    composition = c.composition or ast.Composition()
    if c.annotation is not None and composition.annotation is None:  # a long class's is in its body
        composition = replace(composition, annotation=c.annotation)
    text = f"{prefixes}{head}\n{_composition(composition, indent)}{indent}end {c.name}"
    if c.constraining is not None:
        text += " " + _constraining(c.constraining)
    return text


def _composition(c: ast.Composition, indent: str) -> str:
    inner = indent + _INDENT
    lines = []
    visibility = "public"
    for element in c.elements:
        if element.visibility != visibility:
            visibility = element.visibility
            lines.append(f"{indent}{visibility}\n")
        lines.append(_element(element, inner) + ";\n")
    for section in c.equations:
        lines.append(f"{indent}{'initial ' if section.initial else ''}equation\n")
        lines.append(_block(section.equations, indent, _equation))
    for section in c.algorithms:
        lines.append(f"{indent}{'initial ' if section.initial else ''}algorithm\n")
        lines.append(_block(section.statements, indent, _statement))
    if c.external is not None:
        lines.append(f"{inner}{_external(c.external)};\n")
    if c.annotation is not None:
        lines.append(f"{inner}{_annotation(c.annotation)};\n")
    return "".join(lines)


def _external(e: ast.External) -> str:
    text = "external"
    if e.language is not None:
        text += " " + _string(e.language)
    if e.function is not None:
        text += " "
        if e.output is not None:
            text += _reference(e.output) + " = "
        text += f"{e.function}({', '.join(_expression(a, _IF) for a in e.args)})"
    return text + (" " + _annotation(e.annotation) if e.annotation is not None else "")


def _stored_definition(d: ast.StoredDefinition) -> str:
    text = ""
    if d.within is not None:
        text = f"within {d.within};\n" if d.within.parts else "within;\n"
    # a top-level class's ``final`` comes out as an element prefix would, before the class
    return text + "".join(_class(c, "") + ";\n" for c in d.classes)


_ELEMENTS = (ast.Component, ast.Import, ast.Extends)
_EQUATIONS = (ast.Equality, ast.Connect, ast.CallEquation, ast.IfEquation, ast.ForEquation, ast.WhenEquation)
_STATEMENTS = (ast.Assignment, ast.CallStatement, ast.Break, ast.Return, ast.IfStatement, ast.ForStatement,
               ast.WhileStatement, ast.WhenStatement)
_OTHERS = {
    ast.Name: str,
    ast.Annotation: _annotation,
    ast.Modification: _modification,
    ast.ClassModification: _class_modification,
    ast.ElementModification: _argument,
    ast.ElementRedeclaration: _argument,
    ast.ElementReplaceable: _argument,
    ast.InheritanceBreak: _argument,
    ast.ConstrainingClause: _constraining,
    ast.Iterator: _iterator,
    ast.RefPart: lambda p: p.name + (_subscripts(p.subscripts) if p.subscripts else ""),
    ast.EnumLiteral: _literal,
    ast.External: _external,
    ast.Composition: lambda c: _composition(c, ""),
    ast.EquationSection: lambda s: f"{'initial ' if s.initial else ''}equation\n" + _block(s.equations, "", _equation),
    ast.Algorithm: lambda s: f"{'initial ' if s.initial else ''}algorithm\n" + _block(s.statements, "", _statement),
    ast.Span: str,
}
