"""A library's version annotations (specification 18.8): what it is and what it uses.

``annotation(version = "4.1.0", conversion(noneFromVersion = "4.0.0", from(...)),
uses(Complex(version = "4.1.0"), ModelicaServices(version = "4.1.0")))`` on a top-level class
says its version, the versions whose users need no conversion to use it, and the version of each
other top-level library that its classes are written against.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from fmuexport.syntax import ModelicaSyntaxError, ast, parse_annotation

from fmuexport.loading.errors import LoadError

__all__ = ["LibraryVersions", "library_versions"]


@dataclass(frozen=True)
class LibraryVersions:
    """The version annotations of one top-level class."""

    version: str | None = None
    #: versions that users may have written against with no conversion needed
    none_from: tuple[str, ...] = ()
    #: top-level library name -> the version used
    uses: dict[str, str] = field(default_factory=dict)

    def satisfies(self, wanted: str) -> bool:
        """Whether a user of version ``wanted`` can use this one as it is."""
        return self.version is not None and (self.version.strip() == wanted.strip()
                                             or wanted.strip() in (v.strip() for v in self.none_from))


def _string(modification: ast.Modification | None) -> str | None:
    if modification is not None and isinstance(modification.binding, ast.String):
        return modification.binding.value
    return None


def _annotation_of(definition: ast.ClassDef) -> ast.Annotation | None:
    if definition.composition is not None and definition.composition.annotation is not None:
        return definition.composition.annotation
    return definition.annotation


def library_versions(definition: ast.ClassDef) -> LibraryVersions:
    """The version annotations of ``definition`` (none for a class without them)."""
    annotation = _annotation_of(definition)
    if annotation is None or not any(word in annotation.text for word in ("version", "uses")):
        return LibraryVersions()
    try:
        arguments = parse_annotation(annotation).arguments
    except ModelicaSyntaxError as error:
        raise LoadError(f"the annotation of {definition.name!r}: {error.message}", error.file, error.line,
                        error.column) from error
    version = None
    none_from: list[str] = []
    uses: dict[str, str] = {}
    for argument in arguments:
        if not isinstance(argument, ast.ElementModification) or len(argument.name.parts) != 1:
            continue
        key = argument.name.parts[0]
        if key == "version":
            version = _string(argument.modification)
        elif key in ("conversion", "uses") and argument.modification and argument.modification.arguments:
            for entry in argument.modification.arguments.arguments:
                if not isinstance(entry, ast.ElementModification) or len(entry.name.parts) != 1:
                    continue
                if key == "conversion":
                    if entry.name.parts[0] == "noneFromVersion" and _string(entry.modification) is not None:
                        none_from.append(_string(entry.modification))
                elif entry.modification is not None and entry.modification.arguments is not None:
                    for detail in entry.modification.arguments.arguments:
                        if (isinstance(detail, ast.ElementModification) and str(detail.name) == "version"
                                and _string(detail.modification) is not None):
                            uses[entry.name.parts[0]] = _string(detail.modification)
    return LibraryVersions(version, tuple(none_from), uses)
