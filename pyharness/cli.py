"""Command line of the harness.

    python -m pyharness run SCENARIO|SYSTEM.ssp|FMU.fmu --out DIR [--controller smc|pid|flc] [--variant NAME]
                            [--set key=value ...] [--inputs FILE.csv] [--timeout S] [--step-timeout S]
                            [--isolate] [--quiet]
                            [--compare REFERENCE_DIR] [--junit FILE]
    python -m pyharness compare RESULTS.csv REFERENCE.csv [--signals S ...] [--out DIR]
                                [--rtol R] [--atol A] [--time-tol T]
    python -m pyharness check SCENARIO|FMU.fmu... --out DIR [--compare REFERENCE_DIR] [--junit FILE]
                              [--set key=value ...] [--jobs N]
    python -m pyharness reference SCENARIO... --out DIR [--signals S ...] [--exclude RUN ...] [--jobs N]
    python -m pyharness list [--scenarios DIR] [--fmus DIR]
    python -m pyharness validate SCENARIO
    python -m pyharness plot DIR
    python -m pyharness package SCENARIO --out FILE.ssp
    python -m pyharness sweep SCENARIO --samples N --seed S --out DIR [--scheduler ADDRESS]
                              [--jobs N] [--set key=value ...] [--quiet]

Conventions shared with ``python -m fmuexport``, ``python -m reproduction`` and ``python -m
bench``: ``--jobs N`` is how many processes work at once (runs, or a local cluster's workers);
a list option takes its items space-separated (``--signals a b``); ``--scenarios`` is a
directory of scenario TOML files.  Old spellings (``--workers``) are accepted, with a note on
stderr, until the next release (:class:`DeprecatedAlias`).

Exit codes: 0 success, 2 bad input (file, key, FMU, variable, connection, value, --out),
3 the simulation started and failed or timed out (results up to the last good step are written),
4 the run completed and a declared check or the comparison with a reference failed,
130 / 143 the run was ended by SIGINT / SIGTERM (what it computed is written).
"""

from __future__ import annotations

import argparse
import logging
import signal
import sys
import time
from dataclasses import replace
from pathlib import Path

from pyharness.errors import (
    BAD_INPUT,
    EXIT_BAD_INPUT,
    EXIT_CHECKS_FAILED,
    EXIT_OK,
    EXIT_SIMULATION_FAILED,
    HarnessError,
    InputError,
    RunInterrupted,
    exit_code_of_signal,
)

__all__ = ["DeprecatedAlias", "main"]


class DeprecatedAlias(argparse.Action):
    """An option's old spelling: stores into the new option's ``dest`` and says, on stderr, what
    to write instead.  ``add_argument("--workers", dest="jobs", type=int, action=DeprecatedAlias,
    instead="--jobs")``; accepted for one release, hidden from ``--help``."""

    def __init__(self, option_strings, dest, instead: str, **kwargs) -> None:
        self.instead = instead
        kwargs["help"] = argparse.SUPPRESS
        super().__init__(option_strings, dest, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None) -> None:
        print(f"note: {option_string} is deprecated, write {self.instead} (the old spelling goes in the next "
              "release)", file=sys.stderr)
        setattr(namespace, self.dest, values)


def _on_terminal() -> bool:
    """Progress bars only for a person at a terminal, never in CI logs."""
    return sys.stdout.isatty() and sys.stderr.isatty()


