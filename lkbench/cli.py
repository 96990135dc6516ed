"""The ``lkbench`` command line: parses argv, calls the library, reports.

Input errors (a bad scenario file, an unknown name) print one line per problem on
stderr and exit with code 2, never a traceback.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.markup import escape
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from lkbench.agents.registry import ALGORITHMS
from lkbench.checkpoints import CHECKPOINT_EVERY_S
from lkbench.errors import InputError
from lkbench.rewards import DEFAULT_REWARD, REWARDS
from lkbench.scenario import ProblemsError, ScenarioError
from lkbench.termination import TERMINATIONS

app = typer.Typer(
    name="lkbench",
    help="lkbench: a lane-keeping benchmark for deep RL on highway-env and SUMO "
    "tracks, seen through TORCS's SCR sensors.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)
console = Console()
errors = Console(stderr=True)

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


@contextmanager
def user_errors() -> Iterator[None]:
    """Turn the user's mistakes (InputError) into one line each on stderr, exit code 2;
    anything else is lkbench's own failure and keeps its traceback (exit 1)."""
    try:
        yield
    except ProblemsError as err:
        for problem in err.problems:
            print(problem, file=sys.stderr)
        raise typer.Exit(INPUT_ERROR) from None
    except InputError as err:
        print(f"error: {err}", file=sys.stderr)
        raise typer.Exit(INPUT_ERROR) from None


def _version(value: bool) -> None:
    if value:
        from lkbench import __version__
        from lkbench.scr import SENSOR_CONVENTION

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


@app.command("algos")
def list_algorithms(
    scenario: Annotated[
        str, typer.Option(help="Show the defaults that apply on this scenario.")
    ] = "racetrack",
) -> None:
    """List the algorithms and their default hyperparameters (YAML, for a scenario)."""
    import dataclasses

    from lkbench.agents.base import load_hyperparameters
    from lkbench.agents.registry import ALGORITHMS
    from lkbench.scenario import load

    with user_errors():
        name = load(scenario).name
    for algo in ALGORITHMS.values():
        params = load_hyperparameters(algo.name, name, {}, algo.params)
        console.print(f"[bold]{algo.name}[/bold]: {algo.description}")
        for key, value in dataclasses.asdict(params).items():
            console.print(f"    {key} = {value}", soft_wrap=True)


scenario_app = typer.Typer(
    help="Scenario files: validate, summarise, render.", no_args_is_help=True
)
app.add_typer(scenario_app, name="scenario")


@scenario_app.command("validate")
def scenario_validate(
    files: Annotated[list[str], typer.Argument(help="Scenario files (or bundled names).")],
) -> None:
    """Check scenario files against the schema and for meaning; list every problem.

    Exit code 0 when every file is valid, 2 otherwise; each problem is one line
    FILE:LINE: message on stderr.
    """
    from lkbench.scenario import load

    bad = 0
    for file in files:
        try:
            sc = load(file)
        except ScenarioError as err:
            bad += 1
            for problem in err.problems:
                print(problem, file=sys.stderr)
        else:
            console.print(f"{sc.source}: valid ({sc.name}, backend {sc.backend})", soft_wrap=True)
    if bad:
        raise typer.Exit(INPUT_ERROR)


