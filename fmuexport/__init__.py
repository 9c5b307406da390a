"""fmuexport: Modelica classes to FMI 2.0 FMUs (Model Exchange and Co-Simulation).

The front end is the ``modelica`` package (parse, flatten, causalize), corrected where it
is wrong or refuses what we compile (``frontend_fixes``) and read by ``frontend``; array
expressions it leaves whole are scalarized (``arrays``), user functions compiled to C
(``functions``).  The back end is ours: generated model code (``codegen``) over one fixed
FMI framework in C (``framework/``), a complete ``modelDescription.xml`` (``description``),
the system C compiler (``compiler``) and the packaging (``export``).  ``build`` exports the
classes declared in ``exports.toml``, incrementally.
"""

__version__ = "0.1.0"

__all__ = ["__version__"]
