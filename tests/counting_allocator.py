"""An FMI 2.0 CS instance whose allocateMemory/freeMemory count what is live, for the tests that
check an FMU gives back every allocation of the environment and stops asking for more."""

from __future__ import annotations

import ctypes

from fmpy import extract, read_model_description
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, fmi2CallbackFunctions,
                       fmi2CallbackLoggerTYPE)

__all__ = ["counted_slave"]

_LIBC = ctypes.CDLL(None)
_LIBC.calloc.restype = ctypes.c_void_p
_LIBC.calloc.argtypes = [ctypes.c_size_t, ctypes.c_size_t]
_LIBC.free.argtypes = [ctypes.c_void_p]


def counted_slave(fmu) -> tuple[FMU2Slave, set[int], list[int]]:
    """An instantiated slave, the set of its live allocations and the count of all it made."""
    md = read_model_description(str(fmu))
    directory = extract(str(fmu))
    live: set[int] = set()
    made = [0]

    def allocate(n, size):
        p = _LIBC.calloc(n, size)
        live.add(p)
        made[0] += 1
        return p

    def release(p):
        if p:
            live.discard(p)
            _LIBC.free(p)

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(lambda *args: None)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(allocate)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(release)
    slave = FMU2Slave(guid=md.guid, unzipDirectory=directory, modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName="counted")
    slave._callbacks = callbacks   # the C side keeps pointers into it
    slave.instantiate(callbacks=callbacks)
    return slave, live, made