@scenario_app.command("show")
def scenario_show(scenario: ScenarioArg) -> None:
    """Print a scenario's summary: length, curvature, curves, lanes, opponents, episode."""
    from lkbench.backends import make_backend
    from lkbench.scenario import load

    with user_errors():
        sc = load(scenario)
        backend = make_backend(sc)
    track = backend.track
    summary = track.summary()
    backend.close()
    curvature = track.curvature
    ep, opp = sc.episode, sc.opponents
    table = Table(title=f"{sc.name} ({sc.source})", show_header=False)
    table.add_column("what")
    table.add_column("value")
    rows = [
        ("description", sc.description or "-"),
        ("backend", sc.backend),
        ("lap length", f"{summary['length_m']:.1f} m"),
        ("road width", f"{summary['width_m']:.1f} m, {backend.lane_count} lanes"),
        ("curves", f"{summary['curve_share']:.0%} of the lap"),
        ("tightest radius", f"{summary['min_radius_m']:.1f} m"),
        ("curvature range", f"{curvature.min():+.4f} .. {curvature.max():+.4f} 1/m (+ left)"),
        (
            "opponents",
            f"{opp.count} ({opp.behaviour}, {opp.min_speed:g}-{opp.max_speed:g} m/s, "
            f"{opp.placement})",
        ),
        ("ego start", f"{sc.ego.start:g} m, lane {sc.ego.lane}, {sc.ego.speed:g} m/s"),
        (
            "episode",
            f"{ep.max_steps} steps at {ep.policy_frequency} Hz "
            f"(physics {ep.simulation_frequency} Hz), learned = {ep.learned_laps} laps",
        ),
        ("vehicle", f"grip mu = {sc.vehicle.grip:g}"),
        ("sensors", f"features {sc.sensors.features}, noisy {sc.sensors.noisy}"),
    ]
    for what, value in rows:
        table.add_row(what, value)
    console.print(table)


@scenario_app.command("render")
def scenario_render(
    scenario: ScenarioArg,
    out: Annotated[str, typer.Option("--out", "-o", help="PNG file to write.")] = "track.png",
    seed: Annotated[int, typer.Option(help="Seed of the opponents' start positions.")] = 0,
) -> None:
    """Draw a top view of the track: lanes, start line and direction, straight/curve
    labels of the axis, and the start positions of the ego and the opponents."""
    from lkbench.plots import render_scenario
    from lkbench.scenario import load

    with user_errors():
        sc = load(scenario)
        _writable(Path(out))
        path = render_scenario(sc, out, seed=seed)
    console.print(f"wrote {path}")


@app.command("scenarios")
def list_scenarios() -> None:
    """List the bundled scenarios: name, backend, lap length, lanes, opponents."""
    from lkbench import ENV_VERSION
    from lkbench.backends import make_backend
    from lkbench.scenario import bundled_names, load

    table = Table(
        title="bundled scenarios", caption=f"gymnasium id: lkbench/<CamelCaseName>-v{ENV_VERSION}"
    )
    for col in ("name", "backend"):
        table.add_column(col, no_wrap=True)
    for col in ("lap m", "lanes", "opponents", "curves", "min R m"):
        table.add_column(col, justify="right")
    with user_errors():
        for name in bundled_names():
            sc = load(name)
            backend = make_backend(sc)
            summary = backend.track.summary()
            table.add_row(
                sc.name,
                sc.backend,
                f"{summary['length_m']:.0f}",
                str(backend.lane_count),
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
        str,
        typer.Option(
            help="Scripted policy: centerline (the reference driver), scr-simple (the SCR "
            "championship's example driver), full-throttle, random, standing."
        ),
    ] = "centerline",
    termination: TerminationOption = "none",
    steps: Annotated[
        int | None, typer.Option(min=1, help="Step limit (default: the scenario's).")
    ] = None,
    seed: Annotated[int, typer.Option(help="Seed of the episode (opponents, noise, policy).")] = 0,
    noisy: NoisyOption = False,
    gui: Annotated[bool, typer.Option(help="Watch in sumo-gui (SUMO scenarios only).")] = False,
    video: Annotated[
        str | None,
        typer.Option(help="Write a top-down video of the episode (.mp4 or .gif), real time."),
    ] = None,
) -> None:
    """Drive one episode with a scripted policy and report laps, distance, trackPos."""
    from lkbench.drivers import make_policy, scripted_policy
    from lkbench.env import LaneKeepingEnv
    from lkbench.evaluation import run_episode
    from lkbench.render import check_video_path, write_video

    with user_errors():
        if video is not None:
            check_video_path(Path(video))
            _writable(Path(video))
        env = LaneKeepingEnv(
            scenario,
            termination=termination,
            max_steps=steps,
            noisy=noisy,
            beams_deg=scripted_policy(policy).beams_deg,
            backend_options={"gui": True} if gui else {},
            render_mode="rgb_array" if video else None,
        )
        pilot = make_policy(policy, env.track, env.scenario.vehicle, seed)
    frames: list | None = [] if video else None
    start = time.perf_counter()
    with _progress() as progress:
        task = progress.add_task(f"{env.scenario.name} / {policy}", total=env.max_steps, laps=0)
        record = run_episode(
            env,
            pilot,
            seed,
            on_step=lambda _, st: progress.update(task, advance=1, laps=st.laps),
            frames=frames,
        )
    elapsed = time.perf_counter() - start
    env.close()
    if video is not None:
        write_video(frames, Path(video), env.metadata["render_fps"])
        console.print(f"video: {video} ({len(frames)} frames)")
    s = record.summary
    console.print(
        f"[bold]{env.scenario.name}[/bold] policy={policy} termination={termination} seed={seed}\n"
        f"  laps {s['laps']}  distance {s['distance_m']:.0f} m  "
        f"mean |trackPos| {s['mean_abs_track_pos']:.3f}  off track {s['off_track_share']:.1%}\n"
        f"  collisions {s['collisions']:.0f}  last lap {s['last_lap_time_s']:.1f} s  "
        f"end: {s['cause']} after {s['steps']} steps  ({s['steps'] / elapsed:,.0f} steps/s)",
        soft_wrap=True,
    )


