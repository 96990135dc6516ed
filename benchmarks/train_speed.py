"""Training speed: SB3 DQN and DDAC on an lkbench scenario against the same algorithm,
same networks, on a trivial env of the same observation and action shapes, in one run.

The ratio says how much the env slows the learner: near 1, the learner is the floor.

    python benchmarks/train_speed.py [--steps 4000] [--scenario racetrack]
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np

from lkbench.agents import one_thread_per_process
from lkbench.agents.builtin import BUILTINS
from lkbench.run.provenance import machine_line
from lkbench.task.env import LaneKeepingEnv


class ShapeTwin(gym.Env):
    """Zero observations and rewards with another env's spaces: costs ~nothing."""

    def __init__(self, like: gym.Env, episode_steps: int = 1000) -> None:
        self.observation_space = like.observation_space
        self.action_space = like.action_space
        self.scenario = like.scenario  # what EpisodeLog-free agents read
        self.features = like.features
        self._zero = np.zeros(like.observation_space.shape, dtype=np.float32)
        self._limit = episode_steps
        self._t = 0

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self._t = 0
        return self._zero, {}

    def step(self, action):
        self._t += 1
        return self._zero, 0.0, False, self._t >= self._limit, {}


def steps_per_second(algo: str, env: gym.Env, steps: int, scenario: str) -> float:
    spec = BUILTINS[algo]
    warmup = 500
    params = spec.hyperparameters(scenario, {"learning_starts": warmup})
    agent = spec.build(env, params, 0, None)
    marks: dict[str, float] = {}

    def clock(step: int) -> bool:
        if step == warmup:
            marks["start"] = time.perf_counter()
        return True

    agent.learn(warmup + steps, clock)
    return steps / (time.perf_counter() - marks["start"])


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--steps", type=int, default=4000)
    parser.add_argument("--scenario", default="racetrack")
    args = parser.parse_args()
    print(machine_line())
    one_thread_per_process()
    print(f"training steps/s after 500 warm-up steps, {args.steps} timed steps, 1 torch thread")
    print(f"{'algorithm':<10}{'lkbench ' + args.scenario:>22}{'trivial env':>14}{'ratio':>8}")
    for algo in ("dqn", "ddac"):
        real = steps_per_second(algo, LaneKeepingEnv(args.scenario), args.steps, args.scenario)
        twin = ShapeTwin(LaneKeepingEnv(args.scenario))
        fake = steps_per_second(algo, twin, args.steps, args.scenario)
        print(f"{algo:<10}{real:>22,.0f}{fake:>14,.0f}{real / fake:>8.2f}")


if __name__ == "__main__":
    main()
