"""Modelica text to abstract syntax and back: the first stage of the front end.

>>> from fmuexport.syntax import parse, parse_expression, unparse
>>> unparse(parse_expression("-2^2 + x[end].y"))
'-2^2 + x[end].y'
>>> parse("model M Real x; equation der(x) = -x; end M;", "m.mo").classes[0].name
'M'

* :func:`parse`, :func:`parse_file`, :func:`parse_bytes` -- a file (``stored-definition``) into
  :class:`ast.StoredDefinition`;
* :func:`parse_expression` -- one expression;
* :func:`parse_annotation` -- an :class:`ast.Annotation`, kept as text by the parser, into its
  :class:`ast.ClassModification` (once per annotation: the result is remembered);
* :func:`unparse` -- any node back to Modelica text, ``parse(unparse(x)) == x``;
* :class:`ModelicaSyntaxError` -- what every bad input raises: file, line, column, and what was
  expected and found there.

The stage imports nothing of the exporter but :mod:`fmuexport.errors`.
"""

from __future__ import annotations

import gc
import hashlib
from functools import lru_cache
from pathlib import Path

from fmuexport.syntax import ast
from fmuexport.syntax.errors import ModelicaSyntaxError
from fmuexport.syntax.lexer import tokenize
from fmuexport.syntax.parser import Parser
from fmuexport.syntax.unparse import unparse

__all__ = ["ModelicaSyntaxError", "ast", "parse", "parse_annotation", "parse_bytes", "parse_expression",
           "parse_file", "unparse", "version"]


def parse(text: str, file: str) -> ast.StoredDefinition:
    """The classes of a file's ``text``; ``file`` names it in spans and errors."""
    parser = Parser(tokenize(text, file))
    return _guarded(parser, parser.stored_definition)


def parse_file(path: str | Path) -> ast.StoredDefinition:
    """The classes of the file at ``path``, read as UTF-8 (a byte order mark is tolerated)."""
    file = str(path)
    try:
        data = Path(path).read_bytes()
    except OSError as error:
        raise ModelicaSyntaxError(f"cannot read the file: {error.strerror or error}", file, 1, 1) from None
    return parse_bytes(data, file)


def parse_bytes(data: bytes, file: str) -> ast.StoredDefinition:
    """The classes of a file's bytes, UTF-8 (a byte order mark is tolerated); ``file`` names it."""
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        before = data[:error.start]
        line = before.count(b"\n") + 1
        column = len(before) - (before.rfind(b"\n") + 1) + 1
        raise ModelicaSyntaxError(f"not UTF-8 text (byte 0x{data[error.start]:02x}): Modelica files are UTF-8",
                                  file, line, column) from None
    return parse(text, file)


def parse_expression(text: str, file: str = "<expr>") -> ast.Expr:
    """One Modelica expression, all of ``text``."""
    parser = Parser(tokenize(text, file), "text")
    expression = _guarded(parser, parser.expression)
    parser.at_end()
    return expression


def parse_annotation(annotation: ast.Annotation) -> ast.ClassModification:
    """The class modification that ``annotation``'s text is, with spans where the text stands;
    each annotation is parsed once (the result is remembered, and is immutable)."""
    return _parse_annotation(annotation.text, annotation.span)


@lru_cache(maxsize=16384)
def _parse_annotation(text: str, span: ast.Span | None) -> ast.ClassModification:
    file, line, column = (span.file, span.line, span.column) if span else ("<annotation>", 1, 1)
    # the text is tokenized with its parentheses, the '(' where the span says it is
    parser = Parser(tokenize(f"({text})", file, line, column), "annotation")
    modification = _guarded(parser, parser.class_modification)
    if parser.kinds[parser.i] != "EOF":
        raise parser.fail(f"the annotation's ')' is followed by {parser.found()}: its parentheses do not match")
    return modification


def _guarded(parser: Parser, production):
    """``production()``, a nesting deeper than Python's stack (thousands of parentheses) reported as
    a syntax error where it was reached.

    The cyclic garbage collector is paused meanwhile: a tree is made of many young objects and no
    cycles, and the collections that their allocation triggers would cost a third of the time."""
    collecting = gc.isenabled()
    gc.disable()
    try:
        return production()
    except RecursionError:
        raise parser.fail("the text nests too deeply to be parsed (parentheses, arrays or classes "
                          "hundreds of levels deep)") from None
    finally:
        if collecting:
            gc.enable()


@lru_cache(maxsize=1)
def version() -> str:
    """A digest of this stage's sources: what a cache of parsed files is keyed by, so that any
    change to the lexer, the parser or the tree (or any other module of the stage) invalidates it."""
    digest = hashlib.sha256()
    for source in sorted(Path(__file__).parent.glob("*.py")):
        digest.update(source.name.encode() + b"\0" + source.read_bytes())
    return digest.hexdigest()[:16]
