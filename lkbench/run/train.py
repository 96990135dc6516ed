"""One training cell: (algorithm, scenario, termination, seed) -> a run directory.

A run directory holds ``config.json`` (the resolved configuration, the command, the
git commit, package versions, the machine), ``episodes.csv`` (one row per training
episode, written as episodes end), the model, and ``summary.json`` (the convergence
episode: the first training episode that completes the scenario's learned laps).
``summary.json`` is written last: a directory without it is an unfinished run.
"""

from __future__ import annotations

import csv
import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, cast

import gymnasium as gym
import numpy as np

from lkbench import scenario as scenario_io
from lkbench.agents.contestant import (
    Contestant,
    as_dict,
    budget,
    from_record,
    recorded_spec,
    with_budget,
)
from lkbench.agents.discovery import resolve
from lkbench.core.errors import InputError
from lkbench.core.jsonio import read_json, write_json
from lkbench.run.checkpoints import CHECKPOINT_EVERY_S, Checkpointer, latest
from lkbench.run.curve import LearningCurve, curve_steps, read_curve
from lkbench.run.evaluation import EVAL_TERMINATION
from lkbench.run.provenance import run_info
from lkbench.run.rundir import RunDir, read_rows
from lkbench.scenario import Scenario
from lkbench.scenario.tracksets import is_track_set, track_set
from lkbench.task.env import LaneKeepingEnv
from lkbench.task.metrics import EpisodeMetrics
from lkbench.task.rewards import DEFAULT_REWARD
from lkbench.task.rotation import TrackRotation
from lkbench.task.sensors import SENSOR_CONVENTION

EPISODE_FIELDS = (
    "episode", "steps", "total_steps", "return", "laps", "distance_m", "cause",
    "mean_abs_track_pos", "off_track_share", "collisions", "steer_rate_straight",
    "steer_rate_curve", "wall_time_s",
)  # fmt: skip


@dataclass(frozen=True)
class TrainConfig:
    """Everything that defines a training run (written to config.json)."""

    algo: str
    scenario: str
    out: Path
    termination: str = "none"
    seed: int = 0
    steps: int | None = None
    """Training budget in env steps; None takes the hyperparameters' total_steps."""
    hp: dict[str, Any] = field(default_factory=dict)
    """Hyperparameter overrides (``--hp key=value``)."""
    features: str | None = None
    """Feature set; None takes the scenario's."""
    reward: str = DEFAULT_REWARD
    learned_laps: int | None = None
    """Laps that count as learned; None takes the scenario's (quick runs use fewer)."""
    max_episode_steps: int | None = None
    """Episode step limit; None takes the scenario's."""
    tensorboard: str | None = None
    checkpoint_every_s: float = CHECKPOINT_EVERY_S
    """Wall seconds between checkpoints (taken at episode ends; 0: every episode)."""
    stop_when_learned: bool = False
    """End training with the first episode of the learned laps instead of spending
    the whole budget (the saved model is the policy of that moment)."""
    curve_points: int = 0
    """Evaluate the policy at this many evenly spaced points of the budget (the last
    is the final evaluation, the caller's): ``curve.csv`` (:mod:`lkbench.run.curve`)."""
    curve_episodes: int = 1
    """Evaluation episodes of each curve point."""
    grip_band: tuple[float, float] | None = None
    """Train with each episode's grip (mu) drawn from this band (None: the
    scenario's); evaluations drive the scenario's grip unless told otherwise."""
    noise_band: tuple[float, float] | None = None
    """Train with SCR's sensor noise times a factor drawn from this band each episode
    (None: the scenario's sensors); evaluations likewise unless told otherwise."""


def run_scenario(c: dict[str, Any], scenario: str | None = None) -> Scenario:
    """The scenario a run configuration drives (or ``scenario``), with its learned laps."""
    return scenario_io.with_learned_laps(
        scenario_io.load(scenario or c["scenario"]), c.get("learned_laps")
    )


def evaluation_config(config: TrainConfig) -> TrainConfig:
    """A run's configuration as its evaluations drive it: scheme none, the scenario's
    own grip and sensors (never the bands it trained on), as the final evaluation."""
    return dataclasses.replace(
        config, termination=EVAL_TERMINATION, grip_band=None, noise_band=None
    )


def env_options(c: dict[str, Any]) -> dict[str, Any]:
    """The task options of a run configuration as every env of either path takes them
    (the reference env, FastEnv, a FastVecEnv of a batch or of its evaluations)."""
    return {
        "termination": c["termination"],
        "features": c.get("features"),
        "reward": c["reward"],
        "max_steps": c.get("max_episode_steps"),
    }


