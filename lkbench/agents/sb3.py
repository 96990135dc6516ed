"""Stable-Baselines3 agents: tiled DQN (with and without replay), DDAC, TD3, SAC.

- ``dqn``: SB3 DQN over the shared action tiles, with its replay memory and target
  network.
- ``dqn-noreplay``: the paper's variant without replay memory. In SB3 terms: a replay
  buffer of ONE transition and batches of one, one gradient step per env step from
  the first transition on: every update uses the latest transition, once. The target
  network is kept (copied every ``target_update_interval`` steps, 500 by default;
  ``--hp target_update_interval=1`` removes it too).
- ``ddac``: the paper's deep deterministic actor-critic, SB3's DDPG with a stateful
  Ornstein-Uhlenbeck exploration noise (SB3's ``OrnsteinUhlenbeckActionNoise`` keeps
  its previous value and is reset at every episode end; the best-known TORCS DDPG
  client's "OU" noise had no state). Small networks ([64, 64]) by default: on this
  CPU they train about 3x faster than the [400, 300] of the DDPG paper.
- ``td3``, ``sac``: modern references on the same continuous actions.

One torch thread per training process: see :func:`lkbench.agents.one_thread_per_process`.
"""

from __future__ import annotations

import pickle
import random
from collections.abc import Callable
from pathlib import Path
from typing import Any, cast

import gymnasium as gym
import numpy as np
import torch
from stable_baselines3 import DDPG, DQN, SAC, TD3
from stable_baselines3.common.base_class import BaseAlgorithm
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.logger import Logger
from stable_baselines3.common.noise import OrnsteinUhlenbeckActionNoise
from stable_baselines3.common.off_policy_algorithm import OffPolicyAlgorithm

from lkbench.agents.base import StepCallback, check_finite
from lkbench.agents.params import DDACParams, DQNNoReplayParams, DQNParams, SACParams, TD3Params
from lkbench.agents.tiles import ActionTiles, StateTiles, state_tiles
from lkbench.core.errors import InputError
from lkbench.task.sensors import SCRState

MODEL_FILE = "model.zip"
REPLAY_FILE = "replay_buffer.pkl"
#: The random streams SB3 draws from while it learns (numpy's global generator for
#: epsilon and replay batches, the action space's for random actions, torch's and
#: Python's), saved with a checkpoint: a resumed run draws what it would have drawn.
RNG_FILE = "rng_streams.pkl"


class TiledActions(gym.ActionWrapper):
    """Discrete(n) actions -> the SCR action of each tile."""

    def __init__(self, env: gym.Env, tiles: ActionTiles) -> None:
        super().__init__(env)
        self.tiles = tiles
        self.action_space = gym.spaces.Discrete(tiles.n)

    def action(self, action: int) -> np.ndarray:
        return self.tiles.action(int(action))


class TiledObservations(gym.ObservationWrapper):
    """Observations -> the tile-coded state as a binary vector (``observation=tiles``)."""

    def __init__(self, env: gym.Env, tiles: StateTiles) -> None:
        super().__init__(env)
        self.tiles = tiles
        self.observation_space = gym.spaces.Box(0.0, 1.0, (tiles.size,), np.float32)

    def observation(self, observation: np.ndarray) -> np.ndarray:
        return self.tiles.binary(observation)


def _discrete_env(env: gym.Env, params: Any) -> tuple[gym.Env, ActionTiles, StateTiles | None]:
    """The env a tiled DQN sees: action tiles, and tile-coded inputs if asked for."""
    actions = ActionTiles(params.steer_tiles)
    if params.observation not in ("features", "tiles"):
        raise InputError(f"observation must be features or tiles, not {params.observation!r}")
    states = state_tiles(env, params) if params.observation == "tiles" else None
    wrapped: gym.Env = TiledActions(env, actions)
    if states is not None:
        wrapped = TiledObservations(wrapped, states)
    return wrapped, actions, states


