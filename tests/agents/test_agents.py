"""The agents: tiles, hyperparameters, training and evaluation from the CLI."""

from __future__ import annotations

import csv
import dataclasses
import json
import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from lkbench.agents.base import TrainingDiverged, load_hyperparameters, parse_overrides
from lkbench.agents.catalog import ALGORITHMS
from lkbench.agents.params import DDACParams, QLearningParams
from lkbench.agents.scripted import make_policy
from lkbench.agents.tiles import ActionTiles, TileCoder
from lkbench.core.errors import InputError
from lkbench.core.jsonio import read_json, write_json
from lkbench.run.evaluation import evaluate
from lkbench.run.train import TrainConfig, load_run, make_env, train
from lkbench.task.env import LaneKeepingEnv
from lkbench.task.sensors import SENSOR_CONVENTION
from lkbench.testing import run_cli

#: Tiny budgets: SB3's replay algorithms start learning after 100 steps here.
TINY = {
    "qlearn": {},
    "dqn": {"learning_starts": 100},
    "dqn-noreplay": {},
    "ddac": {"learning_starts": 100},
    "td3": {"learning_starts": 100},
    "sac": {"learning_starts": 100},
}


def test_action_tiles_grid_and_snap():
    tiles = ActionTiles(7)
    assert tiles.n == 21
    assert np.allclose(tiles.action(0), [-1.0, 1.0, 0.0])  # full right, throttle
    assert np.allclose(tiles.action(20), [1.0, 0.0, 1.0])  # full left, brake
    assert tiles.snap(np.array([0.05, 0.9, 0.1])) == 9  # straight ahead, throttle
    for i in range(tiles.n):
        assert tiles.snap(tiles.action(i)) == i


def test_tile_coder_generalises_locally():
    coder = TileCoder(np.zeros(2), np.ones(2), tiles=8, tilings=8, size=4096)
    a = coder.active(np.array([0.5, 0.5]))
    near = coder.active(np.array([0.51, 0.5]))
    far = coder.active(np.array([0.1, 0.9]))
    assert len(a) == 8 and np.array_equal(a, coder.active(np.array([0.5, 0.5])))
    assert len(set(a) & set(near)) >= 6
    assert len(set(a) & set(far)) == 0


def test_hyperparameters_resolve_and_reject_unknown_keys():
    params = load_hyperparameters("ddac", "racetrack", {"learning_rate": 3e-4}, DDACParams)
    assert params.learning_rate == 3e-4 and params.net_arch == [64, 64]
    with pytest.raises(ValueError, match=r"unknown hyperparameter.*lerning_rate"):
        load_hyperparameters("ddac", "racetrack", {"lerning_rate": 1.0}, DDACParams)
    for name, algo in ALGORITHMS.items():
        assert load_hyperparameters(name, "racetrack", {}, algo.params).total_steps > 0


def test_overrides_are_typed():
    assert parse_overrides(["alpha=0.5", "net_arch=[32, 32]", "tiles=4"]) == {
        "alpha": 0.5,
        "net_arch": [32, 32],
        "tiles": 4,
    }
    with pytest.raises(ValueError, match="key=value"):
        parse_overrides(["alpha"])


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ({"learning_rate": "fast"}, "hyperparameter learning_rate of ddac: expected float"),
        ({"gamma": 1.5}, "hyperparameter gamma of ddac: 1.5 is outside [0, 1]"),
        ({"batch_size": 2.5}, "hyperparameter batch_size of ddac: expected an integer"),
        ({"net_arch": [64, 0]}, "hyperparameter net_arch of ddac: 0 is outside"),
        ({"net_arch": 64}, "hyperparameter net_arch of ddac: expected a list"),
        ({"noise_sigma": [0.1, "x", 0.1]}, "noise_sigma of ddac[1]: expected float"),
        ({"learning_rate": True}, "learning_rate of ddac: expected float, got True"),
    ],
)
def test_hyperparameters_are_type_and_range_checked(override, message):
    with pytest.raises(ValueError) as info:
        load_hyperparameters("ddac", "racetrack", override, DDACParams)
    assert message in str(info.value)


