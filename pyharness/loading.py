"""Opening an FMU of any FMI version as the component of a system.

:func:`open_fmu` reads the model description (once per file: :mod:`pyharness.unpacked`) and opens
an FMI 2.0 FMU as a :class:`~pyharness.fmu.FMUInstance`, an FMI 3.0 one as a
:class:`~pyharness.fmi3.FMU3Instance`; an FMI 1.0 FMU is refused, naming the FMU and what it lacks
(docs/harness.md, "FMI 1.0"), as is any other version.
"""

from __future__ import annotations

from pathlib import Path

from pyharness import unpacked
from pyharness.errors import InputError
from pyharness.fmu import FMUInstance, is_ours

__all__ = ["FMI1_REFUSAL", "open_fmu"]

#: why an FMI 1.0 FMU is not run (the message names the FMU before it)
FMI1_REFUSAL = ("FMI 1.0 is not run by the harness: it runs FMI 2.0 and 3.0 FMUs. An FMI 1.0 FMU lacks "
                "what the harness relies on (fmiGetBooleanStatus(fmiTerminated), fmiGetFMUstate for "
                "rollback, ModelStructure dependencies for the stepping order, the 2.0/3.0 Model "
                "Exchange event iteration); export the model as FMI 2.0 or 3.0 from its tool")


def open_fmu(path: Path | str, instance: str, implementation: str = "any", tolerance: float | None = None):
    """The FMU ``path`` loaded as component ``instance`` (``implementation`` and ``tolerance`` as
    :class:`~pyharness.fmu.FMUInstance` takes them); raises :class:`InputError` when it cannot run."""
    path = Path(path)
    if not path.exists():
        raise InputError(f"{path}: no such FMU (for component {instance!r}"
                         + ("; run make fmus)" if is_ours(path) else ")"))
    try:
        md, _ = unpacked.describe(path, unpacked.key(path))
    except Exception as error:  # noqa: BLE001 - any unreadable FMU is bad input
        raise InputError(f"{path}: not a readable FMU (component {instance!r}): {error}") from None
    version = md.fmiVersion or "?"
    if version == "2.0":
        return FMUInstance(path, instance, implementation, tolerance)
    if version.startswith("3."):
        from pyharness.fmi3 import FMU3Instance

        return FMU3Instance(path, instance, implementation, tolerance)
    if version == "1.0":
        kind = "Co-Simulation" if md.coSimulation is not None else "Model Exchange"
        raise InputError(f"{path} (component {instance!r}): an FMI 1.0 {kind} FMU. {FMI1_REFUSAL}")
    raise InputError(f"{path} (component {instance!r}): fmiVersion {version!r}; the harness runs FMI 2.0 and 3.0")