@app.command()
def train(
    out: Annotated[str, typer.Option(help="Run directory to write.")],
    algo: Annotated[
        str | None, typer.Option(help=f"Algorithm: {', '.join(ALGORITHMS)} (lkbench algos).")
    ] = None,
    scenario: Annotated[
        str | None, typer.Option(help="Bundled scenario name or scenario file.")
    ] = None,
    termination: TerminationOption = "none",
    seed: Annotated[int, typer.Option(help="Seed of the agent and the env.")] = 0,
    steps: Annotated[
        int | None, typer.Option(min=1, help="Env steps (default: the algorithm's YAML).")
    ] = None,
    hp: Annotated[
        list[str] | None, typer.Option(help="Hyperparameter override key=value (repeatable).")
    ] = None,
    features: Annotated[
        str | None, typer.Option(help="Feature set (default: the scenario's).")
    ] = None,
    reward: Annotated[str, typer.Option(help=f"Reward: {', '.join(REWARDS)}.")] = DEFAULT_REWARD,
    learned_laps: Annotated[
        int | None, typer.Option(min=1, help="Laps that count as learned (default: scenario's).")
    ] = None,
    max_episode_steps: Annotated[
        int | None, typer.Option(min=1, help="Episode step limit (default: scenario's).")
    ] = None,
    tensorboard: Annotated[str | None, typer.Option(help="TensorBoard log directory.")] = None,
    stop_when_learned: Annotated[
        bool,
        typer.Option(
            help="End training with the first episode of the learned laps (the model saved "
            "is the policy of that moment) instead of spending the whole --steps budget."
        ),
    ] = False,
    force: Annotated[
        bool, typer.Option(help="Delete an existing run directory at --out first.")
    ] = False,
    resume: Annotated[
        bool,
        typer.Option(
            help="Continue the killed run at --out from its last checkpoint, with its "
            "recorded configuration (the episodes before the checkpoint are kept)."
        ),
    ] = False,
    checkpoint_every: Annotated[
        float,
        typer.Option(min=0, help="Seconds between checkpoints (taken at episode ends)."),
    ] = CHECKPOINT_EVERY_S,
) -> None:
    """Train one agent; write config.json, episodes.csv, the model and summary.json.

    An existing non-empty --out is refused (a run directory never mixes two runs)
    unless --force deletes it first, or --resume continues it. A checkpoint (model,
    replay memory, random generators, episodes so far) is written atomically every
    --checkpoint-every seconds, so a killed run loses at most that much."""
    import dataclasses
    import shutil

    from lkbench.agents import one_torch_thread

    one_torch_thread()  # before torch loads
    from lkbench.agents.base import TrainingDiverged, parse_overrides
    from lkbench.train import TrainConfig, resume_config
    from lkbench.train import train as train_cell

    target = Path(out)
    if resume and force:
        print("--resume continues a run and --force deletes it: choose one", file=sys.stderr)
        raise typer.Exit(INPUT_ERROR)
    if not resume and target.exists() and (not target.is_dir() or any(target.iterdir())):
        if not force:
            print(
                f"{target}: exists and is not an empty directory; choose another --out, "
                "--resume to continue a killed run, or --force to delete it first",
                file=sys.stderr,
            )
            raise typer.Exit(INPUT_ERROR)
        if target.is_dir():
            shutil.rmtree(target)
        else:
            target.unlink()
    with user_errors():
        if resume:
            config = dataclasses.replace(resume_config(target), checkpoint_every_s=checkpoint_every)
            if algo not in (None, config.algo) or scenario not in (None, config.scenario):
                raise InputError(
                    f"{target}: recorded as {config.algo} on {config.scenario}; --resume "
                    "continues it as recorded (leave --algo and --scenario out)"
                )
        else:
            if algo is None or scenario is None:
                raise InputError("--algo and --scenario are needed (or --resume a run)")
            _can_create(target / "config.json")
            config = TrainConfig(
                algo=algo,
                scenario=scenario,
                out=Path(out),
                termination=termination,
                seed=seed,
                steps=steps,
                hp=parse_overrides(hp or []),
                features=features,
                reward=reward,
                learned_laps=learned_laps,
                max_episode_steps=max_episode_steps,
                tensorboard=tensorboard,
                checkpoint_every_s=checkpoint_every,
                stop_when_learned=stop_when_learned,
            )
        algo, scenario, termination, seed = (
            config.algo,
            config.scenario,
            config.termination,
            config.seed,
        )
        with _training_progress() as progress:
            task = progress.add_task(f"{algo} on {scenario}", total=steps, episodes=0, laps=0)

            logged = [0]

            def show(step: int, conv) -> None:
                if not errors.is_terminal and conv.episodes > logged[0]:
                    logged[0] = conv.episodes  # a log file: one line per episode
                    row = conv.last
                    print(
                        f"episode {row['episode']}: {row['steps']} steps, laps {row['laps']}, "
                        f"return {row['return']:.1f}, {row['cause']}; step {step:,} of "
                        f"{conv.total_steps:,}, best laps {conv.best_laps}",
                        file=sys.stderr,
                        flush=True,
                    )
                if step % 50 == 0:
                    progress.update(
                        task,
                        completed=step,
                        total=conv.total_steps,
                        episodes=conv.episodes,
                        laps=conv.best_laps,
                    )

            try:
                summary = train_cell(config, on_step=show, resume=resume)
            except TrainingDiverged as err:
                print(f"error: training diverged: {err}", file=sys.stderr)
                raise typer.Exit(1) from None
    conv = summary["converged_episode"]
    console.print(
        f"[bold]{algo}[/bold] {summary['scenario']} {termination} seed={seed}: "
        f"{summary['episodes']} episodes, best {summary['best_laps']} laps, "
        f"learned ({summary['learned_laps']} laps) "
        + (
            f"at episode {conv} (step {summary['converged_step']})"
            if conv is not None
            else "not within the budget"
        )
        + f"; {summary['steps_trained']:,} steps trained, {summary['steps_per_s']:.0f} steps/s"
        + f" -> {out}",
        soft_wrap=True,
    )


