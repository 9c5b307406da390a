"""An FMU file's model description and unpacked directory, made once per process and reused.

A campaign or a tuning runs thousands of short runs of the same few FMUs in each worker; reading,
validating and unzipping each FMU for every run took more than half of a run's time (the
consistent vehicle's 16 s landing: 96 of 165 ms under cProfile; 137 ms a run without the
profiler, 87 ms with this module).  Here the model description (with what fmpy's
validator says of it) is kept per file, and an unpacked directory, once its instance is freed, is
handed to the next instance of the same file.  A directory is never shared by two live instances:
each loads its own copy of the library, as when every instance unpacked its own.  A file is known
by its path, size and modification time, so a rebuilt FMU is read and unpacked afresh.  At most
:data:`KEEP` directories and :data:`DESCRIPTIONS` descriptions are kept (the least recently used
go first), and the idle directories are removed when the process ends.
"""

from __future__ import annotations

import atexit
import itertools
import shutil
import tempfile
import threading
from collections import OrderedDict
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.validation import validate_model_description

__all__ = ["acquire", "describe", "key", "release"]

#: idle directories kept in all (a run of the scenarios holds five FMUs, each about 0.6 MB unpacked)
KEEP = 32
#: model descriptions kept
DESCRIPTIONS = 64

_lock = threading.Lock()
_descriptions: OrderedDict[tuple, tuple[object, tuple[str, ...]]] = OrderedDict()
_idle: OrderedDict[tuple, str] = OrderedDict()  # (file, serial) -> directory, oldest first
_serial = itertools.count()


def key(path: Path) -> tuple:
    """What tells one FMU file from another, and from itself rebuilt."""
    status = path.stat()
    return (str(path.resolve()), status.st_size, status.st_mtime_ns)


def describe(path: Path, file: tuple) -> tuple[object, list[str]]:
    """fmpy's model description of ``path`` and the problems its schema and validator find.

    An FMU whose modelDescription fails the schema is read without it, the failure being its first
    problem; one that cannot be read at all raises (and is not kept)."""
    with _lock:
        known = _descriptions.get(file)
        if known is not None:
            _descriptions.move_to_end(file)
    if known is None:
        problems: list[str] = []
        try:
            description = read_model_description(str(path))
        except Exception as error:  # noqa: BLE001 - the schema or the reader's checks: read it anyway
            try:
                description = read_model_description(str(path), validate=False)
            except Exception:  # noqa: BLE001 - unreadable: the first error says why
                raise error from None
            problems.append(str(error))
        problems += validate_model_description(description, validate_model_structure=True)
        known = (description, tuple(problems))
        with _lock:
            for other in [k for k in _descriptions if k[0] == file[0] and k != file]:
                del _descriptions[other]  # the file was rebuilt
            _descriptions[file] = known
            while len(_descriptions) > DESCRIPTIONS:
                _descriptions.popitem(last=False)
    return known[0], list(known[1])


def acquire(path: Path, file: tuple) -> str:
    """A directory holding ``path`` unpacked, for one instance's use until :func:`release`."""
    stale = []
    found = None
    with _lock:
        for entry in list(_idle):
            if entry[0][0] == file[0] and entry[0] != file:
                stale.append(_idle.pop(entry))  # the file was rebuilt: its old copies go
            elif found is None and entry[0] == file:
                found = _idle.pop(entry)
    _remove(stale)
    if found is not None:
        return found
    directory = tempfile.mkdtemp(prefix="pyharness-")
    try:
        extract(str(path), unzipdir=directory)
    except BaseException:
        shutil.rmtree(directory, ignore_errors=True)
        raise
    return directory


def release(file: tuple, directory: str, reusable: bool = True) -> None:
    """Give back ``directory``, its instance freed and its library unloaded; removed at once
    unless ``reusable`` (a failed load, or an FMU file about to be removed itself)."""
    if not reusable:
        _remove([directory])
        return
    with _lock:
        _idle[(file, next(_serial))] = directory
        evicted = [_idle.popitem(last=False)[1] for _ in range(len(_idle) - KEEP)]
    _remove(evicted)


def _remove(directories: list[str]) -> None:
    for directory in directories:
        shutil.rmtree(directory, ignore_errors=True)


@atexit.register
def _remove_idle() -> None:
    with _lock:
        directories = list(_idle.values())
        _idle.clear()
    _remove(directories)
