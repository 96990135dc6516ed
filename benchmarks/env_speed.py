"""Env speed: lkbench's envs against highway-env's own, measured in one process.

Rows (steps per second of the policy, 15 Hz physics / 5 Hz policy):
  - highway-env racetrack-v0 as shipped (OccupancyGrid observation, random actions);
  - the bare physics of an lkbench scenario: highway-env's road.act/road.step with the
    same vehicles, replaying the centerline driver's recorded actions (no SCR);
  - the lkbench env (SCR adapter, features, reward, termination) replaying the same
    actions, hence the same trajectories;
and the SCR adapter alone, in microseconds per call.

    python benchmarks/env_speed.py [--steps 3000] [--scenario racetrack]
"""

from __future__ import annotations

import argparse
import time
import warnings

import gymnasium as gym
import numpy as np

import lkbench  # noqa: F401  (registers the lkbench ids)
from lkbench.drivers import make_policy
from lkbench.env import LaneKeepingEnv


def highway_env_racetrack(steps: int) -> float:
    import highway_env  # noqa: F401

    env = gym.make("racetrack-v0")
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    start = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(rng.uniform(-1, 1, size=1))
        if terminated or truncated:
            env.reset()
    elapsed = time.perf_counter() - start
    env.close()
    return steps / elapsed


def record_episodes(env: LaneKeepingEnv, steps: int) -> list[list[np.ndarray]]:
    """The centerline driver's actions, episode by episode (seed = episode index)."""
    pilot = make_policy("centerline", env.track, env.scenario.vehicle, 0)
    obs, info = env.reset(seed=0)
    episodes: list[list[np.ndarray]] = [[]]
    for _ in range(steps):
        action = pilot.act(obs, info["scr"])
        episodes[-1].append(action)
        obs, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            obs, info = env.reset(seed=len(episodes))
            episodes.append([])
    return episodes


def replay(env: LaneKeepingEnv, episodes: list[list[np.ndarray]], bare: bool) -> float:
    """Steps/s replaying recorded actions through env.step, or backend.step alone.

    Both replays drive exactly the same trajectories (same seeds, same actions), so
    the difference is the cost of the SCR adapter, features, reward and termination.
    """
    total, elapsed = 0, 0.0
    for seed, actions in enumerate(episodes):
        env.reset(seed=seed)
        step = env.backend.step
        start = time.perf_counter()
        if bare:
            for a in actions:
                step(float(a[0]), float(a[1]), float(a[2]), False)
        else:
            for a in actions:
                env.step(a)
        elapsed += time.perf_counter() - start
        total += len(actions)
    return total / elapsed


def adapter_us(env: LaneKeepingEnv, calls: int = 20000) -> float:
    env.reset(seed=0)
    for _ in range(50):
        env.step(np.array([0.0, 1.0, 0.0]))
    ego, opponents = env.backend.ego(), env.backend.opponents()
    adapter = env.adapter
    start = time.perf_counter()
    for _ in range(calls):
        adapter.read(ego, opponents, 0.2, 0.0)
    return (time.perf_counter() - start) / calls * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--scenario", default="racetrack")
    args = parser.parse_args()
    warnings.filterwarnings("ignore")

    shipped = highway_env_racetrack(min(args.steps, 600))
    env = LaneKeepingEnv(args.scenario, termination="none")
    episodes = record_episodes(env, args.steps)
    bare = replay(env, episodes, bare=True)
    env_sps = replay(env, episodes, bare=False)
    per_call = adapter_us(env)
    opponents = env.scenario.opponents.count
    print(f"scenario {args.scenario}: {opponents} opponent(s), 15 Hz physics / 5 Hz policy")
    print(f"{'what':<48}{'steps/s':>10}")
    print(f"{'highway-env racetrack-v0 as shipped':<48}{shipped:>10,.0f}")
    print(f"{'bare physics (highway-env road.act/step)':<48}{bare:>10,.0f}")
    print(f"{'lkbench env (SCR adapter, features, reward...)':<48}{env_sps:>10,.0f}")
    print(f"lkbench env / racetrack-v0 as shipped: {env_sps / shipped:.1f}x")
    print(f"env overhead over bare physics: {bare / env_sps - 1:+.0%}")
    print(f"SCR adapter: {per_call:.1f} us per call")


if __name__ == "__main__":
    main()
