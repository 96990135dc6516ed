"""Runs: training into a run directory and evaluating it, from the CLI and the
library (checkpoints and resume, stop_when_learned, refusals and errors)."""

from __future__ import annotations

import dataclasses
import json
import subprocess
import sys
import time
from pathlib import Path

import pytest

from lkbench.agents.base import TrainingDiverged
from lkbench.agents.builtin import BUILTINS
from lkbench.agents.scripted import make_policy
from lkbench.core.errors import InputError
from lkbench.run.evaluation import evaluate
from lkbench.run.rundir import read_rows
from lkbench.run.train import TrainConfig, load_run, train
from lkbench.task.env import LaneKeepingEnv
from lkbench.task.sensors import SENSOR_CONVENTION
from lkbench.testing import TINY_HYPERPARAMETERS, episode_rows, run_cli, tiny_config


class _CenterlineLearner:
    """A scripted stand-in for a learner (its policy is the centreline driver's, so it
    laps in its first episode): what ``train`` does around ``Agent.learn``, on the
    real env, is under test, not learning."""

    def __init__(self, env) -> None:
        self.env = env
        self.pilot = make_policy(
            "centerline", env.unwrapped.track, env.unwrapped.scenario.vehicle, 0
        )

    def learn(self, total_steps: int, callback, start_step: int = 0, on_boundary=None) -> None:
        obs, info = self.env.reset(seed=0)
        for step in range(start_step + 1, total_steps + 1):
            obs, _, terminated, truncated, info = self.env.step(self.pilot.act(obs, info["scr"]))
            if terminated or truncated:
                obs, info = self.env.reset()
            if not callback(step):
                return

    def save(self, directory: Path) -> Path:
        path = directory / "model.txt"
        path.write_text("scripted\n")
        return path


@pytest.mark.slow
def test_cli_bad_hyperparameter_is_one_line_exit_2(tmp_path):
    run = tmp_path / "run"
    bad = run_cli(
        "train", "--algo", "dqn", "--scenario", "racetrack", "--out", str(run),
        "--steps", "10", "--hp", "learning_rate=abc",
    )  # fmt: skip
    assert bad.returncode == 2
    assert (
        bad.stderr.strip()
        == "error: hyperparameter learning_rate of dqn: expected float, got 'abc'"
    )
    assert not run.exists()  # no half-written run directory


@pytest.mark.slow
@pytest.mark.parametrize("stop", [False, True])
def test_stop_when_learned_ends_training_with_the_first_learned_episode(
    tmp_path, monkeypatch, stop
):
    scripted = dataclasses.replace(
        BUILTINS["qlearn"], build=lambda env, *_: _CenterlineLearner(env), load=print
    )  # the contestant API: Q-learning's name and settings, a scripted learner
    monkeypatch.setattr("lkbench.run.train.resolve", lambda name: scripted)
    config = dataclasses.replace(
        tiny_config("qlearn", tmp_path / "run", steps=1500),
        max_episode_steps=300,  # the centreline driver laps racetrack in ~200 steps
        stop_when_learned=stop,
        checkpoint_every_s=1e9,
    )
    summary = train(config)
    assert summary["converged_episode"] == 0 and summary["converged_step"] == 300
    assert summary["steps"] == 1500  # the budget, as recorded either way
    if stop:
        assert summary["steps_trained"] == 300 and summary["episodes"] == 1
    else:
        assert summary["steps_trained"] == 1500 and summary["episodes"] == 5


@pytest.mark.slow
def test_evaluate_refuses_an_agent_on_another_feature_set(tmp_path):
    run = tmp_path / "run"
    train(tiny_config("qlearn", run, steps=200))
    _cfg, agent, env = load_run(run)
    other = LaneKeepingEnv("racetrack", features="paper")
    with pytest.raises(InputError, match="evaluate it with its own feature set"):
        evaluate(other, agent, episodes=1)
    assert evaluate(env, agent, episodes=1)["features"] == "lane"
    env.close()
    other.close()


