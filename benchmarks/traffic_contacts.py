"""What traffic does to an agent that does not sense it, on both paths.

None of the benchmark's agents senses the opponents and no reward or scheme reads
contacts, so traffic changes an agent's episode only by moving its car: highway-env's
collision response pushes both cars apart (on the fast path too, since highway-env's
traffic was ported to it), SUMO moves neither. A lane-only driver
(``lkbench.agents.scripted.LaneOnlyDriver``: SCR SimpleDriver's steering from angle and
trackPos, at 70 km/h or ``--kmh``) drives each evaluation seed of a scenario on the
reference env, on the same env without opponents, and on the fast env; per
seed: the first contact on each path, the first step at which each path's episode
parts from the episode without opponents, the first step at which the two paths part,
and each episode's length and end.

    python benchmarks/traffic_contacts.py [--scenario NAME ...] [--seeds N] [--steps N]
        [--kmh K] [--markdown FILE]
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import numpy as np

from lkbench import scenario as scenario_io
from lkbench.agents.scripted import LaneOnlyDriver
from lkbench.fast.env import FastEnv
from lkbench.run.evaluation import EVAL_SEED_BASE
from lkbench.task.env import LaneKeepingEnv

HEADER = (
    "| scenario | seed | first contact (ref / fast) | parts from no traffic (ref / fast) "
    "| paths part | steps (ref / fast) | end (ref / fast) |"
)


def drive(env, seed: int, steps: int, kmh: float) -> list[tuple[np.ndarray, dict]]:
    """(observation, info) of every step of one episode."""
    driver = LaneOnlyDriver(kmh)
    obs, info = env.reset(seed=seed)
    out = [(obs, info)]
    for _ in range(steps):
        obs, _, terminated, truncated, info = env.step(driver.act(obs, info["scr"]))
        out.append((obs, info))
        if terminated or truncated:
            break
    env.close()
    return out


def first_contact(run) -> int | None:
    return next((k for k, (_, info) in enumerate(run) if info["scr"].damage > 0), None)


def first_apart(a, b) -> int | None:
    pairs = zip(a, b, strict=False)
    return next((k for k, (x, y) in enumerate(pairs) if not np.array_equal(x[0], y[0])), None)


def row(name: str, seed: int, steps: int, kmh: float) -> str:
    sc = scenario_io.load(name)
    alone = dataclasses.replace(sc, opponents=dataclasses.replace(sc.opponents, count=0))
    reference = drive(LaneKeepingEnv(sc), seed, steps, kmh)
    without = drive(LaneKeepingEnv(alone), seed, steps, kmh)
    fast = drive(FastEnv(sc), seed, steps, kmh)

    def pair(a, b) -> str:
        return f"{'-' if a is None else a} / {'-' if b is None else b}"

    ends = [run[-1][1]["termination"] or "limit" for run in (reference, fast)]
    return (
        f"| {name} | {seed:,} | {pair(first_contact(reference), first_contact(fast))} "
        f"| {pair(first_apart(reference, without), first_apart(fast, without))} "
        f"| {first_apart(reference, fast) or '-'} | {len(reference) - 1} / {len(fast) - 1} "
        f"| {ends[0]} / {ends[1]} |"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--scenario", nargs="+", default=["racetrack", "paper-track"])
    parser.add_argument("--seeds", type=int, default=3, help="evaluation seeds per scenario")
    parser.add_argument("--steps", type=int, default=1500)
    parser.add_argument("--kmh", type=float, default=70.0, help="the driver's top speed")
    parser.add_argument("--markdown", type=Path, help="also write the table here")
    args = parser.parse_args()
    lines = [HEADER, "|" + "---|" * 7]
    print("\n".join(lines), flush=True)
    for name in args.scenario:
        for seed in range(EVAL_SEED_BASE, EVAL_SEED_BASE + args.seeds):
            lines.append(row(name, seed, args.steps, args.kmh))
            print(lines[-1], flush=True)
    if args.markdown:
        args.markdown.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
