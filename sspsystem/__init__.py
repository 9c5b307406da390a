"""sspsystem: the SSP system model that the exporter and the harness share.

Neither :mod:`fmuexport` nor :mod:`pyharness` imports the other; both import this:

* :mod:`sspsystem.system` -- the system (components, connectors, connections) and its checks
  against the FMUs' model descriptions;
* :mod:`sspsystem.ssp`    -- SSP 1.0 System Structure Descriptions (``.ssd``), parameter sets
  (``.ssv``) and packages (``.ssp``), read and written;
* :mod:`sspsystem.units`  -- units as SI base-unit exponents and a factor (``ssd:Units``,
  ``modelDescription.xml``'s ``UnitDefinitions``);
* :mod:`sspsystem.files`  -- atomic writes;
* :mod:`sspsystem.errors` -- :class:`~sspsystem.errors.SSPError`, the one error they raise.
"""

__all__: list[str] = []
