"""The agents: tiles, hyperparameters, training and evaluation from the CLI."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from lkbench.agents.base import parse_overrides
from lkbench.agents.builtin import BUILTINS
from lkbench.agents.params import QLearningParams
from lkbench.agents.tiles import ActionTiles, TileCoder
from lkbench.core.jsonio import read_json, write_json
from lkbench.run.train import TrainConfig, make_env, train
from lkbench.testing import TINY_HYPERPARAMETERS, episode_rows, tiny_config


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
    ddac = BUILTINS["ddac"]
    params = ddac.hyperparameters("racetrack", {"learning_rate": 3e-4})
    assert params.learning_rate == 3e-4 and params.net_arch == [64, 64]
    with pytest.raises(ValueError, match=r"unknown hyperparameter.*lerning_rate"):
        ddac.hyperparameters("racetrack", {"lerning_rate": 1.0})
    for algo in BUILTINS.values():
        assert algo.hyperparameters("racetrack", {}).total_steps > 0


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
        BUILTINS["ddac"].hyperparameters("racetrack", override)
    assert message in str(info.value)


def test_numbers_written_as_text_are_read_as_numbers():
    # YAML 1.1 reads 1e-3 (no dot) as text: --hp learning_rate=1e-3 must still work.
    (value,) = parse_overrides(["learning_rate=1e-3"]).values()
    assert value == "1e-3"
    params = BUILTINS["ddac"].hyperparameters("racetrack", {"learning_rate": value})
    assert params.learning_rate == 0.001 and isinstance(params.learning_rate, float)
    assert BUILTINS["ddac"].hyperparameters("racetrack", {"batch_size": 32.0}).batch_size == 32


@pytest.mark.slow
@pytest.mark.parametrize("algo", ["qlearn", "dqn", "ddac"])
def test_same_seed_same_episodes(tmp_path, algo):
    for name in ("a", "b"):
        train(tiny_config(algo, tmp_path / name, seed=7))
    rows_a, rows_b = episode_rows(tmp_path / "a"), episode_rows(tmp_path / "b")
    assert len(rows_a) >= 3
    assert rows_a == rows_b


@pytest.mark.slow
@pytest.mark.parametrize("algo", sorted(BUILTINS))
def test_a_reloaded_agent_acts_as_the_trained_one(tmp_path, algo):
    """The saved agent, reloaded the way ``lkbench eval`` does (hyperparameters back from
    config.json, keys sorted), picks the trained agent's action on every observation of
    a rollout: a loader that dropped the weights or coded states differently fails.
    A short run may end with a policy that picks one action everywhere (which seed does
    depends on the CPU's float rounding): the next seed is tried, so that the equality
    below is never that of two constant policies."""
    cfg = tiny_config(algo, tmp_path / "unused")
    env = make_env(cfg)
    spec = BUILTINS[algo]
    params = spec.hyperparameters(env.scenario.name, TINY_HYPERPARAMETERS[algo])
    for seed in (3, 4, 5, 6):
        trained = spec.build(env, params, seed, None)
        trained.learn(3000, lambda step: True)
        observations = _rollout_observations(make_env(cfg), trained)
        actions = np.array([trained.act(obs) for obs in observations])
        if len(np.unique(actions, axis=0)) > 1:
            break
    assert len(np.unique(actions, axis=0)) > 1, "the trained agent must act on its state"
    trained.save(tmp_path)
    write_json(tmp_path / "hp.json", dataclasses.asdict(params))
    reloaded = spec.load(tmp_path, make_env(cfg), spec.params(**read_json(tmp_path / "hp.json")))
    np.testing.assert_array_equal(actions, [reloaded.act(obs) for obs in observations])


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
    env = make_env(tiny_config("qlearn", Path("unused")))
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
    config = tiny_config("dqn", tmp_path / "bad")
    bad = TrainConfig(**{**config.__dict__, "hp": {**config.hp, "observation": "pixels"}})
    with pytest.raises(ValueError, match="observation must be features or tiles"):
        train(bad)


@pytest.mark.slow
def test_importing_lkbench_changes_nothing_of_the_process():
    """Threads are set where a training process starts, not at import, and numba
    compiles after they are set though it was imported before."""

    code = (
        "import os, numba, torch; before = torch.get_num_threads(), numba.get_num_threads()\n"
        "import lkbench, lkbench.agents.sb3, lkbench.run.train, lkbench.bench.worker\n"
        "import lkbench.fast.kernels\n"
        "assert 'OMP_NUM_THREADS' not in os.environ, 'OMP_NUM_THREADS set at import'\n"
        "now = torch.get_num_threads(), numba.get_num_threads()\n"
        "assert now == before, 'threads changed at import'\n"
        "from lkbench.agents import one_thread_per_process\n"
        "one_thread_per_process()\n"
        "assert (torch.get_num_threads(), numba.get_num_threads()) == (1, 1)\n"
        "f = numba.njit(lambda x: x + 1)\n"
        "assert f(1) == 2  # numba still compiles (it rereads its environment to)\n"
    )
    variables = ("OMP_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS")
    env = {k: v for k, v in __import__("os").environ.items() if k not in variables}
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env)
    assert proc.returncode == 0, proc.stderr


def test_training_an_sb3_agent_leaves_nothing_in_the_temporary_directory(tmp_path, monkeypatch):
    """SB3's default logger makes an empty SB3-<date> directory in the temporary
    directory for every learn(), even when it writes nothing (hundreds of them after a
    suite); lkbench gives the model a logger that writes nowhere instead."""
    import tempfile

    scratch = tmp_path / "tmp"
    scratch.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(scratch))
    train(tiny_config("ddac", tmp_path / "run", steps=50))
    assert list(scratch.iterdir()) == []
