"""Compare the interfaces of two directories of FMUs: what an integrator wires to.

    python -m tests.compare_interfaces OLD_DIR NEW_DIR

For every FMU in both: the variable names, and for each its causality, variability and
type; changes of unit and added display units are listed but are no break. Exit 1 when an
FMU is missing or a name, causality, variability or type differs (issue 18: the library may
change its form, its FMUs may not change what they expose).
"""

from __future__ import annotations

import argparse
import sys
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

__all__ = ["interface", "compare"]


def interface(fmu: Path) -> dict[str, tuple[str, str, str, str, str]]:
    """name -> (causality, variability, type, unit, displayUnit) of every variable."""
    root = ET.fromstring(zipfile.ZipFile(fmu).read("modelDescription.xml"))
    out = {}
    for sv in root.iter("ScalarVariable"):
        typed = next(iter(sv))
        out[sv.get("name")] = (sv.get("causality", "local"), sv.get("variability", "continuous"), typed.tag,
                               typed.get("unit", ""), typed.get("displayUnit", ""))
    return out


def compare(old_dir: Path, new_dir: Path) -> tuple[bool, list[str]]:
    """(whether every interface is kept, the report lines)."""
    old = {p.stem: p for p in Path(old_dir).glob("*.fmu")}
    new = {p.stem: p for p in Path(new_dir).glob("*.fmu")}
    kept = old.keys() == new.keys()
    lines = [f"FMUs missing in {new_dir}: {sorted(old.keys() - new.keys())}"] if old.keys() - new.keys() else []
    lines += [f"FMUs new in {new_dir}: {sorted(new.keys() - old.keys())}"] if new.keys() - old.keys() else []
    for name in sorted(old.keys() & new.keys()):
        a, b = interface(old[name]), interface(new[name])
        lost, added = sorted(a.keys() - b.keys()), sorted(b.keys() - a.keys())
        changed = [n for n in sorted(a.keys() & b.keys()) if a[n][:3] != b[n][:3]]
        units = [n for n in sorted(a.keys() & b.keys()) if a[n][3] != b[n][3]]
        shown = sum(1 for n in b if b[n][4] and not a.get(n, ("",) * 5)[4])
        same = not (lost or added or changed)
        kept &= same
        lines.append(f"{name:28s} {len(b):4d} variables: {'interface kept' if same else 'INTERFACE CHANGED'}; "
                     f"{len(units)} units changed, {shown} display units added")
        lines += [f"    lost    {n}" for n in lost] + [f"    added   {n}" for n in added]
        lines += [f"    changed {n}: {a[n][:3]} -> {b[n][:3]}" for n in changed]
        lines += [f"    unit    {n}: {a[n][3]!r} -> {b[n][3]!r}" for n in units]
    return kept, lines


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("old", type=Path)
    parser.add_argument("new", type=Path)
    args = parser.parse_args(argv)
    kept, lines = compare(args.old, args.new)
    print("\n".join(lines))
    return 0 if kept else 1


if __name__ == "__main__":
    sys.exit(main())