@pytest.mark.slow
@pytest.mark.parametrize("algo", sorted(BUILTINS))
def test_cli_train_then_eval(tmp_path, algo):
    run = tmp_path / "run"
    hp = [
        arg
        for key, value in TINY_HYPERPARAMETERS[algo].items()
        for arg in ("--hp", f"{key}={value}")
    ]
    trained = run_cli(
        "train",
        "--algo",
        algo,
        "--scenario",
        "racetrack",
        "--out",
        str(run),
        "--steps",
        "300",
        "--max-episode-steps",
        "100",
        *hp,
    )
    assert trained.returncode == 0, trained.stderr
    config = json.loads((run / "config.json").read_text())
    assert config["algo"] == algo and config["steps"] == 300
    assert config["run"]["versions"]["stable-baselines3"] and config["run"]["git_commit"]
    for key, value in TINY_HYPERPARAMETERS[algo].items():
        assert config["hyperparameters"][key] == value
    evaluated = run_cli("eval", str(run), "--episodes", "2")
    assert evaluated.returncode == 0, evaluated.stderr
    result = json.loads((run / "eval.json").read_text())
    assert result["seeds"] == [1_000_000, 1_000_001]
    assert len(result["per_episode"]) == 2
    rows = read_rows(run / "trajectory.csv.xz")
    assert list(rows[0])[:6] == ["step", "x", "y", "s", "trackPos", "steer"]
    assert config["sensor_convention"] == SENSOR_CONVENTION


@pytest.mark.slow
def test_eval_refuses_a_run_recorded_with_mirrored_sensors(tmp_path):
    run = tmp_path / "run"
    trained = run_cli(
        "train", "--algo", "qlearn", "--scenario", "racetrack", "--out", str(run),
        "--steps", "50", "--max-episode-steps", "50",
    )  # fmt: skip
    assert trained.returncode == 0, trained.stderr
    config = json.loads((run / "config.json").read_text())
    del config["sensor_convention"]  # as every run written before the field existed
    (run / "config.json").write_text(json.dumps(config))
    refused = run_cli("eval", str(run), "--episodes", "1")
    assert refused.returncode == 2
    assert refused.stderr.count("\n") == 1 and "Traceback" not in refused.stderr
    assert "sensor convention 1" in refused.stderr and "retrain" in refused.stderr
    assert not (run / "eval.json").exists()


@pytest.mark.slow
def test_cli_rejects_unknown_hyperparameters_and_algorithms(tmp_path):
    args = ("train", "--scenario", "racetrack", "--out", str(tmp_path / "x"), "--steps", "10")
    bad_hp = run_cli(*args, "--algo", "qlearn", "--hp", "alpah=0.1", timeout=120)
    assert bad_hp.returncode == 2 and "unknown hyperparameter(s) alpah" in bad_hp.stderr
    bad_algo = run_cli(*args, "--algo", "ppo", timeout=120)
    assert bad_algo.returncode == 2 and "unknown algorithm 'ppo'" in bad_algo.stderr
    assert "Traceback" not in bad_hp.stderr + bad_algo.stderr


@pytest.mark.slow
@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")
def test_divergence_stops_training_naming_the_step(tmp_path):
    config = TrainConfig(
        algo="qlearn",
        scenario="racetrack",
        out=tmp_path / "nan",
        steps=2000,
        hp={"alpha": 1e308, "epsilon_start": 0.0, "epsilon_end": 0.0},
    )
    with pytest.raises(TrainingDiverged, match=r"not finite at training step \d+"):
        train(config)
    assert not (tmp_path / "nan" / "summary.json").exists()


@pytest.mark.slow
def test_train_refuses_an_existing_run_directory_unless_forced(tmp_path):
    run = tmp_path / "run"
    run.mkdir()
    (run / "eval.json").write_text("{}")  # an earlier run's evaluation
    args = ("train", "--algo", "qlearn", "--scenario", "racetrack", "--out", str(run),
            "--steps", "50", "--max-episode-steps", "50")  # fmt: skip
    refused = run_cli(*args)
    assert refused.returncode == 2 and "--force" in refused.stderr
    assert "Traceback" not in refused.stderr
    assert [p.name for p in run.iterdir()] == ["eval.json"]  # left as it was
    forced = run_cli(*args, "--force")
    assert forced.returncode == 0, forced.stderr
    assert not (run / "eval.json").exists() and (run / "summary.json").is_file()
    config = json.loads((run / "config.json").read_text())
    assert config["steps"] == 50 and config["hyperparameters"]["total_steps"] == 50


