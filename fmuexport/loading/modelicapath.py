"""Where a top-level library is stored on the MODELICAPATH (specification 13.3 and 18.8.4).

The MODELICAPATH is an ordered list of directories (``$MODELICAPATH``, ``os.pathsep``-separated,
unless the caller gives one).  In each, a top-level class ``X`` is one of

* ``X/package.mo`` or ``X.mo``, and
* ``X VERSION/package.mo`` or ``X VERSION.mo`` (``Modelica 4.1.0/package.mo``): one of several
  versions kept side by side.

:func:`candidates` lists them in the order a tool tries them: directory by directory, in each the
unversioned ones first and then the versioned ones, highest version first.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path

__all__ = ["Candidate", "candidates", "modelica_path", "split_stored_name", "version_key"]

_STORED_NAME = re.compile(r"(?P<name>[A-Za-z_][A-Za-z0-9_]*)(?: (?P<version>\S.*))?")
_RELEASE = re.compile(r"(?P<numbers>[0-9]+(?:\.[0-9]+)*)(?: (?P<pre>.*))?")


@dataclass(frozen=True)
class Candidate:
    """A place where a top-level class may be stored: ``file`` holds its definition (a
    ``package.mo`` when ``directory`` is the package's directory); ``version`` is the one its
    name carries, if any."""

    name: str
    file: Path
    directory: Path | None
    version: str | None


def modelica_path(directories=None) -> list[Path]:
    """The MODELICAPATH: ``directories`` if given, else ``$MODELICAPATH`` (empty entries dropped)."""
    if directories is None:
        directories = [d for d in os.environ.get("MODELICAPATH", "").split(os.pathsep) if d.strip()]
    return [Path(d) for d in directories]


def split_stored_name(stored: str) -> tuple[str, str | None] | None:
    """``"Modelica 4.1.0"`` -> ``("Modelica", "4.1.0")``, ``"Complex"`` -> ``("Complex", None)``;
    None for a name no class could have."""
    m = _STORED_NAME.fullmatch(stored)
    return (m["name"], m["version"]) if m else None


def version_key(version: str | None) -> tuple:
    """Orders versions as the specification does (18.8.1): releases by their numbers, each
    after its pre-releases (``"4.1.0 Beta 1" < "4.1.0"``), pre-releases alphabetically; versions
    that do not start with a number ("Test 1") before all others."""
    if version is None:
        return (-1,)
    m = _RELEASE.fullmatch(version.strip())
    if not m:
        return (0, version)
    numbers = tuple(int(n) for n in m["numbers"].split("."))
    pre = m["pre"]
    return (1, numbers, 0 if pre else 1, pre or "")


def candidates(name: str, path: list[Path]) -> list[Candidate]:
    """Every place on ``path`` where the top-level class ``name`` is stored, in the order tried."""
    found = []
    for root in path:
        try:
            entries = sorted(os.listdir(root))
        except OSError:  # a directory on the path that is not there is no library
            continue
        plain, versioned = [], []
        for entry in entries:
            stem, is_file = (entry[:-3], True) if entry.endswith(".mo") else (entry, False)
            split = split_stored_name(stem)
            if split is None or split[0] != name:
                continue
            location = root / entry
            if is_file:
                if not location.is_file():
                    continue
                candidate = Candidate(name, location, None, split[1])
            else:
                if not (location / "package.mo").is_file():
                    continue
                candidate = Candidate(name, location / "package.mo", location, split[1])
            (versioned if split[1] else plain).append(candidate)
        # a directory before a file of the same name, the highest version first
        plain.sort(key=lambda c: c.directory is None)
        versioned.sort(key=lambda c: version_key(c.version), reverse=True)
        found += plain + versioned
    return found
