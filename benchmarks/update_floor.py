"""The actor-critics' update against its arithmetic floor, measured side by side.

For DDAC, TD3 and SAC with the benchmark's settings (``lkbench/hyperparams``: 64-64
networks, batches of 64), in one process:

1. the floating-point operations of one update of one agent, counted by torch's
   profiler (``with_flops``: its matrix products, forward and backward) over the
   batched learner's own update of --batch agents, and over SB3's update of one;
2. this core's float32 rate on the update's largest products: --batch agents' 64 x 64
   layers on a batch of 64 (``baddbmm``, the batched learner's own call); the floor
   is the operations at that rate, what any code doing this arithmetic needs;
3. the batched learner's update per agent and SB3's update (``model.train``), both
   timed at steady state on memories of random transitions.

SB3 / floor bounds what the update can gain on this core by any implementation of the
same arithmetic; SB3 / batched is where the fast path stands. A training step adds
an env step (the fast path's is about 33 us, the physics) and acting to the update.

    python benchmarks/update_floor.py [--batch 20] [--updates 300] [--algos ddac td3 sac]
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from lkbench.agents import one_thread_per_process
from lkbench.run.provenance import machine_line

SCENARIO = "racetrack"
FILLED = 2000  # transitions in every memory before the clocks start


def seconds_per_call(call: Callable[[], None], calls: int) -> float:
    """Mean wall time of ``call`` after a tenth as many untimed calls."""
    for _ in range(max(1, calls // 10)):
        call()
    start = time.perf_counter()
    for _ in range(calls):
        call()
    return (time.perf_counter() - start) / calls


def profiled_flops(call: Callable[[], None], calls: int = 2) -> float:
    """The floating-point operations torch's profiler counts per call, over ``calls``
    calls (two: TD3 updates its actor every second update)."""
    from torch.profiler import ProfilerActivity, profile

    with profile(activities=[ProfilerActivity.CPU], with_flops=True) as prof:
        for _ in range(calls):
            call()
    return float(sum(e.flops for e in prof.key_averages() if e.flops)) / calls


def product_rate(batch: int, rows: int, width: int, calls: int) -> float:
    """FLOP/s of ``baddbmm`` on ``batch`` agents' width x width layers and ``rows`` rows."""
    import torch

    x, w = torch.randn(batch, rows, width), torch.randn(batch, width, width)
    bias = torch.randn(batch, 1, width)
    per_call = seconds_per_call(lambda: torch.baddbmm(bias, x, w), calls)
    return 2.0 * batch * rows * width * width / per_call


def batched_update(algo: str, params: Any, features: tuple[str, ...], batch: int):
    """The fast path's learner of ``batch`` agents with filled memories, and its update."""
    import torch

    from lkbench.fast.learners import batch_learner

    learner = batch_learner(algo, features, params, list(range(batch)))
    rng = np.random.default_rng(0)
    for _ in range(FILLED):
        obs = torch.tensor(rng.normal(size=(batch, len(features))), dtype=torch.float32)
        nxt = torch.tensor(rng.normal(size=(batch, len(features))), dtype=torch.float32)
        action = rng.uniform(-1.0, 1.0, size=(batch, 3))
        learner.memory.add(obs, action, rng.normal(size=batch), np.zeros(batch), nxt)
    return learner._train  # the update a step past learning_starts runs


def sb3_update(algo: str, params: Any, env: Any):
    """SB3's model of one agent (the reference path's) with a filled buffer, and its
    update of one gradient step."""
    from stable_baselines3.common.logger import Logger

    from lkbench.agents.builtin import BUILTINS

    model = BUILTINS[algo].build(env, params, 0).model
    model.set_logger(Logger(folder=None, output_formats=[]))
    rng = np.random.default_rng(0)
    dim = env.observation_space.shape[0]
    for _ in range(FILLED):
        obs, nxt = rng.normal(size=(1, dim)), rng.normal(size=(1, dim))
        action = rng.uniform(-1.0, 1.0, size=(1, 3))
        model.replay_buffer.add(obs, nxt, action, rng.normal(size=1), np.zeros(1), [{}])
    return lambda: model.train(gradient_steps=1, batch_size=params.batch_size)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--batch", type=int, default=20, help="agents in a fast-path batch")
    parser.add_argument("--updates", type=int, default=300, help="timed updates per path")
    parser.add_argument("--algos", nargs="*", default=["ddac", "td3", "sac"])
    args = parser.parse_args()
    print(machine_line())
    one_thread_per_process()
    from lkbench.agents.builtin import BUILTINS
    from lkbench.fast.nets import denormals_flushed
    from lkbench.task.env import LaneKeepingEnv

    env = LaneKeepingEnv(SCENARIO)
    features = env.get_wrapper_attr("feature_names")
    rate = product_rate(args.batch, 64, 64, args.updates)
    print(f"float32 rate, {args.batch} x (64 x 64) layers on 64 rows: {rate / 1e9:,.1f} GFLOP/s")
    print(
        f"one update of one agent, {SCENARIO} (us; MFLOP counted by torch's profiler):\n"
        f"  {'algo':<6} {'MFLOP batched / SB3':>20} {'floor':>8} {'batched':>8} {'SB3':>8}"
        f" {'SB3/floor':>10} {'SB3/batched':>12}"
    )
    for algo in args.algos:
        params = BUILTINS[algo].hyperparameters(SCENARIO, {})
        fast, reference = (
            batched_update(algo, params, features, args.batch),
            sb3_update(algo, params, env),
        )
        with denormals_flushed():  # as train_if_due runs the batched update
            fast_flops = profiled_flops(fast) / args.batch
            fast_s = seconds_per_call(fast, args.updates) / args.batch
        sb3_flops = profiled_flops(reference)
        sb3_s = seconds_per_call(reference, args.updates)
        floor = fast_flops / rate
        print(
            f"  {algo:<6} {fast_flops / 1e6:>9,.2f} / {sb3_flops / 1e6:>7,.2f} {floor * 1e6:>8,.0f}"
            f" {fast_s * 1e6:>8,.0f} {sb3_s * 1e6:>8,.0f} {sb3_s / floor:>9,.1f}x"
            f" {sb3_s / fast_s:>11,.1f}x"
        )
    env.close()


if __name__ == "__main__":
    main()
