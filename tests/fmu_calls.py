"""Low-level access to an FMU for tests: an fmpy instance that records its log."""

from __future__ import annotations

import shutil
import tempfile
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import (
    FMU2Model,
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.fmi1 import calloc, free
from fmpy.logging import addLoggerProxy
from ctypes import byref

__all__ = ["cs_instance", "me_instance"]


def _instance(path: Path, cls, name: str, unzipped: str | None = None):
    md = read_model_description(str(path))
    directory = unzipped or extract(str(path), unzipdir=tempfile.mkdtemp(prefix="fmutest-"))
    identifier = (md.coSimulation if cls is FMU2Slave else md.modelExchange).modelIdentifier
    fmu = cls(guid=md.guid, unzipDirectory=directory, modelIdentifier=identifier, instanceName=name)
    fmu.messages = []

    def log(env, instance, status, category, message):
        fmu.messages.append(message.decode("utf-8", "replace"))

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(log)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    addLoggerProxy(byref(callbacks))
    fmu._keep = (callbacks, log)  # the C side holds pointers to these
    fmu.instantiate(callbacks=callbacks, loggingOn=True)
    fmu.vr = {v.name: v.valueReference for v in md.modelVariables}
    fmu.model_description = md
    fmu.directory = directory
    if unzipped is None:
        fmu._cleanup = directory
    return fmu


def cs_instance(path: Path, name: str = "instance", unzipped: str | None = None) -> FMU2Slave:
    """An instantiated Co-Simulation instance with logging on; ``.messages`` holds its log."""
    return _instance(path, FMU2Slave, name, unzipped)


def me_instance(path: Path, name: str = "instance", unzipped: str | None = None) -> FMU2Model:
    return _instance(path, FMU2Model, name, unzipped)


def remove(fmu) -> None:
    directory = getattr(fmu, "_cleanup", None)
    if directory:
        shutil.rmtree(directory, ignore_errors=True)
