"""pyharness: a co-simulation master for FMI 2.0 FMUs, built on fmpy.

One module per concern (the system model it runs, and the ``.ssd``/``.ssp`` files, are
:mod:`sspsystem`'s, which the exporter shares; the harness does not import :mod:`fmuexport`):

* :mod:`pyharness.errors`    -- the exceptions, and the CLI's exit codes;
* :mod:`pyharness.scenario`  -- ``scenarios/*.toml`` as a typed object that rejects unknown keys;
* :mod:`pyharness.fmu`       -- one FMU instance with preallocated value-reference arrays;
* :mod:`pyharness.inputs`    -- an input file (``--inputs``): checked, and its values at any time;
* :mod:`pyharness.ordering`  -- the Gauss-Seidel order and the direct-feedthrough loop check;
* :mod:`pyharness.master`    -- the fixed-step masters (Gauss-Seidel, Jacobi), with rollback;
* :mod:`pyharness.results`   -- recording, the DataFrame, and ``results.csv``/``metrics.json``/``run.json``;
* :mod:`pyharness.runner`    -- a scenario in (every input checked), a streamed, written run out;
* :mod:`pyharness.isolate`   -- ``run --isolate``: the run in a child process, its death reported;
* :mod:`pyharness.sampling`  -- a scenario's ``[sweep]`` table, and the seeded sample table;
* :mod:`pyharness.sweep`     -- robustness campaigns on dask.distributed, resumable, Parquet and CSV;
* :mod:`pyharness.checks`    -- a scenario's ``[checks]``: declared pass/fail criteria of a run;
* :mod:`pyharness.compare`   -- results against a reference with csv-compare tolerance tubes;
* :mod:`pyharness.references` -- reference results of scenarios, decimated;
* :mod:`pyharness.junit`     -- JUnit XML reports;
* :mod:`pyharness.verdict`   -- a run's checks, comparison and report, and the exit code;
* :mod:`pyharness.cli`       -- ``python -m pyharness run|list|validate|plot|package|sweep|check|compare|reference``.
"""

__version__ = "0.1.0"

__all__ = ["__version__"]
