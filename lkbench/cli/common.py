"""What every command shares: the app, the consoles, option types, the one rule for
turning a user's mistake into a line on stderr and exit code 2, and progress bars."""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import Annotated, Any, NoReturn

import typer
from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

from lkbench.core.errors import InputError, ProblemsError
from lkbench.task.termination import TERMINATIONS

#: Printed to a file or a pipe, a table keeps its full width (rich would cut it at 80
#: columns: "out-of..." rows that cannot be told apart); on a terminal, the terminal's.
LOG_WIDTH = 250
console = Console(width=None if sys.stdout.isatty() else LOG_WIDTH)
errors = Console(stderr=True, width=None if sys.stderr.isatty() else LOG_WIDTH)

INPUT_ERROR = 2
#: Where a user's own runs go by default: apart from the project's published records
#: (results/, leaderboards/), so that they never mix.
RUNS_RESULTS = "runs/results"
RUNS_LEADERBOARDS = "runs/leaderboards"

TerminationOption = Annotated[
    str, typer.Option(help=f"Termination scheme: {', '.join(TERMINATIONS)}.")
]
NoisyOption = Annotated[bool, typer.Option(help="SCR sensor noise (track 10%, opponents 2%).")]
ScenarioArg = Annotated[
    str,
    typer.Argument(help="A bundled scenario's name (see `lkbench scenarios`) or a scenario file."),
]
ResultsOption = Annotated[str, typer.Option(help="Results directory of lkbench bench.")]


@contextmanager
def user_errors() -> Iterator[None]:
    """Turn the user's mistakes (InputError) into one line each on stderr, exit code 2;
    anything else is lkbench's own failure and keeps its traceback (exit 1)."""
    try:
        yield
    except ProblemsError as err:
        print_problems(err.problems)
        raise typer.Exit(INPUT_ERROR) from None
    except InputError as err:
        fail(f"error: {err}")


def print_problems(problems) -> None:
    for problem in problems:
        print(problem, file=sys.stderr)


def fail(message: str, code: int = INPUT_ERROR) -> NoReturn:
    """Print one line on stderr and exit with ``code``."""
    print(message, file=sys.stderr)
    raise typer.Exit(code) from None


@contextmanager
def step_bar(description: str, total: int) -> Iterator[Callable[[int, Any], None]]:
    """A progress bar of episode steps with the laps so far; yields the ``on_step``
    hook that advances it (``evaluate``'s and ``run_episode``'s)."""
    with progress("laps {task.fields[laps]}") as bar:
        task = bar.add_task(description, total=total, laps=0)
        yield lambda _step, state: bar.update(task, advance=1, laps=state.laps)


GripOption = Annotated[
    str | None,
    typer.Option(
        help="Tyre grip (mu) of every episode, or LO:HI to draw each episode's from that "
        "band (e.g. 0.8:1.0 to train, 0.6:0.7 to evaluate on a held-out band; default: "
        "the scenario's). A run the fast path trained is evaluated on it, bands too."
    ),
]


NoiseOption = Annotated[
    str | None,
    typer.Option(
        help="SCR's sensor noise times a factor, or LO:HI to draw each episode's factor "
        "from that band (1: SCR's -noisy; e.g. 0:1 to train, 1.5:2 to evaluate on a "
        "held-out band; default: the scenario's sensors). The reference path only."
    ),
]


def parse_band(text: str | None, option: str = "--grip") -> tuple[float, float] | None:
    """``0.8:1.0`` -> (0.8, 1.0), ``0.7`` -> (0.7, 0.7), None -> None; InputError
    naming the option otherwise (the range is the env's to check)."""
    if text is None:
        return None
    lo, colon, hi = text.partition(":")
    try:
        return float(lo), float(hi if colon else lo)
    except ValueError:
        raise InputError(f"{option} {text}: a number, or LO:HI (e.g. 0.8:1.0)") from None


def duration(seconds: float) -> str:
    if seconds < 90:
        return f"{seconds:.0f} s"
    minutes = seconds / 60
    return f"{minutes:.0f} min" if minutes < 90 else f"{minutes / 60:.1f} h"


def progress(fields: str = "laps {task.fields[laps]}") -> Progress:
    """A progress bar on stderr; ``fields`` shows the task's extra fields."""
    return Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn(fields),
        TimeElapsedColumn(),
        TimeRemainingColumn(),
        console=errors,
        transient=True,
    )