def test_numbers_written_as_text_are_read_as_numbers():
    # YAML 1.1 reads 1e-3 (no dot) as text: --hp learning_rate=1e-3 must still work.
    (value,) = parse_overrides(["learning_rate=1e-3"]).values()
    assert value == "1e-3"
    params = load_hyperparameters("ddac", "racetrack", {"learning_rate": value}, DDACParams)
    assert params.learning_rate == 0.001 and isinstance(params.learning_rate, float)
    assert (
        load_hyperparameters("ddac", "racetrack", {"batch_size": 32.0}, DDACParams).batch_size == 32
    )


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


def _episodes(run: Path) -> list[dict]:
    with (run / "episodes.csv").open() as f:
        return [{k: v for k, v in row.items() if k != "wall_time_s"} for row in csv.DictReader(f)]


def _tiny_config(algo: str, out: Path, steps: int = 400, seed: int = 0) -> TrainConfig:
    return TrainConfig(
        algo=algo,
        scenario="racetrack",
        out=out,
        seed=seed,
        steps=steps,
        hp=TINY[algo],
        max_episode_steps=120,
        learned_laps=1,
    )


class _CenterlineLearner:
    """A scripted stand-in for a learner (its policy is the centreline driver's, so it
    laps in its first episode): what ``train`` does around ``Agent.learn``, on the
    real env, is under test, not learning."""

    def __init__(self, env) -> None:
        self.env = env
        self.pilot = make_policy(
            "centerline", env.unwrapped.track, env.unwrapped.scenario.vehicle, 0
        )

    def learn(self, total_steps: int, callback, start_step: int = 0) -> None:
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
@pytest.mark.parametrize("stop", [False, True])
def test_stop_when_learned_ends_training_with_the_first_learned_episode(
    tmp_path, monkeypatch, stop
):
    scripted = SimpleNamespace(params=QLearningParams, make=lambda env, *_: _CenterlineLearner(env))
    monkeypatch.setattr("lkbench.run.train.algorithm", lambda name: scripted)
    config = dataclasses.replace(
        _tiny_config("qlearn", tmp_path / "run", steps=1500),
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
@pytest.mark.parametrize("algo", ["qlearn", "dqn", "ddac"])
def test_same_seed_same_episodes(tmp_path, algo):
    for name in ("a", "b"):
        train(_tiny_config(algo, tmp_path / name, seed=7))
    rows_a, rows_b = _episodes(tmp_path / "a"), _episodes(tmp_path / "b")
    assert len(rows_a) >= 3
    assert rows_a == rows_b


@pytest.mark.slow
@pytest.mark.parametrize("algo", sorted(ALGORITHMS))
def test_a_reloaded_agent_acts_as_the_trained_one(tmp_path, algo):
    """The saved agent, reloaded the way ``lkbench eval`` does (hyperparameters back from
    config.json, keys sorted), picks the trained agent's action on every observation of
    a rollout: a loader that dropped the weights or coded states differently fails."""
    cfg = _tiny_config(algo, tmp_path / "unused")
    env = make_env(cfg)
    spec = ALGORITHMS[algo]
    params = load_hyperparameters(algo, env.scenario.name, TINY[algo], spec.params)
    trained = spec.make(env, params, 3, None)
    trained.learn(3000, lambda step: True)
    trained.save(tmp_path)
    write_json(tmp_path / "hp.json", dataclasses.asdict(params))
    reloaded = spec.load(tmp_path, make_env(cfg), spec.params(**read_json(tmp_path / "hp.json")))
    observations = _rollout_observations(make_env(cfg), trained)
    actions = np.array([trained.act(obs) for obs in observations])
    assert len(np.unique(actions, axis=0)) > 1, "the trained agent must act on its state"
    np.testing.assert_array_equal(actions, [reloaded.act(obs) for obs in observations])


@pytest.mark.slow
def test_evaluate_refuses_an_agent_on_another_feature_set(tmp_path):
    run = tmp_path / "run"
    train(_tiny_config("qlearn", run, steps=200))
    _cfg, agent, env = load_run(run)
    other = LaneKeepingEnv("racetrack", features="paper")
    with pytest.raises(InputError, match="evaluate it with its own feature set"):
        evaluate(other, agent, episodes=1)
    assert evaluate(env, agent, episodes=1)["features"] == "lane"
    env.close()
    other.close()


def _rollout_observations(env, agent, steps: int = 120) -> list[np.ndarray]:
    """Observations of an episode driven by ``agent`` with every 4th action random, so
    that they cover more than the greedy path."""
    rng = np.random.default_rng(0)
    env.action_space.seed(0)
    obs, _ = env.reset(seed=11)
    seen = [obs]
    for step in range(steps):
        action = env.action_space.sample() if step % 4 == 0 else agent.act(obs)
        obs, _, terminated, truncated, _ = env.step(np.asarray(action, dtype=np.float32))
        seen.append(obs)
        if terminated or truncated:
            obs, _ = env.reset(seed=int(rng.integers(1000)))
    return seen


@pytest.mark.slow
@pytest.mark.parametrize("algo", sorted(ALGORITHMS))
def test_cli_train_then_eval(tmp_path, algo):
    run = tmp_path / "run"
    hp = [arg for key, value in TINY[algo].items() for arg in ("--hp", f"{key}={value}")]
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
    for key, value in TINY[algo].items():
        assert config["hyperparameters"][key] == value
    evaluated = run_cli("eval", str(run), "--episodes", "2")
    assert evaluated.returncode == 0, evaluated.stderr
    result = json.loads((run / "eval.json").read_text())
    assert result["seeds"] == [1_000_000, 1_000_001]
    assert len(result["per_episode"]) == 2
    header = (run / "trajectory.csv").read_text().splitlines()[0]
    assert header.startswith("step,x,y,s,trackPos,steer")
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
def test_the_readme_example_runs():
    import gymnasium as gym
    from stable_baselines3 import SAC

    env = gym.make("lkbench/Racetrack-v4", termination="out-of-track", max_steps=1000)
    model = SAC("MlpPolicy", env, policy_kwargs={"net_arch": [64, 64]}, seed=0, learning_starts=50)
    model.learn(total_timesteps=120)
    obs, info = env.reset(seed=1)
    action = model.predict(obs, deterministic=True)[0]
    _, reward, _, _, info = env.step(action)
    assert model.num_timesteps == 120 and env.action_space.contains(action)
    assert np.isfinite(reward) and info["termination"] is None
    assert -1.0 < info["scr"].trackPos < 1.0 and info["scr"].laps == 0


def test_qlearning_params_defaults_name_observation_entries():
    env = make_env(_tiny_config("qlearn", Path("unused")))
    for name in QLearningParams().inputs:
        env.features.index(name)


def test_state_tiles_check_their_inputs_and_encode_binary():
    from lkbench.agents.tiles import StateTiles

    names = ("angle", "trackPos", "speedX")
    tiles = StateTiles(names, {"trackPos": [-1.0, 1.0], "speedX": [0.0, 0.5]}, 8, 4, 512)
    v = tiles.binary(np.array([0.1, 0.3, 0.2], dtype=np.float32))
    assert v.shape == (512,) and v.dtype == np.float32 and 1 <= v.sum() <= 4
    with pytest.raises(ValueError, match="not observation entries"):
        StateTiles(names, {"track9": [0.0, 1.0]}, 8, 4, 512)


@pytest.mark.slow
def test_dqn_observation_must_be_features_or_tiles(tmp_path):
    config = _tiny_config("dqn", tmp_path / "bad")
    bad = TrainConfig(**{**config.__dict__, "hp": {**config.hp, "observation": "pixels"}})
    with pytest.raises(ValueError, match="observation must be features or tiles"):
        train(bad)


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
    "algo,steps,hp", [("qlearn", 60_000, []), ("dqn", 5_000, ["--hp", "learning_starts=100"])]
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
    before = _episodes(run)[:kept]
    assert len(before) == kept
    busy = run_cli(*args)
    assert busy.returncode == 2 and "--resume" in busy.stderr
    resumed = run_cli("train", "--resume", "--out", str(run))
    assert resumed.returncode == 0, resumed.stderr
    rows = _episodes(run)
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
def test_importing_lkbench_changes_nothing_of_the_process():
    """Threads are set where a training process starts, not at import."""
    import subprocess
    import sys

    code = (
        "import os, torch; before = torch.get_num_threads()\n"
        "import lkbench, lkbench.agents.sb3, lkbench.run.train, lkbench.bench.worker\n"
        "assert 'OMP_NUM_THREADS' not in os.environ, 'OMP_NUM_THREADS set at import'\n"
        "assert torch.get_num_threads() == before, 'torch threads changed at import'\n"
        "from lkbench.agents import one_torch_thread\n"
        "one_torch_thread(); assert torch.get_num_threads() == 1\n"
    )
    env = {k: v for k, v in __import__("os").environ.items() if k != "OMP_NUM_THREADS"}
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert proc.returncode == 0, proc.stderr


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
