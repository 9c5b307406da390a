"""Low-level access to an FMU for tests: an fmpy instance that records its log."""

from __future__ import annotations

import itertools
import shutil
import tempfile
from ctypes import byref
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi1 import calloc, free
from fmpy.fmi2 import (
    FMU2Model,
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.logging import addLoggerProxy

__all__ = ["cs_instance", "instantiate", "me_instance", "remove"]

# fmpy's logger proxy (fmpy.logging) keeps ONE Python logger for the whole process, the one of
# the last addLoggerProxy call: with several live instances, messages are told apart by the
# instance name the FMU passes, which is made unique per instance.
_LOGS: dict[str, list[str]] = {}
_INSTANCES = itertools.count()


def _log(env, instance, status, category, message) -> None:
    _LOGS.setdefault(instance.decode("utf-8", "replace"), []).append(message.decode("utf-8", "replace"))


_LOGGER = fmi2CallbackLoggerTYPE(_log)


def instantiate(cls, md, directory: str, name: str = "instance"):
    """An instantiated ``cls`` (FMU2Slave or FMU2Model) of the unzipped FMU in ``directory``,
    logging on; ``.messages`` holds its log, and only its own."""
    identifier = (md.coSimulation if cls is FMU2Slave else md.modelExchange).modelIdentifier
    unique = f"{name}#{next(_INSTANCES)}"
    fmu = cls(guid=md.guid, unzipDirectory=directory, modelIdentifier=identifier, instanceName=unique)
    fmu.messages = _LOGS.setdefault(unique, [])
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = _LOGGER
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    addLoggerProxy(byref(callbacks))
    fmu._keep = callbacks  # the C side holds pointers into this
    fmu.instantiate(callbacks=callbacks, loggingOn=True)
    return fmu


def _instance(path: Path, cls, name: str, unzipped: str | None = None):
    md = read_model_description(str(path))
    directory = unzipped or extract(str(path), unzipdir=tempfile.mkdtemp(prefix="fmutest-"))
    fmu = instantiate(cls, md, directory, name)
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
