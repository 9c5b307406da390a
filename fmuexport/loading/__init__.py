"""Libraries found and loaded the way Modelica tools do: the second stage of the front end.

>>> loader = Loader(modelica_path=["../shared/msl"])                     # doctest: +SKIP
>>> entry = loader.find("Modelica.Blocks.Examples.PID_Controller")       # doctest: +SKIP
>>> entry.definition.name, entry.file                                   # doctest: +SKIP
('PID_Controller', '../shared/msl/Modelica/Blocks/package.mo')

* :class:`Loader` -- the files the user gives (``.mo`` files, package directories) and the
  libraries on the MODELICAPATH (``Modelica/package.mo``, ``Complex.mo``, ``Modelica 4.1.0/``),
  their ``uses`` annotations and versions checked; :meth:`Loader.find` and :meth:`Loader.top`;
* :class:`ClassEntry` -- a class found, whose file is parsed only when its definition is asked
  for (and through a cache on disk, keyed by content);
* :class:`LoadError` -- a path, library or class that cannot be loaded, with the file and line.

The stage imports :mod:`fmuexport.syntax` and :mod:`fmuexport.errors`, nothing else of the exporter.
"""

from __future__ import annotations

from fmuexport.loading.cache import ParseCache, default_directory
from fmuexport.loading.errors import LoadError
from fmuexport.loading.loader import Loader, split_name
from fmuexport.loading.tree import ClassEntry

__all__ = ["ClassEntry", "LoadError", "Loader", "ParseCache", "default_directory", "split_name"]
