"""Training several runs at once on the fast path: one process, one batch of envs.

:func:`train_batch` trains runs that share an algorithm, a scenario, a budget and
their settings and differ in seed and termination scheme (a suite's cells of one
algorithm on one scenario), each into its own run directory with the same files as
:func:`lkbench.run.train.train` writes (config.json says ``"path": "fast"``), so that
everything downstream (evaluation, records, leaderboards) reads them unchanged.
Episode rows, learning curves (evaluated at the first reset at or after each point,
as :mod:`lkbench.run.curve` does) and summaries follow the reference trainer's rules.
A killed batch resumes from its checkpoint (:mod:`lkbench.run.batch_state`). Not on the
fast path: ``stop_when_learned``, TensorBoard.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from lkbench.agents.discovery import resolve
from lkbench.core.errors import InputError
from lkbench.core.jsonio import read_json, write_json
from lkbench.fast.env import FastVecEnv
from lkbench.fast.episodes import accumulate, episode_summary, new_metrics
from lkbench.fast.learners import BatchLearner, batch_learner
from lkbench.fast.rotation import FastRotationVecEnv
from lkbench.run import batch_state
from lkbench.run.batch_evaluation import evaluate_batched
from lkbench.run.curve import CurvePoints, curve_steps, write_curve
from lkbench.run.evaluation import evaluate
from lkbench.run.provenance import run_info
from lkbench.run.rundir import RunDir
from lkbench.run.train import (
    Convergence,
    EpisodeRows,
    TrainConfig,
    env_options,
    episode_row,
    evaluation_config,
    make_env,
    read_episode_rows,
    resolved_config,
    run_scenario,
    run_summary,
)
from lkbench.scenario.tracksets import is_track_set, track_set

#: What the runs of one batch share (everything but seed, scheme and directory).
SHARED = (
    "algo", "scenario", "steps", "hp", "features", "reward", "learned_laps",
    "max_episode_steps", "curve_points", "curve_episodes", "grip_band",
)  # fmt: skip


def check_batch(configs: Sequence[TrainConfig]) -> None:
    """Refuse runs that cannot share a batch, or settings the fast path lacks."""
    if not configs:
        raise InputError("a batch needs at least one run")
    first = dataclasses.asdict(configs[0])
    for config in configs[1:]:
        other = dataclasses.asdict(config)
        differ = [key for key in SHARED if other[key] != first[key]]
        if differ:
            raise InputError(f"runs of one batch must share {', '.join(differ)}")
    for config in configs:
        if config.stop_when_learned or config.tensorboard:
            raise InputError("the fast path has no stop_when_learned and no TensorBoard")
        if config.noise_band is not None:
            raise InputError("noise bands are on the reference path only")


def batch_env(first: TrainConfig, terminations: list[str]) -> FastVecEnv | FastRotationVecEnv:
    """The batch's envs: one scenario's, or (a track set) each env on its rotation."""
    options: dict[str, Any] = env_options(dataclasses.asdict(first)) | {
        "termination": terminations, "grip_band": first.grip_band,
    }  # fmt: skip
    if is_track_set(first.scenario):
        return FastRotationVecEnv(
            track_set(first.scenario), len(terminations), first.scenario, first.learned_laps,
            **options,
        )  # fmt: skip
    return FastVecEnv(run_scenario(dataclasses.asdict(first)), len(terminations), **options)


def train_batch(
    configs: Sequence[TrainConfig],
    on_step: Callable[[int, list[Convergence]], None] | None = None,
    resume: bool = False,
    checkpoint_every_s: float | None = None,
    device: str = "cpu",
) -> list[dict[str, Any]]:
    """Train every run of ``configs`` at once on the fast path; their summaries.
    ``resume``: continue from the batch's checkpoint (:mod:`lkbench.run.batch_state`)
    when it has one, keeping the episodes and curve points finished before it;
    ``checkpoint_every_s``: None for :func:`lkbench.run.batch_state.checkpoint_interval`;
    ``device``: where the torch learners (DQN, DDAC, TD3, SAC) compute, ``cuda`` for a
    GPU (config.json records it; a resumed batch stays where it began). The envs and
    the exported agents are on the CPU, and a GPU's products round otherwise than the
    CPU's, so a GPU run is another sample of the algorithm, not the CPU run's bits."""
    check_batch(configs)
    every_s = (
        batch_state.checkpoint_interval() if checkpoint_every_s is None else checkpoint_every_s
    )
    contestant = resolve(configs[0].algo)
    if contestant.identity():
        raise InputError(
            f"{contestant.name} ({contestant.origin}): the fast path runs the built-in "
            "agents only; run it on the reference path"
        )
    configs = [dataclasses.replace(c, algo=contestant.name) for c in configs]
    first, runs = configs[0], [RunDir(Path(c.out)) for c in configs]
    recorded = [dataclasses.asdict(c) for c in configs]
    state = batch_state.load(recorded, first.out) if resume else None
    if state is None:
        state, total = _fresh_state(configs, runs, contestant, recorded, device)
    else:
        total = int(state.convergences[0].total_steps)
        for run in runs:  # config.json says when the run resumed, as train --resume's
            config = read_json(run.config)
            resumed = {"at_step": state.step, "run": run_info()}
            write_json(run.config, config | {"resumed": [*config.get("resumed", []), resumed]})
        for curve in state.curves:
            write_curve(curve.path, curve.rows)
    vec, learner = state.vec, state.learner
    sc = vec.scenario
    kept = [read_episode_rows(run.episodes)[:n] if state.step else [] for run, n in
            zip(runs, state.episodes, strict=True)]  # fmt: skip
    rows = [EpisodeRows(run.episode_log(), k) for run, k in zip(runs, kept, strict=True)]
    # the evaluation's conditions, for the curves; its feature names and tiles make
    # each saved agent
    eval_env = make_env(dataclasses.asdict(evaluation_config(first)) | {"path": "fast"})
    curve_envs = evaluation_envs(first) if state.curves else None
    metrics, episodes, convergences, curves = (
        state.metrics, state.episodes, state.convergences, state.curves
    )  # fmt: skip
    policy_dt = sc.episode.policy_dt
    start = time.perf_counter() - state.wall_time_s
    last_checkpoint = time.monotonic()
    try:
        for step in range(state.step + 1, total + 1):
            actions = learner.act(step, total)
            obs, reward, terminated, truncated, cause = vec.step(actions)
            accumulate(metrics, vec.scr, actions[:, 0], reward)
            learner.learn(obs, reward, terminated, truncated)
            for b in np.flatnonzero(terminated | truncated).tolist():
                summary = episode_summary(metrics[b], vec.scr[b], int(cause[b]), policy_dt)
                row = episode_row(summary, episodes[b], step, time.perf_counter() - start)
                rows[b].write(row)
                convergences[b](row)
                episodes[b] += 1
                metrics[b] = new_metrics(1)[0]
                point = curves[b].due(step) if curves else 0
                if point:
                    result = curve_evaluation(
                        learner, b, curve_envs, eval_env, first.curve_episodes
                    )
                    curves[b].add(point, step, result)
                learner.restart(b, vec.reset_env(b))
            if on_step is not None:
                on_step(step, convergences)
            if time.monotonic() - last_checkpoint >= every_s and step < total:
                state.step, state.wall_time_s = step, time.perf_counter() - start
                batch_state.save(state, first.out)
                last_checkpoint = time.monotonic()
    finally:
        for log in rows:
            log.close()
    wall = time.perf_counter() - start
    summaries = []
    for b, (config, run) in enumerate(zip(configs, runs, strict=True)):
        model = learner.agent(b, eval_env).save(run.path)
        summary = run_summary(config, sc.name, convergences[b], total, wall, total / wall, model)
        run.finish(summary)
        summaries.append(summary)
    batch_state.remove(first.out)
    return summaries


def evaluation_envs(first: TrainConfig) -> FastVecEnv | None:
    """The learning curve's evaluation episodes as the envs of one batch (a track set:
    None, its curve is evaluated episode by episode on its rotation)."""
    if is_track_set(first.scenario):
        return None
    c = dataclasses.asdict(evaluation_config(first))
    return FastVecEnv(run_scenario(c), c["curve_episodes"], **env_options(c))


def curve_evaluation(
    learner: BatchLearner, b: int, envs: FastVecEnv | None, eval_env: Any, episodes: int
) -> dict[str, Any]:
    """Agent b evaluated at a curve point: its policy on the batched evaluation
    envs (:func:`lkbench.run.batch_evaluation.evaluate_batched`), or (a track set) the
    exported agent on the rotation's env, as the final evaluation does it."""
    if envs is None:
        return evaluate(eval_env, learner.agent(b, eval_env), episodes=episodes)
    return evaluate_batched(envs, learner.policy(b))


