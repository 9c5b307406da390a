"""``python -m regression``: the MSL examples exported, simulated and compared with their references.

    python -m regression [--msl DIR] [--references DIR] [--only GLOB ...] [--jobs N] [--out DIR]
                         [--timeout S] [--docs FILE | --no-docs] [--keep] [-v]

``--msl`` the directory holding ``Modelica/`` (default ``../shared/msl`` beside the
repository); ``--references`` the one holding ``Modelica/<Package>/Examples/`` (default
``<msl>/reference``); ``--only`` glob patterns of the examples to run (class names, with or
without ``Modelica.``, or last names: ``PID_Controller``, ``Blocks.*``); ``--out`` where
``results.json`` and the examples' files go (default ``results/msl``); ``--timeout`` per example,
export and both simulations (default 120 s); ``--docs`` the Markdown whose table is kept current
(default ``docs/msl.md``); ``-v`` keeps each example's FMU and result CSVs in
``<out>/work/<example>/``, writes a plot per failing signal there, and says more.

Exit codes: 0 every selected example with a reference passed, 2 bad input (nothing run),
3 one did not pass (refused, failed to export or to simulate, a signal missing), 4 one gave a
wrong answer (exported, simulated, outside the tube), 130 interrupted (what was done is kept).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from regression.errors import EXIT_BAD_INPUT, RegressionError
from regression.results import warned_wrong
from regression.run import Settings, default_library, run


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a whole number") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {value}")
    return value


def _positive_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
    if not value > 0:
        raise argparse.ArgumentTypeError(f"must be > 0, got {text}")
    return value


def parser() -> argparse.ArgumentParser:
    """The command line."""
    p = argparse.ArgumentParser(prog="python -m regression", description=__doc__.splitlines()[0])
    p.add_argument("--msl", type=Path, default=default_library(),
                   help="the Modelica Standard Library's directory (default: ../shared/msl beside the repository)")
    p.add_argument("--references", type=Path, help="the reference results (default: <msl>/reference)")
    p.add_argument("--only", nargs="+", metavar="GLOB", default=[], help="run only these examples")
    p.add_argument("--jobs", type=_positive_int, help="examples at once (default: one per core)")
    p.add_argument("--out", type=Path, default=Path("results/msl"), help="results.json and work files")
    p.add_argument("--timeout", type=_positive_float, default=120.0, help="seconds per example (default 120)")
    docs = p.add_mutually_exclusive_group()
    docs.add_argument("--docs", type=Path, help="the Markdown table to keep current (default: docs/msl.md)")
    docs.add_argument("--no-docs", action="store_true", help="leave docs/msl.md alone")
    p.add_argument("--keep", action="store_true", help="keep each example's FMU and result CSVs")
    p.add_argument("-v", "--verbose", action="store_true",
                   help="keep the files, plot each failing signal, print each signal's verdict")
    return p


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    options = {"library": args.msl, "references": args.references, "out": args.out, "only": tuple(args.only),
               "timeout": args.timeout, "keep": args.keep or args.verbose, "plots": args.verbose}
    if args.jobs:
        options["jobs"] = args.jobs
    if args.no_docs:
        options["docs"] = None
    elif args.docs:
        options["docs"] = args.docs
    try:
        outcome = run(Settings(**options), verbose=args.verbose)
    except RegressionError as error:
        print(f"error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    if outcome.interrupted:
        return 130
    verdicts = [r["verdict"] for r in outcome.records.values()]
    wrong = verdicts.count("wrong answer")
    warned = sum(map(warned_wrong, outcome.records.values()))
    print(f"{verdicts.count('pass')} of {len(verdicts)} passed"
          + (f"; {wrong} WRONG ANSWER{'S' * (wrong > 1)}" if wrong else "")
          + (f" ({warned} warned of at export)" if warned else "")
          + f"; results in {args.out / 'results.json'}")
    return outcome.exit_code


if __name__ == "__main__":
    sys.exit(main())
