"""``python -m reproduction``: run every scenario, judge the claims, write the report.

    python -m reproduction [--scenarios scenarios] [--results results] [--out report] [--fmus fmus]
                           [--jobs N] [--sweep-samples N] [--sweep-seed S] [--sweep-jobs N]

``--sweep-samples N`` (make report: SWEEP_SAMPLES, default 20) adds the robustness
campaign of Case 2 on each vehicle (reproduction.campaign: Table 1 as printed and the physically
consistent one, N samples each); 0, the default here, leaves it out.  Its samples are held out:
``--sweep-seed`` defaults to each scenario's tuning seed + 1 and may not be the tuning's.
The controllers (the gains table, the campaign's runs) are those of the scenarios' registry
(``controllers.toml``).

Exit code 0 when the report was written (failing claims are reported, not fatal),
2 on bad input.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from pyharness.cli import DeprecatedAlias
from pyharness.errors import BAD_INPUT
from pyharness.registry import load_registry
from pyharness.scenario import load_scenario
from reproduction.claims import judge_all
from reproduction.figures import Drawing
from reproduction.gains import small_signal_gains
from reproduction.report import write_report
from reproduction.runs import run_all


def controller_names(scenarios: Path) -> list[str]:
    """The names (the classes' last names, e.g. ``PID``) of every controller of the scenarios'
    registries, in the registries' order."""
    names: dict[str, None] = {}
    for path in sorted(scenarios.glob("*.toml")):
        registry = load_scenario(path).controller.registry
        if registry is not None:
            names.update(dict.fromkeys(c.name for c in load_registry(registry).values()))
    return list(names)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m reproduction", description=__doc__.splitlines()[0])
    parser.add_argument("--scenarios", type=Path, default=Path("scenarios"))
    parser.add_argument("--results", type=Path, default=Path("results"))
    parser.add_argument("--out", type=Path, default=Path("report"))
    parser.add_argument("--fmus", type=Path, default=Path("fmus"))
    parser.add_argument("--jobs", type=int, help="runs at once (default: one per core)")
    parser.add_argument("--sweep-samples", type=int, default=0, help="Case 2 campaign samples per vehicle (0: none)")
    parser.add_argument("--sweep-seed", type=int, help="the campaign's seed (default: [tune] seed + 1; "
                        "never the tuning's own)")
    parser.add_argument("--sweep-jobs", type=int, help="workers of the campaign's local dask cluster "
                        "(default: one per core)")
    parser.add_argument("--sweep-workers", dest="sweep_jobs", type=int, action=DeprecatedAlias,
                        instead="--sweep-jobs")
    args = parser.parse_args(argv)
    try:
        drawing = Drawing(args.out)
        runs = run_all(args.scenarios, args.results, jobs=args.jobs, on_run=drawing.add)
    except BAD_INPUT as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    claims = judge_all(runs)
    figures = drawing.finish()
    gains = small_signal_gains({n: args.fmus / f"{n}.fmu" for n in controller_names(args.scenarios)})
    summary = {k: {"status": "completed" if r.ok else f"failed: {r.error}", "wall": r.metrics["wall_time_s"]}
               for k, r in runs.items()}
    sections = []
    if args.sweep_samples > 0:
        from reproduction.campaign import run_campaign

        try:
            section, more = run_campaign(args.scenarios, args.results, args.out, args.sweep_samples,
                                         args.sweep_seed, args.sweep_jobs)
        except BAD_INPUT as error:
            print(f"error: {error}", file=sys.stderr)
            return 2
        sections.append(section)
        figures += more
    path = write_report(args.out, claims, figures, gains, summary, sections)
    for c in claims:
        print(f"{c.id:>4} {c.kind} {'pass' if c.passed else 'FAIL'}  {c.measured}")
    print(f"{sum(c.passed for c in claims)}/{len(claims)} claims pass; report: {path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
