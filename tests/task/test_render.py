"""Rendering with the real simulators: rgb_array frames, gymnasium's RecordVideo, the
CLI's videos, and the human mode's checks."""

from __future__ import annotations

import gymnasium as gym
import imageio.v2 as imageio
import numpy as np
import pytest

from lkbench.task.env import LaneKeepingEnv
from lkbench.task.render import EGO
from lkbench.testing import run_cli


def _ego_pixels(frame: np.ndarray) -> np.ndarray:
    return np.argwhere(np.all(frame == EGO, axis=-1))


@pytest.mark.parametrize("name", ["racetrack", "sumo-oval"])
def test_rgb_array_frames_show_the_ego_where_it_drives(name):
    env = LaneKeepingEnv(name, render_mode="rgb_array")
    assert env.render() is None  # nothing to draw before the first reset
    env.reset(seed=0)
    first = env.render()
    assert first.dtype == np.uint8 and first.ndim == 3 and first.shape[2] == 3
    assert first.shape[0] % 2 == 0 and first.shape[1] % 2 == 0  # video encoders need even sizes
    for _ in range(15):
        env.step(np.array([0.0, 1.0, 0.0], dtype=np.float32))
    later = env.render()
    env.close()
    before, after = _ego_pixels(first), _ego_pixels(later)
    assert len(before) > 4 and len(after) > 4
    assert np.linalg.norm(after.mean(axis=0) - before.mean(axis=0)) > 3  # it moved


@pytest.mark.parametrize(
    "env_id", ["lkbench/Racetrack-v4", "lkbench/SumoOval-v4", "lkbench/Racetrack-v3"]
)
def test_gymnasium_record_video_writes_an_episode(tmp_path, env_id):
    env = gym.make(env_id, render_mode="rgb_array", max_steps=40)
    folder = tmp_path / "videos"
    env = gym.wrappers.RecordVideo(env, str(folder), episode_trigger=lambda k: True)
    env.reset(seed=0)
    done = False
    while not done:
        _, _, terminated, truncated, _ = env.step(np.array([0.0, 0.6, 0.0], dtype=np.float32))
        done = terminated or truncated
    env.close()
    videos = list(folder.glob("*.mp4"))
    assert len(videos) == 1
    assert len(imageio.mimread(videos[0], memtest=False)) == 41  # the reset and 40 steps


@pytest.mark.slow
def test_drive_writes_a_video_and_refuses_other_formats(tmp_path):
    out = tmp_path / "new" / "lap.mp4"
    result = run_cli("drive", "racetrack", "--steps", "30", "--video", str(out))
    assert result.returncode == 0, result.stderr
    assert len(imageio.mimread(out, memtest=False)) == 31
    gif = tmp_path / "lap.gif"
    assert run_cli("drive", "racetrack", "--steps", "10", "--video", str(gif)).returncode == 0
    assert len(imageio.mimread(gif)) == 11
    bad = run_cli("drive", "racetrack", "--steps", "10", "--video", str(tmp_path / "x.avi"))
    assert bad.returncode == 2 and "Traceback" not in bad.stderr
    assert "a video is .mp4 or .gif" in bad.stderr


def test_render_mode_is_checked_and_human_needs_a_display(monkeypatch):
    with pytest.raises(ValueError, match="render_mode 'pixels'"):
        LaneKeepingEnv("racetrack", render_mode="pixels")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(ValueError, match="needs a display and there is none"):
        LaneKeepingEnv("racetrack", render_mode="human")
    with pytest.raises(ValueError, match=r"sumo-gui .* needs a display"):
        LaneKeepingEnv("sumo-oval", render_mode="human")