@pytest.mark.slow
@pytest.mark.parametrize(
    "algo,steps,hp", [("qlearn", 10_000, []), ("dqn", 5_000, ["--hp", "learning_starts=100"])]
)
def test_kill_9_during_training_then_resume_finishes_the_run(tmp_path, algo, steps, hp):
    """A run killed with SIGKILL continues from its last checkpoint with --resume; the
    episodes finished before the checkpoint are kept as they were written."""
    run = tmp_path / "run"
    args = ["train", "--algo", algo, "--scenario", "racetrack", "--out", str(run), "--steps",
            str(steps), "--max-episode-steps", "100", "--checkpoint-every", "0", *hp]  # fmt: skip
    proc = subprocess.Popen([sys.executable, "-m", "lkbench", *args], stderr=subprocess.DEVNULL)
    state = run / "checkpoint" / "state.json"
    deadline = time.monotonic() + 600  # generous: the machine may be running a suite
    while not (state.is_file() and json.loads(state.read_text())["episodes"] >= 4):
        assert proc.poll() is None and time.monotonic() < deadline, "no checkpoint in time"
        time.sleep(0.05)
    proc.kill()
    proc.wait()
    assert not (run / "summary.json").exists()
    checkpoint = run / ("checkpoint" if state.is_file() else "checkpoint.old")
    kept = json.loads((checkpoint / "state.json").read_text())["episodes"]
    before = episode_rows(run)[:kept]
    assert len(before) == kept
    busy = run_cli(*args)
    assert busy.returncode == 2 and "--resume" in busy.stderr
    resumed = run_cli("train", "--resume", "--out", str(run))
    assert resumed.returncode == 0, resumed.stderr
    rows = episode_rows(run)
    assert rows[:kept] == before and len(rows) > kept
    assert [int(r["episode"]) for r in rows] == list(range(len(rows)))
    assert steps - 100 <= int(rows[-1]["total_steps"]) <= steps
    config = json.loads((run / "config.json").read_text())
    assert config["resumed"][0]["episodes_kept"] == kept
    assert (run / "summary.json").is_file() and not (run / "checkpoint").exists()
    again = run_cli("train", "--resume", "--out", str(run))
    assert again.returncode == 2 and "nothing to resume" in again.stderr


@pytest.mark.slow
def test_an_internal_error_keeps_its_traceback_and_exits_1(tmp_path):
    """Only lkbench's InputError is the user's mistake; a ValueError from inside
    (numpy, torch, SB3, lkbench itself) is not turned into a one-line exit 2."""
    import subprocess
    import sys

    code = (
        "import sys, lkbench.run.train as t\n"
        "def broken(*a, **k): raise ValueError('an internal failure')\n"
        "t.train = broken\n"
        "from lkbench.cli import main\n"
        "sys.argv = ['lkbench'] + sys.argv[1:]\n"
        "main()\n"
    )
    args = ["train", "--algo", "qlearn", "--scenario", "racetrack", "--out", str(tmp_path / "r")]
    proc = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True)
    assert proc.returncode == 1
    assert "Traceback" in proc.stderr and "ValueError: an internal failure" in proc.stderr


@pytest.mark.slow
def test_outputs_that_cannot_be_written_are_one_line_exit_2(tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    cases = [
        ("train", "--algo", "qlearn", "--scenario", "racetrack", "--out", str(blocker / "run"),
         "--steps", "10"),
        ("scenario", "render", "hairpin", "-o", str(blocker / "x.png")),
    ]  # fmt: skip
    for args in cases:
        proc = run_cli(*args)
        assert proc.returncode == 2, args
        assert proc.stderr.count("\n") == 1 and "cannot write there" in proc.stderr
    made = run_cli("scenario", "render", "hairpin", "-o", str(tmp_path / "new" / "dir" / "h.png"))
    assert made.returncode == 0, made.stderr
    assert (tmp_path / "new" / "dir" / "h.png").is_file()
