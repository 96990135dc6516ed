"""The fast path against the reference path, measured side by side in one process.

1. Env steps per second: the reference env (highway-env's racetrack through
   LaneKeepingEnv) and FastVecEnv batches of 1 to 256 envs, random actions, ended
   envs reset (one numba thread unless --threads; training always runs with one,
   as a bench worker does).
2. Training steps per second per seed: ``train()`` (the reference path: the numpy
   Q-learner, SB3's agents) against ``train_batch()`` of --batch seeds on the fast
   path, the same algorithm, scenario and budgets: whole runs of 2 x --steps, and the
   marginal rate between budgets of --steps and 2 x --steps, in which a run's fixed
   costs (saving its model, a 3.7 MB Q-table for one; its provenance) cancel: the
   rate at which a benchmark budget, 25-130 times longer, trains. --rounds times,
   the paths taking turns going first; the median ratio and its range are printed.
   Where torch sees a CUDA GPU, the torch learners (DQN, DDAC, TD3, SAC) are measured
   a second time with their networks on it (``train_batch(device="cuda")``; the envs
   stay numba code on the CPU), as rows ``ALGO@cuda``; ``--devices`` names them.

Compilation and imports are paid before the clocks start. Ratios are what to read:
both paths run under the same load.

    python benchmarks/fast_speed.py [--scenario racetrack] [--steps 3000] [--batch 20]
        [--rounds 3] [--devices cpu cuda]
        [--algos qlearn dqn dqn-noreplay ddac td3 sac]
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import numpy as np

from lkbench.agents import one_thread_per_process
from lkbench.core.errors import InputError
from lkbench.fast.learners import TORCH_LEARNERS, torch_device
from lkbench.run.provenance import machine_line


def env_rates(scenario: str, seconds: float) -> list[tuple[str, float]]:
    from lkbench.fast.env import FastVecEnv
    from lkbench.task.env import LaneKeepingEnv

    rng = np.random.default_rng(0)
    env = LaneKeepingEnv(scenario)
    env.reset(seed=0)
    steps, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        _, _, terminated, truncated, _ = env.step(rng.uniform([-1, 0, 0], [1, 1, 1]))
        steps += 1
        if terminated or truncated:
            env.reset()
    rows = [("reference env", steps / (time.perf_counter() - start))]
    env.close()
    for n in (1, 16, 64, 256):
        batch = FastVecEnv(scenario, n)
        batch.reset(list(range(n)))
        actions = rng.uniform([-1, 0, 0], [1, 1, 1], size=(n, 3))
        batch.step(actions)  # compiled before the clock
        steps, start = 0, time.perf_counter()
        while time.perf_counter() - start < seconds:
            _, _, terminated, truncated, _ = batch.step(actions)
            steps += n
            for e in np.flatnonzero(terminated | truncated):
                batch.reset_env(int(e))
        rows.append((f"fast, {n} envs", steps / (time.perf_counter() - start)))
    return rows


Rates = tuple[float, float]
"""Steps/s: (whole runs of 2 x steps, the marginal rate between steps and 2 x steps)."""


def training_rounds(
    algo: str, scenario: str, steps: int, batch: int, work: Path, rounds: int, device: str
) -> list[tuple[Rates, Rates]]:
    """Steps/s of one seed on the reference path and per seed of a batch on the fast
    path (its learners on ``device``), ``rounds`` times: (whole runs of 2 x
    ``steps``, the marginal rate between budgets ``steps`` and 2 x ``steps``). A
    run's fixed costs (saving its model, its provenance) count in the first and
    cancel in the second, the rate at which a longer budget trains. The paths take
    turns going first, so that a machine whose speed drifts weighs on both (on
    2026-12-23 this machine's reference TD3 trained at 246 and at 155 steps/s in two
    runs 20 minutes apart)."""
    from lkbench.run.batch import train_batch
    from lkbench.run.train import TrainConfig, train

    def config(seed: int, name: str, budget: int) -> TrainConfig:
        return TrainConfig(algo, scenario, work / name, seed=seed, steps=budget)

    def seconds(run: Callable[[], object]) -> float:
        start = time.perf_counter()
        run()
        return time.perf_counter() - start

    def rates(run: Callable[[int, str], object], seeds: int) -> Rates:
        short, long = seconds(lambda: run(steps, "short")), seconds(lambda: run(2 * steps, "long"))
        shutil.rmtree(work)
        work.mkdir()
        return 2 * steps * seeds / long, steps * seeds / (long - short)

    def reference() -> Rates:
        return rates(lambda budget, name: train(config(0, f"ref-{name}", budget)), 1)

    def fast() -> Rates:
        return rates(
            lambda budget, name: train_batch(
                [config(s, f"fast-{name}-{s}", budget) for s in range(batch)], device=device
            ),
            batch,
        )

    # compile, import (and start the GPU) before the clocks
    train_batch([config(0, "warm-fast", steps)], device=device)
    measured = []
    for k in range(rounds):
        if k % 2 == 0:
            ref = reference()
            measured.append((ref, fast()))
        else:
            fst = fast()
            measured.append((reference(), fst))
    return measured


def default_devices() -> list[str]:
    """The CPU, and the first CUDA GPU when torch sees one (the project never needs it)."""
    import torch

    return ["cpu", "cuda"] if torch.cuda.is_available() else ["cpu"]


def measured_pairs(algos: list[str], devices: list[str]) -> list[tuple[str, str]]:
    """(algorithm, device) in the order measured: each algorithm on the CPU (always:
    the ratios every machine reports), then on each other device its learner can use."""
    others = [d for d in devices if d != "cpu"]
    return [
        (algo, device)
        for algo in algos
        for device in ["cpu", *(others if algo in TORCH_LEARNERS else [])]
    ]


def ratio_text(ratios: list[float]) -> str:
    """The median ratio, and the range over rounds when there are several."""
    median = float(np.median(ratios))
    if len(ratios) == 1:
        return f"x{median:,.1f}"
    return f"x{median:,.1f} ({min(ratios):,.1f}-{max(ratios):,.1f})"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--scenario", default="racetrack")
    parser.add_argument("--steps", type=int, default=3000, help="training budget per seed")
    parser.add_argument("--batch", type=int, default=20, help="seeds in a fast-path batch")
    parser.add_argument("--seconds", type=float, default=3.0, help="per env measurement")
    parser.add_argument("--threads", type=int, default=1, help="numba threads")
    parser.add_argument(
        "--rounds", type=int, default=3, help="training measurements per agent, paths taking turns"
    )
    parser.add_argument(
        "--algos", nargs="*", default=["qlearn", "dqn", "dqn-noreplay", "ddac", "td3", "sac"]
    )
    parser.add_argument(
        "--devices",
        nargs="*",
        default=None,
        help="where the fast path's torch learners compute (default: cpu, and cuda when "
        "torch sees a GPU); the numba learners always run on the cpu",
    )
    args = parser.parse_args()
    print(machine_line())
    one_thread_per_process()
    devices = args.devices or default_devices()
    for device in devices:
        try:
            torch_device(device)
        except InputError as err:
            parser.error(str(err))
    print(f"devices of the torch learners: {', '.join(devices)}")
    os.environ["NUMBA_NUM_THREADS"] = str(args.threads)  # the env step's own, measured
    import numba

    numba.set_num_threads(args.threads)
    print(f"env steps per second, {args.scenario}, {args.threads} numba thread(s):")
    rows = env_rates(args.scenario, args.seconds)
    base = rows[0][1]
    for name, rate in rows:
        print(f"  {name:<16} {rate:>12,.0f}   x{rate / base:,.1f}")
    numba.set_num_threads(1)  # training as a bench worker trains (one_thread_per_process)
    print(
        f"training steps per second per seed, fast batch of {args.batch}: whole runs of"
        f" {2 * args.steps:,} steps | marginal, {args.steps:,} -> {2 * args.steps:,} steps:"
    )
    work = Path(tempfile.mkdtemp(prefix="lkbench-speed-"))
    try:
        for algo, device in measured_pairs(args.algos, devices):
            name = algo if device == "cpu" else f"{algo}@{device}"
            rounds = training_rounds(
                algo, args.scenario, args.steps, args.batch, work, args.rounds, device
            )
            for k, (ref, fast) in enumerate(rounds):
                print(
                    f"  {name:<13} round {k + 1}: reference {ref[0]:>7,.0f}  fast"
                    f" {fast[0]:>8,.0f}  x{fast[0] / ref[0]:<5,.1f} | reference"
                    f" {ref[1]:>7,.0f}  fast {fast[1]:>8,.0f}  x{fast[1] / ref[1]:,.1f}"
                )
            whole = [fast[0] / ref[0] for ref, fast in rounds]
            marginal = [fast[1] / ref[1] for ref, fast in rounds]
            print(
                f"  {name:<13} median over {len(rounds)} round(s): whole runs"
                f" {ratio_text(whole)} | marginal {ratio_text(marginal)}"
            )
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
