"""The front end on the ``modelica`` package (0.0.205), kept until the compiler's own front end
(:mod:`fmuexport.frontend`) compiles everything it compiles; then removed."""
