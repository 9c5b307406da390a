"""Command line: ``python -m fmuexport build|export``.

    python -m fmuexport build [--exports exports.toml] [--out fmus] [--exporter hexlow|omc]
                              [--only NAME ... | --systems-only] [--force] [--jobs N]
                              [--platforms linux64 win64 aarch64-linux] [--fmi-version 2|3]
    python -m fmuexport export [PATH...] --class CLASS [--modelica-path DIR ...] [--out DIR] [--name ID]
                               [--platforms ...] [--frontend new|legacy] [--fmi-version 2|3]
    python -m fmuexport check FMU... [--jobs N]

Exit codes: 0 success, 1 an FMU of ``build`` failed (each failure is reported, the others are
built), 2 the command could not do its work: bad input (files, keys, classes, platforms), a model
the exporter cannot translate, the C compiler failing in ``export``, no ``omc``.  Every error
of the exporter (:class:`~fmuexport.errors.ExportError` and its subclasses) ends in a message
naming what is at fault, never a traceback.  Options as in ``python -m pyharness``: ``--jobs N``,
lists space-separated.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from fmuexport.build import build_all
from fmuexport.errors import ExportError


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m fmuexport", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    b = sub.add_parser("build", help="build the FMUs declared in exports.toml")
    b.add_argument("--exports", type=Path, default=Path("exports.toml"))
    b.add_argument("--out", type=Path, default=Path("fmus"))
    b.add_argument("--exporter", choices=("hexlow", "omc"), default="hexlow")
    b.add_argument("--only", nargs="*", help="build only these FMU names (and no systems)")
    b.add_argument("--systems-only", action="store_true",
                   help="build only the systems and the FMUs they are made of, not the monolithic examples")
    b.add_argument("--force", action="store_true", help="rebuild even if nothing changed")
    b.add_argument("--jobs", type=int, help="FMUs built at once (default: one per core)")
    platforms_help = ("binaries to compile (default: $HEXLOW_PLATFORMS, else linux64 and every cross "
                      "platform whose compiler is installed)")
    b.add_argument("--platforms", nargs="+", help=platforms_help)
    version_help = ("2 (default): FMI 2.0 FMUs; 3: FMI 3.0 FMUs (Model Exchange and Co-Simulation "
                    "of the same model code; build: the FMUs only, no systems)")
    b.add_argument("--fmi-version", type=int, choices=(2, 3), default=2, help=version_help)
    e = sub.add_parser("export", help="export one class")
    e.add_argument("paths", nargs="*", type=Path, help=".mo files or package directories (besides the libraries "
                                                         "found on the MODELICAPATH)")
    e.add_argument("--class", dest="class_name", required=True)
    e.add_argument("--modelica-path", action="append", default=[], metavar="DIR",
                   help="a directory holding libraries (Modelica/package.mo...), before $MODELICAPATH; repeatable, "
                        "or several separated by the path separator")
    e.add_argument("--frontend", choices=("new", "legacy"), default="new",
                   help="the compiler's own front end (default) or the one on the modelica package")
    e.add_argument("--out", type=Path, default=Path("."))
    e.add_argument("--name", help="modelIdentifier (default: the class's last name)")
    e.add_argument("--platforms", nargs="+", help=platforms_help)
    e.add_argument("--fmi-version", type=int, choices=(2, 3), default=2, help=version_help)
    c = sub.add_parser("check", help="validate FMUs and run them in ME and CS")
    c.add_argument("fmus", nargs="+", type=Path)
    c.add_argument("--jobs", type=int, help="FMUs checked at once, each in its own process (default: one per core)")
    args = parser.parse_args(argv)

    try:
        if args.command == "build":
            if args.exporter == "omc":
                if args.fmi_version != 2:
                    print("error: --exporter omc builds FMI 2.0 FMUs only", file=sys.stderr)
                    return 2
                from fmuexport.omc import build_all_omc

                results = build_all_omc(args.exports, args.out)
            else:
                results = build_all(args.exports, args.out, args.only, args.force, jobs=args.jobs,
                                    systems_only=args.systems_only, platforms=args.platforms,
                                    fmi_version=args.fmi_version)
            return 1 if any(r.action == "failed" for r in results) else 0
        if args.command == "check":
            from fmuexport.check import check_fmus

            import zipfile

            missing = [p for p in args.fmus if not p.exists()]
            if missing:
                print(f"error: {missing[0]}: no such FMU (run make fmus)", file=sys.stderr)
                return 2
            readable = []
            for path in args.fmus:
                if zipfile.is_zipfile(path):
                    readable.append(path)
                else:  # bad input, not a failed check: the others go on
                    print(f"error: {path}: not an FMU (not a zip file)", file=sys.stderr)
            failed = 0
            for result in check_fmus(readable, args.jobs):
                print(f"{'ok' if result.ok else 'FAILED':>6}  {result.path}", flush=True)
                for problem in result.problems:
                    print(f"        {problem}")
                failed += not result.ok
            return 2 if len(readable) < len(args.fmus) else 1 if failed else 0
        from fmuexport.backend.compiler import resolve_platforms
        from fmuexport.export import export_fmu

        path = export_fmu(args.paths, args.class_name, args.out, args.name, resolve_platforms(args.platforms),
                          library_path=args.modelica_path, frontend=args.frontend,
                          fmi_version=args.fmi_version)
        print(path)
        return 0
    except ExportError as error:  # CompileError too: in export, or a build's missing cross-compiler
        print(f"error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
