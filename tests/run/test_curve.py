"""The learning curve: evaluations at evenly spaced points that never touch training."""

from __future__ import annotations

import dataclasses
import gzip

import pytest

from lkbench.run.curve import curve_steps, read_curve
from lkbench.run.rundir import RunDir
from lkbench.run.train import train
from lkbench.testing import episode_rows, tiny_config


def test_curve_steps_are_evenly_spaced_and_end_at_the_budget():
    assert curve_steps(1000, 4) == [250, 500, 750, 1000]
    assert curve_steps(10, 3) == [3, 7, 10]


@pytest.mark.parametrize(
    ("algo", "scenario"), [("qlearn", "racetrack"), ("dqn", "racetrack"), ("qlearn", "sumo-oval")]
)
def test_a_curve_leaves_training_step_for_step_as_without(tmp_path, algo, scenario):
    """The evaluation env is another env (on SUMO it takes libsumo over, the training
    env's reset takes it back), so training episodes are the same with and without."""
    base = dataclasses.replace(tiny_config(algo, tmp_path / "plain", steps=600), scenario=scenario)
    with_curve = dataclasses.replace(base, out=tmp_path / "curve", curve_points=4)
    train(base)
    train(with_curve)
    assert episode_rows(tmp_path / "plain") == episode_rows(tmp_path / "curve")
    rows = read_curve(RunDir(tmp_path / "curve").curve)
    assert not RunDir(tmp_path / "plain").curve.exists()
    # points 1-3 (the 4th is the final evaluation), each at the first reset at or after
    # its step, once per reset even when an episode spans two points
    points = [r["point"] for r in rows]
    assert points == sorted(set(points)) and set(points) <= {1, 2, 3} and points
    for row in rows:
        assert row["step"] >= curve_steps(600, 4)[int(row["point"]) - 1]
        assert row["episodes"] == 1


def test_curve_points_are_evaluated_under_scheme_none(tmp_path):
    """A cell trained under out-of-track is evaluated with the car driving on off the
    road: its curve episodes last the whole cap unless the car completes the laps."""
    config = dataclasses.replace(
        tiny_config("qlearn", tmp_path / "run", steps=600),
        termination="out-of-track",
        curve_points=3,
    )
    train(config)
    rows = read_curve(RunDir(tmp_path / "run").curve)
    assert rows
    assert all(row["steps"] == 120 for row in rows)  # the cap: nothing ended them early
    assert any(row["off_track_share"] > 0 for row in rows)  # it did leave the road


def test_trajectories_are_compact_deterministic_and_readable(tmp_path):
    """Each field to its decimals, xz (no timestamp): the same rows give the same
    bytes; the older records' trajectory.csv.gz and trajectory.csv still read."""
    from lkbench.run.evaluation import TRAJECTORY_DECIMALS, TRAJECTORY_FIELDS
    from lkbench.run.rundir import EvalDir, read_rows

    rows = [(1, 0.1, 2.0000000001, 3.5, -0.25, 0.0, 1.0, 0.0, 54.321, 1)]
    first, second = EvalDir(tmp_path / "a"), EvalDir(tmp_path / "b")
    for files in (first, second):
        files.path.mkdir()
        files.write_trajectory(TRAJECTORY_FIELDS, rows, TRAJECTORY_DECIMALS)
    assert first.trajectory.read_bytes() == second.trajectory.read_bytes()
    (row,) = read_rows(first.trajectory)
    assert row["step"] == "1" and row["y"] == "2.00" and row["x"] == "0.10"
    assert row["trackPos"] == "-0.250" and row["speedX"] == "54.3" and row["on_curve"] == "1"
    assert first.trajectory.name == "trajectory.csv.xz"
    old = EvalDir(tmp_path / "old")
    old.path.mkdir()
    (old.path / "trajectory.csv").write_text("step,x\n1,0.5\n")
    assert old.trajectory.name == "trajectory.csv" and read_rows(old.trajectory)[0]["x"] == "0.5"
    with gzip.open(old.path / "trajectory.csv.gz", "wt") as f:
        f.write("step,x\n1,0.75\n")
    assert old.trajectory.name == "trajectory.csv.gz"
    assert read_rows(old.trajectory)[0]["x"] == "0.75"


def test_a_finished_runs_episode_log_is_compressed_and_an_interrupted_finish_is_not(
    tmp_path,
):
    """finish() compresses the log, then writes summary.json, then drops the plain log;
    a run starting again drops a compressed log an interrupted finish left."""
    from lkbench.run.rundir import RunDir, read_rows

    run = RunDir(tmp_path)
    log = run.episode_log()
    log.write_text("episode,laps\n0,1\n1,10\n")
    run.finish({"episodes": 2})
    assert run.finished and not log.exists() and run.episodes.name == "episodes.csv.xz"
    assert [r["laps"] for r in read_rows(run.episodes)] == ["1", "10"]
    run.summary.unlink()  # as if killed after the compressed log, before the summary
    assert run.episode_log() == log and run.episodes == log
