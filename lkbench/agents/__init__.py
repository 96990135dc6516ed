"""The contestants: tile-coded Q-learning (own), and Stable-Baselines3 agents.

Every agent, built-in or a user's, is reached through the contestant API
(:mod:`lkbench.agents.contestant`; the built-ins are :mod:`lkbench.agents.builtin`); torch and
Stable-Baselines3 are imported only when an SB3 agent is built. Importing lkbench
changes nothing of the process: where a training process starts (``lkbench train``,
a bench cell's worker, the benchmarks) it calls :func:`one_torch_thread`.
"""

import os
import sys


def one_torch_thread() -> None:
    """One torch thread for this process: on 2 cores, torch's default threads make two
    parallel trainings 6.5x slower. Call it before torch is imported where possible
    (OMP_NUM_THREADS only counts then); if torch is already loaded, its pool is set."""
    os.environ["OMP_NUM_THREADS"] = "1"
    os.environ["MKL_NUM_THREADS"] = "1"
    torch = sys.modules.get("torch")
    if torch is not None:
        torch.set_num_threads(1)
