"""The HexLow benchmark suite: ``make bench`` (``python -m bench``).

One module per measurement concern:

=============== ======================================================================
``common``      paper scenarios and their monolithic examples, medians, machine
``harness``     one harness run: wall, time inside the FMUs, master overhead
``libcosim``    the same scenario as an ``.ssp`` in OSP libcosim
``floor``       the monolithic example FMU alone (the compute floor)
``trivial``     a two-integrator system: the master's own per-step cost
``closed_loop`` the paper scenarios, all of the above in the same repetitions
``build``       FMU build time per FMU, and build + ``make report`` from a clean clone
``memory``      peak memory of a 600 000-step run recording every signal
``sweep``       a robustness campaign on 1 and 2 local dask workers: the speed-up
``targets``     the issue's targets judged, and the printed table
``run``         the command line; writes ``bench/results.json``
=============== ======================================================================
"""
