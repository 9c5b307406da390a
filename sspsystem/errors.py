"""The error of the system model: :class:`SSPError`."""

from __future__ import annotations

__all__ = ["SSPError"]


class SSPError(Exception):
    """A system description, package, parameter set, unit or connection that is wrong: bad input.

    The message names the file and the element or key at fault.  Raised by :mod:`sspsystem.ssp`
    and :mod:`sspsystem.system`; the harness treats it as it treats its own
    :class:`pyharness.errors.InputError` (``pyharness.errors.BAD_INPUT``: exit code 2)."""
