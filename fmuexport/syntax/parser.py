"""A recursive-descent parser of Modelica 3.6 (specification, appendix A.2) into :mod:`.ast`.

One method per production of the grammar, named after it; the parser walks the parallel token
lists of :mod:`.lexer` by index.  The grammar is followed as written, with no leniency that a
library could come to rely on: a unary minus starts an arithmetic expression (``a*(-b)``, not
``a*-b``), relations and ``^`` do not chain, the composition's annotation is its last part.

Errors say what was expected, in which construct, and what was found, at the token's line and
column: ``expected ';' after the component declaration, found 'end'``.
"""

from __future__ import annotations

from dataclasses import replace

from fmuexport.syntax import ast
from fmuexport.syntax.errors import ModelicaSyntaxError
from fmuexport.syntax.lexer import KEYWORDS, Tokens

__all__ = ["Parser"]

_CLASS_WORDS = frozenset(("class", "model", "record", "block", "connector", "type", "package", "function"))
# what may start a class definition (after the element prefixes)
_CLASS_START = _CLASS_WORDS | {"encapsulated", "partial", "operator", "expandable", "pure", "impure"}
# what ends an element list: a new section, the external clause, the class annotation, the end
_ELEMENTS_END = frozenset(("end", "public", "protected", "equation", "algorithm", "initial", "external",
                           "ANNOTATION", "annotation", "EOF", "ERROR"))
# what ends a list of equations or statements (``initial`` only before equation/algorithm)
_BODY_END = frozenset(("end", "public", "protected", "equation", "algorithm", "external", "ANNOTATION", "annotation",
                       "else", "elseif", "elsewhen", "EOF", "ERROR"))
_RELATIONS = frozenset(("<", "<=", ">", ">=", "==", "<>"))
_ADDITIVE = frozenset(("+", "-", ".+", ".-"))
_MULTIPLICATIVE = frozenset(("*", "/", ".*", "./"))
_POWER = frozenset(("^", ".^"))
_OPERATORS = _RELATIONS | _ADDITIVE | _MULTIPLICATIVE | _POWER | {"and", "or"}
# what a logical expression may start with before its first primary
_PREFIXES = _ADDITIVE | {"not"}
_PUNCTUATION = frozenset("= := ( [ { , ; : + - * / ^ .+ .- .* ./ .^ < <= > >= == <>".split())
_RESTRICTIONS = ("class, model, record, block, connector, type, package, function, operator, "
                 "expandable connector or operator record")


