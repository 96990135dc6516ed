"""``lkbench suites`` and ``lkbench bench``: benchmark suites, resumable cell by cell."""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Annotated

import typer
from rich.markup import escape
from rich.table import Table

from lkbench.cli.common import RUNS_RESULTS, console, duration, errors, fail, user_errors


def list_suites(
    all_suites: Annotated[
        bool,
        typer.Option("--all", help="Also the tuning suites of experiments/ (a clone's)."),
    ] = False,
) -> None:
    """List the bundled benchmark suites: cells, seeds and estimated time."""
    from lkbench.bench.session import catalogue

    workers = os.cpu_count() or 1
    with user_errors():
        rows = catalogue(workers, include_experiments=all_suites)
    table = Table(title="bundled suites", caption=f"estimates on {workers} workers")
    for column in ("suite", "cells", "estimate", "what"):
        table.add_column(column)
    for row in rows:
        suite = row.suite
        table.add_row(
            row.name,
            str(row.cells),
            duration(row.estimate_s),
            f"{suite.description}\n[dim]{', '.join(suite.algorithms)} | "
            f"{', '.join(suite.scenarios)} | seeds {', '.join(map(str, suite.seeds))}[/dim]",
        )
    console.print(table)


def bench(
    suite: Annotated[
        str, typer.Option(help="A bundled suite (see `lkbench suites`) or a suite file.")
    ] = "quick",
    workers: Annotated[
        int | None,
        typer.Option(min=1, help="Cells at once (default: the cores; Ray: the cluster's CPUs)."),
    ] = None,
    executor: Annotated[
        str, typer.Option(help="local (processes here) or ray (pip install 'lkbench\\[ray]').")
    ] = "local",
    ray_address: Annotated[
        str | None, typer.Option(help="An existing Ray cluster (default: a local Ray).")
    ] = None,
    results: Annotated[
        str,
        typer.Option(
            help="Results directory (the project's published runs are in results/: "
            "--results results continues them)."
        ),
    ] = RUNS_RESULTS,
    dry_run: Annotated[
        bool, typer.Option(help="Print the grid and the estimated time; run nothing.")
    ] = False,
    markdown: Annotated[
        str | None,
        typer.Option(
            help="Also write the summary table as Markdown here (with --dry-run: the table "
            "of the cells finished so far)."
        ),
    ] = None,
    allow_dirty: Annotated[
        bool,
        typer.Option(
            help="Run a reported suite from uncommitted changes to lkbench/ (its records "
            "say -dirty, and the leaderboard marks them)."
        ),
    ] = False,
    replace: Annotated[
        bool,
        typer.Option(
            help="Start the suite again under this code when its results hold finished "
            "cells of other code or settings (they stay on disk: lkbench results prune)."
        ),
    ] = False,
    path: Annotated[
        str | None,
        typer.Option(
            help="reference (highway-env, SUMO, SB3) or fast (lkbench.fast: batched, "
            "compiled; docs/fast-path.md); default: the suite's path key."
        ),
    ] = None,
    device: Annotated[
        str | None,
        typer.Option(
            help="Where the fast path's torch learners (DQN, DDAC, TD3, SAC) compute: cpu "
            "or cuda[:N] (a GPU: docs/fast-path.md, 'On a GPU'); default: the suite's "
            "device key, else cpu."
        ),
    ] = None,
) -> None:
    """Run a benchmark suite: every algorithm x scheme x scenario x seed cell, one
    process each, resumable (finished cells are kept; rerun the same command to go on).
    A cell that another suite in the same results directory has finished (the same
    configuration and code: the same cell id) is copied, not run again. A cell's id
    hashes lkbench's source: continue a suite with the code that started it.

    Exit code 0 when every cell finished, 1 when a cell failed twice, 2 for bad input,
    130 when interrupted (Ctrl-C; the command to resume is printed).
    """
    from lkbench.bench.display import BenchDisplay, summary_markdown, summary_table
    from lkbench.bench.results import summary_rows
    from lkbench.bench.session import (
        SuiteInterrupted,
        finished_suite_runs,
        grid,
        run_suite,
    )
    from lkbench.bench.suites import load_suite, with_path

    root = Path(results)
    with user_errors():
        spec = with_path(load_suite(suite), path, device)
        if dry_run:
            directory, cells = grid(spec, root)
    resume = f"lkbench bench --suite {suite} --results {results}"
    # the same cells: --path and --device are part of their ids
    resume += f" --path {path}" if path else ""
    resume += f" --device {device}" if device else ""
    if dry_run:
        _print_grid(directory, cells, workers or os.cpu_count() or 1)
        if markdown:  # the finished cells' table, without running the others
            rows = summary_rows(finished_suite_runs(spec, root))
            Path(markdown).write_text(summary_markdown(rows) + "\n")
        return

    def started(state, reused) -> None:
        if reused.count:
            console.print(
                f"{reused.count} cells are the same experiments as finished cells of "
                f"{', '.join(reused.suites)}: copied, not run again",
                soft_wrap=True,
            )
        console.print(
            f"[bold]{spec.name}[/bold]: {len(state.cells)} cells on {state.workers} "
            f"{executor} workers -> {root / spec.name}",
            soft_wrap=True,
        )

    try:
        with user_errors(), BenchDisplay(errors) as display:
            done = run_suite(
                spec,
                root,
                executor,
                workers,
                ray_address,
                on_start=started,
                on_change=display,
                allow_dirty=allow_dirty,
                replace=replace,
            )
    except SuiteInterrupted as stop:
        state = stop.state
        fail(
            f"interrupted: {len(state.done) + state.skipped} of {len(state.cells)} cells are "
            f"finished and kept; resume with: {resume}",
            code=130,
        )
    rows = summary_rows(done.runs())
    console.print(summary_table(rows, f"{spec.name}: {len(done.cells)} cells"))
    if markdown:
        Path(markdown).write_text(summary_markdown(rows) + "\n")
    state = done.state
    console.print(
        f"{len(state.done)} cells run now, {state.skipped} finished before, "
        f"{len(state.failed)} failed; results in {done.directory}",
        soft_wrap=True,
    )
    if state.failed:
        print("\n".join(done.failures()), file=sys.stderr)
        fail(f"rerun failed cells with: {resume}", code=1)


