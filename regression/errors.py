"""The regression run's one exception, :class:`RegressionError`, and its exit codes.

Bad input (a directory that is not there, a malformed ``creation.txt``, an example that
``--only`` names and the references do not have) is a :class:`RegressionError` whose message
names the file or the pattern; ``python -m regression`` prints it and exits with
:data:`EXIT_BAD_INPUT` before any example runs.  What goes wrong in one example (a refusal, a
crash, a timeout, a failed simulation, a broken reference CSV) is not an exception: it is
recorded in that example's result, and the run goes on.
"""

from __future__ import annotations

__all__ = ["EXIT_BAD_INPUT", "EXIT_NOT_ALL_PASSED", "EXIT_OK", "EXIT_WRONG_ANSWER", "RegressionError"]

#: every selected example exported and lies in the tube on every compared signal
EXIT_OK = 0
#: bad input: nothing was run
EXIT_BAD_INPUT = 2
#: some example did not pass (refused, failed to export or to simulate, a signal missing), none
#: gave a wrong answer
EXIT_NOT_ALL_PASSED = 3
#: some example exported, simulated to its end and left the tube: a wrong answer
EXIT_WRONG_ANSWER = 4


class RegressionError(Exception):
    """Bad input to the regression run; the message names the file, directory or pattern."""
