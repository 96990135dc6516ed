"""DQN without replay on the fast path: its training speed per seed by batch size.

A fast-path batch trains its agents in one process, so their weights and Adam moments
share the core's caches. The sparse learner (``fast/online_dqn.py``) reads and writes
the active rows of each agent's first layer and of its two moments: with the
benchmark's settings (``lkbench/hyperparams/dqn-noreplay.yml``: 2,048 rows of 64
float32 weights) an agent's first layer and moments take 1.5 MiB, a batch of 20 agents
(the paper grid's five seeds x four schemes) 30 MiB, more than many processors' last
cache. This trains batches of --batches seeds on racetrack (``train_batch``, --steps
each, no curve points) taking turns for --rounds rounds in one process, and prints
each size's time per seed and step against the smallest size's. The processor is
printed first: the answer is the machine's.

    python benchmarks/noreplay_batch.py [--batches 5 20] [--steps 20000] [--rounds 2]
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

from lkbench.agents import one_thread_per_process
from lkbench.run.provenance import machine_line

SCENARIO = "racetrack"


def per_seed_seconds(batch: int, steps: int, work: Path) -> float:
    """Seconds per seed and step of ``train_batch`` of ``batch`` seeds on racetrack
    (the benchmark's settings, ``steps`` steps each, no curve points)."""
    from lkbench.run.batch import train_batch
    from lkbench.run.train import TrainConfig

    configs = [
        TrainConfig("dqn-noreplay", SCENARIO, work / f"{batch}-{s}", seed=s, steps=steps,
                    curve_points=0)
        for s in range(batch)
    ]  # fmt: skip
    start = time.perf_counter()
    train_batch(configs)
    seconds = time.perf_counter() - start
    shutil.rmtree(work)
    work.mkdir()
    return seconds / (steps * batch)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--batches", type=int, nargs="*", default=[5, 20])
    parser.add_argument("--steps", type=int, default=20000, help="training steps per seed")
    parser.add_argument("--rounds", type=int, default=2, help="turns of every batch size")
    args = parser.parse_args()
    print(machine_line())
    one_thread_per_process()
    from lkbench.agents.builtin import BUILTINS

    params = BUILTINS["dqn-noreplay"].hyperparameters(SCENARIO, {})
    mib = params.table_size * params.net_arch[0] * 4 * 3 / 2**20
    work = Path(tempfile.mkdtemp(prefix="lkbench-noreplay-"))
    per_seed_seconds(1, 200, work)  # compiled before the clocks
    seconds: dict[int, list[float]] = {b: [] for b in args.batches}
    for _ in range(args.rounds):
        for b in args.batches:
            seconds[b].append(per_seed_seconds(b, args.steps, work))
    shutil.rmtree(work)
    base = float(np.median(seconds[args.batches[0]]))
    print(f"DQN without replay, {SCENARIO}, {args.steps:,} steps per seed (us per seed-step):")
    print(f"  {'seeds':>6} {'MiB':>6} {'median':>8} {'range':>15} {'vs first':>9}")
    for b in args.batches:
        median = float(np.median(seconds[b]))
        spread = f"{min(seconds[b]) * 1e6:,.1f}-{max(seconds[b]) * 1e6:,.1f}"
        print(
            f"  {b:>6} {b * mib:>6.1f} {median * 1e6:>8,.1f} {spread:>15} {median / base:>8,.2f}x"
        )


if __name__ == "__main__":
    main()