def _print_grid(directory: Path, rows, workers: int) -> None:
    table = Table(title=f"{len(rows)} cells -> {directory}")
    for column in ("cell", "steps", "estimate", "state"):
        table.add_column(column)
    for row in rows:
        table.add_row(escape(row.label), f"{row.steps:,}", duration(row.estimate_s), row.state)
    console.print(table)
    todo = sum(row.todo_s for row in rows)
    console.print(f"estimated time left on {workers} workers: {duration(todo / workers)}")


ResultsArgument = Annotated[
    str, typer.Argument(help="A results directory (the project's: results).")
]


def verify(results: ResultsArgument = "results") -> None:
    """Check every record of a results directory: its id is the digest of its
    identity, its configuration and summary agree with it, it is strict JSON with
    provenance, protocol-2 records from uncommitted code are marked; list orphans
    (directories no suite lists, cells without a record). Exit 1 when anything fails."""
    from lkbench.bench.verify import verify_results

    with user_errors():
        found = verify_results(Path(results))
    lines = found.lines()
    for line in lines:
        errors.print(escape(line), soft_wrap=True)
    console.print(
        f"{found.checked} records checked: {len(found.problems)} problems, "
        f"{len(found.orphans)} orphans (lkbench results prune {results}), "
        f"{len(found.notes)} made from uncommitted changes (protocol 1, or marked --allow-dirty)",
        soft_wrap=True,
    )
    if not found.ok:
        raise typer.Exit(1)


def prune(
    results: ResultsArgument = "results",
    yes: Annotated[bool, typer.Option("--yes", help="Delete without asking.")] = False,
) -> None:
    """Delete what no suite of a results directory lists (cells of older definitions
    of a suite) and listed cells without a record (they run again with their suite);
    a suite whose harness is running is left alone."""
    from lkbench.bench.verify import prune as remove
    from lkbench.bench.verify import verify_results

    root = Path(results)
    with user_errors():
        orphans = verify_results(root).orphans
    if not orphans:
        console.print(f"{results}: nothing to prune")
        return
    console.print(f"{len(orphans)} directories no suite needs, e.g. {escape(str(orphans[0]))}")
    if not yes and not typer.confirm("delete them?"):
        raise typer.Exit(1)
    removed = remove(root, orphans)
    console.print(f"deleted {len(removed)} of {len(orphans)} (a running suite's are kept)")


def merge(
    other: Annotated[str, typer.Argument(help="A results directory made elsewhere.")],
    results: ResultsArgument = "results",
) -> None:
    """Bring the cells another machine or cluster finished into RESULTS: every record of
    OTHER is verified first; a suite both have must be the same definition and code,
    a cell both finished must have the same results; any conflict merges nothing."""
    from lkbench.bench.merge import merge as merge_results

    with user_errors():
        plan = merge_results(Path(other), Path(results))
    console.print(
        f"merged {len(plan.copies)} finished cells from {other} into {results} "
        f"({plan.already} already there with the same results)",
        soft_wrap=True,
    )


def register(app: typer.Typer) -> None:
    app.command("suites")(list_suites)
    app.command()(bench)
    results = typer.Typer(help="Results directories: verify records, prune orphans, merge.")
    results.command()(verify)
    results.command()(prune)
    results.command()(merge)
    app.add_typer(results, name="results")
