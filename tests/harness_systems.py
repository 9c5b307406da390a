"""Small systems of the exporter's test FMUs, written as SSDs and scenarios for harness tests."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

from sspsystem.ssp import write_ssd
from sspsystem.system import Component, Connection, Connector, System

__all__ = ["oscillator", "write_scenario"]


def _sisos(fmus: dict[str, Path], directory: Path, parts: dict[str, tuple[str, dict]]) -> dict[str, Component]:
    components = {}
    for name, (model, parameters) in parts.items():
        target = directory / f"{model}.fmu"
        if not target.exists():
            shutil.copy(fmus[model], target)
        components[name] = Component(
            name, target,
            {"u": Connector("u", "input", "Real", "1"), "y": Connector("y", "output", "Real", "1")},
            dict(parameters),
        )
    return components


def oscillator(fmus: dict[str, Path], directory: Path, with_gain: bool = True) -> Path:
    """a' = b, b' = -a through a gain of -1: a = cos t, b = -sin t.  Returns the .ssd."""
    directory.mkdir(parents=True, exist_ok=True)
    parts = {"a": ("Integrator", {"y0": 1.0}), "b": ("Integrator", {})}
    if with_gain:
        parts["g"] = ("Gain", {"k": -1.0})
        wires = [("a", "y", "g", "u"), ("g", "y", "b", "u"), ("b", "y", "a", "u")]
    else:
        parts["b"] = ("Integrator", {"k": -1.0})
        wires = [("a", "y", "b", "u"), ("b", "y", "a", "u")]
    system = System("Oscillator", _sisos(fmus, directory, parts),
                    [Connection(*w) for w in wires])
    path = directory / "oscillator.ssd"
    write_ssd(system, path)
    return path


def write_scenario(path: Path, system: str, stop_time: float = 2 * math.pi, step: float = 2 * math.pi / 1000,
                   extra: str = "") -> Path:
    path.write_text(
        f'name = "{path.stem}"\nsystem = "{system}"\n'
        f"[run]\nstop_time = {stop_time!r}\nstep = {step!r}\n{extra}"
    )
    return path
