"""``lkbench leaderboard``, ``claims`` and ``plot``: reading finished cell records."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table

from lkbench.cli.common import (
    RUNS_LEADERBOARDS,
    RUNS_RESULTS,
    ResultsOption,
    console,
    fail,
    user_errors,
)


def _require_results(results: Path) -> None:
    from lkbench.report.publish import suite_directories

    if not suite_directories(results):
        fail(f"{results}: no suite results here (run lkbench bench first)")


def leaderboard(
    results: ResultsOption = RUNS_RESULTS,
    out: Annotated[
        str,
        typer.Option(
            help="Where to write (the published ones: --results results --out leaderboards)."
        ),
    ] = RUNS_LEADERBOARDS,
) -> None:
    """Aggregate every suite's finished cells into <suite>.csv, <suite>.md, figures and
    index.html (the only writer of these files; cell records are only read)."""
    from lkbench.report.publish import write_leaderboards

    _require_results(Path(results))
    with user_errors():
        written = write_leaderboards(Path(results), Path(out))
    for path in written:
        console.print(f"wrote {path}", soft_wrap=True)


def claims(
    results: ResultsOption = RUNS_RESULTS,
    suite: Annotated[str | None, typer.Option(help="Only this suite.")] = None,
) -> None:
    """The paper's claims with their measured comparisons and computed verdicts."""
    from lkbench.report.publish import suite_claims

    with user_errors():
        results_of = suite_claims(Path(results), suite)
    if not results_of:
        fail(f"{results}: no results of {suite or 'any suite'} here")
    for name, cells, verdicts in results_of:
        table = Table(title=f"{name}: the paper's claims ({cells} cells)")
        for column in ("claim", "statement", "measured", "verdict"):
            table.add_column(column)
        for c in verdicts:
            table.add_row(c.claim, c.statement, c.measured, c.verdict)
        console.print(table)


def plot_trajectory(
    run_dir: Annotated[
        str, typer.Argument(help="A run directory (after lkbench eval) or a bench cell.")
    ],
    out: Annotated[str | None, typer.Option("-o", "--out", help="PNG file.")] = None,
    scenario: Annotated[
        str | None,
        typer.Option(help="The scenario of an `lkbench eval RUN --scenario S` (its eval-S/)."),
    ] = None,
) -> None:
    """Draw the evaluation's trajectory (trajectory.csv.xz) on the track, coloured by steering."""
    from lkbench.core.jsonio import read_json
    from lkbench.core.paths import ensure_writable
    from lkbench.report.figures import trajectory_figure
    from lkbench.run.rundir import locate_evaluation

    run = Path(run_dir)
    found = locate_evaluation(run, scenario)
    if found is None:
        fail(f"{run}: no trajectory and config.json here (run lkbench eval first)")
        return
    evaluation, config = found
    cfg = read_json(config)
    track = scenario or cfg["scenario"]
    target = Path(out) if out else evaluation.path / "trajectory.png"
    with user_errors():
        ensure_writable(target)
        trajectory_figure(
            evaluation.trajectory,
            track,
            f"{cfg['algo']} (trained on {Path(cfg['scenario']).stem}) on {Path(track).stem}, "
            f"seed {cfg['seed']}, "
            f"{cfg['termination']}: evaluation episode 0",
            target,
        )
    console.print(f"wrote {target}", soft_wrap=True)


def plot_figures(
    results: ResultsOption = RUNS_RESULTS,
    out: Annotated[str, typer.Option(help="Where to write the PNGs.")] = "runs/figures",
) -> None:
    """The paper's figures, redrawn, for every suite: paths through the tightest curve
    (its Fig. 2), episodes to converge per scheme (Fig. 3), learning curves."""
    from lkbench.report.publish import write_figures

    _require_results(Path(results))
    with user_errors():
        written = write_figures(Path(results), Path(out))
    for path in written:
        console.print(f"wrote {path}", soft_wrap=True)


def compare(
    first: Annotated[str, typer.Argument(help="A suite of the results (e.g. tune-path-fast).")],
    second: Annotated[str, typer.Argument(help="The suite to compare it with.")],
    results: ResultsOption = RUNS_RESULTS,
    markdown: Annotated[
        str | None, typer.Option(help="Write the tables here (default: print them).")
    ] = None,
) -> None:
    """Compare two suites of the same cells (the fast and the reference path): per task
    and algorithm the IQM [95% CI] of episodes and steps to converge, of evaluation laps
    and of the evaluation's off-track share on each, whether the intervals overlap,
    P(first > second); the claims' verdicts on both."""
    from lkbench.report import equivalence

    with user_errors():
        pair = equivalence.load_pair(Path(results), first, second)
        text = equivalence.markdown(equivalence.compared(*pair))
    if markdown:
        Path(markdown).write_text(text)
    else:
        console.print(text, soft_wrap=True, markup=False)


def register(app: typer.Typer) -> None:
    app.command()(leaderboard)
    app.command()(claims)
    app.command()(compare)
    plot = typer.Typer(help="Figures: a run's trajectory, a results directory's figures.")
    plot.command("trajectory")(plot_trajectory)
    plot.command("figures")(plot_figures)
    app.add_typer(plot, name="plot")
