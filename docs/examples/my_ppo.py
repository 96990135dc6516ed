"""A contestant from outside lkbench: Stable-Baselines3's PPO (docs/contestants.md).

    lkbench train --algo docs/examples/my_ppo.py:make --scenario racetrack --out runs/ppo
    lkbench bench --suite my-suite.yml   # algorithms: [qlearn, docs/examples/my_ppo.py:make]

``make`` returns the Contestant: its name, how to build and load an agent, its
hyperparameters (a frozen dataclass: lkbench checks every key and type) and their
settings. The agent offers what the harness calls: ``learn`` with the per-step
callback (convergence, progress and stopping go through it), ``act`` (deterministic)
and ``save``. It has no ``save_checkpoint``: a killed run of it starts over.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from stable_baselines3 import PPO
from stable_baselines3.common.callbacks import BaseCallback

from lkbench.agents.contestant import Contestant


@dataclass(frozen=True)
class PPOParams:
    total_steps: int = 80_000
    learning_rate: float = 3e-4
    n_steps: int = 1024
    batch_size: int = 64
    gamma: float = 0.98
    net_arch: list[int] = field(default_factory=lambda: [64, 64])


class _EveryStep(BaseCallback):
    """lkbench's callback (step -> keep going?) inside SB3's loop."""

    def __init__(self, callback) -> None:
        super().__init__()
        self.callback = callback

    def _on_step(self) -> bool:
        return self.callback(self.num_timesteps)


class PPOAgent:
    def __init__(self, model: PPO) -> None:
        self.model = model

    def learn(self, total_steps, callback, start_step=0, on_boundary=None) -> None:
        self.model.learn(total_timesteps=total_steps - start_step, callback=_EveryStep(callback))

    def act(self, observation: np.ndarray, state=None) -> np.ndarray:
        action, _ = self.model.predict(observation, deterministic=True)
        return np.asarray(action, dtype=np.float32)

    def save(self, directory: Path) -> Path:
        path = Path(directory) / "ppo.zip"
        self.model.save(path)
        return path


def build(env, params: PPOParams, seed: int, tensorboard: str | None) -> PPOAgent:
    model = PPO(
        "MlpPolicy", env, learning_rate=params.learning_rate, n_steps=params.n_steps,
        batch_size=params.batch_size, gamma=params.gamma, seed=seed, device="cpu",
        policy_kwargs={"net_arch": list(params.net_arch)}, tensorboard_log=tensorboard,
    )  # fmt: skip
    return PPOAgent(model)


def load(directory: Path, env, params: PPOParams) -> PPOAgent:
    return PPOAgent(PPO.load(Path(directory) / "ppo.zip", env=env, device="cpu"))


def make() -> Contestant:
    return Contestant(
        name="ppo",
        description="PPO (Stable-Baselines3), a user's contestant",
        build=build,
        load=load,
        params=PPOParams,
        settings={"default": {"total_steps": 80_000}},
        version="1",
    )
