"""TrackRotation: one agent trained on a set of tracks, a track per episode.

Training on many tracks is how an agent learns to keep a lane rather than memorise
one track's curves (MetaDrive's and Learn-to-Race's generalisation benchmarks).
TrackRotation is a gymnasium env over a list of scenarios with the same sensors and
features: episode k drives track k mod n, a fixed rotation (not a random draw, so a
run of the same seed sees the same tracks in the same order, and every track of a
small set gets its share); the env of each track is built when it is first driven.

Seeding: ``reset(seed=s)`` seeds the rotation's own generator and starts the rotation
again at track 0; each track's env is reset with a seed drawn from that generator the
first time it is driven after it, and continues its own stream afterwards, so a run
is reproducible from its one seed, as gymnasium's convention asks.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Sequence
from typing import Any

import gymnasium as gym
import numpy as np

from lkbench import scenario as scenario_io
from lkbench.scenario import Scenario
from lkbench.task.env import LaneKeepingEnv


class TrackRotation(gym.Env[np.ndarray, np.ndarray]):
    """Episode k on ``tracks[k % len(tracks)]``; ``options`` go to every track's env,
    made by ``make(scenario, **options)`` (LaneKeepingEnv; the fast path's FastEnv);
    ``name`` is the set's (``gen-medium[1000:1100]``), what ``scenario.name`` says, and
    ``learned_laps`` overrides every track's."""

    metadata: dict[str, Any] = {"render_modes": []}  # noqa: RUF012
    resumable = False
    """A checkpoint keeps one generator's state, not the rotation's episode count and
    each track's generator: a run on a rotation takes no checkpoints (a killed one
    starts again), so that its episodes are always an uninterrupted run's."""

    def __init__(
        self,
        tracks: Sequence[str],
        name: str | None = None,
        learned_laps: int | None = None,
        make: Callable[..., Any] = LaneKeepingEnv,
        **options: Any,
    ) -> None:
        if not tracks:
            raise ValueError("a rotation needs at least one track")
        self.tracks = list(tracks)
        self.name = name or f"{tracks[0]} and {len(tracks) - 1} more"
        self._learned_laps = learned_laps
        self._options, self._make = options, make
        self._envs: dict[int, LaneKeepingEnv] = {}
        self._seeded: set[int] = set()
        self._episodes = 0
        self.env = self._track_env(0)
        self.observation_space = self.env.observation_space
        self.action_space = self.env.action_space

    def _track_env(self, index: int) -> LaneKeepingEnv:
        if index not in self._envs:
            scenario = scenario_io.with_learned_laps(
                scenario_io.load(self.tracks[index]), self._learned_laps
            )
            self._envs[index] = self._make(scenario, **self._options)
        return self._envs[index]

    # What training reads of its env: the current track's, under the set's name.
    @property
    def scenario(self) -> Scenario:
        return dataclasses.replace(self.env.scenario, name=self.name)

    @property
    def track(self):
        return self.env.track

    @property
    def features(self):
        return self.env.features

    @property
    def feature_names(self) -> tuple[str, ...]:
        return self.env.feature_names

    @property
    def max_steps(self) -> int:
        return self.env.max_steps

    @property
    def termination(self):
        return self.env.termination

    @property
    def episodes(self) -> int:
        """Episodes started so far (the next one drives track ``episodes % n``)."""
        return self._episodes

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        if seed is not None:
            self._episodes, self._seeded = 0, set()
        index = self._episodes % len(self.tracks)
        self._episodes += 1
        self.env = self._track_env(index)
        track_seed = None
        if index not in self._seeded:
            track_seed = int(self.np_random.integers(2**31 - 1))
            self._seeded.add(index)
        obs, info = self.env.reset(seed=track_seed, options=options)
        return obs, info | {"track": self.tracks[index]}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        return self.env.step(action)

    def close(self) -> None:
        for env in self._envs.values():
            env.close()
