"""Does each agent learn? Every algorithm x seed on one scenario and scheme, in parallel.

Quick variant of the paper's criterion: an agent has learned when one training
episode completes ``--learned-laps`` laps (default 3 on racetrack, about 1,080 m);
training episodes are cut at ``--max-episode-steps`` (1,000). Budgets are each
algorithm's YAML ``total_steps``. Runs are resumable: a cell whose run directory has
a summary.json is not trained again. Prints a Markdown table of the summaries.

    python benchmarks/learning_check.py --out runs/learning-check [--workers 2]
"""

from __future__ import annotations

import argparse
import json
import os
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ALGOS = ("qlearn", "dqn", "dqn-noreplay", "ddac")


def run_cell(cell: dict) -> dict:
    """One training run in a worker process (one torch thread)."""
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from lkbench.train import TrainConfig, train

    out = Path(cell["out"])
    if (out / "summary.json").is_file():
        return json.loads((out / "summary.json").read_text())
    return train(TrainConfig(**cell))


def main() -> None:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--out", type=Path, default=Path("runs/learning-check"))
    parser.add_argument("--scenario", default="racetrack")
    parser.add_argument("--termination", default="none")
    parser.add_argument("--reward", default="progress")
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--learned-laps", type=int, default=3)
    parser.add_argument("--max-episode-steps", type=int, default=1000)
    parser.add_argument("--algos", nargs="+", default=list(ALGOS))
    parser.add_argument("--workers", type=int, default=2)
    args = parser.parse_args()
    cells = [
        {
            "algo": algo,
            "scenario": args.scenario,
            "termination": args.termination,
            "seed": seed,
            "out": str(args.out / f"{algo}-{args.scenario}-{args.termination}-{seed}"),
            "reward": args.reward,
            "learned_laps": args.learned_laps,
            "max_episode_steps": args.max_episode_steps,
        }
        for algo in args.algos
        for seed in range(args.seeds)
    ]
    with ProcessPoolExecutor(args.workers) as pool:
        summaries = list(pool.map(run_cell, cells))
    print(
        f"{args.scenario}, termination {args.termination}, reward {args.reward}, learned = "
        f"{args.learned_laps} laps in one episode, episodes cut at {args.max_episode_steps} steps"
    )
    print("| algo | seed | budget (steps) | learned at episode | at step | best laps | minutes |")
    print("|---|---|---|---|---|---|---|")
    for s in summaries:
        episode = "-" if s["converged_episode"] is None else s["converged_episode"]
        step = "-" if s["converged_step"] is None else f"{s['converged_step']:,}"
        print(
            f"| {s['algo']} | {s['seed']} | {s['steps']:,} | {episode} | {step} | "
            f"{s['best_laps']} | {s['wall_time_s'] / 60:.1f} |"
        )


if __name__ == "__main__":
    main()