@app.command("scr-server")
def scr_server(
    scenario: ScenarioArg,
    port: Annotated[
        int, typer.Option(min=0, max=65535, help="UDP port (SCR's first car: 3001; 0: any).")
    ] = 3001,
    host: Annotated[
        str, typer.Option(help="Address to bind (0.0.0.0 serves other machines too).")
    ] = "127.0.0.1",
    termination: TerminationOption = "none",
    max_steps: Annotated[
        int | None, typer.Option(min=1, help="Steps per episode (default: the scenario's).")
    ] = None,
    episodes: Annotated[
        int, typer.Option(min=0, help="Episodes before ***shutdown*** (0: until Ctrl-C).")
    ] = 0,
    noisy: NoisyOption = False,
    realtime: Annotated[
        bool,
        typer.Option(
            help="SCR's timing: a step every policy period of wall time, a late client's "
            "last action repeated (default: lockstep, a step per action)."
        ),
    ] = False,
    timeout: Annotated[
        float, typer.Option(min=0.01, help="Seconds of client silence that end an episode.")
    ] = 10.0,
    seed: Annotated[int, typer.Option(help="Episode k is reset with seed + k.")] = 0,
) -> None:
    """Serve SCENARIO over the SCR championship's UDP protocol, so that TORCS-era
    clients (snakeoil, gym_torcs, the C++ and Java kits) drive it unchanged.

    One car per server; run servers on consecutive ports for several cars (independent
    races). The README's "SCR server" section documents the protocol subset, the fixed
    fields and how TORCS's 20 ms ticks map to lkbench's steps. Ctrl-C sends
    ***shutdown*** to a racing client and exits 130. In lockstep the server and its
    client never run at once: on one core (taskset -c 0 for both) they go fastest.
    """
    import logging

    from lkbench.scr_server import SCRServer, ServerConfig

    logging.basicConfig(format="scr-server: %(message)s", level=logging.INFO, stream=sys.stderr)
    config = ServerConfig(
        scenario=scenario,
        host=host,
        port=port,
        termination=termination,
        max_steps=max_steps,
        episodes=episodes,
        noisy=noisy,
        realtime=realtime,
        timeout_s=timeout,
        seed=seed,
    )
    with user_errors():
        server = SCRServer(config)
    where = "{}:{}".format(*server.address)
    mode = "realtime" if realtime else "lockstep"
    print(
        f"scr-server: {scenario} on udp://{where} ({mode}); waiting for SCR(init ...)",
        file=sys.stderr,
        flush=True,
    )
    try:
        ends = server.serve()
    except KeyboardInterrupt:
        print("scr-server: interrupted", file=sys.stderr)
        raise typer.Exit(130) from None
    finally:
        server.close()
    print(f"scr-server: {len(ends)} episodes served", file=sys.stderr)