def make_env(
    cfg: dict[str, Any] | TrainConfig, scenario: str | None = None, render_mode: str | None = None
) -> LaneKeepingEnv:
    """The env of a run configuration (optionally on another scenario, or rendering);
    a track set (``gen-medium[1000:1100]``) is a :class:`TrackRotation` of its tracks."""
    c = dataclasses.asdict(cfg) if isinstance(cfg, TrainConfig) else cfg
    target = scenario or c["scenario"]
    options = env_options(c)
    bands: dict[str, Any] = {"grip_band": c.get("grip_band"), "noise_band": c.get("noise_band")}
    make: Any = LaneKeepingEnv
    if c.get("path") == "fast":  # a run the fast path trained is driven on it
        from lkbench.fast.env import FastEnv

        if bands["noise_band"] is not None:
            raise InputError("noise bands are on the reference path only")
        make, bands = FastEnv, {"grip_band": bands["grip_band"]}
    if is_track_set(target):
        return TrackRotation(  # type: ignore[return-value]  # the same interface
            track_set(target), target, c.get("learned_laps"), make, **options, **bands
        )
    if make is LaneKeepingEnv:
        bands["render_mode"] = render_mode
    return make(run_scenario(c, scenario), **options, **bands)


class EpisodeRows:
    """episodes.csv, written a row at a time (flushed: a killed run keeps its rows)."""

    def __init__(self, path: Path, kept: list[dict[str, Any]] | None = None) -> None:
        self._file = path.open("w", newline="")
        self._writer = csv.DictWriter(self._file, fieldnames=EPISODE_FIELDS)
        self._writer.writeheader()
        self._writer.writerows(kept or [])
        self._file.flush()

    def write(self, row: dict[str, Any]) -> None:
        self._writer.writerow(row)
        self._file.flush()

    def close(self) -> None:
        self._file.close()


def episode_row(
    summary: dict[str, Any], episode: int, total_steps: int, wall_time_s: float
) -> dict[str, Any]:
    """An episodes.csv row: the episode's metrics, its index, the steps so far."""
    row = {k: v for k, v in summary.items() if k in EPISODE_FIELDS}
    return row | {
        "episode": episode,
        "total_steps": total_steps,
        "wall_time_s": round(wall_time_s, 3),
    }


class EpisodeLog(gym.Wrapper):
    """Appends one row to episodes.csv at the end of every training episode."""

    def __init__(
        self,
        env: LaneKeepingEnv,
        path: Path,
        on_episode: Callable[[dict[str, Any]], None] | None = None,
        kept: list[dict[str, Any]] | None = None,
        total_steps: int = 0,
        wall_time_s: float = 0.0,
    ) -> None:
        """``kept``: the rows of a resumed run's finished episodes (rewritten first,
        dropping any row after its checkpoint), at ``total_steps`` and ``wall_time_s``."""
        super().__init__(env)
        self._rows = EpisodeRows(path, kept)
        self._on_episode = on_episode
        self._episode = len(kept or [])
        self._total_steps = total_steps
        self._start = time.perf_counter() - wall_time_s
        self.ended = False
        """Whether the last step ended an episode (checkpoints are taken then)."""
        self.rng_at_end: dict[str, Any] = {}
        """The env's generator's state when the last episode ended (before its reset)."""
        self._metrics = EpisodeMetrics(env.scenario.episode.policy_dt)

    @property
    def episodes(self) -> int:
        return self._episode

    @property
    def total_steps(self) -> int:
        return self._total_steps

    @property
    def wall_time_s(self) -> float:
        return time.perf_counter() - self._start

    def reset(self, **kwargs: Any):
        self._metrics = EpisodeMetrics(cast(Any, self.env.unwrapped).scenario.episode.policy_dt)
        return self.env.reset(**kwargs)

    def step(self, action: np.ndarray):
        obs, reward, terminated, truncated, info = self.env.step(action)
        self._total_steps += 1
        self._metrics.update(info["scr"], float(action[0]), float(reward), info["termination"])
        self.ended = terminated or truncated
        if self.ended:
            # The env's generator now, before the learner resets the env (SB3 resets it
            # inside its step): a checkpoint restores it, and the resumed learner's
            # first reset then starts the episode the uninterrupted run started.
            self.rng_at_end = cast(Any, self.env.unwrapped).np_random.bit_generator.state
            row = episode_row(
                self._metrics.summary(), self._episode, self._total_steps, self.wall_time_s
            )
            self._rows.write(row)
            if self._on_episode is not None:
                self._on_episode(row)
            self._episode += 1
        return obs, reward, terminated, truncated, info

    def close(self) -> None:
        self._rows.close()
        super().close()


