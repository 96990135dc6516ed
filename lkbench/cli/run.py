"""``lkbench algos``, ``drive``, ``train`` and ``eval``: one run at a time."""

from __future__ import annotations

import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from lkbench.agents.builtin import BUILTINS
from lkbench.cli.common import (
    RUNS_RESULTS,
    GripOption,
    NoiseOption,
    NoisyOption,
    ScenarioArg,
    TerminationOption,
    console,
    errors,
    fail,
    parse_band,
    progress,
    step_bar,
    user_errors,
)
from lkbench.core.errors import InputError
from lkbench.run.checkpoints import CHECKPOINT_EVERY_S
from lkbench.task.rewards import DEFAULT_REWARD, REWARDS

if TYPE_CHECKING:
    from lkbench.run.rundir import RunDir

#: Evaluation episodes of a run or a submission (on a track set: one a track).
DEFAULT_EVAL_EPISODES = 3


def list_algorithms(
    scenario: Annotated[
        str, typer.Option(help="Show the defaults that apply on this scenario.")
    ] = "racetrack",
) -> None:
    """List every contestant (the built-ins and those installed packages register),
    where it comes from, and the settings it trains with on a scenario.

    Your own algorithm enters as --algo package.module:factory or
    --algo path/to/file.py:factory (docs/contestants.md)."""
    from lkbench.agents.discovery import contestant_lines
    from lkbench.scenario import load

    with user_errors():
        lines = contestant_lines(load(scenario).name)
    for line in lines:
        console.print(line, soft_wrap=True)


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
    from lkbench.agents.scripted import make_policy, scripted_policy
    from lkbench.core.paths import ensure_writable
    from lkbench.run.evaluation import run_episode
    from lkbench.task.env import LaneKeepingEnv
    from lkbench.task.render import check_video_path, write_video

    with user_errors():
        if video is not None:
            check_video_path(Path(video))
            ensure_writable(Path(video))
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
    with step_bar(f"{env.scenario.name} / {policy}", env.max_steps) as hook:
        record = run_episode(env, pilot, seed, on_step=hook, frames=frames)
    elapsed = time.perf_counter() - start
    env.close()
    if video is not None and frames is not None:
        with progress("") as bar:
            task = bar.add_task(f"writing {video}", total=len(frames))
            write_video(
                frames,
                Path(video),
                env.metadata["render_fps"],
                on_frame=lambda k: bar.update(task, completed=k),
            )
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