class _Bridge(BaseCallback):
    """Our per-step callback and the NaN guard, inside SB3's training loop."""

    def __init__(
        self, callback: StepCallback, on_boundary: Callable[[], None] | None = None
    ) -> None:
        super().__init__()
        self.callback = callback
        self.on_boundary = on_boundary

    def _on_rollout_start(self) -> None:
        """SB3 has stored the last step's transition and trained on it."""
        if self.on_boundary is not None:
            self.on_boundary()

    def _on_step(self) -> bool:
        step = self.num_timesteps
        check_finite("observation", np.asarray(self.locals.get("new_obs", 0.0), dtype=float), step)
        check_finite("action", np.asarray(self.locals.get("actions", 0.0), dtype=float), step)
        for key, value in self.model.logger.name_to_value.items():
            if "loss" in key:
                check_finite(key, value, step)
        return self.callback(step)


class SB3Agent:
    """An SB3 model behind lkbench's Agent interface."""

    def __init__(
        self,
        model: BaseAlgorithm,
        env: gym.Env,
        tiles: ActionTiles | None,
        states: StateTiles | None = None,
    ) -> None:
        self.feature_names: tuple[str, ...] = env.get_wrapper_attr("feature_names")
        self.model = model
        self.tiles = tiles
        self.states = states

    def learn(
        self,
        total_steps: int,
        callback: StepCallback,
        start_step: int = 0,
        on_boundary: Callable[[], None] | None = None,
    ) -> None:
        if self.model.tensorboard_log is None:
            # SB3's own logger for verbose=0 writes nothing but makes an empty
            # SB3-<date> directory in the temporary directory at every learn(); this
            # one records the same values (the losses _Bridge checks) and makes none.
            self.model.set_logger(Logger(folder=None, output_formats=[]))
        # Continuing: SB3 counts from the loaded model's num_timesteps, so its
        # exploration and learning-rate schedules resume where they were.
        self.model.learn(
            total_timesteps=total_steps - start_step,
            callback=_Bridge(callback, on_boundary),
            reset_num_timesteps=start_step == 0,
        )

    def act(self, observation: np.ndarray, state: SCRState | None = None) -> np.ndarray:
        if self.states is not None:
            observation = self.states.binary(observation)
        action, _ = self.model.predict(observation, deterministic=True)
        if self.tiles is not None:
            return self.tiles.action(int(action))
        return np.asarray(action, dtype=np.float32)

    def save(self, directory: Path) -> Path:
        path = directory / MODEL_FILE
        self.model.save(path)
        return path

    def save_checkpoint(self, directory: Path) -> None:
        """The model (with its optimiser and step count), for the off-policy learners
        the replay memory, as SB3's CheckpointCallback saves them, and the random
        streams SB3 draws from (``RNG_FILE``)."""
        self.save(directory)
        if getattr(self.model, "replay_buffer", None) is not None:
            cast(OffPolicyAlgorithm, self.model).save_replay_buffer(directory / REPLAY_FILE)
        streams = {
            "numpy": np.random.get_state(),
            "torch": torch.get_rng_state(),
            "python": random.getstate(),
            "action_space": self.model.action_space.np_random.bit_generator.state,
        }
        with (directory / RNG_FILE).open("wb") as f:
            pickle.dump(streams, f)

    def restore_checkpoint(self, directory: Path) -> None:
        if (directory / REPLAY_FILE).is_file():
            cast(OffPolicyAlgorithm, self.model).load_replay_buffer(directory / REPLAY_FILE)
        if (directory / RNG_FILE).is_file():  # checkpoints of lkbench 0.3.0 on
            with (directory / RNG_FILE).open("rb") as f:
                streams = pickle.load(f)  # written by save_checkpoint above
            np.random.set_state(streams["numpy"])
            torch.set_rng_state(streams["torch"])
            random.setstate(streams["python"])
            self.model.action_space.np_random.bit_generator.state = streams["action_space"]


