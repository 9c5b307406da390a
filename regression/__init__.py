"""The Modelica Standard Library's examples against the Modelica Association's reference results.

``python -m regression`` (``make msl``) exports each example that has a reference with the
compiler's command line (``python -m fmuexport export``), simulates the FMU with fmpy in Model
Exchange and in Co-Simulation with the reference's settings, compares every compared signal
with its reference the way csv-compare does, and writes ``<out>/results.json`` and the table of
``docs/msl.md``.  The compiler is only ever called through its command line.

* :mod:`regression.references` -- the examples, their settings (``creation.txt``), signals, CSVs;
* :mod:`regression.tube`       -- csv-compare's tube and the comparison of a result with a reference;
* :mod:`regression.process`    -- child processes with a time limit;
* :mod:`regression.exporter`   -- one export, and what it came to (exported, refused, crashed, ...);
* :mod:`regression.simulate`   -- one simulation with fmpy, in a child process;
* :mod:`regression.example`    -- one example end to end;
* :mod:`regression.results`    -- its record and verdict, ``results.json``;
* :mod:`regression.report`     -- the table of ``docs/msl.md``;
* :mod:`regression.plot`       -- a plot of a failing signal (``-v``);
* :mod:`regression.run`        -- the run: selection, parallelism, incremental results;
* :mod:`regression.errors`     -- :class:`~regression.errors.RegressionError` and the exit codes.
"""

__all__: list[str] = []
