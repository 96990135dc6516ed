"""Tile-coded Q-learning: the paper's tabular learner, in numpy (no maintained library
does this).

State: Sutton-style tile coding over a few named observation entries (trackPos,
angle, speedX by default), several offset tilings hashed into a fixed-size table.
Actions: the shared :class:`ActionTiles`. Q(s, a) is linear in the active tiles;
epsilon-greedy with a linear schedule; the one-step Q-learning update

    Q(s, a) += alpha / tilings * (r + gamma * max_a' Q(s', a') - Q(s, a))

(no bootstrap from terminal states; truncation bootstraps, as it is not an end).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path

import gymnasium as gym
import numpy as np

from lkbench.agents.base import StepCallback, check_finite
from lkbench.agents.params import QLearningParams
from lkbench.agents.tiles import ActionTiles, state_tiles
from lkbench.core.jsonio import read_json, write_json
from lkbench.task.sensors import SCRState

MODEL_FILE = "qlearn.npz"
#: The exploration generator's state in a checkpoint.
RNG_FILE = "rng.json"


def linear_epsilon(p: QLearningParams, step: int, total_steps: int) -> float:
    """Linear from epsilon_start to epsilon_end over epsilon_fraction of the budget."""
    span = max(1.0, p.epsilon_fraction * total_steps)
    frac = min(1.0, step / span)
    return p.epsilon_start + frac * (p.epsilon_end - p.epsilon_start)


class QLearningAgent:
    """Tile-coded linear Q-learning over action tiles."""

    def __init__(self, env: gym.Env, params: QLearningParams, seed: int) -> None:
        self.env = env
        self.params = params
        self.seed = seed
        self.rng = np.random.default_rng(seed)
        self.actions = ActionTiles(params.steer_tiles)
        self.feature_names: tuple[str, ...] = env.get_wrapper_attr("feature_names")
        self.state_tiles = state_tiles(env, params)
        self._tiles = self.state_tiles.active
        # Q is the sum of one weight per tiling: each starts at its share of initial_q.
        initial = params.initial_q / params.tilings
        self.weights = np.full((params.table_size, self.actions.n), initial)

    def q_values(self, obs: np.ndarray) -> np.ndarray:
        return self.weights[self._tiles(obs)].sum(axis=0)

    def act(self, observation: np.ndarray, state: SCRState | None = None) -> np.ndarray:
        return self.actions.action(int(np.argmax(self.q_values(observation))))

    def _epsilon(self, step: int, total_steps: int) -> float:
        return linear_epsilon(self.params, step, total_steps)

    def learn(
        self,
        total_steps: int,
        callback: StepCallback,
        start_step: int = 0,
        on_boundary: Callable[[], None] | None = None,
    ) -> None:
        p = self.params
        env = self.env
        step_size = p.alpha / p.tilings
        obs, _ = env.reset(seed=self.seed) if start_step == 0 else env.reset()
        tiles = self._tiles(obs)
        for step in range(start_step + 1, total_steps + 1):
            q = self.weights[tiles].sum(axis=0)
            if self.rng.uniform() < self._epsilon(step, total_steps):
                a = int(self.rng.integers(self.actions.n))
            else:
                a = int(np.argmax(q))
            obs, reward, terminated, truncated, _ = env.step(self.actions.action(a))
            check_finite("observation", obs, step)
            next_tiles = self._tiles(obs)
            target = float(reward)
            if not terminated:
                target += p.gamma * float(self.weights[next_tiles].sum(axis=0).max())
            error = target - q[a]
            self.weights[tiles, a] += step_size * error
            check_finite("Q-value update", self.weights[tiles, a], step)
            tiles = next_tiles
            if terminated or truncated:
                obs, _ = env.reset()
                tiles = self._tiles(obs)
            if not callback(step):
                return
            if on_boundary is not None:  # this step's update is done
                on_boundary()

    def save(self, directory: Path) -> Path:
        path = directory / MODEL_FILE
        np.savez_compressed(path, weights=self.weights, params=json.dumps(asdict(self.params)))
        return path

    def save_checkpoint(self, directory: Path) -> None:
        self.save(directory)
        write_json(directory / RNG_FILE, self.rng.bit_generator.state)

    def restore_checkpoint(self, directory: Path) -> None:
        self.rng.bit_generator.state = read_json(directory / RNG_FILE)


def make_qlearn(
    env: gym.Env, params: QLearningParams, seed: int, tensorboard: str | None = None
) -> QLearningAgent:
    """The registry's constructor (Q-learning logs no TensorBoard scalars)."""
    return QLearningAgent(env, params, seed)


def load_qlearn(
    name: str, directory: Path, env: gym.Env, params: QLearningParams
) -> QLearningAgent:
    """A saved Q-learning agent (the registry's loader)."""
    agent = QLearningAgent(env, params, seed=0)
    agent.weights = np.load(directory / MODEL_FILE)["weights"]
    return agent
