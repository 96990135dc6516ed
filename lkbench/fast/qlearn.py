"""Tile-coded Q-learning for a batch of agents, each with its own env, table and
random stream (:class:`lkbench.agents.qlearn.QLearningAgent`, batched).

One call per step codes every agent's observation into tiles, reads its Q-values and
applies its update, in compiled code; the exploration draws stay each agent's own
``numpy`` generator, drawn as the reference agent draws them, so that agent b of a
batch learns exactly what ``QLearningAgent`` with the same seed learns on the same
env (tests/fast: equal on opponent-free tracks, where the envs are equal too).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import gymnasium as gym
import numpy as np
from numba import njit

from lkbench.agents.params import QLearningParams
from lkbench.agents.qlearn import QLearningAgent, linear_epsilon
from lkbench.agents.tiles import ActionTiles, StateTiles


@njit(cache=True, nogil=True)
def code_tiles(obs, index, low, high, scale, offsets, ids, mult, size, out):
    """Every agent's active tiles (``TileCoder.active`` of the clipped entries)."""
    for b in range(obs.shape[0]):
        for t in range(offsets.shape[0]):
            h = 0
            for d in range(index.shape[0]):
                x = min(max(np.float64(obs[b, index[d]]), low[d]), high[d])
                h += np.int64(np.floor((x - low[d]) * scale[d] + offsets[t, d])) * mult[d]
            h += ids[t] * 2_654_435_761
            out[b, t] = h % size


@njit(cache=True, nogil=True)
def q_values(weights, tiles, out):
    """Q(s, .) of every agent: the sum of its active tiles' weights, tiling by tiling."""
    for b in range(tiles.shape[0]):
        for a in range(weights.shape[2]):
            q = weights[b, tiles[b, 0], a]
            for t in range(1, tiles.shape[1]):
                q += weights[b, tiles[b, t], a]
            out[b, a] = q


@njit(cache=True, nogil=True)
def update(weights, tiles, actions, q, reward, next_q, terminated, gamma, step_size):
    """The one-step Q-learning update of every agent (no bootstrap from an end); an
    index twice among the tiles is written once, as numpy's fancy assignment does."""
    for b in range(tiles.shape[0]):
        a = actions[b]
        target = reward[b]
        if not terminated[b]:
            target += gamma * next_q[b].max()
        delta = step_size * (target - q[b, a])
        old = np.empty(tiles.shape[1])
        for t in range(tiles.shape[1]):
            old[t] = weights[b, tiles[b, t], a]
        for t in range(tiles.shape[1]):
            weights[b, tiles[b, t], a] = old[t] + delta


def active_tiles(obs: np.ndarray, coding: tuple[np.ndarray, ...], tilings: int) -> np.ndarray:
    """Every agent's active tile indices (B x tilings) under ``StateTiles.arrays()``."""
    out = np.empty((obs.shape[0], tilings), dtype=np.int64)
    code_tiles(obs, *coding, out)  # type: ignore[call-arg]  # numba's signature
    return out


class BatchQLearning:
    """B tile-coded Q-learners (one seed each) over the same observation entries, as a
    :class:`lkbench.fast.learners.BatchLearner`."""

    def __init__(
        self, feature_names: tuple[str, ...], params: QLearningParams, seeds: Sequence[int]
    ) -> None:
        self.params = params
        self.seeds = list(seeds)
        self.actions = ActionTiles(params.steer_tiles)
        self._table = self.actions.table.astype(np.float64)
        self._rngs = [np.random.default_rng(seed) for seed in seeds]
        self._coding = StateTiles(
            feature_names, params.inputs, params.tiles, params.tilings, params.table_size
        ).arrays()
        batch, n = len(self.seeds), self.actions.n
        self.weights = np.full((batch, params.table_size, n), params.initial_q / params.tilings)
        self._q, self._next_q = np.zeros((batch, n)), np.zeros((batch, n))
        self._tiles = np.zeros((batch, params.tilings), dtype=np.int64)
        self._chosen = np.zeros(batch, dtype=np.int64)

    def _code(self, obs: np.ndarray) -> np.ndarray:
        return active_tiles(obs, self._coding, self.params.tilings)

    def begin(self, obs: np.ndarray) -> None:
        self._tiles = self._code(obs)

    def act(self, step: int, total_steps: int) -> np.ndarray:
        """Every agent's epsilon-greedy action (its own generator decides, drawing as
        ``QLearningAgent.learn`` draws)."""
        q_values(self.weights, self._tiles, self._q)
        eps = linear_epsilon(self.params, step, total_steps)
        for b, rng in enumerate(self._rngs):
            if rng.uniform() < eps:
                self._chosen[b] = int(rng.integers(self.actions.n))
            else:
                self._chosen[b] = int(np.argmax(self._q[b]))
        return self._table[self._chosen]

    def learn(
        self, obs: np.ndarray, reward: np.ndarray, terminated: np.ndarray, truncated: np.ndarray
    ) -> None:
        """Every agent's update from the step ``act`` chose."""
        next_tiles = self._code(obs)
        q_values(self.weights, next_tiles, self._next_q)
        p = self.params
        update(
            self.weights, self._tiles, self._chosen, self._q, reward, self._next_q, terminated,
            p.gamma, p.alpha / p.tilings,
        )  # fmt: skip
        if not np.isfinite(self._next_q).all():
            raise FloatingPointError("a Q-value is not finite")
        self._tiles = next_tiles

    def restart(self, b: int, obs: np.ndarray) -> None:
        self._tiles[b] = self._code(obs[None])[0]

    def policy(self, b: int) -> Callable[[np.ndarray], np.ndarray]:
        """Agent b's greedy actions, Q summed tiling by tiling as ``QLearningAgent.act``."""
        weights = self.weights[b].copy()

        def act(obs: np.ndarray) -> np.ndarray:
            return self._table[np.argmax(weights[self._code(obs)].sum(axis=1), axis=1)]

        return act

    def agent(self, b: int, env: gym.Env) -> QLearningAgent:
        """Agent b as the reference path's agent (to evaluate or save it)."""
        single = QLearningAgent(env, self.params, self.seeds[b])
        single.weights = self.weights[b]
        return single