def _fresh_state(
    configs: list[TrainConfig],
    runs: list[RunDir],
    contestant: Any,
    recorded: list[dict],
    device: str,
) -> tuple[batch_state.BatchState, int]:
    """A batch at its start: the envs reset with their seeds, the runs' config.json
    written, nothing learned; and the budget."""
    first = configs[0]
    vec = batch_env(first, [c.termination for c in configs])
    sc = vec.scenario
    params = contestant.hyperparameters(sc.name, first.hp)
    total = first.steps or params.total_steps
    params = dataclasses.replace(params, total_steps=total)
    seeds = [c.seed for c in configs]  # the learner first: it checks the device
    learner = batch_learner(contestant.name, vec.features.names, params, seeds, device)
    for config, run in zip(configs, runs, strict=True):
        run.path.mkdir(parents=True, exist_ok=True)
        run.summary.unlink(missing_ok=True)
        resolved = resolved_config(config, vec, params, contestant) | {
            "path": "fast", "device": device,
        }  # fmt: skip
        write_json(run.config, resolved | {"run": run_info()})
    curves = (
        [CurvePoints(curve_steps(total, first.curve_points), run.curve) for run in runs]
        if first.curve_points
        else []
    )
    learner.begin(vec.reset([c.seed for c in configs]).copy())
    state = batch_state.BatchState(
        configs=recorded, step=0, wall_time_s=0.0, learner=learner, vec=vec,
        metrics=new_metrics(len(configs)), episodes=[0] * len(configs),
        convergences=[Convergence(sc.episode.learned_laps, total) for _ in configs],
        curves=curves,
    )  # fmt: skip
    return state, total
