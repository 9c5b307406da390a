"""Exporting a model written in a test: the text to a file of its own, the class to an FMU."""

from __future__ import annotations

import textwrap
from pathlib import Path

from fmuexport.export import export_fmu

__all__ = ["export_text"]


def export_text(directory: Path, text: str, class_name: str, *, out: Path | None = None, **options) -> Path:
    """``text`` (dedented) written to ``directory/<its top-level class>.mo``, and ``class_name``
    exported from it into ``out`` (default ``directory``); ``options`` go to ``export_fmu``."""
    path = directory / f"{class_name.split('.')[0]}.mo"
    path.write_text(textwrap.dedent(text))
    return export_fmu([path], class_name, out or directory, **options)
