"""What a batched learner of the fast path offers, and the learners by algorithm.

A batch learner trains B agents at once, agent b on env b of a
:class:`lkbench.fast.env.FastVecEnv`; each agent keeps its own parameters, experience
and random stream, so a batch of B is B independent runs.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from importlib import import_module
from typing import TYPE_CHECKING, Any, Protocol

import gymnasium as gym
import numpy as np

from lkbench.core.errors import InputError

if TYPE_CHECKING:
    import torch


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


#: The learners whose networks are torch's, and so can compute on a GPU; the others
#: are numba code on the CPU (the Q-table, the sparse learner of DQN without replay).
TORCH_LEARNERS = ("dqn", "ddac", "td3", "sac")


def batch_learner(
    algo: str,
    feature_names: tuple[str, ...],
    params: Any,
    seeds: Sequence[int],
    device: str = "cpu",
) -> BatchLearner:
    """The batched learner of an algorithm, for agents of these seeds, its networks on
    ``device`` (a torch device name: ``cpu``, ``cuda``, ``cuda:1``...)."""
    target = BATCH_LEARNERS.get(algo)
    if target is None:
        raise InputError(
            f"{algo} has no batched learner on the fast path yet (it has: "
            f"{', '.join(BATCH_LEARNERS)}); run it on the reference path"
        )
    module, name = target.split(":")
    learner = getattr(import_module(module), name)
    if algo not in TORCH_LEARNERS:
        if torch_device(device).type != "cpu":
            raise InputError(
                f"device {device}: {algo}'s batched learner runs on the CPU (numba); "
                f"a GPU serves {', '.join(TORCH_LEARNERS)}"
            )
        return learner(feature_names, params, seeds)
    return learner(feature_names, params, seeds, torch_device(device))


def torch_device(name: str) -> torch.device:
    """The torch device ``name`` names, checked to be on this machine (an InputError
    otherwise: a GPU is never needed, so asking for a missing one is the user's
    mistake)."""
    import torch

    try:
        device = torch.device(name)
    except RuntimeError as err:
        raise InputError(f"device {name!r}: {err}") from None
    if device.type == "cpu":
        return device
    if device.type != "cuda":
        raise InputError(f"device {name}: the fast path computes on cpu or cuda")
    if not torch.cuda.is_available():
        raise InputError(f"device {name}: this machine has no CUDA GPU torch can use")
    if (device.index or 0) >= torch.cuda.device_count():
        raise InputError(f"device {name}: this machine has {torch.cuda.device_count()} CUDA GPU(s)")
    return device
