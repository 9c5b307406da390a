"""Modelica functions (:class:`fmuexport.flat.Function`) compiled to C for the FMU.

* :mod:`~.values`, :mod:`~.emitter`: what compiled code is made of;
* :mod:`~.expressions`, :mod:`~.builtins`: expressions and calls in function bodies;
* :mod:`~.cfunction`: one function (its C calling convention is documented there);
* :mod:`~.program`: every function a model reaches;
* :mod:`~.modelcalls`: calls from the model's equations, external objects, the protected callbacks;
* :mod:`~.libraries`, :mod:`~.native`: the C libraries of external functions and the FMU's build.

The C run-time they use is ``framework/functions.h`` (and ``ModelicaUtilities.c`` for external code).
"""

__all__: list[str] = []
