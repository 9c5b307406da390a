"""The FMI 3.0 back end: the model description, variable table and packaging of an FMI 3.0 FMU.

The generated model code (``config.h``, ``model.c``) and the framework (``cosimulation.c``,
``model.h``) are the FMI 2.0 FMU's, byte for byte; what is FMI 3.0's own is the API layer
(``framework/fmi3Functions.c``), the table that maps FMI 3.0 value references to the model's
storage (``fmi3Variables.c``, :mod:`.code`), ``modelDescription.xml`` (:mod:`.description`) and
``sources/buildDescription.xml`` (:mod:`.fmu`).  :mod:`.variables` decides the FMI 3.0
variables: value references unique across types, arrays where the model has arrays, the
independent variable, event indicators and clocks.
"""

from fmuexport.backend.fmi3.fmu import generate, platform_directory
from fmuexport.backend.fmi3.variables import Layout, Variable3, layout

__all__ = ["Layout", "Variable3", "generate", "layout", "platform_directory"]
