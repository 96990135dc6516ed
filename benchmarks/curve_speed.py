"""The learning curve's evaluations on the fast path: batched and compiled against
the exported agent driven episode by episode, side by side in one process.

A batch of ``--batch`` seeds (the four schemes in turn, as on the paper grid) trains
``--steps`` steps with ten curve points twice: once as ``train_batch`` does it
(:func:`lkbench.run.batch_evaluation.evaluate_batched`: the learner's own policy on a
FastVecEnv of the curve's episodes), once with every curve point evaluated as the
final evaluation is (``evaluate`` of the SB3 model or QLearningAgent the learner
exports, on one FastEnv). Both runs write the same curves, number for number, but for
DQN without replay: exporting its agent brings every row of the sparse learner up to
date, the batched evaluation only the rows it reads, and the closed-form catch-up
rounds otherwise than stepping, so its two runs part after the first curve point (the
benchmark says which curves are equal; tests/fast/test_batch_evaluation.py compares
the evaluations themselves). Untrained policies under scheme none drive every
evaluation episode to its cap (3,000 steps on racetrack), so the evaluation's share
is about the paper grid's at any budget.

    OMP_NUM_THREADS=1 python benchmarks/curve_speed.py [--steps 20000] [--batch 20]
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from pathlib import Path
from unittest import mock

from lkbench.agents import one_thread_per_process
from lkbench.run.provenance import machine_line

#: The schemes of the batch's runs, in turn, as a paper-grid batch has them.
SCHEMES = ("none", "out-of-track", "stuck", "out-of-track+stuck")


def batch_time(algo: str, scenario: str, steps: int, batch: int, work: Path) -> float:
    """Wall seconds of one batch with ten curve points (1 episode each)."""
    from lkbench.run.batch import train_batch
    from lkbench.run.train import TrainConfig

    configs = [
        TrainConfig(
            algo,
            scenario,
            work / f"s{seed:02d}",
            termination=SCHEMES[seed % len(SCHEMES)],
            seed=seed,
            steps=steps,
            curve_points=10,
        )
        for seed in range(batch)
    ]
    start = time.perf_counter()
    train_batch(configs, checkpoint_every_s=1e9)
    return time.perf_counter() - start


def curves(work: Path) -> list[list[dict]]:
    from lkbench.run.curve import read_curve

    return [read_curve(run / "curve.csv") for run in sorted(work.iterdir())]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--scenario", default="racetrack")
    parser.add_argument("--steps", type=int, default=20_000, help="training budget per seed")
    parser.add_argument("--batch", type=int, default=20, help="seeds in the batch")
    parser.add_argument("--algos", nargs="*", default=["qlearn", "dqn", "dqn-noreplay", "ddac"])
    args = parser.parse_args()
    print(machine_line())
    one_thread_per_process()  # the compiled env step is parallel: one thread, as a worker
    import lkbench.run.batch as batch_module

    root = Path(tempfile.mkdtemp(prefix="lkbench-curve-"))
    print(f"a batch of {args.batch} seeds, {args.steps:,} steps each, ten curve points, "
          f"{args.scenario}:")  # fmt: skip
    try:
        warm = root / "warm"  # compile and import before the clocks
        batch_time(args.algos[0], args.scenario, 200, 1, warm)
        for algo in args.algos:
            exported, batched = root / f"{algo}-exported", root / f"{algo}-batched"
            with mock.patch.object(batch_module, "evaluation_envs", lambda first: None):
                before = batch_time(algo, args.scenario, args.steps, args.batch, exported)
            after = batch_time(algo, args.scenario, args.steps, args.batch, batched)
            same = curves(exported) == curves(batched)
            print(f"  {algo:<13} exported agent {before:>7.1f} s   batched {after:>7.1f} s   "
                  f"x{before / after:.2f}   curves {'equal' if same else 'DIFFER'}")  # fmt: skip
    finally:
        shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    main()
