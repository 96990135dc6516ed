"""The SUMO backend with real libsumo and netconvert."""

from __future__ import annotations

import dataclasses
import os
import shutil
import signal
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from lkbench import scenario as sc
from lkbench.task.env import LaneKeepingEnv
from lkbench.testing import assert_deterministic, invoke, run_cli, run_scripted

SUMO_SCENARIOS = [n for n in sc.bundled_names() if sc.load(n).backend == "sumo"]
BROKEN = Path(__file__).parent.parent / "data" / "broken-sumo"


def test_there_are_sumo_scenarios():
    assert {"sumo-oval", "sumo-circuit", "paper-track-sumo"} <= set(SUMO_SCENARIOS)
    assert sc.load("sumo-oval").opponents.count >= 5
    assert sc.load("sumo-circuit").opponents.count >= 10


@pytest.mark.parametrize("name", SUMO_SCENARIOS)
def test_reference_driver_laps_without_leaving_the_track(name):
    env = LaneKeepingEnv(name, termination="none", max_steps=1200)
    result = run_scripted(env, "centerline")
    env.close()
    assert result.summary["laps"] >= 2, result.summary
    assert result.max_abs_track_pos < 1.0


@pytest.mark.parametrize("name", SUMO_SCENARIOS)
def test_env_checker_and_determinism(name):
    env = LaneKeepingEnv(name)
    check_env(env, skip_render_check=True)
    env.close()
    assert_deterministic(name, steps=150)


def test_same_segment_track_on_both_backends():
    """paper-track on highway-env and on SUMO, opponents removed: the tracks agree."""
    results = {}
    for name in ("paper-track", "paper-track-sumo"):
        scenario = sc.load(name)
        alone = dataclasses.replace(scenario, opponents=sc.OpponentSpec(count=0))
        env = LaneKeepingEnv(alone, max_steps=2000)
        result = run_scripted(env, "centerline")
        env.close()
        results[name] = (env.track.length, result.summary)
    (len_h, hw), (len_s, su) = results["paper-track"], results["paper-track-sumo"]
    assert len_s == pytest.approx(len_h, rel=0.01)
    # The same driver laps as fast and drives as far on both (a count of laps is a
    # threshold: 7.1 and 6.99 laps of these 400 s are 7 and 6).
    assert min(su["laps"], hw["laps"]) >= 1
    assert su["last_lap_time_s"] == pytest.approx(hw["last_lap_time_s"], rel=0.025)
    assert su["distance_m"] == pytest.approx(hw["distance_m"], rel=0.02)
    assert abs(su["mean_abs_track_pos"] - hw["mean_abs_track_pos"]) < 0.05


def test_leaving_the_network_raises_nothing_and_blinds_the_rangefinders():
    env = LaneKeepingEnv("sumo-oval", termination="none", max_steps=400)
    result = run_scripted(env, "full-throttle")
    env.close()
    assert result.max_abs_track_pos > 1.0
    off = [o for o in result.observations if abs(o[1]) > 1.0]
    assert off and all(np.all(o[4:] == -1.0 / 200.0) for o in off)


def test_one_simulation_per_process_is_enforced_clearly():
    first = LaneKeepingEnv("sumo-oval")
    first.reset(seed=0)
    second = LaneKeepingEnv("paper-track-sumo")
    second.reset(seed=0)
    second.step(np.array([0.0, 1.0, 0.0]))
    with pytest.raises(RuntimeError, match="one SUMO simulation per process"):
        first.step(np.array([0.0, 1.0, 0.0]))
    first.reset(seed=1)  # taking libsumo back works
    first.step(np.array([0.0, 1.0, 0.0]))
    first.close()
    second.close()


@pytest.mark.parametrize(
    "name,fragment",
    [
        ("bad-edge-reference", "bad-ref.edg.xml:5: Edge's 'c' to-node 'nowhere' is not known"),
        ("unknown-attribute", "bad-attr.edg.xml:5: attribute 'colour' is not declared"),
        ("loop-not-in-network", "loop edge 'nowhere' is not in the network"),
    ],
)
def test_broken_networks_name_the_file_and_exit_2(name, fragment):
    scenario = BROKEN / f"{name}.xml"
    proc = invoke("drive", str(scenario), "--steps", "5")
    assert proc.returncode == 2, proc.stderr
    assert "Traceback" not in proc.stderr
    assert fragment in proc.stderr
    assert str(BROKEN) in proc.stderr


def _sumo_env():
    return LaneKeepingEnv("sumo-oval")


def test_a_killed_worker_does_not_take_down_the_caller():
    envs = gym.vector.AsyncVectorEnv([_sumo_env], context="spawn")
    envs.reset(seed=0)
    envs.step(np.array([[0.0, 1.0, 0.0]]))
    worker = envs.processes[0]
    os.kill(worker.pid, signal.SIGKILL)
    worker.join(timeout=10)
    with pytest.raises(Exception):  # noqa: B017 - any error, as long as we survive it
        envs.step(np.array([[0.0, 1.0, 0.0]]))
    envs.close(terminate=True)
    alone = LaneKeepingEnv("sumo-oval", max_steps=10)  # and SUMO still works here
    assert run_scripted(alone, "centerline").summary["steps"] == 10
    alone.close()


@pytest.mark.slow
def test_a_policy_trained_on_highway_env_evaluates_on_sumo(tmp_path):
    from lkbench.run.evaluation import evaluate
    from lkbench.run.train import TrainConfig, load_run, train

    run = tmp_path / "run"
    train(
        TrainConfig(
            algo="qlearn", scenario="paper-track", out=run, steps=300, max_episode_steps=100
        )
    )
    cfg, agent, env = load_run(run, "paper-track-sumo")
    result = evaluate(env, agent, episodes=1)
    env.close()
    assert result["scenario"] == "paper-track-sumo" and result["features"] == cfg["features"]


@pytest.mark.slow
@pytest.mark.skipif(shutil.which("xvfb-run") is None, reason="needs xvfb-run (Debian xvfb)")
def test_gui_runs_sumo_gui_through_traci():
    proc = run_cli(
        "drive", "sumo-oval", "--gui", "--steps", "30", timeout=180, wrapper=("xvfb-run", "-a")
    )
    assert proc.returncode == 0, proc.stderr
    assert "after 30 steps" in proc.stdout


@pytest.mark.slow
def test_gui_without_a_display_fails_at_once_with_one_line(monkeypatch):
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    start = time.monotonic()
    proc = run_cli("drive", "sumo-oval", "--gui", "--steps", "30", timeout=60)
    assert time.monotonic() - start < 20  # it used to retry for a minute
    assert proc.returncode == 2
    assert proc.stderr.strip().count("\n") == 0 and "xvfb-run" in proc.stderr