@dataclass
class Convergence:
    """Watches episode rows for the first one that completes the learned laps."""

    learned_laps: int
    total_steps: int | None = None
    """The training budget, for progress bars."""
    episode: int | None = None
    step: int | None = None
    episodes: int = 0
    best_laps: int = 0
    last: dict[str, Any] = field(default_factory=dict)

    def __call__(self, row: dict[str, Any]) -> None:
        self.episodes += 1
        self.best_laps = max(self.best_laps, int(row["laps"]))
        self.last = row
        if self.episode is None and row["laps"] >= self.learned_laps:
            self.episode, self.step = int(row["episode"]), int(row["total_steps"])


def train(
    config: TrainConfig,
    on_step: Callable[[int, Convergence], None] | None = None,
    resume: bool = False,
) -> dict[str, Any]:
    """Train one cell into ``config.out``; return the summary (also summary.json).

    ``resume`` continues a killed run of the same configuration (:func:`resume_config`)
    from its last checkpoint, keeping the episodes finished before it."""
    contestant = resolve(config.algo)
    config = dataclasses.replace(config, algo=contestant.name)  # records name it by its name
    if config.tensorboard:
        _require_tensorboard()
    out = Path(config.out)
    run = RunDir(out)
    checkpoint, state = latest(out) if resume else (None, None)
    env = make_env(config)
    params = contestant.hyperparameters(env.scenario.name, config.hp)
    total = config.steps or budget(params)
    if not total:
        raise InputError(f"{contestant.name} has no total_steps in its settings: give --steps")
    params = with_budget(params, total)  # the record says the budget used
    out.mkdir(parents=True, exist_ok=True)
    run.summary.unlink(missing_ok=True)
    if state is None:
        resolved = resolved_config(config, env, params, contestant)
        write_json(run.config, resolved | {"run": run_info()})
        kept: list[dict[str, Any]] = []
    else:
        recorded = read_json(run.config)
        resumed = {"at_step": state.step, "episodes_kept": state.episodes, "run": run_info()}
        recorded["resumed"] = [*recorded.get("resumed", []), resumed]
        write_json(run.config, recorded)
        kept = read_episode_rows(run.episodes)[: state.episodes]

    convergence = Convergence(env.scenario.episode.learned_laps, total)
    for row in kept:
        convergence(row)
    start_step = state.step if state else 0
    logged = EpisodeLog(
        env, run.episode_log(), convergence, kept, start_step, state.wall_time_s if state else 0
    )
    training_env: gym.Env = logged
    curve = None
    if config.curve_points:
        evaluated = evaluation_config(config)
        curve = LearningCurve(
            logged,
            curve_steps(total, config.curve_points),
            config.curve_episodes,
            lambda: make_env(evaluated),
            run.curve,
            [row for row in read_curve(run.curve) if row["step"] <= start_step] if state else [],
            lambda: logged.total_steps,
        )
        training_env = curve
    if checkpoint is None:
        agent = contestant.build(training_env, params, config.seed, config.tensorboard)
    else:
        agent = contestant.load(checkpoint, training_env, params)
        agent.restore_checkpoint(checkpoint)
        assert state is not None  # a checkpoint comes with its state
        env.np_random.bit_generator.state = state.env_rng
    if curve is not None:
        curve.policy = agent
    checkpoints = Checkpointer(out, agent, env, config.checkpoint_every_s)
    start = time.perf_counter()
    trained = [start_step]

    def callback(step: int) -> bool:
        trained[0] = step
        if on_step is not None:
            on_step(step, convergence)
        checkpoints.after_step(step, logged)
        return not (config.stop_when_learned and convergence.episode is not None)

    try:
        agent.learn(total, callback, start_step, on_boundary=checkpoints.at_boundary)
    finally:
        training_env.close()
    elapsed = time.perf_counter() - start
    model = agent.save(out)
    checkpoints.remove()
    summary = run_summary(
        config, env.scenario.name, convergence, trained[0], logged.wall_time_s,
        (trained[0] - start_step) / elapsed, model,
    )  # fmt: skip
    run.finish(summary)
    return summary


def resolved_config(
    config: TrainConfig, env: Any, params: Any, contestant: Contestant
) -> dict[str, Any]:
    """What config.json records of a run: its configuration with every default made
    explicit (the budget, the scenario file, the feature set, the episode cap, the
    resolved hyperparameters), the sensor convention, the contestant by its name and,
    for one from outside lkbench, where it came from (:meth:`Contestant.identity`)."""
    return (
        dataclasses.asdict(config)
        | contestant.identity()
        | {
            "out": str(config.out),
            "steps": budget(params),
            "scenario_file": env.scenario.source,
            "features": env.features.name,
            "learned_laps": env.scenario.episode.learned_laps,
            "max_episode_steps": env.max_steps,
            "hyperparameters": as_dict(params),
            "sensor_convention": SENSOR_CONVENTION,
        }
    )


