"""``lkbench scenarios`` and ``lkbench scenario validate|show|render``."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table

from lkbench.cli.common import INPUT_ERROR, ScenarioArg, console, print_problems, user_errors


def list_scenarios() -> None:
    """List the bundled scenarios: name, backend, lap length, lanes, opponents."""
    from lkbench.core.version import ENV_VERSION
    from lkbench.scenario.summary import BUNDLED_COLUMNS, bundled_rows

    table = Table(
        title="bundled scenarios", caption=f"gymnasium id: lkbench/<CamelCaseName>-v{ENV_VERSION}"
    )
    for col in BUNDLED_COLUMNS[:2]:
        table.add_column(col, no_wrap=True)
    for col in BUNDLED_COLUMNS[2:]:
        table.add_column(col, justify="right")
    with user_errors():
        rows = bundled_rows()
    for row in rows:
        table.add_row(*row)
    console.print(table)


def scenario_validate(
    files: Annotated[list[str], typer.Argument(help="Scenario files (or bundled names).")],
) -> None:
    """Check scenario files against the schema and for meaning; list every problem.

    Exit code 0 when every file is valid, 2 otherwise; each problem is one line
    FILE:LINE: message on stderr.
    """
    from lkbench.scenario.summary import validate_files

    results = validate_files(files)
    for result in results:
        if result.scenario is None:
            print_problems(result.problems)
        else:
            sc = result.scenario
            console.print(f"{sc.source}: valid ({sc.name}, backend {sc.backend})", soft_wrap=True)
    if any(result.scenario is None for result in results):
        raise typer.Exit(INPUT_ERROR)


def scenario_show(scenario: ScenarioArg) -> None:
    """Print a scenario's summary: length, curvature, curves, lanes, opponents, episode."""
    from lkbench.scenario import load
    from lkbench.scenario.summary import describe

    with user_errors():
        sc = load(scenario)
        rows = describe(sc)
    table = Table(title=f"{sc.name} ({sc.source})", show_header=False)
    table.add_column("what")
    table.add_column("value")
    for what, value in rows:
        table.add_row(what, value)
    console.print(table)


def scenario_render(
    scenario: ScenarioArg,
    out: Annotated[str, typer.Option("--out", "-o", help="PNG file to write.")] = "track.png",
    seed: Annotated[int, typer.Option(help="Seed of the opponents' start positions.")] = 0,
) -> None:
    """Draw a top view of the track: lanes, start line and direction, straight/curve
    labels of the axis, and the start positions of the ego and the opponents."""
    from lkbench.core.paths import ensure_writable
    from lkbench.scenario import load
    from lkbench.scenario.render import render_scenario

    with user_errors():
        sc = load(scenario)
        ensure_writable(Path(out))
        path = render_scenario(sc, out, seed=seed)
    console.print(f"wrote {path}")


def scenario_close(
    file: Annotated[str, typer.Argument(help="A scenario file with a <segments> track.")],
    out: Annotated[
        str | None, typer.Option("-o", "--out", help="Write the closed scenario here.")
    ] = None,
) -> None:
    """Append the straight or arc that closes a nearly closed segment track (in place,
    or to --out), or say why one segment cannot; the closed file is validated."""
    from lkbench.scenario.closing import close_file

    with user_errors():
        target, segment = close_file(Path(file), Path(out) if out else None)
    console.print(f"{target}: closed by {segment}", soft_wrap=True)


def scenario_generate(
    seed: Annotated[int, typer.Option(min=0, help="The track's seed (same seed, same file).")],
    difficulty: Annotated[
        str, typer.Option(help="easy, medium or hard (radius, curve and straight bands).")
    ] = "medium",
    out: Annotated[
        str | None,
        typer.Option("-o", "--out", help="File to write (default: gen-DIFFICULTY-SEED.xml)."),
    ] = None,
    backend: Annotated[str, typer.Option(help="highway or sumo.")] = "highway",
    opponents: Annotated[int, typer.Option(min=0, help="IDM opponents on the track.")] = 0,
    lap_times: Annotated[
        bool,
        typer.Option(help="Drive the scripted drivers on it and write their lap times."),
    ] = True,
) -> None:
    """Write a procedurally generated, closed, validated segment track (docs/scenarios.md):
    deterministic in --seed and --difficulty, its measured difficulty in its description."""
    from lkbench.core.paths import check_creatable
    from lkbench.run.evaluation import with_lap_times
    from lkbench.scenario import save
    from lkbench.scenario.generate import generate

    with user_errors():
        scenario = generate(seed, difficulty, backend, opponents)
        if lap_times:
            scenario = with_lap_times(scenario)
        target = Path(out or f"{scenario.name}.xml")
        check_creatable(target)
        save(scenario, target)
    console.print(f"{target}: {scenario.description}", soft_wrap=True)


def register(app: typer.Typer) -> None:
    app.command("scenarios")(list_scenarios)
    group = typer.Typer(help="Scenario files: validate, summarise, render.", no_args_is_help=True)
    group.command("validate")(scenario_validate)
    group.command("show")(scenario_show)
    group.command("render")(scenario_render)
    group.command("close")(scenario_close)
    group.command("generate")(scenario_generate)
    app.add_typer(group, name="scenario")