def train(
    out: Annotated[str, typer.Option(help="Run directory to write.")],
    algo: Annotated[
        str | None,
        typer.Option(
            help=f"Algorithm: {', '.join(BUILTINS)}, an installed one, or your own as "
            "package.module:factory or file.py:factory (lkbench algos)."
        ),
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
    grip: GripOption = None,
    noise: NoiseOption = None,
) -> None:
    """Train one agent; write config.json, episodes.csv, the model and summary.json.

    An existing non-empty --out is refused (a run directory never mixes two runs)
    unless --force deletes it first, or --resume continues it. A checkpoint (model,
    replay memory, random generators, episodes so far) is written atomically every
    --checkpoint-every seconds, so a killed run loses at most that much."""
    import dataclasses

    from lkbench.agents import one_thread_per_process

    one_thread_per_process()  # before torch loads
    from lkbench.agents.base import TrainingDiverged, parse_overrides
    from lkbench.core.paths import check_creatable
    from lkbench.run.rundir import RunDir
    from lkbench.run.train import TrainConfig, resume_config
    from lkbench.run.train import train as train_cell

    target = Path(out)
    with user_errors():
        RunDir(target).make_room(force=force, resume=resume)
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
            check_creatable(RunDir(target).config)
            config = TrainConfig(
                algo=algo,
                scenario=scenario,
                out=target,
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
                grip_band=parse_band(grip),
                noise_band=parse_band(noise, "--noise"),
            )
        with progress("episodes {task.fields[episodes]}  best laps {task.fields[laps]}") as bar:
            task = bar.add_task(
                f"{config.algo} on {config.scenario}", total=steps, episodes=0, laps=0
            )
            show = _training_reporter(bar, task)
            try:
                summary = train_cell(config, on_step=show, resume=resume)
            except TrainingDiverged as err:
                fail(f"error: training diverged: {err}", code=1)
    conv = summary["converged_episode"]
    console.print(
        f"[bold]{summary['algo']}[/bold] {summary['scenario']} {config.termination} "
        f"seed={config.seed}: {summary['episodes']} episodes, best {summary['best_laps']} "
        f"laps, learned ({summary['learned_laps']} laps) "
        + (
            f"at episode {conv} (step {summary['converged_step']})"
            if conv is not None
            else "not within the budget"
        )
        + f"; {summary['steps_trained']:,} steps trained, {summary['steps_per_s']:.0f} steps/s"
        + f" -> {out}",
        soft_wrap=True,
    )


def _training_reporter(bar: Any, task: Any) -> Any:
    """The on_step hook of ``train``: the progress bar on a terminal, one line per
    episode in a log file."""
    logged = [0]

    def show(step: int, conv: Any) -> None:
        if not errors.is_terminal and conv.episodes > logged[0]:
            logged[0] = conv.episodes
            row = conv.last
            print(
                f"episode {row['episode']}: {row['steps']} steps, laps {row['laps']}, "
                f"return {row['return']:.1f}, {row['cause']}; step {step:,} of "
                f"{conv.total_steps:,}, best laps {conv.best_laps}",
                file=sys.stderr,
                flush=True,
            )
        if step % 50 == 0:
            bar.update(
                task,
                completed=step,
                total=conv.total_steps,
                episodes=conv.episodes,
                laps=conv.best_laps,
            )

    return show


def evaluate_run(
    run_dir: Annotated[
        str | None, typer.Argument(help="A run directory written by lkbench train.")
    ] = None,
    episodes: Annotated[
        int | None, typer.Option(min=1, help="Evaluation episodes (fixed seeds; default 3).")
    ] = None,
    scenario: Annotated[
        str | None,
        typer.Option(
            help="Evaluate on another scenario (with the run's feature set), or on a set of "
            "generated tracks (gen-medium[0:50]: scored against the reference driver, "
            "written to RUN/eval-gen-medium-0-50/tracks.json; one episode a track unless "
            "--episodes is given)."
        ),
    ] = None,
    out: Annotated[
        str | None, typer.Option(help="Where to write eval.json (default: the run directory).")
    ] = None,
    video: Annotated[
        str | None,
        typer.Option(help="Directory to write a video of each episode (episode-<k>.mp4)."),
    ] = None,
    policy: Annotated[
        str | None,
        typer.Option(
            help="Evaluate a policy trained elsewhere instead of a run: file.py:function "
            "or package.module:function (observation -> action), an SB3 model.zip "
            "(continuous actions) or a TorchScript .pt; needs --scenario. Its record goes "
            "to RESULTS/submitted/ and the leaderboard's 'submitted' section."
        ),
    ] = None,
    name: Annotated[
        str | None, typer.Option(help="The submission's name (default: from --policy).")
    ] = None,
    trained_by: Annotated[
        str | None, typer.Option(help="Who trained the policy (recorded as given).")
    ] = None,
    features: Annotated[
        str | None, typer.Option(help="The policy's feature set (default: the scenario's).")
    ] = None,
    results: Annotated[
        str, typer.Option(help="Results directory of a --policy submission.")
    ] = RUNS_RESULTS,
    allow_dirty: Annotated[
        bool,
        typer.Option(
            help="A --policy submission from uncommitted lkbench/ code: its record says so."
        ),
    ] = False,
    grip: GripOption = None,
    noise: NoiseOption = None,
    path: Annotated[
        str | None,
        typer.Option(
            help="Drive the run on this path (reference: highway-env or SUMO; fast: "
            "lkbench.fast) instead of the one it trained on, written to RUN/eval-on-PATH/: "
            "whether two paths' results part in training or in the evaluation's traffic "
            "(docs/fast-path.md)."
        ),
    ] = None,
) -> None:
    """Evaluate a trained agent (a run directory) or a submitted policy (--policy) with
    deterministic actions on the fixed evaluation seeds."""

    from lkbench.agents import one_thread_per_process

    one_thread_per_process()
    if policy is not None:
        count = episodes or DEFAULT_EVAL_EPISODES
        _submit(policy, scenario, Path(results), name, trained_by, count, features, allow_dirty)
        return
    if run_dir is None:
        fail("give a run directory, or --policy SPEC --scenario S")
    from lkbench.core.paths import ensure_writable
    from lkbench.run.evaluation import evaluate
    from lkbench.run.rundir import EvalDir, RunDir
    from lkbench.run.train import load_run
    from lkbench.scenario.tracksets import is_track_set

    run = RunDir(Path(run_dir))
    if not run.finished:
        fail(f"{run.path}: not a finished run directory (no summary.json)")
    with user_errors():
        bands: dict[str, Any] = {
            "grip_band": parse_band(grip),
            "noise_band": parse_band(noise, "--noise"),
        }
    other_path = _other_path(run, path)
    if scenario is not None and is_track_set(scenario):
        if video is not None:
            fail("--video: a track set is evaluated without videos (give one track)")
        if other_path is not None:
            fail("--path: generated tracks have no opponents, so both paths drive them alike")
        _evaluate_on_tracks(run, scenario, episodes or 1, out, bands)
        return
    episodes = episodes or DEFAULT_EVAL_EPISODES
    with user_errors():
        if video is not None:
            ensure_writable(Path(video) / "episode-0.mp4")
        render = "rgb_array" if video else None
        cfg, agent, env = load_run(run.path, scenario, render, **bands, path=other_path)
    target = (
        EvalDir(Path(out)) if out else run.evaluation(scenario and env.scenario.name, other_path)
    )
    with user_errors(), step_bar(f"evaluating {run.path}", episodes * env.max_steps) as hook:
        ensure_writable(target.result)
        result = evaluate(
            env, agent, episodes=episodes, out=target.path,
            video_dir=Path(video) if video else None, on_step=hook,
        )  # fmt: skip
    env.close()
    console.print(f"{cfg['algo']} {_means(result)} -> {target.result}", soft_wrap=True)


def _other_path(run: RunDir, path: str | None) -> str | None:
    """``--path``, checked, when it is not the path the run trained on (else None)."""
    from lkbench.bench.suites import PATHS
    from lkbench.core.jsonio import read_json

    if path is None:
        return None
    if path not in PATHS:
        fail(f"--path: choose one of {', '.join(PATHS)}, not {path!r}")
    return None if path == read_json(run.config).get("path", "reference") else path


def _evaluate_on_tracks(
    run: RunDir, spec: str, episodes: int, out: str | None, bands: dict[str, Any]
) -> None:
    """``eval RUN --scenario gen-medium[0:50]``: the run on every track of the set."""
    from lkbench.run.generalization import TRACKS_FILE, evaluate_on_tracks, set_directory_name
    from lkbench.scenario.tracksets import track_set

    target = Path(out) if out else run.path / set_directory_name(spec)
    with user_errors():
        tracks = track_set(spec)
        with progress("{task.fields[track]}") as bar:
            task = bar.add_task(f"{spec}: tracks", total=len(tracks), track="")
            result = evaluate_on_tracks(
                run.path, spec, episodes, target,
                on_track=lambda name: bar.update(task, advance=1, track=name), **bands,
            )  # fmt: skip
    console.print(
        f"{run.path} on {spec} ({result['tracks']} tracks, {episodes} episode(s) each): "
        f"score {result['score_mean']:.2f} of the reference driver's distance on the road "
        f"(median {result['score_median']:.2f}; at least half of it on "
        f"{result['half_share']:.0%} of the tracks) -> {target / TRACKS_FILE}",
        soft_wrap=True,
    )


def _submit(
    policy: str,
    scenario: str | None,
    results: Path,
    name: str | None,
    trained_by: str | None,
    episodes: int,
    features: str | None,
    allow_dirty: bool,
) -> None:
    """``eval --policy``: evaluate and record a policy trained elsewhere."""
    from lkbench.bench.submissions import submit
    from lkbench.scenario import load

    if scenario is None:
        fail("--policy needs --scenario (a bundled name or a scenario file)")
    with user_errors():
        total = episodes * load(scenario).episode.max_steps
    with user_errors(), step_bar(f"evaluating {policy}", total) as hook:
        directory, record = submit(
            policy, scenario, results, name, trained_by, episodes, features, allow_dirty,
            on_step=hook,
        )  # fmt: skip
    result = record["eval"] | {"scenario": record["cell"]["scenario"], "termination": "none"}
    console.print(f"{record['cell']['name']} {_means(result)} -> {directory}", soft_wrap=True)


def _means(result: dict[str, Any]) -> str:
    m = result["mean"]
    return (
        f"on {result['scenario']} ({result['termination']}), "
        f"{len(result['per_episode'])} episodes: laps {m['laps']:.1f}, "
        f"lap time {m['last_lap_time_s']:.1f} s, mean |trackPos| {m['mean_abs_track_pos']:.3f}, "
        f"off track {m['off_track_share']:.1%}, learned {m['learned_share']:.0%}"
    )


def register(app: typer.Typer) -> None:
    app.command("algos")(list_algorithms)
    app.command()(drive)
    app.command()(train)
    app.command("eval")(evaluate_run)