def run_summary(
    config: TrainConfig,
    scenario: str,
    convergence: Convergence,
    steps_trained: int,
    wall_time_s: float,
    steps_per_s: float,
    model: Path,
) -> dict[str, Any]:
    """summary.json of a finished run: what it trained and when it converged."""
    return {
        "algo": config.algo,
        "scenario": scenario,
        "termination": config.termination,
        "seed": config.seed,
        "steps": convergence.total_steps,
        "steps_trained": steps_trained,
        "episodes": convergence.episodes,
        "learned_laps": convergence.learned_laps,
        "converged_episode": convergence.episode,
        "converged_step": convergence.step,
        "best_laps": convergence.best_laps,
        "wall_time_s": round(wall_time_s, 2),
        "steps_per_s": round(steps_per_s, 1),
        "model": model.name,
    }


def resume_config(run_dir: Path) -> TrainConfig:
    """The configuration a run directory was started with (for ``train --resume``)."""
    run = RunDir(run_dir)
    if run.finished:
        raise InputError(f"{run_dir}: the run has finished (summary.json); nothing to resume")
    if not run.config.is_file():
        raise InputError(f"{run_dir}: not a run directory (no config.json) to resume")
    recorded = read_json(run.config)
    names = {f.name for f in dataclasses.fields(TrainConfig)}
    kept: dict[str, Any] = {k: v for k, v in recorded.items() if k in names}
    kept |= {"out": run_dir, "algo": recorded_spec(recorded)}
    return TrainConfig(**kept)


_INT_FIELDS = ("episode", "steps", "total_steps", "laps")
_TEXT_FIELDS = ("cause",)


def read_episode_rows(path: Path) -> list[dict[str, Any]]:
    """The rows of an episode log, with their numbers as numbers."""
    rows = read_rows(path)
    return [
        {
            k: v if k in _TEXT_FIELDS else int(v) if k in _INT_FIELDS else float(v)
            for k, v in row.items()
        }
        for row in rows
    ]


def _require_tensorboard() -> None:
    try:
        import tensorboard  # noqa: F401
    except ImportError:
        raise InputError(
            "--tensorboard needs the tensorboard package: pip install 'lkbench[tensorboard]'"
        ) from None


def check_sensor_convention(cfg: dict[str, Any], run_dir: Path) -> None:
    """Refuse a run trained with other sensor directions: its policy would be driven
    with mirrored rangefinders and opponent sectors."""
    recorded = cfg.get("sensor_convention", 1)  # runs before the field were convention 1
    if recorded != SENSOR_CONVENTION:
        raise InputError(
            f"{run_dir}: trained with sensor convention {recorded} (rangefinders and "
            f"opponent sectors counter-clockwise, mirrored against SCR); this lkbench reads "
            f"them clockwise as SCR (convention {SENSOR_CONVENTION}): retrain the run"
        )


def load_run(
    run_dir: Path,
    scenario: str | None = None,
    render_mode: str | None = None,
    termination: str | None = None,
    own_step_limit: bool = False,
    grip_band: tuple[float, float] | None = None,
    noise_band: tuple[float, float] | None = None,
    path: str | None = None,
) -> tuple[dict[str, Any], Any, LaneKeepingEnv]:
    """A finished run's config, its trained agent, and the env it drives: the run's own
    scenario, or ``scenario`` (with the run's feature set), under the run's scheme or
    ``termination``, with the run's step limit or (``own_step_limit``) the scenario's,
    and the scenario's grip and sensors or ``grip_band`` and ``noise_band`` (never the
    bands it trained on: every evaluation drives the same conditions unless told), on
    the path it trained on or ``path`` (an agent of either path drives either: the
    cross-check of docs/fast-path.md); the caller closes the env."""
    cfg = read_json(RunDir(run_dir).config)
    check_sensor_convention(cfg, run_dir)
    contestant = resolve(recorded_spec(cfg))
    params = from_record(contestant, cfg["hyperparameters"])
    driven = cfg | {
        "termination": termination or cfg["termination"],
        "grip_band": grip_band,
        "noise_band": noise_band,
        "path": path or cfg.get("path", "reference"),
    }
    if own_step_limit:
        driven["max_episode_steps"] = None
    env = make_env(driven, scenario, render_mode)
    try:
        return cfg, contestant.load(run_dir, env, params), env
    except BaseException:
        env.close()
        raise