def _common(params: Any, seed: int, tensorboard: str | None) -> dict[str, Any]:
    return {
        "learning_rate": params.learning_rate,
        "gamma": params.gamma,
        "policy_kwargs": {"net_arch": list(params.net_arch)},
        "seed": seed,
        "device": "cpu",
        "verbose": 0,
        "tensorboard_log": tensorboard,
    }


def _ou_noise(params: DDACParams | TD3Params) -> OrnsteinUhlenbeckActionNoise:
    sigma = np.asarray(params.noise_sigma, dtype=np.float64)
    return OrnsteinUhlenbeckActionNoise(
        mean=np.zeros(3), sigma=sigma, theta=params.noise_theta, dt=1.0
    )


def _off_policy(params: Any) -> dict[str, Any]:
    return {
        "buffer_size": params.buffer_size,
        "learning_starts": params.learning_starts,
        "batch_size": params.batch_size,
        "train_freq": params.train_freq,
        "gradient_steps": params.gradient_steps,
    }


def _dqn(env: gym.Env, params: Any, seed: int, tensorboard: str | None, **memory: Any) -> SB3Agent:
    """SB3 DQN over the action tiles; ``memory`` sets replay and target settings."""
    wrapped, actions, states = _discrete_env(env, params)
    model = DQN(
        "MlpPolicy",
        wrapped,
        target_update_interval=params.target_update_interval,
        exploration_fraction=params.exploration_fraction,
        exploration_initial_eps=params.exploration_initial_eps,
        exploration_final_eps=params.exploration_final_eps,
        **memory,
        **_common(params, seed, tensorboard),
    )
    return SB3Agent(model, env, actions, states)


def make_dqn(env: gym.Env, params: DQNParams, seed: int, tensorboard: str | None = None):
    return _dqn(env, params, seed, tensorboard, **_off_policy(params))


def make_dqn_noreplay(
    env: gym.Env, params: DQNNoReplayParams, seed: int, tensorboard: str | None = None
):
    no_replay = {
        "buffer_size": 1,
        "batch_size": 1,
        "learning_starts": 1,
        "train_freq": 1,
        "gradient_steps": 1,
        "tau": 1.0,
    }
    return _dqn(env, params, seed, tensorboard, **no_replay)


def _continuous(
    algo_class: type[OffPolicyAlgorithm],
    env: gym.Env,
    params: Any,
    seed: int,
    tensorboard: str | None,
    **extra: Any,
) -> SB3Agent:
    model = algo_class(
        "MlpPolicy",
        env,
        tau=params.tau,
        **extra,
        **_off_policy(params),
        **_common(params, seed, tensorboard),
    )
    return SB3Agent(model, env, None)


def make_ddac(env: gym.Env, params: DDACParams, seed: int, tensorboard: str | None = None):
    return _continuous(DDPG, env, params, seed, tensorboard, action_noise=_ou_noise(params))


def make_td3(env: gym.Env, params: TD3Params, seed: int, tensorboard: str | None = None):
    return _continuous(TD3, env, params, seed, tensorboard, action_noise=_ou_noise(params))


def make_sac(env: gym.Env, params: SACParams, seed: int, tensorboard: str | None = None):
    return _continuous(SAC, env, params, seed, tensorboard)


_CLASSES: dict[str, type[OffPolicyAlgorithm]] = {
    "dqn": DQN,
    "dqn-noreplay": DQN,
    "ddac": DDPG,
    "td3": TD3,
    "sac": SAC,
}


def load_sb3(algo: str, directory: Path, env: gym.Env, params: Any) -> SB3Agent:
    """A saved SB3 agent, for evaluation."""
    actions = states = None
    if algo.startswith("dqn"):
        env, actions, states = _discrete_env(env, params)
    model = _CLASSES[algo].load(directory / MODEL_FILE, env=env, device="cpu")
    return SB3Agent(model, env, actions, states)
