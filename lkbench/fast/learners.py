"""What a batched learner of the fast path offers, and the learners by algorithm.

A batch learner trains B agents at once, agent b on env b of a
:class:`lkbench.fast.env.FastVecEnv`; each agent keeps its own parameters, experience
and random stream, so a batch of B is B independent runs.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from importlib import import_module
from typing import Any, Protocol

import gymnasium as gym
import numpy as np

from lkbench.core.errors import InputError


class BatchLearner(Protocol):
    """B agents trained side by side, one env each."""

    def begin(self, obs: np.ndarray) -> None:
        """The first observations of every env (after their seeded resets)."""

    def act(self, step: int, total_steps: int) -> np.ndarray:
        """Every agent's exploring SCR action for step ``step`` (1-based), B x 3."""

    def learn(
        self, obs: np.ndarray, reward: np.ndarray, terminated: np.ndarray, truncated: np.ndarray
    ) -> None:
        """Learn from the step just taken (before any ended env is reset)."""

    def restart(self, b: int, obs: np.ndarray) -> None:
        """Env b was reset: its first observation."""

    def policy(self, b: int) -> Callable[[np.ndarray], np.ndarray]:
        """Agent b's deterministic policy as it stands, observations (N x d) -> SCR
        actions (N x 3): the actions its exported agent (``agent``) takes, in the
        learner's own code (the learning curve's evaluations, which use it before the
        learner learns again)."""

    def agent(self, b: int, env: gym.Env) -> Any:
        """Agent b as the reference path's agent on ``env`` (evaluate, save)."""


#: The algorithms with a batched learner, and where it lives.
BATCH_LEARNERS = {
    "qlearn": "lkbench.fast.qlearn:BatchQLearning",
    "dqn": "lkbench.fast.dqn:BatchDQN",
    "dqn-noreplay": "lkbench.fast.online_dqn:noreplay_learner",
    "ddac": "lkbench.fast.ddpg:BatchTD3",
    "td3": "lkbench.fast.ddpg:BatchTD3",
    "sac": "lkbench.fast.sac:BatchSAC",
}


def batch_learner(
    algo: str, feature_names: tuple[str, ...], params: Any, seeds: Sequence[int]
) -> BatchLearner:
    """The batched learner of an algorithm, for agents of these seeds."""
    target = BATCH_LEARNERS.get(algo)
    if target is None:
        raise InputError(
            f"{algo} has no batched learner on the fast path yet (it has: "
            f"{', '.join(BATCH_LEARNERS)}); run it on the reference path"
        )
    module, name = target.split(":")
    return getattr(import_module(module), name)(feature_names, params, seeds)
