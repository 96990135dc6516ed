"""Env speed: lkbench's envs against highway-env's own, measured in one process.

Rows (steps per second of the policy, 15 Hz physics / 5 Hz policy):
  - highway-env racetrack-v0 as shipped (OccupancyGrid observation, random actions);
  - the bare physics of an lkbench scenario: highway-env's road.act/road.step with the
    same vehicles, replaying the centerline driver's recorded actions (no SCR);
  - the lkbench env (SCR adapter, features, reward, termination) replaying the same
    actions, hence the same trajectories;
and the SCR adapter alone, in microseconds per call. Each lkbench row is measured with
both vehicle models (``dynamic``, the -v4 default, and ``kinematic``, -v3), each
replaying its own centerline driver's actions; the last lines give their ratio.

    python benchmarks/env_speed.py [--steps 3000] [--scenario racetrack]
"""

from __future__ import annotations

import argparse
import time
import warnings

import gymnasium as gym
import numpy as np

import lkbench  # noqa: F401  (registers the lkbench ids)
from lkbench.agents.scripted import make_policy
from lkbench.run.provenance import machine_line
from lkbench.task.env import LaneKeepingEnv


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


def raw_libsumo(env: LaneKeepingEnv, steps: int) -> float:
    """Policy steps/s of libsumo alone on a SUMO scenario's network and vehicles:
    simulationStep plus one moveToXY of the ego per physics step, no lkbench code."""
    import libsumo

    env.reset(seed=0)
    backend = env.backend
    st = backend.ego()
    start = time.perf_counter()
    for _ in range(steps * backend.substeps):
        libsumo.vehicle.moveToXY("ego", "", -1, st.x, st.y, 90.0, keepRoute=2)
        libsumo.simulationStep()
    return steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--steps", type=int, default=3000)
    parser.add_argument("--scenario", default="racetrack")
    parser.add_argument("--sumo-scenario", default="sumo-oval")
    args = parser.parse_args()
    print(machine_line())
    warnings.filterwarnings("ignore")

    shipped = highway_env_racetrack(min(args.steps, 600))
    rows = [("highway-env racetrack-v0 as shipped", shipped)]
    ratios = []
    by_model: dict[tuple[str, str], float] = {}
    for name in (args.scenario, args.sumo_scenario):
        for model in ("kinematic", "dynamic"):
            env = LaneKeepingEnv(name, termination="none", vehicle_model=model)
            episodes = record_episodes(env, args.steps)
            bare = replay(env, episodes, bare=True)
            env_sps = replay(env, episodes, bare=False)
            opponents = env.scenario.opponents.count
            label = f"{name} ({env.scenario.backend}, {opponents} opponents, {model})"
            if env.scenario.backend == "sumo" and model == "kinematic":
                rows.append(
                    (f"{name}: libsumo alone (step + moveToXY)", raw_libsumo(env, args.steps))
                )
            rows.append((f"{label}: backend physics only", bare))
            rows.append((f"{label}: lkbench env", env_sps))
            ratios.append((f"{name} ({model})", env_sps, bare, adapter_us(env)))
            by_model[(name, model)] = env_sps
            env.close()
    print("policy steps per second, 15 Hz physics / 5 Hz policy, centerline driver's actions")
    for what, sps in rows:
        print(f"  {what:<78}{sps:>9,.0f}")
    for name, env_sps, bare, per_call in ratios:
        print(
            f"{name}: env / racetrack-v0 as shipped {env_sps / shipped:.1f}x, "
            f"env overhead over backend physics {bare / env_sps - 1:+.0%}, "
            f"SCR adapter {per_call:.1f} us per call"
        )
    for name in (args.scenario, args.sumo_scenario):
        ratio = by_model[(name, "dynamic")] / by_model[(name, "kinematic")]
        print(f"{name}: dynamic model env speed / kinematic model's {ratio:.2f}")


if __name__ == "__main__":
    main()
