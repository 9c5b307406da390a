"""The controller registry: ``controllers.toml``, the one list of the controllers a slot can hold.

Scenarios name it instead of listing FMUs (``[controller] registry = "../controllers.toml"``), the
reproduction takes its controllers from it, and the tuner its bounds.  Each entry::

    [controllers.pid]                       # the label: --variant pid, --controller pid, run "pid"
    class = "HexLow.Controllers.PID"        # the Modelica class (exports.toml builds it)
    fmu = "fmus/PID.fmu"                    # optional, relative to this file (default fmus/<Name>.fmu)
    description = "PID baseline ..."
    [controllers.pid.tune]                  # pyharness tune's bounds: the FMU's parameters
    pAtt = { bounds = [5.0, 200.0], log = true }
    k1 = { bounds = [1.0, 40.0], log = true, set = ["k1[1]", "k1[2]"] }   # one value, several

The tuning names are the controller FMU's own variables; a scenario prefixes them with its slot's
component (``ctrl.pAtt``), so the same entry serves every scenario.  Adding a controller:
``docs/adding-a-controller.md``.
"""

from __future__ import annotations

import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from pyharness.errors import InputError

__all__ = ["Controller", "load_registry", "tune_tables"]

#: a scenario's [tune] table holds these settings beside its [tune.<label>] tables: a controller
#: of one of these names could not be told from them
RESERVED_LABELS = frozenset({"horizon", "samples", "budget", "seed", "held_out", "start"})
_ENTRY_KEYS = {"class", "fmu", "description", "tune"}


@dataclass(frozen=True)
class Controller:
    label: str  # the key in controllers.toml: variant, run and --controller name
    class_name: str  # the Modelica class
    fmu: Path  # resolved
    description: str = ""
    tune: dict = field(default_factory=dict)  # [controllers.<label>.tune]: names of the FMU's variables

    @property
    def name(self) -> str:
        """The class's last name (``PID``): how the report names the controller."""
        return self.class_name.rsplit(".", 1)[-1]


def _read(path: Path) -> dict:
    try:
        return tomllib.loads(path.read_text(encoding="utf-8"))
    except OSError as error:
        raise InputError(f"{path}: {error.strerror} (the controller registry)") from None
    except tomllib.TOMLDecodeError as error:
        raise InputError(f"{path}: {error}") from None


def load_registry(path: Path | str) -> dict[str, Controller]:
    """The controllers of ``path``, by label, in the file's order; bad entries name the field."""
    path = Path(path).resolve()
    data = _read(path)
    if set(data) - {"controllers"}:
        raise InputError(f"{path}: unknown key {sorted(set(data) - {'controllers'})[0]!r} (allowed: controllers)")
    table = data.get("controllers")
    if not isinstance(table, dict) or not table:
        raise InputError(f"{path}: no [controllers.<label>] entry")
    out = {}
    for label, entry in table.items():
        where = f"{path}: [controllers.{label}]"
        if label in RESERVED_LABELS:
            raise InputError(f"{where}: the label {label!r} is a setting of a scenario's [tune] table "
                             f"(reserved: {', '.join(sorted(RESERVED_LABELS))}); choose another")
        if not isinstance(entry, dict):
            raise InputError(f"{where}: expected a table (class, fmu, description, tune), got {entry!r}")
        if set(entry) - _ENTRY_KEYS:
            raise InputError(f"{where}: unknown key {sorted(set(entry) - _ENTRY_KEYS)[0]!r} "
                             f"(allowed: {', '.join(sorted(_ENTRY_KEYS))})")
        class_name = entry.get("class")
        if not isinstance(class_name, str) or "." not in class_name:
            raise InputError(f"{where}.class: expected the Modelica class, e.g. \"HexLow.Controllers.PID\", "
                             f"got {class_name!r}")
        fmu = entry.get("fmu", f"fmus/{class_name.rsplit('.', 1)[-1]}.fmu")
        for key, value in (("fmu", fmu), ("description", entry.get("description", ""))):
            if not isinstance(value, str):
                raise InputError(f"{where}.{key}: expected a string, got {value!r}")
        tune = entry.get("tune", {})
        if not isinstance(tune, dict) or not all(isinstance(v, dict) for v in tune.values()):
            raise InputError(f"{where}.tune: expected name = {{ bounds = [low, high], ... }} entries, got {tune!r}")
        for name, spec in tune.items():
            targets = spec.get("set", [])
            if "." in name or (isinstance(targets, list) and any("." in str(t) for t in targets)):
                raise InputError(f"{where}.tune.{name}: name the FMU's own variables (the scenario adds its "
                                 "slot's component)")
        out[label] = Controller(label, class_name, (path.parent / fmu).resolve(), entry.get("description", ""),
                                tune)
    return out


def tune_tables(registry: dict[str, Controller], component: str) -> dict[str, dict]:
    """Each controller's tuning bounds as a scenario's ``[tune.<label>]`` table: the names
    prefixed with the slot's ``component`` (a knob with ``set`` keeps its label)."""
    tables = {}
    for label, controller in registry.items():
        table = {}
        for name, spec in controller.tune.items():
            if "set" in spec and isinstance(spec["set"], list):
                table[name] = {**spec, "set": [f"{component}.{t}" for t in spec["set"]]}
            else:
                table[f"{component}.{name}"] = dict(spec)
        if table:
            tables[label] = table
    return tables
