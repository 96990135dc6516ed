"""lkbench's one type for a mistake in what a user gave it.

The command line prints an InputError as one line and exits with code 2; any other
exception is lkbench's own failure (or a library's) and keeps its traceback, exit 1.
InputError is a ValueError, so Python callers may catch either.
"""


class InputError(ValueError):
    """A bad name, value, file or option supplied by the user."""
