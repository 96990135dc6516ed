"""DQN without replay on the fast path: its training speed per seed, by batch size and
by kernel.

A fast-path batch trains its agents in one process, so their weights and Adam moments
share the core's caches. The sparse learner (``fast/online_dqn.py``) reads and writes
the active rows of each agent's first layer and of its two moments: with the
benchmark's settings (``lkbench/hyperparams/dqn-noreplay.yml``: 2,048 rows of 64
float32 weights) an agent's first layer and moments take 1.5 MiB, a batch of 20 agents
(the paper grid's five seeds x four schemes) 30 MiB, more than many processors' last
cache. This trains batches of --batches seeds on racetrack (``train_batch``, --steps
each, no curve points) taking turns for --rounds rounds in one process, and prints
each size's time per seed and step against the smallest size's.

With --scalar every batch also trains with the learner's kernels compiled again from
their own source under numba's default error model (a float division checks its
divisor for zero and may raise, a branch that keeps the compiler from vectorizing
the row loops: the kernels' build before 2026-12-24), checks that both builds train
the same agents (episodes and weights equal to the bit) and prints the ratio. The
processor is printed first: the answer is the machine's.

    python benchmarks/noreplay_batch.py [--batches 5 20] [--steps 20000] [--rounds 2] [--scalar]
"""

from __future__ import annotations

import argparse
import hashlib
import lzma
import shutil
import tempfile
import time
import types
import zipfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from lkbench.agents import one_thread_per_process
from lkbench.run.provenance import machine_line

SCENARIO = "racetrack"
#: The sparse learner's kernels, callees first (a kernel binds its callees when it
#: compiles).
KERNELS = ("_adam", "_idle_step", "bring_up", "bring_up_all", "_unique", "_forward",
           "greedy_actions", "train_step")  # fmt: skip


def scalar_kernels() -> dict[str, Any]:
    """The sparse learner's kernels compiled again from their source under numba's
    default error model, in a namespace of their own."""
    from numba import njit

    from lkbench.fast import online_dqn

    namespace = dict(vars(online_dqn))
    for name in KERNELS:
        source = getattr(online_dqn, name).py_func
        namespace[name] = njit(nogil=True)(types.FunctionType(source.__code__, namespace, name))
    return namespace


@contextmanager
def kernels_of(namespace: dict[str, Any] | None) -> Iterator[None]:
    """The learner calls ``namespace``'s kernels inside (its own where None)."""
    from lkbench.fast import online_dqn

    saved = {name: getattr(online_dqn, name) for name in KERNELS}
    for name in KERNELS if namespace else ():
        setattr(online_dqn, name, namespace[name])
    try:
        yield
    finally:
        for name, kernel in saved.items():
            setattr(online_dqn, name, kernel)


def digest(run: Path) -> str:
    """What a run learned: its episodes (but their wall times) and its weights."""
    h = hashlib.sha256()
    with lzma.open(run / "episodes.csv.xz") as episodes:
        for line in episodes.read().splitlines():
            h.update(line.rsplit(b",", 1)[0])
    with zipfile.ZipFile(run / "model.zip") as model:
        for name in sorted(n for n in model.namelist() if n.endswith(".pth")):
            h.update(model.read(name))
    return h.hexdigest()


def per_seed_seconds(batch: int, steps: int, work: Path) -> tuple[float, list[str]]:
    """Seconds per seed and step of ``train_batch`` of ``batch`` seeds on racetrack
    (the benchmark's settings, ``steps`` steps each, no curve points), and the digest
    of each seed's run."""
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
    digests = [digest(c.out) for c in configs]
    shutil.rmtree(work)
    work.mkdir()
    return seconds / (steps * batch), digests


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--batches", type=int, nargs="*", default=[5, 20])
    parser.add_argument("--steps", type=int, default=20000, help="training steps per seed")
    parser.add_argument("--rounds", type=int, default=2, help="turns of every batch size")
    parser.add_argument("--scalar", action="store_true", help="time the scalar build too")
    args = parser.parse_args()
    print(machine_line())
    one_thread_per_process()
    from lkbench.agents.builtin import BUILTINS

    params = BUILTINS["dqn-noreplay"].hyperparameters(SCENARIO, {})
    mib = params.table_size * params.net_arch[0] * 4 * 3 / 2**20
    work = Path(tempfile.mkdtemp(prefix="lkbench-noreplay-"))
    builds = {"vectorized": None} | ({"scalar": scalar_kernels()} if args.scalar else {})
    seconds = {(k, b): [] for k in builds for b in args.batches}
    for namespace in builds.values():  # compiled before the clocks
        with kernels_of(namespace):
            per_seed_seconds(1, 200, work)
    for _ in range(args.rounds):
        for b in args.batches:
            learned = {}
            for build, namespace in builds.items():
                with kernels_of(namespace):
                    took, learned[build] = per_seed_seconds(b, args.steps, work)
                seconds[build, b].append(took)
            if len({tuple(d) for d in learned.values()}) != 1:
                raise SystemExit(f"the builds trained different agents ({b} seeds)")
    shutil.rmtree(work)
    base = float(np.median(seconds["vectorized", args.batches[0]]))
    print(f"DQN without replay, {SCENARIO}, {args.steps:,} steps per seed (us per seed-step):")
    print(f"  {'build':>10} {'seeds':>6} {'MiB':>6} {'median':>8} {'range':>15} {'vs first':>9}")
    for (build, b), runs in seconds.items():
        median = float(np.median(runs))
        spread = f"{min(runs) * 1e6:,.1f}-{max(runs) * 1e6:,.1f}"
        print(
            f"  {build:>10} {b:>6} {b * mib:>6.1f} {median * 1e6:>8,.1f} {spread:>15}"
            f" {median / base:>8,.2f}x"
        )
    if args.scalar:
        print("the builds trained the same agents (episodes and weights equal to the bit)")


if __name__ == "__main__":
    main()