class _Progress:
    """A progress bar on stderr, shown once a run has taken longer than a second (on a terminal)."""

    def __init__(self, quiet: bool) -> None:
        self.quiet = quiet or not _on_terminal()
        self.start = time.perf_counter()
        self.bar = None

    def __call__(self, done: int, total: int) -> None:
        if self.quiet:
            return
        if self.bar is None:
            if time.perf_counter() - self.start < 1.0:
                return
            from tqdm import tqdm

            self.bar = tqdm(total=total, unit="step", unit_scale=True, file=sys.stderr,
                            mininterval=0.5, leave=False)
        self.bar.update(done - self.bar.n)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def _run(args) -> int:
    from pyharness.runner import run_scenario
    from pyharness.scenario import load_scenario

    scenario = load_scenario(args.scenario)
    if args.variant:
        scenario = scenario.variant(args.variant)
    overrides = list(args.set or [])
    if args.controller:
        overrides.append(f'controller.choice="{args.controller}"')
    if args.timeout is not None:
        overrides.append(f"run.timeout_s={args.timeout!r}")
    if getattr(args, "step_timeout", None) is not None:
        overrides.append(f"run.step_timeout_s={args.step_timeout!r}")
    scenario = replace(scenario.with_overrides(overrides), strict=args.strict)
    if args.inputs is not None:  # --inputs FILE.csv, over the scenario's [inputs] file
        scenario = replace(scenario, inputs=args.inputs.resolve())
    if args.isolate and not args.isolated_child:
        from pyharness.isolate import run_isolated

        return run_isolated([a for a in args.argv if a != "--isolate"], scenario, args.out)
    if args.compare:
        from pyharness.verdict import reference_for

        reference_for(args.compare, scenario)  # a wrong directory is bad input, before the run
    progress = _Progress(args.quiet)
    try:
        result = run_scenario(scenario, args.out, progress, hard_timeout=True, shared=args.isolated_child,
                              handle_signals=True)
    finally:
        progress.close()
    errors = result.metrics.get("errors", {})
    if not args.quiet:
        terminated = result.info.get("terminated")
        status = result.status + (f" ({terminated['message']})" if terminated else "")
        print(f"{scenario.name}: {status} ({len(result.frame)} rows, "
              f"{result.metrics['wall_time_s']:.2f} s wall) -> {args.out}")
        for name, e in errors.items():
            if e["rms"] is None:
                print(f"  {name}: not measured (no recorded time at or after t = {e['start']:g})")
            else:
                print(f"  {name}: rms {e['rms']:.4g}, max |e| {e['max_abs']:.4g}")
        for w in result.info.get("warnings", []):
            print(f"  warning: {w}")
    from pyharness.verdict import judge_run

    verdict = judge_run(scenario, result, args.out, args.variant, args.compare, args.junit,
                        log=(lambda _: None) if args.quiet else print)
    if verdict == EXIT_CHECKS_FAILED:
        print(f"error: {scenario.name}: checks failed (see above and {args.out}/checks.json)", file=sys.stderr)
    if not result.ok:
        print(f"{'error' if result.signal is None else 'stopped'}: {result.error}", file=sys.stderr)
        if len(result.frame) > 0:
            print(f"results up to t = {result.frame['time'].iloc[-1]:.16g} written to {args.out}",
                  file=sys.stderr)
        else:
            print(f"the run failed during initialisation, before its first row; run.json in {args.out} "
                  "says why", file=sys.stderr)
        if result.signal is not None:
            return exit_code_of_signal(result.signal)
        return EXIT_SIMULATION_FAILED
    return verdict


def _compare(args) -> int:
    from pyharness.compare import Tolerance, compare_files

    tolerance = Tolerance(args.rtol, args.atol, args.time_tol)
    verdict = compare_files(args.results, args.reference, args.out, args.signals, tolerance)
    for s in verdict.signals:
        print(f"  {'PASS' if s.passed else 'FAIL':<7} {s.signal}: {s.summary()}  ({s.seconds * 1e3:.1f} ms)"
              + (f" -> {s.plot}" if s.plot else ""))
    out = args.out or args.results.parent / "compare"
    print(f"{'pass' if verdict.passed else 'FAIL'}: {len(verdict.signals) - len(verdict.failed)} of "
          f"{len(verdict.signals)} signals inside the tube -> {out}/compare.json")
    return EXIT_OK if verdict.passed else EXIT_CHECKS_FAILED


