"""Lines of C, indented, with fresh names for temporaries."""

from __future__ import annotations

from contextlib import contextmanager
from dataclasses import dataclass, field

__all__ = ["Emitter", "Names"]


@dataclass
class Names:
    """Fresh C names (``t1``, ``t2``...), shared by every emitter of one C function."""

    counter: int = 0

    def fresh(self, prefix: str = "t") -> str:
        self.counter += 1
        return f"hx_{prefix}{self.counter}"


@dataclass
class Emitter:
    """C statements in order.  ``allocates`` is set when they take arena memory (the statement
    that holds them then releases it, see :meth:`scoped`)."""

    names: Names
    indent: int = 1
    lines: list[str] = field(default_factory=list)
    allocates: bool = False

    def line(self, text: str) -> None:
        self.lines.append("    " * self.indent + text)

    def extend(self, other: Emitter) -> None:
        """Append ``other``'s lines (made at this emitter's indentation)."""
        self.lines.extend(other.lines)
        self.allocates = self.allocates or other.allocates

    def child(self) -> Emitter:
        """An emitter for a nested block (one level deeper)."""
        return Emitter(self.names, self.indent + 1)

    def sibling(self) -> Emitter:
        """An emitter at this level whose lines may be dropped or appended later."""
        return Emitter(self.names, self.indent)

    @contextmanager
    def block(self, head: str, tail: str = "}"):
        self.line(head)
        self.indent += 1
        try:
            yield
        finally:
            self.indent -= 1
            self.line(tail)

    def fresh(self, prefix: str = "t") -> str:
        return self.names.fresh(prefix)

    def scoped(self, body: Emitter, rt: str) -> None:
        """``body`` (made with :meth:`child`) as a block; if it allocates, the block gives the
        arena back to where it was when it began.  The enclosing statement then allocates too: a
        ``break`` or ``return`` that leaves ``body`` early skips its release, and the enclosing
        release (taken before it) frees what it left."""
        self.allocates = self.allocates or body.allocates
        if not body.allocates:
            if body.lines:
                self.line("{")
                self.lines.extend(body.lines)
                self.line("}")
            return
        mark = self.fresh("m")
        self.line("{")
        self.lines.append("    " * (self.indent + 1) + f"const HxMark {mark} = hxMark({rt});")
        self.lines.extend(body.lines)
        self.lines.append("    " * (self.indent + 1) + f"hxRelease({rt}, {mark});")
        self.line("}")
