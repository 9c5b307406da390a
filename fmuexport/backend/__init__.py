"""The back end: a causalized model to C code, a model description, binaries and the FMU archive."""