@app.command("eval")
def evaluate_run(
    run_dir: Annotated[str, typer.Argument(help="A run directory written by lkbench train.")],
    episodes: Annotated[int, typer.Option(min=1, help="Evaluation episodes (fixed seeds).")] = 3,
    scenario: Annotated[
        str | None,
        typer.Option(help="Evaluate on another scenario (with the run's feature set)."),
    ] = None,
    out: Annotated[
        str | None, typer.Option(help="Where to write eval.json (default: the run directory).")
    ] = None,
    video: Annotated[
        str | None,
        typer.Option(help="Directory to write a video of each episode (episode-<k>.mp4)."),
    ] = None,
) -> None:
    """Evaluate a trained agent with deterministic actions on fixed seeds."""

    from lkbench.agents import one_torch_thread

    one_torch_thread()
    from lkbench.evaluation import evaluate
    from lkbench.train import load_run

    run = Path(run_dir)
    if not (run / "summary.json").is_file():
        print(f"{run}: not a finished run directory (no summary.json)", file=sys.stderr)
        raise typer.Exit(INPUT_ERROR)
    with user_errors():
        if video is not None:
            _writable(Path(video) / "episode-0.mp4")
        cfg, agent, env = load_run(run, scenario, "rgb_array" if video else None)
    target = Path(out) if out else run if scenario is None else run / f"eval-{env.scenario.name}"
    with user_errors():
        _writable(target / "eval.json")
        result = evaluate(
            env, agent, episodes=episodes, out=target, video_dir=Path(video) if video else None
        )
    env.close()
    m = result["mean"]
    console.print(
        f"{cfg['algo']} on {result['scenario']} ({result['termination']}), {episodes} episodes: "
        f"laps {m['laps']:.1f}, lap time {m['last_lap_time_s']:.1f} s, "
        f"mean |trackPos| {m['mean_abs_track_pos']:.3f}, off track {m['off_track_share']:.1%}, "
        f"learned {m['learned_share']:.0%} -> {target / 'eval.json'}",
        soft_wrap=True,
    )