def _check(args) -> int:
    from pyharness.verdict import check_scenarios

    return check_scenarios(args.scenarios, args.out, args.compare, args.junit, list(args.set or []),
                           workers=args.jobs)


def _reference(args) -> int:
    from pyharness.references import write_references

    write_references(args.scenarios, args.out, args.signals, args.exclude or [], args.jobs)
    return EXIT_OK


def _validate(args) -> int:
    from pyharness.runner import prepare
    from pyharness.scenario import load_scenario

    scenario = replace(load_scenario(args.scenario), strict=args.strict)
    if args.inputs is not None:
        scenario = replace(scenario, inputs=args.inputs.resolve())
    prepared = prepare(scenario)
    try:
        for name in scenario.variants:  # each variant as it would run: its controller, its values
            prepare(scenario.variant(name)).close()
        print(f"{args.scenario}: ok: {len(prepared.fmus)} components, "
              f"{len(prepared.system.connections)} connections, order {' -> '.join(prepared.ordering.order)}"
              + (f"; variants {', '.join(scenario.variants)} ok" if scenario.variants else ""))
        run = prepared.scenario.run
        sources = ", ".join(f"{key} from {value['from']}" for key, value in prepared.experiment.items()
                            if value["from"] not in ("scenario", "default") and value["value"] is not None)
        print(f"  experiment: {run.start_time:g} to {run.stop_time:g} s at {run.step:g} s, {run.algorithm}"
              + (f" ({sources})" if sources else ""))
        for w in prepared.warnings:
            print(f"  warning: {w}")
    finally:
        prepared.close()
    if prepared.scenario.sweep is not None:
        from pyharness.sweep import check_sweep, runs_of

        check_sweep(prepared.scenario)
        spec = prepared.scenario.sweep
        print(f"  [sweep]: {len(spec.parameters)} parameters in groups "
              + ", ".join(f"{g.name} (p = {g.probability:g})" for g in spec.groups)
              + "; runs " + ", ".join(label for label, _ in runs_of(prepared.scenario)))
    return EXIT_OK


def _list(args) -> int:
    from fmpy import read_model_description

    from pyharness.scenario import load_scenario

    print("scenarios:")
    for path in sorted(Path(args.scenarios).glob("*.toml")):
        try:
            s = load_scenario(path)
            print(f"  {path.stem:<28} {s.description}")
        except BAD_INPUT as error:
            print(f"  {path.stem:<28} (invalid: {error})")
    print("FMUs:")
    for path in sorted(Path(args.fmus).glob("*.fmu")):
        try:
            md = read_model_description(str(path), validate=False)
        except Exception as error:  # noqa: BLE001 - an unreadable FMU is listed as such
            print(f"  {path.name:<28} (unreadable: {error})")
            continue
        interfaces = "/".join(n for n, i in (("CS", md.coSimulation), ("ME", md.modelExchange),
                                             ("SE", md.scheduledExecution)) if i)
        print(f"  {path.name:<28} {md.modelName} ({md.description}) [FMI {md.fmiVersion} {interfaces}]")
        # Enumerations are recorded as their integers: their items, so a column can be read
        enumerations: dict[str, list[str]] = {}
        for v in md.modelVariables:
            if v.type == "Enumeration" and v.declaredType is not None:
                enumerations.setdefault(v.declaredType.name, []).append(v.name)
        for t in md.typeDefinitions:
            if t.name in enumerations:
                items = ", ".join(f"{i.value} = {i.name!r}" for i in t.items)
                print(f"    enumeration {t.name}: {items} ({', '.join(enumerations[t.name])})")
    return EXIT_OK


def _plot(args) -> int:
    from pyharness.plot import plot_run

    for path in plot_run(Path(args.directory)):
        print(path)
    return EXIT_OK


def _package(args) -> int:
    from pyharness.package import package_scenario
    from pyharness.scenario import load_scenario

    scenario = replace(load_scenario(args.scenario).with_overrides(list(args.set or [])), strict=args.strict)
    print(package_scenario(scenario, args.out, args.fmus))
    return EXIT_OK


