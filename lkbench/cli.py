"""The ``lkbench`` command line: parses argv, calls the library, reports.

Input errors (a bad scenario file, an unknown name) print one line per problem on
stderr and exit with code 2, never a traceback.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Annotated

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from lkbench.scenario import ScenarioError
from lkbench.termination import TERMINATIONS

app = typer.Typer(
    name="lkbench",
    help="lkbench: a lane-keeping benchmark for deep RL on highway-env (and SUMO) "
    "tracks, seen through TORCS's SCR sensors.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
console = Console()
errors = Console(stderr=True)

INPUT_ERROR = 2

ScenarioArg = Annotated[
    str,
    typer.Argument(help="A bundled scenario's name (see `lkbench scenarios`) or a scenario file."),
]


@contextmanager
def user_errors() -> Iterator[None]:
    """Turn input errors into one line each on stderr and exit code 2."""
    try:
        yield
    except ScenarioError as err:
        for problem in err.problems:
            print(problem, file=sys.stderr)
        raise typer.Exit(INPUT_ERROR) from None
    except ValueError as err:
        print(f"error: {err}", file=sys.stderr)
        raise typer.Exit(INPUT_ERROR) from None


@app.command("scenarios")
def list_scenarios() -> None:
    """List the bundled scenarios: name, backend, lap length, lanes, opponents."""
    from lkbench.backends import make_backend
    from lkbench.scenario import bundled_names, load

    table = Table(title="bundled scenarios", caption="gymnasium id: lkbench/<CamelCaseName>-v0")
    for col in ("name", "backend"):
        table.add_column(col, no_wrap=True)
    for col in ("lap m", "lanes", "opponents", "curves", "min R m"):
        table.add_column(col, justify="right")
    with user_errors():
        for name in bundled_names():
            sc = load(name)
            backend = make_backend(sc)
            summary = backend.track.summary()
            lanes = getattr(backend, "road_def", None)
            table.add_row(
                sc.name,
                sc.backend,
                f"{summary['length_m']:.0f}",
                str(lanes.lane_count if lanes else "?"),
                str(sc.opponents.count),
                f"{summary['curve_share']:.0%}",
                f"{summary['min_radius_m']:.0f}",
            )
            backend.close()
    console.print(table)


@app.command()
def drive(
    scenario: ScenarioArg,
    policy: Annotated[
        str, typer.Option(help="Scripted policy: centerline, full-throttle, random, standing.")
    ] = "centerline",
    termination: Annotated[
        str, typer.Option(help=f"Termination scheme: {', '.join(TERMINATIONS)}.")
    ] = "none",
    steps: Annotated[
        int | None, typer.Option(min=1, help="Step limit (default: the scenario's).")
    ] = None,
    seed: Annotated[int, typer.Option(help="Seed of the episode (opponents, noise, policy).")] = 0,
    noisy: Annotated[
        bool, typer.Option(help="SCR sensor noise (track 10%, opponents 2%).")
    ] = False,
) -> None:
    """Drive one episode with a scripted policy and report laps, distance, trackPos."""
    from lkbench.drivers import make_policy
    from lkbench.env import LaneKeepingEnv
    from lkbench.metrics import EpisodeMetrics

    with user_errors():
        env = LaneKeepingEnv(scenario, termination=termination, max_steps=steps, noisy=noisy)
        pilot = make_policy(policy, env.track, env.scenario.vehicle, seed)
    obs, info = env.reset(seed=seed)
    metrics = EpisodeMetrics(env.scenario.episode.policy_dt)
    start = time.perf_counter()
    with _progress() as progress:
        task = progress.add_task(f"{env.scenario.name} / {policy}", total=env.max_steps, laps=0)
        done = False
        while not done:
            action = pilot.act(obs, info["scr"])
            obs, reward, terminated, truncated, info = env.step(action)
            metrics.update(info["scr"], float(action[0]), reward, info["termination"])
            done = terminated or truncated
            progress.update(task, advance=1, laps=metrics.laps)
    elapsed = time.perf_counter() - start
    env.close()
    s = metrics.summary()
    console.print(
        f"[bold]{env.scenario.name}[/bold] policy={policy} termination={termination} seed={seed}\n"
        f"  laps {s['laps']}  distance {s['distance_m']:.0f} m  "
        f"mean |trackPos| {s['mean_abs_track_pos']:.3f}  off track {s['off_track_share']:.1%}\n"
        f"  collisions {s['collisions']:.0f}  last lap {s['last_lap_time_s']:.1f} s  "
        f"end: {s['cause']} after {s['steps']} steps  ({s['steps'] / elapsed:,.0f} steps/s)",
        soft_wrap=True,
    )


def _progress() -> Progress:
    return Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("laps {task.fields[laps]}"),
        TimeElapsedColumn(),
        console=errors,
        transient=True,
    )


def main() -> None:
    """Console entry point."""
    app(prog_name="lkbench")


if __name__ == "__main__":
    sys.exit(main())
