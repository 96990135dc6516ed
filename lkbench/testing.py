"""Test helpers shipped with lkbench, so users can check their own scenarios.

``check_scenario`` runs what the test suite runs on every bundled scenario: the
gymnasium env checker, a determinism check, and the centerline driver for laps.
"""

from __future__ import annotations

import math
import signal
import subprocess
import sys
from pathlib import Path

import numpy as np

from lkbench.agents.scripted import make_policy, scripted_policy
from lkbench.core.errors import InputError
from lkbench.run.evaluation import EpisodeRecord, run_episode
from lkbench.run.rundir import RunDir, read_rows
from lkbench.run.train import TrainConfig
from lkbench.task.env import LaneKeepingEnv
from lkbench.world.track import Track


def circle_track(radius: float, width: float, points: int = 720) -> Track:
    """A circle driven counter-clockwise (left turns), starting at (radius, 0)."""
    theta = np.linspace(0.0, 2.0 * math.pi, points, endpoint=False)
    return Track(np.stack([radius * np.cos(theta), radius * np.sin(theta)], axis=1), width)


def stadium_track(straight: float, radius: float, width: float) -> Track:
    """Two straights of ``straight`` metres joined by half circles, counter-clockwise.

    The first straight runs from (0, 0) along +x, so the start line is at the origin
    and the road is the band -width/2 <= y <= width/2 there.
    """
    n = max(2, int(straight))
    xs = np.linspace(0.0, straight, n, endpoint=False)
    arc = np.linspace(-math.pi / 2, math.pi / 2, 180, endpoint=False)
    pts = [
        np.stack([xs, np.zeros(n)], axis=1),
        np.stack([straight + radius * np.cos(arc), radius + radius * np.sin(arc)], axis=1),
        np.stack([straight - xs, np.full(n, 2 * radius)], axis=1),
        np.stack([-radius * np.cos(arc), radius - radius * np.sin(arc)], axis=1),
    ]
    return Track(np.concatenate(pts), width)


def sumo_stadium_track(straight: float, radius: float, width: float) -> Track:
    """The same stadium as :func:`stadium_track`, built as a SUMO network by netconvert
    and read back from SUMO's lane shapes (two lanes)."""
    from lkbench.backends.sumo_network import build_network, track_from_network
    from lkbench.scenario import Scenario, SegmentTrack
    from lkbench.world.segments import Arc, Straight

    half_turn = Arc(radius, 180.0, "left")
    segments = (Straight(straight), half_turn, Straight(straight), half_turn)
    scenario = Scenario("stadium", "sumo", SegmentTrack(segments, 2, width / 2))
    return track_from_network(build_network(scenario)).track


def run_cli(
    *args: str, timeout: float = 300, wrapper: tuple[str, ...] = ()
) -> subprocess.CompletedProcess:
    """Run ``python -m lkbench ARGS`` in a subprocess, as a user would; capture text.

    ``wrapper`` goes before the interpreter (e.g. ``("xvfb-run", "-a")``).
    """
    return subprocess.run(
        [*wrapper, sys.executable, "-m", "lkbench", *args],
        capture_output=True,
        text=True,
        timeout=timeout,
    )


def interruptible() -> None:
    """``preexec_fn`` of a child a test interrupts with SIGINT: SIGINT's default action
    back, because a shell's background job (``pytest ... &``) ignores SIGINT and an
    ignored signal stays ignored across exec, so a test run from one would see a
    Ctrl-C that never arrives."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def invoke(*args: str) -> subprocess.CompletedProcess:
    """Run ``lkbench ARGS`` in this process (typer's CliRunner), with what
    :func:`run_cli` returns: for argument, output and exit-code checks that need no
    process of their own (kill -9, Ctrl-C, UDP and tracebacks do: :func:`run_cli`)."""
    from typer.testing import CliRunner

    from lkbench.cli import app

    result = CliRunner().invoke(app, list(args), prog_name="lkbench")
    return subprocess.CompletedProcess(
        ["lkbench", *args], result.exit_code, result.stdout, result.stderr
    )


def run_scripted(
    env: LaneKeepingEnv, policy: str = "centerline", seed: int = 0, max_steps: int | None = None
) -> EpisodeRecord:
    """One episode of a scripted policy (see ``lkbench.agents.scripted.POLICIES``), recorded.

    A policy that reads with its own beam angles (``scr-simple``) needs an env built
    with them (``beams_deg=scripted_policy(name).beams_deg``); otherwise it would read
    the wrong rangefinders, so that is refused.
    """
    wanted = scripted_policy(policy).beams_deg
    if wanted is not None and tuple(env.adapter.beams_deg) != tuple(wanted):
        raise InputError(
            f"policy {policy!r} reads with beams {list(wanted)}; build the env with them"
        )
    pilot = make_policy(policy, env.track, env.scenario.vehicle, seed)
    return run_episode(env, pilot, seed, max_steps=max_steps, record=True)


def assert_deterministic(scenario: str | Path, seed: int = 3, steps: int = 200) -> None:
    """Two envs, the same seed and the same actions: identical observations."""
    runs = []
    for _ in range(2):
        env = LaneKeepingEnv(scenario, max_steps=steps)
        runs.append(np.array(run_scripted(env, "random", seed=seed).observations))
        env.close()
    a, b = runs
    if a.shape != b.shape or not np.array_equal(a, b):
        raise AssertionError(f"{scenario}: the same seed gave different observations")


def check_scenario(scenario: str | Path, laps: int = 1) -> EpisodeRecord:
    """The env checker, determinism, and ``laps`` laps of the centerline driver."""
    from gymnasium.utils.env_checker import check_env

    env = LaneKeepingEnv(scenario)
    check_env(env, skip_render_check=True)
    assert_deterministic(scenario)
    result = run_scripted(env, "centerline", seed=0)
    env.close()
    if result.summary["laps"] < laps:
        raise AssertionError(f"{scenario}: the centerline driver did {result.summary['laps']} laps")
    if result.max_abs_track_pos > 1.0:
        raise AssertionError(f"{scenario}: the centerline driver left the track")
    return result


#: Hyperparameters of tiny training runs (tests, smoke checks): SB3's replay algorithms
#: start learning after 100 steps.
TINY_HYPERPARAMETERS: dict[str, dict[str, float]] = {
    "qlearn": {},
    "dqn": {"learning_starts": 100},
    "dqn-noreplay": {"exploration_fraction": 0.3},  # the benchmark's 0.15 is of 400,000
    "ddac": {"learning_starts": 100},
    "td3": {"learning_starts": 100},
    "sac": {"learning_starts": 100},
}


def tiny_config(algo: str, out: Path, steps: int = 400, seed: int = 0) -> TrainConfig:
    """A training run of a few hundred steps on racetrack, episodes of 120 steps and
    one lap to learn: every code path of training, in seconds."""
    return TrainConfig(
        algo=algo,
        scenario="racetrack",
        out=out,
        seed=seed,
        steps=steps,
        hp=TINY_HYPERPARAMETERS[algo],
        max_episode_steps=120,
        learned_laps=1,
    )


def episode_rows(run: Path) -> list[dict[str, str]]:
    """A run's episode rows, without their wall times (what a rerun reproduces)."""
    rows = read_rows(RunDir(run).episodes)
    return [{k: v for k, v in row.items() if k != "wall_time_s"} for row in rows]
