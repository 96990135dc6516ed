"""Hill climbing over the gains of a steering controller: a tiny lkbench contestant.

The policy steers on the heading error and the lateral offset (SCR's ``angle`` and
``trackPos``, as snakeoil's example driver does) and holds a target speed (speedX/300). Learning is
random-search hill climbing: each window of steps tries the best gains with Gaussian
noise added and keeps them if the window's return is higher.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from lkbench.agents.contestant import Contestant

GAINS = "gains.json"


@dataclass(frozen=True)
class HillClimbParams:
    total_steps: int = 20_000
    window: int = 200
    """Steps each candidate drives."""
    sigma: float = 0.2
    """Relative size of the perturbations."""


class HillClimbAgent:
    def __init__(self, env, params: HillClimbParams, seed: int, gains=None) -> None:
        self.env = env
        self.params = params
        self.seed = seed
        self.rng = np.random.default_rng(seed)
        names = list(env.get_wrapper_attr("feature_names"))
        self.index = {name: names.index(name) for name in ("angle", "trackPos", "speedX")}
        self.gains = np.asarray(gains if gains is not None else [10.0, 0.3, 0.15], float)

    def _act(self, obs: np.ndarray, gains: np.ndarray) -> np.ndarray:
        angle, pos, speed = (obs[self.index[k]] for k in ("angle", "trackPos", "speedX"))
        steer = float(np.clip(gains[0] * angle - gains[1] * pos, -1.0, 1.0))
        accel = float(np.clip((gains[2] - speed) * 20.0, 0.0, 1.0))  # toward the target
        return np.array([steer, accel, 0.0], dtype=np.float32)

    def act(self, observation, state=None) -> np.ndarray:
        return self._act(observation, self.gains)

    def learn(self, total_steps, callback, start_step=0, on_boundary=None) -> None:
        obs, _ = self.env.reset(seed=self.seed)
        best, candidate, total = -np.inf, self.gains, 0.0
        for step in range(start_step + 1, total_steps + 1):
            obs, reward, terminated, truncated, _ = self.env.step(self._act(obs, candidate))
            total += float(reward)
            if terminated or truncated:
                obs, _ = self.env.reset()
            if step % self.params.window == 0:
                if total > best:
                    best, self.gains = total, candidate
                noise = self.rng.normal(0.0, self.params.sigma, 3)
                candidate, total = self.gains * (1.0 + noise), 0.0
            if not callback(step):
                return

    def save(self, directory: Path) -> Path:
        path = Path(directory) / GAINS
        path.write_text(json.dumps({"gains": self.gains.tolist(), **asdict(self.params)}))
        return path


def load(directory: Path, env, params: HillClimbParams) -> HillClimbAgent:
    gains = json.loads((Path(directory) / GAINS).read_text())["gains"]
    return HillClimbAgent(env, params, 0, gains)


def contestant() -> Contestant:
    return Contestant(
        name="hillclimb",
        description="hill climbing over a steering controller's gains (a plugin)",
        build=lambda env, params, seed, tensorboard: HillClimbAgent(env, params, seed),
        load=load,
        params=HillClimbParams,
        settings={"default": {"total_steps": 20_000}},
    )
