"""Training several runs at once on the fast path: one process, one batch of envs.

:func:`train_batch` trains runs that share an algorithm, a scenario, a budget and
their settings and differ in seed and termination scheme (a suite's cells of one
algorithm on one scenario), each into its own run directory with the same files as
:func:`lkbench.run.train.train` writes (config.json says ``"path": "fast"``), so that
everything downstream (evaluation, records, leaderboards) reads them unchanged.
Episode rows, learning curves (evaluated at the first reset at or after each point,
as :mod:`lkbench.run.curve` does) and summaries follow the reference trainer's rules.
Not on the fast path: ``stop_when_learned``, checkpoints (a batch restarts), TensorBoard.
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
from lkbench.core.jsonio import write_json
from lkbench.fast.env import FastVecEnv
from lkbench.fast.episodes import accumulate, episode_summary, new_metrics
from lkbench.fast.learners import batch_learner
from lkbench.fast.rotation import FastRotationVecEnv
from lkbench.run.curve import CurvePoints, curve_steps
from lkbench.run.evaluation import evaluate
from lkbench.run.provenance import run_info
from lkbench.run.rundir import RunDir
from lkbench.run.train import (
    Convergence,
    EpisodeRows,
    TrainConfig,
    episode_row,
    evaluation_config,
    make_env,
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
    options: dict[str, Any] = {
        "termination": terminations, "reward": first.reward, "features": first.features,
        "max_steps": first.max_episode_steps, "grip_band": first.grip_band,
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
) -> list[dict[str, Any]]:
    """Train every run of ``configs`` at once on the fast path; their summaries."""
    check_batch(configs)
    first = configs[0]
    vec = batch_env(first, [c.termination for c in configs])
    sc = vec.scenario
    contestant = resolve(first.algo)
    if contestant.identity():
        raise InputError(
            f"{contestant.name} ({contestant.origin}): the fast path runs the built-in "
            "agents only; run it on the reference path"
        )
    configs = [dataclasses.replace(c, algo=contestant.name) for c in configs]
    params = contestant.hyperparameters(sc.name, first.hp)
    total = first.steps or params.total_steps
    params = dataclasses.replace(params, total_steps=total)
    runs = [RunDir(Path(c.out)) for c in configs]
    for config, run in zip(configs, runs, strict=True):
        run.path.mkdir(parents=True, exist_ok=True)
        run.summary.unlink(missing_ok=True)
        resolved = resolved_config(config, vec, params, contestant) | {"path": "fast"}
        write_json(run.config, resolved | {"run": run_info()})
    learner = batch_learner(contestant.name, vec.features.names, params, [c.seed for c in configs])
    rows = [EpisodeRows(run.episode_log()) for run in runs]
    convergences = [Convergence(sc.episode.learned_laps, total) for _ in configs]
    curves = (
        [CurvePoints(curve_steps(total, first.curve_points), run.curve) for run in runs]
        if first.curve_points
        else []
    )
    # the evaluation's conditions, for the curves; its feature names and tiles make
    # each saved agent
    eval_env = make_env(dataclasses.asdict(evaluation_config(first)) | {"path": "fast"})
    metrics = new_metrics(len(configs))
    policy_dt = sc.episode.policy_dt
    episodes = [0] * len(configs)
    start = time.perf_counter()
    learner.begin(vec.reset([c.seed for c in configs]).copy())
    try:
        for step in range(1, total + 1):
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
                    policy = learner.agent(b, eval_env)
                    result = evaluate(eval_env, policy, episodes=first.curve_episodes)
                    curves[b].add(point, step, result)
                learner.restart(b, vec.reset_env(b))
            if on_step is not None:
                on_step(step, convergences)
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
    return summaries