def _sweep(args) -> int:
    from pyharness.scenario import load_scenario
    from pyharness.sweep import sweep

    overrides = list(args.set or [])
    if args.timeout is not None:
        overrides.append(f"run.timeout_s={args.timeout!r}")
    scenario = replace(load_scenario(args.scenario).with_overrides(overrides), strict=args.strict)
    try:
        frame = sweep(scenario, args.samples, args.seed, args.out, scheduler=args.scheduler,
                      workers=args.jobs, overrides=overrides, progress=not args.quiet and _on_terminal(),
                      log=(lambda _: None) if args.quiet else print, isolate=args.isolate)
    except KeyboardInterrupt:
        print(f"interrupted: finished runs are kept in {args.out}/rows; the same command resumes",
              file=sys.stderr)
        return 130
    failed = frame[~frame["ok"].astype(bool)]
    if not args.quiet:
        print(f"{scenario.name}: {len(frame)} runs ({frame['sample'].nunique()} samples x "
              f"{frame['run'].nunique()} runs), {len(failed)} not completed -> {args.out}/results.parquet")
        for row in failed.head(5).itertuples():
            print(f"  sample {row.sample} {row.run}: {row.status}: {row.error}")
    return EXIT_OK


def _tune(args) -> int:
    import json

    from pyharness.scenario import load_scenario
    from pyharness.tune import evaluate, tune

    scenario = load_scenario(args.scenario)
    if args.evaluate:
        if args.samples is None:
            raise InputError("tune --evaluate: --samples is required")
        out = evaluate(scenario, args.controller, args.samples, args.seed, args.set, args.scheduler, args.jobs)
        print(json.dumps(out))
        return EXIT_OK
    if args.set:
        raise InputError("tune: --set goes with --evaluate (a search starts from the scenario's values)")
    if args.out is None:
        raise InputError("tune: --out DIR is required (it holds evaluations.jsonl and tuned.json)")
    try:
        result = tune(scenario, args.controller, args.samples, args.seed, args.budget, args.out,
                      args.scheduler, args.jobs, log=(lambda _: None) if args.quiet else print)
    except KeyboardInterrupt:
        print(f"interrupted: the evaluations are kept in {args.out}; the same command resumes", file=sys.stderr)
        return 130
    print(json.dumps({k: result[k] for k in ("controller", "cost", "start_cost", "parameters", "evaluations",
                                             "wall_time_s")}))
    return EXIT_OK


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m pyharness", description="HexLow co-simulation harness")
    sub = parser.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="run a scenario")
    r.add_argument("scenario", type=Path)
    r.add_argument("--out", type=Path, required=True, help="directory for results.csv, metrics.json, run.json")
    r.add_argument("--controller", help="the controller in the controller slot (e.g. smc, pid, flc)")
    r.add_argument("--variant", help="a variant declared in the scenario's [variants]")
    r.add_argument("--set", action="append", metavar="KEY=VALUE",
                   help="override run.*, controller.choice, or a parameter component.variable")
    r.add_argument("--timeout", type=float, metavar="S",
                   help="end the run as failed (exit 3) after S seconds of wall time (run.timeout_s)")
    r.add_argument("--step-timeout", type=float, metavar="S",
                   help="end the run as failed (exit 3) when one FMU's step has not returned after S seconds "
                        "(run.step_timeout_s)")
    r.add_argument("--isolate", action="store_true",
                   help="run in a child process: an FMU that crashes, aborts or exits is a failed run "
                        "(exit 3) naming it and the time, with the rows before it")
    r.add_argument("--strict", action="store_true",
                   help="an FMU that fails fmpy's validation, or two FMUs with one GUID, are errors (exit 2)")
    r.add_argument("--inputs", type=Path, metavar="FILE.csv",
                   help="input values over time: a time column, one column per input (the layout of the "
                        "Reference FMUs' <Name>_in.csv and fmpy's); over the scenario's [inputs] file")
    r.add_argument("--isolated-child", type=Path, help=argparse.SUPPRESS)
    r.add_argument("--quiet", action="store_true", help="no progress bar and no summary")
    r.add_argument("--compare", type=Path, metavar="REFERENCE_DIR",
                   help="compare results.csv with REFERENCE_DIR/<run>.csv.gz (make references)")
    r.add_argument("--junit", type=Path, metavar="FILE", help="write the checks as JUnit XML")
    c = sub.add_parser("compare", help="compare results with a reference: tolerance tubes (csv-compare)")
    c.add_argument("results", type=Path)
    c.add_argument("reference", type=Path)
    c.add_argument("--signals", nargs="+", metavar="S", help="names or glob patterns (default: the reference's)")
    c.add_argument("--out", type=Path, help="directory for compare.json and plots (default: compare/ beside RESULTS)")
    c.add_argument("--rtol", type=float, default=2e-3, help="tube half-height relative to the signal's range")
    c.add_argument("--atol", type=float, default=1e-9, help="tube half-height added [signal's unit]")
    c.add_argument("--time-tol", type=float, help="tube half-width in time [s] (default: 2 recording steps)")
    h = sub.add_parser("check", help="run scenarios and every variant, judge checks and references (CI); "
                                      "an FMU.fmu against its FMU_in.csv and FMU_ref.csv")
    h.add_argument("scenarios", type=Path, nargs="+", help="scenario files, and FMUs with their cross-check files")
    h.add_argument("--out", type=Path, required=True, help="one directory per run: DIR/<run>/")
    h.add_argument("--compare", type=Path, metavar="REFERENCE_DIR", help="compare each run with its reference")
    h.add_argument("--junit", type=Path, metavar="FILE", help="one JUnit XML file, a test suite per run")
    h.add_argument("--set", action="append", metavar="KEY=VALUE", help="override, in every run")
    h.add_argument("--jobs", type=int, help="runs at a time (default: one per core)")
    h.add_argument("--workers", dest="jobs", type=int, action=DeprecatedAlias, instead="--jobs")
    f = sub.add_parser("reference", help="write reference results of scenarios and their variants")
    f.add_argument("scenarios", type=Path, nargs="+")
    f.add_argument("--out", type=Path, required=True)
    f.add_argument("--signals", nargs="+", metavar="S", help="default: those [metrics.errors] and [checks] read")
    f.add_argument("--exclude", nargs="+", metavar="RUN", help="run names (glob patterns) to leave out")
    f.add_argument("--jobs", type=int, help="runs at a time (default: one per core)")
    f.add_argument("--workers", dest="jobs", type=int, action=DeprecatedAlias, instead="--jobs")
    v = sub.add_parser("validate", help="check a scenario's wiring, units and names without running")
    v.add_argument("scenario", type=Path)
    v.add_argument("--strict", action="store_true",
                   help="an FMU that fails fmpy's validation, or two FMUs with one GUID, are errors (exit 2)")
    v.add_argument("--inputs", type=Path, metavar="FILE.csv", help="an input file to check with the scenario")
    ls = sub.add_parser("list", help="list scenarios and FMUs")
    ls.add_argument("--scenarios", default="scenarios")
    ls.add_argument("--fmus", default="fmus")
    p = sub.add_parser("plot", help="plot a run directory's results.csv")
    p.add_argument("directory", type=Path)
    k = sub.add_parser("package", help="write a scenario as an SSP 1.0 package (.ssp)")
    k.add_argument("scenario", type=Path)
    k.add_argument("--out", type=Path, required=True)
    k.add_argument("--fmus", type=Path, metavar="DIR",
                   help="take every FMU from DIR, by file name (fmus/fmi3: the FMI 3.0 builds)")
    k.add_argument("--set", action="append", metavar="KEY=VALUE")
    k.add_argument("--strict", action="store_true",
                   help="an FMU that fails fmpy's validation, or two FMUs with one GUID, are errors (exit 2)")
    w = sub.add_parser("sweep", help="a robustness campaign: the scenario's [sweep] samples, every controller")
    w.add_argument("scenario", type=Path)
    w.add_argument("--samples", type=int, required=True, help="number of samples (each run with every controller)")
    w.add_argument("--seed", type=int, required=True, help="the sample table is a function of seed and index")
    w.add_argument("--out", type=Path, required=True, help="campaign directory (resumed if it holds one)")
    w.add_argument("--scheduler", help="address of a running dask scheduler (default: a local cluster)")
    w.add_argument("--jobs", type=int, help="workers of the local cluster (default: one per core)")
    w.add_argument("--workers", dest="jobs", type=int, action=DeprecatedAlias, instead="--jobs")
    w.add_argument("--set", action="append", metavar="KEY=VALUE", help="override run.* or a parameter")
    w.add_argument("--timeout", type=float, metavar="S",
                   help="each run ends as a failed row after S seconds of wall time (run.timeout_s)")
    w.add_argument("--isolate", action="store_true",
                   help="each run in its own process: a crashing or hung FMU is a failed row")
    w.add_argument("--quiet", action="store_true", help="no progress bar and no summary")
    w.add_argument("--strict", action="store_true",
                   help="an FMU that fails fmpy's validation, or two FMUs with one GUID, are errors (exit 2)")
    u = sub.add_parser("tune", help="tune a controller's [tune] parameters on sampled disturbances (or --evaluate)")
    u.add_argument("scenario", type=Path)
    u.add_argument("--controller", required=True, help="the controller to tune (a label of controllers.toml)")
    u.add_argument("--samples", type=int, help="disturbance samples per evaluation (default: [tune].samples)")
    u.add_argument("--seed", type=int, help="seed of the samples (default: [tune].seed, else 0; the report's "
                   "claims use another one)")
    u.add_argument("--budget", type=int, help="evaluations of the cost (default: [tune].budget)")
    u.add_argument("--out", type=Path, help="directory: evaluations.jsonl (resumed) and tuned.json")
    u.add_argument("--evaluate", action="store_true", help="print the cost of the current values as JSON")
    u.add_argument("--set", action="append", metavar="KEY=VALUE", help="with --evaluate: a parameter value")
    u.add_argument("--scheduler", help="address of a running dask scheduler (default: a local cluster)")
    u.add_argument("--jobs", type=int, help="local cluster workers (default: one per core; 0: in this process)")
    u.add_argument("--workers", dest="jobs", type=int, action=DeprecatedAlias, instead="--jobs")
    u.add_argument("--quiet", action="store_true", help="no line per evaluation")
    argv = sys.argv[1:] if argv is None else list(argv)
    args = parser.parse_args(argv)
    args.argv = argv
    logging.basicConfig(format="%(name)s: %(message)s",
                        level=logging.ERROR if getattr(args, "quiet", False) else logging.WARNING)
    handler = {"run": _run, "validate": _validate, "list": _list, "plot": _plot,
               "package": _package, "sweep": _sweep, "tune": _tune,
               "compare": _compare, "check": _check, "reference": _reference}[args.command]
    try:
        return handler(args)
    except BAD_INPUT as error:
        print(f"error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except RunInterrupted as interruption:
        print(f"stopped: {interruption}", file=sys.stderr)
        return exit_code_of_signal(interruption.signum)
    except KeyboardInterrupt:  # a second SIGINT, or one outside a run: what was computed is written
        print("stopped: interrupted by SIGINT", file=sys.stderr)
        return exit_code_of_signal(signal.SIGINT)
    except HarnessError as error:  # a run that started and failed outside a run's own result
        print(f"error: {error}", file=sys.stderr)
        return EXIT_SIMULATION_FAILED
    except OSError as error:  # the results could not be written (a full disk): run.json says running
        print(f"error: cannot write the results: {error}", file=sys.stderr)
        return EXIT_SIMULATION_FAILED
