"""TrackRotation: a track per episode, in a fixed rotation, reproducible from one seed."""

from __future__ import annotations

import numpy as np
import pytest

from lkbench.task.rotation import TrackRotation

TRACKS = ["racetrack", "hairpin", "lane-keeping"]


def _episode_starts(env: TrackRotation, episodes: int, seed: int) -> list[tuple[str, np.ndarray]]:
    starts = []
    for k in range(episodes):
        obs, info = env.reset(seed=seed if k == 0 else None)
        for _ in range(5):  # a few steps, so the next reset is a new episode's
            obs, *_ = env.step(np.array([0.0, 0.5, 0.0], dtype=np.float32))
        starts.append((info["track"], obs))
    return starts


def test_episode_k_drives_track_k_mod_n_and_the_set_is_named():
    env = TrackRotation(TRACKS, name="three tracks", learned_laps=3)
    names = [name for name, _ in _episode_starts(env, 7, seed=0)]
    assert names == [TRACKS[k % 3] for k in range(7)]
    assert env.scenario.name == "three tracks" and env.scenario.episode.learned_laps == 3
    assert env.track is env.env.track  # the current track's geometry
    env.close()


def test_the_same_seed_gives_the_same_episodes_and_a_new_seed_starts_over():
    first = _episode_starts(TrackRotation(TRACKS), 4, seed=7)
    second = _episode_starts(TrackRotation(TRACKS), 4, seed=7)
    for (name_a, obs_a), (name_b, obs_b) in zip(first, second, strict=True):
        assert name_a == name_b
        np.testing.assert_array_equal(obs_a, obs_b)
    env = TrackRotation(TRACKS)
    _episode_starts(env, 2, seed=1)
    _obs, info = env.reset(seed=1)
    assert info["track"] == TRACKS[0]  # a seed starts the rotation again


def test_an_empty_rotation_is_refused():
    with pytest.raises(ValueError, match="at least one track"):
        TrackRotation([])
