"""The paper reproduced: fresh runs of every scenario, the claims C1-C23 judged, a report.

* :mod:`reproduction.runs`    -- which runs (every scenario, every declared variant, the macro-step
  sweep), run through the harness into ``results/``;
* :mod:`reproduction.signals` -- the measurements the claims share (windows, peaks, settling, RMS);
* :mod:`reproduction.events`  -- each run's own events (reference changes, ALCGP, ATCGP): the windows;
* :mod:`reproduction.measures` -- the measurements of one run the claims and the rows share;
* :mod:`reproduction.run_metrics` -- what the claims measure on one run: a campaign's row;
* :mod:`reproduction.orderings` -- Case 2's ordering claims, each one rule over the rows;
* :mod:`reproduction.claims`  -- each claim's metric, computed from the runs, and its pass rule;
* :mod:`reproduction.campaign` -- the Case 2 campaign on held-out samples: shares, Wilson
  intervals, holds / does not hold / depends;
* :mod:`reproduction.one_knob` -- issue 15's one-knob check of the shipped gains;
* :mod:`reproduction.gains`   -- the controllers' small-signal gains, measured on their FMUs;
* :mod:`reproduction.figures` -- the analogues of the paper's figures, as PNG;
* :mod:`reproduction.report`  -- ``report/index.html`` (self-contained) and ``report/claims.json``.
"""

__all__: list[str] = []
