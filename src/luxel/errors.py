"""The one exception type luxel raises for bad input.

A `LuxelError` carries a one-line message that says what was wrong and where
(argument, array, index). The CLI prints it without a traceback.
"""


class LuxelError(ValueError):
    """Bad input to luxel: the message is one line naming what, where and why."""
