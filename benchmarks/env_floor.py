"""The fast path's env step against its floor, the car's integration alone, in one process.

Issue 26 asks for 200,000 batched env steps/s on a 2-core machine for racetrack. This
measures how far the compiled env step is from it and what bounds it:

1. ``FastVecEnv`` batches of --envs racetrack envs, random actions (fixed per env),
   ended envs reset: env steps/s on 1 and on 2 numba threads (the env step is a
   parallel loop over envs);
2. the same cars' integration alone: a compiled loop of
   :func:`lkbench.world.single_track.integrate` over the same envs, simulation steps and
   physics substeps as one env step, from the cars' states after the env has driven
   (restored every --window policy steps, so that they stay where a driven car is),
   on 1 and 2 threads. No opponents, gearbox, contacts, sensors or reward: what is left
   of an env step if everything but the car were free.

The integration's rate is the ceiling of any fast path that keeps this car's physics
(TORCS's 2 ms substeps and magic-formula tyres), which both paths share. Ratios are
what to read; run it on an idle machine.

    python benchmarks/env_floor.py [--scenario racetrack] [--envs 256] [--seconds 3]
        [--rounds 3]
"""

from __future__ import annotations

import argparse
import time

import numba
import numpy as np
from numba import njit, prange

from lkbench.fast.env import FastVecEnv
from lkbench.run.provenance import machine_line
from lkbench.world.single_track import integrate

TARGET = 200_000
"""Issue 26's env steps/s on this 2-core machine."""


@njit(nogil=True, parallel=True)
def integrate_only(cars, actions, grips, episode, vehicle, policy_steps):  # pragma: no cover
    """``policy_steps`` env steps of every car's integration alone (the env step's own
    loop: ``episode`` = simulation dt, simulation steps per policy step, physics dt)."""
    sim_dt, substeps, physics_dt = episode[0], int(episode[1]), episode[2]
    for e in prange(cars.shape[0]):
        steer = min(max(actions[e, 0], -1.0), 1.0)
        accel = min(max(actions[e, 1], 0.0), 1.0)
        brake = min(max(actions[e, 2], 0.0), 1.0)
        for _ in range(policy_steps * substeps):
            integrate(cars[e], steer, accel, brake, sim_dt, physics_dt, grips[e], False, vehicle)


def env_rate(batch: FastVecEnv, actions: np.ndarray, seconds: float) -> float:
    """Env steps/s of the batch, ended envs reset."""
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        _, _, terminated, truncated, _ = batch.step(actions)
        steps += batch.num_envs
        for e in np.flatnonzero(terminated | truncated):
            batch.reset_env(int(e))
    return steps / (time.perf_counter() - start)


def integration_inputs(batch: FastVecEnv) -> tuple[np.ndarray, np.ndarray]:
    """What the env step hands :func:`integrate`: the batch's own episode array (its
    first three entries: simulation dt, simulation steps per policy step, physics dt)
    and vehicle vector, as ``FastVecEnv`` compiled them from the scenario."""
    return batch._episode, batch._vehicle


def integrate_rate(batch: FastVecEnv, actions: np.ndarray, seconds: float, window: int) -> float:
    """Env steps/s of the cars' integration alone, from the batch's current states."""
    driven = batch.car.copy()
    args = (actions, batch.grips, *integration_inputs(batch))
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        cars = driven.copy()
        integrate_only(cars, *args, window)
        steps += batch.num_envs * window
    return steps / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--scenario", default="racetrack")
    parser.add_argument("--envs", type=int, default=256, help="envs in the batch")
    parser.add_argument("--seconds", type=float, default=3.0, help="per measurement")
    parser.add_argument("--rounds", type=int, default=3, help="measurements of each row")
    parser.add_argument(
        "--window", type=int, default=20, help="policy steps between restoring the cars"
    )
    args = parser.parse_args()
    print(machine_line())
    threads = [t for t in (1, 2) if t <= numba.config.NUMBA_NUM_THREADS]
    rng = np.random.default_rng(0)
    batch = FastVecEnv(args.scenario, args.envs)
    batch.reset(list(range(args.envs)))
    actions = rng.uniform([-0.2, 0.3, 0.0], [0.2, 1.0, 0.1], size=(args.envs, 3))
    for _ in range(50):  # compiled, and the cars up to speed, before the clocks
        batch.step(actions)
    integrate_only(batch.car.copy(), actions, batch.grips, *integration_inputs(batch), 1)
    print(
        f"{args.scenario}, {args.envs} envs, {args.rounds} rounds of {args.seconds:g} s"
        f" (median [min, max]); target {TARGET:,} env steps/s"
    )
    for t in threads:
        numba.set_num_threads(t)
        envs, cars = [], []
        for _ in range(args.rounds):
            envs.append(env_rate(batch, actions, args.seconds))
            cars.append(integrate_rate(batch, actions, args.seconds, args.window))
        env, car = float(np.median(envs)), float(np.median(cars))
        print(
            f"  {t} thread(s): env step {env:>9,.0f} [{min(envs):,.0f}, {max(envs):,.0f}]"
            f" | integration alone {car:>9,.0f} [{min(cars):,.0f}, {max(cars):,.0f}]"
            f" | integration's share of a step {env / car:.0%}"
            f" | target / env {TARGET / env:.1f}x, target / integration {TARGET / car:.1f}x"
        )


if __name__ == "__main__":
    main()
