"""The learning curve's evaluations on the fast path: an agent of a batch learner,
its evaluation episodes side by side in compiled steps.

The protocol is :func:`lkbench.run.evaluation.evaluate`'s (evaluation seed k for
episode k, the envs' scheme and episode cap, deterministic actions), and so is the
result; what differs is the cost. ``evaluate`` drives the agent a learner exports (an
SB3 model or a QLearningAgent, built for the purpose) on one
:class:`lkbench.fast.env.FastEnv`, a step and an episode at a time, with an SCRState
and Python's metrics per step. Here the episodes are the envs of one
:class:`lkbench.fast.env.FastVecEnv`, the actions are the learner's ``policy(b)`` (the
exported agent's actions to the bit, in the learner's own code) and the metrics are
the batch trainer's compiled sums (:mod:`lkbench.fast.episodes`).
tests/fast/test_batch_evaluation.py shows the results equal to ``evaluate``'s of the
exported agent; ``benchmarks/curve_speed.py`` measures the two side by side.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from lkbench.fast import kernels as k
from lkbench.fast.env import FastVecEnv
from lkbench.fast.episodes import accumulate, episode_summary, new_metrics
from lkbench.run.evaluation import EVAL_SEED_BASE, LaneRecorder, evaluation_result

#: The SCR entries the lane-keeping metrics read, in ``LaneRecorder.add_values``' order.
LANE_ENTRIES = np.array([k.TRACK_POS, k.DIST_FROM_START, k.SPEED_X, k.SPEED_Y, k.YAW, k.ANGLE,
                         k.DIST_RACED])  # fmt: skip


def evaluate_batched(vec: FastVecEnv, act: Callable[[np.ndarray], np.ndarray]) -> dict:
    """Evaluate a policy (observations N x d -> SCR actions N x 3) on every env of
    ``vec``, env k for episode k; ``evaluate``'s result (without its files)."""
    episodes = vec.num_envs
    obs = vec.reset([EVAL_SEED_BASE + e for e in range(episodes)])
    metrics = new_metrics(episodes)
    lanes = [LaneRecorder(vec.track) for _ in range(episodes)]
    summaries: list[dict | None] = [None] * episodes
    dt = vec.scenario.episode.policy_dt
    running = list(range(episodes))
    while running:
        actions = act(obs)
        obs, reward, terminated, truncated, cause = vec.step(actions)
        accumulate(metrics, vec.scr, np.asarray(actions[:, 0], dtype=np.float64), reward)
        for e in list(running):
            lanes[e].add_values(*vec.scr[e, LANE_ENTRIES].tolist())
            if terminated[e] or truncated[e]:
                summary = episode_summary(metrics[e], vec.scr[e], int(cause[e]), dt)
                summaries[e] = summary | lanes[e].metrics(dt)
                running.remove(e)
                vec.cause[e] = k.PARKED  # not stepped again until the next evaluation
    return evaluation_result(vec, [s for s in summaries if s is not None])