class Parser:
    """Parses one :class:`~.lexer.Tokens`; each public method reads one construct from the current
    token on and leaves the index after it."""

    __slots__ = ("tokens", "kinds", "values", "offsets", "i", "file", "source", "_parts")

    def __init__(self, tokens: Tokens, source: str = "file"):
        self.tokens = tokens
        self.kinds = tokens.kinds
        self.values = tokens.values
        self.offsets = tokens.offsets
        self.file = tokens.file
        self.i = 0
        self.source = source  # what the text is, in "found the end of the file"
        # one RefPart per plain name: shared, so a parsed file is smaller and pickles smaller
        self._parts: dict[str, ast.RefPart] = {}

    # ---------------------------------------------------------------------------------------
    # Tokens, positions and errors

    def span(self, i: int | None = None) -> ast.Span:
        return self.tokens.span(self.offsets[self.i if i is None else i])

    def found(self, i: int | None = None) -> str:
        """The token at ``i``, for a message: ``'end'``, ``a string``, ``the end of the file``."""
        i = self.i if i is None else i
        kind = self.kinds[i]
        if kind == "EOF":
            return f"the end of the {self.source}"
        if kind == "STRING":
            return "a string"
        if kind == "ANNOTATION":
            return "'annotation'"
        return f"'{self.values[i]}'"

    def fail(self, message: str, i: int | None = None) -> ModelicaSyntaxError:
        """The error at token ``i`` (the current one); a lexical error there is reported instead."""
        i = self.i if i is None else i
        if self.kinds[i] == "ERROR":
            message = self.values[i]
        line, column = self.tokens.position(self.offsets[i])
        return ModelicaSyntaxError(message, self.file, line, column)

    def expected(self, what: str, context: str) -> ModelicaSyntaxError:
        return self.fail(f"expected {what} {context}, found {self.found()}")

    def expect(self, kind: str, context: str) -> None:
        if self.kinds[self.i] != kind:
            raise self.expected(f"'{kind}'", context)
        self.i += 1

    def accept(self, kind: str) -> bool:
        if self.kinds[self.i] == kind:
            self.i += 1
            return True
        return False

    def ident(self, context: str) -> str:
        i = self.i
        if self.kinds[i] != "IDENT":
            if self.kinds[i] in KEYWORDS:
                raise self.fail(f"expected an identifier {context}, found the keyword {self.found()}")
            raise self.expected("an identifier", context)
        self.i = i + 1
        return self.values[i]

    def at_end(self) -> None:
        if self.kinds[self.i] != "EOF":
            raise self.expected("the end of the text", "after the expression")

    # ---------------------------------------------------------------------------------------
    # Stored definition and classes

    def stored_definition(self) -> ast.StoredDefinition:
        within = None
        if self.kinds[self.i] == "within":
            self.i += 1
            within = self.name("after 'within'") if self.kinds[self.i] != ";" else ast.Name((), span=self.span())
            self.expect(";", "after the 'within' clause")
        classes = []
        while self.kinds[self.i] != "EOF":
            start = self.i
            final = self.accept("final")
            if self.kinds[self.i] not in _CLASS_START:
                raise self.expected("a class definition", "at the top level of the file" if not classes
                                    else f"after the class {classes[-1].name!r}")
            definition = self.class_definition(start, final=final)
            self.expect(";", f"after the definition of the class {definition.name!r}")
            classes.append(definition)
        return ast.StoredDefinition(within, tuple(classes), self.file)

    def class_prefixes(self) -> tuple[str, str | None]:
        """The restriction and the purity of ``class-prefixes`` after ``partial``."""
        kind = self.kinds[self.i]
        purity = None
        if kind in ("pure", "impure"):
            purity = kind
            self.i += 1
            operator = self.accept("operator")
            self.expect("function", f"after '{purity}{' operator' if operator else ''}'")
            return ("operator function" if operator else "function"), purity
        self.i += 1
        if kind in _CLASS_WORDS:
            return kind, None
        if kind == "operator":
            following = self.kinds[self.i]
            if following in ("record", "function"):
                self.i += 1
                return f"operator {following}", None
            return "operator", None
        if kind == "expandable":
            self.expect("connector", "after 'expandable'")
            return "expandable connector", None
        self.i -= 1
        raise self.expected(f"a class restriction ({_RESTRICTIONS})", "in the class definition")

    def class_definition(self, start: int, visibility: str = "public", redeclare: bool = False,
                         final: bool = False, inner: bool = False, outer: bool = False,
                         replaceable: bool = False) -> ast.ClassDef:
        """``class-definition``; ``start`` is the index of the element's first token (its span)."""
        span = self.span(start)
        encapsulated = self.accept("encapsulated")
        partial = self.accept("partial")
        restriction, purity = self.class_prefixes()
        common = dict(restriction=restriction, partial=partial, encapsulated=encapsulated, purity=purity,
                      visibility=visibility, redeclare=redeclare, final=final, inner=inner, outer=outer,
                      replaceable=replaceable, span=span)
        if self.accept("extends"):
            name = self.ident(f"after '{restriction} extends'")
            modification = self.class_modification() if self.kinds[self.i] == "(" else None
            description = self.description_string()
            composition = self.composition()
            self.end_of_class(name, composition)
            return ast.ClassDef(name, kind="extends", description=description, composition=composition,
                                modification=modification, **common)
        name = self.ident(f"as the name of the {restriction}")
        if self.accept("="):
            return self.short_class_specifier(name, common)
        description = self.description_string()
        composition = self.composition()
        self.end_of_class(name, composition)
        return ast.ClassDef(name, description=description, composition=composition, **common)

    def end_of_class(self, name: str, composition: ast.Composition) -> None:
        if self.kinds[self.i] != "end":
            if composition.annotation is not None:
                raise self.expected(f"'end {name}'", f"after the annotation of the class {name!r} (the class "
                                    "annotation comes last)")
            if composition.external is not None:
                raise self.expected(f"'end {name}'", f"or the annotation of the function {name!r} after its "
                                    "external clause")
            raise self.expected(f"'end {name}'", f"or an element, a section or the annotation of the class {name!r}")
        self.i += 1
        at = self.i
        closing = self.ident(f"after 'end' of the class {name!r}")
        if closing != name:
            raise self.fail(f"the class {name!r} ends with 'end {closing}'", at)

    def short_class_specifier(self, name: str, common: dict) -> ast.ClassDef:
        """What follows ``name =`` in a class definition: a short class, an enumeration or a der."""
        kind = self.kinds[self.i]
        if kind == "enumeration":
            self.i += 1
            self.expect("(", "after 'enumeration'")
            literals: tuple[ast.EnumLiteral, ...] | None
            if self.accept(":"):
                literals = None
            else:
                found = []
                if self.kinds[self.i] != ")":
                    found.append(self.enumeration_literal())
                    while self.accept(","):
                        found.append(self.enumeration_literal())
                literals = tuple(found)
            self.expect(")", f"to close the enumeration {name!r}")
            description, annotation = self.description()
            return ast.ClassDef(name, kind="enumeration", literals=literals, description=description,
                                annotation=annotation, **common)
        if kind == "der":
            self.i += 1
            self.expect("(", "after 'der'")
            base = self.type_specifier("as the function that 'der' differentiates")
            variables = []
            self.expect(",", "after the function in 'der(f, x, ...)'")
            variables.append(self.ident("as a variable of 'der(f, x, ...)'"))
            while self.accept(","):
                variables.append(self.ident("as a variable of 'der(f, x, ...)'"))
            self.expect(")", "to close 'der(...)'")
            description, annotation = self.description()
            return ast.ClassDef(name, kind="der", base=base, der_variables=tuple(variables),
                                description=description, annotation=annotation, **common)
        # base-prefix is input/output in 3.6; earlier versions allowed the whole type-prefix
        prefixes = []
        while self.kinds[self.i] in ("input", "output", "flow", "stream", "discrete", "parameter", "constant"):
            prefixes.append(self.kinds[self.i])
            self.i += 1
        base = self.type_specifier(f"after '{name} ='")
        subscripts = self.array_subscripts() if self.kinds[self.i] == "[" else ()
        modification = self.class_modification() if self.kinds[self.i] == "(" else None
        description, annotation = self.description()
        return ast.ClassDef(name, kind="short", base=base, base_prefixes=tuple(prefixes),
                            base_subscripts=subscripts, modification=modification, description=description,
                            annotation=annotation, **common)

    def enumeration_literal(self) -> ast.EnumLiteral:
        span = self.span()
        name = self.ident("as an enumeration literal")
        description, annotation = self.description()
        return ast.EnumLiteral(name, description, annotation, span)

    def composition(self) -> ast.Composition:
        elements: list[ast.Element] = []
        equations: list[ast.EquationSection] = []
        algorithms: list[ast.Algorithm] = []
        kinds = self.kinds
        self.element_list(elements, "public")
        while True:
            kind = kinds[self.i]
            if kind == "public" or kind == "protected":
                self.i += 1
                self.element_list(elements, kind)
            elif kind == "equation" or (kind == "initial" and kinds[self.i + 1] == "equation"):
                span = self.span()
                self.i += 1 if kind == "equation" else 2
                equations.append(ast.EquationSection(self.equation_list(), kind == "initial", span))
            elif kind == "algorithm" or (kind == "initial" and kinds[self.i + 1] == "algorithm"):
                span = self.span()
                self.i += 1 if kind == "algorithm" else 2
                algorithms.append(ast.Algorithm(self.statement_list(), kind == "initial", span))
            elif kind == "annotation":
                self.i += 1
                raise self.expected("'('", "after 'annotation'")
            else:
                break
        external = self.external_clause() if kinds[self.i] == "external" else None
        annotation = None
        if kinds[self.i] == "ANNOTATION":
            annotation = self.annotation()
            self.expect(";", "after the annotation of the class")
        return ast.Composition(tuple(elements), tuple(equations), tuple(algorithms), external, annotation)

    def external_clause(self) -> ast.External:
        span = self.span()
        self.i += 1
        language = None
        if self.kinds[self.i] == "STRING":
            language = self.values[self.i]
            self.i += 1
        output = function = None
        args: tuple[ast.Expr, ...] = ()
        if self.kinds[self.i] in ("IDENT", "."):
            at = self.i
            reference = self.component_reference()
            if self.accept("="):
                output = reference
                function = self.ident("as the external function's name after '='")
            elif len(reference.parts) == 1 and not reference.parts[0].subscripts and not reference.fully_qualified:
                function = reference.parts[0].name
            else:
                raise self.fail(f"expected the external function's name, found '{reference}'", at)
            self.expect("(", f"after the external function's name {function!r}")
            found = []
            if self.kinds[self.i] != ")":
                found.append(self.expression())
                while self.accept(","):
                    found.append(self.expression())
            self.expect(")", f"to close the arguments of the external function {function!r}")
            args = tuple(found)
        annotation = self.annotation() if self.kinds[self.i] == "ANNOTATION" else None
        self.expect(";", "after the external clause")
        return ast.External(language, output, function, args, annotation, span)

    # ---------------------------------------------------------------------------------------
    # Elements

    def element_list(self, elements: list, visibility: str) -> None:
        kinds = self.kinds
        while kinds[self.i] not in _ELEMENTS_END:
            found = self.element(visibility)
            if kinds[self.i] != ";":
                last = found[-1]
                what = ("the import" if isinstance(last, ast.Import) else "the extends clause"
                        if isinstance(last, ast.Extends) else "the component declaration"
                        if isinstance(last, ast.Component) else f"the definition of the class {last.name!r}")
                raise self.expected("';'", f"after {what}")
            self.i += 1
            elements.extend(found)

    def element(self, visibility: str) -> list[ast.Element]:
        kind = self.kinds[self.i]
        if kind == "import":
            return [self.import_clause(visibility)]
        if kind == "extends":
            return [self.extends_clause(visibility)]
        start = self.i
        redeclare = self.accept("redeclare")
        final = self.accept("final")
        inner = self.accept("inner")
        outer = self.accept("outer")
        replaceable = self.accept("replaceable")
        prefixes = dict(visibility=visibility, redeclare=redeclare, final=final, inner=inner, outer=outer,
                        replaceable=replaceable)
        if self.kinds[self.i] in _CLASS_START:
            elements: list = [self.class_definition(start, **prefixes)]
        else:
            elements = self.component_clause(prefixes)
        if replaceable and self.kinds[self.i] == "constrainedby":
            constraining = self.constraining_clause()
            at = self.i
            description, annotation = self.description()
            elements = [self.constrain(element, constraining, description, annotation, at) for element in elements]
        return elements

    def constrain(self, element, constraining: ast.ConstrainingClause, description: str,
                  annotation: ast.Annotation | None, at: int):
        """``element`` with its constraining clause, and the description and annotation written after
        it, which belong to the whole declaration (specification 7.3.2.2)."""
        changes: dict = {"constraining": constraining}
        if description:
            if element.description:
                raise self.fail(f"{element.name!r} has a description both before and after 'constrainedby'", at)
            changes["description"] = description
        if annotation is not None:
            composition = getattr(element, "composition", None)
            if isinstance(element, ast.ClassDef) and element.kind in ("long", "extends"):
                if composition.annotation is not None:
                    raise self.fail(f"{element.name!r} has an annotation both in its body and after "
                                    "'constrainedby'", at)
                changes["composition"] = replace(composition, annotation=annotation)
            elif element.annotation is not None:
                raise self.fail(f"{element.name!r} has an annotation both before and after 'constrainedby'", at)
            else:
                changes["annotation"] = annotation
        return replace(element, **changes)

    def import_clause(self, visibility: str) -> ast.Import:
        span = self.span()
        self.i += 1
        kinds = self.kinds
        first = self.ident("after 'import'")
        if self.accept("="):
            name = self.name(f"after 'import {first} ='")
            kind, alias, names = "renamed", first, ()
        else:
            parts = [first]
            kind, alias, names = "qualified", None, ()
            while True:
                if kinds[self.i] == ".*":
                    self.i += 1
                    kind = "unqualified"
                    break
                if kinds[self.i] != ".":
                    break
                self.i += 1
                if self.accept("*"):
                    kind = "unqualified"
                    break
                if self.accept("{"):
                    found = [self.ident("in the list of names of the import")]
                    while self.accept(","):
                        found.append(self.ident("in the list of names of the import"))
                    self.expect("}", "to close the list of names of the import")
                    kind, names = "multiple", tuple(found)
                    break
                parts.append(self.ident("after '.' in the imported name"))
            name = ast.Name(tuple(parts), span=span)
        description, annotation = self.description()
        return ast.Import(kind, name, alias, names, visibility, description, annotation, span)

    def extends_clause(self, visibility: str) -> ast.Extends:
        span = self.span()
        self.i += 1
        base = self.type_specifier("after 'extends'")
        modification = self.class_modification(inheritance=True) if self.kinds[self.i] == "(" else None
        annotation = self.annotation() if self.kinds[self.i] == "ANNOTATION" else None
        return ast.Extends(base, modification, annotation, visibility, span)

    def constraining_clause(self) -> ast.ConstrainingClause:
        span = self.span()
        self.i += 1
        base = self.type_specifier("after 'constrainedby'")
        modification = self.class_modification() if self.kinds[self.i] == "(" else None
        return ast.ConstrainingClause(base, modification, span=span)

    def type_prefix(self) -> tuple[str | None, str | None, str | None]:
        kinds = self.kinds
        connector_type = variability = causality = None
        kind = kinds[self.i]
        if kind == "flow" or kind == "stream":
            connector_type = kind
            self.i += 1
            kind = kinds[self.i]
        if kind == "discrete" or kind == "parameter" or kind == "constant":
            variability = kind
            self.i += 1
            kind = kinds[self.i]
        if kind == "input" or kind == "output":
            causality = kind
            self.i += 1
        return connector_type, variability, causality

    def component_clause(self, prefixes: dict) -> list[ast.Component]:
        connector_type, variability, causality = self.type_prefix()
        type_name = self.type_specifier("as the type of the component")
        type_subscripts = self.array_subscripts() if self.kinds[self.i] == "[" else ()
        common = dict(connector_type=connector_type, variability=variability, causality=causality, **prefixes)
        components = [self.component_declaration(type_name, type_subscripts, common)]
        while self.accept(","):
            components.append(self.component_declaration(type_name, type_subscripts, common))
        return components

    def component_declaration(self, type_name: ast.Name, type_subscripts: tuple, common: dict,
                              conditional: bool = True) -> ast.Component:
        span = self.span()
        name = self.ident(f"as the name of a component of type '{type_name}'")
        kind = self.kinds[self.i]
        subscripts = self.array_subscripts() if kind == "[" else ()
        modification = self.modification() if self.kinds[self.i] in ("(", "=", ":=") else None
        condition = None
        if conditional and self.accept("if"):
            condition = self.expression()
        description, annotation = self.description()
        return ast.Component(name, type_name, type_subscripts, subscripts, modification, condition, description,
                             annotation, span=span, **common)

    # ---------------------------------------------------------------------------------------
    # Modifications

    def modification(self) -> ast.Modification:
        span = self.span()
        kind = self.kinds[self.i]
        if kind == "(":
            arguments = self.class_modification()
            binding = self.modification_expression() if self.accept("=") else None
            return ast.Modification(arguments, binding, span=span)
        self.i += 1
        return ast.Modification(None, self.modification_expression(), kind == ":=", span)

    def modification_expression(self):
        if self.kinds[self.i] == "break":
            span = self.span()
            self.i += 1
            return ast.BreakBinding(span)
        return self.expression()

    def class_modification(self, inheritance: bool = False) -> ast.ClassModification:
        span = self.span()
        self.i += 1
        arguments = []
        if self.kinds[self.i] != ")":
            arguments.append(self.argument(inheritance))
            while self.accept(","):
                arguments.append(self.argument(inheritance))
        if self.kinds[self.i] != ")":
            raise self.expected("',' or ')'", "in the modification")
        self.i += 1
        return ast.ClassModification(tuple(arguments), span)

    def argument(self, inheritance: bool):
        span = self.span()
        kind = self.kinds[self.i]
        if kind == "break" and inheritance:
            self.i += 1
            if self.kinds[self.i] == "connect":
                return ast.InheritanceBreak(connect=self.connect_clause(), span=span)
            return ast.InheritanceBreak(self.ident("after 'break' in the extends clause"), span=span)
        if kind == "redeclare":
            self.i += 1
            each = self.accept("each")
            final = self.accept("final")
            if self.kinds[self.i] == "replaceable":
                self.i += 1
                element, constraining = self.element_replaceable(each, final, redeclare=True)
                return ast.ElementRedeclaration(element, each, final, True, constraining, span)
            element = self.modification_element(each, final, redeclare=True, replaceable=False)
            return ast.ElementRedeclaration(element, each, final, span=span)
        each = self.accept("each")
        final = self.accept("final")
        if self.accept("replaceable"):
            element, constraining = self.element_replaceable(each, final, redeclare=False)
            return ast.ElementReplaceable(element, each, final, constraining, span)
        name = self.name("as the name of the modified element")
        modification = self.modification() if self.kinds[self.i] in ("(", "=", ":=") else None
        description = self.description_string()
        return ast.ElementModification(name, modification, each, final, description, span)

    def element_replaceable(self, each: bool, final: bool, redeclare: bool):
        element = self.modification_element(each, final, redeclare=redeclare, replaceable=True)
        constraining = self.constraining_clause() if self.kinds[self.i] == "constrainedby" else None
        if constraining is not None:
            element = replace(element, constraining=constraining)
        return element, constraining

    def modification_element(self, each: bool, final: bool, redeclare: bool, replaceable: bool):
        """The short class definition or the one-declaration component clause of a redeclaration
        or a replaceable modification, with the prefixes of the modification."""
        if self.kinds[self.i] in _CLASS_START:
            span = self.span()
            partial = self.accept("partial")
            restriction, purity = self.class_prefixes()
            name = self.ident(f"as the name of the {restriction}")
            self.expect("=", f"after '{restriction} {name}' (a class in a modification is a short class)")
            return self.short_class_specifier(name, dict(
                restriction=restriction, partial=partial, purity=purity, redeclare=redeclare, final=final,
                replaceable=replaceable, span=span))
        connector_type, variability, causality = self.type_prefix()
        type_name = self.type_specifier("as the type of the redeclared component")
        common = dict(connector_type=connector_type, variability=variability, causality=causality,
                      redeclare=redeclare, final=final, replaceable=replaceable)
        return self.component_declaration(type_name, (), common, conditional=False)

    # ---------------------------------------------------------------------------------------
    # Equations

    def equation_list(self) -> tuple[ast.Equation, ...]:
        kinds = self.kinds
        equations = []
        while True:
            kind = kinds[self.i]
            if kind in _BODY_END or (kind == "initial" and kinds[self.i + 1] in ("equation", "algorithm")):
                return tuple(equations)
            equations.append(self.equation())
            if kinds[self.i] != ";":
                raise self.expected("';'", "after the equation")
            self.i += 1

    def equation(self) -> ast.Equation:
        kind = self.kinds[self.i]
        span = self.span()
        if kind == "connect":
            a, b = self.connect_clause()
            description, annotation = self.description()
            return ast.Connect(a, b, description, annotation, span)
        if kind == "if":
            self.i += 1
            branches = [self.equation_branch("if")]
            otherwise: tuple = ()
            while self.accept("elseif"):
                branches.append(self.equation_branch("elseif"))
            if self.accept("else"):
                otherwise = self.equation_list()
            self.end_of("if", "if-equation")
            description, annotation = self.description()
            return ast.IfEquation(tuple(branches), otherwise, description, annotation, span)
        if kind == "for":
            self.i += 1
            iterators = self.for_indices()
            self.expect("loop", "after the for-equation's iterators")
            body = self.equation_list()
            self.end_of("for", "for-equation")
            description, annotation = self.description()
            return ast.ForEquation(iterators, body, description, annotation, span)
        if kind == "when":
            self.i += 1
            branches = [self.equation_branch("when")]
            while self.accept("elsewhen"):
                branches.append(self.equation_branch("elsewhen"))
            self.end_of("when", "when-equation")
            description, annotation = self.description()
            return ast.WhenEquation(tuple(branches), description, annotation, span)
        lhs = self.simple_expression()
        if self.accept("="):
            rhs = self.expression()
            description, annotation = self.description()
            return ast.Equality(lhs, rhs, description, annotation, span)
        if isinstance(lhs, ast.Call) and not lhs.iterators:
            description, annotation = self.description()
            return ast.CallEquation(lhs, description, annotation, span)
        raise self.expected("'='", "in the equation")

    def equation_branch(self, keyword: str) -> tuple[ast.Expr, tuple[ast.Equation, ...]]:
        condition = self.expression()
        self.expect("then", f"after the condition of '{keyword}'")
        return condition, self.equation_list()

    def end_of(self, keyword: str, construct: str) -> None:
        if self.kinds[self.i] != "end":
            raise self.expected(f"'end {keyword}'", f"to close the {construct}")
        self.i += 1
        if self.kinds[self.i] != keyword:
            raise self.expected(f"'{keyword}'", f"after 'end' of the {construct}")
        self.i += 1

    def connect_clause(self) -> tuple[ast.ComponentRef, ast.ComponentRef]:
        self.i += 1
        self.expect("(", "after 'connect'")
        a = self.connector_reference()
        self.expect(",", "between the two connectors of 'connect'")
        b = self.connector_reference()
        self.expect(")", "to close 'connect(...)'")
        return a, b

    def connector_reference(self) -> ast.ComponentRef:
        if self.kinds[self.i] not in ("IDENT", "."):
            raise self.expected("a connector", "in 'connect(...)'")
        return self.component_reference()

    def statement_list(self) -> tuple[ast.Statement, ...]:
        kinds = self.kinds
        statements = []
        while True:
            kind = kinds[self.i]
            if kind in _BODY_END or (kind == "initial" and kinds[self.i + 1] in ("equation", "algorithm")):
                return tuple(statements)
            statements.append(self.statement())
            if kinds[self.i] != ";":
                raise self.expected("';'", "after the statement")
            self.i += 1

    def statement(self) -> ast.Statement:
        kind = self.kinds[self.i]
        span = self.span()
        if kind == "IDENT" or kind == ".":
            target = self.component_reference()
            if self.accept(":="):
                value = self.expression()
                description, annotation = self.description()
                return ast.Assignment(target, value, description, annotation, span)
            if self.kinds[self.i] == "(":
                call = self.call(target)
                description, annotation = self.description()
                return ast.CallStatement(call, description, annotation, span)
            raise self.expected("':=' or '('", f"after '{target}' in the statement")
        if kind == "(":
            self.i += 1
            targets = self.output_expression_list()
            self.expect(":=", "after the list of outputs")
            if self.kinds[self.i] not in ("IDENT", "."):
                raise self.expected("a function call", "after ':='")
            function = self.component_reference()
            if self.kinds[self.i] != "(":
                raise self.expected("'('", f"after the function name '{function}'")
            call = self.call(function)
            description, annotation = self.description()
            return ast.Assignment(targets, call, description, annotation, span)
        if kind == "break" or kind == "return":
            self.i += 1
            description, annotation = self.description()
            return (ast.Break if kind == "break" else ast.Return)(description, annotation, span)
        if kind == "if":
            self.i += 1
            branches = [self.statement_branch("if", "then")]
            otherwise: tuple = ()
            while self.accept("elseif"):
                branches.append(self.statement_branch("elseif", "then"))
            if self.accept("else"):
                otherwise = self.statement_list()
            self.end_of("if", "if-statement")
            description, annotation = self.description()
            return ast.IfStatement(tuple(branches), otherwise, description, annotation, span)
        if kind == "for":
            self.i += 1
            iterators = self.for_indices()
            self.expect("loop", "after the for-statement's iterators")
            body = self.statement_list()
            self.end_of("for", "for-statement")
            description, annotation = self.description()
            return ast.ForStatement(iterators, body, description, annotation, span)
        if kind == "while":
            self.i += 1
            condition, body = self.statement_branch("while", "loop")
            self.end_of("while", "while-statement")
            description, annotation = self.description()
            return ast.WhileStatement(condition, body, description, annotation, span)
        if kind == "when":
            self.i += 1
            branches = [self.statement_branch("when", "then")]
            while self.accept("elsewhen"):
                branches.append(self.statement_branch("elsewhen", "then"))
            self.end_of("when", "when-statement")
            description, annotation = self.description()
            return ast.WhenStatement(tuple(branches), description, annotation, span)
        raise self.expected("a statement", "in the algorithm section")

    def statement_branch(self, keyword: str, then: str) -> tuple[ast.Expr, tuple[ast.Statement, ...]]:
        condition = self.expression()
        self.expect(then, f"after the condition of '{keyword}'")
        return condition, self.statement_list()

    def for_indices(self) -> tuple[ast.Iterator, ...]:
        iterators = [self.for_index()]
        while self.accept(","):
            iterators.append(self.for_index())
        return tuple(iterators)

    def for_index(self) -> ast.Iterator:
        span = self.span()
        name = self.ident("as the iterator of 'for'")
        return ast.Iterator(name, self.expression() if self.accept("in") else None, span)

    # ---------------------------------------------------------------------------------------
    # Expressions

    def expression(self) -> ast.Expr:
        if self.kinds[self.i] != "if":
            return self.simple_expression()
        span = self.span()
        self.i += 1
        branches = []
        while True:
            condition = self.expression()
            self.expect("then", "after the condition of the if-expression")
            branches.append((condition, self.expression()))
            if self.accept("elseif"):
                continue
            if self.kinds[self.i] != "else":
                raise self.expected("'else' or 'elseif'", "in the if-expression")
            self.i += 1
            return ast.IfExpression(tuple(branches), self.expression(), span)

    def simple_expression(self) -> ast.Expr:
        start = self.logical_expression()
        if self.kinds[self.i] != ":":
            return start
        self.i += 1
        second = self.logical_expression()
        if self.kinds[self.i] != ":":
            return ast.Range(start, second, span=start.span)
        self.i += 1
        return ast.Range(start, self.logical_expression(), second, start.span)

    def logical_expression(self) -> ast.Expr:
        kinds = self.kinds
        if kinds[self.i] in _PREFIXES:
            lhs = self.logical_term()
        else:
            # most expressions are one primary, or start with one: read it first and climb the
            # levels of the grammar only as far as the operators that follow it ask
            lhs = self.primary()
            if kinds[self.i] not in _OPERATORS:
                return lhs
            lhs = self.logical_term_rest(self.relation_rest(self.arithmetic_rest(self.term_rest(
                self.factor_rest(lhs)))))
        return self.logical_expression_rest(lhs)

    def logical_expression_rest(self, lhs: ast.Expr) -> ast.Expr:
        while self.kinds[self.i] == "or":
            self.i += 1
            lhs = ast.Binary("or", lhs, self.logical_term(), lhs.span)
        return lhs

    def logical_term(self) -> ast.Expr:
        return self.logical_term_rest(self.logical_factor())

    def logical_term_rest(self, lhs: ast.Expr) -> ast.Expr:
        while self.kinds[self.i] == "and":
            self.i += 1
            lhs = ast.Binary("and", lhs, self.logical_factor(), lhs.span)
        return lhs

    def logical_factor(self) -> ast.Expr:
        if self.kinds[self.i] != "not":
            return self.relation()
        span = self.span()
        self.i += 1
        if self.kinds[self.i] == "not":
            raise self.fail("'not not' is not an expression: parenthesize the inner one, 'not (not x)'")
        return ast.Unary("not", self.relation(), span)

    def relation(self) -> ast.Expr:
        return self.relation_rest(self.arithmetic_expression())

    def relation_rest(self, lhs: ast.Expr) -> ast.Expr:
        op = self.kinds[self.i]
        if op not in _RELATIONS:
            return lhs
        self.i += 1
        expr = ast.Binary(op, lhs, self.arithmetic_expression(), lhs.span)
        if self.kinds[self.i] in _RELATIONS:
            raise self.fail(f"relations do not chain: '{op}' followed by {self.found()}; "
                            "combine them with 'and', or parenthesize")
        return expr

    def arithmetic_expression(self) -> ast.Expr:
        kinds = self.kinds
        op = kinds[self.i]
        if op in _ADDITIVE:
            span = self.span()
            self.i += 1
            lhs = ast.Unary(op, self.term(), span)
        else:
            lhs = self.term()
        return self.arithmetic_rest(lhs)

    def arithmetic_rest(self, lhs: ast.Expr) -> ast.Expr:
        kinds = self.kinds
        while kinds[self.i] in _ADDITIVE:
            op = kinds[self.i]
            self.i += 1
            lhs = ast.Binary(op, lhs, self.term(), lhs.span)
        return lhs

    def term(self) -> ast.Expr:
        return self.term_rest(self.factor())

    def term_rest(self, lhs: ast.Expr) -> ast.Expr:
        kinds = self.kinds
        while kinds[self.i] in _MULTIPLICATIVE:
            op = kinds[self.i]
            self.i += 1
            lhs = ast.Binary(op, lhs, self.factor(), lhs.span)
        return lhs

    def factor(self) -> ast.Expr:
        return self.factor_rest(self.primary())

    def factor_rest(self, base: ast.Expr) -> ast.Expr:
        op = self.kinds[self.i]
        if op not in _POWER:
            return base
        self.i += 1
        expr = ast.Binary(op, base, self.primary(), base.span)
        if self.kinds[self.i] in _POWER:
            raise self.fail(f"'{op}' does not chain: write (a{op}b){op}c or a{op}(b{op}c)")
        return expr

    def primary(self) -> ast.Expr:
        i = self.i
        kind = self.kinds[i]
        if kind == "IDENT" or kind == ".":
            reference = self.component_reference()
            if self.kinds[self.i] == "(":
                return self.call(reference)
            return reference
        if kind == "INT":
            self.i = i + 1
            return ast.Integer(int(self.values[i]), self.span(i))
        if kind == "REAL":
            self.i = i + 1
            text = self.values[i]
            return ast.Real(float(text), text, self.span(i))
        if kind == "STRING":
            self.i = i + 1
            return ast.String(self.values[i], self.span(i))
        if kind == "(":
            self.i = i + 1
            return self.output_expression_list(parenthesized=True)
        if kind == "true" or kind == "false":
            self.i = i + 1
            return ast.Boolean(kind == "true", self.span(i))
        if kind == "{":
            return self.array_constructor()
        if kind == "[":
            return self.matrix()
        if kind == "der" or kind == "initial" or kind == "pure":
            self.i = i + 1
            if self.kinds[self.i] != "(":
                raise self.expected("'('", f"after '{kind}'")
            return self.call(ast.ComponentRef((self.part(kind),), span=self.span(i)))
        if kind == "end":
            self.i = i + 1
            return ast.End(self.span(i))
        if kind in _ADDITIVE:
            raise self.fail(f"a sign starts an expression, it cannot follow an operator: write '({kind}x)'")
        previous = self.kinds[i - 1] if i else None
        raise self.expected("an expression", f"after '{self.values[i - 1]}'" if previous in _PUNCTUATION
                            or previous in KEYWORDS else "here")

    def part(self, name: str, subscripts: tuple = ()) -> ast.RefPart:
        if subscripts:
            return ast.RefPart(name, subscripts)
        part = self._parts.get(name)
        if part is None:
            part = self._parts[name] = ast.RefPart(name)
        return part

    def component_reference(self) -> ast.ComponentRef:
        kinds, values = self.kinds, self.values
        i = self.i
        span = self.span(i)
        fully_qualified = kinds[i] == "."
        if fully_qualified:
            i += 1
        parts = []
        while True:
            if kinds[i] != "IDENT":
                self.i = i
                raise self.expected("an identifier", "in the name" if parts or fully_qualified else "here")
            name = values[i]
            i += 1
            if kinds[i] == "[":
                self.i = i
                parts.append(ast.RefPart(name, self.array_subscripts()))
                i = self.i
            else:
                parts.append(self.part(name))
            if kinds[i] != ".":
                break
            i += 1
        self.i = i
        return ast.ComponentRef(tuple(parts), fully_qualified, span)

    def type_specifier(self, context: str) -> ast.Name:
        span = self.span()
        fully_qualified = self.accept(".")
        return self.name(context, fully_qualified, span)

    def name(self, context: str, fully_qualified: bool = False, span: ast.Span | None = None) -> ast.Name:
        span = span or self.span()
        parts = [self.ident(context)]
        while self.kinds[self.i] == ".":
            self.i += 1
            parts.append(self.ident("after '.' in the name"))
        return ast.Name(tuple(parts), fully_qualified, span)

    def call(self, function: ast.ComponentRef) -> ast.Call:
        """``function-call-args`` after ``function`` (the current token is its ``(``)."""
        self.i += 1
        kinds = self.kinds
        args: list = []
        named: list = []
        if kinds[self.i] == ")":
            self.i += 1
            return ast.Call(function, span=function.span)
        if not (kinds[self.i] == "IDENT" and kinds[self.i + 1] == "="):
            first = self.function_argument()
            if kinds[self.i] == "for":
                self.i += 1
                iterators = self.for_indices()
                self.expect(")", f"to close the reduction '{function}(... for ...)'")
                return ast.Call(function, (first,), iterators=iterators, span=function.span)
            args.append(first)
            while kinds[self.i] == ",":
                self.i += 1
                if kinds[self.i] == "IDENT" and kinds[self.i + 1] == "=":
                    break
                args.append(self.function_argument())
            else:
                return self.end_call(function, args, named)
        named.append(self.named_argument())
        while kinds[self.i] == ",":
            self.i += 1
            if not (kinds[self.i] == "IDENT" and kinds[self.i + 1] == "="):
                raise self.expected("a named argument 'name = value'", f"after a named argument of '{function}'")
            named.append(self.named_argument())
        return self.end_call(function, args, named)

    def end_call(self, function: ast.ComponentRef, args: list, named: list) -> ast.Call:
        if self.kinds[self.i] != ")":
            raise self.expected("',' or ')'", f"in the arguments of '{function}'")
        self.i += 1
        return ast.Call(function, tuple(args), tuple(named), span=function.span)

    def named_argument(self) -> tuple[str, ast.Expr]:
        name = self.values[self.i]
        self.i += 2
        return name, self.function_argument()

    def function_argument(self) -> ast.Expr:
        if self.kinds[self.i] != "function":
            return self.expression()
        span = self.span()
        self.i += 1
        function = self.type_specifier("after 'function' in the argument")
        self.expect("(", f"after 'function {function}'")
        named = []
        if self.kinds[self.i] != ")":
            while True:
                if not (self.kinds[self.i] == "IDENT" and self.kinds[self.i + 1] == "="):
                    raise self.expected("a named argument 'name = value'", f"in 'function {function}(...)'")
                named.append(self.named_argument())
                if not self.accept(","):
                    break
        self.expect(")", f"to close 'function {function}(...)'")
        return ast.FunctionArgument(function, tuple(named), span)

    def output_expression_list(self, parenthesized: bool = False) -> ast.Expr:
        """After ``(``: ``(a, , b)``; with ``parenthesized``, ``(e)`` is ``e`` itself."""
        span = self.span(self.i - 1)
        kinds = self.kinds
        items: list = []
        comma = False
        while True:
            items.append(None if kinds[self.i] in (",", ")") else self.expression())
            if kinds[self.i] != ",":
                break
            self.i += 1
            comma = True
        if kinds[self.i] != ")":
            raise self.expected("',' or ')'", "in the parenthesized expression" if parenthesized and not comma
                                else "in the list of outputs")
        self.i += 1
        if parenthesized and not comma and items[0] is not None:
            return items[0]
        if items == [None]:
            items = []
        return ast.OutputList(tuple(items), span)

    def array_constructor(self) -> ast.Expr:
        span = self.span()
        self.i += 1
        first = self.expression()
        if self.accept("for"):
            iterators = self.for_indices()
            self.expect("}", "to close the array comprehension")
            return ast.ArrayComprehension(first, iterators, span)
        elements = [first]
        while self.accept(","):
            elements.append(self.expression())
        if self.kinds[self.i] != "}":
            raise self.expected("',' or '}'", "in the array")
        self.i += 1
        return ast.ArrayConstructor(tuple(elements), span)

    def matrix(self) -> ast.Matrix:
        span = self.span()
        self.i += 1
        rows = []
        while True:
            row = [self.expression()]
            while self.accept(","):
                row.append(self.expression())
            rows.append(tuple(row))
            if not self.accept(";"):
                break
        if self.kinds[self.i] != "]":
            raise self.expected("',', ';' or ']'", "in the matrix")
        self.i += 1
        return ast.Matrix(tuple(rows), span)

    def array_subscripts(self) -> tuple[ast.Expr, ...]:
        self.i += 1
        subscripts = [self.subscript()]
        while self.accept(","):
            subscripts.append(self.subscript())
        if self.kinds[self.i] != "]":
            raise self.expected("',' or ']'", "in the subscripts")
        self.i += 1
        return tuple(subscripts)

    def subscript(self) -> ast.Expr:
        if self.kinds[self.i] == ":":
            span = self.span()
            self.i += 1
            return ast.Colon(span)
        return self.expression()

    # ---------------------------------------------------------------------------------------
    # Descriptions and annotations

    def description_string(self) -> str:
        kinds = self.kinds
        if kinds[self.i] != "STRING":
            return ""
        text = self.values[self.i]
        self.i += 1
        while kinds[self.i] == "+":
            self.i += 1
            if kinds[self.i] != "STRING":
                raise self.expected("a string", "after '+' in the description")
            text += self.values[self.i]
            self.i += 1
        return text

    def description(self) -> tuple[str, ast.Annotation | None]:
        text = self.description_string()
        if self.kinds[self.i] == "ANNOTATION":
            return text, self.annotation()
        if self.kinds[self.i] == "annotation":
            self.i += 1
            raise self.expected("'('", "after 'annotation'")
        return text, None

    def annotation(self) -> ast.Annotation:
        text, paren = self.values[self.i]
        self.i += 1
        return ast.Annotation(text, self.tokens.span(paren))