@app.command("suites")
def list_suites() -> None:
    """List the bundled benchmark suites: cells, seeds and estimated time."""
    import os

    from lkbench.bench.cells import expand
    from lkbench.bench.suites import bundled_suites, load_suite

    workers = os.cpu_count() or 1
    table = Table(title="bundled suites", caption=f"estimates on {workers} workers")
    for column in ("suite", "cells", "estimate", "what"):
        table.add_column(column)
    for name in bundled_suites():
        with user_errors():
            suite = load_suite(name)
            cells = expand(suite)
        estimate = sum(c.estimate_seconds() for c in cells) / workers
        table.add_row(
            name,
            str(len(cells)),
            _duration(estimate),
            f"{suite.description}\n[dim]{', '.join(suite.algorithms)} | "
            f"{', '.join(suite.scenarios)} | seeds {', '.join(map(str, suite.seeds))}[/dim]",
        )
    console.print(table)


def _duration(seconds: float) -> str:
    if seconds < 90:
        return f"{seconds:.0f} s"
    minutes = seconds / 60
    return f"{minutes:.0f} min" if minutes < 90 else f"{minutes / 60:.1f} h"


@app.command()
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
) -> None:
    """Run a benchmark suite: every algorithm x scheme x scenario x seed cell, one
    process each, resumable (finished cells are kept; rerun the same command to go on).
    A cell that another suite in the same results directory has finished (the same
    configuration and lkbench version: the same cell id) is copied, not run again.

    Exit code 0 when every cell finished, 1 when a cell failed twice, 2 for bad input,
    130 when interrupted (Ctrl-C; the command to resume is printed).
    """
    import os

    from lkbench.bench.cells import expand
    from lkbench.bench.display import BenchDisplay, markdown_table, summary_table
    from lkbench.bench.executors import make_executor
    from lkbench.bench.runner import (
        BenchState,
        CellState,
        finished_records,
        prepare,
        reuse_finished,
        run_cells,
        suite_directory,
        suite_lock,
        summary_rows,
    )
    from lkbench.bench.suites import load_suite

    root = Path(results)
    with user_errors():
        spec = load_suite(suite)
        cells = expand(spec)
    directory = suite_directory(root, spec)
    resume = f"lkbench bench --suite {suite} --results {results}"
    if dry_run:
        _print_grid(cells, directory, workers or os.cpu_count() or 1)
        if markdown:  # the finished cells' table, without running the others
            done = [CellState(cell, directory / cell.cell_id) for cell in cells]
            Path(markdown).write_text(markdown_table(summary_rows(finished_records(done))) + "\n")
        return
    with user_errors(), suite_lock(directory):
        states = prepare(spec, cells, root)
        reused = reuse_finished(states, root)
        if reused:
            suites = ", ".join(sorted({origin.split("/")[0] for origin in reused}))
            console.print(
                f"{len(reused)} cells are the same experiments as finished cells of "
                f"{suites}: copied, not run again",
                soft_wrap=True,
            )
        runner = make_executor(executor, workers, ray_address)
        state = BenchState(states, runner.slots)
        console.print(
            f"[bold]{spec.name}[/bold]: {len(cells)} cells on {runner.slots} {executor} "
            f"workers -> {directory}",
            soft_wrap=True,
        )
        try:
            with BenchDisplay(errors) as display:
                run_cells(state, runner, display)
        except KeyboardInterrupt:
            print(
                f"interrupted: {len(state.done) + state.skipped} of {len(cells)} cells are "
                f"finished and kept; resume with: {resume}",
                file=sys.stderr,
            )
            raise typer.Exit(130) from None
    rows = summary_rows(finished_records(states))
    console.print(summary_table(rows, f"{spec.name}: {len(cells)} cells"))
    if markdown:
        Path(markdown).write_text(markdown_table(rows) + "\n")
    ran = len(state.done)
    console.print(
        f"{ran} cells run now, {state.skipped} finished before, {len(state.failed)} failed; "
        f"results in {directory}",
        soft_wrap=True,
    )
    if state.failed:
        for cs in state.failed:
            print(f"failed: {cs.cell.label}: see {cs.directory / 'error.json'}", file=sys.stderr)
        print(f"rerun failed cells with: {resume}", file=sys.stderr)
        raise typer.Exit(1)


