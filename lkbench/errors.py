"""lkbench's one type for a mistake in what a user gave it.

The command line prints an InputError as one line and exits with code 2; any other
exception is lkbench's own failure (or a library's) and keeps its traceback, exit 1.
InputError is a ValueError, so Python callers may catch either.
"""


class InputError(ValueError):
    """A bad name, value, file or option supplied by the user."""


def require_display(what: str) -> None:
    """Fail at once, in one line, when ``what`` needs a display and there is none
    (a GUI started without one retries for a minute and dies with a traceback)."""
    import os

    if not os.environ.get("DISPLAY") and not os.environ.get("WAYLAND_DISPLAY"):
        raise InputError(
            f"{what} needs a display and there is none (DISPLAY is not set); run without "
            "it, or under a virtual display: xvfb-run -a lkbench ..."
        )
