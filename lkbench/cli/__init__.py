"""The ``lkbench`` command line: one thin module per command group, each parsing its
arguments, calling the library and printing; no module here loops over cells, files
or episodes (``tests/test_architecture.py`` checks it).

Input errors (a bad scenario file, an unknown name) print one line per problem on
stderr and exit with code 2, never a traceback.
"""

from __future__ import annotations

import sys
from typing import Annotated

import typer

# typer >= 0.29 (pyproject's range) vendors click: its usage errors are these.
from typer._click.exceptions import NoArgsIsHelpError, UsageError

from lkbench.cli import bench, report, run, scenario, scr
from lkbench.cli.common import INPUT_ERROR, console

app = typer.Typer(
    name="lkbench",
    help="lkbench: a lane-keeping benchmark for deep RL on highway-env and SUMO "
    "tracks, seen through TORCS's SCR sensors.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def _version(value: bool) -> None:
    if value:
        from lkbench.core.version import __version__
        from lkbench.task.sensors import SENSOR_CONVENTION

        console.print(f"lkbench {__version__} (sensor convention {SENSOR_CONVENTION})")
        raise typer.Exit()


@app.callback()
def _root(
    version: Annotated[
        bool,
        typer.Option("--version", callback=_version, is_eager=True, help="Print the version."),
    ] = False,
) -> None:
    """lkbench: a lane-keeping benchmark for deep RL on highway-env and SUMO tracks, seen
    through TORCS's SCR sensors."""


scenario.register(app)
run.register(app)
scr.register(app)
bench.register(app)
report.register(app)


def main() -> None:
    """Console entry point: a usage error (an unknown option, a value out of range) is
    one line on stderr and exit code 2, as every other mistake of the user's."""
    try:
        code = app(prog_name="lkbench", standalone_mode=False)
    except NoArgsIsHelpError as err:  # a bare group: its help, as click prints it
        print(err.ctx.get_help() if err.ctx is not None else "", file=sys.stderr)
        sys.exit(INPUT_ERROR)
    except UsageError as err:
        command = err.ctx.command_path if err.ctx is not None else "lkbench"
        print(f"{command}: error: {err.format_message()}", file=sys.stderr)
        sys.exit(INPUT_ERROR)
    except typer.Abort:
        sys.exit(130)
    sys.exit(code if isinstance(code, int) else 0)


if __name__ == "__main__":
    main()