def _print_grid(cells, directory: Path, workers: int) -> None:
    from lkbench.bench.cells import Status, status
    from lkbench.bench.runner import finished_elsewhere

    table = Table(title=f"{len(cells)} cells -> {directory}")
    for column in ("cell", "steps", "estimate", "state"):
        table.add_column(column)
    todo = 0.0
    for cell in cells:
        cell_dir = directory / cell.cell_id
        state = status(cell_dir).value
        if state != Status.FINISHED.value:
            source = finished_elsewhere(cell_dir, directory.parent)
            if source is None:
                todo += cell.estimate_seconds()
            else:
                state = f"finished in {source.parent.name} (copied)"
        table.add_row(
            escape(cell.label), f"{cell.steps:,}", _duration(cell.estimate_seconds()), state
        )
    console.print(table)
    console.print(f"estimated time left on {workers} workers: {_duration(todo / workers)}")


@app.command()
def leaderboard(
    results: Annotated[
        str, typer.Option(help="Results directory of lkbench bench.")
    ] = RUNS_RESULTS,
    out: Annotated[
        str,
        typer.Option(
            help="Where to write (the published ones: --results results --out leaderboards)."
        ),
    ] = RUNS_LEADERBOARDS,
) -> None:
    """Aggregate every suite's finished cells into <suite>.csv, <suite>.md, figures and
    index.html (the only writer of these files; cell records are only read)."""

    from lkbench.publish import suite_directories, write_leaderboards

    root = Path(results)
    if not suite_directories(root):
        print(f"{root}: no suite results here (run lkbench bench first)", file=sys.stderr)
        raise typer.Exit(INPUT_ERROR)
    with user_errors():
        written = write_leaderboards(root, Path(out))
    for path in written:
        console.print(f"wrote {path}", soft_wrap=True)


@app.command()
def claims(
    results: Annotated[
        str, typer.Option(help="Results directory of lkbench bench.")
    ] = RUNS_RESULTS,
    suite: Annotated[str | None, typer.Option(help="Only this suite.")] = None,
) -> None:
    """The paper's claims with their measured comparisons and computed verdicts."""

    from lkbench.claims import evaluate_claims
    from lkbench.leaderboard import load_suite_results
    from lkbench.publish import suite_directories

    directories = [d for d in suite_directories(Path(results)) if suite is None or d.name == suite]
    if not directories:
        print(f"{results}: no results of {suite or 'any suite'} here", file=sys.stderr)
        raise typer.Exit(INPUT_ERROR)
    for directory in directories:
        runs = load_suite_results(directory).runs
        table = Table(title=f"{directory.name}: the paper's claims ({len(runs)} cells)")
        for column in ("claim", "statement", "measured", "verdict"):
            table.add_column(column)
        for c in evaluate_claims(runs):
            table.add_row(c.claim, c.statement, c.measured, c.verdict)
        console.print(table)


plot_app = typer.Typer(help="Figures: a run's trajectory, a results directory's figures.")
app.add_typer(plot_app, name="plot")


