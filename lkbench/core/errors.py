"""lkbench's types for a mistake in what a user gave it.

The command line prints an InputError as one line and exits with code 2; any other
exception is lkbench's own failure (or a library's) and keeps its traceback, exit 1.
InputError is a ValueError, so Python callers may catch either. A file with several
problems (a scenario, a suite) raises one :class:`ProblemsError` listing them all,
each ``FILE:LINE: message``.
"""

from __future__ import annotations

from dataclasses import dataclass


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


@dataclass(frozen=True)
class Problem:
    """One thing wrong with an input file, located by line (0 when unknown)."""

    file: str
    line: int
    message: str

    def __str__(self) -> str:
        where = f"{self.file}:{self.line}" if self.line else self.file
        return f"{where}: {self.message}"


class ProblemsError(InputError):
    """An input file that cannot be used; ``problems`` are its FILE:LINE lines and
    ``str()`` is one line a problem (the CLI prints them and exits 2)."""

    def __init__(self, problems: list[Problem]) -> None:
        self.problems = problems
        super().__init__("\n".join(str(p) for p in problems))


class ScenarioError(ProblemsError):
    """A scenario file (or name) that cannot be used."""
