"""A second compiler on the library: rumoca compiles every class of exports.toml to its DAE.

    python -m tests.rumoca_library --rumoca PATH_TO_RUMOCA_PYTHON

rumoca (PyPI, a Rust Modelica compiler) runs in a throw-away venv outside the project
(``python -m venv /tmp/rumoca-venv && /tmp/rumoca-venv/bin/pip install rumoca==0.10.2``),
called as a subprocess so that nothing here imports it, as in ``tests/measure_frontends.py``.
What one compiler accepts and another refuses is Modelica we wrote for ours only (issue 18:
the library must stay standard Modelica as it takes an editor's form). Prints one line per
class (states, algebraic variables, balanced) and exits 1 when a class is refused.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

__all__ = ["check_library", "exported_classes"]

#: run by the rumoca venv's python (``-c``): imports nothing of the project
PROBE = r'''
import json, sys, time
import rumoca as rm
package = sys.argv[1]
for model in sys.argv[2:]:
    t0 = time.perf_counter()
    out = {"class": model, "version": rm.version()}
    try:
        s = rm.Session().load(package, model=model).structure()
        out.update(ok=True, states=s.n_states, algebraic=s.n_algebraic, balanced=bool(s.is_balanced))
    except Exception as error:  # rumoca's errors, and whatever else it raises, are a refusal
        out.update(ok=False, error=(type(error).__name__ + ": " + " | ".join(str(error).splitlines()))[:500])
    out["seconds"] = round(time.perf_counter() - t0, 2)
    print(json.dumps(out), flush=True)
'''


def exported_classes(exports: Path = ROOT / "exports.toml") -> list[str]:
    return [entry["class"] for entry in tomllib.loads(exports.read_text())["fmu"]]


def check_library(python: str, package: Path, classes: list[str], timeout: float = 900) -> list[dict]:
    """One result per class: ``ok``, and states/algebraic/balanced or the error."""
    run = subprocess.run([python, "-c", PROBE, str(package), *classes], capture_output=True, text=True,
                         timeout=timeout, check=False)
    results = [json.loads(line) for line in run.stdout.splitlines() if line.startswith("{")]
    done = {r["class"] for r in results}
    results += [{"class": c, "ok": False, "error": (run.stderr.strip().splitlines() or ["no answer"])[-1]}
                for c in classes if c not in done]
    return results


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rumoca", required=True, help="python of a venv with rumoca installed")
    parser.add_argument("--package", type=Path, default=ROOT / "modelica" / "HexLow" / "package.mo")
    args = parser.parse_args(argv)
    results = check_library(args.rumoca, args.package, exported_classes())
    for r in results:
        if r["ok"]:
            print(f"{r['class']:45s} accepted  {r['states']:3d} states {r['algebraic']:4d} algebraic "
                  f"balanced={r['balanced']} ({r['seconds']} s, rumoca {r['version']})")
        else:
            print(f"{r['class']:45s} REFUSED   {r['error']}")
    return 0 if all(r["ok"] for r in results) else 1


if __name__ == "__main__":
    sys.exit(main())
