"""The centerline driver on both paths, every bundled scenario: the numbers to compare.

For each scenario, one evaluation episode (the first fixed evaluation seed, scheme
``none``, the scenario's cap) of the centerline reference driver on the reference
path (highway-env or SUMO) and on the fast path, with the scenario's opponents and
without them. Prints laps, last lap time, mean |trackPos|, contacts, distance, and the
first step at which the two trajectories differ by more than 1e-6 m. Without
opponents the two are equal step for step (tests/fast asserts it); with opponents
they differ by the traffic model (docs/fast-path.md).

    python benchmarks/fast_equivalence.py [--scenario NAME ...] [--markdown FILE]
"""

from __future__ import annotations

import argparse
import dataclasses
from pathlib import Path

import numpy as np

from lkbench import scenario as scenario_io
from lkbench.agents.scripted import make_policy
from lkbench.fast.env import FastEnv
from lkbench.run.evaluation import EVAL_SEED_BASE, run_episode
from lkbench.task.env import LaneKeepingEnv

COLUMNS = ("laps", "last_lap_time_s", "mean_abs_track_pos", "collisions", "distance_m")


def drive(env) -> tuple[dict, np.ndarray]:
    policy = make_policy("centerline", env.track, env.scenario.vehicle, 0)
    record = run_episode(env, policy, EVAL_SEED_BASE, record=True)
    env.close()
    return record.summary, np.array([row[1:3] for row in record.trajectory])


def compare(name: str, opponents: bool) -> list[str]:
    sc = scenario_io.load(name)
    if not opponents:
        sc = dataclasses.replace(sc, opponents=dataclasses.replace(sc.opponents, count=0))
    (ref, ref_xy), (fast, fast_xy) = drive(LaneKeepingEnv(sc)), drive(FastEnv(sc))
    n = min(len(ref_xy), len(fast_xy))
    apart = np.flatnonzero(np.abs(ref_xy[:n] - fast_xy[:n]).max(axis=1) > 1e-6)
    first = str(apart[0] + 1) if len(apart) else f"none in {n}"
    cells = [f"{ref[c]:.3f} / {fast[c]:.3f}" if isinstance(ref[c], float) else
             f"{ref[c]} / {fast[c]}" for c in COLUMNS]  # fmt: skip
    return [name, str(sc.opponents.count), *cells, first]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--scenario", nargs="*", default=scenario_io.bundled_names())
    parser.add_argument("--markdown", type=Path, help="also write the table here")
    args = parser.parse_args()
    header = ["scenario", "opponents", *(f"{c} (ref / fast)" for c in COLUMNS), "first apart"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for name in args.scenario:
        # with the scenario's opponents, then without them (a scenario without any: once)
        variants = (True, False) if scenario_io.load(name).opponents.count else (True,)
        for opponents in variants:
            lines.append("| " + " | ".join(compare(name, opponents)) + " |")
            print(lines[-1], flush=True)
    if args.markdown:
        args.markdown.write_text("\n".join(lines) + "\n")


if __name__ == "__main__":
    main()