@plot_app.command("trajectory")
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
    """Draw the evaluation's trajectory.csv on the track, coloured by steering."""

    from lkbench.figures import trajectory_figure
    from lkbench.records import read_json

    run = Path(run_dir)
    candidates = [run / "trajectory.csv", run / "eval" / "trajectory.csv"]
    if scenario is not None:
        candidates = [run / f"eval-{Path(scenario).stem}" / "trajectory.csv"]
    trajectory = next((p for p in candidates if p.is_file()), None)
    config = next(
        (p for p in (run / "config.json", run / "run" / "config.json") if p.is_file()), None
    )
    if trajectory is None or config is None:
        print(f"{run}: no trajectory.csv and config.json here (run lkbench eval first)",
              file=sys.stderr)  # fmt: skip
        raise typer.Exit(INPUT_ERROR)
    cfg = read_json(config)
    track = scenario or cfg["scenario"]
    target = Path(out) if out else trajectory.parent / "trajectory.png"
    with user_errors():
        _writable(target)
        trajectory_figure(
            trajectory,
            track,
            f"{cfg['algo']} (trained on {Path(cfg['scenario']).stem}) on {Path(track).stem}, "
            f"seed {cfg['seed']}, "
            f"{cfg['termination']}: evaluation episode 0",
            target,
        )
    console.print(f"wrote {target}", soft_wrap=True)


@plot_app.command("figures")
def plot_figures(
    results: Annotated[
        str, typer.Option(help="Results directory of lkbench bench.")
    ] = RUNS_RESULTS,
    out: Annotated[str, typer.Option(help="Where to write the PNGs.")] = "runs/figures",
) -> None:
    """The paper's figures, redrawn, for every suite: paths through the tightest curve
    (its Fig. 2), episodes to converge per scheme (Fig. 3), learning curves."""

    from lkbench.figures import convergence_figure, learning_figure, paths_figure
    from lkbench.leaderboard import aggregate, load_suite_results
    from lkbench.publish import suite_directories

    target = Path(out)
    directories = suite_directories(Path(results))
    if not directories:
        print(f"{results}: no suite results here (run lkbench bench first)", file=sys.stderr)
        raise typer.Exit(INPUT_ERROR)
    with user_errors():
        target.mkdir(parents=True, exist_ok=True)
    for directory in directories:
        suite = load_suite_results(directory)
        for path in (
            convergence_figure(aggregate(suite.runs), target / f"{suite.name}-convergence.png"),
            learning_figure(suite.runs, target / f"{suite.name}-learning.png"),
            paths_figure(suite.runs, target / f"{suite.name}-paths.png"),
        ):
            if path is not None:
                console.print(f"wrote {path}", soft_wrap=True)


def _can_create(path: Path) -> None:
    """Check, creating nothing, that ``path`` could be made: its nearest existing
    ancestor is a writable directory (a run directory is made only once the inputs
    are known to be good, so a mistake leaves nothing behind)."""
    import os

    ancestor = path
    while not ancestor.exists() and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise InputError(f"{path}: cannot write there ({ancestor} is not a directory)")
    if not os.access(ancestor, os.W_OK):
        raise InputError(f"{path}: cannot write there ({ancestor} is not writable)")


def _writable(path) -> None:
    """Create a file's folder (as a user expects of -o a/b.png) and check that it can
    be written, before any work: a place that cannot is an InputError."""
    import os

    try:
        path.parent.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise InputError(f"{path}: cannot write there ({err.strerror})") from None
    if not os.access(path.parent, os.W_OK) or (path.exists() and path.is_dir()):
        raise InputError(f"{path}: cannot write there")


def _training_progress() -> Progress:
    return _progress("episodes {task.fields[episodes]}  best laps {task.fields[laps]}")


def _progress(fields: str = "laps {task.fields[laps]}") -> Progress:
    """A progress bar on stderr; ``fields`` shows the task's extra fields."""
    return Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn(fields),
        TimeElapsedColumn(),
        console=errors,
        transient=True,
    )


def main() -> None:
    """Console entry point."""
    app(prog_name="lkbench")


if __name__ == "__main__":
    sys.exit(main())
