"""A fast-path batch trained with numba's default threads against one thread, with the
other cores kept busy as a second bench worker keeps them.

The compiled env step is a parallel loop (numba's ``prange``) whose pool is OpenMP's,
the same libgomp as torch's: with more than one numba thread its team stays alive and
torch's fused Adam runs in it, so with the other cores busy each update waits for a
thread that has no core. ``lkbench.agents.one_thread_per_process`` gives a training
process one numba thread; this measures what that is worth. The thread count is
fixed when OpenMP starts, so each run is a fresh child process (NUMBA_NUM_THREADS set
before numba loads), the two counts taking turns going first under the same load; the
median ratio and its range are printed.

    OMP_NUM_THREADS=1 python benchmarks/thread_trap.py [--algo sac] [--batch 3]
        [--steps 250] [--rounds 3]
"""

from __future__ import annotations

import argparse
import multiprocessing
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from lkbench.agents import ONE_THREAD


def _spin() -> None:
    """A busy core, as a second bench worker's."""
    while True:
        pass


def batch_seconds(algo: str, batch: int, steps: int, out: Path) -> float:
    """Wall time of one fast-path batch of ``batch`` seeds (learning from step 50),
    after a short batch that pays compilation and imports."""
    from lkbench.run.batch import train_batch
    from lkbench.run.train import TrainConfig

    def configs(budget: int, name: str) -> list[TrainConfig]:
        return [
            TrainConfig(algo, "racetrack", out / name / f"s{s}", seed=s, steps=budget,
                        max_episode_steps=100, hp={"learning_starts": 50}, curve_points=2)
            for s in range(batch)
        ]  # fmt: skip

    train_batch(configs(60, "warm"))
    start = time.perf_counter()
    train_batch(configs(steps, "run"))
    return time.perf_counter() - start


def child_seconds(threads: int, args: argparse.Namespace, out: Path) -> float:
    """One measurement in a fresh process with ``threads`` numba threads."""
    env = os.environ | ONE_THREAD | {"NUMBA_NUM_THREADS": str(threads)}
    command = [sys.executable, __file__, "--child", "--algo", args.algo, "--batch",
               str(args.batch), "--steps", str(args.steps), "--out", str(out)]  # fmt: skip
    done = subprocess.run(command, env=env, capture_output=True, text=True, check=True)
    return float(done.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--algo", default="sac", help="a replay learner: dqn, ddac, td3, sac")
    parser.add_argument("--batch", type=int, default=3, help="seeds in the batch")
    parser.add_argument("--steps", type=int, default=250, help="training steps per seed")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--out", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        print(batch_seconds(args.algo, args.batch, args.steps, args.out))
        return
    from lkbench.run.provenance import machine_line

    print(machine_line())
    cores = os.cpu_count() or 1
    busy = [multiprocessing.Process(target=_spin, daemon=True) for _ in range(cores - 1)]
    for process in busy:
        process.start()
    work = Path(tempfile.mkdtemp(prefix="lkbench-trap-"))
    try:
        ratios = []
        for k in range(args.rounds):
            seconds = {}
            for threads in (cores, 1) if k % 2 == 0 else (1, cores):
                seconds[threads] = child_seconds(threads, args, work / f"{k}-{threads}")
            ratios.append(seconds[cores] / seconds[1])
            print(
                f"  round {k + 1}: {cores} numba threads {seconds[cores]:6.1f} s,"
                f" 1 thread {seconds[1]:6.1f} s  x{ratios[-1]:.1f}"
            )
        ratios.sort()
        print(
            f"{args.algo}, batch of {args.batch}, {args.steps} steps, {cores - 1} other"
            f" core(s) busy: one numba thread is x{ratios[len(ratios) // 2]:.1f} faster"
            f" (x{ratios[0]:.1f}-{ratios[-1]:.1f})"
        )
    finally:
        for process in busy:
            process.terminate()
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
