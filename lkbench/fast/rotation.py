"""A batch of fast-path envs, each driving a rotation of tracks (training on a track set).

:class:`FastRotationVecEnv` is :class:`lkbench.fast.env.FastVecEnv`'s interface over a
list of tracks: env e's episode k drives track k mod n, seeded as
:class:`lkbench.task.rotation.TrackRotation` seeds its tracks (a seed restarts the
rotation and seeds its generator; a track's env is seeded from it the first time it is
driven and continues its own stream after), so that env e of a batch is the reference
path's TrackRotation of the same seed, track for track.

Each track has one FastVecEnv of the batch's size (built when first driven); env e
lives in the one of its current track, and its slot in every other track's is parked
(:data:`lkbench.fast.kernels.PARKED`: the compiled step skips it), so one batch step
is one compiled call per track being driven, at most one per env.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import Any

import numpy as np

from lkbench import scenario as scenario_io
from lkbench.fast import kernels as k
from lkbench.fast.env import BatchEnv, FastVecEnv
from lkbench.scenario import Scenario


class FastRotationVecEnv(BatchEnv):
    """``num_envs`` envs, each on its own rotation of ``tracks`` (see the module
    docstring); ``name`` is the set's, what ``scenario.name`` says; ``options`` go to
    every track's FastVecEnv (termination, reward, features, max_steps)."""

    def __init__(
        self,
        tracks: Sequence[str],
        num_envs: int,
        name: str,
        learned_laps: int | None = None,
        **options: Any,
    ) -> None:
        if not tracks:
            raise ValueError("a rotation needs at least one track")
        self.tracks, self.num_envs, self.name = list(tracks), num_envs, name
        self._learned_laps, self._options = learned_laps, options
        self._vecs: dict[int, FastVecEnv] = {}
        first = self._vec(0)
        self.features = first.features
        self.current = np.zeros(num_envs, dtype=np.int64)
        """The index of the track each env drives now."""
        self._episodes = [0] * num_envs
        self._seeded: list[set[int]] = [set() for _ in range(num_envs)]
        self.rngs = [np.random.default_rng() for _ in range(num_envs)]
        self.scr = np.zeros_like(first.scr)
        self.obs = np.zeros_like(first.obs)
        self.reward = np.zeros(num_envs)
        self.cause = np.full(num_envs, k.GOES_ON, dtype=np.int64)

    def _vec(self, index: int) -> FastVecEnv:
        if index not in self._vecs:
            scenario = scenario_io.with_learned_laps(
                scenario_io.load(self.tracks[index]), self._learned_laps
            )
            vec = FastVecEnv(scenario, self.num_envs, **self._options)
            vec.cause[:] = k.PARKED
            self._vecs[index] = vec
        return self._vecs[index]

    @property
    def scenario(self) -> Scenario:
        """The first track's scenario under the set's name (what a run records)."""
        return dataclasses.replace(self._vecs[0].scenario, name=self.name)

    @property
    def max_steps(self) -> int:
        return self._vecs[0].max_steps

    def reset_env(self, e: int, seed: int | None = None) -> np.ndarray:
        """Start env e's next episode on the next track of its rotation; its observation."""
        if seed is not None:
            self.rngs[e] = np.random.default_rng(seed)
            self._episodes[e], self._seeded[e] = 0, set()
        index = self._episodes[e] % len(self.tracks)
        self._episodes[e] += 1
        self._vecs[int(self.current[e])].cause[e] = k.PARKED
        track_seed = None
        if index not in self._seeded[e]:
            track_seed = int(self.rngs[e].integers(2**31 - 1))
            self._seeded[e].add(index)
        vec = self._vec(index)
        self.current[e] = index
        self.obs[e] = vec.reset_env(e, track_seed)
        self.scr[e], self.cause[e] = vec.scr[e], vec.cause[e]
        return self.obs[e]

    def step(
        self, actions: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """One policy step of every env, each on its track (FastVecEnv.step's result)."""
        for index in np.unique(self.current).tolist():
            vec = self._vecs[index]
            vec.step(actions)
            mine = self.current == index
            self.obs[mine], self.scr[mine] = vec.obs[mine], vec.scr[mine]
            self.reward[mine], self.cause[mine] = vec.reward[mine], vec.cause[mine]
        return self._outcome()
